//! Input design: LFSR maximum length, PRBS spectrum and switching statistics for its band, RBS/RGS/multisine
//! properties, the thesis' B.3 preset.

use cefas_sysid::input::{
    crest_factor, lfsr_bits, multisine, prbs, prbs_clock, rbs, rgs, B3Preset, InputOptions, SineData,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn lfsr_is_maximum_length() {
    for order in 2..=16 {
        let l = (1usize << order) - 1;
        let bits = lfsr_bits(order, 1, 2 * l).unwrap();
        assert_eq!(&bits[..l], &bits[l..], "order {order}: period divides 2^n - 1");
        let ones = bits[..l].iter().filter(|b| **b).count();
        assert_eq!(ones, 1 << (order - 1), "order {order}: balance");
        // no shorter period: the register visits every non-zero state, so no proper divisor works
        for d in 1..l {
            if l % d == 0 {
                assert_ne!(&bits[..l - d], &bits[d..l], "order {order} has period {d}");
            }
        }
    }
}

/// Power fraction of a signal in normalized frequency band [0, f_edge] (cycles/sample), by a direct DFT.
fn power_fraction_below(x: &[f64], f_edge: f64) -> f64 {
    let n = x.len();
    let m = x.iter().sum::<f64>() / n as f64;
    let (mut lo, mut tot) = (0.0, 0.0);
    for k in 1..=n / 2 {
        let w = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (t, v) in x.iter().enumerate() {
            re += (v - m) * (w * t as f64).cos();
            im -= (v - m) * (w * t as f64).sin();
        }
        let p = re * re + im * im;
        tot += p;
        if (k as f64 / n as f64) <= f_edge {
            lo += p;
        }
    }
    lo / tot
}

#[test]
fn prbs_band_spectrum_and_switching() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let clock = 4;
    let l = (1usize << 9) - 1;
    let opts = InputOptions {
        period: clock * l,
        n_periods: 1,
        band: [0.0, 1.0 / clock as f64],
        range: [-2.0, 3.0],
    };
    assert_eq!(prbs_clock(opts.band[1]), clock);
    let u = prbs(&opts, &mut rng).unwrap();
    assert_eq!(u.len(), clock * l);
    assert!(u.iter().all(|v| *v == -2.0 || *v == 3.0));
    // switching only at clock instants; about half of the clock instants switch
    let mut switches = 0;
    for k in 1..u.len() {
        if u[k] != u[k - 1] {
            assert_eq!(k % clock, 0, "switch inside a clock period at {k}");
            switches += 1;
        }
    }
    let rate = switches as f64 / (l - 1) as f64;
    assert!((rate - 0.5).abs() < 0.03, "switching probability {rate}");
    // run lengths: fraction of runs of length k clocks ≈ 2^-k
    let mut runs = [0usize; 12];
    let mut len = 1;
    for k in (clock..u.len()).step_by(clock) {
        if u[k] == u[k - clock] {
            len += 1;
        } else {
            runs[len.min(11)] += 1;
            len = 1;
        }
    }
    let total: usize = runs.iter().sum();
    for (k, r) in runs.iter().enumerate().take(4).skip(1) {
        let frac = *r as f64 / total as f64;
        assert!((frac - 0.5f64.powi(k as i32)).abs() < 0.04, "runs of {k}: {frac}");
    }
    // spectrum: white bits held for P samples have PSD ∝ (sin(π f P) / sin(π f))² (f in cycles/sample); compare
    // the power fraction below the band edge f = 1/(2P) (= band[1] of the Nyquist frequency) and above the first
    // null f = 1/P with that shape
    let dirichlet = |f: f64| {
        let pf = std::f64::consts::PI * f;
        if pf.abs() < 1e-12 {
            (clock * clock) as f64
        } else {
            ((pf * clock as f64).sin() / pf.sin()).powi(2)
        }
    };
    let integral = |a: f64, b: f64| {
        let k = 20000;
        (0..k)
            .map(|i| dirichlet(a + (b - a) * (i as f64 + 0.5) / k as f64))
            .sum::<f64>()
            * (b - a)
            / k as f64
    };
    let total = integral(0.0, 0.5);
    let theory_band = integral(0.0, 0.5 / clock as f64) / total;
    let theory_above = integral(1.0 / clock as f64, 0.5) / total;
    let frac = power_fraction_below(&u, 0.5 / clock as f64);
    println!("power below band edge {frac:.4} (theory {theory_band:.4})");
    assert!(
        (frac - theory_band).abs() < 0.03,
        "power below the band edge {frac} vs {theory_band}"
    );
    let above_null = 1.0 - power_fraction_below(&u, 1.0 / clock as f64);
    println!("power above first null {above_null:.4} (theory {theory_above:.4})");
    assert!(
        (above_null - theory_above).abs() < 0.03,
        "power above the first null {above_null}"
    );
}

#[test]
fn prbs_full_band_is_white() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let u = prbs(&InputOptions::new(1023), &mut rng).unwrap();
    let frac = power_fraction_below(&u, 0.25);
    assert!((frac - 0.5).abs() < 0.05, "half the power below half Nyquist: {frac}");
    // m-sequence autocorrelation: -1/L off the peak
    let n = u.len();
    for lag in 1..20 {
        let r: f64 = (0..n).map(|t| u[t] * u[(t + lag) % n]).sum::<f64>() / n as f64;
        assert!((r + 1.0 / n as f64).abs() < 1e-12, "lag {lag}: {r}");
    }
}

#[test]
fn prbs_is_seeded_and_periodic() {
    let opts = InputOptions {
        period: 63,
        n_periods: 3,
        ..InputOptions::new(63)
    };
    let a = prbs(&opts, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
    let b = prbs(&opts, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 189);
    assert_eq!(&a[..63], &a[63..126]);
}

#[test]
fn rbs_and_rgs_follow_band_and_range() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let opts = InputOptions {
        period: 4000,
        n_periods: 1,
        band: [0.0, 0.2],
        range: [-1.0, 1.0],
    };
    let g = rgs(&opts, &mut rng).unwrap();
    let m = g.iter().sum::<f64>() / g.len() as f64;
    let sd = (g.iter().map(|v| (v - m).powi(2)).sum::<f64>() / g.len() as f64).sqrt();
    assert!(m.abs() < 1e-12 && (sd - 1.0).abs() < 1e-12);
    let frac = power_fraction_below(&g, 0.1 * 1.05);
    assert!(frac > 0.97, "RGS power in band {frac}");
    let b = rbs(&opts, &mut rng).unwrap();
    assert!(b.iter().all(|v| v.abs() == 1.0));
    let frac = power_fraction_below(&b, 0.1 * 1.05);
    assert!(frac > 0.75, "RBS power in band {frac}");
    let bad = InputOptions {
        band: [0.5, 0.2],
        ..opts
    };
    assert!(rgs(&bad, &mut rng).unwrap_err().to_string().contains("band"));
}

#[test]
fn multisine_lowest_crest_factor_and_grid() {
    // the thesis' validation signal 01: period 500, 2 periods, band [0 1], ±10, SineData [12 15 2]
    let opts = InputOptions {
        period: 500,
        n_periods: 2,
        band: [0.0, 1.0],
        range: [-10.0, 10.0],
    };
    let sd = SineData {
        n_sinusoids: 12,
        n_trials: 15,
        grid_skip: 2,
    };
    let ms = multisine(&opts, &sd, &mut ChaCha8Rng::seed_from_u64(4)).unwrap();
    assert_eq!(ms.u.len(), 1000);
    assert_eq!(ms.freqs.len(), 12);
    let pi = std::f64::consts::PI;
    for w in &ms.freqs {
        let k = w * 500.0 / (2.0 * pi);
        assert!(
            (k - k.round()).abs() < 1e-9 && (k.round() as usize - 1) % 2 == 0,
            "grid {k}"
        );
    }
    let lo = ms.u.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ms.u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!((lo + 10.0).abs() < 1e-9 && (hi - 10.0).abs() < 1e-9);
    // the kept trial is no worse than 15 fresh random trials on average
    let one = multisine(
        &opts,
        &SineData { n_trials: 1, ..sd },
        &mut ChaCha8Rng::seed_from_u64(99),
    )
    .unwrap();
    assert!(ms.crest_factor <= crest_factor(&one.u[..500]) + 0.5);
    assert!(ms.crest_factor < 12f64.sqrt() * 2.0f64.sqrt());
}

#[test]
fn b3_preset() {
    let p = B3Preset::default();
    let s = p.generate(&mut ChaCha8Rng::seed_from_u64(11)).unwrap();
    assert_eq!(s.u.len(), 1001);
    assert_eq!(s.ts, 0.1);
    assert!((s.band[0] - 1.0 / 21.0).abs() < 1e-12);
    assert!((s.band[1] - 0.1 / 0.14).abs() < 1e-12);
    assert_eq!(s.clock, 1);
    assert!(s.u.iter().all(|v| v.abs() == 10.0));
    assert!(s.u.iter().zip(&s.u_applied).all(|(a, b)| *a == -*b));
    let mean = s.u.iter().sum::<f64>() / 1001.0;
    assert!(mean.abs() < 1.0, "balanced: {mean}");
}
