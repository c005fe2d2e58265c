//! The plants (`cefas_plant::registry`, the actuator, the static and dynamic lines), RL training and
//! evaluation (`cefas_rl` on the study's configurations, `cefas_thesis::study::plants`) and the report
//! (`cefas_thesis::report::run`). Structured results cross as JSON text (their serde form) that the Python
//! layer parses.

use std::path::PathBuf;

use cefas_control::metrics::summarize;
use cefas_lti::Plant;
use cefas_plant::dynamic::{DynamicLine, DynamicLineParams};
use cefas_plant::registry::{self, PlantKind};
use cefas_plant::{Actuator, ActuatorParams, Line, PlantParams};
use cefas_rl::{Policy, RunOptions, StopReason, ThesisEnv, ThesisEvaluator, Trainer};
use cefas_thesis::report::{self, Outcome, ReportOptions};
use cefas_thesis::study::line_control::{run_line_control, LineControlConfig, LineController, LineScenario};
use cefas_thesis::study::plants::{plant_defaults, study_plant, TrainConfig, EVAL_SEED};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{json, Value};

use crate::convert::*;
use crate::dict;
use crate::errors::{self, Error, PyRes};
use crate::model::PyLti;

fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(bv) if bv.is_object() && v.is_object() => merge(bv, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// `defaults` overridden key by key by the JSON object `over` (unknown keys are refused by the types'
/// `deny_unknown_fields`, naming the key).
fn overridden<T: Serialize + DeserializeOwned>(
    krate: &'static str,
    what: &str,
    defaults: &T,
    over: Option<&str>,
) -> PyRes<T> {
    let Some(over) = over else {
        return serde_json::from_value(
            serde_json::to_value(defaults).map_err(|e| Error::input(krate, what, e.to_string()))?,
        )
        .map_err(|e| Error::input(krate, what, e.to_string()));
    };
    let over: Value = serde_json::from_str(over).map_err(|e| Error::input(krate, what, e.to_string()))?;
    let mut base = serde_json::to_value(defaults).map_err(|e| Error::input(krate, what, e.to_string()))?;
    merge(&mut base, over);
    serde_json::from_value(base).map_err(|e| {
        let msg = e.to_string();
        // serde names the key: "unknown field `x`, expected one of ..." / "invalid type ... for key `x`"
        let field = msg.split('`').nth(1).unwrap_or(what).to_string();
        crate::errors::ErrorInfo {
            raised: None,
            krate,
            kind: "input",
            field: Some(field),
            message: format!("{what}: {msg}"),
        }
        .into()
    })
}

fn to_json<T: Serialize>(v: &T) -> PyRes<String> {
    serde_json::to_string(v).map_err(|e| Error::input("thesis", "result", e.to_string()))
}

/// The built-in plants (`cefas_plant::registry::entries`): name, description, input, output, units, time
/// scale and kind.
#[pyfunction]
pub fn plant_entries() -> PyRes<String> {
    let v: Vec<Value> = registry::entries()
        .iter()
        .map(|e| {
            json!({
                "name": e.name, "description": e.description,
                "input": e.input.name, "input_unit": e.input.unit,
                "output": e.output.name, "output_unit": e.output.unit,
                "time_scale_s": e.time_scale_s,
                "kind": match e.kind { PlantKind::Identified(_) => "identified", PlantKind::Line => "line",
                                        PlantKind::DynamicLine => "dynamic_line",
                                        PlantKind::DynamicLinePressure => "dynamic_line_pressure" },
            })
        })
        .collect();
    to_json(&v)
}

/// The linear model a plant's controllers are designed on (`PlantEntry::linear_model`): `(model, u0, y0,
/// note)`.
#[pyfunction]
pub fn plant_linear_model(name: &str) -> PyRes<(PyLti, f64, f64, String)> {
    let m = registry::find(name)?.linear_model()?;
    Ok((PyLti::new(m.tf), m.u0, m.y0, m.note))
}

/// The default parameters of a plant kind as JSON: `"line"` (`PlantParams`: `[rolling]`, `[actuator]`,
/// `[line]`), `"actuator"` (`ActuatorParams`) or `"dynamic_line"` (`DynamicLineParams`).
#[pyfunction]
pub fn plant_default_params(kind: &str) -> PyRes<String> {
    match kind {
        "line" => to_json(&PlantParams::default()),
        "actuator" => to_json(&ActuatorParams::default()),
        "dynamic_line" => to_json(&DynamicLineParams::default()),
        other => Err(Error::input(
            "plant",
            "kind",
            format!("invalid kind = {other:?}: line, actuator or dynamic_line"),
        )),
    }
}

/// The linear actuator's model voltage -> load position (`cefas_plant::Actuator::ss_position`; `reduced`:
/// the reduced actuator), with parameters overriding table 3.2's (`ActuatorParams`, JSON object).
#[pyfunction]
#[pyo3(signature = (params=None, reduced=false))]
pub fn actuator_model(params: Option<&str>, reduced: bool) -> PyRes<PyLti> {
    let p: ActuatorParams = overridden("plant", "actuator", &ActuatorParams::default(), params)?;
    let act = if reduced {
        Actuator::reduced(&p)?
    } else {
        Actuator::full(&p)?
    };
    Ok(PyLti::new(act.ss_position()?))
}

fn build_plant(name: &str, params: Option<&str>) -> PyRes<Box<dyn Plant>> {
    let e = registry::find(name)?;
    Ok(match (e.kind, params) {
        (_, None) => e.build()?,
        (PlantKind::Line, Some(p)) => Box::new(Line::new(&overridden(
            "plant",
            "params",
            &PlantParams::default(),
            Some(p),
        )?)?),
        (PlantKind::DynamicLine, Some(p)) => Box::new(DynamicLine::new(overridden(
            "plant",
            "params",
            &DynamicLineParams::default(),
            Some(p),
        )?)?),
        (PlantKind::DynamicLinePressure, Some(_)) => e.build()?,
        (PlantKind::Identified(_), Some(_)) => {
            return Err(Error::input(
                "plant",
                "params",
                format!("{name} is an identified model: it has no parameters"),
            ))
        }
    })
}

/// Simulates a registry plant open loop (`cefas_lti::Plant::step`, input held over each sample): `u[input, k]`
/// applied over `[k dt, (k + 1) dt)`, parameters overriding the defaults for the line and the dynamic line.
/// Returns `(t, y[output, k], output_names)` with `N + 1` samples from `t = 0`.
#[pyfunction]
#[pyo3(signature = (name, u, dt, params=None))]
pub fn plant_simulate<'py>(
    py: Python<'py>,
    name: &str,
    u: PyReadonlyArray2<'_, f64>,
    dt: f64,
    params: Option<&str>,
) -> PyRes<(Bound<'py, PyAny>, Bound<'py, PyAny>, Vec<String>)> {
    let u = rows_in(&u);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::input(
            "plant",
            "dt",
            format!("invalid dt = {dt}: must be positive"),
        ));
    }
    let (name, params) = (name.to_string(), params.map(str::to_string));
    // the plant is built and stepped on this thread without the GIL (a boxed plant is not Send)
    let (t, y, names) = py.detach(move || -> PyRes<(Vec<f64>, Vec<Vec<f64>>, Vec<String>)> {
        let mut plant = build_plant(&name, params.as_deref())?;
        if u.len() != plant.n_inputs() {
            return Err(Error::input(
                "plant",
                "u",
                format!("{name} has {} input(s), u has {} row(s)", plant.n_inputs(), u.len()),
            ));
        }
        let n = u.first().map_or(0, |r| r.len());
        let p = plant.n_outputs();
        plant.reset(None)?;
        let mut y = vec![vec![0.0; n + 1]; p];
        let mut t = vec![0.0; n + 1];
        let mut yk = vec![0.0; p];
        let mut uk = vec![0.0; u.len()];
        plant.output(&mut yk);
        for i in 0..p {
            y[i][0] = yk[i];
        }
        for k in 0..n {
            for (j, row) in u.iter().enumerate() {
                uk[j] = row[k];
            }
            plant.step(&uk, dt)?;
            plant.output(&mut yk);
            t[k + 1] = plant.time();
            for i in 0..p {
                y[i][k + 1] = yk[i];
            }
        }
        Ok((t, y, plant.output_names()))
    })?;
    Ok((vec_out(py, t).into_any(), rows_out(py, &y).into_any(), names))
}

/// A training configuration: the plant's defaults (`cefas_thesis::study::plants::plant_defaults`) overridden
/// by a JSON object with the keys of `config.json` (`seed`, `env`, `agent`, `train`).
#[pyfunction]
#[pyo3(signature = (plant, overrides=None))]
pub fn train_config(plant: &str, overrides: Option<&str>) -> PyRes<String> {
    study_plant(plant).map_err(errors::thesis)?;
    let c: TrainConfig = overridden("rl", "config", &plant_defaults(plant), overrides)?;
    to_json(&c)
}

/// Trains the DDPG (or TD3) agent as `cefas train` does (`cefas_rl::Trainer` on `ThesisEnv` over the study
/// plant, evaluator every `train.eval_every` episodes, best policy delivered), without files unless `out` is
/// given. Returns JSON: `config`, `log` (one record per episode), `stop_reason`, `policy` (the delivered actor),
/// `policy_checksum`, `weights_checksum`, `best_episode`, `evaluation` (the delivered policy on `eval_references`
/// seeded references).
#[pyfunction]
#[pyo3(signature = (config, out=None, eval_references=20))]
pub fn train(py: Python<'_>, config: &str, out: Option<PathBuf>, eval_references: usize) -> PyRes<String> {
    let c: TrainConfig = serde_json::from_str(config).map_err(|e| Error::input("rl", "config", e.to_string()))?;
    c.validate().map_err(errors::thesis)?;
    py.detach(|| -> PyRes<String> {
        let plant = || {
            study_plant(&c.plant)
                .map_err(errors::thesis)?
                .build()
                .map_err(Error::from)
        };
        let env = ThesisEnv::new(plant()?, c.env.clone())?;
        let mut t = Trainer::new(env, c.agent.clone(), c.train.clone(), c.seed)?;
        t.set_evaluator(Box::new(ThesisEvaluator::new(
            plant()?,
            c.env.clone(),
            c.train.eval_references.max(1),
            c.train.eval_seed,
        )?));
        if let Some(dir) = &out {
            std::fs::create_dir_all(dir).map_err(|e| Error::input("rl", "out", format!("{}: {e}", dir.display())))?;
        }
        let reason = t.train(&RunOptions {
            out_dir: out.clone(),
            progress: false,
            episode_budget: None,
        })?;
        let policy = t.selected_policy();
        let eval =
            ThesisEvaluator::new(plant()?, c.env.clone(), eval_references.max(1), EVAL_SEED)?.metrics(&policy)?;
        to_json(&json!({
            "config": c,
            "log": t.log,
            "stop_reason": match reason {
                StopReason::AverageReward(_) => "average_reward",
                StopReason::MaxEpisodes => "max_episodes",
                _ => "budget",
            },
            "total_steps": t.total_steps,
            "policy": policy,
            "policy_checksum": format!("{:016x}", policy.checksum()),
            "weights_checksum": format!("{:016x}", t.agent.checksum()),
            "best_episode": t.best.as_ref().map(|b| b.episode),
            "evaluation": { "summary": summarize(&eval), "rollouts": eval },
        }))
    })
}

/// Evaluates a policy (the JSON of `policy.json` or of a training result's `policy`) on a study plant in that
/// plant's evaluation loop (`cefas_rl::ThesisEvaluator`: `references` seeded random references): JSON with
/// `summary` and `rollouts` (`cefas_control::metrics`).
#[pyfunction]
#[pyo3(signature = (policy, plant, references=20, seed=EVAL_SEED, env=None))]
pub fn evaluate(
    py: Python<'_>,
    policy: &str,
    plant: &str,
    references: usize,
    seed: u64,
    env: Option<&str>,
) -> PyRes<String> {
    let policy: Policy = serde_json::from_str(policy).map_err(|e| Error::input("rl", "policy", e.to_string()))?;
    policy.validate()?;
    let defaults = plant_defaults(plant).env;
    let env = overridden("rl", "env", &defaults, env)?;
    py.detach(|| -> PyRes<String> {
        let p = study_plant(plant).map_err(errors::thesis)?.build()?;
        let m = ThesisEvaluator::new(p, env, references.max(1), seed)?.metrics(&policy)?;
        to_json(&json!({ "summary": summarize(&m), "rollouts": m }))
    })
}

/// Pressure and gap temperature together on the dynamic line, as `cefas control line` runs it
/// (`cefas_thesis::study::line_control::run_line_control`): `controller` `pid`, `lqg`, `mpc` or `rl`, `scenario`
/// one of the five; `config` a JSON object over `LineControlConfig`'s defaults (the keys of `--config`) and
/// `params` one over the dynamic line's parameters (the keys of `--params`), both refused on an unknown key.
/// Returns the run as JSON, trajectories included.
#[pyfunction]
#[pyo3(signature = (controller, scenario, config=None, params=None))]
pub fn control_line(
    py: Python<'_>,
    controller: &str,
    scenario: &str,
    config: Option<&str>,
    params: Option<&str>,
) -> PyRes<String> {
    let c = LineController::parse(controller).map_err(errors::thesis)?;
    let s = LineScenario::parse(scenario).map_err(errors::thesis)?;
    let cfg: LineControlConfig = overridden("thesis", "config", &LineControlConfig::default(), config)?;
    cfg.validate().map_err(errors::thesis)?;
    let p: DynamicLineParams = overridden("plant", "params", &DynamicLineParams::default(), params)?;
    p.validate()?;
    py.detach(|| -> PyRes<String> {
        let r = run_line_control(p, &cfg, c, s).map_err(errors::thesis)?;
        to_json(&r)
    })
}

/// Reproduces the thesis report into `out` (`cefas_thesis::report::run`, what `cefas reproduce` runs):
/// `scenario` a scenario TOML file, `quick` the shorter scenario, `only` section ids. Returns the index path
/// and one dict per section (`id`, `title`, `status`, `detail`, `seconds`).
#[pyfunction]
#[pyo3(signature = (out, scenario=None, quick=false, only=vec![]))]
pub fn reproduce<'py>(
    py: Python<'py>,
    out: PathBuf,
    scenario: Option<PathBuf>,
    quick: bool,
    only: Vec<String>,
) -> PyRes<(String, Vec<Bound<'py, PyDict>>)> {
    let cfg = match &scenario {
        Some(p) => report::read_scenario(p).map_err(errors::thesis)?,
        None => report::Config::default(),
    };
    let opts = ReportOptions {
        out,
        quick,
        only,
        progress: false,
    };
    let run = py.detach(|| report::run(cfg, &opts)).map_err(errors::thesis)?;
    let mut sections = vec![];
    for e in &run.entries {
        let (status, detail) = match &e.outcome {
            Outcome::Done(_) => ("computed", String::new()),
            Outcome::Pending(w) => ("pending", w.clone()),
            Outcome::Failed(w) => ("failed", w.clone()),
        };
        sections.push(dict!(py, {
            "id" => e.id.clone(), "title" => e.title.clone(), "status" => status, "detail" => detail,
            "seconds" => e.seconds,
        }));
    }
    Ok((run.index.display().to_string(), sections))
}
