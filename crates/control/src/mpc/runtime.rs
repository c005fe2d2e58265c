//! [`Mpc`]: the MPC runtime, a [`Controller`] that at every sample
//!
//! 1. updates the steady-state Kalman filter of the disturbance-augmented model in the current form
//!    (`x̂[k|k-1] = A_a x̂[k-1|k-1] + B_a u[k-1]` with the input actually applied, then
//!    `x̂[k|k] = x̂[k|k-1] + M (y[k] - C_a x̂[k|k-1])`; Pannocchia & Rawlings 2003, §3);
//! 2. computes the steady-state target `u_s` from the reference and the disturbance estimate
//!    ([`MpcDesign::target`]);
//! 3. rebuilds the QP vectors `q`, `b` ([`MpcDesign::qp_vectors`]) and solves the QP with the solver set up once
//!    ([`crate::mpc::qp`]), without iterative refinement of the KKT solves unless asked
//!    ([`MpcParams::iterative_refinement`]); a QP that does not end `Solved` that way is solved again by a
//!    second solver, set up with refinement ([`MpcSolveInfo::refined`]);
//! 4. applies the first move `u_0` (receding horizon; Maciejowski 2002, §1.2), projected onto the hard input
//!    and input-rate box of this sample (which removes the solver's feasibility tolerance, so the hard limits
//!    hold exactly), or, if the solver did not return a solution, holds the last input (projected the same
//!    way).
//!
//! The per-sample work allocates nothing in the MPC code; Clarabel's solve allocates once per call (its timer
//! tree: `Timers::reset_timer("solve")` drops and rebuilds a nested map), which the counting-allocator test in
//! `crates/control/tests/mpc.rs` finds and allows (at most one allocation per `update`).

use std::time::Instant;

use cefas_lti::Ss;
use clarabel::solver::SolverStatus;

use crate::controller::Controller;
use crate::error::Result;
use crate::mpc::design::{check_len, MpcDesign};
use crate::mpc::params::MpcParams;
use crate::mpc::qp::ClarabelQp;

/// Outcome of one MPC sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MpcStatus {
    /// No sample computed yet (after construction or reset).
    #[default]
    NotSolved,
    /// The QP was solved to the requested tolerance; the first move is applied.
    Solved,
    /// The QP was solved to Clarabel's reduced accuracy; the first move is applied.
    AlmostSolved,
    /// The iteration limit was reached; the last input is held.
    MaxIterations,
    /// The solver reported infeasibility (not expected: the hard limits always admit holding the input and the
    /// output limits are soft); the last input is held.
    Infeasible,
    /// The solver stopped on a numerical error or lack of progress; the last input is held.
    NumericalError,
    /// The measurement or reference had the wrong length or a non-finite entry; the last input is held and the
    /// estimate is not updated.
    InvalidInput,
}

impl MpcStatus {
    /// Whether the applied move is the QP's solution.
    pub fn is_solved(self) -> bool {
        matches!(self, MpcStatus::Solved | MpcStatus::AlmostSolved)
    }
}

/// What happened at the last sample: [`Mpc::last_solve`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MpcSolveInfo {
    /// The outcome.
    pub status: MpcStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of the QP (data update and solve), seconds.
    pub solve_time_s: f64,
    /// The cost `J` at the solution, constant terms included (NaN if not solved).
    pub objective: f64,
    /// Largest output-limit slack `max ε` (0 when every soft limit holds).
    pub slack_max: f64,
    /// Whether a soft output limit was relaxed (`slack_max` above `1e-6 max(1, |limit|)`).
    pub output_limits_relaxed: bool,
    /// Whether the first input-rate limit was widened because the last input lay outside the input limits
    /// farther than one rate step (the input limits then take precedence).
    pub rate_limit_relaxed: bool,
    /// Whether the last input was held instead of a solution.
    pub input_held: bool,
    /// Whether the QP was solved again with iterative refinement because the solve without it did not end
    /// `Solved` ([`MpcParams::iterative_refinement`]; `solve_time_s` and `iterations` then cover both solves,
    /// the status and residuals are the second's).
    pub refined: bool,
    /// Primal residual reported by the solver.
    pub primal_residual: f64,
    /// Dual residual reported by the solver.
    pub dual_residual: f64,
}

/// A linear MPC with offset-free tracking, running as a [`Controller`]: see [`crate::mpc`].
#[derive(Debug)]
pub struct Mpc {
    design: MpcDesign,
    qp: ClarabelQp,
    /// The same QP set up with iterative refinement, for the samples the first solver does not solve
    /// (`None` when `qp` refines already).
    qp_refined: Option<ClarabelQp>,
    /// Whether the last solution is `qp_refined`'s.
    last_refined: bool,
    /// `[x̂; d̂]` at the current sample (after the measurement update).
    xa: Vec<f64>,
    xa_prior: Vec<f64>,
    innov: Vec<f64>,
    u_prev: Vec<f64>,
    started: bool,
    /// `[x_s; u_s]`.
    zt: Vec<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    w: Vec<f64>,
    slack_tol: f64,
    info: MpcSolveInfo,
}

impl Mpc {
    /// Designs ([`MpcDesign::new`]) and sets up the MPC of `model`.
    pub fn new(model: &Ss, params: &MpcParams) -> Result<Mpc> {
        Mpc::from_design(MpcDesign::new(model, params)?)
    }

    /// Sets up the runtime of a design: the QP solver is built here, once.
    pub fn from_design(design: MpcDesign) -> Result<Mpc> {
        let qpd = design.qp();
        let (nx, nu, ny, nd) = design.dims();
        let mut b = vec![0.0; qpd.n_equalities + qpd.n_inequalities];
        let mut q = vec![0.0; qpd.n_variables];
        let mut w = vec![0.0; design.scratch_len()];
        let u0 = design.ex.u_initial.clone();
        let zt = vec![0.0; nx + nu];
        design.fill_vectors(
            &vec![0.0; nx],
            &vec![0.0; nd],
            &u0,
            &vec![0.0; ny],
            &zt[nx..],
            &mut q,
            &mut b,
            &mut w,
        );
        let p = design.params();
        let qp = ClarabelQp::new(qpd, &q, &b, p.max_iter, p.tolerance, p.iterative_refinement)?;
        let qp_refined = if p.iterative_refinement {
            None
        } else {
            Some(ClarabelQp::new(qpd, &q, &b, p.max_iter, p.tolerance, true)?)
        };
        let lim = design
            .ex
            .y_min
            .iter()
            .chain(&design.ex.y_max)
            .filter(|v| v.is_finite())
            .fold(1.0f64, |m, v| m.max(v.abs()));
        Ok(Mpc {
            xa: vec![0.0; nx + nd],
            xa_prior: vec![0.0; nx + nd],
            innov: vec![0.0; ny],
            u_prev: u0,
            started: false,
            zt,
            q,
            b,
            w,
            slack_tol: 1e-6 * lim,
            info: MpcSolveInfo::default(),
            qp,
            qp_refined,
            last_refined: false,
            design,
        })
    }

    /// The design.
    pub fn design(&self) -> &MpcDesign {
        &self.design
    }

    /// What happened at the last sample (status, iterations, solve time, objective, largest slack).
    pub fn last_solve(&self) -> &MpcSolveInfo {
        &self.info
    }

    /// The plant-state estimate `x̂[k|k]` of the last sample.
    pub fn state_estimate(&self) -> &[f64] {
        &self.xa[..self.design.nx]
    }

    /// The disturbance estimate `d̂[k|k]` of the last sample.
    pub fn disturbance_estimate(&self) -> &[f64] {
        &self.xa[self.design.nx..]
    }

    /// The steady-state input target `u_s` of the last sample.
    pub fn input_target(&self) -> &[f64] {
        &self.zt[self.design.nx..]
    }

    /// The steady-state state target `x_s` of the last sample.
    pub fn state_target(&self) -> &[f64] {
        &self.zt[..self.design.nx]
    }

    /// The QP's primal solution `z` of the last solve (layout in [`crate::mpc::design`]).
    pub fn solution(&self) -> &[f64] {
        match (&self.qp_refined, self.last_refined) {
            (Some(r), true) => r.x(),
            _ => self.qp.x(),
        }
    }

    /// The QP vectors `(q, b)` of the last sample.
    pub fn qp_vectors(&self) -> (&[f64], &[f64]) {
        (&self.q, &self.b)
    }

    /// The input the next rate limit refers to (`u[k-1]`: the last move, or the applied input when
    /// [`Controller::applied`] was called).
    pub fn previous_input(&self) -> &[f64] {
        &self.u_prev
    }

    /// One MPC move for a given estimate, bypassing the filter: the plant state `x` (`nx`), the disturbance `d`
    /// (`nd`), the input last applied `u_prev` (`nu`) and the reference `r` (`ny`); writes the first move into
    /// `u` (`nu`). The estimator state and the runtime's previous input are not changed.
    pub fn solve_move(
        &mut self,
        x: &[f64],
        d: &[f64],
        u_prev: &[f64],
        r: &[f64],
        u: &mut [f64],
    ) -> Result<&MpcSolveInfo> {
        let (nx, nu, ny, nd) = self.design.dims();
        check_len("x", x, nx)?;
        check_len("d", d, nd)?;
        check_len("u_prev", u_prev, nu)?;
        check_len("r", r, ny)?;
        check_len("u", u, nu)?;
        for (field, v) in [("x", x), ("d", d), ("u_prev", u_prev), ("r", r)] {
            for (i, &e) in v.iter().enumerate() {
                crate::error::check_finite(&format!("{field}[{i}]"), e)?;
            }
        }
        self.solve_core(x, d, u_prev, r, u);
        Ok(&self.info)
    }

    /// Target, QP vectors, solve and the projected first move.
    fn solve_core(&mut self, x: &[f64], d: &[f64], u_prev: &[f64], r: &[f64], u: &mut [f64]) {
        let d_ = &self.design;
        let nx = d_.nx;
        d_.target_into(r, d, &mut self.zt);
        let t0 = Instant::now();
        let (j0, rate_relaxed) =
            d_.fill_vectors(x, d, u_prev, r, &self.zt[nx..], &mut self.q, &mut self.b, &mut self.w);
        let mut out = self.qp.solve(&self.q, &self.b);
        self.last_refined = false;
        if out.status != SolverStatus::Solved {
            if let Some(r) = self.qp_refined.as_mut() {
                let first_iterations = out.iterations;
                out = r.solve(&self.q, &self.b);
                out.iterations += first_iterations;
                self.last_refined = true;
            }
        }
        let solve_time_s = t0.elapsed().as_secs_f64();
        let z = match (&self.qp_refined, self.last_refined) {
            (Some(r), true) => r.x(),
            _ => self.qp.x(),
        };
        let status = match out.status {
            SolverStatus::Solved => MpcStatus::Solved,
            SolverStatus::AlmostSolved => MpcStatus::AlmostSolved,
            SolverStatus::MaxIterations | SolverStatus::MaxTime => MpcStatus::MaxIterations,
            SolverStatus::PrimalInfeasible
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostPrimalInfeasible
            | SolverStatus::AlmostDualInfeasible => MpcStatus::Infeasible,
            _ => MpcStatus::NumericalError,
        };
        let nu = d_.nu;
        let use_solution = status.is_solved() && z[..nu].iter().all(|v| v.is_finite());
        let status = if status.is_solved() && !use_solution {
            MpcStatus::NumericalError
        } else {
            status
        };
        let ex = &d_.ex;
        for a in 0..nu {
            let hi = ex.u_max[a].min((u_prev[a] + ex.du_max[a]).max(ex.u_min[a]));
            let lo = ex.u_min[a].max((u_prev[a] + ex.du_min[a]).min(ex.u_max[a]));
            let v = if use_solution { z[a] } else { u_prev[a] };
            u[a] = v.clamp(lo, hi);
        }
        let mut slack_max = 0.0f64;
        if use_solution {
            for &e in &z[d_.qp.slack_offset..] {
                slack_max = slack_max.max(e);
            }
        }
        self.info = MpcSolveInfo {
            status,
            iterations: out.iterations,
            solve_time_s,
            objective: if use_solution { out.objective + j0 } else { f64::NAN },
            slack_max,
            output_limits_relaxed: slack_max > self.slack_tol,
            rate_limit_relaxed: rate_relaxed,
            input_held: !use_solution,
            refined: self.last_refined,
            primal_residual: out.r_prim,
            dual_residual: out.r_dual,
        };
    }

    fn hold(&mut self, u: &mut [f64]) {
        let n = u.len().min(self.u_prev.len());
        u[..n].copy_from_slice(&self.u_prev[..n]);
        self.info = MpcSolveInfo {
            status: MpcStatus::InvalidInput,
            input_held: true,
            objective: f64::NAN,
            ..MpcSolveInfo::default()
        };
    }
}

impl Controller for Mpc {
    fn n_measurements(&self) -> usize {
        self.design.ny
    }
    fn n_controls(&self) -> usize {
        self.design.nu
    }
    fn sample_time(&self) -> f64 {
        self.design.sample_time()
    }
    fn reset(&mut self) {
        self.xa.iter_mut().for_each(|v| *v = 0.0);
        self.xa_prior.iter_mut().for_each(|v| *v = 0.0);
        self.u_prev.copy_from_slice(&self.design.ex.u_initial);
        self.zt.iter_mut().for_each(|v| *v = 0.0);
        self.started = false;
        self.last_refined = false;
        self.info = MpcSolveInfo::default();
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        let (nx, nu, ny, _) = self.design.dims();
        let bad = r.len() != ny || y.len() != ny || u.len() != nu || r.iter().chain(y).any(|v| !v.is_finite());
        if bad {
            // keep the estimate moving with the model (no measurement update) when only the values are bad
            if self.started && r.len() == ny && y.len() == ny && u.len() == nu {
                self.design.aa_d.mv(&self.xa, &mut self.xa_prior, false);
                self.design.ba_d.mv(&self.u_prev, &mut self.xa_prior, true);
                self.xa.copy_from_slice(&self.xa_prior);
            }
            self.hold(u);
            return;
        }
        // time update with the input applied at the previous sample
        if self.started {
            self.design.aa_d.mv(&self.xa, &mut self.xa_prior, false);
            self.design.ba_d.mv(&self.u_prev, &mut self.xa_prior, true);
        }
        self.started = true;
        // measurement update (current form)
        self.design.ca_d.mv(&self.xa_prior, &mut self.innov, false);
        for o in 0..ny {
            self.innov[o] = y[o] - self.innov[o];
        }
        self.xa.copy_from_slice(&self.xa_prior);
        self.design.m_d.mv(&self.innov, &mut self.xa, true);
        // the move
        let xa = std::mem::take(&mut self.xa);
        let up = std::mem::take(&mut self.u_prev);
        self.solve_core(&xa[..nx], &xa[nx..], &up, r, u);
        self.xa = xa;
        self.u_prev = up;
        self.u_prev.copy_from_slice(u);
    }
    fn applied(&mut self, u_applied: &[f64]) {
        if u_applied.len() == self.u_prev.len() && u_applied.iter().all(|v| v.is_finite()) {
            self.u_prev.copy_from_slice(u_applied);
        }
    }
    fn name(&self) -> String {
        "MPC".into()
    }
}
