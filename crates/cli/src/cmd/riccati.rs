//! `cefas riccati care|dare PROBLEM.json`: solves an algebraic Riccati equation.
//!
//! The problem file holds `{"a", "b", "q", "r"}` with an optional cross term `"s"`, or (CARE only) the G form
//! `{"a", "g", "q"}`; matrices are row-major nested lists, a number stands for a 1x1 matrix. The output (text, or
//! JSON with `--json`) holds `x`, `residual` (relative), `condition`, `closed_loop_poles`, the `gain` and the
//! Newton refinement steps. Missing or malformed fields and equations without a stabilizing solution are input
//! errors (exit code 2) that name the field or the cause (`cefas_lti::problem_file::riccati_problem`). `--config`
//! is refused: the problem file holds every input.

use std::path::PathBuf;

use cefas_lti::problem_file::{riccati_json, riccati_problem};

use crate::common::{input_error, no_config, print_json, read_problem, CommonArgs};

/// Arguments of `cefas riccati`.
#[derive(Debug, clap::Args)]
pub struct RiccatiArgs {
    #[command(subcommand)]
    kind: RiccatiKind,
}

#[derive(Debug, clap::Subcommand)]
enum RiccatiKind {
    /// Continuous-time: 0 = A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q, or 0 = Q + A^T X + X A - X G X.
    Care(RiccatiFile),
    /// Discrete-time: 0 = A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q.
    Dare(RiccatiFile),
}

#[derive(Debug, clap::Args)]
struct RiccatiFile {
    /// JSON file with "a", "b", "q", "r" (optional "s"), or "a", "g", "q".
    problem: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas riccati`.
pub fn run(args: RiccatiArgs) -> anyhow::Result<()> {
    let (discrete, p) = match args.kind {
        RiccatiKind::Care(p) => (false, p),
        RiccatiKind::Dare(p) => (true, p),
    };
    no_config(&p.common, "riccati", "the problem file holds every input")?;
    let sol = riccati_problem(&read_problem(&p.problem)?, discrete).map_err(|e| input_error(e.0))?;
    let out = riccati_json(&sol, discrete);
    if p.common.json {
        print_json(&out);
    } else {
        outln!(
            "{} solution X ({}x{}):",
            if discrete { "DARE" } else { "CARE" },
            sol.x.nrows(),
            sol.x.ncols()
        );
        for i in 0..sol.x.nrows() {
            let r: Vec<String> = (0..sol.x.ncols())
                .map(|j| format!("{:>14.6e}", sol.x[(i, j)]))
                .collect();
            outln!("  {}", r.join(" "));
        }
        outln!("relative residual: {:.3e}", sol.residual);
        outln!("condition estimate: {:.3e}", sol.condition);
        outln!("Newton refinement steps: {}", sol.refinement_steps);
        let poles: Vec<String> = sol
            .closed_loop_poles
            .iter()
            .map(|p| format!("{:.6}{:+.6}i", p.re, p.im))
            .collect();
        outln!("closed-loop poles: {}", poles.join(", "));
    }
    Ok(())
}
