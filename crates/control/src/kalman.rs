//! Steady-state Kalman filters: [`lqe`] (continuous), [`dlqe`] (discrete, predictor and current forms) and the
//! estimator as a state-space model ([`SteadyStateKalman::estimator`]).
//!
//! Model: `x' = A x + B u + G w`, `y = C x + D u + v` (or the discrete analogue) with `E{w w^T} = QN`,
//! `E{v v^T} = RN`, `E{w v^T} = NN`. The gains follow python-control: `lqe` returns
//! `L = (P C^T + G NN) RN^-1` with `A P + P A^T - (P C^T + G NN) RN^-1 (C P + NN^T G^T) + G QN G^T = 0`;
//! `dlqe` returns the predictor gain `L = (A P C^T + G NN)(C P C^T + RN)^-1` with `P` the a-priori covariance,
//! plus MATLAB's innovation (current-form) gain `M = P C^T (C P C^T + RN)^-1` and the a-posteriori covariance
//! `Z = P - M C P` (for `NN = 0`).

use cefas_lti::linalg::{self, Mat};
use cefas_lti::matrix_eq::{care, dare};
use cefas_lti::{LtiError, Result, Ss, C64};

use crate::lqr::check_psd;

/// A steady-state Kalman filter design.
#[derive(Clone, Debug)]
pub struct KalmanDesign {
    /// Estimator gain: continuous `L`; discrete predictor gain `L` (`x[k+1|k] = A x[k|k-1] + B u + L (y - C x - D u)`).
    pub l: Mat,
    /// Discrete only: innovation gain `M` of the current form (`x[k|k] = x[k|k-1] + M (y - C x[k|k-1] - D u)`).
    pub m: Option<Mat>,
    /// Steady-state error covariance (a priori in discrete time).
    pub p: Mat,
    /// Discrete only: a-posteriori covariance `Z = P - M C P`.
    pub z: Option<Mat>,
    /// Estimator poles `eig(A - L C)`.
    pub poles: Vec<C64>,
    /// Relative residual of the Riccati equation.
    pub residual: f64,
    /// Condition estimate of the Riccati equation.
    pub condition: f64,
}

fn dims(what: &str, m: &Mat, r: usize, c: usize) -> Result<()> {
    if m.nrows() != r || m.ncols() != c {
        return Err(LtiError::dim(
            what,
            format!("{r}x{c}"),
            format!("{}x{}", m.nrows(), m.ncols()),
        ));
    }
    Ok(())
}

fn check(a: &Mat, g: &Mat, c: &Mat, qn: &Mat, rn: &Mat, nn: Option<&Mat>) -> Result<()> {
    let n = a.nrows();
    dims("A", a, n, n)?;
    if g.nrows() != n {
        return Err(LtiError::dim("G", format!("{n} rows"), format!("{} rows", g.nrows())));
    }
    if c.ncols() != n {
        return Err(LtiError::dim(
            "C",
            format!("{n} columns"),
            format!("{} columns", c.ncols()),
        ));
    }
    dims("QN", qn, g.ncols(), g.ncols())?;
    dims("RN", rn, c.nrows(), c.nrows())?;
    if let Some(nn) = nn {
        dims("NN", nn, g.ncols(), c.nrows())?;
    }
    check_psd("QN", qn)?;
    Ok(())
}

/// Continuous steady-state Kalman gain (python-control `lqe(A, G, C, QN, RN, NN)`).
pub fn lqe(a: &Mat, g: &Mat, c: &Mat, qn: &Mat, rn: &Mat, nn: Option<&Mat>) -> Result<KalmanDesign> {
    check(a, g, c, qn, rn, nn)?;
    let gqg = linalg::symmetrize(&(g * qn * linalg::transpose(g)));
    let gn = nn.map(|nn| g * nn);
    let sol = care(&linalg::transpose(a), &linalg::transpose(c), &gqg, rn, gn.as_ref()).map_err(rename)?;
    let l = linalg::transpose(&sol.gain);
    Ok(KalmanDesign {
        poles: linalg::eigenvalues(&(a - &l * c))?,
        l,
        m: None,
        p: sol.x,
        z: None,
        residual: sol.residual,
        condition: sol.condition,
    })
}

/// Discrete steady-state Kalman gains (python-control `dlqe`, plus MATLAB's current-form gain).
pub fn dlqe(a: &Mat, g: &Mat, c: &Mat, qn: &Mat, rn: &Mat, nn: Option<&Mat>) -> Result<KalmanDesign> {
    check(a, g, c, qn, rn, nn)?;
    check_psd("RN", rn)?;
    let gqg = linalg::symmetrize(&(g * qn * linalg::transpose(g)));
    let gn = nn.map(|nn| g * nn);
    let sol = dare(&linalg::transpose(a), &linalg::transpose(c), &gqg, rn, gn.as_ref()).map_err(rename)?;
    let l = linalg::transpose(&sol.gain);
    let p = sol.x;
    let w = linalg::symmetrize(&(c * &p * linalg::transpose(c) + rn));
    let m = linalg::transpose(&linalg::solve(&w, &(c * &p))?);
    let z = linalg::symmetrize(&(&p - &m * c * &p));
    Ok(KalmanDesign {
        poles: linalg::eigenvalues(&(a - &l * c))?,
        l,
        m: Some(m),
        p,
        z: Some(z),
        residual: sol.residual,
        condition: sol.condition,
    })
}

/// Renames the Riccati solver's field names for the dual (filter) problem.
fn rename(e: LtiError) -> LtiError {
    match e {
        LtiError::Invalid { what, reason } if what == "R" => LtiError::Invalid {
            what: "RN".into(),
            reason: reason.replace("R ", "RN "),
        },
        LtiError::NoSolution { reason } => LtiError::NoSolution {
            reason: reason
                .replace(
                    "(A, B) is not stabilizable",
                    "(A, C) is not detectable (dual: (A^T, C^T) not stabilizable)",
                )
                .replace(
                    "(Q, A) is not detectable",
                    "(A, G QN^1/2) is not stabilizable (dual: not detectable)",
                ),
        },
        other => other,
    }
}

/// Which estimate a discrete filter outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorForm {
    /// `x[k|k-1]`: uses measurements up to `k - 1`.
    Predictor,
    /// `x[k|k]`: uses the measurement at `k` too.
    Current,
}

/// A steady-state Kalman filter for a plant `sys` with process noise entering through `G`.
#[derive(Clone, Debug)]
pub struct SteadyStateKalman {
    /// The plant model.
    pub sys: Ss,
    /// The design.
    pub design: KalmanDesign,
}

impl SteadyStateKalman {
    /// Designs the filter (`lqe` or `dlqe` after the plant's domain); `g = None` means `G = I` (noise on every
    /// state, as script B.2's `Bnoise = eye(n)`).
    pub fn new(sys: &Ss, g: Option<&Mat>, qn: &Mat, rn: &Mat, nn: Option<&Mat>) -> Result<Self> {
        let n = sys.n_states();
        let g = g.cloned().unwrap_or_else(|| linalg::eye(n));
        let design = if sys.ts().is_some() {
            dlqe(sys.a(), &g, sys.c(), qn, rn, nn)?
        } else {
            lqe(sys.a(), &g, sys.c(), qn, rn, nn)?
        };
        Ok(SteadyStateKalman {
            sys: sys.clone(),
            design,
        })
    }

    /// The estimator as a state-space model with inputs `[u; y]` and outputs `[y_hat; x_hat]` (MATLAB
    /// `kalman`'s layout). Continuous: `x_hat' = (A - L C) x_hat + (B - L D) u + L y`. Discrete: the state is
    /// `x[k|k-1]`; the outputs are that prediction ([`EstimatorForm::Predictor`]) or the update `x[k|k]`
    /// ([`EstimatorForm::Current`]).
    pub fn estimator(&self, form: EstimatorForm) -> Result<Ss> {
        let (a, b, c, d) = (self.sys.a(), self.sys.b(), self.sys.c(), self.sys.d());
        let n = a.nrows();
        let l = &self.design.l;
        let ae = a - l * c;
        let be = linalg::hcat(&(b - l * d), l);
        let (ce, de) = match (self.sys.ts(), form, &self.design.m) {
            (Some(_), EstimatorForm::Current, Some(m)) => {
                // x[k|k] = (I - M C) x + M y - M D u
                let ix = linalg::eye(n) - m * c;
                let dx = linalg::hcat(&linalg::scale(&(m * d), -1.0), m);
                let cy = c * &ix;
                let dy = &linalg::hcat(d, &Mat::zeros(c.nrows(), c.nrows())) + &(c * &dx);
                (linalg::vcat(&cy, &ix), linalg::vcat(&dy, &dx))
            }
            _ => {
                let dy = linalg::hcat(d, &Mat::zeros(c.nrows(), c.nrows()));
                let dx = Mat::zeros(n, d.ncols() + c.nrows());
                (linalg::vcat(c, &linalg::eye(n)), linalg::vcat(&dy, &dx))
            }
        };
        Ss::with_domain(ae, be, ce, de, self.sys.domain())
    }
}
