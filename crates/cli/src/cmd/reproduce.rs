//! `cefas reproduce [--out DIR] [--quick] [--config FILE]`: the thesis end to end as one command.
//!
//! The run is a list of sections, each a function `(&Ctx) -> Result<Outcome>` that computes its figures, tables
//! and notes through the library crates. A section that fails is shown in the page with its error, and the run
//! goes on; a section whose crate is not in this build says so. Everything is written under `DIR`:
//! `index.html`, `figures/*.svg` (with `*.png` copies) and `tables/*.csv`.
//!
//! The scenario file (`--config`) overrides any default: one TOML table per section, unknown keys and
//! out-of-range values rejected with the key named (exit code 2).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use cefas_lti::{Tf, C64};
use serde::Deserialize;
use serde_json::json;

use crate::cmd::plot as pd;
use crate::common::{self, CommonArgs};
use crate::plot::{self, Figure, Panel, Series};
use crate::report::{self, Cell, Entry, FigureRef, Outcome, Section, Table};

/// Arguments of `cefas reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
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

// -------------------------------------------------------------------------------------------------------------
// The scenario: every default, overridable from TOML
// -------------------------------------------------------------------------------------------------------------

/// The whole scenario of a run. Every field has a documented default; a TOML file overrides any of them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Seed of every random draw (PRBS, noise, RL).
    pub seed: u64,
    /// Identified models (figs. 4.2, 5.2, 5.3).
    pub models: ModelsCfg,
    /// Root locus and Nyquist of tf051 (fig. 5.3).
    pub stability: StabilityCfg,
    /// Linear actuator (figs. 3.7, 4.1).
    pub actuator: ActuatorCfg,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            seed: 2024,
            models: ModelsCfg::default(),
            stability: StabilityCfg::default(),
            actuator: ActuatorCfg::default(),
        }
    }
}

/// Identified-model figures.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelsCfg {
    /// Final time of the impulse responses of fig. 5.2, seconds.
    pub impulse_t_final: f64,
    /// Samples of each impulse response.
    pub impulse_points: usize,
}

impl Default for ModelsCfg {
    fn default() -> Self {
        ModelsCfg {
            impulse_t_final: 1500.0,
            impulse_points: 3001,
        }
    }
}

/// Stability figures of tf051.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilityCfg {
    /// Frequency points of the Nyquist curve.
    pub nyquist_points: usize,
}

impl Default for StabilityCfg {
    fn default() -> Self {
        StabilityCfg { nyquist_points: 4000 }
    }
}

/// Actuator figures.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorCfg {
    /// Step voltage of fig. 3.7, volts (within the ±10 V supply).
    pub step_voltage: f64,
    /// Final time of fig. 3.7, seconds.
    pub t_final: f64,
}

impl Default for ActuatorCfg {
    fn default() -> Self {
        ActuatorCfg {
            step_voltage: 1.0,
            t_final: 2.0,
        }
    }
}

fn range_err(key: &str, msg: impl std::fmt::Display) -> anyhow::Error {
    common::input_error(format!("config key `{key}`: {msg}"))
}

fn check_pos(key: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(range_err(key, format!("must be positive and finite, got {v}")));
    }
    Ok(())
}

fn check_count(key: &str, v: usize, lo: usize, hi: usize) -> Result<()> {
    if !(lo..=hi).contains(&v) {
        return Err(range_err(key, format!("must be within {lo}..={hi}, got {v}")));
    }
    Ok(())
}

impl Config {
    /// Checks every value's range; the error names the key.
    pub fn validate(&self) -> Result<()> {
        check_pos("models.impulse_t_final", self.models.impulse_t_final)?;
        check_count("models.impulse_points", self.models.impulse_points, 10, 1_000_000)?;
        check_count("stability.nyquist_points", self.stability.nyquist_points, 10, 1_000_000)?;
        check_pos("actuator.t_final", self.actuator.t_final)?;
        let v = self.actuator.step_voltage;
        if !(v.is_finite() && v.abs() <= 10.0 && v != 0.0) {
            return Err(range_err(
                "actuator.step_voltage",
                format!("must be nonzero within ±10 V, got {v}"),
            ));
        }
        Ok(())
    }

    /// The `--quick` scenario: shorter sweeps and training, same defaults otherwise.
    pub fn quicken(&mut self) {
        self.models.impulse_points = self.models.impulse_points.min(1501);
        self.stability.nyquist_points = self.stability.nyquist_points.min(2000);
    }
}

// -------------------------------------------------------------------------------------------------------------
// The run
// -------------------------------------------------------------------------------------------------------------

/// What a section function sees: the scenario, the output folder, and whether the run is quick.
pub struct Ctx {
    /// The scenario.
    pub cfg: Config,
    /// Output folder.
    pub out: PathBuf,
    /// `--quick`.
    pub quick: bool,
}

impl Ctx {
    /// Writes a figure as `figures/<stem>.svg` (+ `.png`) and returns its reference for the page.
    pub fn figure(&self, stem: &str, fig: &Figure, caption: &str) -> Result<FigureRef> {
        let path = self.out.join("figures").join(format!("{stem}.svg"));
        plot::write_figure(fig, &path)?;
        Ok(FigureRef {
            svg: format!("figures/{stem}.svg"),
            png: format!("figures/{stem}.png"),
            caption: caption.to_string(),
        })
    }
}

type SectionFn = fn(&Ctx) -> Result<Outcome>;

/// The report's sections in the order of the thesis: (id, title, thesis figures/tables, function).
fn sections() -> Vec<(&'static str, &'static str, &'static str, SectionFn)> {
    vec![
        (
            "actuator",
            "Linear actuator: poles, zeros and step response",
            "figs. 4.1, 3.7",
            sec_actuator,
        ),
        (
            "prbs",
            "Identification input: PRBS and actuator movement",
            "figs. 3.8, 3.9",
            sec_pending_prbs,
        ),
        ("line", "Pressure from the line", "fig. 3.10", sec_pending_line),
        (
            "identification",
            "System identification: sweeps and cross-validation",
            "figs. 3.11-3.15, 5.1; tables 3.4, 5.1",
            sec_pending_ident,
        ),
        (
            "models",
            "Identified models: poles, zeros, stability",
            "fig. 4.2; tables 3.4, 5.1",
            sec_models,
        ),
        (
            "pid",
            "PID control: closed-loop steps and table 5.2",
            "figs. 4.4, 4.6, 4.7; table 5.2",
            sec_pending_pid,
        ),
        (
            "lqg",
            "LQG control of the identified models",
            "figs. 4.9, 4.10",
            sec_pending_lqg,
        ),
        (
            "impulse",
            "Impulse responses of the identified models",
            "fig. 5.2",
            sec_impulse,
        ),
        (
            "tf051",
            "Stability of tf051: root locus and Nyquist",
            "fig. 5.3",
            sec_tf051,
        ),
        (
            "rl",
            "Reinforcement learning: training and responses",
            "figs. 5.4-5.6",
            sec_pending_rl,
        ),
        (
            "comparison",
            "Controller comparison per plant",
            "table 5.2 extended",
            sec_pending_comparison,
        ),
    ]
}

/// Runs `cefas reproduce`.
pub fn run(args: Args) -> Result<()> {
    let mut cfg: Config = match &args.common.config {
        Some(p) => common::read_config(p)?,
        None => Config::default(),
    };
    if args.quick {
        cfg.quicken();
    }
    cfg.validate()?;
    let ctx = Ctx {
        cfg,
        out: args.out.clone(),
        quick: args.quick,
    };
    std::fs::create_dir_all(&ctx.out).with_context(|| format!("cannot create {}", ctx.out.display()))?;
    let all = sections();
    let chosen: Vec<_> = all
        .into_iter()
        .filter(|(id, ..)| args.only.is_empty() || args.only.iter().any(|w| id.contains(w.as_str())))
        .collect();
    let show = !args.no_progress && !args.common.json;
    let bar = if show {
        let b = indicatif::ProgressBar::new(chosen.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let t0 = Instant::now();
    let mut entries = Vec::new();
    for (id, title, thesis, f) in chosen {
        bar.set_message(title.to_string());
        let ts = Instant::now();
        let outcome = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&ctx))) {
            Ok(Ok(o)) => o,
            Ok(Err(e)) => Outcome::Failed(format!("{e:#}")),
            Err(p) => Outcome::Failed(format!(
                "panicked: {}",
                p.downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_default()
            )),
        };
        entries.push(Entry {
            id: id.into(),
            title: title.into(),
            thesis: thesis.into(),
            outcome,
            seconds: ts.elapsed().as_secs_f64(),
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    let meta = vec![
        format!(
            "cefas {} · {} run · seed {} · {:.1} s",
            env!("CARGO_PKG_VERSION"),
            if ctx.quick { "quick" } else { "full" },
            ctx.cfg.seed,
            t0.elapsed().as_secs_f64()
        ),
        "Thesis: modeling and control of a continuous electric-field-assisted sintering (CEFAS) line, \
         chapters 3-5 and appendix B. Figures are SVG (click for full size) with PNG copies; every table has a CSV copy."
            .to_string(),
    ];
    let intro = vec![
        "Each section recomputes one group of the thesis' figures and tables with cefas and shows the thesis' \
         values beside cefas' where the thesis prints numbers. Where the thesis and its own equations disagree, \
         the notes say which reading cefas follows (see docs/model.md)."
            .to_string(),
    ];
    let index = report::write_html(&ctx.out, "cefas: the CEFAS thesis reproduced", &intro, &meta, &entries)?;
    let summary: Vec<_> = entries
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
    if args.common.json {
        common::print_json(&json!({"index": index.display().to_string(), "sections": summary}));
    } else {
        for e in &entries {
            let w = match &e.outcome {
                Outcome::Done(_) => "computed".to_string(),
                Outcome::Pending(_) => "pending (not in this build)".to_string(),
                Outcome::Failed(err) => format!("FAILED: {}", err.lines().next().unwrap_or("")),
            };
            println!("{:<16} {:>7.2} s  {w}", e.id, e.seconds);
        }
        println!("wrote {}", index.display());
    }
    Ok(())
}

// -------------------------------------------------------------------------------------------------------------
// Shared data
// -------------------------------------------------------------------------------------------------------------

/// A thesis model with the thesis' printed numbers.
pub struct ThesisModel {
    /// Name as in the thesis.
    pub name: &'static str,
    /// The transfer function with the printed coefficients.
    pub tf: Tf,
    /// Thesis table it comes from.
    pub table: &'static str,
}

/// The identified models of tables 3.4 and 5.1, coefficients as printed.
pub fn thesis_models() -> Result<Vec<ThesisModel>> {
    Ok(vec![
        ThesisModel {
            name: "tf051",
            tf: Tf::new(&[7670.0, -1187.0], &[1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6])?,
            table: "3.4",
        },
        ThesisModel {
            name: "tf71",
            tf: Tf::new(&[1625.0, -1295.0], &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4])?,
            table: "3.4",
        },
        ThesisModel {
            name: "tf21_sys",
            tf: Tf::new(&[7.5e6, 4.6e6], &[1.0, 0.75, 7.4e-8])?,
            table: "5.1",
        },
        ThesisModel {
            name: "tf71_LA",
            tf: Tf::new(&[7821.0, -226.5], &[1.0, 0.6, 0.28, 0.08, 0.02, 0.002, 9e-6, 1.5e-6])?,
            table: "5.1",
        },
    ])
}

fn cplx_str(z: &C64) -> String {
    if z.im.abs() < 1e-300 {
        report::fmt_num(z.re)
    } else {
        format!(
            "{} {} {}j",
            report::fmt_num(z.re),
            if z.im < 0.0 { "−" } else { "+" },
            report::fmt_num(z.im.abs())
        )
    }
}

fn pending(what: &str) -> Result<Outcome> {
    Ok(Outcome::Pending(what.to_string()))
}

// -------------------------------------------------------------------------------------------------------------
// Sections
// -------------------------------------------------------------------------------------------------------------

fn sec_actuator(_ctx: &Ctx) -> Result<Outcome> {
    pending("the linear actuator model (crate cefas-plant, `actuator`) has not landed in this build yet")
}

fn sec_pending_prbs(_ctx: &Ctx) -> Result<Outcome> {
    pending("needs the PRBS input design (cefas-sysid `input`) and the actuator simulation (cefas-plant)")
}

fn sec_pending_line(_ctx: &Ctx) -> Result<Outcome> {
    pending("needs the coupled line (cefas-plant `line`)")
}

fn sec_pending_ident(_ctx: &Ctx) -> Result<Outcome> {
    pending("needs continuous-time identification (cefas-sysid `tfest`, order sweeps) and the line (cefas-plant)")
}

fn sec_pending_pid(_ctx: &Ctx) -> Result<Outcome> {
    pending("needs PID and the closed-loop simulator (cefas-control `pid`, `sim`)")
}

fn sec_pending_lqg(_ctx: &Ctx) -> Result<Outcome> {
    pending("needs LQR/Kalman/LQG (cefas-control `lqg`)")
}

fn sec_pending_rl(_ctx: &Ctx) -> Result<Outcome> {
    pending("needs the DDPG agent and its training (cefas-rl)")
}

fn sec_pending_comparison(_ctx: &Ctx) -> Result<Outcome> {
    pending("needs PID, LQG and RL controllers on every plant (cefas-control, cefas-rl)")
}

/// Fig. 4.2 and the identified models' poles/zeros: tables 3.4 and 5.1 as printed, with what the printed
/// coefficients really give.
fn sec_models(ctx: &Ctx) -> Result<Outcome> {
    let models = thesis_models()?;
    let mut s = Section::default();
    s.text.push(
        "The thesis draws the pole-zero maps of its identified models (fig. 4.2) and calls all of them stable. \
         cefas computes the poles and zeros of the coefficients exactly as printed in tables 3.4 and 5.1."
            .into(),
    );
    let sets: Vec<plot::PzSet> = models
        .iter()
        .filter(|m| m.name == "tf051" || m.name == "tf71")
        .map(|m| -> Result<plot::PzSet> {
            Ok(plot::PzSet {
                label: m.name.into(),
                poles: plot::points(&m.tf.poles()?),
                zeros: plot::points(&m.tf.zeros()?),
            })
        })
        .collect::<Result<_>>()?;
    let fig = plot::pzmap_figure(
        "Pole-zero map of the identified models tf051 and tf71 (fig. 4.2)",
        &sets,
        false,
    );
    s.figures.push(ctx.figure(
        "fig4_2_pzmap_identified",
        &fig,
        "Fig. 4.2: poles (x) and zeros (o) of tf051 and tf71.",
    )?);
    // zoom on the slow poles near the imaginary axis
    let mut zoom = plot::pzmap_figure(
        "Near the imaginary axis: the slow poles of tf051 and tf71",
        &sets,
        false,
    );
    zoom.panels[0].x_range = Some((-0.2, 0.1));
    zoom.panels[0].y_range = Some((-0.2, 0.2));
    s.figures.push(ctx.figure(
        "fig4_2_pzmap_identified_zoom",
        &zoom,
        "Fig. 4.2, zoomed: tf051's lightly damped pair sits just right of the imaginary axis.",
    )?);

    let mut t = Table::new(
        "models_poles",
        "Poles and zeros of the identified models as printed (tables 3.4 and 5.1)",
        &[
            "model",
            "table",
            "poles",
            "zeros",
            "max Re(pole)",
            "stable (thesis)",
            "stable (cefas)",
            "minimum phase",
        ],
    );
    for m in &models {
        let p = m.tf.poles()?;
        let z = m.tf.zeros()?;
        let max_re = p.iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max);
        let mp = z.iter().all(|c| c.re < 0.0);
        t.row(vec![
            m.name.into(),
            m.table.into(),
            p.iter().map(cplx_str).collect::<Vec<_>>().join("; ").into(),
            z.iter().map(cplx_str).collect::<Vec<_>>().join("; ").into(),
            Cell::Num(max_re),
            "yes".into(),
            if max_re < 0.0 { "yes" } else { "no" }.into(),
            if mp { "yes" } else { "no (RHP zero)" }.into(),
        ]);
        if max_re >= 0.0 {
            s.notes.push(format!(
                "{}: as printed it has a pole with real part {} > 0, so it is unstable, against the thesis' \
                 \"all stable\" (the coefficients are rounded to two digits).",
                m.name,
                report::fmt_num(max_re)
            ));
        }
    }
    s.tables.push(t);
    Ok(Outcome::Done(s))
}

/// Fig. 5.2: impulse responses of the identified models.
fn sec_impulse(ctx: &Ctx) -> Result<Outcome> {
    let models = thesis_models()?;
    let mut s = Section::default();
    s.text.push(
        "Impulse responses of tf71 and tf051 (fig. 5.2). The thesis attributes tf71's slow oscillation to five \
         poles close to the imaginary axis."
            .into(),
    );
    let mut t = Table::new(
        "impulse_peaks",
        "Impulse responses: peak magnitude and value at the final time",
        &["model", "t_final (s)", "max |g(t)|", "time of max (s)", "g(t_final)"],
    );
    let mut panels = Vec::new();
    for name in ["tf71", "tf051"] {
        let m = models.iter().find(|m| m.name == name).context("missing model")?;
        let (tt, y) = pd::time_data(
            &m.tf,
            true,
            Some(ctx.cfg.models.impulse_t_final),
            ctx.cfg.models.impulse_points,
        )?;
        let (imax, ymax) = y.iter().enumerate().fold(
            (0, 0.0f64),
            |(bi, bv), (i, v)| if v.abs() > bv { (i, v.abs()) } else { (bi, bv) },
        );
        t.row(vec![
            name.into(),
            Cell::Num(ctx.cfg.models.impulse_t_final),
            Cell::Num(ymax),
            Cell::Num(tt[imax]),
            Cell::Num(*y.last().unwrap_or(&f64::NAN)),
        ]);
        let mut p = Panel::new(format!("Impulse response of {name}"), "time (s)", "output (Pa per V·s)");
        p.series.push(Series::new(name, tt, y));
        p.legend = plot::Legend::None;
        panels.push(p);
    }
    let fig = Figure::stacked("Impulse responses of the identified models (fig. 5.2)", panels);
    s.figures.push(ctx.figure(
        "fig5_2_impulse",
        &fig,
        "Fig. 5.2: impulse responses of tf71 (top) and tf051 (bottom).",
    )?);
    s.tables.push(t);
    s.notes.push(
        "tf051 as printed is unstable (a pole pair at about +6.5e-6 ± 0.0754j), so its impulse response grows \
         slowly instead of decaying; over the thesis' horizon the growth is barely visible."
            .into(),
    );
    Ok(Outcome::Done(s))
}

/// Fig. 5.3: root locus and Nyquist of tf051.
fn sec_tf051(ctx: &Ctx) -> Result<Outcome> {
    let models = thesis_models()?;
    let m = models.iter().find(|m| m.name == "tf051").context("missing tf051")?;
    let mut s = Section::default();
    s.text.push(
        "The thesis studies tf051's closed-loop stability by its root locus and Nyquist diagram (fig. 5.3). \
         Under negative feedback with a positive gain its DC gain is negative (−1187/7.5e-6 ≈ −1.6e8), so the \
         thesis' PI gains are negative; both figures are drawn for the plant as printed and for −tf051, \
         the sign the LQG script uses."
            .into(),
    );
    let neg = m.tf.neg();
    let mut tab = Table::new(
        "tf051_stability",
        "tf051 under unit negative feedback: open-loop RHP poles, margins and closed-loop stability (cefas_lti margins)",
        &["loop", "open-loop poles in RHP", "gain margin", "phase margin (deg)", "stability margin min |1 + L|", "at ω (rad/s)", "closed-loop stable"],
    );
    for (label, tf, stem) in [("tf051", &m.tf, "fig5_3_tf051"), ("−tf051", &neg, "fig5_3_neg_tf051")] {
        let rl = pd::rlocus_data(tf)?;
        let view = ((-0.3, 0.25), (-0.3, 0.3));
        let fig = plot::rlocus_figure(
            &format!("Root locus of {label} (fig. 5.3)"),
            &rl.branches,
            &rl.poles,
            &rl.zeros,
            Some(view),
        );
        s.figures.push(ctx.figure(
            &format!("{stem}_rlocus"),
            &fig,
            &format!("Root locus of {label}: branches for gains k ≥ 0."),
        )?);
        let w = pd::freq_grid(tf, Some(1e-4), Some(10.0), Some(ctx.cfg.stability.nyquist_points))?;
        let (re, im) = pd::nyquist_data(tf, &w)?;
        let fig = plot::nyquist_figure(
            &format!("Nyquist diagram of {label} (fig. 5.3)"),
            &[plot::NyquistCurve {
                label: label.into(),
                re,
                im,
            }],
        );
        s.figures.push(ctx.figure(
            &format!("{stem}_nyquist"),
            &fig,
            &format!("Nyquist diagram of {label} with the critical point −1."),
        )?);
        let m = cefas_lti::response::margins::margins_tf(tf)?;
        let all = cefas_lti::response::margins::all_margins_tf(tf)?;
        let rhp = tf.poles()?.iter().filter(|p| p.re > 0.0).count();
        tab.row(vec![
            label.into(),
            Cell::Num(rhp as f64),
            Cell::Num(m.gain_margin),
            Cell::Num(m.phase_margin),
            Cell::Num(m.stability_margin),
            Cell::Num(m.sm_frequency),
            if all.closed_loop_stable { "yes" } else { "no" }.into(),
        ]);
    }
    s.tables.push(tab);
    s.notes.push(
        "The thesis says the Nyquist curve \"crosses the (0,0) critical point\"; the critical point of the \
         Nyquist criterion is −1, marked on the diagrams."
            .into(),
    );
    Ok(Outcome::Done(s))
}
