//! Continuous-time transfer functions from sampled data (MATLAB `tfest`).
//!
//! The model is `G(s) = (b_0 s^m + ... + b_m) / (s^n + a_1 s^{n-1} + ... + a_n)` with an optional input delay of
//! `d` samples, `m < n`. Parameters are reported in the order `[a_1 .. a_n, b_0 .. b_m]`.
//!
//! 1. **Normalization.** Time is scaled by the sample time (`sigma = s Ts`, so the model is estimated with
//!    `Ts = 1`) and the signals by their RMS values, which makes all coefficients of order one.
//! 2. **SRIVC initialization** (simplified refined instrumental variable for continuous-time models, Young 1981;
//!    Garnier, Mensler & Richard 2003). The signals are pre-filtered by `s^i / A_k(s)`, `i = 0..n` (an exact zoh
//!    discretization of the state-variable filter), the instrument is the noise-free model output
//!    `x̂ = B_k/A_k u`, and the linear IV equation
//!    `sum ζ φ^T θ = sum ζ y_f^{(n)}` is solved for `θ`; `A_k` is the previous iterate (stabilized by reflecting
//!    right-half-plane roots). It starts from a least-squares state-variable-filter estimate with the filter
//!    `(s + λ)^n` for several bandwidths `λ` (rad/sample) and keeps the candidate with the lowest simulation error.
//! 3. **Output-error refinement.** The simulation error `y - ŷ(θ)` is minimized by Levenberg-Marquardt
//!    (Marquardt's diagonal scaling, QR-solved damped steps, forward-difference Jacobian). `ŷ` is simulated with
//!    zero-order-hold inter-sample behaviour: the controllable canonical realization `(A, B, C)` of `G` is
//!    discretized by [`cefas_lti::discretize::zoh_matrices`], which is exact for piecewise-constant inputs.
//!    With [`InitialCondition::Estimate`] the initial state of each experiment is the least-squares solution
//!    given `θ` (variable projection), with [`InitialCondition::Zero`] it is zero.
//! 4. **Stability.** With `enforce_stability` every trial denominator with right-half-plane roots has them
//!    reflected into the left half plane (MATLAB `tfestOptions('EnforceStability', true)`).
//! 5. **Covariance.** `cov θ = σ² (J^T J)^{-1}` at the optimum with `σ² = SSE / (N - p - n_x0)`; the standard
//!    errors are the square roots of its diagonal (in physical units).
//!
//! The input delay is given in samples or searched over `0..=max` (lowest estimation cost wins).

use cefas_lti::{discretize::zoh_matrices, linalg, poly, Mat, Tf, C64};
use serde::Serialize;

use crate::data::IdData;
use crate::error::{Result, SysidError};
use crate::fit::{metrics, FitMetrics};

/// Initial state of the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum InitialCondition {
    /// Zero initial state.
    Zero,
    /// Initial state estimated by least squares for each experiment.
    Estimate,
}

/// Input delay handling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Delay {
    /// A known delay in samples.
    Fixed(usize),
    /// Search `0..=max` samples, keep the lowest estimation cost.
    Search {
        /// Largest delay tried.
        max: usize,
    },
}

/// Options of [`tfest`].
#[derive(Debug, Clone, PartialEq)]
pub struct TfestOptions {
    /// Input delay (default: none).
    pub delay: Delay,
    /// Reflect unstable poles during the search (default false).
    pub enforce_stability: bool,
    /// Initial state (default: estimated).
    pub initial_condition: InitialCondition,
    /// Levenberg-Marquardt iterations (default 50).
    pub max_iterations: usize,
    /// Stop when the relative cost decrease of an accepted step falls below this (default 1e-7).
    pub tolerance: f64,
    /// SRIVC iterations per start (default 10).
    pub srivc_iterations: usize,
    /// Bandwidths `λ` in rad/sample of the initial SRIVC filters `(s + λ)^n` (default `[0.5, 0.15, 0.04]`).
    pub srivc_bandwidths: Vec<f64>,
}

impl Default for TfestOptions {
    fn default() -> Self {
        TfestOptions {
            delay: Delay::Fixed(0),
            enforce_stability: false,
            initial_condition: InitialCondition::Estimate,
            max_iterations: 50,
            tolerance: 1e-7,
            srivc_iterations: 10,
            srivc_bandwidths: vec![0.5, 0.15, 0.04],
        }
    }
}

/// A continuous-time model estimated by [`tfest`].
#[derive(Debug, Clone, PartialEq)]
pub struct TfEstimate {
    /// The transfer function (without the delay).
    pub model: Tf,
    /// Input delay in samples.
    pub delay: usize,
    /// Sample time of the data (s); the delay in seconds is `delay * ts`.
    pub ts: f64,
    /// Parameters `[a_1 .. a_n, b_0 .. b_m]`.
    pub params: Vec<f64>,
    /// Standard errors of the parameters.
    pub std_errors: Vec<f64>,
    /// Parameter covariance (row-major, `p x p`).
    pub covariance: Vec<Vec<f64>>,
    /// Estimated noise variance `SSE / (N - p - n_x0)`.
    pub noise_variance: f64,
    /// Fit figures on the estimation data.
    pub metrics: FitMetrics,
    /// Fit (%) of the SRIVC initial model.
    pub init_fit: f64,
    /// Levenberg-Marquardt iterations done.
    pub iterations: usize,
    /// Whether the refinement met its tolerance (otherwise it stopped at the iteration limit or at a damping
    /// limit, the usual case at a minimum with a flat cost).
    pub converged: bool,
    /// Estimation cost (sum of squared simulation errors) for each delay tried.
    pub delay_costs: Vec<(usize, f64)>,
    /// Initial condition handling used.
    pub initial_condition: InitialCondition,
}

impl TfEstimate {
    /// Number of poles.
    pub fn n_poles(&self) -> usize {
        self.model.den().len() - 1
    }

    /// Number of zeros (numerator degree).
    pub fn n_zeros(&self) -> usize {
        self.params.len() - self.n_poles() - 1
    }
}

/// One experiment prepared for estimation (normalized signals).
struct Exp {
    y: Vec<f64>,
    u: Vec<f64>,
}

/// The normalized problem.
struct TfestProblem {
    exps: Vec<Exp>,
    n: usize,
    m: usize,
    ic: InitialCondition,
    stable: bool,
}

/// Continuous-time simulator of a normalized (`Ts = 1`) strictly proper transfer function.
pub(crate) struct Discretized {
    pub(crate) n: usize,
    pub(crate) ad: Vec<f64>,
    pub(crate) bd: Vec<f64>,
    pub(crate) c: Vec<f64>,
}

impl Discretized {
    /// zoh discretization of `num/den` (`den` monic, degree `n`, `num` of degree `< n`) over `ts`.
    pub(crate) fn new(num: &[f64], den: &[f64], ts: f64) -> Result<Self> {
        let n = den.len() - 1;
        let lead = den[0];
        let mut a = Mat::zeros(n, n);
        for j in 0..n {
            a[(0, j)] = -den[j + 1] / lead;
        }
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        let mut b = Mat::zeros(n, 1);
        b[(0, 0)] = 1.0;
        let (ad, bd) = zoh_matrices(&a, &b, ts)?;
        let mut c = vec![0.0; n];
        let off = n - num.len();
        for (j, v) in num.iter().enumerate() {
            c[off + j] = v / lead;
        }
        Ok(Discretized {
            n,
            ad: (0..n * n).map(|k| ad[(k / n, k % n)]).collect(),
            bd: (0..n).map(|i| bd[(i, 0)]).collect(),
            c,
        })
    }

    /// Simulates `u` from zero state into `out`; with `fit_to = Some(y)` adds the least-squares initial-state
    /// response fitted to `y`.
    pub(crate) fn simulate(&self, u: &[f64], fit_to: Option<&[f64]>, out: &mut [f64]) {
        let n = self.n;
        let mut x = vec![0.0; n];
        let mut xn = vec![0.0; n];
        for (k, uk) in u.iter().enumerate() {
            out[k] = self.c.iter().zip(&x).map(|(c, x)| c * x).sum();
            for i in 0..n {
                let row = &self.ad[i * n..(i + 1) * n];
                xn[i] = row.iter().zip(&x).map(|(a, x)| a * x).sum::<f64>() + self.bd[i] * uk;
            }
            std::mem::swap(&mut x, &mut xn);
        }
        let Some(y) = fit_to else { return };
        // Normal equations of min ||y - out - O x0||, O rows o_k = C Ad^k.
        let mut g = vec![0.0; n * n];
        let mut h = vec![0.0; n];
        let mut o = self.c.clone();
        let mut on = vec![0.0; n];
        for k in 0..u.len() {
            let r = y[k] - out[k];
            for i in 0..n {
                h[i] += o[i] * r;
                for j in 0..n {
                    g[i * n + j] += o[i] * o[j];
                }
            }
            self.row_times_ad(&o, &mut on);
            std::mem::swap(&mut o, &mut on);
            if o.iter().all(|v| v.abs() < 1e-300) {
                break;
            }
        }
        let tr: f64 = (0..n).map(|i| g[i * n + i]).sum();
        let gm = Mat::from_fn(n, n, |i, j| {
            g[i * n + j] + if i == j { 1e-12 * tr + 1e-300 } else { 0.0 }
        });
        let hm = Mat::from_fn(n, 1, |i, _| h[i]);
        let Ok(x0) = linalg::solve(&gm, &hm) else { return };
        let x0: Vec<f64> = (0..n).map(|i| x0[(i, 0)]).collect();
        let mut o = self.c.clone();
        for v in out.iter_mut() {
            *v += o.iter().zip(&x0).map(|(a, b)| a * b).sum::<f64>();
            self.row_times_ad(&o, &mut on);
            std::mem::swap(&mut o, &mut on);
        }
    }

    fn row_times_ad(&self, o: &[f64], on: &mut [f64]) {
        let n = self.n;
        for j in 0..n {
            let mut s = 0.0;
            for i in 0..n {
                s += o[i] * self.ad[i * n + j];
            }
            on[j] = s;
        }
    }
}

/// Delays a signal by `d` samples (zeros before the first sample).
pub fn delay_signal(u: &[f64], d: usize) -> Vec<f64> {
    let n = u.len();
    (0..n).map(|k| if k >= d { u[k - d] } else { 0.0 }).collect()
}

/// Monic denominator `[1, a_1..a_n]` and numerator `[b_0..b_m]` from `θ`.
fn split(theta: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut den = vec![1.0];
    den.extend_from_slice(&theta[..n]);
    (theta[n..].to_vec(), den)
}

/// Reflects right-half-plane roots of a monic polynomial into the left half plane; `None` if already stable.
pub(crate) fn reflect_unstable(den: &[f64]) -> Option<Vec<f64>> {
    let r = poly::roots(den).ok()?;
    if r.iter().all(|z| z.re < 0.0) {
        return None;
    }
    let refl: Vec<C64> = r
        .iter()
        .map(|z| {
            if z.re >= 0.0 {
                C64::new(-z.re.abs().max(1e-9), z.im)
            } else {
                *z
            }
        })
        .collect();
    let mut p = poly::from_roots(&refl);
    let l = p[0];
    for v in &mut p {
        *v /= l;
    }
    Some(p)
}

fn is_stable(den: &[f64]) -> bool {
    poly::roots(den).map(|r| r.iter().all(|z| z.re < 0.0)).unwrap_or(false)
}

impl crate::lsq::SimulationErrorProblem for TfestProblem {
    fn n_samples(&self) -> usize {
        TfestProblem::n_samples(self)
    }
    fn measured(&self) -> Vec<f64> {
        self.y_all()
    }
    fn constrain(&self, theta: &mut [f64]) {
        TfestProblem::constrain(self, theta)
    }
    fn simulate(&self, theta: &[f64], out: &mut [f64]) -> Option<()> {
        TfestProblem::simulate(self, theta, out)
    }
    fn cost(&self, theta: &[f64], out: &mut [f64]) -> f64 {
        TfestProblem::cost(self, theta, out)
    }
}

impl TfestProblem {
    fn n_samples(&self) -> usize {
        self.exps.iter().map(|e| e.y.len()).sum()
    }

    /// Applies the stability constraint to θ.
    fn constrain(&self, theta: &mut [f64]) {
        if !self.stable {
            return;
        }
        let (_, den) = split(theta, self.n);
        if let Some(d) = reflect_unstable(&den) {
            theta[..self.n].copy_from_slice(&d[1..]);
        }
    }

    /// Simulated outputs (concatenated) for θ; `None` when the simulation is not finite.
    fn simulate(&self, theta: &[f64], out: &mut [f64]) -> Option<()> {
        let (num, den) = split(theta, self.n);
        let sys = Discretized::new(&num, &den, 1.0).ok()?;
        let mut off = 0;
        for e in &self.exps {
            let k = e.y.len();
            let fit = match self.ic {
                InitialCondition::Zero => None,
                InitialCondition::Estimate => Some(e.y.as_slice()),
            };
            sys.simulate(&e.u, fit, &mut out[off..off + k]);
            off += k;
        }
        out.iter().all(|v| v.is_finite()).then_some(())
    }

    fn cost(&self, theta: &[f64], buf: &mut [f64]) -> f64 {
        if self.simulate(theta, buf).is_none() {
            return f64::INFINITY;
        }
        let mut s = 0.0;
        let mut off = 0;
        for e in &self.exps {
            for (k, y) in e.y.iter().enumerate() {
                s += (y - buf[off + k]).powi(2);
            }
            off += e.y.len();
        }
        s
    }

    fn y_all(&self) -> Vec<f64> {
        self.exps.iter().flat_map(|e| e.y.iter().copied()).collect()
    }

    /// Forward-difference Jacobian of the simulated output ([`crate::lsq::forward_difference_jacobian`]).
    fn jacobian(&self, theta: &[f64], yhat: &[f64]) -> Option<Mat> {
        crate::lsq::forward_difference_jacobian(self, theta, yhat)
    }

    /// Levenberg-Marquardt on the simulation error ([`crate::lsq::levenberg_marquardt`]). Returns (θ, cost,
    /// iterations, converged).
    fn refine(&self, theta0: &[f64], opts: &TfestOptions) -> (Vec<f64>, f64, usize, bool) {
        let o = crate::lsq::levenberg_marquardt(
            self,
            "Levenberg-Marquardt step",
            theta0,
            opts.max_iterations,
            opts.tolerance,
        );
        (o.theta, o.cost, o.iterations, o.converged)
    }

    /// State-variable-filter derivatives `s^i/A(s) x`, `i = 0..=n`, zoh, `A` monic of degree `n`.
    fn filter_derivs(af: &[f64], x: &[f64]) -> Option<Vec<Vec<f64>>> {
        let n = af.len() - 1;
        let mut num = vec![0.0; n];
        num[n - 1] = 1.0;
        let sys = Discretized::new(&num, af, 1.0).ok()?;
        let mut out = vec![vec![0.0; x.len()]; n + 1];
        let mut st = vec![0.0; n];
        let mut sn = vec![0.0; n];
        for (k, xk) in x.iter().enumerate() {
            // state = [f^(n-1), ..., f]
            for i in 0..n {
                out[i][k] = st[n - 1 - i];
            }
            out[n][k] = xk - (0..n).map(|i| af[i + 1] * st[i]).sum::<f64>();
            for i in 0..n {
                let row = &sys.ad[i * n..(i + 1) * n];
                sn[i] = row.iter().zip(&st).map(|(a, s)| a * s).sum::<f64>() + sys.bd[i] * xk;
            }
            std::mem::swap(&mut st, &mut sn);
        }
        out.iter().all(|c| c.iter().all(|v| v.is_finite())).then_some(out)
    }

    /// One (S)RIVC/SVF solve with prefilter `af`; `aux` are the instrument outputs (None: least squares).
    fn iv_step(&self, af: &[f64], aux: Option<&[Vec<f64>]>) -> Option<Vec<f64>> {
        let (n, m) = (self.n, self.m);
        let p = n + m + 1;
        let mut zphi = Mat::zeros(p, p);
        let mut zy = Mat::zeros(p, 1);
        for (ei, e) in self.exps.iter().enumerate() {
            let yf = Self::filter_derivs(af, &e.y)?;
            let uf = Self::filter_derivs(af, &e.u)?;
            let xf = match aux {
                Some(a) => Some(Self::filter_derivs(af, &a[ei])?),
                None => None,
            };
            let skip = (e.y.len() / 20).min(20 * n);
            let mut phi = vec![0.0; p];
            let mut zeta = vec![0.0; p];
            for k in skip..e.y.len() {
                for i in 0..n {
                    phi[i] = -yf[n - 1 - i][k];
                    zeta[i] = match &xf {
                        Some(x) => -x[n - 1 - i][k],
                        None => phi[i],
                    };
                }
                for j in 0..=m {
                    phi[n + j] = uf[m - j][k];
                    zeta[n + j] = phi[n + j];
                }
                for a in 0..p {
                    zy[(a, 0)] += zeta[a] * yf[n][k];
                    for b in 0..p {
                        zphi[(a, b)] += zeta[a] * phi[b];
                    }
                }
            }
        }
        let th = linalg::solve(&zphi, &zy).ok()?;
        let th: Vec<f64> = (0..p).map(|i| th[(i, 0)]).collect();
        th.iter().all(|v| v.is_finite()).then_some(th)
    }

    /// SRIVC from the initial filter `(s + lambda)^n`.
    fn srivc(&self, lambda: f64, iterations: usize) -> Option<Vec<f64>> {
        let n = self.n;
        let roots = vec![C64::new(-lambda, 0.0); n];
        let af0 = poly::from_roots(&roots);
        let mut theta = self.iv_step(&af0, None)?;
        for _ in 0..iterations {
            let (num, mut den) = split(&theta, n);
            if let Some(d) = reflect_unstable(&den) {
                den = d;
            }
            let sys = Discretized::new(&num, &den, 1.0).ok()?;
            let aux: Vec<Vec<f64>> = self
                .exps
                .iter()
                .map(|e| {
                    let mut o = vec![0.0; e.u.len()];
                    sys.simulate(&e.u, None, &mut o);
                    o
                })
                .collect();
            if aux.iter().any(|a| a.iter().any(|v| !v.is_finite())) {
                return Some(theta);
            }
            let Some(next) = self.iv_step(&den, Some(&aux)) else {
                break;
            };
            let dn = next
                .iter()
                .zip(&theta)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            let tn = theta.iter().map(|a| a * a).sum::<f64>().sqrt();
            theta = next;
            if dn <= 1e-9 * tn.max(1e-12) {
                break;
            }
        }
        Some(theta)
    }
}

fn rms(it: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut k) = (0.0, 0usize);
    for v in it {
        s += v * v;
        k += 1;
    }
    (s / k.max(1) as f64).sqrt()
}

/// Estimates a continuous-time transfer function with `n_poles` poles and `n_zeros` zeros from SISO data (all
/// experiments). See the module docs for the method.
pub fn tfest(data: &IdData, n_poles: usize, n_zeros: usize, opts: &TfestOptions) -> Result<TfEstimate> {
    if data.n_outputs() != 1 || data.n_inputs() != 1 {
        return Err(SysidError::param(
            "data",
            format!("{} outputs, {} inputs", data.n_outputs(), data.n_inputs()),
            "tfest needs single-input single-output data (use IdData::select)",
        ));
    }
    if n_poles == 0 || n_poles > 20 {
        return Err(SysidError::param("n_poles", n_poles, "must be within 1..=20"));
    }
    if n_zeros >= n_poles {
        return Err(SysidError::param(
            "n_zeros",
            n_zeros,
            format!("must be below the number of poles ({n_poles}): the model is strictly proper"),
        ));
    }
    data.check_excitation()?;
    if opts.max_iterations == 0 {
        return Err(SysidError::param("max_iterations", 0, "must be at least 1"));
    }
    match opts.delay {
        Delay::Fixed(d) => estimate_with_delay(data, n_poles, n_zeros, d, opts, vec![]),
        Delay::Search { max } => {
            let mut best: Option<TfEstimate> = None;
            let mut costs = vec![];
            for d in 0..=max {
                let Ok(e) = estimate_with_delay(data, n_poles, n_zeros, d, opts, vec![]) else {
                    continue;
                };
                let c = e.metrics.mse * e.metrics.n as f64;
                costs.push((d, c));
                if best.as_ref().is_none_or(|b| c < b.metrics.mse * b.metrics.n as f64) {
                    best = Some(e);
                }
            }
            let mut b = best.ok_or_else(|| SysidError::numerical("tfest delay search", "no delay gave a model"))?;
            b.delay_costs = costs;
            Ok(b)
        }
    }
}

fn estimate_with_delay(
    data: &IdData,
    n: usize,
    m: usize,
    delay: usize,
    opts: &TfestOptions,
    delay_costs: Vec<(usize, f64)>,
) -> Result<TfEstimate> {
    let ts = data.ts();
    let p = n + m + 1;
    let n_total = data.total_len();
    let n_x0 = if opts.initial_condition == InitialCondition::Estimate {
        n * data.n_experiments()
    } else {
        0
    };
    if n_total <= p + n_x0 + 2 || data.experiments().iter().any(|e| e.len() <= delay + 1) {
        return Err(SysidError::TooFewSamples {
            what: format!("tfest({n}, {m}) with delay {delay}"),
            needed: p + n_x0 + 3,
            found: n_total,
        });
    }
    let su = rms(data.experiments().iter().flat_map(|e| e.u[0].iter().copied()));
    let sy = rms(data.experiments().iter().flat_map(|e| e.y[0].iter().copied()));
    if !(su > 0.0) {
        return Err(SysidError::param(
            "input",
            "all zero",
            "the input carries no excitation",
        ));
    }
    if !(sy > 0.0) {
        return Err(SysidError::param(
            "output",
            "all zero",
            "the output is identically zero",
        ));
    }
    let exps = data
        .experiments()
        .iter()
        .map(|e| Exp {
            y: e.y[0].iter().map(|v| v / sy).collect(),
            u: delay_signal(&e.u[0], delay).iter().map(|v| v / su).collect(),
        })
        .collect();
    let prob = TfestProblem {
        exps,
        n,
        m,
        ic: opts.initial_condition,
        stable: opts.enforce_stability,
    };
    // SRIVC candidates.
    let mut buf = vec![0.0; n_total];
    let mut cands: Vec<(f64, Vec<f64>)> = vec![];
    for &lam in &opts.srivc_bandwidths {
        if let Some(mut th) = prob.srivc(lam, opts.srivc_iterations) {
            prob.constrain(&mut th);
            let c = prob.cost(&th, &mut buf);
            if c.is_finite() {
                cands.push((c, th));
            }
        }
    }
    if cands.is_empty() {
        // Fallback start: a stable all-pole guess with unit DC gain.
        let roots = vec![C64::new(-0.1, 0.0); n];
        let den = poly::from_roots(&roots);
        let mut th = den[1..].to_vec();
        th.extend(std::iter::repeat_n(0.0, m));
        th.push(den[n]);
        let c = prob.cost(&th, &mut buf);
        cands.push((c, th));
    }
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let y_all = prob.y_all();
    let sst = y_all.iter().map(|v| v * v).sum::<f64>().max(1e-300);
    let init_cost = cands[0].0;
    let mut best: Option<(Vec<f64>, f64, usize, bool)> = None;
    for (_, th0) in cands.iter().take(1) {
        let r = prob.refine(th0, opts);
        if best.as_ref().is_none_or(|b| r.1 < b.1) {
            best = Some(r);
        }
    }
    let (theta, cost, iterations, converged) = best.expect("one candidate");
    if !cost.is_finite() {
        return Err(SysidError::NotConverged {
            method: "tfest output-error refinement".into(),
            iterations,
            cost,
        });
    }
    // Covariance in normalized coordinates.
    let mut yhat = vec![0.0; n_total];
    prob.simulate(&theta, &mut yhat)
        .ok_or_else(|| SysidError::numerical("tfest", "final simulation is not finite"))?;
    let dof = (n_total - p - n_x0).max(1) as f64;
    let sigma2_n = cost / dof;
    let cov_n = prob
        .jacobian(&theta, &yhat)
        .and_then(|j| {
            let jtj = j.transpose() * &j;
            linalg::inverse(&jtj).ok()
        })
        .map(|inv| linalg::scale(&inv, sigma2_n));
    // Back to physical units.
    let mut f = vec![0.0; p];
    for i in 0..n {
        f[i] = ts.powi(-(i as i32 + 1));
    }
    for j in 0..=m {
        f[n + j] = sy / (su * ts.powi((n - m + j) as i32));
    }
    let params: Vec<f64> = theta.iter().zip(&f).map(|(t, s)| t * s).collect();
    let covariance: Vec<Vec<f64>> = (0..p)
        .map(|i| {
            (0..p)
                .map(|k| cov_n.as_ref().map_or(f64::NAN, |c| c[(i, k)] * f[i] * f[k]))
                .collect()
        })
        .collect();
    let std_errors = (0..p).map(|i| covariance[i][i].max(0.0).sqrt()).collect();
    let (num, den) = split(&params, n);
    let model = Tf::new(&num, &den)?;
    let y_phys: Vec<f64> = y_all.iter().map(|v| v * sy).collect();
    let yhat_phys: Vec<f64> = yhat.iter().map(|v| v * sy).collect();
    let met = metrics(&[&y_phys], &[&yhat_phys], p);
    let init_fit = 100.0 * (1.0 - (init_cost / sst_centered(&y_all).max(1e-300)).sqrt());
    let _ = sst;
    if opts.enforce_stability && !is_stable(&den) {
        return Err(SysidError::numerical(
            "tfest",
            "stability was enforced but the final denominator is not stable",
        ));
    }
    Ok(TfEstimate {
        model,
        delay,
        ts,
        params,
        std_errors,
        covariance,
        noise_variance: sigma2_n * sy * sy,
        metrics: met,
        init_fit,
        iterations,
        converged,
        delay_costs,
        initial_condition: opts.initial_condition,
    })
}

fn sst_centered(y: &[f64]) -> f64 {
    let m = y.iter().sum::<f64>() / y.len().max(1) as f64;
    y.iter().map(|v| (v - m).powi(2)).sum()
}
