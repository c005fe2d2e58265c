//! PID controllers: forms, conversions, the LTI model and a discrete runtime with anti-windup.
//!
//! # Forms
//! - **Parallel** (thesis eq. 2.4, MATLAB `pid`): `C(s) = Kp + Ki/s + Kd s/(Tf s + 1)`, with `Tf = 1/N`.
//! - **Standard** (MATLAB `pidstd`): `C(s) = Kp (1 + 1/(Ti s) + Td s/((Td/N) s + 1))`. Conversion:
//!   `Ti = Kp/Ki`, `Td = Kd/Kp`, `N_std = Td/Tf`.
//! - **Series** (interacting, "classical"): `C(s) = K (1 + 1/(Ti' s)) (1 + Td' s)`, with the derivative filter
//!   `Tf` carried over to the equivalent parallel derivative term. Expanding gives `Kp = K (1 + Td'/Ti')`,
//!   `Ki = K/Ti'`, `Kd = K Td'`; the inverse exists only when the controller zeros are real,
//!   `Kp^2 >= 4 Ki Kd`.
//!
//! # Two degrees of freedom
//! With setpoint weights `b` (proportional) and `c` (derivative) the control law is
//! `u = Kp (b r - y) + Ki/s (r - y) + Kd s/(Tf s + 1) (c r - y)` (Astrom & Hagglund, *Advanced PID Control*,
//! 2006, ch. 3; MATLAB `pid2`). `b = c = 1` is the one-degree-of-freedom error feedback.
//!
//! # Discrete runtime
//! [`DiscretePid`] implements [`Controller`] at a sample time `h`. The integral and the filtered derivative are
//! discretized with forward Euler (`s = (z-1)/h`), backward Euler (`s = (z-1)/(z h)`) or Tustin
//! (`s = 2/h (z-1)/(z+1)`), each chosen separately:
//! - integral: forward `I_k = I_{k-1} + Ki h e_{k-1}`, backward `I_k = I_{k-1} + Ki h e_k`,
//!   Tustin `I_k = I_{k-1} + Ki h (e_k + e_{k-1})/2`;
//! - derivative of `v = c r - y`: forward `D_k = (1 - h/Tf) D_{k-1} + Kd/Tf (v_k - v_{k-1})` (needs
//!   `h < 2 Tf`), backward `D_k = Tf/(Tf + h) D_{k-1} + Kd/(Tf + h) (v_k - v_{k-1})`,
//!   Tustin `D_k = (2Tf - h)/(2Tf + h) D_{k-1} + 2Kd/(2Tf + h) (v_k - v_{k-1})` (needs `Tf > 0`).
//!
//! The output is limited to `[u_min, u_max]`. Anti-windup (Astrom & Hagglund 2006, sec. 3.5):
//! - **back-calculation**: `I += h/Tt (u_applied - v)` with tracking time `Tt` (default `sqrt(Ti Td)`, or `Ti`
//!   without derivative action);
//! - **clamping** (conditional integration): the integrator is frozen while the output is saturated and the
//!   integration would push it further into saturation.
//!
//! `u_applied` is the controller's own limited output unless the simulator reports the actually applied input
//! through [`Controller::applied`]. Parameter changes through [`DiscretePid::set_gains`] are bumpless: the
//! integrator is reset so that the output of the last sample is unchanged.

use cefas_lti::{Domain, Mat, Ss, Tf};
use serde::{Deserialize, Serialize};

use crate::controller::Controller;
use crate::error::{check_finite, ControlError, Result};

/// PID gains in the parallel form `Kp + Ki/s + Kd s/(Tf s + 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PidGains {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    pub ki: f64,
    /// Derivative gain.
    pub kd: f64,
    /// Derivative filter time constant `Tf = 1/N` in seconds (0: ideal derivative).
    pub tf: f64,
}

/// PID parameters in the standard (ISA) form `Kp (1 + 1/(Ti s) + Td s/((Td/N) s + 1))`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StandardPid {
    /// Proportional gain.
    pub kp: f64,
    /// Integral time (infinite: no integral action).
    pub ti: f64,
    /// Derivative time.
    pub td: f64,
    /// Derivative filter divisor (infinite: ideal derivative).
    pub n: f64,
}

/// PID parameters in the series (interacting) form `K (1 + 1/(Ti s)) (1 + Td s)`, derivative filtered by `Tf`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeriesPid {
    /// Gain.
    pub k: f64,
    /// Integral time (infinite: no integral action).
    pub ti: f64,
    /// Derivative time.
    pub td: f64,
    /// Filter time constant of the equivalent parallel derivative term.
    pub tf: f64,
}

impl PidGains {
    /// Parallel gains with the filter time constant `tf` (validated: finite, `tf >= 0`).
    pub fn new(kp: f64, ki: f64, kd: f64, tf: f64) -> Result<Self> {
        check_finite("kp", kp)?;
        check_finite("ki", ki)?;
        check_finite("kd", kd)?;
        check_finite("tf", tf)?;
        if tf < 0.0 {
            return Err(ControlError::invalid(
                "tf",
                tf,
                "the derivative filter time constant must be >= 0",
            ));
        }
        Ok(PidGains { kp, ki, kd, tf })
    }

    /// Parallel gains with the filter coefficient `N` (`Tf = 1/N`, thesis eq. 2.4). `N = 0` (as table 5.2 writes
    /// for a PI) or infinite means no filter; `N` must not be negative.
    pub fn with_n(kp: f64, ki: f64, kd: f64, n: f64) -> Result<Self> {
        if n.is_nan() || n < 0.0 {
            return Err(ControlError::invalid("n", n, "the filter coefficient N must be >= 0"));
        }
        if n == 0.0 && kd != 0.0 {
            return Err(ControlError::invalid(
                "n",
                n,
                "N = 0 with kd != 0 leaves the derivative undefined",
            ));
        }
        let tf = if n == 0.0 || n.is_infinite() { 0.0 } else { 1.0 / n };
        Self::new(kp, ki, kd, tf)
    }

    /// The filter coefficient `N = 1/Tf` (infinite for an ideal derivative).
    pub fn n(&self) -> f64 {
        if self.tf > 0.0 {
            1.0 / self.tf
        } else {
            f64::INFINITY
        }
    }

    /// Whether the controller is proper (realizable): no derivative action or `Tf > 0`.
    pub fn is_proper(&self) -> bool {
        self.kd == 0.0 || self.tf > 0.0
    }

    /// Frequency response `C(j w)` of the feedback part.
    pub fn freq_eval(&self, w: f64) -> cefas_lti::C64 {
        let s = cefas_lti::C64::new(0.0, w);
        let mut c = cefas_lti::C64::new(self.kp, 0.0);
        if self.ki != 0.0 {
            c += self.ki / s;
        }
        if self.kd != 0.0 {
            c += self.kd * s / (s * self.tf + 1.0);
        }
        c
    }

    /// To the standard form. Needs `kp != 0`.
    pub fn to_standard(&self) -> Result<StandardPid> {
        if self.kp == 0.0 {
            return Err(ControlError::NoConversion {
                form: "standard".into(),
                reason: "kp = 0 (a pure I or D controller has no standard form)".into(),
            });
        }
        let ti = if self.ki == 0.0 {
            f64::INFINITY
        } else {
            self.kp / self.ki
        };
        let td = self.kd / self.kp;
        let n = if self.kd == 0.0 || self.tf == 0.0 {
            f64::INFINITY
        } else {
            td / self.tf
        };
        Ok(StandardPid { kp: self.kp, ti, td, n })
    }

    /// From the standard form (`ti` may be infinite, `n` may be infinite for an ideal derivative).
    pub fn from_standard(p: &StandardPid) -> Result<Self> {
        if p.ti.is_nan() || p.ti == 0.0 {
            return Err(ControlError::invalid(
                "ti",
                p.ti,
                "the integral time must be nonzero (inf: no I)",
            ));
        }
        if p.n.is_nan() || p.n <= 0.0 {
            return Err(ControlError::invalid(
                "n",
                p.n,
                "the filter divisor N must be > 0 (inf: no filter)",
            ));
        }
        let ki = if p.ti.is_infinite() { 0.0 } else { p.kp / p.ti };
        let tf = if p.n.is_infinite() || p.td == 0.0 {
            0.0
        } else {
            p.td / p.n
        };
        Self::new(p.kp, ki, p.kp * p.td, tf.abs())
    }

    /// To the series form; exists when the zeros are real (`kp^2 >= 4 ki kd`). Of the two solutions the one with
    /// `Td' <= Ti'` is returned.
    pub fn to_series(&self) -> Result<SeriesPid> {
        if self.ki == 0.0 {
            // K (1 + Td s): K = kp, Td = kd/kp
            if self.kp == 0.0 {
                return Err(ControlError::NoConversion {
                    form: "series".into(),
                    reason: "kp = ki = 0".into(),
                });
            }
            return Ok(SeriesPid {
                k: self.kp,
                ti: f64::INFINITY,
                td: self.kd / self.kp,
                tf: self.tf,
            });
        }
        if self.kp == 0.0 {
            return Err(ControlError::NoConversion {
                form: "series".into(),
                reason: "kp = 0 with ki != 0 has no series form".into(),
            });
        }
        let disc = 1.0 - 4.0 * self.ki * self.kd / (self.kp * self.kp);
        if disc < 0.0 {
            return Err(ControlError::NoConversion {
                form: "series".into(),
                reason: format!(
                    "complex controller zeros: kp^2 = {:.4e} < 4 ki kd = {:.4e}",
                    self.kp * self.kp,
                    4.0 * self.ki * self.kd
                ),
            });
        }
        // kp = K (1 + Td/Ti), ki = K/Ti, kd = K Td  =>  K^2 - kp K + ki kd = 0
        let k = self.kp / 2.0 * (1.0 + disc.sqrt());
        let ti = k / self.ki;
        let td = self.kd / k;
        Ok(SeriesPid { k, ti, td, tf: self.tf })
    }

    /// From the series form.
    pub fn from_series(p: &SeriesPid) -> Result<Self> {
        if p.ti.is_nan() || p.ti == 0.0 {
            return Err(ControlError::invalid(
                "ti",
                p.ti,
                "the integral time must be nonzero (inf: no I)",
            ));
        }
        let inv_ti = if p.ti.is_infinite() { 0.0 } else { 1.0 / p.ti };
        Self::new(p.k * (1.0 + p.td * inv_ti), p.k * inv_ti, p.k * p.td, p.tf)
    }

    /// Numerator and denominator of `C(s)` (descending powers), possibly improper when `tf = 0`.
    pub fn polynomials(&self) -> (Vec<f64>, Vec<f64>) {
        let (kp, ki, kd, tf) = (self.kp, self.ki, self.kd, self.tf);
        let has_i = ki != 0.0;
        let has_d = kd != 0.0;
        match (has_i, has_d) {
            (false, false) => (vec![kp], vec![1.0]),
            (true, false) => (vec![kp, ki], vec![1.0, 0.0]),
            (false, true) => (vec![kp * tf + kd, kp], vec![tf, 1.0]),
            (true, true) => (vec![kp * tf + kd, kp + ki * tf, ki], vec![tf, 1.0, 0.0]),
        }
    }

    /// The controller as a transfer function (improper for an ideal derivative).
    pub fn to_tf(&self) -> Result<Tf> {
        let (n, d) = self.polynomials();
        Ok(Tf::new(&n, &d)?)
    }

    /// The feedback part `u = C(s) e` as a state-space model (states: integrator, derivative filter). Needs a
    /// proper controller.
    pub fn to_ss(&self) -> Result<Ss> {
        self.to_ss_2dof(1.0, 1.0).and_then(|s| {
            // input e = r - y: take the r channel of the 2-DOF model with b = c = 1
            Ok(s.channel(0, 0)?)
        })
    }

    /// The two-degree-of-freedom controller `u = Kp (b r - y) + Ki/s (r - y) + Kd s/(Tf s + 1)(c r - y)` as a
    /// state-space model with inputs `[r, y]` and output `u`.
    pub fn to_ss_2dof(&self, b: f64, c: f64) -> Result<Ss> {
        check_finite("b", b)?;
        check_finite("c", c)?;
        if !self.is_proper() {
            return Err(ControlError::invalid(
                "tf",
                self.tf,
                "an ideal derivative (tf = 0, kd != 0) has no state-space realization",
            ));
        }
        let mut a_rows: Vec<Vec<f64>> = vec![];
        let mut b_rows: Vec<Vec<f64>> = vec![];
        let mut c_row: Vec<f64> = vec![];
        let mut dr = self.kp * b;
        let mut dy = -self.kp;
        let has_i = self.ki != 0.0;
        let has_d = self.kd != 0.0;
        let n = has_i as usize + has_d as usize;
        if has_i {
            let mut row = vec![0.0; n];
            row[0] = 0.0;
            a_rows.push(row);
            b_rows.push(vec![1.0, -1.0]);
            c_row.push(self.ki);
        }
        if has_d {
            let mut row = vec![0.0; n];
            row[n - 1] = -1.0 / self.tf;
            a_rows.push(row);
            b_rows.push(vec![c, -1.0]);
            c_row.push(-self.kd / (self.tf * self.tf));
            dr += c * self.kd / self.tf;
            dy -= self.kd / self.tf;
        }
        let a = mat_from(&a_rows, n, n);
        let bm = mat_from(&b_rows, n, 2);
        let cm = mat_from(&[c_row], 1, n);
        let dm = mat_from(&[vec![dr, dy]], 1, 2);
        Ok(Ss::with_domain(a, bm, cm, dm, Domain::Continuous)?)
    }
}

fn mat_from(rows: &[Vec<f64>], r: usize, c: usize) -> Mat {
    Mat::from_fn(r, c, |i, j| rows[i][j])
}

/// Discretization method of a continuous-time operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Discretization {
    /// Forward Euler `s = (z - 1)/h`.
    ForwardEuler,
    /// Backward Euler `s = (z - 1)/(z h)`.
    #[default]
    BackwardEuler,
    /// Tustin (trapezoidal) `s = 2/h (z - 1)/(z + 1)`.
    Tustin,
}

/// Anti-windup scheme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum AntiWindup {
    /// None: the integrator runs freely.
    #[default]
    None,
    /// Back-calculation `I += h/Tt (u_applied - v)`; `tt = None` picks `sqrt(Ti Td)` (or `Ti` without D).
    BackCalculation {
        /// Tracking time constant in seconds.
        tt: Option<f64>,
    },
    /// Conditional integration: freeze the integrator while saturated in the direction it pushes.
    Clamping,
}

/// Settings of the discrete runtime PID.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscretePidParams {
    /// Parallel gains.
    pub gains: PidGains,
    /// Sample time in seconds.
    pub ts: f64,
    /// Setpoint weight of the proportional term (1: error feedback).
    pub b: f64,
    /// Setpoint weight of the derivative term (1: error feedback, 0: derivative on measurement).
    pub c: f64,
    /// Discretization of the integral.
    pub integral: Discretization,
    /// Discretization of the filtered derivative.
    pub derivative: Discretization,
    /// Lower output limit (`-inf`: none).
    pub u_min: f64,
    /// Upper output limit (`inf`: none).
    pub u_max: f64,
    /// Anti-windup scheme.
    pub anti_windup: AntiWindup,
}

impl DiscretePidParams {
    /// Defaults: `b = c = 1`, backward Euler for both terms, no limits, no anti-windup.
    pub fn new(gains: PidGains, ts: f64) -> Self {
        DiscretePidParams {
            gains,
            ts,
            b: 1.0,
            c: 1.0,
            integral: Discretization::BackwardEuler,
            derivative: Discretization::BackwardEuler,
            u_min: f64::NEG_INFINITY,
            u_max: f64::INFINITY,
            anti_windup: AntiWindup::None,
        }
    }

    /// Sets output limits.
    pub fn limits(mut self, u_min: f64, u_max: f64) -> Self {
        self.u_min = u_min;
        self.u_max = u_max;
        self
    }

    /// Sets the anti-windup scheme.
    pub fn anti_windup(mut self, aw: AntiWindup) -> Self {
        self.anti_windup = aw;
        self
    }

    /// Sets the discretization of both terms.
    pub fn method(mut self, m: Discretization) -> Self {
        self.integral = m;
        self.derivative = m;
        self
    }

    /// Sets the setpoint weights.
    pub fn weights(mut self, b: f64, c: f64) -> Self {
        self.b = b;
        self.c = c;
        self
    }
}

/// The PID as a sampled controller (see the module documentation for the difference equations).
#[derive(Debug, Clone)]
pub struct DiscretePid {
    p: DiscretePidParams,
    // derivative recursion coefficients D_k = ad D_{k-1} + bd (v_k - v_{k-1})
    ad: f64,
    bd: f64,
    tt: f64,
    i_state: f64,
    d_state: f64,
    e_prev: f64,
    v_prev: f64,
    out_prev: f64,
    u_applied: f64,
    r_prev: f64,
    y_prev: f64,
}

impl DiscretePid {
    /// Validates the settings and builds the controller.
    pub fn new(params: DiscretePidParams) -> Result<Self> {
        let g = PidGains::new(params.gains.kp, params.gains.ki, params.gains.kd, params.gains.tf)?;
        let h = params.ts;
        if !(h.is_finite() && h > 0.0) {
            return Err(ControlError::invalid(
                "ts",
                h,
                "the sample time must be positive and finite",
            ));
        }
        check_finite("b", params.b)?;
        check_finite("c", params.c)?;
        if params.u_min.is_nan() || params.u_max.is_nan() || params.u_min >= params.u_max {
            return Err(ControlError::invalid(
                "u_min/u_max",
                format!("[{}, {}]", params.u_min, params.u_max),
                "need u_min < u_max",
            ));
        }
        let mut c = DiscretePid {
            p: params,
            ad: 0.0,
            bd: 0.0,
            tt: f64::INFINITY,
            i_state: 0.0,
            d_state: 0.0,
            e_prev: 0.0,
            v_prev: 0.0,
            out_prev: 0.0,
            u_applied: 0.0,
            r_prev: 0.0,
            y_prev: 0.0,
        };
        c.configure(g)?;
        Ok(c)
    }

    fn configure(&mut self, g: PidGains) -> Result<()> {
        let h = self.p.ts;
        let (ad, bd) = if g.kd == 0.0 {
            (0.0, 0.0)
        } else {
            match self.p.derivative {
                Discretization::BackwardEuler => (g.tf / (g.tf + h), g.kd / (g.tf + h)),
                Discretization::ForwardEuler => {
                    if h >= 2.0 * g.tf {
                        return Err(ControlError::invalid(
                            "ts",
                            h,
                            format!("forward Euler derivative needs ts < 2 tf = {}", 2.0 * g.tf),
                        ));
                    }
                    (1.0 - h / g.tf, g.kd / g.tf)
                }
                Discretization::Tustin => {
                    if g.tf == 0.0 {
                        return Err(ControlError::invalid(
                            "tf",
                            g.tf,
                            "a Tustin derivative needs a filter (tf > 0); use backward Euler",
                        ));
                    }
                    ((2.0 * g.tf - h) / (2.0 * g.tf + h), 2.0 * g.kd / (2.0 * g.tf + h))
                }
            }
        };
        let tt = match self.p.anti_windup {
            AntiWindup::BackCalculation { tt: Some(tt) } => {
                if !(tt.is_finite() && tt > 0.0) {
                    return Err(ControlError::invalid("tt", tt, "the tracking time must be positive"));
                }
                tt
            }
            AntiWindup::BackCalculation { tt: None } => default_tracking_time(&g, h),
            _ => f64::INFINITY,
        };
        self.ad = ad;
        self.bd = bd;
        self.tt = tt;
        self.p.gains = g;
        Ok(())
    }

    /// The settings.
    pub fn params(&self) -> &DiscretePidParams {
        &self.p
    }

    /// The tracking time constant in use (infinite without back-calculation).
    pub fn tracking_time(&self) -> f64 {
        self.tt
    }

    /// The integrator state (in output units).
    pub fn integral(&self) -> f64 {
        self.i_state
    }

    /// The unlimited output `v` of the last sample.
    pub fn last_unsaturated(&self) -> f64 {
        self.v_prev
    }

    /// Changes the gains bumplessly: the integrator is reset so that, at the last sample's reference and
    /// measurement, the new controller's output equals the old one; the derivative state is rescaled by
    /// `kd_new/kd_old`.
    pub fn set_gains(&mut self, gains: PidGains) -> Result<()> {
        let old = self.p.gains;
        let out = self.out_prev;
        self.configure(gains)?;
        let g = self.p.gains;
        self.d_state = if old.kd != 0.0 {
            self.d_state * g.kd / old.kd
        } else {
            0.0
        };
        let p_new = g.kp * (self.p.b * self.r_prev - self.y_prev);
        self.i_state = out - p_new - self.d_state;
        self.v_prev = out;
        Ok(())
    }

    /// One sample on scalars (the [`Controller`] impl wraps this).
    pub fn step(&mut self, r: f64, y: f64) -> f64 {
        let g = self.p.gains;
        let h = self.p.ts;
        let e = r - y;
        // advance the integrator from the previous sample to this one
        let mut incr = match self.p.integral {
            Discretization::ForwardEuler => g.ki * h * self.e_prev,
            Discretization::BackwardEuler => g.ki * h * e,
            Discretization::Tustin => g.ki * h * 0.5 * (e + self.e_prev),
        };
        let excess = self.v_prev - self.u_applied;
        match self.p.anti_windup {
            AntiWindup::None => {}
            AntiWindup::BackCalculation { .. } => incr -= h / self.tt * excess,
            AntiWindup::Clamping => {
                if excess != 0.0 && incr * excess > 0.0 {
                    incr = 0.0;
                }
            }
        }
        self.i_state += incr;
        // derivative of v = c r - y
        let vd = self.p.c * r - y;
        let vd_prev = self.p.c * self.r_prev - self.y_prev;
        self.d_state = self.ad * self.d_state + self.bd * (vd - vd_prev);
        let pterm = g.kp * (self.p.b * r - y);
        let v = pterm + self.i_state + self.d_state;
        let u = v.clamp(self.p.u_min, self.p.u_max);
        self.e_prev = e;
        self.r_prev = r;
        self.y_prev = y;
        self.v_prev = v;
        self.out_prev = v;
        self.u_applied = u;
        u
    }
}

/// Astrom-Hagglund's default tracking time: `sqrt(Ti Td)` with derivative action, `Ti` without; at least one
/// sample.
pub fn default_tracking_time(g: &PidGains, h: f64) -> f64 {
    let ti = if g.ki != 0.0 && g.kp != 0.0 {
        (g.kp / g.ki).abs()
    } else {
        f64::INFINITY
    };
    let td = if g.kp != 0.0 { (g.kd / g.kp).abs() } else { 0.0 };
    let tt = if ti.is_finite() && td > 0.0 {
        (ti * td).sqrt()
    } else if ti.is_finite() {
        ti
    } else if g.ki != 0.0 {
        // pure I: Ti undefined; track within 10 samples
        10.0 * h
    } else {
        f64::INFINITY
    };
    tt.max(h)
}

impl Controller for DiscretePid {
    fn n_measurements(&self) -> usize {
        1
    }
    fn n_controls(&self) -> usize {
        1
    }
    fn sample_time(&self) -> f64 {
        self.p.ts
    }
    fn reset(&mut self) {
        self.i_state = 0.0;
        self.d_state = 0.0;
        self.e_prev = 0.0;
        self.v_prev = 0.0;
        self.out_prev = 0.0;
        self.u_applied = 0.0;
        self.r_prev = 0.0;
        self.y_prev = 0.0;
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        u[0] = self.step(r[0], y[0]);
    }
    fn applied(&mut self, u_applied: &[f64]) {
        if let Some(&ua) = u_applied.first() {
            self.u_applied = ua;
        }
    }
    fn name(&self) -> String {
        let g = &self.p.gains;
        let kind = match (g.ki != 0.0, g.kd != 0.0) {
            (false, false) => "P",
            (true, false) => "PI",
            (false, true) => "PD",
            (true, true) => "PID",
        };
        kind.to_string()
    }
}
