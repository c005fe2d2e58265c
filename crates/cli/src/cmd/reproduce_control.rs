//! Sections of `cefas reproduce` for the closed loops that need more than `cefas-lti`: the PID on the nonlinear
//! line (fig. 4.4, table 5.2's first row), the DDPG agent (figs. 5.4-5.6) and the controller comparison per
//! plant (PID, LQG and RL in the same sampled loop).

use std::time::Instant;

use anyhow::{Context, Result};
use cefas_control::lqg::lqg_tracking;
use cefas_control::{Controller, PidGains, PidType, TuneOptions};
use cefas_lti::{convert::tf2ss, discretize::c2d_zoh, linalg, Mat, Ss, Tf};
use cefas_plant::linearize::trim;
use cefas_plant::{line::Line, params::PlantParams};
use cefas_rl::evaluate::{metrics, references, rollout, summarize, Metrics, Trajectory};
use cefas_rl::{EnvParams, Policy, ThesisEnv, Trainer};
use rand::SeedableRng;
use serde::Deserialize;

use super::compare;
use super::evaluate::{linear_model, rollout_controller, tuned_pid, PolicyController};
use super::reproduce::{check_count, check_pos, range_err, Ctx};
use super::train::{build_plant, evaluate_policy, plant_defaults, thesis_tf, TrainConfig, EVAL_SEED};
use crate::plot::{self, Figure, Panel, Series};
use crate::report::{Cell, Outcome, Section, Table};

/// Scenario of the PID on the nonlinear line (`[line_pid]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinePidCfg {
    /// Trim mean roll pressure (MPa).
    pub pressure: f64,
    /// Reference step in percent of the trim pressure.
    pub step_percent: f64,
    /// Controller sample time (s).
    pub ts: f64,
    /// Simulated time (s).
    pub t_final: f64,
}

impl Default for LinePidCfg {
    fn default() -> Self {
        LinePidCfg {
            pressure: 50.0,
            step_percent: 10.0,
            ts: 1e-3,
            t_final: 3.0,
        }
    }
}

/// Scenario of the RL sections (`[rl]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RlCfg {
    /// Training episodes on tf21_sys (default: `cefas train`'s, 40; the quick run caps it at 3).
    pub episodes: usize,
    /// Seed of the training run (default: `cefas train`'s, 1).
    pub seed: u64,
    /// Random references of the evaluation and the comparison (seed 2024, as `cefas evaluate`).
    pub references: usize,
}

impl Default for RlCfg {
    fn default() -> Self {
        RlCfg {
            episodes: plant_defaults("tf21_sys").train.max_episodes,
            seed: TrainConfig::default().seed,
            references: 20,
        }
    }
}

impl RlCfg {
    /// Range checks; errors name the key.
    pub fn validate(&self) -> Result<()> {
        check_count("rl.episodes", self.episodes, 1, 5000)?;
        check_count("rl.references", self.references, 1, 1000)?;
        Ok(())
    }
}

impl LinePidCfg {
    /// Range checks; errors name the key.
    pub fn validate(&self) -> Result<()> {
        check_pos("line_pid.pressure", self.pressure)?;
        // the trim pressure must be one the line can hold (its operating envelope)
        let line = Line::new(&PlantParams::default()).map_err(|e| anyhow::anyhow!("line: {e}"))?;
        if let Err(e) = trim(&line, self.pressure) {
            return Err(range_err("line_pid.pressure", e));
        }
        check_pos("line_pid.ts", self.ts)?;
        check_pos("line_pid.t_final", self.t_final)?;
        if self.ts > self.t_final / 10.0 {
            return Err(range_err(
                "line_pid.ts",
                format!("must be at most t_final/10 = {}, got {}", self.t_final / 10.0, self.ts),
            ));
        }
        let s = self.step_percent;
        if !(s.is_finite() && s != 0.0 && s.abs() <= 50.0) {
            return Err(range_err(
                "line_pid.step_percent",
                format!("must be nonzero within ±50, got {s}"),
            ));
        }
        Ok(())
    }
}

// -------------------------------------------------------------------------------------------------------------
// Fig. 4.4: the thesis' PID on the nonlinear line
// -------------------------------------------------------------------------------------------------------------

/// Fig. 4.4 and the first row of table 5.2: PID on the nonlinear line (actuator + rolls), thesis' gains and
/// cefas' `pidtune` PIDF, in the sampled loop of `cefas compare`.
pub fn line_pid(ctx: &Ctx) -> Result<(Vec<crate::report::FigureRef>, Table, Vec<String>)> {
    let c = &ctx.cfg.line_pid;
    let line = Line::new(&PlantParams::default()).map_err(|e| anyhow::anyhow!("line: {e}"))?;
    let tr = trim(&line, c.pressure).map_err(|e| anyhow::anyhow!("trim at {} MPa: {e}", c.pressure))?;
    let lin = cefas_plant::linearize::linearize(&line, &tr).map_err(|e| anyhow::anyhow!("linearize: {e}"))?;
    let lin_tf = cefas_lti::convert::ss2tf(&lin)?;
    let (_, kp, ki, kd, n) = compare::THESIS_GAINS[0];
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
        let res = compare::line_step_sim(&line_at, &tr.state, c.pressure, step, c.ts, c.t_final, g);
        let (rise, settle, os, stable) = match &res {
            Ok(r) => {
                let si = cefas_control::metrics::step_info(&r.t, &r.y[0], c.pressure, c.pressure + step)?;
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
            th("0.03"),
            Cell::Num(rise),
            th("0.52"),
            Cell::Num(settle),
            th("14.7"),
            Cell::Num(os),
            th("Stable"),
            if stable { "Stable" } else { "Unstable" }.into(),
        ]);
        if let Ok(r) = res {
            series.push(Series::new(format!("y, {who}"), r.t.clone(), r.y[0].clone()).color(i));
        }
    }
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
    let env = ThesisEnv::new(build_plant(&config.plant)?, config.env.clone())?;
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

fn traj_t(tr: &Trajectory) -> Vec<f64> {
    (0..tr.y.len()).map(|k| k as f64 * tr.sample_time).collect()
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
    let mut env = ThesisEnv::new(build_plant(&c.plant)?, c.env.clone())?;
    let mut p = Panel::new(
        format!("Responses of the policy during training, reference {r_mid} MPa"),
        "time (s)",
        "pressure (MPa)",
    );
    for (i, (e, pol)) in run.snapshots.iter().enumerate() {
        let tr = rollout(&mut env, pol, r_mid)?;
        let label = format!("after episode {e}{}", if tr.terminated { " (terminated)" } else { "" });
        p.series.push(Series::new(label, traj_t(&tr), tr.y.clone()).color(i));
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
        let tr = rollout(&mut env, &run.policy, r)?;
        let t = traj_t(&tr);
        p1.series
            .push(Series::new(format!("r = {r} MPa"), t.clone(), tr.y.clone()).color(i));
        p1.series.push(
            Series::new("", vec![0.0, c.env.final_time], vec![r, r])
                .dashed()
                .color(plot::GREY),
        );
        p2.series
            .push(Series::new(format!("r = {r} MPa"), t[..tr.u.len()].to_vec(), tr.u.clone()).color(i));
    }
    p1.legend = plot::Legend::LowerRight;
    p2.legend = plot::Legend::UpperRight;
    s.figures.push(ctx.figure(
        "fig5_6_rl_final",
        &Figure::stacked(
            "The trained agent with the complete reward function (fig. 5.6)",
            vec![p1, p2],
        ),
        "Fig. 5.6: the final policy at three references (dashed), pressure (top) and voltage (bottom).",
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
    let (ms, sum) = evaluate_policy(&c.plant, &c.env, &run.policy, nref, EVAL_SEED)?;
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

/// A discrete LTI controller with inputs `[r; y]` and output `u` (the tracking LQG).
pub struct SsController {
    a: Mat,
    b: Mat,
    c: Mat,
    d: Mat,
    x: Vec<f64>,
    ts: f64,
    name: String,
}

impl SsController {
    /// From a discrete model with two inputs `[r, y]` and one output.
    pub fn new(sys: &Ss, name: &str) -> Result<Self> {
        let ts = sys.ts().context("the controller must be discrete")?;
        anyhow::ensure!(
            sys.n_inputs() == 2 && sys.n_outputs() == 1,
            "controller must map [r; y] to u"
        );
        Ok(SsController {
            a: sys.a().clone(),
            b: sys.b().clone(),
            c: sys.c().clone(),
            d: sys.d().clone(),
            x: vec![0.0; sys.n_states()],
            ts,
            name: name.into(),
        })
    }
}

impl Controller for SsController {
    fn n_measurements(&self) -> usize {
        1
    }
    fn n_controls(&self) -> usize {
        1
    }
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {
        self.x.iter_mut().for_each(|v| *v = 0.0);
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        let w = [r[0], y[0]];
        let n = self.x.len();
        let mut out = 0.0;
        for j in 0..n {
            out += self.c[(0, j)] * self.x[j];
        }
        for (k, wk) in w.iter().enumerate() {
            out += self.d[(0, k)] * wk;
        }
        let mut xn = vec![0.0; n];
        for i in 0..n {
            let mut v = 0.0;
            for j in 0..n {
                v += self.a[(i, j)] * self.x[j];
            }
            for (k, wk) in w.iter().enumerate() {
                v += self.b[(i, k)] * wk;
            }
            xn[i] = v;
        }
        self.x = xn;
        u[0] = out;
    }
    fn name(&self) -> String {
        self.name.clone()
    }
}

/// The MPa model of an identified plant and its environment (`cefas train`'s defaults for the plant).
fn plant_mpa(name: &str) -> Result<(Tf, EnvParams)> {
    anyhow::ensure!(thesis_tf(name).is_some(), "no such model");
    let env = plant_defaults(name).env;
    Ok((linear_model(name, &env)?.0, env))
}

/// Discrete PIDF from `pidtune` (60° phase margin) on the MPa model, clamping anti-windup (`cefas evaluate`'s).
pub fn pid_controller(g: &Tf, env: &EnvParams) -> Result<(cefas_control::DiscretePid, String)> {
    let (pid, k) = tuned_pid(g, env)?;
    Ok((
        pid,
        format!(
            "pidtune PIDF: Kp {:.3e}, Ki {:.3e}, Kd {:.3e}, Tf {:.3e}",
            k.kp, k.ki, k.kd, k.tf
        ),
    ))
}

/// Weights `(q_y, q_i, q_n, r_n)` of the comparison's tracking LQG: output 1/(10 MPa)² (Bryson's rule), integral
/// of the error 1e-4 /(MPa·s)², input 1/u_max² (set from the plant's range); Kalman filter with input noise 1 V²
/// and measurement noise 0.01 MPa².
pub const LQG_WEIGHTS: (f64, f64, f64, f64) = (0.01, 1e-4, 1.0, 0.01);

/// Discrete tracking LQG (integral action, cefas-control `lqg_tracking`) on the zoh model at the env's Ts.
pub fn lqg_controller(g: &Tf, env: &EnvParams) -> Result<(SsController, String)> {
    let (qy, qi, qn, rn) = LQG_WEIGHTS;
    let sys = c2d_zoh(&tf2ss(g)?, env.sample_time)?;
    let n = sys.n_states();
    let c = sys.c().clone();
    let mut q = Mat::zeros(n + 1, n + 1);
    for i in 0..n {
        for j in 0..n {
            q[(i, j)] = qy * c[(0, i)] * c[(0, j)];
        }
    }
    q[(n, n)] = qi;
    let umax = env.u_max.abs().max(env.u_min.abs());
    let r = linalg::diag(&[1.0 / (umax * umax)]);
    let d = lqg_tracking(&sys, &q, &r, Some(sys.b()), &linalg::diag(&[qn]), &linalg::diag(&[rn]))?;
    let worst = d
        .closed_loop()?
        .poles()?
        .iter()
        .map(|p| p.norm())
        .fold(0.0f64, f64::max);
    Ok((
        SsController::new(&d.controller, "tracking LQG")?,
        format!("discrete LQI + Kalman, largest closed-loop |z| = {worst:.6}"),
    ))
}

/// Metrics of one controller on one plant over the references.
pub struct CompareResult {
    /// Plant.
    pub plant: String,
    /// Controller.
    pub controller: String,
    /// Design note (or why it is missing).
    pub note: String,
    /// Per-reference metrics (empty: not run).
    pub metrics: Vec<Metrics>,
    /// Trajectory at the middle reference, for the figure.
    pub trajectory: Option<Trajectory>,
}

/// Runs PID, LQG and (on tf21_sys) the RL policy on `plant` in `cefas evaluate`'s sampled loop.
pub fn compare_plant(plant: &str, refs: &[f64], policy: Option<&Policy>) -> Result<Vec<CompareResult>> {
    let (g, env) = plant_mpa(plant)?;
    let r_mid = 0.5 * (env.reference_min + env.reference_max);
    let mut out = Vec::new();
    let mut ctrls: Vec<(String, Result<(Box<dyn Controller>, String)>)> = vec![
        (
            "PID".into(),
            pid_controller(&g, &env).map(|(c, n)| (Box::new(c) as Box<dyn Controller>, n)),
        ),
        (
            "LQG".into(),
            lqg_controller(&g, &env).map(|(c, n)| (Box::new(c) as Box<dyn Controller>, n)),
        ),
    ];
    match policy {
        Some(p) => ctrls.push((
            "RL (DDPG)".into(),
            PolicyController::new(p.clone(), env.clone()).map(|c| {
                (
                    Box::new(c) as Box<dyn Controller>,
                    format!("policy {:016x}", p.checksum()),
                )
            }),
        )),
        None => ctrls.push((
            "RL (DDPG)".into(),
            Err(anyhow::anyhow!(
                "not trained on {plant} in this report (cefas train --plant {plant})"
            )),
        )),
    }
    for (name, c) in ctrls {
        match c {
            Ok((mut ctrl, note)) => {
                let mut pl = build_plant(plant)?;
                let mut ms = Vec::with_capacity(refs.len());
                for &r in refs {
                    ms.push(metrics(&rollout_controller(&mut pl, ctrl.as_mut(), &env, r)?));
                }
                let tr = rollout_controller(&mut pl, ctrl.as_mut(), &env, r_mid)?;
                out.push(CompareResult {
                    plant: plant.into(),
                    controller: name,
                    note,
                    metrics: ms,
                    trajectory: Some(tr),
                });
            }
            Err(e) => out.push(CompareResult {
                plant: plant.into(),
                controller: name,
                // the first clause: pidtune explains a failure at length
                note: format!("{e:#}").split(';').next().unwrap_or_default().to_string(),
                metrics: vec![],
                trajectory: None,
            }),
        }
    }
    Ok(out)
}

/// Controller comparison per plant: PID, LQG and RL side by side in one sampled loop, and `cefas compare`'s
/// table (thesis' and tuned PID on every plant, the nonlinear line included).
pub fn sec_comparison(ctx: &Ctx) -> Result<Outcome> {
    let run = rl_run(ctx)?;
    let mut s = Section::default();
    let nref = ctx.cfg.rl.references;
    s.text.push(format!(
        "Every controller runs in the same sampled loop (that of cefas evaluate): Ts = 0.1 s, the pressure (MPa) \
         measured each sample, the voltage clipped to the plant's range, 200 s per reference, a run stopped when \
         the pressure leaves −50..150 MPa. {nref} references from U(20, 80) MPa (seed {EVAL_SEED}). PID: cefas' \
         pidtune PIDF (60° phase margin). LQG: discrete tracking LQG with integral action (Bryson weights). RL: \
         the policy of the previous section (trained on tf21_sys only)."
    ));
    let env0 = plant_defaults("tf21_sys").env;
    let refs = references(&env0, nref, &mut rand_chacha::ChaCha8Rng::seed_from_u64(EVAL_SEED));
    let mut tab = Table::new(
        "comparison",
        "PID, LQG and RL per plant on the same references: terminations, steady-state error (% of r, last 20 s), \
         IAE, overshoot, references settled (2 %)",
        &[
            "plant",
            "controller",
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
    for plant in ["tf21_sys", "tf71", "tf051"] {
        ctx.progress(&format!("comparison: {plant}"));
        let pol = (plant == "tf21_sys").then_some(&run.policy);
        let res = compare_plant(plant, &refs, pol)?;
        let (_, env) = plant_mpa(plant)?;
        let r_mid = 0.5 * (env.reference_min + env.reference_max);
        let mut p = Panel::new(format!("{plant}: reference {r_mid} MPa"), "time (s)", "pressure (MPa)");
        for (i, r) in res.iter().enumerate() {
            if r.metrics.is_empty() {
                tab.row(vec![
                    r.plant.clone().into(),
                    r.controller.clone().into(),
                    Cell::Num(0.0),
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                    Cell::Empty,
                    format!("not run: {}", r.note).into(),
                ]);
                continue;
            }
            let sm = summarize(&r.metrics);
            tab.row(vec![
                r.plant.clone().into(),
                r.controller.clone().into(),
                Cell::Num(sm.n as f64),
                Cell::Num(sm.terminations as f64),
                Cell::Num(sm.mean_steady_state_error_pct),
                Cell::Num(sm.max_steady_state_error_pct),
                Cell::Num(sm.mean_iae),
                Cell::Num(sm.mean_overshoot_pct),
                Cell::Num(sm.settled as f64),
                r.note.clone().into(),
            ]);
            if let Some(tr) = &r.trajectory {
                let y: Vec<f64> = tr.y.iter().map(|v| v.clamp(-60.0, 160.0)).collect();
                let label = format!("{}{}", r.controller, if tr.terminated { " (terminated)" } else { "" });
                p.series.push(Series::new(label, traj_t(tr), y).color(i));
            }
        }
        p.series.push(
            Series::new("reference", vec![0.0, env.final_time], vec![r_mid, r_mid])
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
    let rows = compare::rows(lp.pressure, lp.step_percent, lp.ts)?;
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
            r.plant.into(),
            r.controller.into(),
            Cell::Num(kp),
            Cell::Num(ki),
            Cell::Num(kd),
            Cell::Num(n),
            Cell::Num(r.rise),
            Cell::Num(r.settling),
            Cell::Num(r.overshoot),
            Cell::Num(r.phase_margin),
            if r.stable { "Stable" } else { "Unstable" }.into(),
            r.note.into(),
        ]);
    }
    s.tables.push(tc);
    s.notes.push(
        "LQG and RL on the nonlinear line are not compared: LQG needs a linear model (the line's linearization \
         is an integrator times a lightly damped mode), and the agent is trained on tf21_sys only."
            .into(),
    );
    if ctx.quick {
        s.notes
            .push("Quick run: the RL policy has trained only a few episodes.".into());
    }
    Ok(Outcome::Done(s))
}
