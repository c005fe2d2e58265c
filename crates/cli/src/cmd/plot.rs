//! `cefas plot step|impulse|bode|nyquist|rlocus|pzmap MODEL.json --out FILE.svg`: a figure of any model file,
//! written as SVG with a PNG copy beside it.
//!
//! The responses come from the library (`cefas_lti`); this file only turns them into plain series for
//! [`crate::plot`]. The helpers here (`step_data`, `bode_data`, ...) are shared with `cefas reproduce`.

use std::path::PathBuf;

use anyhow::Result;
use cefas_lti::response::{
    self as resp,
    time::{time_vector, ResponseKind},
};
use cefas_lti::{Model, Tf};
use serde::Deserialize;
use serde_json::json;

use crate::common::{self, CommonArgs};
use crate::plot;

/// The figure to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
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
pub struct Args {
    /// What to draw.
    #[arg(value_enum)]
    kind: Kind,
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
pub fn run(args: Args) -> Result<()> {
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
    let fig = figure_for(args.kind, &tf, &name, title.as_deref(), t_final, points, w_min, w_max)?;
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
        println!("wrote {} and {}", files.svg.display(), files.png.display());
    }
    Ok(())
}

/// The SISO transfer function of a model (channel `output` <- `input` of a MIMO state-space model).
pub fn siso_tf(model: &Model, input: usize, output: usize) -> Result<Tf> {
    match model {
        Model::Ss(s) if !s.is_siso() => {
            if input >= s.n_inputs() || output >= s.n_outputs() {
                anyhow::bail!(
                    "channel ({output}, {input}) out of range: the model has {} outputs and {} inputs",
                    s.n_outputs(),
                    s.n_inputs()
                );
            }
            let ch = s.channel(output, input)?;
            Ok(cefas_lti::convert::ss2tf(&ch)?)
        }
        m => Ok(m.to_tf()?),
    }
}

/// Builds the figure of one kind for a SISO model.
pub fn figure_for(
    kind: Kind,
    tf: &Tf,
    name: &str,
    title: Option<&str>,
    t_final: Option<f64>,
    points: Option<usize>,
    w_min: Option<f64>,
    w_max: Option<f64>,
) -> Result<plot::Figure> {
    let ttl = |what: &str| title.map(str::to_string).unwrap_or_else(|| format!("{what} of {name}"));
    Ok(match kind {
        Kind::Step | Kind::Impulse => {
            let impulse = kind == Kind::Impulse;
            let (t, y) = time_data(tf, impulse, t_final, points.unwrap_or(1000))?;
            plot::time_figure(
                &ttl(if impulse { "Impulse response" } else { "Step response" }),
                "output",
                vec![plot::Series::new(name, t, y)],
            )
        }
        Kind::Bode => {
            let w = freq_grid(tf, w_min, w_max, points)?;
            let b = bode_data(tf, &w)?;
            plot::bode_figure(
                &ttl("Bode diagram"),
                &[plot::BodeCurve {
                    label: name.into(),
                    w,
                    mag_db: b.0,
                    phase_deg: b.1,
                }],
            )
        }
        Kind::Nyquist => {
            let w = freq_grid(tf, w_min, w_max, points)?;
            let (re, im) = nyquist_data(tf, &w)?;
            plot::nyquist_figure(
                &ttl("Nyquist diagram"),
                &[plot::NyquistCurve {
                    label: name.into(),
                    re,
                    im,
                }],
            )
        }
        Kind::Rlocus => {
            let rl = rlocus_data(tf)?;
            plot::rlocus_figure(&ttl("Root locus"), &rl.branches, &rl.poles, &rl.zeros, Some(rl.view))
        }
        Kind::Pzmap => {
            let pz = resp::rlocus::pzmap_tf(tf)?;
            let (p, z) = (pz.poles, pz.zeros);
            plot::pzmap_figure(
                &ttl("Pole-zero map"),
                &[plot::PzSet {
                    label: name.into(),
                    poles: plot::points(&p),
                    zeros: plot::points(&z),
                }],
                tf.domain().is_discrete(),
            )
        }
    })
}

/// The time grid of a response: `n` points up to `t_final` when given (the sample grid for a discrete model),
/// else the library's automatic horizon (`cefas_lti::response::time::time_vector`), with at least `n` points.
pub fn time_grid(tf: &Tf, impulse: bool, t_final: Option<f64>, n: usize) -> Result<Vec<f64>> {
    let ss = cefas_lti::convert::tf2ss(tf)?;
    let kind = if impulse {
        ResponseKind::Impulse
    } else {
        ResponseKind::Step
    };
    let n = n.max(2);
    let dt = match (t_final, tf.ts()) {
        (_, Some(ts)) => Some(ts),
        (Some(t), None) => Some(t / (n - 1) as f64),
        (None, None) => None,
    };
    let t = time_vector(&ss, t_final, dt, kind)?;
    if tf.ts().is_none() && t_final.is_none() && t.len() < n {
        // the automatic horizon, sampled finely enough for a smooth curve
        let tf_auto = t.last().copied().unwrap_or(1.0);
        return Ok(time_vector(&ss, Some(tf_auto), Some(tf_auto / (n - 1) as f64), kind)?);
    }
    Ok(t)
}

/// The step (or impulse) response of a SISO model on [`time_grid`], from `cefas_lti::response::time`.
pub fn time_data(tf: &Tf, impulse: bool, t_final: Option<f64>, n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let t = time_grid(tf, impulse, t_final, n)?;
    let r = if impulse {
        resp::time::impulse_tf(tf, &t)?
    } else {
        resp::time::step_tf(tf, &t)?
    };
    let y = r.y.into_iter().next().unwrap_or_default();
    Ok((r.t, y))
}

/// Frequencies for Bode and Nyquist: the library's default grid (`default_frequencies_tf`) when no bound is
/// given, else `n` (default 1000) logarithmically spaced points between the bounds (a missing bound from the
/// default grid).
pub fn freq_grid(tf: &Tf, w_min: Option<f64>, w_max: Option<f64>, n: Option<usize>) -> Result<Vec<f64>> {
    let w0 = resp::freq::default_frequencies_tf(tf)?;
    if w_min.is_none() && w_max.is_none() && n.is_none() {
        return Ok(w0);
    }
    let n = n.unwrap_or(1000);
    let a = w_min.unwrap_or_else(|| w0.first().copied().unwrap_or(1e-2)).log10();
    let b = w_max.unwrap_or_else(|| w0.last().copied().unwrap_or(1e2)).log10();
    let n = n.max(2);
    Ok((0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64))
        .collect())
}

/// Magnitude (dB) and unwrapped phase (deg) at the frequencies `w` (rad/s), from `cefas_lti::response::bode_tf`.
pub fn bode_data(tf: &Tf, w: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let b = resp::bode_tf(tf, w)?;
    Ok((b.mag.iter().map(|m| 20.0 * m.log10()).collect(), b.phase_deg))
}

/// Real and imaginary parts of `G(jw)` at the frequencies `w`, from `cefas_lti::response::freq::nyquist_tf`.
pub fn nyquist_data(tf: &Tf, w: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = resp::freq::nyquist_tf(tf, w)?;
    Ok((n.re, n.im))
}

/// Root-locus data for plotting: branches, open-loop poles and zeros, and a view box around them.
pub struct RlocusData {
    /// `branches[j]`: the j-th closed-loop pole over increasing gain (non-finite where it has gone to infinity).
    pub branches: Vec<Vec<(f64, f64)>>,
    /// Open-loop poles.
    pub poles: Vec<(f64, f64)>,
    /// Open-loop zeros.
    pub zeros: Vec<(f64, f64)>,
    /// View box ((x0, x1), (y0, y1)) around the poles and zeros.
    pub view: ((f64, f64), (f64, f64)),
}

/// The root locus of `1 + k G(s) = 0`, `k >= 0`, from `cefas_lti::response::rlocus::rlocus`.
pub fn rlocus_data(tf: &Tf) -> Result<RlocusData> {
    let rl = resp::rlocus::rlocus(tf)?;
    let nb = rl.poles.len();
    let branches: Vec<Vec<(f64, f64)>> = (0..nb)
        .map(|b| rl.roots.iter().filter_map(|r| r.get(b)).map(|z| (z.re, z.im)).collect())
        .collect();
    let pts: Vec<(f64, f64)> = rl.poles.iter().chain(rl.zeros.iter()).map(|z| (z.re, z.im)).collect();
    let ext = pts
        .iter()
        .map(|p| p.0.abs().max(p.1.abs()))
        .fold(0.0f64, f64::max)
        .max(1e-9)
        * 1.6;
    Ok(RlocusData {
        branches,
        poles: plot::points(&rl.poles),
        zeros: plot::points(&rl.zeros),
        view: ((-ext, ext), (-ext, ext)),
    })
}
