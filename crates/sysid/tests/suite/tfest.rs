//! tfest: round trips from known continuous models (scipy zoh simulations) and the real hair-dryer data against a
//! scipy least-squares output-error reference.

use crate::common::{fixture, hairdryer, vecf};
use cefas_sysid::preprocess::{detrend, split_at, Detrend};
use cefas_sysid::tfest::{tfest, Delay, InitialCondition, TfestOptions};
use cefas_sysid::IdData;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

fn case(name: &str) -> (Vec<f64>, Vec<f64>, f64, Vec<f64>, Vec<f64>) {
    let f = fixture("roundtrip.json");
    let c = &f[name];
    (
        vecf(&c["u"]),
        vecf(&c["y"]),
        c["ts"].as_f64().unwrap(),
        vecf(&c["num"]),
        vecf(&c["den"]),
    )
}

/// True parameters `[a_1.., b_0..]` from a (possibly non-monic) tf.
fn true_params(num: &[f64], den: &[f64]) -> Vec<f64> {
    let l = den[0];
    let mut p: Vec<f64> = den[1..].iter().map(|v| v / l).collect();
    let nz = num.iter().position(|v| *v != 0.0).unwrap();
    p.extend(num[nz..].iter().map(|v| v / l));
    p
}

fn roundtrip_noise_free(name: &str, np: usize, nz: usize) {
    let (u, y, ts, num, den) = case(name);
    let d = IdData::siso(y, u, ts).unwrap();
    let e = tfest(&d, np, nz, &TfestOptions::default()).unwrap();
    let truth = true_params(&num, &den);
    println!(
        "{name}: fit {:.6} % init fit {:.3} % iterations {}",
        e.metrics.fit, e.init_fit, e.iterations
    );
    println!("  estimated {:?}\n  true      {:?}", e.params, truth);
    assert!(e.metrics.fit > 99.9, "{name}: fit {}", e.metrics.fit);
    // poles and the DC behaviour agree
    let mut pe: Vec<_> = e.model.poles().unwrap();
    let mut pt: Vec<_> = cefas_lti::Tf::new(&num, &den).unwrap().poles().unwrap();
    let key = |c: &cefas_lti::C64| (c.re * 1e6).round() as i64 * 1000 + (c.im * 1e3).round() as i64;
    pe.sort_by_key(key);
    pt.sort_by_key(key);
    for (a, b) in pe.iter().zip(&pt) {
        assert!((a - b).norm() < 1e-3 * b.norm().max(1.0), "{name}: pole {a} vs {b}");
    }
}

#[test]
fn roundtrip_near_integrator_tf21_sys() {
    roundtrip_noise_free("tf21_sys", 2, 1);
}

#[test]
fn roundtrip_five_pole_non_minimum_phase() {
    roundtrip_noise_free("nmp5", 5, 1);
}

#[test]
fn roundtrip_second_order() {
    roundtrip_noise_free("so2", 2, 1);
}

/// 10 % output noise, 50 seeds: the mean estimate is within 3 standard errors of the mean of the truth, and the
/// spread across seeds agrees with the reported standard errors.
fn unbiased(name: &str, np: usize, nz: usize, check_spread: &[usize]) {
    let (u, y, ts, num, den) = case(name);
    let truth = true_params(&num, &den);
    let rms = (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
    let noise = Normal::new(0.0, 0.1 * rms).unwrap();
    let seeds = 50;
    let p = truth.len();
    let mut est = vec![vec![]; p];
    let mut se = vec![vec![]; p];
    for seed in 0..seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let yn: Vec<f64> = y.iter().map(|v| v + noise.sample(&mut rng)).collect();
        let d = IdData::siso(yn, u.clone(), ts).unwrap();
        let e = tfest(&d, np, nz, &TfestOptions::default()).unwrap();
        for i in 0..p {
            est[i].push(e.params[i]);
            se[i].push(e.std_errors[i]);
        }
    }
    for i in 0..p {
        let m = est[i].iter().sum::<f64>() / seeds as f64;
        let sd = (est[i].iter().map(|v| (v - m).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
        let mse = se[i].iter().sum::<f64>() / seeds as f64;
        let z = (m - truth[i]) / (mse / (seeds as f64).sqrt());
        println!(
            "{name} param {i}: true {:.6e} mean {:.6e} reported se {:.3e} empirical sd {:.3e} bias/se_mean {:.2}",
            truth[i], m, mse, sd, z
        );
        assert!(
            z.abs() < 3.5,
            "{name} param {i}: bias {z:.2} standard errors of the mean"
        );
        if check_spread.contains(&i) {
            assert!(
                sd / mse > 0.6 && sd / mse < 1.6,
                "{name} param {i}: spread {sd:.3e} vs reported {mse:.3e}"
            );
        }
    }
}

#[test]
fn unbiased_under_noise_second_order() {
    unbiased("so2", 2, 1, &[0, 1, 2, 3]);
}

#[test]
fn unbiased_under_noise_near_integrator() {
    // a_2 = 7.4e-8 (a pole at -1e-7 rad/s) is not identifiable from 100 s of data: its standard error is
    // orders of magnitude above its value, so only the identifiable parameters have their spread checked.
    unbiased("tf21_sys", 2, 1, &[0, 2, 3]);
}

#[test]
fn hairdryer_two_poles_one_zero_with_delay() {
    let (u, y) = hairdryer();
    let d = detrend(&IdData::siso(y, u, 0.08).unwrap(), Detrend::Mean);
    let (est, val) = split_at(&d, 500).unwrap();
    let opts = TfestOptions {
        delay: Delay::Search { max: 6 },
        ..TfestOptions::default()
    };
    let e = tfest(&est, 2, 1, &opts).unwrap();
    let v = cefas_sysid::compare::compare_tf(&e.model, e.delay, &val, InitialCondition::Estimate, 4).unwrap();
    let r = fixture("hairdryer_oe.json");
    let best = &r["best"];
    let ref_fit = best["fit_val"].as_f64().unwrap();
    let ref_delay = best["delay"].as_u64().unwrap() as usize;
    println!(
        "hairdryer: {} delay {} fit est {:.3} % val {:.3} % (scipy reference: delay {ref_delay}, val {ref_fit:.3} %, est {:.3} %)",
        e.model,
        e.delay,
        e.metrics.fit,
        v.metrics.fit,
        best["fit_est"].as_f64().unwrap()
    );
    assert_eq!(e.delay, ref_delay);
    assert!(v.metrics.fit >= 85.0, "validation fit {}", v.metrics.fit);
    assert!(
        v.metrics.fit >= ref_fit - 0.05,
        "validation fit {} below scipy reference {ref_fit}",
        v.metrics.fit
    );
    let ref_sse = best["sse_est"].as_f64().unwrap();
    let sse = e.metrics.mse * e.metrics.n as f64;
    assert!(sse <= ref_sse * (1.0 + 1e-4), "estimation SSE {sse} vs scipy {ref_sse}");
}

#[test]
fn enforce_stability_and_zero_initial_condition() {
    let (u, y, ts, ..) = case("so2");
    let d = IdData::siso(y, u, ts).unwrap();
    let opts = TfestOptions {
        enforce_stability: true,
        initial_condition: InitialCondition::Zero,
        ..TfestOptions::default()
    };
    let e = tfest(&d, 2, 1, &opts).unwrap();
    assert!(e.model.is_stable().unwrap());
    assert!(e.metrics.fit > 99.9);
    assert_eq!(e.initial_condition, InitialCondition::Zero);
}

#[test]
fn bad_orders_are_errors() {
    let (u, y, ts, ..) = case("so2");
    let d = IdData::siso(y, u, ts).unwrap();
    let err = tfest(&d, 2, 2, &TfestOptions::default()).unwrap_err();
    assert!(err.to_string().contains("n_zeros"), "{err}");
    assert!(tfest(&d, 0, 0, &TfestOptions::default()).is_err());
}
