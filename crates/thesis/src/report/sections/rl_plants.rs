//! DDPG on the plants the thesis says it trained on ("CEFAS/hot rolling and the two identified models": the line,
//! tf71 and tf051), beside the report's main run on tf21_sys (section "rl"): where fig. 5.4's initial dip
//! (the response first moving away from the reference) appears, and why it needs a right-half-plane zero.

use anyhow::Result;
use cefas_lti::response::stepinfo::{stepinfo_data, StepInfoOptions};
use cefas_rl::evaluate::rollout;
use cefas_rl::{PolicyRuntime, ThesisEnv, Trainer};

use crate::report::context::Ctx;
use crate::report::document::{Cell, Outcome, Section, Table};
use crate::report::figure::{self as plot, Figure, Panel, Series};
use crate::study::plants::{plant_defaults, study_plant};

/// The plants of this section: the thesis' two identified non-minimum-phase models and its line.
pub const RL_THESIS_PLANTS: [&str; 3] = ["tf71", "tf051", "line"];

/// One trained agent's deterministic response at the middle reference.
struct AgentResponse {
    plant: &'static str,
    rhp_zeros: usize,
    episodes: usize,
    t: Vec<f64>,
    y: Vec<f64>,
    reference: f64,
    /// Largest initial move away from the reference, % of the step (stepinfo's undershoot).
    dip_pct: f64,
    terminated: bool,
    final_error_pct: f64,
}

fn train_and_respond(ctx: &Ctx, name: &'static str) -> Result<AgentResponse> {
    let entry = study_plant(name)?;
    let lin = entry.linear_model()?;
    let rhp_zeros = lin.tf.zeros()?.iter().filter(|z| z.re > 0.0).count();
    let mut config = plant_defaults(name);
    config.seed = ctx.cfg.rl.seed;
    // the report's episode budget, capped by the plant's own default (the quick run's cap applies too)
    // (`--quick`: one episode per plant, enough to draw the section)
    let episodes = if ctx.quick {
        1
    } else {
        ctx.cfg.rl.episodes.min(config.train.max_episodes).max(1)
    };
    config.train.max_episodes = episodes;
    let env = ThesisEnv::new(entry.build()?, config.env.clone())?;
    let mut trainer = Trainer::new(env, config.agent.clone(), config.train.clone(), config.seed)?;
    for ep in 1..=episodes {
        let rec = trainer.run_episode()?;
        ctx.progress(&format!(
            "RL training on {name}: episode {ep}/{episodes}, reward {:.0}",
            rec.reward
        ));
    }
    let r = 0.5 * (config.env.reference_min + config.env.reference_max);
    let mut rt = PolicyRuntime::new(trainer.policy(), config.env.clone())?;
    let mut pl = entry.build()?;
    let tr = rollout(&mut pl, &mut rt, &config.env, r, None)?;
    let y = tr.y[0].clone();
    let y0 = y.first().copied().unwrap_or(0.0);
    let si = stepinfo_data(&tr.t, &y, r, y0, &StepInfoOptions::default()).ok();
    let last = y.last().copied().unwrap_or(f64::NAN);
    Ok(AgentResponse {
        plant: name,
        rhp_zeros,
        episodes,
        t: tr.t.clone(),
        y,
        reference: r,
        dip_pct: si.map(|s| s.undershoot).unwrap_or(f64::NAN),
        terminated: tr.terminated,
        final_error_pct: 100.0 * (last - r).abs() / r.abs().max(f64::MIN_POSITIVE),
    })
}

/// Figs. 5.4-5.6 on the thesis' own training plants: one agent per plant, its response and its initial dip.
pub fn sec_rl_thesis_plants(ctx: &Ctx) -> Result<Outcome> {
    let mut s = Section::default();
    s.text.push(format!(
        "The thesis trained its agent on \"CEFAS/hot rolling and the two identified models\"; its RL script (B.6) and \
         the section \"rl\" above use tf21_sys, which is minimum phase. Here one DDPG agent per plant ({}) with \
         each plant's defaults of cefas train, {} episodes at most (seed {}), and its deterministic response at the \
         middle of the reference range. A response that first moves away from its reference (fig. 5.4's dip) needs \
         a zero in the right half plane.",
        RL_THESIS_PLANTS.join(", "),
        ctx.cfg.rl.episodes,
        ctx.cfg.rl.seed
    ));
    let mut tab = Table::new(
        "rl_thesis_plants",
        "DDPG on the thesis' training plants: right-half-plane zeros of the linear model and the initial dip",
        &[
            "plant",
            "RHP zeros",
            "episodes",
            "reference",
            "initial dip (% of the step)",
            "final error (%)",
            "terminated",
        ],
    );
    let mut panels = Vec::new();
    for name in RL_THESIS_PLANTS {
        match train_and_respond(ctx, name) {
            Ok(a) => {
                tab.row(vec![
                    a.plant.into(),
                    Cell::Num(a.rhp_zeros as f64),
                    Cell::Num(a.episodes as f64),
                    Cell::Num(a.reference),
                    Cell::Num(a.dip_pct),
                    Cell::Num(a.final_error_pct),
                    if a.terminated { "yes" } else { "no" }.into(),
                ]);
                let shows = if a.dip_pct > 0.5 {
                    "the dip of fig. 5.4 appears"
                } else {
                    "no dip"
                };
                s.notes.push(format!(
                    "{}: {} RHP zero(s), initial dip {:.2} % of the step: {shows}{}.",
                    a.plant,
                    a.rhp_zeros,
                    a.dip_pct,
                    if a.rhp_zeros == 0 && a.dip_pct <= 0.5 {
                        " (a minimum-phase plant has none)"
                    } else {
                        ""
                    }
                ));
                let mut p = Panel::new(
                    format!("Agent trained on {} (fig. 5.4-5.6)", a.plant),
                    "time (s)",
                    "output",
                );
                p.series = vec![
                    Series::new("response", a.t.clone(), a.y.clone()).color(0),
                    Series::new(
                        "reference",
                        vec![0.0, a.t.last().copied().unwrap_or(1.0)],
                        vec![a.reference, a.reference],
                    )
                    .dashed()
                    .color(plot::GREY),
                ];
                panels.push(p);
            }
            Err(e) => s.notes.push(format!("{name}: training or rollout failed: {e:#}")),
        }
    }
    s.tables.push(tab);
    if !panels.is_empty() {
        let fig = Figure::stacked("DDPG agents on the thesis' training plants", panels);
        s.figures.push(ctx.figure(
            "fig5_4_rl_thesis_plants",
            &fig,
            "The learned policies' responses at the middle reference, one panel per plant (line: mean roll pressure \
             in MPa; tf71, tf051: pressure in Pa as identified).",
        )?);
    }
    Ok(Outcome::Done(s))
}
