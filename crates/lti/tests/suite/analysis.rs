//! Analysis against python-control / scipy golden values (tools/gen_lti_analysis.py) and the thesis facts.

use crate::common::*;
use cefas_lti::analysis::{self, GramKind};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::{convert, Ss, C64};

#[test]
fn poles_match_the_fixture() {
    for s in all_systems() {
        let sys = ss(&s);
        let p = sys.poles().unwrap();
        let e = cplx(&s["poles"]);
        // Multiple poles (1/(s+1)^3, the 6th-order multiple pole) are only determined to eps^(1/k).
        let tol = if s["name"] == "high_order6" || s["name"] == "third_order_lag" {
            1e-2
        } else {
            1e-7
        };
        let d = match_roots(&p, &e);
        assert!(d < tol, "{}: poles differ by {d:e}: {p:?} vs {e:?}", s["name"]);
    }
}

#[test]
fn invariant_zeros_match_the_fixture() {
    let mut worst = 0.0f64;
    for s in all_systems() {
        let sys = ss(&s);
        let z = analysis::zeros(&sys).unwrap();
        let e = cplx(&s["zeros"]);
        assert_eq!(z.len(), e.len(), "{}: zeros {z:?} vs {e:?}", s["name"]);
        if z.is_empty() {
            continue;
        }
        let d = match_roots(&z, &e);
        assert!(d < 1e-6, "{}: zeros differ by {d:e}: {z:?} vs {e:?}", s["name"]);
        worst = worst.max(d);
    }
    eprintln!("zeros: worst relative mismatch {worst:.2e}");
}

#[test]
fn slicot_ab08nd_example_zeros() {
    // SLICOT AB08ND example (shared/reference/slicot_examples/AB08ND.dat / .res): n = 6, m = 2, p = 3;
    // published finite invariant zeros 2.0 and -1.0.
    let a = linalg::diag(&[1.0, 1.0, 3.0, -4.0, -1.0, 3.0]);
    let b = linalg::from_rows(
        "b",
        &[
            vec![0.0, -1.0],
            vec![-1.0, 0.0],
            vec![1.0, -1.0],
            vec![0.0, 0.0],
            vec![0.0, 1.0],
            vec![-1.0, -1.0],
        ],
    )
    .unwrap();
    let c = linalg::from_rows(
        "c",
        &[
            vec![1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
            vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
        ],
    )
    .unwrap();
    let sys = Ss::new(a, b, c, Mat::zeros(3, 2)).unwrap();
    let z = analysis::zeros(&sys).unwrap();
    let d = match_roots(&z, &[C64::new(2.0, 0.0), C64::new(-1.0, 0.0)]);
    assert!(d < 1e-10, "zeros {z:?}");
    // The published controllable/observable subspace dimensions are 5 and 5 (input decoupling zero -4,
    // output decoupling zero -1).
    let r = analysis::pbh(&sys).unwrap();
    let unc = r.uncontrollable_modes();
    let uno = r.unobservable_modes();
    assert_eq!(unc.len(), 1, "{unc:?}");
    assert!((unc[0] - C64::new(-4.0, 0.0)).norm() < 1e-10);
    assert_eq!(uno.len(), 1, "{uno:?}");
    assert!((uno[0] - C64::new(-1.0, 0.0)).norm() < 1e-10);
}

#[test]
fn dc_gain_matches_the_fixture() {
    for s in all_systems() {
        let sys = ss(&s);
        let g = analysis::dc_gain(&sys).unwrap();
        let exp = &s["dc_gain"];
        for i in 0..sys.n_outputs() {
            for j in 0..sys.n_inputs() {
                let v = g[(i, j)];
                if s["dc_gain_inf"][i][j].as_bool().unwrap() {
                    assert!(
                        v.is_infinite(),
                        "{}: dc gain ({i},{j}) = {v}, expected infinite",
                        s["name"]
                    );
                } else {
                    let e = exp[i][j].as_f64().unwrap();
                    assert!(rel(v, e, 1e-12) < 1e-8, "{}: dc gain ({i},{j}) {v} vs {e}", s["name"]);
                }
            }
        }
    }
}

#[test]
fn naive_ranks_match_numpy_matrix_rank() {
    for s in all_systems() {
        let sys = ss(&s);
        let rc = analysis::ctrb_rank(&sys, None).unwrap();
        let ro = analysis::obsv_rank(&sys, None).unwrap();
        assert_eq!(
            rc.rank as i64,
            s["ctrb_rank"].as_i64().unwrap(),
            "{} ctrb {:?}",
            s["name"],
            rc
        );
        assert_eq!(
            ro.rank as i64,
            s["obsv_rank"].as_i64().unwrap(),
            "{} obsv {:?}",
            s["name"],
            ro
        );
    }
}

#[test]
fn ctrb_obsv_matrices() {
    let a = linalg::from_rows("a", &[vec![0.0, 1.0], vec![-2.0, -3.0]]).unwrap();
    let b = linalg::col_vec(&[0.0, 1.0]);
    let c = linalg::row_vec(&[1.0, 0.0]);
    let k = analysis::ctrb(&a, &b);
    assert_eq!(linalg::to_rows(&k), vec![vec![0.0, 1.0], vec![1.0, -3.0]]);
    let o = analysis::obsv(&a, &c);
    assert_eq!(linalg::to_rows(&o), vec![vec![1.0, 0.0], vec![0.0, 1.0]]);
}

#[test]
fn pbh_agrees_with_the_minimal_order() {
    for s in all_systems() {
        let sys = ss(&s);
        let r = analysis::pbh(&sys).unwrap();
        let nmin = s["minimal_order"].as_u64().unwrap() as usize;
        let n = sys.n_states();
        let bad = r.modes.iter().filter(|m| !m.controllable || !m.observable).count();
        assert!(
            bad >= n - nmin,
            "{}: PBH finds {bad} non-minimal modes, expected at least {} ({:?})",
            s["name"],
            n - nmin,
            r.modes
        );
        if nmin == n {
            assert!(
                r.controllable() && r.observable(),
                "{}: minimal system judged non-minimal by PBH: {:?}",
                s["name"],
                r.modes
            );
        }
    }
}

#[test]
fn pbh_names_the_decoupled_modes() {
    for name in ["nonmin_diag", "nonmin_rot", "nonmin_mimo"] {
        let s = system(name);
        let r = analysis::pbh(&ss(&s)).unwrap();
        let unc: Vec<f64> = r.uncontrollable_modes().iter().map(|z| z.re).collect();
        let uno: Vec<f64> = r.unobservable_modes().iter().map(|z| z.re).collect();
        let eu = f64s(&s["uncontrollable"]);
        let eo = f64s(&s["unobservable"]);
        assert_eq!(unc.len(), eu.len(), "{name}: {unc:?} vs {eu:?}; {:?}", r.modes);
        assert_eq!(uno.len(), eo.len(), "{name}: {uno:?} vs {eo:?}; {:?}", r.modes);
        for (x, y) in unc.iter().zip(eu.iter()) {
            assert!((x - y).abs() < 1e-8, "{name}: {x} vs {y}");
        }
        for (x, y) in uno.iter().zip(eo.iter()) {
            assert!((x - y).abs() < 1e-8, "{name}: {x} vs {y}");
        }
        assert!(!analysis::is_controllable(&ss(&s)).unwrap() || eu.is_empty());
    }
}

#[test]
fn actuator_is_minimal_by_pbh_but_not_by_naive_rank() {
    let s = system("actuator7");
    let sys = ss(&s);
    let rc = analysis::ctrb_rank(&sys, None).unwrap();
    let ro = analysis::obsv_rank(&sys, None).unwrap();
    assert!(rc.rank < 7 && ro.rank < 7, "naive ranks {} {}", rc.rank, ro.rank);
    let r = analysis::pbh(&sys).unwrap();
    assert!(r.controllable() && r.observable(), "{:?}", r.modes);
    assert!(analysis::is_controllable(&sys).unwrap());
    assert!(analysis::is_observable(&sys).unwrap());
    // The margins pass the tolerance by orders of magnitude, and scaling improves the eigenvector condition.
    assert!(r.min_ctrb_margin() > 10.0 * r.tol, "{:?}", r.modes);
    assert!(r.min_obsv_margin() > 10.0 * r.tol, "{:?}", r.modes);
    assert!(
        r.scaled.cond_after <= r.scaled.cond_before,
        "{:?}",
        (r.scaled.cond_before, r.scaled.cond_after)
    );
    eprintln!(
        "actuator7: naive ranks ctrb {} obsv {} (tol {:.2e} / {:.2e}); PBH min margins ctrb {:.3e} obsv {:.3e} (tol {:.0e}); eigenvector cond {:.3e} -> {:.3e}",
        rc.rank, ro.rank, rc.tol, ro.tol, r.min_ctrb_margin(), r.min_obsv_margin(), r.tol, r.scaled.cond_before, r.scaled.cond_after
    );
    // The transfer function voltage -> x_L has 7 poles and 1 zero, at -Ks/Cs = -150.
    let z = analysis::zeros(&sys).unwrap();
    assert_eq!(z.len(), 1);
    assert!((z[0].re + 150.0).abs() < 1e-6 * 150.0, "{z:?}");
}

#[test]
fn thesis_tf051_pole_pair_and_tf71_zero() {
    let s = system("tf051");
    let sys = convert::tf2ss(&tf(&s).unwrap()).unwrap();
    let p = sys.poles().unwrap();
    let pair: Vec<&C64> = p.iter().filter(|z| z.re > 0.0).collect();
    assert_eq!(pair.len(), 2, "{p:?}");
    for z in pair {
        assert!(
            (z.re - 6.5e-6).abs() < 0.5e-6 && (z.im.abs() - 0.0754).abs() < 1e-4,
            "{z}"
        );
    }
    let s = system("tf71");
    let z = analysis::zeros(&convert::tf2ss(&tf(&s).unwrap()).unwrap()).unwrap();
    assert_eq!(z.len(), 1);
    assert!((z[0].re - 0.797).abs() < 5e-4 && z[0].im == 0.0, "{z:?}");
}

fn mat_rel_err(x: &Mat, e: &Mat) -> f64 {
    let d = x - e;
    linalg::norm_fro(&d) / linalg::norm_fro(e).max(1e-300)
}

#[test]
fn gramians_and_hankel_singular_values() {
    let mut checked = 0;
    let (mut worst_g, mut worst_h) = (0.0f64, 0.0f64);
    for s in all_systems() {
        let sys = ss(&s);
        if !s["stable"].as_bool().unwrap() {
            assert!(
                analysis::gram(&sys, GramKind::Controllability).is_err(),
                "{}",
                s["name"]
            );
            continue;
        }
        let n = sys.n_states();
        let wc = analysis::gram(&sys, GramKind::Controllability).unwrap();
        let wo = analysis::gram(&sys, GramKind::Observability).unwrap();
        let ec = mat(&s["gram_c"], n, n);
        let eo = mat(&s["gram_o"], n, n);
        // Gramians of the thesis' near-integrator/ill-conditioned tf are large; compare in the norm.
        worst_g = worst_g.max(mat_rel_err(&wc, &ec)).max(mat_rel_err(&wo, &eo));
        assert!(
            mat_rel_err(&wc, &ec) < 1e-8,
            "{}: Wc rel err {:e}",
            s["name"],
            mat_rel_err(&wc, &ec)
        );
        assert!(
            mat_rel_err(&wo, &eo) < 1e-8,
            "{}: Wo rel err {:e}",
            s["name"],
            mat_rel_err(&wo, &eo)
        );
        let h = analysis::hsvd(&sys).unwrap();
        let eh = f64s(&s["hsv"]);
        for (x, y) in h.iter().zip(eh.iter()) {
            // Relative to the largest HSV (tiny ones are not determined to 1e-8 relative by either tool).
            assert!((x - y).abs() <= 1e-8 * eh[0], "{}: hsv {h:?} vs {eh:?}", s["name"]);
            worst_h = worst_h.max((x - y).abs() / eh[0]);
        }
        checked += 1;
    }
    eprintln!(
        "gramians: {checked} systems, worst rel (Frobenius) {worst_g:.2e}; hsv worst rel to sigma_1 {worst_h:.2e}"
    );
    assert!(checked >= 20, "only {checked} stable systems");
}

#[test]
fn h2_and_hinf_norms() {
    for s in all_systems() {
        let sys = ss(&s);
        let h2 = analysis::h2norm(&sys).unwrap();
        let hi = analysis::hinfnorm(&sys, None).unwrap();
        if !s["stable"].as_bool().unwrap() {
            assert!(
                h2.is_infinite() && hi.norm.is_infinite(),
                "{}: {h2} {:?}",
                s["name"],
                hi
            );
            continue;
        }
        match s["h2"].as_f64() {
            Some(e) => assert!(rel(h2, e, 1e-300) < 1e-8, "{}: h2 {h2} vs {e}", s["name"]),
            None => assert!(h2.is_infinite(), "{}: h2 {h2}", s["name"]),
        }
        let e = s["hinf"].as_f64().unwrap();
        eprintln!(
            "{}: hinf {:.12e} (ref {e:.12e}, rel {:.1e}) at {:.6e} rad/s, {} iterations; h2 {h2:.10e}",
            s["name"],
            hi.norm,
            rel(hi.norm, e, 1e-300),
            hi.peak_frequency,
            hi.iterations
        );
        // The reference is a dense grid refined by a bounded scalar search: it can only be below the supremum.
        assert!(rel(hi.norm, e, 1e-300) < 1e-8, "{}: hinf {:?} vs {e}", s["name"], hi);
        if let Some(ew) = s["hinf_w"].as_f64() {
            let g = analysis::freq_eval(&sys, hi.peak_frequency.min(1e12)).map(|g| g.singular_values().unwrap()[0]);
            if hi.peak_frequency.is_finite() {
                assert!(
                    rel(g.unwrap(), e, 1e-300) < 1e-7,
                    "{}: peak value at {} (ref w {ew})",
                    s["name"],
                    hi.peak_frequency
                );
            }
        }
    }
}

#[test]
fn balanced_realization_and_truncation() {
    let mut n_checked = 0;
    for s in all_systems() {
        let Some(br) = s.get("balred") else { continue };
        let sys = ss(&s);
        let bal = analysis::balreal(&sys).unwrap();
        // Both Gramians of the balanced model equal diag(hsv).
        let h = &bal.hsv;
        let r = bal.sys.n_states();
        let wc = analysis::gram(&bal.sys, GramKind::Controllability).unwrap();
        let wo = analysis::gram(&bal.sys, GramKind::Observability).unwrap();
        let dg = linalg::diag(&h[..r]);
        assert!(
            mat_rel_err(&wc, &dg) < 1e-8,
            "{}: balanced Wc {:e}",
            s["name"],
            mat_rel_err(&wc, &dg)
        );
        assert!(
            mat_rel_err(&wo, &dg) < 1e-8,
            "{}: balanced Wo {:e}",
            s["name"],
            mat_rel_err(&wo, &dg)
        );
        let order = br["order"].as_u64().unwrap() as usize;
        let red = analysis::balred(&sys, order).unwrap();
        let eb = br["bound"].as_f64().unwrap();
        assert!(
            rel(red.error_bound, eb, 1e-300) < 1e-8,
            "{}: bound {} vs {eb}",
            s["name"],
            red.error_bound
        );
        for (w, g) in freq_samples(&br["freq"]) {
            let x = analysis::freq_eval(&red.sys, w).unwrap();
            for i in 0..g.len() {
                for j in 0..g[0].len() {
                    let d = (x[(i, j)] - g[i][j]).norm() / g[i][j].norm().max(1e-3 * eb).max(1e-12);
                    assert!(
                        d < 1e-7,
                        "{}: reduced G({w}) ({i},{j}) {} vs {}",
                        s["name"],
                        x[(i, j)],
                        g[i][j]
                    );
                }
            }
        }
        // The a-priori bound holds for the actual error.
        let err = cefas_lti::connect::parallel(&sys, &red.sys.neg()).unwrap();
        let e = analysis::hinfnorm(&err, None).unwrap().norm;
        assert!(
            e <= red.error_bound * (1.0 + 1e-8),
            "{}: ||G - Gr|| {e} > bound {}",
            s["name"],
            red.error_bound
        );
        n_checked += 1;
    }
    assert!(n_checked >= 10, "{n_checked}");
}

#[test]
fn analysis_errors_are_typed() {
    let s = system("unstable1");
    let sys = ss(&s);
    let e = analysis::gram(&sys, GramKind::Controllability).unwrap_err();
    assert!(e.to_string().contains("stable"), "{e}");
    assert!(analysis::balred(&sys, 0).is_err());
    let st = ss(&system("lag1"));
    assert!(analysis::balred(&st, 3).is_err());
    assert!(analysis::ctrb_rank(&st, Some(f64::NAN)).is_err());
    assert!(analysis::hinfnorm(&st, Some(-1.0)).is_err());
    assert!(analysis::pbh_with_tol(&st, f64::NAN).is_err());
    // A looser tolerance than the actuator's smallest margin (3e-9) declares a mode unobservable.
    let act = ss(&system("actuator7"));
    assert!(!analysis::pbh_with_tol(&act, 1e-6).unwrap().observable());
}
