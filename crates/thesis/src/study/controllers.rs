//! The controllers the study compares on each plant, and their per-plant design choices.
//!
//! - PID: `pidtune`'s PIDF (60° phase margin) on the plant's linear model in MPa, run by `DiscretePid` at the
//!   environment's sample time with its voltage limits and clamping anti-windup ([`tuned_pid`]);
//! - LQG: `cefas-control`'s one tracking LQG ([`TrackingLqgController`]: LQI + predictor Kalman filter, balanced
//!   coordinates, operating point, conditional-integration anti-windup) on the same model, with the weights of
//!   [`lqg_weights`];
//! - the learned policy: `cefas_rl::PolicyRuntime`, which implements `Controller` in its own crate.
//!
//! The linear model is the registry's ([`cefas_plant::registry::PlantEntry::linear_model`]) times the
//! environment's output gain, so that every controller sees MPa.

use anyhow::Result;
use cefas_control::{
    pidtune, AntiWindup, Controller, DiscretePid, DiscretePidParams, LqgWeights, OperatingPoint, PidGains, PidType,
    TrackingLqgController, TuneOptions,
};
use cefas_lti::Tf;
use cefas_rl::{EnvParams, Policy, PolicyRuntime};

use super::plants::study_plant;

/// The LQG weights of each plant, chosen so that every loop settles within its horizon without long
/// saturation (docs/validation.md, RL section).
pub fn lqg_weights(plant: &str) -> LqgWeights {
    let w = LqgWeights::default();
    match plant {
        "tf051" => LqgWeights { q_i: 0.1, r: 10.0, ..w },
        // r = 1e9 per V² (1e3 per mV²) keeps the loop stable over the line's 15x rise of gain from 50 to 20 MPa
        "line" => LqgWeights {
            r: 1e3,
            input_unit: 1e-3,
            ..w
        },
        _ => w,
    }
}

/// The linear model controllers are designed on, in MPa per V (the registry's model times the environment's
/// output gain), its operating point, and how it was obtained.
pub fn linear_model_mpa(plant: &str, env: &EnvParams) -> Result<(Tf, OperatingPoint, String)> {
    let m = study_plant(plant)?.linear_model()?;
    let op = OperatingPoint {
        u0: m.u0,
        y0: m.y0 * env.output_gain,
    };
    Ok((m.tf.scaled(env.output_gain), op, m.note))
}

/// The comparison PID of a linear model `g`: `pidtune` PIDF (60° phase margin) run at the environment's sample
/// time, with its voltage limits and clamping anti-windup; `Err` when `pidtune` finds no controller.
pub fn tuned_pid(g: &Tf, env: &EnvParams) -> Result<(DiscretePid, PidGains)> {
    let tuned = pidtune(g, PidType::PIDF, &TuneOptions::default())?;
    let p = DiscretePidParams::new(tuned.gains, env.sample_time)
        .limits(env.u_min, env.u_max)
        .anti_windup(AntiWindup::Clamping);
    Ok((DiscretePid::new(p)?, tuned.gains))
}

/// One controller of the comparison.
pub struct StudyController {
    /// Short name (`pid`, `lqg`, `ddpg`, `td3`).
    pub name: String,
    /// Name for tables and legends (`PID`, `LQG`, `RL (DDPG)`, `RL (TD3)`).
    pub label: String,
    /// The runtime.
    pub controller: Box<dyn Controller>,
    /// How it was designed, in words with its figures.
    pub note: String,
}

/// A trained policy to compare, with the environment it was trained under.
#[derive(Debug, Clone)]
pub struct PolicyUnderTest {
    /// Short name (`ddpg` or `td3`).
    pub name: String,
    /// The actor.
    pub policy: Policy,
    /// Its training environment (observation and action scaling).
    pub env: EnvParams,
    /// Where it comes from.
    pub note: String,
}

/// The controllers compared on `plant` under `env`: the policy first (when given), then PID and LQG. A design
/// that fails, or both where the plant has no linear model, is listed in the second vector with its reason
/// instead.
pub fn suite(
    plant: &str,
    env: &EnvParams,
    policy: Option<&PolicyUnderTest>,
) -> Result<(Vec<StudyController>, Vec<String>)> {
    let mut out = Vec::new();
    let mut missing = Vec::new();
    if let Some(p) = policy {
        out.push(StudyController {
            name: p.name.clone(),
            label: format!("RL ({})", p.name.to_uppercase()),
            controller: Box::new(PolicyRuntime::new(p.policy.clone(), p.env.clone())?),
            note: p.note.clone(),
        });
    }
    // a plant without a linear model (the dynamic line's pressure loop) is compared on the policy alone
    let (g, op, what) = match linear_model_mpa(plant, env) {
        Ok(m) => m,
        Err(e) => {
            let why = format!("{e:#}");
            missing.push(format!("pid: {why}"));
            missing.push(format!("lqg: {why}"));
            return Ok((out, missing));
        }
    };
    match tuned_pid(&g, env) {
        Ok((pid, k)) => out.push(StudyController {
            name: "pid".into(),
            label: "PID".into(),
            controller: Box::new(pid),
            note: format!(
                "pidtune PIDF on the {what} (MPa): kp {:.4e}, ki {:.4e}, kd {:.4e}, tf {:.4e}",
                k.kp, k.ki, k.kd, k.tf
            ),
        }),
        Err(e) => missing.push(format!(
            "pid: {}",
            format!("{e:#}").split(';').next().unwrap_or_default()
        )),
    }
    let w = lqg_weights(plant);
    let lqg = cefas_lti::convert::tf2ss(&g)
        .map_err(anyhow::Error::from)
        .and_then(|sys| Ok(TrackingLqgController::design(&sys, env.sample_time, &w, op)?));
    match lqg {
        Ok(c) => out.push(StudyController {
            name: "lqg".into(),
            label: "LQG".into(),
            controller: Box::new(c),
            note: format!(
                "tracking LQG (LQI + Kalman; {what}; Ts {} s): q_y {:e}, q_i {:e}, r {:e} per ({:e} V)², qn {:e}, rn {:e}",
                env.sample_time, w.q_y, w.q_i, w.r, w.input_unit, w.qn, w.rn
            ),
        }),
        Err(e) => missing.push(format!("lqg: {e:#}")),
    }
    Ok((out, missing))
}
