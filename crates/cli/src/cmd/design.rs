//! `cefas design lqr|lqe|lqg|lqi PROBLEM.json`: optimal-control designs from a JSON problem
//! (`cefas_control::design_file`, which lists the fields of each design; `"ts"` makes it discrete, `"form"` of
//! an LQG is `"predictor"` or `"current"` by name).
//!
//! Prints the gains and the closed-loop poles (text, or JSON with `--json`). `--config` is refused: the problem
//! file holds every input.

use std::path::PathBuf;

use cefas_control::design_file::design_problem;
use serde_json::Value;

use crate::common::{input_error, no_config, print_json, read_problem, CommonArgs};

/// Arguments of `cefas design`.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    #[command(subcommand)]
    kind: DesignKind,
}

#[derive(Debug, clap::Subcommand)]
enum DesignKind {
    /// Linear-quadratic regulator (lqr, or dlqr with "ts").
    Lqr(DesignFile),
    /// Steady-state Kalman filter (lqe, or dlqe with "ts").
    Lqe(DesignFile),
    /// LQG regulator (thesis eq. 2.5) and its closed loop with the plant.
    Lqg(DesignFile),
    /// LQR with integral action on the tracking error.
    Lqi(DesignFile),
}

#[derive(Debug, clap::Args)]
struct DesignFile {
    /// JSON problem file.
    problem: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas design`.
pub fn run(args: DesignArgs) -> anyhow::Result<()> {
    let (kind, p) = match args.kind {
        DesignKind::Lqr(p) => ("lqr", p),
        DesignKind::Lqe(p) => ("lqe", p),
        DesignKind::Lqg(p) => ("lqg", p),
        DesignKind::Lqi(p) => ("lqi", p),
    };
    no_config(&p.common, "design", "the problem file holds every input")?;
    let out = design_problem(kind, &read_problem(&p.problem)?).map_err(|e| input_error(e.0))?;
    if p.common.json {
        print_json(&out);
        return Ok(());
    }
    let Value::Object(o) = &out else { return Ok(()) };
    for (k, val) in o {
        match val {
            Value::Array(rows) if rows.first().is_some_and(|r| r.is_array()) => {
                outln!("{k}:");
                for r in rows {
                    let cells: Vec<String> = r.as_array().map_or(vec![], |c| {
                        c.iter()
                            .map(|x| x.as_f64().map_or(x.to_string(), |f| format!("{f:>14.6e}")))
                            .collect()
                    });
                    outln!("  {}", cells.join(" "));
                }
            }
            other => outln!("{k}: {other}"),
        }
    }
    Ok(())
}
