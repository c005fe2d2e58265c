//! Time responses: [`step`], [`impulse`], [`initial`] and [`lsim`] of state-space models (and their `_tf`
//! variants for transfer functions), exact at the sample instants.
//!
//! # Method
//! On a uniform grid `t_k = t_0 + k h` a continuous model is discretized **once** and then advanced by a
//! recurrence with no allocation in the loop:
//!
//! - zero-order hold (input constant over each interval): `x[k+1] = Phi x[k] + Gamma_1 u[k]` with
//!   `[[Phi, Gamma_1], [0, I]] = expm([[A, B], [0, 0]] h)`;
//! - first-order hold (input linear between samples, the convention of `scipy.signal.lsim` and
//!   `control.forced_response`): `x[k+1] = Phi x[k] + (Gamma_1 - Gamma_2) u[k] + Gamma_2 u[k+1]` with
//!   `Gamma_2 = (1/h) int_0^h int_0^s e^{A r} dr ds B` from the block exponential of
//!   [`crate::discretize::foh_matrices`] (Franklin, Powell and Workman, sec. 6.3.2).
//!
//! Both are exact for inputs of the assumed shape (no integration error, only rounding). The output is
//! `y[k] = C x[k] + D u[k]`. A step is exact under either hold. A non-uniform grid is simulated interval by
//! interval (the block exponential is recomputed whenever the interval length changes). Discrete models need
//! a grid whose spacing equals their sample time.
//!
//! The continuous impulse response is the free response from `x(0+) = B e_j` (the Dirac part `D delta(t)` is
//! not representable on samples and omitted, as python-control and MATLAB do); a discrete impulse is the
//! unit-area pulse `u[0] = 1/T` (python-control's and MATLAB's convention).
//!
//! # Automatic horizon
//! [`default_horizon`] follows the modal reasoning of MATLAB's `step` and python-control's
//! `_ideal_tfinal_and_dt` (I. Polat): each simple mode `lambda_i` of `A = V diag(lambda) V^-1` contributes a
//! residue `R_i = (C v_i)(w_i^H B)`, whose size `||C v_i|| ||w_i^H B|| / |lambda_i|` (for a step) decides whether
//! the mode is relevant (at least 10 % of the largest; ill-conditioned modes always are). Relevant decaying modes
//! ask for `t_final = ln(1000) / |Re lambda|` (a 0.1 % settling criterion) and `h <= min(t_final/50, 2 pi /
//! (25 |lambda|))`; undamped oscillations for five periods at 25 points per period; a pole at the origin
//! multiplies the horizon by 5. The grid then has `clamp(ceil(t_final/h) + 1, 100, 5000)` points (20 to 5000 in
//! discrete time, spaced by the sample time).

use std::collections::HashMap;

use crate::convert::tf2ss;
use crate::discretize::{foh_matrices, zoh_matrices};
use crate::error::{check_finite, LtiError, Result};
use crate::linalg::{self, Mat};
use crate::response::cplx;
use crate::{Ss, Tf, C64};

/// Inter-sample behaviour of the input in [`lsim`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// Input held constant over each interval (zero-order hold).
    Zoh,
    /// Input linear between samples (first-order hold; scipy's and python-control's default).
    #[default]
    Foh,
}

/// A single simulated trajectory (from [`lsim`] or [`initial`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeResponse {
    /// Sample instants.
    pub t: Vec<f64>,
    /// Outputs, `y[i][k]` for output `i` at `t[k]`.
    pub y: Vec<Vec<f64>>,
    /// States, `x[i][k]`, when requested.
    pub x: Option<Vec<Vec<f64>>>,
    /// Where the response first overflowed to a non-finite value (an unstable model simulated too long);
    /// `None` when every sample is finite.
    pub divergence: Option<Divergence>,
}

/// Where a simulated response left the floating-point range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Divergence {
    /// Output index.
    pub output: usize,
    /// Input index (0 for [`lsim`] and [`initial`]).
    pub input: usize,
    /// Index of the first non-finite sample.
    pub index: usize,
    /// Its time `t[index]`.
    pub time: f64,
    /// The last finite value of that channel before it (0 if none).
    pub last_finite: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the response diverged: output {} (input {}) overflowed at t = {} (sample {}), last finite value {:e}",
            self.output, self.input, self.time, self.index, self.last_finite
        )
    }
}

/// The earliest divergence over channels `y[i][j][k]` (earliest sample, then lowest output, input).
fn first_divergence(t: &[f64], y: &[Vec<Vec<f64>>]) -> Option<Divergence> {
    let mut best: Option<Divergence> = None;
    for (i, row) in y.iter().enumerate() {
        for (j, ch) in row.iter().enumerate() {
            if let Some(k) = ch.iter().position(|v| !v.is_finite()) {
                if best.is_none_or(|b| k < b.index) {
                    best = Some(Divergence {
                        output: i,
                        input: j,
                        index: k,
                        time: t.get(k).copied().unwrap_or(f64::NAN),
                        last_finite: if k > 0 { ch[k - 1] } else { 0.0 },
                    });
                }
            }
        }
    }
    best
}

/// Responses per input channel (from [`step`] and [`impulse`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelResponse {
    /// Sample instants.
    pub t: Vec<f64>,
    /// Outputs, `y[i][j][k]` for output `i`, excitation at input `j`, time `t[k]`.
    pub y: Vec<Vec<Vec<f64>>>,
    /// States, `x[i][j][k]`, when requested.
    pub x: Option<Vec<Vec<Vec<f64>>>>,
    /// Where the response first overflowed (see [`Divergence`]); `None` when every sample is finite.
    pub divergence: Option<Divergence>,
}

impl ChannelResponse {
    /// The response of output `i` to input `j`.
    pub fn channel(&self, i: usize, j: usize) -> &[f64] {
        &self.y[i][j]
    }
}

/// Which kind of response a horizon is chosen for (a step weighs modes by `1/|lambda|`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResponseKind {
    /// Step response.
    Step,
    /// Impulse or initial-condition response.
    Impulse,
}

/// Row-major flattened copy of a matrix.
fn flat(a: &Mat) -> Vec<f64> {
    let (r, c) = (a.nrows(), a.ncols());
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(a[(i, j)]);
        }
    }
    v
}

/// Discretized matrices for one interval length, row-major: `x+ = ad x + b0 u0 + b1 u1`.
#[derive(Debug, Clone)]
struct StepMats {
    ad: Vec<f64>,
    b0: Vec<f64>,
    b1: Vec<f64>,
}

fn step_mats(sys: &Ss, h: f64, hold: Hold) -> Result<StepMats> {
    let n = sys.n_states();
    let m = sys.n_inputs();
    if let Some(ts) = sys.ts() {
        if ((h - ts) / ts).abs() > 1e-9 {
            return Err(LtiError::invalid(
                "t",
                format!("grid spacing {h} differs from the sample time {ts} of the discrete model"),
            ));
        }
        return Ok(StepMats {
            ad: flat(sys.a()),
            b0: flat(sys.b()),
            b1: vec![0.0; n * m],
        });
    }
    match hold {
        Hold::Zoh => {
            let (ad, bd) = zoh_matrices(sys.a(), sys.b(), h)?;
            Ok(StepMats {
                ad: flat(&ad),
                b0: flat(&bd),
                b1: vec![0.0; n * m],
            })
        }
        Hold::Foh => {
            let (phi, g1, g2) = foh_matrices(sys.a(), sys.b(), h)?;
            Ok(StepMats {
                ad: flat(&phi),
                b0: flat(&(&g1 - &g2)),
                b1: flat(&g2),
            })
        }
    }
}

/// Checks a time grid: at least one point, finite, strictly increasing. Returns the uniform step if uniform.
fn check_grid(t: &[f64]) -> Result<Option<f64>> {
    if t.is_empty() {
        return Err(LtiError::invalid("t", "time grid is empty"));
    }
    check_finite("t", t)?;
    for k in 1..t.len() {
        if t[k] <= t[k - 1] {
            return Err(LtiError::invalid(
                "t",
                format!(
                    "time grid must be strictly increasing: t[{}] = {} <= t[{}] = {}",
                    k,
                    t[k],
                    k - 1,
                    t[k - 1]
                ),
            ));
        }
    }
    if t.len() == 1 {
        return Ok(None);
    }
    let h = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let uniform = t.windows(2).all(|w| ((w[1] - w[0]) - h).abs() <= 1e-9 * h);
    Ok(if uniform { Some(h) } else { None })
}

/// The state recurrence engine: simulates `x+ = ad x + b0 u_k + b1 u_{k+1}` and writes outputs.
struct Engine<'a> {
    sys: &'a Ss,
    hold: Hold,
    uniform: Option<StepMats>,
    cache: HashMap<u64, StepMats>,
}

impl<'a> Engine<'a> {
    fn new(sys: &'a Ss, t: &[f64], hold: Hold) -> Result<Self> {
        let h = check_grid(t)?;
        let uniform = match h {
            Some(h) => Some(step_mats(sys, h, hold)?),
            None => None,
        };
        if uniform.is_none() && t.len() > 1 && sys.ts().is_some() {
            return Err(LtiError::invalid(
                "t",
                "a discrete model needs a uniform grid spaced by its sample time",
            ));
        }
        Ok(Engine {
            sys,
            hold,
            uniform,
            cache: HashMap::new(),
        })
    }

    fn mats(&mut self, h: f64) -> Result<&StepMats> {
        if let Some(m) = &self.uniform {
            return Ok(m);
        }
        let key = h.to_bits();
        if !self.cache.contains_key(&key) {
            let m = step_mats(self.sys, h, self.hold)?;
            self.cache.insert(key, m);
        }
        Ok(&self.cache[&key])
    }

    /// Simulates with input `u(k, j)` given by a closure, initial state `x0`. Writes `y[i][k]` (and `x[i][k]`).
    fn run(
        &mut self,
        t: &[f64],
        x0: &[f64],
        u: &dyn Fn(usize, usize) -> f64,
        y: &mut [Vec<f64>],
        mut xs: Option<&mut [Vec<f64>]>,
    ) -> Result<()> {
        let sys = self.sys;
        let n = sys.n_states();
        let m = sys.n_inputs();
        let p = sys.n_outputs();
        let c = flat(sys.c());
        let d = flat(sys.d());
        let nt = t.len();
        let mut x = x0.to_vec();
        let mut xn = vec![0.0; n];
        let mut u0 = vec![0.0; m];
        let mut u1 = vec![0.0; m];
        for j in 0..m {
            u0[j] = u(0, j);
        }
        let foh = self.hold == Hold::Foh && sys.ts().is_none();
        for k in 0..nt {
            // Output at t[k].
            for i in 0..p {
                let mut s = 0.0;
                let ci = &c[i * n..(i + 1) * n];
                for l in 0..n {
                    s += ci[l] * x[l];
                }
                let di = &d[i * m..(i + 1) * m];
                for j in 0..m {
                    s += di[j] * u0[j];
                }
                y[i][k] = s;
            }
            if let Some(xs) = xs.as_deref_mut() {
                for i in 0..n {
                    xs[i][k] = x[i];
                }
            }
            if k + 1 == nt {
                break;
            }
            for j in 0..m {
                u1[j] = u(k + 1, j);
            }
            let h = t[k + 1] - t[k];
            let mats = self.mats(h)?;
            for i in 0..n {
                let ai = &mats.ad[i * n..(i + 1) * n];
                let mut s = 0.0;
                for l in 0..n {
                    s += ai[l] * x[l];
                }
                let bi = &mats.b0[i * m..(i + 1) * m];
                for j in 0..m {
                    s += bi[j] * u0[j];
                }
                if foh {
                    let bi = &mats.b1[i * m..(i + 1) * m];
                    for j in 0..m {
                        s += bi[j] * u1[j];
                    }
                }
                xn[i] = s;
            }
            std::mem::swap(&mut x, &mut xn);
            std::mem::swap(&mut u0, &mut u1);
        }
        Ok(())
    }
}

/// Specialised step-response recurrence for one input channel: `x+ = ad x + bd_j`, `y = C x + D e_j`.
/// No allocation inside the loop; exact zoh (the step is constant).
fn step_channel(
    n: usize,
    p: usize,
    ad: &[f64],
    bj: &[f64],
    c: &[f64],
    dj: &[f64],
    nt: usize,
    y: &mut [Vec<f64>],
    mut xs: Option<&mut [Vec<f64>]>,
    x: &mut [f64],
    xn: &mut [f64],
) {
    x.iter_mut().for_each(|v| *v = 0.0);
    for k in 0..nt {
        for i in 0..p {
            let ci = &c[i * n..(i + 1) * n];
            let mut s = dj[i];
            for l in 0..n {
                s += ci[l] * x[l];
            }
            y[i][k] = s;
        }
        if let Some(xs) = xs.as_deref_mut() {
            for i in 0..n {
                xs[i][k] = x[i];
            }
        }
        if k + 1 == nt {
            break;
        }
        for i in 0..n {
            let ai = &ad[i * n..(i + 1) * n];
            let mut s = bj[i];
            for l in 0..n {
                s += ai[l] * x[l];
            }
            xn[i] = s;
        }
        x.copy_from_slice(xn);
    }
}

/// Unit step response of every input channel on the grid `t` (the step is applied at `t[0]`, zero initial
/// state). Exact at the samples. `return_x` also stores the states.
pub fn step(sys: &Ss, t: &[f64], return_x: bool) -> Result<ChannelResponse> {
    let n = sys.n_states();
    let m = sys.n_inputs();
    let p = sys.n_outputs();
    let nt = t.len();
    let mut y = vec![vec![vec![0.0; nt]; m]; p];
    let mut xs = if return_x {
        Some(vec![vec![vec![0.0; nt]; m]; n])
    } else {
        None
    };
    match check_grid(t)? {
        Some(h) => {
            let mats = step_mats(sys, h, Hold::Zoh)?;
            let c = flat(sys.c());
            let d = flat(sys.d());
            let mut x = vec![0.0; n];
            let mut xn = vec![0.0; n];
            let mut yj = vec![vec![0.0; nt]; p];
            let mut xj = vec![vec![0.0; nt]; n];
            for j in 0..m {
                let bj: Vec<f64> = (0..n).map(|i| mats.b0[i * m + j]).collect();
                let dj: Vec<f64> = (0..p).map(|i| d[i * m + j]).collect();
                step_channel(
                    n,
                    p,
                    &mats.ad,
                    &bj,
                    &c,
                    &dj,
                    nt,
                    &mut yj,
                    if return_x { Some(&mut xj) } else { None },
                    &mut x,
                    &mut xn,
                );
                for i in 0..p {
                    std::mem::swap(&mut y[i][j], &mut yj[i]);
                }
                if let Some(xs) = xs.as_mut() {
                    for i in 0..n {
                        std::mem::swap(&mut xs[i][j], &mut xj[i]);
                    }
                }
            }
        }
        None => {
            let mut eng = Engine::new(sys, t, Hold::Zoh)?;
            for j in 0..m {
                let mut yj = vec![vec![0.0; nt]; p];
                let mut xj = vec![vec![0.0; nt]; n];
                let u = move |_k: usize, l: usize| if l == j { 1.0 } else { 0.0 };
                eng.run(
                    t,
                    &vec![0.0; n],
                    &u,
                    &mut yj,
                    if return_x { Some(&mut xj) } else { None },
                )?;
                for i in 0..p {
                    y[i][j] = std::mem::take(&mut yj[i]);
                }
                if let Some(xs) = xs.as_mut() {
                    for i in 0..n {
                        xs[i][j] = std::mem::take(&mut xj[i]);
                    }
                }
            }
        }
    }
    let divergence = first_divergence(t, &y);
    Ok(ChannelResponse {
        t: t.to_vec(),
        y,
        x: xs,
        divergence,
    })
}

/// Impulse response of every input channel on `t` (see the module docs for the continuous and discrete
/// conventions).
pub fn impulse(sys: &Ss, t: &[f64], return_x: bool) -> Result<ChannelResponse> {
    let n = sys.n_states();
    let m = sys.n_inputs();
    let p = sys.n_outputs();
    let nt = t.len();
    let mut eng = Engine::new(sys, t, Hold::Zoh)?;
    let mut y = vec![vec![vec![0.0; nt]; m]; p];
    let mut xs = if return_x {
        Some(vec![vec![vec![0.0; nt]; m]; n])
    } else {
        None
    };
    for j in 0..m {
        let mut yj = vec![vec![0.0; nt]; p];
        let mut xj = vec![vec![0.0; nt]; n];
        match sys.ts() {
            None => {
                let x0: Vec<f64> = (0..n).map(|i| sys.b()[(i, j)]).collect();
                let u = |_k: usize, _l: usize| 0.0;
                eng.run(t, &x0, &u, &mut yj, if return_x { Some(&mut xj) } else { None })?;
            }
            Some(ts) => {
                let u = move |k: usize, l: usize| if k == 0 && l == j { 1.0 / ts } else { 0.0 };
                eng.run(
                    t,
                    &vec![0.0; n],
                    &u,
                    &mut yj,
                    if return_x { Some(&mut xj) } else { None },
                )?;
            }
        }
        for i in 0..p {
            y[i][j] = std::mem::take(&mut yj[i]);
        }
        if let Some(xs) = xs.as_mut() {
            for i in 0..n {
                xs[i][j] = std::mem::take(&mut xj[i]);
            }
        }
    }
    let divergence = first_divergence(t, &y);
    Ok(ChannelResponse {
        t: t.to_vec(),
        y,
        x: xs,
        divergence,
    })
}

/// Free response from the initial state `x0` (zero input).
pub fn initial(sys: &Ss, x0: &[f64], t: &[f64], return_x: bool) -> Result<TimeResponse> {
    let m = sys.n_inputs();
    let zeros = vec![vec![0.0; t.len()]; m];
    lsim(sys, &zeros, t, Some(x0), Hold::Zoh, return_x)
}

/// Response to an arbitrary input `u[j][k]` (input `j` at `t[k]`) from `x0` (zero when `None`), with the input
/// held (`Hold::Zoh`) or linear (`Hold::Foh`) between samples. Exact for inputs of that shape.
pub fn lsim(
    sys: &Ss,
    u: &[Vec<f64>],
    t: &[f64],
    x0: Option<&[f64]>,
    hold: Hold,
    return_x: bool,
) -> Result<TimeResponse> {
    let n = sys.n_states();
    let m = sys.n_inputs();
    let p = sys.n_outputs();
    let nt = t.len();
    if u.len() != m {
        return Err(LtiError::dim("u (number of input signals)", m, u.len()));
    }
    for (j, uj) in u.iter().enumerate() {
        if uj.len() != nt {
            return Err(LtiError::dim(format!("u[{j}] (samples)"), nt, uj.len()));
        }
        check_finite(&format!("u[{j}]"), uj)?;
    }
    let x0v = match x0 {
        Some(x) => {
            if x.len() != n {
                return Err(LtiError::dim("x0", n, x.len()));
            }
            check_finite("x0", x)?;
            x.to_vec()
        }
        None => vec![0.0; n],
    };
    let mut eng = Engine::new(sys, t, hold)?;
    let mut y = vec![vec![0.0; nt]; p];
    let mut xs = if return_x { Some(vec![vec![0.0; nt]; n]) } else { None };
    let uf = |k: usize, j: usize| u[j][k];
    eng.run(t, &x0v, &uf, &mut y, xs.as_deref_mut())?;
    let divergence = first_divergence(t, std::slice::from_ref(&y)).map(|d| Divergence {
        input: 0,
        output: d.input,
        ..d
    });
    Ok(TimeResponse {
        t: t.to_vec(),
        y,
        x: xs,
        divergence,
    })
}

/// Step response of a transfer function (output `y[0]`).
pub fn step_tf(tf: &Tf, t: &[f64]) -> Result<TimeResponse> {
    let r = step(&tf2ss(tf)?, t, false)?;
    Ok(TimeResponse {
        t: r.t,
        y: vec![r
            .y
            .into_iter()
            .next()
            .and_then(|v| v.into_iter().next())
            .unwrap_or_default()],
        x: None,
        divergence: r.divergence,
    })
}

/// Impulse response of a transfer function (output `y[0]`).
pub fn impulse_tf(tf: &Tf, t: &[f64]) -> Result<TimeResponse> {
    let r = impulse(&tf2ss(tf)?, t, false)?;
    Ok(TimeResponse {
        t: r.t,
        y: vec![r
            .y
            .into_iter()
            .next()
            .and_then(|v| v.into_iter().next())
            .unwrap_or_default()],
        x: None,
        divergence: r.divergence,
    })
}

/// Forced response of a transfer function to `u[k]` (zero initial state of its canonical realization).
pub fn lsim_tf(tf: &Tf, u: &[f64], t: &[f64], hold: Hold) -> Result<TimeResponse> {
    lsim(&tf2ss(tf)?, &[u.to_vec()], t, None, hold, false)
}

/// The automatic horizon `(t_final, h)` for a response of `sys` (see the module docs).
pub fn default_horizon(sys: &Ss, kind: ResponseKind) -> Result<(f64, f64)> {
    let sqrt_eps = f64::EPSILON.sqrt();
    let ln1000 = 1000f64.ln();
    let n = sys.n_states();
    let (default_tf, default_dt) = (5.0, 0.1);
    if n == 0 {
        return Ok((default_tf, sys.ts().unwrap_or(default_dt)));
    }
    let (lam, v) = linalg::eigen(sys.a())?;
    // Map discrete poles to continuous equivalents s = ln(z)/T.
    let ts = sys.ts();
    // Left eigenvectors W^H = V^{-1}.
    let vr: Vec<C64> = (0..n * n).map(|k| v[(k / n, k % n)]).collect();
    let winv = cplx::inverse(n, &vr);
    let anorm = linalg::norm1(sys.a());
    let mut dc = vec![0.0; n];
    let mut ok = vec![false; n];
    let mut s = vec![C64::new(0.0, 0.0); n];
    for i in 0..n {
        let li = lam[i];
        s[i] = match ts {
            None => li,
            Some(t) => {
                let z = li;
                if z.norm() == 0.0 {
                    C64::new(f64::NEG_INFINITY, 0.0)
                } else {
                    C64::new(z.norm().ln() / t, z.im.atan2(z.re) / t)
                }
            }
        };
        if let Some(w) = &winv {
            // Row i of V^{-1} is w_i^H; sensitivity ||w_i|| (v_i has unit norm).
            let sens: f64 = (0..n).map(|l| w[i * n + l].norm_sqr()).sum::<f64>().sqrt();
            let mut cv = 0.0;
            for r in 0..sys.n_outputs() {
                let mut acc = C64::new(0.0, 0.0);
                for l in 0..n {
                    acc += v[(l, i)] * sys.c()[(r, l)];
                }
                cv += acc.norm_sqr();
            }
            let mut wb = 0.0;
            for c in 0..sys.n_inputs() {
                let mut acc = C64::new(0.0, 0.0);
                for l in 0..n {
                    acc += w[i * n + l] * sys.b()[(l, c)];
                }
                wb += acc.norm_sqr();
            }
            ok[i] = sens <= 1.0 / sqrt_eps;
            dc[i] = cv.sqrt() * wb.sqrt();
            let zero_tol = f64::EPSILON * sens.min(1e12) * anorm * n as f64;
            let is_origin = match ts {
                None => li.norm() <= zero_tol,
                Some(_) => (li - C64::new(1.0, 0.0)).norm() <= sqrt_eps,
            };
            if is_origin {
                s[i] = C64::new(0.0, 0.0);
            }
        } else if ts.is_none() && li.norm() <= f64::EPSILON * anorm * n as f64 {
            s[i] = C64::new(0.0, 0.0);
        }
    }
    for i in 0..n {
        let wn = s[i].norm();
        if wn == 0.0 {
            dc[i] = 0.0;
        } else if kind == ResponseKind::Step && wn.is_finite() {
            dc[i] /= wn;
        }
        if s[i].im != 0.0 {
            dc[i] *= 2.0;
        }
    }
    let dcmax = dc.iter().cloned().fold(0.0, f64::max);
    let mut tfs: Vec<f64> = vec![];
    let mut dts: Vec<f64> = vec![];
    let mut origin = false;
    for i in 0..n {
        let relevant = dc[i] > 0.1 * dcmax || !ok[i];
        let wn = s[i].norm();
        if wn == 0.0 {
            origin = true;
            continue;
        }
        if !relevant || !wn.is_finite() {
            continue;
        }
        if s[i].im != 0.0 && s[i].re.abs() <= sqrt_eps {
            tfs.push(5.0 * 2.0 * std::f64::consts::PI / wn);
            dts.push(2.0 * std::f64::consts::PI / 25.0 / wn);
        } else if s[i].re.abs() > 0.0 {
            let texp = ln1000 / s[i].re.abs();
            tfs.push(texp);
            dts.push((texp / 50.0).min(2.0 * std::f64::consts::PI / 25.0 / wn));
        }
    }
    if tfs.is_empty() {
        return Ok((default_tf * 5.0, ts.unwrap_or(default_dt * 5.0)));
    }
    let mut tfinal = tfs.iter().cloned().fold(0.0, f64::max) * if origin { 5.0 } else { 1.0 };
    let mut dt = dts.iter().cloned().fold(f64::INFINITY, f64::min);
    if let Some(t) = ts {
        dt = t;
        tfinal = tfinal.max(default_tf);
    }
    Ok((tfinal, dt))
}

/// A time grid from 0 for `sys`: `t_final` and `dt` when given, else from [`default_horizon`]
/// (100 to 5000 points in continuous time; the sample time and 20 to 5000 points in discrete time).
pub fn time_vector(sys: &Ss, t_final: Option<f64>, dt: Option<f64>, kind: ResponseKind) -> Result<Vec<f64>> {
    if let Some(tf) = t_final {
        if !(tf.is_finite() && tf > 0.0) {
            return Err(LtiError::invalid(
                "t_final",
                format!("must be positive and finite, got {tf}"),
            ));
        }
    }
    if let Some(h) = dt {
        if !(h.is_finite() && h > 0.0) {
            return Err(LtiError::invalid("dt", format!("must be positive and finite, got {h}")));
        }
    }
    if let Some(ts) = sys.ts() {
        if let Some(h) = dt {
            if ((h - ts) / ts).abs() > 1e-9 {
                return Err(LtiError::invalid(
                    "dt",
                    format!("a discrete model with ts = {ts} is simulated at its sample time, not {h}"),
                ));
            }
        }
        let tfinal = match t_final {
            Some(t) => t,
            None => default_horizon(sys, kind)?.0,
        };
        if t_final.is_some() && tfinal / ts > 1e7 {
            return Err(LtiError::invalid(
                "t_final",
                format!("t_final / ts = {:.3e} samples is too many (at most 1e7)", tfinal / ts),
            ));
        }
        let npts = match t_final {
            Some(t) => (t / ts + 1e-9).floor() as usize + 1,
            None => ((tfinal / ts).ceil() as usize).saturating_add(1).clamp(20, 5000),
        };
        return Ok((0..npts).map(|k| k as f64 * ts).collect());
    }
    let (tfinal, h) = match (t_final, dt) {
        (Some(t), Some(h)) => (t, h),
        (Some(t), None) => {
            let (_, h) = default_horizon(sys, kind)?;
            let npts = ((t / h).ceil() as usize).saturating_add(1).clamp(100, 5000);
            (t, t / (npts - 1) as f64)
        }
        (None, Some(h)) => (default_horizon(sys, kind)?.0, h),
        (None, None) => {
            let (t, h) = default_horizon(sys, kind)?;
            let npts = ((t / h).ceil() as usize).saturating_add(1).clamp(100, 5000);
            (t, t / (npts - 1) as f64)
        }
    };
    if tfinal / h > 1e7 {
        return Err(LtiError::invalid(
            "dt",
            format!("t_final / dt = {:.3e} samples is too many (at most 1e7)", tfinal / h),
        ));
    }
    let npts = (tfinal / h + 1e-9).floor() as usize + 1;
    Ok((0..npts.max(2)).map(|k| k as f64 * h).collect())
}
