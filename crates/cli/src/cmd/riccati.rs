//! `cefas riccati care|dare PROBLEM.json`: solves an algebraic Riccati equation.
//!
//! The problem file holds `{"a", "b", "q", "r"}` with an optional cross term `"s"`, or (CARE only) the G form
//! `{"a", "g", "q"}`; matrices are row-major nested lists, a number stands for a 1x1 matrix. The output (text, or
//! JSON with `--json`) holds `x`, `residual` (relative), `condition`, `closed_loop_poles`, the `gain` and the
//! Newton refinement steps. Missing or malformed fields and equations without a stabilizing solution are input
//! errors (exit code 2) that name the field or the cause.

use std::path::PathBuf;

use cefas_lti::linalg::Mat;
use cefas_lti::matrix_eq::{care, care_g, dare, RiccatiSolution};
use serde_json::{json, Value};

use crate::common::{field_mat, input_error, jc, jf, print_json, read_problem, require, CommonArgs};

/// Arguments of `cefas riccati`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    kind: Kind,
}

#[derive(Debug, clap::Subcommand)]
enum Kind {
    /// Continuous-time: 0 = A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q, or 0 = Q + A^T X + X A - X G X.
    Care(Problem),
    /// Discrete-time: 0 = A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q.
    Dare(Problem),
}

#[derive(Debug, clap::Args)]
struct Problem {
    /// JSON file with "a", "b", "q", "r" (optional "s"), or "a", "g", "q".
    problem: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
}

fn rows(m: &Mat) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| jf(m[(i, j)])).collect()))
            .collect(),
    )
}

/// Runs `cefas riccati`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (discrete, p) = match args.kind {
        Kind::Care(p) => (false, p),
        Kind::Dare(p) => (true, p),
    };
    let path = p.problem.as_path();
    let o = read_problem(path)?;
    let known = ["a", "b", "q", "r", "s", "g"];
    if let Some(k) = o.keys().find(|k| !known.contains(&k.as_str())) {
        return Err(input_error(format!(
            "{}: unknown field \"{k}\" (expected a, b, q, r, s or a, g, q)",
            path.display()
        )));
    }
    let a = require(field_mat(&o, "a", path)?, "a", path)?;
    let q = require(field_mat(&o, "q", path)?, "q", path)?;
    let g = field_mat(&o, "g", path)?;
    let b = field_mat(&o, "b", path)?;
    let sol: cefas_lti::Result<RiccatiSolution> = match (g, b) {
        (Some(_), Some(_)) => {
            return Err(input_error(format!(
                "{}: give either \"b\" and \"r\" or \"g\", not both",
                path.display()
            )))
        }
        (Some(g), None) => {
            if discrete {
                return Err(input_error(format!(
                    "{}: field \"g\": the G form is for `care` only; give \"b\" and \"r\"",
                    path.display()
                )));
            }
            care_g(&a, &g, &q)
        }
        (None, Some(b)) => {
            let r = require(field_mat(&o, "r", path)?, "r", path)?;
            let s = field_mat(&o, "s", path)?;
            if discrete {
                dare(&a, &b, &q, &r, s.as_ref())
            } else {
                care(&a, &b, &q, &r, s.as_ref())
            }
        }
        (None, None) => {
            return Err(input_error(format!(
                "{}: missing field \"b\" (or \"g\")",
                path.display()
            )))
        }
    };
    let sol = sol.map_err(|e| input_error(format!("{}: {e}", path.display())))?;
    let out = json!({
        "equation": if discrete { "dare" } else { "care" },
        "x": rows(&sol.x),
        "residual": jf(sol.residual),
        "condition": jf(sol.condition),
        "closed_loop_poles": jc(&sol.closed_loop_poles),
        "gain": rows(&sol.gain),
        "refinement_steps": sol.refinement_steps,
    });
    if p.common.json {
        print_json(&out);
    } else {
        println!(
            "{} solution X ({}x{}):",
            if discrete { "DARE" } else { "CARE" },
            sol.x.nrows(),
            sol.x.ncols()
        );
        for i in 0..sol.x.nrows() {
            let r: Vec<String> = (0..sol.x.ncols())
                .map(|j| format!("{:>14.6e}", sol.x[(i, j)]))
                .collect();
            println!("  {}", r.join(" "));
        }
        println!("relative residual: {:.3e}", sol.residual);
        println!("condition estimate: {:.3e}", sol.condition);
        println!("Newton refinement steps: {}", sol.refinement_steps);
        let poles: Vec<String> = sol
            .closed_loop_poles
            .iter()
            .map(|p| format!("{:.6}{:+.6}i", p.re, p.im))
            .collect();
        println!("closed-loop poles: {}", poles.join(", "));
    }
    Ok(())
}
