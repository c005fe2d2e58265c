//! The LTI model file form used by every `cefas` command that reads a model:
//!
//! ```json
//! {"tf":  {"num": [1, 2], "den": [1, 3, 2]}, "ts": null}
//! {"ss":  {"a": [[..]], "b": [[..]], "c": [[..]], "d": [[..]]}, "ts": 0.1}
//! {"zpk": {"z": [[re, im], ..], "p": [[re, im], ..], "k": 2.0}, "ts": null}
//! ```
//!
//! Coefficients are in descending powers, matrices row-major; `ts` absent or `null` means continuous time.
//! Errors name the offending field (`tf.den[2]`, `ss.b`, ...).

use serde_json::{json, Map, Value};

use crate::convert::Model;
use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::{Ss, Tf, Zpk, C64};

fn err(field: &str, msg: impl std::fmt::Display) -> LtiError {
    LtiError::Parse(format!("field `{field}`: {msg}"))
}

fn num_vec(v: &Value, field: &str) -> Result<Vec<f64>> {
    let arr = v.as_array().ok_or_else(|| err(field, "expected an array of numbers"))?;
    arr.iter()
        .enumerate()
        .map(|(i, x)| match x {
            Value::Number(n) => n
                .as_f64()
                .ok_or_else(|| err(&format!("{field}[{i}]"), "not a finite number")),
            Value::Null => Err(err(
                &format!("{field}[{i}]"),
                "null (non-finite values are not allowed)",
            )),
            other => Err(err(
                &format!("{field}[{i}]"),
                format!("expected a number, found {other}"),
            )),
        })
        .collect()
}

fn matrix(v: &Value, field: &str) -> Result<Vec<Vec<f64>>> {
    let arr = v
        .as_array()
        .ok_or_else(|| err(field, "expected an array of rows (row-major matrix)"))?;
    arr.iter()
        .enumerate()
        .map(|(i, r)| num_vec(r, &format!("{field}[{i}]")))
        .collect()
}

fn obj<'a>(v: &'a Value, field: &str) -> Result<&'a Map<String, Value>> {
    v.as_object().ok_or_else(|| err(field, "expected an object"))
}

fn check_keys(m: &Map<String, Value>, field: &str, allowed: &[&str]) -> Result<()> {
    for k in m.keys() {
        if !allowed.contains(&k.as_str()) {
            let prefix = if field.is_empty() {
                String::new()
            } else {
                format!("{field}.")
            };
            return Err(err(
                &format!("{prefix}{k}"),
                format!("unknown key (expected one of {})", allowed.join(", ")),
            ));
        }
    }
    Ok(())
}

fn get<'a>(m: &'a Map<String, Value>, parent: &str, key: &str) -> Result<&'a Value> {
    m.get(key).ok_or_else(|| err(&format!("{parent}.{key}"), "missing"))
}

fn mat_rows(rows: &[Vec<f64>], field: &str, nrows_if_empty: usize, ncols_if_empty: usize) -> Result<Mat> {
    if rows.is_empty() {
        return Ok(Mat::zeros(nrows_if_empty, ncols_if_empty));
    }
    linalg::from_rows(field, rows).map_err(|e| err(field, e))
}

/// Parses a model from a JSON value in the model file form.
pub fn model_from_value(v: &Value) -> Result<Model> {
    let top = obj(v, "<root>")?;
    check_keys(top, "", &["tf", "ss", "zpk", "ts"])?;
    let ts = match top.get("ts") {
        None | Some(Value::Null) => None,
        Some(Value::Number(n)) => Some(n.as_f64().ok_or_else(|| err("ts", "not a number"))?),
        Some(other) => return Err(err("ts", format!("expected a number or null, found {other}"))),
    };
    let domain = Domain::from_ts(ts).map_err(|e| err("ts", e))?;
    let kinds: Vec<&str> = ["tf", "ss", "zpk"]
        .into_iter()
        .filter(|k| top.contains_key(*k))
        .collect();
    if kinds.len() != 1 {
        return Err(LtiError::Parse(format!(
            "expected exactly one of the keys `tf`, `ss`, `zpk`, found {}",
            if kinds.is_empty() {
                "none".to_string()
            } else {
                kinds.join(", ")
            }
        )));
    }
    match kinds[0] {
        "tf" => {
            let m = obj(&top["tf"], "tf")?;
            check_keys(m, "tf", &["num", "den"])?;
            let num = num_vec(get(m, "tf", "num")?, "tf.num")?;
            let den = num_vec(get(m, "tf", "den")?, "tf.den")?;
            if num.is_empty() {
                return Err(err("tf.num", "empty"));
            }
            if den.is_empty() || den.iter().all(|&c| c == 0.0) {
                return Err(err("tf.den", "empty or identically zero"));
            }
            Ok(Model::Tf(
                Tf::with_domain(&num, &den, domain).map_err(|e| err("tf", e))?,
            ))
        }
        "ss" => {
            let m = obj(&top["ss"], "ss")?;
            check_keys(m, "ss", &["a", "b", "c", "d"])?;
            let a = matrix(get(m, "ss", "a")?, "ss.a")?;
            let b = matrix(get(m, "ss", "b")?, "ss.b")?;
            let c = matrix(get(m, "ss", "c")?, "ss.c")?;
            let n = a.len();
            let am = mat_rows(&a, "ss.a", 0, 0)?;
            let bm = mat_rows(&b, "ss.b", n, 0)?;
            let cm = mat_rows(&c, "ss.c", 0, n)?;
            let dm = match m.get("d") {
                None => Mat::zeros(cm.nrows(), bm.ncols()),
                Some(dv) => mat_rows(&matrix(dv, "ss.d")?, "ss.d", cm.nrows(), bm.ncols())?,
            };
            Ok(Model::Ss(
                Ss::with_domain(am, bm, cm, dm, domain).map_err(|e| err("ss", e))?,
            ))
        }
        _ => {
            let m = obj(&top["zpk"], "zpk")?;
            check_keys(m, "zpk", &["z", "p", "k"])?;
            let pairs = |key: &str| -> Result<Vec<C64>> {
                let f = format!("zpk.{key}");
                matrix(get(m, "zpk", key)?, &f)?
                    .into_iter()
                    .enumerate()
                    .map(|(i, r)| match r.as_slice() {
                        [re] => Ok(C64::new(*re, 0.0)),
                        [re, im] => Ok(C64::new(*re, *im)),
                        _ => Err(err(&format!("{f}[{i}]"), "expected [re, im]")),
                    })
                    .collect()
            };
            let z = pairs("z")?;
            let p = pairs("p")?;
            let k = get(m, "zpk", "k")?
                .as_f64()
                .ok_or_else(|| err("zpk.k", "expected a number"))?;
            Ok(Model::Zpk(
                Zpk::with_domain(&z, &p, k, domain).map_err(|e| err("zpk", e))?,
            ))
        }
    }
}

/// Parses a model from JSON text.
pub fn model_from_str(s: &str) -> Result<Model> {
    let v: Value = serde_json::from_str(s).map_err(|e| LtiError::Parse(format!("invalid JSON: {e}")))?;
    model_from_value(&v)
}

/// Reads a model file.
pub fn read_model(path: &std::path::Path) -> Result<Model> {
    let s =
        std::fs::read_to_string(path).map_err(|e| LtiError::Parse(format!("cannot read {}: {e}", path.display())))?;
    model_from_str(&s)
}

/// Writes a model to the model file form.
pub fn model_to_value(m: &Model) -> Value {
    match m {
        Model::Tf(t) => json!({"tf": {"num": t.num(), "den": t.den()}, "ts": t.ts()}),
        Model::Ss(s) => {
            json!({"ss": {"a": linalg::to_rows(s.a()), "b": linalg::to_rows(s.b()), "c": linalg::to_rows(s.c()), "d": linalg::to_rows(s.d())}, "ts": s.ts()})
        }
        Model::Zpk(z) => json!({"zpk": {
            "z": z.zeros().iter().map(|c| [c.re, c.im]).collect::<Vec<_>>(),
            "p": z.poles().iter().map(|c| [c.re, c.im]).collect::<Vec<_>>(),
            "k": z.gain()}, "ts": z.domain().ts()}),
    }
}
