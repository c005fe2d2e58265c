//! The QP solver adapter: Clarabel (Goulart & Chen 2024, "Clarabel: An interior-point solver for conic programs
//! with quadratic objectives"), a pure-Rust primal-dual interior-point method with a sparse LDLᵀ (QDLDL)
//! factorization of the quasi-definite KKT matrix.
//!
//! The solver object is built once from the constant `P` and `A` (AMD ordering, symbolic factorization,
//! equilibration and every work vector allocated there); each sample only overwrites `q` and `b` through
//! Clarabel's data-update interface (`update_q`, `update_b`), which needs the presolver off and structural
//! zeros kept. An interior-point method cannot be warm-started from the previous sample's solution the way an
//! active-set or ADMM solver can: each solve starts from Clarabel's own initial point, and what is carried
//! over is the factorization structure and the memory. See docs/dependencies.md ("MPC QP solver").

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT,
};

use crate::error::{ControlError, Result};
use crate::mpc::design::{MpcCsc, MpcQp};

/// What the adapter reports after one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct QpOutcome {
    pub status: SolverStatus,
    pub iterations: u32,
    pub objective: f64,
    pub r_prim: f64,
    pub r_dual: f64,
}

/// Clarabel set up for one MPC's QP structure.
pub(crate) struct ClarabelQp {
    solver: DefaultSolver<f64>,
}

impl std::fmt::Debug for ClarabelQp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelQp").finish_non_exhaustive()
    }
}

fn csc(m: &MpcCsc) -> CscMatrix<f64> {
    CscMatrix::new(m.nrows, m.ncols, m.colptr.clone(), m.rowval.clone(), m.nzval.clone())
}

fn solver_error(reason: impl std::fmt::Display) -> ControlError {
    ControlError::Solver {
        solver: "clarabel".into(),
        reason: reason.to_string(),
    }
}

impl ClarabelQp {
    /// Sets up the solver for `qp` with the vectors `q`, `b` of a representative sample, tolerance `tol` on the
    /// duality gap (absolute and relative) and feasibility, at most `max_iter` iterations, with or without
    /// iterative refinement of the KKT solves (`refine`; [`crate::mpc::MpcParams::iterative_refinement`]). Clarabel scales the
    /// cost once, here, by the norms of `P` and `q`, so `q` must carry the slack penalty and the weights' scale
    /// (with `q = 0` the later solves ran 50 % more iterations and often ended at reduced accuracy).
    pub fn new(qp: &MpcQp, q: &[f64], b: &[f64], max_iter: u32, tol: f64, refine: bool) -> Result<Self> {
        let p = csc(&qp.p);
        let a = csc(&qp.a);
        let mut cones: Vec<SupportedConeT<f64>> = vec![];
        if qp.n_equalities > 0 {
            cones.push(ZeroConeT(qp.n_equalities));
        }
        if qp.n_inequalities > 0 {
            cones.push(NonnegativeConeT(qp.n_inequalities));
        }
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(max_iter)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .tol_ktratio(tol.sqrt().min(1e-6))
            .max_threads(1)
            .iterative_refinement_enable(refine)
            .build()
            .map_err(solver_error)?;
        let solver = DefaultSolver::new(&p, q, &a, b, &cones, settings).map_err(solver_error)?;
        if !solver.is_data_update_allowed() {
            return Err(solver_error("data updates are not allowed for this problem"));
        }
        Ok(ClarabelQp { solver })
    }

    /// Overwrites `q` and `b` and solves. The primal solution is then [`ClarabelQp::x`]. (Clarabel's update
    /// traits are implemented for `Vec` and for the unsized `[T]`, but its generic functions need a sized type.)
    #[allow(clippy::ptr_arg)]
    pub fn solve(&mut self, q: &Vec<f64>, b: &Vec<f64>) -> QpOutcome {
        let ok = self.solver.update_q(q).is_ok() && self.solver.update_b(b).is_ok();
        if !ok {
            return QpOutcome {
                status: SolverStatus::NumericalError,
                iterations: 0,
                objective: f64::NAN,
                r_prim: f64::NAN,
                r_dual: f64::NAN,
            };
        }
        self.solver.solve();
        let s = &self.solver.solution;
        QpOutcome {
            status: s.status,
            iterations: s.iterations,
            objective: s.obj_val,
            r_prim: s.r_prim,
            r_dual: s.r_dual,
        }
    }

    /// The primal solution of the last solve.
    pub fn x(&self) -> &[f64] {
        &self.solver.solution.x
    }
}
