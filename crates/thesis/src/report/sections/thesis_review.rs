//! The rolling model as the report uses it (tables 3.1 and 3.2, pressure over draft, pressure over the contact
//! arc as in fig. 3.6) and "what this reproduction shows about the thesis": table 3.3's experiments with their
//! status, and the thesis' claims that cefas' computations contradict, each with its figures computed here.

use anyhow::Result;
use cefas_lti::Tf;
use cefas_plant::actuator::Actuator;
use cefas_plant::params::{FlowLaw, PlantParams, RollingParams};
use cefas_plant::rolling::RollingModel;

use crate::report::context::Ctx;
use crate::report::document::{Cell, Outcome, Section, Table};
use crate::report::figure::{self as plot, Figure, Panel, Series};

fn flow_law_name(f: FlowLaw) -> &'static str {
    match f {
        FlowLaw::PowerLaw => "k ε^n/(n+1) (textbook)",
        FlowLaw::ThesisLinear => "k ε/(n+1) (eq. 3.4 as written, script B.1)",
    }
}

/// The pressure over the draft `0..max` of a rolling model: `(draft mm, mean MPa, peak MPa, exit-branch MPa)`.
fn pressure_over_draft(p: &RollingParams, max_draft: f64, n: usize) -> Result<Vec<(f64, f64, f64, f64)>> {
    let m = RollingModel::new(p.clone())?;
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        let d = max_draft * k as f64 / n as f64;
        match m.solve_reduction(d) {
            Ok(s) => out.push((
                d * 1e3,
                s.mean_pressure * 1e-6,
                s.peak_pressure * 1e-6,
                s.exit_branch_bite_pressure * 1e-6,
            )),
            Err(_) => break,
        }
    }
    Ok(out)
}

/// The draft (m) at which the mean roll pressure reaches `target` (Pa), by bisection on `0..hi`.
fn draft_for_mean_pressure(p: &RollingParams, target: f64, hi: f64) -> Result<f64> {
    let m = RollingModel::new(p.clone())?;
    let (mut lo, mut hi) = (0.0, hi);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if m.solve_reduction(mid)?.mean_pressure > target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Tables 3.1 and 3.2 as used (defaults and the preset "thesis as run"), pressure over draft (fig. 3.5) and over
/// the contact arc (fig. 3.6).
pub fn sec_rolling(ctx: &Ctx) -> Result<Outcome> {
    let def = PlantParams::default();
    let run = PlantParams::preset("thesis-as-run")?;
    let mut s = Section::default();
    s.text.push(
        "The static rolling model of section 3.1.1 (slab method, friction hill, eqs. 3.1-3.8) with the parameters \
         of tables 3.1 and 3.2 as cefas uses them by default, beside the preset \"thesis as run\" \
         (crates/plant/presets/thesis-as-run.toml: script B.1's values where they differ from the tables)."
            .into(),
    );
    let mut t31 = Table::new(
        "table3_1_rolling",
        "Table 3.1 as used: rolling parameters, cefas default and preset thesis-as-run",
        &[
            "parameter",
            "default (table 3.1)",
            "thesis as run",
            "source of the difference",
        ],
    );
    let (a, b) = (&def.rolling, &run.rolling);
    let num_rows: [(&str, f64, f64, &str); 8] = [
        (
            "entry thickness h_e (m)",
            a.entry_thickness_m,
            b.entry_thickness_m,
            "script B.1 `he = 0.5`",
        ),
        ("roll radius R (m)", a.roll_radius_m, b.roll_radius_m, ""),
        ("friction μ", a.friction, b.friction, ""),
        ("initial width w_0 (m)", a.width_initial_m, b.width_initial_m, ""),
        ("final width w_f (m)", a.width_final_m, b.width_final_m, ""),
        ("roll speed N (rpm)", a.roll_speed_rpm, b.roll_speed_rpm, ""),
        ("hardening exponent n", a.hardening_exponent, b.hardening_exponent, ""),
        (
            "strength coefficient k (Pa)",
            a.strength_coefficient_pa,
            b.strength_coefficient_pa,
            "",
        ),
    ];
    for (name, x, y, why) in num_rows {
        t31.row(vec![name.into(), Cell::Num(x), Cell::Num(y), why.into()]);
    }
    t31.row(vec![
        "average flow stress".into(),
        flow_law_name(a.flow_law).into(),
        flow_law_name(b.flow_law).into(),
        "eq. 3.4 and script B.1 `Yf = k*(eps/(n+1))`".into(),
    ]);
    t31.row(vec![
        "bite condition α ≤ atan μ".into(),
        if a.bite_condition { "yes" } else { "no" }.into(),
        if b.bite_condition { "yes" } else { "no" }.into(),
        "section 3.1.1 never checks it".into(),
    ]);
    t31.row(vec![
        "fed-back output".into(),
        def.line.output.name().into(),
        run.line.output.name().into(),
        "the PID Tuner's trim (table 5.2 row 1)".into(),
    ]);
    s.tables.push(t31);
    let mut t32 = Table::new(
        "table3_2_actuator",
        "Table 3.2 as used: actuator parameters, cefas default and preset thesis-as-run",
        &["parameter", "default (table 3.2)", "thesis as run"],
    );
    let (a, b) = (&def.actuator, &run.actuator);
    for (name, x, y) in [
        ("inductance L_a (H)", a.inductance_h, b.inductance_h),
        ("resistance R_a (Ω)", a.resistance_ohm, b.resistance_ohm),
        ("inertia J (kg m²)", a.inertia_kg_m2, b.inertia_kg_m2),
        ("back-emf K_e (V s/rad)", a.back_emf_v_s_per_rad, b.back_emf_v_s_per_rad),
        (
            "torque constant K_t (N m/A)",
            a.torque_constant_nm_per_a,
            b.torque_constant_nm_per_a,
        ),
        ("screw lead l (m)", a.screw_lead_m, b.screw_lead_m),
        ("load mass M_L (kg)", a.load_mass_kg, b.load_mass_kg),
        (
            "screw stiffness K_s (N/m)",
            a.screw_stiffness_n_per_m,
            b.screw_stiffness_n_per_m,
        ),
        (
            "screw damping C_s (N s/m)",
            a.screw_damping_n_s_per_m,
            b.screw_damping_n_s_per_m,
        ),
        ("voltage limit (V)", a.voltage_limit_v, b.voltage_limit_v),
        ("stroke (m)", a.stroke_m, b.stroke_m),
    ] {
        t32.row(vec![name.into(), Cell::Num(x), Cell::Num(y)]);
    }
    s.tables.push(t32);

    // Pressure over draft: the default up to its bite limit, the preset up to 25 mm.
    let max_def = RollingModel::new(def.rolling.clone())?.max_draft();
    let d_def = pressure_over_draft(&def.rolling, max_def * (1.0 - 1e-9), 200)?;
    let d_run = pressure_over_draft(&run.rolling, 0.025, 200)?;
    let col = |v: &[(f64, f64, f64, f64)], i: usize| -> Vec<f64> {
        v.iter()
            .map(|r| match i {
                0 => r.0,
                1 => r.1,
                2 => r.2,
                _ => r.3,
            })
            .collect()
    };
    let mut p = Panel::new(
        "Roll pressure over the draft (fig. 3.5)",
        "draft h_0 − h_f (mm)",
        "pressure (MPa)",
    );
    p.series = vec![
        Series::new("mean, default", col(&d_def, 0), col(&d_def, 1)).color(0),
        Series::new("peak, default", col(&d_def, 0), col(&d_def, 2))
            .color(0)
            .dashed(),
        Series::new("mean, thesis as run", col(&d_run, 0), col(&d_run, 1)).color(1),
        Series::new("exit branch at the bite, thesis as run", col(&d_run, 0), col(&d_run, 3)).color(2),
    ];
    p.legend = plot::Legend::UpperLeft;
    s.figures.push(ctx.figure(
        "fig3_5_pressure_over_draft",
        &Figure::single(p),
        &format!(
            "Mean and peak roll pressure over the draft: the default (table 3.1, textbook flow law) ends at its bite \
             limit {:.2} mm; the thesis-as-run preset (h_e = 0.5 m, linear flow law, no bite condition) runs on, \
             with the exit-branch pressure at the bite that its PID loop fed back.",
            max_def * 1e3
        ),
    )?);

    // Pressure over the contact arc at half the default's largest draft (fig. 3.6).
    let st = RollingModel::new(def.rolling.clone())?.solve_reduction(0.5 * max_def)?;
    let prof = st.pressure_profile(401);
    let mut p = Panel::new(
        format!(
            "Pressure over the contact arc, draft {:.2} mm (fig. 3.6)",
            0.5 * max_def * 1e3
        ),
        "contact angle φ from the exit (rad)",
        "roll pressure (MPa)",
    );
    p.series = vec![Series::new(
        "p(φ), lower of the entry and exit branches",
        prof.iter().map(|q| q.0).collect(),
        prof.iter().map(|q| q.1 * 1e-6).collect(),
    )];
    s.figures.push(ctx.figure(
        "fig3_6_pressure_over_contact",
        &Figure::single(p),
        &format!(
            "The friction hill: pressure rises from both ends to the neutral point φ_n = {:.4} rad (peak {:.3} MPa; \
             mean {:.3} MPa, roll force {:.4e} N).",
            st.neutral_angle,
            st.peak_pressure * 1e-6,
            st.mean_pressure * 1e-6,
            st.force_integrated
        ),
    )?);
    Ok(Outcome::Done(s))
}

fn rhp_zeros(tf: &Tf) -> Result<usize> {
    Ok(tf.zeros()?.iter().filter(|z| z.re > 0.0).count())
}

/// Table 3.3 with each experiment's status and the thesis' claims this reproduction contradicts, with figures.
pub fn sec_review(_ctx: &Ctx) -> Result<Outcome> {
    let mut s = Section::default();
    s.text.push(
        "What this reproduction shows about the thesis: which of its planned experiments exist and where, and the \
         statements that cefas' computations contradict, each with the figure computed here and where it comes from."
            .into(),
    );
    let mut t33 = Table::new(
        "table3_3_experiments",
        "Table 3.3: the four planned experiments and their status",
        &["experiment", "what varies", "in the thesis", "in cefas"],
    );
    for (n, what, thesis, cefas) in [
        (
            "1",
            "actuator voltage (PRBS)",
            "run (sections 3.2, 5.1: tf71, tf051, tf21_sys)",
            "static line: sections \"prbs\" to \"models\"; dynamic line: section \"dynamic\"",
        ),
        (
            "2",
            "roll speed 0-4 rpm",
            "planned, not run",
            "dynamic line: section \"dynamic\"",
        ),
        (
            "3",
            "actuator and roll speed",
            "planned, not run",
            "dynamic line: section \"dynamic\"",
        ),
        (
            "4",
            "joule heating",
            "planned, not run",
            "dynamic line: section \"dynamic\"",
        ),
    ] {
        t33.row(vec![n.into(), what.into(), thesis.into(), cefas.into()]);
    }
    s.tables.push(t33);

    let def = PlantParams::default();
    let run = PlantParams::preset("thesis-as-run")?;
    let mut claims = Table::new(
        "thesis_claims",
        "Thesis statements against cefas' computations",
        &["thesis", "where", "cefas finds", "figure"],
    );
    // 1. Observability of the actuator (section 4.1).
    let act = Actuator::full(&def.actuator)?;
    let st = cefas_plant::structure::analyze(&act.ss()?)?;
    let min_margin = st
        .pbh
        .iter()
        .map(|m| m.controllability_margin.min(m.observability_margin))
        .fold(f64::INFINITY, f64::min);
    claims.row(vec![
        "the actuator is unobservable".into(),
        "section 4.1".into(),
        if st.minimal {
            "controllable and observable: every PBH margin is far above 1e-10 (the Kalman-matrix rank test fails on rounding alone)"
        } else {
            "a mode fails the PBH test"
        }
        .into(),
        Cell::Text(format!("smallest PBH margin {min_margin:.3e}")),
    ]);
    // 2. Eq. 5.1 and the load mass.
    let slow = |p: &cefas_plant::params::ActuatorParams| -> Result<f64> {
        let poles = Actuator::full(p)?.ss()?.poles()?;
        Ok(poles
            .iter()
            .filter(|z| z.im > 0.0)
            .map(|z| z.norm())
            .fold(f64::INFINITY, f64::min))
    };
    claims.row(vec![
        "eq. 5.1 is the actuator of table 3.2".into(),
        "eq. 5.1, table 3.2".into(),
        "eq. 5.1 is script B.1's actuator with a 20 kg load (table 3.2 prints 2000 kg); preset thesis-as-run gives its \
         coefficients to the printed digits"
            .into(),
        Cell::Text(format!(
            "slowest oscillatory mode |λ|: {:.1} rad/s at 2000 kg, {:.1} rad/s at 20 kg",
            slow(&def.actuator)?,
            slow(&run.actuator)?
        )),
    ]);
    // 3. The flow law.
    let mut textbook = def.rolling.clone();
    textbook.bite_condition = false;
    let mut linear = textbook.clone();
    linear.flow_law = FlowLaw::ThesisLinear;
    let max_def = RollingModel::new(def.rolling.clone())?.max_draft();
    let d_text = draft_for_mean_pressure(&textbook, 20e6, max_def)?;
    let d_lin = draft_for_mean_pressure(&linear, 20e6, max_def)?;
    claims.row(vec![
        "Y_f = k ε^n = k ε_f/(n+1)".into(),
        "eq. 3.4, script B.1".into(),
        "the two readings differ: script B.1 computes k ε/(n+1), linear in the strain; cefas' default is the textbook \
         k ε^n/(n+1) (model-notes.md), the preset the thesis' own"
            .into(),
        Cell::Text(format!(
            "mean pressure 20 MPa at a draft of {:.3e} mm (k ε^n/(n+1)) and {:.3} mm (k ε/(n+1)), table 3.1",
            d_text * 1e3,
            d_lin * 1e3
        )),
    ]);
    // 4. Force capacity of the actuator.
    let a = &def.actuator;
    let stall_force = a.voltage_limit_v / a.resistance_ohm * a.torque_constant_nm_per_a / a.h();
    let roll_force = RollingModel::new(def.rolling.clone())?
        .solve_reduction(0.5 * max_def)?
        .force_integrated;
    claims.row(vec![
        "the actuator presses the top roll".into(),
        "sections 1, 3.1.2".into(),
        "its stall force at the voltage limit is about three orders of magnitude below the roll force the rolling \
         model computes; the dynamic line's force budget (section \"dynamic\") sizes a transmission that can"
            .into(),
        Cell::Text(format!(
            "stall force {stall_force:.3e} N at {} V against a roll force of {roll_force:.3e} N at half the largest draft",
            a.voltage_limit_v
        )),
    ]);
    // 5. RL figs. 5.4-5.6 and the model it was trained on.
    let mut nmp = Vec::new();
    for name in ["tf21_sys", "tf71", "tf051"] {
        let tf = cefas_plant::catalog::get(name)?.tf_pa()?;
        nmp.push(format!("{name}: {} RHP zero(s)", rhp_zeros(&tf)?));
    }
    claims.row(vec![
        "the agent's response dips first (fig. 5.4)".into(),
        "figs. 5.4-5.6".into(),
        "a non-minimum-phase dip needs a right-half-plane zero: cefas trains on tf21_sys as the thesis' RL script \
         does, which has none, so the dip cannot appear there; the thesis says it trained on the line and the two \
         identified models"
            .into(),
        Cell::Text(nmp.join("; ")),
    ]);
    // 6. The critical point.
    claims.row(vec![
        "the Nyquist curve \"crosses the (0,0) critical point\"".into(),
        "section 5.1, fig. 5.3".into(),
        "the critical point of the Nyquist criterion is −1; the report's diagrams mark it".into(),
        Cell::Empty,
    ]);
    // 7. The FPE.
    claims.row(vec![
        "FPE/MSE ratios 1.036 and 1.041".into(),
        "tables 3.4, 5.1".into(),
        "cefas counts d = n_p + n_z + 1 estimated parameters (Akaike's FPE = V (1 + d/N) / (1 − d/N), as MATLAB's `fpe`); \
         the thesis' ratios imply more (as if the n_p initial states were counted)"
            .into(),
        Cell::Empty,
    ]);
    s.tables.push(claims);
    Ok(Outcome::Done(s))
}
