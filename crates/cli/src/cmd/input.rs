//! `cefas input`: identification input signals (MATLAB `idinput` semantics) written to CSV.
//!
//! ```text
//! cefas input prbs|rbs|rgs --n N [--periods M] [--band LO,HI] [--range A,B] [--ts TS] [--seed S] [--out FILE]
//! cefas input multisine --n N [--sinusoids 10 --trials 10 --grid-skip 1] ...
//! cefas input b3 [--seed S] [--out FILE]      # the thesis' script B.3 PRBS (1001 samples, Ts 0.1 s, ±10 V)
//! ```
//! The CSV has the columns `time,u` (`b3` adds `u_applied`, the sign-flipped copy the script feeds the actuator).
//! Sizes are bounded: at most 1e7 samples (`--n` times `--periods`), a finite time column, at most as many
//! sinusoids as grid frequencies in the band, at most 1e9 cosine evaluations over the multisine trials.
//! `--config` is refused: a signal is given by its flags.

use std::path::PathBuf;

use anyhow::Result;
use cefas_lti::export::csv_f64;
use cefas_sysid::input::{multisine, prbs, rbs, rgs, B3Preset, InputOptions, SineData};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::json;

use crate::common::{at_most, input_error, no_config, print_json, with_stdout, CommonArgs};

/// Most samples of one signal (`--n` times `--periods`).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Arguments of `cefas input`.
#[derive(Debug, clap::Args)]
pub struct InputArgs {
    #[command(subcommand)]
    kind: InputKind,
}

#[derive(Debug, clap::Subcommand)]
enum InputKind {
    /// Maximum-length pseudo-random binary sequence.
    Prbs(SignalArgs),
    /// Random binary signal (sign of band-limited Gaussian noise).
    Rbs(SignalArgs),
    /// Random Gaussian signal (band-limited).
    Rgs(SignalArgs),
    /// Sum of sinusoids with random phases (lowest crest factor over trials).
    Multisine(SineArgs),
    /// The thesis' script B.3 PRBS preset.
    B3(B3Args),
}

#[derive(Debug, Clone, clap::Args)]
struct SignalArgs {
    /// Samples per period.
    #[arg(long)]
    n: usize,
    /// Number of periods.
    #[arg(long, default_value_t = 1)]
    periods: usize,
    /// Band `LO,HI` in fractions of the Nyquist frequency.
    #[arg(long, default_value = "0,1")]
    band: String,
    /// Range `A,B` (levels of binary signals, mean ± std of RGS, min/max of multisines).
    #[arg(long, default_value = "-1,1", allow_hyphen_values = true)]
    range: String,
    /// Sample time written into the time column.
    #[arg(long, default_value_t = 1.0)]
    ts: f64,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output CSV file (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    common: CommonArgs,
}

#[derive(Debug, Clone, clap::Args)]
struct SineArgs {
    #[command(flatten)]
    signal: SignalArgs,
    /// Number of sinusoids.
    #[arg(long, default_value_t = 10)]
    sinusoids: usize,
    /// Random phase trials (lowest crest factor kept).
    #[arg(long, default_value_t = 10)]
    trials: usize,
    /// Frequency grid step.
    #[arg(long, default_value_t = 1)]
    grid_skip: usize,
}

#[derive(Debug, Clone, clap::Args)]
struct B3Args {
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output CSV file (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    common: CommonArgs,
}

fn pair(s: &str, what: &str) -> Result<[f64; 2]> {
    let bad = || input_error(format!("--{what} {s:?}: expected two numbers A,B"));
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    Ok([
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ])
}

fn options(a: &SignalArgs) -> Result<InputOptions> {
    no_config(&a.common, "input", "a signal is given by its flags")?;
    let samples = a.n.saturating_mul(a.periods);
    at_most("--n x --periods", samples, MAX_SAMPLES, "samples of the signal")?;
    if !(a.ts.is_finite() && a.ts > 0.0 && (a.ts * samples as f64).is_finite()) {
        return Err(input_error(format!(
            "--ts {}: must be positive with a finite time column",
            a.ts
        )));
    }
    Ok(InputOptions {
        period: a.n,
        n_periods: a.periods,
        band: pair(&a.band, "band")?,
        range: pair(&a.range, "range")?,
    })
}

fn write(out: &Option<PathBuf>, ts: f64, cols: &[(&str, &[f64])]) -> Result<()> {
    let body = |w: &mut dyn std::io::Write| -> std::io::Result<()> {
        let names: Vec<&str> = cols.iter().map(|c| c.0).collect();
        writeln!(w, "time,{}", names.join(","))?;
        for k in 0..cols[0].1.len() {
            write!(w, "{}", csv_f64(k as f64 * ts))?;
            for (_, c) in cols {
                write!(w, ",{}", csv_f64(c[k]))?;
            }
            writeln!(w)?;
        }
        Ok(())
    };
    match out {
        Some(p) => std::fs::File::create(p)
            .map(std::io::BufWriter::new)
            .and_then(|mut f| body(&mut f).and_then(|_| std::io::Write::flush(&mut f)))
            .map_err(|e| input_error(format!("cannot write {}: {e}", p.display())))?,
        None => with_stdout(body),
    }
    Ok(())
}

fn summary(json: bool, out: &Option<PathBuf>, v: serde_json::Value) {
    if json && out.is_some() {
        print_json(&v);
    }
}

/// Runs `cefas input`.
pub fn run(args: InputArgs) -> Result<()> {
    let bad = |e: cefas_sysid::SysidError| input_error(e.to_string());
    match args.kind {
        InputKind::Prbs(a) => {
            let u = prbs(&options(&a)?, &mut ChaCha8Rng::seed_from_u64(a.seed)).map_err(bad)?;
            write(&a.out, a.ts, &[("u", &u)])?;
            summary(a.common.json, &a.out, json!({"kind": "prbs", "samples": u.len()}));
        }
        InputKind::Rbs(a) => {
            let u = rbs(&options(&a)?, &mut ChaCha8Rng::seed_from_u64(a.seed)).map_err(bad)?;
            write(&a.out, a.ts, &[("u", &u)])?;
            summary(a.common.json, &a.out, json!({"kind": "rbs", "samples": u.len()}));
        }
        InputKind::Rgs(a) => {
            let u = rgs(&options(&a)?, &mut ChaCha8Rng::seed_from_u64(a.seed)).map_err(bad)?;
            write(&a.out, a.ts, &[("u", &u)])?;
            summary(a.common.json, &a.out, json!({"kind": "rgs", "samples": u.len()}));
        }
        InputKind::Multisine(s) => {
            let a = &s.signal;
            let opts = options(a)?;
            let skip = s.grid_skip.max(1);
            let pi = std::f64::consts::PI;
            let grid = (1..=a.n / 2)
                .step_by(skip)
                .map(|k| 2.0 * k as f64 / a.n as f64)
                .filter(|w| *w >= opts.band[0] - 1e-12 / pi && *w <= opts.band[1] + 1e-12 / pi)
                .count();
            if grid > 0 && s.sinusoids > grid {
                return Err(input_error(format!(
                    "--sinusoids {}: at most {grid} (the grid frequencies 2 pi k / {} in the band, every {skip})",
                    s.sinusoids, a.n
                )));
            }
            let work = (s.trials as f64) * (a.n as f64) * (s.sinusoids as f64);
            if work > 1e9 {
                return Err(input_error(format!(
                    "--trials {}: trials x n x sinusoids = {work:.3e} cosine evaluations, at most 1e9",
                    s.trials
                )));
            }
            let sd = SineData {
                n_sinusoids: s.sinusoids,
                n_trials: s.trials,
                grid_skip: s.grid_skip,
            };
            let m = multisine(&opts, &sd, &mut ChaCha8Rng::seed_from_u64(a.seed)).map_err(bad)?;
            write(&a.out, a.ts, &[("u", &m.u)])?;
            summary(
                a.common.json,
                &a.out,
                json!({"kind": "multisine", "samples": m.u.len(), "crest_factor": m.crest_factor, "freqs": m.freqs}),
            );
        }
        InputKind::B3(b) => {
            no_config(&b.common, "input", "the B.3 preset is fixed")?;
            let s = B3Preset::default()
                .generate(&mut ChaCha8Rng::seed_from_u64(b.seed))
                .map_err(bad)?;
            write(&b.out, s.ts, &[("u", &s.u), ("u_applied", &s.u_applied)])?;
            summary(
                b.common.json,
                &b.out,
                json!({"kind": "b3", "samples": s.u.len(), "ts": s.ts, "band": s.band, "clock": s.clock}),
            );
        }
    }
    Ok(())
}
