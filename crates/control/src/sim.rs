//! The sampled-data closed-loop simulator.
//!
//! At each sample `t_k = k Ts` the simulator reads the plant outputs, adds output disturbances and Gaussian
//! measurement noise (seeded RNG), evaluates the references, asks the [`Controller`] for `u_k`, limits it to the
//! actuator range, reports the applied input back to the controller ([`Controller::applied`], used by
//! anti-windup), adds input (load) disturbances and advances the [`Plant`] over `Ts` with the input held
//! (zero-order hold), in `substeps` equal sub-intervals. The recorded trajectories hold the true outputs, the
//! measurements, the commanded and the applied inputs; [`SimResult`] computes IAE, ISE, ITAE, control effort,
//! step information and the tracking figures per loop ([`crate::metrics`]).
//!
//! This is the one closed loop of cefas: the simulator, `cefas evaluate`, the RL evaluation, `cefas compare` and
//! the report all run through [`simulate`]. What the controller measures is chosen by
//! [`SimOptions::measured_outputs`] (plant output indices) and scaled by [`SimOptions::output_gain`] (e.g. Pa to
//! MPa); a run stops early, marked [`SimResult::terminated`], when a measured output leaves
//! [`SimOptions::stop_band`] or is not finite (a diverging loop says where it diverged instead of filling the
//! record with infinities). A plant's own typed error (a refused bite with its figures, say) reaches the caller
//! as [`ControlError::Lti`] holding [`cefas_lti::LtiError::Plant`], whose source is the plant crate's error.
//!
//! [`closed_loop`] builds `C G / (1 + C G)` and [`closed_loop_step_info`] its step characteristics with the LTI
//! core's step response and `stepinfo`, for table 5.2.

use cefas_lti::response::stepinfo::{stepinfo_data, StepInfo, StepInfoOptions};
use cefas_lti::{Plant, Tf};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::controller::Controller;
use crate::error::{ControlError, Result};
use crate::metrics::{self, ErrorIntegrals, TrackingMetrics};
use crate::pid::PidGains;
use crate::reference::Reference;

/// Settings of a closed-loop simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimOptions {
    /// Final time in seconds.
    pub t_final: f64,
    /// Lower actuator limits, one per plant input (empty: none).
    pub u_min: Vec<f64>,
    /// Upper actuator limits, one per plant input (empty: none).
    pub u_max: Vec<f64>,
    /// Standard deviation of the measurement noise per output (empty: none).
    pub noise_std: Vec<f64>,
    /// Input (load) disturbances added to the applied input, one per plant input (empty: none).
    pub input_disturbance: Vec<Reference>,
    /// Output disturbances added to the measured outputs (empty: none).
    pub output_disturbance: Vec<Reference>,
    /// Plant integration sub-steps per controller sample (>= 1).
    pub substeps: usize,
    /// Initial plant state (None: the plant's default).
    pub x0: Option<Vec<f64>>,
    /// Whether to record the plant state at every sample in [`SimResult::x`].
    pub record_states: bool,
    /// Plant outputs the controller measures, in its measurement order (empty: every plant output).
    pub measured_outputs: Vec<usize>,
    /// Gain applied to each measured output before anything else (unit conversion, e.g. 1e-6 for Pa to MPa;
    /// empty: 1).
    pub output_gain: Vec<f64>,
    /// Band `[lo, hi]` per measured output: the run stops (terminated) at the first sample whose true
    /// (scaled) output is outside (empty: no band; a non-finite output always stops the run).
    pub stop_band: Vec<[f64; 2]>,
}

impl SimOptions {
    /// A simulation to `t_final` without limits, noise or disturbances.
    pub fn new(t_final: f64) -> Self {
        SimOptions {
            t_final,
            u_min: vec![],
            u_max: vec![],
            noise_std: vec![],
            input_disturbance: vec![],
            output_disturbance: vec![],
            substeps: 1,
            x0: None,
            record_states: false,
            measured_outputs: vec![],
            output_gain: vec![],
            stop_band: vec![],
        }
    }

    /// Measures plant output `index` only, scaled by `gain`.
    pub fn measure(mut self, index: usize, gain: f64) -> Self {
        self.measured_outputs = vec![index];
        self.output_gain = vec![gain];
        self
    }

    /// Stops the run when the (single) measured output leaves `[lo, hi]`.
    pub fn stop_outside(mut self, lo: f64, hi: f64) -> Self {
        self.stop_band = vec![[lo, hi]];
        self
    }

    /// Sets symmetric or asymmetric limits for a single-input plant.
    pub fn limits(mut self, u_min: f64, u_max: f64) -> Self {
        self.u_min = vec![u_min];
        self.u_max = vec![u_max];
        self
    }
}

/// Trajectories of a closed-loop simulation; `y[i][k]` is measured output `i` (scaled, without noise) at sample
/// `k`. This is the one trajectory type of cefas: every closed-loop figure is computed from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimResult {
    /// Sample times.
    pub t: Vec<f64>,
    /// References per loop.
    pub r: Vec<Vec<f64>>,
    /// True plant outputs.
    pub y: Vec<Vec<f64>>,
    /// Measured outputs (with noise and output disturbance).
    pub y_meas: Vec<Vec<f64>>,
    /// Controller outputs before the actuator limits.
    pub u_cmd: Vec<Vec<f64>>,
    /// Inputs applied to the plant (limited, plus input disturbance).
    pub u: Vec<Vec<f64>>,
    /// Whether the actuator limit was active at each sample (any input).
    pub saturated: Vec<bool>,
    /// Plant states per sample, `x[k]` (empty unless [`SimOptions::record_states`]).
    pub x: Vec<Vec<f64>>,
    /// The run stopped early: a measured output left its stop band or was not finite at the last sample
    /// (whose inputs repeat the previous ones, as nothing was applied after it).
    pub terminated: bool,
    /// Controller samples of the planned run after the first (`t_final / Ts`), whether or not it terminated.
    pub horizon: usize,
}

impl SimResult {
    /// IAE, ISE, ITAE and control effort of loop `i` (reference `i` against true output `i`, input `i`).
    pub fn error_integrals(&self, i: usize) -> Result<ErrorIntegrals> {
        let ui = i.min(self.u.len().saturating_sub(1));
        self.check_loop(i)?;
        metrics::error_integrals(&self.t, &self.r[i], &self.y[i], &self.u[ui])
    }

    /// Step information (the LTI core's `stepinfo` on the samples) of output `i` from its first sample towards
    /// the final reference value.
    pub fn step_info(&self, i: usize) -> Result<StepInfo> {
        self.check_loop(i)?;
        let y0 = self.y[i][0];
        let yf = *self.r[i].last().unwrap_or(&0.0);
        Ok(stepinfo_data(&self.t, &self.y[i], yf, y0, &StepInfoOptions::default())?)
    }

    /// The tracking figures of loop `i` ([`metrics::tracking_metrics`]).
    pub fn tracking(&self, i: usize) -> Result<TrackingMetrics> {
        metrics::tracking_metrics(self, i)
    }

    /// Fraction of samples with an active actuator limit.
    pub fn saturation_fraction(&self) -> f64 {
        if self.saturated.is_empty() {
            0.0
        } else {
            self.saturated.iter().filter(|&&s| s).count() as f64 / self.saturated.len() as f64
        }
    }

    fn check_loop(&self, i: usize) -> Result<()> {
        if i >= self.r.len() || i >= self.y.len() {
            return Err(ControlError::invalid(
                "loop",
                i,
                format!("only {} loops", self.r.len().min(self.y.len())),
            ));
        }
        Ok(())
    }
}

/// Runs `ctrl` on `plant` following `refs` (one per controller reference input).
pub fn simulate<P: Plant + ?Sized, C: Controller + ?Sized>(
    plant: &mut P,
    ctrl: &mut C,
    refs: &[Reference],
    opts: &SimOptions,
    rng: &mut impl Rng,
) -> Result<SimResult> {
    let ts = ctrl.sample_time();
    if !(ts.is_finite() && ts > 0.0) {
        return Err(ControlError::invalid("controller.sample_time", ts, "must be positive"));
    }
    if !(opts.t_final.is_finite() && opts.t_final >= 0.0) {
        return Err(ControlError::invalid(
            "t_final",
            opts.t_final,
            "must be finite and >= 0",
        ));
    }
    if opts.substeps == 0 {
        return Err(ControlError::invalid("substeps", 0, "must be >= 1"));
    }
    let nu = plant.n_inputs();
    let n_plant_out = plant.n_outputs();
    let measured: Vec<usize> = if opts.measured_outputs.is_empty() {
        (0..n_plant_out).collect()
    } else {
        opts.measured_outputs.clone()
    };
    if let Some(&bad) = measured.iter().find(|&&i| i >= n_plant_out) {
        return Err(ControlError::invalid(
            "measured_outputs",
            bad,
            format!("the plant has {n_plant_out} outputs"),
        ));
    }
    let ny = measured.len();
    if ctrl.n_controls() != nu {
        return Err(ControlError::DimensionMismatch {
            what: "controller outputs vs plant inputs".into(),
            expected: nu,
            found: ctrl.n_controls(),
        });
    }
    if ctrl.n_measurements() != ny {
        return Err(ControlError::DimensionMismatch {
            what: "controller measurements vs plant outputs".into(),
            expected: ny,
            found: ctrl.n_measurements(),
        });
    }
    for (name, v, n) in [
        ("u_min", opts.u_min.len(), nu),
        ("u_max", opts.u_max.len(), nu),
        ("noise_std", opts.noise_std.len(), ny),
        ("input_disturbance", opts.input_disturbance.len(), nu),
        ("output_disturbance", opts.output_disturbance.len(), ny),
        ("output_gain", opts.output_gain.len(), ny),
        ("stop_band", opts.stop_band.len(), ny),
    ] {
        if v != 0 && v != n {
            return Err(ControlError::DimensionMismatch {
                what: name.into(),
                expected: n,
                found: v,
            });
        }
    }
    for (i, s) in opts.noise_std.iter().enumerate() {
        if !(s.is_finite() && *s >= 0.0) {
            return Err(ControlError::invalid(
                format!("noise_std[{i}]"),
                s,
                "must be finite and >= 0",
            ));
        }
    }
    for (i, g) in opts.output_gain.iter().enumerate() {
        if !(g.is_finite() && *g != 0.0) {
            return Err(ControlError::invalid(
                format!("output_gain[{i}]"),
                g,
                "must be finite and nonzero",
            ));
        }
    }
    for (i, [lo, hi]) in opts.stop_band.iter().enumerate() {
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return Err(ControlError::invalid(
                format!("stop_band[{i}]"),
                format!("[{lo}, {hi}]"),
                "needs lo < hi",
            ));
        }
    }
    let steps = opts.t_final / ts + 1e-9;
    if steps >= MAX_SAMPLES as f64 {
        return Err(ControlError::invalid(
            "t_final",
            opts.t_final,
            format!(
                "t_final / Ts = {steps:.3e} samples: more than the limit {MAX_SAMPLES:e} (use a longer sample time or a shorter run)"
            ),
        ));
    }
    for r in refs
        .iter()
        .chain(&opts.input_disturbance)
        .chain(&opts.output_disturbance)
    {
        r.validate()?;
    }
    plant.reset(opts.x0.as_deref())?;
    ctrl.reset();
    let n = steps.floor() as usize + 1;
    let nr = refs.len();
    let mut res = SimResult {
        t: Vec::with_capacity(n),
        r: vec![Vec::with_capacity(n); nr],
        y: vec![Vec::with_capacity(n); ny],
        y_meas: vec![Vec::with_capacity(n); ny],
        u_cmd: vec![Vec::with_capacity(n); nu],
        u: vec![Vec::with_capacity(n); nu],
        saturated: Vec::with_capacity(n),
        x: Vec::with_capacity(if opts.record_states { n } else { 0 }),
        terminated: false,
        horizon: n - 1,
    };
    let normal = Normal::new(0.0, 1.0).map_err(|e| ControlError::invalid("noise", 1.0, e.to_string()))?;
    let mut y_plant = vec![0.0; n_plant_out];
    let mut y = vec![0.0; ny];
    let mut ym = vec![0.0; ny];
    let mut r = vec![0.0; nr];
    let mut u = vec![0.0; nu];
    let mut ua = vec![0.0; nu];
    let mut up = vec![0.0; nu];
    let dt = ts / opts.substeps as f64;
    for k in 0..n {
        let t = k as f64 * ts;
        plant.output(&mut y_plant);
        let mut stop = false;
        for (i, &j) in measured.iter().enumerate() {
            y[i] = y_plant[j] * opts.output_gain.get(i).copied().unwrap_or(1.0);
            let out_of_band = opts.stop_band.get(i).is_some_and(|[lo, hi]| y[i] < *lo || y[i] > *hi);
            if !y[i].is_finite() || out_of_band {
                stop = true;
            }
        }
        if stop {
            // The sample where the loop left its band is recorded as measured, with the last inputs.
            res.terminated = true;
            for (j, rf) in refs.iter().enumerate() {
                r[j] = rf.value(t);
            }
            let x = opts.record_states.then(|| plant.state());
            res.record(t, &r, &y, &y, &u, &up, false, x);
            break;
        }
        for i in 0..ny {
            let mut m = y[i];
            if let Some(d) = opts.output_disturbance.get(i) {
                m += d.value(t);
            }
            if let Some(&s) = opts.noise_std.get(i) {
                if s > 0.0 {
                    m += s * normal.sample(rng);
                }
            }
            ym[i] = m;
        }
        for (j, rf) in refs.iter().enumerate() {
            r[j] = rf.value(t);
        }
        ctrl.update(t, &r, &ym, &mut u);
        let mut sat = false;
        for j in 0..nu {
            let lo = opts.u_min.get(j).copied().unwrap_or(f64::NEG_INFINITY);
            let hi = opts.u_max.get(j).copied().unwrap_or(f64::INFINITY);
            ua[j] = if u[j].is_nan() { u[j] } else { u[j].clamp(lo, hi) };
            if ua[j] != u[j] {
                sat = true;
            }
        }
        ctrl.applied(&ua);
        for j in 0..nu {
            up[j] = ua[j] + opts.input_disturbance.get(j).map(|d| d.value(t)).unwrap_or(0.0);
        }
        let x = opts.record_states.then(|| plant.state());
        res.record(t, &r, &y, &ym, &u, &up, sat, x);
        if k + 1 < n {
            for _ in 0..opts.substeps {
                plant.step(&up, dt)?;
            }
        }
    }
    Ok(res)
}

impl SimResult {
    /// Appends one controller sample to every record.
    fn record(
        &mut self,
        t: f64,
        r: &[f64],
        y: &[f64],
        ym: &[f64],
        u_cmd: &[f64],
        u: &[f64],
        sat: bool,
        x: Option<&[f64]>,
    ) {
        self.t.push(t);
        for (rec, v) in self.r.iter_mut().zip(r) {
            rec.push(*v);
        }
        for (i, (yi, ymi)) in y.iter().zip(ym).enumerate() {
            self.y[i].push(*yi);
            self.y_meas[i].push(*ymi);
        }
        for (j, (uc, ua)) in u_cmd.iter().zip(u).enumerate() {
            self.u_cmd[j].push(*uc);
            self.u[j].push(*ua);
        }
        self.saturated.push(sat);
        if let Some(x) = x {
            self.x.push(x.to_vec());
        }
    }
}

/// The closed loop `T = C G / (1 + C G)` of a plant and a PID (unity negative feedback).
pub fn closed_loop(plant: &Tf, c: &PidGains) -> Result<Tf> {
    let ct = c.to_tf()?;
    let l = ct.series(plant)?;
    Ok(l.feedback(&Tf::gain(1.0)?, -1.0)?)
}

/// Most controller samples one run may have (10 million: about 1 GB of records).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Step response of a continuous-time, proper transfer function on `n` uniform samples of `[0, t_final]`
/// (the LTI core's exact step response, [`cefas_lti::response::time::step_tf`]). Returns `(t, y)`.
pub fn tf_step(g: &Tf, t_final: f64, n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    if n < 2 {
        return Err(ControlError::invalid("n", n, "need at least 2 samples"));
    }
    if !(t_final.is_finite() && t_final > 0.0) {
        return Err(ControlError::invalid("t_final", t_final, "must be positive"));
    }
    if !g.is_proper() {
        return Err(ControlError::invalid(
            "model",
            g,
            "an improper model has no step response",
        ));
    }
    let dt = t_final / (n - 1) as f64;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let r = cefas_lti::response::time::step_tf(g, &t)?;
    Ok((t, r.y[0].clone()))
}

/// A time horizon long enough for the step response of a stable model: about 8 time constants of the slowest
/// pole (at least 10 periods of the slowest oscillation scaled the same way), and 1 s if the model is static.
pub fn settle_horizon(g: &Tf) -> Result<f64> {
    let p = g.poles()?;
    let mut slow = f64::INFINITY;
    for z in &p {
        let a = -z.re;
        if a <= 0.0 {
            return Err(ControlError::invalid(
                "model",
                g,
                "unstable or marginally stable: no settling horizon",
            ));
        }
        slow = slow.min(a);
    }
    if slow.is_infinite() {
        return Ok(1.0);
    }
    Ok(9.0 / slow)
}

/// Closed-loop step characteristics of a PID on a plant (unity feedback), or `None` if the loop is unstable.
pub fn closed_loop_step_info(plant: &Tf, c: &PidGains, n: usize) -> Result<Option<StepInfo>> {
    let t = closed_loop(plant, c)?;
    if !t.is_stable()? {
        return Ok(None);
    }
    let tf_ = settle_horizon(&t)?;
    let (tt, y) = tf_step(&t, tf_, n)?;
    let yf = t.dc_gain();
    Ok(Some(stepinfo_data(&tt, &y, yf, 0.0, &StepInfoOptions::default())?))
}
