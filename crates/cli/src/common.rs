//! Pieces every subcommand shares: the `--config`/`--json` flags, input errors (exit code 2), JSON helpers.
#![allow(dead_code)] // shared helpers; some subcommands use only a few

use std::path::{Path, PathBuf};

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
