//! `cefas model actuator|actuator-reduced|rolling|line`: the plant models, their transfer functions and
//! structure, every rolling quantity, the line's trim and linearization.

use std::path::PathBuf;

use anyhow::Context;
use cefas_lti::Tf;
use cefas_plant::linearize::{linearize, trim};
use cefas_plant::structure;
use cefas_plant::{Actuator, ActuatorModelKind, Line, RollingModel};
use cefas_thesis::documents::{complex_text as fmt_c, ss_json, structure_json, structure_text, tf_json, trim_json};
use serde_json::{json, Value};

use crate::common::{input_error, jf, load_params, print_json, CommonArgs};

/// Arguments of `cefas model`.
#[derive(Debug, clap::Args)]
pub struct ModelCmdArgs {
    #[command(subcommand)]
    what: ModelWhat,
}

#[derive(Debug, clap::Subcommand)]
enum ModelWhat {
    /// The 7-state actuator of script B.1: transfer functions, poles, zeros, ranks, PBH.
    Actuator(ModelArgs),
    /// The 5-state reduced actuator of script B.1.
    ActuatorReduced(ModelArgs),
    /// Every quantity of one hot-rolling pass (friction hill, forces, torque, power, pressures).
    Rolling(RollingArgs),
    /// The coupled line: trim at a target output and its Jacobian linearization.
    Line(ModelLineArgs),
}

/// Flags shared by the model subcommands.
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Plant parameter file (TOML: [rolling], [actuator], [line]); defaults are thesis tables 3.1 and 3.2.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// A built-in parameter preset: `default` or `thesis-as-run` (script B.1's plant, docs/model.md).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
}

/// Arguments of `cefas model rolling`.
#[derive(Debug, clap::Args)]
pub struct RollingArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Draft h_0 - h_f in metres.
    #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
    reduction: f64,
    /// Points of the printed pressure profile over the contact arc (at most 100000).
    #[arg(long, default_value_t = 11)]
    profile_points: usize,
}

/// Arguments of `cefas model line`.
#[derive(Debug, clap::Args)]
pub struct ModelLineArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Target output of the trim, in output units (MPa of mean pressure by default).
    #[arg(long, default_value_t = 250.0, allow_negative_numbers = true)]
    target: f64,
}

fn actuator(kind: ActuatorModelKind, a: ModelArgs) -> anyhow::Result<()> {
    let p = load_params(&a.common, &a.params, &a.preset)?;
    let act = Actuator::new(kind, &p.actuator).map_err(|e| input_error(e.to_string()))?;
    let sys = act.ss_position()?;
    let s = structure::analyze(&sys)?;
    let names = ["position", "velocity", "force"];
    let tfs: Vec<Tf> = (0..3).map(|i| act.tf(i)).collect::<Result<_, _>>()?;
    if a.common.json {
        let mut outs = serde_json::Map::new();
        for (n, tf) in names.iter().zip(&tfs) {
            outs.insert(n.to_string(), tf_json(tf)?);
        }
        print_json(&json!({
            "model": if kind == ActuatorModelKind::Full { "actuator" } else { "actuator-reduced" },
            "states": act.state_names(),
            "a": cefas_lti::export::json_mat(act.a()),
            "ramp_slope_m_per_s_per_v": jf(act.ramp_slope()),
            "transfer_functions": outs,
            "structure": structure_json(&s, &sys),
        }));
        return Ok(());
    }
    outln!(
        "{} actuator, states [{}]",
        if kind == ActuatorModelKind::Full {
            "7-state"
        } else {
            "5-state reduced"
        },
        act.state_names().join(", ")
    );
    for (n, tf) in names.iter().zip(&tfs) {
        outln!("\nvoltage -> {n}:\n{tf}");
        outln!("poles: {}", fmt_c(&tf.poles()?));
        outln!("zeros: {}", fmt_c(&tf.zeros()?));
    }
    outln!("\nramp slope (DC analysis): {:.6e} m/s per V", act.ramp_slope());
    outln!();
    crate::common::out_str(&structure_text(&s));
    Ok(())
}

fn rolling(a: RollingArgs) -> anyhow::Result<()> {
    let p = load_params(&a.model.common, &a.model.params, &a.model.preset)?;
    let m = RollingModel::new(p.rolling.clone()).map_err(|e| input_error(e.to_string()))?;
    let s = m.solve_reduction(a.reduction).map_err(|e| input_error(e.to_string()))?;
    crate::common::at_most(
        "--profile-points",
        a.profile_points,
        100_000,
        "points of the printed profile",
    )?;
    let profile = s.pressure_profile(a.profile_points.max(2));
    if a.model.common.json {
        let mut v = cefas_lti::export::to_json_value(&s).context("serializing the rolling state")?;
        if let Value::Object(o) = &mut v {
            o.insert("max_draft".into(), jf(m.max_draft()));
            o.insert(
                "pressure_profile".into(),
                Value::Array(profile.iter().map(|(phi, p)| json!([jf(*phi), jf(*p)])).collect()),
            );
            o.insert("units".into(), json!("SI: m, rad, Pa, N, N m, W"));
        }
        print_json(&v);
        return Ok(());
    }
    let rows: [(&str, f64, &str); 21] = [
        ("entry thickness h_0", s.entry_thickness, "m"),
        ("exit thickness h_f", s.exit_thickness, "m"),
        ("reduction", s.reduction, "m"),
        ("strain ln(h_0/h_f)", s.strain, "-"),
        ("average flow stress", s.flow_stress, "Pa"),
        ("plane-strain flow stress", s.plane_strain_flow_stress, "Pa"),
        ("bite angle", s.bite_angle, "rad"),
        ("neutral angle", s.neutral_angle, "rad"),
        ("contact length", s.contact_length, "m"),
        ("width", s.width, "m"),
        ("force (integrated)", s.force_integrated, "N"),
        ("force (eq. 3.6)", s.force_closed_form, "N"),
        ("torque per roll", s.torque, "N m"),
        ("power per roll", s.power_per_roll, "W"),
        ("power (pair)", s.power, "W"),
        ("mean pressure", s.mean_pressure, "Pa"),
        ("mean pressure (eq. 3.6)", s.mean_pressure_closed_form, "Pa"),
        ("peak pressure", s.peak_pressure, "Pa"),
        ("roll radius", s.roll_radius, "m"),
        ("friction", s.friction, "-"),
        ("largest draft", m.max_draft(), "m"),
    ];
    for (n, v, u) in rows {
        outln!("{n:<26} {v:>14.6e} {u}");
    }
    outln!("\npressure over the arc (phi from the exit):");
    for (phi, p) in profile {
        outln!("  phi {phi:>10.6e} rad   p {p:>12.6e} Pa");
    }
    Ok(())
}

fn line(a: ModelLineArgs) -> anyhow::Result<()> {
    let p = load_params(&a.model.common, &a.model.params, &a.model.preset)?;
    let l = Line::new(&p).map_err(|e| input_error(e.to_string()))?;
    let t = trim(&l, a.target).map_err(|e| input_error(e.to_string()))?;
    let lin = linearize(&l, &t)?;
    let tf = cefas_plant::actuator::siso_tf(lin.a(), lin.b(), lin.c())?;
    let s = structure::analyze(&lin)?;
    if a.model.common.json {
        print_json(&json!({
            "model": "line",
            "output": p.line.output.name(),
            "output_gain": jf(p.line.output_gain),
            "coupling": format!("{:?}", p.line.coupling),
            "trim": trim_json(&t),
            "linear_model": ss_json(&lin),
            "transfer_function": tf_json(&tf)?,
            "structure": structure_json(&s, &lin),
        }));
        return Ok(());
    }
    outln!(
        "trim for {} = {} (x {}): position {:.6e} m, gap {:.6e} m, voltage {} V (the actuator holds any position at rest)",
        p.line.output.name(),
        t.target,
        p.line.output_gain,
        t.position,
        t.gap,
        t.voltage
    );
    outln!("output slope dy/dx_L = {:.6e} per m", t.slope);
    outln!("\nlinearized line, voltage deviation -> output deviation:\n{tf}");
    outln!("poles: {}", fmt_c(&tf.poles()?));
    outln!("zeros: {}", fmt_c(&tf.zeros()?));
    outln!();
    crate::common::out_str(&structure_text(&s));
    Ok(())
}

/// Runs `cefas model`.
pub fn run(args: ModelCmdArgs) -> anyhow::Result<()> {
    match args.what {
        ModelWhat::Actuator(a) => actuator(ActuatorModelKind::Full, a),
        ModelWhat::ActuatorReduced(a) => actuator(ActuatorModelKind::Reduced, a),
        ModelWhat::Rolling(a) => rolling(a),
        ModelWhat::Line(a) => line(a),
    }
}
