//! Offset-free MPC on a mismatched model with an unmeasured load.
//!
//! A two-zone sintering stage, linearized: inputs are the field voltage (kV) and the line speed (m/min, as a
//! deviation), outputs the part temperature (deviation, 100 K) and the densification (deviation, %). The MPC's
//! model has the voltage gain 20 % low and one time constant 30 % off; at t = 40 s an unmeasured load (a colder
//! feed) acts on the voltage channel. The input disturbance model and the Kalman filter estimate it, the target
//! calculation moves the input target, and the outputs return to their references; the input limits hold.
//!
//! Run: `cargo run -p cefas-control --example mpc_offset_free`

use cefas_control::mpc::{Mpc, MpcDisturbanceModel, MpcParams};
use cefas_control::reference::Reference;
use cefas_control::{simulate, SimOptions};
use cefas_lti::{linalg, Ss, SsPlant};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = vec![vec![-0.2, 0.05, 0.0], vec![0.0, -0.5, 0.0], vec![0.08, 0.0, -0.1]];
    let b = vec![vec![0.3, -0.05], vec![0.0, 0.4], vec![0.0, -0.06]];
    let c = vec![vec![1.0, 0.0, 0.0], vec![0.0, 0.3, 1.0]];
    let d = vec![vec![0.0, 0.0], vec![0.0, 0.0]];
    let plant = Ss::from_rows(&a, &b, &c, &d)?;
    // the controller's model: voltage gain 20 % low, the densification time constant 30 % off
    let mut am = plant.a().clone();
    am[(2, 2)] = -0.13;
    let mut bm = plant.b().clone();
    bm[(0, 0)] *= 0.8;
    let model = Ss::new(am, bm, plant.c().clone(), linalg::zeros(2, 2))?;
    let params = MpcParams {
        ts: Some(1.0),
        prediction_horizon: 30,
        control_horizon: 5,
        output_weight: vec![1.0, 2.0],
        input_rate_weight: vec![0.5, 0.5],
        u_min: vec![-2.0, -1.0],
        u_max: vec![2.0, 1.0],
        du_min: vec![-0.3, -0.2],
        du_max: vec![0.3, 0.2],
        y_max: vec![1.3, 2.0],
        disturbance_model: MpcDisturbanceModel::Input,
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(&model, &params)?;
    let mut sim_plant = SsPlant::new(plant);
    let refs = [Reference::step(5.0, 1.0), Reference::step(10.0, 0.5)];
    let mut opts = SimOptions::new(160.0);
    opts.input_disturbance = vec![Reference::step(40.0, -0.4), Reference::Constant { value: 0.0 }];
    let res = simulate(
        &mut sim_plant,
        &mut mpc,
        &refs,
        &opts,
        &mut ChaCha8Rng::seed_from_u64(7),
    )?;
    println!("   t     r1      y1      r2      y2      u1      u2");
    for k in (0..res.t.len()).step_by(10) {
        println!(
            "{:5.0} {:6.3} {:7.4} {:6.3} {:7.4} {:7.3} {:7.3}",
            res.t[k], res.r[0][k], res.y[0][k], res.r[1][k], res.y[1][k], res.u_cmd[0][k], res.u_cmd[1][k]
        );
    }
    let n = res.t.len() - 1;
    for i in 0..2 {
        println!(
            "output {}: final error {:.2e} ({:.3} % of the reference)",
            i + 1,
            res.y[i][n] - res.r[i][n],
            100.0 * (res.y[i][n] - res.r[i][n]).abs() / res.r[i][n].abs()
        );
    }
    let info = mpc.last_solve();
    println!(
        "disturbance estimate {:?} (the load of -0.4 on input 1 and the model error, as seen through the model); last solve: {:?}, {} iterations, {:.0} us",
        mpc.disturbance_estimate(),
        info.status,
        info.iterations,
        1e6 * info.solve_time_s
    );
    Ok(())
}
