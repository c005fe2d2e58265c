//! Training: episodes, the thesis' stop criteria, logs, atomic checkpoints and bit-identical resumption.
//!
//! One [`Trainer`] owns the environment, the agent and the only random generator (`ChaCha8Rng`, seeded): the
//! network initialization, the references drawn at reset, the exploration noise and the minibatch sampling all
//! draw from it in a fixed order, so the same seed gives the same networks bit for bit.
//!
//! Each episode: reset (the reference drawn), then up to `max_steps` steps of `a = μ(s) + OU noise`, the
//! transition stored, one update. Training stops when the average episode reward over the last `window`
//! episodes (MATLAB's `ScoreAveragingWindowLength`, 20) reaches `stop_average_reward` (`StopTrainingValue`) or
//! after `max_episodes` (5000).
//!
//! A checkpoint (every `checkpoint_every` episodes and at the end) holds the networks, their targets, Adam's
//! moments, the replay buffer, the noise state, the episode log and the generator's seed, stream and word
//! position. It is written to a temporary file and renamed over the previous one, so a run killed at any
//! moment leaves the last complete checkpoint; [`Trainer::resume`] continues from it and reaches the same
//! networks as an uninterrupted run. A stop request ([`Trainer::train_until`], the command line's Ctrl-C) ends the
//! run after the episode in progress and writes the checkpoint there, also before the first periodic one.
//!
//! **Evaluation callback** (like Stable-Baselines3's `EvalCallback`): with `eval_every = K > 0` and an evaluator
//! set ([`Trainer::set_evaluator`]), the deterministic policy is scored every `K` episodes and after the last one
//! on a fixed evaluation set (for the thesis environment, [`ThesisEvaluator`](crate::evaluate::ThesisEvaluator):
//! `eval_references` references drawn with `eval_seed`). The best policy so far — fewest terminations, then lowest
//! mean steady-state error, then lowest mean IAE ([`TrackingSummary::is_better_than`]) — is kept, written as `policy.json`
//! and stored in the checkpoint, so a resumed run keeps it. Evaluation draws nothing from the training generator:
//! the networks are the same with and without it.
//!
//! Files written in the output directory: `checkpoint.bin`, `log.csv` (one row per episode), `policy.json` (the
//! best evaluated policy when evaluation is on, else the current actor), and with evaluation `eval.csv` (one row
//! per evaluation) and `policy_final.json` (the current actor).

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::adam::Adam;
use crate::ddpg::{Agent, DdpgParams};
use crate::env::Env;
use crate::error::{Result, RlError};
use crate::evaluate::{Policy, PolicyEvaluator};
use crate::noise::OuNoise;
use crate::replay::ReplayBuffer;
use cefas_control::TrackingSummary;

/// Training options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainParams {
    /// `MaxEpisodes` (5000).
    pub max_episodes: usize,
    /// `ScoreAveragingWindowLength` (20).
    pub window: usize,
    /// `StopTrainingValue` for the average reward (8000 in script B.6; `None`: train for `max_episodes`).
    pub stop_average_reward: Option<f64>,
    /// Episodes between checkpoints (when an output directory is given).
    pub checkpoint_every: usize,
    /// Episodes between evaluations of the deterministic policy (0: no evaluation; needs an evaluator, see
    /// [`Trainer::set_evaluator`]); the last episode is evaluated too.
    pub eval_every: usize,
    /// References of the evaluation set (20, the acceptance check).
    pub eval_references: usize,
    /// Seed of the evaluation references (2024, the set of `cefas evaluate`).
    pub eval_seed: u64,
}

impl Default for TrainParams {
    fn default() -> Self {
        TrainParams {
            max_episodes: 5000,
            window: 20,
            stop_average_reward: Some(8000.0),
            checkpoint_every: 10,
            eval_every: 0,
            eval_references: 20,
            eval_seed: 2024,
        }
    }
}

impl TrainParams {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        if self.max_episodes == 0 {
            return Err(RlError::invalid("TrainParams.max_episodes", 0, "must be positive"));
        }
        if self.window == 0 {
            return Err(RlError::invalid("TrainParams.window", 0, "must be positive"));
        }
        crate::limits::at_most(
            "TrainParams.max_episodes",
            self.max_episodes,
            crate::limits::MAX_EPISODES,
        )?;
        crate::limits::at_most(
            "TrainParams.eval_references",
            self.eval_references,
            crate::limits::MAX_EVAL_REFERENCES,
        )?;
        if self.checkpoint_every == 0 {
            return Err(RlError::invalid("TrainParams.checkpoint_every", 0, "must be positive"));
        }
        if self.eval_every > 0 && self.eval_references == 0 {
            return Err(RlError::invalid(
                "TrainParams.eval_references",
                0,
                "must be at least 1 when eval_every > 0",
            ));
        }
        if let Some(v) = self.stop_average_reward {
            if !v.is_finite() {
                return Err(RlError::invalid("TrainParams.stop_average_reward", v, "must be finite"));
            }
        }
        Ok(())
    }
}

/// One row of the training log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Episode number, from 1.
    pub episode: usize,
    /// Steps taken.
    pub steps: usize,
    /// Sum of rewards.
    pub reward: f64,
    /// Average reward over the last `window` episodes (fewer at the start).
    pub average_reward: f64,
    /// Ended by termination (output out of bounds).
    pub terminated: bool,
    /// Environment steps since the start of training.
    pub total_steps: u64,
    /// Mean critic loss over the episode's updates (NaN before learning starts; `null` in JSON).
    #[serde(deserialize_with = "f64_or_nan")]
    pub critic_loss: f64,
}

fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// One evaluation of the deterministic policy during training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// Episodes trained when it was evaluated.
    pub episode: usize,
    /// Environment steps trained.
    pub total_steps: u64,
    /// Its figures on the evaluation set.
    pub summary: TrackingSummary,
    /// It became the best policy so far.
    pub best: bool,
}

/// The best evaluated policy so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestPolicy {
    /// Episodes trained when it was evaluated.
    pub episode: usize,
    /// Its figures on the evaluation set.
    pub summary: TrackingSummary,
    /// The actor.
    pub policy: Policy,
}

/// The evaluator of a trainer (boxed, so any environment's evaluator fits).
pub struct EvaluatorBox(pub Box<dyn PolicyEvaluator>);

impl std::fmt::Debug for EvaluatorBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("EvaluatorBox")
    }
}

/// Why training stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopReason {
    /// The average reward reached the target.
    AverageReward(f64),
    /// `max_episodes` episodes done.
    MaxEpisodes,
    /// The episode budget of this call ran out (the run can be resumed).
    Budget,
    /// The stop request of [`Trainer::train_until`] was set (Ctrl-C): the episode in progress was finished, then the checkpoint, log and
    /// policy written as at the end of a run, so `--resume` continues from there.
    Interrupted,
}

/// How one call of [`Trainer::train`] runs.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Directory for `checkpoint.bin`, `log.csv`, `policy.json` (nothing is written when `None`).
    pub out_dir: Option<PathBuf>,
    /// Draw an indicatif progress bar (episode, reward, running average) on stderr.
    pub progress: bool,
    /// Stop after this many episodes in this call, as if killed: no final checkpoint is written, so a resumed run
    /// starts from the last periodic one (tests use this to check resumption).
    pub episode_budget: Option<usize>,
}

/// Environment, agent, generator and log.
#[derive(Debug)]
pub struct Trainer<E: Env> {
    /// The environment.
    pub env: E,
    /// The agent.
    pub agent: Agent,
    /// The generator every draw comes from.
    pub rng: ChaCha8Rng,
    /// Options.
    pub params: TrainParams,
    /// One record per finished episode.
    pub log: Vec<EpisodeRecord>,
    /// Environment steps so far.
    pub total_steps: u64,
    /// Evaluations so far (see [`TrainParams::eval_every`]).
    pub evaluations: Vec<EvalRecord>,
    /// The best evaluated policy so far.
    pub best: Option<BestPolicy>,
    evaluator: Option<EvaluatorBox>,
    obs: Vec<f64>,
    obs2: Vec<f64>,
    act: Vec<f64>,
}

const FORMAT: &str = "cefas-rl-checkpoint-1";

#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    agent_params: DdpgParams,
    train_params: TrainParams,
    n_obs: usize,
    n_act: usize,
    total_steps: u64,
    updates: u64,
    rng_seed: Vec<u8>,
    rng_stream: u64,
    rng_word_pos: String,
    adam_t: Vec<u64>,
    noise: OuNoise,
    buffer_capacity: usize,
    buffer_head: usize,
    log: Vec<EpisodeRecord>,
    #[serde(default)]
    evaluations: Vec<EvalRecord>,
    #[serde(default)]
    best: Option<BestPolicy>,
    arrays: Vec<String>,
}

impl<E: Env> Trainer<E> {
    /// A new run: the agent's networks are initialized from `ChaCha8Rng::seed_from_u64(seed)`.
    pub fn new(env: E, agent_params: DdpgParams, params: TrainParams, seed: u64) -> Result<Self> {
        params.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let agent = Agent::new(agent_params, env.n_obs(), env.n_act(), &mut rng)?;
        Ok(Self::assemble(env, agent, rng, params))
    }

    fn assemble(env: E, agent: Agent, rng: ChaCha8Rng, params: TrainParams) -> Self {
        let (no, na) = (env.n_obs(), env.n_act());
        Trainer {
            env,
            agent,
            rng,
            params,
            log: Vec::new(),
            total_steps: 0,
            evaluations: Vec::new(),
            best: None,
            evaluator: None,
            obs: vec![0.0; no],
            obs2: vec![0.0; no],
            act: vec![0.0; na],
        }
    }

    /// Sets the evaluation callback's evaluator (used when `eval_every > 0`). Set it again after
    /// [`Trainer::resume`]; the best policy and the evaluations so far come from the checkpoint.
    pub fn set_evaluator(&mut self, evaluator: Box<dyn PolicyEvaluator>) {
        self.evaluator = Some(EvaluatorBox(evaluator));
    }

    /// Evaluates the current deterministic policy now (`None` without an evaluator), records it and keeps it if it
    /// is the best so far.
    pub fn evaluate_now(&mut self) -> Result<Option<EvalRecord>> {
        let Some(ev) = self.evaluator.as_mut() else {
            return Ok(None);
        };
        let policy = Policy::from_agent(&self.agent);
        let summary = ev.0.evaluate(&policy)?;
        let episode = self.log.len();
        let best = self.best.as_ref().is_none_or(|b| summary.is_better_than(&b.summary));
        if best {
            self.best = Some(BestPolicy {
                episode,
                summary,
                policy,
            });
        }
        let rec = EvalRecord {
            episode,
            total_steps: self.total_steps,
            summary,
            best,
        };
        self.evaluations.push(rec.clone());
        Ok(Some(rec))
    }

    fn evaluate_and_write(&mut self, out_dir: Option<&Path>) -> Result<()> {
        if let Some(rec) = self.evaluate_now()? {
            if let Some(dir) = out_dir {
                append_eval(&dir.join("eval.csv"), &rec)?;
                if rec.best {
                    self.write_policy(&dir.join("policy.json"))?;
                }
            }
        }
        Ok(())
    }

    fn evaluating(&self) -> bool {
        self.params.eval_every > 0 && self.evaluator.is_some()
    }

    /// Runs one exploring, learning episode and logs it.
    pub fn run_episode(&mut self) -> Result<EpisodeRecord> {
        self.env.reset(&mut self.rng, &mut self.obs)?;
        self.agent.noise.reset();
        let mut reward = 0.0;
        let mut steps = 0;
        let mut terminated = false;
        let (mut loss_sum, mut n_loss) = (0.0, 0usize);
        for _ in 0..self.env.max_steps() {
            self.agent.explore(&self.obs, &mut self.rng, &mut self.act);
            let st = self.env.step(&self.act, &mut self.obs2)?;
            self.agent
                .remember(&self.obs, &self.act, st.reward, &self.obs2, st.terminated);
            if let Some(u) = self.agent.update(&mut self.rng) {
                loss_sum += u.critic_loss;
                n_loss += 1;
            }
            std::mem::swap(&mut self.obs, &mut self.obs2);
            reward += st.reward;
            steps += 1;
            self.total_steps += 1;
            if st.terminated || st.truncated {
                terminated = st.terminated;
                break;
            }
        }
        if !reward.is_finite() {
            return Err(RlError::NonFinite {
                what: format!("reward of episode {}", self.log.len() + 1),
                value: reward,
            });
        }
        let w = self.params.window;
        let start = self.log.len().saturating_sub(w - 1);
        let sum: f64 = self.log[start..].iter().map(|r| r.reward).sum::<f64>() + reward;
        let n = self.log.len() - start + 1;
        let rec = EpisodeRecord {
            episode: self.log.len() + 1,
            steps,
            reward,
            average_reward: sum / n as f64,
            terminated,
            total_steps: self.total_steps,
            critic_loss: if n_loss > 0 { loss_sum / n_loss as f64 } else { f64::NAN },
        };
        self.log.push(rec.clone());
        Ok(rec)
    }

    /// Whether a stop criterion holds for the log so far.
    pub fn stop_reason(&self) -> Option<StopReason> {
        if let (Some(target), Some(last)) = (self.params.stop_average_reward, self.log.last()) {
            if last.average_reward >= target {
                return Some(StopReason::AverageReward(last.average_reward));
            }
        }
        if self.log.len() >= self.params.max_episodes {
            return Some(StopReason::MaxEpisodes);
        }
        None
    }

    /// Trains until a stop criterion (or the call's episode budget), writing logs and checkpoints.
    pub fn train(&mut self, opts: &RunOptions) -> Result<StopReason> {
        self.train_until(opts, &std::sync::atomic::AtomicBool::new(false))
    }

    /// [`Trainer::train`] with a stop request (the command line's Ctrl-C handler sets it): checked after every
    /// episode; once set, the run ends with [`StopReason::Interrupted`] and writes what it did (checkpoint, log,
    /// policy) as a finished run does, without the final evaluation, so `--resume` continues from there.
    pub fn train_until(&mut self, opts: &RunOptions, stop: &std::sync::atomic::AtomicBool) -> Result<StopReason> {
        if let Some(dir) = &opts.out_dir {
            std::fs::create_dir_all(dir).map_err(|e| RlError::io(dir, e))?;
            write_log(&dir.join("log.csv"), &self.log)?;
            if self.evaluating() {
                write_evals(&dir.join("eval.csv"), &self.evaluations)?;
            }
        }
        let bar = if opts.progress {
            let b = indicatif::ProgressBar::new(self.params.max_episodes as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} episodes [{elapsed_precise}] {msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.set_position(self.log.len() as u64);
            b
        } else {
            indicatif::ProgressBar::hidden()
        };
        let mut done_here = 0usize;
        let reason = loop {
            if let Some(r) = self.stop_reason() {
                break r;
            }
            if opts.episode_budget.is_some_and(|b| done_here >= b) {
                break StopReason::Budget;
            }
            if stop.load(std::sync::atomic::Ordering::SeqCst) {
                break StopReason::Interrupted;
            }
            let rec = self.run_episode()?;
            done_here += 1;
            bar.set_position(rec.episode as u64);
            bar.set_message(format!(
                "episode {} reward {:.1} average {:.1}{}",
                rec.episode,
                rec.reward,
                rec.average_reward,
                if rec.terminated { " (terminated)" } else { "" }
            ));
            if let Some(dir) = &opts.out_dir {
                append_log(&dir.join("log.csv"), &rec)?;
            }
            if self.evaluating() && rec.episode % self.params.eval_every == 0 {
                self.evaluate_and_write(opts.out_dir.as_deref())?;
            }
            if let Some(dir) = &opts.out_dir {
                if rec.episode % self.params.checkpoint_every == 0 {
                    self.save_checkpoint(&dir.join("checkpoint.bin"))?;
                    self.write_policy(&dir.join("policy.json"))?;
                }
            }
        };
        bar.finish_and_clear();
        // A spent budget stands for a killed run: what survives is the last periodic checkpoint.
        if reason != StopReason::Budget {
            if reason != StopReason::Interrupted
                && self.evaluating()
                && self.evaluations.last().is_none_or(|e| e.episode != self.log.len())
            {
                self.evaluate_and_write(opts.out_dir.as_deref())?;
            }
            if let Some(dir) = &opts.out_dir {
                self.save_checkpoint(&dir.join("checkpoint.bin"))?;
                self.write_policy(&dir.join("policy.json"))?;
                write_log(&dir.join("log.csv"), &self.log)?;
            }
        }
        Ok(reason)
    }

    /// The current actor as a stand-alone policy.
    pub fn policy(&self) -> Policy {
        Policy::from_agent(&self.agent)
    }

    /// The policy a run delivers: the best evaluated one when there is one, else the current actor.
    pub fn selected_policy(&self) -> Policy {
        match &self.best {
            Some(b) => b.policy.clone(),
            None => self.policy(),
        }
    }

    /// Writes the selected policy ([`Trainer::selected_policy`]) to `path` atomically; with evaluation on, also
    /// the current actor as `policy_final.json` beside it.
    pub fn write_policy(&self, path: &Path) -> Result<()> {
        let write = |p: &Path, pol: &Policy| {
            let s = serde_json::to_vec_pretty(pol).map_err(|e| RlError::Checkpoint {
                path: p.display().to_string(),
                reason: e.to_string(),
            })?;
            write_atomic(p, &s)
        };
        write(path, &self.selected_policy())?;
        if self.evaluating() {
            write(&path.with_file_name("policy_final.json"), &self.policy())?;
        }
        Ok(())
    }

    /// Writes a checkpoint atomically (temporary file, then rename).
    pub fn save_checkpoint(&self, path: &Path) -> Result<()> {
        let a = &self.agent;
        let mut names = Vec::new();
        let mut arrays: Vec<&[f64]> = Vec::new();
        let mut nets = vec![("actor", &a.actor), ("critic", &a.critic)];
        if let Some(c2) = &a.critic2 {
            nets.push(("critic2", c2));
        }
        for (n, st) in &nets {
            for (k, v) in [
                ("params", &st.params),
                ("target", &st.target),
                ("m", &st.adam.m),
                ("v", &st.adam.v),
            ] {
                names.push(format!("{n}.{k}"));
                arrays.push(v);
            }
        }
        for (k, v) in ["obs", "act", "rew", "next_obs", "terminal"]
            .iter()
            .zip(a.buffer.arrays())
        {
            names.push(format!("buffer.{k}"));
            arrays.push(v);
        }
        let header = Header {
            format: FORMAT.into(),
            agent_params: a.params().clone(),
            train_params: self.params.clone(),
            n_obs: a.n_obs(),
            n_act: a.n_act(),
            total_steps: self.total_steps,
            updates: a.updates,
            rng_seed: self.rng.get_seed().to_vec(),
            rng_stream: self.rng.get_stream(),
            rng_word_pos: self.rng.get_word_pos().to_string(),
            adam_t: nets.iter().map(|(_, s)| s.adam.t).collect(),
            noise: a.noise.clone(),
            buffer_capacity: a.buffer.capacity(),
            buffer_head: a.buffer.head(),
            log: self.log.clone(),
            evaluations: self.evaluations.clone(),
            best: self.best.clone(),
            arrays: names,
        };
        let hj = serde_json::to_vec(&header).map_err(|e| RlError::Checkpoint {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        let total: usize = arrays.iter().map(|v| 8 + 8 * v.len()).sum::<usize>() + 16 + hj.len();
        let mut bytes = Vec::with_capacity(total);
        bytes.extend_from_slice(&(hj.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&hj);
        bytes.extend_from_slice(&(arrays.len() as u64).to_le_bytes());
        for v in arrays {
            bytes.extend_from_slice(&(v.len() as u64).to_le_bytes());
            for x in v {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        write_atomic(path, &bytes)
    }

    /// Continues a run from its checkpoint; `env` must be the environment the run was started with.
    /// `params` replaces the training options (for example a larger `max_episodes`); `None` keeps them.
    pub fn resume(env: E, path: &Path, params: Option<TrainParams>) -> Result<Self> {
        let err = |reason: String| RlError::Checkpoint {
            path: path.display().to_string(),
            reason,
        };
        let mut bytes = Vec::new();
        File::open(path)
            .and_then(|mut f| f.read_to_end(&mut bytes))
            .map_err(|e| RlError::io(path, e))?;
        let mut pos = 0usize;
        let take_u64 = |pos: &mut usize| -> Result<u64> {
            let s = bytes.get(*pos..*pos + 8).ok_or_else(|| err("truncated file".into()))?;
            *pos += 8;
            Ok(u64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
        };
        let hl = take_u64(&mut pos)? as usize;
        let hb = pos
            .checked_add(hl)
            .and_then(|end| bytes.get(pos..end))
            .ok_or_else(|| err("truncated header".into()))?;
        let header: Header = serde_json::from_slice(hb).map_err(|e| err(format!("header: {e}")))?;
        pos += hl;
        if header.format != FORMAT {
            return Err(err(format!("format {:?}, expected {FORMAT:?}", header.format)));
        }
        if header.n_obs != env.n_obs() || header.n_act != env.n_act() {
            return Err(err(format!(
                "made for {}x{} observations x actions, environment has {}x{}",
                header.n_obs,
                header.n_act,
                env.n_obs(),
                env.n_act()
            )));
        }
        let n_arrays = take_u64(&mut pos)? as usize;
        if n_arrays != header.arrays.len() {
            return Err(err("array count mismatch".into()));
        }
        let mut arrays = Vec::with_capacity(n_arrays);
        for _ in 0..n_arrays {
            let n = take_u64(&mut pos)? as usize;
            let s = n
                .checked_mul(8)
                .and_then(|len| pos.checked_add(len))
                .and_then(|end| bytes.get(pos..end))
                .ok_or_else(|| err("truncated array".into()))?;
            arrays.push(
                s.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
                    .collect::<Vec<f64>>(),
            );
            pos += 8 * n;
        }
        let seed: [u8; 32] = header
            .rng_seed
            .as_slice()
            .try_into()
            .map_err(|_| err("rng seed length".into()))?;
        let word_pos: u128 = header
            .rng_word_pos
            .parse()
            .map_err(|_| err("rng word position".into()))?;
        // Rebuild the agent with its structure, then overwrite its state.
        let mut scratch_rng = ChaCha8Rng::seed_from_u64(0);
        let mut agent = Agent::new(
            header.agent_params.clone(),
            header.n_obs,
            header.n_act,
            &mut scratch_rng,
        )?;
        let mut it = arrays.into_iter();
        let mut next = |name: &str, len: Option<usize>| -> Result<Vec<f64>> {
            let v = it.next().ok_or_else(|| err(format!("missing array {name}")))?;
            if let Some(l) = len {
                if v.len() != l {
                    return Err(err(format!("array {name} has {} values, expected {l}", v.len())));
                }
            }
            Ok(v)
        };
        let mut states = vec![&mut agent.actor, &mut agent.critic];
        if let Some(c2) = agent.critic2.as_mut() {
            states.push(c2);
        }
        if states.len() != header.adam_t.len() {
            return Err(err("network count mismatch".into()));
        }
        for (st, &t) in states.into_iter().zip(&header.adam_t) {
            let n = st.params.len();
            st.params = next("params", Some(n))?;
            st.target = next("target", Some(n))?;
            let m = next("m", Some(n))?;
            let v = next("v", Some(n))?;
            st.adam = Adam {
                params: st.adam.params,
                m,
                v,
                t,
            };
        }
        let buf = [
            next("obs", None)?,
            next("act", None)?,
            next("rew", None)?,
            next("next_obs", None)?,
            next("terminal", None)?,
        ];
        agent.buffer = ReplayBuffer::from_arrays(
            header.buffer_capacity,
            header.n_obs,
            header.n_act,
            header.buffer_head,
            buf,
        )?;
        agent.noise = header.noise.clone();
        agent.updates = header.updates;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(header.rng_stream);
        rng.set_word_pos(word_pos);
        let params = params.unwrap_or(header.train_params);
        params.validate()?;
        let mut t = Self::assemble(env, agent, rng, params);
        t.log = header.log;
        t.total_steps = header.total_steps;
        t.evaluations = header.evaluations;
        t.best = header.best;
        Ok(t)
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = File::create(&tmp).map_err(|e| RlError::io(&tmp, e))?;
        f.write_all(bytes).map_err(|e| RlError::io(&tmp, e))?;
        f.sync_all().map_err(|e| RlError::io(&tmp, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| RlError::io(path, e))
}

const LOG_HEADER: &str = "episode,steps,reward,average_reward,terminated,total_steps,critic_loss\n";

fn log_row(r: &EpisodeRecord) -> String {
    format!(
        "{},{},{},{},{},{},{}\n",
        r.episode, r.steps, r.reward, r.average_reward, r.terminated as u8, r.total_steps, r.critic_loss
    )
}

fn write_log(path: &Path, log: &[EpisodeRecord]) -> Result<()> {
    let mut s = String::from(LOG_HEADER);
    for r in log {
        s.push_str(&log_row(r));
    }
    write_atomic(path, s.as_bytes())
}

fn append_log(path: &Path, r: &EpisodeRecord) -> Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(|e| RlError::io(path, e))?;
    f.write_all(log_row(r).as_bytes()).map_err(|e| RlError::io(path, e))
}

const EVAL_HEADER: &str = "episode,total_steps,terminations,mean_steady_state_error_pct,max_steady_state_error_pct,\
mean_iae,mean_overshoot_pct,best\n";

fn eval_row(r: &EvalRecord) -> String {
    let s = &r.summary;
    format!(
        "{},{},{},{},{},{},{},{}\n",
        r.episode,
        r.total_steps,
        s.terminations,
        s.mean_steady_state_error_pct,
        s.max_steady_state_error_pct,
        s.mean_iae,
        s.mean_overshoot_pct,
        r.best as u8
    )
}

fn write_evals(path: &Path, evals: &[EvalRecord]) -> Result<()> {
    let mut s = String::from(EVAL_HEADER);
    for r in evals {
        s.push_str(&eval_row(r));
    }
    write_atomic(path, s.as_bytes())
}

fn append_eval(path: &Path, r: &EvalRecord) -> Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(|e| RlError::io(path, e))?;
    f.write_all(eval_row(r).as_bytes()).map_err(|e| RlError::io(path, e))
}
