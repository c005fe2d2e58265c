//! Sections of `cefas reproduce` for chapter 3.2 and section 5.1: the PRBS experiment (figs. 3.8, 3.9), the
//! pressures it produces on the line (fig. 3.10), and the identification of tables 3.4 and 5.1 with its
//! comparisons and cross-validation (figs. 3.11-3.15, 5.1).
//!
//! The thesis runs the actuator in Simulink under the script B.3 PRBS and feeds its movement to a COMSOL model
//! of the sintered material. cefas runs its own actuator (`cefas_plant::actuator::ActuatorPlant`, script B.1
//! matrix with the ±10 V supply and the 0..6 in end stops) and its own rolling model in place of COMSOL. The
//! rolls take at most `2R(1 − cos atan μ)` ≈ 15 mm of draft, a tenth of the stroke, so the movement is scaled onto
//! the draft (the scenario key `identification.draft_fraction`: the fraction of the largest draft reached at full
//! stroke). The two measurement zones of the thesis become two rolling quantities: the neutral-point (peak)
//! pressure for zone (0,0) and the mean roll pressure for zone (−1.25,0).

use crate::report::context::Ctx;
use crate::report::document::{fmt_num, Cell, FigureRef, Outcome, Section, Table};
use crate::report::figure::{self as plot, Figure, Panel, Series};
use crate::report::scenario::IdentCfg;
use crate::study::thesis_values::{thesis_models, B5_MODELS, TABLE_3_4, TABLE_5_1};
use anyhow::{Context, Result};
use cefas_lti::{Plant, Tf};
use cefas_plant::actuator::{Actuator, ActuatorPlant};
use cefas_plant::params::PlantParams;
use cefas_plant::rolling::RollingModel;
use cefas_sysid::compare::compare_tf;
use cefas_sysid::input::{multisine, rbs, B3Preset, InputOptions, SineData};
use cefas_sysid::preprocess::clip_negative_outputs;
use cefas_sysid::tfest::{tfest, InitialCondition, TfestOptions};
use cefas_sysid::IdData;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The actuator, the rolling model and the movement-to-draft gain of the identification experiments.
pub struct Rig {
    act: ActuatorPlant,
    rolling: RollingModel,
    /// Draft per metre of actuator movement.
    pub gain: f64,
    /// Entry thickness (m).
    pub h_e: f64,
}

/// One simulated experiment: what the actuator got and what the line produced, one value per sample.
pub struct RigRun {
    /// Time (s).
    pub t: Vec<f64>,
    /// Voltage applied to the actuator (V).
    pub u_applied: Vec<f64>,
    /// Load position x_L (m).
    pub x: Vec<f64>,
    /// Mean roll pressure (Pa): zone (−1.25,0).
    pub p_mean: Vec<f64>,
    /// Neutral-point (peak) pressure (Pa): zone (0,0).
    pub p_peak: Vec<f64>,
}

impl Rig {
    /// The default plant (tables 3.1, 3.2) with the scenario's draft fraction.
    pub fn new(cfg: &IdentCfg) -> Result<Self> {
        Self::with_params(cfg, &PlantParams::default())
    }

    /// The plant `p` (the scenario's `[plant]`) with the scenario's draft fraction.
    pub fn with_params(cfg: &IdentCfg, p: &PlantParams) -> Result<Self> {
        let act = ActuatorPlant::new(Actuator::full(&p.actuator)?, 0.0)?;
        let rolling = RollingModel::new(p.rolling.clone())?;
        let gain = cfg.draft_fraction * rolling.max_draft() / p.actuator.stroke_m;
        Ok(Rig {
            act,
            rolling,
            gain,
            h_e: p.rolling.entry_thickness_m,
        })
    }

    /// Runs the actuator from rest at x = 0 with `u[k]` held over sample `k`, and maps each position to the
    /// pressures. Sample `k` is the state at `k Ts`, before `u[k]` acts (zero-order hold, as `iddata`).
    pub fn run(&self, u: &[f64], ts: f64) -> Result<RigRun> {
        let mut act = self.act.clone();
        act.reset(None)?;
        let n = u.len();
        let mut e = RigRun {
            t: Vec::with_capacity(n),
            u_applied: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            p_mean: Vec::with_capacity(n),
            p_peak: Vec::with_capacity(n),
        };
        let mut y = [0.0; 3];
        for (k, &uk) in u.iter().enumerate() {
            act.output(&mut y);
            let x = y[0];
            let s = self
                .rolling
                .solve_exit(self.h_e - self.gain * x.max(0.0))
                .with_context(|| format!("rolling model at x_L = {x} m"))?;
            e.t.push(k as f64 * ts);
            e.x.push(x);
            e.p_mean.push(s.mean_pressure);
            e.p_peak.push(s.peak_pressure);
            act.step(&[uk], ts)?;
            e.u_applied.push(act.applied_voltage());
        }
        Ok(e)
    }
}

/// The script B.3 PRBS (`u` as stored in `iddata`, `u_applied` = the flipped copy fed to the actuator).
pub fn b3_prbs(seed: u64) -> Result<cefas_sysid::input::B3Signal> {
    Ok(B3Preset::default().generate(&mut ChaCha8Rng::seed_from_u64(seed))?)
}

fn series_t(label: &str, t: &[f64], y: &[f64]) -> Series {
    Series::new(label, t.to_vec(), y.to_vec())
}

fn mpa(v: &[f64]) -> Vec<f64> {
    v.iter().map(|p| p * 1e-6).collect()
}

/// Figs. 3.8 and 3.9: the script B.3 PRBS and the actuator's movement under it.
pub fn sec_prbs(ctx: &Ctx) -> Result<Outcome> {
    let sig = b3_prbs(ctx.cfg.seed)?;
    let rig = Rig::with_params(&ctx.cfg.identification, &ctx.cfg.plant.params()?)?;
    let e = rig.run(&sig.u_applied, sig.ts)?;
    let mut s = Section::default();
    s.text.push(format!(
        "Script B.3's PRBS (cefas-sysid B3Preset, seed {}): settling time 0.7 s, Ts = 0.1 s, band [1/S_N, B] = \
         [{:.4}, {:.4}] of the Nyquist frequency (clock {} sample), ±10 V, 100 s ({} samples). As in the script, the \
         actuator receives the sign-flipped copy (u_in_re). Fig. 3.8 of the thesis is the block diagram of this \
         chain: PRBS → voltage limit ±10 V → actuator (script B.1 matrix) → movement limiter 0..6 in.",
        ctx.cfg.seed,
        sig.band[0],
        sig.band[1],
        sig.clock,
        sig.u.len()
    ));
    let t = &e.t;
    let mut p1 = Panel::new("PRBS data (script B.3)", "time (s)", "amplitude (V)");
    p1.series.push(series_t("u (iddata input)", t, &sig.u).steps());
    p1.legend = plot::Legend::UpperRight;
    p1.y_range = Some((-12.0, 14.0));
    let mut p2 = Panel::new("Output from the actuator model", "time (s)", "movement x_L (m)");
    p2.series.push(series_t("x_L, cefas", t, &e.x));
    p2.series.push(
        Series::new("stroke 0 .. 0.1524 m", vec![0.0, t[t.len() - 1]], vec![0.1524, 0.1524])
            .dashed()
            .color(plot::GREY),
    );
    p2.y_range = Some((-0.02, 0.17));
    s.figures.push(ctx.figure(
        "fig3_9_prbs_actuator",
        &Figure::stacked("PRBS input and actuator output (figs. 3.8, 3.9)", vec![p1, p2]),
        "Fig. 3.9: the script B.3 PRBS (top) and the actuator movement it produces (bottom), with the end stops.",
    )?);
    let on_low = e.x.iter().filter(|x| **x <= 1e-9).count();
    let on_high = e.x.iter().filter(|x| **x >= 0.1524 - 1e-9).count();
    let xmax = e.x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let switches = sig.u.windows(2).filter(|w| w[0] != w[1]).count();
    let mut tab = Table::new(
        "prbs",
        "PRBS design (script B.3) and the actuator's movement",
        &["quantity", "thesis", "cefas"],
    );
    tab.row(vec!["samples".into(), Cell::Num(1001.0), Cell::Num(sig.u.len() as f64)]);
    tab.row(vec!["sample time (s)".into(), Cell::Num(0.1), Cell::Num(sig.ts)]);
    tab.row(vec![
        "band low (× Nyquist)".into(),
        Cell::Num(1.0 / 21.0),
        Cell::Num(sig.band[0]),
    ]);
    tab.row(vec![
        "band high (× Nyquist)".into(),
        Cell::Num(0.1 / 0.14),
        Cell::Num(sig.band[1]),
    ]);
    tab.row(vec!["levels (V)".into(), "±10".into(), "±10".into()]);
    tab.row(vec!["level switches".into(), Cell::Empty, Cell::Num(switches as f64)]);
    tab.row(vec!["largest movement (m)".into(), Cell::Empty, Cell::Num(xmax)]);
    tab.row(vec![
        "samples on the lower stop".into(),
        Cell::Empty,
        Cell::Num(on_low as f64),
    ]);
    tab.row(vec![
        "samples on the upper stop".into(),
        Cell::Empty,
        Cell::Num(on_high as f64),
    ]);
    s.tables.push(tab);
    s.notes.push(
        "The actuator integrates the voltage (rigid-body pole at the origin), so the movement is a random walk \
         between the end stops; the stops hold the position and zero the velocity while the voltage pushes into \
         them (model-notes.md)."
            .into(),
    );
    Ok(Outcome::Done(s))
}

/// Fig. 3.10: the pressures that the actuator movement of fig. 3.9 produces.
pub fn sec_line(ctx: &Ctx) -> Result<Outcome> {
    let sig = b3_prbs(ctx.cfg.seed)?;
    let rig = Rig::with_params(&ctx.cfg.identification, &ctx.cfg.plant.params()?)?;
    let e = rig.run(&sig.u_applied, sig.ts)?;
    let mut s = Section::default();
    s.text.push(format!(
        "The movement of fig. 3.9 closes the roll gap h_f = h_e − g x_L of cefas' rolling model (slab-method \
         friction hill, table 3.1), in place of the thesis' COMSOL model. g = {:.4} maps the full stroke onto {} % of \
         the largest draft the rolls take (2R(1 − cos atan μ) = {:.2} mm). Zone (0,0), the neutral point, is the \
         peak pressure of the friction hill; zone (−1.25,0) is represented by the mean roll pressure F/(wL).",
        rig.gain,
        100.0 * ctx.cfg.identification.draft_fraction,
        1e3 * rig.rolling.max_draft()
    ));
    let t = &e.t;
    let mut p1 = Panel::new("Actuator movement", "time (s)", "x_L (m)");
    p1.series.push(series_t("x_L", t, &e.x));
    p1.legend = plot::Legend::None;
    let mut p2 = Panel::new(
        "Pressure at (−1.25,0): mean roll pressure",
        "time (s)",
        "pressure (MPa)",
    );
    p2.series.push(series_t("mean pressure", t, &mpa(&e.p_mean)).color(1));
    p2.legend = plot::Legend::None;
    let mut p3 = Panel::new("Pressure at (0,0): neutral point", "time (s)", "pressure (MPa)");
    p3.series.push(series_t("peak pressure", t, &mpa(&e.p_peak)).color(3));
    p3.legend = plot::Legend::None;
    s.figures.push(ctx.figure(
        "fig3_10_line_pressure",
        &Figure::stacked("Pressure data from the line (fig. 3.10)", vec![p1, p2, p3]),
        "Fig. 3.10: actuator movement (top) and the pressures it produces at the two zones.",
    )?);
    let stats = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let mx = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let zero = v.iter().filter(|p| **p <= 0.0).count();
        (m, mx, zero)
    };
    let mut tab = Table::new(
        "line_pressure",
        "Pressures under the PRBS movement (Pa)",
        &["zone", "quantity", "mean (Pa)", "max (Pa)", "samples without contact"],
    );
    for (zone, q, v) in [
        ("(−1.25,0)", "mean roll pressure", &e.p_mean),
        ("(0,0)", "neutral-point pressure", &e.p_peak),
    ] {
        let (m, mx, z) = stats(v);
        tab.row(vec![
            zone.into(),
            q.into(),
            Cell::Num(m),
            Cell::Num(mx),
            Cell::Num(z as f64),
        ]);
    }
    s.tables.push(tab);
    s.notes.push(
        "The thesis sees negative pressures in its COMSOL data and clips them (script B.4). cefas' rolling model \
         gives zero pressure without contact and never a negative one; the clip is applied anyway, and is a no-op."
            .into(),
    );
    Ok(Outcome::Done(s))
}

/// One identified model of the sweep.
pub struct IdentifiedModel {
    /// Thesis name (`tf{zone}{p}{z}`).
    pub name: String,
    /// Estimation data set name.
    pub zone: &'static str,
    /// Poles, zeros.
    pub np: usize,
    /// Zeros.
    pub nz: usize,
    /// The estimate.
    pub est: cefas_sysid::TfEstimate,
}

/// The four data sets of script B.4 (estimation/validation at both zones) from one PRBS experiment.
pub struct ZoneData {
    /// data_test, data_val (zone (−1.25,0), mean pressure).
    pub data: (IdData, IdData),
    /// data00_test, data00_val (zone (0,0), peak pressure).
    pub data00: (IdData, IdData),
}

/// Builds the data sets of script B.4: input the stored PRBS `u`, output the clipped pressures.
pub fn zone_data(ctx: &Ctx) -> Result<(ZoneData, RigRun)> {
    let sig = b3_prbs(ctx.cfg.seed)?;
    let rig = Rig::with_params(&ctx.cfg.identification, &ctx.cfg.plant.params()?)?;
    let e = rig.run(&sig.u_applied, sig.ts)?;
    let k = ctx.cfg.identification.estimation_samples;
    let split = |y: &[f64]| -> Result<(IdData, IdData)> {
        let d = clip_negative_outputs(&IdData::siso(y.to_vec(), sig.u.clone(), sig.ts)?);
        Ok((d.slice(0..k)?, d.slice(k..d.len(0))?))
    };
    Ok((
        ZoneData {
            data: split(&e.p_mean)?,
            data00: split(&e.p_peak)?,
        },
        e,
    ))
}

/// `tfest` with the reproduce options (script B.5: EnforceStability).
pub fn tfest_opts(ctx: &Ctx) -> TfestOptions {
    TfestOptions {
        enforce_stability: ctx.cfg.identification.enforce_stability,
        max_iterations: ctx.cfg.identification.max_iterations,
        initial_condition: InitialCondition::Estimate,
        ..TfestOptions::default()
    }
}

/// The name of a model in the thesis' convention `tf{m}{p}{z}`.
pub fn model_name(zone: &str, p: usize, z: usize) -> String {
    if zone == "data00" {
        format!("tf0{p}{z}")
    } else {
        format!("tf{p}{z}")
    }
}

fn fit_label(name: &str, fit: f64) -> String {
    format!("{name} ({fit:.1} %)")
}

fn compare_panel(title: &str, val: &IdData, models: &[&IdentifiedModel], y_label: &str) -> Result<Panel> {
    let ts = val.ts();
    let y = val.y(0, 0);
    let t: Vec<f64> = (0..y.len()).map(|k| k as f64 * ts).collect();
    let mut p = Panel::new(title, "time (s), from the start of the validation data", y_label);
    p.series.push(
        Series::new("validation data", t.clone(), mpa(y))
            .color(plot::GREY)
            .width(3),
    );
    for (i, m) in models.iter().enumerate() {
        let c = compare_tf(&m.est.model, m.est.delay, val, InitialCondition::Estimate, 0)?;
        p.series
            .push(Series::new(fit_label(&m.name, c.metrics.fit), t.clone(), mpa(&c.yhat[0])).color(i));
    }
    p.legend = plot::Legend::UpperRight;
    Ok(p)
}

fn tf_str(tf: &Tf) -> String {
    let poly = |c: &[f64]| {
        let n = c.len();
        c.iter()
            .enumerate()
            .map(|(i, v)| {
                let p = n - 1 - i;
                let v = fmt_num(*v);
                match (p, v.as_str()) {
                    (0, _) => v,
                    (1, "1") => "s".into(),
                    (_, "1") => format!("s^{p}"),
                    (1, _) => format!("{v} s"),
                    _ => format!("{v} s^{p}"),
                }
            })
            .collect::<Vec<_>>()
            .join(" + ")
            .replace("+ -", "− ")
    };
    format!("({}) / ({})", poly(tf.num()), poly(tf.den()))
}

/// The user's data of the scenario's `[data]` (script B.4's layout, [`crate::report::scenario::DataCfg`]) as
/// the four data sets of script B.4: negative pressures clipped to zero, split after `estimation_samples`.
pub fn user_zone_data(ctx: &Ctx) -> Result<Option<ZoneData>> {
    use cefas_sysid::data::{read, Column, Layout};
    let Some(file) = &ctx.cfg.data.file else {
        return Ok(None);
    };
    let layout = |output: usize| Layout {
        outputs: vec![Column::Index(output)],
        inputs: vec![Column::Index(4)],
        time: Some(Column::Index(0)),
        ts: None,
        output_units: vec!["Pa".into()],
        input_units: vec!["V".into()],
    };
    let k = ctx.cfg.identification.estimation_samples;
    let split = |path: &std::path::Path, output: usize| -> Result<(IdData, IdData)> {
        let d = read(path, &layout(output))
            .map_err(|e| anyhow::Error::new(crate::InputError(format!("data file {}: {e}", path.display()))))?;
        let n = d.len(0);
        if n <= k + 10 {
            return Err(anyhow::Error::new(crate::InputError(format!(
                "data file {}: {n} samples, but identification.estimation_samples = {k} leaves fewer than 10 to                  validate",
                path.display()
            ))));
        }
        let d = clip_negative_outputs(&d);
        Ok((d.slice(0..k)?, d.slice(k..n)?))
    };
    let file00 = ctx.cfg.data.file00.as_deref().unwrap_or(file);
    Ok(Some(ZoneData {
        data: split(file, 1)?,
        data00: split(file00, 2)?,
    }))
}

/// Figs. 3.11-3.15 and 5.1, tables 3.4 and 5.1.
pub fn sec_ident(ctx: &Ctx) -> Result<Outcome> {
    let user = user_zone_data(ctx)?;
    let from_user = user.is_some();
    let zd = match user {
        Some(z) => z,
        None => zone_data(ctx)?.0,
    };
    let opts = tfest_opts(ctx);
    let mut s = Section::default();
    if from_user {
        s.text.push(format!(
            "On the user's data: {} (zone (−1.25,0)) and {} (zone (0,0)), script B.4's layout; the figures and \
             tables below are identified from that data, not from cefas' simulated rig.",
            ctx.cfg
                .data
                .file
                .as_deref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            ctx.cfg
                .data
                .file00
                .as_deref()
                .or(ctx.cfg.data.file.as_deref())
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ));
    }
    s.text.push(format!(
        "Script B.4/B.5 on cefas' data: the PRBS experiment of figs. 3.9/3.10 split into {} estimation and {} \
         validation samples per zone (data_test/data_val at (−1.25,0), data00_test/data00_val at (0,0)); input \
         the stored PRBS u (the actuator got −u, as in script B.3); \
         continuous-time transfer functions with the thesis' pole/zero counts by cefas-sysid tfest (SRIVC start, \
         Levenberg-Marquardt on the simulation error, initial state estimated, stability enforced as in B.5). \
         Fit = 100 (1 − ‖y − ŷ‖/‖y − ȳ‖), FPE and MSE on the estimation data (MATLAB definitions).",
        zd.data.0.len(0),
        zd.data.1.len(0)
    ));
    let mut models: Vec<IdentifiedModel> = Vec::new();
    let mut failures = Vec::new();
    let mut biproper = Vec::new();
    for (i, (zone, np, nz)) in B5_MODELS.iter().enumerate() {
        ctx.progress(&format!(
            "identification: {} ({}/{})",
            model_name(zone, *np, *nz),
            i + 1,
            B5_MODELS.len()
        ));
        let est_data = if *zone == "data" { &zd.data.0 } else { &zd.data00.0 };
        // tfest fits strictly proper models: the thesis' biproper tf11/tf011 become tf10/tf010
        let nz = if nz >= np {
            biproper.push(format!(
                "{} → {}",
                model_name(zone, *np, *nz),
                model_name(zone, *np, np - 1)
            ));
            np - 1
        } else {
            *nz
        };
        match tfest(est_data, *np, nz, &opts) {
            Ok(est) => models.push(IdentifiedModel {
                name: model_name(zone, *np, nz),
                zone,
                np: *np,
                nz,
                est,
            }),
            Err(e) => failures.push(format!("{}: {e}", model_name(zone, *np, nz))),
        }
    }
    let by_zone = |z: &str| models.iter().filter(|m| m.zone == z).collect::<Vec<_>>();
    let (m_data, m_data00) = (by_zone("data"), by_zone("data00"));
    // figs. 3.11, 3.12: each zone's models on its own validation data
    let p = compare_panel(
        "Models from data00_test on data00_val (fig. 3.11)",
        &zd.data00.1,
        &m_data00,
        "pressure at (0,0) (MPa)",
    )?;
    s.figures.push(ctx.figure(
        "fig3_11_compare_data00",
        &Figure::single(p),
        "Fig. 3.11: models estimated on data00_test, simulated on data00_val (grey); fits in the legend.",
    )?);
    let p = compare_panel(
        "Models from data_test on data_val (fig. 3.12)",
        &zd.data.1,
        &m_data,
        "pressure at (−1.25,0) (MPa)",
    )?;
    s.figures.push(ctx.figure(
        "fig3_12_compare_data",
        &Figure::single(p),
        "Fig. 3.12: models estimated on data_test, simulated on data_val (grey).",
    )?);
    // figs. 3.13, 3.14: cross-validation on the other zone
    let p = compare_panel(
        "Cross-validation: models from data_test on data00_val (fig. 3.13)",
        &zd.data00.1,
        &m_data,
        "pressure at (0,0) (MPa)",
    )?;
    s.figures.push(ctx.figure(
        "fig3_13_crossval_data",
        &Figure::single(p),
        "Fig. 3.13: models estimated on data_test, validated on the other zone's data (data00_val).",
    )?);
    let p = compare_panel(
        "Cross-validation: models from data00_test on data_val (fig. 3.14)",
        &zd.data.1,
        &m_data00,
        "pressure at (−1.25,0) (MPa)",
    )?;
    s.figures.push(ctx.figure(
        "fig3_14_crossval_data00",
        &Figure::single(p),
        "Fig. 3.14: models estimated on data00_test, validated on data_val.",
    )?);
    // fig. 3.15: the two candidates on both validation sets
    let best: Vec<&IdentifiedModel> = ["tf71", "tf051"]
        .iter()
        .filter_map(|n| models.iter().find(|m| m.name == *n))
        .collect();
    let p1 = compare_panel("Validation using data_val", &zd.data.1, &best, "pressure (MPa)")?;
    let p2 = compare_panel("Validation using data00_val", &zd.data00.1, &best, "pressure (MPa)")?;
    s.figures.push(ctx.figure(
        "fig3_15_best_candidates",
        &Figure::stacked(
            "Cross-validation of the best candidates tf71 and tf051 (fig. 3.15)",
            vec![p1, p2],
        ),
        "Fig. 3.15: tf71 and tf051 on data_val (top) and data00_val (bottom).",
    )?);
    // the sweep table
    let mut sweep = Table::new(
        "identification",
        "All models of script B.5: fit (%) on estimation, own-zone validation and the other zone's validation; \
         MSE and FPE (Pa²) on the estimation data",
        &[
            "model",
            "estimation data",
            "poles",
            "zeros",
            "fit estimation (%)",
            "fit data_val (%)",
            "fit data00_val (%)",
            "MSE",
            "FPE",
            "stable",
            "converged",
        ],
    );
    for m in &models {
        let np = m.est.params.len();
        let fv = compare_tf(&m.est.model, m.est.delay, &zd.data.1, InitialCondition::Estimate, np)?;
        let fv00 = compare_tf(&m.est.model, m.est.delay, &zd.data00.1, InitialCondition::Estimate, np)?;
        sweep.row(vec![
            m.name.clone().into(),
            format!("{}_test", m.zone).into(),
            Cell::Num(m.np as f64),
            Cell::Num(m.nz as f64),
            Cell::Num(m.est.metrics.fit),
            Cell::Num(fv.metrics.fit),
            Cell::Num(fv00.metrics.fit),
            Cell::Num(m.est.metrics.mse),
            Cell::Num(m.est.metrics.fpe),
            if m.est.model.is_stable().unwrap_or(false) {
                "yes"
            } else {
                "no"
            }
            .into(),
            if m.est.converged { "yes" } else { "no" }.into(),
        ]);
    }
    s.tables.push(sweep);
    // table 3.4
    let mut t34 = Table::new(
        "table3_4",
        "Table 3.4: the best candidates, thesis beside cefas (fit to estimation, FPE, MSE on the estimation data; \
         validation fits: the thesis says about 65 % on data_val and 45 % on data00_val for both)",
        &[
            "model",
            "fit estimation (%) thesis",
            "fit estimation (%) cefas",
            "FPE thesis",
            "FPE cefas",
            "MSE thesis",
            "MSE cefas",
            "fit data_val (%) thesis",
            "fit data_val (%) cefas",
            "fit data00_val (%) thesis",
            "fit data00_val (%) cefas",
        ],
    );
    let mut tfs = Table::new(
        "identified_tfs",
        "The identified transfer functions (voltage → pressure in Pa): as printed in the thesis and as cefas \
         estimates them",
        &[
            "model",
            "thesis table",
            "transfer function thesis",
            "transfer function cefas",
            "DC gain thesis (Pa/V)",
            "DC gain cefas (Pa/V)",
        ],
    );
    let printed = thesis_models()?;
    let mut tf_row = |name: &str, table: &str, tf: &Tf| {
        let p = printed.iter().find(|m| m.name == name);
        let dc = |t: &Tf| t.num().last().copied().unwrap_or(f64::NAN) / t.den().last().copied().unwrap_or(f64::NAN);
        tfs.row(vec![
            name.into(),
            table.into(),
            p.map(|m| tf_str(&m.tf)).unwrap_or_default().into(),
            tf_str(tf).into(),
            Cell::Num(p.map(|m| dc(&m.tf)).unwrap_or(f64::NAN)),
            Cell::Num(dc(tf)),
        ]);
    };
    for (name, fit_t, fpe_t, mse_t) in TABLE_3_4 {
        let Some(m) = models.iter().find(|m| m.name == name) else {
            continue;
        };
        let np = m.est.params.len();
        let fv = compare_tf(&m.est.model, m.est.delay, &zd.data.1, InitialCondition::Estimate, np)?;
        let fv00 = compare_tf(&m.est.model, m.est.delay, &zd.data00.1, InitialCondition::Estimate, np)?;
        t34.row(vec![
            name.into(),
            Cell::Num(fit_t),
            Cell::Num(m.est.metrics.fit),
            Cell::Num(fpe_t),
            Cell::Num(m.est.metrics.fpe),
            Cell::Num(mse_t),
            Cell::Num(m.est.metrics.mse),
            Cell::Num(65.0),
            Cell::Num(fv.metrics.fit),
            Cell::Num(45.0),
            Cell::Num(fv00.metrics.fit),
        ]);
        tf_row(name, "3.4", &m.est.model);
    }
    s.tables.push(t34);

    // table 5.1 and fig. 5.1: the full line, voltage -> mean pressure
    ctx.progress("identification: table 5.1 (voltage → pressure)");
    let (t51, fig51, notes51, tf51) = table_5_1(ctx, &opts)?;
    for (name, tf) in &tf51 {
        tf_row(name, "5.1", tf);
    }
    s.tables.push(t51);
    s.tables.push(tfs);
    s.figures.push(fig51);
    s.notes.extend(notes51);
    if !biproper.is_empty() {
        s.notes.push(format!(
            "cefas-sysid's tfest estimates strictly proper models (fewer zeros than poles); the thesis' biproper \
             1-pole/1-zero models are replaced by 1-pole/0-zero models: {}.",
            biproper.join(", ")
        ));
    }
    for f in failures {
        s.notes.push(format!("estimation failed: {f}"));
    }
    s.notes.push(
        "The thesis' numbers come from COMSOL pressures of a sintered sample and cannot be expected from cefas' \
         rolling model; the table puts them side by side so the reader sees both. FPE and MSE are in Pa², so \
         they scale with the square of the pressure level."
            .into(),
    );
    Ok(Outcome::Done(s))
}

/// The three data sets of section 5.1 (input: the applied voltage; output: mean roll pressure, Pa): the B.3
/// PRBS (estimation), a periodic multisine (12 sinusoids, 2 periods of 500 samples, ±10 V) and a
/// non-periodic random binary signal (±1 V, 1000 samples), as script B.3's validation sets.
pub fn line_sets(ctx: &Ctx) -> Result<[IdData; 3]> {
    let sig = b3_prbs(ctx.cfg.seed)?;
    let rig = Rig::with_params(&ctx.cfg.identification, &ctx.cfg.plant.params()?)?;
    let ts = sig.ts;
    let mut rng = ChaCha8Rng::seed_from_u64(ctx.cfg.seed.wrapping_add(1));
    let periodic = multisine(
        &InputOptions {
            period: 500,
            n_periods: 2,
            band: [0.0, 1.0],
            range: [-10.0, 10.0],
        },
        &SineData {
            n_sinusoids: 12,
            n_trials: 15,
            grid_skip: 2,
        },
        &mut rng,
    )?
    .u;
    let nonperiodic = rbs(&InputOptions::new(1000), &mut rng)?;
    let mk = |u: &[f64]| -> Result<IdData> {
        let e = rig.run(u, ts)?;
        Ok(IdData::siso(e.p_mean, e.u_applied, ts)?)
    };
    Ok([mk(&sig.u_applied)?, mk(&periodic)?, mk(&nonperiodic)?])
}

fn table_5_1(ctx: &Ctx, opts: &TfestOptions) -> Result<(Table, FigureRef, Vec<String>, Vec<(&'static str, Tf)>)> {
    let [est, per, nonper] = line_sets(ctx)?;
    let mut tab = Table::new(
        "table5_1",
        "Table 5.1: models of the whole line (voltage → mean pressure) estimated on the PRBS run, fit (%) on the \
         periodic and non-periodic validation data, thesis beside cefas",
        &[
            "model",
            "poles",
            "zeros",
            "fit periodic (%) thesis",
            "fit periodic (%) cefas",
            "fit non-periodic (%) thesis",
            "fit non-periodic (%) cefas",
            "fit estimation (%) cefas",
            "MSE cefas",
            "FPE cefas",
        ],
    );
    let mut fitted = Vec::new();
    let mut notes = Vec::new();
    for (name, np, nz, fp_t, fn_t) in TABLE_5_1 {
        let e = match tfest(&est, np, nz, opts) {
            Ok(e) => e,
            Err(err) => {
                notes.push(format!("{name}: estimation failed: {err}"));
                continue;
            }
        };
        let n_par = e.params.len();
        let cp = compare_tf(&e.model, e.delay, &per, InitialCondition::Estimate, n_par)?;
        let cn = compare_tf(&e.model, e.delay, &nonper, InitialCondition::Estimate, n_par)?;
        tab.row(vec![
            name.into(),
            Cell::Num(np as f64),
            Cell::Num(nz as f64),
            Cell::Num(fp_t),
            Cell::Num(cp.metrics.fit),
            Cell::Num(fn_t),
            Cell::Num(cn.metrics.fit),
            Cell::Num(e.metrics.fit),
            Cell::Num(e.metrics.mse),
            Cell::Num(e.metrics.fpe),
        ]);
        fitted.push((name, e, cp, cn));
    }
    let panel = |title: &str, d: &IdData, which: usize| {
        let t: Vec<f64> = (0..d.len(0)).map(|k| k as f64 * d.ts()).collect();
        let mut p = Panel::new(title, "time (s)", "mean pressure (MPa)");
        p.series.push(
            Series::new("validation data", t.clone(), mpa(d.y(0, 0)))
                .color(plot::GREY)
                .width(3),
        );
        for (i, (name, _, cp, cn)) in fitted.iter().enumerate() {
            let c = if which == 0 { cp } else { cn };
            p.series
                .push(Series::new(fit_label(name, c.metrics.fit), t.clone(), mpa(&c.yhat[0])).color(i));
        }
        p.legend = plot::Legend::LowerRight;
        p
    };
    let fig = Figure::stacked(
        "Performance of tf21_sys and tf71_LA on the line (fig. 5.1)",
        vec![
            panel("Validation using periodic data (multisine)", &per, 0),
            panel("Validation using non-periodic data (random binary)", &nonper, 1),
        ],
    );
    let fref = ctx.figure(
        "fig5_1_line_models",
        &fig,
        "Fig. 5.1: the 2-pole/1-zero and 7-pole/1-zero models of the whole line on the two validation sets.",
    )?;
    notes.push(
        "Section 5.1 (table 5.1): the thesis finds that 2 poles and 1 zero describe its line better than 7 poles; \
         with cefas' line the voltage → pressure map is an integrating actuator followed by a static friction-hill \
         map, so low orders fit as well."
            .into(),
    );
    let tfs = fitted.iter().map(|(n, e, _, _)| (*n, e.model.clone())).collect();
    Ok((tab, fref, notes, tfs))
}
