//! Trim and Jacobian linearization of the line (the counterpart of the thesis' `New_plant.mat`).
//!
//! **What trim means here.** The actuator integrates: load position is the integral of velocity, and every
//! position is an equilibrium at zero voltage with relaxed springs ([`Actuator::rest_state`]). So the trim for
//! a target output (mean pressure by default) is the load position `x*` whose gap `h_e - x*` gives that output,
//! found by bisection on the static rolling map (monotone in the draft), with the trim voltage `u* = 0`.
//!
//! **Linearization.** The actuator dynamics are linear, so their Jacobian is `(A, B)` exactly. The output
//! `y = g(x_L)` is linearized by a central difference of the rolling map about `x*`: `C = g'(x*) e_{x_L}^T`,
//! `D = 0`. The model acts on deviations: `dy = C dx`, `dx' = A dx + B du`. One-way coupling only: in the
//! two-way mode the thesis' actuator cannot hold the trim force (see `docs/model.md`).

use cefas_lti::{Mat, Ss};
use serde::Serialize;

use crate::error::{PlantError, Result};
use crate::line::Line;
use crate::params::Coupling;

/// An operating point of the line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trim {
    /// Target output (output units, after the gain).
    pub target: f64,
    /// Output reached at the trim position.
    pub output: f64,
    /// Trim load position `x*` (m).
    pub position: f64,
    /// Trim voltage (V): zero, the actuator holds any position at rest.
    pub voltage: f64,
    /// Roll gap `h_e - x*` (m).
    pub gap: f64,
    /// The full actuator state at rest at `x*`.
    pub state: Vec<f64>,
    /// Output slope `dy/dx_L` at the trim (output units per m).
    pub slope: f64,
}

/// Finds the position (and zero voltage) that holds `target` (output units) on the line.
pub fn trim(line: &Line, target: f64) -> Result<Trim> {
    if !target.is_finite() {
        return Err(PlantError::param("target", target, "must be a finite number"));
    }
    if line.settings().coupling == Coupling::TwoWay {
        return Err(PlantError::TrimFailed {
            target,
            residual: f64::NAN,
            reason: "trim is defined for the one-way coupling only".into(),
        });
    }
    let rp = line.rolling().params();
    let stroke = line.actuator().actuator().params().stroke_m;
    let g = line.gap_reference();
    let offset = rp.entry_thickness_m - g; // draft = x_L + offset
                                           // Without a bite condition (preset thesis-as-run) the draft is limited only by the stroke and the gap.
    let bite_limit = if rp.bite_condition {
        (line.rolling().max_draft() - offset) * (1.0 - 1e-12)
    } else {
        f64::INFINITY
    };
    let x_max = stroke.min(g * (1.0 - 1e-12)).min(bite_limit);
    let f = |x: f64| line.output_at_position(x).map(|y| y - target);
    let (mut lo, mut hi) = (0.0, x_max);
    let (flo, fhi) = (f(lo)?, f(hi)?);
    if flo.signum() == fhi.signum() {
        return Err(PlantError::TrimFailed {
            target,
            residual: if flo.abs() < fhi.abs() { flo } else { fhi },
            reason: format!(
                "target outside the reachable range {:.6e}..{:.6e} (positions 0..{x_max:.6e} m)",
                flo + target,
                fhi + target
            ),
        });
    }
    let increasing = fhi > flo;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let fm = f(mid)?;
        if (fm > 0.0) == increasing {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-15 * x_max {
            break;
        }
    }
    let x = 0.5 * (lo + hi);
    let y = f(x)? + target;
    let slope = output_slope(line, x)?;
    Ok(Trim {
        target,
        output: y,
        position: x,
        voltage: 0.0,
        gap: g - x,
        state: line.actuator().actuator().rest_state(x),
        slope,
    })
}

/// Central-difference slope of the line output with respect to the load position (output units per m).
pub fn output_slope(line: &Line, x: f64) -> Result<f64> {
    let d = 1e-6 * x.abs().max(1e-9);
    let yp = line.output_at_position(x + d)?;
    let ym = line.output_at_position(x - d)?;
    Ok((yp - ym) / (2.0 * d))
}

/// Jacobian linearization of the line about a trim: deviations of voltage -> deviations of the output.
pub fn linearize(line: &Line, trim: &Trim) -> Result<Ss> {
    let act = line.actuator().actuator();
    let n = act.n_states();
    let a = act.a().clone();
    let mut b = Mat::zeros(n, 1);
    for i in 0..n {
        b[(i, 0)] = act.b_with_load()[(i, 0)];
    }
    let mut c = Mat::zeros(1, n);
    c[(0, act.position_index())] = trim.slope;
    Ok(Ss::new(a, b, c, Mat::zeros(1, 1))?)
}

/// The line's linearization about `trim` reduced to what a controller at a 0.1 s sample sees: besides the
/// actuator's fast electrical and hydraulic modes (above 100 rad/s, gone within one sample) the Jacobian has an
/// integrator and a lightly damped pair, so the model is `K ωₙ² / (s (s² + 2ζωₙ s + ωₙ²))` with the velocity
/// gain `K = lim s→0 s G(s)` (evaluated at `s = 1e-3`) and the pair the slowest complex eigenvalues of the
/// Jacobian (the full 7-state model is too stiff for the discrete Riccati solvers at 0.1 s). Returns the model
/// (output units per volt) and a description.
pub fn reduced_model(line: &Line, trim: &Trim) -> Result<(cefas_lti::Tf, String)> {
    use cefas_lti::linalg;
    let ss = linearize(line, trim)?;
    let n = ss.n_states();
    let s0 = 1e-3;
    let m = &linalg::scale(&linalg::eye(n), s0) - ss.a();
    let x = linalg::solve(&m, ss.b())?;
    let k = s0 * (ss.c() * &x)[(0, 0)];
    let pair = linalg::eigenvalues(ss.a())?
        .into_iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| a.norm().total_cmp(&b.norm()))
        .ok_or_else(|| PlantError::TrimFailed {
            target: trim.target,
            residual: 0.0,
            reason: "the linearization has no oscillatory mode to keep".into(),
        })?;
    let wn2 = pair.norm() * pair.norm();
    let g = cefas_lti::Tf::new(&[k * wn2], &[1.0, -2.0 * pair.re, wn2, 0.0])?;
    Ok((
        g,
        format!(
            "line linearized about {} (output units), reduced to {k:.1} per (V s) x mode {:.2}±{:.2}j rad/s",
            trim.target, pair.re, pair.im
        ),
    ))
}
