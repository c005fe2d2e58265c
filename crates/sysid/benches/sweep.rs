//! Order sweep over poles 1..7 and zeros below the poles on 1001 samples (the thesis' B.3 record length):
//! 28 `tfest` fits (SRIVC + output-error refinement) on 801 estimation samples, validated on 200.
//!
//! Data: the B.3 PRBS preset (seed 1) through the thesis' identified model tf71 (table 3.4, zoh at 0.1 s) with
//! 5 % output noise. Run: `CARGO_TARGET_DIR=... cargo bench -p cefas-sysid --bench sweep`.

use cefas_lti::Tf;
use cefas_sysid::compare::simulate_tf;
use cefas_sysid::input::B3Preset;
use cefas_sysid::preprocess::split_at;
use cefas_sysid::sweep::{sweep, SweepOptions};
use cefas_sysid::IdData;
use criterion::{criterion_group, criterion_main, Criterion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

fn data() -> (IdData, IdData) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let sig = B3Preset::default().generate(&mut rng).unwrap();
    let tf71 = Tf::new(&[1625.0, -1295.0], &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]).unwrap();
    let y = simulate_tf(&tf71, 0, &sig.u, sig.ts, None).unwrap();
    let rms = (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
    let nz = Normal::new(0.0, 0.05 * rms).unwrap();
    let yn: Vec<f64> = y.iter().map(|v| v + nz.sample(&mut rng)).collect();
    let d = IdData::siso(yn, sig.u, sig.ts).unwrap();
    split_at(&d, 801).unwrap()
}

fn bench(c: &mut Criterion) {
    let (est, val) = data();
    let opts = SweepOptions::default();
    let rows = sweep(&est, &val, &[], &opts).unwrap();
    eprintln!(
        "sweep: {} models, best {} with validation fit {:.2} %",
        rows.len(),
        rows[0].name,
        rows[0].fit_validation
    );
    let mut g = c.benchmark_group("sysid");
    g.sample_size(10);
    g.bench_function("sweep_poles1to7_1001samples", |b| {
        b.iter(|| sweep(&est, &val, &[], &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
