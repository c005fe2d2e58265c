//! MIMO Jacobian linearization of the dynamic line at a steady state.
//!
//! The linear model uses the continuous-time form of the plant with the transports discretized by
//! first-order upwind cells (`thermal.linear_cells` along the heated length, `sensor.linear_delay_cells`
//! between the gap and the density sensor), which keeps the DC gains of the transports exact and represents
//! each delay by a chain of first-order lags (the simulation transports exactly, [`super::thermal`]). The
//! gap is quasi-static: the stand equation `h = h_ref - x_L/N_t + F(h)/k_st` is solved (Newton) at every
//! evaluation. State
//! `z = [actuator (7 or 5), omega_r, T_line_1..M, T_g, T_r, rho_1..K]`, inputs `[V_a, omega_ref, heating]`
//! (configured units), outputs [`super::OUTPUTS`]:
//!
//! ```text
//! actuator:  x' = A x + B [V, F/N_t]                       (script B.1 with the roll force on the load)
//! drive:     omega_r' = (omega_ref - omega_r)/tau
//! line:      rho_m A e_j' = -m_dot (e_j - e_{j-1})/dx + I^2 r_e(T_j)/A - 2 (w + h) q_s(T_j),  e_0 = e(T_in)
//! gap:       m_g e_g' = m_dot (e_M - e_g) + eta P_pl + P_B,strip - G (T_g - T_r)
//! roll:      C_r T_r' = G (T_g - T_r) + P_B,roll - G_c (T_r - T_cool)
//! sensor:    rho_k' = (v_f/ds)(rho_{k-1} - rho_k),  rho_0 = rho_f
//! ```
//!
//! with `T' = e'/c_p(T)`. The trim solves the same discretized equations ([`super::steady`] with upwind
//! cells), so `f(z*, u*) = 0` up to the iteration tolerance (reported as `equilibrium_residual`). Jacobians by
//! central differences with per-state scales (the actuator's own entries are linear, so exact to rounding; the
//! strip stiffness enters through the load row); `cefas_lti::Ss::new(A, B, C, D)` in deviation coordinates.

use cefas_lti::{Mat, Ss};
use serde::Serialize;

use crate::dynamic::params::CurrentPath;
use crate::dynamic::steady::{solve_with, DynamicSteadyState, LineScheme, SteadyTarget};
use crate::dynamic::{DynamicLine, OUTPUTS};
use crate::error::{PlantError, Result};

/// A linear model of the dynamic line about an operating point, with names and units.
#[derive(Debug, Clone)]
pub struct DynamicLinearization {
    /// The model (continuous time, deviations from the operating point).
    pub ss: Ss,
    /// State names.
    pub state_names: Vec<String>,
    /// Input names and units.
    pub inputs: Vec<(String, String)>,
    /// Output names and units.
    pub outputs: Vec<(String, String)>,
    /// Operating-point state.
    pub x0: Vec<f64>,
    /// Operating-point input.
    pub u0: [f64; 3],
    /// Operating-point output.
    pub y0: Vec<f64>,
    /// The steady state of the linear model's discretization.
    pub steady: DynamicSteadyState,
    /// Largest `|f(z*, u*)|` scaled by the state scales (per second).
    pub equilibrium_residual: f64,
}

/// Summary of a linearization for reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicLinearizationSummary {
    /// Number of states.
    pub n_states: usize,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// Equilibrium residual.
    pub equilibrium_residual: f64,
}

struct Eval<'a> {
    line: &'a DynamicLine,
    n_a: usize,
    m: usize,
    k: usize,
    h_star: f64,
    k_tan: f64,
}

impl<'a> Eval<'a> {
    fn n(&self) -> usize {
        self.n_a + 1 + self.m + 2 + self.k
    }

    /// Gap `h` at load position `x_l` and temperature `t_g`, speed `omega` (Newton on the stand equation).
    fn gap(&self, x_l: f64, t_g: f64, omega: f64) -> Result<crate::dynamic::mechanics::GapState> {
        let st = self.line.stand();
        let d = self.line.disturbances();
        let gm = self.line.gap_model();
        let h_free = st.gap(x_l, 0.0);
        let mut h = self.h_star.max(1e-12).min(d.entry_thickness_m);
        if h_free >= d.entry_thickness_m {
            return gm.solve(d.entry_thickness_m, h_free, d.entry_density, t_g, omega, d.friction);
        }
        let dg = 1.0 + self.k_tan / st.stiffness;
        for _ in 0..60 {
            let gs = gm.solve(d.entry_thickness_m, h, d.entry_density, t_g, omega, d.friction)?;
            let g = h - h_free - gs.force_n / st.stiffness;
            let step = g / dg;
            h -= step;
            if step.abs() <= 1e-15 * h.abs() {
                break;
            }
        }
        gm.solve(d.entry_thickness_m, h, d.entry_density, t_g, omega, d.friction)
    }

    /// `f(z, u)` into `dz` and the outputs into `y`.
    fn eval(&self, z: &[f64], u: &[f64; 3], dz: &mut [f64], y: &mut [f64]) -> Result<()> {
        let line = self.line;
        let p = line.params();
        let d = *line.disturbances();
        let act = line.actuator();
        let props = line.thermal_props();
        let el = line.electrical();
        let (n_a, m, k) = (self.n_a, self.m, self.k);
        let i_w = n_a;
        let i_t = n_a + 1;
        let i_g = i_t + m;
        let i_r = i_g + 1;
        let i_rho = i_r + 1;
        let omega = z[i_w].max(0.0);
        let t_g = z[i_g];
        let gs = self.gap(z[act.position_index()], t_g, omega)?;
        let force = gs.force_n;
        // actuator
        let a = act.a();
        let b = act.b_with_load();
        let v = u[0].clamp(-p.actuator.voltage_limit_v, p.actuator.voltage_limit_v);
        let f_load = force / line.stand().ratio;
        for i in 0..n_a {
            let mut s = b[(i, 0)] * v + b[(i, 1)] * f_load;
            for j in 0..n_a {
                s += a[(i, j)] * z[j];
            }
            dz[i] = s;
        }
        // drive
        let omega_ref = p.speed_input_to_rad_per_s(u[1]).max(0.0);
        dz[i_w] = (omega_ref - z[i_w]) / p.rolls.speed_time_constant_s;
        // heated line
        let (w, h) = (p.strip.width_m, d.entry_thickness_m);
        let area = w * h;
        let s_perc = el.percolation(d.entry_density);
        let rho_m = p.strip.solid_density_kg_per_m3 * d.entry_density;
        let v_in = gs.entry_speed_m_per_s;
        let m_dot = rho_m * area * v_in;
        let dx = p.electrical.heated_length_m / m as f64;
        let heat = u[2].max(0.0);
        let mut r_a = 0.0;
        for j in 0..m {
            r_a += el.compact(z[i_t + j], s_perc) * dx / area;
        }
        let supply_a = el.supply(heat, r_a);
        let i2 = if p.electrical.path == CurrentPath::HeatedLength {
            supply_a.current_a * supply_a.current_a
        } else {
            0.0
        };
        let mut e_prev = props.enthalpy(d.entry_temperature_k);
        for j in 0..m {
            let t = z[i_t + j];
            let e = props.enthalpy(t);
            let q = i2 * el.compact(t, s_perc) / area - 2.0 * (w + h) * props.surface_loss(t);
            let de = (-m_dot * (e - e_prev) / dx + q) / (rho_m * area);
            dz[i_t + j] = de / props.cp(t);
            e_prev = e;
        }
        // gap and roll
        let g = if p.thermal.roll_contact {
            2.0 * d.contact_conductance_w_per_m2_k * w * gs.contact_length_m
        } else {
            0.0
        };
        let (mut p_strip, mut p_roll, mut supply) = (0.0, 0.0, supply_a);
        if p.electrical.path == CurrentPath::ThroughGap {
            supply = Default::default();
            if gs.contact {
                let rho_mean = 0.5 * (gs.entry_density + gs.exit_density);
                let re = el.compact(t_g, el.percolation(rho_mean));
                let l = gs.contact_length_m;
                let r_bulk = re * 0.5 * (gs.entry_thickness_m + gs.gap_m) / (w * l);
                let ce = el.contact_conductance(gs.mean_pressure_pa, re);
                let r_c = if ce > 0.0 { 2.0 / (ce * w * l) } else { f64::INFINITY };
                supply = el.supply(heat, r_bulk + r_c);
                let ii = supply.current_a * supply.current_a;
                let pc = if r_c.is_finite() { ii * r_c } else { 0.0 };
                p_strip = ii * r_bulk + el.contact_split * pc;
                p_roll = (1.0 - el.contact_split) * pc;
            }
        }
        let t_r = z[i_r];
        let eta = p.thermal.deformation_heat_efficiency;
        let e_g = props.enthalpy(t_g);
        let de_g = (m_dot * (e_prev - e_g) + eta * gs.plastic_power_w + p_strip - g * (t_g - t_r)) / gs.mass_kg;
        dz[i_g] = de_g / props.cp(t_g);
        dz[i_r] = (g * (t_g - t_r) + p_roll
            - p.rolls.cooling_conductance_w_per_k * (t_r - p.rolls.cooling_temperature_k))
            / p.rolls.heat_capacity_j_per_k;
        // sensor transport
        let ds = p.sensor.density_distance_m / k as f64;
        let mut r_prev = gs.exit_density;
        for j in 0..k {
            dz[i_rho + j] = gs.exit_speed_m_per_s / ds * (r_prev - z[i_rho + j]);
            r_prev = z[i_rho + j];
        }
        let vals = [
            force,
            gs.mean_pressure_pa,
            t_g,
            z[i_rho + k - 1],
            z[act.position_index()],
            gs.gap_m,
            z[0],
            supply.power_w,
            gs.strain_rate_per_s,
            supply.voltage_v,
            supply.current_a,
            z[i_w],
            z[i_t + m - 1],
            t_r,
            gs.exit_density,
        ];
        y.copy_from_slice(&vals);
        Ok(())
    }
}

/// Linearizes the line at the steady state for `target`, roll speed (configured unit) and heating.
pub fn linearize_dynamic(
    line: &DynamicLine,
    target: SteadyTarget,
    roll_speed: f64,
    heating: f64,
) -> Result<DynamicLinearization> {
    let p = line.params();
    let m = p.thermal.linear_cells;
    let k = p.sensor.linear_delay_cells;
    let ss = solve_with(line, target, roll_speed, heating, LineScheme::Upwind(m))?;
    let act = line.actuator();
    let n_a = act.n_states();
    // Tangent stiffness at the trim for the stand Newton.
    let d = line.disturbances();
    let gm = line.gap_model();
    let dh = (1e-4 * ss.gap.draft_m).max(1e-9);
    let k_tan = if ss.gap.contact {
        let g2 = gm.solve(
            d.entry_thickness_m,
            ss.gap_m - dh,
            d.entry_density,
            ss.t_gap_k,
            ss.roll_speed_rad_per_s,
            d.friction,
        )?;
        ((g2.force_n - ss.force_n) / dh).max(0.0)
    } else {
        0.0
    };
    let ev = Eval {
        line,
        n_a,
        m,
        k,
        h_star: ss.gap_m,
        k_tan,
    };
    let n = ev.n();
    let mut z0 = vec![0.0; n];
    z0[..n_a].copy_from_slice(&ss.actuator_state);
    z0[n_a] = ss.roll_speed_rad_per_s;
    for j in 0..m {
        z0[n_a + 1 + j] = ss.profile_t_k[j + 1];
    }
    z0[n_a + 1 + m] = ss.t_gap_k;
    z0[n_a + 2 + m] = ss.t_roll_k;
    for j in 0..k {
        z0[n_a + 3 + m + j] = ss.density_exit;
    }
    let u0 = ss.inputs;
    let ny = OUTPUTS.len();
    let mut f0 = vec![0.0; n];
    let mut y0 = vec![0.0; ny];
    ev.eval(&z0, &u0, &mut f0, &mut y0)?;
    // Scales.
    let names = act.state_names();
    let mut scale = vec![1.0; n];
    for (i, nm) in names.iter().enumerate() {
        scale[i] = match *nm {
            "x_a" | "x_L" => 1e-3,
            "v_a" | "v_L" => 1e-3,
            _ => 1.0,
        };
    }
    scale[n_a] = 0.1;
    for j in 0..m + 2 {
        scale[n_a + 1 + j] = 100.0;
    }
    for j in 0..k {
        scale[n_a + 3 + m + j] = 0.01;
    }
    let equilibrium_residual = f0.iter().zip(&scale).map(|(f, s)| (f / s).abs()).fold(0.0, f64::max);
    let mut a = Mat::zeros(n, n);
    let mut c = Mat::zeros(ny, n);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let (mut yp, mut ym) = (vec![0.0; ny], vec![0.0; ny]);
    let mut z = z0.clone();
    for j in 0..n {
        let del = 1e-6 * z0[j].abs().max(scale[j]);
        z[j] = z0[j] + del;
        ev.eval(&z, &u0, &mut fp, &mut yp)?;
        z[j] = z0[j] - del;
        ev.eval(&z, &u0, &mut fm, &mut ym)?;
        z[j] = z0[j];
        for i in 0..n {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * del);
        }
        for i in 0..ny {
            c[(i, j)] = (yp[i] - ym[i]) / (2.0 * del);
        }
    }
    let mut b = Mat::zeros(n, 3);
    let mut dm = Mat::zeros(ny, 3);
    let uscale = [1.0, 0.01 * u0[1].abs().max(1e-3), 1e-3 * u0[2].abs().max(1.0)];
    for j in 0..3 {
        let del = 1e-5 * uscale[j].max(1e-12) + 1e-6 * u0[j].abs();
        let mut up = u0;
        let mut um = u0;
        up[j] += del;
        um[j] -= del;
        if j == 2 && um[j] < 0.0 {
            um[j] = u0[j];
        }
        let span = up[j] - um[j];
        ev.eval(&z0, &up, &mut fp, &mut yp)?;
        ev.eval(&z0, &um, &mut fm, &mut ym)?;
        for i in 0..n {
            b[(i, j)] = (fp[i] - fm[i]) / span;
        }
        for i in 0..ny {
            dm[(i, j)] = (yp[i] - ym[i]) / span;
        }
    }
    let model = Ss::new(a, b, c, dm).map_err(PlantError::from)?;
    let mut state_names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    state_names.push("omega_r".into());
    for j in 0..m {
        state_names.push(format!("T_line_{j}"));
    }
    state_names.push("T_g".into());
    state_names.push("T_r".into());
    for j in 0..k {
        state_names.push(format!("rho_delay_{j}"));
    }
    Ok(DynamicLinearization {
        ss: model,
        state_names,
        inputs: line
            .input_names()
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect(),
        outputs: OUTPUTS.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect(),
        x0: z0,
        u0,
        y0,
        steady: ss,
        equilibrium_residual,
    })
}

impl DynamicLinearization {
    /// A short summary for reports.
    pub fn summary(&self) -> DynamicLinearizationSummary {
        DynamicLinearizationSummary {
            n_states: self.x0.len(),
            inputs: self.inputs.iter().map(|(n, _)| n.clone()).collect(),
            outputs: self.outputs.iter().map(|(n, _)| n.clone()).collect(),
            equilibrium_residual: self.equilibrium_residual,
        }
    }
}
