//! One story: the thesis line open loop. Trim the line at 150 MPa mean roll pressure (zero voltage holds it:
//! the actuator integrates), push it with a 0.5 s pulse of 1 V (1.6 mm more draft, a ~47 % pressure rise: far
//! outside the linear range, the linearization overpredicts by ~25 %), compare the nonlinear response with the
//! Jacobian linearization, then show what the two-way coupling does to the same actuator.
//!
//! Run: `cargo run -p cefas-plant --example line_open_loop`

use cefas_lti::{Plant, SsPlant};
use cefas_plant::linearize::{linearize, trim};
use cefas_plant::{Coupling, Line, LineOutput, PlantParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = PlantParams::default();
    let line = Line::new(&params)?;
    let t = trim(&line, 150.0)?;
    println!(
        "trim: position {:.4} mm, gap {:.4} mm, {:.2} MPa at {} V",
        t.position * 1e3,
        t.gap * 1e3,
        t.output,
        t.voltage
    );
    let mut nl = line.clone();
    nl.reset(Some(&t.state))?;
    let mut lin = SsPlant::new(linearize(&line, &t)?);
    let (mut y, mut yl) = ([0.0], [0.0]);
    println!("{:>6} {:>12} {:>12}", "t (s)", "nonlinear", "linear");
    for k in 0..30 {
        let u = if k < 5 { 1.0 } else { 0.0 };
        nl.step(&[u], 0.1)?;
        lin.step(&[u], 0.1)?;
        nl.output(&mut y);
        lin.output(&mut yl);
        if k % 3 == 2 {
            println!(
                "{:>6.1} {:>12.4} {:>12.4}",
                0.1 * (k + 1) as f64,
                y[0],
                t.output + yl[0]
            );
        }
    }
    let mut p2 = params.clone();
    p2.line.coupling = Coupling::TwoWay;
    p2.line.output = LineOutput::RollForce;
    p2.line.output_gain = 1.0;
    let mut two = Line::new(&p2)?;
    for _ in 0..10 {
        two.step(&[10.0], 0.1)?;
    }
    two.output(&mut y);
    println!(
        "two-way, 10 V for 1 s: the rolls push the load back to {:.3} um of draft, roll force {:.0} N",
        two.position() * 1e6,
        y[0]
    );
    Ok(())
}
