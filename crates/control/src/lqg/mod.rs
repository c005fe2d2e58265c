//! LQG regulators and tracking LQG with integral action.
//!
//! - [`lqg`]: LQR state feedback on the Kalman estimate, as a state-space controller from the measurement `y` to
//!   the control `u` (thesis eq. 2.5, continuous: `x_hat' = (A - K_f C - B K_r + K_f D K_r) x_hat + K_f y`,
//!   `u = -K_r x_hat`; discrete: predictor or current estimator form).
//! - [`Lqg::closed_loop`]: the plant with the regulator driven by `y - r` (the regulator steers the output error
//!   to zero through its estimate, with no integral action: the steady-state error of the thesis' figures 4.9
//!   and 4.10 remains).
//! - [`lqg_tracking`]: integral action (LQI on the plant augmented with `xi' = r - y`) with the Kalman estimate
//!   of the plant state; a controller from `[r; y]` to `u` whose closed loop has zero steady-state error.
//! - [`step_response`]: a small exact (zero-order-hold) step simulation for checking closed loops.
//! - [`runtime`]: the tracking LQG as a runnable [`crate::Controller`] with an operating point and anti-windup
//!   ([`TrackingLqgController`]), designed by [`TrackingLqgController::design`].
//! - [`mimo`]: the MIMO LQI with Kalman filter, integral action per output and anti-windup
//!   ([`MimoLqiController`]).

pub mod mimo;
pub mod runtime;

pub use mimo::{mimo_lqi_design, MimoLqiController, MimoLqiDesign, MimoLqiWeights};
pub use runtime::{LqgWeights, OperatingPoint, TrackingLqgController};

use cefas_lti::linalg::{self, Mat};
use cefas_lti::{LtiError, Result, Ss, C64};

use crate::kalman::{EstimatorForm, KalmanDesign, SteadyStateKalman};
use crate::lqr::{dlqr_ab, lqi, lqr_ab, LqrDesign};

/// An LQG design: regulator, filter and the controller model.
#[derive(Clone, Debug)]
pub struct Lqg {
    /// The LQR design (`K_r` in `k`).
    pub regulator: LqrDesign,
    /// The Kalman filter design (`K_f` in `l`).
    pub filter: KalmanDesign,
    /// Controller from `y` to `u` (one input per measurement, one output per control).
    pub controller: Ss,
    /// The plant it was designed for.
    pub plant: Ss,
}

/// Designs an LQG regulator for `sys` with state weight `q`, input weight `r`, process-noise covariance `qn`
/// (entering through `g`, default `I`), measurement-noise covariance `rn`. Discrete plants use the `form`
/// estimator (MATLAB's `lqg` uses the current form).
pub fn lqg(sys: &Ss, q: &Mat, r: &Mat, g: Option<&Mat>, qn: &Mat, rn: &Mat, form: EstimatorForm) -> Result<Lqg> {
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    let regulator = if sys.ts().is_some() {
        dlqr_ab(a, b, q, r, None)?
    } else {
        lqr_ab(a, b, q, r, None)?
    };
    let kf = SteadyStateKalman::new(sys, g, qn, rn, None)?;
    let filter = kf.design;
    let k = &regulator.k;
    let l = &filter.l;
    let controller = match (sys.ts(), form, &filter.m) {
        (Some(_), EstimatorForm::Current, Some(m)) => {
            // u = -K x[k|k], x[k|k] = xp + M (y - C xp - D u)  =>  (I - K M D) u = -K (I - M C) xp - K M y
            let nu = b.ncols();
            let w = linalg::inverse(&(linalg::eye(nu) - k * m * d)).map_err(|_| LtiError::Singular {
                what: "I - K M D (current-form LQG with feedthrough)".into(),
                rcond: 0.0,
            })?;
            let imc = linalg::eye(a.nrows()) - m * c;
            let cu = linalg::scale(&(&w * k * &imc), -1.0);
            let du = linalg::scale(&(&w * k * m), -1.0);
            // xp[k+1] = A x[k|k] + B u = A (I - M C) xp + A M y + (B - A M D) u
            let bu = b - a * m * d;
            let ak = &(a * &imc) + &(&bu * &cu);
            let bk = &(a * m) + &(&bu * &du);
            Ss::with_domain(ak, bk, cu, du, sys.domain())?
        }
        _ => {
            let ak = &(&(a - l * c) - b * k) + &(l * d * k);
            Ss::with_domain(
                ak,
                l.clone(),
                linalg::scale(k, -1.0),
                Mat::zeros(b.ncols(), c.nrows()),
                sys.domain(),
            )?
        }
    };
    Ok(Lqg {
        regulator,
        filter,
        controller,
        plant: sys.clone(),
    })
}

impl Lqg {
    /// Closed loop from the reference `r` to the plant output `y`, the regulator fed with `y - r`; states
    /// `[x; x_hat]`.
    pub fn closed_loop(&self) -> Result<Ss> {
        let c = &self.controller;
        // controller with inputs [r; y]: y - r
        let bk = linalg::hcat(&linalg::scale(c.b(), -1.0), c.b());
        let dk = linalg::hcat(&linalg::scale(c.d(), -1.0), c.d());
        let two = Ss::with_domain(c.a().clone(), bk, c.c().clone(), dk, c.domain())?;
        close_loop(&self.plant, &two)
    }

    /// Closed-loop poles (the union of the regulator and estimator poles, by the separation principle).
    pub fn closed_loop_poles(&self) -> Result<Vec<C64>> {
        self.closed_loop()?.poles()
    }
}

/// A tracking LQG with integral action.
#[derive(Clone, Debug)]
pub struct LqgTracking {
    /// LQI design on the augmented plant: `k = [K_x, K_i]`.
    pub regulator: LqrDesign,
    /// Kalman filter of the plant state.
    pub filter: KalmanDesign,
    /// Controller from `[r; y]` to `u`, states `[x_hat; xi]`.
    pub controller: Ss,
    /// The plant.
    pub plant: Ss,
}

/// Tracking LQG: LQI weights `q_aug` (`(n + p) x (n + p)`), `r`, and the Kalman filter of [`lqg`] (predictor form
/// in discrete time). `u = -K_x x_hat - K_i xi`, `xi' = r - y` (discrete: `xi[k+1] = xi[k] + Ts (r - y)`).
pub fn lqg_tracking(sys: &Ss, q_aug: &Mat, r: &Mat, g: Option<&Mat>, qn: &Mat, rn: &Mat) -> Result<LqgTracking> {
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    let regulator = lqi(sys, q_aug, r, None)?;
    let filter = SteadyStateKalman::new(sys, g, qn, rn, None)?.design;
    let kx = linalg::sub(&regulator.k, 0, m, 0, n);
    let ki = linalg::sub(&regulator.k, 0, m, n, n + p);
    let l = &filter.l;
    // u = -Kx xh - Ki xi
    let cu = linalg::hcat(&linalg::scale(&kx, -1.0), &linalg::scale(&ki, -1.0));
    // xh' = A xh + B u + L (y - C xh - D u) = (A - L C) xh + (B - L D) u + L y
    let bld = b - l * d;
    let a_x = &linalg::hcat(&(a - l * c), &Mat::zeros(n, p)) + &(&bld * &cu);
    let b_x = linalg::hcat(&Mat::zeros(n, p), l);
    // xi' = r - y = r - C xh - D u   (the plant output is measured, so use y directly: xi' = r - y)
    let (a_i, b_i) = match sys.ts() {
        None => (
            Mat::zeros(p, n + p),
            linalg::hcat(&linalg::eye(p), &linalg::scale(&linalg::eye(p), -1.0)),
        ),
        Some(ts) => (
            linalg::hcat(&Mat::zeros(p, n), &linalg::eye(p)),
            linalg::hcat(
                &linalg::scale(&linalg::eye(p), ts),
                &linalg::scale(&linalg::eye(p), -ts),
            ),
        ),
    };
    let ak = linalg::vcat(&a_x, &a_i);
    let bk = linalg::vcat(&b_x, &b_i);
    let controller = Ss::with_domain(ak, bk, cu, Mat::zeros(m, 2 * p), sys.domain())?;
    Ok(LqgTracking {
        regulator,
        filter,
        controller,
        plant: sys.clone(),
    })
}

impl LqgTracking {
    /// Closed loop from `r` to `y`.
    pub fn closed_loop(&self) -> Result<Ss> {
        close_loop(&self.plant, &self.controller)
    }
}

/// Closes the loop of `plant` (`u -> y`) with a controller whose inputs are `[r; y]` and output `u`; returns the
/// model from `r` to `y` with states `[x; x_controller]`.
pub fn close_loop(plant: &Ss, ctrl: &Ss) -> Result<Ss> {
    plant.domain().check_same(&ctrl.domain())?;
    let (a, b, c, d) = (plant.a(), plant.b(), plant.c(), plant.d());
    let (m, p) = (plant.n_inputs(), plant.n_outputs());
    let nk = ctrl.n_states();
    if ctrl.n_outputs() != m || ctrl.n_inputs() < p {
        return Err(LtiError::dim(
            "controller",
            format!("inputs [r; y] (at least {p}), {m} outputs"),
            format!("{} inputs, {} outputs", ctrl.n_inputs(), ctrl.n_outputs()),
        ));
    }
    let pr = ctrl.n_inputs() - p;
    let (ak, ck) = (ctrl.a(), ctrl.c());
    let bkr = linalg::sub(ctrl.b(), 0, nk, 0, pr);
    let bky = linalg::sub(ctrl.b(), 0, nk, pr, pr + p);
    let dkr = linalg::sub(ctrl.d(), 0, m, 0, pr);
    let dky = linalg::sub(ctrl.d(), 0, m, pr, pr + p);
    // u = W (Dky C x + Ck xk + Dkr r), W = (I - Dky D)^-1
    let w = linalg::inverse(&(linalg::eye(m) - &dky * d)).map_err(|_| LtiError::Singular {
        what: "I - Dk D (algebraic loop)".into(),
        rcond: 0.0,
    })?;
    let ux = &w * &dky * c;
    let uk = &w * ck;
    let ur = &w * &dkr;
    // y = C x + D u
    let yx = c + d * &ux;
    let yk = d * &uk;
    let yr = d * &ur;
    let acl = linalg::block2(&(a + b * &ux), &(b * &uk), &(&bky * &yx), &(ak + &(&bky * &yk)));
    let bcl = linalg::vcat(&(b * &ur), &(&bkr + &(&bky * &yr)));
    let ccl = linalg::hcat(&yx, &yk);
    Ss::with_domain(acl, bcl, ccl, yr, plant.domain())
}

/// Unit-step response of every output to the first input of `sys` at `t = 0, dt, .., t_end` (continuous models
/// are discretized exactly with a zero-order hold, which is exact for a step; discrete models use their own
/// sample time and ignore `dt`). Returns `(t, y)` with `y[k]` the outputs at `t[k]`.
pub fn step_response(sys: &Ss, t_end: f64, dt: f64) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let (ad, bd, ts) = match sys.ts() {
        Some(ts) => (sys.a().clone(), sys.b().clone(), ts),
        None => {
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(LtiError::invalid("dt", format!("must be positive, got {dt}")));
            }
            let (ad, bd) = cefas_lti::discretize::zoh_matrices(sys.a(), sys.b(), dt)?;
            (ad, bd, dt)
        }
    };
    let steps = (t_end / ts).round().max(0.0) as usize;
    let n = sys.n_states();
    let (c, d) = (sys.c(), sys.d());
    let mut x = Mat::zeros(n, 1);
    let bcol = linalg::sub(&bd, 0, n, 0, 1);
    let dcol = linalg::sub(d, 0, d.nrows(), 0, 1);
    let mut t = Vec::with_capacity(steps + 1);
    let mut y = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let yk = &(c * &x) + &dcol;
        t.push(k as f64 * ts);
        y.push((0..yk.nrows()).map(|i| yk[(i, 0)]).collect());
        x = &(&ad * &x) + &bcol;
    }
    Ok((t, y))
}

/// Steady-state (DC) gain of a stable model: `D - C A^-1 B` (continuous) or `D + C (I - A)^-1 B` (discrete).
pub fn dc_gain(sys: &Ss) -> Result<Mat> {
    let n = sys.n_states();
    let m = match sys.ts() {
        None => linalg::scale(sys.a(), -1.0),
        Some(_) => linalg::eye(n) - sys.a(),
    };
    let x = linalg::solve(&m, sys.b())?;
    Ok(sys.d() + &(sys.c() * &x))
}
