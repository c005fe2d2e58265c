//! Open-loop runs of the dynamic line over given input time series.
//!
//! [`run_open_loop`] applies the samples of a [`DynamicInputSeries`] (zero-order hold, `dt_s` each) and
//! records the inputs, every output ([`super::OUTPUTS`]) and the peak roll pressure ([`PEAK_PRESSURE`]) after
//! each sample, plus the state at `t = 0`, as a
//! [`DynamicLineTrajectory`] with one named column per quantity and its unit; it returns the energy balance
//! over the run, the warnings, the wall time, and the error that stopped the run early, if any (the trajectory
//! then ends at the last completed sample). Experiment designs (thesis table 3.3) build the series; this
//! function knows none of them.

use serde::Serialize;

use crate::dynamic::{DynamicLine, EnergyBalance, RangeWarning, OUTPUTS};
use crate::error::{PlantError, Result};

/// Input time series: `columns[k][i]` is input `k` over sample `i` (`[V_a, roll speed, heating]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicInputSeries {
    /// Sample time (s).
    pub dt_s: f64,
    /// The three input columns, equally long.
    pub columns: [Vec<f64>; 3],
}

impl DynamicInputSeries {
    /// A series of `n` samples with every input held at `u`.
    pub fn constant(dt_s: f64, n: usize, u: [f64; 3]) -> Self {
        DynamicInputSeries {
            dt_s,
            columns: [vec![u[0]; n], vec![u[1]; n], vec![u[2]; n]],
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns[0].len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One recorded quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicColumn {
    /// Name (`actuator_voltage`, `roll_force`, ...).
    pub name: String,
    /// Unit (`V`, `N`, ...).
    pub unit: String,
    /// Values, one per time.
    pub values: Vec<f64>,
}

/// A recorded run: times and one column per input and output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicLineTrajectory {
    /// Times (s), from 0.
    pub time_s: Vec<f64>,
    /// Inputs (applied over the sample that ends at each time; the first row repeats the first sample's)
    /// then outputs, then the peak roll pressure.
    pub columns: Vec<DynamicColumn>,
}

impl DynamicLineTrajectory {
    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&DynamicColumn> {
        self.columns.iter().find(|c| c.name == name)
    }
}

/// The result of [`run_open_loop`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicRun {
    /// The trajectory.
    pub trajectory: DynamicLineTrajectory,
    /// Energy balance over the run.
    pub energy: EnergyBalance,
    /// Property-range and limit warnings of the run.
    pub warnings: Vec<RangeWarning>,
    /// Wall time of the simulation loop (s).
    pub wall_time_s: f64,
    /// Simulated time (s).
    pub simulated_s: f64,
    /// The error that stopped the run early, if any.
    #[serde(skip)]
    pub stopped: Option<PlantError>,
    /// Its message (for reports).
    pub stop_reason: Option<String>,
}

/// Name of the column after the outputs: the peak roll pressure (Pa), the friction hill's maximum at the
/// neutral point (script B.4's zone (0,0)).
pub const PEAK_PRESSURE: &str = "peak_pressure";

/// The peak roll pressure now (Pa): the friction hill's peak of the last full gap update scaled by the
/// present force over that update's force (the hill's shape changes slowly between updates; zero without
/// contact).
pub fn peak_pressure(line: &DynamicLine) -> f64 {
    let gs = line.gap_state();
    if gs.contact && gs.force_n > 0.0 {
        gs.peak_pressure_pa * line.force() / gs.force_n
    } else {
        0.0
    }
}

/// Runs the line open loop over `inputs` from its present state (module documentation).
pub fn run_open_loop(line: &mut DynamicLine, inputs: &DynamicInputSeries) -> Result<DynamicRun> {
    let n = inputs.len();
    if inputs.columns.iter().any(|c| c.len() != n) {
        return Err(PlantError::param(
            "inputs.columns",
            format!("{:?}", inputs.columns.iter().map(|c| c.len()).collect::<Vec<_>>()),
            "the three input columns must be equally long",
        ));
    }
    if !(inputs.dt_s.is_finite() && inputs.dt_s > 0.0) {
        return Err(PlantError::param(
            "inputs.dt_s",
            inputs.dt_s,
            "must be positive and finite",
        ));
    }
    let names = line.input_names();
    let mut cols: Vec<DynamicColumn> = names
        .iter()
        .map(|(n_, u)| DynamicColumn {
            name: n_.to_string(),
            unit: u.to_string(),
            values: Vec::with_capacity(n + 1),
        })
        .chain(OUTPUTS.iter().map(|(n_, u)| DynamicColumn {
            name: n_.to_string(),
            unit: u.to_string(),
            values: Vec::with_capacity(n + 1),
        }))
        .chain(std::iter::once(DynamicColumn {
            name: PEAK_PRESSURE.to_string(),
            unit: "Pa".to_string(),
            values: Vec::with_capacity(n + 1),
        }))
        .collect();
    let mut time = Vec::with_capacity(n + 1);
    let mut y = [0.0; OUTPUTS.len()];
    let t0 = line.sim_time();
    let record =
        |line: &DynamicLine, cols: &mut Vec<DynamicColumn>, time: &mut Vec<f64>, u: [f64; 3], y: &mut [f64]| {
            line.outputs(y);
            time.push(line.sim_time() - t0);
            for k in 0..3 {
                cols[k].values.push(u[k]);
            }
            for (k, v) in y.iter().enumerate() {
                cols[3 + k].values.push(*v);
            }
            cols[3 + OUTPUTS.len()].values.push(peak_pressure(line));
        };
    line.reset_energy();
    if n > 0 {
        let u0 = [inputs.columns[0][0], inputs.columns[1][0], inputs.columns[2][0]];
        record(line, &mut cols, &mut time, u0, &mut y);
    }
    let start = std::time::Instant::now();
    let mut stopped = None;
    for i in 0..n {
        let u = [inputs.columns[0][i], inputs.columns[1][i], inputs.columns[2][i]];
        if let Err(e) = line.advance(&u, inputs.dt_s) {
            stopped = Some(e);
            break;
        }
        record(line, &mut cols, &mut time, u, &mut y);
    }
    let wall = start.elapsed().as_secs_f64();
    Ok(DynamicRun {
        trajectory: DynamicLineTrajectory {
            time_s: time,
            columns: cols,
        },
        energy: line.energy(),
        warnings: line.warnings(),
        wall_time_s: wall,
        simulated_s: line.sim_time() - t0,
        stop_reason: stopped.as_ref().map(|e| e.to_string()),
        stopped,
    })
}
