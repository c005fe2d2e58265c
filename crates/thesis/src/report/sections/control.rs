//! Sections of `cefas reproduce` for the closed loops that need more than `cefas-lti`: the PID on the nonlinear
//! line (fig. 4.4, table 5.2's first row), the DDPG agent (figs. 5.4-5.6) and the controller comparison per
//! plant (PID, LQG and RL in the same sampled loop).

use std::time::Instant;

use anyhow::{Context, Result};
use cefas_control::metrics::summarize;
use cefas_control::{PidGains, PidType, SimResult, TuneOptions};
use cefas_lti::response::stepinfo::{stepinfo_data, StepInfoOptions};
use cefas_plant::line::Line;
use cefas_plant::linearize::trim;
use cefas_rl::evaluate::rollout;
use cefas_rl::{Policy, PolicyRuntime, ThesisEnv, ThesisEvaluator, Trainer};

use crate::report::context::Ctx;
use crate::report::document::{Cell, FigureRef, Outcome, Section, Table};
use crate::report::figure::{self as plot, Figure, Panel, Series};
use crate::report::scenario::RlCfg;
use crate::study::controllers::PolicyUnderTest;
use crate::study::evaluate::evaluate_controllers;
use crate::study::plants::{plant_defaults, study_plant, TrainConfig, EVAL_SEED, STUDY_PLANTS};
use crate::study::table_5_2;
use crate::study::thesis_values::{TABLE_5_2_LINE, THESIS_GAINS};

// -------------------------------------------------------------------------------------------------------------
// Fig. 4.4: the thesis' PID on the nonlinear line
// -------------------------------------------------------------------------------------------------------------

/// Fig. 4.4 and the first row of table 5.2: PID on the nonlinear line (actuator + rolls), thesis' gains and
/// cefas' `pidtune` PIDF, in the sampled loop of `cefas compare`.
pub fn line_pid(ctx: &Ctx) -> Result<(Vec<FigureRef>, Table, Vec<String>)> {
    let c = &ctx.cfg.line_pid;
    let line = Line::new(&ctx.cfg.plant.params()?).map_err(|e| anyhow::anyhow!("line: {e}"))?;
    let tr = trim(&line, c.pressure).map_err(|e| anyhow::anyhow!("trim at {} MPa: {e}", c.pressure))?;
    let lin = cefas_plant::linearize::linearize(&line, &tr).map_err(|e| anyhow::anyhow!("linearize: {e}"))?;
    let lin_tf = cefas_lti::convert::ss2tf(&lin)?;
    let (_, kp, ki, kd, n) = THESIS_GAINS[0];
    let thesis = PidGains::with_n(kp * 1e6, ki * 1e6, kd * 1e6, n)?;
    let tuned = cefas_control::pidtune(&lin_tf, PidType::PIDF, &TuneOptions::default())?.gains;
    let mut line_at = line.clone();
    cefas_lti::Plant::reset(&mut line_at, Some(&tr.state))?;
    let step = c.pressure * c.step_percent / 100.0;
    let mut tab = Table::new(
        "table5_2_line",
        "Table 5.2, first row: PID on the nonlinear line (CEFAS/hot rolling), thesis beside cefas",
        &[
            "controller",
            "Kp",
            "Ki",
            "Kd",
            "N",
            "rise time (s) thesis",
            "rise time (s) cefas",
            "settling time (s) thesis",
            "settling time (s) cefas",
            "overshoot (%) thesis",
            "overshoot (%) cefas",
            "stability thesis",
            "stability cefas",
        ],
    );
    let mut series = Vec::new();
    let mut notes = Vec::new();
    for (i, (who, g)) in [("thesis gains ×1e6", thesis), ("cefas pidtune PIDF", tuned)]
        .iter()
        .enumerate()
    {
        let res = table_5_2::line_step_sim(&line_at, &tr.state, c.pressure, step, c.ts, c.t_final, g);
        let (rise, settle, os, stable) = match &res {
            Ok(r) => {
                let si = stepinfo_data(
                    &r.t,
                    &r.y[0],
                    c.pressure + step,
                    c.pressure,
                    &StepInfoOptions::default(),
                )?;
                (
                    si.rise_time,
                    si.settling_time,
                    si.overshoot,
                    si.settling_time.is_finite(),
                )
            }
            Err(e) => {
                notes.push(format!("{who}: the simulation stopped: {e:#}"));
                (f64::NAN, f64::NAN, f64::NAN, false)
            }
        };
        let th = |v: &str| if i == 0 { v.into() } else { Cell::Empty };
        tab.row(vec![
            (*who).into(),
            Cell::Num(g.kp),
            Cell::Num(g.ki),
            Cell::Num(g.kd),
            Cell::Num(g.n()),
            th(TABLE_5_2_LINE.0),
            Cell::Num(rise),
            th(TABLE_5_2_LINE.1),
            Cell::Num(settle),
            th(TABLE_5_2_LINE.2),
            Cell::Num(os),
            th(TABLE_5_2_LINE.3),
            if stable { "Stable" } else { "Unstable" }.into(),
        ]);
        if let Ok(r) = res {
            series.push(Series::new(format!("y, {who}"), r.t.clone(), r.y[0].clone()).color(i));
        }
    }
    // Table 5.2 row 1 as the thesis ran it (preset thesis-as-run, the loop linearized at its trim).
    let as_run = table_5_2::as_run_linearized_row();
    tab.row(vec![
        "thesis gains ×1e6, as run (linearized)".into(),
        Cell::Num(thesis.kp),
        Cell::Num(thesis.ki),
        Cell::Num(thesis.kd),
        Cell::Num(thesis.n()),
        TABLE_5_2_LINE.0.into(),
        Cell::Num(as_run.rise),
        TABLE_5_2_LINE.1.into(),
        Cell::Num(as_run.settling),
        TABLE_5_2_LINE.2.into(),
        Cell::Num(as_run.overshoot),
        TABLE_5_2_LINE.3.into(),
        if as_run.stable { "Stable" } else { "Unstable" }.into(),
    ]);
    notes.push(format!(
        "Row \"as run\": the thesis' plant as script B.1 ran it (preset thesis-as-run: load mass 20 kg, script \
         B.1; flow stress k eps/(n+1), eq. 3.4 and script B.1; h_e = 0.5 m, script B.1; the exit-branch pressure \
         of eq. 3.5 at the bite fed back; no bite condition, as in section 3.1.1), linearized at its trim as \
         MATLAB's PID Tuner does: {}.",
        as_run.note
    ));
    series.push(
        Series::new(
            "reference",
            vec![0.0, c.t_final],
            vec![c.pressure + step, c.pressure + step],
        )
        .dashed()
        .color(plot::GREY),
    );
    let mut p = Panel::new(
        format!(
            "PID on the nonlinear line: step {} → {} MPa (fig. 4.4)",
            c.pressure,
            c.pressure + step
        ),
        "time (s)",
        "mean roll pressure (MPa)",
    );
    p.series = series;
    p.legend = plot::Legend::UpperRight;
    let cap = "Fig. 4.4: closed-loop step of the nonlinear line (±10 V supply, 0..6 in stroke) with the thesis' \
               gains (scaled from Pa to MPa) and with cefas' tuned PIDF.";
    let fig = ctx.figure("fig4_4_pid_line", &Figure::single(p), cap)?;
    notes.push(
        "Fig. 4.4 / table 5.2 row 1: the thesis' gains act on its Simulink line in Pa; on cefas' line (output in \
         MPa, gains ×1e6) the linearization at the trim is an integrator times a lightly damped actuator mode, and \
         the thesis' gains do not settle it (docs/validation.md, cefas compare)."
            .into(),
    );
    Ok((vec![fig], tab, notes))
}

// -------------------------------------------------------------------------------------------------------------
// RL
// -------------------------------------------------------------------------------------------------------------

/// A training run of the report.
pub struct RlRun {
    /// The resolved configuration (as `cefas train` writes it).
    pub config: TrainConfig,
    /// The episode log.
    pub log: Vec<cefas_rl::train::EpisodeRecord>,
    /// Policies after the first episode, half way, and at the end: (episode, policy).
    pub snapshots: Vec<(usize, Policy)>,
    /// The final policy.
    pub policy: Policy,
    /// Wall time of the training (s).
    pub seconds: f64,
}

/// Trains (once per report) the DDPG agent on tf21_sys with `cefas train`'s defaults and the scenario's episode
/// count and seed; writes `rl/config.json`, `rl/policy.json`, `rl/log.csv` (readable by `cefas evaluate`).
pub fn rl_run(ctx: &Ctx) -> Result<std::rc::Rc<RlRun>> {
    if let Some(r) = ctx.rl.borrow().as_ref() {
        return Ok(r.clone());
    }
    let rc = &ctx.cfg.rl;
    let mut config = plant_defaults("tf21_sys");
    config.seed = rc.seed;
    config.train.max_episodes = rc.episodes;
    let env = ThesisEnv::new(study_plant(&config.plant)?.build()?, config.env.clone())?;
    let mut trainer = Trainer::new(env, config.agent.clone(), config.train.clone(), config.seed)?;
    let n = rc.episodes;
    let marks = [1, n.div_ceil(2), n];
    let mut snapshots = Vec::new();
    let t0 = Instant::now();
    for ep in 1..=n {
        let rec = trainer.run_episode()?;
        ctx.progress(&format!(
            "RL training on tf21_sys: episode {ep}/{n}, reward {:.0}",
            rec.reward
        ));
        if marks.contains(&ep) && !snapshots.iter().any(|(e, _)| *e == ep) {
            snapshots.push((ep, trainer.policy()));
        }
    }
    let seconds = t0.elapsed().as_secs_f64();
    let dir = ctx.out.join("rl");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::write(dir.join("config.json"), serde_json::to_string_pretty(&config)?)?;
    trainer.write_policy(&dir.join("policy.json"))?;
    let mut log = String::from("episode,steps,reward,average_reward,terminated,total_steps,critic_loss\n");
    for r in &trainer.log {
        log.push_str(&format!(
            "{},{},{:e},{:e},{},{},{:e}\n",
            r.episode, r.steps, r.reward, r.average_reward, r.terminated, r.total_steps, r.critic_loss
        ));
    }
    std::fs::write(dir.join("log.csv"), log)?;
    let run = std::rc::Rc::new(RlRun {
        config,
        log: trainer.log.clone(),
        snapshots,
        policy: trainer.policy(),
        seconds,
    });
    *ctx.rl.borrow_mut() = Some(run.clone());
    Ok(run)
}

/// A policy's deterministic rollout at `r` in the environment's loop.
fn policy_rollout(plant: &str, policy: &Policy, env: &cefas_rl::EnvParams, r: f64) -> Result<SimResult> {
    let mut rt = PolicyRuntime::new(policy.clone(), env.clone())?;
    let mut pl = study_plant(plant)?.build()?;
    Ok(rollout(&mut pl, &mut rt, env, r, None)?)
}

/// Figs. 5.4-5.6: the training curve, the responses during training and the final policy's responses.
pub fn sec_rl(ctx: &Ctx) -> Result<Outcome> {
    let run = rl_run(ctx)?;
    let c = &run.config;
    let mut s = Section::default();
    s.text.push(format!(
        "DDPG (cefas-rl) with the thesis' networks (actor 3 → FC 3 → tanh → FC 1; critic FC 50 → relu → FC 25 plus \
         FC 25 on the action, sum, relu, FC 1) on tf21_sys with the defaults of cefas train for that plant \
         (docs/validation.md): Ts = {} s, episodes of {} s, reward eq. 4.1, termination outside {}..{} MPa, \
         reference drawn from U({}, {}) MPa at each reset; {} episodes, seed {}. The policy is in rl/policy.json \
         (cefas evaluate --policy {}/rl re-evaluates it).",
        c.env.sample_time,
        c.env.final_time,
        c.env.y_min,
        c.env.y_max,
        c.env.reference_min,
        c.env.reference_max,
        c.train.max_episodes,
        c.seed,
        ctx.out.display()
    ));
    // fig. 5.4-like: training curve
    let ep: Vec<f64> = run.log.iter().map(|r| r.episode as f64).collect();
    let mut p = Panel::new("Training on tf21_sys", "episode", "episode reward");
    p.series.push(Series::new(
        "episode reward",
        ep.clone(),
        run.log.iter().map(|r| r.reward).collect(),
    ));
    p.series.push(Series::new(
        format!("average over {} episodes", c.train.window),
        ep,
        run.log.iter().map(|r| r.average_reward).collect(),
    ));
    p.legend = plot::Legend::LowerRight;
    s.figures.push(ctx.figure(
        "rl_training_curve",
        &Figure::single(p),
        "Training curve: reward per episode and its running average (the thesis' Episode Manager view).",
    )?);
    // responses during training at a middle reference
    let r_mid = 0.5 * (c.env.reference_min + c.env.reference_max);
    let mut p = Panel::new(
        format!("Responses of the policy during training, reference {r_mid} MPa"),
        "time (s)",
        "pressure (MPa)",
    );
    for (i, (e, pol)) in run.snapshots.iter().enumerate() {
        let tr = policy_rollout(&c.plant, pol, &c.env, r_mid)?;
        let label = format!("after episode {e}{}", if tr.terminated { " (terminated)" } else { "" });
        p.series
            .push(Series::new(label, tr.t.clone(), tr.y[0].clone()).color(i));
    }
    p.series.push(
        Series::new("reference", vec![0.0, c.env.final_time], vec![r_mid, r_mid])
            .dashed()
            .color(plot::GREY),
    );
    p.legend = plot::Legend::LowerRight;
    s.figures.push(ctx.figure(
        "fig5_4_5_rl_during_training",
        &Figure::single(p),
        "Figs. 5.4/5.5: how the agent's response changes as it learns (first episode, half way, end).",
    )?);
    // final policy: three references, pressure and voltage
    let refs = [c.env.reference_min, r_mid, c.env.reference_max];
    let mut p1 = Panel::new("Final policy: pressure", "time (s)", "pressure (MPa)");
    let mut p2 = Panel::new("Final policy: voltage", "time (s)", "voltage (V)");
    for (i, &r) in refs.iter().enumerate() {
        let tr = policy_rollout(&c.plant, &run.policy, &c.env, r)?;
        let t = tr.t.clone();
        p1.series
            .push(Series::new(format!("r = {r} MPa"), t.clone(), tr.y[0].clone()).color(i));
        p1.series.push(
            Series::new("", vec![0.0, c.env.final_time], vec![r, r])
                .dashed()
                .color(plot::GREY),
        );
        p2.series
            .push(Series::new(format!("r = {r} MPa"), t, tr.u[0].clone()).color(i));
    }
    p1.legend = plot::Legend::LowerRight;
    p2.legend = plot::Legend::UpperRight;
    // the tracking errors are small against the references' spread: the first fifth of the run, enlarged
    let p3 = p1.zoomed(
        "Final policy: pressure, first fifth of the run",
        0.0,
        0.2 * c.env.final_time,
    );
    s.figures.push(ctx.figure(
        "fig5_6_rl_final",
        &Figure::stacked(
            "The trained agent with the complete reward function (fig. 5.6)",
            vec![p1, p3, p2],
        ),
        "Fig. 5.6: the final policy at three references (dashed), pressure (top; middle: its first fifth enlarged, \
         where the rise and overshoot show) and voltage (bottom).",
    )?);
    // tables
    let mut tl = Table::new(
        "rl_training",
        "Training log (one row per episode)",
        &[
            "episode",
            "steps",
            "reward",
            "average reward",
            "terminated",
            "critic loss",
        ],
    );
    for r in &run.log {
        tl.row(vec![
            Cell::Num(r.episode as f64),
            Cell::Num(r.steps as f64),
            Cell::Num(r.reward),
            Cell::Num(r.average_reward),
            if r.terminated { "yes" } else { "no" }.into(),
            Cell::Num(r.critic_loss),
        ]);
    }
    let nref = ctx.cfg.rl.references;
    let ms =
        ThesisEvaluator::new(study_plant(&c.plant)?.build()?, c.env.clone(), nref, EVAL_SEED)?.metrics(&run.policy)?;
    let sum = summarize(&ms);
    let mut te = Table::new(
        "rl_evaluation",
        &format!("The final policy on {nref} random references (seed {EVAL_SEED}, as cefas evaluate)"),
        &[
            "reference (MPa)",
            "steady-state error (%)",
            "IAE (MPa s)",
            "overshoot (%)",
            "settling time (s)",
            "terminated",
        ],
    );
    for m in &ms {
        te.row(vec![
            Cell::Num(m.reference),
            Cell::Num(m.steady_state_error_pct),
            Cell::Num(m.iae),
            Cell::Num(m.overshoot_pct),
            m.settling_time.into(),
            if m.terminated { "yes" } else { "no" }.into(),
        ]);
    }
    s.tables.push(te);
    s.tables.push(tl);
    s.notes.push(format!(
        "{} episodes in {:.1} s; final 20-episode average reward {:.1}; on the {nref} references: {} terminations, \
         mean steady-state error {:.2} %, policy checksum {:016x}.",
        run.log.len(),
        run.seconds,
        run.log.last().map_or(f64::NAN, |r| r.average_reward),
        sum.terminations,
        sum.mean_steady_state_error_pct,
        run.policy.checksum()
    ));
    s.notes.push(
        "The thesis' figs. 5.4-5.6 show three reward functions in turn (without the rate term, with it, with the \
         integral term). cefas trains once with the complete eq. 4.1 and shows the response as training goes \
         on instead; the thesis' stop value (average reward 8000) is not reachable with these coefficients, so the \
         run stops after the episode count."
            .into(),
    );
    if ctx.quick {
        s.notes.push(format!(
            "Quick run: {} episodes only, so the policy is not trained yet; the full run trains {} episodes.",
            run.log.len(),
            RlCfg::default().episodes
        ));
    }
    Ok(Outcome::Done(s))
}

// -------------------------------------------------------------------------------------------------------------
// Comparison
// -------------------------------------------------------------------------------------------------------------

/// Controller comparison per plant: PID, LQG and the report's RL policy side by side, computed by
/// [`evaluate_controllers`] exactly as `cefas evaluate --policy DIR/rl --plant P` computes it, and `cefas
/// compare`'s table (thesis' and tuned PID on every plant, the nonlinear line included).
pub fn sec_comparison(ctx: &Ctx) -> Result<Outcome> {
    let run = rl_run(ctx)?;
    let mut s = Section::default();
    let nref = ctx.cfg.rl.references;
    let algo = match run.config.agent.algorithm {
        cefas_rl::Algorithm::Ddpg => "ddpg",
        cefas_rl::Algorithm::Td3 => "td3",
    };
    let policy = PolicyUnderTest {
        name: algo.into(),
        policy: run.policy.clone(),
        env: run.config.env.clone(),
        note: format!(
            "policy {:016x} trained on {} in this report",
            run.policy.checksum(),
            run.config.plant
        ),
    };
    s.text.push(format!(
        "Every controller runs in the one closed loop of cefas-control, exactly as cefas evaluate --policy {}/rl \
         --plant P runs it: the plant's sample time and voltage limits, the pressure (MPa) measured each sample, a \
         run stopped when the pressure leaves the termination band, each run as long as the plant's time scale \
         (tf71: 1000 s; the others 200 s). {nref} references from the plant's range (seed {EVAL_SEED}). PID: \
         cefas' pidtune PIDF (60° phase margin). LQG: cefas-control's tracking LQG (LQI + Kalman, per-plant \
         weights). RL: the policy of the previous section, trained on {} only, run on every plant.",
        ctx.out.display(),
        run.config.plant
    ));
    let mut tab = Table::new(
        "comparison",
        "PID, LQG and RL per plant on the same references: terminations, steady-state error (% of r, last 10 % of \
         the horizon), IAE, overshoot, references settled (2 %)",
        &[
            "plant",
            "controller",
            "horizon (s)",
            "references",
            "terminations",
            "mean steady-state error (%)",
            "max steady-state error (%)",
            "mean IAE (MPa s)",
            "mean overshoot (%)",
            "settled",
            "design",
        ],
    );
    let mut panels = Vec::new();
    for plant in STUDY_PLANTS.iter().filter(|p| **p != "line") {
        ctx.progress(&format!("comparison: {plant}"));
        let ev = evaluate_controllers(plant, nref, EVAL_SEED, Some(&policy))?;
        let mut p = Panel::new(
            format!("{plant}: reference {} MPa", ev.middle_reference),
            "time (s)",
            "pressure (MPa)",
        );
        for (i, c) in ev.controllers.iter().enumerate() {
            let sm = &c.summary;
            tab.row(vec![
                (*plant).into(),
                c.label.clone().into(),
                Cell::Num(ev.horizon_s),
                Cell::Num(sm.n as f64),
                Cell::Num(sm.terminations as f64),
                Cell::Num(sm.mean_steady_state_error_pct),
                Cell::Num(sm.max_steady_state_error_pct),
                Cell::Num(sm.mean_iae),
                Cell::Num(sm.mean_overshoot_pct),
                Cell::Num(sm.settled as f64),
                c.note.clone().into(),
            ]);
            let tr = &c.trajectory;
            let y: Vec<f64> = tr.y[0].iter().map(|v| v.clamp(-60.0, 160.0)).collect();
            let label = format!("{}{}", c.label, if tr.terminated { " (terminated)" } else { "" });
            p.series.push(Series::new(label, tr.t.clone(), y).color(i));
        }
        for m in &ev.missing {
            tab.row(vec![
                (*plant).into(),
                m.split(':').next().unwrap_or_default().to_uppercase().into(),
                Cell::Num(ev.horizon_s),
                Cell::Num(0.0),
                Cell::Empty,
                Cell::Empty,
                Cell::Empty,
                Cell::Empty,
                Cell::Empty,
                Cell::Empty,
                format!("not run: {m}").into(),
            ]);
        }
        p.series.push(
            Series::new(
                "reference",
                vec![0.0, ev.horizon_s],
                vec![ev.middle_reference, ev.middle_reference],
            )
            .dashed()
            .color(plot::GREY),
        );
        p.legend = plot::Legend::LowerRight;
        panels.push(p);
    }
    s.figures.push(ctx.figure(
        "comparison_steps",
        &Figure::stacked("PID, LQG and RL on each identified model", panels),
        "The controllers side by side at the middle reference, one panel per plant (curves clipped to the \
         termination band).",
    )?);
    s.tables.push(tab);
    // cefas compare's table: the thesis' gains and the tuned PID on every plant, nonlinear line included
    ctx.progress("comparison: PID table of cefas compare");
    let lp = &ctx.cfg.line_pid;
    let rows = table_5_2::rows(lp.pressure, lp.step_percent, lp.ts)?;
    s.tables.push(table_5_2::table(&rows));
    s.notes.push(
        "LQG and RL on the nonlinear line are compared by cefas evaluate --plant line (its LQG is designed on the \
         line's reduced linearization about 50 MPa); the report keeps to the identified models here."
            .into(),
    );
    if ctx.quick {
        s.notes
            .push("Quick run: the RL policy has trained only a few episodes.".into());
    }
    Ok(Outcome::Done(s))
}
