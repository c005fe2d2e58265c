//! Environments: the [`Env`] contract and the thesis' pressure-regulation environment over any [`Plant`].
//!
//! An environment is plain data plus functions; the random generator is passed in (`reset` draws the reference,
//! `step` is deterministic). Observations and actions are written into caller-provided slices, so a training loop
//! allocates nothing.
//!
//! ## The thesis environment (section 4.4, script B.6)
//! At every agent step of $T_s = 0.1$ s the action is scaled to a voltage $u = \mathrm{clip}(s_u a, u_{\min},
//! u_{\max})$, held for one sample on the plant (zero-order hold), and the measured pressure is the plant output
//! times the output gain ($10^{-6}$ by default: the identified models are in Pa, the environment in MPa — the
//! gain block "after the environment to scale down the output"). With $e = r - P$ (reference minus pressure):
//!
//! **Observation** (this order; script B.6 describes "integrated error, error, and measured" output, the text
//! lists "error, pressure, and integrated error"; we follow the script):
//! $o = (s_1 \int e\,dt,\; s_2 e,\; s_3 P)$ with the scales $s_i$ of [`EnvParams::obs_scale`] (1 in MATLAB,
//! whose networks see raw values; scaling is one of the defaults that make learning succeed).
//!
//! **Reward**, eq. 4.1 term by term,
//! $$ R = [-a|e| + b] + [-c\,\mathbb 1(|\dot P| > d) + e_r\,\mathbb 1(|\dot P| \le d)]
//!      + \max(-h \textstyle\int |e|\,dt, -k) - p\,\mathbb 1(P \ge f \lor P < g), $$
//! with $\dot P$ the backward difference over one sample. Eq. 4.1 as printed writes the rate indicators as
//! $(d - |\dot P| > 0)$ for the penalty, which would punish slow motion; section 5.3 says the opposite ("whenever
//! the rate of change of pressure is below the threshold value a positive reward is generated", and punish when the
//! slope crosses the threshold) and we follow the text. The printed penalty $p$ is 100. Names follow eq. 4.1
//! ($e_r$ is the equation's `e`, called `e_bonus` here to avoid a clash with the error).
//!
//! **Termination** when $P$ leaves $[g, f] = [-50, 150]$ MPa (section 5.3); **truncation** after
//! $T_f / T_s = 2000$ steps. **Reset** zeroes the plant and draws $r \sim U(20, 80)$ MPa (`localResetFcn`).

use cefas_lti::Plant;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Result, RlError};

/// What one step returns besides the observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResult {
    /// Reward of the transition.
    pub reward: f64,
    /// The episode ended in a terminal state (bootstrapping stops).
    pub terminated: bool,
    /// The episode was cut by the time limit (bootstrapping continues).
    pub truncated: bool,
}

/// An episodic environment with continuous observations and actions.
pub trait Env {
    /// Observation width.
    fn n_obs(&self) -> usize;
    /// Action width.
    fn n_act(&self) -> usize;
    /// Steps after which an episode is truncated.
    fn max_steps(&self) -> usize;
    /// Starts an episode, drawing what is random from `rng`; writes the first observation into `obs`.
    fn reset<R: Rng + ?Sized>(&mut self, rng: &mut R, obs: &mut [f64]) -> Result<()>;
    /// Applies `action` for one step; writes the next observation into `obs`.
    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> Result<StepResult>;
}

/// The coefficients of eq. 4.1 (all non-negative).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardParams {
    /// `a`: weight of |e| (per MPa).
    pub a: f64,
    /// `b`: constant reward per step.
    pub b: f64,
    /// `c`: penalty when |dP/dt| > d.
    pub c: f64,
    /// `d`: rate threshold (MPa/s).
    pub d: f64,
    /// `e` of eq. 4.1: bonus when |dP/dt| ≤ d.
    pub e_bonus: f64,
    /// `f`: upper pressure bound of the penalty (MPa).
    pub f: f64,
    /// `g`: lower pressure bound of the penalty (MPa).
    pub g: f64,
    /// `h`: weight of ∫|e| dt (per MPa·s).
    pub h: f64,
    /// `k`: cap of the integral penalty.
    pub k: f64,
    /// Penalty when the pressure leaves [g, f] (100 in eq. 4.1).
    pub penalty: f64,
}

impl Default for RewardParams {
    /// Defaults that make learning succeed on tf21_sys and tf71 (docs/parts/validation-rl.md): the error term
    /// dominates, the rate term is mild, the integral term is capped at 1 per step.
    fn default() -> Self {
        RewardParams {
            a: 0.1,
            b: 2.0,
            c: 1.0,
            d: 10.0,
            e_bonus: 0.1,
            f: 150.0,
            g: -50.0,
            h: 2e-3,
            k: 1.0,
            penalty: 100.0,
        }
    }
}

impl RewardParams {
    /// Eq. 4.1 for error `e`, rate `dp`, pressure `p` and integral of |e| `iae`.
    pub fn reward(&self, e: f64, dp: f64, p: f64, iae: f64) -> f64 {
        let mut r = -self.a * e.abs() + self.b;
        r += if dp.abs() > self.d { -self.c } else { self.e_bonus };
        r += (-self.h * iae).max(-self.k);
        if p >= self.f || p < self.g {
            r -= self.penalty;
        }
        r
    }
    fn validate(&self) -> Result<()> {
        for (n, v) in [
            ("a", self.a),
            ("b", self.b),
            ("c", self.c),
            ("d", self.d),
            ("e_bonus", self.e_bonus),
            ("h", self.h),
            ("k", self.k),
            ("penalty", self.penalty),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(RlError::invalid(
                    &format!("RewardParams.{n}"),
                    v,
                    "must be finite and non-negative",
                ));
            }
        }
        if !(self.f.is_finite() && self.g.is_finite() && self.g < self.f) {
            return Err(RlError::invalid("RewardParams.g", self.g, "needs g < f, both finite"));
        }
        Ok(())
    }
}

/// Parameters of the thesis environment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvParams {
    /// Agent sample time Tₛ (s).
    pub sample_time: f64,
    /// Episode length T_f (s); episodes hold `round(T_f / Tₛ)` steps.
    pub final_time: f64,
    /// Lower end of the reference draw (MPa).
    pub reference_min: f64,
    /// Upper end of the reference draw (MPa).
    pub reference_max: f64,
    /// Factor from plant output to pressure in MPa (1e-6 for the identified models in Pa).
    pub output_gain: f64,
    /// Which plant output is the pressure.
    pub output_index: usize,
    /// Termination when the pressure falls below this (MPa).
    pub y_min: f64,
    /// Termination when the pressure exceeds this (MPa).
    pub y_max: f64,
    /// Voltage per unit of action.
    pub action_scale: f64,
    /// Lowest voltage applied.
    pub u_min: f64,
    /// Highest voltage applied.
    pub u_max: f64,
    /// Scales of the observations (∫e dt, e, P).
    pub obs_scale: [f64; 3],
    /// Coefficients of eq. 4.1.
    pub reward: RewardParams,
}

impl Default for EnvParams {
    fn default() -> Self {
        EnvParams {
            sample_time: 0.1,
            final_time: 200.0,
            reference_min: 20.0,
            reference_max: 80.0,
            output_gain: 1e-6,
            output_index: 0,
            y_min: -50.0,
            y_max: 150.0,
            action_scale: 1.0,
            u_min: -10.0,
            u_max: 10.0,
            obs_scale: [0.01, 0.05, 0.01],
            reward: RewardParams::default(),
        }
    }
}

impl EnvParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let pos = |n: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(RlError::invalid(
                    &format!("EnvParams.{n}"),
                    v,
                    "must be positive and finite",
                ))
            }
        };
        pos("sample_time", self.sample_time)?;
        pos("final_time", self.final_time)?;
        if self.final_time < self.sample_time {
            return Err(RlError::invalid(
                "EnvParams.final_time",
                self.final_time,
                "must be at least sample_time",
            ));
        }
        let steps = self.final_time / self.sample_time;
        if steps > crate::limits::MAX_EPISODE_STEPS as f64 {
            return Err(RlError::invalid(
                "EnvParams.final_time",
                self.final_time,
                &format!(
                    "final_time / sample_time = {steps:.3e} steps per episode, at most {}",
                    crate::limits::MAX_EPISODE_STEPS
                ),
            ));
        }
        if !(self.reference_min.is_finite()
            && self.reference_max.is_finite()
            && self.reference_min < self.reference_max)
        {
            return Err(RlError::invalid(
                "EnvParams.reference_min",
                self.reference_min,
                "needs reference_min < reference_max",
            ));
        }
        if !(self.output_gain.is_finite() && self.output_gain != 0.0) {
            return Err(RlError::invalid(
                "EnvParams.output_gain",
                self.output_gain,
                "must be finite and non-zero",
            ));
        }
        if !(self.y_min < self.y_max) {
            return Err(RlError::invalid("EnvParams.y_min", self.y_min, "needs y_min < y_max"));
        }
        pos("action_scale", self.action_scale)?;
        if !(self.u_min < self.u_max && self.u_min.is_finite() && self.u_max.is_finite()) {
            return Err(RlError::invalid(
                "EnvParams.u_min",
                self.u_min,
                "needs finite u_min < u_max",
            ));
        }
        for (i, s) in self.obs_scale.iter().enumerate() {
            if !(s.is_finite() && *s > 0.0) {
                return Err(RlError::invalid(
                    &format!("EnvParams.obs_scale[{i}]"),
                    s,
                    "must be positive",
                ));
            }
        }
        self.reward.validate()
    }
    /// Steps per episode.
    pub fn max_steps(&self) -> usize {
        (self.final_time / self.sample_time).round() as usize
    }
}

/// The thesis' pressure-regulation environment over a plant with one input (voltage).
#[derive(Debug, Clone)]
pub struct ThesisEnv<P: Plant> {
    plant: P,
    params: EnvParams,
    y_buf: Vec<f64>,
    reference: f64,
    int_e: f64,
    int_abs_e: f64,
    y: f64,
    u: f64,
    steps: usize,
    max_steps: usize,
}

impl<P: Plant> ThesisEnv<P> {
    /// Wraps `plant` (one input, `params.output_index` among its outputs).
    pub fn new(plant: P, params: EnvParams) -> Result<Self> {
        params.validate()?;
        if plant.n_inputs() != 1 {
            return Err(RlError::dim("plant inputs", 1, plant.n_inputs()));
        }
        if params.output_index >= plant.n_outputs() {
            return Err(RlError::invalid(
                "EnvParams.output_index",
                params.output_index,
                "no such plant output",
            ));
        }
        let max_steps = params.max_steps();
        Ok(ThesisEnv {
            y_buf: vec![0.0; plant.n_outputs()],
            plant,
            params,
            reference: 0.0,
            int_e: 0.0,
            int_abs_e: 0.0,
            y: 0.0,
            u: 0.0,
            steps: 0,
            max_steps,
        })
    }
    /// Parameters.
    pub fn params(&self) -> &EnvParams {
        &self.params
    }
    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }
    /// The plant and the parameters, giving the environment up.
    pub fn into_parts(self) -> (P, EnvParams) {
        (self.plant, self.params)
    }
    /// The current reference (MPa).
    pub fn reference(&self) -> f64 {
        self.reference
    }
    /// The current pressure (MPa).
    pub fn pressure(&self) -> f64 {
        self.y
    }
    /// The voltage last applied.
    pub fn voltage(&self) -> f64 {
        self.u
    }
    /// Steps since the reset.
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// Time since the reset (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.params.sample_time
    }
    /// Starts an episode at a given reference (deterministic evaluation).
    pub fn reset_to(&mut self, reference: f64, obs: &mut [f64]) -> Result<()> {
        if !reference.is_finite() {
            return Err(RlError::NonFinite {
                what: "reference".into(),
                value: reference,
            });
        }
        if obs.len() != 3 {
            return Err(RlError::dim("observation", 3, obs.len()));
        }
        self.plant.reset(None)?;
        self.reference = reference;
        self.int_e = 0.0;
        self.int_abs_e = 0.0;
        self.steps = 0;
        self.u = 0.0;
        self.plant.output(&mut self.y_buf);
        self.y = self.y_buf[self.params.output_index] * self.params.output_gain;
        self.observe(obs);
        Ok(())
    }
    /// The voltage an action maps to.
    pub fn voltage_of(&self, action: f64) -> f64 {
        (self.params.action_scale * action).clamp(self.params.u_min, self.params.u_max)
    }
    fn observe(&self, obs: &mut [f64]) {
        let s = self.params.obs_scale;
        obs[0] = s[0] * self.int_e;
        obs[1] = s[1] * (self.reference - self.y);
        obs[2] = s[2] * self.y;
    }
}

impl<P: Plant> Env for ThesisEnv<P> {
    fn n_obs(&self) -> usize {
        3
    }
    fn n_act(&self) -> usize {
        1
    }
    fn max_steps(&self) -> usize {
        self.max_steps
    }
    fn reset<R: Rng + ?Sized>(&mut self, rng: &mut R, obs: &mut [f64]) -> Result<()> {
        let (lo, hi) = (self.params.reference_min, self.params.reference_max);
        let r = rng.random_range(lo..hi);
        self.reset_to(r, obs)
    }
    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> Result<StepResult> {
        if action.len() != 1 {
            return Err(RlError::dim("action", 1, action.len()));
        }
        if !action[0].is_finite() {
            return Err(RlError::NonFinite {
                what: "action".into(),
                value: action[0],
            });
        }
        let ts = self.params.sample_time;
        self.u = self.voltage_of(action[0]);
        self.plant.step(&[self.u], ts)?;
        self.plant.output(&mut self.y_buf);
        let y_prev = self.y;
        self.y = self.y_buf[self.params.output_index] * self.params.output_gain;
        if !self.y.is_finite() {
            return Err(RlError::NonFinite {
                what: "plant output".into(),
                value: self.y,
            });
        }
        let e = self.reference - self.y;
        self.int_e += e * ts;
        self.int_abs_e += e.abs() * ts;
        self.steps += 1;
        let dp = (self.y - y_prev) / ts;
        let reward = self.params.reward.reward(e, dp, self.y, self.int_abs_e);
        let terminated = self.y < self.params.y_min || self.y > self.params.y_max;
        let truncated = !terminated && self.steps >= self.max_steps;
        self.observe(obs);
        Ok(StepResult {
            reward,
            terminated,
            truncated,
        })
    }
}
