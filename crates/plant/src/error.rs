//! Errors of the plant models.
//!
//! Every fallible function of `cefas-plant` returns [`Result<T>`](crate::Result). Variants carry the field and the
//! value (parameters) or the figures (geometry of a refused bite, residual of a trim) a user needs.

use thiserror::Error;

/// Everything that can go wrong in `cefas-plant`.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlantError {
    /// A parameter is outside its admissible range.
    #[error("invalid parameter {field} = {value}: {reason}")]
    InvalidParam {
        /// The parameter, as named in the TOML file (`section.key`).
        field: String,
        /// The offending value, as text.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A parameter file could not be read or parsed (unknown key, wrong type).
    #[error("parameter file: {0}")]
    Parse(String),
    /// The rolls cannot draw the strip in: the bite angle exceeds the friction angle `atan(mu)`.
    #[error(
        "bite refused: draft {draft:.6e} m needs bite angle {bite_angle:.6e} rad > atan(mu) = {max_angle:.6e} rad \
         (largest draft {max_draft:.6e} m)"
    )]
    BiteRefused {
        /// The draft `h_0 - h_f` (m).
        draft: f64,
        /// Its bite angle (rad).
        bite_angle: f64,
        /// The friction angle `atan(mu)` (rad).
        max_angle: f64,
        /// The largest draft the rolls can take, `2 R (1 - cos atan mu)` (m).
        max_draft: f64,
    },
    /// The friction is too low for a neutral point inside the arc (the rolls slip).
    #[error("no neutral point: mu H_0 = {mu_h0:.6e} <= ln(h_0/h_f) = {strain:.6e} (the rolls slip)")]
    NoNeutralPoint {
        /// `mu H(alpha)`.
        mu_h0: f64,
        /// `ln(h_0/h_f)`.
        strain: f64,
    },
    /// The exit thickness is not positive (the gap is closed).
    #[error(
        "gap closed: exit thickness h_f = {exit_thickness:.6e} m (entry {entry_thickness} m, position {position} m)"
    )]
    GapClosed {
        /// `h_f` (m).
        exit_thickness: f64,
        /// `h_e` (m).
        entry_thickness: f64,
        /// Actuator position `x_L` (m).
        position: f64,
    },
    /// A trim (operating point) could not be found.
    #[error("trim failed: {reason} (target {target:.6e}, residual {residual:.3e})")]
    TrimFailed {
        /// Target output value.
        target: f64,
        /// Remaining mismatch.
        residual: f64,
        /// Why, in words.
        reason: String,
    },
    /// A simulation of the dynamic line stopped at `time_s` because of `cause` (a refused bite, a closed gap, ...).
    #[error("dynamic line stopped at t = {time_s:.4} s: {cause}")]
    Stopped {
        /// Simulated time of the stop (s).
        time_s: f64,
        /// Why.
        cause: Box<PlantError>,
    },
    /// The strip reached its solidus: the run melts it.
    #[error(
        "strip melted at t = {time_s:.4} s: {location} temperature {temperature_k:.2} K >= solidus {solidus_k:.2} K"
    )]
    StripMelted {
        /// Simulated time (s).
        time_s: f64,
        /// Where (`gap`, `heated line at x = 1.234 m`).
        location: String,
        /// The temperature reached (K).
        temperature_k: f64,
        /// The solidus of the parameters (K).
        solidus_k: f64,
    },
    /// A state left its physical range (density outside (0, 1], a non-finite value, ...).
    #[error("{quantity} = {value:.6e} left its range [{min:.6e}, {max:.6e}] at t = {time_s:.4} s")]
    StateOutOfRange {
        /// The quantity, with its unit.
        quantity: String,
        /// Its value.
        value: f64,
        /// Lower end of the admissible range.
        min: f64,
        /// Upper end of the admissible range.
        max: f64,
        /// Simulated time (s).
        time_s: f64,
    },
    /// The actuator cannot hold the nominal roll force (the force budget of the dynamic line).
    #[error(
        "force budget exceeded: nominal roll force {roll_force_n:.4e} N needs {actuator_force_n:.4e} N at the \
         actuator and {required_current_a:.4} A of motor current; the limit is {current_limit_a:.4} A \
         ({available_roll_force_n:.4e} N at the rolls)"
    )]
    ForceBudgetExceeded {
        /// Nominal roll force (N).
        roll_force_n: f64,
        /// Force the actuator must apply through the transmission (N).
        actuator_force_n: f64,
        /// Motor current needed to hold it at rest (A).
        required_current_a: f64,
        /// Usable motor current (A).
        current_limit_a: f64,
        /// Roll force the actuator can hold at that current (N).
        available_roll_force_n: f64,
    },
    /// An error of the LTI core.
    #[error(transparent)]
    Lti(#[from] cefas_lti::LtiError),
}

/// Result alias of `cefas-plant`.
pub type Result<T> = std::result::Result<T, PlantError>;

impl PlantError {
    /// Convenience constructor for [`PlantError::InvalidParam`].
    pub fn param(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        PlantError::InvalidParam {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

impl From<PlantError> for cefas_lti::LtiError {
    fn from(e: PlantError) -> Self {
        match e {
            PlantError::Lti(l) => l,
            other => cefas_lti::LtiError::Plant(cefas_lti::error::PlantFailure::new(other)),
        }
    }
}
