//! MIMO control against independent references (tools/gen_mimo.py, tests/data/mimo_fixtures.json):
//! RGA of the Wood-Berry column (numpy; S&P example 3.11: lambda_11 = 2.01) and of a 3x3 matrix, the complex RGA
//! at a frequency, the pairing, static decouplers; the MIMO LQI gains against python-control dlqr/dlqe on the
//! augmented system; closed loops through `cefas_control::simulate`: the LQI tracks steps on both outputs of a
//! 2x2 plant with zero steady-state error (also with an active input limit), the decentralized PID with static
//! and simplified decouplers settles on Wood-Berry (Pade delays).

use cefas_control::decouple::{
    rga, rga_at, rga_complex, simplified_decoupler, ss_from_tf_matrix, static_decoupler, suggest_pairing,
    DecentralizedPid, Decoupler, StaticDecoupler,
};
use cefas_control::lqg::{mimo_lqi_design, MimoLqiController, MimoLqiWeights};
use cefas_control::{simulate, AntiWindup, Controller, DiscretePidParams, PidGains, Reference, SimOptions};
use cefas_lti::system::SsPlant;
use cefas_lti::{Mat, Ss, Tf, C64};
use cefas_testkit::{fixture_mat, rel_fro};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mimo_fixtures.json")).unwrap();
    serde_json::from_str(&s).unwrap()
}

fn pairing_of(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

#[test]
fn rga_of_wood_berry_and_3x3_matches_numpy() {
    let f = fixture();
    let r = &f["rga"];
    let l = rga(&fixture_mat(&r["wood_berry_g0"])).unwrap();
    assert!(rel_fro(&l, &fixture_mat(&r["wood_berry_rga"])) < 1e-12);
    assert!(
        (l[(0, 0)] - 2.01).abs() < 0.005,
        "S&P example 3.11: lambda_11 = 2.01, got {}",
        l[(0, 0)]
    );
    let p = suggest_pairing(&l).unwrap();
    assert_eq!(p.input_of_output, pairing_of(&r["wood_berry_pairing"]));
    let l3 = rga(&fixture_mat(&r["g3"])).unwrap();
    assert!(rel_fro(&l3, &fixture_mat(&r["g3_rga"])) < 1e-12);
    for i in 0..3 {
        let row: f64 = (0..3).map(|j| l3[(i, j)]).sum();
        let col: f64 = (0..3).map(|j| l3[(j, i)]).sum();
        assert!((row - 1.0).abs() < 1e-12 && (col - 1.0).abs() < 1e-12);
    }
    assert_eq!(
        suggest_pairing(&l3).unwrap().input_of_output,
        pairing_of(&r["g3_pairing"])
    );
    // static decouplers
    let g0 = fixture_mat(&r["wood_berry_g0"]);
    let w = static_decoupler(&g0, StaticDecoupler::Inverse).unwrap();
    assert!(rel_fro(&w, &fixture_mat(&r["wood_berry_inverse"])) < 1e-12);
    let w = static_decoupler(&g0, StaticDecoupler::Normalized).unwrap();
    assert!(rel_fro(&w, &fixture_mat(&r["wood_berry_normalized"])) < 1e-12);
}

#[test]
fn complex_rga_at_a_frequency_matches_numpy() {
    let f = fixture();
    let r = &f["rga"];
    let (gre, gim) = (fixture_mat(&r["wood_berry_gw_re"]), fixture_mat(&r["wood_berry_gw_im"]));
    let (lre, lim) = (
        fixture_mat(&r["wood_berry_rga_w_re"]),
        fixture_mat(&r["wood_berry_rga_w_im"]),
    );
    let g: Vec<Vec<C64>> = (0..2)
        .map(|i| (0..2).map(|j| C64::new(gre[(i, j)], gim[(i, j)])).collect())
        .collect();
    let l = rga_complex(&g).unwrap();
    for i in 0..2 {
        for j in 0..2 {
            let want = C64::new(lre[(i, j)], lim[(i, j)]);
            assert!(
                (l[i][j] - want).norm() < 1e-12 * want.norm().max(1.0),
                "{i}{j}: {} vs {want}",
                l[i][j]
            );
        }
    }
    // rga_at on a delay-free model equals rga_complex of its frequency response, and rga at w = 0
    let sys = ss_from_tf_matrix(&wood_berry(0)).unwrap();
    let l0 = rga_at(&sys, 0.0).unwrap();
    assert!((l0[0][0].re - 2.009386632141123).abs() < 1e-9 && l0[0][0].im.abs() < 1e-12);
}

#[test]
fn singular_and_bad_matrices_are_refused() {
    let g = Mat::from_fn(2, 2, |i, j| (i + j) as f64 * 0.0 + 1.0);
    assert!(rga(&g).unwrap_err().to_string().contains("singular"));
    let g = Mat::from_fn(2, 3, |_, _| 1.0);
    assert!(rga(&g).is_err());
    let mut g = Mat::identity(2, 2);
    g[(0, 1)] = f64::NAN;
    assert!(rga(&g).unwrap_err().to_string().contains("RGA matrix[0][1]"));
    let neg = Mat::from_fn(2, 2, |i, _| if i == 0 { -1.0 } else { 2.0 });
    assert!(suggest_pairing(&neg).is_err());
}

/// Wood-Berry with each delay replaced by `order`-th Pade factors (`order = 0`: delays dropped).
fn wood_berry(order: usize) -> Vec<Vec<Tf>> {
    let pade = |theta: f64| -> Tf {
        if order == 0 || theta == 0.0 {
            return Tf::new(&[1.0], &[1.0]).unwrap();
        }
        // first-order factors (1 - h s / 2) / (1 + h s / 2), h = theta / order
        let h = theta / order as f64;
        let mut t = Tf::new(&[1.0], &[1.0]).unwrap();
        for _ in 0..order {
            t = t.series(&Tf::new(&[-h / 2.0, 1.0], &[h / 2.0, 1.0]).unwrap()).unwrap();
        }
        t
    };
    let e = |k: f64, tau: f64, theta: f64| Tf::new(&[k], &[tau, 1.0]).unwrap().series(&pade(theta)).unwrap();
    vec![
        vec![e(12.8, 16.7, 1.0), e(-18.9, 21.0, 3.0)],
        vec![e(6.6, 10.9, 7.0), e(-19.4, 14.4, 3.0)],
    ]
}

fn lqi_plant(f: &Value) -> Ss {
    let g = &f["lqi"];
    Ss::new(
        fixture_mat(&g["a"]),
        fixture_mat(&g["b"]),
        fixture_mat(&g["c"]),
        fixture_mat(&g["d"]),
    )
    .unwrap()
}

fn lqi_weights() -> MimoLqiWeights {
    MimoLqiWeights {
        q_y: vec![1.0, 1.0],
        q_x: 1e-3,
        q_i: vec![5.0, 5.0],
        r: vec![0.1, 0.2],
        qn: vec![1.0, 1.0],
        rn: vec![0.01, 0.01],
    }
}

#[test]
fn mimo_lqi_gains_match_python_control() {
    let f = fixture();
    let g = &f["lqi"];
    let ts = g["ts"].as_f64().unwrap();
    let d = mimo_lqi_design(&lqi_plant(&f), ts, &lqi_weights()).unwrap();
    assert!(rel_fro(d.plant.a(), &fixture_mat(&g["ad"])) < 1e-12);
    assert!(rel_fro(d.plant.b(), &fixture_mat(&g["bd"])) < 1e-12);
    let ek = rel_fro(&d.k, &fixture_mat(&g["k"]));
    let el = rel_fro(&d.l, &fixture_mat(&g["l"]));
    assert!(ek < 1e-8, "K vs control.dlqr: relative error {ek:.3e}");
    assert!(el < 1e-8, "L vs control.dlqe: relative error {el:.3e}");
    // bad weights name the field
    let mut w = lqi_weights();
    w.r = vec![0.1];
    assert!(mimo_lqi_design(&lqi_plant(&f), ts, &w)
        .unwrap_err()
        .to_string()
        .contains("MimoLqiWeights.r"));
    w = lqi_weights();
    w.q_i[1] = f64::NAN;
    assert!(mimo_lqi_design(&lqi_plant(&f), ts, &w)
        .unwrap_err()
        .to_string()
        .contains("MimoLqiWeights.q_i[1]"));
}

fn steps(a: f64, ta: f64, b: f64, tb: f64) -> Vec<Reference> {
    vec![Reference::step(ta, a), Reference::step(tb, b)]
}

#[test]
fn mimo_lqi_tracks_steps_on_both_outputs_without_offset() {
    let f = fixture();
    let ts = f["lqi"]["ts"].as_f64().unwrap();
    let sys = lqi_plant(&f);
    let mut plant = SsPlant::new(sys.clone());
    let mut ctrl = MimoLqiController::design(&sys, ts, &lqi_weights(), &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    assert_eq!((ctrl.n_measurements(), ctrl.n_controls()), (2, 2));
    let refs = steps(1.0, 1.0, -0.5, 15.0);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let res = simulate(&mut plant, &mut ctrl, &refs, &SimOptions::new(40.0), &mut rng).unwrap();
    let k = res.t.len() - 1;
    assert!((res.y[0][k] - 1.0).abs() < 1e-6, "y1 final {}", res.y[0][k]);
    assert!((res.y[1][k] + 0.5).abs() < 1e-6, "y2 final {}", res.y[1][k]);
    // just before the second step, output 1 has settled and output 2 is back at 0
    let k15 = res.t.iter().position(|&t| t >= 14.9).unwrap();
    assert!(
        (res.y[0][k15] - 1.0).abs() < 1e-3 && res.y[1][k15].abs() < 1e-3,
        "{} {}",
        res.y[0][k15],
        res.y[1][k15]
    );
    // an input limit: the anti-windup keeps the integrators bounded and the loop still reaches the references
    let mut opts = SimOptions::new(60.0);
    // limits 5 % above the steady-state inputs G(0)^-1 r: reachable, but below the transient
    let g0 = fixture_mat(&f["lqi"]["dc_gain"]);
    let uss = cefas_lti::linalg::solve(&g0, &Mat::from_fn(2, 1, |i, _| [1.0, -0.5][i])).unwrap();
    let lim: Vec<f64> = (0..2).map(|j| 1.05 * uss[(j, 0)].abs()).collect();
    opts.u_min = lim.iter().map(|l| -l).collect();
    opts.u_max = lim.clone();
    ctrl.reset();
    plant = SsPlant::new(sys.clone());
    let sat = simulate(&mut plant, &mut ctrl, &refs, &opts, &mut rng).unwrap();
    assert!(sat.saturation_fraction() > 0.0, "the limit must be active");
    let k = sat.t.len() - 1;
    assert!(
        (sat.y[0][k] - 1.0).abs() < 1e-4 && (sat.y[1][k] + 0.5).abs() < 1e-4,
        "{} {}",
        sat.y[0][k],
        sat.y[1][k]
    );
    // without anti-windup a clamped integrator would keep growing: the integrators stay within a few times
    // their steady-state values
    let xi = ctrl.integrators();
    assert!(xi.iter().all(|v| v.is_finite() && v.abs() < 1e3), "{xi:?}");
}

fn pi(kc: f64, ti: f64, ts: f64) -> DiscretePidParams {
    DiscretePidParams::new(PidGains::new(kc, kc / ti, 0.0, 0.0).unwrap(), ts)
        .anti_windup(AntiWindup::BackCalculation { tt: None })
}

/// Largest distance of output `i` from its reference after `t0`, and its error at the end.
fn figures(res: &cefas_control::SimResult, i: usize, t0: f64) -> (f64, f64) {
    let k0 = res.t.iter().position(|&t| t >= t0).unwrap();
    let dev = (k0..res.t.len())
        .map(|k| (res.y[i][k] - res.r[i][k]).abs())
        .fold(0.0, f64::max);
    let k = res.t.len() - 1;
    (dev, (res.y[i][k] - res.r[i][k]).abs())
}

#[test]
fn decentralized_pid_with_decouplers_settles_on_wood_berry() {
    let ts = 0.25;
    let g = wood_berry(3);
    let sys = ss_from_tf_matrix(&g).unwrap();
    let g0 = cefas_control::lqg::dc_gain(&sys).unwrap();
    let pairing = suggest_pairing(&rga(&g0).unwrap()).unwrap();
    assert_eq!(pairing.input_of_output, vec![0, 1]);
    // Luyben's BLT PI settings for Wood-Berry: Kc = 0.375, 0.075 (sign of G22), Ti = 8.29, 23.6 min
    let loops = || vec![pi(0.375, 8.29, ts), pi(-0.075, 23.6, ts)];
    // with Pade delays G11 has a right-half-plane zero: the simplified decoupler's -G12/G11 would be unstable
    let err = simplified_decoupler(&wood_berry(3)).unwrap_err();
    assert!(err.to_string().contains("right-half-plane zero"), "{err}");
    // on the delay-free lags it exists, and the apparent loop of output 1 keeps G11(0) - G12(0) G21(0) / G22(0)
    let (w_dyn, apparent) = simplified_decoupler(&wood_berry(0)).unwrap();
    let want = 12.8 - (-18.9) * 6.6 / (-19.4);
    assert!((apparent[0].dc_gain() - want).abs() < 1e-9, "{}", apparent[0].dc_gain());
    let wb_pade = sys.clone();
    let wb_lags = ss_from_tf_matrix(&wood_berry(0)).unwrap();
    let cases = vec![
        ("pade, none", wb_pade.clone(), Decoupler::None),
        (
            "pade, static",
            wb_pade.clone(),
            Decoupler::Static(static_decoupler(&g0, StaticDecoupler::Normalized).unwrap()),
        ),
        // with W = G(0)^-1 each loop sees a unit steady-state gain: the BLT gains scaled by G_ii(0) below
        (
            "pade, inverse",
            wb_pade,
            Decoupler::Static(static_decoupler(&g0, StaticDecoupler::Inverse).unwrap()),
        ),
        ("lags, none", wb_lags.clone(), Decoupler::None),
        (
            "lags, simplified",
            wb_lags,
            Decoupler::Dynamic(ss_from_tf_matrix(&w_dyn).unwrap()),
        ),
    ];
    let refs = steps(1.0, 5.0, 0.0, 0.0);
    let mut interaction = vec![];
    for (name, plant_sys, dec) in cases {
        let pids = if name == "pade, inverse" {
            vec![pi(0.375 * 12.8, 8.29, ts), pi(-0.075 * -19.4, 23.6, ts)]
        } else {
            loops()
        };
        let mut ctrl = DecentralizedPid::new(pids, Some(&pairing.input_of_output), dec).unwrap();
        let mut plant = SsPlant::new(plant_sys);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let res = simulate(&mut plant, &mut ctrl, &refs, &SimOptions::new(400.0), &mut rng).unwrap();
        let (_, e1) = figures(&res, 0, 5.0);
        let (dev2, e2) = figures(&res, 1, 5.0);
        assert!(e1 < 1e-3 && e2 < 1e-3, "{name}: final errors {e1:.2e} {e2:.2e}");
        interaction.push((name, dev2));
    }
    // the simplified decoupler on the plant it was designed for removes the interaction but for the
    // zero-order-hold sampling of decoupler and plant separately
    assert!(interaction[4].1 < 0.05 * interaction[3].1, "{interaction:?}");
}

#[test]
fn decentralized_pid_refuses_bad_settings() {
    let ts = 0.25;
    let err = DecentralizedPid::new(vec![pi(1.0, 1.0, ts), pi(1.0, 1.0, 0.5)], None, Decoupler::None).unwrap_err();
    assert!(err.to_string().contains("loops[1].ts"), "{err}");
    let err =
        DecentralizedPid::new(vec![pi(1.0, 1.0, ts), pi(1.0, 1.0, ts)], Some(&[0, 0]), Decoupler::None).unwrap_err();
    assert!(err.to_string().contains("pairing"), "{err}");
    let err = DecentralizedPid::new(vec![pi(1.0, 1.0, ts)], None, Decoupler::Static(Mat::identity(2, 2))).unwrap_err();
    assert!(err.to_string().contains("static decoupler"), "{err}");
    // an improper ratio: G11 strictly proper of relative degree 2, G12 of degree 1
    let g = vec![
        vec![
            Tf::new(&[1.0], &[1.0, 2.0, 1.0]).unwrap(),
            Tf::new(&[1.0], &[1.0, 1.0]).unwrap(),
        ],
        vec![
            Tf::new(&[1.0], &[1.0, 1.0]).unwrap(),
            Tf::new(&[1.0], &[1.0, 1.0]).unwrap(),
        ],
    ];
    assert!(simplified_decoupler(&g).unwrap_err().to_string().contains("improper"));
}
