//! The study's results as JSON documents (what `cefas evaluate`, `cefas train` and `cefas compare` print):
//! numbers by `cefas_lti::export::json_f64` (non-finite values as `"inf"`, `"-inf"`, `"nan"`).

use cefas_control::{TrackingMetrics, TrackingSummary};
use cefas_lti::export::json_f64 as jf;
use serde_json::{json, Value};

use crate::study::evaluate::PlantEvaluation;
use crate::study::table_5_2::Table52Row;

/// A tracking summary: `references`, `terminations`, `mean_steady_state_error_pct`,
/// `max_steady_state_error_pct`, `mean_iae`, `mean_overshoot_pct`, `mean_settling_time_s`, `settled`.
pub fn summary_json(s: &TrackingSummary) -> Value {
    json!({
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

/// One rollout's figures: `reference`, `iae`, `overshoot_pct`, `settling_time_s` (`null`: not settled),
/// `steady_state_error`, `steady_state_error_pct`, `terminated`.
pub fn rollout_json(m: &TrackingMetrics) -> Value {
    json!({
        "reference": jf(m.reference),
        "iae": jf(m.iae),
        "overshoot_pct": jf(m.overshoot_pct),
        "settling_time_s": m.settling_time.map(jf),
        "steady_state_error": jf(m.steady_state_error),
        "steady_state_error_pct": jf(m.steady_state_error_pct),
        "terminated": m.terminated,
    })
}

/// An evaluation on one plant: `plant`, `horizon_s`, `references`, `controllers` (each `name`, `label`,
/// `note`, `summary` ([`summary_json`]) and `rollouts` ([`rollout_json`])) and `missing`.
pub fn evaluation_json(ev: &PlantEvaluation) -> Value {
    json!({
        "plant": ev.plant,
        "horizon_s": jf(ev.horizon_s),
        "references": ev.references.iter().map(|&r| jf(r)).collect::<Vec<_>>(),
        "controllers": ev.controllers.iter().map(|c| json!({
            "name": c.name,
            "label": c.label,
            "note": c.note,
            "summary": summary_json(&c.summary),
            "rollouts": c.metrics.iter().map(rollout_json).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "missing": ev.missing,
    })
}

/// Table 5.2's rows side by side (`cefas compare --format json`): `{"rows": [...]}` with `plant`,
/// `controller`, `kp`, `ki`, `kd`, `n` (`null` without gains), `rise_time`, `settling_time`, `overshoot`,
/// `phase_margin`, `stable`, `note`.
pub fn table_5_2_json(rows: &[Table52Row]) -> Value {
    let v: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "plant": r.plant, "controller": r.controller,
                "kp": r.gains.map(|g| jf(g.kp)), "ki": r.gains.map(|g| jf(g.ki)),
                "kd": r.gains.map(|g| jf(g.kd)), "n": r.gains.map(|g| jf(g.n())),
                "rise_time": jf(r.rise), "settling_time": jf(r.settling), "overshoot": jf(r.overshoot),
                "phase_margin": jf(r.phase_margin), "stable": r.stable, "note": r.note,
            })
        })
        .collect();
    json!({ "rows": v })
}

/// A transfer function as JSON: `num`, `den` (descending powers), `poles`, `zeros` (`[re, im]` pairs), `text`.
pub fn tf_json(tf: &cefas_lti::Tf) -> cefas_lti::Result<Value> {
    use cefas_lti::export::{json_complex, json_vec};
    Ok(json!({
        "num": json_vec(tf.num()),
        "den": json_vec(tf.den()),
        "poles": json_complex(&tf.poles()?),
        "zeros": json_complex(&tf.zeros()?),
        "text": tf.to_string(),
    }))
}

/// The structure of a plant model (`cefas_plant::structure::analyze`) as JSON, with the LTI core's PBH test of
/// `sys` under `pbh_lti` (`controllable`, `observable`, `min_ctrb_margin`, `min_obsv_margin`, `tol`).
pub fn structure_json(s: &cefas_plant::structure::Structure, sys: &cefas_lti::Ss) -> Value {
    let lti = cefas_lti::analysis::pbh(sys).ok().map(|r| {
        json!({
            "controllable": r.controllable(),
            "observable": r.observable(),
            "min_ctrb_margin": jf(r.min_ctrb_margin()),
            "min_obsv_margin": jf(r.min_obsv_margin()),
            "tol": jf(r.tol),
        })
    });
    let mut v = cefas_lti::export::to_json_value(s).unwrap_or(Value::Null);
    v["pbh_lti"] = lti.unwrap_or(Value::Null);
    v
}

/// The structure of a plant model as text: naive and scaled ranks with their conditions, PBH margins per mode,
/// minimality.
pub fn structure_text(s: &cefas_plant::structure::Structure) -> String {
    let mut t = format!(
        "naive rank: controllability {}/{} (cond {:.2e}), observability {}/{} (cond {:.2e})\n",
        s.naive_controllability.rank,
        s.n_states,
        s.naive_controllability.condition,
        s.naive_observability.rank,
        s.n_states,
        s.naive_observability.condition
    );
    t += &format!(
        "scaled rank (balanced, time-scaled, normalized): controllability {}/{} (cond {:.2e}), observability {}/{} \
         (cond {:.2e})\n",
        s.scaled_controllability.rank,
        s.n_states,
        s.scaled_controllability.condition,
        s.scaled_observability.rank,
        s.n_states,
        s.scaled_observability.condition
    );
    t += &format!("PBH per mode (relative margins, tol {:.0e}):\n", s.pbh_tol);
    for m in &s.pbh {
        t += &format!(
            "  {:>12.5e} {:+12.5e}j   ctrb {:.3e}   obsv {:.3e}\n",
            m.eigenvalue[0], m.eigenvalue[1], m.controllability_margin, m.observability_margin
        );
    }
    t + &format!("minimal (controllable and observable): {}\n", s.minimal)
}

/// Complex numbers as text (`none` when empty): `re` or `re+imj`, six significant decimals.
pub fn complex_text(v: &[cefas_lti::C64]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.iter()
        .map(|c| {
            if c.im == 0.0 {
                format!("{:.6e}", c.re)
            } else {
                format!("{:.6e}{:+.6e}j", c.re, c.im)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The line's trim as JSON: `target`, `output`, `position`, `voltage`, `gap`, `slope`, `state`.
pub fn trim_json(t: &cefas_plant::linearize::Trim) -> Value {
    json!({
        "target": jf(t.target), "output": jf(t.output), "position": jf(t.position),
        "voltage": jf(t.voltage), "gap": jf(t.gap), "slope": jf(t.slope),
        "state": t.state.iter().map(|&v| jf(v)).collect::<Vec<_>>(),
    })
}

/// A state-space model's matrices as JSON: `a`, `b`, `c`, `d` (lists of rows).
pub fn ss_json(s: &cefas_lti::Ss) -> Value {
    use cefas_lti::export::json_mat;
    json!({"a": json_mat(s.a()), "b": json_mat(s.b()), "c": json_mat(s.c()), "d": json_mat(s.d())})
}
