//! `cefas identify`: continuous-time transfer-function estimation from a data file, and order sweeps.
//!
//! ```text
//! cefas identify DATA.csv --input COL --output COL --ts TS --np P --nz Z [--delay N|auto] [--detrend mean]
//!                [--estimation A..B] [--validation A..B] [--json]
//! cefas identify sweep DATA.csv --input COL --output COL --ts TS [--poles 1..7] [--max-zeros Z] ...
//! ```
//! Columns are header names or 0-based indices; ranges are 0-based sample indices, end exclusive (`A..` runs to
//! the end).

use std::path::PathBuf;

use anyhow::Result;
use cefas_lti::{model_file::model_to_value, Model};
use cefas_sysid::compare::compare_tf;
use cefas_sysid::data::{read, Column, Layout};
use cefas_sysid::preprocess::{clip_negative_outputs, detrend, Detrend};
use cefas_sysid::sweep::{sweep, table_markdown, SweepOptions};
use cefas_sysid::tfest::{tfest, Delay, InitialCondition, TfestOptions};
use cefas_sysid::IdData;
use serde_json::json;

use crate::common::{input_error, jf, print_json, CommonArgs};

/// Arguments of `cefas identify`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    sub: Option<Sub>,
    #[command(flatten)]
    data: DataArgs,
    /// Number of poles.
    #[arg(long = "np", value_name = "P")]
    n_poles: Option<usize>,
    /// Number of zeros (below the number of poles).
    #[arg(long = "nz", value_name = "Z", default_value_t = 0)]
    n_zeros: usize,
    #[command(flatten)]
    common: CommonArgs,
}

#[derive(Debug, clap::Subcommand)]
enum Sub {
    /// Estimate every tf{p}{z} model and print the table ranked by validation fit.
    Sweep(SweepArgs),
}

#[derive(Debug, clap::Args)]
struct SweepArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Pole counts, `A..B` inclusive (e.g. `1..7`).
    #[arg(long, default_value = "1..7")]
    poles: String,
    /// Largest number of zeros (default: poles - 1).
    #[arg(long)]
    max_zeros: Option<usize>,
    /// Model name prefix (`tf0` names the thesis' (0,0) zone models tf0{p}{z}).
    #[arg(long, default_value = "tf")]
    prefix: String,
    #[command(flatten)]
    common: CommonArgs,
}

/// Data selection and preprocessing shared by both forms.
#[derive(Debug, Clone, clap::Args)]
struct DataArgs {
    /// Data file (CSV, or XLSX/XLS/ODS by extension).
    data: Option<PathBuf>,
    /// Input column (name or 0-based index).
    #[arg(long)]
    input: Option<String>,
    /// Output column (name or 0-based index).
    #[arg(long)]
    output: Option<String>,
    /// Time column (uniform; gives the sample time).
    #[arg(long)]
    time: Option<String>,
    /// Sample time in seconds (required without --time).
    #[arg(long)]
    ts: Option<f64>,
    /// Input delay in samples, or `auto` to search 0..=--max-delay.
    #[arg(long, default_value = "0")]
    delay: String,
    /// Largest delay tried by `--delay auto`.
    #[arg(long, default_value_t = 10)]
    max_delay: usize,
    /// Remove the mean (`mean`) or a linear trend (`linear`) of every channel first.
    #[arg(long)]
    detrend: Option<String>,
    /// Replace negative outputs by zero (thesis script B.4).
    #[arg(long)]
    clip_negative: bool,
    /// Estimation samples `A..B` (default: all, or the samples before --validation).
    #[arg(long)]
    estimation: Option<String>,
    /// Validation samples `A..B`.
    #[arg(long)]
    validation: Option<String>,
    /// Reflect unstable poles during estimation (MATLAB EnforceStability).
    #[arg(long)]
    enforce_stability: bool,
    /// Start simulations from zero state instead of an estimated one.
    #[arg(long)]
    zero_initial_state: bool,
}

fn parse_range(s: &str, n: usize, what: &str) -> Result<std::ops::Range<usize>> {
    let bad = || input_error(format!("--{what} {s:?}: expected A..B with 0 <= A < B <= {n}"));
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let a: usize = if a.trim().is_empty() {
        0
    } else {
        a.trim().parse().map_err(|_| bad())?
    };
    let b: usize = if b.trim().is_empty() {
        n
    } else {
        b.trim().parse().map_err(|_| bad())?
    };
    if a >= b || b > n {
        return Err(bad());
    }
    Ok(a..b)
}

struct Prepared {
    est: IdData,
    val: Option<IdData>,
    opts: TfestOptions,
    all: IdData,
}

fn prepare(d: &DataArgs) -> Result<Prepared> {
    let path = d
        .data
        .as_ref()
        .ok_or_else(|| input_error("give a data file (DATA.csv)"))?;
    let input = d.input.as_ref().ok_or_else(|| input_error("give --input COL"))?;
    let output = d.output.as_ref().ok_or_else(|| input_error("give --output COL"))?;
    let layout = Layout {
        outputs: vec![Column::parse(output)],
        inputs: vec![Column::parse(input)],
        time: d.time.as_deref().map(Column::parse),
        ts: d.ts,
        ..Layout::default()
    };
    let mut data = read(path, &layout).map_err(|e| input_error(format!("{}: {e}", path.display())))?;
    if d.clip_negative {
        data = clip_negative_outputs(&data);
    }
    match d.detrend.as_deref() {
        None | Some("none") => {}
        Some("mean") => data = detrend(&data, Detrend::Mean),
        Some("linear") => data = detrend(&data, Detrend::Linear),
        Some(o) => return Err(input_error(format!("--detrend {o:?}: expected mean, linear or none"))),
    }
    let n = data.len(0);
    let val_range = d
        .validation
        .as_deref()
        .map(|s| parse_range(s, n, "validation"))
        .transpose()?;
    let est_range = match (&d.estimation, &val_range) {
        (Some(s), _) => parse_range(s, n, "estimation")?,
        (None, Some(v)) if v.start > 0 => 0..v.start,
        _ => 0..n,
    };
    let est = data.slice(est_range).map_err(|e| input_error(e.to_string()))?;
    let val = val_range
        .map(|r| data.slice(r))
        .transpose()
        .map_err(|e| input_error(e.to_string()))?;
    let delay = match d.delay.as_str() {
        "auto" => Delay::Search { max: d.max_delay },
        s => Delay::Fixed(
            s.parse()
                .map_err(|_| input_error(format!("--delay {s:?}: expected a number of samples or auto")))?,
        ),
    };
    let opts = TfestOptions {
        delay,
        enforce_stability: d.enforce_stability,
        initial_condition: if d.zero_initial_state {
            InitialCondition::Zero
        } else {
            InitialCondition::Estimate
        },
        ..TfestOptions::default()
    };
    Ok(Prepared {
        est,
        val,
        opts,
        all: data,
    })
}

/// Runs `cefas identify`.
pub fn run(args: Args) -> Result<()> {
    if let Some(Sub::Sweep(s)) = args.sub {
        return run_sweep(s);
    }
    let np = args
        .n_poles
        .ok_or_else(|| input_error("give --np P (number of poles)"))?;
    let p = prepare(&args.data)?;
    let e = tfest(&p.est, np, args.n_zeros, &p.opts).map_err(|err| match err {
        cefas_sysid::SysidError::InvalidParam { .. } | cefas_sysid::SysidError::TooFewSamples { .. } => {
            input_error(err.to_string())
        }
        other => anyhow::Error::new(other),
    })?;
    let n_par = e.params.len();
    let val = p
        .val
        .as_ref()
        .map(|v| compare_tf(&e.model, e.delay, v, p.opts.initial_condition, n_par))
        .transpose()?;
    let ts = p.all.ts();
    if args.common.json {
        print_json(&json!({
            "model": model_to_value(&Model::Tf(e.model.clone())),
            "delay": e.delay,
            "delay_s": jf(e.delay as f64 * ts),
            "fit_estimation": jf(e.metrics.fit),
            "fit_validation": val.as_ref().map(|v| jf(v.metrics.fit)),
            "mse": jf(e.metrics.mse),
            "fpe": jf(e.metrics.fpe),
            "aic": jf(e.metrics.aic),
            "bic": jf(e.metrics.bic),
            "params": e.params.iter().map(|v| jf(*v)).collect::<Vec<_>>(),
            "std_errors": e.std_errors.iter().map(|v| jf(*v)).collect::<Vec<_>>(),
            "noise_variance": jf(e.noise_variance),
            "iterations": e.iterations,
            "delay_costs": e.delay_costs.iter().map(|(d, c)| json!([d, jf(*c)])).collect::<Vec<_>>(),
        }));
    } else {
        println!("model: {}", e.model);
        println!("delay: {} samples ({} s)", e.delay, e.delay as f64 * ts);
        println!("fit_estimation: {:.2} %", e.metrics.fit);
        match &val {
            Some(v) => println!("fit_validation: {:.2} %", v.metrics.fit),
            None => println!("fit_validation: (no --validation range)"),
        }
        println!("mse: {:.6e}", e.metrics.mse);
        println!("fpe: {:.6e}", e.metrics.fpe);
        println!("aic: {:.4}", e.metrics.aic);
        println!("parameters [a1..an, b0..bm] ± standard error:");
        for (v, s) in e.params.iter().zip(&e.std_errors) {
            println!("  {v:.6e} ± {s:.3e}");
        }
    }
    Ok(())
}

fn run_sweep(s: SweepArgs) -> Result<()> {
    let p = prepare(&s.data)?;
    let (a, b) = s
        .poles
        .split_once("..")
        .ok_or_else(|| input_error(format!("--poles {:?}: expected A..B", s.poles)))?;
    let (a, b): (usize, usize) = match (a.trim().parse(), b.trim().parse()) {
        (Ok(a), Ok(b)) if a >= 1 && a <= b && b <= 20 => (a, b),
        _ => {
            return Err(input_error(format!(
                "--poles {:?}: expected A..B with 1 <= A <= B <= 20",
                s.poles
            )))
        }
    };
    let val = p.val.clone().unwrap_or_else(|| p.est.clone());
    let opts = SweepOptions {
        poles: a..=b,
        max_zeros: s.max_zeros,
        tfest: p.opts.clone(),
        prefix: s.prefix.clone(),
    };
    let rows = sweep(&p.est, &val, &[], &opts)?;
    if s.common.json {
        print_json(&serde_json::to_value(&rows)?);
    } else {
        print!("{}", table_markdown(&rows, &[]));
    }
    Ok(())
}
