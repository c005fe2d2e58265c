//! SISO transfer functions `G(s) = num(s) / den(s)` (or `G(z)` in discrete time).
//!
//! Coefficients are in descending powers, as MATLAB's `tf` and python-control's `TransferFunction`.
//! Construction validates: no empty or all-zero denominator, no non-finite coefficient; leading zeros are
//! trimmed. Improper transfer functions are allowed (e.g. an ideal PD) but cannot be realized as [`Ss`](crate::Ss).

use serde::{Deserialize, Serialize};

use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::poly;
use crate::C64;

/// A SISO rational transfer function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TfRaw", into = "TfRaw")]
pub struct Tf {
    num: Vec<f64>,
    den: Vec<f64>,
    domain: Domain,
}

/// Serialized form of [`Tf`]: `{"num": [...], "den": [...], "ts": null | seconds}`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TfRaw {
    /// Numerator, descending powers.
    pub num: Vec<f64>,
    /// Denominator, descending powers.
    pub den: Vec<f64>,
    /// Sample time; absent or null for continuous time.
    #[serde(default)]
    pub ts: Option<f64>,
}

impl TryFrom<TfRaw> for Tf {
    type Error = LtiError;
    fn try_from(r: TfRaw) -> Result<Self> {
        Tf::with_domain(&r.num, &r.den, Domain::from_ts(r.ts)?)
    }
}

impl From<Tf> for TfRaw {
    fn from(t: Tf) -> Self {
        TfRaw {
            ts: t.domain.ts(),
            num: t.num,
            den: t.den,
        }
    }
}

impl Tf {
    /// A continuous-time transfer function.
    pub fn new(num: &[f64], den: &[f64]) -> Result<Self> {
        Self::with_domain(num, den, Domain::Continuous)
    }

    /// A discrete-time transfer function with sample time `ts`.
    pub fn discrete(num: &[f64], den: &[f64], ts: f64) -> Result<Self> {
        Self::with_domain(num, den, Domain::discrete(ts)?)
    }

    /// A transfer function in the given domain.
    pub fn with_domain(num: &[f64], den: &[f64], domain: Domain) -> Result<Self> {
        poly::validate("num", num)?;
        poly::validate("den", den)?;
        if poly::is_zero(den) {
            return Err(LtiError::invalid("den", "denominator is identically zero"));
        }
        Ok(Tf {
            num: poly::trim(num),
            den: poly::trim(den),
            domain,
        })
    }

    /// A static gain.
    pub fn gain(k: f64) -> Result<Self> {
        Self::new(&[k], &[1.0])
    }

    /// The Laplace variable `s` (continuous) as a transfer function.
    pub fn s() -> Self {
        Tf {
            num: vec![1.0, 0.0],
            den: vec![1.0],
            domain: Domain::Continuous,
        }
    }

    /// Numerator (descending powers, leading zeros trimmed).
    pub fn num(&self) -> &[f64] {
        &self.num
    }
    /// Denominator (descending powers, leading zeros trimmed).
    pub fn den(&self) -> &[f64] {
        &self.den
    }
    /// Time domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }
    /// Sample time, `None` in continuous time.
    pub fn ts(&self) -> Option<f64> {
        self.domain.ts()
    }
    /// Order (denominator degree).
    pub fn order(&self) -> usize {
        self.den.len() - 1
    }
    /// Relative degree `deg den - deg num` (negative if improper).
    pub fn relative_degree(&self) -> isize {
        poly::degree(&self.den) as isize - poly::degree(&self.num) as isize
    }
    /// Whether `deg num <= deg den`.
    pub fn is_proper(&self) -> bool {
        self.relative_degree() >= 0
    }
    /// Whether `deg num < deg den`.
    pub fn is_strictly_proper(&self) -> bool {
        self.relative_degree() > 0 || poly::is_zero(&self.num)
    }

    /// The same transfer function with a monic denominator.
    pub fn normalized(&self) -> Tf {
        let l = self.den[0];
        Tf {
            num: poly::scale(&self.num, 1.0 / l),
            den: poly::scale(&self.den, 1.0 / l),
            domain: self.domain,
        }
    }

    /// Evaluates `G(x)` at a complex point.
    pub fn eval(&self, x: C64) -> C64 {
        poly::eval_c(&self.num, x) / poly::eval_c(&self.den, x)
    }

    /// Frequency response `G(j w)` (continuous) or `G(e^{j w ts})` (discrete) at `w` rad/s.
    pub fn freq_eval(&self, w: f64) -> C64 {
        match self.domain {
            Domain::Continuous => self.eval(C64::new(0.0, w)),
            Domain::Discrete { ts } => self.eval(C64::from_polar(1.0, w * ts)),
        }
    }

    /// Poles: roots of the denominator.
    pub fn poles(&self) -> Result<Vec<C64>> {
        poly::roots(&self.den)
    }

    /// Zeros: roots of the numerator.
    pub fn zeros(&self) -> Result<Vec<C64>> {
        poly::roots(&self.num)
    }

    /// DC gain `G(0)` (continuous) or `G(1)` (discrete); infinite for a pole at the origin (or at 1).
    pub fn dc_gain(&self) -> f64 {
        let x = if self.domain.is_continuous() { 0.0 } else { 1.0 };
        let n = poly::eval(&self.num, x);
        let d = poly::eval(&self.den, x);
        if d == 0.0 {
            if n == 0.0 {
                f64::NAN
            } else {
                f64::INFINITY * n.signum()
            }
        } else {
            n / d
        }
    }

    /// Whether every pole is stable in the model's domain, with a margin of the rounding level of the roots,
    /// `1e3 eps max(1, max |p|)`: `Re p < -tol` (continuous) or `|p| < 1 - tol` (discrete).
    pub fn is_stable(&self) -> Result<bool> {
        let p = self.poles()?;
        let tol = 1e3 * f64::EPSILON * p.iter().map(|z| z.norm()).fold(1.0, f64::max);
        Ok(p.iter().all(|&z| self.domain.is_stable_pole_tol(z, tol)))
    }

    /// Negation `-G`.
    pub fn neg(&self) -> Tf {
        Tf {
            num: poly::scale(&self.num, -1.0),
            den: self.den.clone(),
            domain: self.domain,
        }
    }

    /// Series connection `G2 G1` (`self` first, then `other`).
    pub fn series(&self, other: &Tf) -> Result<Tf> {
        self.domain.check_same(&other.domain)?;
        Tf::with_domain(
            &poly::mul(&self.num, &other.num),
            &poly::mul(&self.den, &other.den),
            self.domain,
        )
    }

    /// Parallel connection `G1 + G2`.
    pub fn parallel(&self, other: &Tf) -> Result<Tf> {
        self.domain.check_same(&other.domain)?;
        let num = poly::add(&poly::mul(&self.num, &other.den), &poly::mul(&other.num, &self.den));
        Tf::with_domain(&num, &poly::mul(&self.den, &other.den), self.domain)
    }

    /// Feedback `G / (1 + sign' G H)`: `sign = -1` for negative feedback (the default of MATLAB's `feedback`),
    /// `+1` for positive feedback.
    pub fn feedback(&self, h: &Tf, sign: f64) -> Result<Tf> {
        self.domain.check_same(&h.domain)?;
        if sign != 1.0 && sign != -1.0 {
            return Err(LtiError::invalid(
                "sign",
                format!("feedback sign must be +1 or -1, got {sign}"),
            ));
        }
        // G/(1 - sign G H) = nG dH / (dG dH - sign nG nH)
        let num = poly::mul(&self.num, &h.den);
        let den = poly::sub(
            &poly::mul(&self.den, &h.den),
            &poly::scale(&poly::mul(&self.num, &h.num), sign),
        );
        if poly::is_zero(&den) {
            return Err(LtiError::invalid(
                "feedback",
                "closed loop is algebraically singular (1 + GH = 0)",
            ));
        }
        Tf::with_domain(&num, &den, self.domain)
    }

    /// Scales by a gain.
    pub fn scaled(&self, k: f64) -> Tf {
        Tf {
            num: poly::scale(&self.num, k),
            den: self.den.clone(),
            domain: self.domain,
        }
    }
}

impl std::fmt::Display for Tf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let var = if self.domain.is_continuous() { "s" } else { "z" };
        let n = poly_string(&self.num, var);
        let d = poly_string(&self.den, var);
        let w = n.len().max(d.len());
        writeln!(f, "{n:^w$}")?;
        writeln!(f, "{}", "-".repeat(w))?;
        write!(f, "{d:^w$}")?;
        if let Some(ts) = self.ts() {
            write!(f, "\n(sample time {ts} s)")?;
        }
        Ok(())
    }
}

/// Human-readable polynomial, e.g. `7670 s - 1187`.
pub fn poly_string(p: &[f64], var: &str) -> String {
    let n = p.len() - 1;
    let mut s = String::new();
    for (i, &c) in p.iter().enumerate() {
        if c == 0.0 && p.len() > 1 {
            continue;
        }
        let k = n - i;
        let mag = c.abs();
        let coef = if (mag - 1.0).abs() < 1e-15 && k > 0 {
            String::new()
        } else {
            format!("{} ", format_g(mag))
        };
        let term = match k {
            0 => format_g(mag),
            1 => format!("{coef}{var}"),
            _ => format!("{coef}{var}^{k}"),
        };
        if s.is_empty() {
            if c < 0.0 {
                s.push('-');
            }
        } else {
            s.push_str(if c < 0.0 { " - " } else { " + " });
        }
        s.push_str(term.trim());
    }
    if s.is_empty() {
        s.push('0');
    }
    s
}

/// Formats a number compactly, like `%.4g`.
pub fn format_g(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&e) {
        let m = x / 10f64.powi(e);
        format!("{}e{}", trim_num(&format!("{m:.4}")), e)
    } else {
        let dec = (4 - e).max(0) as usize;
        trim_num(&format!("{x:.dec$}"))
    }
}

fn trim_num(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}
