//! Shared helpers of the analysis tests: the fixture of tools/gen_lti_analysis.py and comparisons.
#![allow(dead_code)]

use cefas_lti::linalg::{self, Mat};
use cefas_lti::{Domain, Ss, Tf, C64};
use serde_json::Value;

/// The parsed fixture file.
pub fn fixture() -> Value {
    let s = include_str!("../../data/analysis_fixtures.json");
    serde_json::from_str(s).expect("fixture parses")
}

/// All systems of the fixture (the shared list plus the extras).
pub fn all_systems() -> Vec<Value> {
    let f = fixture();
    let mut v = f["systems"].as_array().unwrap().clone();
    v.extend(f["extra"].as_array().unwrap().iter().cloned());
    v
}

/// A system by name.
pub fn system(name: &str) -> Value {
    all_systems()
        .into_iter()
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("no fixture {name}"))
}

pub fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

pub fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(f64s).collect()
}

pub fn mat(v: &Value, r: usize, c: usize) -> Mat {
    let rr = rows(v);
    if rr.is_empty() {
        return Mat::zeros(r, c);
    }
    linalg::from_rows("fixture", &rr).unwrap()
}

pub fn cplx(v: &Value) -> Vec<C64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| C64::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

pub fn domain(s: &Value) -> Domain {
    match s["ts"].as_f64() {
        Some(ts) => Domain::discrete(ts).unwrap(),
        None => Domain::Continuous,
    }
}

/// The state-space realization stored in the fixture.
pub fn ss(s: &Value) -> Ss {
    let a = rows(&s["ss"]["a"]);
    let n = a.len();
    let d = rows(&s["ss"]["d"]);
    let (p, m) = (d.len(), d.first().map_or(0, |r| r.len()));
    Ss::with_domain(
        mat(&s["ss"]["a"], n, n),
        mat(&s["ss"]["b"], n, m),
        mat(&s["ss"]["c"], p, n),
        mat(&s["ss"]["d"], p, m),
        domain(s),
    )
    .unwrap()
}

/// The transfer function of a SISO tf fixture.
pub fn tf(s: &Value) -> Option<Tf> {
    let t = s.get("model_tf")?;
    Some(Tf::with_domain(&f64s(&t["num"]), &f64s(&t["den"]), domain(s)).unwrap())
}

/// Greedy nearest matching of two root sets; returns the largest distance relative to `max(1, |x|)`.
pub fn match_roots(a: &[C64], b: &[C64]) -> f64 {
    assert_eq!(a.len(), b.len(), "root counts differ: {a:?} vs {b:?}");
    let mut used = vec![false; b.len()];
    let mut worst = 0.0f64;
    // Sort by magnitude so that clustered roots are matched consistently.
    let mut order: Vec<usize> = (0..a.len()).collect();
    order.sort_by(|&i, &j| b_norm(a[j]).total_cmp(&b_norm(a[i])));
    for &i in &order {
        let x = a[i];
        let (j, d) = b
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, y)| (j, (x - y).norm()))
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .unwrap();
        used[j] = true;
        worst = worst.max(d / x.norm().max(1.0));
    }
    worst
}

fn b_norm(x: C64) -> f64 {
    x.norm()
}

/// Relative difference `|a - b| / max(|b|, floor)`.
pub fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

/// The stored frequency-response samples: `(w, G)` with `G[i][j]`.
pub fn freq_samples(v: &Value) -> Vec<(f64, Vec<Vec<C64>>)> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let re = rows(&s["re"]);
            let im = rows(&s["im"]);
            let g = re
                .iter()
                .zip(im.iter())
                .map(|(r, i)| r.iter().zip(i.iter()).map(|(x, y)| C64::new(*x, *y)).collect())
                .collect();
            (s["w"].as_f64().unwrap(), g)
        })
        .collect()
}
