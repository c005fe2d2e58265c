//! Pressure and temperature together on the dynamic line (issue 15): the closed loops of
//! `cefas_thesis::study::line_control` with the decentralized PID, the MIMO LQG, the MPC and the RL agent
//! (a DDPG pressure policy beside the PID's temperature loop, trained on `dynamic_line_pressure`).
//!
//! The full matrix (3 controllers x 5 scenarios, about 40 s in the test profile) with the trajectories
//! printed: `LC_S=pressure-step,temperature-step,thickness-step,friction-step,speed-ramp cargo test --workspace
//! --test suite line_control::explore -- --ignored --nocapture` (`LC_C=mpc` for one controller, `LC_CFG=FILE`
//! for a TOML over the defaults).

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_rl::{ThesisEnv, Trainer};
use cefas_thesis::study::line_control::{
    load_line_agent, pressure_loop_plant, run_line_control, train_line_agent, LineControlConfig, LineControlRun,
    LineController, LineScenario, PRESSURE_PLANT,
};
use cefas_thesis::study::plants::{plant_defaults, study_plant, TrainConfig};

fn run(c: LineController, s: LineScenario, cfg: &LineControlConfig) -> LineControlRun {
    let r = run_line_control(DynamicLineParams::default(), cfg, c, s).unwrap();
    println!("{}", r.text());
    r
}

#[test]
fn mpc_settles_the_pressure_step_with_the_temperature_held_and_no_limit_exceeded() {
    let cfg = LineControlConfig::default();
    let runs: Vec<LineControlRun> = LineController::DESIGNED
        .iter()
        .map(|&c| run(c, LineScenario::PressureStep, &cfg))
        .collect();
    let mpc = &runs[2];
    let (p, t) = (&mpc.outputs.pressure_pa, &mpc.outputs.t_gap_k);
    // measured 3.41 s (temperature within 1.36 K); under 1 s is out of reach on this line: at the 10 V limit
    // the pressure needs 2.4 s to rise by 10 % (open_loop_full_voltage below, docs/validation.md issue 15)
    let ts = p.settling_time_s.expect("the MPC settles the pressure step");
    assert!(ts < 4.0, "MPC pressure settling {ts} s");
    assert!(
        t.max_deviation < 5.0,
        "gap temperature {} K from its reference",
        t.max_deviation
    );
    assert!(p.final_error_pct < 0.1 && t.final_error_pct < 0.1, "{p:?} {t:?}");
    assert_eq!(mpc.constraint_violations, 0);
    assert_eq!(mpc.constraints.t_gap_soft_limit, 0);
    let solver = mpc.solver.unwrap();
    assert_eq!(solver.held, 0, "{solver:?}");
    assert!(mpc.max_solve_time_s.unwrap() > 0.0 && mpc.mean_solve_time_s.unwrap() > 0.0);
    // the PID and the LQG run the same scenario; the trajectories hold every input and output with the limits
    for r in &runs {
        assert!(!r.terminated, "{}", r.controller);
        assert_eq!(r.trajectory.inputs.len(), 3);
        assert_eq!(r.trajectory.outputs.len(), 2);
        assert_eq!(r.trajectory.inputs[0].max, Some(10.0));
        assert!(r.trajectory.outputs[1].max.is_some());
        assert_eq!(r.trajectory.t.len(), 301);
    }
    assert!(runs[0].max_solve_time_s.is_none() && runs[1].solver.is_none());
    // the MPC's IAE on the temperature is the smallest (measured 2.3 K s against 19 (LQG) and 32 (PID))
    assert!(t.iae < runs[0].outputs.t_gap_k.iae && t.iae < runs[1].outputs.t_gap_k.iae);
}

#[test]
fn both_outputs_return_to_their_references_after_an_entry_thickness_step() {
    let cfg = LineControlConfig::default();
    for c in [LineController::Mpc, LineController::Lqg] {
        let r = run(c, LineScenario::ThicknessStep, &cfg);
        let (p, t) = (&r.outputs.pressure_pa, &r.outputs.t_gap_k);
        assert!(
            p.final_error_pct < 0.1,
            "{}: pressure {:.4} %",
            r.controller,
            p.final_error_pct
        );
        assert!(
            t.final_error_pct < 0.1,
            "{}: temperature {:.4} %",
            r.controller,
            t.final_error_pct
        );
        // the disturbance did move them (it reaches the gap after the heated line's transit)
        assert!(p.max_deviation > 1e5 && t.max_deviation > 1.0, "{p:?} {t:?}");
        if c == LineController::Mpc {
            assert_eq!(r.constraint_violations, 0);
        }
    }
}

#[test]
fn the_configuration_is_checked_by_name() {
    let e = LineControlConfig::from_toml(
        "[mpc]
horizon = 3
",
        "t.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("horizon"), "{e}");
    let e = LineControlConfig::from_toml(
        "[limits]
voltage_rate_v_per_s = -1.0
",
        "t.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("limits.voltage_rate_v_per_s"), "{e}");
    let e = LineControlConfig::from_toml(
        "[mpc]
control_horizon = 99
",
        "t.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("mpc.control_horizon"), "{e}");
    let e = LineControlConfig::from_toml(
        "[limits]
voltage_v = [6.0, 9.0]
",
        "t.toml",
    )
    .unwrap();
    let err = run_line_control(
        DynamicLineParams::default(),
        &e,
        LineController::Pid,
        LineScenario::PressureStep,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("limits.voltage_v"), "{err}");
    assert!(LineController::parse("hinf").is_err() && LineScenario::parse("bump").is_err());
    let ok = LineControlConfig::from_toml(
        "ts_s = 0.01
[mpc]
prediction_horizon = 40
",
        "t.toml",
    )
    .unwrap();
    assert_eq!(
        (ok.ts_s, ok.mpc.prediction_horizon, ok.mpc.control_horizon),
        (0.01, 40, 4)
    );
}

#[test]
#[ignore = "measurement: the fastest pressure rise at the voltage limit, printed"]
fn open_loop_full_voltage() {
    use cefas_lti::Plant;
    let mut line = cefas_plant::DynamicLine::new(DynamicLineParams::default()).unwrap();
    let nom = line.nominal_steady_state().unwrap().clone();
    let mut y = vec![0.0; 15];
    let vs: Vec<f64> = std::env::var("LC_V").map_or(vec![10.0], |s| s.split(',').map(|x| x.parse().unwrap()).collect());
    for v in vs {
        line.reset(None).unwrap();
        line.output(&mut y);
        let p0 = y[1];
        println!("V = {v}: p0 {p0}, u0 {:?}", nom.inputs);
        for k in 0..300 {
            line.step(
                &[if k < 50 { nom.inputs[0] } else { v }, nom.inputs[1], nom.inputs[2]],
                0.02,
            )
            .unwrap();
            line.output(&mut y);
            if k % 10 == 0 {
                println!("{:5.2} p/p0 {:.4} T {:.2}", (k + 1) as f64 * 0.02, y[1] / p0, y[2]);
            }
        }
    }
}

#[test]
#[ignore = "the full matrix, printed (module documentation)"]
fn explore() {
    let mut cfg = LineControlConfig::default();
    if let Ok(t) = std::env::var("LC_CFG") {
        cfg = LineControlConfig::from_toml(&std::fs::read_to_string(t).unwrap(), "env").unwrap();
    }
    let cs: Vec<LineController> = std::env::var("LC_C").map_or(LineController::ALL.to_vec(), |s| {
        s.split(',').map(|x| LineController::parse(x).unwrap()).collect()
    });
    let ss: Vec<LineScenario> = std::env::var("LC_S").map_or(vec![LineScenario::PressureStep], |s| {
        s.split(',').map(|x| LineScenario::parse(x).unwrap()).collect()
    });
    for s in ss {
        for &c in &cs {
            let r = run(c, s, &cfg);
            let tr = &r.trajectory;
            let n = tr.t.len();
            for k in (0..n).step_by((n / 40).max(1)) {
                println!(
                    "{:7.2} V {:7.3} w {:6.3} P {:9.1} | p {:9.4} ({:9.4}) T {:8.2} ({:8.2})",
                    tr.t[k],
                    tr.inputs[0].values[k],
                    tr.inputs[1].values[k],
                    tr.inputs[2].values[k],
                    tr.outputs[0].values[k] * 1e-6,
                    tr.outputs[0].reference.as_ref().unwrap()[k] * 1e-6,
                    tr.outputs[1].values[k],
                    tr.outputs[1].reference.as_ref().unwrap()[k]
                );
            }
        }
    }
}

/// A short pressure step (2 s) keeps the RL tests to a few seconds.
fn short_cfg(extra: &str) -> LineControlConfig {
    LineControlConfig::from_toml(
        &format!("[scenario]\npressure_step_duration_s = 2.0\n{extra}"),
        "t.toml",
    )
    .unwrap()
}

#[test]
fn rl_runs_the_pressure_step_from_a_policy_trained_in_place_and_from_its_saved_run() {
    let cfg = short_cfg("[rl]\nepisodes = 1\nseed = 3\n");
    let trained = run(LineController::Rl, LineScenario::PressureStep, &cfg);
    let rl = trained.rl.clone().expect("the rl run names its policy");
    assert_eq!((rl.episodes, rl.seed, rl.policy.as_deref()), (Some(1), Some(3), None));
    assert_eq!(rl.trained_on, PRESSURE_PLANT);
    assert_eq!(trained.controller, "rl");
    assert!(!trained.terminated);
    assert_eq!(trained.trajectory.t.len(), 101);
    assert_eq!(trained.trajectory.inputs.len(), 3);
    // the voltage is held between the agent's samples (0.1 s, 5 loop samples)
    let v = &trained.trajectory.inputs[0].values;
    assert_eq!(v[1], v[4]);
    // the same training as `cefas train` runs it (the study plant, its defaults, seed 3, one episode), its
    // checkpoint and policy written as `cefas train` writes them, loaded back: the same run, bit for bit
    let agent = train_line_agent(DynamicLineParams::default(), &cfg, 1, 3, &mut |_, _| {}).unwrap();
    let mut config = TrainConfig {
        seed: 3,
        ..plant_defaults(PRESSURE_PLANT)
    };
    config.train.max_episodes = 1;
    config.train.eval_every = 0;
    let env = ThesisEnv::new(
        study_plant(PRESSURE_PLANT).unwrap().build().unwrap(),
        config.env.clone(),
    )
    .unwrap();
    let mut trainer = Trainer::new(env, config.agent.clone(), config.train.clone(), 3).unwrap();
    trainer.run_episode().unwrap();
    assert_eq!(trainer.policy(), agent.policy);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("config.json"), serde_json::to_string(&config).unwrap()).unwrap();
    trainer.save_checkpoint(&dir.path().join("checkpoint.bin")).unwrap();
    trainer.write_policy(&dir.path().join("policy.json")).unwrap();
    assert_eq!(load_line_agent(dir.path()).unwrap().policy, agent.policy);
    let checkpoint = dir.path().join("checkpoint.bin");
    let loaded_cfg = short_cfg(&format!("[rl]\npolicy = {:?}\n", checkpoint.to_str().unwrap()));
    let loaded = run(LineController::Rl, LineScenario::PressureStep, &loaded_cfg);
    let lrl = loaded.rl.clone().unwrap();
    assert_eq!(lrl.policy.as_deref(), checkpoint.to_str());
    assert_eq!(
        (lrl.episodes, lrl.policy_checksum.clone()),
        (None, rl.policy_checksum.clone())
    );
    assert_eq!(loaded.outputs, trained.outputs);
    assert_eq!(loaded.trajectory, trained.trajectory);
    assert_eq!(loaded.constraints, trained.constraints);
}

#[test]
fn the_pressure_plant_is_a_study_plant_with_the_temperature_held() {
    use cefas_lti::Plant;
    let mut p = study_plant(PRESSURE_PLANT).unwrap().build().unwrap();
    assert_eq!((p.n_inputs(), p.n_outputs()), (1, 3));
    let mut y = [0.0; 3];
    p.output(&mut y);
    // the nominal point: 31.166 MPa, 1214.32 K; the preset's references cover +10 %
    let env = plant_defaults(PRESSURE_PLANT).env;
    assert!(env.reference_min < y[0] && 1.1 * y[0] < env.reference_max, "{y:?}");
    for _ in 0..20 {
        p.step(&[10.0], 0.1).unwrap();
    }
    let mut y2 = [0.0; 3];
    p.output(&mut y2);
    assert!(y2[0] > y[0] && (y2[1] - y[1]).abs() < 20.0, "{y:?} -> {y2:?}");
    assert!(p.step(&[10.0], 0.03).is_err(), "dt not a whole number of loop samples");
    assert!(cefas_plant::registry::find(PRESSURE_PLANT).unwrap().build().is_err());
    let q = pressure_loop_plant(DynamicLineParams::default(), &LineControlConfig::default()).unwrap();
    assert_eq!(q.n_states(), p.n_states());
}

#[test]
fn rl_settings_are_checked_by_name_and_a_missing_policy_names_its_path() {
    let e = LineControlConfig::from_toml("[rl]\npolicy_dir = \"x\"\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("policy_dir"), "{e}");
    let e = LineControlConfig::from_toml("[rl]\nepisodes = 0\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("rl.episodes"), "{e}");
    let e = LineControlConfig::from_toml("[rl]\nepisodes = 2\npolicy = \"x\"\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("rl.policy") && e.contains("rl.episodes"), "{e}");
    let cfg = short_cfg("[rl]\npolicy = \"/nonexistent/run\"\n");
    let err = run_line_control(
        DynamicLineParams::default(),
        &cfg,
        LineController::Rl,
        LineScenario::PressureStep,
    )
    .unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("rl.policy") && msg.contains("/nonexistent/run"), "{msg}");
    assert!(err.downcast_ref::<cefas_thesis::InputError>().is_some(), "{msg}");
    // a directory without the run's files
    let dir = tempfile::tempdir().unwrap();
    let cfg = short_cfg(&format!("[rl]\npolicy = {:?}\n", dir.path().to_str().unwrap()));
    let msg = format!(
        "{:#}",
        run_line_control(
            DynamicLineParams::default(),
            &cfg,
            LineController::Rl,
            LineScenario::PressureStep
        )
        .unwrap_err()
    );
    assert!(msg.contains("config.json"), "{msg}");
    assert_eq!(LineController::parse("rl").unwrap(), LineController::Rl);
}

/// The path past `line_control_bound`: the figure the issue asks for (the 10 % pressure step settled in under
/// 1 s, the gap temperature within 5 K) is out of reach at ±10 V, and reached by the same MPC, retuned, when
/// the actuator supply is 20 V (`examples/line_control/actuator_20v.toml`, `mpc_20v.toml`; measured 0.928 s,
/// 3.05 K). The applied inputs replayed open loop on the line give the same pressure and a motor current within
/// the stand's 4.5 A limit, which the loops do not constrain (measured 4.41 A; 4.82 A with a 24 V supply).
#[test]
fn with_a_20_volt_actuator_supply_the_mpc_settles_the_pressure_step_in_under_one_second() {
    use cefas_lti::Plant;
    use cefas_plant::dynamic::out;
    let params =
        DynamicLineParams::from_toml_str(include_str!("../../../../examples/line_control/actuator_20v.toml")).unwrap();
    assert_eq!(params.actuator.voltage_limit_v, 20.0);
    let cfg = LineControlConfig::from_toml(
        include_str!("../../../../examples/line_control/mpc_20v.toml"),
        "mpc_20v.toml",
    )
    .unwrap();
    let r = run_line_control(params.clone(), &cfg, LineController::Mpc, LineScenario::PressureStep).unwrap();
    println!("{}", r.text());
    let (p, t) = (&r.outputs.pressure_pa, &r.outputs.t_gap_k);
    let ts = p.settling_time_s.expect("settles");
    assert!(ts < 1.0, "settling {ts} s");
    assert!(
        t.max_deviation < 5.0,
        "gap temperature {} K from its reference",
        t.max_deviation
    );
    assert!(p.final_error_pct < 0.1 && t.final_error_pct < 0.1, "{p:?} {t:?}");
    assert_eq!(r.constraint_violations, 0);
    assert_eq!(r.limits.voltage, [-20.0, 20.0]);
    // replay the applied inputs (held over each sample) on a fresh line
    let tr = &r.trajectory;
    let mut line = cefas_plant::DynamicLine::new(params.clone()).unwrap();
    line.reset(None).unwrap();
    let mut y = vec![0.0; cefas_plant::dynamic::OUTPUTS.len()];
    let (mut i_max, mut dp_max) = (0.0f64, 0.0f64);
    for k in 0..tr.t.len() - 1 {
        let u: Vec<f64> = tr.inputs.iter().map(|s| s.values[k]).collect();
        line.step(&u, tr.t[k + 1] - tr.t[k]).unwrap();
        line.output(&mut y);
        i_max = i_max.max(y[out::MOTOR_CURRENT].abs());
        let p_run = tr.outputs[0].values[k + 1];
        dp_max = dp_max.max((y[out::PRESSURE] - p_run).abs() / p_run.abs());
    }
    println!("replayed: largest pressure difference {dp_max:.2e} (relative), motor current up to {i_max:.3} A");
    assert!(dp_max < 1e-6, "the replay differs from the run by {dp_max:.2e}");
    assert!(
        i_max <= params.mechanics.motor_current_limit_a,
        "motor current {i_max} A"
    );
}
