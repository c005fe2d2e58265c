//! Issue 15's pressure step, bounded: the fastest rise of the mean roll pressure that any input sequence within
//! the closed loops' limits can give, computed as a linear program on the line's linearization
//! (docs/validation.md, issue 15, "Fastest pressure rise within the limits (linear program)").
//!
//! **Model.** The linearization at the nominal point ([`nominal_design_and_limits`], the one the controllers
//! are designed on; with the roll speed as a third input from `linearize_dynamic` directly), discretized with a
//! zero-order hold at the loop's sample time `T_s` ([`LineControlConfig::ts_s`]):
//! `x(k+1) = A x(k) + B δu(k)`, `δy(k) = C x(k) + D δu(k)`, with `x(0) = 0` (the line at rest at its operating
//! point when the reference steps, `t = t_e`) and `D = 0` (checked: the gap is quasi-static in the actuator
//! position, temperature and roll speed, all states). So `δy(k) = Σ_{i<k} G_{k-1-i} δu(i)` with the Markov
//! parameters `G_j = C A^j B`; `δu(i)` is held over `[t_e + i T_s, t_e + (i+1) T_s)`, as the loop applies it.
//!
//! **Terminal LP.** With `N = 1 s / T_s` (50 samples):
//!
//! ```text
//! maximize    100 δp(N) / p*                                   (pressure rise 1 s after the step, % of p*)
//! subject to  u_min,j - u*_j ≤ δu_j(i) ≤ u_max,j - u*_j          i = 0..N-1   (input boxes)
//!             |δu_j(i) - δu_j(i-1)| ≤ r_j T_s,  δu_j(-1) = 0      i = 0..N-1   (rate limits)
//!             |δT_gap(k)| ≤ 5 K                                  k = 1..N     (temperature held)
//! ```
//!
//! over the inputs `j` free in the case: (a) the voltage and the heating (the MPC's inputs; roll speed at its
//! nominal value), limits [`ResolvedLimits`]; (b) also the roll-speed reference, in a box assumed here
//! ([`SPEED_BOX`]: the parameters give no roll-speed limit), no rate limit beyond the drive's own lag (in the
//! model). **Held LP:** with `M = 1.5 s / T_s`, maximize `s` subject to the same constraints up to `M` and
//! `s ≤ 100 δp(k)/p*` for `k = N..M`: the largest rise reached at 1 s and held to 1.5 s (a 2 % settling band
//! of the 10 % step needs `s ≥ 9.8`). Every feasible input of the held LP, cut at `N`, is feasible for the
//! terminal LP, so its value is at most the terminal LP's.
//!
//! **Certificate.** Written as `max cᵀx, A x ≤ b`, Clarabel returns a dual `z ≥ 0` with `Aᵀz ≈ c`; for every
//! feasible `x` in the input box `[l, h]`, `cᵀx = zᵀA x - ρᵀx ≤ bᵀz + Σ_i max(-ρ_i l_i, -ρ_i h_i)` with
//! `ρ = Aᵀz - c`, a bound that holds whatever the solver's accuracy (up to rounding): the terminal figure is
//! asserted through it, not through the solver's primal value alone.
//!
//! **Sanity check.** With the voltage box alone (no rate limit, no temperature band, heating at its trim) the
//! optimum of the linear functional `Σ_i g_i δV(i)`, `g_i = ∂δp(N)/∂δV(i)`, is bang-bang: `Σ_i max(g_i h, g_i l)`
//! with the box `[l, h] = [V_min - V*, V_max - V*]` (asymmetric about the trim, so the sum of `|g_i|` times the
//! half-width is not the figure); the LP must give it.
//!
//! **The way to 10 %.** The smallest upper voltage limit at which the held LP reaches 9.8 % is one more LP
//! ([`Objective::MinVoltage`]: `w = V_max - V*` a variable, `δV(i) ≤ w`, `100 δp(k)/p* ≥ 9.8` for `k = N..M`,
//! minimize `w`), also with the motor current kept within `mechanics.motor_current_limit_a` (the linearization's
//! motor-current output; not one of the loops' limits). The nonlinear line (`DynamicLine`, actuator voltage limit
//! raised) is driven with the LPs' optimal inputs, and the earliest time from which the limits let 9.8 % be
//! reached and held for 0.5 s is found by bisection over the sample (a lower bound on any controller's settling
//! time, on the linear model).

use cefas_lti::discretize::c2d_zoh;
use cefas_lti::{Mat, Plant, Ss};
use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{linearize_dynamic, out, SteadyTarget, OUTPUTS};
use cefas_thesis::study::line_control::{nominal_design_and_limits, LineControlConfig, ResolvedLimits};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// The roll-speed box of case (b), as multiples of the nominal speed: the parameters give no roll-speed limit;
/// the speed-ramp scenario runs the line at 1.5 times its nominal speed, and half the nominal speed is taken as the
/// slow end.
const SPEED_BOX: [f64; 2] = [0.5, 1.5];

/// The gap temperature's band about its reference (K), issue 15's "within 5 K".
const T_BAND_K: f64 = 5.0;

/// The 10 % step settled in its 2 % band: at least 9.8 % of the nominal pressure, held.
const HELD_TARGET_PCT: f64 = 9.8;

/// One input of the LP, in deviations from the trim, in units of `scale` (voltage in V, heating and speed as
/// fractions of their nominal values).
#[derive(Debug, Clone, Copy)]
struct Channel {
    /// Column of the input in the discretized model.
    column: usize,
    /// Index of the input among the line's `[V_a, speed, heating]`.
    input: usize,
    /// The LP's variable is `δu / scale`.
    scale: f64,
    /// `[u_min - u*, u_max - u*]` (input units).
    box_: [f64; 2],
    /// Largest change per sample (input units), `None`: unlimited.
    rate: Option<f64>,
}

/// Markov parameters `G_j = C A^j B` (rows: pressure in MPa, gap temperature in K; columns: the model's
/// inputs), `j = 0..len`.
struct Markov {
    g: Vec<Mat>,
}

impl Markov {
    fn new(sys: &Ss, len: usize) -> Markov {
        let (a, b, c) = (sys.a(), sys.b(), sys.c());
        let mut x = b.clone();
        let mut g = Vec::with_capacity(len);
        for _ in 0..len {
            g.push(c * &x);
            x = a * &x;
        }
        Markov { g }
    }

    /// `∂ δy_row(k) / ∂ (δu_column(i) / scale)` for `i < k`.
    fn coef(&self, row: usize, ch: &Channel, k: usize, i: usize) -> f64 {
        self.g[k - 1 - i][(row, ch.column)] * ch.scale
    }
}

/// `max cᵀx` subject to `A x ≤ b` (rows as sparse lists), with the box `[l, h]` each variable lies in (for the
/// certificate; also among the rows).
struct Lp {
    n: usize,
    rows: Vec<(Vec<(usize, f64)>, f64)>,
    c: Vec<f64>,
    bounds: Vec<[f64; 2]>,
}

#[derive(Debug)]
struct LpSolution {
    x: Vec<f64>,
    /// `cᵀx` at the solver's point.
    value: f64,
    /// The certified upper bound `bᵀz + Σ max(-ρ_i l_i, -ρ_i h_i)` (module documentation).
    certified_bound: f64,
    iterations: u32,
}

impl Lp {
    fn solve(&self) -> LpSolution {
        let sol = self.solve_checked();
        sol.expect("LP solved")
    }

    /// [`Lp::solve`], `None` if Clarabel does not report it solved (infeasible, for one).
    fn solve_checked(&self) -> Option<LpSolution> {
        let m = self.rows.len();
        let (mut ri, mut ci, mut v) = (vec![], vec![], vec![]);
        let mut b = Vec::with_capacity(m);
        for (r, (row, rhs)) in self.rows.iter().enumerate() {
            for &(j, a) in row {
                ri.push(r);
                ci.push(j);
                v.push(a);
            }
            b.push(*rhs);
        }
        let a = CscMatrix::new_from_triplets(m, self.n, ri, ci, v);
        let p = CscMatrix::zeros((self.n, self.n));
        let q: Vec<f64> = self.c.iter().map(|c| -c).collect();
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-9)
            .tol_gap_rel(1e-9)
            .tol_feas(1e-9)
            .max_iter(400)
            .build()
            .unwrap();
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &[NonnegativeConeT(m)], settings).unwrap();
        solver.solve();
        let s = &solver.solution;
        if !matches!(s.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            println!("LP: {:?}", s.status);
            return None;
        }
        let x = s.x.clone();
        let value = self.c.iter().zip(&x).map(|(c, x)| c * x).sum();
        // certificate: rho = Aᵀz - c with z clipped to the cone
        let z: Vec<f64> = s.z.iter().map(|z| z.max(0.0)).collect();
        let mut rho: Vec<f64> = self.c.iter().map(|c| -c).collect();
        let mut bz = 0.0;
        for ((row, rhs), zr) in self.rows.iter().zip(&z) {
            bz += rhs * zr;
            for &(j, a) in row {
                rho[j] += a * zr;
            }
        }
        let slack: f64 = rho
            .iter()
            .zip(&self.bounds)
            .map(|(r, [l, h])| (-r * l).max(-r * h))
            .sum();
        Some(LpSolution {
            x,
            value,
            certified_bound: bz + slack,
            iterations: s.iterations,
        })
    }
}

/// What an LP asks for.
#[derive(Debug, Clone, Copy)]
enum Objective {
    /// `100 δp(N)/p*`.
    Terminal,
    /// `min_{k = N..M} 100 δp(k)/p*`.
    Held { m: usize },
    /// The smallest upper voltage limit: with `w = V_max - V*` a variable, the voltage's upper box row
    /// `δV(i) ≤ w`, and `100 δp(k)/p* ≥ target` for `k = N..M`, maximize `-w` (the voltage is `channels[0]`;
    /// `V_max` enters the constraints linearly, so this one LP replaces a bisection over `V_max`).
    MinVoltage { m: usize, target: f64 },
}

/// Output constraints of an LP, at every sample `k = 1..` to the LP's last.
#[derive(Debug, Clone, Copy)]
struct OutputLimits {
    /// `|δT_gap(k)| ≤ t_band` (K); `None`: unconstrained.
    t_band: Option<f64>,
    /// `δI_m(k) ∈ [lo, hi]` (A): the motor current within its limit (needs the model's third output row, the
    /// motor current); `None`: unconstrained.
    current: Option<[f64; 2]>,
}

/// `|δT| ≤ 5 K`, the motor current free (the closed loops' limits: the motor current is not among them).
const T_ONLY: OutputLimits = OutputLimits {
    t_band: Some(T_BAND_K),
    current: None,
};

/// No output constraint.
const FREE: OutputLimits = OutputLimits {
    t_band: None,
    current: None,
};

/// The LP over `channels` with horizon `n` samples (module documentation) and the output limits `ol`.
/// Variables `x[i * nc + c]` (input `c` at sample `i`), then `s` for [`Objective::Held`].
fn build(mk: &Markov, channels: &[Channel], n: usize, obj: Objective, p0: f64, ol: OutputLimits) -> Lp {
    let nc = channels.len();
    let last = match obj {
        Objective::Terminal => n,
        Objective::Held { m } | Objective::MinVoltage { m, .. } => m,
    };
    let nu = last * nc;
    // the extra variable: s (held) or w (smallest voltage limit)
    let extra = !matches!(obj, Objective::Terminal);
    let min_voltage = matches!(obj, Objective::MinVoltage { .. });
    assert!(!min_voltage || (channels[0].input == 0 && channels[0].scale == 1.0));
    let nv = nu + extra as usize;
    let idx = |i: usize, c: usize| i * nc + c;
    let mut rows = vec![];
    let mut bounds = vec![[0.0; 2]; nv];
    for (c, ch) in channels.iter().enumerate() {
        let [lo, hi] = [ch.box_[0] / ch.scale, ch.box_[1] / ch.scale];
        for i in 0..last {
            if min_voltage && c == 0 {
                rows.push((vec![(idx(i, c), 1.0), (nu, -1.0)], 0.0));
            } else {
                rows.push((vec![(idx(i, c), 1.0)], hi));
            }
            rows.push((vec![(idx(i, c), -1.0)], -lo));
            bounds[idx(i, c)] = [lo, hi];
            if let Some(r) = ch.rate {
                let r = r / ch.scale;
                let mut d = vec![(idx(i, c), 1.0)];
                if i > 0 {
                    d.push((idx(i - 1, c), -1.0));
                }
                rows.push((d.clone(), r));
                rows.push((d.into_iter().map(|(j, a)| (j, -a)).collect(), r));
            }
        }
    }
    let output_row = |row: usize, k: usize, gain: f64| -> Vec<(usize, f64)> {
        let mut v = vec![];
        for i in 0..k {
            for (c, ch) in channels.iter().enumerate() {
                v.push((idx(i, c), gain * mk.coef(row, ch, k, i)));
            }
        }
        v
    };
    if let Some(tb) = ol.t_band {
        for k in 1..=last {
            let r = output_row(1, k, 1.0);
            rows.push((r.clone(), tb));
            rows.push((r.into_iter().map(|(j, a)| (j, -a)).collect(), tb));
        }
    }
    if let Some([lo, hi]) = ol.current {
        for k in 1..=last {
            let r = output_row(2, k, 1.0);
            rows.push((r.clone(), hi));
            rows.push((r.into_iter().map(|(j, a)| (j, -a)).collect(), -lo));
        }
    }
    let pct = 100.0 / p0;
    let mut c = vec![0.0; nv];
    match obj {
        Objective::Terminal => {
            for (j, a) in output_row(0, n, pct) {
                c[j] += a;
            }
        }
        Objective::Held { m } => {
            c[nu] = 1.0;
            // s is bounded by the pressure rise the inputs can give; ±1e4 % is far outside that
            bounds[nu] = [-1e4, 1e4];
            for k in n..=m {
                let mut r: Vec<(usize, f64)> = output_row(0, k, -pct);
                r.push((nu, 1.0));
                rows.push((r, 0.0));
            }
        }
        Objective::MinVoltage { m, target } => {
            c[nu] = -1.0;
            bounds[nu] = [channels[0].box_[0], 1e4];
            for k in 0..last {
                bounds[idx(k, 0)][1] = 1e4;
            }
            for k in n..=m {
                rows.push((output_row(0, k, -pct), -target));
            }
        }
    }
    Lp { n: nv, rows, c, bounds }
}

/// The linear model's responses `δp(k)` (% of `p*`) and `δT(k)` (K), `k = 0..=len`, to an LP's inputs.
fn respond(mk: &Markov, channels: &[Channel], x: &[f64], len: usize, p0: f64) -> (Vec<f64>, Vec<f64>) {
    let nc = channels.len();
    let steps = x.len() / nc;
    let mut p = vec![0.0];
    let mut t = vec![0.0];
    for k in 1..=len {
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..k.min(steps) {
            for (c, ch) in channels.iter().enumerate() {
                a += mk.coef(0, ch, k, i) * x[i * nc + c];
                b += mk.coef(1, ch, k, i) * x[i * nc + c];
            }
        }
        p.push(100.0 * a / p0);
        t.push(b);
    }
    (p, t)
}

/// [`respond`] with the third output row (the motor current's deviation, A) too.
fn respond3(mk: &Markov, channels: &[Channel], x: &[f64], len: usize, p0: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (p, t) = respond(mk, channels, x, len, p0);
    let nc = channels.len();
    let steps = x.len() / nc;
    let i: Vec<f64> = (0..=len)
        .map(|k| {
            (0..k.min(steps))
                .flat_map(|i| channels.iter().enumerate().map(move |(c, ch)| (i, c, ch)))
                .map(|(i, c, ch)| mk.coef(2, ch, k, i) * x[i * nc + c])
                .sum()
        })
        .collect();
    (p, t, i)
}

struct Setup {
    cfg: LineControlConfig,
    lim: ResolvedLimits,
    line: cefas_plant::DynamicLine,
    /// Trim `[V_a, speed, heating]`.
    u0: [f64; 3],
    /// Nominal pressure (MPa).
    p0: f64,
    /// ZOH model, inputs `[V_a, speed, heating]`, outputs `[pressure (MPa), T_gap (K), motor current (A)]`.
    sys3: Ss,
    /// The motor current's range in deviations from its nominal value: `±motor_current_limit_a - I*` (A).
    current_box: [f64; 2],
    /// The nominal motor current (A).
    i0: f64,
    /// ZOH of the controllers' 2x2 design model (inputs `[V_a, heating]`).
    sys2: Ss,
    n: usize,
    m: usize,
}

fn setup() -> Setup {
    let cfg = LineControlConfig::default();
    let (line, dm, lim) = nominal_design_and_limits(DynamicLineParams::default(), &cfg).unwrap();
    let ts = cfg.ts_s;
    let u0 = dm.u_nominal;
    let lin = linearize_dynamic(&line, SteadyTarget::Voltage(u0[0]), u0[1], u0[2]).unwrap();
    let pos = |name: &str| OUTPUTS.iter().position(|o| o.0 == name).unwrap();
    let outs = [pos("mean_pressure"), pos("gap_temperature"), pos("motor_current")];
    assert_eq!(outs, [out::PRESSURE, out::T_GAP, out::MOTOR_CURRENT]);
    let (ss, n) = (&lin.ss, lin.ss.n_states());
    let gain = [1e-6, 1.0, 1.0];
    let c = Mat::from_fn(3, n, |i, j| gain[i] * ss.c()[(outs[i], j)]);
    let d = Mat::from_fn(3, 3, |i, j| gain[i] * ss.d()[(outs[i], j)]);
    let full = Ss::new(ss.a().clone(), ss.b().clone(), c, d).unwrap();
    let sys3 = c2d_zoh(&full, ts).unwrap();
    let sys2 = c2d_zoh(&dm.ss, ts).unwrap();
    // the voltage and heating columns are the design model's
    for (j2, j3) in [(0, 0), (1, 2)] {
        for i in 0..sys3.n_states() {
            let (a, b) = (sys2.b()[(i, j2)], sys3.b()[(i, j3)]);
            assert!((a - b).abs() <= 1e-9 * (a.abs() + b.abs()) + 1e-300, "B[{i},{j3}]");
        }
    }
    // no feedthrough: the outputs at sample k depend on the inputs before k only
    for i in 0..3 {
        for j in 0..3 {
            assert!(sys3.d()[(i, j)] == 0.0, "D[{i},{j}] = {}", sys3.d()[(i, j)]);
        }
    }
    let mut y = vec![0.0; OUTPUTS.len()];
    line.output(&mut y);
    let (i0, il) = (y[out::MOTOR_CURRENT], line.params().mechanics.motor_current_limit_a);
    let n_steps = (1.0 / ts).round() as usize;
    let m_steps = (1.5 / ts).round() as usize;
    Setup {
        p0: dm.y_nominal[0],
        cfg,
        lim,
        line,
        u0,
        sys3,
        sys2,
        current_box: [-il - i0, il - i0],
        i0,
        n: n_steps,
        m: m_steps,
    }
}

impl Setup {
    fn voltage(&self, v_max: f64, rate: bool) -> Channel {
        Channel {
            column: 0,
            input: 0,
            scale: 1.0,
            box_: [self.lim.voltage[0] - self.u0[0], v_max - self.u0[0]],
            rate: rate.then_some(self.lim.rate_per_s[0] * self.cfg.ts_s),
        }
    }
    /// Heating, as a column `column` of the model in use.
    fn heating(&self, column: usize) -> Channel {
        let h0 = self.u0[2];
        Channel {
            column,
            input: 2,
            scale: h0,
            box_: [self.lim.heating[0] - h0, self.lim.heating[1] - h0],
            rate: Some(self.lim.rate_per_s[1] * self.cfg.ts_s),
        }
    }
    fn speed(&self) -> Channel {
        let w0 = self.u0[1];
        Channel {
            column: 1,
            input: 1,
            scale: w0,
            box_: [(SPEED_BOX[0] - 1.0) * w0, (SPEED_BOX[1] - 1.0) * w0],
            rate: None,
        }
    }

    /// The held LP's value (%) over `channels` with the output limits `ol`.
    fn held(&self, mk: &Markov, channels: &[Channel], ol: OutputLimits) -> LpSolution {
        build(mk, channels, self.n, Objective::Held { m: self.m }, self.p0, ol).solve()
    }

    /// The smallest upper voltage limit `V_max` (rate limit kept) at which the held LP over `channels`
    /// (voltage first; its upper limit is replaced) reaches [`HELD_TARGET_PCT`]: one LP,
    /// [`Objective::MinVoltage`]; `None` if it needs more than 1000 V or is infeasible.
    fn min_v_max(&self, mk: &Markov, channels: &[Channel], ol: OutputLimits) -> Option<f64> {
        let obj = Objective::MinVoltage {
            m: self.m,
            target: HELD_TARGET_PCT,
        };
        let lp = build(mk, channels, self.n, obj, self.p0, ol).solve_checked()?;
        let v = self.u0[0] - lp.value;
        // the held LP at that limit reaches the target (to the solver's tolerance)
        let held = self
            .held(
                mk,
                &[Channel {
                    box_: [channels[0].box_[0], v - self.u0[0]],
                    ..channels[0]
                }]
                .into_iter()
                .chain(channels[1..].iter().copied())
                .collect::<Vec<_>>(),
                ol,
            )
            .value;
        assert!((held - HELD_TARGET_PCT).abs() < 1e-4, "held {held} at V_max {v}");
        (v <= 1e3).then_some(v)
    }

    /// Runs the nonlinear `line` from its nominal state with the LP's inputs (then held at the last), speed at
    /// its trim unless a speed channel is among `channels`; returns `δp` (% of the line's own start), `δT` (K)
    /// and the motor current (A) per sample, `k = 0..=len`.
    fn nonlinear(
        &self,
        line: &cefas_plant::DynamicLine,
        channels: &[Channel],
        x: &[f64],
        len: usize,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut line = line.clone();
        line.reset(None).unwrap();
        let mut y = vec![0.0; OUTPUTS.len()];
        line.output(&mut y);
        let (p0, t0) = (y[out::PRESSURE], y[out::T_GAP]);
        let nc = channels.len();
        let steps = x.len() / nc;
        let (mut p, mut t, mut im) = (vec![0.0], vec![0.0], vec![y[out::MOTOR_CURRENT]]);
        for k in 0..len {
            let i = k.min(steps - 1);
            let mut u = self.u0;
            for (c, ch) in channels.iter().enumerate() {
                u[ch.input] += x[i * nc + c] * ch.scale;
            }
            line.step(&u, self.cfg.ts_s).unwrap();
            line.output(&mut y);
            p.push(100.0 * (y[out::PRESSURE] - p0) / p0);
            t.push(y[out::T_GAP] - t0);
            im.push(y[out::MOTOR_CURRENT]);
        }
        (p, t, im)
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn no_input_within_the_limits_raises_the_pressure_10_percent_in_one_second() {
    let s = setup();
    let (n, m, p0, ts) = (s.n, s.m, s.p0, s.cfg.ts_s);
    assert_eq!((n, m), (50, 75));
    let mk2 = Markov::new(&s.sys2, m);
    let mk3 = Markov::new(&s.sys3, m);
    println!(
        "trim V {:.4} V, speed {:.4}, heating {:.1}; p* {:.4} MPa; limits {:?}; Ts {ts} s, {} states",
        s.u0[0],
        s.u0[1],
        s.u0[2],
        p0,
        s.lim,
        s.sys3.n_states()
    );

    // sanity: voltage box only (no rate, no temperature band, heating at trim): the optimum of the linear
    // functional is bang-bang, sum_i max(g_i h, g_i l) with g_i = dδp(N)/dδV(i)
    let v_box = s.voltage(s.lim.voltage[1], false);
    let lp = build(&mk2, &[v_box], n, Objective::Terminal, p0, FREE).solve();
    let [l, h] = v_box.box_;
    let bang: f64 = (0..n)
        .map(|i| {
            let g = 100.0 * mk2.coef(0, &v_box, n, i) / p0;
            (g * h).max(g * l)
        })
        .sum();
    let at_max: f64 = (0..n).map(|i| 100.0 * mk2.coef(0, &v_box, n, i) / p0 * h).sum();
    println!(
        "sanity (voltage box only): LP {:.4} %, bang-bang sum {:.4} %, certified {:.4} %; constant V_max {:.4} %",
        lp.value, bang, lp.certified_bound, at_max
    );
    assert!(
        (lp.value - bang).abs() <= 1e-5 * bang.abs().max(1.0),
        "{} vs {bang}",
        lp.value
    );
    assert!(lp.certified_bound >= bang - 1e-6 && lp.certified_bound <= bang * (1.0 + 1e-5) + 1e-6);

    // (a) voltage and heating free, roll speed at its trim
    let ch_a = [s.voltage(s.lim.voltage[1], true), s.heating(1)];
    let a = build(&mk2, &ch_a, n, Objective::Terminal, p0, T_ONLY).solve();
    let a_held = build(&mk2, &ch_a, n, Objective::Held { m }, p0, T_ONLY).solve();
    let (pa, ta) = respond(&mk2, &ch_a, &a.x, n, p0);
    println!(
        "(a) V_a, P_h: max δp(1 s) {:.4} % (certified <= {:.4} %, {} iterations); reached and held to 1.5 s {:.4} %; \
         |δT| <= {:.3} K",
        a.value,
        a.certified_bound,
        a.iterations,
        a_held.value,
        max_abs(&ta)
    );
    for i in (0..n).step_by(5).chain([n - 1]) {
        println!(
            "    t {:4.2} s  V {:7.3} V  P_h {:9.1}  δp {:7.4} %  δT {:7.3} K",
            i as f64 * ts,
            s.u0[0] + a.x[2 * i],
            s.u0[2] * (1.0 + a.x[2 * i + 1]),
            pa[i],
            ta[i]
        );
    }
    println!("    t 1.00 s  δp {:7.4} %  δT {:7.3} K", pa[n], ta[n]);

    // (b) the roll speed free too, in SPEED_BOX
    let ch_b = [s.voltage(s.lim.voltage[1], true), s.speed(), s.heating(2)];
    let b = build(&mk3, &ch_b, n, Objective::Terminal, p0, T_ONLY).solve();
    let b_held = build(&mk3, &ch_b, n, Objective::Held { m }, p0, T_ONLY).solve();
    let (_, tb) = respond(&mk3, &ch_b, &b.x, n, p0);
    let speed_end = s.u0[1] * (1.0 + b.x[3 * (n - 1) + 1]);
    println!(
        "(b) V_a, speed in {SPEED_BOX:?} x nominal, P_h: max δp(1 s) {:.4} % (certified <= {:.4} %); held {:.4} %; \
         |δT| <= {:.3} K; speed at the last move {speed_end:.4}",
        b.value,
        b.certified_bound,
        b_held.value,
        max_abs(&tb)
    );

    // the same (a) on the 3-input model (speed column absent) gives the same figure
    let a3 = build(
        &mk3,
        &[s.voltage(s.lim.voltage[1], true), s.heating(2)],
        n,
        Objective::Terminal,
        p0,
        T_ONLY,
    )
    .solve();
    assert!(
        (a3.value - a.value).abs() <= 1e-4 * a.value.abs(),
        "{} vs {}",
        a3.value,
        a.value
    );

    // which limits bind in (a): without the temperature band; the voltage alone (heating at its trim); with the
    // motor current within its limit (not one of the loops' limits)
    let no_band = build(&mk2, &ch_a, n, Objective::Terminal, p0, FREE).solve();
    let v_only = build(&mk2, &ch_a[..1], n, Objective::Terminal, p0, T_ONLY).solve();
    let with_current = OutputLimits {
        current: Some(s.current_box),
        ..T_ONLY
    };
    let a_cur = build(&mk3, &[ch_a[0], s.heating(2)], n, Objective::Terminal, p0, with_current).solve();
    println!(
        "(a) without the temperature band {:.4} %; voltage alone (rate kept, heating at trim) {:.4} %; with the \
         motor current in ±{} A (nominal {:.3} A) {:.4} %",
        no_band.value,
        v_only.value,
        s.current_box[1] + s.i0,
        s.i0,
        a_cur.value
    );

    // the nonlinear line driven by the LP's inputs of (a), and by the held LP's
    let (pn, tn, im) = s.nonlinear(&s.line, &ch_a, &a.x, m);
    let (pnh, tnh, _) = s.nonlinear(&s.line, &ch_a, &a_held.x, m);
    let held_nl = pnh[n..=m].iter().fold(f64::INFINITY, |x, &v| x.min(v));
    println!(
        "nonlinear line, LP (a) inputs: δp(1 s) {:.4} % (linear {:.4} %), max |δT| to 1 s {:.3} K, motor current \
         up to {:.3} A; held LP's inputs: min δp over [1, 1.5] s {:.4} % (linear {:.4} %), max |δT| {:.3} K",
        pn[n],
        a.value,
        max_abs(&tn[..=n]),
        max_abs(&im[..=n]),
        held_nl,
        a_held.value,
        max_abs(&tnh)
    );

    // the smallest upper voltage limit at which 9.8 % is reached by 1 s and held to 1.5 s (rate limit kept),
    // each one LP (Objective::MinVoltage)
    let chans_a = |v: f64| vec![s.voltage(v, true), s.heating(2)];
    let chans_b = |v: f64| vec![s.voltage(v, true), s.speed(), s.heating(2)];
    let v_a = s.min_v_max(&mk3, &chans_a(s.lim.voltage[1]), T_ONLY);
    let v_b = s.min_v_max(&mk3, &chans_b(s.lim.voltage[1]), T_ONLY);
    let v_a_cur = s.min_v_max(&mk3, &chans_a(s.lim.voltage[1]), with_current);
    let sup_cur = s.held(&mk3, &chans_a(1e3), with_current).value;
    let volts = |v: Option<f64>| v.map_or("more than 1000".to_string(), |v| format!("{v:.3}"));
    println!(
        "held {HELD_TARGET_PCT} % by 1 s needs V_max >= {} V in (a), {} V in (b) (rate {} V/s kept); with the motor \
         current in its limit too: {} V in (a) (held LP at V_max = 1000 V: {sup_cur:.4} %)",
        volts(v_a),
        volts(v_b),
        s.lim.rate_per_s[0],
        volts(v_a_cur)
    );
    let v_star = v_a.expect("a wider voltage range reaches the held 9.8 % on the linear model");
    // the held LP's inputs at that limit, and at the one with the motor current in its limit, on the nonlinear
    // line with its actuator's voltage limit raised to V_max (the same nominal point)
    let nonlinear_at = |v: f64, ol: OutputLimits, print: bool| {
        let lp = s.held(&mk3, &chans_a(v), ol);
        let (_, _, di) = respond3(&mk3, &chans_a(v), &lp.x, m, p0);
        let mut params = DynamicLineParams::default();
        params.actuator.voltage_limit_v = v;
        let wide = cefas_plant::DynamicLine::new(params).unwrap();
        let (pw, tw, iw) = s.nonlinear(&wide, &chans_a(v), &lp.x, m);
        let held = pw[n..=m].iter().fold(f64::INFINITY, |x, &v| x.min(v));
        let i_lin = di.iter().fold(0.0f64, |a, d| a.max((s.i0 + d).abs()));
        if print {
            println!(
                "  V_max {v:.3} V: linear held {:.4} %, motor current up to {i_lin:.3} A; nonlinear line with \
                 voltage_limit_v = V_max: min δp over [1, 1.5] s {held:.4} %, δp(1 s) {:.4} %, max |δT| {:.3} K, \
                 motor current up to {:.3} A",
                lp.value,
                pw[n],
                max_abs(&tw),
                max_abs(&iw)
            );
        }
        held
    };
    nonlinear_at(v_star, T_ONLY, true);
    let v_star_cur = v_a_cur.expect("with the motor current limited too");
    nonlinear_at(v_star_cur, with_current, true);
    // the linear model overestimates the rise (above): the voltage limit from which these inputs (current
    // limited) hold 9.8 % on the nonlinear line itself, by bisection to 0.02 V (a sufficient limit: an input
    // within it exists; the line's own optimum may need less)
    let (mut lo, mut hi) = (v_star_cur, 1.25 * v_star_cur);
    assert!(nonlinear_at(hi, with_current, false) >= HELD_TARGET_PCT);
    while hi - lo > 0.02 {
        let mid = 0.5 * (lo + hi);
        if nonlinear_at(mid, with_current, false) >= HELD_TARGET_PCT {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    println!("the nonlinear line holds {HELD_TARGET_PCT} % from 1 s on with V_max = {hi:.2} V (these inputs):");
    nonlinear_at(hi, with_current, true);
    // the earliest time from which the limits of (a) let the 10 % step be reached and held (9.8 %, for 0.5 s):
    // a lower bound on any controller's settling time on the linear model, by bisection over the sample
    let hold = m - n;
    let mk_long = Markov::new(&s.sys2, 3 * n + hold);
    let reaches_by = |k: usize| {
        build(&mk_long, &ch_a, k, Objective::Held { m: k + hold }, p0, T_ONLY)
            .solve()
            .value
            >= HELD_TARGET_PCT
    };
    let (mut k_lo, mut k_hi) = (n, 3 * n);
    assert!(!reaches_by(k_lo) && reaches_by(k_hi));
    while k_hi - k_lo > 1 {
        let mid = (k_lo + k_hi) / 2;
        if reaches_by(mid) {
            k_hi = mid;
        } else {
            k_lo = mid;
        }
    }
    let t_fastest = k_hi as f64 * ts;
    println!(
        "(a) the earliest the limits let {HELD_TARGET_PCT} % be reached and held {:.1} s: {t_fastest:.2} s after the step",
        hold as f64 * ts
    );

    // (b)'s sensitivity to the assumed speed box: up to 3 times the nominal speed
    let wide_speed = Channel {
        box_: [(SPEED_BOX[0] - 1.0) * s.u0[1], 2.0 * s.u0[1]],
        ..s.speed()
    };
    let b3 = build(
        &mk3,
        &[ch_b[0], wide_speed, ch_b[2]],
        n,
        Objective::Terminal,
        p0,
        T_ONLY,
    )
    .solve();
    println!("(b) with the speed up to 3 x nominal: max δp(1 s) {:.4} %", b3.value);

    // the finding: under the limits, 1 s after the step, the pressure cannot be 10 % up (certified), let alone
    // held in the 2 % band; the roll speed does not change that (measured: (a) 4.963 %, held 4.749 %; (b) 6.185 %,
    // held 6.185 %)
    assert!(a.certified_bound < 10.0, "(a) {a:?}");
    assert!(
        (a.value - 4.963).abs() < 0.1 && (b.value - 6.185).abs() < 0.1,
        "{} {}",
        a.value,
        b.value
    );
    assert!(a.certified_bound >= a.value && a.certified_bound - a.value < 1e-4);
    assert!(a_held.value <= a.certified_bound + 1e-6 && a_held.value < HELD_TARGET_PCT);
    assert!(
        b.certified_bound < 10.0 && b_held.value < HELD_TARGET_PCT,
        "(b) {} {}",
        b.value,
        b_held.value
    );
    assert!(b3.value < 10.0, "(b), speed up to 3 x: {}", b3.value);
    assert!(max_abs(&ta) <= T_BAND_K * (1.0 + 1e-6));
    // the linear bound on the real model: 4.703 % measured against 4.963 %, short of 10 %
    assert!(
        pn[n] < 10.0 && (pn[n] - a.value).abs() < 0.1 * a.value,
        "{} vs {}",
        pn[n],
        a.value
    );
    // the way to it: about 16.9 V instead of 10 V on the linear model (measured 16.885 V), more on the line
    assert!(
        v_star > 1.5 * s.lim.voltage[1] && v_star < 2.0 * s.lim.voltage[1],
        "{v_star}"
    );
    assert!(hi > v_star);
    assert!(t_fastest > 1.0);
}
