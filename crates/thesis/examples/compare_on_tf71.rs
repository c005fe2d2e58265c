//! PID and the tracking LQG side by side on tf71 over its time scale (1000 s), at ten references drawn with
//! the evaluation seed: what `cefas evaluate --plant tf71` and the report's comparison print.
//!
//! `cargo run --release -p cefas-thesis --example compare_on_tf71`

use cefas_thesis::study::evaluate::evaluate_controllers;
use cefas_thesis::study::plants::EVAL_SEED;

fn main() -> anyhow::Result<()> {
    let ev = evaluate_controllers("tf71", 10, EVAL_SEED, None)?;
    println!("tf71: {} references, {} s per run", ev.references.len(), ev.horizon_s);
    for c in &ev.controllers {
        let s = &c.summary;
        println!(
            "{:>4}: {} terminations, mean steady-state error {:.3} %, settled {}/{}\n      {}",
            c.name, s.terminations, s.mean_steady_state_error_pct, s.settled, s.n, c.note
        );
    }
    for m in &ev.missing {
        println!("not compared: {m}");
    }
    Ok(())
}
