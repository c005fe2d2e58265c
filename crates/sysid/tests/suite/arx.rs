//! ARX and OE on data from a discrete model whose coefficients come from scipy's zoh discretization.

use crate::common::{fixture, vecf};
use cefas_sysid::arx::arx;
use cefas_sysid::oe::oe;
use cefas_sysid::IdData;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

fn so2() -> (IdData, Vec<f64>, Vec<f64>) {
    let f = fixture("roundtrip.json");
    let c = &f["so2"];
    let d = IdData::siso(vecf(&c["y"]), vecf(&c["u"]), c["ts"].as_f64().unwrap()).unwrap();
    (d, vecf(&c["dnum"]), vecf(&c["dden"]))
}

#[test]
fn arx_recovers_the_exact_discrete_model() {
    let (d, num, den) = so2();
    // scipy: num = [0, b1, b2], den = [1, a1, a2] in descending powers of z
    let m = arx(&d, 2, 2, 1).unwrap();
    for (a, b) in m.a.iter().zip(&den) {
        assert!((a - b).abs() < 1e-9, "a {a} vs {b}");
    }
    for (a, b) in m.b.iter().zip(&num[1..]) {
        assert!((a - b).abs() < 1e-9, "b {a} vs {b}");
    }
    assert!(m.metrics.fit > 99.999);
    let tf = m.to_tf().unwrap();
    assert_eq!(tf.ts(), Some(d.ts()));
    let sim = m.simulate(d.u(0, 0));
    let fit = cefas_sysid::fit::fit_percent(&[d.y(0, 0)], &[&sim]);
    assert!(fit > 99.999);
    // one-step and 5-step predictions of an exact model are exact
    for k in [1, 5] {
        let p = m.predict(d.y(0, 0), d.u(0, 0), k);
        let fit = cefas_sysid::fit::fit_percent(&[&d.y(0, 0)[10..]], &[&p[10..]]);
        assert!(fit > 99.999, "{k}-step fit {fit}");
    }
}

#[test]
fn oe_is_consistent_under_output_noise() {
    let (d, num, den) = so2();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let rms = (d.y(0, 0).iter().map(|v| v * v).sum::<f64>() / d.len(0) as f64).sqrt();
    let nz = Normal::new(0.0, 0.1 * rms).unwrap();
    let yn: Vec<f64> = d.y(0, 0).iter().map(|v| v + nz.sample(&mut rng)).collect();
    let dn = IdData::siso(yn, d.u(0, 0).to_vec(), d.ts()).unwrap();
    let m = oe(&dn, 2, 2, 1).unwrap();
    let a = arx(&dn, 2, 2, 1).unwrap();
    println!(
        "oe f {:?} b {:?} | true den {den:?} num {num:?}; arx a {:?}",
        m.f, m.b, a.a
    );
    for i in 1..3 {
        assert!((m.f[i] - den[i]).abs() < 4.0 * m.std_errors[2 + i - 1], "f{i}");
    }
    // the simulation fit of OE beats the (biased) ARX model under output noise
    let sim_arx = a.simulate(dn.u(0, 0));
    let fit_arx = cefas_sysid::fit::fit_percent(&[dn.y(0, 0)], &[&sim_arx]);
    assert!(m.metrics.fit >= fit_arx - 1e-9, "oe {} arx {fit_arx}", m.metrics.fit);
}

#[test]
fn arx_errors() {
    let d = IdData::siso(vec![1.0; 5], vec![1.0; 5], 1.0).unwrap();
    assert!(arx(&d, 2, 0, 1).is_err());
    assert!(arx(&d, 4, 4, 1).is_err());
}
