//! # cefas-rl: the thesis' reinforcement-learning controller
//!
//! Section 4.4, 5.3 and script B.6 of the thesis: a DDPG agent (Lillicrap et al. 2016) learns to regulate the
//! roll pressure with the shaped reward of eq. 4.1. This crate holds
//! - [`env`]: the [`Env`](env::Env) contract and the thesis environment over any [`cefas_lti::Plant`];
//! - [`mlp`]: small networks with exact gradients and preallocated buffers (the thesis' actor and critic);
//! - [`adam`], [`replay`], [`noise`]: Adam with gradient clipping, the replay buffer, Ornstein-Uhlenbeck noise;
//! - [`ddpg`] and [`td3`]: the agent and its parameter struct, TD3 as an option;
//! - [`train`]: episodes, stop criteria, logs, checkpoints and bit-identical resumption;
//! - [`evaluate`]: deterministic rollouts and their metrics, the evaluation callback's evaluator;
//!
//! It depends on `cefas-lti` and `cefas-control` and knows no plant by name: plants come in through the `Plant`
//! trait, the trained policy runs as a `Controller` in `cefas-control`'s one closed loop, and the per-plant
//! presets live in the study (`cefas-thesis`).
#![doc = include_str!("../README.md")]

pub mod adam;
pub mod bench;
pub mod ddpg;
pub mod env;
pub mod error;
pub mod evaluate;
pub mod limits;
pub mod mlp;
pub mod noise;
pub mod replay;
pub mod td3;
pub mod train;

pub use ddpg::{Agent, Algorithm, DdpgParams};
pub use env::{Env, EnvParams, RewardParams, StepResult, ThesisEnv};
pub use error::{Result, RlError};
pub use evaluate::{Policy, PolicyEvaluator, PolicyRuntime, ThesisEvaluator};
pub use train::{RunOptions, StopReason, TrainParams, Trainer};
