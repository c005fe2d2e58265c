//! MIMO identification against data simulated by scipy (tools/gen_mimo.py, tests/data/mimo_sysid.json):
//! N4SID recovers a known 2x2 discrete system (poles and DC gain), multi-input `tfest` recovers known continuous
//! transfer functions with separate denominators (and a delay) and with a common denominator; constant data is
//! refused.

use cefas_lti::{poly, C64};
use cefas_sysid::mimo::{compare_mimo_tf, tfest_mimo, Denominator, MimoDelay, MimoTfestOptions};
use cefas_sysid::n4sid::{compare_ss, n4sid_select, N4sidOptions, OrderSelection, SubspaceMethod};
use cefas_sysid::tfest::InitialCondition;
use cefas_sysid::{IdData, SysidError};
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mimo_sysid.json")).unwrap();
    serde_json::from_str(&s).unwrap()
}

fn fixture_vec(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn fixture_mat(v: &Value) -> cefas_lti::Mat {
    let r = rows(v);
    cefas_lti::Mat::from_fn(r.len(), r[0].len(), |i, j| r[i][j])
}

fn rel_fro(a: &cefas_lti::Mat, b: &cefas_lti::Mat) -> f64 {
    (a - b).norm_l2() / b.norm_l2().max(1e-300)
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(fixture_vec).collect()
}

fn sorted(mut p: Vec<C64>) -> Vec<C64> {
    p.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    p
}

#[test]
fn n4sid_recovers_2x2_system_poles_and_gain() {
    let f = fixture();
    let g = &f["n4sid"];
    let data = IdData::new(rows(&g["y"]), rows(&g["u"]), 1.0).unwrap();
    let want: Vec<C64> = fixture_vec(&g["poles_re"])
        .iter()
        .zip(fixture_vec(&g["poles_im"]))
        .map(|(r, i)| C64::new(*r, i))
        .collect();
    let dc = fixture_mat(&g["dc_gain"]);
    for method in [SubspaceMethod::Moesp, SubspaceMethod::N4sid] {
        let opts = N4sidOptions {
            block_rows: 8,
            order: None,
            method,
            feedthrough: false,
        };
        for sel in [OrderSelection::Gap, OrderSelection::Fixed(3)] {
            let r = n4sid_select(&data, &opts, sel).unwrap();
            assert_eq!(r.result.order, 3, "{method:?} {sel:?}: {:?}", r.result.singular_values);
            let got = sorted(r.result.model.poles().unwrap());
            let exp = sorted(want.clone());
            for (a, b) in got.iter().zip(&exp) {
                assert!((a - b).norm() < 1e-8, "{method:?}: pole {a} vs {b}");
            }
            let sd = r.result.model.clone();
            let n = sd.n_states();
            let x = cefas_lti::linalg::solve(&(cefas_lti::linalg::eye(n) - sd.a()), sd.b()).unwrap();
            let g0 = sd.c() * &x;
            assert!(rel_fro(&g0, &dc) < 1e-8, "{method:?}: dc gain {g0:?}");
            assert_eq!(r.per_output.len(), 2);
            for m in &r.per_output {
                assert!(m.fit > 99.9999, "{method:?}: fit per output {}", m.fit);
            }
        }
    }
}

/// Seeded Gaussian noise (xorshift64* and Box-Muller), standard deviation `sd`.
fn noise(n: usize, sd: f64, mut seed: u64) -> Vec<f64> {
    let mut uni = || {
        seed ^= seed >> 12;
        seed ^= seed << 25;
        seed ^= seed >> 27;
        ((seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| sd * (-2.0 * uni().ln()).sqrt() * (2.0 * std::f64::consts::PI * uni()).cos())
        .collect()
}

#[test]
fn n4sid_aic_selects_the_true_order_on_noisy_data() {
    // noise-free data has a singular-value floor at rounding level, where an information criterion means
    // nothing; with 1 % measurement noise Akaike's criterion has its minimum at the true order 3
    let f = fixture();
    let g = &f["n4sid"];
    let mut y = rows(&g["y"]);
    for (k, c) in y.iter_mut().enumerate() {
        let sd = 0.01 * (c.iter().map(|v| v * v).sum::<f64>() / c.len() as f64).sqrt();
        for (v, e) in c.iter_mut().zip(noise(400, sd, 7 + k as u64)) {
            *v += e;
        }
    }
    let data = IdData::new(y, rows(&g["u"]), 1.0).unwrap();
    let opts = N4sidOptions {
        block_rows: 8,
        order: None,
        method: SubspaceMethod::N4sid,
        feedthrough: false,
    };
    let r = n4sid_select(&data, &opts, OrderSelection::Aic { max_order: 6 }).unwrap();
    assert_eq!(r.result.order, 3, "criterion {:?}", r.criterion);
    assert_eq!(r.criterion.len(), 6);
    let got = sorted(r.result.model.poles().unwrap());
    let want = sorted(
        fixture_vec(&g["poles_re"])
            .iter()
            .zip(fixture_vec(&g["poles_im"]))
            .map(|(r, i)| C64::new(*r, i))
            .collect(),
    );
    for (a, b) in got.iter().zip(&want) {
        assert!((a - b).norm() < 0.02, "pole {a} vs {b}");
    }
}

#[test]
fn compare_ss_reports_each_output() {
    let f = fixture();
    let g = &f["n4sid"];
    let data = IdData::new(rows(&g["y"]), rows(&g["u"]), 1.0).unwrap();
    let true_sys = cefas_lti::Ss::discrete(
        fixture_mat(&g["a"]),
        fixture_mat(&g["b"]),
        fixture_mat(&g["c"]),
        cefas_lti::Mat::zeros(2, 2),
        1.0,
    )
    .unwrap();
    let cmp = compare_ss(&true_sys, &data).unwrap();
    assert_eq!(cmp.len(), 2);
    for c in &cmp {
        assert!(c.metrics.fit > 99.999999, "{}", c.metrics.fit);
    }
    // a wrong model: only the first output's channel right
    let wrong = cefas_lti::Ss::discrete(
        fixture_mat(&g["a"]),
        fixture_mat(&g["b"]),
        cefas_lti::linalg::vcat(
            &cefas_lti::linalg::sub(&fixture_mat(&g["c"]), 0, 1, 0, 3),
            &cefas_lti::Mat::zeros(1, 3),
        ),
        cefas_lti::Mat::zeros(2, 2),
        1.0,
    )
    .unwrap();
    let cmp = compare_ss(&wrong, &data).unwrap();
    assert!(cmp[0].metrics.fit > 99.999999);
    assert!(cmp[1].metrics.fit < 1.0, "{}", cmp[1].metrics.fit);
}

fn close_poly(got: &[f64], want: &[f64], tol: f64, what: &str) {
    let g = poly::trim(got);
    let lead = g[0];
    assert_eq!(g.len(), want.len(), "{what}: {got:?} vs {want:?}");
    for (a, b) in g.iter().zip(want) {
        assert!(
            (a / lead - b).abs() < tol * (1.0 + b.abs()),
            "{what}: {got:?} vs {want:?}"
        );
    }
}

fn num_close(got: &cefas_lti::Tf, num: &[f64], tol: f64, what: &str) {
    let lead = poly::trim(got.den())[0];
    let n: Vec<f64> = got.num().iter().map(|v| v / lead).collect();
    let n = &n[n.len() - num.len()..];
    for (a, b) in n.iter().zip(num) {
        assert!((a - b).abs() < tol * (1.0 + b.abs()), "{what}: {n:?} vs {num:?}");
    }
}

#[test]
fn tfest_mimo_separate_denominators_and_delay_search() {
    let f = fixture();
    let t = &f["tfest"];
    let ts = t["ts"].as_f64().unwrap();
    let s = &t["separate"];
    let data = IdData::new(rows(&s["y"]), rows(&t["u"]), ts).unwrap();
    let opts = MimoTfestOptions {
        denominator: Denominator::Separate,
        delay: MimoDelay::SearchSeparate { max: 5 },
        ..MimoTfestOptions::default()
    };
    let e = tfest_mimo(&data, 2, 1, &opts).unwrap();
    let want_delay = [[0usize, 0], [3, 0]];
    for i in 0..2 {
        let o = &e.outputs[i];
        let d: Vec<usize> = o.pairs.iter().map(|p| p.delay).collect();
        assert!(
            o.metrics.fit > 99.99,
            "output {i}: fit {} init {} it {} delays {d:?}",
            o.metrics.fit,
            o.init_fit,
            o.iterations
        );
        for j in 0..2 {
            assert_eq!(e.delay(i, j), want_delay[i][j], "delay of G{}{}", i + 1, j + 1);
            let den = fixture_vec(&s["den"][i][j]);
            let num = fixture_vec(&s["num"][i][j]);
            close_poly(e.model(i, j).den(), &den, 1e-4, &format!("den G{}{}", i + 1, j + 1));
            num_close(e.model(i, j), &num, 1e-4, &format!("num G{}{}", i + 1, j + 1));
        }
    }
    // validation per output on the second half reproduces the data (but for the first samples of the
    // delayed input, which a segment cannot know: 99.9 % rather than 99.99 %)
    let val = data.slice(600..1200).unwrap();
    let cmp = compare_mimo_tf(&e, &val, InitialCondition::Estimate).unwrap();
    for c in &cmp {
        assert!(c.metrics.fit > 99.9, "validation fit {}", c.metrics.fit);
    }
}

#[test]
fn tfest_mimo_common_denominator() {
    let f = fixture();
    let t = &f["tfest"];
    let ts = t["ts"].as_f64().unwrap();
    let c = &t["common"];
    let data = IdData::new(vec![fixture_vec(&c["y"])], rows(&t["u"]), ts).unwrap();
    let opts = MimoTfestOptions {
        denominator: Denominator::Common,
        ..MimoTfestOptions::default()
    };
    let e = tfest_mimo(&data, 2, 1, &opts).unwrap();
    assert_eq!(e.outputs[0].params.len(), 2 + 2 * 2);
    let den = fixture_vec(&c["den"]);
    for j in 0..2 {
        close_poly(e.model(0, j).den(), &den, 1e-5, "common den");
        num_close(
            e.model(0, j),
            &fixture_vec(&c["num"][j]),
            1e-5,
            &format!("num B{}", j + 1),
        );
    }
    assert!(e.outputs[0].metrics.fit > 99.999, "{}", e.outputs[0].metrics.fit);
}

#[test]
fn constant_channels_are_refused_with_the_channel_named() {
    let u: Vec<f64> = (0..200).map(|k| ((k / 7) % 2) as f64).collect();
    let y: Vec<f64> = vec![3.0; 200];
    let data = IdData::siso(y, u.clone(), 0.1).unwrap();
    let err = tfest_mimo(&data, 1, 0, &MimoTfestOptions::default()).unwrap_err();
    assert!(
        matches!(err, SysidError::ConstantChannel { ref channel, value } if channel == "output y1" && value == 3.0),
        "{err}"
    );
    assert!(err.is_input_error());
    let data = IdData::siso(u.clone(), vec![0.0; 200], 0.1).unwrap();
    let err = cefas_sysid::tfest(&data, 1, 0, &Default::default()).unwrap_err();
    assert!(err.to_string().contains("input u1 is constant"), "{err}");
    let data = IdData::new(vec![u.clone()], vec![u.clone(), vec![1.5; 200]], 0.1).unwrap();
    let err = n4sid_select(&data, &N4sidOptions::default(), OrderSelection::Gap).unwrap_err();
    assert!(err.to_string().contains("input u2 is constant (1.5)"), "{err}");
}

#[test]
fn tfest_mimo_rejects_bad_delay_matrix() {
    let f = fixture();
    let t = &f["tfest"];
    let data = IdData::new(rows(&t["separate"]["y"]), rows(&t["u"]), 0.1).unwrap();
    let opts = MimoTfestOptions {
        delay: MimoDelay::Fixed(vec![vec![0, 0]]),
        ..MimoTfestOptions::default()
    };
    let err = tfest_mimo(&data, 2, 1, &opts).unwrap_err();
    assert!(err.to_string().contains("delay"), "{err}");
}

#[test]
fn n4sid_selection_bounds_are_checked() {
    let f = fixture();
    let g = &f["n4sid"];
    let data = IdData::new(rows(&g["y"]), rows(&g["u"]), 1.0).unwrap();
    let opts = N4sidOptions {
        block_rows: 6,
        ..N4sidOptions::default()
    };
    for sel in [
        OrderSelection::Aic { max_order: 6 },
        OrderSelection::Aic { max_order: 0 },
        OrderSelection::Fixed(9),
    ] {
        let err = n4sid_select(&data, &opts, sel).unwrap_err();
        assert!(matches!(err, SysidError::InvalidParam { .. }), "{sel:?}: {err}");
    }
    // compare_ss refuses data with other channel counts
    let one = data.select(0, 0).unwrap();
    let r = n4sid_select(&data, &opts, OrderSelection::Fixed(3)).unwrap();
    assert!(compare_ss(&r.result.model, &one).is_err());
}
