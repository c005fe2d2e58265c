//! `cefas design lqr|lqe|lqg|lqi PROBLEM.json`: optimal-control designs from a JSON problem.
//!
//! Fields (row-major nested lists, a number is a 1x1 matrix; `"ts"` makes the design discrete):
//! - `lqr`: `a`, `b`, `q`, `r`, optional `n` (cross weight), `ts`
//! - `lqe`: `a`, `c`, `qn`, `rn`, optional `g` (noise input, default I), `nn`, `ts`
//! - `lqg`: `a`, `b`, `c`, optional `d`, `q`, `r`, `qn`, `rn`, optional `g`, `ts`, `form` (`"predictor"` or
//!   `"current"`, discrete only)
//! - `lqi`: `a`, `b`, `c`, optional `d`, `q` (`(n + p) x (n + p)`), `r`, optional `ts`
//!
//! Prints the gains and the closed-loop poles (text, or JSON with `--json`).

use std::path::{Path, PathBuf};

use cefas_control::kalman::{dlqe, lqe, EstimatorForm};
use cefas_control::lqg::{dc_gain, lqg};
use cefas_control::lqr::{dlqr_ab, lqi, lqr_ab};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::{Domain, Ss};
use serde_json::{json, Map, Value};

use crate::common::{field_mat, read_problem, require};
use crate::common::{input_error, jc, jf, print_json, CommonArgs};

/// Arguments of `cefas design`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    kind: Kind,
}

#[derive(Debug, clap::Subcommand)]
enum Kind {
    /// Linear-quadratic regulator (lqr, or dlqr with "ts").
    Lqr(Problem),
    /// Steady-state Kalman filter (lqe, or dlqe with "ts").
    Lqe(Problem),
    /// LQG regulator (thesis eq. 2.5) and its closed loop with the plant.
    Lqg(Problem),
    /// LQR with integral action on the tracking error.
    Lqi(Problem),
}

#[derive(Debug, clap::Args)]
struct Problem {
    /// JSON problem file.
    problem: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
}

fn rows(m: &Mat) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| jf(m[(i, j)])).collect()))
            .collect(),
    )
}

fn ts_of(o: &Map<String, Value>, path: &Path) -> anyhow::Result<Option<f64>> {
    match o.get("ts") {
        None | Some(Value::Null) => Ok(None),
        Some(v) => match v.as_f64() {
            Some(t) if t > 0.0 && t.is_finite() => Ok(Some(t)),
            _ => Err(input_error(format!(
                "{}: field \"ts\": expected a positive sample time, got {v}",
                path.display()
            ))),
        },
    }
}

fn check_keys(o: &Map<String, Value>, allowed: &[&str], path: &Path) -> anyhow::Result<()> {
    if let Some(k) = o.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(input_error(format!(
            "{}: unknown field \"{k}\" (expected {})",
            path.display(),
            allowed.join(", ")
        )));
    }
    Ok(())
}

fn plant(o: &Map<String, Value>, path: &Path, ts: Option<f64>) -> anyhow::Result<Ss> {
    let a = require(field_mat(o, "a", path)?, "a", path)?;
    let b = require(field_mat(o, "b", path)?, "b", path)?;
    let c = require(field_mat(o, "c", path)?, "c", path)?;
    let d = field_mat(o, "d", path)?.unwrap_or_else(|| Mat::zeros(c.nrows(), b.ncols()));
    let domain = match ts {
        Some(t) => Domain::discrete(t).map_err(|e| input_error(format!("{}: field \"ts\": {e}", path.display())))?,
        None => Domain::Continuous,
    };
    Ss::with_domain(a, b, c, d, domain).map_err(|e| input_error(format!("{}: {e}", path.display())))
}

fn lerr(path: &Path) -> impl Fn(cefas_lti::LtiError) -> anyhow::Error + '_ {
    move |e| input_error(format!("{}: {e}", path.display()))
}

/// Runs `cefas design`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (kind, p) = match args.kind {
        Kind::Lqr(p) => ("lqr", p),
        Kind::Lqe(p) => ("lqe", p),
        Kind::Lqg(p) => ("lqg", p),
        Kind::Lqi(p) => ("lqi", p),
    };
    let path = p.problem.as_path();
    let o = read_problem(path)?;
    let ts = ts_of(&o, path)?;
    let out = match kind {
        "lqr" => {
            check_keys(&o, &["a", "b", "q", "r", "n", "ts"], path)?;
            let a = require(field_mat(&o, "a", path)?, "a", path)?;
            let b = require(field_mat(&o, "b", path)?, "b", path)?;
            let q = require(field_mat(&o, "q", path)?, "q", path)?;
            let r = require(field_mat(&o, "r", path)?, "r", path)?;
            let n = field_mat(&o, "n", path)?;
            let d = if ts.is_some() {
                dlqr_ab(&a, &b, &q, &r, n.as_ref())
            } else {
                lqr_ab(&a, &b, &q, &r, n.as_ref())
            }
            .map_err(lerr(path))?;
            json!({"design": if ts.is_some() { "dlqr" } else { "lqr" }, "k": rows(&d.k), "s": rows(&d.s),
                   "closed_loop_poles": jc(&d.poles), "residual": jf(d.residual), "condition": jf(d.condition)})
        }
        "lqe" => {
            check_keys(&o, &["a", "c", "g", "qn", "rn", "nn", "ts"], path)?;
            let a = require(field_mat(&o, "a", path)?, "a", path)?;
            let c = require(field_mat(&o, "c", path)?, "c", path)?;
            let g = field_mat(&o, "g", path)?.unwrap_or_else(|| linalg::eye(a.nrows()));
            let qn = require(field_mat(&o, "qn", path)?, "qn", path)?;
            let rn = require(field_mat(&o, "rn", path)?, "rn", path)?;
            let nn = field_mat(&o, "nn", path)?;
            let d = if ts.is_some() {
                dlqe(&a, &g, &c, &qn, &rn, nn.as_ref())
            } else {
                lqe(&a, &g, &c, &qn, &rn, nn.as_ref())
            }
            .map_err(lerr(path))?;
            json!({"design": if ts.is_some() { "dlqe" } else { "lqe" }, "l": rows(&d.l), "p": rows(&d.p),
                   "m": d.m.as_ref().map(rows), "z": d.z.as_ref().map(rows),
                   "estimator_poles": jc(&d.poles), "residual": jf(d.residual), "condition": jf(d.condition)})
        }
        "lqg" => {
            check_keys(&o, &["a", "b", "c", "d", "q", "r", "g", "qn", "rn", "ts", "form"], path)?;
            let sys = plant(&o, path, ts)?;
            let q = require(field_mat(&o, "q", path)?, "q", path)?;
            let r = require(field_mat(&o, "r", path)?, "r", path)?;
            let g = field_mat(&o, "g", path)?;
            let qn = require(field_mat(&o, "qn", path)?, "qn", path)?;
            let rn = require(field_mat(&o, "rn", path)?, "rn", path)?;
            let form = match o.get("form").and_then(|v| v.as_str()) {
                None | Some("predictor") => EstimatorForm::Predictor,
                Some("current") => EstimatorForm::Current,
                Some(other) => {
                    return Err(input_error(format!(
                        "{}: field \"form\": expected \"predictor\" or \"current\", got \"{other}\"",
                        path.display()
                    )))
                }
            };
            let d = lqg(&sys, &q, &r, g.as_ref(), &qn, &rn, form).map_err(lerr(path))?;
            let cl = d.closed_loop().map_err(lerr(path))?;
            let poles = cl.poles().map_err(lerr(path))?;
            let dc = dc_gain(&cl).ok().map(|m| rows(&m));
            let ctrl = &d.controller;
            json!({"design": "lqg", "k": rows(&d.regulator.k), "l": rows(&d.filter.l),
                   "controller": {"a": rows(ctrl.a()), "b": rows(ctrl.b()), "c": rows(ctrl.c()), "d": rows(ctrl.d()),
                                  "ts": ctrl.ts()},
                   "regulator_poles": jc(&d.regulator.poles), "estimator_poles": jc(&d.filter.poles),
                   "closed_loop_poles": jc(&poles), "closed_loop_dc_gain": dc})
        }
        _ => {
            check_keys(&o, &["a", "b", "c", "d", "q", "r", "ts"], path)?;
            let sys = plant(&o, path, ts)?;
            let q = require(field_mat(&o, "q", path)?, "q", path)?;
            let r = require(field_mat(&o, "r", path)?, "r", path)?;
            let d = lqi(&sys, &q, &r, None).map_err(lerr(path))?;
            let n = sys.n_states();
            let m = sys.n_inputs();
            let kx = linalg::sub(&d.k, 0, m, 0, n);
            let ki = linalg::sub(&d.k, 0, m, n, d.k.ncols());
            json!({"design": "lqi", "k": rows(&d.k), "kx": rows(&kx), "ki": rows(&ki), "s": rows(&d.s),
                   "closed_loop_poles": jc(&d.poles), "residual": jf(d.residual), "condition": jf(d.condition)})
        }
    };
    if p.common.json {
        print_json(&out);
    } else {
        print_text(&out);
    }
    Ok(())
}

fn print_text(v: &Value) {
    let Value::Object(o) = v else { return };
    for (k, val) in o {
        match val {
            Value::Array(rows) if rows.first().is_some_and(|r| r.is_array()) => {
                println!("{k}:");
                for r in rows {
                    let cells: Vec<String> = r
                        .as_array()
                        .map(|c| {
                            c.iter()
                                .map(|x| x.as_f64().map_or("null".into(), |f| format!("{f:>14.6e}")))
                                .collect()
                        })
                        .unwrap_or_default();
                    println!("  {}", cells.join(" "));
                }
            }
            other => println!("{k}: {other}"),
        }
    }
}
