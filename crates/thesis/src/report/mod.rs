//! The report of `cefas reproduce`: the thesis end to end.
//!
//! The run is a list of sections, each a function `(&Ctx) -> Result<Outcome>` that computes its figures, tables
//! and notes through the library crates. A section that fails is shown in the page with its error, and the run
//! goes on. Everything is written under the output folder: `index.html`, `figures/*.svg` (with `*.png` copies)
//! and `tables/*.csv`.
//!
//! Layers, bottom up: [`scenario`] (every default, overridable from TOML) <- [`context`] (what a section sees)
//! <- [`sections`] (one file per group of chapters) <- this module (the ordered section table and [`run`]);
//! [`document`] (tables, HTML/CSV) and [`figure`] (plotters) are leaves, [`model_figures`] draws a model's
//! responses.

pub mod context;
pub mod document;
pub mod figure;
pub mod model_figures;
pub mod scenario;
pub mod sections;

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};

pub use context::Ctx;
pub use document::{Entry, Outcome};
pub use scenario::{Config, QUICK_EPISODES, QUICK_REFERENCES};
use sections::{control as rc, identification as ri, models as rm};

type SectionFn = fn(&Ctx) -> Result<Outcome>;

/// How to run a report.
#[derive(Debug, Clone, Default)]
pub struct ReportOptions {
    /// The output folder (created if missing).
    pub out: PathBuf,
    /// The shorter scenario (3 RL episodes, 5 references, coarser sweeps).
    pub quick: bool,
    /// Only the sections whose id contains one of these words (empty: all).
    pub only: Vec<String>,
    /// Show a progress bar.
    pub progress: bool,
}

/// What a run produced.
#[derive(Debug)]
pub struct ReportRun {
    /// `index.html`.
    pub index: PathBuf,
    /// Each section's outcome and time.
    pub entries: Vec<Entry>,
    /// The scenario after `--quick`.
    pub config: Config,
    /// Wall time (s).
    pub seconds: f64,
}

impl ReportRun {
    /// Sections that failed.
    pub fn failed(&self) -> usize {
        self.entries
            .iter()
            .filter(|e| matches!(e.outcome, Outcome::Failed(_)))
            .count()
    }
}

/// Reads a scenario file (unknown keys are an input error naming the key).
pub fn read_scenario(path: &Path) -> Result<Config> {
    let s = std::fs::read_to_string(path)
        .map_err(|e| anyhow::Error::new(crate::InputError(format!("cannot read config {}: {e}", path.display()))))?;
    toml::from_str(&s).map_err(|e| anyhow::Error::new(crate::InputError(format!("config {}: {e}", path.display()))))
}

/// The report's sections in the order of the thesis: (id, title, thesis figures/tables, function).
pub fn sections() -> Vec<(&'static str, &'static str, &'static str, SectionFn)> {
    vec![
        (
            "rolling",
            "The rolling model: tables 3.1 and 3.2 as used, pressure over draft and over the contact arc",
            "tables 3.1, 3.2; figs. 3.5, 3.6",
            sections::thesis_review::sec_rolling,
        ),
        (
            "actuator",
            "Linear actuator: poles, zeros and step response",
            "figs. 4.1, 3.7",
            rm::sec_actuator,
        ),
        (
            "prbs",
            "Identification input: PRBS and actuator movement",
            "figs. 3.8, 3.9",
            ri::sec_prbs,
        ),
        ("line", "Pressure from the line", "fig. 3.10", ri::sec_line),
        (
            "identification",
            "System identification: sweeps and cross-validation",
            "figs. 3.11-3.15, 5.1; tables 3.4, 5.1",
            ri::sec_ident,
        ),
        (
            "models",
            "Identified models: poles, zeros, stability",
            "fig. 4.2; tables 3.4, 5.1",
            rm::sec_models,
        ),
        (
            "pid",
            "PID control: closed-loop steps and table 5.2",
            "figs. 4.4, 4.6, 4.7; table 5.2",
            rm::sec_pid,
        ),
        (
            "lqg",
            "LQG control of the identified models",
            "figs. 4.9, 4.10",
            rm::sec_lqg,
        ),
        (
            "impulse",
            "Impulse responses of the identified models",
            "fig. 5.2",
            rm::sec_impulse,
        ),
        (
            "tf051",
            "Stability of tf051: root locus and Nyquist",
            "fig. 5.3",
            rm::sec_tf051,
        ),
        (
            "rl",
            "Reinforcement learning: training and responses",
            "figs. 5.4-5.6",
            rc::sec_rl,
        ),
        (
            "rl_plants",
            "Reinforcement learning on the thesis' training plants: the line, tf71, tf051",
            "figs. 5.4-5.6",
            sections::rl_plants::sec_rl_thesis_plants,
        ),
        (
            "comparison",
            "Controller comparison per plant",
            "table 5.2 extended",
            rc::sec_comparison,
        ),
        (
            "dynamic",
            "Experiments 1-4 on the dynamic line",
            "table 3.3",
            sections::dynamic_line::sec_dynamic_line,
        ),
        (
            "line_control",
            "Pressure and temperature together on the dynamic line: PID, LQG and MPC",
            "issue 15",
            sections::line_control::sec_line_control,
        ),
        (
            "review",
            "What this reproduction shows about the thesis",
            "table 3.3; sections 3.1, 4.1, 5.1",
            sections::thesis_review::sec_review,
        ),
    ]
}

/// Runs the report on the scenario `cfg` (after `--quick` when `opts.quick`): validates it, runs the chosen
/// sections in order and writes `index.html` with every figure and table under `opts.out`.
pub fn run(cfg: Config, opts: &ReportOptions) -> Result<ReportRun> {
    run_until(cfg, opts, &std::sync::atomic::AtomicBool::new(false))
}

/// [`run`] that stops early when `stop` is set (the command line's Ctrl-C): the sections not started are
/// listed as failed ("interrupted") and `index.html` is written with what was done.
pub fn run_until(mut cfg: Config, opts: &ReportOptions, stop: &std::sync::atomic::AtomicBool) -> Result<ReportRun> {
    if opts.quick {
        cfg.quicken();
    }
    cfg.validate()?;
    std::fs::create_dir_all(&opts.out).with_context(|| format!("cannot create {}", opts.out.display()))?;
    let chosen: Vec<_> = sections()
        .into_iter()
        .filter(|(id, ..)| opts.only.is_empty() || opts.only.iter().any(|w| id.contains(w.as_str())))
        .collect();
    let bar = if opts.progress {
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
    let ctx = Ctx {
        cfg,
        out: opts.out.clone(),
        quick: opts.quick,
        bar: bar.clone(),
        rl: RefCell::new(None),
    };
    let t0 = Instant::now();
    let mut entries = Vec::new();
    for (id, title, thesis, f) in chosen {
        bar.set_message(title.to_string());
        let ts = Instant::now();
        let outcome = match stop.load(std::sync::atomic::Ordering::SeqCst) {
            true => Outcome::Failed("interrupted (Ctrl-C) before this section".into()),
            false => f(&ctx).unwrap_or_else(|e| Outcome::Failed(format!("{e:#}"))),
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
    let seconds = t0.elapsed().as_secs_f64();
    let meta = vec![
        format!(
            "cefas {} · {} run · seed {} · {:.1} s",
            env!("CARGO_PKG_VERSION"),
            if ctx.quick { "quick" } else { "full" },
            ctx.cfg.seed,
            seconds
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
    let index = document::write_html(&ctx.out, "cefas: the CEFAS thesis reproduced", &intro, &meta, &entries)?;
    Ok(ReportRun {
        index,
        entries,
        config: ctx.cfg,
        seconds,
    })
}
