//! MIMO LQG with integral action per output (LQI + Kalman filter) as a runnable sampled controller.
//!
//! Design ([`mimo_lqi_design`]) on a square or non-square `Ss` with `m` inputs and `p` outputs (continuous
//! models are sampled with a zero-order hold at the controller's sample time `Ts`):
//! - the plant augmented with one forward-Euler integrator per output, `ξ_{k+1} = ξ_k + Tₛ (r_k - y_k)`
//!   ([`crate::lqr::integral_augmentation`], MATLAB `lqi`'s discrete convention), and the discrete LQR
//!   `u = -K [x; ξ]`, `K = [K_x K_i]`, of the cost `sum z^T Q z + u^T R u` with
//!   `Q = blockdiag(C^T diag(q_y) C + q_x I, diag(q_i))`, `R = diag(r)` ([`crate::lqr::lqi`], the discrete
//!   Riccati equation of [`cefas_lti::matrix_eq::dare`]);
//! - the steady-state predictor Kalman filter of the plant with process noise `diag(qn)` entering with the
//!   inputs (`G = B_d`) and measurement noise `diag(rn)` ([`crate::kalman::SteadyStateKalman`], python-control
//!   `dlqe`'s gain `L = A P C^T (C P C^T + R_n)^{-1}`).
//!
//! The integral action needs `rank [A - I, B; C, D] = n + p` (no transmission zero at `z = 1`, at least as many
//! inputs as outputs); otherwise the augmented pair is not stabilizable and the Riccati solver reports it.
//!
//! Runtime ([`MimoLqiController`]), about an operating point `(u0, y0)`:
//! `u_k = u0 - K_x x̂_k - K_i ξ_k`; once the applied input `u_a` is known (after the actuator limits),
//! `x̂_{k+1} = A x̂_k + B (u_a - u0) + L (y_k - y0 - C x̂_k - D (u_a - u0))` (the estimator sees what was really
//! applied) and, per output `i`, `ξ_{i,k+1} = ξ_{i,k} + Tₛ (r_i - y_i)` unless the increment would push an input
//! that is saturated further into its limit through `K_i` (conditional integration per channel, the MIMO form of
//! Åström & Hägglund, *Advanced PID Control*, 2006, sec. 3.5). `update` allocates nothing.

use cefas_lti::linalg::{self, Mat};
use cefas_lti::Ss;

use crate::controller::Controller;
use crate::error::{ControlError, Result};
use crate::kalman::{KalmanDesign, SteadyStateKalman};
use crate::lqr::{lqi, LqrDesign};

/// Weights of the MIMO LQI design (vectors: one entry per output, input or output as named).
#[derive(Debug, Clone, PartialEq)]
pub struct MimoLqiWeights {
    /// Output-error weights (one per output): state weight `C^T diag(q_y) C`.
    pub q_y: Vec<f64>,
    /// Absolute weight added to every state's diagonal (makes every state detectable in the cost; >= 0).
    pub q_x: f64,
    /// Integral weights, one per output.
    pub q_i: Vec<f64>,
    /// Input weights, one per input.
    pub r: Vec<f64>,
    /// Process-noise variances, one per input (the noise enters with the inputs).
    pub qn: Vec<f64>,
    /// Measurement-noise variances, one per output.
    pub rn: Vec<f64>,
}

impl MimoLqiWeights {
    /// Unit weights for `m` inputs and `p` outputs (`q_x = 1e-6`, `rn = 0.01`).
    pub fn unit(m: usize, p: usize) -> Self {
        MimoLqiWeights {
            q_y: vec![1.0; p],
            q_x: 1e-6,
            q_i: vec![1.0; p],
            r: vec![1.0; m],
            qn: vec![1.0; m],
            rn: vec![0.01; p],
        }
    }
}

/// A MIMO LQI design: the sampled plant, the gains and the underlying designs.
#[derive(Debug, Clone)]
pub struct MimoLqiDesign {
    /// The plant sampled at the controller's sample time.
    pub plant: Ss,
    /// `K = [K_x K_i]` (`m x (n + p)`).
    pub k: Mat,
    /// Predictor Kalman gain (`n x p`).
    pub l: Mat,
    /// The LQR design of the augmented plant.
    pub regulator: LqrDesign,
    /// The Kalman design.
    pub filter: KalmanDesign,
}

fn check_weights(field: &str, v: &[f64], len: usize, allow_zero: bool) -> Result<()> {
    if v.len() != len {
        return Err(ControlError::DimensionMismatch {
            what: format!("MimoLqiWeights.{field}"),
            expected: len,
            found: v.len(),
        });
    }
    for (i, &x) in v.iter().enumerate() {
        if !(x.is_finite() && (x > 0.0 || (allow_zero && x == 0.0))) {
            let need = if allow_zero { ">= 0" } else { "> 0" };
            return Err(ControlError::invalid(
                format!("MimoLqiWeights.{field}[{i}]"),
                x,
                format!("must be finite and {need}"),
            ));
        }
    }
    Ok(())
}

/// Designs the MIMO LQI with Kalman filter of the module docs for `sys` sampled at `ts`.
pub fn mimo_lqi_design(sys: &Ss, ts: f64, w: &MimoLqiWeights) -> Result<MimoLqiDesign> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(ControlError::invalid("ts", ts, "must be positive and finite"));
    }
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    if n == 0 || m == 0 || p == 0 {
        return Err(ControlError::invalid(
            "sys",
            format!("{n} states, {m} inputs, {p} outputs"),
            "needs states, inputs and outputs",
        ));
    }
    check_weights("q_y", &w.q_y, p, true)?;
    check_weights("q_i", &w.q_i, p, false)?;
    check_weights("r", &w.r, m, false)?;
    check_weights("qn", &w.qn, m, true)?;
    check_weights("rn", &w.rn, p, false)?;
    check_weights("q_x", &[w.q_x], 1, true)?;
    let sd = match sys.ts() {
        None => cefas_lti::discretize::c2d_zoh(sys, ts)?,
        Some(t) if (t - ts).abs() <= 1e-9 * t => sys.clone(),
        Some(t) => {
            return Err(ControlError::SampleTimeMismatch {
                model: t,
                requested: ts,
            })
        }
    };
    let c = sd.c();
    let qx = &(&linalg::transpose(c) * &linalg::diag(&w.q_y)) * c;
    let qa = linalg::block2(
        &(&qx + &linalg::scale(&linalg::eye(n), w.q_x)),
        &Mat::zeros(n, p),
        &Mat::zeros(p, n),
        &linalg::diag(&w.q_i),
    );
    let regulator = lqi(&sd, &qa, &linalg::diag(&w.r), None)?;
    let filter = SteadyStateKalman::new(&sd, Some(sd.b()), &linalg::diag(&w.qn), &linalg::diag(&w.rn), None)?.design;
    Ok(MimoLqiDesign {
        k: regulator.k.clone(),
        l: filter.l.clone(),
        plant: sd,
        regulator,
        filter,
    })
}

/// The MIMO LQI with Kalman filter as a sampled [`Controller`]; see the module documentation.
#[derive(Debug, Clone)]
pub struct MimoLqiController {
    n: usize,
    m: usize,
    p: usize,
    ts: f64,
    /// Row-major `A (n x n)`, `B (n x m)`, `C (p x n)`, `D (p x m)`, `L (n x p)`, `K_x (m x n)`, `K_i (m x p)`.
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    l: Vec<f64>,
    kx: Vec<f64>,
    ki: Vec<f64>,
    u0: Vec<f64>,
    y0: Vec<f64>,
    xh: Vec<f64>,
    tmp: Vec<f64>,
    innov: Vec<f64>,
    du: Vec<f64>,
    xi: Vec<f64>,
    // the last sample: reference, measurement, commanded and applied input
    r_last: Vec<f64>,
    y_last: Vec<f64>,
    u_cmd: Vec<f64>,
    u_app: Vec<f64>,
    pending: bool,
}

fn flat(a: &Mat) -> Vec<f64> {
    let (r, c) = (a.nrows(), a.ncols());
    (0..r * c).map(|k| a[(k / c, k % c)]).collect()
}

impl MimoLqiController {
    /// Designs ([`mimo_lqi_design`]) and builds the controller acting about the operating point `(u0, y0)`
    /// (one entry per input and per output; the model is in deviations from it).
    pub fn design(sys: &Ss, ts: f64, w: &MimoLqiWeights, u0: &[f64], y0: &[f64]) -> Result<Self> {
        let d = mimo_lqi_design(sys, ts, w)?;
        Self::from_design(&d, ts, u0, y0)
    }

    /// Builds the controller from a design.
    pub fn from_design(d: &MimoLqiDesign, ts: f64, u0: &[f64], y0: &[f64]) -> Result<Self> {
        let sd = &d.plant;
        let (n, m, p) = (sd.n_states(), sd.n_inputs(), sd.n_outputs());
        for (field, v, len) in [("u0", u0, m), ("y0", y0, p)] {
            if v.len() != len {
                return Err(ControlError::DimensionMismatch {
                    what: format!("operating point {field}"),
                    expected: len,
                    found: v.len(),
                });
            }
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(ControlError::invalid(format!("{field}[{i}]"), x, "must be finite"));
            }
        }
        if d.k.nrows() != m || d.k.ncols() != n + p || d.l.nrows() != n || d.l.ncols() != p {
            return Err(ControlError::DimensionMismatch {
                what: "MIMO LQI gains (K: m x (n + p), L: n x p)".into(),
                expected: m * (n + p) + n * p,
                found: d.k.nrows() * d.k.ncols() + d.l.nrows() * d.l.ncols(),
            });
        }
        Ok(MimoLqiController {
            n,
            m,
            p,
            ts,
            a: flat(sd.a()),
            b: flat(sd.b()),
            c: flat(sd.c()),
            d: flat(sd.d()),
            l: flat(&d.l),
            kx: flat(&linalg::sub(&d.k, 0, m, 0, n)),
            ki: flat(&linalg::sub(&d.k, 0, m, n, n + p)),
            u0: u0.to_vec(),
            y0: y0.to_vec(),
            xh: vec![0.0; n],
            tmp: vec![0.0; n],
            innov: vec![0.0; p],
            du: vec![0.0; m],
            xi: vec![0.0; p],
            r_last: vec![0.0; p],
            y_last: vec![0.0; p],
            u_cmd: vec![0.0; m],
            u_app: vec![0.0; m],
            pending: false,
        })
    }

    /// The integrator states `ξ` (one per output).
    pub fn integrators(&self) -> &[f64] {
        &self.xi
    }

    /// The state estimate `x̂` (deviation from the operating point).
    pub fn estimate(&self) -> &[f64] {
        &self.xh
    }

    fn propagate(&mut self) {
        let (n, m, p) = (self.n, self.m, self.p);
        for j in 0..m {
            self.du[j] = self.u_app[j] - self.u0[j];
        }
        for i in 0..p {
            let cx: f64 = (0..n).map(|q| self.c[i * n + q] * self.xh[q]).sum();
            let du: f64 = (0..m).map(|j| self.d[i * m + j] * self.du[j]).sum();
            self.innov[i] = self.y_last[i] - self.y0[i] - cx - du;
        }
        for r in 0..n {
            let ax: f64 = (0..n).map(|q| self.a[r * n + q] * self.xh[q]).sum();
            let bu: f64 = (0..m).map(|j| self.b[r * m + j] * self.du[j]).sum();
            let li: f64 = (0..p).map(|i| self.l[r * p + i] * self.innov[i]).sum();
            self.tmp[r] = ax + bu + li;
        }
        std::mem::swap(&mut self.xh, &mut self.tmp);
        for i in 0..p {
            let e = self.r_last[i] - self.y_last[i];
            let winds = (0..m).any(|j| {
                let push = -self.ki[j * p + i] * self.ts * e;
                let (ua, uc) = (self.u_app[j], self.u_cmd[j]);
                (ua < uc && push > 0.0) || (ua > uc && push < 0.0)
            });
            if !winds {
                self.xi[i] += self.ts * e;
            }
        }
    }
}

impl Controller for MimoLqiController {
    fn n_measurements(&self) -> usize {
        self.p
    }
    fn n_controls(&self) -> usize {
        self.m
    }
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {
        self.xh.iter_mut().for_each(|x| *x = 0.0);
        self.xi.iter_mut().for_each(|x| *x = 0.0);
        self.pending = false;
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        if self.pending {
            self.propagate();
        }
        let (n, m, p) = (self.n, self.m, self.p);
        for j in 0..m {
            let kx: f64 = (0..n).map(|q| self.kx[j * n + q] * self.xh[q]).sum();
            let ki: f64 = (0..p).map(|i| self.ki[j * p + i] * self.xi[i]).sum();
            let v = self.u0[j] - kx - ki;
            u[j] = v;
            self.u_cmd[j] = v;
            self.u_app[j] = v;
        }
        for i in 0..p {
            self.r_last[i] = r.get(i).copied().unwrap_or(self.y0[i]);
            self.y_last[i] = y[i];
        }
        self.pending = true;
    }
    fn applied(&mut self, u_applied: &[f64]) {
        for (j, &ua) in u_applied.iter().enumerate().take(self.m) {
            self.u_app[j] = ua;
        }
    }
    fn name(&self) -> String {
        "MIMO LQI".into()
    }
}
