//! Analysis at scale: [`analyze_model`] (poles, zeros, DC gain, stability, staircase structure, step
//! characteristics, margins) of the python-control `rss` models of tools/gen_lti_scale.py with 10, 50, 100,
//! 300 and 500 states. The peer, tools/peers/lti_scale_bench.py, times python-control on the same models.
//!
//! Run: `cargo bench -p cefas-lti --bench scale` (short measurement times: a 500-state analysis takes seconds).

use std::hint::black_box;
use std::time::Duration;

use cefas_lti::analysis::analyze_model;
use cefas_lti::{linalg, Model, Ss};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use serde_json::Value;

fn models() -> Vec<(usize, Ss)> {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/scale_fixtures.json");
    let fx: Value = serde_json::from_str(&std::fs::read_to_string(p).expect("fixture")).expect("json");
    let mat = |v: &Value| {
        let rows: Vec<Vec<f64>> = v
            .as_array()
            .expect("rows")
            .iter()
            .map(|r| {
                r.as_array()
                    .expect("row")
                    .iter()
                    .map(|x| x.as_f64().expect("number"))
                    .collect()
            })
            .collect();
        linalg::from_rows("fixture", &rows).expect("matrix")
    };
    fx["models"]
        .as_array()
        .expect("models")
        .iter()
        .map(|m| {
            let n = m["n"].as_u64().expect("n") as usize;
            let ss = Ss::new(mat(&m["a"]), mat(&m["b"]), mat(&m["c"]), mat(&m["d"])).expect("model");
            (n, ss)
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("analyze_model");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (n, ss) in models() {
        let model = Model::Ss(ss);
        g.bench_with_input(BenchmarkId::from_parameter(n), &model, |b, m| {
            b.iter(|| black_box(analyze_model(black_box(m))))
        });
    }
    g.finish();
}

criterion_group!(scale, benches);
criterion_main!(scale);
