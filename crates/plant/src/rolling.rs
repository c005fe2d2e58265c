//! Static hot-rolling model: the slab-method friction hill over the contact arc (thesis section 3.1.1).
//!
//! For entry thickness `h_0`, exit thickness `h_f < h_0`, roll radius `R` and friction `mu`
//! (Kalpakjian & Schmid, *Manufacturing Engineering and Technology*, flat rolling):
//!
//! - thickness over the arc, angle `phi` from the exit: `h(phi) = h_f + 2 R (1 - cos phi)` (eq. 3.1);
//! - `H(phi) = 2 sqrt(R/h_f) atan(sqrt(R/h_f) phi)` (eq. 3.2), `H_0 = H(alpha)`;
//! - bite angle from `h_0 - h_f = 2 R (1 - cos alpha)`; the rolls draw the strip in only if `alpha <= atan(mu)`
//!   (largest draft `2 R (1 - cos atan mu) ~ mu^2 R`), otherwise [`PlantError::BiteRefused`];
//! - true strain `eps_1 = ln(h_0/h_f)` (eq. 3.3); average flow stress of a power-law material
//!   `Ybar_f = k eps_1^n / (n + 1)` (eq. 3.4, corrected); plane-strain flow stress `Y' = (2/sqrt 3) Ybar_f`;
//! - exit branch `p = Y' (h/h_f) e^{mu H}` (eq. 3.5), entry branch `p = Y' (h/h_0) e^{mu (H_0 - H)}`; the
//!   pressure is the lower of the two; they meet at the neutral point `H_n = H_0/2 - ln(h_0/h_f)/(2 mu)`,
//!   which must lie inside the arc (`H_n > 0`, else [`PlantError::NoNeutralPoint`]: the rolls slip);
//! - roll force `F = w R int_0^alpha p(phi) dphi` (composite Simpson on each branch, the kink at the neutral
//!   point is a node), next to the closed form of eq. 3.6 `F = 1.15 L w Ybar_f (1 + mu L / (2 h_ave))`,
//!   `h_ave = (h_0 + h_f)/2`;
//! - contact length `L = sqrt(R (h_0 - h_f))`, mean pressure `F/(w L)`, peak pressure `p(phi_n)`;
//! - torque per roll `T = F L / 2` (eq. 3.7), power per roll `T omega` and for the pair `2 T omega` (eq. 3.8),
//!   `omega = 2 pi N / 60` rad/s.
//!
//! No contact (`h_f >= h_0`) gives zero pressure, force, torque and power.

use serde::Serialize;

use crate::error::{PlantError, Result};
use crate::params::RollingParams;

/// A validated hot-rolling model.
#[derive(Debug, Clone, PartialEq)]
pub struct RollingModel {
    p: RollingParams,
}

/// Every quantity of one rolling pass (SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RollingState {
    /// Entry thickness `h_0` (m).
    pub entry_thickness: f64,
    /// Exit thickness `h_f` (m).
    pub exit_thickness: f64,
    /// Draft `h_0 - h_f` (m), zero without contact.
    pub reduction: f64,
    /// Whether the rolls touch the strip.
    pub contact: bool,
    /// True strain `ln(h_0/h_f)`.
    pub strain: f64,
    /// Average flow stress `Ybar_f = k eps^n/(n+1)` (Pa).
    pub flow_stress: f64,
    /// Plane-strain flow stress `Y' = (2/sqrt 3) Ybar_f` (Pa).
    pub plane_strain_flow_stress: f64,
    /// Bite angle `alpha` (rad).
    pub bite_angle: f64,
    /// Neutral angle `phi_n` (rad, from the exit).
    pub neutral_angle: f64,
    /// Contact length `L = sqrt(R dh)` (m).
    pub contact_length: f64,
    /// Strip width `w = (w_0 + w_f)/2` (m).
    pub width: f64,
    /// Roll force by integrating the pressure (N).
    pub force_integrated: f64,
    /// Roll force by eq. 3.6 (N).
    pub force_closed_form: f64,
    /// Torque per roll from the integrated force, `F L / 2` (N m).
    pub torque: f64,
    /// Power per roll `T omega` (W).
    pub power_per_roll: f64,
    /// Power of the roll pair `2 T omega` (W).
    pub power: f64,
    /// Mean roll pressure `F_integrated/(w L)` (Pa).
    pub mean_pressure: f64,
    /// Mean roll pressure of the closed form, `F_closed/(w L)` (Pa).
    pub mean_pressure_closed_form: f64,
    /// Peak pressure, at the neutral point (Pa).
    pub peak_pressure: f64,
    /// The exit-branch pressure of eq. 3.5 at the bite, `Y' (h_0/h_f) e^{mu H_0}` (Pa).
    pub exit_branch_bite_pressure: f64,
    /// Roll radius `R` (m).
    pub roll_radius: f64,
    /// Friction coefficient `mu`.
    pub friction: f64,
}

impl RollingState {
    fn no_contact(p: &RollingParams, h_f: f64) -> Self {
        RollingState {
            entry_thickness: p.entry_thickness_m,
            exit_thickness: h_f,
            reduction: 0.0,
            contact: false,
            strain: 0.0,
            flow_stress: 0.0,
            plane_strain_flow_stress: 0.0,
            bite_angle: 0.0,
            neutral_angle: 0.0,
            contact_length: 0.0,
            width: p.width(),
            force_integrated: 0.0,
            force_closed_form: 0.0,
            torque: 0.0,
            power_per_roll: 0.0,
            power: 0.0,
            mean_pressure: 0.0,
            mean_pressure_closed_form: 0.0,
            peak_pressure: 0.0,
            exit_branch_bite_pressure: 0.0,
            roll_radius: p.roll_radius_m,
            friction: p.friction,
        }
    }

    fn big_h(&self, phi: f64) -> f64 {
        let s = (self.roll_radius / self.exit_thickness).sqrt();
        2.0 * s * (s * phi).atan()
    }

    /// Thickness at contact angle `phi` (m), eq. 3.1.
    pub fn thickness_at(&self, phi: f64) -> f64 {
        self.exit_thickness + 2.0 * self.roll_radius * (1.0 - phi.cos())
    }

    /// Roll pressure at contact angle `phi` (rad from the exit); zero outside `0..alpha` or without contact.
    pub fn pressure_at(&self, phi: f64) -> f64 {
        if !self.contact || !(0.0..=self.bite_angle).contains(&phi) {
            return 0.0;
        }
        let h = self.thickness_at(phi);
        let hh = self.big_h(phi);
        let h0_big = self.big_h(self.bite_angle);
        let y = self.plane_strain_flow_stress;
        let exit = y * h / self.exit_thickness * (self.friction * hh).exp();
        let entry = y * h / self.entry_thickness * (self.friction * (h0_big - hh)).exp();
        exit.min(entry)
    }

    /// The pressure at `n >= 2` equally spaced angles from exit to entry, as `(phi, p)` pairs.
    pub fn pressure_profile(&self, n: usize) -> Vec<(f64, f64)> {
        let n = n.max(2);
        (0..n)
            .map(|i| {
                let phi = self.bite_angle * i as f64 / (n - 1) as f64;
                (phi, self.pressure_at(phi))
            })
            .collect()
    }
}

fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let m = 2 * panels;
    let h = (b - a) / m as f64;
    let mut s = f(a) + f(b);
    for i in 1..m {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += w * f(a + h * i as f64);
    }
    s * h / 3.0
}

impl RollingModel {
    /// Validates the parameters into a model.
    pub fn new(p: RollingParams) -> Result<Self> {
        p.validate()?;
        Ok(RollingModel { p })
    }

    /// The parameters.
    pub fn params(&self) -> &RollingParams {
        &self.p
    }

    /// Changes the entry thickness (a disturbance); validated.
    pub fn set_entry_thickness(&mut self, h_e: f64) -> Result<()> {
        let mut p = self.p.clone();
        p.entry_thickness_m = h_e;
        p.validate()?;
        self.p = p;
        Ok(())
    }

    /// Changes the friction coefficient (a disturbance); validated.
    pub fn set_friction(&mut self, mu: f64) -> Result<()> {
        let mut p = self.p.clone();
        p.friction = mu;
        p.validate()?;
        self.p = p;
        Ok(())
    }

    /// Largest draft the rolls can take, `2 R (1 - cos atan mu)` (m).
    pub fn max_draft(&self) -> f64 {
        2.0 * self.p.roll_radius_m * (1.0 - self.p.friction.atan().cos())
    }

    /// Solves a pass with draft `reduction_m` (`0 <= reduction < h_0`, else an error naming `reduction`).
    pub fn solve_reduction(&self, reduction_m: f64) -> Result<RollingState> {
        self.p.validate_reduction("reduction", reduction_m)?;
        self.solve_exit(self.p.entry_thickness_m - reduction_m)
    }

    /// Solves a pass with exit thickness (roll gap) `h_f` (m). `h_f >= h_0` is no contact; `h_f <= 0` is
    /// [`PlantError::GapClosed`].
    pub fn solve_exit(&self, h_f: f64) -> Result<RollingState> {
        let p = &self.p;
        let h0 = p.entry_thickness_m;
        if !h_f.is_finite() {
            return Err(PlantError::param("exit_thickness", h_f, "must be a finite number"));
        }
        if h_f <= 0.0 {
            return Err(PlantError::GapClosed {
                exit_thickness: h_f,
                entry_thickness: h0,
                position: h0 - h_f,
            });
        }
        if h_f >= h0 {
            return Ok(RollingState::no_contact(p, h_f));
        }
        let dh = h0 - h_f;
        let strain = (dh / h_f).ln_1p();
        let flow = p
            .flow_law
            .mean_flow_stress(p.strength_coefficient_pa, p.hardening_exponent, strain);
        let yp = 2.0 / 3f64.sqrt() * flow;
        let hill = friction_hill_with(
            h0,
            h_f,
            p.roll_radius_m,
            p.friction,
            p.width(),
            yp,
            p.quadrature_panels,
            p.bite_condition,
        )?;
        let (r, mu, w, l) = (p.roll_radius_m, p.friction, p.width(), hill.contact_length);
        let alpha = hill.bite_angle;
        let phi_n = hill.neutral_angle;
        let force = hill.force;
        let h_ave = 0.5 * (h0 + h_f);
        let force_cf = 1.15 * l * w * flow * (1.0 + mu * l / (2.0 * h_ave));
        let torque = force * l / 2.0;
        let omega = p.omega();
        Ok(RollingState {
            entry_thickness: h0,
            exit_thickness: h_f,
            reduction: dh,
            contact: true,
            strain,
            flow_stress: flow,
            plane_strain_flow_stress: yp,
            bite_angle: alpha,
            neutral_angle: phi_n,
            contact_length: l,
            width: w,
            force_integrated: force,
            force_closed_form: force_cf,
            torque,
            power_per_roll: torque * omega,
            power: 2.0 * torque * omega,
            mean_pressure: force / (w * l),
            mean_pressure_closed_form: force_cf / (w * l),
            peak_pressure: hill.peak_pressure,
            exit_branch_bite_pressure: hill.exit_branch_bite_pressure,
            roll_radius: r,
            friction: mu,
        })
    }
}

/// Average flow stress of the power-law material `Y = k eps^n` over a pass of strain `eps_1`:
/// `Ybar_f = k eps_1^n / (n + 1)` (thesis eq. 3.4 in its textbook reading, `model-notes.md`).
pub fn power_law_mean_flow_stress(k: f64, n: f64, strain: f64) -> f64 {
    k * strain.max(0.0).powf(n) / (n + 1.0)
}

/// The friction hill of one pass for a given plane-strain flow stress `Y'` (constant over the arc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrictionHill {
    /// Bite angle `alpha` (rad).
    pub bite_angle: f64,
    /// Neutral angle `phi_n` (rad from the exit).
    pub neutral_angle: f64,
    /// Contact length `L = sqrt(R (h_0 - h_f))` (m).
    pub contact_length: f64,
    /// Roll force `F = w R int_0^alpha p dphi` (N).
    pub force: f64,
    /// Peak (neutral-point) pressure (Pa).
    pub peak_pressure: f64,
    /// The exit-branch pressure of eq. 3.5 at the bite, `Y' (h_0/h_f) e^{mu H_0}` (Pa).
    pub exit_branch_bite_pressure: f64,
}

/// The slab-method friction hill (module documentation) for entry thickness `h0 > h_f > 0`, roll radius `r`,
/// friction `mu`, width `w`, plane-strain flow stress `yp` and `panels` Simpson panels per branch.
///
/// The one home of the friction-hill integral: [`RollingModel::solve_exit`] (thesis flow law) and the dynamic
/// line (temperature- and rate-dependent porous flow stress) both call it. Errors: [`PlantError::BiteRefused`]
/// when `alpha > atan(mu)`, [`PlantError::NoNeutralPoint`] when the rolls slip.
pub fn friction_hill(h0: f64, h_f: f64, r: f64, mu: f64, w: f64, yp: f64, panels: usize) -> Result<FrictionHill> {
    friction_hill_with(h0, h_f, r, mu, w, yp, panels, true)
}

/// [`friction_hill`] with the bite condition optional. Without it (`bite_condition = false`, the thesis'
/// model) a bite beyond `atan(mu)` is integrated as any other, and when the neutral point leaves the arc
/// (`H_n <= 0`) the entry branch, then the lower of the two everywhere, holds over the whole arc (neutral point
/// at the exit).
pub fn friction_hill_with(
    h0: f64,
    h_f: f64,
    r: f64,
    mu: f64,
    w: f64,
    yp: f64,
    panels: usize,
    bite_condition: bool,
) -> Result<FrictionHill> {
    let dh = h0 - h_f;
    // 1 - cos(alpha) = 2 sin^2(alpha/2): accurate for tiny drafts too.
    let alpha = 2.0 * (dh / (4.0 * r)).sqrt().min(1.0).asin();
    let max_angle = mu.atan();
    if bite_condition && alpha > max_angle {
        return Err(PlantError::BiteRefused {
            draft: dh,
            bite_angle: alpha,
            max_angle,
            max_draft: 2.0 * r * (1.0 - max_angle.cos()),
        });
    }
    let strain = (dh / h_f).ln_1p();
    let s = (r / h_f).sqrt();
    let big_h = |phi: f64| 2.0 * s * (s * phi).atan();
    let h0_big = big_h(alpha);
    let hn = 0.5 * h0_big - strain / (2.0 * mu);
    if hn <= 0.0 && bite_condition {
        return Err(PlantError::NoNeutralPoint {
            mu_h0: mu * h0_big,
            strain,
        });
    }
    let phi_n = if hn > 0.0 { (hn / (2.0 * s)).tan() / s } else { 0.0 };
    let h_of = |phi: f64| h_f + 2.0 * r * (1.0 - phi.cos());
    let exit = |phi: f64| yp * h_of(phi) / h_f * (mu * big_h(phi)).exp();
    let entry = |phi: f64| yp * h_of(phi) / h0 * (mu * (h0_big - big_h(phi))).exp();
    let integral = simpson(exit, 0.0, phi_n, panels) + simpson(entry, phi_n, alpha, panels);
    Ok(FrictionHill {
        bite_angle: alpha,
        neutral_angle: phi_n,
        contact_length: (r * dh).sqrt(),
        force: w * r * integral,
        peak_pressure: if hn > 0.0 { exit(phi_n) } else { entry(0.0) },
        exit_branch_bite_pressure: exit(alpha),
    })
}
