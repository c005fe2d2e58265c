//! Pressure and temperature together on the dynamic line (issue 15): the closed loops of
//! `cefas_thesis::study::line_control` with the decentralized PID, the MIMO LQG and the MPC.

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_thesis::study::line_control::{
    run_line_control, LineControlConfig, LineControlRun, LineController, LineScenario,
};

fn run(c: LineController, s: LineScenario, cfg: &LineControlConfig) -> LineControlRun {
    let r = run_line_control(DynamicLineParams::default(), cfg, c, s).unwrap();
    println!("{}", r.text());
    r
}

#[test]
#[ignore = "exploration"]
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
            line.step(&[if k < 50 { nom.inputs[0] } else { v }, nom.inputs[1], nom.inputs[2]], 0.02).unwrap();
            line.output(&mut y);
            if k % 10 == 0 { println!("{:5.2} p/p0 {:.4} T {:.2}", (k + 1) as f64 * 0.02, y[1] / p0, y[2]); }
        }
    }
}

#[test]
#[ignore = "exploration"]
fn explore() {
    let mut cfg = LineControlConfig::default();
    if let Ok(t) = std::env::var("LC_CFG") {
        cfg = LineControlConfig::from_toml(&std::fs::read_to_string(t).unwrap(), "env").unwrap();
    }
    let cs: Vec<LineController> = std::env::var("LC_C").map_or(LineController::ALL.to_vec(), |s| s.split(',').map(|x| LineController::parse(x).unwrap()).collect());
    let ss: Vec<LineScenario> = std::env::var("LC_S").map_or(vec![LineScenario::PressureStep], |s| s.split(',').map(|x| LineScenario::parse(x).unwrap()).collect());
    for s in ss {
        for &c in &cs {
            let r = run(c, s, &cfg);
            let tr = &r.trajectory;
            let n = tr.t.len();
            for k in (0..n).step_by((n / 40).max(1)) {
                println!("{:7.2} V {:7.3} w {:6.3} P {:9.1} | p {:9.4} ({:9.4}) T {:8.2} ({:8.2})", tr.t[k], tr.inputs[0].values[k], tr.inputs[1].values[k], tr.inputs[2].values[k], tr.outputs[0].values[k]*1e-6, tr.outputs[0].reference.as_ref().unwrap()[k]*1e-6, tr.outputs[1].values[k], tr.outputs[1].reference.as_ref().unwrap()[k]);
            }
        }
    }
}
