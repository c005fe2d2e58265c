//! Wrappers that let the one closed loop ([`crate::simulate`]) run scenarios on a multi-input plant:
//!
//! - [`ScheduledPlant`]: a plant whose controller drives a subset of its inputs while the others follow
//!   prescribed signals of time (a roll-speed ramp, say), and on which timed events act (a disturbance
//!   schedule: at `t_i` a closure changes the plant, e.g. `DynamicLine::set_disturbances`). Events and
//!   driven inputs are evaluated at the plant's own time ([`Plant::time`]), before each integration step, so a
//!   run with sub-steps sees an event at the first sub-step starting at or after its time; a reset replays the
//!   schedule from the start.
//! - [`DeviationController`]: runs a controller designed on a linearization in deviation variables,
//!   `δy = y - y₀`, `δr = r - y₀`, `u = u₀ + g ⊙ δu` (the applied input reported back as
//!   `(u_a - u₀) / g`), for controllers that carry no operating point of their own ([`crate::mpc::Mpc`],
//!   [`crate::decouple::DecentralizedPid`]).
//!
//! Neither allocates per sample.

use cefas_lti::Plant;

use crate::controller::Controller;
use crate::error::{ControlError, Result};
use crate::reference::Reference;

/// A timed change of a plant (see [`ScheduledPlant`]).
pub struct PlantEvent<P> {
    /// Plant time at which it acts (s).
    pub t: f64,
    /// What it does, for records and legends.
    pub label: String,
    /// The change; its error stops the run (through [`Plant::step`]).
    pub apply: Box<dyn FnMut(&mut P) -> cefas_lti::Result<()>>,
}

impl<P> std::fmt::Debug for PlantEvent<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlantEvent")
            .field("t", &self.t)
            .field("label", &self.label)
            .finish_non_exhaustive()
    }
}

/// A plant with some inputs driven by signals of time and a schedule of events (module documentation).
/// Input `j` of the wrapper is input `controlled[j]` of the inner plant.
#[derive(Debug)]
pub struct ScheduledPlant<P> {
    inner: P,
    controlled: Vec<usize>,
    driven: Vec<(usize, Reference)>,
    events: Vec<PlantEvent<P>>,
    next_event: usize,
    u_full: Vec<f64>,
}

impl<P: Plant> ScheduledPlant<P> {
    /// Wraps `inner`; the controller drives the inner inputs `controlled` (in that order), every other inner
    /// input must appear once in `driven` with its signal. Events are sorted by time.
    pub fn new(
        inner: P,
        controlled: Vec<usize>,
        driven: Vec<(usize, Reference)>,
        mut events: Vec<PlantEvent<P>>,
    ) -> Result<Self> {
        let n = inner.n_inputs();
        let mut seen = vec![false; n];
        for &i in controlled.iter().chain(driven.iter().map(|(i, _)| i)) {
            if i >= n || std::mem::replace(&mut seen[i], true) {
                return Err(ControlError::invalid(
                    "scheduled_plant.inputs",
                    i,
                    format!("each of the plant's {n} inputs must be controlled or driven exactly once"),
                ));
            }
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(ControlError::invalid(
                "scheduled_plant.inputs",
                i,
                "input neither controlled nor driven",
            ));
        }
        for (_, r) in &driven {
            r.validate()?;
        }
        if let Some(e) = events.iter().find(|e| !e.t.is_finite()) {
            return Err(ControlError::invalid(
                format!("event `{}`.t", e.label),
                e.t,
                "must be finite",
            ));
        }
        events.sort_by(|a, b| a.t.total_cmp(&b.t));
        Ok(ScheduledPlant {
            inner,
            controlled,
            driven,
            events,
            next_event: 0,
            u_full: vec![0.0; n],
        })
    }

    /// The inner plant.
    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// The event times and labels.
    pub fn events(&self) -> impl Iterator<Item = (f64, &str)> {
        self.events.iter().map(|e| (e.t, e.label.as_str()))
    }

    /// The inner plant's full input vector of the last step (controlled and driven).
    pub fn full_input(&self) -> &[f64] {
        &self.u_full
    }
}

impl<P: Plant> Plant for ScheduledPlant<P> {
    fn n_inputs(&self) -> usize {
        self.controlled.len()
    }
    fn n_outputs(&self) -> usize {
        self.inner.n_outputs()
    }
    fn n_states(&self) -> usize {
        self.inner.n_states()
    }
    fn state(&self) -> &[f64] {
        self.inner.state()
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn reset(&mut self, x0: Option<&[f64]>) -> cefas_lti::Result<()> {
        self.next_event = 0;
        self.inner.reset(x0)
    }
    fn step(&mut self, u: &[f64], dt: f64) -> cefas_lti::Result<()> {
        let t = self.inner.time();
        // an event acts at the first step starting at or after its time (within rounding of the time grid)
        let tol = 1e-9 * dt.abs().max(1e-12) + 1e-12 * t.abs();
        while let Some(e) = self.events.get_mut(self.next_event) {
            if e.t > t + tol {
                break;
            }
            (e.apply)(&mut self.inner)?;
            self.next_event += 1;
        }
        if u.len() != self.controlled.len() {
            return Err(cefas_lti::LtiError::dim("u", self.controlled.len(), u.len()));
        }
        for (j, &i) in self.controlled.iter().enumerate() {
            self.u_full[i] = u[j];
        }
        for (i, r) in &self.driven {
            // the same rounding allowance: the plant's clock sums the steps (10 x 0.1 s is 0.9999999999999999 s)
            self.u_full[*i] = r.value(t + tol);
        }
        self.inner.step(&self.u_full, dt)
    }
    fn output(&self, y: &mut [f64]) {
        self.inner.output(y)
    }
    fn output_names(&self) -> Vec<String> {
        self.inner.output_names()
    }
}

/// A controller designed in deviation variables run about an operating point `(u₀, y₀)` (module
/// documentation).
#[derive(Debug, Clone)]
pub struct DeviationController<C> {
    inner: C,
    u0: Vec<f64>,
    y0: Vec<f64>,
    dr: Vec<f64>,
    dy: Vec<f64>,
    du: Vec<f64>,
    gain: Vec<f64>,
}

impl<C: Controller> DeviationController<C> {
    /// Wraps `inner` about `u0` (one per control) and `y0` (one per measurement, also subtracted from the
    /// references).
    pub fn new(inner: C, u0: Vec<f64>, y0: Vec<f64>) -> Result<Self> {
        for (what, v, n) in [("u0", &u0, inner.n_controls()), ("y0", &y0, inner.n_measurements())] {
            if v.len() != n {
                return Err(ControlError::DimensionMismatch {
                    what: format!("operating point {what}"),
                    expected: n,
                    found: v.len(),
                });
            }
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(ControlError::invalid(format!("{what}[{i}]"), x, "must be finite"));
            }
        }
        let (nu, ny) = (u0.len(), y0.len());
        Ok(DeviationController {
            inner,
            u0,
            y0,
            dr: vec![0.0; ny],
            dy: vec![0.0; ny],
            du: vec![0.0; nu],
            gain: vec![1.0; nu],
        })
    }

    /// Scales the inner controller's controls: `u = u₀ + g ⊙ δu` (e.g. 1e3 for a controller designed with a
    /// heating power in kW on a plant taking W); the applied input is reported back as `(u_a - u₀) / g`.
    pub fn with_input_gain(mut self, g: Vec<f64>) -> Result<Self> {
        if g.len() != self.u0.len() {
            return Err(ControlError::DimensionMismatch {
                what: "input gain".into(),
                expected: self.u0.len(),
                found: g.len(),
            });
        }
        if let Some((i, x)) = g.iter().enumerate().find(|(_, x)| !(x.is_finite() && **x != 0.0)) {
            return Err(ControlError::invalid(
                format!("input_gain[{i}]"),
                x,
                "must be finite and nonzero",
            ));
        }
        self.gain = g;
        Ok(self)
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: Controller> Controller for DeviationController<C> {
    fn n_measurements(&self) -> usize {
        self.inner.n_measurements()
    }
    fn n_controls(&self) -> usize {
        self.inner.n_controls()
    }
    fn sample_time(&self) -> f64 {
        self.inner.sample_time()
    }
    fn reset(&mut self) {
        self.inner.reset()
    }
    fn update(&mut self, t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        let ny = self.y0.len();
        for i in 0..ny.min(r.len()).min(y.len()) {
            self.dr[i] = r[i] - self.y0[i];
            self.dy[i] = y[i] - self.y0[i];
        }
        self.inner.update(t, &self.dr, &self.dy, &mut self.du);
        for (j, uj) in u.iter_mut().enumerate().take(self.u0.len()) {
            *uj = self.u0[j] + self.gain[j] * self.du[j];
        }
    }
    fn applied(&mut self, u_applied: &[f64]) {
        for (j, d) in self.du.iter_mut().enumerate() {
            *d = (u_applied.get(j).copied().unwrap_or(self.u0[j]) - self.u0[j]) / self.gain[j];
        }
        self.inner.applied(&self.du);
    }
    fn name(&self) -> String {
        self.inner.name()
    }
}
