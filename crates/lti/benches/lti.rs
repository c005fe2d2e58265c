//! Benchmarks of the response routines against python-control (tools/peers/lti_bench.py does the same work):
//! the step response of the 7-state thesis actuator (tools/lti_systems.py "actuator7") over 10 000 samples,
//! and all stability margins of the thesis loop tf71.
//!
//! Run: `cargo bench -p cefas-lti --bench lti`.

use std::hint::black_box;

use cefas_lti::response::margins::all_margins_tf;
use cefas_lti::response::time::step;
use cefas_lti::{Ss, Tf};
use criterion::{criterion_group, criterion_main, Criterion};

/// The actuator of thesis script B.1 (same numbers as tools/lti_systems.py `actuator_7`).
fn actuator7() -> Ss {
    let (la, ra, damp, j, ke, kt) = (6.4e-3, 2.2, 8e-5, 5.3e-5, 0.121, 0.121);
    let (km, ks, lead, ml, ms, cs) = (1e7, 1.8e5, 2.4e-3, 2000.0, 2.0, 1.2e3);
    let h = lead / (2.0 * std::f64::consts::PI);
    let a = vec![
        vec![-ra / la, -ke / la, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![kt / j, -damp / j, -h * h * km / j, 0.0, h * km / j, 0.0, 0.0],
        vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![0.0, 0.0, h * km / ms, -cs / ms, -(ks + km) / ms, cs / ms, ks / ms],
        vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        vec![0.0, 0.0, 0.0, cs / ml, ks / ml, -cs / ml, -ks / ml],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
    ];
    let b: Vec<Vec<f64>> = (0..7).map(|i| vec![if i == 0 { 1.0 / la } else { 0.0 }]).collect();
    let c = vec![vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]];
    Ss::from_rows(&a, &b, &c, &[vec![0.0]]).expect("actuator")
}

fn tf71() -> Tf {
    Tf::new(&[1625.0, -1295.0], &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]).expect("tf71")
}

fn benches(c: &mut Criterion) {
    let sys = actuator7();
    // 10 000 samples over 1 s (the same grid as the peer script).
    let t: Vec<f64> = (0..10_000).map(|k| k as f64 * (1.0 / 9_999.0)).collect();
    c.bench_function("step_actuator7_10k", |bch| {
        bch.iter(|| black_box(step(black_box(&sys), black_box(&t), false).expect("step")))
    });
    let l = tf71();
    c.bench_function("all_margins_tf71", |bch| {
        bch.iter(|| black_box(all_margins_tf(black_box(&l)).expect("margins")))
    });
}

criterion_group!(lti, benches);
criterion_main!(lti);
