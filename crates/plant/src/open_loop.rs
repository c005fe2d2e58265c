//! The line run open loop under a voltage profile (`cefas simulate line`), recording the actuator and every
//! rolling quantity at each sample.

use cefas_lti::Plant;

use crate::line::Line;

/// Names (with units) of the columns of [`LineRecord::rows`], after the selected output's name.
pub const LINE_RECORD_COLUMNS: [&str; 9] = [
    "time_s",
    "voltage_v",
    "position_m",
    "velocity_m_per_s",
    "gap_m",
    "output",
    "roll_force_n",
    "mean_pressure_pa",
    "peak_pressure_pa",
];

/// An open-loop run of the line.
#[derive(Debug, Clone, PartialEq)]
pub struct LineRecord {
    /// One row per sample, columns as [`LINE_RECORD_COLUMNS`] (the sixth is the selected output).
    pub rows: Vec<[f64; 9]>,
    /// Why the run stopped early (the plant's error, with the time), if it did.
    pub stopped: Option<String>,
}

/// Runs `line` from its current state for `n` samples of `ts` seconds with the voltage of `profile` (piecewise
/// constant: `(t_i, v_i)` holds `v_i` from `t_i` on; 0 before the first point), recording each sample. A plant
/// error (a refused bite, a closed gap) ends the run and is reported in [`LineRecord::stopped`].
pub fn run_line_open_loop(line: &mut Line, profile: &[(f64, f64)], ts: f64, n: usize) -> LineRecord {
    let mut rows: Vec<[f64; 9]> = Vec::with_capacity(n + 1);
    let mut y = [0.0];
    let record = |l: &Line, t: f64, v: f64, rows: &mut Vec<[f64; 9]>, y: &mut [f64; 1]| {
        l.output(y);
        let s = l.rolling_state();
        let vel = l.state()[l.actuator().actuator().velocity_index()];
        rows.push([
            t,
            v,
            l.position(),
            vel,
            l.gap(),
            y[0],
            s.force_integrated,
            s.mean_pressure,
            s.peak_pressure,
        ]);
    };
    record(line, 0.0, 0.0, &mut rows, &mut y);
    let mut stopped = None;
    for k in 0..n {
        let t = k as f64 * ts;
        let v = profile
            .iter()
            .rev()
            .find(|(tp, _)| *tp <= t + 1e-12)
            .map(|r| r.1)
            .unwrap_or(0.0);
        if let Err(e) = line.step(&[v], ts) {
            stopped = Some(format!("stopped at t = {t:.6} s: {e}"));
            break;
        }
        record(line, (k + 1) as f64 * ts, line.applied_voltage(), &mut rows, &mut y);
    }
    LineRecord { rows, stopped }
}
