//! # The dynamic CEFAS line: a thermo-electro-mechanical MIMO plant
//!
//! Voltage -> thesis actuator (7 states, [`crate::actuator`]) -> transmission and stand -> roll gap, with the
//! roll force acting back on the actuator's load (two-way coupling); roll speed -> roll drive -> strip speed;
//! heating power or current -> Joule heat along a heated length (or through the gap) -> moving thermal line
//! -> gap temperature -> hot porous flow stress -> force; exit density seen downstream after its transport.
//! The specification is `shared/design/dynamic-line.md`; the equations, every parameter and the decisions
//! are in `docs/model.md` ("The dynamic line").
//!
//! - [`params`]: [`DynamicLineParams`] (TOML, validated once);
//! - [`flow_stress`], [`densification`], [`electrical`], [`thermal`], [`mechanics`]: the laws;
//! - [`DynamicLine`]: the plant ([`cefas_lti::Plant`]), multirate: fast group (actuator, load, gap with the
//!   force held over `fast_step_s`, exact zoh), the full gap algebra every `gap_update_s`, the slow thermal
//!   group every `thermal_step_s`;
//! - [`steady`]: the operating point for given inputs ([`DynamicSteadyState`]);
//! - [`linearize`]: the MIMO Jacobian linearization there ([`DynamicLinearization`], a [`cefas_lti::Ss`]);
//! - [`run`]: open-loop runs over input time series ([`run_open_loop`]).
//!
//! Inputs `u = [V_a (V), omega_ref (rpm or rad/s), P_h (W) or I_h (A)]`; outputs [`OUTPUTS`].

pub mod densification;
pub mod electrical;
pub mod flow_stress;
pub mod linearize;
pub mod mechanics;
pub mod params;
pub mod run;
pub mod steady;
pub mod thermal;

use cefas_lti::{LtiError, Plant};
use serde::Serialize;

use crate::actuator::{Actuator, ActuatorPlant};
use crate::error::{PlantError, Result};

use electrical::{Electrical, Supply};
use mechanics::{holding_state, GapModel, GapState, Stand};
use params::{CurrentPath, HeatingInput, SpeedUnit};
use thermal::{gap_cell_step, roll_step, HeatedLine, ThermalProps, ENTHALPY_REFERENCE_K};

pub use linearize::{linearize_dynamic, DynamicLinearization};
pub use mechanics::ForceBudget;
pub use params::DynamicLineParams;
pub use run::{run_open_loop, DynamicColumn, DynamicInputSeries, DynamicLineTrajectory, DynamicRun};
pub use steady::{DynamicSteadyState, SteadyTarget};

/// Output names and units, in order.
pub const OUTPUTS: [(&str, &str); 15] = [
    ("roll_force", "N"),
    ("mean_pressure", "Pa"),
    ("gap_temperature", "K"),
    ("exit_density", "1"),
    ("load_position", "m"),
    ("gap", "m"),
    ("motor_current", "A"),
    ("supply_power", "W"),
    ("strain_rate", "1/s"),
    ("supply_voltage", "V"),
    ("supply_current", "A"),
    ("roll_speed", "rad/s"),
    ("heated_exit_temperature", "K"),
    ("roll_temperature", "K"),
    ("exit_density_at_gap", "1"),
];

/// Index of each output in [`OUTPUTS`].
pub mod out {
    /// Roll force (N).
    pub const FORCE: usize = 0;
    /// Mean roll pressure (Pa).
    pub const PRESSURE: usize = 1;
    /// Gap temperature (K).
    pub const T_GAP: usize = 2;
    /// Exit density at the sensor.
    pub const DENSITY: usize = 3;
    /// Actuator load position (m).
    pub const POSITION: usize = 4;
    /// Roll gap (m).
    pub const GAP: usize = 5;
    /// Motor current (A).
    pub const MOTOR_CURRENT: usize = 6;
    /// Heating supply power (W).
    pub const SUPPLY_POWER: usize = 7;
    /// Mean strain rate (1/s).
    pub const STRAIN_RATE: usize = 8;
    /// Heating supply voltage (V).
    pub const SUPPLY_VOLTAGE: usize = 9;
    /// Heating supply current (A).
    pub const SUPPLY_CURRENT: usize = 10;
    /// Roll speed (rad/s).
    pub const ROLL_SPEED: usize = 11;
    /// Strip temperature at the end of the heated length (K).
    pub const T_HEATED_EXIT: usize = 12;
    /// Roll temperature (K).
    pub const T_ROLL: usize = 13;
    /// Exit density at the gap (undelayed).
    pub const DENSITY_GAP: usize = 14;
}

/// Disturbances of the dynamic line (all take effect at once; entry quantities travel with the strip and
/// reach the gap after the heated-line transit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DynamicDisturbances {
    /// Entry temperature (K).
    pub entry_temperature_k: f64,
    /// Entry relative density.
    pub entry_density: f64,
    /// Entry thickness (m); the gap reference stays at the nominal value.
    pub entry_thickness_m: f64,
    /// Roll friction coefficient.
    pub friction: f64,
    /// Strip-roll heat transfer coefficient (W/m^2/K).
    pub contact_conductance_w_per_m2_k: f64,
}

/// Energy accounting of the strip and the rolls since the last [`DynamicLine::reset_energy`] (J).
///
/// `heating_j + deformation_j = enthalpy_out_j + losses_j + stored_j + residual`, relative residual
/// `|residual| / max(heating_j + deformation_j, |stored_j|, 1 J)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct EnergyBalance {
    /// Joule energy into the strip and the rolls (J).
    pub heating_j: f64,
    /// Deformation heat `eta int Y_p eps_dot V_g dt` (J).
    pub deformation_j: f64,
    /// Enthalpy carried out by the strip leaving the gap minus that carried in at the entry (J).
    pub enthalpy_out_j: f64,
    /// Convection and radiation from the heated line plus roll cooling (J).
    pub losses_j: f64,
    /// Change of the stored enthalpy: heated line, gap, rolls (J).
    pub stored_j: f64,
    /// The residual of the balance (J).
    pub residual_j: f64,
    /// Relative residual.
    pub relative_residual: f64,
}

/// A property law left its validity range during a run (first occurrence and the extreme value).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RangeWarning {
    /// What left its range.
    pub quantity: &'static str,
    /// The law or limit concerned.
    pub law: &'static str,
    /// Lower end of the range.
    pub min: f64,
    /// Upper end of the range.
    pub max: f64,
    /// Simulated time of the first occurrence (s).
    pub first_time_s: f64,
    /// Value at the first occurrence.
    pub first_value: f64,
    /// Farthest value outside the range.
    pub extreme_value: f64,
}

const N_WARN: usize = 6;
const W_FLOW_T: usize = 0;
const W_FLOW_RATE: usize = 1;
const W_RES_T: usize = 2;
const W_CP_T: usize = 3;
const W_MOTOR: usize = 4;
const W_SUPPLY: usize = 5;

/// Distance-indexed FIFO of the exit density (valid for varying speed); fixed capacity.
#[derive(Debug, Clone)]
struct DensityFifo {
    s: Vec<f64>,
    rho: Vec<f64>,
    head: usize,
    count: usize,
    spacing: f64,
    distance: f64,
}

impl DensityFifo {
    fn new(distance: f64) -> Self {
        let cap = 2048;
        DensityFifo {
            s: vec![0.0; cap],
            rho: vec![0.0; cap],
            head: 0,
            count: 0,
            spacing: distance / 1000.0,
            distance,
        }
    }

    fn idx(&self, k: usize) -> usize {
        (self.head + k) % self.s.len()
    }

    fn fill(&mut self, s_now: f64, rho: f64) {
        self.head = 0;
        self.count = 0;
        self.push(s_now - self.distance - 1.0, rho);
        self.push(s_now, rho);
    }

    fn push(&mut self, s: f64, rho: f64) {
        if self.count >= 2 {
            let last = self.idx(self.count - 1);
            let prev = self.idx(self.count - 2);
            if s - self.s[prev] < self.spacing {
                self.s[last] = s;
                self.rho[last] = rho;
                return;
            }
        }
        if self.count == self.s.len() {
            self.head = (self.head + 1) % self.s.len();
            self.count -= 1;
        }
        let i = self.idx(self.count);
        self.s[i] = s;
        self.rho[i] = rho;
        self.count += 1;
    }

    /// The density at the sensor, `distance` behind `s_now`; drops points no longer needed.
    fn sensor(&mut self, s_now: f64) -> f64 {
        let target = s_now - self.distance;
        while self.count > 2 && self.s[self.idx(1)] <= target {
            self.head = (self.head + 1) % self.s.len();
            self.count -= 1;
        }
        let (a, b) = (self.idx(0), self.idx(1.min(self.count - 1)));
        let (sa, sb) = (self.s[a], self.s[b]);
        if target <= sa || sb <= sa {
            return self.rho[a];
        }
        if target >= sb {
            return self.rho[b];
        }
        let f = (target - sa) / (sb - sa);
        self.rho[a] + f * (self.rho[b] - self.rho[a])
    }
}

/// Everything that changes while simulating (cloned for resets).
#[derive(Debug, Clone)]
struct Core {
    act: ActuatorPlant,
    line: HeatedLine,
    fifo: DensityFifo,
    dist: DynamicDisturbances,
    s_in: f64,
    omega_r: f64,
    e_g: f64,
    t_g: f64,
    m_g: f64,
    t_r: f64,
    gap: GapState,
    f_now: f64,
    h_now: f64,
    tan_f0: f64,
    tan_k: f64,
    tan_h0: f64,
    supply: Supply,
    t_n: f64,
    rho_sensor: f64,
    u_last: [f64; 3],
    time: f64,
    s_exit: f64,
    heating_j: f64,
    deformation_j: f64,
    enthalpy_out_j: f64,
    losses_j: f64,
    stored0: f64,
    p_b_strip: f64,
    p_b_roll: f64,
}

/// The dynamic CEFAS line as a MIMO [`Plant`] (module documentation).
#[derive(Debug, Clone)]
pub struct DynamicLine {
    p: DynamicLineParams,
    actuator: Actuator,
    gap_model: GapModel,
    stand: Stand,
    el: Electrical,
    props: ThermalProps,
    core: Core,
    initial: Core,
    xbuf: Vec<f64>,
    warnings: [Option<RangeWarning>; N_WARN],
    budget: ForceBudget,
    nominal: Option<DynamicSteadyState>,
}

impl DynamicLine {
    /// Builds the line from validated parameters, solves the nominal operating point (`[nominal]`), runs
    /// the force budget there ([`DynamicLine::force_budget`]) and starts from that steady state when the
    /// actuator can hold it within its voltage limit and stroke, else from a cold strip with the gap open
    /// (load at `x_L = 0`, at rest).
    pub fn new(p: DynamicLineParams) -> Result<Self> {
        p.validate()?;
        let actuator = Actuator::new(p.mechanics.actuator_model, &p.actuator)?;
        let act = ActuatorPlant::new(actuator.clone(), 0.0)?;
        let el = Electrical::new(&p);
        let props = ThermalProps::new(&p);
        let dist = DynamicDisturbances {
            entry_temperature_k: p.strip.entry_temperature_k,
            entry_density: p.strip.entry_density,
            entry_thickness_m: p.strip.entry_thickness_m,
            friction: p.rolls.friction,
            contact_conductance_w_per_m2_k: p.rolls.contact_conductance_w_per_m2_k,
        };
        let s_in = el.percolation(dist.entry_density);
        let t_in = dist.entry_temperature_k;
        let core = Core {
            act,
            line: HeatedLine::new(&p),
            fifo: DensityFifo::new(p.sensor.density_distance_m),
            dist,
            s_in,
            omega_r: p.nominal.roll_speed_rpm * std::f64::consts::PI / 30.0,
            e_g: props.enthalpy(t_in),
            t_g: t_in,
            m_g: 0.0,
            t_r: p.rolls.cooling_temperature_k,
            gap: GapState::default(),
            f_now: 0.0,
            h_now: p.gap_reference_m(),
            tan_f0: 0.0,
            tan_k: 0.0,
            tan_h0: p.strip.entry_thickness_m,
            supply: Supply::default(),
            t_n: t_in,
            rho_sensor: dist.entry_density,
            u_last: [0.0; 3],
            time: 0.0,
            s_exit: 0.0,
            heating_j: 0.0,
            deformation_j: 0.0,
            enthalpy_out_j: 0.0,
            losses_j: 0.0,
            stored0: 0.0,
            p_b_strip: 0.0,
            p_b_roll: 0.0,
        };
        let n_x = actuator.n_states() + 4 + p.thermal.linear_cells;
        let mut line = DynamicLine {
            gap_model: GapModel::new(&p),
            stand: Stand::new(&p),
            el,
            props,
            initial: core.clone(),
            core,
            xbuf: vec![0.0; n_x],
            warnings: Default::default(),
            budget: ForceBudget::evaluate(&p, &actuator, f64::NAN, f64::NAN, f64::NAN),
            nominal: None,
            actuator,
            p,
        };
        line.set_cold()?;
        let speed = line
            .p
            .speed_rad_per_s_to_input(line.p.nominal.roll_speed_rpm * std::f64::consts::PI / 30.0);
        let target = SteadyTarget::Gap(line.p.strip.entry_thickness_m - line.p.nominal.draft_m);
        match line.steady_state(target, speed, line.p.nominal.heating) {
            Ok(ss) => {
                line.budget =
                    ForceBudget::evaluate(&line.p, &line.actuator, ss.force_n, ss.t_gap_k, ss.load_position_m);
                if line.budget.passed && ss.within_limits {
                    line.set_steady(&ss)?;
                }
                line.nominal = Some(ss);
            }
            Err(e) => {
                line.budget.reason = format!("the nominal operating point could not be solved: {e}");
            }
        }
        line.initial = line.core.clone();
        line.warnings = Default::default();
        Ok(line)
    }

    /// The parameters.
    pub fn params(&self) -> &DynamicLineParams {
        &self.p
    }

    /// The actuator model.
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The gap model (flow stress, porous laws, friction hill).
    pub fn gap_model(&self) -> &GapModel {
        &self.gap_model
    }

    /// The stand and transmission.
    pub fn stand(&self) -> &Stand {
        &self.stand
    }

    /// The thermal property laws.
    pub fn thermal_props(&self) -> &ThermalProps {
        &self.props
    }

    /// The electrical model.
    pub fn electrical(&self) -> &Electrical {
        &self.el
    }

    /// The force budget at the nominal point, evaluated at set-up.
    pub fn force_budget(&self) -> &ForceBudget {
        &self.budget
    }

    /// The nominal steady state, when it could be solved.
    pub fn nominal_steady_state(&self) -> Option<&DynamicSteadyState> {
        self.nominal.as_ref()
    }

    /// Input names and units (per the configured speed unit and heating input).
    pub fn input_names(&self) -> [(&'static str, &'static str); 3] {
        let speed = match self.p.inputs.roll_speed_unit {
            SpeedUnit::Rpm => ("roll_speed_reference", "rpm"),
            SpeedUnit::RadPerS => ("roll_speed_reference", "rad/s"),
        };
        let heat = match self.p.electrical.input {
            HeatingInput::Power => ("heating_power", "W"),
            HeatingInput::Current => ("heating_current", "A"),
        };
        [("actuator_voltage", "V"), speed, heat]
    }

    /// The current disturbances.
    pub fn disturbances(&self) -> &DynamicDisturbances {
        &self.core.dist
    }

    /// Sets the disturbances (validated: the error names the field).
    pub fn set_disturbances(&mut self, d: DynamicDisturbances) -> Result<()> {
        let check = |field: &str, v: f64, ok: bool, why: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(PlantError::param(field, v, why))
            }
        };
        check(
            "disturbance.entry_temperature_k",
            d.entry_temperature_k,
            d.entry_temperature_k > 0.0 && d.entry_temperature_k < self.p.strip.solidus_k,
            "must lie between 0 and the solidus",
        )?;
        check(
            "disturbance.entry_density",
            d.entry_density,
            d.entry_density > self.p.electrical.percolation_threshold && d.entry_density <= 1.0,
            "must lie in (percolation threshold, 1]",
        )?;
        check(
            "disturbance.entry_thickness_m",
            d.entry_thickness_m,
            d.entry_thickness_m > 0.0,
            "must be positive",
        )?;
        check("disturbance.friction", d.friction, d.friction > 0.0, "must be positive")?;
        check(
            "disturbance.contact_conductance_w_per_m2_k",
            d.contact_conductance_w_per_m2_k,
            d.contact_conductance_w_per_m2_k >= 0.0,
            "must not be negative",
        )?;
        self.core.dist = d;
        self.core.s_in = self.el.percolation(d.entry_density);
        Ok(())
    }

    /// Warnings collected since the last reset: property laws used outside their fitted ranges, the motor
    /// current above its limit, the heating supply at a limit.
    pub fn warnings(&self) -> Vec<RangeWarning> {
        self.warnings.iter().flatten().cloned().collect()
    }

    fn warn(&mut self, slot: usize, quantity: &'static str, law: &'static str, v: f64, min: f64, max: f64) {
        if v >= min && v <= max {
            return;
        }
        let t = self.core.time;
        match &mut self.warnings[slot] {
            Some(w) => {
                let far = |x: f64| if x < min { min - x } else { x - max };
                if far(v) > far(w.extreme_value) {
                    w.extreme_value = v;
                }
            }
            None => {
                self.warnings[slot] = Some(RangeWarning {
                    quantity,
                    law,
                    min,
                    max,
                    first_time_s: t,
                    first_value: v,
                    extreme_value: v,
                });
            }
        }
    }

    /// Simulated time (s).
    pub fn sim_time(&self) -> f64 {
        self.core.time
    }

    /// The gap state of the last gap update.
    pub fn gap_state(&self) -> &GapState {
        &self.core.gap
    }

    /// The heating supply of the last thermal step.
    pub fn supply(&self) -> Supply {
        self.core.supply
    }

    /// Gap temperature (K).
    pub fn gap_temperature(&self) -> f64 {
        self.core.t_g
    }

    /// Roll force now (N).
    pub fn force(&self) -> f64 {
        self.core.f_now
    }

    /// Roll gap now (m).
    pub fn gap(&self) -> f64 {
        self.core.h_now
    }

    /// The heated line (cells).
    pub fn heated_line(&self) -> &HeatedLine {
        &self.core.line
    }

    /// Stored enthalpy of the strip in the line and the gap and of the rolls, relative to 298.15 K (J).
    pub fn stored_enthalpy_j(&self) -> f64 {
        let c = &self.core;
        c.line.stored_j() + c.m_g * c.e_g + self.p.rolls.heat_capacity_j_per_k * (c.t_r - ENTHALPY_REFERENCE_K)
    }

    /// Restarts the energy accounting from the present state.
    pub fn reset_energy(&mut self) {
        self.core.heating_j = 0.0;
        self.core.deformation_j = 0.0;
        self.core.enthalpy_out_j = 0.0;
        self.core.losses_j = 0.0;
        self.core.stored0 = self.stored_enthalpy_j();
    }

    /// The energy balance since the last [`DynamicLine::reset_energy`] (or reset).
    pub fn energy(&self) -> EnergyBalance {
        let c = &self.core;
        let stored = self.stored_enthalpy_j() - c.stored0;
        let residual = c.heating_j + c.deformation_j - c.enthalpy_out_j - c.losses_j - stored;
        let scale = (c.heating_j + c.deformation_j).abs().max(stored.abs()).max(1.0);
        EnergyBalance {
            heating_j: c.heating_j,
            deformation_j: c.deformation_j,
            enthalpy_out_j: c.enthalpy_out_j,
            losses_j: c.losses_j,
            stored_j: stored,
            residual_j: residual,
            relative_residual: residual.abs() / scale,
        }
    }

    /// Solves the gap at entry thickness `h_in`, gap `h_f`, with the present temperature, speed and friction.
    pub fn solve_gap(&self, h_in: f64, h_f: f64, rho_in: f64) -> Result<GapState> {
        self.gap_model.solve(
            h_in,
            h_f,
            rho_in,
            self.core.t_g,
            self.core.omega_r,
            self.core.dist.friction,
        )
    }

    fn stopped(&self, e: PlantError) -> PlantError {
        match e {
            PlantError::Stopped { .. } | PlantError::StripMelted { .. } | PlantError::StateOutOfRange { .. } => e,
            other => PlantError::Stopped {
                time_s: self.core.time,
                cause: Box::new(other),
            },
        }
    }

    /// The gap and force of the fast group at load position `x_l` with the present tangent force law.
    fn fast_gap(&self, x_l: f64) -> (f64, f64) {
        let c = &self.core;
        let h_free = self.stand.gap(x_l, 0.0);
        let f_free = c.tan_f0 + c.tan_k * (c.tan_h0 - h_free);
        if f_free <= 0.0 {
            return (h_free, 0.0);
        }
        let ks = self.stand.stiffness;
        let h = (h_free + (c.tan_f0 + c.tan_k * c.tan_h0) / ks) / (1.0 + c.tan_k / ks);
        (h, (c.tan_f0 + c.tan_k * (c.tan_h0 - h)).max(0.0))
    }

    /// The full gap algebra at the present gap, its force slope, and the fast gap re-solved with it.
    fn gap_update(&mut self) -> Result<()> {
        let (rho_in, h_in) = self.core.line.exit_material();
        let h = self.core.h_now;
        let gs = self.solve_gap(h_in, h, rho_in)?;
        if gs.contact {
            let d = (1e-4 * gs.draft_m).max(1e-8);
            let k = match self.solve_gap(h_in, h - d, rho_in) {
                Ok(g2) => (g2.force_n - gs.force_n) / d,
                Err(_) => {
                    let g2 = self.solve_gap(h_in, (h + d).min(h_in), rho_in)?;
                    (gs.force_n - g2.force_n) / d
                }
            };
            self.core.tan_f0 = gs.force_n;
            self.core.tan_k = k.max(0.0);
            self.core.tan_h0 = h;
            if let Some(v) = self.gap_model.flow.validity() {
                self.warn(
                    W_FLOW_T,
                    "gap temperature (K)",
                    "flow stress fit",
                    self.core.t_g,
                    v.t_min_k,
                    v.t_max_k,
                );
                self.warn(
                    W_FLOW_RATE,
                    "strain rate (1/s)",
                    "flow stress fit",
                    gs.strain_rate_per_s,
                    v.rate_min,
                    v.rate_max,
                );
            }
        } else {
            let d = self.p.mechanics.contact_smoothing_m.min(0.5 * h_in);
            let g2 = self.solve_gap(h_in, h_in - d, rho_in)?;
            self.core.tan_f0 = 0.0;
            self.core.tan_k = g2.force_n / d;
            self.core.tan_h0 = h_in;
        }
        self.core.gap = gs;
        let (h_new, f_new) = self.fast_gap(self.core.act.position());
        self.core.h_now = h_new;
        self.core.f_now = f_new;
        Ok(())
    }

    /// Solves the stand equation `h = h_free + F(h)/k_st` at the present load position by bisection (used at
    /// resets) and sets the tangent there.
    fn settle_gap(&mut self) -> Result<()> {
        let (rho_in, h_in) = self.core.line.exit_material();
        let h_free = self.stand.gap(self.core.act.position(), 0.0);
        let mut h = h_free;
        if h_free < h_in {
            let ks = self.stand.stiffness;
            let g = |s: &Self, h: f64| -> Result<f64> { Ok(h - h_free - s.solve_gap(h_in, h, rho_in)?.force_n / ks) };
            let (mut lo, mut hi) = (h_free, h_in);
            if g(self, lo)? < 0.0 {
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if g(self, mid)? < 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo < 1e-15 * h_in {
                        break;
                    }
                }
                h = 0.5 * (lo + hi);
            }
        }
        self.core.h_now = h;
        self.gap_update()?;
        self.core.m_g = self.core.gap.mass_kg;
        Ok(())
    }

    /// Sets a cold start: strip at the entry temperature everywhere, load at rest at `x_L = 0`, rolls at the
    /// nominal speed, energy accounting restarted.
    pub fn set_cold(&mut self) -> Result<()> {
        let d = self.core.dist;
        let t_in = d.entry_temperature_k;
        self.core.act.reset(None)?;
        let cell = self.core.line.min_cell_m();
        self.core.line.fill(
            &self.props,
            cell,
            d.entry_density,
            d.entry_thickness_m,
            self.core.s_in,
            |_| t_in,
        );
        self.core.t_g = t_in;
        self.core.e_g = self.props.enthalpy(t_in);
        self.core.t_r = self.p.rolls.cooling_temperature_k;
        self.core.t_n = t_in;
        self.core.omega_r = self.p.nominal.roll_speed_rpm * std::f64::consts::PI / 30.0;
        self.core.time = 0.0;
        self.core.s_exit = 0.0;
        self.core.supply = Supply::default();
        self.core.u_last = [0.0; 3];
        self.settle_gap()?;
        self.core.fifo.fill(0.0, self.core.gap.exit_density);
        self.core.rho_sensor = self.core.gap.exit_density;
        self.reset_energy();
        self.refresh_state();
        Ok(())
    }

    /// Puts the line into a steady state (from [`DynamicLine::steady_state`]); time and energy restart.
    pub fn set_steady(&mut self, ss: &DynamicSteadyState) -> Result<()> {
        if ss.actuator_state.len() != self.actuator.n_states() {
            return Err(PlantError::param(
                "steady.actuator_state",
                ss.actuator_state.len(),
                format!("expected {} states", self.actuator.n_states()),
            ));
        }
        let pos = ss.load_position_m.clamp(0.0, self.p.actuator.stroke_m);
        let mut x = ss.actuator_state.clone();
        x[self.actuator.position_index()] = pos;
        self.core.act.reset(Some(&x))?;
        self.core.act.set_load_force(ss.force_n / self.stand.ratio)?;
        let d = self.core.dist;
        let cell = (ss.entry_speed_m_per_s * self.p.numerics.thermal_step_s).max(self.core.line.min_cell_m());
        let (xs, ts) = (&ss.profile_x_m, &ss.profile_t_k);
        self.core.line.fill(
            &self.props,
            cell,
            d.entry_density,
            d.entry_thickness_m,
            self.core.s_in,
            |x| interp(xs, ts, x),
        );
        self.core.t_g = ss.t_gap_k;
        self.core.e_g = self.props.enthalpy(ss.t_gap_k);
        self.core.t_r = ss.t_roll_k;
        self.core.t_n = ss.t_heated_exit_k;
        self.core.omega_r = ss.roll_speed_rad_per_s;
        self.core.time = 0.0;
        self.core.s_exit = 0.0;
        self.core.u_last = ss.inputs;
        self.core.supply = Supply {
            current_a: ss.supply_current_a,
            voltage_v: ss.supply_voltage_v,
            power_w: ss.heating_power_w,
            limited: false,
        };
        self.core.p_b_strip = ss.through_gap_strip_w;
        self.core.p_b_roll = ss.through_gap_roll_w;
        self.settle_gap()?;
        self.core.fifo.fill(0.0, self.core.gap.exit_density);
        self.core.rho_sensor = self.core.gap.exit_density;
        self.reset_energy();
        self.refresh_state();
        Ok(())
    }

    fn refresh_state(&mut self) {
        let n_a = self.actuator.n_states();
        let c = &self.core;
        self.xbuf[..n_a].copy_from_slice(c.act.state());
        self.xbuf[n_a] = c.omega_r;
        self.xbuf[n_a + 1] = c.t_g;
        self.xbuf[n_a + 2] = c.t_r;
        let n_l = self.p.thermal.linear_cells;
        c.line.profile(&mut self.xbuf[n_a + 3..n_a + 3 + n_l]);
        self.xbuf[n_a + 3 + n_l] = c.rho_sensor;
    }

    /// Names of the state vector of [`Plant::state`]: actuator states, `omega_r`, `T_g`, `T_r`, the heated
    /// line's temperatures on `thermal.linear_cells` equal segments (at their centres), the density at the
    /// sensor. (The simulation holds the heated line at a finer resolution; see the module docs.)
    pub fn state_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.actuator.state_names().iter().map(|s| s.to_string()).collect();
        v.push("omega_r".into());
        v.push("T_g".into());
        v.push("T_r".into());
        for j in 0..self.p.thermal.linear_cells {
            v.push(format!("T_line_{j}"));
        }
        v.push("rho_sensor".into());
        v
    }

    /// Advances by `dt` seconds with the inputs held; the typed-error form of [`Plant::step`].
    ///
    /// `u = [V_a, omega_ref, heating]`; a negative speed or heating demand is taken as zero (the rolls do not
    /// reverse, the supply cannot cool). Stops with [`PlantError::Stopped`] (a refused bite, a closed gap),
    /// [`PlantError::StripMelted`] or [`PlantError::StateOutOfRange`] naming the time.
    pub fn advance(&mut self, u: &[f64], dt: f64) -> Result<()> {
        if u.len() != 3 {
            return Err(PlantError::Lti(LtiError::dim("u", 3, u.len())));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PlantError::param("dt", dt, "must be positive and finite"));
        }
        for (k, v) in u.iter().enumerate() {
            if !v.is_finite() {
                return Err(PlantError::param(format!("u[{k}]"), v, "must be a finite number"));
            }
        }
        let v_a = u[0];
        let omega_ref = self.p.speed_input_to_rad_per_s(u[1]).max(0.0);
        let heat = u[2].max(0.0);
        self.core.u_last = [v_a, u[1], u[2]];
        let n_s = (dt / self.p.numerics.thermal_step_s * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let h_s = dt / n_s as f64;
        for _ in 0..n_s {
            if let Err(e) = self.slow_step(v_a, omega_ref, heat, h_s) {
                let e = self.stopped(e);
                self.refresh_state();
                return Err(e);
            }
        }
        self.refresh_state();
        Ok(())
    }

    fn slow_step(&mut self, v_a: f64, omega_ref: f64, heat: f64, h_s: f64) -> Result<()> {
        let n_m = (h_s / self.p.numerics.gap_update_s * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let h_m = h_s / n_m as f64;
        let eta = self.p.thermal.deformation_heat_efficiency;
        let tau = self.p.rolls.speed_time_constant_s;
        let decay = (-h_m / tau).exp();
        let n_t = self.stand.ratio;
        let mut def_j = 0.0;
        let mut omega_int = 0.0;
        let t0 = self.core.time;
        for m in 0..n_m {
            self.core.time = t0 + m as f64 * h_m;
            self.gap_update()?;
            // Fast step: at most fast_step_s and 0.1/omega_c (load on the strip's tangent stiffness).
            let k_load = self.core.tan_k / (n_t * n_t);
            let omega_c = (k_load / self.p.actuator.load_mass_kg).sqrt();
            let h_max = if omega_c > 0.0 {
                self.p.numerics.fast_step_s.min(0.1 / omega_c)
            } else {
                self.p.numerics.fast_step_s
            };
            let n_f = (h_m / h_max * (1.0 - 1e-12)).ceil().max(1.0) as usize;
            let h_f = h_m / n_f as f64;
            def_j += eta * self.core.gap.plastic_power_w * h_m;
            let w0 = self.core.omega_r;
            self.core.omega_r = omega_ref + (w0 - omega_ref) * decay;
            omega_int += omega_ref * h_m + (w0 - omega_ref) * tau * (1.0 - decay);
            for _ in 0..n_f {
                let (h, f) = self.fast_gap(self.core.act.position());
                self.core.h_now = h;
                self.core.f_now = f;
                self.core.act.set_load_force(f / n_t)?;
                self.core.act.step(&[v_a], h_f)?;
            }
            let (h, f) = self.fast_gap(self.core.act.position());
            if !(h > 0.0) {
                self.core.time = t0 + (m + 1) as f64 * h_m;
                return Err(PlantError::GapClosed {
                    exit_thickness: h,
                    entry_thickness: self.core.gap.entry_thickness_m,
                    position: self.core.act.position(),
                });
            }
            self.core.h_now = h;
            self.core.f_now = f;
        }
        self.core.time = t0 + h_s;
        self.thermal_step(h_s, heat, def_j, omega_int)
    }

    fn thermal_step(&mut self, h_s: f64, heat: f64, def_j: f64, omega_int: f64) -> Result<()> {
        let gs = self.core.gap;
        let radius = self.gap_model.radius();
        let ratio = if gs.roll_speed_m_per_s > 0.0 {
            gs.entry_speed_m_per_s / gs.roll_speed_m_per_s
        } else {
            1.0
        };
        let advance = radius * omega_int * ratio;
        self.core.s_exit += radius * omega_int;
        // Electrical.
        let (current_line, supply, p_b_strip, p_b_roll) = match self.p.electrical.path {
            CurrentPath::HeatedLength => {
                let r = self.core.line.resistance(&self.el);
                let s = self.el.supply(heat, r);
                (s.current_a, s, 0.0, 0.0)
            }
            CurrentPath::ThroughGap => {
                self.core.line.resistance(&self.el);
                if gs.contact {
                    let rho_mean = 0.5 * (gs.entry_density + gs.exit_density);
                    let re = self.el.compact(self.core.t_g, self.el.percolation(rho_mean));
                    let (w, l) = (self.p.strip.width_m, gs.contact_length_m);
                    let r_bulk = re * 0.5 * (gs.entry_thickness_m + gs.gap_m) / (w * l);
                    let ce = self.el.contact_conductance(gs.mean_pressure_pa, re);
                    let r_c = if ce > 0.0 { 2.0 / (ce * w * l) } else { f64::INFINITY };
                    let s = self.el.supply(heat, r_bulk + r_c);
                    let i2 = s.current_a * s.current_a;
                    let pc = if r_c.is_finite() { i2 * r_c } else { 0.0 };
                    let f = self.el.contact_split;
                    (0.0, s, i2 * r_bulk + f * pc, (1.0 - f) * pc)
                } else {
                    (0.0, Supply::default(), 0.0, 0.0)
                }
            }
        };
        self.core.supply = supply;
        self.core.p_b_strip = p_b_strip;
        self.core.p_b_roll = p_b_roll;
        let d = self.core.dist;
        let hl = self.core.line.step(
            &self.props,
            h_s,
            current_line,
            advance,
            d.entry_temperature_k,
            d.entry_density,
            d.entry_thickness_m,
            self.core.s_in,
        );
        // Gap cell.
        let m_dot = hl.mass_out_kg / h_s;
        let e_n = if hl.mass_out_kg > 0.0 {
            hl.enthalpy_out_j / hl.mass_out_kg
        } else {
            self.core.e_g
        };
        let m_new = gs.mass_kg;
        self.core.enthalpy_out_j -= (m_new - self.core.m_g) * self.core.e_g;
        self.core.m_g = m_new;
        let c0 = self.props.cp(self.core.t_g);
        let g = if self.p.thermal.roll_contact {
            2.0 * d.contact_conductance_w_per_m2_k * self.p.strip.width_m * gs.contact_length_m
        } else {
            0.0
        };
        let q = def_j / h_s + p_b_strip;
        let st = gap_cell_step(
            self.core.m_g,
            self.core.e_g,
            self.core.t_g,
            c0,
            m_dot,
            e_n,
            q,
            g,
            self.core.t_r,
            h_s,
        );
        self.core.e_g = st.e_new;
        self.core.t_g = self.props.temperature(st.e_new, self.core.t_g);
        self.core.enthalpy_out_j += m_dot * h_s * st.e_mean - hl.enthalpy_in_j;
        // Roll.
        let (t_r, cool) = roll_step(
            self.p.rolls.heat_capacity_j_per_k,
            self.core.t_r,
            st.to_rolls_j / h_s + p_b_roll,
            self.p.rolls.cooling_conductance_w_per_k,
            self.p.rolls.cooling_temperature_k,
            h_s,
        );
        self.core.t_r = t_r;
        self.core.losses_j += hl.losses_j + cool;
        self.core.heating_j += hl.heating_j + (p_b_strip + p_b_roll) * h_s;
        self.core.deformation_j += def_j;
        self.core.t_n = self.core.line.exit_temperature();
        self.core.fifo.push(self.core.s_exit, gs.exit_density);
        self.core.rho_sensor = self.core.fifo.sensor(self.core.s_exit);
        // Ranges and warnings.
        if let Some((lo, hi)) = self.el.validity_k() {
            self.warn(W_RES_T, "strip temperature (K)", "resistivity fit", hl.t_max_k, lo, hi);
            self.warn(W_RES_T, "strip temperature (K)", "resistivity fit", hl.t_min_k, lo, hi);
        }
        if let Some(hi) = self.props.cp_validity_max_k() {
            let t = hl.t_max_k.max(self.core.t_g);
            self.warn(W_CP_T, "strip temperature (K)", "specific heat fit", t, 0.0, hi);
        }
        let i_m = self.core.act.state()[0].abs();
        self.warn(
            W_MOTOR,
            "motor current (A)",
            "mechanics.motor_current_limit_a",
            i_m,
            0.0,
            self.p.mechanics.motor_current_limit_a,
        );
        if supply.limited {
            let v = supply.voltage_v;
            self.warn(
                W_SUPPLY,
                "heating supply voltage (V)",
                "supply limits",
                v,
                0.0,
                0.999_999 * v,
            );
        }
        let solidus = self.p.strip.solidus_k;
        let time = self.core.time;
        if hl.t_max_k >= solidus || hl.t_max_k.is_nan() {
            return Err(PlantError::StripMelted {
                time_s: time,
                location: format!("heated line at x = {:.4} m", hl.t_max_x_m),
                temperature_k: hl.t_max_k,
                solidus_k: solidus,
            });
        }
        if !(self.core.t_g < solidus) {
            return Err(PlantError::StripMelted {
                time_s: time,
                location: "gap".into(),
                temperature_k: self.core.t_g,
                solidus_k: solidus,
            });
        }
        if !(self.core.t_r.is_finite() && self.core.t_r > 0.0) {
            return Err(PlantError::StateOutOfRange {
                quantity: "roll temperature (K)".into(),
                value: self.core.t_r,
                min: 0.0,
                max: solidus,
                time_s: time,
            });
        }
        if !(gs.exit_density > 0.0 && gs.exit_density <= 1.0) {
            return Err(PlantError::StateOutOfRange {
                quantity: "exit density".into(),
                value: gs.exit_density,
                min: 0.0,
                max: 1.0,
                time_s: time,
            });
        }
        if self.core.act.state().iter().any(|v| !v.is_finite()) {
            return Err(PlantError::StateOutOfRange {
                quantity: "actuator state".into(),
                value: f64::NAN,
                min: f64::NEG_INFINITY,
                max: f64::INFINITY,
                time_s: time,
            });
        }
        Ok(())
    }

    /// Writes the outputs ([`OUTPUTS`]) into `y`.
    pub fn outputs(&self, y: &mut [f64]) {
        let c = &self.core;
        let gs = &c.gap;
        let vals = [
            c.f_now,
            // F / (w l), l = sqrt(R (h_in - h)) floored at the gap model's smallest contact length: the fast
            // gap's tangent force can stay a few hundred newtons above zero for a sample while the gap has just
            // opened past the entry thickness (l -> 0), which gave pressures of 1e16 Pa there
            if gs.contact && c.f_now > 0.0 {
                c.f_now
                    / (self.p.strip.width_m
                        * (self.gap_model.radius() * (gs.entry_thickness_m - c.h_now).max(0.0))
                            .sqrt()
                            .max(self.p.thermal.min_contact_length_m))
            } else {
                0.0
            },
            c.t_g,
            c.rho_sensor,
            c.act.position(),
            c.h_now,
            c.act.state()[0],
            c.supply.power_w,
            gs.strain_rate_per_s,
            c.supply.voltage_v,
            c.supply.current_a,
            c.omega_r,
            c.t_n,
            c.t_r,
            gs.exit_density,
        ];
        for (o, v) in y.iter_mut().zip(vals) {
            *o = v;
        }
    }

    /// The steady state for the given target (voltage or gap), roll speed (configured unit) and heating.
    pub fn steady_state(&self, target: SteadyTarget, roll_speed: f64, heating: f64) -> Result<DynamicSteadyState> {
        steady::solve(self, target, roll_speed, heating)
    }

    /// The holding state of the actuator at load position `x_l` and load force `f` (N at the load).
    pub fn holding_state(&self, x_l: f64, f_load: f64) -> (Vec<f64>, f64) {
        holding_state(&self.actuator, x_l, f_load)
    }
}

/// Linear interpolation in a table with increasing `xs` (clamped at the ends).
pub(crate) fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    if x <= xs[0] {
        return ys[0];
    }
    let n = xs.len();
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let k = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let f = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    ys[k - 1] + f * (ys[k] - ys[k - 1])
}

impl Plant for DynamicLine {
    fn n_inputs(&self) -> usize {
        3
    }
    fn n_outputs(&self) -> usize {
        OUTPUTS.len()
    }
    fn n_states(&self) -> usize {
        self.xbuf.len()
    }
    fn state(&self) -> &[f64] {
        &self.xbuf
    }
    fn time(&self) -> f64 {
        self.core.time
    }
    /// `None` restores the initial state of [`DynamicLine::new`]; `Some(x0)` sets the actuator, roll speed,
    /// gap and roll temperatures, the heated line from its segment temperatures and the sensor density.
    fn reset(&mut self, x0: Option<&[f64]>) -> cefas_lti::Result<()> {
        match x0 {
            None => {
                self.core = self.initial.clone();
                self.warnings = Default::default();
                self.refresh_state();
                Ok(())
            }
            Some(x) => {
                if x.len() != self.xbuf.len() {
                    return Err(LtiError::dim("x0", self.xbuf.len(), x.len()));
                }
                cefas_lti::error::check_finite("x0", x)?;
                let n_a = self.actuator.n_states();
                let n_l = self.p.thermal.linear_cells;
                let solidus = self.p.strip.solidus_k;
                for (k, &t) in x[n_a + 1..n_a + 3 + n_l].iter().enumerate() {
                    if !(t > 0.0 && t < solidus) {
                        return Err(LtiError::invalid(
                            "x0",
                            format!(
                                "temperature state {} = {t} K outside (0, solidus {solidus} K)",
                                n_a + 1 + k
                            ),
                        ));
                    }
                }
                let rho = x[n_a + 3 + n_l];
                if !(rho > 0.0 && rho <= 1.0) {
                    return Err(LtiError::invalid("x0", format!("sensor density {rho} outside (0, 1]")));
                }
                self.core.act.reset(Some(&x[..n_a]))?;
                self.core.omega_r = x[n_a].max(0.0);
                self.core.t_g = x[n_a + 1];
                self.core.e_g = self.props.enthalpy(x[n_a + 1]);
                self.core.t_r = x[n_a + 2];
                let seg: Vec<f64> = x[n_a + 3..n_a + 3 + n_l].to_vec();
                let lh = self.core.line.length_m;
                let d = self.core.dist;
                let cell = self.core.line.min_cell_m();
                self.core.line.fill(
                    &self.props,
                    cell,
                    d.entry_density,
                    d.entry_thickness_m,
                    self.core.s_in,
                    |xx| {
                        let j = ((xx / lh * n_l as f64) as usize).min(n_l - 1);
                        seg[j]
                    },
                );
                self.core.t_n = self.core.line.exit_temperature();
                self.core.time = 0.0;
                self.core.s_exit = 0.0;
                self.core.u_last = [0.0; 3];
                self.warnings = Default::default();
                self.settle_gap().map_err(LtiError::from)?;
                self.core.fifo.fill(0.0, rho);
                self.core.rho_sensor = rho;
                self.reset_energy();
                self.refresh_state();
                Ok(())
            }
        }
    }
    fn step(&mut self, u: &[f64], dt: f64) -> cefas_lti::Result<()> {
        self.advance(u, dt).map_err(LtiError::from)
    }
    fn output(&self, y: &mut [f64]) {
        self.outputs(y);
    }
    fn output_names(&self) -> Vec<String> {
        OUTPUTS.iter().map(|(n, _)| n.to_string()).collect()
    }
}
