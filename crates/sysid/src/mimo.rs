//! Multi-input multi-output continuous-time transfer-function estimation ([`tfest_mimo`]) and its validation
//! per output ([`compare_mimo_tf`]).
//!
//! The model of output `i` is the multi-input single-output (MISO) sum
//! `y_i(t) = sum_j G_ij(s) u_j(t - d_ij Ts)` with `G_ij = B_ij(s) / A_ij(s)`, `n` poles and `m < n` zeros per pair,
//! each output estimated on its own (an output-error model has no noise coupling between outputs, so the MIMO
//! least-squares problem separates by output; Ljung, *System Identification*, 2nd ed., sec. 4.2 and 10.3).
//! Two denominator structures ([`Denominator`]):
//! - **separate** (`A_ij` per pair, MATLAB `tfest(data, np)` on MISO data): `nu (n + m + 1)` parameters per
//!   output; the free response (initial state) has `n` states per input;
//! - **common** (`A_ij = A_i` for every input of output `i`, the "common denominator" MISO form): `n + nu (m + 1)`
//!   parameters; the free response has `n` states.
//!
//! Method, per output (signals scaled by their RMS values, time by the sample time, as in [`crate::tfest`]):
//! 1. every pair `(i, j)` is estimated alone by SISO [`tfest`] (the other inputs act as a disturbance
//!    uncorrelated with `u_j` when the inputs are independent), which also searches its delay when asked;
//! 2. the numerators are re-estimated jointly by linear least squares for the pair denominators found in 1
//!    (separate) or, for the common structure, for each pair's denominator in turn (the lowest cost wins);
//! 3. all parameters are refined by Levenberg-Marquardt on the simulation error `y_i - ŷ_i(θ)`, the
//!    zero-order-hold simulation of every pair being exact for piecewise-constant inputs; with
//!    [`InitialCondition::Estimate`] the initial state of every experiment is the linear least-squares fit of
//!    the free responses of `1/A(s)` (variable projection).
//!
//! Delays ([`MimoDelay`]): fixed per pair; separate delays, started from the SISO searches of step 1 and then
//! improved by a coordinate search on the joint cost (each pair's delay over `0..=max` with the others fixed, at
//! most two sweeps: a SISO delay estimate can be biased by the other inputs or mimicked by a
//! non-minimum-phase zero); or one delay per output shared by its inputs and chosen by the lowest joint cost
//! (shared delays). The parameter
//! covariance is not computed for MIMO models.

use cefas_lti::{linalg, poly, Mat, Tf, C64};
use serde::Serialize;

use crate::compare::Comparison;
use crate::data::IdData;
use crate::error::{Result, SysidError};
use crate::fit::{metrics, FitMetrics};
use crate::lsq::lstsq;
use crate::tfest::{delay_signal, reflect_unstable, tfest, Delay, Discretized, InitialCondition, TfestOptions};

/// Denominator structure of each output's multi-input model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Denominator {
    /// One denominator per input-output pair.
    Separate,
    /// One denominator per output, shared by all its inputs.
    Common,
}

/// Input delays of a MIMO estimate (in samples).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum MimoDelay {
    /// Known delays `[output][input]`; an empty matrix means no delay anywhere.
    Fixed(Vec<Vec<usize>>),
    /// Each pair's delay searched over `0..=max` by its SISO estimate (separate delays).
    SearchSeparate {
        /// Largest delay tried.
        max: usize,
    },
    /// One delay per output for all its inputs, searched over `0..=max` by the lowest joint cost.
    SearchShared {
        /// Largest delay tried.
        max: usize,
    },
}

/// Options of [`tfest_mimo`].
#[derive(Debug, Clone, PartialEq)]
pub struct MimoTfestOptions {
    /// Denominator structure (default: separate).
    pub denominator: Denominator,
    /// Delays (default: none).
    pub delay: MimoDelay,
    /// Initial condition, iterations, tolerance, stability and SRIVC settings (its `delay` is ignored).
    pub base: TfestOptions,
}

impl Default for MimoTfestOptions {
    fn default() -> Self {
        MimoTfestOptions {
            denominator: Denominator::Separate,
            delay: MimoDelay::Fixed(vec![]),
            base: TfestOptions::default(),
        }
    }
}

/// One input-output pair of a MIMO estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct PairModel {
    /// `G_ij(s)` without its delay (monic denominator).
    pub model: Tf,
    /// Input delay in samples.
    pub delay: usize,
}

/// The estimate of one output (all its inputs).
#[derive(Debug, Clone, PartialEq)]
pub struct MisoEstimate {
    /// One model per input.
    pub pairs: Vec<PairModel>,
    /// Parameters in physical units: separate `[a_1..a_n, b_0..b_m]` per input in turn; common
    /// `[a_1..a_n]` then `[b_0..b_m]` per input.
    pub params: Vec<f64>,
    /// Fit figures on the estimation data.
    pub metrics: FitMetrics,
    /// Fit (%) of the initial model (steps 1-2 of the module docs).
    pub init_fit: f64,
    /// Levenberg-Marquardt iterations done.
    pub iterations: usize,
    /// Whether the refinement met its tolerance.
    pub converged: bool,
    /// Joint cost per shared delay tried (empty unless [`MimoDelay::SearchShared`]).
    pub delay_costs: Vec<(usize, f64)>,
}

/// A MIMO estimate: one [`MisoEstimate`] per output.
#[derive(Debug, Clone, PartialEq)]
pub struct MimoTfEstimate {
    /// Per output.
    pub outputs: Vec<MisoEstimate>,
    /// Structure used.
    pub denominator: Denominator,
    /// Initial condition handling used.
    pub initial_condition: InitialCondition,
    /// Sample time of the data (s).
    pub ts: f64,
}

impl MimoTfEstimate {
    /// `G_ij`.
    pub fn model(&self, output: usize, input: usize) -> &Tf {
        &self.outputs[output].pairs[input].model
    }

    /// Delay of pair `(output, input)` in samples.
    pub fn delay(&self, output: usize, input: usize) -> usize {
        self.outputs[output].pairs[input].delay
    }

    /// Estimation fit (%) per output.
    pub fn fits(&self) -> Vec<f64> {
        self.outputs.iter().map(|o| o.metrics.fit).collect()
    }
}

/// The polynomials of one MISO model: numerator per input, the distinct denominators and which one each input
/// uses.
struct MisoPolys {
    nums: Vec<Vec<f64>>,
    dens: Vec<Vec<f64>>,
    den_of: Vec<usize>,
}

#[derive(Clone, Copy)]
struct MimoShape {
    nu: usize,
    n: usize,
    m: usize,
    common: bool,
}

impl MimoShape {
    fn n_params(&self) -> usize {
        if self.common {
            self.n + self.nu * (self.m + 1)
        } else {
            self.nu * (self.n + self.m + 1)
        }
    }

    fn n_dens(&self) -> usize {
        if self.common {
            1
        } else {
            self.nu
        }
    }

    /// `(offset of a, offset of b)` of input `j` in θ.
    fn offsets(&self, j: usize) -> (usize, usize) {
        if self.common {
            (0, self.n + j * (self.m + 1))
        } else {
            let o = j * (self.n + self.m + 1);
            (o, o + self.n)
        }
    }

    fn polys(&self, theta: &[f64]) -> MisoPolys {
        let (n, m) = (self.n, self.m);
        let mut dens = vec![];
        let mut nums = vec![];
        let mut den_of = vec![];
        for j in 0..self.nu {
            let (oa, ob) = self.offsets(j);
            if !self.common || j == 0 {
                let mut d = vec![1.0];
                d.extend_from_slice(&theta[oa..oa + n]);
                dens.push(d);
            }
            nums.push(theta[ob..ob + m + 1].to_vec());
            den_of.push(if self.common { 0 } else { j });
        }
        MisoPolys { nums, dens, den_of }
    }

    fn theta(&self, p: &MisoPolys) -> Vec<f64> {
        let mut th = vec![0.0; self.n_params()];
        for j in 0..self.nu {
            let (oa, ob) = self.offsets(j);
            th[oa..oa + self.n].copy_from_slice(&p.dens[p.den_of[j]][1..]);
            th[ob..ob + self.m + 1].copy_from_slice(&p.nums[j]);
        }
        th
    }
}

/// Free responses `c A_d^k` of `1/den` (observable for every monic `den`), `k = 0..len`, one column block of `n`
/// per distinct denominator.
fn free_basis(dens: &[Vec<f64>], ts: f64, len: usize) -> Option<Vec<Vec<f64>>> {
    let mut cols = vec![];
    for den in dens {
        let sys = Discretized::new(&[1.0], den, ts).ok()?;
        let n = sys.n;
        let mut o = sys.c.clone();
        let mut on = vec![0.0; n];
        let mut block = vec![vec![0.0; len]; n];
        for k in 0..len {
            for i in 0..n {
                block[i][k] = o[i];
            }
            for j in 0..n {
                on[j] = (0..n).map(|i| o[i] * sys.ad[i * n + j]).sum();
            }
            std::mem::swap(&mut o, &mut on);
        }
        cols.extend(block);
    }
    Some(cols)
}

/// Simulates `sum_j num_j / den_{d(j)} u_j` (inputs already delayed) with a zero-order hold at `ts`; with
/// `fit_to` adds the least-squares initial-state response fitted to it.
fn miso_sim(p: &MisoPolys, u: &[Vec<f64>], ts: f64, fit_to: Option<&[f64]>) -> Option<Vec<f64>> {
    let len = u.first().map_or(0, |c| c.len());
    let mut out = vec![0.0; len];
    let mut tmp = vec![0.0; len];
    for (j, uj) in u.iter().enumerate() {
        let sys = Discretized::new(&p.nums[j], &p.dens[p.den_of[j]], ts).ok()?;
        sys.simulate(uj, None, &mut tmp);
        out.iter_mut().zip(&tmp).for_each(|(o, t)| *o += t);
    }
    if let Some(y) = fit_to {
        let basis = free_basis(&p.dens, ts, len)?;
        let q = basis.len();
        let mut g = vec![0.0; q * q];
        let mut h = vec![0.0; q];
        for k in 0..len {
            let r = y[k] - out[k];
            for a in 0..q {
                h[a] += basis[a][k] * r;
                for b in 0..q {
                    g[a * q + b] += basis[a][k] * basis[b][k];
                }
            }
        }
        let tr: f64 = (0..q).map(|a| g[a * q + a]).sum();
        let gm = Mat::from_fn(q, q, |a, b| {
            g[a * q + b] + if a == b { 1e-12 * tr + 1e-300 } else { 0.0 }
        });
        let hm = Mat::from_fn(q, 1, |a, _| h[a]);
        if let Ok(x0) = linalg::solve(&gm, &hm) {
            for (k, o) in out.iter_mut().enumerate() {
                *o += (0..q).map(|a| basis[a][k] * x0[(a, 0)]).sum::<f64>();
            }
        }
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// One output's normalized problem (`Ts = 1`, unit-RMS signals, inputs delayed).
struct Miso {
    exps: Vec<(Vec<f64>, Vec<Vec<f64>>)>,
    shape: MimoShape,
    ic: InitialCondition,
    stable: bool,
}

impl crate::lsq::SimulationErrorProblem for Miso {
    fn n_samples(&self) -> usize {
        Miso::n_samples(self)
    }
    fn measured(&self) -> Vec<f64> {
        self.y_all()
    }
    fn constrain(&self, theta: &mut [f64]) {
        Miso::constrain(self, theta)
    }
    fn simulate(&self, theta: &[f64], out: &mut [f64]) -> Option<()> {
        Miso::simulate(self, theta, out)
    }
    fn cost(&self, theta: &[f64], out: &mut [f64]) -> f64 {
        Miso::cost(self, theta, out)
    }
}

impl Miso {
    fn n_samples(&self) -> usize {
        self.exps.iter().map(|e| e.0.len()).sum()
    }

    fn y_all(&self) -> Vec<f64> {
        self.exps.iter().flat_map(|e| e.0.iter().copied()).collect()
    }

    fn constrain(&self, theta: &mut [f64]) {
        if !self.stable {
            return;
        }
        let mut p = self.shape.polys(theta);
        p.dens = p
            .dens
            .iter()
            .map(|d| reflect_unstable(d).unwrap_or_else(|| d.clone()))
            .collect();
        theta.copy_from_slice(&self.shape.theta(&p));
    }

    fn simulate(&self, theta: &[f64], out: &mut [f64]) -> Option<()> {
        let p = self.shape.polys(theta);
        let mut off = 0;
        for (y, u) in &self.exps {
            let fit = (self.ic == InitialCondition::Estimate).then_some(y.as_slice());
            let s = miso_sim(&p, u, 1.0, fit)?;
            out[off..off + y.len()].copy_from_slice(&s);
            off += y.len();
        }
        Some(())
    }

    fn cost(&self, theta: &[f64], buf: &mut [f64]) -> f64 {
        if self.simulate(theta, buf).is_none() {
            return f64::INFINITY;
        }
        self.y_all().iter().zip(buf.iter()).map(|(a, b)| (a - b).powi(2)).sum()
    }

    /// Levenberg-Marquardt on the simulation error ([`crate::lsq::levenberg_marquardt`], as [`crate::tfest`]).
    fn refine(&self, theta0: &[f64], opts: &TfestOptions) -> (Vec<f64>, f64, usize, bool) {
        let o = crate::lsq::levenberg_marquardt(
            self,
            "MIMO tfest Levenberg-Marquardt step",
            theta0,
            opts.max_iterations,
            opts.tolerance,
        );
        (o.theta, o.cost, o.iterations, o.converged)
    }

    /// Numerators by linear least squares for fixed denominators (and initial states with `Estimate`).
    fn ls_numerators(&self, dens: &[Vec<f64>], den_of: &[usize]) -> Option<Vec<f64>> {
        let MimoShape { nu, m, .. } = self.shape;
        let n_s = self.n_samples();
        let nb = nu * (m + 1);
        let nfree = if self.ic == InitialCondition::Estimate {
            self.shape.n * dens.len() * self.exps.len()
        } else {
            0
        };
        let mut reg = Mat::zeros(n_s, nb + nfree);
        let mut off = 0;
        for (e, (y, u)) in self.exps.iter().enumerate() {
            let len = y.len();
            let mut tmp = vec![0.0; len];
            for j in 0..nu {
                for k in 0..=m {
                    let mut num = vec![0.0; m + 1];
                    num[k] = 1.0;
                    let sys = Discretized::new(&num, &dens[den_of[j]], 1.0).ok()?;
                    sys.simulate(&u[j], None, &mut tmp);
                    for t in 0..len {
                        reg[(off + t, j * (m + 1) + k)] = tmp[t];
                    }
                }
            }
            if nfree > 0 {
                let basis = free_basis(dens, 1.0, len)?;
                let q = basis.len();
                for (a, col) in basis.iter().enumerate() {
                    for t in 0..len {
                        reg[(off + t, nb + e * q + a)] = col[t];
                    }
                }
            }
            off += len;
        }
        let y = self.y_all();
        let (x, _) = lstsq("MIMO tfest numerators", &reg, &y)
            .or_else(|_| lstsq("MIMO tfest numerators", &linalg::sub(&reg, 0, n_s, 0, nb), &y))
            .ok()?;
        let p = MisoPolys {
            nums: (0..nu).map(|j| x[j * (m + 1)..(j + 1) * (m + 1)].to_vec()).collect(),
            dens: dens.to_vec(),
            den_of: den_of.to_vec(),
        };
        Some(self.shape.theta(&p))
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

fn default_den(n: usize) -> Vec<f64> {
    poly::from_roots(&vec![C64::new(-0.1, 0.0); n])
}

/// Estimates one continuous-time transfer function per input-output pair with `n_poles` poles and `n_zeros`
/// zeros from multi-input multi-output data (all experiments); see the module docs for the method. SISO data
/// gives the same model structure as [`tfest`].
pub fn tfest_mimo(data: &IdData, n_poles: usize, n_zeros: usize, opts: &MimoTfestOptions) -> Result<MimoTfEstimate> {
    let (ny, nu) = (data.n_outputs(), data.n_inputs());
    if ny == 0 || nu == 0 {
        return Err(SysidError::param(
            "data",
            format!("{ny} outputs, {nu} inputs"),
            "needs at least one input and one output",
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
    if opts.base.max_iterations == 0 {
        return Err(SysidError::param("max_iterations", 0, "must be at least 1"));
    }
    if let MimoDelay::Fixed(d) = &opts.delay {
        if !d.is_empty() && (d.len() != ny || d.iter().any(|r| r.len() != nu)) {
            return Err(SysidError::param(
                "delay",
                format!("{d:?}"),
                format!("needs {ny} rows (outputs) of {nu} delays (inputs)"),
            ));
        }
    }
    data.check_excitation()?;
    let shape = MimoShape {
        nu,
        n: n_poles,
        m: n_zeros,
        common: opts.denominator == Denominator::Common,
    };
    let mut outputs = vec![];
    for i in 0..ny {
        let est = match &opts.delay {
            MimoDelay::SearchShared { max } => {
                let mut best: Option<MisoEstimate> = None;
                let mut costs = vec![];
                for d in 0..=*max {
                    let Ok(e) = estimate_output(data, i, shape, &DelayPlan::All(d), opts) else {
                        continue;
                    };
                    let c = e.metrics.mse * e.metrics.n as f64;
                    costs.push((d, c));
                    if best.as_ref().is_none_or(|b| c < b.metrics.mse * b.metrics.n as f64) {
                        best = Some(e);
                    }
                }
                let mut b = best.ok_or_else(|| {
                    SysidError::numerical(
                        "MIMO tfest shared-delay search",
                        format!("no delay gave a model for output {i}"),
                    )
                })?;
                b.delay_costs = costs;
                b
            }
            MimoDelay::SearchSeparate { max } => {
                let mut best = estimate_output(data, i, shape, &DelayPlan::Search(*max), opts)?;
                let mut delays: Vec<usize> = best.pairs.iter().map(|p| p.delay).collect();
                let sse = |e: &MisoEstimate| e.metrics.mse * e.metrics.n as f64;
                // coordinate search on the joint cost (a pair's SISO delay can be biased by the other inputs
                // or mimicked by a non-minimum-phase zero)
                for _sweep in 0..if nu > 1 { 2 } else { 0 } {
                    let mut changed = false;
                    for j in 0..nu {
                        let current = delays[j];
                        for d in (0..=*max).filter(|&d| d != current) {
                            let mut trial = delays.clone();
                            trial[j] = d;
                            let Ok(e) = estimate_output(data, i, shape, &DelayPlan::Each(trial.clone()), opts) else {
                                continue;
                            };
                            if sse(&e) < sse(&best) * (1.0 - 1e-9) {
                                best = e;
                                delays = trial;
                                changed = true;
                            }
                        }
                    }
                    if !changed {
                        break;
                    }
                }
                best
            }
            MimoDelay::Fixed(d) if d.is_empty() => estimate_output(data, i, shape, &DelayPlan::All(0), opts)?,
            MimoDelay::Fixed(d) => estimate_output(data, i, shape, &DelayPlan::Each(d[i].clone()), opts)?,
        };
        outputs.push(est);
    }
    Ok(MimoTfEstimate {
        outputs,
        denominator: opts.denominator,
        initial_condition: opts.base.initial_condition,
        ts: data.ts(),
    })
}

enum DelayPlan {
    All(usize),
    Each(Vec<usize>),
    Search(usize),
}

fn estimate_output(
    data: &IdData,
    i: usize,
    sh: MimoShape,
    plan: &DelayPlan,
    opts: &MimoTfestOptions,
) -> Result<MisoEstimate> {
    let ts = data.ts();
    let MimoShape { nu, n, m, .. } = sh;
    // 1. SISO estimates per pair (denominators and, with a search, delays).
    let mut dens = vec![];
    let mut delays = vec![];
    for j in 0..nu {
        let delay = match plan {
            DelayPlan::All(d) => Delay::Fixed(*d),
            DelayPlan::Each(d) => Delay::Fixed(d[j]),
            DelayPlan::Search(max) => Delay::Search { max: *max },
        };
        let siso = data.select(i, j)?;
        let o = TfestOptions {
            delay,
            ..opts.base.clone()
        };
        match tfest(&siso, n, m, &o) {
            Ok(e) => {
                let den = poly::trim(e.model.den());
                let lead = den[0];
                // normalized time: a_k (Ts = 1) = a_k ts^k
                dens.push((0..=n).map(|k| den[k] / lead * ts.powi(k as i32)).collect::<Vec<f64>>());
                delays.push(e.delay);
            }
            Err(_) => {
                dens.push(default_den(n));
                delays.push(match delay {
                    Delay::Fixed(d) => d,
                    Delay::Search { .. } => 0,
                });
            }
        }
    }
    let n_total = data.total_len();
    let n_x0 = if opts.base.initial_condition == InitialCondition::Estimate {
        n * sh.n_dens() * data.n_experiments()
    } else {
        0
    };
    let p = sh.n_params();
    if n_total <= p + n_x0 + 2
        || data
            .experiments()
            .iter()
            .any(|e| e.len() <= delays.iter().max().unwrap_or(&0) + 1)
    {
        return Err(SysidError::TooFewSamples {
            what: format!("MIMO tfest({n}, {m}) of output {i} with delays {delays:?}"),
            needed: p + n_x0 + 3,
            found: n_total,
        });
    }
    let sy = rms(data.experiments().iter().flat_map(|e| e.y[i].iter().copied()));
    let su: Vec<f64> = (0..nu)
        .map(|j| rms(data.experiments().iter().flat_map(|e| e.u[j].iter().copied())))
        .collect();
    let exps = data
        .experiments()
        .iter()
        .map(|e| {
            let y = e.y[i].iter().map(|v| v / sy).collect();
            let u = (0..nu)
                .map(|j| delay_signal(&e.u[j], delays[j]).iter().map(|v| v / su[j]).collect())
                .collect();
            (y, u)
        })
        .collect();
    let prob = Miso {
        exps,
        shape: sh,
        ic: opts.base.initial_condition,
        stable: opts.base.enforce_stability,
    };
    // 2. numerators by least squares for the candidate denominators.
    let mut buf = vec![0.0; n_total];
    let cands: Vec<(Vec<Vec<f64>>, Vec<usize>)> = if sh.common {
        let mut c: Vec<_> = dens.iter().map(|d| (vec![d.clone()], vec![0; nu])).collect();
        c.push((vec![default_den(n)], vec![0; nu]));
        c
    } else {
        vec![(dens.clone(), (0..nu).collect())]
    };
    let mut best: Option<(f64, Vec<f64>)> = None;
    for (ds, of) in &cands {
        let Some(mut th) = prob.ls_numerators(ds, of) else {
            continue;
        };
        prob.constrain(&mut th);
        let c = prob.cost(&th, &mut buf);
        if c.is_finite() && best.as_ref().is_none_or(|b| c < b.0) {
            best = Some((c, th));
        }
    }
    let (init_cost, th0) = match best {
        Some(b) => b,
        None => {
            let th = sh.theta(&MisoPolys {
                nums: vec![vec![0.0; m + 1]; nu],
                dens: vec![default_den(n); sh.n_dens()],
                den_of: (0..nu).map(|j| if sh.common { 0 } else { j }).collect(),
            });
            (prob.cost(&th, &mut buf), th)
        }
    };
    // 3. joint output-error refinement.
    let (theta, cost, iterations, converged) = prob.refine(&th0, &opts.base);
    if !cost.is_finite() {
        return Err(SysidError::NotConverged {
            method: format!("MIMO tfest refinement of output {i}"),
            iterations,
            cost,
        });
    }
    let mut yhat = vec![0.0; n_total];
    prob.simulate(&theta, &mut yhat)
        .ok_or_else(|| SysidError::numerical("MIMO tfest", format!("final simulation of output {i} is not finite")))?;
    // Back to physical units.
    let mut params = theta.clone();
    for j in 0..nu {
        let (oa, ob) = sh.offsets(j);
        if !sh.common || j == 0 {
            for k in 0..n {
                params[oa + k] = theta[oa + k] * ts.powi(-(k as i32 + 1));
            }
        }
        for k in 0..=m {
            params[ob + k] = theta[ob + k] * sy / (su[j] * ts.powi((n - m + k) as i32));
        }
    }
    let phys = sh.polys(&params);
    let pairs = (0..nu)
        .map(|j| {
            Ok(PairModel {
                model: Tf::new(&phys.nums[j], &phys.dens[phys.den_of[j]])?,
                delay: delays[j],
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let y_all = prob.y_all();
    let y_phys: Vec<f64> = y_all.iter().map(|v| v * sy).collect();
    let yhat_phys: Vec<f64> = yhat.iter().map(|v| v * sy).collect();
    let sst: f64 = {
        let mean = y_all.iter().sum::<f64>() / y_all.len().max(1) as f64;
        y_all.iter().map(|v| (v - mean).powi(2)).sum::<f64>().max(1e-300)
    };
    Ok(MisoEstimate {
        pairs,
        params,
        metrics: metrics(&[&y_phys], &[&yhat_phys], p),
        init_fit: 100.0 * (1.0 - (init_cost / sst).sqrt()),
        iterations,
        converged,
        delay_costs: vec![],
    })
}

/// Compares a MIMO estimate with data, one [`Comparison`] per output (simulation with the initial state per
/// `ic`, fitted per experiment by least squares as in the estimation). The data must have the estimate's
/// channel counts.
pub fn compare_mimo_tf(est: &MimoTfEstimate, data: &IdData, ic: InitialCondition) -> Result<Vec<Comparison>> {
    let ny = est.outputs.len();
    let nu = est.outputs.first().map_or(0, |o| o.pairs.len());
    if data.n_outputs() != ny || data.n_inputs() != nu {
        return Err(SysidError::Dimension {
            what: "channels (outputs x inputs) of the comparison data".into(),
            expected: ny * nu,
            found: data.n_outputs() * data.n_inputs(),
        });
    }
    let mut out = vec![];
    for (i, o) in est.outputs.iter().enumerate() {
        let mut dens: Vec<Vec<f64>> = vec![];
        let mut den_of = vec![];
        let mut nums = vec![];
        for pm in &o.pairs {
            let den = poly::trim(pm.model.den());
            let lead = den[0];
            let den: Vec<f64> = den.iter().map(|v| v / lead).collect();
            nums.push(poly::trim(pm.model.num()).iter().map(|v| v / lead).collect());
            match dens.iter().position(|d| *d == den) {
                Some(k) if est.denominator == Denominator::Common => den_of.push(k),
                _ => {
                    dens.push(den);
                    den_of.push(dens.len() - 1);
                }
            }
        }
        let p = MisoPolys { nums, dens, den_of };
        let mut yhat = vec![];
        for e in data.experiments() {
            let u: Vec<Vec<f64>> = (0..nu).map(|j| delay_signal(&e.u[j], o.pairs[j].delay)).collect();
            let fit = (ic == InitialCondition::Estimate).then_some(e.y[i].as_slice());
            let s = miso_sim(&p, &u, data.ts(), fit).ok_or_else(|| {
                SysidError::numerical("compare_mimo_tf", format!("simulation of output {i} is not finite"))
            })?;
            yhat.push(s);
        }
        let ys: Vec<&[f64]> = data.experiments().iter().map(|e| e.y[i].as_slice()).collect();
        let hs: Vec<&[f64]> = yhat.iter().map(|h| h.as_slice()).collect();
        out.push(Comparison {
            metrics: metrics(&ys, &hs, o.params.len()),
            yhat,
        });
    }
    Ok(out)
}
