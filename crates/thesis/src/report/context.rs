//! What a section function sees: the scenario, the output folder, the progress display and the RL training run
//! shared by the sections that need it.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;

use anyhow::Result;

use super::document::FigureRef;
use super::figure::{self as plot, Figure};
use super::scenario::Config;
use super::sections::control::RlRun;

/// What a section function sees: the scenario, the output folder, and whether the run is quick.
pub struct Ctx {
    /// The scenario.
    pub cfg: Config,
    /// Output folder.
    pub out: PathBuf,
    /// `--quick`.
    pub quick: bool,
    /// The progress bar (hidden without a terminal display).
    pub bar: indicatif::ProgressBar,
    /// The RL training run, shared by the RL and comparison sections.
    pub rl: RefCell<Option<Rc<RlRun>>>,
}

impl Ctx {
    /// Shows what the run is doing now.
    pub fn progress(&self, msg: &str) {
        self.bar.set_message(msg.to_string());
    }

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
