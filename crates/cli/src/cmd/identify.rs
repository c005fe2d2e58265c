//! `cefas identify`: transfer-function estimation (one or several `--input`/`--output` columns), N4SID
//! (`--method n4sid --order N|gap|aic`) and order sweeps (`identify sweep`), from a CSV/XLSX data file. Columns
//! are header names or 0-based indices; ranges `A..B` are 0-based sample indices, end exclusive. `--config FILE`
//! holds the same settings as TOML (`inputs = ["u"]`, `np = 2`, ...; unknown keys are errors); flags win over
//! it. The logic lives in `cefas_sysid::job`.

use std::path::PathBuf;

use anyhow::Result;
use cefas_lti::{model_file::model_to_value, Model};
use cefas_sysid::compare::compare_tf;
use cefas_sysid::job::{parse_poles, prepare, run_mimo, siso_text, IdentifySpec, Prepared};
use cefas_sysid::sweep::{sweep, SweepOptions};
use cefas_sysid::tfest::tfest;
use cefas_sysid::SysidError;
use serde_json::json;

use crate::common::{input_error, jf, print_json, read_config, CommonArgs};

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
        if args.common.json {
            print_json(&serde_json::to_value(&r)?);
        } else {
            print!("{}", r.text());
        }
        return Ok(());
    }
    let np = spec.np.ok_or_else(|| input_error("give --np P (number of poles)"))?;
    let e = tfest(&p.est, np, spec.nz.unwrap_or(0), &p.opts).map_err(user)?;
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
        print!("{}", siso_text(&e, val.as_ref(), ts));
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
    let rows = sweep(&p.est, &val, &[], &opts)?;
    if s.common.json {
        print_json(&serde_json::to_value(&rows)?);
    } else {
        print!(
            "{}",
            cefas_thesis::report::document::Table::from_sweep(&rows, &[]).to_markdown()
        );
    }
    Ok(())
}
