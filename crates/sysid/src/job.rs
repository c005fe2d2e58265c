//! An identification job as the command line and its `--config` file describe it ([`IdentifySpec`]): which
//! columns of which file, preprocessing, estimation and validation ranges, the method and its orders; and the
//! pieces `cefas identify` runs: [`prepare`] (read, preprocess, split, refuse degenerate data) and [`run_mimo`]
//! (multi-input/multi-output `tfest` or N4SID with the fit of every output). Results are data
//! ([`MimoReport`]); the binary prints them.

use std::ops::Range;
use std::path::Path;

use cefas_lti::model_file::model_to_value;
use cefas_lti::Model;
use serde::{Deserialize, Serialize};

use crate::data::{read, Column, Layout};
use crate::error::{Result, SysidError};
use crate::mimo::{compare_mimo_tf, tfest_mimo, Denominator, MimoDelay, MimoTfestOptions};
use crate::n4sid::{compare_ss, n4sid_select, N4sidOptions, OrderSelection, SubspaceMethod};
use crate::preprocess::{clip_negative_outputs, detrend, Detrend};
use crate::tfest::{Delay, InitialCondition, TfestOptions};
use crate::IdData;

/// Every setting of an identification; the TOML form of `cefas identify --config FILE` (unknown keys are
/// errors). Flags given on the command line win over the file ([`IdentifySpec::or`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifySpec {
    /// Input columns (names or 0-based indices).
    #[serde(default)]
    pub inputs: Vec<String>,
    /// Output columns.
    #[serde(default)]
    pub outputs: Vec<String>,
    /// Time column (uniform; gives the sample time).
    pub time: Option<String>,
    /// Sample time in seconds (required without a time column).
    pub ts: Option<f64>,
    /// `N` samples for every pair, `auto` (searched per pair) or `auto-shared` (one per output).
    pub delay: Option<String>,
    /// Largest delay tried by `auto` (default 10).
    pub max_delay: Option<usize>,
    /// `mean`, `linear` or `none`.
    pub detrend: Option<String>,
    /// Replace negative outputs by zero.
    pub clip_negative: Option<bool>,
    /// Estimation samples `A..B` (0-based, end exclusive).
    pub estimation: Option<String>,
    /// Validation samples `A..B`.
    pub validation: Option<String>,
    /// Reflect unstable poles during estimation.
    pub enforce_stability: Option<bool>,
    /// Start simulations from zero state.
    pub zero_initial_state: Option<bool>,
    /// Number of poles (tfest).
    pub np: Option<usize>,
    /// Number of zeros (tfest, default 0).
    pub nz: Option<usize>,
    /// `tfest` (default) or `n4sid`.
    pub method: Option<String>,
    /// `separate` (default) or `common` denominators of a multi-input tfest.
    pub denominator: Option<String>,
    /// N4SID order: a number, `gap` (default) or `aic`.
    pub order: Option<String>,
    /// N4SID block rows (default 15).
    pub block_rows: Option<usize>,
}

impl IdentifySpec {
    /// `self` with every unset field taken from `base` (lists: `self`'s when non-empty).
    pub fn or(self, base: IdentifySpec) -> IdentifySpec {
        let list = |a: Vec<String>, b: Vec<String>| if a.is_empty() { b } else { a };
        IdentifySpec {
            inputs: list(self.inputs, base.inputs),
            outputs: list(self.outputs, base.outputs),
            time: self.time.or(base.time),
            ts: self.ts.or(base.ts),
            delay: self.delay.or(base.delay),
            max_delay: self.max_delay.or(base.max_delay),
            detrend: self.detrend.or(base.detrend),
            clip_negative: self.clip_negative.or(base.clip_negative),
            estimation: self.estimation.or(base.estimation),
            validation: self.validation.or(base.validation),
            enforce_stability: self.enforce_stability.or(base.enforce_stability),
            zero_initial_state: self.zero_initial_state.or(base.zero_initial_state),
            np: self.np.or(base.np),
            nz: self.nz.or(base.nz),
            method: self.method.or(base.method),
            denominator: self.denominator.or(base.denominator),
            order: self.order.or(base.order),
            block_rows: self.block_rows.or(base.block_rows),
        }
    }

    /// Whether the job is multi-input or multi-output, or uses N4SID (then [`run_mimo`] runs it).
    pub fn is_mimo(&self) -> bool {
        self.inputs.len() > 1 || self.outputs.len() > 1 || self.method.as_deref().is_some_and(|m| m != "tfest")
    }

    /// The tfest options (delay of a SISO estimate; `auto-shared` is the per-pair search for SISO data); checks
    /// the names of `method` and `denominator`.
    pub fn tfest_options(&self) -> Result<TfestOptions> {
        if let Some(d) = self
            .denominator
            .as_deref()
            .filter(|d| !["separate", "common"].contains(d))
        {
            return Err(SysidError::param("denominator", d, "expected separate or common"));
        }
        if let Some(m) = self.method.as_deref().filter(|m| !["tfest", "n4sid"].contains(m)) {
            return Err(SysidError::param("method", m, "expected tfest or n4sid"));
        }
        let max = self.max_delay.unwrap_or(10);
        let delay = match self.delay.as_deref().unwrap_or("0") {
            "auto" | "auto-shared" => Delay::Search { max },
            s => Delay::Fixed(
                s.trim()
                    .parse()
                    .map_err(|_| SysidError::param("delay", s, "expected a number of samples, auto or auto-shared"))?,
            ),
        };
        Ok(TfestOptions {
            delay,
            enforce_stability: self.enforce_stability.unwrap_or(false),
            initial_condition: if self.zero_initial_state.unwrap_or(false) {
                InitialCondition::Zero
            } else {
                InitialCondition::Estimate
            },
            ..TfestOptions::default()
        })
    }
}

/// Parses a sample range `A..B` (either end may be omitted) within `0..n`.
pub fn parse_range(s: &str, n: usize, field: &str) -> Result<Range<usize>> {
    let bad = || SysidError::param(field, s, format!("expected A..B with 0 <= A < B <= {n}"));
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let parse = |x: &str, d: usize| {
        if x.trim().is_empty() {
            Ok(d)
        } else {
            x.trim().parse().map_err(|_| bad())
        }
    };
    let (a, b) = (parse(a, 0)?, parse(b, n)?);
    if a >= b || b > n {
        return Err(bad());
    }
    Ok(a..b)
}

/// Parses a pole-count range `A..B` (inclusive) with `1 <= A <= B <= 20`.
pub fn parse_poles(s: &str) -> Result<std::ops::RangeInclusive<usize>> {
    let bad = || SysidError::param("poles", s, "expected A..B with 1 <= A <= B <= 20");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    match (a.trim().parse::<usize>(), b.trim().parse::<usize>()) {
        (Ok(a), Ok(b)) if a >= 1 && a <= b && b <= 20 => Ok(a..=b),
        _ => Err(bad()),
    }
}

/// A SISO estimate with its validation (`cefas identify` with one input and one output).
pub struct SisoReport {
    /// The estimate on the estimation data.
    pub estimate: crate::TfEstimate,
    /// Its comparison with the validation data (when a range was given).
    pub validation: Option<crate::compare::Comparison>,
    /// Sample time (s).
    pub ts: f64,
}

/// Runs `tfest` with the spec's orders on prepared SISO data and compares the model with the validation data.
pub fn run_siso(p: &Prepared, spec: &IdentifySpec) -> Result<SisoReport> {
    let np = spec
        .np
        .ok_or_else(|| SysidError::param("np", "none", "give --np P (number of poles)"))?;
    let e = crate::tfest::tfest(&p.est, np, spec.nz.unwrap_or(0), &p.opts)?;
    let n_par = e.params.len();
    let validation = p
        .val
        .as_ref()
        .map(|v| crate::compare::compare_tf(&e.model, e.delay, v, p.opts.initial_condition, n_par))
        .transpose()?;
    Ok(SisoReport {
        estimate: e,
        validation,
        ts: p.all.ts(),
    })
}

impl SisoReport {
    /// The JSON document: model file form, delay, fits, criteria, parameters with standard errors, iterations
    /// and the cost per delay tried (non-finite figures named, `cefas_lti::export::json_f64`).
    pub fn json(&self) -> serde_json::Value {
        use cefas_lti::export::{json_f64 as jf, json_vec};
        let e = &self.estimate;
        serde_json::json!({
            "model": model_to_value(&Model::Tf(e.model.clone())),
            "delay": e.delay,
            "delay_s": jf(e.delay as f64 * self.ts),
            "fit_estimation": jf(e.metrics.fit),
            "fit_validation": self.validation.as_ref().map(|v| jf(v.metrics.fit)),
            "mse": jf(e.metrics.mse),
            "fpe": jf(e.metrics.fpe),
            "aic": jf(e.metrics.aic),
            "bic": jf(e.metrics.bic),
            "params": json_vec(&e.params),
            "std_errors": json_vec(&e.std_errors),
            "noise_variance": jf(e.noise_variance),
            "iterations": e.iterations,
            "delay_costs": e.delay_costs.iter().map(|(d, c)| serde_json::json!([d, jf(*c)])).collect::<Vec<_>>(),
        })
    }

    /// Plain text ([`siso_text`]).
    pub fn text(&self) -> String {
        siso_text(&self.estimate, self.validation.as_ref(), self.ts)
    }
}

/// Plain-text lines of a SISO estimate (model, delay, fits, criteria, parameters with standard errors).
pub fn siso_text(e: &crate::TfEstimate, val: Option<&crate::compare::Comparison>, ts: f64) -> String {
    let vt = val.map_or("(no --validation range)".into(), |v| format!("{:.2} %", v.metrics.fit));
    let m = &e.metrics;
    let mut s = format!(
        "model: {}\ndelay: {} samples ({} s)\n",
        e.model,
        e.delay,
        e.delay as f64 * ts
    );
    s += &format!("fit_estimation: {:.2} %\nfit_validation: {vt}\n", m.fit);
    s += &format!("mse: {:.6e}\nfpe: {:.6e}\naic: {:.4}\n", m.mse, m.fpe, m.aic);
    s += "parameters [a1..an, b0..bm] ± standard error:\n";
    for (v, se) in e.params.iter().zip(&e.std_errors) {
        s += &format!("  {v:.6e} ± {se:.3e}\n");
    }
    s
}

/// Data ready for estimation.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Estimation data.
    pub est: IdData,
    /// Validation data (when a range was given).
    pub val: Option<IdData>,
    /// All data after preprocessing.
    pub all: IdData,
    /// tfest options from the spec.
    pub opts: TfestOptions,
}

/// Reads `path` with the spec's columns, preprocesses, splits into estimation and validation data and refuses
/// a constant channel in either ([`IdData::check_excitation`]).
pub fn prepare(path: &Path, spec: &IdentifySpec) -> Result<Prepared> {
    if spec.inputs.is_empty() {
        return Err(SysidError::param("input", "none", "give at least one input column"));
    }
    if spec.outputs.is_empty() {
        return Err(SysidError::param("output", "none", "give at least one output column"));
    }
    let layout = Layout {
        outputs: spec.outputs.iter().map(|s| Column::parse(s)).collect(),
        inputs: spec.inputs.iter().map(|s| Column::parse(s)).collect(),
        time: spec.time.as_deref().map(Column::parse),
        ts: spec.ts,
        ..Layout::default()
    };
    let mut data = read(path, &layout)?;
    if spec.clip_negative.unwrap_or(false) {
        data = clip_negative_outputs(&data);
    }
    match spec.detrend.as_deref() {
        None | Some("none") => {}
        Some("mean") => data = detrend(&data, Detrend::Mean),
        Some("linear") => data = detrend(&data, Detrend::Linear),
        Some(o) => return Err(SysidError::param("detrend", o, "expected mean, linear or none")),
    }
    let n = data.len(0);
    let val_range = spec
        .validation
        .as_deref()
        .map(|s| parse_range(s, n, "validation"))
        .transpose()?;
    let est_range = match (&spec.estimation, &val_range) {
        (Some(s), _) => parse_range(s, n, "estimation")?,
        (None, Some(v)) if v.start > 0 => 0..v.start,
        _ => 0..n,
    };
    let est = data.slice(est_range)?;
    est.check_excitation()?;
    let val = val_range.map(|r| data.slice(r)).transpose()?;
    if let Some(v) = &val {
        v.check_excitation()?;
    }
    Ok(Prepared {
        opts: spec.tfest_options()?,
        est,
        val,
        all: data,
    })
}

/// Figures of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputReport {
    /// Output channel name.
    pub name: String,
    /// Fit (%) on the estimation data.
    pub fit_estimation: f64,
    /// Fit (%) on the validation data.
    pub fit_validation: Option<f64>,
    /// Mean squared error on the estimation data.
    pub mse: f64,
    /// Final prediction error.
    pub fpe: f64,
    /// Raw AIC.
    pub aic: f64,
}

/// One input-output pair of a multi-input tfest.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairReport {
    /// Output name.
    pub output: String,
    /// Input name.
    pub input: String,
    /// The model file form (`{"tf": ..., "ts": null}`).
    pub model: serde_json::Value,
    /// Delay in samples.
    pub delay: usize,
    /// Delay in seconds.
    pub delay_s: f64,
}

/// The result of [`run_mimo`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MimoReport {
    /// `tfest` or `n4sid`.
    pub method: String,
    /// tfest: the pair models (empty for N4SID).
    pub pairs: Vec<PairReport>,
    /// N4SID: the model file form of the discrete state-space model.
    pub model: Option<serde_json::Value>,
    /// N4SID: the order used, the singular values and the criterion per order tried.
    pub order: Option<usize>,
    /// N4SID singular values.
    pub singular_values: Vec<f64>,
    /// N4SID `(order, AIC)` per order tried (`order = "aic"`).
    pub criterion: Vec<(usize, f64)>,
    /// Figures per output.
    pub outputs: Vec<OutputReport>,
}

/// Runs a multi-input/multi-output (or N4SID) identification on prepared data.
pub fn run_mimo(p: &Prepared, spec: &IdentifySpec) -> Result<MimoReport> {
    let names = p.est.output_names.clone();
    let report = |m: &crate::FitMetrics, v: Option<f64>, i: usize| OutputReport {
        name: names[i].clone(),
        fit_estimation: m.fit,
        fit_validation: v,
        mse: m.mse,
        fpe: m.fpe,
        aic: m.aic,
    };
    match spec.method.as_deref().unwrap_or("tfest") {
        "tfest" => {
            let np = spec
                .np
                .ok_or_else(|| SysidError::param("np", "none", "give the number of poles"))?;
            let max = spec.max_delay.unwrap_or(10);
            let delay = match spec.delay.as_deref().unwrap_or("0") {
                "auto" => MimoDelay::SearchSeparate { max },
                "auto-shared" => MimoDelay::SearchShared { max },
                _ => match p.opts.delay {
                    Delay::Fixed(d) => MimoDelay::Fixed(vec![vec![d; p.est.n_inputs()]; p.est.n_outputs()]),
                    Delay::Search { max } => MimoDelay::SearchSeparate { max },
                },
            };
            let denominator = match spec.denominator.as_deref().unwrap_or("separate") {
                "separate" => Denominator::Separate,
                "common" => Denominator::Common,
                o => return Err(SysidError::param("denominator", o, "expected separate or common")),
            };
            let opts = MimoTfestOptions {
                denominator,
                delay,
                base: p.opts.clone(),
            };
            let e = tfest_mimo(&p.est, np, spec.nz.unwrap_or(0), &opts)?;
            let val = p
                .val
                .as_ref()
                .map(|v| compare_mimo_tf(&e, v, opts.base.initial_condition))
                .transpose()?;
            let mut pairs = vec![];
            for (i, o) in e.outputs.iter().enumerate() {
                for (j, pm) in o.pairs.iter().enumerate() {
                    pairs.push(PairReport {
                        output: names[i].clone(),
                        input: p.est.input_names[j].clone(),
                        model: model_to_value(&Model::Tf(pm.model.clone())),
                        delay: pm.delay,
                        delay_s: pm.delay as f64 * e.ts,
                    });
                }
            }
            let outputs = (0..e.outputs.len())
                .map(|i| report(&e.outputs[i].metrics, val.as_ref().map(|v| v[i].metrics.fit), i))
                .collect();
            Ok(MimoReport {
                method: "tfest".into(),
                pairs,
                model: None,
                order: None,
                singular_values: vec![],
                criterion: vec![],
                outputs,
            })
        }
        "n4sid" => {
            let sel = match spec.order.as_deref().unwrap_or("gap") {
                "gap" => OrderSelection::Gap,
                "aic" => OrderSelection::Aic {
                    max_order: spec.block_rows.unwrap_or(15).saturating_sub(1).min(10),
                },
                s => OrderSelection::Fixed(
                    s.trim()
                        .parse()
                        .map_err(|_| SysidError::param("order", s, "expected a number, gap or aic"))?,
                ),
            };
            let opts = N4sidOptions {
                block_rows: spec.block_rows.unwrap_or(15),
                method: SubspaceMethod::N4sid,
                ..N4sidOptions::default()
            };
            let r = n4sid_select(&p.est, &opts, sel)?;
            let val = p.val.as_ref().map(|v| compare_ss(&r.result.model, v)).transpose()?;
            let outputs = (0..r.per_output.len())
                .map(|i| report(&r.per_output[i], val.as_ref().map(|v| v[i].metrics.fit), i))
                .collect();
            Ok(MimoReport {
                method: "n4sid".into(),
                pairs: vec![],
                model: Some(model_to_value(&Model::Ss(r.result.model.clone()))),
                order: Some(r.result.order),
                singular_values: r.result.singular_values.clone(),
                criterion: r.criterion,
                outputs,
            })
        }
        o => Err(SysidError::param("method", o, "expected tfest or n4sid")),
    }
}

impl MimoReport {
    /// Plain-text lines of the report (one model per pair or the state-space order, and the figures per output).
    pub fn text(&self) -> String {
        let mut s = String::new();
        if let (Some(n), true) = (self.order, self.method == "n4sid") {
            s += &format!("method: n4sid, order {n}\n");
        }
        for p in &self.pairs {
            let tf = &p.model["tf"];
            s += &format!(
                "{} <- {}: num {} den {} delay {} samples ({} s)\n",
                p.output, p.input, tf["num"], tf["den"], p.delay, p.delay_s
            );
        }
        for o in &self.outputs {
            let v = o
                .fit_validation
                .map_or("(no --validation range)".to_string(), |f| format!("{f:.2} %"));
            s += &format!(
                "{}: fit_estimation {:.2} %, fit_validation {v}, mse {:.6e}, aic {:.4}\n",
                o.name, o.fit_estimation, o.mse, o.aic
            );
        }
        s
    }
}
