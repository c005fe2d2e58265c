//! Order sweeps: estimate `tf{p}{z}` for every `(poles, zeros)` pair, validate, cross-validate on further data
//! sets and rank by validation fit (the thesis' tables 3.4 and 5.1; MATLAB's `tfest` loop of script B.5).

use cefas_lti::Tf;
use serde::Serialize;

use crate::compare::compare_tf;
use crate::data::IdData;
use crate::error::{Result, SysidError};
use crate::tfest::{tfest, TfestOptions};

/// Options of [`sweep`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Pole counts tried (inclusive range).
    pub poles: std::ops::RangeInclusive<usize>,
    /// Largest number of zeros (`None`: up to `poles - 1`).
    pub max_zeros: Option<usize>,
    /// Estimation options of every fit.
    pub tfest: TfestOptions,
    /// Name prefix: `tf` + zone tag, e.g. `"tf0"` for the thesis' (0,0) zone.
    pub prefix: String,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            poles: 1..=7,
            max_zeros: None,
            tfest: TfestOptions::default(),
            prefix: "tf".into(),
        }
    }
}

/// One row of the ranked table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// `tf{p}{z}`.
    pub name: String,
    /// Poles.
    pub n_poles: usize,
    /// Zeros.
    pub n_zeros: usize,
    /// Input delay (samples).
    pub delay: usize,
    /// Fit (%) on the estimation data.
    pub fit_estimation: f64,
    /// Fit (%) on the validation data.
    pub fit_validation: f64,
    /// Fits (%) on the extra cross-validation sets, in the order given.
    pub fit_cross: Vec<f64>,
    /// MSE on the estimation data.
    pub mse: f64,
    /// FPE on the estimation data.
    pub fpe: f64,
    /// Raw AIC on the estimation data.
    pub aic: f64,
    /// Whether all poles are in the open left half plane.
    pub stable: bool,
    /// The model numerator (descending powers of `s`).
    pub num: Vec<f64>,
    /// The model denominator.
    pub den: Vec<f64>,
}

impl SweepRow {
    /// The model.
    pub fn model(&self) -> Result<Tf> {
        Ok(Tf::new(&self.num, &self.den)?)
    }
}

/// Estimates every `(p, z)` model on `est`, validates on `val` and on each of `cross`, ranks by validation fit
/// (best first). Orders whose estimation fails are skipped; an empty result is an error.
pub fn sweep(est: &IdData, val: &IdData, cross: &[&IdData], opts: &SweepOptions) -> Result<Vec<SweepRow>> {
    Ok(sweep_until(est, val, cross, opts, &std::sync::atomic::AtomicBool::new(false))?.0)
}

/// [`sweep`] that stops early when `stop` is set (the command line's Ctrl-C): checked before each fit; returns
/// the ranked rows of the fits done and whether it stopped early.
pub fn sweep_until(
    est: &IdData,
    val: &IdData,
    cross: &[&IdData],
    opts: &SweepOptions,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<(Vec<SweepRow>, bool)> {
    let mut rows = vec![];
    let mut last_err = None;
    let mut stopped = false;
    'orders: for p in opts.poles.clone() {
        let zmax = opts.max_zeros.map_or(p - 1, |z| z.min(p - 1));
        for z in 0..=zmax {
            if stop.load(std::sync::atomic::Ordering::SeqCst) {
                stopped = true;
                break 'orders;
            }
            let e = match tfest(est, p, z, &opts.tfest) {
                Ok(e) => e,
                Err(err) => {
                    last_err = Some(err);
                    continue;
                }
            };
            let ic = opts.tfest.initial_condition;
            let np = p + z + 1;
            let v = compare_tf(&e.model, e.delay, val, ic, np)?;
            let fit_cross = cross
                .iter()
                .map(|d| Ok(compare_tf(&e.model, e.delay, d, ic, np)?.metrics.fit))
                .collect::<Result<Vec<f64>>>()?;
            rows.push(SweepRow {
                name: format!("{}{p}{z}", opts.prefix),
                n_poles: p,
                n_zeros: z,
                delay: e.delay,
                fit_estimation: e.metrics.fit,
                fit_validation: v.metrics.fit,
                fit_cross,
                mse: e.metrics.mse,
                fpe: e.metrics.fpe,
                aic: e.metrics.aic,
                stable: e.model.is_stable().unwrap_or(false),
                num: e.model.num().to_vec(),
                den: e.model.den().to_vec(),
            });
        }
    }
    if rows.is_empty() && !stopped {
        return Err(last_err.unwrap_or_else(|| SysidError::param("poles", "empty", "no order to try")));
    }
    rows.sort_by(|a, b| b.fit_validation.total_cmp(&a.fit_validation));
    Ok((rows, stopped))
}
