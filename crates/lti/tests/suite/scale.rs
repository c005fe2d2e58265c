//! Analysis at scale (issue 18): random stable models of 10 to 500 states from python-control's `rss`
//! (tools/gen_lti_scale.py), and the gaps found against published references (tools/gen_lti_gaps.py):
//! margins at `w = 0` and at the Nyquist frequency, improper transfer functions, non-finite points, the
//! 60-fold pole.

use std::time::Instant;

use cefas_lti::analysis::{analyze_model, ctrb_staircase, obsv_staircase, AnalysisMethod};
use cefas_lti::convert::root_mismatch;
use cefas_lti::linalg;
use cefas_lti::response::freq::{auto_frequency_grid_tf, bode, bode_tf, freqresp_tf, AutoGridOptions};
use cefas_lti::response::margins::{all_margins_tf, margins_tf, MarginMethod};
use cefas_lti::response::rlocus::{rlocus, rlocus_window, rlocus_window_tf};
use cefas_lti::response::stepinfo::{stepinfo_tf, StepInfoOptions};
use cefas_lti::response::time::{step, step_tf};
use cefas_lti::{Model, Ss, Tf, C64};
use serde_json::Value;

fn load(name: &str) -> Value {
    let p = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(p).expect("fixture")).expect("json")
}

/// A number of the fixtures: JSON numbers, or the strings "inf", "-inf", "nan".
fn num(v: &Value) -> f64 {
    match v {
        Value::Number(x) => x.as_f64().unwrap(),
        Value::String(s) => match s.as_str() {
            "inf" => f64::INFINITY,
            "-inf" => f64::NEG_INFINITY,
            _ => f64::NAN,
        },
        _ => f64::NAN,
    }
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(num).collect()
}

fn cplx(v: &Value) -> Vec<C64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| C64::new(num(&p[0]), num(&p[1])))
        .collect()
}

fn mat(v: &Value) -> linalg::Mat {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(nums).collect();
    linalg::from_rows("fixture", &rows).unwrap()
}

fn same(a: f64, b: f64, tol: f64) -> bool {
    (a.is_nan() && b.is_nan())
        || (a.is_infinite() && b.is_infinite() && a.signum() == b.signum())
        || (a - b).abs() <= tol * b.abs().max(1e-12)
}

fn model_of(m: &Value) -> Ss {
    Ss::new(mat(&m["a"]), mat(&m["b"]), mat(&m["c"]), mat(&m["d"])).unwrap()
}

/// Poles, zeros, DC gain, margins, step characteristics and structure of every rss model (10 to 500 states)
/// against python-control / numpy, each model analyzed in seconds.
#[test]
fn rss_models_are_analyzed_in_seconds() {
    let fx = load("scale_fixtures.json");
    let mut bad: Vec<String> = vec![];
    // Every comparison is collected, so that one run shows every deviation.
    let mut check = |ok: bool, msg: String| {
        if !ok {
            bad.push(msg);
        }
    };
    for m in fx["models"].as_array().unwrap() {
        let name = m["name"].as_str().unwrap();
        let n = m["n"].as_u64().unwrap() as usize;
        let sys = model_of(m);
        let t0 = Instant::now();
        let an = analyze_model(&Model::Ss(sys.clone()));
        let secs = t0.elapsed().as_secs_f64();
        eprintln!("{name}: analyze_model {secs:.2} s");
        if n >= 300 {
            // The expensive parts on their own, for the record.
            let t1 = Instant::now();
            let ev = cefas_lti::response::margins::all_margins(&sys).map(|m| m.evaluation);
            let tm = t1.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let _ = cefas_lti::response::stepinfo::stepinfo(&sys, &StepInfoOptions::default());
            let ts = t1.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let _ = (ctrb_staircase(&sys, None), obsv_staircase(&sys, None));
            let tc = t1.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let _ = (sys.poles(), cefas_lti::analysis::zeros(&sys));
            let tp = t1.elapsed().as_secs_f64();
            eprintln!(
                "{name}: margins {tm:.2} s ({ev:?}), step info {ts:.2} s, staircases {tc:.2} s, poles and zeros {tp:.2} s"
            );
        }
        check(secs < 60.0, format!("{name}: {secs} s"));
        assert_eq!(an.n_states, n);
        // Poles: eigenvalues, as numpy's (the same backward-stable problem).
        let poles = an.poles.as_ref().unwrap();
        assert_eq!(poles.method, AnalysisMethod::StateEigenvalues);
        let mis = root_mismatch(&poles.value, &cplx(&m["poles"]));
        check(mis < 1e-6, format!("{name}: poles differ by {mis:e}"));
        // Zeros: generalized eigenvalues of the pencil (python-control).
        let zeros = an.zeros.as_ref().unwrap();
        assert_eq!(zeros.method, AnalysisMethod::RosenbrockPencil);
        let zref = cplx(&m["zeros"]);
        check(
            zeros.value.len() == zref.len(),
            format!("{name}: {} zeros vs {}", zeros.value.len(), zref.len()),
        );
        let mis = root_mismatch(&zeros.value, &zref);
        check(mis < 1e-5, format!("{name}: zeros differ by {mis:e}"));
        // DC gain.
        let dc = an.dc_gain.as_ref().unwrap().value[(0, 0)];
        check(
            same(dc, num(&m["dcgain"]), 1e-8),
            format!("{name}: dc {dc} vs {}", m["dcgain"]),
        );
        // Margins against the independent numpy/scipy grid method.
        let mg = an.margins.as_ref().unwrap();
        assert_eq!(mg.method, AnalysisMethod::FrequencyGridMargins);
        let r = &m["margins"];
        for (k, ours, refv) in [
            ("gm", mg.value.gain_margin, num(&r["gm"])),
            ("wgm", mg.value.gm_frequency, num(&r["wgm"])),
            ("pm", mg.value.phase_margin, num(&r["pm"])),
            ("wpm", mg.value.pm_frequency, num(&r["wpm"])),
            ("sm", mg.value.stability_margin, num(&r["sm"])),
        ] {
            check(
                same(ours, refv, 1e-6),
                format!("{name} {k}: {ours} vs {refv}\n{:?}", mg.value),
            );
        }
        // Step characteristics against control.step_info on 20 001 samples (it reads them off the samples).
        let si = &an.step_info.as_ref().unwrap().value;
        let sr = &m["step_info"];
        check(
            same(si.rise_time, num(&sr["RiseTime"]), 0.005),
            format!("{name} rise {} vs {}", si.rise_time, sr["RiseTime"]),
        );
        check(
            same(si.settling_time, num(&sr["SettlingTime"]), 0.005),
            format!("{name} settling {} vs {}", si.settling_time, sr["SettlingTime"]),
        );
        check(
            (si.overshoot - num(&sr["Overshoot"])).abs() <= 0.05,
            format!("{name} overshoot {} vs {}", si.overshoot, sr["Overshoot"]),
        );
        // Structure: the staircase agrees with numpy's PBH margins (rss zeroes modal entries of B and C).
        let p = &m["pbh"];
        for (what, st, count) in [
            (
                "ctrb",
                an.controllability.as_ref().unwrap(),
                p["uncontrollable"].as_u64().unwrap(),
            ),
            (
                "obsv",
                an.observability.as_ref().unwrap(),
                p["unobservable"].as_u64().unwrap(),
            ),
        ] {
            assert_eq!(st.method, AnalysisMethod::Staircase);
            let f = &st.value;
            if count == 0 {
                check(f.is_full(), format!("{name} {what}: rank {} of {n}, {f:?}", f.rank));
            } else {
                check(
                    f.rank < n && n - f.rank <= count as usize,
                    format!("{name} {what}: rank {} with {count} flagged modes", f.rank),
                );
                // Every residual mode is a pole.
                for z in &f.residual_modes {
                    let d = poles.value.iter().map(|p| (p - z).norm()).fold(f64::INFINITY, f64::min);
                    check(
                        d < 1e-6 * z.norm().max(1.0),
                        format!("{name} {what}: residual mode {z} is not a pole"),
                    );
                }
            }
        }
        check(an.stable.as_ref().unwrap().value, format!("{name}: stable"));
    }
    assert!(bad.is_empty(), "{} deviations:\n{}", bad.len(), bad.join("\n"));
}

/// A transfer function with a degree-500 denominator: poles from the balanced companion matrix (numpy's
/// method) agree with numpy.roots, the DC gain is exact, the margins switch to the state-space grid method, and
/// the whole analysis takes seconds.
#[test]
fn degree_500_transfer_function() {
    let fx = load("scale_fixtures.json");
    let t = &fx["tf500"];
    let tf = Tf::new(&nums(&t["num"]), &nums(&t["den"])).unwrap();
    // The parts on their own, for the record.
    let t0 = Instant::now();
    let _ = tf.poles();
    eprintln!("tf500: poles {:.2} s", t0.elapsed().as_secs_f64());
    let t0 = Instant::now();
    let ev = all_margins_tf(&tf).map(|m| m.evaluation);
    eprintln!("tf500: margins {:.2} s ({ev:?})", t0.elapsed().as_secs_f64());
    let t0 = Instant::now();
    let ss = cefas_lti::balance::ssbal_model(&cefas_lti::convert::tf2ss(&tf).unwrap()).unwrap();
    let _ = ctrb_staircase(&ss, None);
    let _ = obsv_staircase(&ss, None);
    eprintln!("tf500: structure {:.2} s", t0.elapsed().as_secs_f64());
    let t0 = Instant::now();
    let _ = stepinfo_tf(&tf, &StepInfoOptions::default());
    eprintln!("tf500: step info {:.2} s", t0.elapsed().as_secs_f64());
    let t0 = Instant::now();
    let an = analyze_model(&Model::Tf(tf.clone()));
    let secs = t0.elapsed().as_secs_f64();
    eprintln!("tf500: analyze_model {secs:.2} s");
    // 62 s on the shared, loaded 2-core machine of the session (load average about 10), most of it the margins'
    // grid over the 500 scattered companion-matrix poles: the bound guards against the previous 740 s.
    assert!(secs < 300.0, "{secs} s");
    let poles = &an.poles.as_ref().unwrap().value;
    assert_eq!(poles.len(), 500);
    assert!(poles.iter().all(|p| p.re.is_finite() && p.im.is_finite()));
    let dc = an.dc_gain.as_ref().unwrap().value[(0, 0)];
    assert!(same(dc, num(&t["dcgain"]), 1e-12));
    let mg = an.margins.as_ref().unwrap();
    assert_eq!(mg.method, AnalysisMethod::FrequencyGridMargins);
    assert_eq!(all_margins_tf(&tf).unwrap().method, MarginMethod::FrequencyGrid);
    assert!(an.controllability.is_ok() && an.observability.is_ok());
}

fn margins_case(fx: &Value, name: &str) -> Value {
    fx["margins"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap()
        .clone()
}

fn tf_of(c: &Value) -> Tf {
    match c["ts"].as_f64() {
        Some(ts) => Tf::discrete(&nums(&c["num"]), &nums(&c["den"]), ts).unwrap(),
        None => Tf::new(&nums(&c["num"]), &nums(&c["den"])).unwrap(),
    }
}

/// 1/(z - 1), Ts = 0.01: the phase crossover at the Nyquist frequency pi/Ts with gain margin 2 (analytic,
/// MATLAB; python-control 0.10.1 misses it), and python-control's phase margin 60 deg at 104.72 rad/s and
/// stability margin 0.5 at pi/Ts.
#[test]
fn discrete_phase_crossover_at_the_nyquist_frequency() {
    let fx = load("gaps_fixtures.json");
    let c = margins_case(&fx, "disc_integrator");
    let all = all_margins_tf(&tf_of(&c)).unwrap();
    // python-control's choice (no phase crossover) stays what python-control reports; MATLAB's includes it.
    assert!(all.minimum().gain_margin.is_infinite() && margins_tf(&tf_of(&c)).unwrap().gain_margin.is_infinite());
    let m = all.minimum_with_endpoints();
    assert!(same(m.gain_margin, num(&c["analytic"]["gm"]), 1e-12), "{m:?}");
    assert!(same(m.gm_frequency, num(&c["analytic"]["wgm"]), 1e-12), "{m:?}");
    assert!(same(m.phase_margin, num(&c["min"]["pm"]), 1e-9), "{m:?}");
    assert!(same(m.pm_frequency, num(&c["min"]["wpm"]), 1e-9), "{m:?}");
    assert!(same(m.stability_margin, num(&c["min"]["sm"]), 1e-9), "{m:?}");
    assert!(same(m.sm_frequency, num(&c["min"]["wsm"]), 1e-6), "{m:?}");
}

/// -(s + 2)/(2 s + 2): L(0) = -1 is both a phase crossover (python-control: GM 1 at w = 0) and a gain crossover
/// at w = 0 (analytic: PM 0).
#[test]
fn crossovers_at_zero_frequency() {
    let fx = load("gaps_fixtures.json");
    let c = margins_case(&fx, "dc_crossover");
    let all = all_margins_tf(&tf_of(&c)).unwrap();
    assert_eq!(all.gm_frequencies, nums(&c["all"]["wgm"]));
    assert!(same(all.gain_margins[0], nums(&c["all"]["gm"])[0], 1e-12));
    // The python-control-compatible lists have no gain crossover; the one at w = 0 is reported apart.
    assert_eq!(num(&c["analytic"]["wpm"]), 0.0);
    assert!(all.pm_frequencies.is_empty(), "{all:?}");
    assert!(all.dc_gain_crossover.expect("w = 0 crossover").abs() < 1e-9, "{all:?}");
}

/// Margins of an improper loop (PID with an ideal derivative) as python-control computes them.
#[test]
fn margins_of_an_improper_loop() {
    let fx = load("gaps_fixtures.json");
    let c = margins_case(&fx, "improper_loop");
    let all = all_margins_tf(&tf_of(&c)).unwrap();
    for (ours, key) in [
        (&all.gain_margins, "gm"),
        (&all.gm_frequencies, "wgm"),
        (&all.phase_margins, "pm"),
        (&all.pm_frequencies, "wpm"),
    ] {
        let r = nums(&c["all"][key]);
        assert_eq!(ours.len(), r.len(), "{key}: {all:?} vs {r:?}");
        for (a, b) in ours.iter().zip(&r) {
            assert!(same(*a, *b, 1e-6), "{key}: {a} vs {b}");
        }
    }
}

/// Improper transfer functions: poles, zeros, frequency response and DC gain as python-control; the parts
/// that need a realization say so.
#[test]
fn improper_transfer_functions() {
    let fx = load("gaps_fixtures.json");
    for c in fx["improper"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let tf = Tf::new(&nums(&c["num"]), &nums(&c["den"])).unwrap();
        assert!(
            root_mismatch(&tf.poles().unwrap(), &cplx(&c["poles"])) < 1e-12,
            "{name} poles"
        );
        assert!(
            root_mismatch(&tf.zeros().unwrap(), &cplx(&c["zeros"])) < 1e-12,
            "{name} zeros"
        );
        assert!(same(tf.dc_gain(), num(&c["dcgain"]), 1e-14), "{name} dc");
        let h = freqresp_tf(&tf, &nums(&c["w"])).unwrap();
        for (k, z) in h.iter().enumerate() {
            let r = C64::new(nums(&c["re"])[k], nums(&c["im"])[k]);
            assert!(
                (z - r).norm() <= 1e-12 * r.norm().max(1.0),
                "{name} G(jw[{k}]) {z} vs {r}"
            );
        }
        let an = analyze_model(&Model::Tf(tf.clone()));
        assert!(
            an.poles.is_ok() && an.zeros.is_ok() && an.dc_gain.is_ok() && an.stable.is_ok(),
            "{name}"
        );
        assert!(an.margins.is_ok(), "{name}: {:?}", an.margins);
        for e in [
            an.controllability.as_ref().err(),
            an.observability.as_ref().err(),
            an.step_info.as_ref().err(),
        ] {
            let msg = e.expect("needs a realization").to_string();
            assert!(msg.contains("improper"), "{name}: {msg}");
        }
    }
}

/// 1/(s + 1)^60: step characteristics against the closed form (Erlang distribution, scipy.special), and the
/// controllable canonical realization is controllable and observable.
#[test]
fn sixty_fold_pole() {
    let fx = load("gaps_fixtures.json");
    let e = &fx["erlang60"];
    let tf = Tf::new(&[1.0], &nums(&e["den"])).unwrap();
    let si = stepinfo_tf(&tf, &StepInfoOptions::default()).unwrap();
    assert!(same(si.rise_time, num(&e["rise_time"]), 1e-4), "{si:?}");
    assert!(same(si.settling_time, num(&e["settling_time"]), 1e-4), "{si:?}");
    assert!(si.overshoot.abs() < 1e-6, "{si:?}");
    assert!(same(si.peak, 1.0, 1e-6), "{si:?}");
    let an = analyze_model(&Model::Tf(tf));
    assert_eq!(an.controllable(), Some(true), "{:?}", an.controllability);
    assert_eq!(an.observable(), Some(true), "{:?}", an.observability);
    assert!(an.stable.as_ref().unwrap().value);
    assert!(an.step_info.is_ok());
}

/// A pole exactly on the grid (1/(s^2 + 1) at w = 1) and an underflowing frequency (1/s at w = 1e-300) leave
/// only their own point non-finite; the rest of the Bode phase is right.
#[test]
fn bode_phase_survives_a_non_finite_point() {
    let g = Tf::new(&[1.0], &[1.0, 0.0, 1.0]).unwrap();
    let b = bode_tf(&g, &[0.5, 1.0, 2.0, 3.0]).unwrap();
    assert!(b.phase_deg[0].abs() < 1e-12 && b.phase_deg[1].is_nan(), "{b:?}");
    // -1/3 and -1/8 on the negative real axis: +-180 (the sign of a zero imaginary part), the same on both.
    assert!(
        (b.phase_deg[2].abs() - 180.0).abs() < 1e-9 && b.phase_deg[3] == b.phase_deg[2],
        "{b:?}"
    );
    let ss = cefas_lti::convert::tf2ss(&g).unwrap();
    let b = &bode(&ss, &[0.5, 1.0, 2.0, 3.0]).unwrap()[0][0];
    assert!(
        b.phase_deg[0].abs() < 1e-9 && (b.phase_deg[2].abs() - 180.0).abs() < 1e-9,
        "{b:?}"
    );
    let int = Tf::new(&[1.0], &[1.0, 0.0]).unwrap();
    let b = bode_tf(&int, &[1e-300, 1.0, 10.0]).unwrap();
    for p in &b.phase_deg[1..] {
        assert!((p + 90.0).abs() < 1e-12, "{b:?}");
    }
}

/// The step response of 1/(s - 1) overflows at t = ln(DBL_MAX) = 709.78: the response says so.
#[test]
fn divergence_is_reported() {
    let fx = load("gaps_fixtures.json");
    let d = &fx["diverge"];
    let tf = Tf::new(&nums(&d["num"]), &nums(&d["den"])).unwrap();
    let t: Vec<f64> = (0..=1000).map(|k| k as f64).collect();
    let r = step_tf(&tf, &t).unwrap();
    let dv = r.divergence.expect("diverged");
    assert!((dv.time - num(&d["t_overflow"])).abs() <= 1.0, "{dv:?}");
    assert!(dv.last_finite > 1e300, "{dv:?}");
    let ok = step(
        &cefas_lti::convert::tf2ss(&Tf::new(&[1.0], &[1.0, 1.0]).unwrap()).unwrap(),
        &t,
        false,
    )
    .unwrap();
    assert!(ok.divergence.is_none());
}

/// The adaptive Nyquist grid of the thesis model tf051 reaches within 5 % of the peak of |L(jw)| found on a
/// 2 000 001-point grid.
#[test]
fn nyquist_grid_of_tf051_finds_the_peak() {
    let tf = Tf::new(&[7670.0, -1187.0], &[1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6]).unwrap();
    let w = auto_frequency_grid_tf(
        &tf,
        &AutoGridOptions {
            nyquist: true,
            ..AutoGridOptions::default()
        },
    )
    .unwrap();
    let peak_grid = w.iter().map(|&x| tf.freq_eval(x).norm()).fold(0.0f64, f64::max);
    let (lo, hi) = (-6.0f64, 4.0f64);
    let nf = 2_000_001;
    let peak_fine = (0..nf)
        .map(|k| {
            tf.freq_eval(10f64.powf(lo + (hi - lo) * k as f64 / (nf - 1) as f64))
                .norm()
        })
        .fold(0.0f64, f64::max);
    assert!(
        peak_grid >= 0.95 * peak_fine,
        "grid peak {peak_grid} vs {peak_fine} ({} points)",
        w.len()
    );
    // The curve reaches the origin at the top of the grid.
    let top = tf.freq_eval(*w.last().unwrap()).norm();
    assert!(top <= 1e-3 * peak_fine, "|L| at the top {top}");
}

/// The root-locus window contains every open-loop pole and zero (tf051: right-half-plane poles and zero).
#[test]
fn root_locus_window_contains_poles_and_zeros() {
    let tf = Tf::new(&[7670.0, -1187.0], &[1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6]).unwrap();
    let win = rlocus_window_tf(&tf).unwrap();
    for z in tf.poles().unwrap().iter().chain(tf.zeros().unwrap().iter()) {
        assert!(win.contains(*z), "{z} outside {win:?}");
    }
    let rl = rlocus(&tf).unwrap();
    let w2 = rlocus_window(&rl);
    for z in rl.poles.iter().chain(rl.zeros.iter()) {
        assert!(w2.contains(*z), "{z} outside {w2:?}");
    }
}

/// The staircase decides the structure of the badly scaled thesis actuator-like pair as PBH does, and reports
/// the uncontrollable mode of a hand-made non-minimal model.
#[test]
fn staircase_on_non_minimal_models() {
    // (s + 1)/((s + 1)(s + 2)) realized in controllable form: observable loses the mode -1.
    let tf = Tf::new(&[1.0, 1.0], &[1.0, 3.0, 2.0]).unwrap();
    let ss = cefas_lti::convert::tf2ss(&tf).unwrap();
    assert!(ctrb_staircase(&ss, None).unwrap().is_full());
    let o = obsv_staircase(&ss, None).unwrap();
    assert_eq!(o.rank, 1);
    assert!((o.residual_modes[0] - C64::new(-1.0, 0.0)).norm() < 1e-12, "{o:?}");
}
