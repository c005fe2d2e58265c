//! `pidtune`'s PIDF on the thesis' model tf21_sys (in MPa per volt), run at 0.1 s with ±10 V limits and
//! clamping anti-windup in the one closed loop, for a step to 50 MPa.
//!
//! `cargo run -p cefas-control --example pid_on_tf21_sys`

use cefas_control::{
    pidtune, simulate, AntiWindup, DiscretePid, DiscretePidParams, PidType, Reference, SimOptions, TuneOptions,
};
use cefas_lti::{convert::tf2ss, SsPlant, Tf};
use rand::SeedableRng;

fn main() -> cefas_control::Result<()> {
    let g = Tf::new(&[7.5e6, 4.6e6], &[1.0, 0.75, 7.4e-8])?.scaled(1e-6);
    let tuned = pidtune(&g, PidType::PIDF, &TuneOptions::default())?;
    println!(
        "pidtune: {:?}, phase margin {:.1} deg",
        tuned.gains, tuned.report.phase_margin
    );
    let params = DiscretePidParams::new(tuned.gains, 0.1)
        .limits(-10.0, 10.0)
        .anti_windup(AntiWindup::Clamping);
    let mut pid = DiscretePid::new(params)?;
    let mut plant = SsPlant::new(tf2ss(&g)?);
    let opts = SimOptions::new(60.0).limits(-10.0, 10.0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let run = simulate(&mut plant, &mut pid, &[Reference::step(0.0, 50.0)], &opts, &mut rng)?;
    let m = run.tracking(0)?;
    println!(
        "step to 50 MPa: overshoot {:.2} %, settling {:?} s, IAE {:.2} MPa s, saturated {:.0} % of samples",
        m.overshoot_pct,
        m.settling_time,
        m.iae,
        100.0 * run.saturation_fraction()
    );
    Ok(())
}
