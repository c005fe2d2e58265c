//! Parameters of the plant models, as TOML with the units in the key names.
//!
//! A parameter file has up to three sections, every key optional (defaults from thesis tables 3.1 and 3.2):
//!
//! ```toml
//! [rolling]                       # table 3.1
//! entry_thickness_m = 0.05        # h_e (script B.1 uses 0.5)
//! roll_radius_m = 0.1778          # R (7 in; the table says "radius", the text "diameter")
//! friction = 0.3                  # mu = eta, Coulomb friction coefficient
//! width_initial_m = 0.127         # w_0
//! width_final_m = 0.18            # w_f; the model uses w = (w_0 + w_f) / 2
//! roll_speed_rpm = 1.0            # N; omega = 2 pi N / 60 rad/s
//! hardening_exponent = 0.25       # n
//! strength_coefficient_pa = 500e6 # k (Pa; the table's kg/m^2 is a typo)
//! quadrature_panels = 64          # Simpson panels per branch of the friction hill
//!
//! [actuator]                      # table 3.2 / script B.1
//! inductance_h = 6.4e-3
//! resistance_ohm = 2.2
//! viscous_friction_nm_s_per_rad = 8e-5
//! inertia_kg_m2 = 5.3e-5
//! back_emf_v_s_per_rad = 0.121
//! torque_constant_nm_per_a = 0.121
//! screw_lead_m = 2.4e-3
//! load_mass_kg = 2000.0
//! screw_damping_n_s_per_m = 1.2e3
//! screw_stiffness_n_per_m = 1.8e5
//! motor_stiffness_n_per_m = 1e7
//! screw_mass_kg = 2.0
//! voltage_limit_v = 10.0          # supply limit +-10 V
//! stroke_m = 0.1524               # 6 in end stops at 0 and stroke_m
//! max_substep_s = 0.005           # longest exact (zoh) sub-interval between end-stop checks
//!
//! [line]
//! output = "mean_pressure"        # mean_pressure | peak_pressure | roll_force | torque | power | position
//! output_gain = 1e-6              # multiplies the SI output (Pa -> MPa by default)
//! coupling = "one_way"            # one_way (thesis) | two_way (roll force loads the actuator)
//! actuator_model = "full"         # full (7 states) | reduced (5 states)
//! initial_position_m = 0.0
//! coupling_substep_s = 1e-4       # two-way only: the roll force is held over this interval
//! ```
//!
//! Parsing rejects unknown keys and wrong types; [`PlantParams::validate`] rejects out-of-range values with the
//! field (`section.key`) and the value.

use serde::{Deserialize, Serialize};

use crate::error::{PlantError, Result};

/// The preset "thesis as run" (`crates/plant/presets/thesis-as-run.toml`).
pub const THESIS_AS_RUN_TOML: &str = include_str!("../presets/thesis-as-run.toml");

/// Hot-rolling parameters (table 3.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RollingParams {
    /// Entry thickness `h_e = h_0` (m). Table 3.1: 0.05 m.
    pub entry_thickness_m: f64,
    /// Roll radius `R` (m). Table 3.1: 0.1778 m.
    pub roll_radius_m: f64,
    /// Coulomb friction coefficient `mu` (`eta` in the thesis). Table 3.1: 0.3.
    pub friction: f64,
    /// Initial width `w_0` (m). Table 3.1: 0.127 m.
    pub width_initial_m: f64,
    /// Final width `w_f` (m). Table 3.1: 0.18 m.
    pub width_final_m: f64,
    /// Roll speed `N` (rpm). Table 3.1: 1 rpm.
    pub roll_speed_rpm: f64,
    /// Work-hardening exponent `n`. Table 3.1: 0.25.
    pub hardening_exponent: f64,
    /// Strength coefficient `k` (Pa). Table 3.1: 500e6.
    pub strength_coefficient_pa: f64,
    /// Simpson panels per branch (entry, exit) for the integrated force. Default 64.
    pub quadrature_panels: usize,
    /// The average flow stress law (default: the textbook power law, `model-notes.md`).
    pub flow_law: FlowLaw,
    /// Whether the rolls refuse a bite `alpha > atan(mu)` (default `true`). The thesis' model has no bite
    /// condition; its preset "thesis as run" turns it off, and a pass whose neutral point leaves the arc then
    /// takes the entry branch over the whole arc (the lower of the two branches).
    pub bite_condition: bool,
}

/// The average flow stress `Ybar_f` of a pass of true strain `eps` (thesis eq. 3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FlowLaw {
    /// `Ybar_f = k eps^n / (n + 1)`: the textbook mean of `Y = k eps^n` over the pass (Kalpakjian & Schmid), the
    /// reading `model-notes.md` prescribes.
    #[default]
    PowerLaw,
    /// `Ybar_f = k eps / (n + 1)`: what the thesis writes (eq. 3.4, `k eps_f/(n+1)`) and script B.1 computes
    /// (`Yf = k*(eps/(n+1))`), linear in the strain.
    ThesisLinear,
}

impl FlowLaw {
    /// The average flow stress (Pa) for strength coefficient `k` (Pa), hardening exponent `n` and strain `eps`.
    pub fn mean_flow_stress(self, k: f64, n: f64, strain: f64) -> f64 {
        match self {
            FlowLaw::PowerLaw => crate::rolling::power_law_mean_flow_stress(k, n, strain),
            FlowLaw::ThesisLinear => k * strain.max(0.0) / (n + 1.0),
        }
    }
}

impl Default for RollingParams {
    fn default() -> Self {
        RollingParams {
            entry_thickness_m: 0.05,
            roll_radius_m: 0.1778,
            friction: 0.3,
            width_initial_m: 0.127,
            width_final_m: 0.18,
            roll_speed_rpm: 1.0,
            hardening_exponent: 0.25,
            strength_coefficient_pa: 500e6,
            quadrature_panels: 64,
            flow_law: FlowLaw::PowerLaw,
            bite_condition: true,
        }
    }
}

/// Linear-actuator parameters (table 3.2, script B.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorParams {
    /// Armature inductance `L_a` (H).
    pub inductance_h: f64,
    /// Armature resistance `R_a` (Ohm).
    pub resistance_ohm: f64,
    /// Motor viscous friction `D` (N m s/rad).
    pub viscous_friction_nm_s_per_rad: f64,
    /// Motor inertia `J` (kg m^2).
    pub inertia_kg_m2: f64,
    /// Back-emf constant `K_e` (V s/rad).
    pub back_emf_v_s_per_rad: f64,
    /// Torque constant `K_t` (N m/A).
    pub torque_constant_nm_per_a: f64,
    /// Screw lead `l` (m per revolution); `h = l / (2 pi)`.
    pub screw_lead_m: f64,
    /// Load mass `M_L` (kg).
    pub load_mass_kg: f64,
    /// Screw damping `C_s` (N s/m).
    pub screw_damping_n_s_per_m: f64,
    /// Screw stiffness `K_s` (N/m).
    pub screw_stiffness_n_per_m: f64,
    /// Motor (nut) stiffness `K_m` (N/m).
    pub motor_stiffness_n_per_m: f64,
    /// Screw mass `M_s` (kg).
    pub screw_mass_kg: f64,
    /// Supply voltage limit (V): the applied voltage is clamped to `[-limit, limit]`.
    pub voltage_limit_v: f64,
    /// Stroke (m): the load position is held within `[0, stroke]` by end stops.
    pub stroke_m: f64,
    /// Longest exactly integrated sub-interval between end-stop checks (s).
    pub max_substep_s: f64,
}

impl Default for ActuatorParams {
    fn default() -> Self {
        ActuatorParams {
            inductance_h: 6.4e-3,
            resistance_ohm: 2.2,
            viscous_friction_nm_s_per_rad: 8e-5,
            inertia_kg_m2: 5.3e-5,
            back_emf_v_s_per_rad: 0.121,
            torque_constant_nm_per_a: 0.121,
            screw_lead_m: 2.4e-3,
            load_mass_kg: 2000.0,
            screw_damping_n_s_per_m: 1.2e3,
            screw_stiffness_n_per_m: 1.8e5,
            motor_stiffness_n_per_m: 1e7,
            screw_mass_kg: 2.0,
            voltage_limit_v: 10.0,
            stroke_m: 0.1524,
            max_substep_s: 0.005,
        }
    }
}

/// Which rolling quantity the line outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LineOutput {
    /// Mean roll pressure `F / (w L)` (Pa), the controlled variable of the thesis loop.
    #[default]
    MeanPressure,
    /// Peak (neutral-point) pressure (Pa).
    PeakPressure,
    /// Roll force from the integrated pressure (N).
    RollForce,
    /// Torque per roll (N m).
    Torque,
    /// Power of the roll pair (W).
    Power,
    /// Actuator load position `x_L` (m).
    Position,
    /// The exit-branch pressure of eq. 3.5 evaluated at the bite, `p_f(alpha) = Y' (h_0/h_f) e^{mu H_0}` (Pa):
    /// the output the thesis' PID loop was tuned on (preset "thesis as run").
    ExitBranchBitePressure,
}

impl LineOutput {
    /// Name used in tables and TOML.
    pub fn name(self) -> &'static str {
        match self {
            LineOutput::MeanPressure => "mean_pressure",
            LineOutput::PeakPressure => "peak_pressure",
            LineOutput::RollForce => "roll_force",
            LineOutput::Torque => "torque",
            LineOutput::Power => "power",
            LineOutput::Position => "position",
            LineOutput::ExitBranchBitePressure => "exit_branch_bite_pressure",
        }
    }
}

/// How the actuator and the rolls interact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// Thesis: the actuator position sets the gap; the roll force does not load the actuator.
    #[default]
    OneWay,
    /// The roll force acts on the actuator's load mass (held over `coupling_substep_s`).
    TwoWay,
}

/// Which actuator model the line uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorModelKind {
    /// The 7-state model of script B.1 (`Ala`).
    #[default]
    Full,
    /// The 5-state reduced model of script B.1 (`Anew`).
    Reduced,
}

/// Settings of the coupled line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LineParams {
    /// The output quantity.
    pub output: LineOutput,
    /// Gain on the SI output (default 1e-6: Pa -> MPa).
    pub output_gain: f64,
    /// One-way (thesis) or two-way coupling.
    pub coupling: Coupling,
    /// Full or reduced actuator.
    pub actuator_model: ActuatorModelKind,
    /// Initial load position (m), at rest.
    pub initial_position_m: f64,
    /// Two-way coupling interval (s) over which the roll force is held.
    pub coupling_substep_s: f64,
}

impl Default for LineParams {
    fn default() -> Self {
        LineParams {
            output: LineOutput::MeanPressure,
            output_gain: 1e-6,
            coupling: Coupling::OneWay,
            actuator_model: ActuatorModelKind::Full,
            initial_position_m: 0.0,
            coupling_substep_s: 1e-4,
        }
    }
}

/// All plant parameters (one TOML file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PlantParams {
    /// `[rolling]`.
    pub rolling: RollingParams,
    /// `[actuator]`.
    pub actuator: ActuatorParams,
    /// `[line]`.
    pub line: LineParams,
}

pub(crate) fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(PlantError::param(field, v, "must be a finite number"))
    }
}

pub(crate) fn positive(field: &str, v: f64) -> Result<()> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(PlantError::param(field, v, "must be positive"))
    }
}

pub(crate) fn non_negative(field: &str, v: f64) -> Result<()> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(PlantError::param(field, v, "must not be negative"))
    }
}

impl RollingParams {
    /// Checks every value; the error names `rolling.<key>` and the value.
    pub fn validate(&self) -> Result<()> {
        positive("rolling.entry_thickness_m", self.entry_thickness_m)?;
        positive("rolling.roll_radius_m", self.roll_radius_m)?;
        positive("rolling.friction", self.friction)?;
        positive("rolling.width_initial_m", self.width_initial_m)?;
        positive("rolling.width_final_m", self.width_final_m)?;
        non_negative("rolling.roll_speed_rpm", self.roll_speed_rpm)?;
        non_negative("rolling.hardening_exponent", self.hardening_exponent)?;
        positive("rolling.strength_coefficient_pa", self.strength_coefficient_pa)?;
        if self.quadrature_panels < 2 {
            return Err(PlantError::param(
                "rolling.quadrature_panels",
                self.quadrature_panels,
                "must be at least 2",
            ));
        }
        Ok(())
    }

    /// Checks a reduction (draft) against the entry thickness: it must be finite, non-negative and below
    /// `entry_thickness_m`.
    pub fn validate_reduction(&self, field: &str, reduction_m: f64) -> Result<()> {
        non_negative(field, reduction_m)?;
        if reduction_m >= self.entry_thickness_m {
            return Err(PlantError::param(
                field,
                reduction_m,
                format!(
                    "reduction must be below the entry thickness rolling.entry_thickness_m = {}",
                    self.entry_thickness_m
                ),
            ));
        }
        Ok(())
    }

    /// Mean width `w = (w_0 + w_f) / 2` (m).
    pub fn width(&self) -> f64 {
        0.5 * (self.width_initial_m + self.width_final_m)
    }

    /// Roll angular speed `omega = 2 pi N / 60` (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.roll_speed_rpm / 60.0
    }
}

impl ActuatorParams {
    /// Checks every value; the error names `actuator.<key>` and the value.
    pub fn validate(&self) -> Result<()> {
        positive("actuator.inductance_h", self.inductance_h)?;
        positive("actuator.resistance_ohm", self.resistance_ohm)?;
        non_negative(
            "actuator.viscous_friction_nm_s_per_rad",
            self.viscous_friction_nm_s_per_rad,
        )?;
        positive("actuator.inertia_kg_m2", self.inertia_kg_m2)?;
        non_negative("actuator.back_emf_v_s_per_rad", self.back_emf_v_s_per_rad)?;
        positive("actuator.torque_constant_nm_per_a", self.torque_constant_nm_per_a)?;
        positive("actuator.screw_lead_m", self.screw_lead_m)?;
        positive("actuator.load_mass_kg", self.load_mass_kg)?;
        non_negative("actuator.screw_damping_n_s_per_m", self.screw_damping_n_s_per_m)?;
        positive("actuator.screw_stiffness_n_per_m", self.screw_stiffness_n_per_m)?;
        positive("actuator.motor_stiffness_n_per_m", self.motor_stiffness_n_per_m)?;
        positive("actuator.screw_mass_kg", self.screw_mass_kg)?;
        positive("actuator.voltage_limit_v", self.voltage_limit_v)?;
        positive("actuator.stroke_m", self.stroke_m)?;
        positive("actuator.max_substep_s", self.max_substep_s)?;
        Ok(())
    }

    /// Screw constant `h = l / (2 pi)` (m/rad).
    pub fn h(&self) -> f64 {
        self.screw_lead_m / (2.0 * std::f64::consts::PI)
    }
}

impl LineParams {
    /// Checks every value; the error names `line.<key>` and the value.
    pub fn validate(&self, actuator: &ActuatorParams) -> Result<()> {
        finite("line.output_gain", self.output_gain)?;
        if self.output_gain == 0.0 {
            return Err(PlantError::param(
                "line.output_gain",
                self.output_gain,
                "must not be zero",
            ));
        }
        non_negative("line.initial_position_m", self.initial_position_m)?;
        if self.initial_position_m > actuator.stroke_m {
            return Err(PlantError::param(
                "line.initial_position_m",
                self.initial_position_m,
                format!("must lie within the stroke 0..{} m", actuator.stroke_m),
            ));
        }
        positive("line.coupling_substep_s", self.coupling_substep_s)?;
        Ok(())
    }
}

impl PlantParams {
    /// Parses TOML (unknown keys and wrong types are errors naming the key) and validates.
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let p: PlantParams = toml::from_str(s).map_err(|e| PlantError::Parse(e.to_string()))?;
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

    /// The parameters as TOML (round-trips through [`PlantParams::from_toml_str`]).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Names of the built-in parameter presets ([`PlantParams::preset`]).
    pub const PRESETS: [&'static str; 2] = ["default", "thesis-as-run"];

    /// A built-in preset by name: `default` (tables 3.1 and 3.2) or `thesis-as-run` (the file
    /// `crates/plant/presets/thesis-as-run.toml`: the actuator with script B.1's 20 kg load, the flow law linear in
    /// the strain, `h_e = 0.5` m, no bite condition, the exit-branch pressure at the bite as output; each value
    /// with the thesis line it comes from in the file). An unknown name is an error listing the names.
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "default" => Ok(PlantParams::default()),
            "thesis-as-run" => Self::from_toml_str(THESIS_AS_RUN_TOML),
            other => Err(PlantError::param(
                "preset",
                other,
                format!("unknown preset; the presets are {}", Self::PRESETS.join(", ")),
            )),
        }
    }

    /// Validates every section.
    pub fn validate(&self) -> Result<()> {
        self.rolling.validate()?;
        self.actuator.validate()?;
        self.line.validate(&self.actuator)
    }
}
