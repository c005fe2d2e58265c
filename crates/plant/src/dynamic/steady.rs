//! The steady state (operating point) of the dynamic line for given inputs.
//!
//! At rest the motor's torque balances the screw: the load force is `K_t i / h` with `i = V/R_a`, so the
//! **voltage sets the roll force**: `F = N_t K_t V / (h R_a)` ([`SteadyTarget::Voltage`]); the gap is where
//! the strip's force equals it (bisection on `F(h_f)`, monotone between the bite limit and `h_in`). A
//! [`SteadyTarget::Gap`] fixes the gap instead and returns the voltage that holds it (a trim).
//!
//! The heated line solves `m_dot de/dx = I^2 r_e(T)/(w h) - 2 (w + h) q_s(T)`, `T(0) = T_in`, with RK4 along
//! `x` (400 steps), the current from the power demand by fixed point `I = sqrt(P/R_A)` (or the current
//! demand), both within the supply limits. The gap and roll temperatures solve
//! `m_dot (e_N - e(T_g)) + eta P_pl + P_B,strip - G (T_g - T_r) = 0`,
//! `G (T_g - T_r) + P_B,roll - G_c (T_r - T_cool) = 0` (Newton), in a fixed point with the gap algebra
//! (flow stress at `T_g`, strip speed from mass conservation) until `T_g` changes by less than 1e-9 relative.

use serde::Serialize;

use crate::dynamic::mechanics::{thrust_constant, GapState};
use crate::dynamic::params::CurrentPath;
use crate::dynamic::DynamicLine;
use crate::error::{PlantError, Result};

/// What the steady state holds fixed besides the roll speed and the heating.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum SteadyTarget {
    /// The actuator voltage (V): the roll force follows.
    Voltage(f64),
    /// The roll gap `h_f` (m): the voltage follows.
    Gap(f64),
}

/// An operating point of the dynamic line with its summary quantities (SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicSteadyState {
    /// The inputs `[V_a, roll speed (configured unit), heating (W or A)]`.
    pub inputs: [f64; 3],
    /// Actuator voltage (V).
    pub actuator_voltage_v: f64,
    /// Roll angular speed (rad/s).
    pub roll_speed_rad_per_s: f64,
    /// Mass flow of the strip (kg/s).
    pub mass_flow_kg_per_s: f64,
    /// Electrical power of the heating supply (W).
    pub heating_power_w: f64,
    /// Of which into the strip (W).
    pub heating_to_strip_w: f64,
    /// Through-gap (path B) power into the strip (W).
    pub through_gap_strip_w: f64,
    /// Through-gap (path B) contact power into the rolls (W).
    pub through_gap_roll_w: f64,
    /// Deformation heat into the strip, `eta Y_p eps_dot V_g` (W).
    pub deformation_power_w: f64,
    /// Plastic power `Y_p eps_dot V_g` (W).
    pub plastic_power_w: f64,
    /// Power of the roll pair `F L omega` (W).
    pub roll_power_w: f64,
    /// Entry temperature (K).
    pub t_in_k: f64,
    /// Temperature at the end of the heated length (K).
    pub t_heated_exit_k: f64,
    /// Gap temperature (K).
    pub t_gap_k: f64,
    /// Roll temperature (K).
    pub t_roll_k: f64,
    /// Roll force (N).
    pub force_n: f64,
    /// Mean roll pressure (Pa).
    pub pressure_pa: f64,
    /// Peak pressure (Pa).
    pub peak_pressure_pa: f64,
    /// Exit relative density.
    pub density_exit: f64,
    /// Gap (m).
    pub gap_m: f64,
    /// Draft (m).
    pub draft_m: f64,
    /// Strain.
    pub strain: f64,
    /// Strain rate (1/s).
    pub strain_rate_per_s: f64,
    /// Contact length (m).
    pub contact_length_m: f64,
    /// Actuator load position (m).
    pub load_position_m: f64,
    /// Motor current (A).
    pub motor_current_a: f64,
    /// Heating current (A).
    pub supply_current_a: f64,
    /// Heating voltage (V).
    pub supply_voltage_v: f64,
    /// Heated-line resistance (Ohm; path A).
    pub heated_resistance_ohm: f64,
    /// Convection and radiation from the heated line (W).
    pub line_losses_w: f64,
    /// Roll cooling (W).
    pub roll_cooling_w: f64,
    /// Strip entry speed (m/s).
    pub entry_speed_m_per_s: f64,
    /// Strip exit speed (m/s).
    pub exit_speed_m_per_s: f64,
    /// Specific heat when the properties are constant (J/kg/K).
    pub cp_j_per_kg_k: Option<f64>,
    /// Whether the actuator holds it within its voltage limit and stroke and the supply within its limits.
    pub within_limits: bool,
    /// What is outside a limit, in words.
    pub notes: Vec<String>,
    /// Heated-line temperature profile: positions (m from the entry) ...
    pub profile_x_m: Vec<f64>,
    /// ... and temperatures (K).
    pub profile_t_k: Vec<f64>,
    /// The actuator's holding state.
    pub actuator_state: Vec<f64>,
    /// The gap quantities.
    pub gap: GapState,
}

/// How the steady heated line is discretized along `x`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LineScheme {
    /// RK4 on the ODE with this many steps (accurate; initial state of the simulation).
    Rk4(usize),
    /// First-order upwind cells (the linear model's discretization); cell temperatures at the nodes 1..=M.
    Upwind(usize),
}

pub(crate) struct LineProfile {
    pub xs: Vec<f64>,
    pub ts: Vec<f64>,
    pub resistance: f64,
    pub current: f64,
    pub voltage: f64,
    pub power: f64,
    pub limited: bool,
    pub losses: f64,
    pub e_exit: f64,
    pub t_exit: f64,
}

/// The steady heated line for entry speed `v_in` and heating demand `heat`.
pub(crate) fn heated_line_steady(line: &DynamicLine, v_in: f64, heat: f64, scheme: LineScheme) -> Result<LineProfile> {
    let (n, upwind) = match scheme {
        LineScheme::Rk4(n) => (n.max(1), false),
        LineScheme::Upwind(m) => (m.max(1), true),
    };
    let p = line.params();
    let d = line.disturbances();
    let (w, h, rho) = (p.strip.width_m, d.entry_thickness_m, d.entry_density);
    let props = line.thermal_props();
    let el = line.electrical();
    let s = el.percolation(rho);
    let m_dot = p.strip.solid_density_kg_per_m3 * rho * w * h * v_in;
    if !(m_dot > 0.0) {
        return Err(PlantError::TrimFailed {
            target: v_in,
            residual: f64::NAN,
            reason: "no steady state with the strip at rest (entry speed zero)".into(),
        });
    }
    let lh = p.electrical.heated_length_m;
    let dx = lh / n as f64;
    let path_a = p.electrical.path == CurrentPath::HeatedLength;
    let mut current = 0.0;
    let mut supply = crate::dynamic::electrical::Supply::default();
    let mut resistance = el.compact(d.entry_temperature_k, s) * lh / (w * h);
    if path_a {
        supply = el.supply(heat, resistance);
        current = supply.current_a;
    }
    let mut out = None;
    let mut over_final = None;
    if path_a && heat > 0.0 {
        // First guess of the resistance: the line heated linearly to the lossless exit temperature.
        let power = match p.electrical.input {
            crate::dynamic::params::HeatingInput::Power => heat,
            crate::dynamic::params::HeatingInput::Current => heat * heat * resistance,
        };
        let e_out = props.enthalpy(d.entry_temperature_k) + power / m_dot;
        let t_out = props.temperature(e_out, 1000.0).min(p.strip.solidus_k);
        let mut r = 0.0;
        for k in 0..8 {
            let tk = d.entry_temperature_k + (k as f64 + 0.5) / 8.0 * (t_out - d.entry_temperature_k);
            r += el.compact(tk, s) * lh / 8.0 / (w * h);
        }
        resistance = r;
        supply = el.supply(heat, resistance);
        current = supply.current_a;
    }
    for _ in 0..60 {
        let mut over: Option<f64> = None;
        let i2 = current * current;
        let mut e = props.enthalpy(d.entry_temperature_k);
        let mut t = d.entry_temperature_k;
        let mut xs = Vec::with_capacity(n + 1);
        let mut ts = Vec::with_capacity(n + 1);
        let rate = |e: f64, guess: f64| -> (f64, f64) {
            let t = props.temperature(e, guess);
            let q = i2 * el.compact(t, s) / (w * h) - 2.0 * (w + h) * props.surface_loss(t);
            (q / m_dot, t)
        };
        xs.push(0.0);
        ts.push(t);
        let (mut r_int, mut loss_int) = (0.0, 0.0);
        let mut r_prev = el.compact(t, s);
        let mut l_prev = props.surface_loss(t);
        for j in 0..n {
            if upwind {
                // 0 = -(e_j - e_{j-1})/dx + rate(e_j): Newton on e_j (implicit Euler in x).
                let e_prev = e;
                let mut ej = e_prev + dx * rate(e_prev, t).0;
                for _ in 0..30 {
                    let (r0, tj) = rate(ej, t);
                    let de = 1e-6 * ej.abs().max(1e3);
                    let (r1, _) = rate(ej + de, tj);
                    let g = -(ej - e_prev) / dx + r0;
                    let dg = -1.0 / dx + (r1 - r0) / de;
                    let step = g / dg;
                    ej -= step;
                    if step.abs() < 1e-13 * ej.abs().max(1e3) {
                        break;
                    }
                }
                e = ej;
            } else {
                let (k1, _) = rate(e, t);
                let (k2, _) = rate(e + 0.5 * dx * k1, t);
                let (k3, _) = rate(e + 0.5 * dx * k2, t);
                let (k4, _) = rate(e + dx * k3, t);
                e += dx / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            t = props.temperature(e, t);
            if !(t.is_finite() && t < p.strip.solidus_k) {
                // Over the solidus: an error only once the current has converged (early passes of the power
                // fixed point may overshoot); meanwhile continue at the solidus.
                if over.is_none() {
                    over = Some((j + 1) as f64 * dx);
                }
                t = p.strip.solidus_k;
                e = props.enthalpy(t);
            }
            xs.push((j + 1) as f64 * dx);
            ts.push(t);
            let (r_now, l_now) = (el.compact(t, s), props.surface_loss(t));
            if upwind {
                r_int += r_now * dx;
                loss_int += l_now * dx;
            } else {
                r_int += 0.5 * (r_prev + r_now) * dx;
                loss_int += 0.5 * (l_prev + l_now) * dx;
            }
            r_prev = r_now;
            l_prev = l_now;
        }
        resistance = r_int / (w * h);
        let prof = LineProfile {
            xs,
            ts,
            resistance,
            current,
            voltage: current * resistance,
            power: i2 * resistance,
            limited: supply.limited,
            losses: 2.0 * (w + h) * loss_int,
            e_exit: e,
            t_exit: t,
        };
        over_final = over;
        if !path_a {
            out = Some(prof);
            break;
        }
        supply = el.supply(heat, resistance);
        let done = (supply.current_a - current).abs() <= 1e-11 * current.max(1e-300);
        current = supply.current_a;
        out = Some(prof);
        if done {
            break;
        }
    }
    if let Some(x) = over_final {
        return Err(PlantError::TrimFailed {
            target: heat,
            residual: x,
            reason: format!(
                "the heated line reaches the solidus ({} K) at x = {x:.4} m: no steady state",
                p.strip.solidus_k
            ),
        });
    }
    let mut prof = out.expect("at least one pass");
    prof.limited = supply.limited;
    Ok(prof)
}

struct GapBalance {
    t_g: f64,
    t_r: f64,
    p_strip: f64,
    p_roll: f64,
    supply: crate::dynamic::electrical::Supply,
    cooling: f64,
}

/// Gap and roll temperatures for inflow enthalpy `e_n`, mass flow `m_dot`, with the gap state `gs`.
fn gap_balance(line: &DynamicLine, gs: &GapState, e_n: f64, m_dot: f64, heat: f64, t_guess: f64) -> Result<GapBalance> {
    let p = line.params();
    let props = line.thermal_props();
    let el = line.electrical();
    let d = line.disturbances();
    let eta = p.thermal.deformation_heat_efficiency;
    let w = p.strip.width_m;
    let g = if p.thermal.roll_contact {
        2.0 * d.contact_conductance_w_per_m2_k * w * gs.contact_length_m
    } else {
        0.0
    };
    let gc = p.rolls.cooling_conductance_w_per_k;
    let tc = p.rolls.cooling_temperature_k;
    let mut t = t_guess;
    let mut p_strip = 0.0;
    let mut p_roll = 0.0;
    let mut supply = crate::dynamic::electrical::Supply::default();
    for _ in 0..100 {
        if p.electrical.path == CurrentPath::ThroughGap && gs.contact {
            let rho_mean = 0.5 * (gs.entry_density + gs.exit_density);
            let re = el.compact(t, el.percolation(rho_mean));
            let l = gs.contact_length_m;
            let r_bulk = re * 0.5 * (gs.entry_thickness_m + gs.gap_m) / (w * l);
            let ce = el.contact_conductance(gs.mean_pressure_pa, re);
            let r_c = if ce > 0.0 { 2.0 / (ce * w * l) } else { f64::INFINITY };
            supply = el.supply(heat, r_bulk + r_c);
            let i2 = supply.current_a * supply.current_a;
            let pc = if r_c.is_finite() { i2 * r_c } else { 0.0 };
            p_strip = i2 * r_bulk + el.contact_split * pc;
            p_roll = (1.0 - el.contact_split) * pc;
        }
        let q = eta * gs.plastic_power_w + p_strip;
        // roll: T_r = (G T + P_roll + G_c T_c)/(G + G_c)
        let (g_eff, roll_src) = if g + gc > 0.0 {
            (g * gc / (g + gc), g * (p_roll - 0.0) / (g + gc))
        } else {
            (0.0, 0.0)
        };
        // f(T) = m_dot (e_n - e(T)) + q - g_eff (T - T_c) + roll_src  (g (T - T_r) = g_eff (T - T_c) - roll_src)
        let f = |t: f64| m_dot * (e_n - props.enthalpy(t)) + q - g_eff * (t - tc) + roll_src;
        let mut tn = t;
        for _ in 0..50 {
            let df = -m_dot * props.cp(tn) - g_eff;
            let step = f(tn) / df;
            tn -= step;
            if step.abs() < 1e-12 * tn {
                break;
            }
        }
        let done = (tn - t).abs() < 1e-11 * t;
        t = tn;
        if p.electrical.path == CurrentPath::HeatedLength || done {
            break;
        }
    }
    let t_r = if g + gc > 0.0 {
        (g * t + p_roll + gc * tc) / (g + gc)
    } else {
        tc
    };
    Ok(GapBalance {
        t_g: t,
        t_r,
        p_strip,
        p_roll,
        supply,
        cooling: gc * (t_r - tc),
    })
}

fn gap_for_force(line: &DynamicLine, h_in: f64, rho_in: f64, t_g: f64, omega: f64, force: f64) -> Result<GapState> {
    let p = line.params();
    let gm = line.gap_model();
    let mu = line.disturbances().friction;
    let r = p.rolls.radius_m;
    let max_draft = (2.0 * r * (1.0 - mu.atan().cos())).min(h_in);
    let mut lo = h_in - max_draft * (1.0 - 1e-9);
    if lo <= 0.0 {
        lo = 1e-9 * h_in;
    }
    let f_lo = gm.solve(h_in, lo, rho_in, t_g, omega, mu)?.force_n;
    if force > f_lo {
        return Err(PlantError::TrimFailed {
            target: force,
            residual: force - f_lo,
            reason: format!(
                "the roll force {force:.4e} N exceeds {f_lo:.4e} N at the bite limit (draft {max_draft:.4e} m)"
            ),
        });
    }
    let mut hi = h_in;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let f = gm.solve(h_in, mid, rho_in, t_g, omega, mu)?.force_n;
        if f > force {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-14 * h_in {
            break;
        }
    }
    gm.solve(h_in, 0.5 * (lo + hi), rho_in, t_g, omega, mu)
}

/// Solves the steady state (module documentation).
pub(crate) fn solve(
    line: &DynamicLine,
    target: SteadyTarget,
    roll_speed: f64,
    heating: f64,
) -> Result<DynamicSteadyState> {
    solve_with(line, target, roll_speed, heating, LineScheme::Rk4(400))
}

/// [`solve`] with a chosen heated-line discretization.
pub(crate) fn solve_with(
    line: &DynamicLine,
    target: SteadyTarget,
    roll_speed: f64,
    heating: f64,
    scheme: LineScheme,
) -> Result<DynamicSteadyState> {
    let p = line.params();
    if !(roll_speed.is_finite() && roll_speed > 0.0) {
        return Err(PlantError::param(
            "roll_speed",
            roll_speed,
            "must be positive: a speed of zero stops the strip",
        ));
    }
    if !(heating.is_finite() && heating >= 0.0) {
        return Err(PlantError::param("heating", heating, "must be finite and not negative"));
    }
    let d = *line.disturbances();
    let omega = p.speed_input_to_rad_per_s(roll_speed);
    let act = line.actuator();
    let a = &p.actuator;
    let kt_h = thrust_constant(act);
    let stand = line.stand();
    let gm = line.gap_model();
    let (h_in, rho_in) = (d.entry_thickness_m, d.entry_density);
    let props = line.thermal_props();
    let mut t_g = d.entry_temperature_k;
    let mut gs;
    let mut prof;
    let mut bal;
    let mut v_prev = f64::NAN;
    let mut iters = 0;
    let gap_at = |t_g: f64| -> Result<GapState> {
        match target {
            SteadyTarget::Gap(h) => {
                if !(h.is_finite() && h > 0.0) {
                    return Err(PlantError::param("gap", h, "must be positive"));
                }
                gm.solve(h_in, h, rho_in, t_g, omega, d.friction)
            }
            SteadyTarget::Voltage(v) => {
                if !v.is_finite() {
                    return Err(PlantError::param("voltage", v, "must be finite"));
                }
                if v > 0.0 {
                    gap_for_force(
                        line,
                        h_in,
                        rho_in,
                        t_g,
                        omega,
                        stand.ratio * kt_h * v / a.resistance_ohm,
                    )
                } else {
                    // The load rests on the lower stop (x_L = 0): the stand equation at x_L = 0.
                    let h_free = stand.gap(0.0, 0.0);
                    if h_free >= h_in {
                        return gm.solve(h_in, h_free, rho_in, t_g, omega, d.friction);
                    }
                    let (mut lo, mut hi) = (h_free, h_in);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        let f = gm.solve(h_in, mid, rho_in, t_g, omega, d.friction)?.force_n;
                        if mid - h_free - f / stand.stiffness < 0.0 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                        if hi - lo < 1e-14 * h_in {
                            break;
                        }
                    }
                    gm.solve(h_in, 0.5 * (lo + hi), rho_in, t_g, omega, d.friction)
                }
            }
        }
    };
    loop {
        iters += 1;
        gs = gap_at(t_g)?;
        let v_in = gs.entry_speed_m_per_s;
        prof = heated_line_steady(line, v_in, heating, scheme)?;
        let m_dot = p.strip.solid_density_kg_per_m3 * rho_in * p.strip.width_m * h_in * v_in;
        let t_guess = if iters == 1 { prof.t_exit } else { t_g };
        bal = gap_balance(line, &gs, prof.e_exit, m_dot, heating, t_guess)?;
        let done = (bal.t_g - t_g).abs() < 1e-10 * t_g && (v_in - v_prev).abs() <= 1e-12 * v_in;
        t_g = bal.t_g;
        v_prev = v_in;
        if !(t_g.is_finite() && t_g < p.strip.solidus_k) {
            return Err(PlantError::TrimFailed {
                target: heating,
                residual: t_g,
                reason: format!("the gap reaches the solidus ({} K): no steady state", p.strip.solidus_k),
            });
        }
        if done || iters >= 200 {
            break;
        }
    }
    if iters >= 200 {
        return Err(PlantError::TrimFailed {
            target: heating,
            residual: f64::NAN,
            reason: "the gap temperature did not converge in 200 iterations".into(),
        });
    }
    let force = gs.force_n;
    let position = match target {
        SteadyTarget::Voltage(v) if v <= 0.0 => 0.0,
        _ => stand.position(gs.gap_m, force),
    };
    let f_load = force / stand.ratio;
    let (x_act, v_hold) = line.holding_state(position, f_load);
    let voltage = match target {
        SteadyTarget::Voltage(v) => v,
        SteadyTarget::Gap(_) => v_hold,
    };
    let mut notes = Vec::new();
    if voltage.abs() > a.voltage_limit_v {
        notes.push(format!(
            "holding the force needs {voltage:.4} V, beyond the actuator supply limit {} V",
            a.voltage_limit_v
        ));
    }
    if !(0.0..=a.stroke_m).contains(&position) {
        notes.push(format!(
            "the load position {position:.4e} m lies outside the stroke 0..{} m",
            a.stroke_m
        ));
    }
    if prof.limited || bal.supply.limited {
        notes.push("the heating supply is at a limit".into());
    }
    let (supply_i, supply_v, supply_p) = match p.electrical.path {
        CurrentPath::HeatedLength => (prof.current, prof.voltage, prof.power),
        CurrentPath::ThroughGap => (bal.supply.current_a, bal.supply.voltage_v, bal.supply.power_w),
    };
    let m_dot = p.strip.solid_density_kg_per_m3 * rho_in * p.strip.width_m * h_in * gs.entry_speed_m_per_s;
    let eta = p.thermal.deformation_heat_efficiency;
    Ok(DynamicSteadyState {
        inputs: [voltage, roll_speed, heating],
        actuator_voltage_v: voltage,
        roll_speed_rad_per_s: omega,
        mass_flow_kg_per_s: m_dot,
        heating_power_w: supply_p,
        heating_to_strip_w: match p.electrical.path {
            CurrentPath::HeatedLength => prof.power,
            CurrentPath::ThroughGap => bal.p_strip,
        },
        through_gap_strip_w: bal.p_strip,
        through_gap_roll_w: bal.p_roll,
        deformation_power_w: eta * gs.plastic_power_w,
        plastic_power_w: gs.plastic_power_w,
        roll_power_w: gs.roll_power_w,
        t_in_k: d.entry_temperature_k,
        t_heated_exit_k: prof.t_exit,
        t_gap_k: bal.t_g,
        t_roll_k: bal.t_r,
        force_n: force,
        pressure_pa: gs.mean_pressure_pa,
        peak_pressure_pa: gs.peak_pressure_pa,
        density_exit: gs.exit_density,
        gap_m: gs.gap_m,
        draft_m: gs.draft_m,
        strain: gs.strain,
        strain_rate_per_s: gs.strain_rate_per_s,
        contact_length_m: gs.contact_length_m,
        load_position_m: position,
        motor_current_a: x_act[0],
        supply_current_a: supply_i,
        supply_voltage_v: supply_v,
        heated_resistance_ohm: prof.resistance,
        line_losses_w: prof.losses,
        roll_cooling_w: bal.cooling,
        entry_speed_m_per_s: gs.entry_speed_m_per_s,
        exit_speed_m_per_s: gs.exit_speed_m_per_s,
        cp_j_per_kg_k: props.constant_cp(),
        within_limits: notes.is_empty(),
        notes,
        profile_x_m: prof.xs,
        profile_t_k: prof.ts,
        actuator_state: x_act,
        gap: gs,
    })
}
