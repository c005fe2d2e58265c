//! Section "Experiments 1-4 on the dynamic line": table 3.3's experiments run on the thermo-electro-mechanical
//! line (`cefas_plant::dynamic`, `cefas_thesis::study::experiments`), their inputs and outputs, the energy
//! balance of each, the steady-state map (gap temperature and roll force over heating power and roll speed
//! at the nominal gap), and continuous-time transfer functions identified from each experiment with `tfest`,
//! one input at a time, beside the thesis' experiment-1 models and the DC gains of the line's linearization.
//!
//! The thesis ran only experiment 1 (PRBS on the actuator into COMSOL); experiments 2-4 are planned in its
//! table 3.3 but need roll speed and Joule heating, which only the dynamic line has.

use anyhow::Result;
use cefas_lti::{analysis::dc_gain, Tf, C64};
use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{linearize_dynamic, out, SteadyTarget, OUTPUTS};
use cefas_plant::DynamicLine;
use cefas_sysid::compare::compare_tf;
use cefas_sysid::tfest::{tfest, InitialCondition, TfestOptions};
use cefas_sysid::IdData;

use crate::report::context::Ctx;
use crate::report::document::{fmt_num, Cell, Outcome, Section, Table};
use crate::report::figure::{self as plot, Figure, Panel, Series};
use crate::study::experiments::{run_experiment, ExperimentDesign, ExperimentRun, TITLES};
use crate::study::thesis_values::thesis_models;

/// Samples at rest before each identification record ([`siso`]).
const PRE_REST: usize = 20;

/// Most points drawn per line (the trajectories are thinned to this).
const FIG_POINTS: usize = 1500;

fn thin(t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let k = t.len().div_ceil(FIG_POINTS).max(1);
    (
        t.iter().step_by(k).copied().collect(),
        y.iter().step_by(k).copied().collect(),
    )
}

fn panel(title: &str, y_label: &str, t: &[f64], y: &[f64], scale: f64, steps: bool, color: usize) -> Panel {
    let (tt, yy) = thin(t, y);
    let yy = yy.into_iter().map(|v| v * scale).collect();
    let mut p = Panel::new(title, "time (s)", y_label);
    let s = Series::new("", tt, yy).color(color);
    p.series.push(if steps { s.steps() } else { s });
    p.legend = plot::Legend::None;
    p
}

fn experiment_figure(ctx: &Ctx, r: &ExperimentRun) -> Result<crate::report::document::FigureRef> {
    let t = &r.run.trajectory.time_s;
    let col = |name: &str| r.column(name).unwrap_or(&[]);
    let n = r.design.number;
    let [vv, vw, vh] = r.design.varies();
    let mut panels = Vec::new();
    let inputs = [
        (vv, "Actuator voltage (input)", "V_a (V)", "actuator_voltage", 1.0),
        (
            vw,
            "Roll speed reference (input)",
            "omega_ref (rpm)",
            "roll_speed_reference",
            1.0,
        ),
        (vh, "Heating power (input)", "P_h (kW)", "heating_power", 1e-3),
    ];
    for (k, (varies, title, label, name, scale)) in inputs.into_iter().enumerate() {
        if !varies {
            continue;
        }
        let mut p = panel(title, label, t, col(name), scale, true, 0);
        let (t_end, nominal) = (t.last().copied().unwrap_or(0.0), scale * r.nominal.inputs[k]);
        p.series.push(
            Series::new(
                "nominal (the input before t = 0)",
                vec![0.0, t_end],
                vec![nominal, nominal],
            )
            .dashed()
            .color(plot::GREY),
        );
        p.legend = plot::Legend::UpperRight;
        panels.push(p);
    }
    panels.push(panel("Roll force", "F (kN)", t, col("roll_force"), 1e-3, false, 1));
    panels.push(panel(
        "Mean roll pressure",
        "p (MPa)",
        t,
        col("mean_pressure"),
        1e-6,
        false,
        2,
    ));
    panels.push(panel(
        "Gap temperature",
        "T_g (K)",
        t,
        col("gap_temperature"),
        1.0,
        false,
        3,
    ));
    panels.push(panel(
        "Exit relative density at the sensor",
        "rho_out (1)",
        t,
        col("exit_density"),
        1.0,
        false,
        4,
    ));
    ctx.figure(
        &format!("dynamic_experiment{n}"),
        &Figure::stacked(
            format!("Experiment {n} on the dynamic line: {}", TITLES[n as usize - 1]),
            panels,
        ),
        &format!(
            "Experiment {n} (table 3.3): {}; inputs (staircases, zero-order hold) and outputs over {:.0} s from the \
             nominal steady state.",
            TITLES[n as usize - 1],
            r.run.simulated_s
        ),
    )
}

fn poles_str(p: &[C64]) -> String {
    let mut v: Vec<String> = Vec::new();
    for z in p {
        if z.im.abs() < 1e-12 * z.norm().max(1e-300) {
            v.push(fmt_num(z.re));
        } else if z.im > 0.0 {
            v.push(format!("{} ± {}i", fmt_num(z.re), fmt_num(z.im)));
        }
    }
    v.join(", ")
}

/// One identification case: experiment, input column, output column, decimation, unit of the gain.
struct Case {
    experiment: u8,
    input: usize,
    output: &'static str,
    decimate: usize,
    unit: &'static str,
}

/// SISO data of deviations from the nominal point (the run starts there: the nominal input before `t = 0`,
/// the steady output at `t = 0`): `u[k]` the sample applied over `[k T, (k+1) T)`, `y[k]` the output at
/// `k T` (iddata's zero-order-hold convention), every `dec`-th sample, after `PRE_REST` samples of the line at
/// rest (zero deviations: exact, the run starts in steady state), so that the first step is in the data and
/// the initial state is zero.
fn siso(r: &ExperimentRun, input: usize, output: &str, dec: usize) -> Result<IdData> {
    let u_all = &r.inputs.columns[input];
    let y_all = r.column(output).ok_or_else(|| anyhow::anyhow!("no column {output}"))?;
    let n = u_all.len().min(y_all.len());
    let (u0, y0) = (r.nominal.inputs[input], y_all[0]);
    let rest = std::iter::repeat_n(0.0, PRE_REST);
    let u: Vec<f64> = rest.clone().chain((0..n).step_by(dec).map(|k| u_all[k] - u0)).collect();
    let y: Vec<f64> = rest.chain((0..n).step_by(dec).map(|k| y_all[k] - y0)).collect();
    Ok(IdData::siso(y, u, r.design.ts_s * dec as f64)?)
}

/// Section "Experiments 1-4 on the dynamic line".
pub fn sec_dynamic_line(ctx: &Ctx) -> Result<Outcome> {
    let duration = if ctx.quick { 300.0 } else { 600.0 };
    let params = DynamicLineParams::default();
    let mut s = Section::default();
    let line = DynamicLine::new(params.clone())?;
    let nominal = line
        .nominal_steady_state()
        .ok_or_else(|| anyhow::anyhow!("the dynamic line has no nominal steady state"))?
        .clone();
    let u0 = nominal.inputs;
    s.text.push(format!(
        "Table 3.3's four experiments on the dynamic line (default parameters, docs/model.md \"The dynamic line\"), \
         each {duration:.0} s at Ts = 0.1 s from the nominal steady state: V_a = {:.3} V ({:.1} kN), {:.2} rpm, \
         {:.1} kW on the {:.2} m heated length, gap temperature {:.1} K, exit density {:.4}. Inputs from cefas-sysid \
         with seed {} (voltage), {} (speed), {} (heating): (1) PRBS V_a ± 1 V, clock 3 s (script B.3's fifth of the settling time, about 15 s for the roll force); (2) random roll speed, \
         one level per 10 s, Gaussian (mean 2, sd 1 rpm) clipped to 0-4 rpm; (3) both; (4) PRBS heating steps \
         ±10 %, held at least 150 s. The thesis ran only experiment 1, into COMSOL.",
        u0[0],
        1e-3 * nominal.force_n,
        u0[1],
        1e-3 * u0[2],
        params.electrical.heated_length_m,
        nominal.t_gap_k,
        nominal.density_exit,
        ctx.cfg.seed,
        ctx.cfg.seed.wrapping_add(1),
        ctx.cfg.seed.wrapping_add(2),
    ));
    let mut runs = Vec::new();
    let mut energy = Table::new(
        "dynamic_experiments",
        "Experiments 1-4: samples, speed and the energy balance (J)",
        &[
            "experiment",
            "samples",
            "real-time factor",
            "heating (J)",
            "deformation (J)",
            "enthalpy out (J)",
            "losses (J)",
            "stored (J)",
            "relative residual",
            "warnings",
            "stopped",
        ],
    );
    for n in 1..=4u8 {
        ctx.progress(&format!("dynamic line: experiment {n}"));
        let mut d = ExperimentDesign::new(n);
        d.duration_s = duration;
        d.seed = ctx.cfg.seed;
        let r = run_experiment(params.clone(), &d)?;
        s.figures.push(experiment_figure(ctx, &r)?);
        let sm = r.summary();
        let e = sm.energy;
        energy.row(vec![
            Cell::Num(n as f64),
            Cell::Num(sm.samples as f64),
            Cell::Num(sm.realtime_factor),
            Cell::Num(e.heating_j),
            Cell::Num(e.deformation_j),
            Cell::Num(e.enthalpy_out_j),
            Cell::Num(e.losses_j),
            Cell::Num(e.stored_j),
            Cell::Num(e.relative_residual),
            sm.warnings
                .iter()
                .map(|w| {
                    format!(
                        "{} outside the {} ({} .. {})",
                        w.quantity,
                        w.law,
                        fmt_num(w.min),
                        fmt_num(w.max)
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
                .into(),
            sm.stopped.clone().unwrap_or_default().into(),
        ]);
        runs.push(r);
    }
    s.tables.push(energy);

    // Steady-state map at the nominal gap.
    ctx.progress("dynamic line: steady-state map");
    let h_f = params.strip.entry_thickness_m - params.nominal.draft_m;
    let fractions: &[f64] = if ctx.quick {
        &[0.5, 0.75, 1.0, 1.2]
    } else {
        &[0.4, 0.6, 0.8, 1.0, 1.2]
    };
    let speeds: &[f64] = if ctx.quick {
        &[0.75, 1.0, 1.25, 1.5, 2.0]
    } else {
        &[0.6, 0.75, 0.9, 1.0, 1.1, 1.25, 1.5, 1.75, 2.0, 2.5]
    };
    let mut map = Table::new(
        "dynamic_steady_map",
        &format!(
            "Steady states at the nominal gap h_f = {:.4} m (draft {:.1} mm): gap temperature and roll force",
            h_f,
            1e3 * params.nominal.draft_m
        ),
        &[
            "heating power (W)",
            "roll speed (rpm)",
            "gap temperature (K)",
            "roll force (N)",
            "exit density",
            "note",
        ],
    );
    let (mut pt, mut pf) = (
        Panel::new("Gap temperature at the nominal gap", "roll speed (rad/s)", "T_g (K)"),
        Panel::new("Roll force at the nominal gap", "roll speed (rad/s)", "F (kN)"),
    );
    for (i, &f) in fractions.iter().enumerate() {
        let p = f * u0[2];
        let (mut xs, mut tg, mut ff) = (Vec::new(), Vec::new(), Vec::new());
        for &rpm in speeds {
            let omega = rpm * std::f64::consts::PI / 30.0;
            xs.push(omega);
            match line.steady_state(SteadyTarget::Gap(h_f), params.speed_rad_per_s_to_input(omega), p) {
                Ok(ss) => {
                    tg.push(ss.t_gap_k);
                    ff.push(1e-3 * ss.force_n);
                    map.row(vec![
                        Cell::Num(p),
                        Cell::Num(rpm),
                        Cell::Num(ss.t_gap_k),
                        Cell::Num(ss.force_n),
                        Cell::Num(ss.density_exit),
                        ss.notes.join("; ").into(),
                    ]);
                }
                Err(e) => {
                    tg.push(f64::NAN);
                    ff.push(f64::NAN);
                    map.row(vec![
                        Cell::Num(p),
                        Cell::Num(rpm),
                        Cell::Empty,
                        Cell::Empty,
                        Cell::Empty,
                        format!("no steady state: {e}").into(),
                    ]);
                }
            }
        }
        let label = format!("{} kW", fmt_num(1e-3 * p));
        pt.series.push(Series::new(label.clone(), xs.clone(), tg).color(i));
        pf.series.push(Series::new(label, xs, ff).color(i));
    }
    pt.legend = plot::Legend::UpperRight;
    pf.legend = plot::Legend::UpperLeft;
    s.figures.push(ctx.figure(
        "dynamic_steady_map",
        &Figure::stacked("Steady-state map of the dynamic line", vec![pt, pf]),
        "Gap temperature (top) and roll force (bottom) in steady state at the nominal gap over the roll speed, one \
         line per heating power: faster rolls leave less time on the heated length (colder gap, harder strip), \
         more power heats more (softer strip). Points without a steady state (the strip would melt) are left out.",
    )?);
    s.tables.push(map);

    // Identification, one input at a time.
    ctx.progress("dynamic line: identification");
    let lin = linearize_dynamic(&line, SteadyTarget::Voltage(u0[0]), u0[1], u0[2])?;
    let g = dc_gain(&lin.ss)?;
    let cases = [
        Case {
            experiment: 1,
            input: 0,
            output: "mean_pressure",
            decimate: 1,
            unit: "Pa/V",
        },
        Case {
            experiment: 2,
            input: 1,
            output: "gap_temperature",
            decimate: 10,
            unit: "K/rpm",
        },
        Case {
            experiment: 3,
            input: 0,
            output: "mean_pressure",
            decimate: 1,
            unit: "Pa/V",
        },
        Case {
            experiment: 3,
            input: 1,
            output: "gap_temperature",
            decimate: 10,
            unit: "K/rpm",
        },
        Case {
            experiment: 4,
            input: 2,
            output: "gap_temperature",
            decimate: 10,
            unit: "K/W",
        },
    ];
    let out_index = |name: &str| OUTPUTS.iter().position(|(n, _)| *n == name);
    let opts = TfestOptions {
        enforce_stability: true,
        initial_condition: InitialCondition::Zero,
        max_iterations: if ctx.quick { 20 } else { 50 },
        ..TfestOptions::default()
    };
    let mut ident = Table::new(
        "dynamic_identification",
        "Transfer functions identified from each experiment (tfest, one input at a time, deviations from the \
         nominal point from rest, zero initial state; estimation on the first 80 %, validation on the rest with its \
         initial state estimated), beside the linearization's DC gain \
         and the thesis' experiment-1 models",
        &[
            "experiment",
            "input → output",
            "model",
            "transfer function",
            "DC gain",
            "unit",
            "linearization DC gain",
            "poles (1/s)",
            "fit estimation (%)",
            "fit validation (%)",
        ],
    );
    let names = ["actuator_voltage", "roll_speed_reference", "heating_power"];
    for c in &cases {
        let r = &runs[c.experiment as usize - 1];
        let data = siso(r, c.input, c.output, c.decimate)?;
        let n = data.len(0);
        let k = n * 4 / 5;
        let (est, val) = (data.slice(0..k)?, data.slice(k..n)?);
        let lin_gain = out_index(c.output).map(|j| g[(j, c.input)]).unwrap_or(f64::NAN);
        for (np, nz) in [(1usize, 0usize), (2, 1)] {
            let label = format!("{} → {}", names[c.input], c.output);
            match tfest(&est, np, nz, &opts) {
                Ok(m) => {
                    let v = compare_tf(&m.model, m.delay, &val, InitialCondition::Estimate, 0)?;
                    ident.row(vec![
                        Cell::Num(c.experiment as f64),
                        label.into(),
                        format!("{np} pole(s), {nz} zero(s), Ts {} s", fmt_num(data.ts())).into(),
                        tf_text(&m.model).into(),
                        Cell::Num(m.model.dc_gain()),
                        c.unit.into(),
                        Cell::Num(lin_gain),
                        poles_str(&m.model.poles()?).into(),
                        Cell::Num(m.metrics.fit),
                        Cell::Num(v.metrics.fit),
                    ]);
                }
                Err(e) => ident.row(vec![
                    Cell::Num(c.experiment as f64),
                    label.into(),
                    format!("{np} pole(s), {nz} zero(s)").into(),
                    format!("tfest failed: {e}").into(),
                    Cell::Empty,
                    c.unit.into(),
                    Cell::Num(lin_gain),
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                ]),
            }
        }
    }
    for m in thesis_models()? {
        ident.row(vec![
            "thesis, exp. 1".into(),
            "actuator voltage → pressure (COMSOL)".into(),
            format!("{} (table {})", m.name, m.table).into(),
            tf_text(&m.tf).into(),
            Cell::Num(m.tf.dc_gain()),
            "Pa/V".into(),
            Cell::Empty,
            poles_str(&m.tf.poles()?).into(),
            Cell::Empty,
            Cell::Empty,
        ]);
    }
    s.tables.push(ident);
    s.notes.push(format!(
        "On the dynamic line the actuator voltage sets the roll force in steady state (a stalled DC motor, F = N_t \
         K_t V/(h R_a) = {:.1} kN/V), so V_a → pressure has a finite DC gain (the linearization's {:.4e} Pa/V); \
         the thesis' models relate the voltage to COMSOL pressures through an actuator that integrates (no stall \
         under its one-way coupling) and are not the same map. The thermal inputs act through the heated length's \
         transit L_h/v = {:.0} s: the gap temperature follows a heating step as a ramp over the transit, which a \
         low-order rational model only approximates.",
        1e-3 * g[(out::FORCE, 0)],
        g[(out::PRESSURE, 0)],
        params.electrical.heated_length_m / nominal.entry_speed_m_per_s
    ));
    Ok(Outcome::Done(s))
}

fn tf_text(tf: &Tf) -> String {
    let poly = |c: &[f64]| {
        let n = c.len();
        c.iter()
            .enumerate()
            .map(|(i, v)| match n - 1 - i {
                0 => fmt_num(*v),
                1 => format!("{} s", fmt_num(*v)),
                p => format!("{} s^{p}", fmt_num(*v)),
            })
            .collect::<Vec<_>>()
            .join(" + ")
    };
    format!("({}) / ({})", poly(tf.num()), poly(tf.den()))
}
