//! Parameters of the dynamic line: one TOML file, units in the key names, every key optional.
//!
//! Sections (defaults and sources are in `docs/model.md`, "The dynamic line"; tags as in the design
//! specification: `[T]` thesis, `[S#]` source, `[D]` derived, `[A]` assumption):
//!
//! ```toml
//! [strip]      # width_m, entry_thickness_m, entry_density, solid_density_kg_per_m3, entry_temperature_k, solidus_k
//! [rolls]      # radius_m, friction, speed_time_constant_s, heat_capacity_j_per_k, cooling_conductance_w_per_k,
//!              # cooling_temperature_k, contact_conductance_w_per_m2_k, electrical_conductivity_s_per_m
//! [actuator]   # the thesis actuator (table 3.2), the same keys as the static line's [actuator]
//! [mechanics]  # transmission_ratio, stand_stiffness_n_per_m, gap_offset_m, motor_current_limit_a,
//!              # force_budget_fraction, contact_smoothing_m
//! [flow]       # law = "hensel_spittel" | "zener_hollomon" | "thesis", and each law's constants
//! [porous]     # shima_oyane_alpha, shima_oyane_gamma, shima_oyane_m, poisson_exponent, max_density,
//!              # densification_substeps
//! [electrical] # path = "heated_length" | "through_gap", input = "power" | "current", heated_length_m,
//!              # resistivity = "aisi304" | "copper" | "constant", percolation_*, contact_*, supply limits
//! [thermal]    # radiation, convection, roll_contact, constant_properties, heat_capacity_j_per_kg_k,
//!              # emissivity, convection_w_per_m2_k, ambient_temperature_k, deformation_heat_efficiency,
//!              # min_contact_length_m, heated_cells, linear_cells
//! [sensor]     # density_distance_m, linear_delay_cells
//! [numerics]   # fast_step_s, gap_update_s, thermal_step_s, friction_hill_panels
//! [inputs]     # roll_speed_unit = "rpm" | "rad_per_s"
//! [nominal]    # draft_m, roll_speed_rpm, heating (W or A, per electrical.input): the force budget's point
//! ```
//!
//! Parsing rejects unknown keys and wrong types ([`PlantError::Parse`]); [`DynamicLineParams::validate`] rejects
//! values outside their range with [`PlantError::InvalidParam`] naming `section.key`.

use serde::{Deserialize, Serialize};

use crate::error::{PlantError, Result};
use crate::params::{finite, non_negative, positive, ActuatorModelKind, ActuatorParams};

/// The strip (powder compact) entering the line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StripParams {
    /// Strip width `w` (m). Default 0.08 m (chosen so that the thesis actuator can hold the force, see
    /// [`crate::dynamic::ForceBudget`]); thesis table 3.1: 0.1535 m mean width.
    pub width_m: f64,
    /// Entry thickness `h_in` (m). Default 0.02 m; table 3.1: 0.05 m.
    pub entry_thickness_m: f64,
    /// Entry relative density `rho_in` in (0, 1]. Default 0.6 [A].
    pub entry_density: f64,
    /// Density of the fully dense material `rho_s` (kg/m^3). Default 7900 (steel) [A].
    pub solid_density_kg_per_m3: f64,
    /// Entry temperature `T_in` (K). Default 300 [A].
    pub entry_temperature_k: f64,
    /// Solidus temperature (K): a state above it stops the run. Default 1673 K (AISI 304, about 1400 C) [A].
    pub solidus_k: f64,
}

impl Default for StripParams {
    fn default() -> Self {
        StripParams {
            width_m: 0.08,
            entry_thickness_m: 0.02,
            entry_density: 0.6,
            solid_density_kg_per_m3: 7900.0,
            entry_temperature_k: 300.0,
            solidus_k: 1673.0,
        }
    }
}

/// The rolls: geometry, drive, friction, their lumped thermal model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RollsParams {
    /// Roll radius `R` (m). Table 3.1: 0.1778 m [T].
    pub radius_m: f64,
    /// Coulomb friction `mu`. Table 3.1: 0.3 [T].
    pub friction: f64,
    /// Roll-drive time constant `tau_omega` (s) of `tau omega_r' = omega_ref - omega_r`. Default 0.5 s [A].
    pub speed_time_constant_s: f64,
    /// Lumped heat capacity of the roll pair's surface layer `C_r` (J/K). Default 5.7e4 [A].
    pub heat_capacity_j_per_k: f64,
    /// Roll cooling conductance `h_rc A_rc` (W/K). Default 50 W/K [A].
    pub cooling_conductance_w_per_k: f64,
    /// Roll cooling temperature `T_cool` (K). Default 300 [A].
    pub cooling_temperature_k: f64,
    /// Strip-roll heat transfer coefficient `h_c` (W/m^2/K), per roll. Default 4000 (range 2000-6000) [S10].
    pub contact_conductance_w_per_m2_k: f64,
    /// Electrical conductivity of the roll surface (S/m), for the through-gap contact law. Default 1.4e6
    /// (steel) [A].
    pub electrical_conductivity_s_per_m: f64,
}

impl Default for RollsParams {
    fn default() -> Self {
        RollsParams {
            radius_m: 0.1778,
            friction: 0.3,
            speed_time_constant_s: 0.5,
            heat_capacity_j_per_k: 5.7e4,
            cooling_conductance_w_per_k: 50.0,
            cooling_temperature_k: 300.0,
            contact_conductance_w_per_m2_k: 4000.0,
            electrical_conductivity_s_per_m: 1.4e6,
        }
    }
}

/// Stand and transmission between the actuator and the top roll.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MechanicsParams {
    /// Mechanical advantage `N_t` between the actuator load and the top roll: roll travel `x_L / N_t`, force
    /// on the actuator load `F / N_t`. Default 50 [A] (thesis: 1).
    pub transmission_ratio: f64,
    /// Stand (mill) stiffness `k_st` (N/m): the gap opens by `F / k_st` (gaugemeter equation). Default 2e9 [A].
    pub stand_stiffness_n_per_m: f64,
    /// Unloaded gap at `x_L = 0` minus the nominal entry thickness (m): `h_f = h_in,nom + offset - x_L/N_t +
    /// F/k_st`. Default 0.
    pub gap_offset_m: f64,
    /// Usable motor current (A) for the force budget and the current warning. Default 4.5 A (the stall
    /// current of the thesis' 10 V supply, `10/2.2 = 4.55 A`) [A].
    pub motor_current_limit_a: f64,
    /// Fraction of the current limit the nominal force may use (head-room for control). Default 0.8 [A].
    pub force_budget_fraction: f64,
    /// Contact onset (m): the fast group's force slope at first contact is the secant over this draft.
    /// Default 5e-5 (0.05 mm) [A].
    pub contact_smoothing_m: f64,
    /// Actuator model: `full` (7 states, default) or `reduced` (5 states), as in the static line.
    pub actuator_model: ActuatorModelKind,
}

impl Default for MechanicsParams {
    fn default() -> Self {
        MechanicsParams {
            transmission_ratio: 50.0,
            stand_stiffness_n_per_m: 2e9,
            gap_offset_m: 0.0,
            motor_current_limit_a: 4.5,
            force_budget_fraction: 0.8,
            contact_smoothing_m: 5e-5,
            actuator_model: ActuatorModelKind::Full,
        }
    }
}

/// Which dense flow-stress law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FlowLawKind {
    /// Hensel-Spittel ("Freiberg") law, C45 by default [S1].
    #[default]
    HenselSpittel,
    /// Sellars-Tegart / Zener-Hollomon law `sigma = asinh((Z/A)^(1/n))/alpha` [S2].
    ZenerHollomon,
    /// The thesis' power law `k eps^n`, temperature and rate independent [T].
    Thesis,
}

/// Flow-stress constants of every law (only the selected one is used).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlowParams {
    /// The law.
    pub law: FlowLawKind,
    /// Hensel-Spittel `A` (Pa). C45: 3268.49 MPa [S1].
    pub hs_a_pa: f64,
    /// Hensel-Spittel `m1` (1/C). C45: -2.67855e-3.
    pub hs_m1: f64,
    /// `m2`. C45: 0.34446.
    pub hs_m2: f64,
    /// `m3`. C45: 0.
    pub hs_m3: f64,
    /// `m4`. C45: 5.51814e-4.
    pub hs_m4: f64,
    /// `m5` (1/C). C45: -1.32042e-3.
    pub hs_m5: f64,
    /// `m6`. C45: 0.
    pub hs_m6: f64,
    /// `m7`. C45: 0.0166334.
    pub hs_m7: f64,
    /// `m8` (1/C). C45: 1.49907e-4.
    pub hs_m8: f64,
    /// `m9`. C45: 0.
    pub hs_m9: f64,
    /// Base strain added to the strain (PyRolL: 0.1) [S1].
    pub hs_base_strain: f64,
    /// Base strain rate added to the strain rate (1/s; PyRolL: 0.1) [S1].
    pub hs_base_strain_rate_per_s: f64,
    /// Zener-Hollomon `alpha` (1/Pa). Medium-C steel at eps = 0.2: 0.0201 1/MPa [S2, D].
    pub zh_alpha_per_pa: f64,
    /// Zener-Hollomon exponent `n`. 4.32 [S2, D].
    pub zh_n: f64,
    /// Activation energy `Q` (J/mol). 413 kJ/mol [S2, D].
    pub zh_activation_j_per_mol: f64,
    /// `ln A` (A in 1/s). 31.34 [S2, D].
    pub zh_ln_a: f64,
    /// Lowest strain rate the rate laws see (1/s), so a stopped roll keeps a finite flow stress. Default 1e-4 [A].
    pub min_strain_rate_per_s: f64,
    /// Thesis law strength coefficient `k` (Pa). 500e6 [T].
    pub thesis_strength_coefficient_pa: f64,
    /// Thesis law hardening exponent `n`. 0.25 [T].
    pub thesis_hardening_exponent: f64,
}

impl Default for FlowParams {
    fn default() -> Self {
        FlowParams {
            law: FlowLawKind::HenselSpittel,
            hs_a_pa: 3268.49e6,
            hs_m1: -2.67855e-3,
            hs_m2: 0.34446,
            hs_m3: 0.0,
            hs_m4: 5.51814e-4,
            hs_m5: -1.32042e-3,
            hs_m6: 0.0,
            hs_m7: 0.0166334,
            hs_m8: 1.49907e-4,
            hs_m9: 0.0,
            hs_base_strain: 0.1,
            hs_base_strain_rate_per_s: 0.1,
            zh_alpha_per_pa: 0.0201e-6,
            zh_n: 4.32,
            zh_activation_j_per_mol: 413e3,
            zh_ln_a: 31.34,
            min_strain_rate_per_s: 1e-4,
            thesis_strength_coefficient_pa: 500e6,
            thesis_hardening_exponent: 0.25,
        }
    }
}

/// Porous plasticity and densification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PorousParams {
    /// Shima-Oyane `alpha`. 6.2 (copper aggregate) [S6].
    pub shima_oyane_alpha: f64,
    /// Shima-Oyane `gamma`. 1.03 [S6].
    pub shima_oyane_gamma: f64,
    /// Shima-Oyane density exponent `m`. 5 [S6].
    pub shima_oyane_m: f64,
    /// Plastic Poisson ratio exponent `a` of `nu = 0.5 rho^a`. 1.92 [S8].
    pub poisson_exponent: f64,
    /// Largest exit density of one pass. 0.99 [A].
    pub max_density: f64,
    /// RK4 sub-steps of `d rho / d eps` over the pass. 4 [A].
    pub densification_substeps: usize,
}

impl Default for PorousParams {
    fn default() -> Self {
        PorousParams {
            shima_oyane_alpha: 6.2,
            shima_oyane_gamma: 1.03,
            shima_oyane_m: 5.0,
            poisson_exponent: 1.92,
            max_density: 0.99,
            densification_substeps: 4,
        }
    }
}

/// Where the heating current flows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CurrentPath {
    /// Path A: along the heated length before the gap (entry contact to the rolls).
    #[default]
    HeatedLength,
    /// Path B: roll to roll through the strip in the gap (bulk plus two contact resistances).
    ThroughGap,
}

/// Which heating input the plant takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HeatingInput {
    /// Electrical power `P_h` (W); the current follows `I = sqrt(P/R)` (self-limiting).
    #[default]
    Power,
    /// Current `I_h` (A); the power is `I^2 R` (positive feedback through `r_e(T)`).
    Current,
}

/// Bulk resistivity law of the dense material.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ResistivityLaw {
    /// AISI 304 cubic fit, calibrated 297-1029 K [S11].
    #[default]
    Aisi304,
    /// Copper: 1/56 uOhm m at 20 C, +0.393 %/K [S20].
    Copper,
    /// A constant, `electrical.constant_resistivity_ohm_m`.
    Constant,
}

/// Joule heating.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ElectricalParams {
    /// Current path (default: heated length).
    pub path: CurrentPath,
    /// Input quantity (default: power).
    pub input: HeatingInput,
    /// Heated length `L_h` before the gap (m). Default 1.86 m (600 K/min at 1 rpm) [D].
    pub heated_length_m: f64,
    /// Bulk resistivity law.
    pub resistivity: ResistivityLaw,
    /// Resistivity for `resistivity = "constant"` (Ohm m). Default 1e-6.
    pub constant_resistivity_ohm_m: f64,
    /// Percolation exponent `t` of `s = ((rho - rho_c)/(1 - rho_c))^t`. 1.7 [S18].
    pub percolation_exponent: f64,
    /// Percolation threshold `rho_c`. 0.32 [S18, A].
    pub percolation_threshold: f64,
    /// Electrical contact coefficient `alpha_E` (1/m). 64 [S12].
    pub contact_alpha_per_m: f64,
    /// Electrical contact exponent `beta_E`. 0.35 [S12].
    pub contact_beta: f64,
    /// Contact hardness `H` (Pa). 1.92e9 [S11].
    pub contact_hardness_pa: f64,
    /// Fraction of the contact Joule heat going to the strip. 0.5 [S11].
    pub contact_heat_split: f64,
    /// Supply voltage limit (V). Default 60 V [A].
    pub supply_voltage_limit_v: f64,
    /// Supply current limit (A). Default 30 kA [A].
    pub supply_current_limit_a: f64,
}

impl Default for ElectricalParams {
    fn default() -> Self {
        ElectricalParams {
            path: CurrentPath::HeatedLength,
            input: HeatingInput::Power,
            heated_length_m: 1.86,
            resistivity: ResistivityLaw::Aisi304,
            constant_resistivity_ohm_m: 1e-6,
            percolation_exponent: 1.7,
            percolation_threshold: 0.32,
            contact_alpha_per_m: 64.0,
            contact_beta: 0.35,
            contact_hardness_pa: 1.92e9,
            contact_heat_split: 0.5,
            supply_voltage_limit_v: 60.0,
            supply_current_limit_a: 30e3,
        }
    }
}

/// Heat transfer and properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ThermalParams {
    /// Radiation from the strip surface. Default true.
    pub radiation: bool,
    /// Free convection from the strip surface. Default true.
    pub convection: bool,
    /// Heat conduction from the strip in the gap into the rolls. Default true.
    pub roll_contact: bool,
    /// Freeze the properties: `c_p = heat_capacity_j_per_kg_k`, resistivity at `entry_temperature_k`.
    /// Default false (AISI 304 polynomials).
    pub constant_properties: bool,
    /// Specific heat for constant properties (J/kg/K). Default 500.
    pub heat_capacity_j_per_kg_k: f64,
    /// Emissivity `eps_r`. 0.8 [S10].
    pub emissivity: f64,
    /// Convection coefficient `h_cv` (W/m^2/K). 15 [S10].
    pub convection_w_per_m2_k: f64,
    /// Ambient temperature `T_inf` (K). 300 [A].
    pub ambient_temperature_k: f64,
    /// Fraction of the plastic work that heats the strip `eta`. 0.95 [S10].
    pub deformation_heat_efficiency: f64,
    /// Contact length used for the gap volume out of contact (m). 1e-3 [A].
    pub min_contact_length_m: f64,
    /// Resolution of the simulated heated line: the shortest material cell is `heated_length / heated_cells`.
    /// Default 2000.
    pub heated_cells: usize,
    /// Upwind cells of the heated line in the linear model. 20 [A].
    pub linear_cells: usize,
}

impl Default for ThermalParams {
    fn default() -> Self {
        ThermalParams {
            radiation: true,
            convection: true,
            roll_contact: true,
            constant_properties: false,
            heat_capacity_j_per_kg_k: 500.0,
            emissivity: 0.8,
            convection_w_per_m2_k: 15.0,
            ambient_temperature_k: 300.0,
            deformation_heat_efficiency: 0.95,
            min_contact_length_m: 1e-3,
            heated_cells: 2000,
            linear_cells: 20,
        }
    }
}

/// The exit density sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorParams {
    /// Distance from the gap to the density sensor `L_s` (m). 0.5 [A].
    pub density_distance_m: f64,
    /// Upwind cells of that transport in the linear model. 10 [A].
    pub linear_delay_cells: usize,
}

impl Default for SensorParams {
    fn default() -> Self {
        SensorParams {
            density_distance_m: 0.5,
            linear_delay_cells: 10,
        }
    }
}

/// Multirate integration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NumericsParams {
    /// Longest fast-group step (actuator, load, gap): exact zoh of the actuator with the roll force held (s).
    /// The step used is the shorter of this and `0.1 / omega_c`, `omega_c = sqrt(k_strip / (N_t^2 M_L))` the
    /// load's frequency on the strip's tangent stiffness, so the held force stays accurate for stiff strips
    /// (thesis, `N_t = 1`: well below 1 ms). Default 5e-3.
    pub fast_step_s: f64,
    /// Interval of the full gap algebra (flow stress, densification, friction hill and its slope) (s). 0.1
    /// (the fast group uses the tangent force law in between).
    pub gap_update_s: f64,
    /// Slow group step (heated line, gap and roll temperatures, density transport) (s). 0.1.
    pub thermal_step_s: f64,
    /// Simpson panels per branch of the friction hill. 8 (within 1e-6 of 64 panels, test `dynamic_mechanics`).
    pub friction_hill_panels: usize,
}

impl Default for NumericsParams {
    fn default() -> Self {
        NumericsParams {
            fast_step_s: 5e-3,
            gap_update_s: 0.1,
            thermal_step_s: 0.1,
            friction_hill_panels: 8,
        }
    }
}

/// Unit of the roll speed input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SpeedUnit {
    /// Revolutions per minute.
    #[default]
    Rpm,
    /// Radians per second.
    RadPerS,
}

/// Input conventions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct InputsParams {
    /// Unit of the roll speed reference.
    pub roll_speed_unit: SpeedUnit,
}

/// The nominal operating point (force budget, default steady state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NominalParams {
    /// Nominal draft `h_in - h_f` (m). Default 1.5 mm.
    pub draft_m: f64,
    /// Nominal roll speed (rpm). Default 1 rpm [T].
    pub roll_speed_rpm: f64,
    /// Nominal heating (W for power input, A for current input). Default 9.5e4 W (gap near 1200 K) [D].
    pub heating: f64,
}

impl Default for NominalParams {
    fn default() -> Self {
        NominalParams {
            draft_m: 1.5e-3,
            roll_speed_rpm: 1.0,
            heating: 0.95e5,
        }
    }
}

/// Every parameter of the dynamic line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct DynamicLineParams {
    /// `[strip]`.
    pub strip: StripParams,
    /// `[rolls]`.
    pub rolls: RollsParams,
    /// `[actuator]` (thesis table 3.2).
    pub actuator: ActuatorParams,
    /// `[mechanics]`.
    pub mechanics: MechanicsParams,
    /// `[flow]`.
    pub flow: FlowParams,
    /// `[porous]`.
    pub porous: PorousParams,
    /// `[electrical]`.
    pub electrical: ElectricalParams,
    /// `[thermal]`.
    pub thermal: ThermalParams,
    /// `[sensor]`.
    pub sensor: SensorParams,
    /// `[numerics]`.
    pub numerics: NumericsParams,
    /// `[inputs]`.
    pub inputs: InputsParams,
    /// `[nominal]`.
    pub nominal: NominalParams,
}

fn in_open_unit(field: &str, v: f64) -> Result<()> {
    finite(field, v)?;
    if v > 0.0 && v <= 1.0 {
        Ok(())
    } else {
        Err(PlantError::param(field, v, "must lie in (0, 1]"))
    }
}

fn at_least(field: &str, v: usize, min: usize) -> Result<()> {
    if v >= min {
        Ok(())
    } else {
        Err(PlantError::param(field, v, format!("must be at least {min}")))
    }
}

impl DynamicLineParams {
    /// The thesis' configuration on the dynamic line: table 3.1 strip (0.05 m thick, mean width 0.1535 m,
    /// dense), table 3.2 actuator with no transmission (`N_t = 1`), the thesis' flow law, no heating.
    /// Its force budget fails (the point of the two-way coupling, `model-notes.md`).
    pub fn thesis() -> Self {
        let mut p = DynamicLineParams::default();
        p.strip.width_m = 0.5 * (0.127 + 0.18);
        p.strip.entry_thickness_m = 0.05;
        p.strip.entry_density = 1.0;
        p.mechanics.transmission_ratio = 1.0;
        p.flow.law = FlowLawKind::Thesis;
        p.nominal.heating = 0.0;
        p.nominal.draft_m = 1e-3;
        p
    }

    /// Parses TOML (unknown keys and wrong types are [`PlantError::Parse`]) and validates.
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let p: DynamicLineParams = toml::from_str(s).map_err(|e| PlantError::Parse(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// Reads, parses and validates a parameter file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let s = std::fs::read_to_string(path)
            .map_err(|e| PlantError::Parse(format!("cannot read {}: {e}", path.display())))?;
        Self::from_toml_str(&s).map_err(|e| match e {
            PlantError::Parse(m) => PlantError::Parse(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// The parameters as TOML (round-trips through [`DynamicLineParams::from_toml_str`]).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value once; the error names `section.key` and the value.
    pub fn validate(&self) -> Result<()> {
        let s = &self.strip;
        positive("strip.width_m", s.width_m)?;
        positive("strip.entry_thickness_m", s.entry_thickness_m)?;
        in_open_unit("strip.entry_density", s.entry_density)?;
        positive("strip.solid_density_kg_per_m3", s.solid_density_kg_per_m3)?;
        positive("strip.entry_temperature_k", s.entry_temperature_k)?;
        positive("strip.solidus_k", s.solidus_k)?;
        if s.entry_temperature_k >= s.solidus_k {
            return Err(PlantError::param(
                "strip.entry_temperature_k",
                s.entry_temperature_k,
                format!("must be below the solidus strip.solidus_k = {}", s.solidus_k),
            ));
        }
        let r = &self.rolls;
        positive("rolls.radius_m", r.radius_m)?;
        positive("rolls.friction", r.friction)?;
        positive("rolls.speed_time_constant_s", r.speed_time_constant_s)?;
        positive("rolls.heat_capacity_j_per_k", r.heat_capacity_j_per_k)?;
        non_negative("rolls.cooling_conductance_w_per_k", r.cooling_conductance_w_per_k)?;
        positive("rolls.cooling_temperature_k", r.cooling_temperature_k)?;
        non_negative("rolls.contact_conductance_w_per_m2_k", r.contact_conductance_w_per_m2_k)?;
        positive(
            "rolls.electrical_conductivity_s_per_m",
            r.electrical_conductivity_s_per_m,
        )?;
        self.actuator.validate()?;
        let m = &self.mechanics;
        positive("mechanics.transmission_ratio", m.transmission_ratio)?;
        positive("mechanics.stand_stiffness_n_per_m", m.stand_stiffness_n_per_m)?;
        finite("mechanics.gap_offset_m", m.gap_offset_m)?;
        if s.entry_thickness_m + m.gap_offset_m <= 0.0 {
            return Err(PlantError::param(
                "mechanics.gap_offset_m",
                m.gap_offset_m,
                "the unloaded gap at x_L = 0 (entry thickness + offset) must be positive",
            ));
        }
        positive("mechanics.motor_current_limit_a", m.motor_current_limit_a)?;
        in_open_unit("mechanics.force_budget_fraction", m.force_budget_fraction)?;
        positive("mechanics.contact_smoothing_m", m.contact_smoothing_m)?;
        let f = &self.flow;
        for (k, v) in [
            ("flow.hs_m1", f.hs_m1),
            ("flow.hs_m2", f.hs_m2),
            ("flow.hs_m3", f.hs_m3),
            ("flow.hs_m4", f.hs_m4),
            ("flow.hs_m5", f.hs_m5),
            ("flow.hs_m6", f.hs_m6),
            ("flow.hs_m7", f.hs_m7),
            ("flow.hs_m8", f.hs_m8),
            ("flow.hs_m9", f.hs_m9),
            ("flow.zh_ln_a", f.zh_ln_a),
        ] {
            finite(k, v)?;
        }
        positive("flow.hs_a_pa", f.hs_a_pa)?;
        non_negative("flow.hs_base_strain", f.hs_base_strain)?;
        non_negative("flow.hs_base_strain_rate_per_s", f.hs_base_strain_rate_per_s)?;
        if f.law == FlowLawKind::HenselSpittel && f.hs_base_strain == 0.0 && f.hs_m4 != 0.0 {
            return Err(PlantError::param(
                "flow.hs_base_strain",
                f.hs_base_strain,
                "must be positive when flow.hs_m4 != 0 (exp(m4/eps) at eps = 0)",
            ));
        }
        positive("flow.zh_alpha_per_pa", f.zh_alpha_per_pa)?;
        positive("flow.zh_n", f.zh_n)?;
        positive("flow.zh_activation_j_per_mol", f.zh_activation_j_per_mol)?;
        positive("flow.min_strain_rate_per_s", f.min_strain_rate_per_s)?;
        positive("flow.thesis_strength_coefficient_pa", f.thesis_strength_coefficient_pa)?;
        non_negative("flow.thesis_hardening_exponent", f.thesis_hardening_exponent)?;
        let p = &self.porous;
        non_negative("porous.shima_oyane_alpha", p.shima_oyane_alpha)?;
        non_negative("porous.shima_oyane_gamma", p.shima_oyane_gamma)?;
        non_negative("porous.shima_oyane_m", p.shima_oyane_m)?;
        non_negative("porous.poisson_exponent", p.poisson_exponent)?;
        in_open_unit("porous.max_density", p.max_density)?;
        at_least("porous.densification_substeps", p.densification_substeps, 1)?;
        let e = &self.electrical;
        positive("electrical.heated_length_m", e.heated_length_m)?;
        positive("electrical.constant_resistivity_ohm_m", e.constant_resistivity_ohm_m)?;
        positive("electrical.percolation_exponent", e.percolation_exponent)?;
        finite("electrical.percolation_threshold", e.percolation_threshold)?;
        if !(0.0..1.0).contains(&e.percolation_threshold) {
            return Err(PlantError::param(
                "electrical.percolation_threshold",
                e.percolation_threshold,
                "must lie in [0, 1)",
            ));
        }
        if s.entry_density <= e.percolation_threshold {
            return Err(PlantError::param(
                "strip.entry_density",
                s.entry_density,
                format!(
                    "must exceed the percolation threshold electrical.percolation_threshold = {} (the compact \
                     would not conduct)",
                    e.percolation_threshold
                ),
            ));
        }
        positive("electrical.contact_alpha_per_m", e.contact_alpha_per_m)?;
        non_negative("electrical.contact_beta", e.contact_beta)?;
        positive("electrical.contact_hardness_pa", e.contact_hardness_pa)?;
        finite("electrical.contact_heat_split", e.contact_heat_split)?;
        if !(0.0..=1.0).contains(&e.contact_heat_split) {
            return Err(PlantError::param(
                "electrical.contact_heat_split",
                e.contact_heat_split,
                "must lie in [0, 1]",
            ));
        }
        positive("electrical.supply_voltage_limit_v", e.supply_voltage_limit_v)?;
        positive("electrical.supply_current_limit_a", e.supply_current_limit_a)?;
        let t = &self.thermal;
        positive("thermal.heat_capacity_j_per_kg_k", t.heat_capacity_j_per_kg_k)?;
        finite("thermal.emissivity", t.emissivity)?;
        if !(0.0..=1.0).contains(&t.emissivity) {
            return Err(PlantError::param(
                "thermal.emissivity",
                t.emissivity,
                "must lie in [0, 1]",
            ));
        }
        non_negative("thermal.convection_w_per_m2_k", t.convection_w_per_m2_k)?;
        positive("thermal.ambient_temperature_k", t.ambient_temperature_k)?;
        finite("thermal.deformation_heat_efficiency", t.deformation_heat_efficiency)?;
        if !(0.0..=1.0).contains(&t.deformation_heat_efficiency) {
            return Err(PlantError::param(
                "thermal.deformation_heat_efficiency",
                t.deformation_heat_efficiency,
                "must lie in [0, 1]",
            ));
        }
        positive("thermal.min_contact_length_m", t.min_contact_length_m)?;
        at_least("thermal.heated_cells", t.heated_cells, 4)?;
        if t.heated_cells > 100_000 {
            return Err(PlantError::param(
                "thermal.heated_cells",
                t.heated_cells,
                "must be at most 100000",
            ));
        }
        at_least("thermal.linear_cells", t.linear_cells, 1)?;
        positive("sensor.density_distance_m", self.sensor.density_distance_m)?;
        at_least("sensor.linear_delay_cells", self.sensor.linear_delay_cells, 1)?;
        let n = &self.numerics;
        positive("numerics.fast_step_s", n.fast_step_s)?;
        positive("numerics.gap_update_s", n.gap_update_s)?;
        positive("numerics.thermal_step_s", n.thermal_step_s)?;
        if n.gap_update_s < n.fast_step_s {
            return Err(PlantError::param(
                "numerics.gap_update_s",
                n.gap_update_s,
                format!("must not be shorter than numerics.fast_step_s = {}", n.fast_step_s),
            ));
        }
        if n.thermal_step_s < n.gap_update_s {
            return Err(PlantError::param(
                "numerics.thermal_step_s",
                n.thermal_step_s,
                format!("must not be shorter than numerics.gap_update_s = {}", n.gap_update_s),
            ));
        }
        at_least("numerics.friction_hill_panels", n.friction_hill_panels, 2)?;
        let nom = &self.nominal;
        positive("nominal.draft_m", nom.draft_m)?;
        if nom.draft_m >= s.entry_thickness_m {
            return Err(PlantError::param(
                "nominal.draft_m",
                nom.draft_m,
                format!(
                    "must be below the entry thickness strip.entry_thickness_m = {}",
                    s.entry_thickness_m
                ),
            ));
        }
        positive("nominal.roll_speed_rpm", nom.roll_speed_rpm).map_err(|_| {
            PlantError::param(
                "nominal.roll_speed_rpm",
                nom.roll_speed_rpm,
                "must be positive: a speed of zero stops the strip",
            )
        })?;
        non_negative("nominal.heating", nom.heating)?;
        Ok(())
    }

    /// The roll speed input in rad/s for a value in the configured unit.
    pub fn speed_input_to_rad_per_s(&self, value: f64) -> f64 {
        match self.inputs.roll_speed_unit {
            SpeedUnit::Rpm => value * std::f64::consts::PI / 30.0,
            SpeedUnit::RadPerS => value,
        }
    }

    /// A roll speed in rad/s expressed in the configured input unit.
    pub fn speed_rad_per_s_to_input(&self, omega: f64) -> f64 {
        match self.inputs.roll_speed_unit {
            SpeedUnit::Rpm => omega * 30.0 / std::f64::consts::PI,
            SpeedUnit::RadPerS => omega,
        }
    }

    /// Unloaded gap at `x_L = 0` (m): nominal entry thickness plus `mechanics.gap_offset_m`.
    pub fn gap_reference_m(&self) -> f64 {
        self.strip.entry_thickness_m + self.mechanics.gap_offset_m
    }
}
