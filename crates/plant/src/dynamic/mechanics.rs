//! Mechanics of the dynamic line: the gap algebra, the stand and transmission, the force budget.
//!
//! **Gap algebra** (spec §4.3-4.6), for entry thickness `h_in`, gap `h_f < h_in`, roll speed `omega`:
//! draft `dh = h_in - h_f`, contact length `L = sqrt(R dh)`, strain `eps = ln(h_in/h_f)`, strain rate
//! `eps_dot = (v_r/L) eps` with `v_r = omega R` [S9b], exit density `rho_f(rho_in, eps)`
//! ([`crate::dynamic::densification`]), mean density `(rho_in + rho_f)/2`, pass-mean dense flow stress
//! `k_fm(T_g, eps_dot, eps)` ([`crate::dynamic::flow_stress`]), porous yield `Y_p = f_SO k_fm`, plane-strain
//! `Y' = (2/sqrt 3) Y_p`, and the thesis' friction hill with that `Y'` ([`crate::rolling::friction_hill`],
//! the one implementation): force `F`, mean pressure `F/(w L)`, torque per roll `F L/2`, roll power `F L omega`
//! (both rolls). Plastic power `Y_p eps_dot V_g` with `V_g = w L (h_in + h_f)/2` (spec §4.8). Mass
//! conservation (no spread, no forward slip [A]): `rho_in h_in v_in = rho_f h_f v_r`.
//!
//! **Stand and transmission** [A]: the actuator's load moves the top roll through a mechanical advantage
//! `N_t` (roll travel `x_L/N_t`, force on the load `F/N_t`); the stand stretches by `F/k_st` (gaugemeter
//! equation): `h_f = h_ref - x_L/N_t + F(h_f)/k_st`.
//!
//! **Force budget** (spec §7.1): at rest the motor holds the load force `F/N_t` with the current
//! `i = h F/(N_t K_t)` (`h = lead/2 pi`), drawn at the voltage `R_a i`; it passes when `i` is at most
//! `force_budget_fraction` of the usable current `min(motor_current_limit_a, V_max/R_a)` and the load position
//! needed for the nominal gap lies within the stroke.

use serde::Serialize;

use crate::actuator::Actuator;
use crate::dynamic::densification::Porous;
use crate::dynamic::flow_stress::FlowStress;
use crate::dynamic::params::DynamicLineParams;
use crate::error::{PlantError, Result};
use crate::params::ActuatorModelKind;
use crate::rolling::friction_hill;

/// Every quantity of the roll gap at one instant (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct GapState {
    /// Whether the rolls touch the strip.
    pub contact: bool,
    /// Entry thickness `h_in` (m).
    pub entry_thickness_m: f64,
    /// Gap (exit thickness) `h_f` (m).
    pub gap_m: f64,
    /// Draft `h_in - h_f` (m), zero without contact.
    pub draft_m: f64,
    /// Thickness strain `ln(h_in/h_f)`.
    pub strain: f64,
    /// Mean strain rate `(v_r/L) eps` (1/s).
    pub strain_rate_per_s: f64,
    /// Contact length `L` (m) (the minimum contact length without contact).
    pub contact_length_m: f64,
    /// Bite angle (rad).
    pub bite_angle_rad: f64,
    /// Neutral angle (rad from the exit).
    pub neutral_angle_rad: f64,
    /// Entry relative density.
    pub entry_density: f64,
    /// Exit relative density at the gap.
    pub exit_density: f64,
    /// Shima-Oyane factor at the mean density.
    pub shima_oyane_factor: f64,
    /// Pass-mean dense flow stress `k_fm` (Pa).
    pub flow_stress_pa: f64,
    /// Porous yield stress `Y_p` (Pa).
    pub porous_yield_pa: f64,
    /// Roll force (N).
    pub force_n: f64,
    /// Mean roll pressure `F/(w L)` (Pa).
    pub mean_pressure_pa: f64,
    /// Peak (neutral-point) pressure (Pa).
    pub peak_pressure_pa: f64,
    /// Torque per roll `F L / 2` (N m).
    pub torque_n_m: f64,
    /// Power of the roll pair `F L omega` (W).
    pub roll_power_w: f64,
    /// Plastic power `Y_p eps_dot V_g` (W).
    pub plastic_power_w: f64,
    /// Gap volume `V_g` (m^3).
    pub volume_m3: f64,
    /// Mass in the gap `m_g` (kg).
    pub mass_kg: f64,
    /// Roll surface speed `v_r = omega R` (m/s).
    pub roll_speed_m_per_s: f64,
    /// Strip entry speed `v_in` (m/s).
    pub entry_speed_m_per_s: f64,
    /// Strip exit speed `v_f = v_r` (m/s).
    pub exit_speed_m_per_s: f64,
}

/// The validated gap model.
#[derive(Debug, Clone)]
pub struct GapModel {
    /// Flow-stress law.
    pub flow: FlowStress,
    /// Porous constants.
    pub porous: Porous,
    radius: f64,
    width: f64,
    rho_s: f64,
    panels: usize,
    l_min: f64,
}

impl GapModel {
    /// From validated parameters.
    pub fn new(p: &DynamicLineParams) -> Self {
        GapModel {
            flow: FlowStress::new(&p.flow),
            porous: Porous::new(&p.porous),
            radius: p.rolls.radius_m,
            width: p.strip.width_m,
            rho_s: p.strip.solid_density_kg_per_m3,
            panels: p.numerics.friction_hill_panels,
            l_min: p.thermal.min_contact_length_m,
        }
    }

    /// Roll radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Solves the gap. Errors: a closed gap (`h_f <= 0`), a refused bite, a slipping roll.
    pub fn solve(&self, h_in: f64, h_f: f64, rho_in: f64, t_k: f64, omega: f64, mu: f64) -> Result<GapState> {
        if !(h_f > 0.0) {
            return Err(PlantError::GapClosed {
                exit_thickness: h_f,
                entry_thickness: h_in,
                position: h_in - h_f,
            });
        }
        let w = self.width;
        let v_r = omega * self.radius;
        if h_f >= h_in {
            let l = self.l_min;
            return Ok(GapState {
                contact: false,
                entry_thickness_m: h_in,
                gap_m: h_f,
                contact_length_m: l,
                entry_density: rho_in,
                exit_density: rho_in,
                shima_oyane_factor: self.porous.shima_oyane_factor(rho_in),
                volume_m3: w * l * h_in,
                mass_kg: self.rho_s * rho_in * w * l * h_in,
                roll_speed_m_per_s: v_r,
                entry_speed_m_per_s: v_r,
                exit_speed_m_per_s: v_r,
                ..GapState::default()
            });
        }
        let dh = h_in - h_f;
        let strain = (dh / h_f).ln_1p();
        let l = (self.radius * dh).sqrt();
        let rate = v_r.abs() / l * strain;
        let rho_f = self.porous.exit_density(rho_in, strain);
        let rho_mean = 0.5 * (rho_in + rho_f);
        let f_so = self.porous.shima_oyane_factor(rho_mean);
        let k_fm = self.flow.pass_mean(t_k, rate, strain);
        let y_p = f_so * k_fm;
        let yp = 2.0 / 3f64.sqrt() * y_p;
        let hill = friction_hill(h_in, h_f, self.radius, mu, w, yp, self.panels)?;
        let force = hill.force;
        let lg = l.max(self.l_min);
        let volume = w * lg * 0.5 * (h_in + h_f);
        Ok(GapState {
            contact: true,
            entry_thickness_m: h_in,
            gap_m: h_f,
            draft_m: dh,
            strain,
            strain_rate_per_s: rate,
            contact_length_m: lg,
            bite_angle_rad: hill.bite_angle,
            neutral_angle_rad: hill.neutral_angle,
            entry_density: rho_in,
            exit_density: rho_f,
            shima_oyane_factor: f_so,
            flow_stress_pa: k_fm,
            porous_yield_pa: y_p,
            force_n: force,
            mean_pressure_pa: force / (w * l),
            peak_pressure_pa: hill.peak_pressure,
            torque_n_m: 0.5 * force * l,
            roll_power_w: force * l * omega.abs(),
            plastic_power_w: y_p * rate * volume,
            volume_m3: volume,
            mass_kg: self.rho_s * w * lg * 0.5 * (rho_in * h_in + rho_f * h_f),
            roll_speed_m_per_s: v_r,
            entry_speed_m_per_s: rho_f * h_f * v_r / (rho_in * h_in),
            exit_speed_m_per_s: v_r,
        })
    }
}

/// Stand and transmission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stand {
    /// Mechanical advantage `N_t`.
    pub ratio: f64,
    /// Stand stiffness `k_st` (N/m).
    pub stiffness: f64,
    /// Unloaded gap at `x_L = 0` (m).
    pub gap_reference: f64,
}

impl Stand {
    /// From validated parameters.
    pub fn new(p: &DynamicLineParams) -> Self {
        Stand {
            ratio: p.mechanics.transmission_ratio,
            stiffness: p.mechanics.stand_stiffness_n_per_m,
            gap_reference: p.gap_reference_m(),
        }
    }

    /// `h_f = h_ref - x_L/N_t + F/k_st` (m).
    pub fn gap(&self, x_l: f64, force: f64) -> f64 {
        self.gap_reference - x_l / self.ratio + force / self.stiffness
    }

    /// The load position that gives gap `h_f` under force `F` (m).
    pub fn position(&self, h_f: f64, force: f64) -> f64 {
        self.ratio * (self.gap_reference - h_f + force / self.stiffness)
    }
}

/// Actuator thrust constant `K_t / h` (N per A at the load, `h = lead/2 pi`).
pub fn thrust_constant(act: &Actuator) -> f64 {
    act.params().torque_constant_nm_per_a / act.params().h()
}

/// The actuator state at rest holding load force `f_load` (N, pushing back) at load position `x_l`, and its
/// voltage: `i = h f/K_t`, `V = R_a i`; screw and nut springs compressed by `f/K_s`, `f/K_m`.
pub fn holding_state(act: &Actuator, x_l: f64, f_load: f64) -> (Vec<f64>, f64) {
    let p = act.params();
    let h = p.h();
    let i = f_load / thrust_constant(act);
    let mut x = vec![0.0; act.n_states()];
    match act.kind() {
        ActuatorModelKind::Full => {
            let x_a = x_l + f_load / p.screw_stiffness_n_per_m;
            x[0] = i;
            x[2] = (x_a + f_load / p.motor_stiffness_n_per_m) / h;
            x[4] = x_a;
            x[6] = x_l;
        }
        ActuatorModelKind::Reduced => {
            x[0] = i;
            x[1] = (x_l + f_load / p.screw_stiffness_n_per_m) / h;
            x[3] = x_l;
        }
    }
    (x, p.resistance_ohm * i)
}

/// The force budget at the nominal operating point, with its figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceBudget {
    /// Nominal draft (m).
    pub nominal_draft_m: f64,
    /// Nominal roll force (N); NaN when the nominal point could not be solved.
    pub nominal_force_n: f64,
    /// Gap temperature at the nominal point (K).
    pub nominal_gap_temperature_k: f64,
    /// Transmission ratio `N_t`.
    pub transmission_ratio: f64,
    /// Force the actuator load must take, `F/N_t` (N).
    pub actuator_force_n: f64,
    /// Thrust constant `K_t/h` (N/A).
    pub thrust_constant_n_per_a: f64,
    /// Motor current to hold it at rest (A).
    pub required_current_a: f64,
    /// Motor voltage to hold it at rest, `R_a i` (V).
    pub required_voltage_v: f64,
    /// Usable current `min(motor_current_limit_a, V_max/R_a)` (A).
    pub current_limit_a: f64,
    /// Fraction of it the nominal force may use.
    pub budget_fraction: f64,
    /// Roll force held at the full current limit (N).
    pub available_roll_force_n: f64,
    /// Screw deflection under the actuator force, `F/(N_t K_s)` (m).
    pub screw_deflection_m: f64,
    /// Load position needed for the nominal gap (m).
    pub position_m: f64,
    /// Actuator stroke (m).
    pub stroke_m: f64,
    /// Whether the actuator can hold the nominal force with the head-room asked for.
    pub passed: bool,
    /// Why not (empty when it passes).
    pub reason: String,
}

impl ForceBudget {
    /// Evaluates the budget for a nominal force `force` (N) at gap temperature `t_g` (K) and load position
    /// `position` (m).
    pub fn evaluate(p: &DynamicLineParams, act: &Actuator, force: f64, t_g: f64, position: f64) -> Self {
        let a = &p.actuator;
        let kt_h = thrust_constant(act);
        let n_t = p.mechanics.transmission_ratio;
        let f_a = force / n_t;
        let i = f_a / kt_h;
        let limit = p
            .mechanics
            .motor_current_limit_a
            .min(a.voltage_limit_v / a.resistance_ohm);
        let frac = p.mechanics.force_budget_fraction;
        let mut reasons = Vec::new();
        if !force.is_finite() {
            reasons.push("the nominal operating point could not be solved".to_string());
        } else {
            if i > frac * limit {
                reasons.push(format!(
                    "holding {force:.4e} N needs {i:.4} A, more than {frac} x {limit:.4} A (the rolls can be held \
                     up to {:.4e} N at the full limit)",
                    limit * kt_h * n_t
                ));
            }
            if !(0.0..=a.stroke_m).contains(&position) {
                reasons.push(format!(
                    "the nominal gap needs the load at {position:.4e} m, outside the stroke 0..{} m",
                    a.stroke_m
                ));
            }
        }
        ForceBudget {
            nominal_draft_m: p.nominal.draft_m,
            nominal_force_n: force,
            nominal_gap_temperature_k: t_g,
            transmission_ratio: n_t,
            actuator_force_n: f_a,
            thrust_constant_n_per_a: kt_h,
            required_current_a: i,
            required_voltage_v: i * a.resistance_ohm,
            current_limit_a: limit,
            budget_fraction: frac,
            available_roll_force_n: limit * kt_h * n_t,
            screw_deflection_m: f_a / a.screw_stiffness_n_per_m,
            position_m: position,
            stroke_m: a.stroke_m,
            passed: reasons.is_empty(),
            reason: reasons.join("; "),
        }
    }

    /// `Ok` when the budget passes, else [`PlantError::ForceBudgetExceeded`] with the figures.
    pub fn require(&self) -> Result<()> {
        if self.passed {
            return Ok(());
        }
        Err(PlantError::ForceBudgetExceeded {
            roll_force_n: self.nominal_force_n,
            actuator_force_n: self.actuator_force_n,
            required_current_a: self.required_current_a,
            current_limit_a: self.current_limit_a,
            available_roll_force_n: self.available_roll_force_n,
        })
    }
}
