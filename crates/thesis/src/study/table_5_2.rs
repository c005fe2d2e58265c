//! Table 5.2 side by side: the thesis' PID gains and cefas' `pidtune` on every thesis plant (`cefas compare`,
//! and the report's PID table).
//!
//! Plants: the line linearized at a trim pressure (LTI closed loop) and the nonlinear line (sampled PID with the
//! ±10 V supply limit and the stroke end stops, a step of `step_percent` of the trim pressure, in the one closed
//! loop of `cefas-control`), and the identified models tf71, tf051, tf21_sys (voltage -> Pa, as printed; the
//! thesis' gains are for these units). Controllers: the thesis' table 5.2 gains (parallel form, `Tf = 1/N`) and
//! cefas' `pidtune` (phase margin 60 degrees). The line's output here is in MPa (cefas-plant's default gain
//! 1e-6), so the thesis' line gains, which act on Pa, are multiplied by 1e6.

use cefas_control::pid::{AntiWindup, DiscretePid, DiscretePidParams};
use cefas_control::pidtune::{analyze_loop, pidtune};
use cefas_control::sim::closed_loop_step_info;
use cefas_control::{simulate, PidGains, PidType, Reference, SimOptions, TuneOptions};
use cefas_lti::response::stepinfo::{stepinfo_data, StepInfoOptions};
use cefas_lti::{Plant, Tf};
use cefas_plant::linearize::{linearize, trim};
use cefas_plant::{catalog, line::Line, params::PlantParams};
use rand::SeedableRng;

use super::thesis_values::THESIS_GAINS;
use crate::report::document::{Cell, Table};
use crate::InputError;

/// One row of the comparison.
#[derive(Debug, Clone)]
pub struct Table52Row {
    /// Plant name.
    pub plant: String,
    /// Controller origin (thesis or cefas).
    pub controller: String,
    /// Gains (None: no controller).
    pub gains: Option<PidGains>,
    /// Rise time (s).
    pub rise: f64,
    /// Settling time (s).
    pub settling: f64,
    /// Overshoot (%).
    pub overshoot: f64,
    /// Phase margin (deg), NaN when not an LTI loop.
    pub phase_margin: f64,
    /// Stable or not.
    pub stable: bool,
    /// Remarks.
    pub note: String,
}

fn lti_row(plant_name: &str, who: &str, plant: &Tf, g: &PidGains, note: String) -> Table52Row {
    let rep = analyze_loop(plant, g).ok();
    let stable = rep.as_ref().map(|r| r.stable).unwrap_or(false);
    let si = if stable {
        closed_loop_step_info(plant, g, 40001).ok().flatten()
    } else {
        None
    };
    Table52Row {
        plant: plant_name.into(),
        controller: who.into(),
        gains: Some(*g),
        rise: si.map(|s| s.rise_time).unwrap_or(f64::NAN),
        settling: si.map(|s| s.settling_time).unwrap_or(f64::NAN),
        overshoot: si.map(|s| s.overshoot).unwrap_or(f64::NAN),
        phase_margin: rep.map(|r| r.phase_margin).unwrap_or(f64::NAN),
        stable,
        note,
    }
}

fn failed_row(plant: &str, who: &str, note: String) -> Table52Row {
    Table52Row {
        plant: plant.into(),
        controller: who.into(),
        gains: None,
        rise: f64::NAN,
        settling: f64::NAN,
        overshoot: f64::NAN,
        phase_margin: f64::NAN,
        stable: false,
        note,
    }
}

/// Runs a sampled PID (back-calculation anti-windup, ±10 V) on the nonlinear line from the trim state `x0` for a
/// reference step `p0 -> p0 + step` (MPa) over `t_final` seconds; the closed-loop trajectory (fig. 4.4).
pub fn line_step_sim(
    line0: &Line,
    x0: &[f64],
    p0: f64,
    step: f64,
    ts: f64,
    t_final: f64,
    g: &PidGains,
) -> anyhow::Result<cefas_control::SimResult> {
    let mut line = line0.clone();
    // the ±10 V limit is the simulator's (the actuator's); the PID learns the applied voltage via `applied`
    let params = DiscretePidParams::new(*g, ts).anti_windup(AntiWindup::BackCalculation { tt: None });
    let mut pid = DiscretePid::new(params)?;
    let mut o = SimOptions::new(t_final).limits(-10.0, 10.0);
    o.x0 = Some(x0.to_vec());
    // the controller works on deviations from the trim: reference and output offsets cancel in e = r - y,
    // and the integrator starts at the trim voltage (zero).
    let refs = [Reference::Step {
        t0: 0.0,
        from: p0,
        to: p0 + step,
    }];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    Ok(simulate(&mut line, &mut pid, &refs, &o, &mut rng)?)
}

/// Runs a sampled PID on the nonlinear line from the trim for a reference step; returns the row.
pub fn line_row(line0: &Line, x0: &[f64], p0: f64, step: f64, ts: f64, who: &str, g: &PidGains) -> Table52Row {
    let run = || -> anyhow::Result<Table52Row> {
        let res = line_step_sim(line0, x0, p0, step, ts, 3.0, g)?;
        let si = stepinfo_data(&res.t, &res.y[0], p0 + step, p0, &StepInfoOptions::default())?;
        let settled = si.settling_time.is_finite();
        Ok(Table52Row {
            plant: "line (nonlinear)".into(),
            controller: who.into(),
            gains: Some(*g),
            rise: si.rise_time,
            settling: si.settling_time,
            overshoot: si.overshoot,
            phase_margin: f64::NAN,
            stable: settled,
            note: format!(
                "step {:.3} -> {:.3} MPa, Ts {ts} s, |u| <= 10 V, saturated {:.0} % of samples",
                p0,
                p0 + step,
                100.0 * res.saturation_fraction()
            ),
        })
    };
    run().unwrap_or_else(|e| failed_row("line (nonlinear)", who, format!("simulation failed: {e:#}")))
}

/// The trim pressure of the "thesis as run" loop (MPa): the operating point at which the reconstruction in the
/// issue "The thesis as it was run" (python-control, a search over the readings the thesis allows) reproduces
/// table 5.2 row 1; with the preset it lies at `x_L` = 18.41 mm, beyond the bite limit the default line has.
pub const AS_RUN_TRIM_MPA: f64 = 19.3;

/// The line with the preset `thesis-as-run` (`cefas_plant::params::PlantParams::preset`), trimmed at
/// [`AS_RUN_TRIM_MPA`], and its linearization (voltage -> exit-branch bite pressure in MPa) as MATLAB's PID
/// Tuner sees it: `trim.slope` times the actuator's position transfer function.
pub fn as_run_line() -> anyhow::Result<(Line, cefas_plant::linearize::Trim, Tf)> {
    let p = PlantParams::preset("thesis-as-run").map_err(|e| anyhow::anyhow!("preset thesis-as-run: {e}"))?;
    let line = Line::new(&p).map_err(|e| anyhow::anyhow!("line (thesis as run): {e}"))?;
    let tr = trim(&line, AS_RUN_TRIM_MPA)
        .map_err(|e| anyhow::anyhow!("trim (thesis as run) at {AS_RUN_TRIM_MPA} MPa: {e}"))?;
    let lin = linearize(&line, &tr).map_err(|e| anyhow::anyhow!("linearize (thesis as run): {e}"))?;
    let lin_tf = cefas_lti::convert::ss2tf(&lin)?;
    Ok((line, tr, lin_tf))
}

/// Table 5.2 row 1 as the thesis ran it: the thesis' gains (x1e6, Pa -> MPa) on the linearized "thesis as run"
/// loop ([`as_run_line`]), the LTI closed loop's step characteristics.
pub fn as_run_linearized_row() -> Table52Row {
    let (_, kp, ki, kd, n) = THESIS_GAINS[0];
    let run = || -> anyhow::Result<Table52Row> {
        let g = PidGains::with_n(kp * 1e6, ki * 1e6, kd * 1e6, n)?;
        let (_, tr, lin_tf) = as_run_line()?;
        Ok(lti_row(
            "line as run (linearized)",
            "thesis",
            &lin_tf,
            &g,
            format!(
                "preset thesis-as-run: trim x_L = {:.2} mm, p_f = {:.3} MPa, dp/dx_L = {:.4e} Pa/m",
                tr.position * 1e3,
                tr.output,
                tr.slope * 1e6
            ),
        ))
    };
    run().unwrap_or_else(|e| failed_row("line as run (linearized)", "thesis", format!("{e:#}")))
}

/// All rows.
pub fn rows(p0: f64, step_percent: f64, ts: f64) -> anyhow::Result<Vec<Table52Row>> {
    let mut out = vec![];
    let opts = TuneOptions::default();
    // the line
    let line = Line::new(&PlantParams::default()).map_err(|e| anyhow::anyhow!("line: {e}"))?;
    let tr = trim(&line, p0).map_err(|e| anyhow::Error::new(InputError(format!("pressure {p0}: {e}"))))?;
    let lin = linearize(&line, &tr).map_err(|e| anyhow::anyhow!("linearize: {e}"))?;
    let lin_tf = cefas_lti::convert::ss2tf(&lin)?;
    let (_, kp, ki, kd, n) = THESIS_GAINS[0];
    let thesis_line = PidGains::with_n(kp * 1e6, ki * 1e6, kd * 1e6, n)?;
    let tuned_line = pidtune(&lin_tf, PidType::PIDF, &opts);
    out.push(lti_row(
        "line (linearized)",
        "thesis",
        &lin_tf,
        &thesis_line,
        "gains x1e6 (Pa -> MPa)".into(),
    ));
    match &tuned_line {
        Ok(r) => out.push(lti_row(
            "line (linearized)",
            "cefas PIDF",
            &lin_tf,
            &r.gains,
            String::new(),
        )),
        Err(e) => out.push(failed_row("line (linearized)", "cefas PIDF", e.to_string())),
    }
    let mut line_at = line.clone();
    line_at.reset(Some(&tr.state))?;
    let step = p0 * step_percent / 100.0;
    out.push(line_row(&line_at, &tr.state, p0, step, ts, "thesis", &thesis_line));
    if let Ok(r) = &tuned_line {
        out.push(line_row(&line_at, &tr.state, p0, step, ts, "cefas PIDF", &r.gains));
    }
    out.push(as_run_linearized_row());
    // identified models
    for (name, kp, ki, kd, n) in THESIS_GAINS.iter().skip(1) {
        let m = catalog::get(name).map_err(|e| anyhow::anyhow!("{e}"))?;
        let g = m.tf_pa().map_err(|e| anyhow::anyhow!("{e}"))?;
        let thesis = PidGains::with_n(*kp, *ki, *kd, *n)?;
        out.push(lti_row(name, "thesis", &g, &thesis, String::new()));
        let kind = if *kd == 0.0 { PidType::PI } else { PidType::PIDF };
        let label = format!("cefas {}", kind.name());
        match pidtune(&g, kind, &opts) {
            Ok(r) => out.push(lti_row(name, &label, &g, &r.gains, String::new())),
            Err(e) => out.push(failed_row(name, &label, e.to_string())),
        }
    }
    Ok(out)
}

/// Machine names of [`table`]'s columns (the CSV header of `cefas compare --format csv`).
pub const TABLE_KEYS: [&str; 12] = [
    "plant",
    "controller",
    "kp",
    "ki",
    "kd",
    "n",
    "rise_time",
    "settling_time",
    "overshoot",
    "phase_margin",
    "stability",
    "note",
];

/// The rows as the report's table `comparison_pid` (the one table renderer of `report::document`).
pub fn table(rows: &[Table52Row]) -> Table {
    let mut tc = Table::new(
        "comparison_pid",
        "cefas compare: table 5.2's gains and cefas' pidtune on every plant (continuous LTI loops; the nonlinear \
         line in the sampled loop)",
        &[
            "plant",
            "controller",
            "Kp",
            "Ki",
            "Kd",
            "N",
            "rise time (s)",
            "settling time (s)",
            "overshoot (%)",
            "phase margin (deg)",
            "stability",
            "note",
        ],
    );
    for r in rows {
        let (kp, ki, kd, n) =
            r.gains
                .map(|g| (g.kp, g.ki, g.kd, g.n()))
                .unwrap_or((f64::NAN, f64::NAN, f64::NAN, f64::NAN));
        tc.row(vec![
            r.plant.clone().into(),
            r.controller.clone().into(),
            Cell::Num(kp),
            Cell::Num(ki),
            Cell::Num(kd),
            Cell::Num(n),
            Cell::Num(r.rise),
            Cell::Num(r.settling),
            Cell::Num(r.overshoot),
            Cell::Num(r.phase_margin),
            if r.stable { "Stable" } else { "Unstable" }.into(),
            r.note.clone().into(),
        ]);
    }
    tc
}
