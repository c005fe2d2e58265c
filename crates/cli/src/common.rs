//! Pieces every subcommand shares: the `--config`/`--json` flags, input errors (exit code 2), JSON helpers.

use std::path::{Path, PathBuf};

use cefas_lti::{linalg, Mat};
use cefas_plant::params::PlantParams;

use serde_json::Value;

/// Flags every subcommand takes.
#[derive(Debug, Clone, clap::Args, Default)]
pub struct CommonArgs {
    /// TOML scenario file whose keys override the defaults of this subcommand (unknown keys are an error).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Print machine-readable JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// An error in what the user gave (file, option, value): printed as `error: ...` with exit code 2.
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Builds an input error (exit code 2) as an `anyhow::Error`.
pub fn input_error(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(InputError(msg.into()))
}

/// Reads a model file; any problem is an input error naming the file and the field.
pub fn read_model(path: &Path) -> anyhow::Result<cefas_lti::Model> {
    cefas_lti::model_file::read_model(path).map_err(|e| input_error(format!("{}: {e}", path.display())))
}

/// Reads and parses a TOML scenario into `T` (which should `#[serde(deny_unknown_fields)]`); errors name the key.
pub fn read_config<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let s = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("cannot read config {}: {e}", path.display())))?;
    toml::from_str(&s).map_err(|e| input_error(format!("config {}: {e}", path.display())))
}

/// A float as JSON: non-finite values become `null`.
pub fn jf(x: f64) -> Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        Value::Null
    }
}

/// Complex numbers as `[re, im]` pairs.
pub fn jc(v: &[cefas_lti::C64]) -> Value {
    Value::Array(v.iter().map(|c| serde_json::json!([jf(c.re), jf(c.im)])).collect())
}

/// Replaces every non-finite number in a JSON tree by `null` (serde_json already writes NaN as null; this is
/// for values built by hand).
pub fn sanitize(v: Value) -> Value {
    match v {
        Value::Array(a) => Value::Array(a.into_iter().map(sanitize).collect()),
        Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, sanitize(v))).collect()),
        other => other,
    }
}

/// Prints JSON, pretty.
pub fn print_json(v: &Value) {
    println!("{}", serde_json::to_string_pretty(v).unwrap_or_else(|_| "null".into()));
}

/// Reads a JSON problem file.
pub fn read_problem(path: &Path) -> anyhow::Result<serde_json::Map<String, Value>> {
    let s = std::fs::read_to_string(path).map_err(|e| input_error(format!("cannot read {}: {e}", path.display())))?;
    let v: Value =
        serde_json::from_str(&s).map_err(|e| input_error(format!("{}: invalid JSON: {e}", path.display())))?;
    match v {
        Value::Object(o) => Ok(o),
        _ => Err(input_error(format!(
            "{}: expected a JSON object with matrix fields",
            path.display()
        ))),
    }
}

/// A matrix field: nested lists (row-major) or a number (1x1).
pub fn field_mat(o: &serde_json::Map<String, Value>, key: &str, path: &Path) -> anyhow::Result<Option<Mat>> {
    let Some(v) = o.get(key) else { return Ok(None) };
    let bad = |why: String| input_error(format!("{}: field \"{key}\": {why}", path.display()));
    if let Some(x) = v.as_f64() {
        if !x.is_finite() {
            return Err(bad("not a finite number".into()));
        }
        return Ok(Some(linalg::diag(&[x])));
    }
    let rows = v
        .as_array()
        .ok_or_else(|| bad("expected a matrix (list of rows) or a number".into()))?;
    let mut out = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array().ok_or_else(|| bad(format!("row {i} is not a list")))?;
        let mut row = Vec::with_capacity(r.len());
        for (j, x) in r.iter().enumerate() {
            row.push(
                x.as_f64()
                    .ok_or_else(|| bad(format!("entry [{i}][{j}] is not a number")))?,
            );
        }
        out.push(row);
    }
    if out.is_empty() {
        return Err(bad("empty matrix".into()));
    }
    linalg::from_rows(key, &out).map(Some).map_err(|e| bad(e.to_string()))
}

pub fn require(m: Option<Mat>, key: &str, path: &Path) -> anyhow::Result<Mat> {
    m.ok_or_else(|| input_error(format!("{}: missing field \"{key}\"", path.display())))
}

/// Loads the plant parameters from `--params` or `--config` (the same TOML form); errors exit with code 2.
pub fn load_params(common: &CommonArgs, params: &Option<PathBuf>) -> anyhow::Result<PlantParams> {
    let path = match (params, &common.config) {
        (Some(_), Some(_)) => return Err(input_error("give either --params or --config, not both")),
        (Some(p), None) | (None, Some(p)) => p,
        (None, None) => return Ok(PlantParams::default()),
    };
    PlantParams::from_file(path).map_err(|e| input_error(e.to_string()))
}

/// JSON of a tracking summary (`cefas train`'s `summary.json`, `cefas evaluate`).
pub fn summary_json(s: &cefas_control::TrackingSummary) -> Value {
    serde_json::json!({
        "references": s.n,
        "terminations": s.terminations,
        "mean_steady_state_error_pct": jf(s.mean_steady_state_error_pct),
        "max_steady_state_error_pct": jf(s.max_steady_state_error_pct),
        "mean_iae": jf(s.mean_iae),
        "mean_overshoot_pct": jf(s.mean_overshoot_pct),
        "mean_settling_time_s": jf(s.mean_settling_time),
        "settled": s.settled,
    })
}
