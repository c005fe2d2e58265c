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
//!
//! Multi-input multi-output data is handled as such (block Hankel matrices of all channels). [`n4sid_select`]
//! chooses the order by the singular-value gap, by Akaike's criterion on the multi-output loss, or takes it
//! given, and reports the fit of every output ([`compare_ss`]).

use cefas_lti::{linalg, Mat, Ss};
use serde::Serialize;

use crate::compare::Comparison;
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
    /// Simulation fit figures on the data (first output; every output: [`compare_ss`] or [`n4sid_select`]).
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

/// How [`n4sid_select`] chooses the model order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum OrderSelection {
    /// A given order.
    Fixed(usize),
    /// The largest logarithmic gap of the singular values ([`order_by_gap`]; Van Overschee & De Moor,
    /// *Subspace Identification for Linear Systems*, 1996, sec. 2.3: the order is the number of nonzero singular
    /// values of the oblique projection, which a gap reveals on finite data).
    Gap,
    /// The lowest Akaike criterion `N ln det(E E^T / N) + 2 d` over orders `1..=max_order`, with `d = n (m + l) +
    /// l m` the parameters of an identifiable state-space form (Ljung, *System Identification*, 2nd ed., sec.
    /// 16.4 and 4.3) and `E` the simulation errors of every output (initial state fitted).
    Aic {
        /// Largest order tried.
        max_order: usize,
    },
}

/// Result of [`n4sid_select`].
#[derive(Debug, Clone, PartialEq)]
pub struct N4sidSelection {
    /// The identification at the chosen order.
    pub result: N4sidResult,
    /// `(order, criterion)` for every order tried ([`OrderSelection::Aic`]; empty otherwise).
    pub criterion: Vec<(usize, f64)>,
    /// Fit figures per output on the estimation data ([`compare_ss`]).
    pub per_output: Vec<FitMetrics>,
}

/// Free parameters of a state-space model of order `n` with `m` inputs and `l` outputs in an identifiable form:
/// `n (m + l) + l m` (with feed-through; without, `n (m + l)`).
pub fn ss_parameter_count(n: usize, m: usize, l: usize, feedthrough: bool) -> usize {
    n * (m + l) + if feedthrough { l * m } else { 0 }
}

/// Subspace identification with order selection on MIMO data: [`n4sid`] at the order `sel` chooses, with the
/// fit of every output.
pub fn n4sid_select(data: &IdData, opts: &N4sidOptions, sel: OrderSelection) -> Result<N4sidSelection> {
    data.check_excitation()?;
    let (m, l) = (data.n_inputs(), data.n_outputs());
    let s = opts.block_rows;
    let mut criterion = vec![];
    let order = match sel {
        OrderSelection::Fixed(n) => Some(n),
        OrderSelection::Gap => None,
        OrderSelection::Aic { max_order } => {
            if max_order == 0 || max_order >= s {
                return Err(SysidError::param(
                    "max_order",
                    max_order,
                    format!("must be within 1..{s} (block rows {s})"),
                ));
            }
            let mut best = (1, f64::INFINITY);
            for n in 1..=max_order {
                let r = n4sid(
                    data,
                    &N4sidOptions {
                        order: Some(n),
                        ..*opts
                    },
                )?;
                let cmp = compare_ss(&r.model, data)?;
                let aic = multi_output_aic(data, &cmp, ss_parameter_count(n, m, l, opts.feedthrough))?;
                criterion.push((n, aic));
                if aic < best.1 {
                    best = (n, aic);
                }
            }
            Some(best.0)
        }
    };
    let result = n4sid(data, &N4sidOptions { order, ..*opts })?;
    let per_output = compare_ss(&result.model, data)?
        .into_iter()
        .map(|c| c.metrics)
        .collect();
    Ok(N4sidSelection {
        result,
        criterion,
        per_output,
    })
}

/// `N ln det(E E^T / N) + 2 d` over all outputs of `cmp` against `data`.
fn multi_output_aic(data: &IdData, cmp: &[Comparison], d: usize) -> Result<f64> {
    let l = cmp.len();
    let n: usize = data.total_len();
    let mut v = Mat::zeros(l, l);
    for (e, ex) in data.experiments().iter().enumerate() {
        for k in 0..ex.len() {
            for a in 0..l {
                for b in 0..l {
                    v[(a, b)] += (ex.y[a][k] - cmp[a].yhat[e][k]) * (ex.y[b][k] - cmp[b].yhat[e][k]) / n as f64;
                }
            }
        }
    }
    let det = linalg::det(&v)?.max(f64::MIN_POSITIVE);
    Ok(n as f64 * det.ln() + 2.0 * d as f64)
}

/// Compares a state-space model with MIMO data, one [`Comparison`] per output: the simulation from the initial
/// state fitted by least squares to all outputs of each experiment (MATLAB `compare` with `InitialCondition`
/// `'estimate'`). A continuous model is sampled with a zero-order hold at the data's sample time; a discrete one
/// must have it. The parameter count of the figures is [`ss_parameter_count`] (with feed-through when `D` is
/// nonzero).
pub fn compare_ss(model: &Ss, data: &IdData) -> Result<Vec<Comparison>> {
    let (m, l, n) = (model.n_inputs(), model.n_outputs(), model.n_states());
    if data.n_inputs() != m || data.n_outputs() != l {
        return Err(SysidError::Dimension {
            what: "channels (outputs x inputs) of the comparison data".into(),
            expected: l * m,
            found: data.n_outputs() * data.n_inputs(),
        });
    }
    let sd = match model.ts() {
        None => cefas_lti::discretize::c2d_zoh(model, data.ts())?,
        Some(ts) if (ts - data.ts()).abs() <= 1e-9 * ts => model.clone(),
        Some(ts) => {
            return Err(SysidError::param(
                "model.ts",
                ts,
                format!("differs from the data's {}", data.ts()),
            ))
        }
    };
    let (a, b, c, d) = (sd.a(), sd.b(), sd.c(), sd.d());
    let mut yhat: Vec<Vec<Vec<f64>>> = vec![vec![]; l];
    for ex in data.experiments() {
        let len = ex.len();
        let mut forced = vec![vec![0.0; len]; l];
        let mut x = vec![0.0; n];
        for k in 0..len {
            for o in 0..l {
                forced[o][k] =
                    (0..n).map(|q| c[(o, q)] * x[q]).sum::<f64>() + (0..m).map(|j| d[(o, j)] * ex.u[j][k]).sum::<f64>();
            }
            x = (0..n)
                .map(|r| {
                    (0..n).map(|q| a[(r, q)] * x[q]).sum::<f64>() + (0..m).map(|j| b[(r, j)] * ex.u[j][k]).sum::<f64>()
                })
                .collect();
        }
        // free responses C A^k x0, fitted to the residual of every output at once
        let mut reg = Mat::zeros(len * l, n);
        let mut ak = Mat::identity(n, n);
        for k in 0..len {
            let cak = c * &ak;
            for o in 0..l {
                for q in 0..n {
                    reg[(k * l + o, q)] = cak[(o, q)];
                }
            }
            ak = a * &ak;
        }
        let rhs: Vec<f64> = (0..len * l)
            .map(|r| ex.y[r % l][r / l] - forced[r % l][r / l])
            .collect();
        let x0 = if n > 0 {
            lstsq("compare_ss initial state", &reg, &rhs)
                .map(|r| r.0)
                .unwrap_or_else(|_| vec![0.0; n])
        } else {
            vec![]
        };
        for o in 0..l {
            let h: Vec<f64> = (0..len)
                .map(|k| forced[o][k] + (0..n).map(|q| reg[(k * l + o, q)] * x0[q]).sum::<f64>())
                .collect();
            yhat[o].push(h);
        }
    }
    let feed = (0..l).any(|o| (0..m).any(|j| d[(o, j)] != 0.0));
    let np = ss_parameter_count(n, m, l, feed);
    Ok((0..l)
        .map(|o| {
            let ys: Vec<&[f64]> = data.experiments().iter().map(|e| e.y[o].as_slice()).collect();
            let hs: Vec<&[f64]> = yhat[o].iter().map(|h| h.as_slice()).collect();
            Comparison {
                metrics: metrics(&ys, &hs, np),
                yhat: std::mem::take(&mut yhat[o]),
            }
        })
        .collect())
}
