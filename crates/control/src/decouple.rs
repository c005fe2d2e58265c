//! Interaction analysis and decoupling for decentralized control: the relative gain array, a pairing
//! suggestion, static and dynamic decouplers, and the decentralized PID runtime ([`DecentralizedPid`]).
//!
//! References: Skogestad & Postlethwaite, *Multivariable Feedback Control*, 2nd ed., 2005 (S&P), sec. 3.4
//! (RGA), 10.6 (decentralized control, pairing rules) and 10.7 (decoupling); Bristol, 1966.
//!
//! - **RGA** of a square nonsingular matrix `G`: `Λ(G) = G ∘ (G^{-1})^T` (element-wise product, S&P eq. 3.69),
//!   real at steady state ([`rga`], `G = G(0)`) or complex at a frequency ([`rga_complex`], [`rga_at`]).
//!   Rows and columns of `Λ` sum to one; `λ_ij` is the ratio of the open-loop gain from `u_j` to `y_i` to the
//!   gain with all other loops perfectly controlled.
//! - **Pairing** ([`suggest_pairing`]): among the permutations (output `i` controlled by input `π(i)`), those with
//!   a nonpositive steady-state RGA element on a paired channel are excluded (S&P pairing rule 2: pairing on a
//!   negative steady-state RGA element gives instability or integrity loss), and of the others the one whose
//!   paired elements are closest to 1, `min sum_i |λ_{i,π(i)} - 1|`, is chosen (rule 1). Exhaustive over the
//!   `n!` permutations, `n <= 8`.
//! - **Static decoupler** ([`static_decoupler`]): `W = G(0)^{-1}` (then `G(0) W = I`), or normalized
//!   `W = G(0)^{-1} diag(G(0))` (then `G(0) W = diag(G(0))`, so each loop keeps its own steady-state gain).
//! - **Dynamic decouplers**: for 2x2 plants the simplified decoupler (S&P sec. 10.7; Luyben 1970)
//!   `W = [1, -G12/G11; -G21/G22, 1]`, which makes `G W = diag(G11 - G12 G21/G22, G22 - G21 G12/G11)`
//!   ([`simplified_decoupler`], refused when a ratio is improper or has right-half-plane poles, i.e. `G11` or
//!   `G22` has a right-half-plane zero); for square plants with an invertible feed-through the inverse-based
//!   decoupler `W = G^{-1}` in state space (`A - B D^{-1} C`, `B D^{-1}`, `-D^{-1} C`, `D^{-1}`;
//!   [`inverse_decoupler`]). A strictly proper plant has an improper inverse: use a static or the simplified
//!   decoupler.
//! - **Runtime** ([`DecentralizedPid`]): one [`DiscretePid`] per output computes the "virtual" input `v_i`
//!   from `r_i - y_i` (a missing reference reads 0); the decoupler maps `v` to the paired physical inputs
//!   (`u_{π(i)} = (W v)_i`, the decoupler designed for the plant with its inputs reordered by the pairing).
//!   Anti-windup: each PID is told the virtual input that corresponds to the applied one,
//!   `v_a = W(0)^{-1} P^T u_a` (exact for a static decoupler; the steady-state inverse for a dynamic one).

use cefas_lti::linalg::{self, Mat};
use cefas_lti::{poly, Ss, Tf, C64};

use crate::controller::Controller;
use crate::error::{ControlError, Result};
use crate::pid::{DiscretePid, DiscretePidParams};

fn check_square(what: &str, g: &Mat) -> Result<usize> {
    let n = g.nrows();
    if n == 0 || g.ncols() != n {
        return Err(ControlError::DimensionMismatch {
            what: format!("{what} (square: rows = columns)"),
            expected: n,
            found: g.ncols(),
        });
    }
    for i in 0..n {
        for j in 0..n {
            if !g[(i, j)].is_finite() {
                return Err(ControlError::invalid(
                    format!("{what}[{i}][{j}]"),
                    g[(i, j)],
                    "must be finite",
                ));
            }
        }
    }
    Ok(n)
}

/// Relative gain array `G ∘ (G^{-1})^T` of a square nonsingular real matrix (S&P eq. 3.69).
pub fn rga(g: &Mat) -> Result<Mat> {
    let n = check_square("RGA matrix", g)?;
    let (inv, rc) =
        linalg::inverse_with_rcond(g).map_err(|_| singular("RGA matrix", linalg::rcond(g).unwrap_or(0.0)))?;
    if !(rc > 1e-13) {
        return Err(singular("RGA matrix", rc));
    }
    Ok(Mat::from_fn(n, n, |i, j| g[(i, j)] * inv[(j, i)]))
}

fn singular(what: &str, rc: f64) -> ControlError {
    ControlError::invalid(
        what,
        format!("reciprocal condition {rc:.3e}"),
        "is singular: the RGA and decouplers need an invertible gain matrix",
    )
}

/// Inverse of a small complex matrix by Gauss-Jordan elimination with partial pivoting; `None` when a pivot
/// falls below `1e-13` of the largest entry.
fn complex_inverse(g: &[Vec<C64>]) -> Option<Vec<Vec<C64>>> {
    let n = g.len();
    let scale = g.iter().flatten().map(|z| z.norm()).fold(0.0, f64::max);
    if !(scale > 0.0) {
        return None;
    }
    let mut a: Vec<Vec<C64>> = g.to_vec();
    let mut inv: Vec<Vec<C64>> = (0..n)
        .map(|i| (0..n).map(|j| C64::new(if i == j { 1.0 } else { 0.0 }, 0.0)).collect())
        .collect();
    for col in 0..n {
        let piv = (col..n).max_by(|&x, &y| a[x][col].norm().total_cmp(&a[y][col].norm()))?;
        if a[piv][col].norm() <= 1e-13 * scale {
            return None;
        }
        a.swap(col, piv);
        inv.swap(col, piv);
        let p = a[col][col];
        for j in 0..n {
            a[col][j] /= p;
            inv[col][j] /= p;
        }
        for r in 0..n {
            if r != col {
                let f = a[r][col];
                for j in 0..n {
                    let (ac, ic) = (a[col][j], inv[col][j]);
                    a[r][j] -= f * ac;
                    inv[r][j] -= f * ic;
                }
            }
        }
    }
    Some(inv)
}

/// Complex relative gain array `G ∘ (G^{-1})^T` of a square nonsingular complex matrix (rows of `g`).
pub fn rga_complex(g: &[Vec<C64>]) -> Result<Vec<Vec<C64>>> {
    let n = g.len();
    if n == 0 || g.iter().any(|r| r.len() != n) {
        return Err(ControlError::DimensionMismatch {
            what: "complex RGA matrix (square)".into(),
            expected: n,
            found: g.iter().map(|r| r.len()).find(|&l| l != n).unwrap_or(0),
        });
    }
    if let Some((i, j)) = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .find(|&(i, j)| !(g[i][j].re.is_finite() && g[i][j].im.is_finite()))
    {
        return Err(ControlError::invalid(
            format!("RGA matrix[{i}][{j}]"),
            g[i][j],
            "must be finite",
        ));
    }
    let inv = complex_inverse(g).ok_or_else(|| singular("complex RGA matrix", 0.0))?;
    Ok((0..n).map(|i| (0..n).map(|j| g[i][j] * inv[j][i]).collect()).collect())
}

/// RGA of a square model at the frequency `w` (rad/s): `Λ(G(jw))` (discrete models: `G(e^{jw Ts})`).
pub fn rga_at(sys: &Ss, w: f64) -> Result<Vec<Vec<C64>>> {
    if !(w.is_finite() && w >= 0.0) {
        return Err(ControlError::invalid("w", w, "must be finite and >= 0"));
    }
    let (p, m) = (sys.n_outputs(), sys.n_inputs());
    let s = match sys.ts() {
        None => C64::new(0.0, w),
        Some(ts) => C64::new(0.0, w * ts).exp(),
    };
    let h = cefas_lti::response::freq::eval_ss(sys, s);
    let g: Vec<Vec<C64>> = (0..p).map(|i| (0..m).map(|j| h[i * m + j]).collect()).collect();
    rga_complex(&g)
}

/// A pairing of outputs with inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Pairing {
    /// `input_of_output[i]`: the input that controls output `i`.
    pub input_of_output: Vec<usize>,
    /// The paired RGA elements `λ_{i, π(i)}`.
    pub rga_elements: Vec<f64>,
    /// `sum_i |λ_{i,π(i)} - 1|`.
    pub score: f64,
}

/// Suggests a pairing from a steady-state RGA (rules of the module docs); an error when every pairing uses a
/// nonpositive element.
pub fn suggest_pairing(lambda: &Mat) -> Result<Pairing> {
    let n = check_square("RGA", lambda)?;
    if n > 8 {
        return Err(ControlError::invalid(
            "RGA",
            format!("{n}x{n}"),
            "pairing search is exhaustive: at most 8x8",
        ));
    }
    let mut perm: Vec<usize> = (0..n).collect();
    let mut best: Option<Pairing> = None;
    loop {
        let vals: Vec<f64> = (0..n).map(|i| lambda[(i, perm[i])]).collect();
        if vals.iter().all(|&v| v > 0.0) {
            let score = vals.iter().map(|v| (v - 1.0).abs()).sum();
            if best.as_ref().is_none_or(|b| score < b.score) {
                best = Some(Pairing {
                    input_of_output: perm.clone(),
                    rga_elements: vals,
                    score,
                });
            }
        }
        if !next_permutation(&mut perm) {
            break;
        }
    }
    best.ok_or_else(|| {
        ControlError::invalid(
            "RGA",
            format!("{lambda:?}"),
            "every pairing uses a nonpositive steady-state RGA element (S&P rule 2): no decentralized pairing",
        )
    })
}

/// Lexicographic next permutation; false after the last.
fn next_permutation(p: &mut [usize]) -> bool {
    let n = p.len();
    if n < 2 {
        return false;
    }
    let Some(i) = (0..n - 1).rev().find(|&i| p[i] < p[i + 1]) else {
        return false;
    };
    let j = (i + 1..n).rev().find(|&j| p[j] > p[i]).unwrap_or(i + 1);
    p.swap(i, j);
    p[i + 1..].reverse();
    true
}

/// Kind of static decoupler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StaticDecoupler {
    /// `W = G(0)^{-1}`.
    Inverse,
    /// `W = G(0)^{-1} diag(G(0))`.
    Normalized,
}

/// The static decoupler `W` of a square steady-state gain `g0` (module docs).
pub fn static_decoupler(g0: &Mat, kind: StaticDecoupler) -> Result<Mat> {
    let n = check_square("steady-state gain", g0)?;
    let (inv, rc) =
        linalg::inverse_with_rcond(g0).map_err(|_| singular("steady-state gain", linalg::rcond(g0).unwrap_or(0.0)))?;
    if !(rc > 1e-13) {
        return Err(singular("steady-state gain", rc));
    }
    Ok(match kind {
        StaticDecoupler::Inverse => inv,
        StaticDecoupler::Normalized => {
            let dg: Vec<f64> = (0..n).map(|i| g0[(i, i)]).collect();
            &inv * &linalg::diag(&dg)
        }
    })
}

/// `-a/b` as a transfer function (`a = na/da`, `b = nb/db`: `-(na db)/(da nb)`), refused when improper or
/// unstable.
fn neg_ratio(a: &Tf, b: &Tf, what: &str) -> Result<Tf> {
    let num = poly::scale(&poly::mul(a.num(), b.den()), -1.0);
    let den = poly::mul(a.den(), b.num());
    if poly::is_zero(b.num()) {
        return Err(ControlError::invalid(
            what,
            "0",
            "the diagonal element is zero: no decoupler",
        ));
    }
    let t = Tf::with_domain(&num, &den, a.domain())?;
    if !t.is_proper() {
        return Err(ControlError::invalid(
            what,
            t.to_string(),
            "is improper (the off-diagonal element has a smaller relative degree than the diagonal one)",
        ));
    }
    if !t.is_stable()? {
        return Err(ControlError::invalid(
            what,
            t.to_string(),
            "is unstable (the diagonal element has a right-half-plane zero): use a static decoupler",
        ));
    }
    Ok(t)
}

/// The simplified 2x2 decoupler `W = [1, -G12/G11; -G21/G22, 1]` (module docs) of the transfer-function matrix
/// `g` (rows: outputs), as `[W; diagonal of G W]`: the decoupler and the two apparent loop transfer functions
/// `G11 - G12 G21 / G22` and `G22 - G21 G12 / G11`.
pub fn simplified_decoupler(g: &[Vec<Tf>]) -> Result<(Vec<Vec<Tf>>, [Tf; 2])> {
    if g.len() != 2 || g.iter().any(|r| r.len() != 2) {
        return Err(ControlError::DimensionMismatch {
            what: "simplified decoupler plant (2x2 transfer functions)".into(),
            expected: 2,
            found: g.len(),
        });
    }
    let w12 = neg_ratio(&g[0][1], &g[0][0], "decoupler W12 = -G12/G11")?;
    let w21 = neg_ratio(&g[1][0], &g[1][1], "decoupler W21 = -G21/G22")?;
    let one = Tf::with_domain(&[1.0], &[1.0], g[0][0].domain())?;
    let q1 = g[0][0].parallel(&g[0][1].series(&w21)?)?;
    let q2 = g[1][1].parallel(&g[1][0].series(&w12)?)?;
    Ok((vec![vec![one.clone(), w12], vec![w21, one]], [q1, q2]))
}

/// A (non-minimal) state-space realization of a transfer-function matrix `g` (rows: outputs): every entry
/// realized by [`cefas_lti::convert::tf2ss`] and the blocks stacked (`sum` of the entries' orders states).
pub fn ss_from_tf_matrix(g: &[Vec<Tf>]) -> Result<Ss> {
    let p = g.len();
    let m = g.first().map_or(0, |r| r.len());
    if p == 0 || m == 0 || g.iter().any(|r| r.len() != m) {
        return Err(ControlError::DimensionMismatch {
            what: "transfer-function matrix (rectangular, non-empty)".into(),
            expected: m,
            found: g.iter().map(|r| r.len()).find(|&l| l != m).unwrap_or(0),
        });
    }
    let parts: Vec<Vec<Ss>> = g
        .iter()
        .map(|r| {
            r.iter()
                .map(cefas_lti::convert::tf2ss)
                .collect::<cefas_lti::Result<Vec<_>>>()
        })
        .collect::<cefas_lti::Result<Vec<_>>>()?;
    let n: usize = parts.iter().flatten().map(|s| s.n_states()).sum();
    let (mut a, mut b, mut c, mut d) = (Mat::zeros(n, n), Mat::zeros(n, m), Mat::zeros(p, n), Mat::zeros(p, m));
    let mut off = 0;
    for (i, row) in parts.iter().enumerate() {
        for (j, s) in row.iter().enumerate() {
            let k = s.n_states();
            for r in 0..k {
                for q in 0..k {
                    a[(off + r, off + q)] = s.a()[(r, q)];
                }
                b[(off + r, j)] = s.b()[(r, 0)];
                c[(i, off + r)] = s.c()[(0, r)];
            }
            d[(i, j)] = s.d()[(0, 0)];
            off += k;
        }
    }
    Ok(Ss::with_domain(a, b, c, d, g[0][0].domain())?)
}

/// The inverse-based decoupler `W = G^{-1}` of a square model with an invertible feed-through `D` (module docs).
pub fn inverse_decoupler(sys: &Ss) -> Result<Ss> {
    let d = sys.d();
    check_square("plant feed-through D (inverse decoupler)", d)?;
    let Some((di, _)) = linalg::inverse_with_rcond(d).ok().filter(|(_, rc)| *rc > 1e-12) else {
        let rc = linalg::rcond(d).unwrap_or(0.0);
        return Err(ControlError::invalid(
            "plant feed-through D",
            format!("reciprocal condition {rc:.3e}"),
            "is singular: the inverse of a strictly proper plant is improper; use a static or the simplified \
             decoupler",
        ));
    };
    let a = sys.a() - &(&(sys.b() * &di) * sys.c());
    Ok(Ss::with_domain(
        a,
        sys.b() * &di,
        linalg::scale(&(&di * sys.c()), -1.0),
        di,
        sys.domain(),
    )?)
}

/// The decoupler of a [`DecentralizedPid`].
#[derive(Debug, Clone)]
pub enum Decoupler {
    /// None: `u_{π(i)} = v_i`.
    None,
    /// A constant matrix `W` (`u_π = W v`).
    Static(Mat),
    /// A dynamic decoupler (continuous models are sampled with a zero-order hold at the controller's sample
    /// time; discrete ones must have it).
    Dynamic(Ss),
}

/// Decentralized PID control (one loop per output) with an optional decoupler; see the module docs.
#[derive(Debug, Clone)]
pub struct DecentralizedPid {
    loops: Vec<DiscretePid>,
    pairing: Vec<usize>,
    ts: f64,
    n: usize,
    // decoupler W (state space, row-major, nx states; a static W has nx = 0), and W(0)^-1
    nx: usize,
    wa: Vec<f64>,
    wb: Vec<f64>,
    wc: Vec<f64>,
    wd: Vec<f64>,
    w0_inv: Vec<f64>,
    x: Vec<f64>,
    xn: Vec<f64>,
    v: Vec<f64>,
    up: Vec<f64>,
}

fn flat(a: &Mat) -> Vec<f64> {
    let (r, c) = (a.nrows(), a.ncols());
    (0..r * c).map(|k| a[(k / c, k % c)]).collect()
}

impl DecentralizedPid {
    /// Builds the controller: `loops[i]` controls output `i` through input `pairing.input_of_output[i]`
    /// (`pairing = None`: the diagonal pairing), with `decoupler` designed for the plant with its inputs in
    /// pairing order. Every PID must have the same sample time.
    pub fn new(loops: Vec<DiscretePidParams>, pairing: Option<&[usize]>, decoupler: Decoupler) -> Result<Self> {
        let n = loops.len();
        if n == 0 {
            return Err(ControlError::invalid("loops", 0, "needs at least one loop"));
        }
        let ts = loops[0].ts;
        if let Some((i, l)) = loops
            .iter()
            .enumerate()
            .find(|(_, l)| (l.ts - ts).abs() > 1e-12 * ts.abs())
        {
            return Err(ControlError::invalid(
                format!("loops[{i}].ts"),
                l.ts,
                format!("differs from loops[0].ts = {ts}"),
            ));
        }
        let pairing: Vec<usize> = pairing.map_or_else(|| (0..n).collect(), |p| p.to_vec());
        let mut seen = vec![false; n];
        if pairing.len() != n || pairing.iter().any(|&j| j >= n || std::mem::replace(&mut seen[j], true)) {
            return Err(ControlError::invalid(
                "pairing",
                format!("{pairing:?}"),
                format!("must be a permutation of 0..{n}"),
            ));
        }
        let pids = loops.into_iter().map(DiscretePid::new).collect::<Result<Vec<_>>>()?;
        let (nx, wa, wb, wc, wd, w0) = match decoupler {
            Decoupler::None => (0, vec![], vec![], vec![], flat(&linalg::eye(n)), linalg::eye(n)),
            Decoupler::Static(w) => {
                if w.nrows() != n || w.ncols() != n {
                    return Err(ControlError::DimensionMismatch {
                        what: "static decoupler (loops x loops)".into(),
                        expected: n,
                        found: w.nrows().max(w.ncols()),
                    });
                }
                (0, vec![], vec![], vec![], flat(&w), w)
            }
            Decoupler::Dynamic(sys) => {
                if sys.n_inputs() != n || sys.n_outputs() != n {
                    return Err(ControlError::DimensionMismatch {
                        what: "dynamic decoupler (loops x loops)".into(),
                        expected: n,
                        found: sys.n_inputs().max(sys.n_outputs()),
                    });
                }
                let sd = match sys.ts() {
                    None => cefas_lti::discretize::c2d_zoh(&sys, ts)?,
                    Some(t) if (t - ts).abs() <= 1e-9 * t => sys,
                    Some(t) => {
                        return Err(ControlError::SampleTimeMismatch {
                            model: t,
                            requested: ts,
                        })
                    }
                };
                let k = sd.n_states();
                let w0 = crate::lqg::dc_gain(&sd)?;
                (k, flat(sd.a()), flat(sd.b()), flat(sd.c()), flat(sd.d()), w0)
            }
        };
        let w0_inv = linalg::inverse_with_rcond(&w0)
            .ok()
            .filter(|(_, rc)| *rc > 1e-13)
            .map(|(m, _)| flat(&m))
            .ok_or_else(|| singular("decoupler steady-state gain W(0)", 0.0))?;
        Ok(DecentralizedPid {
            loops: pids,
            pairing,
            ts,
            n,
            nx,
            wa,
            wb,
            wc,
            wd,
            w0_inv,
            x: vec![0.0; nx],
            xn: vec![0.0; nx],
            v: vec![0.0; n],
            up: vec![0.0; n],
        })
    }

    /// The loops' PIDs (loop `i` controls output `i`).
    pub fn loops(&self) -> &[DiscretePid] {
        &self.loops
    }

    /// `input_of_output`.
    pub fn pairing(&self) -> &[usize] {
        &self.pairing
    }
}

impl Controller for DecentralizedPid {
    fn n_measurements(&self) -> usize {
        self.n
    }
    fn n_controls(&self) -> usize {
        self.n
    }
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {
        self.loops.iter_mut().for_each(|l| l.reset());
        self.x.iter_mut().for_each(|x| *x = 0.0);
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        let (n, nx) = (self.n, self.nx);
        for i in 0..n {
            self.v[i] = self.loops[i].step(r.get(i).copied().unwrap_or(0.0), y[i]);
        }
        for i in 0..n {
            let cx: f64 = (0..nx).map(|q| self.wc[i * nx + q] * self.x[q]).sum();
            let dv: f64 = (0..n).map(|j| self.wd[i * n + j] * self.v[j]).sum();
            self.up[i] = cx + dv;
        }
        for q in 0..nx {
            let ax: f64 = (0..nx).map(|k| self.wa[q * nx + k] * self.x[k]).sum();
            let bv: f64 = (0..n).map(|j| self.wb[q * n + j] * self.v[j]).sum();
            self.xn[q] = ax + bv;
        }
        std::mem::swap(&mut self.x, &mut self.xn);
        for i in 0..n {
            u[self.pairing[i]] = self.up[i];
        }
    }
    fn applied(&mut self, u_applied: &[f64]) {
        let n = self.n;
        if u_applied.len() < n {
            return;
        }
        // only when an input was changed by its limits (otherwise each loop keeps its own output)
        if (0..n).all(|i| u_applied[self.pairing[i]] == self.up[i]) {
            for (l, &v) in self.loops.iter_mut().zip(&self.v) {
                l.applied(&[v]);
            }
            return;
        }
        for i in 0..n {
            let va: f64 = (0..n)
                .map(|k| self.w0_inv[i * n + k] * u_applied[self.pairing[k]])
                .sum();
            self.loops[i].applied(&[va]);
        }
    }
    fn name(&self) -> String {
        if self.nx > 0 || self.wd != flat(&linalg::eye(self.n)) {
            "decoupled decentralized PID".into()
        } else {
            "decentralized PID".into()
        }
    }
}
