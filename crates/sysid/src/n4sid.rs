//! Subspace identification of discrete state-space models (MOESP and N4SID; MATLAB `n4sid`, SLICOT `IB01AD`).
//!
//! With `s` block rows and `J = N - 2s + 1` columns the block Hankel matrices of inputs and outputs are split into
//! past (`Up`, `Yp`, rows `0..s`) and future (`Uf`, `Yf`, rows `s..2s`). The LQ factorization (QR of the transpose)
//! of `[Uf; Up; Yp; Yf]` gives a lower block-triangular `L`:
//! - **MOESP** (PO-MOESP, Verhaegen 1994): the order and the extended observability matrix come from the SVD of
//!   `L32`, the block of `Yf` against the past data `Wp = [Up; Yp]` after `Uf` is removed.
//!   On the raw hair-dryer data with `s = 15` this reproduces SLICOT `IB01AD` (`METH = 'M'`) to the printed digits.
//! - **N4SID** (Van Overschee & De Moor 1994, weights `W1 = I`, `W2 = I`): SVD of the oblique projection
//!   `Yf /_{Uf} Wp = L32 L22^+ [L21 L22]`.
//!
//! The order is given or chosen at the largest logarithmic gap between consecutive singular values. With
//! `Γ = U_1 S_1^{1/2}`: `C` = first block row, `A = Γ_up^+ Γ_down` (shift invariance). `B`, `D` and the initial state
//! then follow by linear least squares on the simulated output (the method of SLICOT `IB01CD`).

use cefas_lti::{linalg, Mat, Ss};

use crate::data::IdData;
use crate::error::{Result, SysidError};
use crate::fit::{metrics, FitMetrics};
use crate::lsq::lstsq;

/// Subspace weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SubspaceMethod {
    /// PO-MOESP.
    Moesp,
    /// N4SID (unit weights).
    N4sid,
}

/// Options of [`n4sid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct N4sidOptions {
    /// Block rows `s` (must exceed the order).
    pub block_rows: usize,
    /// Model order (`None`: largest logarithmic gap).
    pub order: Option<usize>,
    /// Weighting.
    pub method: SubspaceMethod,
    /// Estimate a feed-through `D` (default true, as SLICOT's example).
    pub feedthrough: bool,
}

impl Default for N4sidOptions {
    fn default() -> Self {
        N4sidOptions {
            block_rows: 15,
            order: None,
            method: SubspaceMethod::Moesp,
            feedthrough: true,
        }
    }
}

/// Result of [`n4sid`].
#[derive(Debug, Clone, PartialEq)]
pub struct N4sidResult {
    /// Singular values for order selection (descending, `s * ny` of them).
    pub singular_values: Vec<f64>,
    /// The order used.
    pub order: usize,
    /// The discrete model.
    pub model: Ss,
    /// Estimated initial state of the first experiment.
    pub x0: Vec<f64>,
    /// Simulation fit figures on the data (first output).
    pub metrics: FitMetrics,
}

/// Order at the largest logarithmic gap of `sv` (ignoring values below `1e-12 sv[0]`), at least 1.
pub fn order_by_gap(sv: &[f64], max_order: usize) -> usize {
    let top = sv.first().copied().unwrap_or(0.0);
    let mut best = (1, f64::NEG_INFINITY);
    for i in 0..sv.len().saturating_sub(1).min(max_order) {
        if sv[i + 1] <= 1e-12 * top {
            if sv[i] > 1e-12 * top && f64::INFINITY > best.1 {
                best = (i + 1, f64::INFINITY);
            }
            break;
        }
        let g = (sv[i] / sv[i + 1]).ln();
        if g > best.1 {
            best = (i + 1, g);
        }
    }
    best.0
}

/// Subspace identification on the first experiment of `data` (all channels).
pub fn n4sid(data: &IdData, opts: &N4sidOptions) -> Result<N4sidResult> {
    let s = opts.block_rows;
    let (m, l) = (data.n_inputs(), data.n_outputs());
    let ex = &data.experiments()[0];
    let n_samp = ex.len();
    if s < 2 {
        return Err(SysidError::param("block_rows", s, "must be at least 2"));
    }
    if n_samp < 2 * s + 2 * s * (m + l) {
        return Err(SysidError::TooFewSamples {
            what: format!("n4sid with {s} block rows"),
            needed: 2 * s + 2 * s * (m + l),
            found: n_samp,
        });
    }
    let j = n_samp - 2 * s + 1;
    let rows = 2 * s * (m + l);
    // Hankel transposed: J x rows, column order [Uf, Up, Yp, Yf].
    let mut ht = Mat::zeros(j, rows);
    for c in 0..j {
        let mut r = 0;
        for (blk, chans) in [(s..2 * s, &ex.u), (0..s, &ex.u), (0..s, &ex.y), (s..2 * s, &ex.y)] {
            for i in blk {
                for ch in chans.iter() {
                    ht[(c, r)] = ch[i + c];
                    r += 1;
                }
            }
        }
    }
    let qr = ht.qr();
    let rr = qr.thin_R();
    let lmat = Mat::from_fn(rows, rows, |a, b| if b <= a { rr[(b, a)] } else { 0.0 });
    let (mf, pw) = (s * m, s * (m + l));
    let l32 = linalg::sub(&lmat, mf + pw, rows, mf, mf + pw);
    let target = match opts.method {
        SubspaceMethod::Moesp => l32,
        SubspaceMethod::N4sid => {
            let l22 = linalg::sub(&lmat, mf, mf + pw, mf, mf + pw);
            let l2 = linalg::sub(&lmat, mf, mf + pw, 0, mf + pw);
            // L32 L22^+ [L21 L22]
            let (u, sv, v) = linalg::svd(&l22)?;
            let tol = sv.first().copied().unwrap_or(0.0) * 1e-12;
            let mut pinv = Mat::zeros(pw, pw);
            for k in 0..sv.len() {
                if sv[k] > tol {
                    for a in 0..pw {
                        for b in 0..pw {
                            pinv[(a, b)] += v[(a, k)] * u[(b, k)] / sv[k];
                        }
                    }
                }
            }
            &(&l32 * &pinv) * &l2
        }
    };
    let (u, sv, _) = linalg::svd(&target)?;
    let n = match opts.order {
        Some(n) if n >= 1 && n < s => n,
        Some(n) => {
            return Err(SysidError::param(
                "order",
                n,
                format!("must be within 1..{s} (block rows {s})"),
            ))
        }
        None => order_by_gap(&sv, s - 1),
    };
    let gamma = Mat::from_fn(s * l, n, |a, b| u[(a, b)] * sv[b].sqrt());
    let c = linalg::sub(&gamma, 0, l, 0, n);
    let g_up = linalg::sub(&gamma, 0, (s - 1) * l, 0, n);
    let g_dn = linalg::sub(&gamma, l, s * l, 0, n);
    let mut a = Mat::zeros(n, n);
    for col in 0..n {
        let rhs: Vec<f64> = (0..(s - 1) * l).map(|r| g_dn[(r, col)]).collect();
        let (x, _) = lstsq("n4sid shift equation", &g_up, &rhs)?;
        for r in 0..n {
            a[(r, col)] = x[r];
        }
    }
    // B, D, x0 by least squares: y(k) = C A^k x0 + sum C A^{k-1-i} B u(i) + D u(k).
    let nd = if opts.feedthrough { l * m } else { 0 };
    let p = n + n * m + nd;
    let mut reg = Mat::zeros(n_samp * l, p);
    // x0 columns
    let mut x = Mat::identity(n, n);
    for k in 0..n_samp {
        let cx = &c * &x;
        for o in 0..l {
            for i in 0..n {
                reg[(k * l + o, i)] = cx[(o, i)];
            }
        }
        x = &a * &x;
    }
    // B columns: state response to unit input direction (i, ch).
    for ch in 0..m {
        for i in 0..n {
            let mut st = vec![0.0; n];
            for k in 0..n_samp {
                for o in 0..l {
                    reg[(k * l + o, n + ch * n + i)] = (0..n).map(|q| c[(o, q)] * st[q]).sum();
                }
                let mut nx = vec![0.0; n];
                for r in 0..n {
                    nx[r] = (0..n).map(|q| a[(r, q)] * st[q]).sum::<f64>();
                }
                nx[i] += ex.u[ch][k];
                st = nx;
            }
        }
    }
    if opts.feedthrough {
        for o in 0..l {
            for ch in 0..m {
                for k in 0..n_samp {
                    reg[(k * l + o, n + n * m + o * m + ch)] = ex.u[ch][k];
                }
            }
        }
    }
    let rhs: Vec<f64> = (0..n_samp * l).map(|r| ex.y[r % l][r / l]).collect();
    let (th, _) = lstsq("n4sid B/D/x0 regression", &reg, &rhs)?;
    let x0 = th[..n].to_vec();
    let b = Mat::from_fn(n, m, |r, ch| th[n + ch * n + r]);
    let d = Mat::from_fn(l, m, |o, ch| {
        if opts.feedthrough {
            th[n + n * m + o * m + ch]
        } else {
            0.0
        }
    });
    let yhat: Vec<f64> = (0..n_samp)
        .map(|k| (0..p).map(|q| reg[(k * l, q)] * th[q]).sum())
        .collect();
    let model = Ss::discrete(a, b, c, d, data.ts())?;
    let met = metrics(&[&ex.y[0]], &[&yhat], p - n);
    Ok(N4sidResult {
        singular_values: sv,
        order: n,
        model,
        x0,
        metrics: met,
    })
}
