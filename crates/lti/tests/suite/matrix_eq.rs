//! Real Schur form (with reordering), Lyapunov, Stein and Sylvester equations. Golden values: scipy
//! (tools/gen_riccati.py, riccati_lyap.json); structural checks on seeded random matrices.

use cefas_lti::linalg::{self, Mat};
use cefas_lti::matrix_eq::{dlyap, lyap, ordered_schur, real_schur, sylvester};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use cefas_testkit::fixture_mat as mat;

fn random(rng: &mut impl Rng, n: usize) -> Mat {
    Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0))
}

use cefas_testkit::rel_fro as rel;

#[test]
fn lyapunov_residuals_vanish() {
    let a = Mat::from_fn(3, 3, |i, j| {
        [[-1.0, 2.0, 0.0], [0.0, -3.0, 1.0], [0.5, 0.0, -2.0]][i][j]
    });
    let q = linalg::eye(3);
    let x = lyap(&a, &q).unwrap();
    let r = &(&(&a * &x) + &(&x * &linalg::transpose(&a))) + &q;
    assert!(linalg::norm_max(&r) < 1e-12);
    let ad = linalg::scale(&a, 0.2);
    let x = dlyap(&ad, &q).unwrap();
    let r = &(&(&(&ad * &x) * &linalg::transpose(&ad)) - &x) + &q;
    assert!(linalg::norm_max(&r) < 1e-12);
}

#[test]
fn schur_form_is_orthogonal_similarity() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for n in [1usize, 2, 3, 5, 8, 17, 40, 90] {
        let a = random(&mut rng, n);
        let s = real_schur(&a).unwrap();
        let back = &s.z * &s.t * linalg::transpose(&s.z);
        assert!(
            rel(&back, &a) < 1e-13 * (n as f64).max(1.0),
            "n={n}: {}",
            rel(&back, &a)
        );
        let ztz = linalg::transpose(&s.z) * &s.z;
        assert!(linalg::norm_max(&(&ztz - &linalg::eye(n))) < 1e-13 * n as f64);
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(s.t[(i, j)], 0.0);
            }
        }
        // no two consecutive nonzero subdiagonals
        for k in 0..n.saturating_sub(2) {
            assert!(s.t[(k + 1, k)] == 0.0 || s.t[(k + 2, k + 1)] == 0.0);
        }
        // eigenvalues agree with faer's
        let mut e1: Vec<_> = s.eigenvalues().iter().map(|c| (c.re, c.im)).collect();
        let mut e2: Vec<_> = linalg::eigenvalues(&a).unwrap().iter().map(|c| (c.re, c.im)).collect();
        e1.sort_by(|x, y| x.partial_cmp(y).unwrap());
        e2.sort_by(|x, y| x.partial_cmp(y).unwrap());
        for (x, y) in e1.iter().zip(&e2) {
            assert!((x.0 - y.0).abs() + (x.1 - y.1).abs() < 1e-9, "n={n}: {x:?} vs {y:?}");
        }
    }
}

#[test]
fn ordered_schur_puts_selected_eigenvalues_first() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in [2usize, 4, 7, 16, 33, 64] {
        let a = random(&mut rng, n);
        let expected = linalg::eigenvalues(&a).unwrap().iter().filter(|l| l.re < 0.0).count();
        let (s, k) = ordered_schur(&a, |l| l.re < 0.0).unwrap();
        assert_eq!(k, expected, "n={n}");
        let ev = s.eigenvalues();
        assert!(ev[..k].iter().all(|l| l.re < 0.0), "n={n}: {ev:?}");
        assert!(ev[k..].iter().all(|l| l.re >= 0.0), "n={n}: {ev:?}");
        let back = &s.z * &s.t * linalg::transpose(&s.z);
        assert!(rel(&back, &a) < 1e-12, "n={n}: {}", rel(&back, &a));
        // the leading k Schur vectors span an invariant subspace: A Z1 = Z1 T11
        let z1 = linalg::sub(&s.z, 0, n, 0, k);
        let t11 = linalg::sub(&s.t, 0, k, 0, k);
        let d = &(&a * &z1) - &(&z1 * &t11);
        assert!(
            linalg::norm_max(&d) < 1e-12 * n as f64,
            "n={n}: {}",
            linalg::norm_max(&d)
        );
    }
}

#[test]
fn lyap_dlyap_sylvester_match_scipy() {
    let p = format!("{}/tests/data/riccati_lyap.json", env!("CARGO_MANIFEST_DIR"));
    let d: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    for c in d["cases"].as_array().unwrap() {
        let n = c["n"].as_u64().unwrap();
        let (a, q, ad) = (mat(&c["a"]), mat(&c["q"]), mat(&c["ad"]));
        let x = lyap(&a, &q).unwrap();
        assert!(
            rel(&x, &mat(&c["x_lyap"])) < 1e-10,
            "lyap n={n}: {}",
            rel(&x, &mat(&c["x_lyap"]))
        );
        let x = dlyap(&ad, &q).unwrap();
        assert!(
            rel(&x, &mat(&c["x_dlyap"])) < 1e-10,
            "dlyap n={n}: {}",
            rel(&x, &mat(&c["x_dlyap"]))
        );
        let x = sylvester(&a, &mat(&c["b_syl"]), &mat(&c["c_syl"])).unwrap();
        assert!(
            rel(&x, &mat(&c["x_syl"])) < 1e-10,
            "sylvester n={n}: {}",
            rel(&x, &mat(&c["x_syl"]))
        );
    }
}

#[test]
fn large_lyapunov_residual_is_small() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let n = 120;
    let mut a = random(&mut rng, n);
    for i in 0..n {
        a[(i, i)] -= 8.0;
    }
    let g = random(&mut rng, n);
    let q = &g * linalg::transpose(&g);
    let x = lyap(&a, &q).unwrap();
    let r = &(&(&a * &x) + &(&x * linalg::transpose(&a))) + &q;
    let scale = linalg::norm_fro(&q) + 2.0 * linalg::norm_fro(&a) * linalg::norm_fro(&x);
    assert!(linalg::norm_fro(&r) / scale < 1e-14, "{}", linalg::norm_fro(&r) / scale);
    let ad = linalg::scale(&a, 1.0 / 20.0);
    let x = dlyap(&ad, &q).unwrap();
    let r = &(&(&(&ad * &x) * linalg::transpose(&ad)) - &x) + &q;
    assert!(linalg::norm_fro(&r) / (linalg::norm_fro(&q) + 2.0 * linalg::norm_fro(&x)) < 1e-14);
}

#[test]
fn singular_operators_are_errors() {
    // eigenvalues 1 and -1: lambda_i + lambda_j = 0
    let a = linalg::diag(&[1.0, -1.0, -2.0, -3.0, -4.0, -5.0]);
    assert!(lyap(&a, &linalg::eye(6)).is_err());
    let a = linalg::diag(&[1.0, 0.5, 0.2, 0.1, 0.3, 0.4]);
    assert!(dlyap(&a, &linalg::eye(6)).is_err());
    let a = linalg::diag(&[1.0, 2.0]);
    let b = linalg::diag(&[-1.0, 3.0]);
    assert!(sylvester(&a, &b, &linalg::eye(2)).is_err());
    assert!(sylvester(&a, &b, &linalg::eye(3)).is_err());
}
