//! The thermal model: properties, the heated line (moving material cells), the gap cell and the roll.
//!
//! **Properties.** `c_p(T)`: AISI 304 `2.484e-7 T^3 - 7.321e-4 T^2 + 0.840 T + 253.7` J/kg/K, fitted to
//! 1495 K [S11] (monotone and positive for T > 0), or a constant (`thermal.constant_properties`). The thermal
//! states carry the specific enthalpy `e(T) = int_{298.15 K}^T c_p dT` (closed form); the temperature follows
//! by Newton's method, so every energy is a state function and the balance closes to rounding.
//!
//! **Heated line** (path A heats it, path B only cools it). The spec's equation
//! `rho_m c_p (T_t + v T_x) = J^2 r_e(T) - (P/A)[h_cv (T - T_inf) + eps_r sigma (T^4 - T_inf^4)]` is solved along
//! its characteristics: the strip is a train of material cells that move with it (upwind at Courant number
//! one), so the transport has no numerical diffusion and its delay is exact to one thermal step at any speed.
//! Every thermal step the material that entered forms a new cell (or extends the newest while that is
//! shorter than `L_h / heated_cells`); a cell keeps its density and thickness, so entry disturbances travel
//! with the strip. Heat per cell over a step (explicit in T, exact in energy): Joule `I^2 r_e l / (w h)` for
//! the part of the cell inside the heated length, minus the surface loss `2 (w + h) l q_s(T)`. The material
//! crossing `x = L_h` in a step carries its cells' enthalpy into the gap.
//!
//! **Gap cell** (mass `m_g = rho_s w L (rho_in h_in + rho_f h_f)/2`, `L >= L_min`):
//! `m_g e_g' = m_dot (e_N - e_g) + eta Y_p eps_dot V_g + P_B,strip + f P_B,contact - G (T_g - T_r)`,
//! `G = 2 h_c w L` (two rolls, [S10]). With `T_g` linearized about the step's start the equation is linear in
//! `e_g` and is advanced exactly (exponential), so a short contact time (`t_c = L/v`, stiff) is no problem;
//! the fluxes are integrated with the same exact mean, so the energy bookkeeping is exact.
//!
//! **Roll**: `C_r T_r' = G (T_g - T_r) + (1 - f) P_B,contact - h_rc A_rc (T_r - T_cool)`, exact exponential
//! with the strip heat of the gap step.

use crate::dynamic::params::DynamicLineParams;

/// Stefan-Boltzmann constant (W/m^2/K^4).
pub const STEFAN_BOLTZMANN: f64 = 5.670_374_419e-8;
/// Reference temperature of the enthalpy (K).
pub const ENTHALPY_REFERENCE_K: f64 = 298.15;

/// Specific heat and surface loss laws.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalProps {
    constant_cp: Option<f64>,
    emissivity: f64,
    h_cv: f64,
    t_inf: f64,
    e_ref: f64,
}

const CP: [f64; 4] = [2.484e-7, -7.321e-4, 0.840, 253.7];

fn cp304(t: f64) -> f64 {
    ((CP[0] * t + CP[1]) * t + CP[2]) * t + CP[3]
}

fn e304(t: f64) -> f64 {
    (((CP[0] / 4.0 * t + CP[1] / 3.0) * t + CP[2] / 2.0) * t + CP[3]) * t
}

impl ThermalProps {
    /// From validated parameters.
    pub fn new(p: &DynamicLineParams) -> Self {
        let t = &p.thermal;
        let constant_cp = t.constant_properties.then_some(t.heat_capacity_j_per_kg_k);
        ThermalProps {
            constant_cp,
            emissivity: if t.radiation { t.emissivity } else { 0.0 },
            h_cv: if t.convection { t.convection_w_per_m2_k } else { 0.0 },
            t_inf: t.ambient_temperature_k,
            e_ref: if constant_cp.is_some() {
                0.0
            } else {
                e304(ENTHALPY_REFERENCE_K)
            },
        }
    }

    /// The constant specific heat, when properties are frozen.
    pub fn constant_cp(&self) -> Option<f64> {
        self.constant_cp
    }

    /// Upper end of the `c_p` fit (K), when the polynomial is used.
    pub fn cp_validity_max_k(&self) -> Option<f64> {
        self.constant_cp.is_none().then_some(1495.0)
    }

    /// Specific heat (J/kg/K).
    pub fn cp(&self, t: f64) -> f64 {
        match self.constant_cp {
            Some(c) => c,
            None => cp304(t.max(1.0)),
        }
    }

    /// Specific enthalpy relative to 298.15 K (J/kg).
    pub fn enthalpy(&self, t: f64) -> f64 {
        match self.constant_cp {
            Some(c) => c * (t - ENTHALPY_REFERENCE_K),
            None => e304(t) - self.e_ref,
        }
    }

    /// Temperature of a specific enthalpy, Newton from `guess` (K).
    pub fn temperature(&self, e: f64, guess: f64) -> f64 {
        match self.constant_cp {
            Some(c) => ENTHALPY_REFERENCE_K + e / c,
            None => {
                let mut t = if guess.is_finite() && guess > 1.0 {
                    guess
                } else {
                    1000.0
                };
                for _ in 0..8 {
                    let dt = (self.enthalpy(t) - e) / cp304(t);
                    t -= dt;
                    if dt.abs() < 1e-10 * t {
                        break;
                    }
                }
                t
            }
        }
    }

    /// One Newton step of `e(T) = e` from `t` (the hot loop's update: the enthalpy is the state, so the tiny
    /// remainder is corrected at the next step and never accumulates).
    #[inline]
    pub fn temperature_step(&self, e: f64, t: f64) -> f64 {
        match self.constant_cp {
            Some(c) => ENTHALPY_REFERENCE_K + e / c,
            None => t - (e304(t) - self.e_ref - e) / cp304(t),
        }
    }

    /// Surface heat loss (W/m^2) by convection and radiation at surface temperature `t`.
    pub fn surface_loss(&self, t: f64) -> f64 {
        let mut q = self.h_cv * (t - self.t_inf);
        if self.emissivity > 0.0 {
            let (t2, a2) = (t * t, self.t_inf * self.t_inf);
            q += self.emissivity * STEFAN_BOLTZMANN * (t2 * t2 - a2 * a2);
        }
        q
    }
}

/// Result of one heated-line step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeatedLineStep {
    /// Joule energy deposited (J).
    pub heating_j: f64,
    /// Surface losses (J).
    pub losses_j: f64,
    /// Enthalpy carried in at the entry (J).
    pub enthalpy_in_j: f64,
    /// Mass that crossed into the gap (kg).
    pub mass_out_kg: f64,
    /// Enthalpy that crossed into the gap (J).
    pub enthalpy_out_j: f64,
    /// Relative density of the material that crossed (mass weighted).
    pub density_out: f64,
    /// Thickness of the material that crossed (m).
    pub thickness_out: f64,
    /// Highest temperature in the heated length (K) and where (m from the entry).
    pub t_max_k: f64,
    /// Position of `t_max_k` (m).
    pub t_max_x_m: f64,
    /// Lowest temperature inside the heated length (K).
    pub t_min_k: f64,
}

/// The heated line as a ring buffer of moving material cells (fixed capacity, no allocation while stepping).
#[derive(Debug, Clone)]
pub struct HeatedLine {
    /// Heated length `L_h` (m).
    pub length_m: f64,
    width: f64,
    rho_s: f64,
    min_cell: f64,
    cap: usize,
    head: usize,
    count: usize,
    total: f64,
    len: Vec<f64>,
    e: Vec<f64>,
    t: Vec<f64>,
    rho: Vec<f64>,
    h: Vec<f64>,
    perc: Vec<f64>,
    re: Vec<f64>,
    /// `1/(w h)` (1/m^2).
    inv_area: Vec<f64>,
    /// Perimeter `2 (w + h)` (m).
    perim: Vec<f64>,
    /// `1/(rho_s rho w h)`: inverse mass per length (m/kg).
    inv_mpl: Vec<f64>,
}

impl HeatedLine {
    /// An empty line for validated parameters.
    pub fn new(p: &DynamicLineParams) -> Self {
        let cap = p.thermal.heated_cells + 8;
        HeatedLine {
            length_m: p.electrical.heated_length_m,
            width: p.strip.width_m,
            rho_s: p.strip.solid_density_kg_per_m3,
            min_cell: p.electrical.heated_length_m / p.thermal.heated_cells as f64,
            cap,
            head: 0,
            count: 0,
            total: 0.0,
            len: vec![0.0; cap],
            e: vec![0.0; cap],
            t: vec![0.0; cap],
            rho: vec![0.0; cap],
            h: vec![0.0; cap],
            perc: vec![0.0; cap],
            re: vec![0.0; cap],
            inv_area: vec![0.0; cap],
            perim: vec![0.0; cap],
            inv_mpl: vec![0.0; cap],
        }
    }

    #[inline]
    fn set_material(&mut self, i: usize, rho: f64, h: f64, s: f64) {
        self.rho[i] = rho;
        self.h[i] = h;
        self.perc[i] = s;
        self.inv_area[i] = 1.0 / (self.width * h);
        self.perim[i] = 2.0 * (self.width + h);
        self.inv_mpl[i] = 1.0 / (self.rho_s * rho * self.width * h);
    }

    /// The two contiguous index ranges of the ring, oldest first.
    #[inline]
    fn ranges(&self) -> [std::ops::Range<usize>; 2] {
        let end = self.head + self.count;
        if end <= self.cap {
            [self.head..end, 0..0]
        } else {
            [self.head..self.cap, 0..end - self.cap]
        }
    }

    /// Length of the oldest cell inside `[0, L_h]` (the only one that can stick out).
    #[inline]
    fn oldest_inside(&self) -> f64 {
        let l = self.len[self.head];
        (self.length_m - (self.total - l)).clamp(0.0, l)
    }

    /// Shortest cell length (m).
    pub fn min_cell_m(&self) -> f64 {
        self.min_cell
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.count
    }

    #[inline]
    fn idx(&self, k: usize) -> usize {
        // k = 0 is the oldest (nearest the gap); no division in the hot loops.
        let j = self.head + k;
        if j >= self.cap {
            j - self.cap
        } else {
            j
        }
    }

    #[inline]
    fn pop_oldest(&mut self) {
        self.total -= self.len[self.head];
        self.head = if self.head + 1 == self.cap { 0 } else { self.head + 1 };
        self.count -= 1;
    }

    /// Fills the line `[0, L_h]` (plus one cell beyond) with cells of length about `cell_m`, temperatures from
    /// `temp_at(x)` (x from the entry), density `rho`, thickness `h`, percolation factor `s`.
    pub fn fill(&mut self, props: &ThermalProps, cell_m: f64, rho: f64, h: f64, s: f64, temp_at: impl Fn(f64) -> f64) {
        // n + 1 equal cells of length l with (n + 1/2) l = L_h: the oldest straddles L_h by half a cell, the
        // newest starts at the entry, every cell at least `cell_m` long (so the first entering material starts a
        // new cell).
        let cell = cell_m.max(self.min_cell);
        let n = ((self.length_m / cell - 0.5).floor().max(0.0) as usize).min(self.cap - 8);
        let l = self.length_m / (n as f64 + 0.5);
        self.head = 0;
        self.count = 0;
        for k in 0..=n {
            let lead = self.length_m + 0.5 * l - k as f64 * l;
            let x = (lead - 0.5 * l).clamp(0.0, self.length_m);
            let t = temp_at(x);
            let i = self.idx(self.count);
            self.len[i] = l;
            self.t[i] = t;
            self.e[i] = props.enthalpy(t);
            self.set_material(i, rho, h, s);
            self.re[i] = 0.0;
            self.count += 1;
        }
        self.total = (0..self.count).map(|k| self.len[self.idx(k)]).sum();
    }

    /// Total material length held (m), from the entry to the leading edge of the oldest cell.
    pub fn total_length(&self) -> f64 {
        self.total
    }

    /// Stored enthalpy of the material inside `[0, L_h]` (J).
    pub fn stored_j(&self) -> f64 {
        let mut x = 0.0;
        let mut s = 0.0;
        for k in (0..self.count).rev() {
            let i = self.idx(k);
            let inside = (self.length_m - x).clamp(0.0, self.len[i]);
            s += self.rho_s * self.rho[i] * self.width * self.h[i] * inside * self.e[i];
            x += self.len[i];
        }
        s
    }

    /// Temperature of the material at `x` (m from the entry); the entry temperature is not known here, so
    /// `x` beyond the cells returns the oldest cell's.
    pub fn temperature_at(&self, x: f64) -> f64 {
        let mut pos = 0.0;
        for k in (0..self.count).rev() {
            let i = self.idx(k);
            pos += self.len[i];
            if x < pos {
                return self.t[i];
            }
        }
        if self.count > 0 {
            self.t[self.idx(0)]
        } else {
            f64::NAN
        }
    }

    /// Temperature of the material at the end of the heated length (K): the oldest cell (cells wholly past
    /// `L_h` are dropped, so the oldest one straddles it, or is the nearest when the line is not full).
    pub fn exit_temperature(&self) -> f64 {
        if self.count == 0 {
            return f64::NAN;
        }
        self.t[self.head]
    }

    /// Density and thickness of the material at the end of the heated length (what enters the gap next).
    pub fn exit_material(&self) -> (f64, f64) {
        (self.rho[self.head], self.h[self.head])
    }

    /// Path A resistance `int r_e dx / (w h)` over the heated length (Ohm), caching each cell's `r_e`.
    pub fn resistance(&mut self, el: &crate::dynamic::electrical::Electrical) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let [c3, c2, c1, c0] = el.bulk_cubic();
        let mut r = 0.0;
        for range in self.ranges() {
            let (t, perc, re, len, ia) = (
                &self.t[range.clone()],
                &self.perc[range.clone()],
                &mut self.re[range.clone()],
                &self.len[range.clone()],
                &self.inv_area[range.clone()],
            );
            for k in 0..t.len() {
                let tk = t[k];
                let rb = (((c3 * tk + c2) * tk + c1) * tk + c0).max(1e-12);
                re[k] = rb / perc[k].max(1e-12);
                r += re[k] * len[k] * ia[k];
            }
        }
        // The oldest cell counts only with its part inside.
        let i = self.head;
        r -= self.re[i] * (self.len[i] - self.oldest_inside()) * self.inv_area[i];
        r
    }

    /// One thermal step of `dt` seconds: heat with current `current_a` (path A; zero for path B), cool, then
    /// move by `advance_m` with new material `(t_in, rho_in, h_in, s_in)` entering.
    /// [`HeatedLine::resistance`] must have been called on the current state (it caches `r_e`).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        props: &ThermalProps,
        dt: f64,
        current_a: f64,
        advance_m: f64,
        t_in: f64,
        rho_in: f64,
        h_in: f64,
        s_in: f64,
    ) -> HeatedLineStep {
        let mut out = HeatedLineStep {
            t_max_k: f64::NEG_INFINITY,
            t_min_k: f64::INFINITY,
            ..HeatedLineStep::default()
        };
        let i2 = current_a * current_a;
        let w = self.width;
        let lh = self.length_m;
        // Heat and cool (explicit in T, exact in energy). Per unit length a cell gains `I^2 r_e/(w h)` and
        // loses `2 (w + h) q_s(T)`; the oldest cell only on its part inside L_h (its rate scaled by that
        // fraction). Branch-free over the two contiguous ranges of the ring.
        if self.count > 0 {
            let i0 = self.head;
            let frac0 = self.oldest_inside() / self.len[i0];
            let t_old0 = self.t[i0];
            let qj0 = i2 * self.re[i0] * self.inv_area[i0];
            let ql0 = self.perim[i0] * props.surface_loss(t_old0);
            let (mut heat, mut loss) = (0.0, 0.0);
            let (mut t_max, mut t_min) = (f64::NEG_INFINITY, f64::INFINITY);
            for range in self.ranges() {
                let r = range.clone();
                let (len, e, t, re, ia, pm, im) = (
                    &self.len[r.clone()],
                    &mut self.e[r.clone()],
                    &mut self.t[r.clone()],
                    &self.re[r.clone()],
                    &self.inv_area[r.clone()],
                    &self.perim[r.clone()],
                    &self.inv_mpl[r],
                );
                for k in 0..len.len() {
                    let qj = i2 * re[k] * ia[k];
                    let ql = pm[k] * props.surface_loss(t[k]);
                    heat += qj * len[k];
                    loss += ql * len[k];
                    e[k] += (qj - ql) * dt * im[k];
                    let tn = props.temperature_step(e[k], t[k]);
                    t[k] = tn;
                    t_max = t_max.max(tn);
                    t_min = t_min.min(tn);
                }
            }
            // The oldest cell is heated (uniformly, at the full rate per mass) only on its part inside L_h:
            // the part outside has already left with the enthalpy it had, so only the inside part counts.
            let l0 = self.len[i0];
            heat -= qj0 * l0 * (1.0 - frac0);
            loss -= ql0 * l0 * (1.0 - frac0);
            out.heating_j = heat * dt;
            out.losses_j = loss * dt;
            out.t_max_k = t_max;
            out.t_min_k = t_min;
            // Where the maximum is (only needed for a melt report; cheap enough here).
            let mut x = self.total;
            for k in 0..self.count {
                let i = self.idx(k);
                if self.t[i] == t_max {
                    out.t_max_x_m = (x - 0.5 * self.len[i]).clamp(0.0, lh);
                    break;
                }
                x -= self.len[i];
            }
        }
        // Move: the material in [L_h - d, L_h] crosses into the gap.
        let d = advance_m.max(0.0);
        if d > 0.0 {
            let lo = lh - d;
            let (mut m_out, mut h_out, mut rho_m, mut th_m) = (0.0, 0.0, 0.0, 0.0);
            let mut b = self.total;
            for k in 0..self.count {
                let i = self.idx(k);
                let a = b - self.len[i];
                let overlap = (b.min(lh) - a.max(lo)).max(0.0);
                if overlap > 0.0 {
                    let m = self.rho_s * self.rho[i] * w * self.h[i] * overlap;
                    m_out += m;
                    h_out += m * self.e[i];
                    rho_m += m * self.rho[i];
                    th_m += m * self.h[i];
                }
                if a <= lo {
                    break;
                }
                b = a;
            }
            out.mass_out_kg = m_out;
            out.enthalpy_out_j = h_out;
            if m_out > 0.0 {
                out.density_out = rho_m / m_out;
                out.thickness_out = th_m / m_out;
            }
            // Enter at the newest end.
            let e_in = props.enthalpy(t_in);
            out.enthalpy_in_j = self.rho_s * rho_in * w * h_in * d * e_in;
            let newest = if self.count > 0 {
                Some(self.idx(self.count - 1))
            } else {
                None
            };
            let merge = match newest {
                Some(n) => {
                    self.len[n] < self.min_cell && self.rho[n] == rho_in && self.h[n] == h_in && self.perc[n] == s_in
                }
                None => false,
            };
            if merge {
                let n = newest.expect("newest");
                let e_new = (self.len[n] * self.e[n] + d * e_in) / (self.len[n] + d);
                self.len[n] += d;
                self.total += d;
                self.e[n] = e_new;
                self.t[n] = props.temperature(e_new, self.t[n]);
            } else {
                if self.count == self.cap {
                    // Cannot happen with cells >= min_cell; drop the oldest to stay bounded.
                    self.pop_oldest();
                }
                let i = self.idx(self.count);
                self.len[i] = d;
                self.e[i] = e_in;
                self.t[i] = t_in;
                self.set_material(i, rho_in, h_in, s_in);
                self.re[i] = 0.0;
                self.count += 1;
                self.total += d;
            }
            // Drop the cells that left [0, L_h] entirely (their trailing edge is past L_h).
            while self.count > 1 && self.total - self.len[self.head] >= lh {
                self.pop_oldest();
            }
        }
        out
    }

    /// Temperatures at the centres of `out.len()` equal segments of `[0, L_h]` (one pass over the cells).
    pub fn profile(&self, out: &mut [f64]) {
        let n = out.len();
        if n == 0 || self.count == 0 {
            out.iter_mut().for_each(|o| *o = f64::NAN);
            return;
        }
        let dx = self.length_m / n as f64;
        let mut j = 0;
        let mut x_j = 0.5 * dx;
        let mut x_end = 0.0;
        for k in (0..self.count).rev() {
            let i = self.idx(k);
            x_end += self.len[i];
            while j < n && x_j < x_end {
                out[j] = self.t[i];
                j += 1;
                x_j += dx;
            }
            if j == n {
                return;
            }
        }
        let last = self.t[self.head];
        out[j..].iter_mut().for_each(|o| *o = last);
    }
}

/// Result of the exact gap-cell step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapCellStep {
    /// New specific enthalpy (J/kg).
    pub e_new: f64,
    /// Mean specific enthalpy over the step (J/kg).
    pub e_mean: f64,
    /// Heat into the rolls over the step (J).
    pub to_rolls_j: f64,
}

/// Exact step of `m e' = m_dot (e_n - e) + q - G (T0 + (e - e0)/c0 - T_r)` over `dt`.
#[allow(clippy::too_many_arguments)]
pub fn gap_cell_step(
    m: f64,
    e0: f64,
    t0: f64,
    c0: f64,
    m_dot: f64,
    e_n: f64,
    q: f64,
    g: f64,
    t_r: f64,
    dt: f64,
) -> GapCellStep {
    // e' = -lambda (e - e_eq)
    let k = m_dot + g / c0;
    let lambda = k / m;
    let rhs = |e: f64| (m_dot * (e_n - e) + q - g * (t0 + (e - e0) / c0 - t_r)) / m;
    let (e_new, e_mean) = if lambda * dt < 1e-12 {
        let r = rhs(e0);
        (e0 + dt * r, e0 + 0.5 * dt * r)
    } else {
        let e_eq = (m_dot * e_n + q - g * (t0 - e0 / c0 - t_r)) / k;
        let x = lambda * dt;
        let decay = (-x).exp();
        let frac = -(-x).exp_m1() / x;
        (e_eq + (e0 - e_eq) * decay, e_eq + (e0 - e_eq) * frac)
    };
    GapCellStep {
        e_new,
        e_mean,
        to_rolls_j: g * (t0 + (e_mean - e0) / c0 - t_r) * dt,
    }
}

/// Exact step of `C T' = S - G_c (T - T_c)` over `dt`; returns `(T_new, cooling energy in J)`.
pub fn roll_step(c: f64, t: f64, source_w: f64, g_c: f64, t_c: f64, dt: f64) -> (f64, f64) {
    if g_c <= 0.0 {
        return (t + source_w * dt / c, 0.0);
    }
    let t_eq = t_c + source_w / g_c;
    let x = g_c / c * dt;
    let t_new = t_eq + (t - t_eq) * (-x).exp();
    let t_mean = t_eq + (t - t_eq) * (-(-x).exp_m1() / x);
    (t_new, g_c * (t_mean - t_c) * dt)
}
