//! The Rust side of the Python overhead benchmark (docs/benchmarks.md, "Python"): the unit step response of
//! the linear actuator (voltage -> load position, `cefas_plant::Actuator::ss_position`, table 3.2) on its
//! automatic time grid (`cefas_lti::response::time::time_vector`), the call `cefas.step(actuator, t)` makes.
//!
//! Arguments: `CALLS [N T]`: with `N T`, the grid is `N` samples over `T` seconds as numpy's `linspace(0, T, N)`
//! builds it (`k (T / (N - 1))`, the last sample exactly `T`) instead of the automatic one.
//!
//! Prints one JSON line: `{"samples": N, "calls": K, "median_s": ..., "min_s": ...}` per call. Run by
//! `crates/py/benches/step_overhead.py`, which alternates it with the Python call and python-control:
//!
//! ```text
//! CARGO_TARGET_DIR=/work/target-py cargo bench -p cefas-py --bench step_rust -- 400
//! ```

use std::time::Instant;

use cefas_lti::response::time::{step, time_vector, ResponseKind};
use cefas_plant::{Actuator, ActuatorParams};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let calls: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(400);
    let grid: Option<(usize, f64)> = match (args.get(1), args.get(2)) {
        (Some(n), Some(t)) => Some((n.parse().expect("N"), t.parse().expect("T"))),
        _ => None,
    };
    let ss = Actuator::full(&ActuatorParams::default())
        .and_then(|a| a.ss_position())
        .expect("actuator model");
    let t = match grid {
        Some((n, tf)) => {
            let h = tf / (n - 1) as f64;
            let mut t: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
            t[n - 1] = tf;
            t
        }
        None => time_vector(&ss, None, None, ResponseKind::Step).expect("time grid"),
    };
    for _ in 0..20 {
        std::hint::black_box(step(&ss, &t, false).expect("step"));
    }
    let mut times = Vec::with_capacity(calls);
    for _ in 0..calls {
        let t0 = Instant::now();
        let r = step(std::hint::black_box(&ss), std::hint::black_box(&t), false).expect("step");
        times.push(t0.elapsed().as_secs_f64());
        std::hint::black_box(r);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"samples\": {}, \"calls\": {}, \"median_s\": {:e}, \"min_s\": {:e}}}",
        t.len(),
        calls,
        times[calls / 2],
        times[0]
    );
}
