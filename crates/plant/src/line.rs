//! The coupled line: voltage -> actuator -> roll gap `h_f = h_e - x_L` -> hot rolling -> pressure.
//!
//! The thesis couples one way (section 4.2): the actuator's load position closes the gap and the roll force
//! does not act back on the actuator ([`Coupling::OneWay`]). [`Coupling::TwoWay`] feeds the integrated roll
//! force back as the external load force of the actuator's load mass, held over `coupling_substep_s`; it
//! shows that the thesis' actuator (stall force about 1.4 kN at 10 V) cannot hold the MN roll forces of the
//! one-way model.
//!
//! The output is one selectable rolling quantity ([`LineOutput`], mean roll pressure by default) times
//! `output_gain` (1e-6: Pa -> MPa). Disturbance hooks: [`Line::set_entry_thickness`], [`Line::set_friction`];
//! measurement noise: [`Line::measure`] adds Gaussian noise of [`Line::set_noise_std`] to the output.
//! A gap the rolls cannot take (bite angle beyond `atan mu`) or a closed gap stops the step with an error.

use cefas_lti::{LtiError, Plant};
use rand::Rng;

use crate::actuator::{Actuator, ActuatorPlant};
use crate::error::{PlantError, Result};
use crate::params::{Coupling, LineOutput, LineParams, PlantParams};
use crate::rolling::{RollingModel, RollingState};

/// The coupled actuator + rolling line as a [`Plant`] (one input: voltage; one output: the selected quantity).
#[derive(Debug, Clone)]
pub struct Line {
    act: ActuatorPlant,
    rolling: RollingModel,
    settings: LineParams,
    state: RollingState,
    noise_std: f64,
    gap_reference: f64,
}

impl Line {
    /// The line from a full parameter set.
    pub fn new(p: &PlantParams) -> Result<Self> {
        p.validate()?;
        let act = Actuator::new(p.line.actuator_model, &p.actuator)?;
        let rolling = RollingModel::new(p.rolling.clone())?;
        Self::from_parts(act, rolling, p.line.clone())
    }

    /// The line from its parts.
    pub fn from_parts(act: Actuator, rolling: RollingModel, settings: LineParams) -> Result<Self> {
        settings.validate(act.params())?;
        let plant = ActuatorPlant::new(act, settings.initial_position_m)?;
        let gap_reference = rolling.params().entry_thickness_m;
        let state = rolling.solve_exit(gap_reference - settings.initial_position_m)?;
        let mut line = Line {
            act: plant,
            rolling,
            settings,
            state,
            noise_std: 0.0,
            gap_reference,
        };
        line.refresh()?;
        Ok(line)
    }

    fn refresh(&mut self) -> Result<()> {
        self.state = self.rolling.solve_exit(self.gap())?;
        Ok(())
    }

    /// The simulated actuator.
    pub fn actuator(&self) -> &ActuatorPlant {
        &self.act
    }

    /// The rolling model.
    pub fn rolling(&self) -> &RollingModel {
        &self.rolling
    }

    /// The line settings.
    pub fn settings(&self) -> &LineParams {
        &self.settings
    }

    /// Every rolling quantity at the current gap.
    pub fn rolling_state(&self) -> &RollingState {
        &self.state
    }

    /// Load position `x_L` (m).
    pub fn position(&self) -> f64 {
        self.act.position()
    }

    /// Roll gap `h_f = h_e - x_L` (m), with `h_e` the nominal entry thickness of the parameters: an
    /// entry-thickness disturbance changes the strip, not the roll position.
    pub fn gap(&self) -> f64 {
        self.gap_reference - self.act.position()
    }

    /// The gap reference `h_e` (m): the nominal entry thickness, `gap = h_e - x_L`.
    pub fn gap_reference(&self) -> f64 {
        self.gap_reference
    }

    /// Selects the output quantity.
    pub fn set_output(&mut self, output: LineOutput) {
        self.settings.output = output;
    }

    /// Disturbance: a new entry thickness of the strip (m), effective immediately; the gap keeps its
    /// reference, so the draft changes by the same amount.
    pub fn set_entry_thickness(&mut self, h_e: f64) -> Result<()> {
        let old = self.rolling.clone();
        self.rolling.set_entry_thickness(h_e)?;
        if let Err(e) = self.refresh() {
            self.rolling = old;
            return Err(e);
        }
        Ok(())
    }

    /// Disturbance: a new friction coefficient, effective immediately.
    pub fn set_friction(&mut self, mu: f64) -> Result<()> {
        let old = self.rolling.clone();
        self.rolling.set_friction(mu)?;
        if let Err(e) = self.refresh() {
            self.rolling = old;
            return Err(e);
        }
        Ok(())
    }

    /// Standard deviation of the measurement noise added by [`Line::measure`] (output units).
    pub fn set_noise_std(&mut self, std: f64) -> Result<()> {
        if !(std.is_finite() && std >= 0.0) {
            return Err(PlantError::param("noise_std", std, "must be finite and not negative"));
        }
        self.noise_std = std;
        Ok(())
    }

    /// The output plus zero-mean Gaussian noise (Box-Muller on `rng`).
    pub fn measure(&self, rng: &mut impl Rng, y: &mut [f64]) {
        self.output(y);
        if self.noise_std > 0.0 {
            for v in y.iter_mut() {
                let u1: f64 = 1.0 - rng.random::<f64>();
                let u2: f64 = rng.random::<f64>();
                *v += self.noise_std * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
            }
        }
    }

    /// The selected quantity of a rolling state, in SI units (before the gain).
    pub fn quantity(&self, s: &RollingState, position: f64) -> f64 {
        select(self.settings.output, s, position)
    }

    /// The line output (with gain) for the load at `position` (static map; used by trim and linearization).
    pub fn output_at_position(&self, position: f64) -> Result<f64> {
        let s = self.rolling.solve_exit(self.gap_reference - position)?;
        Ok(self.settings.output_gain * select(self.settings.output, &s, position))
    }

    /// Applied voltage of the last step.
    pub fn applied_voltage(&self) -> f64 {
        self.act.applied_voltage()
    }

    fn step_inner(&mut self, u: f64, dt: f64) -> cefas_lti::Result<()> {
        match self.settings.coupling {
            Coupling::OneWay => {
                self.act.set_load_force(0.0)?;
                self.act.step(&[u], dt)?;
                self.refresh()?;
            }
            Coupling::TwoWay => {
                let k = (dt / self.settings.coupling_substep_s).ceil().max(1.0) as usize;
                let h = dt / k as f64;
                for _ in 0..k {
                    self.act.set_load_force(self.state.force_integrated)?;
                    self.act.step(&[u], h)?;
                    self.refresh()?;
                }
            }
        }
        Ok(())
    }
}

/// A rolling quantity by name.
pub fn select(output: LineOutput, s: &RollingState, position: f64) -> f64 {
    match output {
        LineOutput::MeanPressure => s.mean_pressure,
        LineOutput::PeakPressure => s.peak_pressure,
        LineOutput::RollForce => s.force_integrated,
        LineOutput::Torque => s.torque,
        LineOutput::Power => s.power,
        LineOutput::Position => position,
        LineOutput::ExitBranchBitePressure => s.exit_branch_bite_pressure,
    }
}

impl Plant for Line {
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        1
    }
    fn n_states(&self) -> usize {
        self.act.n_states()
    }
    fn state(&self) -> &[f64] {
        self.act.state()
    }
    fn time(&self) -> f64 {
        self.act.time()
    }
    fn reset(&mut self, x0: Option<&[f64]>) -> cefas_lti::Result<()> {
        self.act.reset(x0)?;
        self.refresh().map_err(LtiError::from)
    }
    fn step(&mut self, u: &[f64], dt: f64) -> cefas_lti::Result<()> {
        if u.len() != 1 {
            return Err(LtiError::dim("u", 1, u.len()));
        }
        self.step_inner(u[0], dt)
    }
    fn output(&self, y: &mut [f64]) {
        if let Some(v) = y.first_mut() {
            *v = self.settings.output_gain * select(self.settings.output, &self.state, self.act.position());
        }
    }
    fn output_names(&self) -> Vec<String> {
        vec![self.settings.output.name().to_string()]
    }
}
