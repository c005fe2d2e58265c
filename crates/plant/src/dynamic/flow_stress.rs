//! Dense hot flow stress `sigma_f(T, eps_dot, eps)` and its mean over a pass.
//!
//! Three laws ([`FlowLawKind`]):
//!
//! - **Hensel-Spittel** ("Freiberg", as in PyRolL [S1], `theta` in C, base values added to strain and rate):
//!   `sigma = A e^{m1 theta} phi^{m2} phid^{m3} e^{m4/phi} (1+phi)^{m5 theta + m6} e^{m7 phi} phid^{m8 theta}
//!   theta^{m9}` with `phi = eps + eps_0`, `phid = eps_dot + eps_dot_0`. Default C45: 83 MPa at 1000 C,
//!   0.1 1/s, eps = 0.2.
//! - **Zener-Hollomon / Sellars-Tegart** [S2]: `Z = eps_dot exp(Q/(R T))`, `sigma = asinh((Z/A)^{1/n})/alpha`;
//!   the medium-carbon constants at eps = 0.2 give 67 MPa at 1100 C, 0.1 1/s.
//! - **Thesis** [T]: `k eps^n`, whose pass mean is `k eps^n/(n+1)` ([`crate::rolling::power_law_mean_flow_stress`]).
//!
//! The pass mean `k_fm = (1/eps) int_0^eps sigma_f d eps` uses 3-point Gauss-Legendre on `[0, eps]` for the
//! strain-dependent Hensel-Spittel law and is exact for the other two.

use crate::dynamic::params::{FlowLawKind, FlowParams};
use crate::rolling::power_law_mean_flow_stress;

/// Universal gas constant (J/mol/K).
pub const GAS_CONSTANT: f64 = 8.314_462_618;

/// A validated flow-stress law.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowStress {
    p: FlowParams,
}

/// Temperature (K) and strain-rate (1/s) ranges in which a law's constants were fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowValidity {
    /// Lowest temperature (K).
    pub t_min_k: f64,
    /// Highest temperature (K).
    pub t_max_k: f64,
    /// Lowest strain rate (1/s).
    pub rate_min: f64,
    /// Highest strain rate (1/s).
    pub rate_max: f64,
}

impl FlowStress {
    /// The law of validated parameters.
    pub fn new(p: &FlowParams) -> Self {
        FlowStress { p: p.clone() }
    }

    /// The law's constants.
    pub fn params(&self) -> &FlowParams {
        &self.p
    }

    /// Fitting ranges: Hensel-Spittel C45 the hot-rolling range 700-1250 C, 0.01-100 1/s [S1, A];
    /// Zener-Hollomon the Gleeble tests of [S2], 1050-1250 C, 0.001-5 1/s; the thesis law has none.
    pub fn validity(&self) -> Option<FlowValidity> {
        match self.p.law {
            FlowLawKind::HenselSpittel => Some(FlowValidity {
                t_min_k: 973.15,
                t_max_k: 1523.15,
                rate_min: 0.01,
                rate_max: 100.0,
            }),
            FlowLawKind::ZenerHollomon => Some(FlowValidity {
                t_min_k: 1323.15,
                t_max_k: 1523.15,
                rate_min: 0.001,
                rate_max: 5.0,
            }),
            FlowLawKind::Thesis => None,
        }
    }

    /// Flow stress of the dense material (Pa) at temperature `t_k` (K), strain rate `rate` (1/s) and strain.
    pub fn dense(&self, t_k: f64, rate: f64, strain: f64) -> f64 {
        let p = &self.p;
        match p.law {
            FlowLawKind::HenselSpittel => {
                let th = t_k - 273.15;
                let phi = strain.max(0.0) + p.hs_base_strain;
                let phid = rate.max(p.min_strain_rate_per_s) + p.hs_base_strain_rate_per_s;
                let ln_phi = phi.ln();
                let ln_phid = phid.ln();
                let mut ln_s = p.hs_a_pa.ln()
                    + p.hs_m1 * th
                    + p.hs_m2 * ln_phi
                    + p.hs_m3 * ln_phid
                    + p.hs_m4 / phi
                    + (p.hs_m5 * th + p.hs_m6) * phi.ln_1p()
                    + p.hs_m7 * phi
                    + p.hs_m8 * th * ln_phid;
                if p.hs_m9 != 0.0 {
                    ln_s += p.hs_m9 * th.max(1e-9).ln();
                }
                ln_s.exp()
            }
            FlowLawKind::ZenerHollomon => {
                let rate = rate.max(p.min_strain_rate_per_s);
                let ln_z = rate.ln() + p.zh_activation_j_per_mol / (GAS_CONSTANT * t_k);
                let x = ((ln_z - p.zh_ln_a) / p.zh_n).exp();
                x.asinh() / p.zh_alpha_per_pa
            }
            FlowLawKind::Thesis => p.thesis_strength_coefficient_pa * strain.max(0.0).powf(p.thesis_hardening_exponent),
        }
    }

    /// Mean flow stress over a pass of total strain `strain` (Pa): `(1/eps) int_0^eps sigma_f`.
    pub fn pass_mean(&self, t_k: f64, rate: f64, strain: f64) -> f64 {
        let p = &self.p;
        match p.law {
            FlowLawKind::Thesis => {
                power_law_mean_flow_stress(p.thesis_strength_coefficient_pa, p.thesis_hardening_exponent, strain)
            }
            FlowLawKind::ZenerHollomon => self.dense(t_k, rate, strain),
            FlowLawKind::HenselSpittel => {
                if strain <= 0.0 {
                    return self.dense(t_k, rate, 0.0);
                }
                // 3-point Gauss-Legendre on [0, eps].
                const X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
                const W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
                let mut s = 0.0;
                for k in 0..3 {
                    s += W[k] * self.dense(t_k, rate, 0.5 * strain * (1.0 + X[k]));
                }
                0.5 * s
            }
        }
    }
}
