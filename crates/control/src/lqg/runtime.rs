//! The tracking LQG as a runnable sampled controller, beside its design (python-control's
//! `create_statefbk_iosystem` is the model: the design function returns the thing that runs).
//!
//! [`TrackingLqgController::design`] designs a discrete LQI with a predictor Kalman filter
//! ([`super::lqg_tracking`]) on a continuous single-input single-output model, sampled with a zero-order hold
//! at the controller's sample time, in balanced state coordinates and with the input expressed in a chosen
//! unit ([`LqgWeights::input_unit`]); the runtime then acts on deviations from an operating point
//! `(u0, y0)`:
//!
//! `u_k = u0 - K_x x̂_k - K_i ξ_k`; once the applied input `u_a` is known (after the actuator limits),
//! `x̂_{k+1} = A x̂_k + B (u_a - u0) + L (y_k - y0 - C x̂_k - D (u_a - u0))` and `ξ_{k+1} = ξ_k + Tₛ (r_k - y_k)`
//! unless an input is saturated and the integration would push it further (conditional-integration
//! anti-windup, Åström & Hägglund, *Advanced PID Control*, 2006, sec. 3.5). `update` allocates nothing.

use cefas_lti::linalg;
use cefas_lti::Ss;

use crate::controller::Controller;
use crate::error::{ControlError, Result};

/// Weights of the SISO tracking-LQG design recipe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqgWeights {
    /// LQI state weight `q_y C^T C` (plus 1e-9 of its largest entry on the diagonal): the output error.
    pub q_y: f64,
    /// Weight of the integral of the error.
    pub q_i: f64,
    /// Input weight (per `input_unit`²).
    pub r: f64,
    /// Covariance of the process noise, entering with the input (`G = B`).
    pub qn: f64,
    /// Covariance of the measurement noise (output units²).
    pub rn: f64,
    /// The design's input unit (e.g. 1e-3 to design in millivolts when a model's gain is huge per volt and the
    /// Riccati pencil would be badly scaled).
    pub input_unit: f64,
}

impl Default for LqgWeights {
    fn default() -> Self {
        LqgWeights {
            q_y: 1.0,
            q_i: 1.0,
            r: 1.0,
            qn: 1.0,
            rn: 0.01,
            input_unit: 1.0,
        }
    }
}

/// The operating point `(u0, y0)` a controller designed on a linearization acts about.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OperatingPoint {
    /// Input at the operating point.
    pub u0: f64,
    /// Output at the operating point.
    pub y0: f64,
}

/// Tracking LQG (LQI with a predictor Kalman filter) as a sampled controller; see the module documentation.
#[derive(Debug, Clone)]
pub struct TrackingLqgController {
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: f64,
    l: Vec<f64>,
    kx: Vec<f64>,
    ki: f64,
    input_unit: f64,
    ts: f64,
    op: OperatingPoint,
    xh: Vec<f64>,
    tmp: Vec<f64>,
    xi: f64,
    /// (r, y, u computed, u applied) of the last sample, applied to the state at the next update.
    pending: Option<(f64, f64, f64, f64)>,
}

impl TrackingLqgController {
    /// Designs the tracking LQG on the continuous SISO model `sys` (deviations from `op`), sampled at `ts`.
    pub fn design(sys: &Ss, ts: f64, weights: &LqgWeights, op: OperatingPoint) -> Result<Self> {
        if sys.n_inputs() != 1 || sys.n_outputs() != 1 {
            return Err(ControlError::DimensionMismatch {
                what: "tracking LQG model (inputs x outputs)".into(),
                expected: 1,
                found: sys.n_inputs().max(sys.n_outputs()),
            });
        }
        if !(ts.is_finite() && ts > 0.0) {
            return Err(ControlError::invalid("ts", ts, "must be positive and finite"));
        }
        let LqgWeights {
            q_y: qy,
            q_i: qi,
            r,
            qn,
            rn,
            input_unit,
        } = *weights;
        for (field, v) in [
            ("LqgWeights.q_y", qy),
            ("LqgWeights.q_i", qi),
            ("LqgWeights.r", r),
            ("LqgWeights.qn", qn),
            ("LqgWeights.rn", rn),
            ("LqgWeights.input_unit", input_unit),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControlError::invalid(field, v, "must be positive and finite"));
            }
        }
        if !(op.u0.is_finite() && op.y0.is_finite()) {
            return Err(ControlError::invalid(
                "OperatingPoint",
                format!("({}, {})", op.u0, op.y0),
                "must be finite",
            ));
        }
        // the model with its input in `input_unit`
        let scaled = Ss::new(
            sys.a().clone(),
            linalg::scale(sys.b(), input_unit),
            sys.c().clone(),
            linalg::scale(sys.d(), input_unit),
        )?;
        // balanced state coordinates (a canonical realization can span many orders of magnitude)
        let scaled = cefas_lti::balance::ssbal(&scaled)?.sys;
        let sd = cefas_lti::discretize::c2d_zoh(&scaled, ts)?;
        let n = sd.n_states();
        let c = sd.c();
        // q_y C^T C plus 1e-9 of its largest entry on the diagonal (every state detectable, the pencil scaled)
        let cmax = (0..n).map(|j| c[(0, j)] * c[(0, j)]).fold(0.0, f64::max).max(1e-300);
        let mut qa = cefas_lti::Mat::zeros(n + 1, n + 1);
        for i in 0..n {
            for j in 0..n {
                qa[(i, j)] = qy * c[(0, i)] * c[(0, j)] + if i == j { 1e-9 * qy * cmax } else { 0.0 };
            }
        }
        qa[(n, n)] = qi;
        let g = sd.b().clone();
        let t = super::lqg_tracking(
            &sd,
            &qa,
            &linalg::diag(&[r]),
            Some(&g),
            &linalg::diag(&[qn]),
            &linalg::diag(&[rn]),
        )?;
        let k = &t.regulator.k;
        let l = &t.filter.l;
        let (a, b) = (sd.a(), sd.b());
        Ok(TrackingLqgController {
            n,
            a: (0..n * n).map(|ij| a[(ij / n, ij % n)]).collect(),
            b: (0..n).map(|i| b[(i, 0)]).collect(),
            c: (0..n).map(|j| c[(0, j)]).collect(),
            d: sd.d()[(0, 0)],
            l: (0..n).map(|i| l[(i, 0)]).collect(),
            kx: (0..n).map(|j| k[(0, j)] * input_unit).collect(),
            ki: k[(0, n)] * input_unit,
            input_unit,
            ts,
            op,
            xh: vec![0.0; n],
            tmp: vec![0.0; n],
            xi: 0.0,
            pending: None,
        })
    }

    /// The operating point the controller acts about.
    pub fn operating_point(&self) -> OperatingPoint {
        self.op
    }

    fn propagate(&mut self, r: f64, y: f64, u: f64, ua: f64) {
        let n = self.n;
        let du = (ua - self.op.u0) / self.input_unit;
        let innov = y - self.op.y0 - self.c.iter().zip(&self.xh).map(|(c, x)| c * x).sum::<f64>() - self.d * du;
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| self.a[i * n + j] * self.xh[j]).sum();
            self.tmp[i] = ax + self.b[i] * du + self.l[i] * innov;
        }
        std::mem::swap(&mut self.xh, &mut self.tmp);
        let e = r - y;
        let push = -self.ki * self.ts * e;
        if !((ua < u && push > 0.0) || (ua > u && push < 0.0)) {
            self.xi += self.ts * e;
        }
    }
}

impl Controller for TrackingLqgController {
    fn n_measurements(&self) -> usize {
        1
    }
    fn n_controls(&self) -> usize {
        1
    }
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {
        self.xh.iter_mut().for_each(|x| *x = 0.0);
        self.xi = 0.0;
        self.pending = None;
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        if let Some((rp, yp, up, ua)) = self.pending.take() {
            self.propagate(rp, yp, up, ua);
        }
        let v = self.op.u0 - self.kx.iter().zip(&self.xh).map(|(k, x)| k * x).sum::<f64>() - self.ki * self.xi;
        u[0] = v;
        self.pending = Some((r[0], y[0], v, v));
    }
    fn applied(&mut self, u_applied: &[f64]) {
        if let (Some(p), Some(&ua)) = (self.pending.as_mut(), u_applied.first()) {
            p.3 = ua;
        }
    }
    fn name(&self) -> String {
        "tracking LQG".into()
    }
}
