//! The DDPG agent (Lillicrap et al. 2016) with the thesis' networks, and TD3 as an option.
//!
//! Per update, over a minibatch of $N$ transitions from the replay buffer:
//! - critic target $y_j = s_r r_j + \gamma (1 - d_j) Q'(s'_j, \mu'(s'_j))$ (targets $Q', \mu'$, reward scale
//!   $s_r$, terminal flag $d_j$; truncated episodes bootstrap);
//! - critic loss $\frac1N \sum_j (Q(s_j, a_j) - y_j)^2$, actor loss $-\frac1N \sum_j Q(s_j, \mu(s_j))$, whose
//!   gradient flows through the critic's action input ($\partial Q / \partial a$) into the actor;
//! - L2 regularization of the weights (MATLAB's `L2RegularizationFactor`), gradient clipping by L2 norm
//!   (`GradientThreshold`), an Adam step each;
//! - target smoothing $\theta' \leftarrow \tau \theta + (1 - \tau) \theta'$ (`TargetSmoothFactor`).
//!
//! Exploration adds Ornstein-Uhlenbeck noise to the actor's output. Everything is in one [`DdpgParams`]; the
//! thesis' script B.6 values are [`DdpgParams::thesis`], the defaults ([`DdpgParams::default`]) keep its networks
//! and change the options that make learning succeed (section "defaults" in docs/parts/validation-rl.md).
//! All buffers are allocated at construction: [`Agent::update`] allocates nothing.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::adam::{clip_gradients, Adam, AdamParams, ClipMode};
use crate::error::{Result, RlError};
use crate::mlp::{checksum, soft_update, Activation, Critic, Dense, Mlp};
use crate::noise::{GaussianNoise, OuNoise, OuParams};
use crate::replay::{Batch, ReplayBuffer};
use crate::td3::Td3Params;

/// Which learning rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Algorithm {
    /// Deep deterministic policy gradient.
    Ddpg,
    /// Twin delayed DDPG.
    Td3,
}

/// Every option of the agent, with its networks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DdpgParams {
    /// DDPG or TD3.
    pub algorithm: Algorithm,
    /// Hidden widths of the actor (`[3]`: `3 → FC(3) → tanh → FC(1)`).
    pub actor_hidden: Vec<usize>,
    /// Activation of the actor's hidden layers (tanh).
    pub actor_activation: Activation,
    /// Activation of the actor's output (identity, as in the thesis).
    pub actor_output: Activation,
    /// Hidden widths of the critic's state path before its last layer (`[50]`: `FC(50) → relu → FC(25)`).
    pub critic_state_hidden: Vec<usize>,
    /// Width where the state and action paths meet (25).
    pub critic_common: usize,
    /// Discount γ (`DiscountFactor`; 1.0 in the script).
    pub discount: f64,
    /// τ (`TargetSmoothFactor`; 1e-3 in the script).
    pub target_smooth: f64,
    /// Minibatch size (`MiniBatchSize`, 64).
    pub minibatch: usize,
    /// Replay capacity (`ExperienceBufferLength`, 10⁶).
    pub buffer_length: usize,
    /// The actor's optimizer (`LearnRate` 0.1 in the script).
    pub actor_optimizer: AdamParams,
    /// The critic's optimizer (`LearnRate` 0.1 in the script).
    pub critic_optimizer: AdamParams,
    /// `GradientThreshold` (1 in the script; infinite for none).
    pub gradient_threshold: f64,
    /// How the threshold applies (MATLAB's default: per tensor).
    pub clip_mode: ClipMode,
    /// L2 regularization of the weights (MATLAB's default 1e-4).
    pub l2_regularization: f64,
    /// Factor applied to rewards before they enter the critic's targets.
    pub reward_scale: f64,
    /// Exploration noise.
    pub noise: OuParams,
    /// Transitions stored before the first update (at least the minibatch).
    pub learning_starts: usize,
    /// TD3's options (used when `algorithm` is TD3).
    pub td3: Td3Params,
}

impl Default for DdpgParams {
    /// The thesis networks, with options that learn on the thesis plants: γ = 0.99, τ = 5e-3, learning rates
    /// 1e-3 (critic) and 5e-4 (actor), rewards scaled by 0.1, global gradient threshold 1.
    fn default() -> Self {
        DdpgParams {
            algorithm: Algorithm::Ddpg,
            actor_hidden: vec![3],
            actor_activation: Activation::Tanh,
            actor_output: Activation::Identity,
            critic_state_hidden: vec![50],
            critic_common: 25,
            discount: 0.99,
            target_smooth: 5e-3,
            minibatch: 64,
            buffer_length: 1_000_000,
            actor_optimizer: AdamParams {
                learning_rate: 5e-4,
                ..AdamParams::default()
            },
            critic_optimizer: AdamParams {
                learning_rate: 1e-3,
                ..AdamParams::default()
            },
            gradient_threshold: 1.0,
            clip_mode: ClipMode::Global,
            l2_regularization: 0.0,
            reward_scale: 0.1,
            noise: OuParams::default(),
            learning_starts: 64,
            td3: Td3Params::default(),
        }
    }
}

impl DdpgParams {
    /// Script B.6 exactly: learning rates 0.1, gradient threshold 1 (per tensor), γ = 1, τ = 1e-3, minibatch 64,
    /// buffer 10⁶, MATLAB's L2 factor 1e-4 and OU noise defaults.
    pub fn thesis() -> Self {
        DdpgParams {
            discount: 1.0,
            target_smooth: 1e-3,
            actor_optimizer: AdamParams {
                learning_rate: 0.1,
                ..AdamParams::default()
            },
            critic_optimizer: AdamParams {
                learning_rate: 0.1,
                ..AdamParams::default()
            },
            gradient_threshold: 1.0,
            clip_mode: ClipMode::PerTensor,
            l2_regularization: 1e-4,
            reward_scale: 1.0,
            ..DdpgParams::default()
        }
    }
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let bad =
            |f: &str, v: &dyn std::fmt::Display, why: &str| Err(RlError::invalid(&format!("DdpgParams.{f}"), v, why));
        if self.actor_hidden.contains(&0) {
            return bad(
                "actor_hidden",
                &format!("{:?}", self.actor_hidden),
                "widths must be positive",
            );
        }
        if self.critic_state_hidden.contains(&0) {
            return bad(
                "critic_state_hidden",
                &format!("{:?}", self.critic_state_hidden),
                "widths must be positive",
            );
        }
        if self.critic_common == 0 {
            return bad("critic_common", &0, "must be positive");
        }
        crate::limits::check_layers("DdpgParams.actor_hidden", &self.actor_hidden)?;
        crate::limits::check_layers("DdpgParams.critic_state_hidden", &self.critic_state_hidden)?;
        crate::limits::at_most(
            "DdpgParams.critic_common",
            self.critic_common,
            crate::limits::MAX_LAYER_WIDTH,
        )?;
        crate::limits::at_most("DdpgParams.minibatch", self.minibatch, crate::limits::MAX_MINIBATCH)?;
        crate::limits::at_most(
            "DdpgParams.buffer_length",
            self.buffer_length,
            crate::limits::MAX_BUFFER_LENGTH,
        )?;
        if !(0.0..=1.0).contains(&self.discount) {
            return bad("discount", &self.discount, "must be in [0, 1]");
        }
        if !(self.target_smooth > 0.0 && self.target_smooth <= 1.0) {
            return bad("target_smooth", &self.target_smooth, "must be in (0, 1]");
        }
        if self.minibatch == 0 {
            return bad("minibatch", &0, "must be positive");
        }
        if self.buffer_length < self.minibatch {
            return bad("buffer_length", &self.buffer_length, "must hold at least one minibatch");
        }
        self.actor_optimizer.validate("DdpgParams.actor_optimizer")?;
        self.critic_optimizer.validate("DdpgParams.critic_optimizer")?;
        if !(self.gradient_threshold > 0.0) {
            return bad(
                "gradient_threshold",
                &self.gradient_threshold,
                "must be positive (inf for none)",
            );
        }
        if !(self.l2_regularization >= 0.0 && self.l2_regularization.is_finite()) {
            return bad("l2_regularization", &self.l2_regularization, "must be non-negative");
        }
        if !(self.reward_scale > 0.0 && self.reward_scale.is_finite()) {
            return bad("reward_scale", &self.reward_scale, "must be positive");
        }
        self.noise.validate()?;
        self.td3.validate()
    }
}

/// Figures of one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateStats {
    /// Critic loss (mean squared TD error).
    pub critic_loss: f64,
    /// Actor loss (−mean Q), when the actor was updated.
    pub actor_loss: Option<f64>,
}

/// One network's parameters, target, gradient and optimizer.
#[derive(Debug, Clone, PartialEq)]
pub struct NetState {
    /// Online parameters.
    pub params: Vec<f64>,
    /// Target parameters.
    pub target: Vec<f64>,
    /// Gradient buffer.
    pub grad: Vec<f64>,
    /// Optimizer.
    pub adam: Adam,
    /// Layers (for clipping and regularization).
    pub layers: Vec<Dense>,
}

/// One critic regression step towards the targets `y`; returns the loss.
fn critic_step(
    net: &mut Critic,
    st: &mut NetState,
    batch: &Batch,
    y: &[f64],
    dq: &mut [f64],
    l2: f64,
    threshold: f64,
    mode: ClipMode,
) -> f64 {
    let b = batch.size;
    let q = net.forward(&st.params, &batch.obs, &batch.act, b);
    let mut loss = 0.0;
    for j in 0..b {
        let d = q[j] - y[j];
        loss += d * d;
        dq[j] = 2.0 * d / b as f64;
    }
    st.grad.iter_mut().for_each(|g| *g = 0.0);
    net.backward(&st.params, dq, b, Some(&mut st.grad), None);
    st.finish_step(l2, threshold, mode);
    loss / b as f64
}

impl NetState {
    fn new(n: usize, layers: Vec<Dense>, opt: AdamParams) -> Self {
        NetState {
            params: vec![0.0; n],
            target: vec![0.0; n],
            grad: vec![0.0; n],
            adam: Adam::new(opt, n),
            layers,
        }
    }
    fn finish_step(&mut self, l2: f64, threshold: f64, mode: ClipMode) {
        if l2 > 0.0 {
            for l in &self.layers {
                for i in l.weights() {
                    self.grad[i] += l2 * self.params[i];
                }
            }
        }
        clip_gradients(&mut self.grad, &self.layers, threshold, mode);
        self.adam.step(&mut self.params, &self.grad);
    }
}

/// The agent: actor, critic(s), targets, optimizers, replay buffer and exploration noise.
#[derive(Debug, Clone)]
pub struct Agent {
    params: DdpgParams,
    n_obs: usize,
    n_act: usize,
    actor_net: Mlp,
    critic_net: Critic,
    critic2_net: Option<Critic>,
    /// The actor's state.
    pub actor: NetState,
    /// The critic's state.
    pub critic: NetState,
    /// TD3's second critic.
    pub critic2: Option<NetState>,
    /// Replay buffer.
    pub buffer: ReplayBuffer,
    /// Exploration noise.
    pub noise: OuNoise,
    /// Updates done.
    pub updates: u64,
    batch: Batch,
    a2: Vec<f64>,
    y: Vec<f64>,
    dq: Vec<f64>,
    da: Vec<f64>,
    amu: Vec<f64>,
}

impl Agent {
    /// A fresh agent for `n_obs` observations and `n_act` actions, its networks initialized from `rng`.
    pub fn new<R: Rng + ?Sized>(params: DdpgParams, n_obs: usize, n_act: usize, rng: &mut R) -> Result<Self> {
        params.validate()?;
        if n_obs == 0 || n_act == 0 {
            return Err(RlError::invalid(
                "Agent dimensions",
                format!("{n_obs}x{n_act}"),
                "must be positive",
            ));
        }
        let b = params.minibatch;
        let mut sizes = vec![n_obs];
        sizes.extend_from_slice(&params.actor_hidden);
        sizes.push(n_act);
        let mut acts = vec![params.actor_activation; params.actor_hidden.len()];
        acts.push(params.actor_output);
        let actor_net = Mlp::new(&sizes, &acts, 0, b);
        let critic_net = Critic::new(n_obs, n_act, &params.critic_state_hidden, params.critic_common, b);
        let mut actor = NetState::new(
            actor_net.n_params(),
            actor_net.layers().to_vec(),
            params.actor_optimizer,
        );
        let mut critic = NetState::new(critic_net.n_params(), critic_net.layers(), params.critic_optimizer);
        actor_net.init(&mut actor.params, rng);
        critic_net.init(&mut critic.params, rng);
        actor.target.copy_from_slice(&actor.params);
        critic.target.copy_from_slice(&critic.params);
        let (critic2_net, critic2) = if params.algorithm == Algorithm::Td3 {
            let net = critic_net.clone();
            let mut st = NetState::new(net.n_params(), net.layers(), params.critic_optimizer);
            net.init(&mut st.params, rng);
            st.target.copy_from_slice(&st.params);
            (Some(net), Some(st))
        } else {
            (None, None)
        };
        let buffer = ReplayBuffer::new(params.buffer_length, n_obs, n_act)?;
        let noise = OuNoise::new(params.noise, n_act)?;
        Ok(Agent {
            n_obs,
            n_act,
            actor_net,
            critic_net,
            critic2_net,
            actor,
            critic,
            critic2,
            buffer,
            noise,
            updates: 0,
            batch: Batch::new(b, n_obs, n_act),
            a2: vec![0.0; b * n_act],
            y: vec![0.0; b],
            dq: vec![0.0; b],
            da: vec![0.0; b * n_act],
            amu: vec![0.0; b * n_act],
            params,
        })
    }
    /// The parameters.
    pub fn params(&self) -> &DdpgParams {
        &self.params
    }
    /// Observation width.
    pub fn n_obs(&self) -> usize {
        self.n_obs
    }
    /// Action width.
    pub fn n_act(&self) -> usize {
        self.n_act
    }
    /// The actor's structure.
    pub fn actor_net(&self) -> &Mlp {
        &self.actor_net
    }
    /// The deterministic action μ(s).
    pub fn act(&mut self, obs: &[f64], action: &mut [f64]) {
        let out = self.actor_net.forward(&self.actor.params, obs, 1);
        action[..self.n_act].copy_from_slice(out);
    }
    /// μ(s) plus the next exploration noise sample.
    pub fn explore<R: Rng + ?Sized>(&mut self, obs: &[f64], rng: &mut R, action: &mut [f64]) {
        self.act(obs, action);
        let n = self.noise.sample(rng);
        for (a, n) in action.iter_mut().zip(n) {
            *a += n;
        }
    }
    /// Q(s, a) of the online critic for one pair.
    pub fn q_value(&mut self, obs: &[f64], action: &[f64]) -> f64 {
        self.critic_net.forward(&self.critic.params, obs, action, 1)[0]
    }
    /// Stores a transition.
    pub fn remember(&mut self, s: &[f64], a: &[f64], r: f64, s2: &[f64], terminal: bool) {
        self.buffer.push(s, a, r, s2, terminal);
    }
    /// Checksum of the online and target weights of every network.
    pub fn checksum(&self) -> u64 {
        let mut parts: Vec<&[f64]> = vec![
            &self.actor.params,
            &self.actor.target,
            &self.critic.params,
            &self.critic.target,
        ];
        if let Some(c2) = &self.critic2 {
            parts.push(&c2.params);
            parts.push(&c2.target);
        }
        checksum(&parts)
    }
    /// One learning step from a minibatch, once the buffer holds `learning_starts` transitions (else `None`).
    pub fn update<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<UpdateStats> {
        let p = &self.params;
        if self.buffer.len() < p.learning_starts.max(p.minibatch) {
            return None;
        }
        let b = p.minibatch;
        let na = self.n_act;
        let gamma = p.discount;
        let td3 = p.algorithm == Algorithm::Td3;
        self.buffer.sample(rng, &mut self.batch);
        // Targets.
        let a2 = self.actor_net.forward(&self.actor.target, &self.batch.next_obs, b);
        self.a2.copy_from_slice(a2);
        if td3 {
            let gn = GaussianNoise {
                std_dev: p.td3.target_noise_std,
                clip: p.td3.target_noise_clip,
            };
            for a in &mut self.a2 {
                *a += gn.sample(rng);
            }
        }
        let q = self
            .critic_net
            .forward(&self.critic.target, &self.batch.next_obs, &self.a2, b);
        self.y.copy_from_slice(q);
        if let (Some(net), Some(st)) = (self.critic2_net.as_mut(), self.critic2.as_ref()) {
            let q2 = net.forward(&st.target, &self.batch.next_obs, &self.a2, b);
            for (y, &q2) in self.y.iter_mut().zip(q2) {
                *y = y.min(q2);
            }
        }
        for j in 0..b {
            self.y[j] = p.reward_scale * self.batch.rew[j] + gamma * (1.0 - self.batch.terminal[j]) * self.y[j];
        }
        // Critic(s).
        let (l2, thr, mode) = (p.l2_regularization, p.gradient_threshold, p.clip_mode);
        let critic_loss = critic_step(
            &mut self.critic_net,
            &mut self.critic,
            &self.batch,
            &self.y,
            &mut self.dq,
            l2,
            thr,
            mode,
        );
        if let (Some(net), Some(st)) = (self.critic2_net.as_mut(), self.critic2.as_mut()) {
            critic_step(net, st, &self.batch, &self.y, &mut self.dq, l2, thr, mode);
        }
        self.updates += 1;
        let delay = if td3 { p.td3.policy_delay as u64 } else { 1 };
        let actor_loss = if self.updates % delay == 0 {
            let l = self.actor_step(na);
            self.soft_updates();
            Some(l)
        } else {
            None
        };
        Some(UpdateStats {
            critic_loss,
            actor_loss,
        })
    }

    fn actor_step(&mut self, na: usize) -> f64 {
        let p = &self.params;
        let b = p.minibatch;
        let mu = self.actor_net.forward(&self.actor.params, &self.batch.obs, b);
        self.amu[..b * na].copy_from_slice(mu);
        let q = self
            .critic_net
            .forward(&self.critic.params, &self.batch.obs, &self.amu, b);
        let loss = -q.iter().sum::<f64>() / b as f64;
        self.dq.iter_mut().for_each(|d| *d = -1.0 / b as f64);
        self.critic_net
            .backward(&self.critic.params, &self.dq, b, None, Some(&mut self.da));
        let st = &mut self.actor;
        st.grad.iter_mut().for_each(|g| *g = 0.0);
        self.actor_net
            .backward(&st.params, &self.da, b, Some(&mut st.grad), None);
        st.finish_step(p.l2_regularization, p.gradient_threshold, p.clip_mode);
        loss
    }

    fn soft_updates(&mut self) {
        let tau = self.params.target_smooth;
        soft_update(&mut self.actor.target, &self.actor.params, tau);
        soft_update(&mut self.critic.target, &self.critic.params, tau);
        if let Some(c2) = self.critic2.as_mut() {
            soft_update(&mut c2.target, &c2.params, tau);
        }
    }
}
