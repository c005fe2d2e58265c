//! Discrete ARX models by linear least squares (MATLAB `arx`).
//!
//! `A(q) y(k) = B(q) u(k) + e(k)` with `A(q) = 1 + a_1 q^{-1} + ... + a_na q^{-na}` and
//! `B(q) = b_1 q^{-nk} + ... + b_nb q^{-nk-nb+1}`. The regression runs over all experiments from sample
//! `max(na, nk + nb - 1)` on and is solved by column-pivoted QR; the parameter covariance is
//! `σ² (Φ^T Φ)^{-1}`, `σ² = SSE / (N - na - nb)`.

use cefas_lti::{linalg, Mat, Tf};

use crate::data::IdData;
use crate::error::{Result, SysidError};
use crate::fit::{metrics, FitMetrics};
use crate::lsq::lstsq;

/// An estimated ARX model.
#[derive(Debug, Clone, PartialEq)]
pub struct ArxModel {
    /// `[1, a_1 .. a_na]`.
    pub a: Vec<f64>,
    /// `[b_1 .. b_nb]`.
    pub b: Vec<f64>,
    /// Input delay `nk` in samples.
    pub nk: usize,
    /// Sample time.
    pub ts: f64,
    /// Standard errors of `[a_1.., b_1..]`.
    pub std_errors: Vec<f64>,
    /// Noise variance estimate.
    pub noise_variance: f64,
    /// Fit figures of the one-step-ahead prediction on the estimation data.
    pub metrics: FitMetrics,
}

/// Filters `x` by `b(q^-1)/a(q^-1)` (`a[0] = 1`, coefficients of `q^0, q^-1, ...`), zero initial state.
pub fn lfilter(b: &[f64], a: &[f64], x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; x.len()];
    for k in 0..x.len() {
        let mut s = 0.0;
        for (i, bi) in b.iter().enumerate() {
            if k >= i {
                s += bi * x[k - i];
            }
        }
        for (j, aj) in a.iter().enumerate().skip(1) {
            if k >= j {
                s -= aj * y[k - j];
            }
        }
        y[k] = s / a[0];
    }
    y
}

impl ArxModel {
    /// `B(q)` as coefficients of `q^0, q^-1, ...` (with the `nk` leading zeros).
    pub fn b_full(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.nk];
        v.extend_from_slice(&self.b);
        v
    }

    /// The discrete transfer function `B(z)/A(z)` in descending powers of `z`.
    pub fn to_tf(&self) -> Result<Tf> {
        let bf = self.b_full();
        let l = self.a.len().max(bf.len());
        let mut num = bf.clone();
        num.resize(l, 0.0);
        let mut den = self.a.clone();
        den.resize(l, 0.0);
        Ok(Tf::discrete(&num, &den, self.ts)?)
    }

    /// Simulated output for input `u` (zero initial state).
    pub fn simulate(&self, u: &[f64]) -> Vec<f64> {
        lfilter(&self.b_full(), &self.a, u)
    }

    /// `k`-step-ahead prediction of `y` (`k = 1` the one-step predictor; measured outputs up to `t - k`).
    pub fn predict(&self, y: &[f64], u: &[f64], k: usize) -> Vec<f64> {
        let n = y.len();
        let bf = self.b_full();
        let na = self.a.len() - 1;
        let k = k.max(1);
        let mut out = vec![0.0; n];
        for t in 0..n {
            // Iterate the model from t - k + 1 to t using measured y before t - k + 1.
            let start = t.saturating_sub(k - 1);
            let mut yh: Vec<f64> = Vec::with_capacity(k);
            for s in start..=t {
                let mut v = 0.0;
                for (i, bi) in bf.iter().enumerate() {
                    if s >= i {
                        v += bi * u[s - i];
                    }
                }
                for j in 1..=na {
                    if s >= j {
                        let past = s - j;
                        let yv = if past >= start { yh[past - start] } else { y[past] };
                        v -= self.a[j] * yv;
                    }
                }
                yh.push(v);
            }
            out[t] = *yh.last().unwrap_or(&0.0);
        }
        out
    }
}

/// Estimates an ARX model of orders `na`, `nb` (at least 1) and delay `nk` from SISO data.
pub fn arx(data: &IdData, na: usize, nb: usize, nk: usize) -> Result<ArxModel> {
    if data.n_outputs() != 1 || data.n_inputs() != 1 {
        return Err(SysidError::param(
            "data",
            "MIMO",
            "arx needs single-input single-output data",
        ));
    }
    if nb == 0 {
        return Err(SysidError::param("nb", 0, "must be at least 1"));
    }
    let p = na + nb;
    let k0 = na.max(nk + nb - 1);
    let rows: usize = data.experiments().iter().map(|e| e.len().saturating_sub(k0)).sum();
    if rows <= p {
        return Err(SysidError::TooFewSamples {
            what: format!("arx({na}, {nb}, {nk})"),
            needed: p + k0 + 1,
            found: data.total_len(),
        });
    }
    let mut phi = Mat::zeros(rows, p);
    let mut rhs = Vec::with_capacity(rows);
    let mut r = 0;
    for e in data.experiments() {
        let (y, u) = (&e.y[0], &e.u[0]);
        for k in k0..e.len() {
            for i in 0..na {
                phi[(r, i)] = -y[k - 1 - i];
            }
            for i in 0..nb {
                phi[(r, na + i)] = u[k - nk - i];
            }
            rhs.push(y[k]);
            r += 1;
        }
    }
    let (th, _) = lstsq("arx regression", &phi, &rhs)?;
    let pred: Vec<f64> = (0..rows).map(|i| (0..p).map(|j| phi[(i, j)] * th[j]).sum()).collect();
    let sse: f64 = rhs.iter().zip(&pred).map(|(a, b)| (a - b).powi(2)).sum();
    let s2 = sse / (rows - p) as f64;
    let ptp = phi.transpose() * &phi;
    let std_errors = match linalg::inverse(&ptp) {
        Ok(inv) => (0..p).map(|i| (s2 * inv[(i, i)]).max(0.0).sqrt()).collect(),
        Err(_) => vec![f64::NAN; p],
    };
    let mut a = vec![1.0];
    a.extend_from_slice(&th[..na]);
    Ok(ArxModel {
        a,
        b: th[na..].to_vec(),
        nk,
        ts: data.ts(),
        std_errors,
        noise_variance: s2,
        metrics: metrics(&[&rhs], &[&pred], p),
    })
}
