//! Table 3.3's experiments 1-4 on the dynamic line (`cefas_thesis::study::experiments`): the energy balance
//! closes over every experiment, the inputs are what the design says (levels, ranges, seeds), and the files
//! hold the trajectory (CSV with units; XLSX in script B.4's layout, read back by calamine).

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_thesis::study::experiments::{
    experiment_inputs, run_experiment, write_csv, write_xlsx, xlsx, ExperimentDesign, ExperimentRun, B4_COLUMNS,
};

fn run(n: u8, duration: f64) -> ExperimentRun {
    let mut d = ExperimentDesign::new(n);
    d.duration_s = duration;
    run_experiment(DynamicLineParams::default(), &d).unwrap()
}

#[test]
fn energy_balance_closes_over_every_experiment() {
    for n in 1..=4u8 {
        let r = run(n, 600.0);
        let s = r.summary();
        let e = s.energy;
        println!(
            "experiment {n}: {} samples, {:.1} s simulated in {:.3} s ({:.0}x real time); heating {:.4e} J, \
             deformation {:.4e} J, enthalpy out {:.4e} J, losses {:.4e} J, stored {:.4e} J, residual {:.2e} J, \
             relative {:.2e}; stopped {:?}; warnings {:?}",
            s.samples,
            s.duration_s,
            s.wall_s,
            s.realtime_factor,
            e.heating_j,
            e.deformation_j,
            e.enthalpy_out_j,
            e.losses_j,
            e.stored_j,
            e.residual_j,
            e.relative_residual,
            s.stopped,
            s.warnings
                .iter()
                .map(|w| (w.quantity, w.law, w.extreme_value))
                .collect::<Vec<_>>()
        );
        assert!(s.stopped.is_none(), "experiment {n} stopped: {:?}", s.stopped);
        assert_eq!(s.samples, 6000);
        assert!((s.duration_s - 600.0).abs() < 1e-6);
        assert!(e.relative_residual < 1e-3, "experiment {n}: {}", e.relative_residual);
        // The balance itself, recomputed from its terms.
        let res = e.heating_j + e.deformation_j - e.enthalpy_out_j - e.losses_j - e.stored_j;
        let scale = (e.heating_j + e.deformation_j).max(e.stored_j.abs());
        assert!((res / scale).abs() < 1e-3);
        assert!(e.heating_j > 0.0 && e.deformation_j > 0.0);
    }
}

#[test]
fn inputs_follow_the_design_with_explicit_seeds() {
    let p = DynamicLineParams::default();
    let u0 = [5.6, 1.0, 9.5e4];
    let inputs = |n: u8, seed: u64| {
        let mut d = ExperimentDesign::new(n);
        d.seed = seed;
        experiment_inputs(&p, u0, &d).unwrap()
    };
    for n in 1..=4u8 {
        let a = inputs(n, 7);
        assert!(a == inputs(n, 7), "experiment {n}: the same seed gives the same inputs");
        // Another seed, other inputs (the heating PRBS of four 150 s bits has only three start states).
        assert!(
            (8..12).any(|s| a != inputs(n, s)),
            "experiment {n}: other seeds, other inputs"
        );
        assert_eq!(a.len(), 6000);
        assert!((a.dt_s - 0.1).abs() < 1e-15);
        let varies = ExperimentDesign::new(n).varies();
        for k in 0..3 {
            let c = &a.columns[k];
            let moving = c.iter().any(|v| *v != u0[k]);
            assert_eq!(moving, varies[k], "experiment {n}, input {k}");
        }
    }
    // Experiment 1: a PRBS between V0 - 1 V and V0 + 1 V, switching only at multiples of its 30-sample clock,
    // with both levels about equally often (200 bits of a 255-bit m-sequence).
    let v = &inputs(1, 2024).columns[0];
    assert!(v.iter().all(|x| (x - 4.6).abs() < 1e-12 || (x - 6.6).abs() < 1e-12));
    let switches: Vec<usize> = (1..v.len()).filter(|&i| v[i] != v[i - 1]).collect();
    assert!(switches.iter().all(|i| i % 30 == 0));
    let high = v.iter().filter(|x| **x > 5.6).count() as f64 / v.len() as f64;
    println!(
        "experiment 1: {} switches, {:.3} of the samples high",
        switches.len(),
        high
    );
    assert!((high - 0.5).abs() < 0.1);
    // Experiment 2: one level per 10 s (100 samples), within 0-4 rpm, mean about 2 rpm, sd about 1 rpm
    // (clipped Gaussian).
    let w = &inputs(2, 2024).columns[1];
    assert!(w.iter().all(|x| (0.0..=4.0).contains(x)));
    assert!((1..w.len()).filter(|&i| w[i] != w[i - 1]).all(|i| i % 100 == 0));
    let levels: Vec<f64> = w.iter().step_by(100).copied().collect();
    let mean = levels.iter().sum::<f64>() / levels.len() as f64;
    let sd = (levels.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / levels.len() as f64).sqrt();
    println!(
        "experiment 2: {} levels, mean {mean:.3} rpm, sd {sd:.3} rpm",
        levels.len()
    );
    assert_eq!(levels.len(), 60);
    assert!((mean - 2.0).abs() < 0.05 && (sd - 1.0).abs() < 0.1);
    // Experiment 4: heating steps of +-10 % held at least 150 s, both levels present.
    let h = &inputs(4, 2024).columns[2];
    assert!(h
        .iter()
        .all(|x| (x - 8.55e4).abs() < 1e-6 || (x - 1.045e5).abs() < 1e-6));
    assert!((1..h.len()).filter(|&i| h[i] != h[i - 1]).all(|i| i % 1500 == 0));
    assert!(h.iter().any(|x| *x > 9.5e4) && h.iter().any(|x| *x < 9.5e4));
    // In rad/s when the plant takes the speed in rad/s.
    let mut q = DynamicLineParams::default();
    q.inputs.roll_speed_unit = cefas_plant::dynamic::params::SpeedUnit::RadPerS;
    let wr = experiment_inputs(&q, u0, &ExperimentDesign::new(2)).unwrap();
    for (a, b) in wr.columns[1].iter().zip(w) {
        assert!((a - b * std::f64::consts::PI / 30.0).abs() < 1e-12);
    }
}

#[test]
fn bad_designs_are_refused_naming_the_field() {
    let p = DynamicLineParams::default();
    let bad = |f: &dyn Fn(&mut ExperimentDesign), word: &str| {
        let mut d = ExperimentDesign::new(1);
        f(&mut d);
        let e = run_experiment(p.clone(), &d).unwrap_err();
        println!("{e}");
        assert!(e.downcast_ref::<cefas_thesis::InputError>().is_some(), "{e}");
        assert!(e.to_string().contains(word), "{word} not in {e}");
    };
    bad(&|d| d.number = 0, "experiment number");
    bad(&|d| d.duration_s = f64::NAN, "duration_s");
    bad(&|d| d.duration_s = 1e9, "1048574");
    bad(&|d| d.ts_s = 0.0, "ts_s");
    bad(&|d| d.speed_range_rpm = [3.0, 1.0], "speed_range_rpm");
    bad(&|d| d.heating_step_fraction = 1.5, "heating_step_fraction");
    // The thesis' configuration fails its force budget: the experiments cannot start at its nominal point.
    let e = run_experiment(DynamicLineParams::thesis(), &ExperimentDesign::new(1)).unwrap_err();
    println!("{e}");
    assert!(e.to_string().contains("force budget"), "{e}");
}

#[test]
fn csv_and_xlsx_hold_the_trajectory() {
    let r = run(1, 5.0);
    let mut csv_bytes = Vec::new();
    write_csv(&r, &mut csv_bytes).unwrap();
    let text = String::from_utf8(csv_bytes).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 3 + 15 + 1);
    assert_eq!(header[0], "time (s)");
    assert!(header.iter().all(|h| h.ends_with(')')), "{header:?}");
    assert_eq!(lines.clone().count(), 51);
    let last: Vec<f64> = lines.last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert!((last[0] - 5.0).abs() < 1e-9);
    let f = r.column("roll_force").unwrap();
    let i = header.iter().position(|h| *h == "roll_force (N)").unwrap();
    assert!((last[i] - f[50]).abs() <= 1e-15 * f[50].abs());
    // XLSX through calamine, B.4's first four columns then the rest.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("e1.xlsx");
    let mut file = std::fs::File::create(&path).unwrap();
    write_xlsx(&r, &mut file).unwrap();
    drop(file);
    let t = cefas_sysid::data::read_xlsx_table(&path, Some("experiment 1")).unwrap();
    assert_eq!(t.names.len(), header.len());
    for (k, (name, title)) in B4_COLUMNS.iter().enumerate() {
        assert_eq!(&t.names[k], title);
        assert_eq!(t.columns[k], r.column(name).unwrap(), "{name}: exact round trip");
    }
    for c in &r.run.trajectory.columns {
        let h = format!("{} ({})", c.name, c.unit);
        if let Some(k) = t.names.iter().position(|n| *n == h) {
            assert_eq!(t.columns[k], c.values, "{h}");
        } else {
            assert!(
                B4_COLUMNS.iter().any(|(n, _)| *n == c.name),
                "{h} missing from the workbook"
            );
        }
    }
}

#[test]
fn zip_and_xlsx_primitives() {
    // The CRC-32 check value of the nine ASCII digits (IEEE 802.3 / ZIP): 0xCBF43926.
    assert_eq!(xlsx::crc32(b"123456789"), 0xCBF4_3926);
    assert_eq!(xlsx::crc32(b""), 0);
    assert_eq!(xlsx::column_letters(0), "A");
    assert_eq!(xlsx::column_letters(25), "Z");
    assert_eq!(xlsx::column_letters(26), "AA");
    assert_eq!(xlsx::column_letters(701), "ZZ");
    assert_eq!(xlsx::column_letters(702), "AAA");
    assert_eq!(xlsx::column_letters(16383), "XFD");
    // Non-finite numbers are empty cells (the stored entries are searchable as text).
    let bytes = xlsx::xlsx_bytes("s", &["a".to_string()], &[&[1.0, f64::NAN, 3.0]]).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.contains(r#"<c r="A2"><v>1.0</v></c>"#) && text.contains(r#"<c r="A4"><v>3.0</v></c>"#));
    assert!(!text.contains(r#"r="A3""#) && !text.contains("NaN"));
    // A header escapes XML; extreme numbers round-trip exactly.
    let bytes = xlsx::xlsx_bytes(
        "s",
        &["a<b".to_string(), "c".to_string()],
        &[&[1.0, -0.1], &[1e-300, 2.5e300]],
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.xlsx");
    std::fs::write(&path, bytes).unwrap();
    let t = cefas_sysid::data::read_xlsx_table(&path, None).unwrap();
    assert_eq!(t.names, ["a<b", "c"]);
    assert_eq!(t.columns[1], [1e-300, 2.5e300]);
    assert_eq!(t.columns[0], [1.0, -0.1]);
    assert!(xlsx::xlsx_bytes("s", &["a".into()], &[&[1.0], &[2.0]]).is_err());
}
