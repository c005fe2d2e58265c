//! Controllers side by side on one plant: the computation behind `cefas evaluate` and the report's
//! comparison section (one function, so both print the same figures for the same question).
//!
//! Every controller runs in the one closed loop of `cefas-control` with the plant's loop settings
//! ([`super::plants::evaluation_env`]: sample time, voltage limits, output in MPa, termination band) over the
//! plant's time scale, once per reference; references are drawn uniformly from the plant's reference range with
//! `ChaCha8Rng::seed_from_u64(seed)`. Figures are `cefas-control`'s [`TrackingMetrics`].

use anyhow::{Context, Result};
use cefas_control::metrics::summarize;
use cefas_control::{SimResult, TrackingMetrics, TrackingSummary};
use cefas_rl::evaluate::{references, rollout};
use rand::SeedableRng;

use super::controllers::{suite, PolicyUnderTest};
use super::plants::{evaluation_env, study_plant};

/// One controller's figures on the references.
#[derive(Debug, Clone)]
pub struct ControllerEvaluation {
    /// Short name (`pid`, `lqg`, `ddpg`, `td3`).
    pub name: String,
    /// Name for tables and legends (`PID`, `LQG`, `RL (DDPG)`).
    pub label: String,
    /// How it was designed.
    pub note: String,
    /// One entry per reference.
    pub metrics: Vec<TrackingMetrics>,
    /// Their summary.
    pub summary: TrackingSummary,
    /// The run at the middle of the reference range (for figures).
    pub trajectory: SimResult,
}

/// The comparison on one plant.
#[derive(Debug, Clone)]
pub struct PlantEvaluation {
    /// The plant.
    pub plant: String,
    /// Horizon of every run (s): the plant's time scale.
    pub horizon_s: f64,
    /// The references.
    pub references: Vec<f64>,
    /// The middle of the reference range (the trajectory of each controller is recorded there).
    pub middle_reference: f64,
    /// Each controller's figures.
    pub controllers: Vec<ControllerEvaluation>,
    /// Controllers that could not be designed, with the reason.
    pub missing: Vec<String>,
}

/// The references of an evaluation on `plant`: `n` draws from its reference range with `seed`.
pub fn evaluation_references(plant: &str, n: usize, seed: u64) -> Result<Vec<f64>> {
    let env = evaluation_env(plant)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    Ok(references(&env, n, &mut rng))
}

/// Runs the policy (when given), PID and LQG on `plant` at `n` references drawn with `seed`.
pub fn evaluate_controllers(
    plant: &str,
    n: usize,
    seed: u64,
    policy: Option<&PolicyUnderTest>,
) -> Result<PlantEvaluation> {
    if n == 0 {
        return Err(anyhow::Error::new(crate::InputError(
            "references: must be at least 1".into(),
        )));
    }
    let entry = study_plant(plant)?;
    let env = evaluation_env(plant)?;
    let refs = evaluation_references(plant, n, seed)?;
    let r_mid = 0.5 * (env.reference_min + env.reference_max);
    let (ctrls, missing) = suite(plant, &env, policy)?;
    let mut controllers = Vec::new();
    for mut c in ctrls {
        let mut pl = entry.build()?;
        let mut ms = Vec::with_capacity(refs.len());
        for &r in &refs {
            let run = rollout(&mut pl, c.controller.as_mut(), &env, r, None)
                .with_context(|| format!("{} at reference {r:.2}", c.name))?;
            ms.push(run.tracking(0)?);
        }
        let trajectory = rollout(&mut pl, c.controller.as_mut(), &env, r_mid, None)
            .with_context(|| format!("{} at reference {r_mid:.2}", c.name))?;
        controllers.push(ControllerEvaluation {
            summary: summarize(&ms),
            name: c.name,
            label: c.label,
            note: c.note,
            metrics: ms,
            trajectory,
        });
    }
    Ok(PlantEvaluation {
        plant: plant.into(),
        horizon_s: env.final_time,
        references: refs,
        middle_reference: r_mid,
        controllers,
        missing,
    })
}
