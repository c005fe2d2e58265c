//! Results as documents: JSON values and CSV tables of analyses and responses (what `cefas lti` prints).
//!
//! Numbers follow one convention everywhere: a finite float is a JSON number, `+inf`/`-inf` are the strings
//! `"inf"`/`"-inf"` and NaN is `"nan"` ([`json_f64`]), so an infinite gain margin stays apart from a failed
//! computation. In CSV a float is written by Rust's shortest round-trip `Display` and an integer-valued count
//! as an integer ([`csv_f64`]).

use std::io::{self, Write};

use serde_json::{json, Map, Value};

use crate::analysis::{AnalysisMethod, ModelAnalysis, Part};
use crate::linalg::Mat;
use crate::response::freq::Bode;
use crate::response::margins::Margins;
use crate::response::stepinfo::StepInfo;
use crate::response::time::{ChannelResponse, Divergence};
use crate::C64;

mod named;
pub use named::to_json_value;

/// A float as JSON: a number when finite, else `"inf"`, `"-inf"` or `"nan"`.
pub fn json_f64(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else if x.is_nan() {
        json!("nan")
    } else if x > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

/// A slice of floats as a JSON array ([`json_f64`] per entry).
pub fn json_vec(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| json_f64(x)).collect())
}

/// Complex numbers as `[re, im]` pairs.
pub fn json_complex(v: &[C64]) -> Value {
    Value::Array(v.iter().map(|c| json!([json_f64(c.re), json_f64(c.im)])).collect())
}

/// A matrix as a list of rows.
pub fn json_mat(m: &Mat) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json_f64(m[(i, j)])).collect()))
            .collect(),
    )
}

/// A float as a CSV cell: an integer-valued float below `2^53` in magnitude as an integer (`20`, not `2e1`),
/// any other finite value by `Display`, non-finite values as `inf`, `-inf`, `NaN`.
pub fn csv_f64(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else if x.fract() == 0.0 && x.abs() < 9.007_199_254_740_992e15 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}

/// The snake-case name of a method (the `methods` object of [`analysis_json`]).
pub fn method_name(m: AnalysisMethod) -> &'static str {
    match m {
        AnalysisMethod::PolynomialRoots => "polynomial_roots",
        AnalysisMethod::StateEigenvalues => "state_eigenvalues",
        AnalysisMethod::RosenbrockPencil => "rosenbrock_pencil",
        AnalysisMethod::Given => "given",
        AnalysisMethod::Evaluation => "evaluation",
        AnalysisMethod::Staircase => "staircase",
        AnalysisMethod::RouthHurwitz => "routh_hurwitz",
        AnalysisMethod::PoleLocations => "pole_locations",
        AnalysisMethod::Simulation => "simulation",
        AnalysisMethod::PolynomialMargins => "polynomial_margins",
        AnalysisMethod::FrequencyGridMargins => "frequency_grid_margins",
    }
}

/// Step characteristics as JSON (`rise_time`, `settling_time`, `settling_min`, `settling_max`, `overshoot`,
/// `undershoot`, `peak`, `peak_time`).
pub fn step_info_json(si: &StepInfo) -> Value {
    json!({
        "rise_time": json_f64(si.rise_time),
        "settling_time": json_f64(si.settling_time),
        "settling_min": json_f64(si.settling_min),
        "settling_max": json_f64(si.settling_max),
        "overshoot": json_f64(si.overshoot),
        "undershoot": json_f64(si.undershoot),
        "peak": json_f64(si.peak),
        "peak_time": json_f64(si.peak_time),
    })
}

/// Minimum margins as JSON (`gain_margin` as a ratio, `gm_frequency`, `phase_margin` in degrees,
/// `pm_frequency`).
pub fn margins_json(m: &Margins) -> Value {
    json!({
        "gain_margin": json_f64(m.gain_margin),
        "gm_frequency": json_f64(m.gm_frequency),
        "phase_margin": json_f64(m.phase_margin),
        "pm_frequency": json_f64(m.pm_frequency),
    })
}

/// A divergence as JSON (`output`, `input`, `index`, `time`, `last_finite`, `message`).
pub fn divergence_json(d: &Divergence) -> Value {
    json!({
        "output": d.output, "input": d.input, "index": d.index, "time": json_f64(d.time),
        "last_finite": json_f64(d.last_finite), "message": d.to_string(),
    })
}

/// The document of [`crate::analysis::analyze_model`] (`cefas lti analyze`).
///
/// Fields: `poles`, `zeros` (`[re, im]` pairs), `dc_gain` (a number for SISO models, else a matrix),
/// `stable`, `controllable`, `observable`, `ctrb_rank`, `obsv_rank`, `n_states`, `n_inputs`, `n_outputs`, `ts`,
/// and for SISO models `step_info` ([`step_info_json`]) and `margins` ([`margins_json`]). A part that could not
/// be computed is `{"error": reason}` in place of its value, the other parts are still given; `methods` names
/// how each computed part was obtained ([`method_name`]).
pub fn analysis_json(a: &ModelAnalysis) -> Value {
    let mut out = Map::new();
    let mut methods = Map::new();
    fn put<T>(
        out: &mut Map<String, Value>,
        methods: &mut Map<String, Value>,
        name: &str,
        part: &Part<T>,
        fields: &[(&str, &dyn Fn(&T) -> Value)],
    ) {
        match part {
            Ok(c) => {
                methods.insert(name.into(), json!(method_name(c.method)));
                for (f, render) in fields {
                    out.insert((*f).into(), render(&c.value));
                }
            }
            Err(e) => {
                for (f, _) in fields {
                    out.insert((*f).into(), json!({ "error": e.to_string() }));
                }
            }
        }
    }
    let siso = a.n_inputs == 1 && a.n_outputs == 1;
    put(
        &mut out,
        &mut methods,
        "poles",
        &a.poles,
        &[("poles", &|p| json_complex(p))],
    );
    put(
        &mut out,
        &mut methods,
        "zeros",
        &a.zeros,
        &[("zeros", &|z| json_complex(z))],
    );
    let dc = |g: &Mat| {
        if g.nrows() == 1 && g.ncols() == 1 {
            json_f64(g[(0, 0)])
        } else {
            json_mat(g)
        }
    };
    put(&mut out, &mut methods, "dc_gain", &a.dc_gain, &[("dc_gain", &dc)]);
    put(
        &mut out,
        &mut methods,
        "stable",
        &a.stable,
        &[("stable", &|s| json!(s))],
    );
    put(
        &mut out,
        &mut methods,
        "controllability",
        &a.controllability,
        &[
            ("controllable", &|s| json!(s.is_full())),
            ("ctrb_rank", &|s| json!(s.rank)),
        ],
    );
    put(
        &mut out,
        &mut methods,
        "observability",
        &a.observability,
        &[
            ("observable", &|s| json!(s.is_full())),
            ("obsv_rank", &|s| json!(s.rank)),
        ],
    );
    out.insert("n_states".into(), json!(a.n_states));
    out.insert("n_inputs".into(), json!(a.n_inputs));
    out.insert("n_outputs".into(), json!(a.n_outputs));
    out.insert("ts".into(), a.ts.map_or(Value::Null, json_f64));
    if siso {
        put(
            &mut out,
            &mut methods,
            "step_info",
            &a.step_info,
            &[("step_info", &step_info_json)],
        );
        put(
            &mut out,
            &mut methods,
            "margins",
            &a.margins,
            &[("margins", &margins_json)],
        );
    }
    out.insert("methods".into(), Value::Object(methods));
    Value::Object(out)
}

/// The document of a step or impulse response: `kind`, `t`, `y[output][input][k]`, `n_outputs`, `n_inputs`,
/// and `diverged`: `false`, or where the response overflowed ([`divergence_json`]).
pub fn time_response_json(kind: &str, r: &ChannelResponse) -> Value {
    let y: Vec<Value> =
        r.y.iter()
            .map(|row| Value::Array(row.iter().map(|s| json_vec(s)).collect()))
            .collect();
    json!({
        "kind": kind,
        "t": json_vec(&r.t),
        "y": y,
        "n_outputs": r.y.len(),
        "n_inputs": r.y.first().map_or(0, |row| row.len()),
        "diverged": r.divergence.as_ref().map_or(json!(false), divergence_json),
    })
}

/// Writes a step or impulse response as CSV: a header `t,y0_u0,y0_u1,...` and one row per sample.
pub fn write_time_response_csv(r: &ChannelResponse, out: &mut dyn Write) -> io::Result<()> {
    let mut header = vec!["t".to_string()];
    for (i, row) in r.y.iter().enumerate() {
        for j in 0..row.len() {
            header.push(format!("y{i}_u{j}"));
        }
    }
    writeln!(out, "{}", header.join(","))?;
    for (k, t) in r.t.iter().enumerate() {
        write!(out, "{}", csv_f64(*t))?;
        for row in &r.y {
            for ch in row {
                write!(out, ",{}", csv_f64(ch[k]))?;
            }
        }
        writeln!(out)?;
    }
    Ok(())
}

/// The document of a Bode response, `b[output][input]`: `w` and per channel `output`, `input`, `mag`, `mag_db`
/// and the unwrapped `phase_deg`.
pub fn bode_json(w: &[f64], b: &[Vec<Bode>]) -> Value {
    let mut channels = vec![];
    for (i, bi) in b.iter().enumerate() {
        for (j, bij) in bi.iter().enumerate() {
            channels.push(json!({
                "output": i,
                "input": j,
                "mag": json_vec(&bij.mag),
                "mag_db": Value::Array(bij.mag.iter().map(|v| json_f64(20.0 * v.log10())).collect()),
                "phase_deg": json_vec(&bij.phase_deg),
            }));
        }
    }
    json!({"w": json_vec(w), "channels": channels})
}

/// Writes a Bode response as CSV: `w,mag_y0_u0,phase_deg_y0_u0,...`, one row per frequency.
pub fn write_bode_csv(w: &[f64], b: &[Vec<Bode>], out: &mut dyn Write) -> io::Result<()> {
    let mut header = vec!["w".to_string()];
    for (i, bi) in b.iter().enumerate() {
        for j in 0..bi.len() {
            header.push(format!("mag_y{i}_u{j}"));
            header.push(format!("phase_deg_y{i}_u{j}"));
        }
    }
    writeln!(out, "{}", header.join(","))?;
    for (k, wk) in w.iter().enumerate() {
        write!(out, "{}", csv_f64(*wk))?;
        for bij in b.iter().flatten() {
            write!(out, ",{},{}", csv_f64(bij.mag[k]), csv_f64(bij.phase_deg[k]))?;
        }
        writeln!(out)?;
    }
    Ok(())
}

/// `n >= 2` logarithmically spaced frequencies from `w_min` to `w_max` (both included).
pub fn log_grid(w_min: f64, w_max: f64, n: usize) -> Vec<f64> {
    let (lo, hi) = (w_min.log10(), w_max.log10());
    let last = n.saturating_sub(1).max(1) as f64;
    (0..n).map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / last)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::analyze_model;
    use crate::{Model, Tf};

    #[test]
    fn non_finite_floats_are_named() {
        assert_eq!(json_f64(f64::INFINITY), json!("inf"));
        assert_eq!(json_f64(f64::NEG_INFINITY), json!("-inf"));
        assert_eq!(json_f64(f64::NAN), json!("nan"));
        assert_eq!(json_f64(1.5), json!(1.5));
        assert_eq!(csv_f64(20.0), "20");
        assert_eq!(csv_f64(0.0), "0");
        assert_eq!(csv_f64(0.25), "0.25");
        assert_eq!(csv_f64(f64::NAN), "NaN");
    }

    #[test]
    fn analysis_document_keeps_the_parts_apart() {
        // 1/(s - 2): unstable, so the step characteristics are NaN; |L| < 1, so the phase margin is infinite.
        let m = Model::Tf(Tf::new(&[1.0], &[1.0, -2.0]).unwrap());
        let v = analysis_json(&analyze_model(&m));
        assert_eq!(v["stable"], json!(false));
        assert_eq!(v["margins"]["phase_margin"], json!("inf"));
        assert_eq!(v["step_info"]["rise_time"], json!("nan"));
        assert_eq!(v["methods"]["poles"], json!("polynomial_roots"));
        // An improper transfer function: poles are computed, the structure reports why it is not.
        let m = Model::Tf(Tf::new(&[1.0, 0.0, 0.0], &[1.0, 1.0]).unwrap());
        let v = analysis_json(&analyze_model(&m));
        assert!((v["poles"][0][0].as_f64().unwrap() + 1.0).abs() < 1e-12);
        assert!(v["controllable"]["error"].as_str().unwrap().contains("improper"));
    }

    #[test]
    fn log_grid_ends_exactly() {
        let w = log_grid(0.1, 10.0, 3);
        assert!((w[0] - 0.1).abs() < 1e-15 && (w[1] - 1.0).abs() < 1e-15 && (w[2] - 10.0).abs() < 1e-13);
    }
}
