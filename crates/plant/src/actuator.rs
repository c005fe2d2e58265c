//! The electric linear actuator (thesis section 3.1.2, table 3.2, script B.1) and its end-stop simulation.
//!
//! **Full model** (script B.1 `Ala`, 7 states `x = [I, omega, theta, v_a, x_a, v_L, x_L]`, `h = l/(2 pi)`):
//!
//! ```text
//! L_a I'   = V - R_a I - K_e omega
//! J omega' = K_t I - D omega - K_m h (h theta - x_a)
//! M_s v_a' = K_m (h theta - x_a) - K_s (x_a - x_L) - C_s (v_a - v_L)
//! M_L v_L' = K_s (x_a - x_L) + C_s (v_a - v_L) - F_ext
//! ```
//!
//! **Reduced model** (script B.1 `Anew`, 5 states `x = [I, theta, omega, x_L, v_L]`): the nut is rigid
//! (`K_m -> inf`, `M_s -> 0`) and the screw spring acts between `h theta` and `x_L`.
//!
//! Outputs: load position `x_L` (m), load velocity `v_L` (m/s) and the force the screw applies to the load
//! (N): `K_s (x_a - x_L) + C_s (v_a - v_L)` (reduced: `K_s (h theta - x_L) + C_s (h omega - v_L)`).
//! The second input column `F_ext` (N, pushing the load back towards `x_L = 0`) is the seam of the two-way
//! coupling; the thesis' one-way line keeps it at zero.
//!
//! **Simulation** ([`ActuatorPlant`]): the voltage is clamped to `+-voltage_limit_v`; the stroke `0..stroke_m`
//! is an end stop on the state: on reaching a stop the load position is held and its velocity zeroed, and the
//! load stays there while the net force pushes into the stop. Both phases are linear, so every interval is
//! integrated exactly with the zero-order-hold matrix exponential ([`cefas_lti::discretize::zoh_matrices`]).
//! Each sample is split into sub-intervals of at most `max_substep_s`; when the end of a sub-interval
//! violates a stop (or a pinned load's force reverses), the event time is located by bisection on the exact
//! solution, the state is switched, and the rest of the sub-interval is re-solved from the event.

use cefas_lti::discretize::zoh_matrices;
use cefas_lti::{linalg, Mat, Plant, Ss, Tf};

use crate::error::{PlantError, Result};
use crate::params::{ActuatorModelKind, ActuatorParams};
use crate::structure::balance_diag;

/// A linear actuator model (full or reduced) with its matrices.
#[derive(Debug, Clone)]
pub struct Actuator {
    kind: ActuatorModelKind,
    params: ActuatorParams,
    a: Mat,
    b2: Mat,
    c: Mat,
    pos: usize,
    vel: usize,
}

/// Names of the three actuator outputs.
pub const OUTPUT_NAMES: [&str; 3] = ["position_m", "velocity_m_per_s", "force_n"];

impl Actuator {
    /// The model of the given kind from validated parameters.
    pub fn new(kind: ActuatorModelKind, p: &ActuatorParams) -> Result<Self> {
        p.validate()?;
        let (la, ra, d, j) = (
            p.inductance_h,
            p.resistance_ohm,
            p.viscous_friction_nm_s_per_rad,
            p.inertia_kg_m2,
        );
        let (ke, kt) = (p.back_emf_v_s_per_rad, p.torque_constant_nm_per_a);
        let (km, ks, ml, ms, cs) = (
            p.motor_stiffness_n_per_m,
            p.screw_stiffness_n_per_m,
            p.load_mass_kg,
            p.screw_mass_kg,
            p.screw_damping_n_s_per_m,
        );
        let h = p.h();
        let (a, b, c, pos, vel) = match kind {
            ActuatorModelKind::Full => {
                let a = vec![
                    vec![-ra / la, -ke / la, 0.0, 0.0, 0.0, 0.0, 0.0],
                    vec![kt / j, -d / j, -h * h * km / j, 0.0, h * km / j, 0.0, 0.0],
                    vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    vec![0.0, 0.0, h * km / ms, -cs / ms, -(ks + km) / ms, cs / ms, ks / ms],
                    vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
                    vec![0.0, 0.0, 0.0, cs / ml, ks / ml, -cs / ml, -ks / ml],
                    vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                ];
                let b = vec![
                    vec![1.0 / la, 0.0],
                    vec![0.0, 0.0],
                    vec![0.0, 0.0],
                    vec![0.0, 0.0],
                    vec![0.0, 0.0],
                    vec![0.0, -1.0 / ml],
                    vec![0.0, 0.0],
                ];
                let c = vec![
                    vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
                    vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                    vec![0.0, 0.0, 0.0, cs, ks, -cs, -ks],
                ];
                (a, b, c, 6, 5)
            }
            ActuatorModelKind::Reduced => {
                let a = vec![
                    vec![-ra / la, 0.0, -ke / la, 0.0, 0.0],
                    vec![0.0, 0.0, 1.0, 0.0, 0.0],
                    vec![kt / j, -h * h * ks / j, -(d + cs * h * h) / j, ks * h / j, cs * h / j],
                    vec![0.0, 0.0, 0.0, 0.0, 1.0],
                    vec![0.0, ks * h / ml, cs * h / ml, -ks / ml, -cs / ml],
                ];
                let b = vec![
                    vec![1.0 / la, 0.0],
                    vec![0.0, 0.0],
                    vec![0.0, 0.0],
                    vec![0.0, 0.0],
                    vec![0.0, -1.0 / ml],
                ];
                let c = vec![
                    vec![0.0, 0.0, 0.0, 1.0, 0.0],
                    vec![0.0, 0.0, 0.0, 0.0, 1.0],
                    vec![0.0, ks * h, cs * h, -ks, -cs],
                ];
                (a, b, c, 3, 4)
            }
        };
        Ok(Actuator {
            kind,
            params: p.clone(),
            a: linalg::from_rows("A", &a)?,
            b2: linalg::from_rows("B", &b)?,
            c: linalg::from_rows("C", &c)?,
            pos,
            vel,
        })
    }

    /// The full 7-state model of script B.1.
    pub fn full(p: &ActuatorParams) -> Result<Self> {
        Self::new(ActuatorModelKind::Full, p)
    }

    /// The reduced 5-state model of script B.1.
    pub fn reduced(p: &ActuatorParams) -> Result<Self> {
        Self::new(ActuatorModelKind::Reduced, p)
    }

    /// Which model.
    pub fn kind(&self) -> ActuatorModelKind {
        self.kind
    }

    /// The parameters.
    pub fn params(&self) -> &ActuatorParams {
        &self.params
    }

    /// Number of states (7 or 5).
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Index of the load position in the state.
    pub fn position_index(&self) -> usize {
        self.pos
    }

    /// Index of the load velocity in the state.
    pub fn velocity_index(&self) -> usize {
        self.vel
    }

    /// State names, in order.
    pub fn state_names(&self) -> Vec<&'static str> {
        match self.kind {
            ActuatorModelKind::Full => vec!["I", "omega", "theta", "v_a", "x_a", "v_L", "x_L"],
            ActuatorModelKind::Reduced => vec!["I", "theta", "omega", "x_L", "v_L"],
        }
    }

    /// The state matrix `A`.
    pub fn a(&self) -> &Mat {
        &self.a
    }

    /// Input matrix with two columns: supply voltage (V) and external load force (N).
    pub fn b_with_load(&self) -> &Mat {
        &self.b2
    }

    /// Output matrix, rows position, velocity, force.
    pub fn c_all(&self) -> &Mat {
        &self.c
    }

    /// Voltage -> (position, velocity, force), three outputs.
    pub fn ss(&self) -> Result<Ss> {
        let b = linalg::sub(&self.b2, 0, self.n_states(), 0, 1);
        Ok(Ss::new(self.a.clone(), b, self.c.clone(), Mat::zeros(3, 1))?)
    }

    /// Voltage -> load position, the SISO model of the thesis.
    pub fn ss_position(&self) -> Result<Ss> {
        Ok(self.ss()?.channel(0, 0)?)
    }

    /// Transfer function voltage -> output `which` (0 position, 1 velocity, 2 force).
    ///
    /// The denominator is `prod (s - lambda_i)` over the eigenvalues of the balanced `A`; the numerator follows
    /// from the Markov parameters `M_k = C A^k B` (computed on the unbalanced matrices, so structural zeros stay
    /// exact): `num_k = sum_{j<=k} a_j M_{k-j}` for `G = num/den`, `den = s^n + a_1 s^{n-1} + ..`. Leading
    /// numerator coefficients below `1e-12` of the magnitude of their terms are cancellation noise and dropped.
    pub fn tf(&self, which: usize) -> Result<Tf> {
        if which > 2 {
            return Err(PlantError::param(
                "output",
                which,
                "must be 0 (position), 1 (velocity) or 2 (force)",
            ));
        }
        let n = self.n_states();
        siso_tf(
            &self.a,
            &linalg::sub(&self.b2, 0, n, 0, 1),
            &linalg::sub(&self.c, which, which + 1, 0, n),
        )
    }

    /// Steady load velocity per volt, from the DC balance of the motor with relaxed springs:
    /// `h K_t / (R_a D + K_t K_e)` (m/s per V).
    pub fn ramp_slope(&self) -> f64 {
        let p = &self.params;
        p.h() * p.torque_constant_nm_per_a
            / (p.resistance_ohm * p.viscous_friction_nm_s_per_rad + p.torque_constant_nm_per_a * p.back_emf_v_s_per_rad)
    }

    /// The rest state with the load at `position` (springs relaxed, everything else zero): an equilibrium at
    /// zero voltage, since position integrates velocity.
    pub fn rest_state(&self, position: f64) -> Vec<f64> {
        let h = self.params.h();
        let mut x = vec![0.0; self.n_states()];
        match self.kind {
            ActuatorModelKind::Full => {
                x[2] = position / h;
                x[4] = position;
                x[6] = position;
            }
            ActuatorModelKind::Reduced => {
                x[1] = position / h;
                x[3] = position;
            }
        }
        x
    }

    /// Force the screw applies to the load at state `x` (N).
    pub fn force(&self, x: &[f64]) -> f64 {
        (0..self.n_states()).map(|j| self.c[(2, j)] * x[j]).sum()
    }

    /// `A` and `B` with the load pinned: position and velocity rows zeroed.
    fn pinned(&self) -> (Mat, Mat) {
        let mut a = self.a.clone();
        let mut b = self.b2.clone();
        for r in [self.pos, self.vel] {
            for j in 0..a.ncols() {
                a[(r, j)] = 0.0;
            }
            for j in 0..b.ncols() {
                b[(r, j)] = 0.0;
            }
        }
        (a, b)
    }
}

/// Strictly proper SISO transfer function of `(A, b, c)` by balanced eigenvalues and Markov parameters.
pub fn siso_tf(a: &Mat, b: &Mat, c: &Mat) -> Result<Tf> {
    let n = a.nrows();
    let d = balance_diag(a);
    let mut ab = a.clone();
    for i in 0..n {
        for j in 0..n {
            ab[(i, j)] = a[(i, j)] * d[j] / d[i];
        }
    }
    let eig = linalg::eigenvalues(&ab)?;
    let den = cefas_lti::poly::from_roots(&eig);
    let mut markov = Vec::with_capacity(n);
    let mut v = b.clone();
    for _ in 0..n {
        markov.push((0..n).map(|i| c[(0, i)] * v[(i, 0)]).sum::<f64>());
        v = a * &v;
    }
    let mut num = vec![0.0; n];
    let mut mag = vec![0.0; n];
    for k in 0..n {
        for j in 0..=k {
            num[k] += den[j] * markov[k - j];
            mag[k] += (den[j] * markov[k - j]).abs();
        }
    }
    let first = (0..n).find(|&k| num[k].abs() > 1e-12 * mag[k]).unwrap_or(n - 1);
    Ok(Tf::new(&num[first..], &den)?)
}

/// End-stop state of the simulated actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopMode {
    /// The load moves freely inside the stroke.
    Free,
    /// The load sits on the lower stop (`x_L = 0`).
    AtLower,
    /// The load sits on the upper stop (`x_L = stroke`).
    AtUpper,
}

#[derive(Debug, Clone)]
struct Zoh {
    ad: Vec<f64>,
    bd: Vec<f64>,
}

/// Zoh matrices computed in balanced coordinates (`A_b = D^{-1} A D`, `B_b = D^{-1} B`, powers of two, so
/// exact), then transformed back: `A_d = D A_bd D^{-1}`, `B_d = D B_bd`. The actuator's entries span 1e-5..1e7;
/// balancing first keeps the matrix exponential accurate to about 1e-13 (1e-8 without it).
fn zoh(a: &Mat, b: &Mat, t: f64) -> Result<Zoh> {
    let n = a.nrows();
    let d = balance_diag(a);
    let mut ab = a.clone();
    let mut bb = b.clone();
    for i in 0..n {
        for j in 0..n {
            ab[(i, j)] = a[(i, j)] * d[j] / d[i];
        }
        for j in 0..b.ncols() {
            bb[(i, j)] = b[(i, j)] / d[i];
        }
    }
    let (ad, bd) = zoh_matrices(&ab, &bb, t)?;
    Ok(Zoh {
        ad: (0..n * n).map(|k| ad[(k / n, k % n)] * d[k / n] / d[k % n]).collect(),
        bd: (0..n * 2).map(|k| bd[(k / 2, k % 2)] * d[k / 2]).collect(),
    })
}

fn apply(z: &Zoh, x: &[f64], u: [f64; 2], out: &mut [f64]) {
    let n = x.len();
    for i in 0..n {
        let mut s = z.bd[2 * i] * u[0] + z.bd[2 * i + 1] * u[1];
        for j in 0..n {
            s += z.ad[i * n + j] * x[j];
        }
        out[i] = s;
    }
}

/// The nonlinear actuator (voltage limit, end stops) as a [`Plant`]: input voltage, outputs position,
/// velocity, force.
#[derive(Debug, Clone)]
pub struct ActuatorPlant {
    act: Actuator,
    a_pin: Mat,
    b_pin: Mat,
    x: Vec<f64>,
    x0: Vec<f64>,
    t: f64,
    mode: StopMode,
    u_applied: f64,
    load_force: f64,
    cache_h: f64,
    free: Option<Zoh>,
    pin: Option<Zoh>,
    scratch: Vec<f64>,
    events: usize,
}

const MAX_EVENTS_PER_SUBSTEP: usize = 16;
const BISECTION_ITERS: usize = 60;

impl ActuatorPlant {
    /// Wraps a model; the initial state is at rest at `initial_position` (m, within the stroke).
    pub fn new(act: Actuator, initial_position: f64) -> Result<Self> {
        let stroke = act.params.stroke_m;
        if !(initial_position.is_finite() && (0.0..=stroke).contains(&initial_position)) {
            return Err(PlantError::param(
                "initial_position_m",
                initial_position,
                format!("must lie within the stroke 0..{stroke} m"),
            ));
        }
        let (a_pin, b_pin) = act.pinned();
        let x0 = act.rest_state(initial_position);
        let n = act.n_states();
        let mut p = ActuatorPlant {
            act,
            a_pin,
            b_pin,
            x: x0.clone(),
            x0,
            t: 0.0,
            mode: StopMode::Free,
            u_applied: 0.0,
            load_force: 0.0,
            cache_h: f64::NAN,
            free: None,
            pin: None,
            scratch: vec![0.0; n],
            events: 0,
        };
        p.mode = p.initial_mode();
        Ok(p)
    }

    fn initial_mode(&self) -> StopMode {
        let xl = self.x[self.act.pos];
        if xl <= 0.0 {
            StopMode::AtLower
        } else if xl >= self.act.params.stroke_m {
            StopMode::AtUpper
        } else {
            StopMode::Free
        }
    }

    /// The model.
    pub fn actuator(&self) -> &Actuator {
        &self.act
    }

    /// The end-stop state.
    pub fn mode(&self) -> StopMode {
        self.mode
    }

    /// The voltage applied in the last step (after the supply limit).
    pub fn applied_voltage(&self) -> f64 {
        self.u_applied
    }

    /// Number of end-stop events (hits and releases) since the last reset.
    pub fn events(&self) -> usize {
        self.events
    }

    /// Sets the external load force (N, pushing the load towards `x_L = 0`), held until changed (two-way seam).
    pub fn set_load_force(&mut self, f: f64) -> Result<()> {
        if !f.is_finite() {
            return Err(PlantError::param("load_force", f, "must be a finite number"));
        }
        self.load_force = f;
        Ok(())
    }

    /// The load position (m).
    pub fn position(&self) -> f64 {
        self.x[self.act.pos]
    }

    fn net_force(&self, x: &[f64]) -> f64 {
        self.act.force(x) - self.load_force
    }

    fn ensure_cache(&mut self, h: f64) -> Result<()> {
        if h != self.cache_h {
            self.free = Some(zoh(&self.act.a, &self.act.b2, h)?);
            self.pin = Some(zoh(&self.a_pin, &self.b_pin, h)?);
            self.cache_h = h;
        }
        Ok(())
    }

    fn solve_at(&self, pinned: bool, x: &[f64], u: [f64; 2], t: f64, out: &mut [f64]) -> Result<()> {
        if t <= 0.0 {
            out.copy_from_slice(x);
            return Ok(());
        }
        let z = if pinned {
            zoh(&self.a_pin, &self.b_pin, t)?
        } else {
            zoh(&self.act.a, &self.act.b2, t)?
        };
        apply(&z, x, u, out);
        Ok(())
    }

    /// Puts the load exactly on the stop (the pinned dynamics keep it there up to rounding).
    fn hold_on_stop(&mut self, mode: StopMode) {
        let b = match mode {
            StopMode::AtLower => 0.0,
            StopMode::AtUpper => self.act.params.stroke_m,
            StopMode::Free => return,
        };
        self.x[self.act.pos] = b;
        self.x[self.act.vel] = 0.0;
    }

    fn pushing(&self, mode: StopMode, x: &[f64]) -> bool {
        let f = self.net_force(x);
        match mode {
            StopMode::AtLower => f <= 0.0,
            StopMode::AtUpper => f >= 0.0,
            StopMode::Free => false,
        }
    }

    /// Advances one sub-interval of length `h` (the cached length) with input `u`.
    fn advance(&mut self, h: f64, u: [f64; 2]) -> Result<()> {
        let mut end = std::mem::take(&mut self.scratch);
        let r = self.advance_into(h, u, &mut end);
        self.scratch = end;
        r
    }

    fn advance_into(&mut self, h: f64, u: [f64; 2], end: &mut [f64]) -> Result<()> {
        let stroke = self.act.params.stroke_m;
        let (pos, vel) = (self.act.pos, self.act.vel);
        let n = self.x.len();
        let mut remaining = h;
        for _ in 0..MAX_EVENTS_PER_SUBSTEP {
            // A pinned load whose force no longer pushes into the stop is released now.
            if self.mode != StopMode::Free && !self.pushing(self.mode, &self.x) {
                self.mode = StopMode::Free;
                self.events += 1;
            }
            let pinned = self.mode != StopMode::Free;
            if remaining == h {
                let z = if pinned { self.pin.as_ref() } else { self.free.as_ref() };
                apply(z.expect("cache"), &self.x, u, end);
            } else {
                self.solve_at(pinned, &self.x, u, remaining, end)?;
            }
            if !pinned {
                let bound = if end[pos] < 0.0 {
                    Some((0.0, StopMode::AtLower))
                } else if end[pos] > stroke {
                    Some((stroke, StopMode::AtUpper))
                } else {
                    None
                };
                let Some((b, new_mode)) = bound else {
                    self.x.copy_from_slice(end);
                    return Ok(());
                };
                // Bisection for the first time the position reaches the bound.
                let outside = |p: f64| if new_mode == StopMode::AtLower { p < b } else { p > b };
                let (mut lo, mut hi) = (0.0, remaining);
                let mut mid_x = vec![0.0; n];
                for _ in 0..BISECTION_ITERS {
                    let mid = 0.5 * (lo + hi);
                    self.solve_at(false, &self.x, u, mid, &mut mid_x)?;
                    if outside(mid_x[pos]) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                    if hi - lo <= 1e-15 * h.max(1e-300) {
                        break;
                    }
                }
                self.solve_at(false, &self.x, u, hi, &mut mid_x)?;
                self.x.copy_from_slice(&mid_x);
                self.x[pos] = b;
                self.x[vel] = 0.0;
                self.mode = new_mode;
                self.events += 1;
                remaining -= hi;
            } else {
                let mode = self.mode;
                if self.pushing(mode, end) {
                    self.x.copy_from_slice(end);
                    self.hold_on_stop(mode);
                    return Ok(());
                }
                // Bisection for the release time (the net force stops pushing into the stop).
                let (mut lo, mut hi) = (0.0, remaining);
                let mut mid_x = vec![0.0; n];
                for _ in 0..BISECTION_ITERS {
                    let mid = 0.5 * (lo + hi);
                    self.solve_at(true, &self.x, u, mid, &mut mid_x)?;
                    if self.pushing(mode, &mid_x) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo <= 1e-15 * h.max(1e-300) {
                        break;
                    }
                }
                self.solve_at(true, &self.x, u, hi, &mut mid_x)?;
                self.x.copy_from_slice(&mid_x);
                self.hold_on_stop(mode);
                self.mode = StopMode::Free;
                self.events += 1;
                remaining -= hi;
            }
            if remaining <= 0.0 {
                return Ok(());
            }
        }
        // Too many events in one sub-interval (chatter): finish pinned if pinned, else hold at the bound.
        let pinned = self.mode != StopMode::Free;
        self.solve_at(pinned, &self.x, u, remaining, end)?;
        self.x.copy_from_slice(end);
        self.hold_on_stop(self.mode);
        if self.x[pos] < 0.0 || self.x[pos] > stroke {
            self.x[pos] = self.x[pos].clamp(0.0, stroke);
            self.x[vel] = 0.0;
            self.mode = if self.x[pos] == 0.0 {
                StopMode::AtLower
            } else {
                StopMode::AtUpper
            };
        }
        Ok(())
    }
}

impl Plant for ActuatorPlant {
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        3
    }
    fn n_states(&self) -> usize {
        self.x.len()
    }
    fn state(&self) -> &[f64] {
        &self.x
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn reset(&mut self, x0: Option<&[f64]>) -> cefas_lti::Result<()> {
        match x0 {
            Some(x) => {
                if x.len() != self.x.len() {
                    return Err(cefas_lti::LtiError::dim("x0", self.x.len(), x.len()));
                }
                cefas_lti::error::check_finite("x0", x)?;
                let p = x[self.act.pos];
                if !(0.0..=self.act.params.stroke_m).contains(&p) {
                    return Err(cefas_lti::LtiError::invalid(
                        "x0",
                        format!("load position {p} outside the stroke 0..{}", self.act.params.stroke_m),
                    ));
                }
                self.x.copy_from_slice(x);
            }
            None => self.x.copy_from_slice(&self.x0),
        }
        self.t = 0.0;
        self.u_applied = 0.0;
        self.events = 0;
        self.mode = self.initial_mode();
        Ok(())
    }
    fn step(&mut self, u: &[f64], dt: f64) -> cefas_lti::Result<()> {
        if u.len() != 1 {
            return Err(cefas_lti::LtiError::dim("u", 1, u.len()));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(cefas_lti::LtiError::invalid(
                "dt",
                format!("must be positive and finite, got {dt}"),
            ));
        }
        cefas_lti::error::check_finite("u", u)?;
        let lim = self.act.params.voltage_limit_v;
        let v = u[0].clamp(-lim, lim);
        let m = (dt / self.act.params.max_substep_s).ceil().max(1.0) as usize;
        let h = dt / m as f64;
        self.ensure_cache(h)?;
        let input = [v, self.load_force];
        for _ in 0..m {
            self.advance(h, input)?;
        }
        self.u_applied = v;
        self.t += dt;
        Ok(())
    }
    fn output(&self, y: &mut [f64]) {
        let n = self.x.len();
        for i in 0..3.min(y.len()) {
            y[i] = (0..n).map(|j| self.act.c[(i, j)] * self.x[j]).sum();
        }
    }
    fn output_names(&self) -> Vec<String> {
        OUTPUT_NAMES.iter().map(|s| s.to_string()).collect()
    }
}
