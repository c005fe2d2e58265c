//! Polynomial roots and arithmetic.

use cefas_lti::poly;
use cefas_lti::C64;

#[test]
fn tf051_denominator_has_the_unstable_pair() {
    let den = [1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6];
    let r = poly::roots(&den).unwrap();
    let pair: Vec<&C64> = r.iter().filter(|z| z.re > 0.0).collect();
    assert_eq!(pair.len(), 2, "roots {r:?}");
    for z in pair {
        assert!((z.re - 6.5e-6).abs() < 0.5e-6, "{z}");
        assert!((z.im.abs() - 0.0754).abs() < 1e-4, "{z}");
    }
}

#[test]
fn roots_reproduce_the_polynomial() {
    let den = [1.0, 945.9, 5.369e6, 1.813e9, 2.32e11, 1.139e12, 1.966e13, 0.0];
    let r = poly::roots(&den).unwrap();
    assert_eq!(r.len(), 7);
    assert!(r.iter().any(|z| z.norm() == 0.0));
    for z in &r {
        let v = poly::eval_c(&den, *z).norm();
        let scale: f64 = den
            .iter()
            .enumerate()
            .map(|(i, c)| c.abs() * z.norm().powi((7 - i) as i32))
            .sum();
        assert!(v <= 1e-12 * scale.max(1e-300), "residual {v} at {z} (scale {scale})");
    }
    let back = poly::from_roots(&r);
    for (a, b) in back.iter().zip(den.iter()) {
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    }
}

#[test]
fn multiple_roots_and_arithmetic() {
    let p = poly::mul(&[1.0, 1.0], &poly::mul(&[1.0, 1.0], &[1.0, 1.0]));
    assert_eq!(p, vec![1.0, 3.0, 3.0, 1.0]);
    let r = poly::roots(&p).unwrap();
    for z in r {
        assert!((z - C64::new(-1.0, 0.0)).norm() < 1e-4);
    }
    assert_eq!(poly::add(&[1.0, 2.0], &[3.0]), vec![1.0, 5.0]);
    assert_eq!(poly::deriv(&[1.0, 3.0, 3.0, 1.0]), vec![3.0, 6.0, 3.0]);
    assert!(poly::roots(&[1.0, f64::NAN]).is_err());
    assert!(poly::roots(&[0.0, 0.0, 2.0]).unwrap().is_empty());
}
