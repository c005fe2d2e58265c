//! The simulation contract shared by plant models, the closed-loop simulator and the RL environment.
//!
//! A [`Plant`] is a dynamic system with a state that is advanced over one sample of `dt` seconds with its input
//! held constant (zero-order hold), whose outputs can be read, and that can be reset. Any [`Ss`] model is a plant
//! through [`SsPlant`], which advances exactly with the zoh discretization (cached per `dt`), so an LTI model can
//! stand wherever a plant is expected.

use crate::discretize::zoh_matrices;
use crate::error::{LtiError, Result};
use crate::linalg;
use crate::Ss;

/// A dynamic system advanced sample by sample with the input held.
pub trait Plant {
    /// Number of inputs.
    fn n_inputs(&self) -> usize;
    /// Number of outputs.
    fn n_outputs(&self) -> usize;
    /// Number of states.
    fn n_states(&self) -> usize;
    /// Current state.
    fn state(&self) -> &[f64];
    /// Current time in seconds since the last reset.
    fn time(&self) -> f64;
    /// Resets to `x0`, or to the plant's default initial state when `None`; time restarts at zero.
    fn reset(&mut self, x0: Option<&[f64]>) -> Result<()>;
    /// Advances by `dt` seconds with the input `u` held (zero-order hold).
    fn step(&mut self, u: &[f64], dt: f64) -> Result<()>;
    /// Writes the outputs at the current state into `y` (the feedthrough uses the input last applied).
    fn output(&self, y: &mut [f64]);
    /// Names of the outputs (for tables and plots); defaults to `y0, y1, ...`.
    fn output_names(&self) -> Vec<String> {
        (0..self.n_outputs()).map(|i| format!("y{i}")).collect()
    }
}

/// A boxed plant is a plant, so one loop or environment type can hold whichever plant a registry built.
impl<P: Plant + ?Sized> Plant for Box<P> {
    fn n_inputs(&self) -> usize {
        (**self).n_inputs()
    }
    fn n_outputs(&self) -> usize {
        (**self).n_outputs()
    }
    fn n_states(&self) -> usize {
        (**self).n_states()
    }
    fn state(&self) -> &[f64] {
        (**self).state()
    }
    fn time(&self) -> f64 {
        (**self).time()
    }
    fn reset(&mut self, x0: Option<&[f64]>) -> Result<()> {
        (**self).reset(x0)
    }
    fn step(&mut self, u: &[f64], dt: f64) -> Result<()> {
        (**self).step(u, dt)
    }
    fn output(&self, y: &mut [f64]) {
        (**self).output(y)
    }
    fn output_names(&self) -> Vec<String> {
        (**self).output_names()
    }
}

/// An [`Ss`] model as an exact (zoh) [`Plant`]. Allocation happens only when `dt` changes.
#[derive(Debug, Clone)]
pub struct SsPlant {
    sys: Ss,
    x: Vec<f64>,
    x0: Vec<f64>,
    u_last: Vec<f64>,
    t: f64,
    cache_dt: f64,
    ad: Vec<f64>,
    bd: Vec<f64>,
    scratch: Vec<f64>,
}

impl SsPlant {
    /// Wraps a model; the initial state is zero.
    pub fn new(sys: Ss) -> Self {
        let n = sys.n_states();
        let m = sys.n_inputs();
        SsPlant {
            x: vec![0.0; n],
            x0: vec![0.0; n],
            u_last: vec![0.0; m],
            t: 0.0,
            cache_dt: f64::NAN,
            ad: vec![],
            bd: vec![],
            scratch: vec![0.0; n],
            sys,
        }
    }

    /// The wrapped model.
    pub fn model(&self) -> &Ss {
        &self.sys
    }

    fn ensure_cache(&mut self, dt: f64) -> Result<()> {
        if dt == self.cache_dt {
            return Ok(());
        }
        let n = self.sys.n_states();
        let m = self.sys.n_inputs();
        let (ad, bd) = match self.sys.ts() {
            None => zoh_matrices(self.sys.a(), self.sys.b(), dt)?,
            Some(ts) => {
                if (ts - dt).abs() > 1e-9 * ts {
                    return Err(LtiError::invalid(
                        "dt",
                        format!("a discrete model with ts = {ts} cannot be stepped by {dt}"),
                    ));
                }
                (self.sys.a().clone(), self.sys.b().clone())
            }
        };
        self.ad = (0..n * n).map(|k| ad[(k / n, k % n)]).collect();
        self.bd = (0..n * m).map(|k| bd[(k / m, k % m)]).collect();
        self.cache_dt = dt;
        Ok(())
    }
}

impl Plant for SsPlant {
    fn n_inputs(&self) -> usize {
        self.sys.n_inputs()
    }
    fn n_outputs(&self) -> usize {
        self.sys.n_outputs()
    }
    fn n_states(&self) -> usize {
        self.sys.n_states()
    }
    fn state(&self) -> &[f64] {
        &self.x
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn reset(&mut self, x0: Option<&[f64]>) -> Result<()> {
        match x0 {
            Some(x) => {
                if x.len() != self.x.len() {
                    return Err(LtiError::dim("x0", self.x.len(), x.len()));
                }
                crate::error::check_finite("x0", x)?;
                self.x.copy_from_slice(x);
            }
            None => self.x.copy_from_slice(&self.x0),
        }
        self.u_last.iter_mut().for_each(|u| *u = 0.0);
        self.t = 0.0;
        Ok(())
    }
    fn step(&mut self, u: &[f64], dt: f64) -> Result<()> {
        let m = self.sys.n_inputs();
        if u.len() != m {
            return Err(LtiError::dim("u", m, u.len()));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(LtiError::invalid(
                "dt",
                format!("must be positive and finite, got {dt}"),
            ));
        }
        crate::error::check_finite("u", u)?;
        self.ensure_cache(dt)?;
        let n = self.x.len();
        for i in 0..n {
            let mut s = 0.0;
            for j in 0..n {
                s += self.ad[i * n + j] * self.x[j];
            }
            for j in 0..m {
                s += self.bd[i * m + j] * u[j];
            }
            self.scratch[i] = s;
        }
        self.x.copy_from_slice(&self.scratch);
        self.u_last.copy_from_slice(u);
        self.t += dt;
        Ok(())
    }
    fn output(&self, y: &mut [f64]) {
        let c = self.sys.c();
        let d = self.sys.d();
        for i in 0..self.sys.n_outputs().min(y.len()) {
            let mut s = 0.0;
            for j in 0..self.x.len() {
                s += c[(i, j)] * self.x[j];
            }
            for j in 0..self.u_last.len() {
                s += d[(i, j)] * self.u_last[j];
            }
            y[i] = s;
        }
    }
}

/// Convenience: the matrix product `C x` for a state vector (used by tests and tools).
pub fn output_of(sys: &Ss, x: &[f64]) -> Vec<f64> {
    let xv = linalg::col_vec(x);
    let y = sys.c() * &xv;
    (0..y.nrows()).map(|i| y[(i, 0)]).collect()
}
