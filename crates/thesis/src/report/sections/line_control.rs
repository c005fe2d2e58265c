//! Section "Pressure and temperature together on the dynamic line" (issue 15): the decentralized PID with a
//! static decoupler, the MIMO LQG (LQI + Kalman), the constrained MPC and the RL agent (a DDPG pressure policy
//! with the PID's temperature PI loop, trained here on `dynamic_line_pressure` with the report's RL episode
//! budget, capped by that plant's `cefas train` default) on the scenarios of `cefas_thesis::study::line_control`,
//! with every input and output and the limits drawn in, and the figures of each run in one table. `--quick`
//! runs the pressure step only (the disturbance scenarios need the heated line's transit, minutes of simulated
//! time) with an agent trained for one episode.

use anyhow::Result;
use cefas_plant::dynamic::params::DynamicLineParams;

use crate::report::context::Ctx;
use crate::report::document::{Cell, Outcome, Section, Table};
use crate::report::figure::{self as plot, Figure, Panel, Series};
use crate::study::line_control::{
    run_line_control_with, train_line_agent, LineControlConfig, LineControlRun, LineController, LineOutputFigures,
    LineScenario, LineSignal, PRESSURE_PLANT,
};
use crate::study::plants::plant_defaults;

/// Most points drawn per line.
const FIG_POINTS: usize = 1200;

fn thin(t: &[f64], y: &[f64], scale: f64) -> (Vec<f64>, Vec<f64>) {
    let k = t.len().div_ceil(FIG_POINTS).max(1);
    (
        t.iter().step_by(k).copied().collect(),
        y.iter().step_by(k).map(|v| v * scale).collect(),
    )
}

/// One panel per signal: the controllers, the reference (outputs) and the limits (dashed, grey).
fn signal_panel(
    runs: &[LineControlRun],
    pick: &dyn Fn(&LineControlRun) -> &LineSignal,
    label: &str,
    scale: f64,
) -> Panel {
    let first = pick(&runs[0]);
    let mut p = Panel::new(first.name.replace('_', " "), "time (s)", label);
    let t_end = runs[0].trajectory.t.last().copied().unwrap_or(0.0);
    for (i, r) in runs.iter().enumerate() {
        let (t, y) = thin(&r.trajectory.t, &pick(r).values, scale);
        p.series.push(Series::new(r.controller.to_uppercase(), t, y).color(i));
    }
    if let Some(rf) = &first.reference {
        let (t, y) = thin(&runs[0].trajectory.t, rf, scale);
        p.series
            .push(Series::new("reference", t, y).dashed().color(plot::GREY - 1));
    }
    for (lim, name) in [(first.min, "lower limit"), (first.max, "upper limit")] {
        if let Some(v) = lim {
            p.series.push(
                Series::new(name, vec![0.0, t_end], vec![v * scale; 2])
                    .dashed()
                    .color(plot::GREY),
            );
        }
    }
    p.legend = plot::Legend::LowerRight;
    p
}

fn figures_row(t: &mut Table, r: &LineControlRun, name: &str, f: &LineOutputFigures) {
    let opt = |v: Option<f64>| v.map_or(Cell::Text("not settled".into()), Cell::Num);
    t.row(vec![
        Cell::Text(r.scenario.clone()),
        Cell::Text(r.controller.to_uppercase()),
        Cell::Text(name.into()),
        opt(f.settling_time_s),
        f.overshoot_pct.map_or(Cell::Empty, Cell::Num),
        Cell::Num(f.iae),
        Cell::Num(f.max_deviation),
        Cell::Num(f.final_error_pct),
        Cell::Num(r.constraint_violations as f64),
        r.mean_solve_time_s.map_or(Cell::Empty, |v| Cell::Num(1e3 * v)),
        r.max_solve_time_s.map_or(Cell::Empty, |v| Cell::Num(1e3 * v)),
    ]);
}

/// Section "Pressure and temperature together on the dynamic line".
pub fn sec_line_control(ctx: &Ctx) -> Result<Outcome> {
    let cfg = LineControlConfig::default();
    let scenarios: Vec<LineScenario> = if ctx.quick {
        vec![LineScenario::PressureStep]
    } else {
        LineScenario::ALL.to_vec()
    };
    let mut s = Section::default();
    let mut table = Table::new(
        "line_control",
        "Closed loops on the dynamic line: figures per scenario, controller and output (settling after the step, \
         2 % band; IAE over the run; largest deviation after the step; error at the end)",
        &[
            "scenario",
            "controller",
            "output",
            "settling time (s)",
            "overshoot (%)",
            "IAE (Pa s or K s)",
            "max deviation (Pa or K)",
            "final error (%)",
            "hard-limit violations",
            "mean QP time (ms)",
            "max QP time (ms)",
        ],
    );
    // the agent: the report's RL budget capped by the plant's own default (`--quick`: one episode, as rl_plants)
    let episodes = if ctx.quick {
        1
    } else {
        ctx.cfg
            .rl
            .episodes
            .min(plant_defaults(PRESSURE_PLANT).train.max_episodes)
            .max(1)
    };
    let seed = ctx.cfg.rl.seed;
    let agent = train_line_agent(DynamicLineParams::default(), &cfg, episodes, seed, &mut |ep, reward| {
        ctx.progress(&format!(
            "line control: RL training on {PRESSURE_PLANT}, episode {ep}/{episodes}, reward {reward:.0}"
        ))
    })?;
    for sc in &scenarios {
        let mut runs = Vec::new();
        for c in LineController::ALL {
            ctx.progress(&format!("line control: {} on {}", c.name(), sc.name()));
            runs.push(run_line_control_with(
                DynamicLineParams::default(),
                &cfg,
                c,
                *sc,
                Some(&agent),
            )?);
        }
        for r in &runs {
            figures_row(&mut table, r, "pressure", &r.outputs.pressure_pa);
            figures_row(&mut table, r, "gap temperature", &r.outputs.t_gap_k);
        }
        let mut panels = vec![
            signal_panel(&runs, &|r| &r.trajectory.outputs[0], "p (MPa)", 1e-6),
            signal_panel(&runs, &|r| &r.trajectory.outputs[1], "T_g (K)", 1.0),
            signal_panel(&runs, &|r| &r.trajectory.inputs[0], "V_a (V)", 1.0),
            signal_panel(&runs, &|r| &r.trajectory.inputs[2], "heating (kW or kA)", 1e-3),
        ];
        if *sc == LineScenario::SpeedRamp {
            panels.push(signal_panel(&runs, &|r| &r.trajectory.inputs[1], "omega_ref", 1.0));
        }
        s.figures.push(ctx.figure(
            &format!("line_control_{}", sc.name().replace('-', "_")),
            &Figure::stacked(
                format!("PID, LQG, MPC and RL on the dynamic line: {}", sc.name()),
                panels,
            ),
            &format!(
                "{}: mean pressure and gap temperature with their references, actuator voltage and heating with their \
                 hard limits (dashed grey), the gap temperature's soft limit; step at t = {} s, Ts = {} s.",
                sc.name(),
                cfg.scenario.step_time_s,
                cfg.ts_s
            ),
        )?);
    }
    s.text.push(
        "The decentralized PI loops (pressure through the voltage, temperature through the heating, behind the \
         normalized static decoupler), the MIMO LQG (LQI with a Kalman filter and conditional integration) and the \
         MPC (hard limits on both inputs and their rates, a soft upper limit on the gap temperature, input \
         disturbance model) are designed on the 2x2 linearization of the dynamic line at its nominal point and run on \
         the nonlinear line through the one closed loop (cefas_control::simulate), with the same actuator saturation. \
         The same runs: `cefas control line --controller pid|lqg|mpc --scenario NAME --json`."
            .into(),
    );
    s.text.push(format!(
        "RL is the trained agent beside them: a DDPG policy on the actuator voltage tracks the pressure reference \
         (the thesis environment's observation and action scaling, acting every {} s and holding its voltage \
         between), and the temperature is held by the decentralized PID's temperature PI loop on the heating. It \
         was trained for {episodes} episode(s) (seed {seed}) on {PRESSURE_PLANT}, the dynamic line with that PI \
         loop closed, the roll speed nominal, references drawn from {}-{} MPa around the nominal pressure, {} s \
         episodes; it was not designed on the linearization, knows no limit other than the voltage range, and its \
         figures stand beside the others as measured (policy {}). The same runs: `cefas control line --controller \
         rl --scenario NAME --config FILE` with `[rl] episodes = {episodes}` and `seed = {seed}`, or `[rl] policy` \
         naming a run of `cefas train --plant {PRESSURE_PLANT}`.",
        agent.env.sample_time,
        agent.env.reference_min,
        agent.env.reference_max,
        agent.env.final_time,
        agent.summary.policy_checksum,
    ));
    s.notes.push(
        "No controller can settle a 10 % pressure step in under 1 s on this line: with the actuator voltage at its \
         10 V limit from t = 1 s, the pressure takes 2.4 s to reach +10 % (open loop, docs/validation.md, issue 15)."
            .into(),
    );
    if ctx.quick {
        s.notes.push(
            "--quick: the RL agent has trained for one episode; its curves show the loop running, not a learned \
             policy."
                .into(),
        );
    }
    s.tables.push(table);
    Ok(Outcome::Done(s))
}
