//! Property: c2d (zoh) followed by d2c returns the continuous model (random stable and unstable systems,
//! sample times short enough that no eigenvalue of `Ad` reaches the negative real axis).

use cefas_lti::discretize::{c2d, d2c, C2dMethod};
use cefas_lti::linalg::Mat;
use cefas_lti::Ss;
use proptest::prelude::*;

fn system(n: usize, m: usize, vals: &[f64]) -> Ss {
    let a = Mat::from_fn(n, n, |i, j| vals[i * n + j]);
    let b = Mat::from_fn(n, m, |i, j| vals[n * n + i * m + j]);
    let c = Mat::from_fn(1, n, |_, j| vals[n * n + n * m + j]);
    Ss::new(a, b, c, Mat::zeros(1, m)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn c2d_then_d2c_round_trip(n in 1usize..6, m in 1usize..3, ts in 0.01f64..0.3,
                               vals in proptest::collection::vec(-2.0f64..2.0, 60)) {
        let sys = system(n, m, &vals);
        let sd = c2d(&sys, ts, C2dMethod::Zoh).unwrap();
        let back = d2c(&sd).unwrap();
        let scale = 1.0 + (0..n).flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| sys.a()[(i, j)].abs()).fold(0.0, f64::max);
        for i in 0..n {
            for j in 0..n {
                prop_assert!((back.a()[(i, j)] - sys.a()[(i, j)]).abs() < 1e-9 * scale,
                    "A[{i}][{j}] {} vs {}", back.a()[(i, j)], sys.a()[(i, j)]);
            }
            for j in 0..m {
                prop_assert!((back.b()[(i, j)] - sys.b()[(i, j)]).abs() < 1e-9 * scale);
            }
        }
    }
}
