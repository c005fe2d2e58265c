//! Root locus against python-control 0.10.1 `root_locus_map` at given gains; branch continuity and the
//! adaptive gain grid near breakaway points.

use cefas_lti::model_file::model_from_value;
use cefas_lti::response::rlocus::{breakaway_points, match_roots, pzmap_tf, rlocus, rlocus_at};
use cefas_lti::{Model, Tf, C64};
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/response_rlocus.json"))
        .expect("fixture");
    serde_json::from_str(&s).expect("json")
}

#[test]
fn closed_loop_poles_match_root_locus_map() {
    let fx = fixture();
    let mut n = 0;
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let Model::Tf(tf) = model_from_value(&case["model"]).unwrap() else {
            continue;
        };
        let gains: Vec<f64> = serde_json::from_value(case["gains"].clone()).unwrap();
        let ours = rlocus_at(&tf, &gains).unwrap();
        for (g, row) in case["roots"].as_array().unwrap().iter().enumerate() {
            let r: Vec<C64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|z| C64::new(z[0].as_f64().unwrap_or(f64::INFINITY), z[1].as_f64().unwrap_or(0.0)))
                .collect();
            let matched = match_roots(&r, &ours[g]);
            let scale = r
                .iter()
                .filter(|z| z.re.is_finite())
                .map(|z| z.norm())
                .fold(1.0f64, f64::max);
            for (idx, (a, b)) in r.iter().zip(&matched).enumerate() {
                if a.re.is_infinite() {
                    assert!(b.re.is_infinite(), "{name} k = {}: {b:?} should be infinite", gains[g]);
                    continue;
                }
                // A root of multiplicity m is only determined to eps^(1/m) (both here and in numpy): isolated
                // roots are compared one by one, clusters through the polynomial below.
                let isolated = r
                    .iter()
                    .enumerate()
                    .all(|(o, z)| o == idx || (z - a).norm() > 1e-2 * scale);
                if isolated {
                    assert!(
                        (a - b).norm() <= 1e-6 * scale,
                        "{name} k = {}: {b:?} vs {a:?}",
                        gains[g]
                    );
                }
            }
            // The monic closed-loop polynomials built from both root sets agree.
            let finite = |v: &[C64]| v.iter().copied().filter(|z| z.re.is_finite()).collect::<Vec<_>>();
            let pa = cefas_lti::poly::from_roots(&finite(&r));
            let pb = cefas_lti::poly::from_roots(&finite(&matched));
            assert_eq!(pa.len(), pb.len(), "{name}");
            let cmax = pa.iter().fold(1.0f64, |m, c| m.max(c.abs()));
            for (x, y) in pa.iter().zip(&pb) {
                assert!(
                    (x - y).abs() <= 1e-9 * cmax,
                    "{name} k = {}: polynomial {pb:?} vs {pa:?}",
                    gains[g]
                );
            }
        }
        n += 1;
    }
    assert!(n >= 15, "{n}");
}

#[test]
fn branches_are_continuous_and_dense_at_breakaway() {
    // L = 1/(s (s + 2)): poles meet at s = -1 for k = 1, then split vertically.
    let l = Tf::new(&[1.0], &[1.0, 2.0, 0.0]).unwrap();
    let bp = breakaway_points(&l).unwrap();
    assert_eq!(bp.len(), 1);
    assert!((bp[0].0 - 1.0).abs() < 1e-12 && (bp[0].1 - C64::new(-1.0, 0.0)).norm() < 1e-12);
    let rl = rlocus(&l).unwrap();
    assert!(rl.gains.windows(2).all(|w| w[1] > w[0]));
    assert!(
        rl.gains.iter().any(|&k| (k - 1.0).abs() < 1e-12),
        "breakaway gain is on the grid"
    );
    // Continuity: successive points on a branch never jump by more than 5 % of the root scale (+ margin).
    for g in 1..rl.gains.len() {
        for b in 0..2 {
            let d = (rl.roots[g][b] - rl.roots[g - 1][b]).norm();
            let s = 2.0 + 0.5 * (rl.roots[g][b].norm() + rl.roots[g - 1][b].norm());
            assert!(d <= 0.05 * s * 1.0001, "jump {d} at k = {}", rl.gains[g]);
        }
    }
    // Denser near k = 1 than far away.
    let near = rl.gains.iter().filter(|&&k| (0.9..1.1).contains(&k)).count();
    let far = rl.gains.iter().filter(|&&k| (9.0..11.0).contains(&k)).count();
    assert!(near > far, "near {near}, far {far}");
    let pz = pzmap_tf(&l).unwrap();
    assert_eq!(pz.poles.len(), 2);
    assert!(pz.zeros.is_empty());
}

#[test]
fn biproper_loop_sends_a_root_to_infinity() {
    // L = (s + 1)/(-s + 2)... leading coefficient of D + k N cancels at k = 1.
    let l = Tf::new(&[1.0, 1.0], &[-1.0, 2.0]).unwrap();
    let r = rlocus_at(&l, &[0.5, 1.0]).unwrap();
    assert!(r[1][0].re.is_infinite());
    assert!(r[0][0].re.is_finite());
}

/// A loop whose reference gain `|D(j wn)/N(j wn)|` is finite but overflows when widened by 1e4 (1/(s + 1e102)^3;
/// the degree-500 denominator of `scale::degree_500_transfer_function` did the same under `cefas plot rlocus`):
/// the gain grid stays finite instead of panicking on a NaN gain in its sort.
#[test]
fn overflowing_reference_gains_do_not_panic() {
    let l = cefas_lti::Tf::new(&[1.0], &[1.0, 3e102, 3e204, 1e306]).unwrap();
    if let Ok(r) = cefas_lti::response::rlocus::rlocus(&l) {
        assert!(r.gains.iter().all(|g| g.is_finite()));
    }
}
