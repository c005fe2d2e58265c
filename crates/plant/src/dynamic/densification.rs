//! Porous plasticity (Shima-Oyane scaling) and densification through the pass (kinematic partition).
//!
//! - **Shima-Oyane** [S6, S7], yield surface `sigma_e^2 + alpha (1-rho)^gamma p_m^2 = rho^m sigma_y^2`; in
//!   uniaxial compression (`p_m = sigma/3`) the porous yield stress is `Y_p = f_SO(rho) sigma_y` with
//!   `f_SO = rho^{m/2} / sqrt(1 + alpha (1-rho)^gamma / 9)`: 0.25/0.37/0.54/0.75/1 at rho = 0.6/0.7/0.8/0.9/1
//!   for the copper set (6.2, 1.03, 5).
//! - **Densification** (kinematic partition of the thickness strain [S8], plane-strain analogy [A]):
//!   `d rho / d eps = rho (1 - nu_eff)`, `nu_eff = nu/(1 - nu)`, `nu = 0.5 rho^a` (a = 1.92), integrated with
//!   RK4 over the pass strain `eps = ln(h_in/h_f)` and capped at `max_density`. Example: rho_in = 0.6,
//!   h_in = 50 mm, draft 5 mm gives 0.649. At rho = 1, `nu = 0.5` and the density stays 1.

use crate::dynamic::params::PorousParams;

/// Validated porous-material constants.
#[derive(Debug, Clone, PartialEq)]
pub struct Porous {
    p: PorousParams,
}

impl Porous {
    /// From validated parameters.
    pub fn new(p: &PorousParams) -> Self {
        Porous { p: p.clone() }
    }

    /// Shima-Oyane factor `f_SO(rho)` (1 at full density).
    pub fn shima_oyane_factor(&self, rho: f64) -> f64 {
        let p = &self.p;
        let rho = rho.clamp(1e-9, 1.0);
        rho.powf(0.5 * p.shima_oyane_m)
            / (1.0 + p.shima_oyane_alpha * (1.0 - rho).powf(p.shima_oyane_gamma) / 9.0).sqrt()
    }

    /// `d rho / d eps = rho (1 - nu_eff(rho))`.
    pub fn rate(&self, rho: f64) -> f64 {
        let nu = 0.5 * rho.clamp(0.0, 1.0).powf(self.p.poisson_exponent);
        let nu_eff = if nu >= 0.5 { 1.0 } else { nu / (1.0 - nu) };
        rho * (1.0 - nu_eff).max(0.0)
    }

    /// Exit density of a pass of thickness strain `strain` from entry density `rho_in`.
    pub fn exit_density(&self, rho_in: f64, strain: f64) -> f64 {
        if strain <= 0.0 || rho_in >= 1.0 {
            return rho_in;
        }
        let n = self.p.densification_substeps;
        let h = strain / n as f64;
        let mut r = rho_in;
        for _ in 0..n {
            let k1 = self.rate(r);
            let k2 = self.rate(r + 0.5 * h * k1);
            let k3 = self.rate(r + 0.5 * h * k2);
            let k4 = self.rate(r + h * k3);
            r += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        r.min(self.p.max_density.max(rho_in))
    }
}
