//! Figures of one model: step and impulse responses, Bode, Nyquist, root locus and pole-zero map, computed by
//! `cefas_lti::response` and drawn by [`super::figure`]. `cefas plot` and the report's sections use these.

use anyhow::Result;
use cefas_lti::response::{
    self as resp,
    time::{time_vector, ResponseKind},
};
use cefas_lti::{Model, Tf};

use super::figure as plot;

/// Which figure of a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelFigureKind {
    /// Step response.
    Step,
    /// Impulse response.
    Impulse,
    /// Bode diagram.
    Bode,
    /// Nyquist diagram.
    Nyquist,
    /// Root locus.
    Rlocus,
    /// Pole-zero map.
    Pzmap,
}

/// The SISO transfer function of a model (channel `output` <- `input` of a MIMO state-space model).
pub fn siso_tf(model: &Model, input: usize, output: usize) -> Result<Tf> {
    match model {
        Model::Ss(s) if !s.is_siso() => {
            if input >= s.n_inputs() || output >= s.n_outputs() {
                anyhow::bail!(
                    "channel ({output}, {input}) out of range: the model has {} outputs and {} inputs",
                    s.n_outputs(),
                    s.n_inputs()
                );
            }
            let ch = s.channel(output, input)?;
            Ok(cefas_lti::convert::ss2tf(&ch)?)
        }
        m => Ok(m.to_tf()?),
    }
}

/// Builds the figure of one kind for a SISO model.
pub fn figure_for(
    kind: ModelFigureKind,
    tf: &Tf,
    name: &str,
    title: Option<&str>,
    t_final: Option<f64>,
    points: Option<usize>,
    w_min: Option<f64>,
    w_max: Option<f64>,
) -> Result<plot::Figure> {
    let ttl = |what: &str| title.map(str::to_string).unwrap_or_else(|| format!("{what} of {name}"));
    Ok(match kind {
        ModelFigureKind::Step | ModelFigureKind::Impulse => {
            let impulse = kind == ModelFigureKind::Impulse;
            let (t, y) = time_data(tf, impulse, t_final, points.unwrap_or(1000))?;
            plot::time_figure(
                &ttl(if impulse { "Impulse response" } else { "Step response" }),
                "output",
                vec![plot::Series::new(name, t, y)],
            )
        }
        ModelFigureKind::Bode => {
            let w = freq_grid(tf, w_min, w_max, points)?;
            let b = bode_data(tf, &w)?;
            plot::bode_figure(
                &ttl("Bode diagram"),
                &[plot::BodeCurve {
                    label: name.into(),
                    w,
                    mag_db: b.0,
                    phase_deg: b.1,
                }],
            )
        }
        ModelFigureKind::Nyquist => {
            let w = freq_grid_for(tf, true, w_min, w_max, points)?;
            let (re, im) = nyquist_data(tf, &w)?;
            plot::nyquist_figure(
                &ttl("Nyquist diagram"),
                &[plot::NyquistCurve {
                    label: name.into(),
                    re,
                    im,
                }],
            )
        }
        ModelFigureKind::Rlocus => {
            let rl = rlocus_data(tf)?;
            plot::rlocus_figure(&ttl("Root locus"), &rl.branches, &rl.poles, &rl.zeros, Some(rl.view))
        }
        ModelFigureKind::Pzmap => {
            let pz = resp::rlocus::pzmap_tf(tf)?;
            let (p, z) = (pz.poles, pz.zeros);
            plot::pzmap_figure(
                &ttl("Pole-zero map"),
                &[plot::PzSet {
                    label: name.into(),
                    poles: plot::points(&p),
                    zeros: plot::points(&z),
                }],
                tf.domain().is_discrete(),
            )
        }
    })
}

/// The time grid of a response: `n` points up to `t_final` when given (the sample grid for a discrete model),
/// else the library's automatic horizon (`cefas_lti::response::time::time_vector`), with at least `n` points.
pub fn time_grid(tf: &Tf, impulse: bool, t_final: Option<f64>, n: usize) -> Result<Vec<f64>> {
    let ss = cefas_lti::convert::tf2ss(tf)?;
    let kind = if impulse {
        ResponseKind::Impulse
    } else {
        ResponseKind::Step
    };
    let n = n.max(2);
    let dt = match (t_final, tf.ts()) {
        (_, Some(ts)) => Some(ts),
        (Some(t), None) => Some(t / (n - 1) as f64),
        (None, None) => None,
    };
    let t = time_vector(&ss, t_final, dt, kind)?;
    if tf.ts().is_none() && t_final.is_none() && t.len() < n {
        // the automatic horizon, sampled finely enough for a smooth curve
        let tf_auto = t.last().copied().unwrap_or(1.0);
        return Ok(time_vector(&ss, Some(tf_auto), Some(tf_auto / (n - 1) as f64), kind)?);
    }
    Ok(t)
}

/// The step (or impulse) response of a SISO model on [`time_grid`], from `cefas_lti::response::time`.
pub fn time_data(tf: &Tf, impulse: bool, t_final: Option<f64>, n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let t = time_grid(tf, impulse, t_final, n)?;
    let r = if impulse {
        resp::time::impulse_tf(tf, &t)?
    } else {
        resp::time::step_tf(tf, &t)?
    };
    let y = r.y.into_iter().next().unwrap_or_default();
    Ok((r.t, y))
}

/// Frequencies for Bode and Nyquist: the library's adaptive grid
/// ([`cefas_lti::response::freq::auto_frequency_grid_tf`]: dense around lightly damped poles and zeros and
/// refined where the response moves fast or crosses `|L| = 1` or the real axis; for a Nyquist plot extended
/// until the curve reaches the origin) when no bound is given, else `n` (default 1000) logarithmically spaced
/// points between the bounds (a missing bound from the default grid).
pub fn freq_grid(tf: &Tf, w_min: Option<f64>, w_max: Option<f64>, n: Option<usize>) -> Result<Vec<f64>> {
    freq_grid_for(tf, false, w_min, w_max, n)
}

/// [`freq_grid`] for a Nyquist plot (`nyquist`: the adaptive grid runs out to where `|L|` reaches the origin).
pub fn freq_grid_for(
    tf: &Tf,
    nyquist: bool,
    w_min: Option<f64>,
    w_max: Option<f64>,
    n: Option<usize>,
) -> Result<Vec<f64>> {
    if w_min.is_none() && w_max.is_none() && n.is_none() {
        let opts = resp::freq::AutoGridOptions {
            nyquist,
            ..Default::default()
        };
        return Ok(resp::freq::auto_frequency_grid_tf(tf, &opts)?);
    }
    let w0 = resp::freq::default_frequencies_tf(tf)?;
    let n = n.unwrap_or(1000);
    let a = w_min.unwrap_or_else(|| w0.first().copied().unwrap_or(1e-2)).log10();
    let b = w_max.unwrap_or_else(|| w0.last().copied().unwrap_or(1e2)).log10();
    let n = n.max(2);
    Ok((0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64))
        .collect())
}

/// The adaptive Nyquist grid of the report's stability figures (fig. 5.3): [`freq_grid_for`]'s grid with at
/// most `max_points` points (the scenario's `stability.nyquist_points`).
pub fn nyquist_grid(tf: &Tf, max_points: usize) -> Result<Vec<f64>> {
    let opts = resp::freq::AutoGridOptions {
        nyquist: true,
        max_points,
        ..Default::default()
    };
    Ok(resp::freq::auto_frequency_grid_tf(tf, &opts)?)
}

/// Magnitude (dB) and unwrapped phase (deg) at the frequencies `w` (rad/s), from `cefas_lti::response::bode_tf`.
pub fn bode_data(tf: &Tf, w: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let b = resp::bode_tf(tf, w)?;
    Ok((b.mag.iter().map(|m| 20.0 * m.log10()).collect(), b.phase_deg))
}

/// Real and imaginary parts of `G(jw)` at the frequencies `w`, from `cefas_lti::response::freq::nyquist_tf`.
pub fn nyquist_data(tf: &Tf, w: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = resp::freq::nyquist_tf(tf, w)?;
    Ok((n.re, n.im))
}

/// Root-locus data for plotting: branches, open-loop poles and zeros, and a view box around them.
pub struct RlocusData {
    /// `branches[j]`: the j-th closed-loop pole over increasing gain (non-finite where it has gone to infinity).
    pub branches: Vec<Vec<(f64, f64)>>,
    /// Open-loop poles.
    pub poles: Vec<(f64, f64)>,
    /// Open-loop zeros.
    pub zeros: Vec<(f64, f64)>,
    /// View box ((x0, x1), (y0, y1)) holding every pole and zero ([`cefas_lti::response::rlocus::rlocus_window`]).
    pub view: ((f64, f64), (f64, f64)),
}

/// The root locus of `1 + k G(s) = 0`, `k >= 0`, from `cefas_lti::response::rlocus::rlocus`.
pub fn rlocus_data(tf: &Tf) -> Result<RlocusData> {
    let rl = resp::rlocus::rlocus(tf)?;
    let nb = rl.poles.len();
    let branches: Vec<Vec<(f64, f64)>> = (0..nb)
        .map(|b| rl.roots.iter().filter_map(|r| r.get(b)).map(|z| (z.re, z.im)).collect())
        .collect();
    // The library's window: every finite pole, zero and breakaway point inside, with a margin.
    let win = resp::rlocus::rlocus_window(&rl);
    Ok(RlocusData {
        branches,
        poles: plot::points(&rl.poles),
        zeros: plot::points(&rl.zeros),
        view: ((win.re_min, win.re_max), (win.im_min, win.im_max)),
    })
}
