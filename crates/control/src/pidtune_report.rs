//! PID tuning by name and its documents (`cefas pid tune|eval`): the three tuning methods behind one call and
//! the tuned or given loop as JSON.
//!
//! - `pidtune`: phase margin at the crossover ([`crate::pidtune::pidtune`], MATLAB's `pidtune` rules);
//! - `migo`: the largest integral gain with `Ms <= ms_max` ([`crate::pidtune::migo`], Åström and Hägglund 2006,
//!   section 7.6);
//! - `simc`: Skogestad's SIMC rules ([`crate::pidtune::simc`], Skogestad 2003) on the half-rule model
//!   ([`crate::pidtune::half_rule`]).
//!
//! The loop figures come from [`crate::pidtune::analyze_loop`], whose margins are those of the one margin
//! routine of `cefas-lti` (`AllMargins::minimum_with_endpoints`), the same that `cefas lti analyze` reports.

use cefas_lti::export::json_f64;
use cefas_lti::response::StepInfo;
use cefas_lti::Tf;
use serde_json::{json, Value};

use crate::error::{ControlError, Result};
use crate::pidtune::{self, LoopReport, MigoOptions, PidType, TuneOptions, TuneResult};
use crate::sim::{closed_loop, closed_loop_step_info};
use crate::PidGains;

/// The tuning methods [`tune_by_method`] knows.
pub const TUNE_METHODS: [&str; 3] = ["pidtune", "migo", "simc"];

/// Samples of the closed-loop step response behind the step information of the documents.
pub const STEP_SAMPLES: usize = 20001;

/// Tunes a controller of type `kind` for `plant` by `method` (one of [`TUNE_METHODS`]); `ms_max` overrides
/// MIGO's peak-sensitivity bound (pidtune takes it from `opts`).
pub fn tune_by_method(
    plant: &Tf,
    kind: PidType,
    method: &str,
    opts: &TuneOptions,
    ms_max: Option<f64>,
) -> Result<TuneResult> {
    match method {
        "pidtune" => pidtune::pidtune(plant, kind, opts),
        "migo" => {
            let mut mo = MigoOptions::default();
            if let Some(m) = ms_max {
                mo.ms_max = m;
            }
            pidtune::migo(plant, kind, &mo)
        }
        "simc" => {
            let second = matches!(kind, PidType::PID | PidType::PIDF);
            let m = pidtune::half_rule(plant, second)?;
            let gains = pidtune::simc(&m, None, second)?;
            Ok(TuneResult {
                kind,
                gains,
                design_crossover: f64::NAN,
                report: pidtune::analyze_loop(plant, &gains)?,
                notes: vec![format!(
                    "SIMC from the half rule: k = {:.4e}, tau1 = {:.4e}, tau2 = {:.4e}, theta = {:.4e}",
                    m.k, m.tau1, m.tau2, m.theta
                )],
            })
        }
        other => Err(ControlError::invalid(
            "method",
            other,
            format!("unknown tuning method (expected {})", TUNE_METHODS.join(", ")),
        )),
    }
}

/// The loop's stability and margins as JSON: `stable`, `crossover`, `phase_margin` (degrees), `gain_margin`
/// (ratio) and `gain_margin_db`, `gain_margin_freq`, `ms`, `ms_freq`, `gain_crossovers`,
/// `closed_loop_rhp_poles`, `open_loop_rhp_poles`, `encirclements`.
pub fn loop_report_json(r: &LoopReport) -> Value {
    json!({
        "stable": r.stable,
        "crossover": json_f64(r.crossover),
        "phase_margin": json_f64(r.phase_margin),
        "gain_margin": json_f64(r.gain_margin),
        "gain_margin_db": json_f64(20.0 * r.gain_margin.log10()),
        "gain_margin_freq": json_f64(r.gain_margin_freq),
        "ms": json_f64(r.ms),
        "ms_freq": json_f64(r.ms_freq),
        "gain_crossovers": r.gain_crossovers.iter().map(|&w| json_f64(w)).collect::<Vec<_>>(),
        "closed_loop_rhp_poles": r.closed_loop_rhp_poles,
        "open_loop_rhp_poles": r.open_loop_rhp_poles,
        "encirclements": r.encirclements,
    })
}

/// Step information of the closed loop `C G / (1 + C G)` as JSON (`null` when the loop is unstable); the
/// `steady_state` is the closed loop's DC gain.
pub fn step_info_json(si: Option<&StepInfo>, plant: &Tf, g: &PidGains) -> Value {
    match si {
        None => Value::Null,
        Some(s) => json!({
            "rise_time": json_f64(s.rise_time),
            "settling_time": json_f64(s.settling_time),
            "overshoot": json_f64(s.overshoot),
            "undershoot": json_f64(s.undershoot),
            "peak": json_f64(s.peak),
            "peak_time": json_f64(s.peak_time),
            "steady_state": closed_loop(plant, g).map(|t| json_f64(t.dc_gain())).unwrap_or(Value::Null),
        }),
    }
}

/// The closed-loop step information of a proper controller (`None`: unstable loop, or an improper
/// controller, whose step response is not defined).
pub fn loop_step_info(plant: &Tf, g: &PidGains) -> Option<StepInfo> {
    if !g.is_proper() {
        return None;
    }
    closed_loop_step_info(plant, g, STEP_SAMPLES).ok().flatten()
}

/// The document of `cefas pid tune --json`: `type`, `method`, the gains `kp`, `ki`, `kd`, `tf`, `n`, the
/// figures `crossover`, `design_crossover`, `phase_margin`, `gain_margin`, `ms`, `stable`, `step_info`
/// ([`step_info_json`]), `margins` ([`loop_report_json`]), `notes` and `warnings`
/// ([`TuneResult::warnings`]).
pub fn tune_json(plant: &Tf, method: &str, r: &TuneResult) -> Value {
    let (g, rep) = (&r.gains, &r.report);
    json!({
        "type": r.kind.name(),
        "method": method,
        "kp": json_f64(g.kp),
        "ki": json_f64(g.ki),
        "kd": json_f64(g.kd),
        "tf": json_f64(g.tf),
        "n": json_f64(g.n()),
        "crossover": json_f64(rep.crossover),
        "design_crossover": json_f64(r.design_crossover),
        "phase_margin": json_f64(rep.phase_margin),
        "gain_margin": json_f64(rep.gain_margin),
        "ms": json_f64(rep.ms),
        "stable": rep.stable,
        "step_info": step_info_json(loop_step_info(plant, g).as_ref(), plant, g),
        "notes": r.notes,
        "warnings": r.warnings(),
        "margins": loop_report_json(rep),
    })
}

/// The document of `cefas pid eval --json` for given gains: the gains, `stable`, `step_info` and `margins`.
pub fn eval_json(plant: &Tf, g: &PidGains, rep: &LoopReport) -> Value {
    json!({
        "kp": json_f64(g.kp), "ki": json_f64(g.ki), "kd": json_f64(g.kd), "n": json_f64(g.n()), "tf": json_f64(g.tf),
        "stable": rep.stable,
        "step_info": step_info_json(loop_step_info(plant, g).as_ref(), plant, g),
        "margins": loop_report_json(rep),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_method_is_named_and_simc_tunes() {
        let g = Tf::new(&[1.0], &[10.0, 11.0, 1.0]).unwrap();
        let e = tune_by_method(&g, PidType::PI, "ziegler", &TuneOptions::default(), None).unwrap_err();
        assert!(e.to_string().contains("method"), "{e}");
        let r = tune_by_method(&g, PidType::PI, "simc", &TuneOptions::default(), None);
        let r = r.unwrap_or_else(|e| panic!("simc: {e}"));
        assert!(r.report.stable && r.gains.kp > 0.0);
        let v = tune_json(&g, "simc", &r);
        assert_eq!(v["design_crossover"], json!("nan"));
        assert!(v["step_info"]["rise_time"].as_f64().unwrap() > 0.0);
    }
}
