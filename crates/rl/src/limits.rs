//! Upper bounds on the sizes a configuration (or a checkpoint header) may ask for, so that what is given either
//! finishes and fits in memory or is refused with the field and the limit named. The thesis' settings are far
//! below each (2000 steps per episode, widths of 3 to 50, minibatch 64, a buffer of 10^6, 40 to 5000 episodes).

use crate::error::{Result, RlError};

/// Most steps in one episode (`final_time / sample_time`).
pub const MAX_EPISODE_STEPS: usize = 1_000_000;
/// Widest hidden layer.
pub const MAX_LAYER_WIDTH: usize = 4096;
/// Most hidden layers of one network path.
pub const MAX_LAYERS: usize = 16;
/// Largest minibatch.
pub const MAX_MINIBATCH: usize = 65_536;
/// Largest replay buffer (transitions).
pub const MAX_BUFFER_LENGTH: usize = 10_000_000;
/// Most episodes of one training run (it shows progress and can be interrupted).
pub const MAX_EPISODES: usize = 10_000_000;
/// Most references of one evaluation set.
pub const MAX_EVAL_REFERENCES: usize = 10_000;

/// Refuses `value > max` for `field`.
pub fn at_most(field: &str, value: usize, max: usize) -> Result<()> {
    if value > max {
        return Err(RlError::invalid(field, value, &format!("at most {max}")));
    }
    Ok(())
}

/// Refuses hidden-layer lists longer than [`MAX_LAYERS`] or wider than [`MAX_LAYER_WIDTH`].
pub fn check_layers(field: &str, widths: &[usize]) -> Result<()> {
    at_most(&format!("{field} (layers)"), widths.len(), MAX_LAYERS)?;
    for w in widths {
        at_most(field, *w, MAX_LAYER_WIDTH)?;
    }
    Ok(())
}
