//! `cefas identify`: transfer-function estimation (one or several `--input`/`--output` columns), N4SID
//! (`--method n4sid --order N|gap|aic`) and order sweeps (`identify sweep`), from a CSV/XLSX data file. Columns
//! are header names or 0-based indices; ranges `A..B` are 0-based sample indices, end exclusive. `--config FILE`
//! holds the same settings as TOML (`inputs = ["u"]`, `np = 2`, ...; unknown keys are errors); flags win over
//! it. The logic lives in `cefas_sysid::job`.

use std::path::PathBuf;

use anyhow::Result;
use cefas_lti::export::to_json_value;
use cefas_sysid::job::{parse_poles, prepare, run_mimo, run_siso, IdentifySpec, Prepared};
use cefas_sysid::sweep::{sweep_until, SweepOptions};
use cefas_sysid::SysidError;

use crate::common::{input_error, out_str, print_json, read_config, CommonArgs};

/// Arguments of `cefas identify`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct IdentifyArgs {
    #[command(subcommand)]
    sub: Option<Sub>,
    #[command(flatten)]
    data: DataArgs,
    /// Number of poles (of every input-output pair).
    #[arg(long = "np", value_name = "P")]
    n_poles: Option<usize>,
    /// Number of zeros (below the number of poles; default 0).
    #[arg(long = "nz", value_name = "Z")]
    n_zeros: Option<usize>,
    /// `tfest` (default) or `n4sid` (discrete state space, any number of inputs and outputs).
    #[arg(long)]
    method: Option<String>,
    /// Multi-input tfest: `separate` (default) or `common` denominator per output.
    #[arg(long)]
    denominator: Option<String>,
    /// N4SID order: a number, `gap` (singular-value gap, default) or `aic`.
    #[arg(long)]
    order: Option<String>,
    /// N4SID block rows (default 15).
    #[arg(long)]
    block_rows: Option<usize>,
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
    /// Input column (name or 0-based index); repeat for several inputs.
    #[arg(long)]
    input: Vec<String>,
    /// Output column (name or 0-based index); repeat for several outputs.
    #[arg(long)]
    output: Vec<String>,
    /// Time column (uniform; gives the sample time).
    #[arg(long)]
    time: Option<String>,
    /// Sample time in seconds (required without --time).
    #[arg(long)]
    ts: Option<f64>,
    /// Input delay in samples, `auto` (searched per pair over 0..=--max-delay) or `auto-shared` (one per output).
    #[arg(long)]
    delay: Option<String>,
    /// Largest delay tried by `--delay auto` (default 10).
    #[arg(long)]
    max_delay: Option<usize>,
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

impl DataArgs {
    fn spec(&self) -> IdentifySpec {
        IdentifySpec {
            inputs: self.input.clone(),
            outputs: self.output.clone(),
            time: self.time.clone(),
            ts: self.ts,
            delay: self.delay.clone(),
            max_delay: self.max_delay,
            detrend: self.detrend.clone(),
            clip_negative: self.clip_negative.then_some(true),
            estimation: self.estimation.clone(),
            validation: self.validation.clone(),
            enforce_stability: self.enforce_stability.then_some(true),
            zero_initial_state: self.zero_initial_state.then_some(true),
            ..IdentifySpec::default()
        }
    }
}

/// A library error as the user should see it: about the input (exit code 2) or a failure of the method.
fn user(e: SysidError) -> anyhow::Error {
    if e.is_input_error() {
        input_error(e.to_string())
    } else {
        anyhow::Error::new(e)
    }
}

/// The flags over the `--config` file (read and checked; a missing file is an error), then the data.
fn load(d: &DataArgs, flags: IdentifySpec, common: &CommonArgs) -> Result<(IdentifySpec, Prepared)> {
    let base: IdentifySpec = match &common.config {
        Some(p) => read_config(p)?,
        None => IdentifySpec::default(),
    };
    let spec = flags.or(base);
    let path = d
        .data
        .as_ref()
        .ok_or_else(|| input_error("give a data file (DATA.csv)"))?;
    let p = prepare(path, &spec).map_err(|e| user(e).context(format!("{}", path.display())))?;
    Ok((spec, p))
}

/// Runs `cefas identify`.
pub fn run(args: IdentifyArgs) -> Result<()> {
    if let Some(Sub::Sweep(s)) = args.sub {
        return run_sweep(s);
    }
    let flags = IdentifySpec {
        np: args.n_poles,
        nz: args.n_zeros,
        method: args.method.clone(),
        denominator: args.denominator.clone(),
        order: args.order.clone(),
        block_rows: args.block_rows,
        ..args.data.spec()
    };
    let (spec, p) = load(&args.data, flags, &args.common)?;
    if spec.is_mimo() {
        let r = run_mimo(&p, &spec).map_err(user)?;
        return emit(&args.common, || to_json_value(&r), || r.text());
    }
    let r = run_siso(&p, &spec).map_err(user)?;
    emit(&args.common, || Ok(r.json()), || r.text())
}

/// Prints the JSON document with `--json`, the text otherwise (closed pipe quiet).
fn emit(
    c: &CommonArgs,
    json: impl FnOnce() -> serde_json::Result<serde_json::Value>,
    text: impl FnOnce() -> String,
) -> Result<()> {
    if c.json {
        print_json(&json()?);
    } else {
        out_str(&text());
    }
    Ok(())
}

fn run_sweep(s: SweepArgs) -> Result<()> {
    let (spec, p) = load(&s.data, s.data.spec(), &s.common)?;
    if spec.is_mimo() {
        return Err(input_error("identify sweep takes one --input and one --output"));
    }
    let poles = parse_poles(&s.poles).map_err(user)?;
    let val = p.val.clone().unwrap_or_else(|| p.est.clone());
    let opts = SweepOptions {
        poles,
        max_zeros: s.max_zeros,
        tfest: p.opts.clone(),
        prefix: s.prefix.clone(),
    };
    let (rows, stopped) = sweep_until(&p.est, &val, &[], &opts, &crate::common::interrupt_flag())?;
    let table = || cefas_thesis::report::document::Table::from_sweep(&rows, &[]).to_markdown();
    emit(&s.common, || to_json_value(&rows), table)?;
    match stopped {
        true => anyhow::bail!("interrupted: the table holds the {} fits done", rows.len()),
        false => Ok(()),
    }
}
