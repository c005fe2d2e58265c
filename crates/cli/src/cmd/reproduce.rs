//! `cefas reproduce [--out DIR] [--quick] [--config FILE]`: the thesis end to end as one command; the report
//! itself is `cefas_thesis::report`.

use std::path::PathBuf;

use anyhow::Result;
use cefas_thesis::report::{self, Outcome, ReportOptions};
use serde_json::json;

use crate::common::{self, CommonArgs};

/// Arguments of `cefas reproduce`.
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Folder for the report (index.html, figures/, tables/); created if missing.
    #[arg(long, short, default_value = "report", value_name = "DIR")]
    out: PathBuf,
    /// Shorter training and sweeps: the whole run in under a minute.
    #[arg(long)]
    quick: bool,
    /// Only the sections whose id contains one of these words (comma-separated; default: all).
    #[arg(long, value_name = "IDS", value_delimiter = ',')]
    only: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    no_progress: bool,
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas reproduce`.
pub fn run(args: ReproduceArgs) -> Result<()> {
    let cfg = match &args.common.config {
        Some(p) => report::read_scenario(p)?,
        None => report::Config::default(),
    };
    let opts = ReportOptions {
        out: args.out.clone(),
        quick: args.quick,
        only: args.only.clone(),
        progress: !args.no_progress && !args.common.json,
    };
    let run = report::run_until(cfg, &opts, &common::interrupt_flag())?;
    if args.common.json {
        let sections: Vec<_> = run
            .entries
            .iter()
            .map(|e| {
                let (status, detail) = match &e.outcome {
                    Outcome::Done(s) => (
                        "computed",
                        json!({"figures": s.figures.iter().map(|f| f.svg.clone()).collect::<Vec<_>>(),
                        "tables": s.tables.iter().map(|t| format!("tables/{}.csv", t.name)).collect::<Vec<_>>()}),
                    ),
                    Outcome::Pending(w) => ("pending", json!(w)),
                    Outcome::Failed(w) => ("failed", json!(w)),
                };
                json!({"id": e.id, "title": e.title, "status": status, "detail": detail, "seconds": common::jf(e.seconds)})
            })
            .collect();
        common::print_json(&json!({"index": run.index.display().to_string(), "sections": sections}));
    } else {
        for e in &run.entries {
            let w = match &e.outcome {
                Outcome::Done(_) => "computed".to_string(),
                Outcome::Pending(_) => "pending (not in this build)".to_string(),
                Outcome::Failed(err) => format!("FAILED: {}", err.lines().next().unwrap_or("")),
            };
            outln!("{:<16} {:>7.2} s  {w}", e.id, e.seconds);
        }
        outln!("wrote {}", run.index.display());
    }
    if run.failed() > 0 {
        anyhow::bail!(
            "{} of {} sections failed (see {})",
            run.failed(),
            run.entries.len(),
            run.index.display()
        );
    }
    Ok(())
}
