//! Time and frequency responses.
//!
//! - [`time`]: step, impulse, initial-condition and forced (lsim) responses, exact on their grids, with an
//!   automatic horizon;
//! - [`stepinfo`]: MATLAB's step-response characteristics, located between samples;
//! - [`freq`]: frequency response, Bode, Nyquist, frequency grids;
//! - [`margins`]: gain/phase/stability margins (all crossings), sensitivity peaks, disk margin;
//! - [`rlocus`]: root locus with continuous branches and an adaptive gain grid, pole-zero maps.

mod cplx;
pub mod freq;
pub mod margins;
pub mod rlocus;
mod scalar;
pub mod stepinfo;
pub mod time;

pub use freq::{bode, bode_tf, freqresp, freqresp_tf, Bode, FreqResponse, Nyquist};
pub use margins::{AllMargins, DiskMargin, Margins, SensitivityPeaks};
pub use stepinfo::{StepInfo, StepInfoOptions};
pub use time::{impulse, initial, lsim, step, ChannelResponse, Hold, TimeResponse};
