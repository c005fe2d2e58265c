//! `cefas plot step|impulse|bode|nyquist|rlocus|pzmap MODEL.json --out FILE.svg`: a figure of any model file,
//! written as SVG with a PNG copy beside it.
//!
//! The responses come from `cefas_lti` and the figures from `cefas_thesis::report::model_figures` (shared with
//! `cefas reproduce`); this file holds the flags.

use std::path::PathBuf;

use anyhow::Result;
use cefas_thesis::report::figure as plot;
use cefas_thesis::report::model_figures::{figure_for, siso_tf, ModelFigureKind};
use serde::Deserialize;
use serde_json::json;

use crate::common::{self, CommonArgs};

/// The figure to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum PlotKind {
    /// Step response over time.
    Step,
    /// Impulse response over time.
    Impulse,
    /// Bode diagram: magnitude (dB) and phase (deg) over a log frequency axis.
    Bode,
    /// Nyquist diagram with the critical point -1.
    Nyquist,
    /// Root locus under negative feedback with a positive gain: branches, poles (x) and zeros (o).
    Rlocus,
    /// Pole-zero map (with the unit circle for a discrete model).
    Pzmap,
}

/// Arguments of `cefas plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// What to draw.
    #[arg(value_enum)]
    kind: PlotKind,
    /// The model file (`{"tf": {"num": [..], "den": [..]}, "ts": null}`, `{"ss": ..}` or `{"zpk": ..}`).
    model: PathBuf,
    /// Output file; `.svg` is written, and a `.png` copy beside it.
    #[arg(long, short, value_name = "FILE.svg")]
    out: PathBuf,
    /// Final time of step/impulse responses in seconds (default: from the slowest pole).
    #[arg(long, value_name = "T")]
    t_final: Option<f64>,
    /// Number of time samples (step/impulse) or frequency points (bode/nyquist).
    #[arg(long, value_name = "N")]
    points: Option<usize>,
    /// Lowest frequency in rad/s (bode/nyquist; default: a decade below the slowest pole or zero).
    #[arg(long, value_name = "W")]
    w_min: Option<f64>,
    /// Highest frequency in rad/s (bode/nyquist; default: a decade above the fastest pole or zero).
    #[arg(long, value_name = "W")]
    w_max: Option<f64>,
    /// Input channel of a MIMO state-space model (0-based).
    #[arg(long, default_value_t = 0)]
    input: usize,
    /// Output channel of a MIMO state-space model (0-based).
    #[arg(long, default_value_t = 0)]
    output: usize,
    /// Figure title (default: the kind and the file name).
    #[arg(long)]
    title: Option<String>,
    #[command(flatten)]
    common: CommonArgs,
}

/// The TOML scenario of `cefas plot` (every key optional; command-line options win).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct PlotConfig {
    t_final: Option<f64>,
    points: Option<usize>,
    w_min: Option<f64>,
    w_max: Option<f64>,
    title: Option<String>,
}

/// Runs `cefas plot`.
pub fn run(args: PlotArgs) -> Result<()> {
    let cfg: PlotConfig = match &args.common.config {
        Some(p) => common::read_config(p)?,
        None => PlotConfig::default(),
    };
    let t_final = args.t_final.or(cfg.t_final);
    let points = args.points.or(cfg.points);
    let w_min = args.w_min.or(cfg.w_min);
    let w_max = args.w_max.or(cfg.w_max);
    if let Some(t) = t_final {
        if !(t.is_finite() && t > 0.0) {
            return Err(common::input_error(format!(
                "t_final must be positive and finite, got {t}"
            )));
        }
    }
    if let Some(n) = points {
        if !(10..=1_000_000).contains(&n) {
            return Err(common::input_error(format!(
                "points must be within 10..1000000, got {n}"
            )));
        }
    }
    for (name, w) in [("w_min", w_min), ("w_max", w_max)] {
        if let Some(w) = w {
            if !(w.is_finite() && w > 0.0) {
                return Err(common::input_error(format!(
                    "{name} must be positive and finite, got {w}"
                )));
            }
        }
    }
    if let (Some(a), Some(b)) = (w_min, w_max) {
        if a >= b {
            return Err(common::input_error(format!("w_min ({a}) must be below w_max ({b})")));
        }
    }
    let model = common::read_model(&args.model)?;
    let tf = siso_tf(&model, args.input, args.output).map_err(|e| common::input_error(format!("{e:#}")))?;
    let name = args
        .model
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let title = args.title.or(cfg.title);
    let kind = match args.kind {
        PlotKind::Step => ModelFigureKind::Step,
        PlotKind::Impulse => ModelFigureKind::Impulse,
        PlotKind::Bode => ModelFigureKind::Bode,
        PlotKind::Nyquist => ModelFigureKind::Nyquist,
        PlotKind::Rlocus => ModelFigureKind::Rlocus,
        PlotKind::Pzmap => ModelFigureKind::Pzmap,
    };
    let fig = figure_for(kind, &tf, &name, title.as_deref(), t_final, points, w_min, w_max)?;
    let out = if args.out.extension().is_some() {
        args.out.clone()
    } else {
        args.out.with_extension("svg")
    };
    let files = plot::write_figure(&fig, &out)?;
    if args.common.json {
        common::print_json(&json!({
            "svg": files.svg.display().to_string(),
            "png": files.png.display().to_string(),
        }));
    } else {
        outln!("wrote {} and {}", files.svg.display(), files.png.display());
    }
    Ok(())
}
