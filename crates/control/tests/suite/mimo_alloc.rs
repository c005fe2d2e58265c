//! The MIMO runtimes' `update` and `applied` allocate nothing (allocation_counter, this thread's allocations, over 200 samples),
//! and the inverse-based decoupler inverts a plant with an invertible feed-through (`G(jw) W(jw) = I`).

use cefas_control::decouple::{
    inverse_decoupler, rga_at, static_decoupler, DecentralizedPid, Decoupler, StaticDecoupler,
};
use cefas_control::lqg::{MimoLqiController, MimoLqiWeights};
use cefas_control::{Controller, DiscretePidParams, PidGains};
use cefas_lti::response::freq::eval_ss;
use cefas_lti::{Mat, Ss, C64};

fn plant() -> Ss {
    Ss::from_rows(
        &[vec![-1.0, 0.5, 0.0], vec![0.0, -2.0, 0.3], vec![0.1, 0.0, -0.7]],
        &[vec![1.0, 0.0], vec![0.2, 1.0], vec![0.0, 0.5]],
        &[vec![1.0, 0.0, 0.3], vec![0.0, 1.0, 1.0]],
        &[vec![0.0, 0.0], vec![0.0, 0.0]],
    )
    .unwrap()
}

/// Allocations during 200 samples of `ctrl`, with the input limited to +-0.5 (so the anti-windup runs).
fn allocations(ctrl: &mut dyn Controller) -> u64 {
    let (mut u, mut ua) = ([0.0; 2], [0.0; 2]);
    let r = [1.0, -0.5];
    let mut y = [0.0; 2];
    let mut count = 0;
    for k in 0..200 {
        y[0] = 0.01 * k as f64;
        y[1] = -0.004 * k as f64;
        count += allocation_counter::measure(|| {
            ctrl.update(k as f64 * 0.1, &r, &y, &mut u);
            for j in 0..2 {
                ua[j] = u[j].clamp(-0.5, 0.5);
            }
            ctrl.applied(&ua);
        })
        .count_total;
    }
    count
}

#[test]
fn mimo_runtimes_do_not_allocate() {
    let sys = plant();
    let mut lqi = MimoLqiController::design(&sys, 0.1, &MimoLqiWeights::unit(2, 2), &[0.0; 2], &[0.0; 2]).unwrap();
    assert_eq!(allocations(&mut lqi), 0, "MimoLqiController");
    let g0 = cefas_control::lqg::dc_gain(&sys).unwrap();
    let pi = || DiscretePidParams::new(PidGains::new(1.0, 0.5, 0.0, 0.0).unwrap(), 0.1);
    let decs = [
        Decoupler::None,
        Decoupler::Static(static_decoupler(&g0, StaticDecoupler::Normalized).unwrap()),
        Decoupler::Dynamic(
            Ss::from_rows(
                &[vec![-1.0]],
                &[vec![1.0, 0.0]],
                &[vec![0.0], vec![0.5]],
                &[vec![1.0, 0.0], vec![0.0, 1.0]],
            )
            .unwrap(),
        ),
    ];
    for dec in decs {
        let mut c = DecentralizedPid::new(vec![pi(), pi()], Some(&[1, 0]), dec).unwrap();
        assert_eq!(allocations(&mut c), 0, "{}", c.name());
    }
}

#[test]
fn inverse_decoupler_inverts_the_plant() {
    // a plant with an invertible feed-through
    let mut sys = plant();
    sys = Ss::new(
        sys.a().clone(),
        sys.b().clone(),
        sys.c().clone(),
        Mat::from_fn(2, 2, |i, j| [[1.0, 0.2], [0.1, 0.8]][i][j]),
    )
    .unwrap();
    let w = inverse_decoupler(&sys).unwrap();
    for wk in [0.0, 0.3, 1.0, 7.0] {
        let s = C64::new(0.0, wk);
        let (g, h) = (eval_ss(&sys, s), eval_ss(&w, s));
        for i in 0..2 {
            for j in 0..2 {
                let p: C64 = (0..2).map(|k| g[i * 2 + k] * h[k * 2 + j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (p - C64::new(want, 0.0)).norm() < 1e-12,
                    "w = {wk}: (G W)[{i}][{j}] = {p}"
                );
            }
        }
    }
    // a strictly proper plant has no proper inverse
    let err = inverse_decoupler(&plant()).unwrap_err();
    assert!(err.to_string().contains("strictly proper"), "{err}");
    // the RGA of a discrete model at w uses z = exp(j w Ts); its rows sum to one
    let sd = cefas_lti::discretize::c2d_zoh(&sys, 0.1).unwrap();
    let l = rga_at(&sd, 2.0).unwrap();
    for row in &l {
        let s: C64 = row.iter().sum();
        assert!((s - C64::new(1.0, 0.0)).norm() < 1e-12, "{s}");
    }
    let zl = rga_at(&sys, 2.0).unwrap();
    assert!((l[0][0] - zl[0][0]).norm() < 0.05, "{} vs {}", l[0][0], zl[0][0]);
}

#[test]
fn lqi_without_enough_inputs_is_refused_not_a_panic() {
    // one input, two outputs: two integrators cannot both be driven to zero (the augmented pair is not
    // stabilizable); the Riccati solver reports it as an error
    let sys = Ss::from_rows(
        &[vec![-1.0, 0.0], vec![0.0, -2.0]],
        &[vec![1.0], vec![1.0]],
        &[vec![1.0, 0.0], vec![0.0, 1.0]],
        &[vec![0.0], vec![0.0]],
    )
    .unwrap();
    let w = MimoLqiWeights::unit(1, 2);
    let r = MimoLqiController::design(&sys, 0.1, &w, &[0.0], &[0.0, 0.0]);
    assert!(r.is_err(), "designed an LQI with 1 input for 2 outputs");
    // a non-square plant with more inputs than outputs is fine
    let sys = Ss::from_rows(
        &[vec![-1.0, 0.0], vec![0.0, -2.0]],
        &[vec![1.0, 0.0, 0.5], vec![0.0, 1.0, 0.5]],
        &[vec![1.0, 0.0], vec![0.0, 1.0]],
        &[vec![0.0; 3], vec![0.0; 3]],
    )
    .unwrap();
    let c = MimoLqiController::design(&sys, 0.1, &MimoLqiWeights::unit(3, 2), &[0.0; 3], &[0.0; 2]).unwrap();
    assert_eq!((c.n_controls(), c.n_measurements()), (3, 2));
    // a wrong operating point size names the field
    let err = MimoLqiController::design(&sys, 0.1, &MimoLqiWeights::unit(3, 2), &[0.0; 2], &[0.0; 2]).unwrap_err();
    assert!(err.to_string().contains("u0"), "{err}");
}
