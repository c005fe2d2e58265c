//! The thesis' identified model tf71 (table 5.1): its poles and right-half-plane zero, its step response's
//! characteristics, and the margins of the loop closed with the thesis' PID gains (table 5.2).
//!
//! `cargo run -p cefas-lti --example tf71_step_and_margins`

use cefas_lti::response::margins::all_margins_tf;
use cefas_lti::response::stepinfo::{stepinfo_tf, StepInfoOptions};
use cefas_lti::Tf;

fn main() -> cefas_lti::Result<()> {
    let g = Tf::new(&[1625.0, -1295.0], &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4])?;
    println!("tf71 = {g}");
    for p in g.poles()? {
        println!("  pole {:+.4} {:+.4}j", p.re, p.im);
    }
    println!(
        "  zeros {:?} (a right-half-plane zero: the step dips first)",
        g.zeros()?
    );
    let si = stepinfo_tf(&g, &StepInfoOptions::default())?;
    println!(
        "open-loop step: rise {:.1} s, settling {:.1} s, undershoot {:.1} %",
        si.rise_time, si.settling_time, si.undershoot
    );
    // table 5.2's PID: Kp = -2.3e-7, Ki = -2.2e-9, Kd = -1.3e-6, N = 1
    let (kp, ki, kd, n) = (-2.3e-7, -2.2e-9, -1.3e-6, 1.0);
    let c = Tf::new(&[kp + kd * n, kp * n + ki, ki * n], &[1.0, n, 0.0])?;
    let l = c.series(&g)?;
    let m = all_margins_tf(&l)?;
    println!("loop with the thesis' PID: {m:?}");
    Ok(())
}
