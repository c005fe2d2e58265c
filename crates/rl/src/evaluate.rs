//! Deterministic evaluation: the trained actor as a stand-alone policy that implements
//! [`cefas_control::Controller`] ([`PolicyRuntime`]), rollouts without noise in the one closed loop of
//! `cefas-control` ([`rollout`], the environment's loop as [`loop_options`]), and the evaluator of training.
//!
//! The figures of a rollout are `cefas-control`'s [`TrackingMetrics`] (IAE, overshoot and settling time by the
//! LTI core's `stepinfo`, steady-state error over the last 10 % of the horizon, termination), the same that
//! `cefas evaluate` and the report print for PID and LQG.

use cefas_control::{simulate, Controller, Reference, SimOptions, SimResult, TrackingMetrics, TrackingSummary};
use cefas_lti::Plant;
use rand::{Rng, SeedableRng};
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

impl Controller for PolicyRuntime {
    fn n_measurements(&self) -> usize {
        1
    }
    fn n_controls(&self) -> usize {
        1
    }
    fn sample_time(&self) -> f64 {
        self.env.sample_time
    }
    fn reset(&mut self) {
        PolicyRuntime::reset(self);
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        u[0] = self.voltage(r[0], y[0]);
    }
    fn name(&self) -> String {
        "DDPG policy".into()
    }
}

/// The thesis environment's loop as options of the one closed loop ([`cefas_control::simulate`]): `final_time`,
/// the voltage limits, the measured output `output_index` scaled by `output_gain`, and the termination band
/// `[y_min, y_max]` as the stop band. A rollout of a policy in this loop takes exactly the steps of the
/// environment's episode ([`ThesisEnv`], without exploration noise).
pub fn loop_options(params: &EnvParams) -> SimOptions {
    let mut o = SimOptions::new(params.max_steps() as f64 * params.sample_time)
        .limits(params.u_min, params.u_max)
        .measure(params.output_index, params.output_gain)
        .stop_outside(params.y_min, params.y_max);
    o.record_states = false;
    o
}

/// One deterministic run of any controller on `plant` at the constant `reference` in the environment's loop
/// ([`loop_options`]), `final_time` replaced by `horizon_s` when given.
pub fn rollout<P: Plant + ?Sized, C: Controller + ?Sized>(
    plant: &mut P,
    ctrl: &mut C,
    params: &EnvParams,
    reference: f64,
    horizon_s: Option<f64>,
) -> Result<SimResult> {
    let mut opts = loop_options(params);
    if let Some(h) = horizon_s {
        opts.t_final = (h / params.sample_time).round() * params.sample_time;
    }
    // the loop draws nothing (no noise): any generator will do
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    Ok(simulate(
        plant,
        ctrl,
        &[Reference::Constant { value: reference }],
        &opts,
        &mut rng,
    )?)
}

/// `n` references drawn uniformly from the environment's range (the evaluation set of the acceptance check).
pub fn references<R: Rng + ?Sized>(params: &EnvParams, n: usize, rng: &mut R) -> Vec<f64> {
    (0..n)
        .map(|_| rng.random_range(params.reference_min..params.reference_max))
        .collect()
}

/// Scores a policy on a fixed evaluation set: the evaluation callback of training (see
/// [`TrainParams::eval_every`](crate::train::TrainParams::eval_every)). Implementations must be deterministic
/// and must not touch the training's random generator.
pub trait PolicyEvaluator {
    /// Summary of deterministic rollouts of `policy`.
    fn evaluate(&mut self, policy: &Policy) -> Result<TrackingSummary>;
}

/// Deterministic rollouts on the thesis environment at references drawn once from `ChaCha8Rng::seed_from_u64(seed)`
/// (the set `cefas train` reports in `summary.json` and `cefas evaluate` uses, for seed 2024 and 20 references).
#[derive(Debug, Clone)]
pub struct ThesisEvaluator<P: Plant> {
    plant: P,
    params: EnvParams,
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
        // the environment's checks of plant and parameters
        let env = ThesisEnv::new(plant, params)?;
        let (plant, params) = env.into_parts();
        Ok(ThesisEvaluator {
            plant,
            params,
            references,
        })
    }
    /// The evaluation references (MPa).
    pub fn references(&self) -> &[f64] {
        &self.references
    }
    /// Metrics of one rollout per reference.
    pub fn metrics(&mut self, policy: &Policy) -> Result<Vec<TrackingMetrics>> {
        let mut rt = PolicyRuntime::new(policy.clone(), self.params.clone())?;
        let mut ms = Vec::with_capacity(self.references.len());
        for &r in &self.references {
            let run = rollout(&mut self.plant, &mut rt, &self.params, r, None)?;
            ms.push(run.tracking(0)?);
        }
        Ok(ms)
    }
}

impl<P: Plant> PolicyEvaluator for ThesisEvaluator<P> {
    fn evaluate(&mut self, policy: &Policy) -> Result<TrackingSummary> {
        Ok(cefas_control::metrics::summarize(&self.metrics(policy)?))
    }
}
