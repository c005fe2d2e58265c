//! Conversions between [`Tf`], [`Ss`] and [`Zpk`].
//!
//! - `tf -> ss`: controllable canonical form exactly as MATLAB's `tf2ss`:
//!   `A = [-a_1 .. -a_n; I 0]`, `B = e_1`, `C = b - b_0 a` (after dividing by the leading denominator
//!   coefficient), `D = b_0`.
//! - `ss -> tf` per channel with MATLAB's `ss2tf` formula: `den = det(sI - A)`,
//!   `num = det(sI - A + B C) + (D - 1) det(sI - A)`, both characteristic polynomials from eigenvalues.
//! - `tf <-> zpk` through polynomial roots ([`crate::poly::roots`]) and products.
//!
//! The `_checked` variants also return warnings when the conversion is ill-conditioned: for `tf -> ss` when the
//! poles of the realization differ from the roots of the denominator by more than `1e-6` relative, for
//! `ss -> tf` when the roots of the computed denominator differ from the eigenvalues of `A` likewise.

use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::poly;
use crate::{Ss, Tf, Zpk, C64};

/// A converted model with the warnings the conversion raised.
#[derive(Debug, Clone)]
pub struct Converted<T> {
    /// The result.
    pub model: T,
    /// Warnings about conditioning (empty when the conversion is well conditioned).
    pub warnings: Vec<String>,
}

/// Largest relative distance from each root of `a` to its nearest in `b` (matched greedily).
pub fn root_mismatch(a: &[C64], b: &[C64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let mut used = vec![false; b.len()];
    let mut worst = 0.0f64;
    for x in a {
        let mut best = None;
        let mut bd = f64::INFINITY;
        for (j, y) in b.iter().enumerate() {
            if !used[j] {
                let d = (x - y).norm();
                if d < bd {
                    bd = d;
                    best = Some(j);
                }
            }
        }
        if let Some(j) = best {
            used[j] = true;
        }
        worst = worst.max(bd / x.norm().max(1.0));
    }
    worst
}

/// Transfer function to state space (controllable canonical form, MATLAB `tf2ss`).
pub fn tf2ss(tf: &Tf) -> Result<Ss> {
    tf2ss_checked(tf).map(|c| c.model)
}

/// [`tf2ss`] with conditioning warnings.
pub fn tf2ss_checked(tf: &Tf) -> Result<Converted<Ss>> {
    if !tf.is_proper() {
        return Err(LtiError::Unsupported(format!(
            "improper transfer function (numerator degree {} > denominator degree {}) has no state-space realization",
            poly::degree(tf.num()),
            poly::degree(tf.den())
        )));
    }
    let t = tf.normalized();
    let den = t.den();
    let n = den.len() - 1;
    let mut num = vec![0.0; n + 1];
    let nn = t.num();
    num[n + 1 - nn.len()..].copy_from_slice(nn);
    let d0 = num[0];
    let a = Mat::from_fn(n, n, |i, j| {
        if i == 0 {
            -den[j + 1]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let b = Mat::from_fn(n, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, n, |_, j| num[j + 1] - d0 * den[j + 1]);
    let d = Mat::from_fn(1, 1, |_, _| d0);
    let ss = Ss::with_domain(a, b, c, d, tf.domain())?;
    let mut warnings = vec![];
    if n > 0 {
        let roots = poly::roots(den)?;
        let eig = linalg::eigenvalues(ss.a())?;
        let mis = root_mismatch(&roots, &eig);
        if mis > 1e-6 {
            warnings.push(format!(
                "tf -> ss is ill-conditioned: realization poles differ from denominator roots by {mis:.2e} (relative); consider balancing or a modal realization"
            ));
        }
    }
    Ok(Converted { model: ss, warnings })
}

/// Characteristic polynomial `det(sI - A)` from the eigenvalues of `A` (monic, descending).
pub fn charpoly(a: &Mat) -> Result<Vec<f64>> {
    let e = linalg::eigenvalues(a)?;
    Ok(poly::from_roots(&e))
}

/// State space to transfer function for the channel input `j` -> output `i`.
pub fn ss2tf_channel(ss: &Ss, i: usize, j: usize) -> Result<Converted<Tf>> {
    let ch = ss.channel(i, j)?;
    let n = ch.n_states();
    let d = ch.d()[(0, 0)];
    if n == 0 {
        return Ok(Converted {
            model: Tf::with_domain(&[d], &[1.0], ss.domain())?,
            warnings: vec![],
        });
    }
    let den = charpoly(ch.a())?;
    let abc = ch.a() - ch.b() * ch.c();
    let p_abc = charpoly(&abc)?;
    let num = poly::add(&p_abc, &poly::scale(&den, d - 1.0));
    // Clean tiny leading coefficients produced by cancellation (relative to the largest).
    let maxc = num.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let num: Vec<f64> = num
        .iter()
        .map(|&c| if c.abs() <= 1e-14 * maxc * (n as f64) { 0.0 } else { c })
        .collect();
    let tf = Tf::with_domain(&num, &den, ss.domain())?;
    let mut warnings = vec![];
    let eig = linalg::eigenvalues(ch.a())?;
    let roots = poly::roots(&den)?;
    let mis = root_mismatch(&eig, &roots);
    if mis > 1e-6 {
        warnings.push(format!(
            "ss -> tf is ill-conditioned: denominator roots differ from eigenvalues of A by {mis:.2e} (relative)"
        ));
    }
    Ok(Converted { model: tf, warnings })
}

/// SISO state space to transfer function; errors for MIMO models (use [`ss2tf_matrix`]).
pub fn ss2tf(ss: &Ss) -> Result<Tf> {
    if !ss.is_siso() {
        return Err(LtiError::Unsupported(format!(
            "ss2tf of a {}x{} model: use ss2tf_matrix",
            ss.n_outputs(),
            ss.n_inputs()
        )));
    }
    ss2tf_channel(ss, 0, 0).map(|c| c.model)
}

/// Every channel of a MIMO model as a transfer function, `out[i][j]` from input `j` to output `i`.
pub fn ss2tf_matrix(ss: &Ss) -> Result<Vec<Vec<Tf>>> {
    (0..ss.n_outputs())
        .map(|i| {
            (0..ss.n_inputs())
                .map(|j| ss2tf_channel(ss, i, j).map(|c| c.model))
                .collect()
        })
        .collect()
}

/// Transfer function to zero-pole-gain.
pub fn tf2zpk(tf: &Tf) -> Result<Zpk> {
    let z = tf.zeros()?;
    let p = tf.poles()?;
    let k = if poly::is_zero(tf.num()) {
        0.0
    } else {
        tf.num()[0] / tf.den()[0]
    };
    Zpk::with_domain(&z, &p, k, tf.domain())
}

/// Zero-pole-gain to transfer function.
pub fn zpk2tf(z: &Zpk) -> Result<Tf> {
    let num = poly::scale(&poly::from_roots(z.zeros()), z.gain());
    let den = poly::from_roots(z.poles());
    Tf::with_domain(&num, &den, z.domain())
}

/// Zero-pole-gain to state space (through the transfer function).
pub fn zpk2ss(z: &Zpk) -> Result<Ss> {
    tf2ss(&zpk2tf(z)?)
}

/// A model in any of the three forms, as read from a model file.
#[derive(Debug, Clone, PartialEq)]
pub enum Model {
    /// Transfer function.
    Tf(Tf),
    /// State space.
    Ss(Ss),
    /// Zero-pole-gain.
    Zpk(Zpk),
}

impl Model {
    /// As state space (realizing a transfer function in controllable canonical form).
    pub fn to_ss(&self) -> Result<Ss> {
        match self {
            Model::Tf(t) => tf2ss(t),
            Model::Ss(s) => Ok(s.clone()),
            Model::Zpk(z) => zpk2ss(z),
        }
    }
    /// As a SISO transfer function (errors for MIMO).
    pub fn to_tf(&self) -> Result<Tf> {
        match self {
            Model::Tf(t) => Ok(t.clone()),
            Model::Ss(s) => ss2tf(s),
            Model::Zpk(z) => zpk2tf(z),
        }
    }
    /// Time domain.
    pub fn domain(&self) -> Domain {
        match self {
            Model::Tf(t) => t.domain(),
            Model::Ss(s) => s.domain(),
            Model::Zpk(z) => z.domain(),
        }
    }
    /// Whether single-input single-output.
    pub fn is_siso(&self) -> bool {
        match self {
            Model::Ss(s) => s.is_siso(),
            _ => true,
        }
    }
}

impl From<Tf> for Model {
    fn from(t: Tf) -> Self {
        Model::Tf(t)
    }
}
impl From<Ss> for Model {
    fn from(s: Ss) -> Self {
        Model::Ss(s)
    }
}
impl From<Zpk> for Model {
    fn from(z: Zpk) -> Self {
        Model::Zpk(z)
    }
}
