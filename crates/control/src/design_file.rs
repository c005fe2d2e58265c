//! Optimal-control designs from a JSON problem file (`cefas design lqr|lqe|lqg|lqi PROBLEM.json`).
//!
//! Fields ([`cefas_lti::problem_file`]: row-major nested lists, a number is a 1x1 matrix; `"ts"` makes the
//! design discrete):
//! - `lqr`: `a`, `b`, `q`, `r`, optional `n` (cross weight), `ts` ([`crate::lqr::lqr_ab`], [`crate::lqr::dlqr_ab`])
//! - `lqe`: `a`, `c`, `qn`, `rn`, optional `g` (noise input, default I), `nn`, `ts` ([`crate::kalman::lqe`],
//!   [`crate::kalman::dlqe`])
//! - `lqg`: `a`, `b`, `c`, optional `d`, `q`, `r`, `qn`, `rn`, optional `g`, `ts`, `form` (`"predictor"` or
//!   `"current"` by name, discrete only) ([`crate::lqg::lqg`], thesis eq. 2.5)
//! - `lqi`: `a`, `b`, `c`, optional `d`, `q` (`(n + p) x (n + p)`), `r`, optional `ts` ([`crate::lqr::lqi`])

use cefas_lti::export::{json_complex, json_f64, json_mat};
use cefas_lti::linalg;
use cefas_lti::problem_file::{ProblemFile, ProblemResult};
use serde_json::{json, Value};

use crate::kalman::{dlqe, lqe, EstimatorForm};
use crate::lqg::{dc_gain, lqg};
use crate::lqr::{dlqr_ab, lqi, lqr_ab};

/// The design names [`design_problem`] knows.
pub const DESIGNS: [&str; 4] = ["lqr", "lqe", "lqg", "lqi"];

/// Runs the design `kind` (one of [`DESIGNS`]) on a problem file and returns its document: the gains
/// (`k`, `l`, `kx`, `ki`), the Riccati solutions (`s`, `p`), the closed-loop (or estimator) poles as `[re, im]`
/// pairs, `residual` and `condition`; `lqg` adds the controller's state-space matrices and the closed loop's DC
/// gain. Every failure is an error naming the file (and the field).
pub fn design_problem(kind: &str, p: &ProblemFile) -> ProblemResult<Value> {
    let ts = p.ts()?;
    let lerr = |e: cefas_lti::LtiError| p.error(e);
    Ok(match kind {
        "lqr" => {
            p.check_keys(&["a", "b", "q", "r", "n", "ts"])?;
            let (a, b, q, r, n) = (
                p.require("a")?,
                p.require("b")?,
                p.require("q")?,
                p.require("r")?,
                p.mat("n")?,
            );
            let d = if ts.is_some() {
                dlqr_ab(&a, &b, &q, &r, n.as_ref())
            } else {
                lqr_ab(&a, &b, &q, &r, n.as_ref())
            }
            .map_err(lerr)?;
            json!({"design": if ts.is_some() { "dlqr" } else { "lqr" }, "k": json_mat(&d.k), "s": json_mat(&d.s),
                   "closed_loop_poles": json_complex(&d.poles), "residual": json_f64(d.residual),
                   "condition": json_f64(d.condition)})
        }
        "lqe" => {
            p.check_keys(&["a", "c", "g", "qn", "rn", "nn", "ts"])?;
            let (a, c) = (p.require("a")?, p.require("c")?);
            let g = p.mat("g")?.unwrap_or_else(|| linalg::eye(a.nrows()));
            let (qn, rn, nn) = (p.require("qn")?, p.require("rn")?, p.mat("nn")?);
            let d = if ts.is_some() {
                dlqe(&a, &g, &c, &qn, &rn, nn.as_ref())
            } else {
                lqe(&a, &g, &c, &qn, &rn, nn.as_ref())
            }
            .map_err(lerr)?;
            json!({"design": if ts.is_some() { "dlqe" } else { "lqe" }, "l": json_mat(&d.l), "p": json_mat(&d.p),
                   "m": d.m.as_ref().map(json_mat), "z": d.z.as_ref().map(json_mat),
                   "estimator_poles": json_complex(&d.poles), "residual": json_f64(d.residual),
                   "condition": json_f64(d.condition)})
        }
        "lqg" => {
            p.check_keys(&["a", "b", "c", "d", "q", "r", "g", "qn", "rn", "ts", "form"])?;
            let sys = p.plant()?;
            let (q, r, g) = (p.require("q")?, p.require("r")?, p.mat("g")?);
            let (qn, rn) = (p.require("qn")?, p.require("rn")?);
            let form = match p.choice("form", &["predictor", "current"], "predictor")? {
                "current" => EstimatorForm::Current,
                _ => EstimatorForm::Predictor,
            };
            let d = lqg(&sys, &q, &r, g.as_ref(), &qn, &rn, form).map_err(lerr)?;
            let cl = d.closed_loop().map_err(lerr)?;
            let poles = cl.poles().map_err(lerr)?;
            let ctrl = &d.controller;
            json!({"design": "lqg", "k": json_mat(&d.regulator.k), "l": json_mat(&d.filter.l),
                   "controller": {"a": json_mat(ctrl.a()), "b": json_mat(ctrl.b()), "c": json_mat(ctrl.c()),
                                  "d": json_mat(ctrl.d()), "ts": ctrl.ts()},
                   "regulator_poles": json_complex(&d.regulator.poles),
                   "estimator_poles": json_complex(&d.filter.poles),
                   "closed_loop_poles": json_complex(&poles), "closed_loop_dc_gain": dc_gain(&cl).ok().map(|m| json_mat(&m))})
        }
        "lqi" => {
            p.check_keys(&["a", "b", "c", "d", "q", "r", "ts"])?;
            let sys = p.plant()?;
            let d = lqi(&sys, &p.require("q")?, &p.require("r")?, None).map_err(lerr)?;
            let (n, m) = (sys.n_states(), sys.n_inputs());
            let kx = linalg::sub(&d.k, 0, m, 0, n);
            let ki = linalg::sub(&d.k, 0, m, n, d.k.ncols());
            json!({"design": "lqi", "k": json_mat(&d.k), "kx": json_mat(&kx), "ki": json_mat(&ki),
                   "s": json_mat(&d.s), "closed_loop_poles": json_complex(&d.poles),
                   "residual": json_f64(d.residual), "condition": json_f64(d.condition)})
        }
        other => return Err(p.error(format!("unknown design \"{other}\" (expected {})", DESIGNS.join(", ")))),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lqr_of_an_integrator_and_a_numbered_form_is_refused() {
        // dx = u, q = 16, r = 1: k = 4, closed-loop pole -4.
        let p = ProblemFile::parse("p.json", r#"{"a": 0, "b": 1, "q": 16, "r": 1}"#).unwrap();
        let v = design_problem("lqr", &p).unwrap();
        assert!((v["k"][0][0].as_f64().unwrap() - 4.0).abs() < 1e-12);
        let p = ProblemFile::parse(
            "p.json",
            r#"{"a": 0.5, "b": 1, "c": 1, "q": 1, "r": 1, "qn": 1, "rn": 1, "ts": 0.1, "form": 5}"#,
        )
        .unwrap();
        assert!(design_problem("lqg", &p).unwrap_err().0.contains("\"form\""));
    }
}
