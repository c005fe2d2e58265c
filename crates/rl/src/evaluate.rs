//! Deterministic evaluation: the trained actor as a stand-alone policy, rollouts without noise, and the metrics
//! reported beside PID and LQG.
//!
//! Metrics of one rollout at reference $r$ with pressure $y_k$ at $t_k = k T_s$:
//! - IAE $= \sum_k |r - y_k| T_s$ (MPa·s);
//! - overshoot $= \max(0, \max_k y_k - r) / |r| \cdot 100$ %;
//! - settling time: the first time after which $|r - y|$ stays within 2 % of $|r|$ (MATLAB's `stepinfo`
//!   `SettlingTimeThreshold`), `None` when the rollout ends outside the band;
//! - steady-state error: the mean of $|r - y_k|$ over the last 10 % of the horizon, also in % of $|r|$;
//! - terminated: the pressure left the environment's bounds (the rollout stops there).

use cefas_lti::Plant;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::ddpg::Agent;
use crate::env::{EnvParams, ThesisEnv};
use crate::error::{Result, RlError};
use crate::mlp::{checksum, Activation, Mlp};

/// A trained actor: its structure and weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Policy {
    /// Layer widths, input first.
    pub sizes: Vec<usize>,
    /// One activation per layer.
    pub activations: Vec<Activation>,
    /// Flat parameters (see [`crate::mlp`]).
    pub params: Vec<f64>,
}

impl Policy {
    /// The agent's online actor.
    pub fn from_agent(agent: &Agent) -> Self {
        let net = agent.actor_net();
        let mut sizes = vec![net.n_in()];
        sizes.extend(net.layers().iter().map(|l| l.n_out));
        let p = agent.params();
        let mut activations = vec![p.actor_activation; p.actor_hidden.len()];
        activations.push(p.actor_output);
        Policy {
            sizes,
            activations,
            params: agent.actor.params.clone(),
        }
    }
    /// Checks structure and weights.
    pub fn validate(&self) -> Result<()> {
        if self.sizes.len() < 2 || self.activations.len() + 1 != self.sizes.len() || self.sizes.contains(&0) {
            return Err(RlError::invalid(
                "Policy.sizes",
                format!("{:?}", self.sizes),
                "needs positive widths, one activation per layer",
            ));
        }
        let n: usize = self.sizes.windows(2).map(|w| w[1] * (w[0] + 1)).sum();
        if self.params.len() != n {
            return Err(RlError::dim("Policy.params", n, self.params.len()));
        }
        if let Some(v) = self.params.iter().find(|v| !v.is_finite()) {
            return Err(RlError::NonFinite {
                what: "Policy.params".into(),
                value: *v,
            });
        }
        Ok(())
    }
    /// Checksum of the weights (64-bit FNV-1a of their bits).
    pub fn checksum(&self) -> u64 {
        checksum(&[&self.params])
    }
    /// The network, ready to evaluate one observation at a time.
    pub fn network(&self) -> Result<Mlp> {
        self.validate()?;
        Ok(Mlp::new(&self.sizes, &self.activations, 0, 1))
    }
}

/// A policy run as a sampled controller: it keeps the integrated error and builds the thesis observation from the
/// reference and the measured pressure exactly as [`ThesisEnv`] does, then maps the action to a voltage.
#[derive(Debug, Clone)]
pub struct PolicyRuntime {
    policy: Policy,
    net: Mlp,
    env: EnvParams,
    int_e: f64,
    first: bool,
    obs: [f64; 3],
}

impl PolicyRuntime {
    /// A runtime for `policy` under the environment parameters it was trained with.
    pub fn new(policy: Policy, env: EnvParams) -> Result<Self> {
        env.validate()?;
        let net = policy.network()?;
        if net.n_in() != 3 || net.n_out() != 1 {
            return Err(RlError::dim("policy inputs", 3, net.n_in()));
        }
        Ok(PolicyRuntime {
            policy,
            net,
            env,
            int_e: 0.0,
            first: true,
            obs: [0.0; 3],
        })
    }
    /// Clears the integrated error.
    pub fn reset(&mut self) {
        self.int_e = 0.0;
        self.first = true;
    }
    /// Environment parameters.
    pub fn env_params(&self) -> &EnvParams {
        &self.env
    }
    /// The voltage for reference `r` and measured pressure `y` (both MPa) at the next sample.
    pub fn voltage(&mut self, r: f64, y: f64) -> f64 {
        let e = r - y;
        if !self.first {
            self.int_e += e * self.env.sample_time;
        }
        self.first = false;
        let s = self.env.obs_scale;
        self.obs = [s[0] * self.int_e, s[1] * e, s[2] * y];
        let a = self.net.forward(&self.policy.params, &self.obs, 1)[0];
        (self.env.action_scale * a).clamp(self.env.u_min, self.env.u_max)
    }
}

/// A closed-loop trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Sample time (s).
    pub sample_time: f64,
    /// Reference (MPa).
    pub reference: f64,
    /// Pressure at each sample, from t = 0.
    pub y: Vec<f64>,
    /// Voltage applied over each sample.
    pub u: Vec<f64>,
    /// The pressure left its bounds.
    pub terminated: bool,
    /// Samples of the full horizon (`y.len() - 1` unless terminated).
    pub horizon: usize,
}

/// Metrics of one rollout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Reference (MPa).
    pub reference: f64,
    /// Integral of |e| (MPa·s).
    pub iae: f64,
    /// Overshoot (% of the reference).
    pub overshoot_pct: f64,
    /// Time to enter the 2 % band for good (s), `None` if not settled.
    pub settling_time: Option<f64>,
    /// Mean |e| over the last 10 % of the horizon (MPa).
    pub steady_state_error: f64,
    /// The same in % of the reference.
    pub steady_state_error_pct: f64,
    /// Terminated.
    pub terminated: bool,
}

/// Metrics of a trajectory (2 % settling band).
pub fn metrics(tr: &Trajectory) -> Metrics {
    let r = tr.reference;
    let ts = tr.sample_time;
    let iae: f64 = tr.y.iter().skip(1).map(|y| (r - y).abs() * ts).sum();
    let ymax = tr.y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let overshoot_pct = ((ymax - r).max(0.0)) / r.abs() * 100.0;
    let band = 0.02 * r.abs();
    let n = tr.y.len();
    let settling_time = if tr.terminated || n == 0 || (r - tr.y[n - 1]).abs() > band {
        None
    } else {
        let last_out = tr.y.iter().rposition(|y| (r - y).abs() > band);
        Some(match last_out {
            None => 0.0,
            Some(k) => (k + 1) as f64 * ts,
        })
    };
    let (sse, sse_pct) = if tr.terminated {
        (f64::INFINITY, f64::INFINITY)
    } else {
        let m = (tr.horizon / 10).max(1).min(n);
        let e = tr.y[n - m..].iter().map(|y| (r - y).abs()).sum::<f64>() / m as f64;
        (e, e / r.abs() * 100.0)
    };
    Metrics {
        reference: r,
        iae,
        overshoot_pct,
        settling_time,
        steady_state_error: sse,
        steady_state_error_pct: sse_pct,
        terminated: tr.terminated,
    }
}

/// A noiseless rollout of `policy` on the environment at `reference`, for the full horizon or until termination.
pub fn rollout<P: Plant>(env: &mut ThesisEnv<P>, policy: &Policy, reference: f64) -> Result<Trajectory> {
    use crate::env::Env;
    let mut net = policy.network()?;
    let mut obs = [0.0; 3];
    env.reset_to(reference, &mut obs)?;
    let horizon = env.max_steps();
    let mut y = Vec::with_capacity(horizon + 1);
    let mut u = Vec::with_capacity(horizon);
    y.push(env.pressure());
    let mut terminated = false;
    for _ in 0..horizon {
        let a = net.forward(&policy.params, &obs, 1)[0];
        let st = env.step(&[a], &mut obs)?;
        u.push(env.voltage());
        y.push(env.pressure());
        if st.terminated {
            terminated = true;
            break;
        }
    }
    Ok(Trajectory {
        sample_time: env.params().sample_time,
        reference,
        y,
        u,
        terminated,
        horizon,
    })
}

/// `n` references drawn uniformly from the environment's range (the evaluation set of the acceptance check).
pub fn references<R: Rng + ?Sized>(params: &EnvParams, n: usize, rng: &mut R) -> Vec<f64> {
    (0..n)
        .map(|_| rng.random_range(params.reference_min..params.reference_max))
        .collect()
}

/// Summary over several rollouts. In JSON, non-finite figures are the strings `"inf"`, `"-inf"` and `"nan"` (so
/// a checkpoint holding a summary round-trips exactly).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Rollouts.
    pub n: usize,
    /// Rollouts that terminated.
    pub terminations: usize,
    /// Mean steady-state error in % of the reference (over all rollouts; infinite if any terminated).
    #[serde(with = "nonfinite")]
    pub mean_steady_state_error_pct: f64,
    /// Largest steady-state error in %.
    #[serde(with = "nonfinite")]
    pub max_steady_state_error_pct: f64,
    /// Mean IAE.
    #[serde(with = "nonfinite")]
    pub mean_iae: f64,
    /// Mean overshoot (%).
    #[serde(with = "nonfinite")]
    pub mean_overshoot_pct: f64,
    /// Mean settling time over the settled rollouts (s), NaN if none settled.
    #[serde(with = "nonfinite")]
    pub mean_settling_time: f64,
    /// Rollouts that settled.
    pub settled: usize,
}

/// Aggregates metrics.
pub fn summarize(ms: &[Metrics]) -> Summary {
    let n = ms.len().max(1) as f64;
    let settled: Vec<f64> = ms.iter().filter_map(|m| m.settling_time).collect();
    Summary {
        n: ms.len(),
        terminations: ms.iter().filter(|m| m.terminated).count(),
        mean_steady_state_error_pct: ms.iter().map(|m| m.steady_state_error_pct).sum::<f64>() / n,
        max_steady_state_error_pct: ms.iter().map(|m| m.steady_state_error_pct).fold(0.0, f64::max),
        mean_iae: ms.iter().map(|m| m.iae).sum::<f64>() / n,
        mean_overshoot_pct: ms.iter().map(|m| m.overshoot_pct).sum::<f64>() / n,
        mean_settling_time: if settled.is_empty() {
            f64::NAN
        } else {
            settled.iter().sum::<f64>() / settled.len() as f64
        },
        settled: settled.len(),
    }
}

impl Summary {
    /// Whether this evaluation is better than `other` for keeping a best policy: fewer terminations first, then a
    /// lower mean steady-state error, then a lower mean IAE (NaN counts as worst; ties keep `other`).
    pub fn is_better_than(&self, other: &Summary) -> bool {
        use std::cmp::Ordering;
        let key = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
        match self.terminations.cmp(&other.terminations) {
            Ordering::Less => return true,
            Ordering::Greater => return false,
            Ordering::Equal => {}
        }
        let (a, b) = (
            key(self.mean_steady_state_error_pct),
            key(other.mean_steady_state_error_pct),
        );
        if a != b {
            return a < b;
        }
        key(self.mean_iae) < key(other.mean_iae)
    }
    /// The acceptance criterion of the issue: no termination and a mean steady-state error under `pct` %.
    pub fn meets(&self, pct: f64) -> bool {
        self.terminations == 0 && self.mean_steady_state_error_pct < pct
    }
}

/// Scores a policy on a fixed evaluation set: the evaluation callback of training (see
/// [`TrainParams::eval_every`](crate::train::TrainParams::eval_every)). Implementations must be deterministic
/// and must not touch the training's random generator.
pub trait PolicyEvaluator {
    /// Summary of deterministic rollouts of `policy`.
    fn evaluate(&mut self, policy: &Policy) -> Result<Summary>;
}

/// Deterministic rollouts on the thesis environment at references drawn once from `ChaCha8Rng::seed_from_u64(seed)`
/// (the set `cefas train` reports in `summary.json` and `cefas evaluate` uses, for seed 2024 and 20 references).
#[derive(Debug, Clone)]
pub struct ThesisEvaluator<P: Plant> {
    env: ThesisEnv<P>,
    references: Vec<f64>,
}

impl<P: Plant> ThesisEvaluator<P> {
    /// `n` references drawn from `params`' reference range with `seed`, rollouts on `plant` under `params`.
    pub fn new(plant: P, params: EnvParams, n: usize, seed: u64) -> Result<Self> {
        use rand::SeedableRng;
        if n == 0 {
            return Err(RlError::invalid("evaluation references", n, "must be at least 1"));
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let references = references(&params, n, &mut rng);
        Ok(ThesisEvaluator {
            env: ThesisEnv::new(plant, params)?,
            references,
        })
    }
    /// The evaluation references (MPa).
    pub fn references(&self) -> &[f64] {
        &self.references
    }
    /// Metrics of one rollout per reference.
    pub fn metrics(&mut self, policy: &Policy) -> Result<Vec<Metrics>> {
        let mut ms = Vec::with_capacity(self.references.len());
        for &r in &self.references {
            ms.push(metrics(&rollout(&mut self.env, policy, r)?));
        }
        Ok(ms)
    }
}

impl<P: Plant> PolicyEvaluator for ThesisEvaluator<P> {
    fn evaluate(&mut self, policy: &Policy) -> Result<Summary> {
        Ok(summarize(&self.metrics(policy)?))
    }
}

/// Serde for `f64` that keeps non-finite values: finite numbers as JSON numbers, the others as `"inf"`, `"-inf"`,
/// `"nan"`; `null` reads as NaN.
mod nonfinite {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("nan")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Num(f64),
        Str(String),
        Null(()),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
        match Option::<Repr>::deserialize(d)? {
            Some(Repr::Num(v)) => Ok(v),
            Some(Repr::Str(s)) => match s.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                _ => Err(serde::de::Error::custom(format!(
                    "expected a number, \"inf\", \"-inf\" or \"nan\", got {s:?}"
                ))),
            },
            Some(Repr::Null(())) | None => Ok(f64::NAN),
        }
    }
}
