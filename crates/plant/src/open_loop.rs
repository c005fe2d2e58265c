//! The line run open loop under a voltage profile (`cefas simulate line`), recording the actuator and every
//! rolling quantity at each sample.

use cefas_lti::Plant;

use crate::line::Line;
use crate::params::{Coupling, PlantParams};

/// Most samples of one open-loop run (`--duration / --ts`): 1e6 rows of 9 columns, 72 MB, about 150 MB of CSV.
pub const LINE_MAX_SAMPLES: f64 = 1e6;
/// Most actuator sub-steps of one run (the duration over the shortest sub-step).
pub const LINE_MAX_SUBSTEPS: f64 = 1e9;

/// A voltage profile from CSV text `time_s,voltage_v` (header optional, `#` comments and blank lines skipped):
/// finite numbers, time not going backwards. Errors name the 1-based line (`origin:line: why`).
pub fn parse_voltage_profile(text: &str, origin: &str) -> Result<Vec<(f64, f64)>, String> {
    let at = |i: usize, why: String| format!("{origin}:{}: {why}", i + 1);
    let mut rows: Vec<(f64, f64)> = vec![];
    for (i, line) in text.lines().map(str::trim).enumerate() {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != 2 {
            return Err(at(i, format!("expected `time_s,voltage_v`, got `{line}`")));
        }
        match (f[0].parse::<f64>(), f[1].parse::<f64>()) {
            (Ok(t), Ok(v)) if t.is_finite() && v.is_finite() => match rows.last() {
                Some(&(tp, _)) if t < tp => return Err(at(i, format!("time {t} goes backwards (previous {tp})"))),
                _ => rows.push((t, v)),
            },
            _ if rows.is_empty() && i == 0 => continue, // header
            _ => return Err(at(i, format!("not two finite numbers: `{line}`"))),
        }
    }
    if rows.is_empty() {
        return Err(format!("{origin}: no samples"));
    }
    Ok(rows)
}

/// The number of samples of a run of `duration` seconds sampled every `ts`, checked against what can finish:
/// positive finite values, at most [`LINE_MAX_SAMPLES`] samples and [`LINE_MAX_SUBSTEPS`] integration sub-steps
/// (the shortest of `ts`, `actuator.max_substep_s` and, two-way coupled, `line.coupling_substep_s`). Errors name
/// the option or key and the limit.
pub fn open_loop_samples(p: &PlantParams, ts: f64, duration: f64) -> Result<usize, String> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(format!("--ts must be positive, got {ts}"));
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(format!("--duration must be positive, got {duration}"));
    }
    let samples = duration / ts;
    if samples > LINE_MAX_SAMPLES {
        return Err(format!(
            "--duration / --ts = {samples:.3e} samples: more than the limit {LINE_MAX_SAMPLES:e}"
        ));
    }
    let sub = match p.line.coupling {
        Coupling::TwoWay => p.line.coupling_substep_s.min(p.actuator.max_substep_s),
        Coupling::OneWay => p.actuator.max_substep_s,
    };
    if duration / sub.min(ts) > LINE_MAX_SUBSTEPS {
        return Err(format!(
            "--duration / min(--ts, actuator.max_substep_s, line.coupling_substep_s if two-way) = {:.3e} sub-steps: \
             more than the limit {LINE_MAX_SUBSTEPS:e}",
            duration / sub.min(ts)
        ));
    }
    Ok(samples.round() as usize)
}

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
