//! Joule heating: resistivity of the compact, the roll-strip contact law, the supply limits.
//!
//! - Bulk resistivity `r_bulk(T)`: AISI 304 `1.575e-15 T^3 - 3.236e-12 T^2 + 2.724e-9 T + 1.364e-7` Ohm m,
//!   fitted on 297-1029 K [S11] (extrapolated above, flagged); copper `(1/56e6)(1 + 0.00393 (T - 293.15))`
//!   [S20]; or a constant. With `thermal.constant_properties` the law is frozen at the entry temperature.
//! - Compact: `r_e(T, rho) = r_bulk(T) / s(rho)`, `s = ((rho - rho_c)/(1 - rho_c))^t`, t = 1.7, rho_c = 0.32
//!   [S18 exponent and threshold; their use for compacts A]; s(0.6) = 0.22.
//! - Path A (heated length): `R_A = int_0^{L_h} r_e(T(x), rho_in) dx / (w h_in)`, `J = I/(w h_in)`, heat per
//!   volume `J^2 r_e`.
//! - Path B (through the gap): `R_B = r_e h_bar/(w L) + 2/(C_E w L)` with the contact conductance
//!   `C_E = alpha_E sigma_harm (p_bar/H)^beta_E` (S/m^2) [S12], `sigma_harm` the harmonic mean of the roll and
//!   strip conductivities; a fraction `f` of the contact heat goes to the strip, the rest to the rolls [S11].
//! - Input: power (`I = sqrt(P/R)`) or current (`P = I^2 R`), then the supply limits `I <= I_max`,
//!   `I R <= V_max`.

use crate::dynamic::params::{DynamicLineParams, HeatingInput, ResistivityLaw};

/// The validated electrical model.
#[derive(Debug, Clone, PartialEq)]
pub struct Electrical {
    law: ResistivityLaw,
    constant: f64,
    frozen_t: Option<f64>,
    t_exp: f64,
    rho_c: f64,
    alpha_e: f64,
    beta_e: f64,
    hardness: f64,
    roll_sigma: f64,
    /// Fraction of the contact heat going to the strip.
    pub contact_split: f64,
    input: HeatingInput,
    v_max: f64,
    i_max: f64,
}

/// The current, voltage and power of the heating circuit at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Supply {
    /// Current (A).
    pub current_a: f64,
    /// Voltage (V).
    pub voltage_v: f64,
    /// Power (W), `I^2 R`.
    pub power_w: f64,
    /// Whether a supply limit (voltage or current) cut the demand.
    pub limited: bool,
}

impl Electrical {
    /// From validated parameters.
    pub fn new(p: &DynamicLineParams) -> Self {
        let e = &p.electrical;
        Electrical {
            law: e.resistivity,
            constant: e.constant_resistivity_ohm_m,
            frozen_t: p.thermal.constant_properties.then_some(p.strip.entry_temperature_k),
            t_exp: e.percolation_exponent,
            rho_c: e.percolation_threshold,
            alpha_e: e.contact_alpha_per_m,
            beta_e: e.contact_beta,
            hardness: e.contact_hardness_pa,
            roll_sigma: p.rolls.electrical_conductivity_s_per_m,
            contact_split: e.contact_heat_split,
            input: e.input,
            v_max: e.supply_voltage_limit_v,
            i_max: e.supply_current_limit_a,
        }
    }

    /// Temperature range of the resistivity fit (K), if the law has one.
    pub fn validity_k(&self) -> Option<(f64, f64)> {
        match (self.law, self.frozen_t) {
            (_, Some(_)) => None,
            (ResistivityLaw::Aisi304, None) => Some((297.0, 1029.0)),
            (ResistivityLaw::Copper, None) => Some((273.0, 1356.0)),
            (ResistivityLaw::Constant, None) => None,
        }
    }

    /// The bulk law as a cubic `((c3 T + c2) T + c1) T + c0` (every law is one; frozen laws are constants).
    pub fn bulk_cubic(&self) -> [f64; 4] {
        if let Some(t) = self.frozen_t {
            return [0.0, 0.0, 0.0, self.bulk(t)];
        }
        match self.law {
            ResistivityLaw::Aisi304 => [1.575e-15, -3.236e-12, 2.724e-9, 1.364e-7],
            ResistivityLaw::Copper => [0.0, 0.0, 0.00393 / 56e6, (1.0 - 0.00393 * 293.15) / 56e6],
            ResistivityLaw::Constant => [0.0, 0.0, 0.0, self.constant],
        }
    }

    /// Bulk resistivity of the dense material (Ohm m).
    pub fn bulk(&self, t_k: f64) -> f64 {
        let t = self.frozen_t.unwrap_or(t_k);
        match self.law {
            ResistivityLaw::Aisi304 => ((1.575e-15 * t - 3.236e-12) * t + 2.724e-9) * t + 1.364e-7,
            ResistivityLaw::Copper => (1.0 / 56e6) * (1.0 + 0.00393 * (t - 293.15)),
            ResistivityLaw::Constant => self.constant,
        }
        .max(1e-12)
    }

    /// Percolation factor `s(rho)` (0 at and below the threshold, 1 at full density).
    pub fn percolation(&self, rho: f64) -> f64 {
        let x = ((rho - self.rho_c) / (1.0 - self.rho_c)).clamp(0.0, 1.0);
        x.powf(self.t_exp)
    }

    /// Compact resistivity `r_e = r_bulk / s(rho)` (Ohm m) for a given percolation factor `s > 0`.
    pub fn compact(&self, t_k: f64, s: f64) -> f64 {
        self.bulk(t_k) / s.max(1e-12)
    }

    /// Contact conductance `C_E` (S/m^2) of one roll-strip contact at mean pressure `p` (Pa) with strip
    /// resistivity `r_strip`.
    pub fn contact_conductance(&self, p: f64, r_strip: f64) -> f64 {
        if p <= 0.0 {
            return 0.0;
        }
        let s_strip = 1.0 / r_strip;
        let harm = 2.0 * s_strip * self.roll_sigma / (s_strip + self.roll_sigma);
        self.alpha_e * harm * (p / self.hardness).powf(self.beta_e)
    }

    /// Supply state for the demand `u` (W or A per the input mode) into a resistance `r` (Ohm).
    pub fn supply(&self, u: f64, r: f64) -> Supply {
        if !(r.is_finite() && r > 0.0) || u <= 0.0 {
            return Supply::default();
        }
        let demand = match self.input {
            HeatingInput::Power => (u / r).sqrt(),
            HeatingInput::Current => u,
        };
        let cap = self.i_max.min(self.v_max / r);
        let i = demand.min(cap);
        Supply {
            current_a: i,
            voltage_v: i * r,
            power_w: i * i * r,
            limited: demand > cap,
        }
    }
}
