//! The sections computed from the LTI core and the identified models: the actuator (figs. 4.1, 3.7), the
//! identified models' poles and stability (fig. 4.2), PID and LQG on them (figs. 4.6-4.10, table 5.2), impulse
//! responses (fig. 5.2) and tf051's root locus and Nyquist plot (fig. 5.3).

use anyhow::{Context, Result};
use cefas_lti::C64;

use crate::report::context::Ctx;
use crate::report::document::{fmt_num, Cell, Outcome, Section, Table};
use crate::report::figure::{self as plot, Figure, Panel, Series};
use crate::report::model_figures as pd;
use crate::study::thesis_values::{thesis_models, TABLE_5_2_MODELS, THESIS_GAINS};

fn cplx_str(z: &C64) -> String {
    if z.im.abs() < 1e-300 {
        fmt_num(z.re)
    } else {
        format!(
            "{} {} {}j",
            fmt_num(z.re),
            if z.im < 0.0 { "−" } else { "+" },
            fmt_num(z.im.abs())
        )
    }
}

// -------------------------------------------------------------------------------------------------------------
// Sections
// -------------------------------------------------------------------------------------------------------------

/// Figs. 4.1 and 3.7: the actuator's poles and zeros (script B.1 matrix) and its open-loop step response.
pub fn sec_actuator(ctx: &Ctx) -> Result<Outcome> {
    use cefas_plant::actuator::Actuator;
    let act = Actuator::full(&cefas_plant::params::ActuatorParams::default())?;
    let tf = act.tf(0)?;
    let pz = cefas_lti::response::rlocus::pzmap_tf(&tf)?;
    let mut s = Section::default();
    s.text.push(
        "The 7-state linear actuator of script B.1 (table 3.2 values), voltage to load position. Its transfer \
         function has 7 poles and one zero at −K_s/C_s = −150, with a rigid-body pole at the origin: position \
         integrates velocity, so the open-loop step response ramps (fig. 3.7)."
            .into(),
    );
    let set = plot::PzSet {
        label: "actuator".into(),
        poles: plot::points(&pz.poles),
        zeros: plot::points(&pz.zeros),
    };
    let fig = plot::pzmap_figure(
        "Pole-zero map of the linear actuator (fig. 4.1)",
        std::slice::from_ref(&set),
        false,
    );
    s.figures.push(ctx.figure(
        "fig4_1_pzmap_actuator",
        &fig,
        "Fig. 4.1: poles (x) and zeros (o) of the actuator.",
    )?);
    let mut zoom = plot::pzmap_figure("Actuator poles and zero near the origin", &[set], false);
    zoom.panels[0].x_range = Some((-300.0, 50.0));
    zoom.panels[0].y_range = Some((-200.0, 200.0));
    s.figures.push(ctx.figure(
        "fig4_1_pzmap_actuator_zoom",
        &zoom,
        "Fig. 4.1, zoomed on the slow poles and the zero at −150.",
    )?);
    let v = ctx.cfg.actuator.step_voltage;
    let (t, y) = pd::time_data(&tf.scaled(v), false, Some(ctx.cfg.actuator.t_final), 2001)?;
    let slope = act.ramp_slope() * v;
    let fig = plot::time_figure(
        &format!("Open-loop step response of the actuator, {v} V (fig. 3.7)"),
        "load position x_L (m)",
        vec![
            Series::new("x_L, cefas", t.clone(), y.clone()),
            Series::new(
                "ramp predicted by the DC balance",
                t.clone(),
                t.iter().map(|ti| slope * ti).collect(),
            )
            .dashed()
            .color(plot::GREY),
        ],
    );
    s.figures.push(ctx.figure(
        "fig3_7_actuator_step",
        &fig,
        "Fig. 3.7: the position ramps; no settling time exists.",
    )?);
    let mut tab = Table::new(
        "actuator_poles",
        "Actuator (script B.1): poles and zero",
        &["quantity", "value"],
    );
    for p in &pz.poles {
        tab.row(vec!["pole".into(), cplx_str(p).into()]);
    }
    for z in &pz.zeros {
        tab.row(vec!["zero".into(), cplx_str(z).into()]);
    }
    tab.row(vec!["ramp slope (m/s per V)".into(), Cell::Num(act.ramp_slope())]);
    let n = y.len();
    let sim_slope = (y[n - 1] - y[n - 2]) / (t[n - 1] - t[n - 2]) / v;
    tab.row(vec![
        "simulated slope at t_final (m/s per V)".into(),
        Cell::Num(sim_slope),
    ]);
    s.tables.push(tab);
    s.notes.push(
        "Eq. 5.1 of the thesis (constant term 67.4, numerator 4.09e10 s + 6.13e12) does not follow from table 3.2; \
         cefas uses the script's matrix, whose numerator is about 4.088e8 s + 6.132e10 with a pole at the origin."
            .into(),
    );
    Ok(Outcome::Done(s))
}

/// Table 5.2 and figs. 4.6, 4.7: PID on the identified models with the thesis' gains (parallel form, Tf = 1/N).
pub fn sec_pid(ctx: &Ctx) -> Result<Outcome> {
    use cefas_control::sim::{closed_loop, closed_loop_step_info, tf_step};
    use cefas_control::PidGains;
    let models = thesis_models()?;
    let mut s = Section::default();
    s.text.push(
        "Table 5.2's PID gains on the identified models, in the parallel form C(s) = Kp + Ki/s + Kd s/(s/N + 1) of \
         eq. 2.4, closed under unit negative feedback. Step characteristics use MATLAB's definitions (rise 10-90 %, \
         settling 2 %)."
            .into(),
    );
    // The thesis' printed rise time, settling time, overshoot and stability.
    let rows = TABLE_5_2_MODELS;
    let mut tab = Table::new(
        "table5_2",
        "Table 5.2: PID parameters and performance, thesis beside cefas (thesis gains)",
        &[
            "model",
            "Kp",
            "Ki",
            "Kd",
            "N",
            "rise time (s) thesis",
            "rise time (s) cefas",
            "settling time (s) thesis",
            "settling time (s) cefas",
            "overshoot (%) thesis",
            "overshoot (%) cefas",
            "stability thesis",
            "stability cefas",
            "max Re(closed-loop pole)",
        ],
    );
    for (name, r_t, s_t, o_t, st_t) in rows {
        let m = models.iter().find(|m| m.name == name).context("model")?;
        let &(_, kp, ki, kd, n) = THESIS_GAINS.iter().find(|g| g.0 == name).context("thesis gains")?;
        let g = PidGains::with_n(kp, ki, kd, n)?;
        let cl = closed_loop(&m.tf, &g)?;
        let worst = cl.poles()?.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        let si = closed_loop_step_info(&m.tf, &g, 20001)?;
        let (rise, settle, os) = match &si {
            Some(si) => (si.rise_time, si.settling_time, si.overshoot),
            None => (f64::NAN, f64::NAN, f64::NAN),
        };
        tab.row(vec![
            name.into(),
            Cell::Num(kp),
            Cell::Num(ki),
            Cell::Num(kd),
            Cell::Num(n),
            r_t.into(),
            Cell::Num(rise),
            s_t.into(),
            Cell::Num(settle),
            o_t.into(),
            Cell::Num(os),
            st_t.into(),
            if si.is_some() { "Stable" } else { "Unstable" }.into(),
            Cell::Num(worst),
        ]);
        let t_end = match name {
            "tf71" => 1200.0,
            "tf051" => 400.0,
            _ => 40.0,
        };
        let (t, y) = tf_step(&cl, t_end, 4001)?;
        let (fig_no, cap) = match name {
            "tf71" => (
                "4.7",
                "Fig. 4.7: tf71 with the thesis' PID settles slowly (about 570 s).",
            ),
            "tf051" => (
                "4.6",
                "Fig. 4.6: tf051 with the thesis' PI: the closed loop is unstable and the output diverges.",
            ),
            _ => ("5.2 row 4", "tf21_sys with the thesis' PID."),
        };
        let mut p = Panel::new(
            // "5.2 row 4" is a row of table 5.2, not a figure
            if fig_no.contains("row") {
                format!("Closed-loop step of {name} with the thesis' PID (table {fig_no})")
            } else {
                format!("Closed-loop step of {name} with the thesis' PID (fig. {fig_no})")
            },
            "time (s)",
            "output (relative to the step)",
        );
        p.series.push(Series::new("y, cefas", t.clone(), y));
        p.series.push(
            Series::new("reference", vec![0.0, t_end], vec![1.0, 1.0])
                .dashed()
                .color(plot::GREY),
        );
        if name == "tf051" {
            p.legend = plot::Legend::UpperLeft;
        }
        let stem = format!("fig{}_pid_{name}", fig_no.replace(['.', ' '], "_"));
        s.figures.push(ctx.figure(&stem, &Figure::single(p), cap)?);
    }
    s.tables.push(tab);
    ctx.progress("PID on the nonlinear line (fig. 4.4)");
    match super::control::line_pid(ctx) {
        Ok((figs, tab_line, notes)) => {
            // fig. 4.4 comes first, as in the thesis
            for (i, f) in figs.into_iter().enumerate() {
                s.figures.insert(i, f);
            }
            s.tables.push(tab_line);
            s.notes.extend(notes);
        }
        Err(e) => s
            .notes
            .push(format!("Fig. 4.4 (PID on the nonlinear line) failed: {e:#}")),
    }
    Ok(Outcome::Done(s))
}

/// Figs. 4.9 and 4.10: LQG (script B.2 weights) on tf71 and −tf051, and the tracking LQG with integral action.
pub fn sec_lqg(ctx: &Ctx) -> Result<Outcome> {
    use cefas_control::kalman::EstimatorForm;
    use cefas_control::lqg::{dc_gain, lqg, lqg_tracking, step_response};
    use cefas_lti::linalg;
    let models = thesis_models()?;
    let mut s = Section::default();
    s.text.push(
        "LQG regulators with the weights of script B.2 (Q = I with Q(4,4) = 50 and Q(5,5) = 100 for tf051, R = 50, \
         disturbance covariance I, noise covariance 0.01) on the controllable canonical realization of −tf051 \
         (the script negates the numerator) and of tf71. The thesis sees a steady-state error; cefas' tracking \
         LQG (LQI, integral of the error) removes it."
            .into(),
    );
    let mut tab = Table::new(
        "lqg",
        "LQG closed loops: DC gain of r → y (1 means no steady-state error) and slowest closed-loop pole",
        &[
            "plant",
            "controller",
            "DC gain",
            "steady-state error",
            "max Re(closed-loop pole)",
        ],
    );
    for (name, fig_no) in [("tf71", "4.9"), ("tf051", "4.10")] {
        let m = models.iter().find(|m| m.name == name).context("model")?;
        let tf = if name == "tf051" { m.tf.neg() } else { m.tf.clone() };
        let plant = cefas_lti::convert::tf2ss(&tf)?;
        let n = plant.n_states();
        let mut q = linalg::eye(n);
        if n >= 5 {
            q[(3, 3)] = 50.0;
            q[(4, 4)] = 100.0;
        }
        let r = linalg::diag(&[50.0]);
        let vd = linalg::eye(n);
        let vn = linalg::diag(&[0.01]);
        let d = lqg(&plant, &q, &r, None, &vd, &vn, EstimatorForm::Predictor)?;
        let cl = d.closed_loop()?;
        let mut qa = cefas_lti::Mat::zeros(n + 1, n + 1);
        for i in 0..n {
            qa[(i, i)] = q[(i, i)];
        }
        qa[(n, n)] = 1.0;
        let tr = lqg_tracking(&plant, &qa, &r, None, &vd, &vn)?;
        let cl_t = tr.closed_loop()?;
        let label = if name == "tf051" { "−tf051" } else { "tf71" };
        let mut series = Vec::new();
        let mut t_end: f64 = 0.0;
        for (cname, sys) in [("LQG (thesis, B.2)", &cl), ("tracking LQG (cefas, LQI)", &cl_t)] {
            let worst = sys.poles()?.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
            t_end = t_end.max((8.0 / worst.abs()).min(3000.0));
            let dc = dc_gain(sys)?[(0, 0)];
            tab.row(vec![
                label.into(),
                cname.into(),
                Cell::Num(dc),
                Cell::Num(1.0 - dc),
                Cell::Num(worst),
            ]);
        }
        for (cname, sys) in [("LQG (thesis, B.2)", &cl), ("tracking LQG (cefas, LQI)", &cl_t)] {
            let dt = t_end / 3000.0;
            let (t, y) = step_response(sys, t_end, dt)?;
            series.push(Series::new(cname, t, y.iter().map(|v| v[0]).collect()));
        }
        series.push(
            Series::new("reference", vec![0.0, t_end], vec![1.0, 1.0])
                .dashed()
                .color(plot::GREY),
        );
        let mut p = Panel::new(
            format!("Closed-loop step of {label} with LQG (fig. {fig_no})"),
            "time (s)",
            "output (relative to the step)",
        );
        p.series = series;
        p.legend = plot::Legend::LowerRight;
        // the steady-state error is a few per cent of the step: a second panel on the second half of the run
        let zoom = p.zoomed(
            format!("The same, second half: the steady-state error (fig. {fig_no})"),
            0.5 * t_end,
            t_end,
        );
        let cap = format!(
            "Fig. {fig_no}: LQG on {label}; the thesis' design leaves a steady-state error, the tracking LQG does not \
             (bottom: the second half of the run at a scale where the error shows)."
        );
        s.figures.push(ctx.figure(
            &format!("fig{}_lqg_{name}", fig_no.replace('.', "_")),
            &Figure::stacked("", vec![p, zoom]),
            &cap,
        )?);
    }
    s.tables.push(tab);
    Ok(Outcome::Done(s))
}

/// Fig. 4.2 and the identified models' poles/zeros: tables 3.4 and 5.1 as printed, with what the printed
/// coefficients really give.
pub fn sec_models(ctx: &Ctx) -> Result<Outcome> {
    let models = thesis_models()?;
    let mut s = Section::default();
    s.text.push(
        "The thesis draws the pole-zero maps of its identified models (fig. 4.2) and calls all of them stable. \
         cefas computes the poles and zeros of the coefficients exactly as printed in tables 3.4 and 5.1."
            .into(),
    );
    let sets: Vec<plot::PzSet> = models
        .iter()
        .filter(|m| m.name == "tf051" || m.name == "tf71")
        .map(|m| -> Result<plot::PzSet> {
            Ok(plot::PzSet {
                label: m.name.into(),
                poles: plot::points(&m.tf.poles()?),
                zeros: plot::points(&m.tf.zeros()?),
            })
        })
        .collect::<Result<_>>()?;
    let fig = plot::pzmap_figure(
        "Pole-zero map of the identified models tf051 and tf71 (fig. 4.2)",
        &sets,
        false,
    );
    s.figures.push(ctx.figure(
        "fig4_2_pzmap_identified",
        &fig,
        "Fig. 4.2: poles (x) and zeros (o) of tf051 and tf71.",
    )?);
    // zoom on the slow poles near the imaginary axis
    let mut zoom = plot::pzmap_figure(
        "Near the imaginary axis: the slow poles of tf051 and tf71",
        &sets,
        false,
    );
    zoom.panels[0].x_range = Some((-0.2, 0.1));
    zoom.panels[0].y_range = Some((-0.2, 0.2));
    s.figures.push(ctx.figure(
        "fig4_2_pzmap_identified_zoom",
        &zoom,
        "Fig. 4.2, zoomed: tf051's lightly damped pair sits just right of the imaginary axis.",
    )?);

    let mut t = Table::new(
        "models_poles",
        "Poles and zeros of the identified models as printed (tables 3.4 and 5.1)",
        &[
            "model",
            "table",
            "poles",
            "zeros",
            "max Re(pole)",
            "stable (thesis)",
            "stable (cefas)",
            "minimum phase",
        ],
    );
    for m in &models {
        let p = m.tf.poles()?;
        let z = m.tf.zeros()?;
        let max_re = p.iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max);
        let mp = z.iter().all(|c| c.re < 0.0);
        t.row(vec![
            m.name.into(),
            m.table.into(),
            p.iter().map(cplx_str).collect::<Vec<_>>().join("; ").into(),
            z.iter().map(cplx_str).collect::<Vec<_>>().join("; ").into(),
            Cell::Num(max_re),
            "yes".into(),
            if max_re < 0.0 { "yes" } else { "no" }.into(),
            if mp { "yes" } else { "no (RHP zero)" }.into(),
        ]);
        if max_re >= 0.0 {
            s.notes.push(format!(
                "{}: as printed it has a pole with real part {} > 0, so it is unstable, against the thesis' \
                 \"all stable\" (the coefficients are rounded to two digits).",
                m.name,
                fmt_num(max_re)
            ));
        }
    }
    s.tables.push(t);
    Ok(Outcome::Done(s))
}

/// Fig. 5.2: impulse responses of the identified models.
pub fn sec_impulse(ctx: &Ctx) -> Result<Outcome> {
    let models = thesis_models()?;
    let mut s = Section::default();
    s.text.push(
        "Impulse responses of tf71 and tf051 (fig. 5.2). The thesis attributes tf71's slow oscillation to five \
         poles close to the imaginary axis."
            .into(),
    );
    let mut t = Table::new(
        "impulse_peaks",
        "Impulse responses: peak magnitude and value at the final time",
        &["model", "t_final (s)", "max |g(t)|", "time of max (s)", "g(t_final)"],
    );
    let mut panels = Vec::new();
    for name in ["tf71", "tf051"] {
        let m = models.iter().find(|m| m.name == name).context("missing model")?;
        let (tt, y) = pd::time_data(
            &m.tf,
            true,
            Some(ctx.cfg.models.impulse_t_final),
            ctx.cfg.models.impulse_points,
        )?;
        let (imax, ymax) = y.iter().enumerate().fold(
            (0, 0.0f64),
            |(bi, bv), (i, v)| if v.abs() > bv { (i, v.abs()) } else { (bi, bv) },
        );
        t.row(vec![
            name.into(),
            Cell::Num(ctx.cfg.models.impulse_t_final),
            Cell::Num(ymax),
            Cell::Num(tt[imax]),
            Cell::Num(*y.last().unwrap_or(&f64::NAN)),
        ]);
        let mut p = Panel::new(format!("Impulse response of {name}"), "time (s)", "output (Pa per V·s)");
        p.series.push(Series::new(name, tt, y));
        p.legend = plot::Legend::None;
        panels.push(p);
    }
    let fig = Figure::stacked("Impulse responses of the identified models (fig. 5.2)", panels);
    s.figures.push(ctx.figure(
        "fig5_2_impulse",
        &fig,
        "Fig. 5.2: impulse responses of tf71 (top) and tf051 (bottom).",
    )?);
    s.tables.push(t);
    s.notes.push(
        "tf051 as printed is unstable (a pole pair at about +6.5e-6 ± 0.0754j), so its impulse response grows \
         slowly instead of decaying; over the thesis' horizon the growth is barely visible."
            .into(),
    );
    Ok(Outcome::Done(s))
}

/// Fig. 5.3: root locus and Nyquist of tf051.
pub fn sec_tf051(ctx: &Ctx) -> Result<Outcome> {
    let models = thesis_models()?;
    let m = models.iter().find(|m| m.name == "tf051").context("missing tf051")?;
    let mut s = Section::default();
    s.text.push(
        "The thesis studies tf051's closed-loop stability by its root locus and Nyquist diagram (fig. 5.3). \
         Under negative feedback with a positive gain its DC gain is negative (−1187/7.5e-6 ≈ −1.6e8), so the \
         thesis' PI gains are negative; both figures are drawn for the plant as printed and for −tf051, \
         the sign the LQG script uses."
            .into(),
    );
    let neg = m.tf.neg();
    let mut tab = Table::new(
        "tf051_stability",
        "tf051 under unit negative feedback: open-loop RHP poles, margins and closed-loop stability (cefas_lti margins)",
        &["loop", "open-loop poles in RHP", "gain margin", "phase margin (deg)", "stability margin min |1 + L|", "at ω (rad/s)", "closed-loop stable"],
    );
    for (label, tf, stem) in [("tf051", &m.tf, "fig5_3_tf051"), ("−tf051", &neg, "fig5_3_neg_tf051")] {
        // The library's window (cefas_lti::response::rlocus::rlocus_window): every pole and zero inside.
        let rl = pd::rlocus_data(tf)?;
        let fig = plot::rlocus_figure(
            &format!("Root locus of {label} (fig. 5.3)"),
            &rl.branches,
            &rl.poles,
            &rl.zeros,
            Some(rl.view),
        );
        s.figures.push(ctx.figure(
            &format!("{stem}_rlocus"),
            &fig,
            &format!("Root locus of {label}: branches for gains k ≥ 0."),
        )?);
        // Adaptive: dense at the resonance (|L| peaks near 1.3e11 for tf051) and out to the origin.
        let w = pd::nyquist_grid(tf, ctx.cfg.stability.nyquist_points)?;
        let (re, im) = pd::nyquist_data(tf, &w)?;
        let fig = plot::nyquist_figure(
            &format!("Nyquist diagram of {label} (fig. 5.3)"),
            &[plot::NyquistCurve {
                label: label.into(),
                re,
                im,
            }],
        );
        s.figures.push(ctx.figure(
            &format!("{stem}_nyquist"),
            &fig,
            &format!("Nyquist diagram of {label} with the critical point −1."),
        )?);
        let m = cefas_lti::response::margins::margins_tf(tf)?;
        let all = cefas_lti::response::margins::all_margins_tf(tf)?;
        // the global minimum of |1 + L| (end points and narrow dips included), not the smallest local minimum
        let (sm, sm_w) = cefas_lti::response::margins::global_stability_margin_tf(tf)?;
        let rhp = tf.poles()?.iter().filter(|p| p.re > 0.0).count();
        tab.row(vec![
            label.into(),
            Cell::Num(rhp as f64),
            Cell::Num(m.gain_margin),
            Cell::Num(m.phase_margin),
            Cell::Num(sm),
            Cell::Num(sm_w),
            if all.closed_loop_stable { "yes" } else { "no" }.into(),
        ]);
    }
    s.tables.push(tab);
    s.notes.push(
        "The thesis says the Nyquist curve \"crosses the (0,0) critical point\"; the critical point of the \
         Nyquist criterion is −1, marked on the diagrams."
            .into(),
    );
    Ok(Outcome::Done(s))
}
