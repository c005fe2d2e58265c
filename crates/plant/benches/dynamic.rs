//! Experiment-1-like run of the dynamic line: PRBS actuator voltage about the nominal point, roll speed and
//! heating held, 600 simulated seconds at a 0.1 s sample (6000 `Plant::step` calls), one core.
//!
//! `cargo bench -p cefas-plant --bench dynamic`; the real-time factor is 600 s over the reported time.

use cefas_lti::Plant;
use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::DynamicLine;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

/// PRBS from a 9-bit maximal LFSR (x^9 + x^5 + 1), one bit per `hold` samples.
fn prbs(n: usize, hold: usize, lo: f64, hi: f64) -> Vec<f64> {
    let mut reg: u16 = 0x1ff;
    let mut out = Vec::with_capacity(n);
    let mut bit = 1;
    for i in 0..n {
        if i % hold == 0 {
            let b = ((reg >> 8) ^ (reg >> 4)) & 1;
            reg = ((reg << 1) | b) & 0x1ff;
            bit = b;
        }
        out.push(if bit == 1 { hi } else { lo });
    }
    out
}

fn bench(c: &mut Criterion) {
    let line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let u0 = line.nominal_steady_state().unwrap().inputs;
    let n = 6000;
    let v = prbs(n, 2, u0[0] - 1.0, u0[0] + 1.0);
    let mut g = c.benchmark_group("dynamic_line");
    g.sample_size(10);
    g.measurement_time(std::time::Duration::from_secs(15));
    g.bench_function("experiment1_prbs_600s", |b| {
        b.iter_batched(
            || line.clone(),
            |mut l| {
                for vk in &v {
                    l.step(&[*vk, u0[1], u0[2]], 0.1).unwrap();
                }
                l
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
