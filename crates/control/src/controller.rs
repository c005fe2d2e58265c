//! The controller contract shared by PID, LQG and learned policies.
//!
//! A [`Controller`] runs at a fixed sample time chosen at construction. At each sample the closed-loop simulator
//! calls [`Controller::update`] with the time, the reference and the measurement; the controller writes its
//! control signal. After the actuator limits are applied, the simulator reports the input actually applied
//! through [`Controller::applied`], which anti-windup schemes use. Implementations allocate nothing in `update`.

/// A sampled-data controller.
pub trait Controller {
    /// Number of measurements the controller reads.
    fn n_measurements(&self) -> usize;
    /// Number of control signals it writes.
    fn n_controls(&self) -> usize;
    /// Sample time in seconds.
    fn sample_time(&self) -> f64;
    /// Returns the controller to its initial state (integrators and filters cleared).
    fn reset(&mut self);
    /// Computes the control signal `u` at time `t` from the reference `r` and the measurement `y`.
    fn update(&mut self, t: f64, r: &[f64], y: &[f64], u: &mut [f64]);
    /// Tells the controller the input actually applied after saturation (default: ignored).
    fn applied(&mut self, _u_applied: &[f64]) {}
    /// A short name for tables and legends.
    fn name(&self) -> String;
}
