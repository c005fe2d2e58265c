//! MIMO state-space models `x' = A x + B u`, `y = C x + D u` (or `x[k+1] = ...` in discrete time).
//!
//! Construction validates dimensions (A n x n, B n x m, C p x n, D p x m) and finiteness, with errors naming the
//! matrix. Serialized as `{"a": [[..]], "b": [[..]], "c": [[..]], "d": [[..]], "ts": null}` (row-major).

use serde::{Deserialize, Serialize};

use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::C64;

/// A state-space model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SsRaw", into = "SsRaw")]
pub struct Ss {
    a: Mat,
    b: Mat,
    c: Mat,
    d: Mat,
    domain: Domain,
}

/// Serialized form of [`Ss`], matrices row-major.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SsRaw {
    /// State matrix rows.
    pub a: Vec<Vec<f64>>,
    /// Input matrix rows.
    pub b: Vec<Vec<f64>>,
    /// Output matrix rows.
    pub c: Vec<Vec<f64>>,
    /// Feedthrough rows; absent means zero.
    #[serde(default)]
    pub d: Option<Vec<Vec<f64>>>,
    /// Sample time; absent or null for continuous time.
    #[serde(default)]
    pub ts: Option<f64>,
}

impl TryFrom<SsRaw> for Ss {
    type Error = LtiError;
    fn try_from(r: SsRaw) -> Result<Self> {
        let a = linalg::from_rows("a", &r.a)?;
        let b = linalg::from_rows("b", &r.b)?;
        let c = linalg::from_rows("c", &r.c)?;
        // An empty row list for b/c with n = 0 states still needs column/row counts: accept shapes as given.
        let d = match r.d {
            Some(d) => linalg::from_rows("d", &d)?,
            None => Mat::zeros(c.nrows(), b.ncols()),
        };
        Ss::with_domain(a, b, c, d, Domain::from_ts(r.ts)?)
    }
}

impl From<Ss> for SsRaw {
    fn from(s: Ss) -> Self {
        SsRaw {
            a: linalg::to_rows(&s.a),
            b: linalg::to_rows(&s.b),
            c: linalg::to_rows(&s.c),
            d: Some(linalg::to_rows(&s.d)),
            ts: s.domain.ts(),
        }
    }
}

fn check_all_finite(what: &str, m: &Mat) -> Result<()> {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            if !m[(i, j)].is_finite() {
                return Err(LtiError::NonFinite {
                    what: format!("{what}[{i}][{j}]"),
                    value: m[(i, j)],
                });
            }
        }
    }
    Ok(())
}

impl Ss {
    /// A continuous-time model.
    pub fn new(a: Mat, b: Mat, c: Mat, d: Mat) -> Result<Self> {
        Self::with_domain(a, b, c, d, Domain::Continuous)
    }

    /// A discrete-time model with sample time `ts`.
    pub fn discrete(a: Mat, b: Mat, c: Mat, d: Mat, ts: f64) -> Result<Self> {
        Self::with_domain(a, b, c, d, Domain::discrete(ts)?)
    }

    /// A model in the given domain; validates dimensions and finiteness.
    pub fn with_domain(a: Mat, b: Mat, c: Mat, d: Mat, domain: Domain) -> Result<Self> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(LtiError::dim(
                "a",
                format!("{n}x{n} (square)"),
                format!("{}x{}", a.nrows(), a.ncols()),
            ));
        }
        if b.nrows() != n {
            return Err(LtiError::dim("b rows", n, b.nrows()));
        }
        if c.ncols() != n {
            return Err(LtiError::dim("c columns", n, c.ncols()));
        }
        if d.nrows() != c.nrows() || d.ncols() != b.ncols() {
            return Err(LtiError::dim(
                "d",
                format!("{}x{}", c.nrows(), b.ncols()),
                format!("{}x{}", d.nrows(), d.ncols()),
            ));
        }
        check_all_finite("a", &a)?;
        check_all_finite("b", &b)?;
        check_all_finite("c", &c)?;
        check_all_finite("d", &d)?;
        Ok(Ss { a, b, c, d, domain })
    }

    /// From row-major nested vectors, continuous time.
    pub fn from_rows(a: &[Vec<f64>], b: &[Vec<f64>], c: &[Vec<f64>], d: &[Vec<f64>]) -> Result<Self> {
        Ss::try_from(SsRaw {
            a: a.to_vec(),
            b: b.to_vec(),
            c: c.to_vec(),
            d: Some(d.to_vec()),
            ts: None,
        })
    }

    /// A static gain matrix as a zero-state model.
    pub fn static_gain(d: Mat, domain: Domain) -> Result<Self> {
        let (p, m) = (d.nrows(), d.ncols());
        Ss::with_domain(Mat::zeros(0, 0), Mat::zeros(0, m), Mat::zeros(p, 0), d, domain)
    }

    /// State matrix.
    pub fn a(&self) -> &Mat {
        &self.a
    }
    /// Input matrix.
    pub fn b(&self) -> &Mat {
        &self.b
    }
    /// Output matrix.
    pub fn c(&self) -> &Mat {
        &self.c
    }
    /// Feedthrough matrix.
    pub fn d(&self) -> &Mat {
        &self.d
    }
    /// Time domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }
    /// Sample time, `None` in continuous time.
    pub fn ts(&self) -> Option<f64> {
        self.domain.ts()
    }
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }
    /// Whether single-input single-output.
    pub fn is_siso(&self) -> bool {
        self.n_inputs() == 1 && self.n_outputs() == 1
    }

    /// Decomposes into `(A, B, C, D, domain)`.
    pub fn into_parts(self) -> (Mat, Mat, Mat, Mat, Domain) {
        (self.a, self.b, self.c, self.d, self.domain)
    }

    /// Poles: eigenvalues of `A`.
    pub fn poles(&self) -> Result<Vec<C64>> {
        let mut p = linalg::eigenvalues(&self.a)?;
        crate::poly::pair_conjugates(&mut p);
        Ok(p)
    }

    /// Whether every pole is stable in the model's domain with the margin [`Ss::stability_tolerance`]:
    /// `Re p < -tol` (continuous) or `|p| < 1 - tol` (discrete). A pole within rounding of the stability
    /// boundary (the actuator's rigid-body pole, computed as `-1.6e-13` from a matrix with entries up to
    /// `7e7`) is therefore not counted as stable.
    pub fn is_stable(&self) -> Result<bool> {
        let tol = self.stability_tolerance();
        Ok(self.poles()?.iter().all(|&p| self.domain.is_stable_pole_tol(p, tol)))
    }

    /// The rounding level of the computed poles used by [`Ss::is_stable`]: `1e3 eps max(1, ||A||_F)`.
    pub fn stability_tolerance(&self) -> f64 {
        1e3 * f64::EPSILON * linalg::norm_fro(&self.a).max(1.0)
    }

    /// The channel from input `j` to output `i` as a SISO state-space model (same states).
    pub fn channel(&self, i: usize, j: usize) -> Result<Ss> {
        if i >= self.n_outputs() || j >= self.n_inputs() {
            return Err(LtiError::dim(
                "channel",
                format!("output < {}, input < {}", self.n_outputs(), self.n_inputs()),
                format!("({i}, {j})"),
            ));
        }
        let n = self.n_states();
        Ss::with_domain(
            self.a.clone(),
            linalg::sub(&self.b, 0, n, j, j + 1),
            linalg::sub(&self.c, i, i + 1, 0, n),
            linalg::sub(&self.d, i, i + 1, j, j + 1),
            self.domain,
        )
    }

    /// Similarity transform `x = T z`: `(T^-1 A T, T^-1 B, C T, D)`.
    pub fn similarity(&self, t: &Mat) -> Result<Ss> {
        let ti = linalg::inverse(t)?;
        Ss::with_domain(
            &ti * &self.a * t,
            &ti * &self.b,
            &self.c * t,
            self.d.clone(),
            self.domain,
        )
    }

    /// Negation `-G` (negates `C` and `D`).
    pub fn neg(&self) -> Ss {
        Ss {
            a: self.a.clone(),
            b: self.b.clone(),
            c: linalg::scale(&self.c, -1.0),
            d: linalg::scale(&self.d, -1.0),
            domain: self.domain,
        }
    }
}
