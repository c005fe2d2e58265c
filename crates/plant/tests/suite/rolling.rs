//! Rolling: scipy-quad fixture (tools/gen_plant.py), frictionless limit, monotonicity (proptest), closed form
//! vs integrated force, edges.

use cefas_plant::params::RollingParams;
use cefas_plant::{PlantError, RollingModel};
use proptest::prelude::*;
use serde_json::Value;

fn model() -> RollingModel {
    RollingModel::new(RollingParams::default()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn matches_the_scipy_quad_fixture() {
    let f: Value = serde_json::from_str(include_str!("../data/rolling.json")).unwrap();
    let m = model();
    for c in f["cases"].as_array().unwrap() {
        let g = |k: &str| c[k].as_f64().unwrap();
        let s = m.solve_reduction(g("reduction")).unwrap();
        for (name, ours, tol) in [
            ("force_integrated", s.force_integrated, 1e-8),
            ("force_closed_form", s.force_closed_form, 1e-9),
            ("mean_pressure", s.mean_pressure, 1e-8),
            ("peak_pressure", s.peak_pressure, 1e-9),
            ("neutral_angle", s.neutral_angle, 1e-9),
            ("bite_angle", s.bite_angle, 1e-9),
            ("flow_stress", s.flow_stress, 1e-9),
            ("torque", s.torque, 1e-8),
            ("power", s.power, 1e-8),
        ] {
            assert!(
                rel(ours, g(name)) < tol,
                "{name} at dh={}: {ours} vs {}",
                g("reduction"),
                g(name)
            );
        }
    }
}

#[test]
fn frictionless_limit_gives_the_plane_strain_flow_stress() {
    // mu -> 0 with the draft shrinking as mu^2 R / 4 (so the rolls still bite and a neutral point exists).
    let mut last = f64::INFINITY;
    for mu in [0.04, 0.02, 0.01, 0.005, 0.0025] {
        let p = RollingParams {
            friction: mu,
            ..RollingParams::default()
        };
        let m = RollingModel::new(p.clone()).unwrap();
        let dh = mu * mu * p.roll_radius_m / 4.0;
        let s = m.solve_reduction(dh).unwrap();
        let dev = (s.mean_pressure / s.plane_strain_flow_stress - 1.0).abs();
        eprintln!("mu {mu}: mean/Y' - 1 = {dev:.3e}");
        assert!(dev < last, "deviation must shrink");
        last = dev;
    }
    assert!(last < 1e-4, "{last}");
}

#[test]
fn integrated_and_closed_form_force_agree_within_ten_percent() {
    let m = model();
    let max = m.max_draft();
    let mut worst: f64 = 0.0;
    for k in 0..=60 {
        let dh = 1e-7 * (0.99 * max / 1e-7).powf(k as f64 / 60.0);
        let s = m.solve_reduction(dh).unwrap();
        worst = worst.max(rel(s.force_integrated, s.force_closed_form));
    }
    eprintln!(
        "worst |F_int - F_eq3.6| / F_eq3.6 over 1e-7 m .. {:.4} m: {worst:.4}",
        0.99 * max
    );
    assert!(worst < 0.10);
}

#[test]
fn the_model_notes_figure_at_one_millimetre() {
    let s = model().solve_reduction(1e-3).unwrap();
    assert!((s.mean_pressure / 1e6 - 180.0).abs() < 5.0, "{}", s.mean_pressure);
    assert!(s.force_integrated > 1e5, "order of the MN roll forces");
}

#[test]
fn pressure_profile_is_a_friction_hill() {
    let s = model().solve_reduction(5e-3).unwrap();
    let y = s.plane_strain_flow_stress;
    assert!(rel(s.pressure_at(0.0), y) < 1e-12, "exit pressure = Y'");
    assert!(rel(s.pressure_at(s.bite_angle), y) < 1e-12, "entry pressure = Y'");
    assert!(rel(s.pressure_at(s.neutral_angle), s.peak_pressure) < 1e-12);
    let prof = s.pressure_profile(401);
    let peak = prof.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!(peak <= s.peak_pressure * (1.0 + 1e-12));
    assert!(s.neutral_angle > 0.0 && s.neutral_angle < s.bite_angle);
    assert_eq!(s.pressure_at(-0.01), 0.0);
    assert_eq!(s.pressure_at(s.bite_angle + 0.01), 0.0);
    assert!(rel(s.contact_length, (0.1778f64 * 5e-3).sqrt()) < 1e-12);
    assert!(rel(s.power, 2.0 * s.power_per_roll) < 1e-15);
    assert!(rel(s.torque, s.force_integrated * s.contact_length / 2.0) < 1e-15);
}

#[test]
fn edges() {
    let m = model();
    let s = m.solve_reduction(0.0).unwrap();
    assert!(!s.contact);
    assert_eq!(s.force_integrated, 0.0);
    assert_eq!(s.mean_pressure, 0.0);
    assert_eq!(s.pressure_at(0.0), 0.0);
    let s = m.solve_exit(0.06).unwrap();
    assert!(!s.contact && s.peak_pressure == 0.0);
    match m.solve_reduction(0.02) {
        Err(PlantError::BiteRefused { draft, max_draft, .. }) => {
            assert_eq!(draft, 0.02);
            assert!(rel(max_draft, m.max_draft()) < 1e-15 && max_draft < 0.02);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(m.solve_exit(-1e-3), Err(PlantError::GapClosed { .. })));
    assert!(matches!(m.solve_exit(0.0), Err(PlantError::GapClosed { .. })));
    let e = m.solve_reduction(0.05).unwrap_err().to_string();
    assert!(e.contains("reduction") && e.contains("0.05"), "{e}");
    assert!(m.solve_reduction(-1e-3).is_err());
    assert!(m.solve_reduction(f64::NAN).is_err());
    // Whenever the rolls bite (alpha <= atan mu) the neutral point lies inside the arc: across drafts,
    // frictions and thicknesses the solve never reports NoNeutralPoint.
    for h0 in [1e-5, 1e-3, 0.05, 0.5] {
        for mu in [0.01, 0.1, 0.3, 0.8] {
            let m = RollingModel::new(RollingParams {
                entry_thickness_m: h0,
                friction: mu,
                ..RollingParams::default()
            })
            .unwrap();
            for k in 1..=20 {
                let dh = (m.max_draft() * 0.999).min(h0 * 0.999) * k as f64 / 20.0;
                let r = m.solve_reduction(dh);
                assert!(r.is_ok(), "h0 {h0} mu {mu} dh {dh}: {r:?}");
            }
        }
    }
}

#[test]
fn quadrature_is_converged() {
    let coarse = model().solve_reduction(0.01).unwrap();
    let p = RollingParams {
        quadrature_panels: 2048,
        ..RollingParams::default()
    };
    let fine = RollingModel::new(p).unwrap().solve_reduction(0.01).unwrap();
    assert!(rel(coarse.force_integrated, fine.force_integrated) < 1e-9);
}

fn solve(mu: f64, dh: f64) -> Option<f64> {
    let p = RollingParams {
        friction: mu,
        ..RollingParams::default()
    };
    RollingModel::new(p)
        .ok()?
        .solve_reduction(dh)
        .ok()
        .map(|s| s.force_integrated)
}

proptest! {
    #[test]
    fn force_grows_with_reduction(mu in 0.05f64..0.6, a in 0.001f64..1.0, b in 0.001f64..1.0) {
        let m = RollingModel::new(RollingParams { friction: mu, ..RollingParams::default() }).unwrap();
        let max = m.max_draft().min(0.049);
        let (d1, d2) = (a.min(b) * max, a.max(b) * max);
        prop_assume!(d2 > d1 * (1.0 + 1e-6));
        let (f1, f2) = (solve(mu, d1), solve(mu, d2));
        prop_assume!(f1.is_some() && f2.is_some());
        prop_assert!(f2.unwrap() > f1.unwrap(), "F({d2}) = {:?} <= F({d1}) = {:?}", f2, f1);
    }

    #[test]
    fn force_grows_with_friction(m1 in 0.05f64..0.6, m2 in 0.05f64..0.6, a in 0.001f64..1.0) {
        let (lo, hi) = (m1.min(m2), m1.max(m2));
        prop_assume!(hi > lo * (1.0 + 1e-6));
        let max = RollingModel::new(RollingParams { friction: lo, ..RollingParams::default() }).unwrap().max_draft();
        let dh = a * max.min(0.049);
        let (f1, f2) = (solve(lo, dh), solve(hi, dh));
        prop_assume!(f1.is_some() && f2.is_some());
        prop_assert!(f2.unwrap() > f1.unwrap(), "mu {hi}: {:?} <= mu {lo}: {:?}", f2, f1);
    }
}
