//! JSON problem files of matrix equations and designs (`cefas riccati`, `cefas design`):
//!
//! ```json
//! {"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": 1, "ts": null}
//! ```
//!
//! Matrices are row-major nested lists, a number stands for a 1x1 matrix; `ts` absent or `null` means
//! continuous time; enumerations are given by name only (`"form": "current"`, never a number). Every error names
//! the file and the field.

use std::path::Path;

use serde_json::{json, Map, Value};

use crate::export::{json_complex, json_f64, json_mat};
use crate::linalg::{self, Mat};
use crate::matrix_eq::{care, care_g, dare, RiccatiSolution};
use crate::{Domain, Ss};

/// A problem file that cannot be used: the message names the file and the field (or the cause).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProblemError(pub String);

impl std::fmt::Display for ProblemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ProblemError {}

/// Result of reading a problem file.
pub type ProblemResult<T> = std::result::Result<T, ProblemError>;

/// A parsed problem file: its name (for messages) and its fields.
#[derive(Debug, Clone)]
pub struct ProblemFile {
    /// The file name used in messages.
    pub name: String,
    /// The fields of the top-level JSON object.
    pub fields: Map<String, Value>,
}

impl ProblemFile {
    /// Reads and parses `path` (a JSON object).
    pub fn read(path: &Path) -> ProblemResult<Self> {
        let s =
            std::fs::read_to_string(path).map_err(|e| ProblemError(format!("cannot read {}: {e}", path.display())))?;
        Self::parse(&path.display().to_string(), &s)
    }

    /// Parses the text of a problem file called `name`.
    pub fn parse(name: &str, text: &str) -> ProblemResult<Self> {
        let v: Value = serde_json::from_str(text).map_err(|e| ProblemError(format!("{name}: invalid JSON: {e}")))?;
        match v {
            Value::Object(fields) => Ok(ProblemFile {
                name: name.into(),
                fields,
            }),
            _ => Err(ProblemError(format!(
                "{name}: expected a JSON object with matrix fields"
            ))),
        }
    }

    /// An error about `key`: `"<file>: field \"key\": why"`.
    pub fn field_error(&self, key: &str, why: impl std::fmt::Display) -> ProblemError {
        ProblemError(format!("{}: field \"{key}\": {why}", self.name))
    }

    /// An error about the problem as a whole: `"<file>: why"`.
    pub fn error(&self, why: impl std::fmt::Display) -> ProblemError {
        ProblemError(format!("{}: {why}", self.name))
    }

    /// Refuses any field not in `allowed`.
    pub fn check_keys(&self, allowed: &[&str]) -> ProblemResult<()> {
        match self.fields.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(self.error(format!("unknown field \"{k}\" (expected {})", allowed.join(", ")))),
            None => Ok(()),
        }
    }

    /// A matrix field (`None` when absent).
    pub fn mat(&self, key: &str) -> ProblemResult<Option<Mat>> {
        let Some(v) = self.fields.get(key) else { return Ok(None) };
        let bad = |why: String| self.field_error(key, why);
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
            let row = r
                .iter()
                .enumerate()
                .map(|(j, x)| {
                    x.as_f64()
                        .ok_or_else(|| bad(format!("entry [{i}][{j}] is not a number")))
                })
                .collect::<ProblemResult<Vec<f64>>>()?;
            out.push(row);
        }
        if out.is_empty() {
            return Err(bad("empty matrix".into()));
        }
        linalg::from_rows(key, &out).map(Some).map_err(|e| bad(e.to_string()))
    }

    /// A matrix field that must be present.
    pub fn require(&self, key: &str) -> ProblemResult<Mat> {
        self.mat(key)?
            .ok_or_else(|| self.error(format!("missing field \"{key}\"")))
    }

    /// The sample time `ts` (`None`: absent or `null`, continuous time).
    pub fn ts(&self) -> ProblemResult<Option<f64>> {
        match self.fields.get("ts") {
            None | Some(Value::Null) => Ok(None),
            Some(v) => match v.as_f64() {
                Some(t) if t > 0.0 && t.is_finite() => Ok(Some(t)),
                _ => Err(self.field_error("ts", format!("expected a positive sample time, got {v}"))),
            },
        }
    }

    /// An enumeration field given by name: one of `allowed` (a number or any other name is refused),
    /// `default` when absent.
    pub fn choice<'a>(&self, key: &str, allowed: &[&'a str], default: &'a str) -> ProblemResult<&'a str> {
        match self.fields.get(key) {
            None => Ok(default),
            Some(Value::String(s)) => allowed
                .iter()
                .find(|a| **a == s.as_str())
                .copied()
                .ok_or_else(|| self.field_error(key, format!("expected {}, got \"{s}\"", quoted(allowed)))),
            Some(other) => Err(self.field_error(key, format!("expected {}, got {other}", quoted(allowed)))),
        }
    }

    /// The plant `a`, `b`, `c`, optional `d` (zero), in the domain of `ts`.
    pub fn plant(&self) -> ProblemResult<Ss> {
        let (a, b, c) = (self.require("a")?, self.require("b")?, self.require("c")?);
        let d = self.mat("d")?.unwrap_or_else(|| Mat::zeros(c.nrows(), b.ncols()));
        let domain = match self.ts()? {
            Some(t) => Domain::discrete(t).map_err(|e| self.field_error("ts", e))?,
            None => Domain::Continuous,
        };
        Ss::with_domain(a, b, c, d, domain).map_err(|e| self.error(e))
    }
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(" or ")
}

/// Solves the Riccati equation of a problem file: `{"a", "b", "q", "r"}` with an optional cross term `"s"`, or
/// (continuous only) the G form `{"a", "g", "q"}` ([`care`], [`care_g`], [`dare`]). A solver failure (no
/// stabilizing solution, bad weights) is an error naming the file.
pub fn riccati_problem(p: &ProblemFile, discrete: bool) -> ProblemResult<RiccatiSolution> {
    let known = ["a", "b", "q", "r", "s", "g"];
    if let Some(k) = p.fields.keys().find(|k| !known.contains(&k.as_str())) {
        return Err(p.error(format!("unknown field \"{k}\" (expected a, b, q, r, s or a, g, q)")));
    }
    let a = p.require("a")?;
    let q = p.require("q")?;
    let sol = match (p.mat("g")?, p.mat("b")?) {
        (Some(_), Some(_)) => return Err(p.error("give either \"b\" and \"r\" or \"g\", not both")),
        (Some(_), None) if discrete => {
            return Err(p.field_error("g", "the G form is for `care` only; give \"b\" and \"r\""))
        }
        (Some(g), None) => care_g(&a, &g, &q),
        (None, Some(b)) => {
            let (r, s) = (p.require("r")?, p.mat("s")?);
            if discrete {
                dare(&a, &b, &q, &r, s.as_ref())
            } else {
                care(&a, &b, &q, &r, s.as_ref())
            }
        }
        (None, None) => return Err(p.error("missing field \"b\" (or \"g\")")),
    };
    sol.map_err(|e| p.error(e))
}

/// A Riccati solution as JSON: `equation`, `x`, `residual` (relative), `condition`, `closed_loop_poles`,
/// `gain`, `refinement_steps`.
pub fn riccati_json(sol: &RiccatiSolution, discrete: bool) -> Value {
    json!({
        "equation": if discrete { "dare" } else { "care" },
        "x": json_mat(&sol.x),
        "residual": json_f64(sol.residual),
        "condition": json_f64(sol.condition),
        "closed_loop_poles": json_complex(&sol.closed_loop_poles),
        "gain": json_mat(&sol.gain),
        "refinement_steps": sol.refinement_steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enumerations_accept_only_their_names() {
        let p = ProblemFile::parse("p.json", r#"{"form": 5}"#).unwrap();
        let e = p.choice("form", &["predictor", "current"], "predictor").unwrap_err();
        assert!(e.0.contains("\"form\"") && e.0.contains('5'), "{e}");
        let p = ProblemFile::parse("p.json", r#"{"form": "current"}"#).unwrap();
        assert_eq!(
            p.choice("form", &["predictor", "current"], "predictor").unwrap(),
            "current"
        );
    }

    #[test]
    fn riccati_of_the_double_integrator() {
        let p = ProblemFile::parse(
            "p.json",
            r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": 1}"#,
        )
        .unwrap();
        let s = riccati_problem(&p, false).unwrap();
        // X = [[sqrt 3, 1], [1, sqrt 3]] (Anderson and Moore, the double integrator).
        assert!((s.x[(0, 0)] - 3f64.sqrt()).abs() < 1e-12 && (s.x[(0, 1)] - 1.0).abs() < 1e-12);
        let bad = ProblemFile::parse("p.json", r#"{"a": [[0, 1], [0]], "b": 1, "q": 1, "r": 1}"#).unwrap();
        assert!(riccati_problem(&bad, false).unwrap_err().0.contains("\"a\""));
    }
}
