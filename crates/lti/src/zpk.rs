//! Zero-pole-gain models `G(s) = k prod(s - z_i) / prod(s - p_j)`.

use serde::{Deserialize, Serialize};

use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::C64;

/// A SISO zero-pole-gain model. Complex zeros and poles must come in conjugate pairs (checked).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ZpkRaw", into = "ZpkRaw")]
pub struct Zpk {
    zeros: Vec<C64>,
    poles: Vec<C64>,
    gain: f64,
    domain: Domain,
}

/// Serialized form of [`Zpk`]: zeros and poles as `[re, im]` pairs.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZpkRaw {
    /// Zeros as `[re, im]`.
    pub z: Vec<[f64; 2]>,
    /// Poles as `[re, im]`.
    pub p: Vec<[f64; 2]>,
    /// Gain.
    pub k: f64,
    /// Sample time; absent or null for continuous time.
    #[serde(default)]
    pub ts: Option<f64>,
}

impl TryFrom<ZpkRaw> for Zpk {
    type Error = LtiError;
    fn try_from(r: ZpkRaw) -> Result<Self> {
        let z = r.z.iter().map(|v| C64::new(v[0], v[1])).collect::<Vec<_>>();
        let p = r.p.iter().map(|v| C64::new(v[0], v[1])).collect::<Vec<_>>();
        Zpk::with_domain(&z, &p, r.k, Domain::from_ts(r.ts)?)
    }
}

impl From<Zpk> for ZpkRaw {
    fn from(m: Zpk) -> Self {
        ZpkRaw {
            z: m.zeros.iter().map(|c| [c.re, c.im]).collect(),
            p: m.poles.iter().map(|c| [c.re, c.im]).collect(),
            k: m.gain,
            ts: m.domain.ts(),
        }
    }
}

fn check_conjugate(what: &str, v: &[C64]) -> Result<()> {
    for (i, x) in v.iter().enumerate() {
        if !(x.re.is_finite() && x.im.is_finite()) {
            return Err(LtiError::NonFinite {
                what: format!("{what}[{i}]"),
                value: if x.re.is_finite() { x.im } else { x.re },
            });
        }
        if x.im != 0.0 {
            let tol = 1e-10 * x.norm();
            let partners = v.iter().filter(|y| (**y - x.conj()).norm() <= tol).count();
            let selves = v.iter().filter(|y| (**y - *x).norm() <= tol).count();
            if partners < selves {
                return Err(LtiError::invalid(
                    format!("{what}[{i}]"),
                    format!("complex value {x} has no conjugate partner"),
                ));
            }
        }
    }
    Ok(())
}

impl Zpk {
    /// A continuous-time zero-pole-gain model.
    pub fn new(zeros: &[C64], poles: &[C64], gain: f64) -> Result<Self> {
        Self::with_domain(zeros, poles, gain, Domain::Continuous)
    }

    /// A model in the given domain.
    pub fn with_domain(zeros: &[C64], poles: &[C64], gain: f64, domain: Domain) -> Result<Self> {
        check_conjugate("z", zeros)?;
        check_conjugate("p", poles)?;
        if !gain.is_finite() {
            return Err(LtiError::NonFinite {
                what: "k".into(),
                value: gain,
            });
        }
        Ok(Zpk {
            zeros: zeros.to_vec(),
            poles: poles.to_vec(),
            gain,
            domain,
        })
    }

    /// Zeros.
    pub fn zeros(&self) -> &[C64] {
        &self.zeros
    }
    /// Poles.
    pub fn poles(&self) -> &[C64] {
        &self.poles
    }
    /// Gain `k`.
    pub fn gain(&self) -> f64 {
        self.gain
    }
    /// Time domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// Evaluates at a complex point.
    pub fn eval(&self, x: C64) -> C64 {
        let n = self.zeros.iter().fold(C64::new(self.gain, 0.0), |acc, z| acc * (x - z));
        self.poles.iter().fold(n, |acc, p| acc / (x - p))
    }
}
