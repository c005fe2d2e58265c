//! Discrete output-error models (MATLAB `oe`): `y(k) = B(q)/F(q) u(k) + e(k)`.
//!
//! `B(q) = b_1 q^{-nk} + ... + b_nb q^{-nk-nb+1}`, `F(q) = 1 + f_1 q^{-1} + ... + f_nf q^{-nf}`. The start is the
//! ARX(nf, nb, nk) estimate; the simulation error is minimized by Levenberg-Marquardt with the exact gradient
//! `∂ŷ/∂b_i = q^{-nk-i+1}/F u`, `∂ŷ/∂f_j = -q^{-j}/F ŷ` (zero initial state). Roots of `F` outside the unit circle
//! are reflected (`z -> 1/z̄`) to keep the search stable.

use cefas_lti::{linalg, poly, Mat, Tf, C64};

use crate::arx::{arx, lfilter};
use crate::data::IdData;
use crate::error::{Result, SysidError};
use crate::fit::{metrics, FitMetrics};
use crate::lsq::{lm_step, marquardt_scaling};

/// An estimated OE model.
#[derive(Debug, Clone, PartialEq)]
pub struct OeModel {
    /// `[b_1 .. b_nb]`.
    pub b: Vec<f64>,
    /// `[1, f_1 .. f_nf]`.
    pub f: Vec<f64>,
    /// Input delay in samples.
    pub nk: usize,
    /// Sample time.
    pub ts: f64,
    /// Standard errors of `[b.., f_1..]`.
    pub std_errors: Vec<f64>,
    /// Simulation fit figures on the estimation data.
    pub metrics: FitMetrics,
    /// Iterations done.
    pub iterations: usize,
}

impl OeModel {
    fn b_full(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.nk];
        v.extend_from_slice(&self.b);
        v
    }

    /// Simulated output (zero initial state).
    pub fn simulate(&self, u: &[f64]) -> Vec<f64> {
        lfilter(&self.b_full(), &self.f, u)
    }

    /// Discrete transfer function in descending powers of `z`.
    pub fn to_tf(&self) -> Result<Tf> {
        let bf = self.b_full();
        let l = self.f.len().max(bf.len());
        let mut num = bf;
        num.resize(l, 0.0);
        let mut den = self.f.clone();
        den.resize(l, 0.0);
        Ok(Tf::discrete(&num, &den, self.ts)?)
    }
}

fn reflect_outside(f: &[f64]) -> Vec<f64> {
    if f.len() < 2 {
        return f.to_vec();
    }
    let Ok(r) = poly::roots(f) else { return f.to_vec() };
    if r.iter().all(|z| z.norm() < 1.0) {
        return f.to_vec();
    }
    let rr: Vec<C64> = r
        .iter()
        .map(|z| {
            let m = z.norm();
            if m >= 1.0 {
                let inv = C64::new(z.re / (m * m), z.im / (m * m));
                inv * 0.999
            } else {
                *z
            }
        })
        .collect();
    poly::from_roots(&rr)
}

/// Estimates an OE model with `nb` numerator and `nf` denominator coefficients and delay `nk`.
pub fn oe(data: &IdData, nb: usize, nf: usize, nk: usize) -> Result<OeModel> {
    let init = arx(data, nf, nb, nk)?;
    let mut b = init.b.clone();
    let mut f = reflect_outside(&init.a);
    let exps: Vec<(&[f64], &[f64])> = data.experiments().iter().map(|e| (&e.y[0][..], &e.u[0][..])).collect();
    let n_s: usize = exps.iter().map(|e| e.0.len()).sum();
    let p = nb + nf;
    let sim = |b: &[f64], f: &[f64]| -> Vec<Vec<f64>> {
        let mut bf = vec![0.0; nk];
        bf.extend_from_slice(b);
        exps.iter().map(|(_, u)| lfilter(&bf, f, u)).collect()
    };
    let cost_of = |yh: &[Vec<f64>]| -> f64 {
        exps.iter()
            .zip(yh)
            .map(|((y, _), h)| y.iter().zip(h).map(|(a, b)| (a - b).powi(2)).sum::<f64>())
            .sum()
    };
    let mut yh = sim(&b, &f);
    let mut cost = cost_of(&yh);
    let mut lambda: f64 = 1e-3;
    let mut it = 0;
    let mut jac = Mat::zeros(n_s, p);
    while it < 200 {
        it += 1;
        let mut row = 0;
        for ((_, u), h) in exps.iter().zip(&yh) {
            let uf = lfilter(&[1.0], &f, u);
            let hf = lfilter(&[1.0], &f, h);
            for k in 0..u.len() {
                for i in 0..nb {
                    let lag = nk + i;
                    jac[(row + k, i)] = if k >= lag { uf[k - lag] } else { 0.0 };
                }
                for j in 0..nf {
                    jac[(row + k, nb + j)] = if k > j { -hf[k - 1 - j] } else { 0.0 };
                }
            }
            row += u.len();
        }
        let r: Vec<f64> = exps
            .iter()
            .zip(&yh)
            .flat_map(|((y, _), h)| y.iter().zip(h).map(|(a, b)| a - b))
            .collect();
        let d = marquardt_scaling(&jac);
        let mut improved = false;
        while lambda < 1e12 {
            if let Ok(step) = lm_step("oe step", &jac, &r, &d, lambda) {
                let nb2: Vec<f64> = b.iter().zip(&step[..nb]).map(|(a, s)| a + s).collect();
                let mut nf2 = f.clone();
                for j in 0..nf {
                    nf2[j + 1] += step[nb + j];
                }
                let nf2 = reflect_outside(&nf2);
                let yh2 = sim(&nb2, &nf2);
                let c2 = cost_of(&yh2);
                if c2.is_finite() && c2 < cost {
                    let rel = (cost - c2) / cost.max(1e-300);
                    b = nb2;
                    f = nf2;
                    yh = yh2;
                    cost = c2;
                    lambda = (lambda * 0.3).max(1e-12);
                    improved = rel > 1e-12;
                    break;
                }
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    if !cost.is_finite() {
        return Err(SysidError::NotConverged {
            method: "oe".into(),
            iterations: it,
            cost,
        });
    }
    let s2 = cost / (n_s - p).max(1) as f64;
    let jtj = jac.transpose() * &jac;
    let std_errors = match linalg::inverse(&jtj) {
        Ok(inv) => (0..p).map(|i| (s2 * inv[(i, i)]).max(0.0).sqrt()).collect(),
        Err(_) => vec![f64::NAN; p],
    };
    let ys: Vec<&[f64]> = exps.iter().map(|e| e.0).collect();
    let hs: Vec<&[f64]> = yh.iter().map(|h| h.as_slice()).collect();
    Ok(OeModel {
        b,
        f,
        nk,
        ts: data.ts(),
        std_errors,
        metrics: metrics(&ys, &hs, p),
        iterations: it,
    })
}
