//! [`MpcDesign`]: the discrete prediction model, the disturbance augmentation and its Kalman filter, the
//! steady-state target map and the sparse QP matrices, all computed once from an [`Ss`] model and
//! [`MpcParams`].
//!
//! # The sparse QP ("simultaneous" form, [`crate::mpc::MpcQpForm::Sparse`]; Rawlings, Mayne & Diehl 2017, §8.8)
//!
//! Decision vector `z = [u_0, .., u_{Nc-1}, x_1, .., x_{Np}, ε]` (`nu Nc + nx Np + ns` entries, `ns` the number
//! of outputs with a finite soft limit). With `σ(i) = min(i, Nc - 1)` (the input is held after the control
//! horizon), the current estimate `(x̂, d̂)`, the input last applied `u_{-1}`, the reference `r` and the input
//! target `u_s`, the cost is
//!
//! ```text
//! J = Σ_{i=1}^{Np} |C x_i + Cd d̂ - r|²_{Qy} + Σ_{i=0}^{Np-1} |u_{σ(i)} - u_s|²_{Ru}
//!   + Σ_{j=0}^{Nc-1} |u_j - u_{j-1}|²_S + ρ₁ Σ ε + ρ₂ |ε|²
//! ```
//!
//! subject to the model `x_1 = A x̂ + B u_0 + Bd d̂`, `x_{i+1} = A x_i + B u_{σ(i)} + Bd d̂` (equality rows),
//! the hard limits `u_min <= u_j <= u_max`, `du_min <= u_j - u_{j-1} <= du_max` (`j < Nc`), the soft limits
//! `y_min - ε <= C x_i + Cd d̂ <= y_max + ε` (`i = 1..Np`, one slack per limited output), and `ε >= 0`.
//! It is passed to the solver as `min ½ zᵀ P z + qᵀ z` s.t. `A z + s = b`, `s ∈ {0}^{nx Np} × R₊^{m_in}`: `P`
//! and `A` are constant (built here); `q` and `b` are affine in `(x̂, d̂, u_{-1}, r, u_s)` and rebuilt each
//! sample without allocation (the runtime's buffers; [`MpcDesign::qp_vectors`] returns fresh ones).
//!
//! The L1 term is an exact penalty (Kerrigan & Maciejowski 2000): for `ρ₁` above the largest multiplier of the
//! output limits the slack is zero whenever the limits can hold. The sparse form keeps the KKT matrix banded,
//! so an interior-point iteration costs `O(Np (nx + nu)³)`.
//!
//! # The condensed form ([`crate::mpc::MpcQpForm::Condensed`], the default; Maciejowski 2002, §3.1)
//!
//! The states are eliminated: with `x_i = A^i x̂ + Σ_{k<i} A^{i-1-k} (B u_{σ(k)} + Bd d̂)` the stacked outputs are
//! `Y = Θ U + f`, `f = Fx x̂ + Fd d̂` (the free response), and `z = [u_0, .., u_{Nc-1}, ε]`. The output term becomes
//! `|Θ U + f - r|²_Q` (`P` gains `2 Θᵀ Q Θ`, `q` gains `2 Θᵀ Q (f - r)`), the output limits become rows of `Θ`
//! with `f` on the right, and there are no equality rows. The KKT system has `nu Nc + ns` dense columns instead of
//! the sparse form's `nx Np` extra rows: smaller for short control horizons, larger for long ones.

use cefas_lti::discretize::c2d_zoh;
use cefas_lti::linalg::{self, Mat};
use cefas_lti::Ss;

use crate::error::{ControlError, Result};
use crate::kalman::{dlqe, KalmanDesign};
use crate::mpc::params::{Expanded, MpcDisturbanceModel, MpcParams, MpcQpForm};

/// A sparse matrix in compressed-sparse-column form (0-based, row indices sorted within each column).
#[derive(Debug, Clone, PartialEq)]
pub struct MpcCsc {
    /// Number of rows.
    pub nrows: usize,
    /// Number of columns.
    pub ncols: usize,
    /// Column pointers (`ncols + 1` entries).
    pub colptr: Vec<usize>,
    /// Row index of each stored entry.
    pub rowval: Vec<usize>,
    /// Value of each stored entry.
    pub nzval: Vec<f64>,
}

impl MpcCsc {
    /// From `(row, column, value)` triplets; duplicates are summed.
    fn from_triplets(nrows: usize, ncols: usize, mut t: Vec<(usize, usize, f64)>) -> MpcCsc {
        t.sort_by_key(|e| (e.1, e.0));
        let mut colptr = vec![0usize; ncols + 1];
        let mut rowval: Vec<usize> = Vec::with_capacity(t.len());
        let mut nzval: Vec<f64> = Vec::with_capacity(t.len());
        let mut last: Option<(usize, usize)> = None;
        for (r, c, v) in t {
            if last == Some((r, c)) {
                *nzval.last_mut().expect("an entry was pushed") += v;
                continue;
            }
            rowval.push(r);
            nzval.push(v);
            colptr[c + 1] += 1;
            last = Some((r, c));
        }
        for c in 0..ncols {
            colptr[c + 1] += colptr[c];
        }
        MpcCsc {
            nrows,
            ncols,
            colptr,
            rowval,
            nzval,
        }
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.nzval.len()
    }

    /// The matrix as a dense one.
    pub fn to_dense(&self) -> Mat {
        let mut m = Mat::zeros(self.nrows, self.ncols);
        for c in 0..self.ncols {
            for k in self.colptr[c]..self.colptr[c + 1] {
                m[(self.rowval[k], c)] += self.nzval[k];
            }
        }
        m
    }
}

/// The constant part of the MPC's QP: `min ½ zᵀ P z + qᵀ z` s.t. `A z + s = b`, the first `n_equalities` rows
/// of `s` zero and the remaining `n_inequalities` nonnegative (see [`crate::mpc::design`] for the layout).
#[derive(Debug, Clone, PartialEq)]
pub struct MpcQp {
    /// Upper triangle of `P` (`n_variables x n_variables`).
    pub p: MpcCsc,
    /// Constraint matrix (`(n_equalities + n_inequalities) x n_variables`).
    pub a: MpcCsc,
    /// Number of decision variables.
    pub n_variables: usize,
    /// Number of equality rows (the model, `nx Np`), first in `A`.
    pub n_equalities: usize,
    /// Number of inequality rows (`A z <= b`), after the equalities.
    pub n_inequalities: usize,
    /// Offset of `x_1` in `z` (`nu Nc`; the moves `u_0..u_{Nc-1}` come first; the condensed form has no states,
    /// so this equals `slack_offset`).
    pub state_offset: usize,
    /// Offset of the slacks in `z` (`nu Nc + nx Np`).
    pub slack_offset: usize,
}

/// What each row of `b` is made of (filled per sample without allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
enum BRow {
    /// First model row `s`: `(A x̂ + Bd d̂)_s`.
    ModelFirst(usize),
    /// Later model row `s`: `(Bd d̂)_s`.
    Model(usize),
    /// `u_j[a] <= u_max[a]`.
    UMax(usize),
    /// `-u_j[a] <= -u_min[a]`.
    UMin(usize),
    /// `u_j[a] - u_{j-1}[a] <= du_max[a]`; `first`: `j = 0`, `u_{-1}` on the right.
    RateMax { a: usize, first: bool },
    /// `-(u_j[a] - u_{j-1}[a]) <= -du_min[a]`.
    RateMin { a: usize, first: bool },
    /// `(C x_i)_o - ε <= y_max[o] - (Cd d̂)_o`.
    YMax(usize),
    /// `-(C x_i)_o - ε <= -(y_min[o] - (Cd d̂)_o)`.
    YMin(usize),
    /// Condensed form: `Θ_row U - ε <= y_max[o] - f[row]` (`f` the free response of output `o` at that step).
    YMaxC { o: usize, row: usize },
    /// Condensed form: `-Θ_row U - ε <= -(y_min[o] - f[row])`.
    YMinC { o: usize, row: usize },
    /// `-ε <= 0`.
    Slack,
}

/// The prediction matrices of the condensed form: `y = Θ U + Fx x̂ + Fd d̂` stacked over the horizon.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Condensed {
    /// `Θᵀ` (`nu Nc x ny Np`).
    pub theta_t: DenseQp,
    /// `Fx` (`ny Np x nx`).
    pub fx: DenseQp,
    /// `Fd` (`ny Np x nd`).
    pub fd: DenseQp,
}

/// A row-major dense matrix for the allocation-free per-sample products.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DenseQp {
    pub r: usize,
    pub c: usize,
    pub v: Vec<f64>,
}

impl DenseQp {
    pub fn from_mat(m: &Mat) -> DenseQp {
        let (r, c) = (m.nrows(), m.ncols());
        let mut v = Vec::with_capacity(r * c);
        for i in 0..r {
            for j in 0..c {
                v.push(m[(i, j)]);
            }
        }
        DenseQp { r, c, v }
    }
    /// `out = self * x` (or `out += ...` with `add`).
    #[inline]
    pub fn mv(&self, x: &[f64], out: &mut [f64], add: bool) {
        for i in 0..self.r {
            let row = &self.v[i * self.c..(i + 1) * self.c];
            let mut s = 0.0;
            for j in 0..self.c {
                s += row[j] * x[j];
            }
            if add {
                out[i] += s;
            } else {
                out[i] = s;
            }
        }
    }
    #[inline]
    pub fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let row = &self.v[i * self.c..(i + 1) * self.c];
        row.iter().zip(x).map(|(a, b)| a * b).sum()
    }
}

/// The linear steady-state target map `[x_s; u_s] = T_r r + T_d d̂` (see [`MpcDesign::target`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TargetMap {
    pub tr: DenseQp,
    pub td: DenseQp,
}

/// Everything computed once for a linear MPC: see the [module documentation](crate::mpc::design).
#[derive(Debug, Clone)]
pub struct MpcDesign {
    params: MpcParams,
    pub(crate) ex: Expanded,
    model: Ss,
    ts: f64,
    pub(crate) nx: usize,
    pub(crate) nu: usize,
    pub(crate) ny: usize,
    pub(crate) nd: usize,
    pub(crate) np: usize,
    pub(crate) nc: usize,
    bd: Mat,
    cd: Mat,
    kalman: KalmanDesign,
    // dense copies for the runtime
    pub(crate) a_d: DenseQp,
    pub(crate) bd_d: DenseQp,
    pub(crate) cd_d: DenseQp,
    pub(crate) ctq: DenseQp,
    pub(crate) aa_d: DenseQp,
    pub(crate) ba_d: DenseQp,
    pub(crate) ca_d: DenseQp,
    pub(crate) m_d: DenseQp,
    pub(crate) target: TargetMap,
    target_exact: bool,
    pub(crate) qp: MpcQp,
    brows: Vec<BRow>,
    pub(crate) ns: usize,
    condensed: Option<Condensed>,
}

fn mat_from_rows(field: &str, rows: &[Vec<f64>], r: usize, c: usize) -> Result<Mat> {
    if rows.len() != r {
        return Err(ControlError::DimensionMismatch {
            what: format!("{field} rows"),
            expected: r,
            found: rows.len(),
        });
    }
    let mut m = Mat::zeros(r, c);
    for (i, row) in rows.iter().enumerate() {
        if row.len() != c {
            return Err(ControlError::DimensionMismatch {
                what: format!("{field}[{i}] columns"),
                expected: c,
                found: row.len(),
            });
        }
        for (j, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(ControlError::invalid(format!("{field}[{i}][{j}]"), v, "must be finite"));
            }
            m[(i, j)] = v;
        }
    }
    Ok(m)
}

impl MpcDesign {
    /// Designs the MPC of `model` with `params`: validates the parameters against the model (errors name the
    /// field), discretizes a continuous model with a zero-order hold at `params.ts`, augments the disturbance
    /// model and checks its detectability (Pannocchia & Rawlings 2003), designs the steady-state Kalman filter
    /// of the augmented model ([`crate::kalman::dlqe`], `G = I`, `QN = diag(q_x I, q_d I)`, `RN = r I`), the
    /// target map and the QP matrices.
    ///
    /// The model must be strictly proper (`D = 0`): the measurement at sample `k` is read before `u[k]` is
    /// computed.
    pub fn new(model: &Ss, params: &MpcParams) -> Result<MpcDesign> {
        let (nu, ny) = (model.n_inputs(), model.n_outputs());
        if nu == 0 {
            return Err(ControlError::invalid("model", "0 inputs", "needs at least one input"));
        }
        if ny == 0 {
            return Err(ControlError::invalid("model", "0 outputs", "needs at least one output"));
        }
        let ex = params.expanded(nu, ny)?;
        if linalg::norm_max(model.d()) != 0.0 {
            return Err(ControlError::invalid(
                "model.d",
                format!("max |D| = {:e}", linalg::norm_max(model.d())),
                "MPC needs a strictly proper model (D = 0): y[k] is measured before u[k] is computed",
            ));
        }
        let (sys, ts) = match (model.ts(), params.ts) {
            (None, Some(ts)) => (c2d_zoh(model, ts)?, ts),
            (None, None) => {
                return Err(ControlError::invalid(
                    "ts",
                    "None",
                    "a continuous model needs the controller sample time",
                ))
            }
            (Some(tm), None) => (model.clone(), tm),
            (Some(tm), Some(ts)) => {
                if (tm - ts).abs() > 1e-9 * tm {
                    return Err(ControlError::SampleTimeMismatch {
                        model: tm,
                        requested: ts,
                    });
                }
                (model.clone(), tm)
            }
        };
        let nx = sys.n_states();
        let (a, b, c) = (sys.a().clone(), sys.b().clone(), sys.c().clone());
        let (bd, cd) = match &params.disturbance_model {
            MpcDisturbanceModel::Output => (Mat::zeros(nx, ny), linalg::eye(ny)),
            MpcDisturbanceModel::Input => (b.clone(), Mat::zeros(ny, nu)),
            MpcDisturbanceModel::None => (Mat::zeros(nx, 0), Mat::zeros(ny, 0)),
            MpcDisturbanceModel::Custom { bd, cd } => {
                let nd = cd.first().map(|r| r.len()).or(bd.first().map(|r| r.len())).unwrap_or(0);
                (
                    mat_from_rows("disturbance_model.bd", bd, nx, nd)?,
                    mat_from_rows("disturbance_model.cd", cd, ny, nd)?,
                )
            }
        };
        let nd = bd.ncols();
        // Detectability of the augmented model (Pannocchia & Rawlings 2003, lemma 1).
        let ia = linalg::eye(nx) - &a;
        let rank_m = linalg::block2(&ia, &linalg::scale(&bd, -1.0), &c, &cd);
        let (rank, _, _) = linalg::rank(&rank_m, None)?;
        if rank < nx + nd {
            return Err(ControlError::DisturbanceNotDetectable {
                rank,
                required: nx + nd,
            });
        }
        // Augmented model and its Kalman filter.
        let na = nx + nd;
        let aa = linalg::block2(&a, &bd, &Mat::zeros(nd, nx), &linalg::eye(nd));
        let ba = linalg::vcat(&b, &Mat::zeros(nd, nu));
        let ca = linalg::hcat(&c, &cd);
        let mut qn = Mat::zeros(na, na);
        for i in 0..na {
            qn[(i, i)] = if i < nx {
                params.estimator_state_variance
            } else {
                params.estimator_disturbance_variance
            };
        }
        let rn = linalg::scale(&linalg::eye(ny), params.estimator_measurement_variance);
        let kalman = dlqe(&aa, &linalg::eye(na), &ca, &qn, &rn, None)?;
        let m = kalman.m.clone().ok_or_else(|| ControlError::NotConverged {
            method: "dlqe (innovation gain)".into(),
            iterations: 0,
            residual: f64::NAN,
        })?;
        // Steady-state target.
        let (target, target_exact) = target_map(&a, &b, &c, &bd, &cd, &ex.qy)?;
        // C^T Qy
        let mut ctq = linalg::transpose(&c);
        for i in 0..nx {
            for o in 0..ny {
                ctq[(i, o)] *= ex.qy[o];
            }
        }
        let np = params.prediction_horizon;
        let nc = params.control_horizon;
        let mut slack_of = vec![usize::MAX; ny];
        let mut ns = 0;
        for o in 0..ny {
            if ex.y_min[o].is_finite() || ex.y_max[o].is_finite() {
                slack_of[o] = ns;
                ns += 1;
            }
        }
        let (qp, brows, condensed) = match params.qp_form {
            MpcQpForm::Sparse => {
                let (qp, brows) = build_qp(&a, &b, &c, &ex, params, nx, nu, ny, np, nc, ns, &slack_of);
                (qp, brows, None)
            }
            MpcQpForm::Condensed => {
                let (qp, brows, cd_) = build_condensed(&a, &b, &c, &bd, &cd, &ex, params, np, nc, ns, &slack_of);
                (qp, brows, Some(cd_))
            }
        };
        Ok(MpcDesign {
            a_d: DenseQp::from_mat(&a),
            bd_d: DenseQp::from_mat(&bd),
            cd_d: DenseQp::from_mat(&cd),
            ctq: DenseQp::from_mat(&ctq),
            aa_d: DenseQp::from_mat(&aa),
            ba_d: DenseQp::from_mat(&ba),
            ca_d: DenseQp::from_mat(&ca),
            m_d: DenseQp::from_mat(&m),
            params: params.clone(),
            ex,
            model: sys,
            ts,
            nx,
            nu,
            ny,
            nd,
            np,
            nc,
            bd,
            cd,
            kalman,
            target,
            target_exact,
            qp,
            brows,
            ns,
            condensed,
        })
    }

    /// The parameters it was designed with.
    pub fn params(&self) -> &MpcParams {
        &self.params
    }
    /// The discrete prediction model (the given model, or its zero-order-hold discretization).
    pub fn model(&self) -> &Ss {
        &self.model
    }
    /// Sample time in seconds.
    pub fn sample_time(&self) -> f64 {
        self.ts
    }
    /// `(nx, nu, ny, nd)`: plant states, inputs, outputs and disturbances.
    pub fn dims(&self) -> (usize, usize, usize, usize) {
        (self.nx, self.nu, self.ny, self.nd)
    }
    /// The disturbance matrices `(Bd, Cd)`.
    pub fn disturbance_matrices(&self) -> (&Mat, &Mat) {
        (&self.bd, &self.cd)
    }
    /// The steady-state Kalman filter of the augmented model (`m`: the innovation gain used in the current form
    /// `x̂[k|k] = x̂[k|k-1] + M (y[k] - C_a x̂[k|k-1])`).
    pub fn kalman(&self) -> &KalmanDesign {
        &self.kalman
    }
    /// The constant QP data (`P`, `A`, the cone sizes and the layout of `z`).
    pub fn qp(&self) -> &MpcQp {
        &self.qp
    }
    /// Whether the target reaches the reference exactly (`rank [[I - A, -B], [C_t, 0]] = nx + n_t`, `C_t` the
    /// outputs with a positive weight); otherwise it is the weighted least-squares compromise.
    pub fn target_exact(&self) -> bool {
        self.target_exact
    }

    /// The steady-state target `(x_s, u_s)` for the reference `r` and the disturbance estimate `d` (Muske &
    /// Rawlings 1993; Pannocchia & Rawlings 2003, eq. 11): the solution of
    /// `(I - A) x_s - B u_s = Bd d`, `C_t x_s = r_t - Cd_t d` of minimum norm `|[x_s; u_s]|` (for the outputs with a
    /// positive weight), or, where no such solution exists, the minimizer of
    /// `|C x_s + Cd d - r|²_{Qy} + 1e6 |(I - A) x_s - B u_s - Bd d|² + 1e-8 |[x_s; u_s]|²`. Input limits are not
    /// imposed on the target (the QP's input weight then pulls towards an unreachable target, the hard limits
    /// still hold).
    pub fn target(&self, r: &[f64], d: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
        check_len("r", r, self.ny)?;
        check_len("d", d, self.nd)?;
        let mut z = vec![0.0; self.nx + self.nu];
        self.target_into(r, d, &mut z);
        let us = z.split_off(self.nx);
        Ok((z, us))
    }

    pub(crate) fn target_into(&self, r: &[f64], d: &[f64], z: &mut [f64]) {
        self.target.tr.mv(r, z, false);
        self.target.td.mv(d, z, true);
    }

    /// The per-sample QP vectors `q` and `b` for the plant state estimate `x` (`nx`), the disturbance estimate
    /// `d` (`nd`), the input last applied `u_prev` (`nu`), the reference `r` (`ny`) and the input target `us`
    /// (`nu`), and the constant `J₀` such that the cost is `J = ½ zᵀ P z + qᵀ z + J₀`. Returns `(q, b, J₀)`.
    pub fn qp_vectors(
        &self,
        x: &[f64],
        d: &[f64],
        u_prev: &[f64],
        r: &[f64],
        us: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>, f64)> {
        check_len("x", x, self.nx)?;
        check_len("d", d, self.nd)?;
        check_len("u_prev", u_prev, self.nu)?;
        check_len("r", r, self.ny)?;
        check_len("us", us, self.nu)?;
        let mut q = vec![0.0; self.qp.n_variables];
        let mut b = vec![0.0; self.qp.n_equalities + self.qp.n_inequalities];
        let mut w = vec![0.0; self.scratch_len()];
        let (j0, _) = self.fill_vectors(x, d, u_prev, r, us, &mut q, &mut b, &mut w);
        Ok((q, b, j0))
    }

    /// Length of the scratch vector of [`MpcDesign::fill_vectors`].
    pub(crate) fn scratch_len(&self) -> usize {
        self.nx.max(self.ny) + 2 * self.ny * self.np
    }

    /// Fills `q` and `b` (no allocation; `w` is scratch of [`MpcDesign::scratch_len`]); returns `(J₀, first rate
    /// limit relaxed)`.
    pub(crate) fn fill_vectors(
        &self,
        x: &[f64],
        d: &[f64],
        u_prev: &[f64],
        r: &[f64],
        us: &[f64],
        q: &mut [f64],
        b: &mut [f64],
        w: &mut [f64],
    ) -> (f64, bool) {
        let (nx, nu, ny, np, nc) = (self.nx, self.nu, self.ny, self.np, self.nc);
        let ex = &self.ex;
        let mut j0 = 0.0;
        // q: moves
        for j in 0..nc {
            let mult = if j + 1 == nc { (np - nc + 1) as f64 } else { 1.0 };
            for a in 0..nu {
                let mut g = -2.0 * mult * ex.ru[a] * us[a];
                j0 += mult * ex.ru[a] * us[a] * us[a];
                if j == 0 {
                    g -= 2.0 * ex.s[a] * u_prev[a];
                    j0 += ex.s[a] * u_prev[a] * u_prev[a];
                }
                q[j * nu + a] = g;
            }
        }
        if let Some(cn) = &self.condensed {
            // f = Fx x + Fd d (free response), e = Q (f - r); q_u += 2 Θᵀ e
            let m = ny * np;
            let (f, rest) = w.split_at_mut(m);
            let e = &mut rest[..m];
            cn.fx.mv(x, f, false);
            cn.fd.mv(d, f, true);
            for i in 0..np {
                for o in 0..ny {
                    let v = f[i * ny + o] - r[o];
                    j0 += ex.qy[o] * v * v;
                    e[i * ny + o] = ex.qy[o] * v;
                }
            }
            for j in 0..nu * nc {
                q[j] += 2.0 * cn.theta_t.row_dot(j, e);
            }
        } else {
            // q: states, e = Cd d - r
            let e = &mut w[..ny];
            self.cd_d.mv(d, e, false);
            for o in 0..ny {
                e[o] -= r[o];
                j0 += np as f64 * ex.qy[o] * e[o] * e[o];
            }
            let off = self.qp.state_offset;
            for s in 0..nx {
                let g = 2.0 * self.ctq.row_dot(s, e);
                for i in 0..np {
                    q[off + i * nx + s] = g;
                }
            }
        }
        for k in 0..self.ns {
            q[self.qp.slack_offset + k] = self.params.slack_l1_weight;
        }
        // b
        let mut relaxed = false;
        for (row, br) in self.brows.iter().enumerate() {
            b[row] = match *br {
                BRow::ModelFirst(s) => self.a_d.row_dot(s, x) + self.bd_d.row_dot(s, d),
                BRow::Model(s) => self.bd_d.row_dot(s, d),
                BRow::UMax(a) => ex.u_max[a],
                BRow::UMin(a) => -ex.u_min[a],
                BRow::RateMax { a, first } => {
                    if first {
                        let hi = u_prev[a] + ex.du_max[a];
                        if hi < ex.u_min[a] {
                            relaxed = true;
                            ex.u_min[a]
                        } else {
                            hi
                        }
                    } else {
                        ex.du_max[a]
                    }
                }
                BRow::RateMin { a, first } => {
                    if first {
                        let lo = u_prev[a] + ex.du_min[a];
                        if lo > ex.u_max[a] {
                            relaxed = true;
                            -ex.u_max[a]
                        } else {
                            -lo
                        }
                    } else {
                        -ex.du_min[a]
                    }
                }
                BRow::YMax(o) => ex.y_max[o] - self.cd_d.row_dot(o, d),
                BRow::YMin(o) => -(ex.y_min[o] - self.cd_d.row_dot(o, d)),
                BRow::YMaxC { o, row } => ex.y_max[o] - w[row],
                BRow::YMinC { o, row } => -(ex.y_min[o] - w[row]),
                BRow::Slack => 0.0,
            };
        }
        (j0, relaxed)
    }
}

pub(crate) fn check_len(field: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(ControlError::DimensionMismatch {
            what: field.into(),
            expected: n,
            found: v.len(),
        });
    }
    Ok(())
}

/// The target map (see [`MpcDesign::target`]); returns it and whether it is exact.
fn target_map(a: &Mat, b: &Mat, c: &Mat, bd: &Mat, cd: &Mat, qy: &[f64]) -> Result<(TargetMap, bool)> {
    let (nx, nu, ny, nd) = (a.nrows(), b.ncols(), c.nrows(), bd.ncols());
    let tracked: Vec<usize> = (0..ny).filter(|&o| qy[o] > 0.0).collect();
    let nt = tracked.len();
    let nz = nx + nu;
    // M z = F [d; r] with M = [[I - A, -B], [C_t, 0]], F = [[Bd, 0], [-Cd_t, E_t]].
    let mut m = Mat::zeros(nx + nt, nz);
    let mut f = Mat::zeros(nx + nt, nd + ny);
    for i in 0..nx {
        for j in 0..nx {
            m[(i, j)] = if i == j { 1.0 } else { 0.0 } - a[(i, j)];
        }
        for j in 0..nu {
            m[(i, nx + j)] = -b[(i, j)];
        }
        for j in 0..nd {
            f[(i, j)] = bd[(i, j)];
        }
    }
    for (t, &o) in tracked.iter().enumerate() {
        for j in 0..nx {
            m[(nx + t, j)] = c[(o, j)];
        }
        for j in 0..nd {
            f[(nx + t, j)] = -cd[(o, j)];
        }
        f[(nx + t, nd + o)] = 1.0;
    }
    let (rank, _, _) = linalg::rank(&m, None)?;
    let exact = rank == nx + nt;
    let sol = if exact {
        // minimum-norm solution z = M^T (M M^T)^-1 F [d; r]
        let mmt = linalg::symmetrize(&(&m * linalg::transpose(&m)));
        linalg::transpose(&m) * linalg::solve(&mmt, &f)?
    } else {
        // weighted least squares with a heavy weight on the steady-state equations
        let mut w = vec![1e6; nx + nt];
        for (t, &o) in tracked.iter().enumerate() {
            w[nx + t] = qy[o];
        }
        let mut mtw = linalg::transpose(&m);
        for i in 0..nz {
            for k in 0..nx + nt {
                mtw[(i, k)] *= w[k];
            }
        }
        let h = linalg::symmetrize(&(&mtw * &m)) + linalg::scale(&linalg::eye(nz), 1e-8);
        linalg::solve(&h, &(&mtw * &f))?
    };
    let td = linalg::sub(&sol, 0, nz, 0, nd);
    let tr = linalg::sub(&sol, 0, nz, nd, nd + ny);
    Ok((
        TargetMap {
            tr: DenseQp::from_mat(&tr),
            td: DenseQp::from_mat(&td),
        },
        exact,
    ))
}

/// Builds `P` (upper triangle), `A` and the row descriptors of `b`.
fn build_qp(
    a: &Mat,
    b: &Mat,
    c: &Mat,
    ex: &Expanded,
    params: &MpcParams,
    nx: usize,
    nu: usize,
    ny: usize,
    np: usize,
    nc: usize,
    ns: usize,
    slack_of: &[usize],
) -> (MpcQp, Vec<BRow>) {
    let iu = |j: usize, k: usize| j * nu + k;
    let state_offset = nu * nc;
    let ix = |i: usize, s: usize| state_offset + (i - 1) * nx + s; // i = 1..=np
    let slack_offset = state_offset + nx * np;
    let nz = slack_offset + ns;
    // P = 2 H
    let mut pt: Vec<(usize, usize, f64)> = vec![];
    for j in 0..nc {
        let mult = if j + 1 == nc { (np - nc + 1) as f64 } else { 1.0 };
        let srate = if j + 1 == nc { 1.0 } else { 2.0 };
        for k in 0..nu {
            let h = mult * ex.ru[k] + srate * ex.s[k];
            pt.push((iu(j, k), iu(j, k), 2.0 * h));
            if j + 1 < nc && ex.s[k] != 0.0 {
                pt.push((iu(j, k), iu(j + 1, k), -2.0 * ex.s[k]));
            }
        }
    }
    // C^T Qy C
    let mut ctqc = Mat::zeros(nx, nx);
    for r in 0..nx {
        for s in 0..nx {
            let mut v = 0.0;
            for o in 0..ny {
                v += c[(o, r)] * ex.qy[o] * c[(o, s)];
            }
            ctqc[(r, s)] = v;
        }
    }
    for i in 1..=np {
        for s in 0..nx {
            for r in 0..=s {
                let v = 0.5 * (ctqc[(r, s)] + ctqc[(s, r)]);
                if v != 0.0 || r == s {
                    pt.push((ix(i, r), ix(i, s), 2.0 * v));
                }
            }
        }
    }
    for k in 0..ns {
        pt.push((slack_offset + k, slack_offset + k, 2.0 * params.slack_l2_weight));
    }
    let p = MpcCsc::from_triplets(nz, nz, pt);
    // A
    let mut at: Vec<(usize, usize, f64)> = vec![];
    let mut brows = vec![];
    let mut row = 0;
    for i in 1..=np {
        let j = (i - 1).min(nc - 1);
        for s in 0..nx {
            at.push((row, ix(i, s), 1.0));
            if i > 1 {
                for t in 0..nx {
                    if a[(s, t)] != 0.0 {
                        at.push((row, ix(i - 1, t), -a[(s, t)]));
                    }
                }
            }
            for k in 0..nu {
                if b[(s, k)] != 0.0 {
                    at.push((row, iu(j, k), -b[(s, k)]));
                }
            }
            brows.push(if i == 1 { BRow::ModelFirst(s) } else { BRow::Model(s) });
            row += 1;
        }
    }
    let n_eq = row;
    for j in 0..nc {
        for k in 0..nu {
            if ex.u_max[k].is_finite() {
                at.push((row, iu(j, k), 1.0));
                brows.push(BRow::UMax(k));
                row += 1;
            }
            if ex.u_min[k].is_finite() {
                at.push((row, iu(j, k), -1.0));
                brows.push(BRow::UMin(k));
                row += 1;
            }
            if ex.du_max[k].is_finite() {
                at.push((row, iu(j, k), 1.0));
                if j > 0 {
                    at.push((row, iu(j - 1, k), -1.0));
                }
                brows.push(BRow::RateMax { a: k, first: j == 0 });
                row += 1;
            }
            if ex.du_min[k].is_finite() {
                at.push((row, iu(j, k), -1.0));
                if j > 0 {
                    at.push((row, iu(j - 1, k), 1.0));
                }
                brows.push(BRow::RateMin { a: k, first: j == 0 });
                row += 1;
            }
        }
    }
    for i in 1..=np {
        for o in 0..ny {
            let k = slack_of[o];
            if k == usize::MAX {
                continue;
            }
            if ex.y_max[o].is_finite() {
                for s in 0..nx {
                    if c[(o, s)] != 0.0 {
                        at.push((row, ix(i, s), c[(o, s)]));
                    }
                }
                at.push((row, slack_offset + k, -1.0));
                brows.push(BRow::YMax(o));
                row += 1;
            }
            if ex.y_min[o].is_finite() {
                for s in 0..nx {
                    if c[(o, s)] != 0.0 {
                        at.push((row, ix(i, s), -c[(o, s)]));
                    }
                }
                at.push((row, slack_offset + k, -1.0));
                brows.push(BRow::YMin(o));
                row += 1;
            }
        }
    }
    for k in 0..ns {
        at.push((row, slack_offset + k, -1.0));
        brows.push(BRow::Slack);
        row += 1;
    }
    let amat = MpcCsc::from_triplets(row, nz, at);
    (
        MpcQp {
            p,
            a: amat,
            n_variables: nz,
            n_equalities: n_eq,
            n_inequalities: row - n_eq,
            state_offset,
            slack_offset,
        },
        brows,
    )
}

/// Builds the condensed form: `P`, `A` (input, rate and output rows, no equalities), the row descriptors and the
/// prediction matrices. With `x_i = A^i x̂ + Σ_{k<i} A^{i-1-k} (B u_{σ(k)} + Bd d̂)` the stacked outputs are
/// `y = Θ U + Fx x̂ + Fd d̂`, and the output term of the cost is `|Θ U + f - r|²_Q` with `f = Fx x̂ + Fd d̂`.
fn build_condensed(
    a: &Mat,
    b: &Mat,
    c: &Mat,
    bd: &Mat,
    cd: &Mat,
    ex: &Expanded,
    params: &MpcParams,
    np: usize,
    nc: usize,
    ns: usize,
    slack_of: &[usize],
) -> (MpcQp, Vec<BRow>, Condensed) {
    let (nx, nu, ny, nd) = (a.nrows(), b.ncols(), c.nrows(), bd.ncols());
    let nm = nu * nc;
    let slack_offset = nm;
    let nz = nm + ns;
    // stacked prediction matrices
    let mut theta = Mat::zeros(ny * np, nm);
    let mut fx = Mat::zeros(ny * np, nx);
    let mut fd = Mat::zeros(ny * np, nd);
    let mut phi = linalg::eye(nx);
    let mut gam = Mat::zeros(nx, nm);
    let mut psi = Mat::zeros(nx, nd);
    for i in 1..=np {
        let j = (i - 1).min(nc - 1);
        phi = a * &phi;
        gam = a * &gam;
        for s in 0..nx {
            for k in 0..nu {
                gam[(s, j * nu + k)] += b[(s, k)];
            }
        }
        psi = &(a * &psi) + bd;
        let (t_i, fx_i, fd_i) = (c * &gam, c * &phi, &(c * &psi) + cd);
        for o in 0..ny {
            let row = (i - 1) * ny + o;
            for m in 0..nm {
                theta[(row, m)] = t_i[(o, m)];
            }
            for s in 0..nx {
                fx[(row, s)] = fx_i[(o, s)];
            }
            for s in 0..nd {
                fd[(row, s)] = fd_i[(o, s)];
            }
        }
    }
    // P = 2 (H_u + Θᵀ Q Θ)
    let mut h = Mat::zeros(nm, nm);
    for j in 0..nc {
        let mult = if j + 1 == nc { (np - nc + 1) as f64 } else { 1.0 };
        let srate = if j + 1 == nc { 1.0 } else { 2.0 };
        for k in 0..nu {
            h[(j * nu + k, j * nu + k)] += mult * ex.ru[k] + srate * ex.s[k];
            if j + 1 < nc {
                h[(j * nu + k, (j + 1) * nu + k)] -= ex.s[k];
                h[((j + 1) * nu + k, j * nu + k)] -= ex.s[k];
            }
        }
    }
    for row in 0..ny * np {
        let wq = ex.qy[row % ny];
        if wq == 0.0 {
            continue;
        }
        for m1 in 0..nm {
            let t1 = theta[(row, m1)];
            if t1 == 0.0 {
                continue;
            }
            for m2 in 0..nm {
                h[(m1, m2)] += wq * t1 * theta[(row, m2)];
            }
        }
    }
    let mut pt = vec![];
    for m2 in 0..nm {
        for m1 in 0..=m2 {
            let v = 0.5 * (h[(m1, m2)] + h[(m2, m1)]);
            if v != 0.0 || m1 == m2 {
                pt.push((m1, m2, 2.0 * v));
            }
        }
    }
    for k in 0..ns {
        pt.push((slack_offset + k, slack_offset + k, 2.0 * params.slack_l2_weight));
    }
    let p = MpcCsc::from_triplets(nz, nz, pt);
    // A: input and rate rows as in the sparse form, then the output rows
    let iu = |j: usize, k: usize| j * nu + k;
    let mut at: Vec<(usize, usize, f64)> = vec![];
    let mut brows = vec![];
    let mut row = 0;
    for j in 0..nc {
        for k in 0..nu {
            if ex.u_max[k].is_finite() {
                at.push((row, iu(j, k), 1.0));
                brows.push(BRow::UMax(k));
                row += 1;
            }
            if ex.u_min[k].is_finite() {
                at.push((row, iu(j, k), -1.0));
                brows.push(BRow::UMin(k));
                row += 1;
            }
            if ex.du_max[k].is_finite() {
                at.push((row, iu(j, k), 1.0));
                if j > 0 {
                    at.push((row, iu(j - 1, k), -1.0));
                }
                brows.push(BRow::RateMax { a: k, first: j == 0 });
                row += 1;
            }
            if ex.du_min[k].is_finite() {
                at.push((row, iu(j, k), -1.0));
                if j > 0 {
                    at.push((row, iu(j - 1, k), 1.0));
                }
                brows.push(BRow::RateMin { a: k, first: j == 0 });
                row += 1;
            }
        }
    }
    for i in 1..=np {
        for o in 0..ny {
            let k = slack_of[o];
            if k == usize::MAX {
                continue;
            }
            let frow = (i - 1) * ny + o;
            for (sign, finite, max) in [
                (1.0, ex.y_max[o].is_finite(), true),
                (-1.0, ex.y_min[o].is_finite(), false),
            ] {
                if !finite {
                    continue;
                }
                for m in 0..nm {
                    if theta[(frow, m)] != 0.0 {
                        at.push((row, m, sign * theta[(frow, m)]));
                    }
                }
                at.push((row, slack_offset + k, -1.0));
                brows.push(if max {
                    BRow::YMaxC { o, row: frow }
                } else {
                    BRow::YMinC { o, row: frow }
                });
                row += 1;
            }
        }
    }
    for k in 0..ns {
        at.push((row, slack_offset + k, -1.0));
        brows.push(BRow::Slack);
        row += 1;
    }
    let amat = MpcCsc::from_triplets(row, nz, at);
    (
        MpcQp {
            p,
            a: amat,
            n_variables: nz,
            n_equalities: 0,
            n_inequalities: row,
            state_offset: nm,
            slack_offset,
        },
        brows,
        Condensed {
            theta_t: DenseQp::from_mat(&linalg::transpose(&theta)),
            fx: DenseQp::from_mat(&fx),
            fd: DenseQp::from_mat(&fd),
        },
    )
}
