//! The parameter presets (`PlantParams::preset`), above all "thesis as run": script B.1's plant, checked against
//! the thesis' printed eq. 5.1 and against the closed form of eq. 3.5 (tools/gen_thesis_as_run.py).

use cefas_plant::actuator::Actuator;
use cefas_plant::line::Line;
use cefas_plant::linearize::trim;
use cefas_plant::params::{FlowLaw, LineOutput, PlantParams};
use cefas_plant::rolling::RollingModel;
use cefas_plant::PlantError;
use serde_json::Value;

fn fixture() -> Value {
    serde_json::from_str(include_str!("../data/thesis_as_run.json")).unwrap()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn thesis_as_run_actuator_gives_eq_5_1_to_the_printed_digits() {
    let p = PlantParams::preset("thesis-as-run").unwrap();
    assert_eq!(p.actuator.load_mass_kg, 20.0);
    let g = Actuator::full(&p.actuator).unwrap().tf(0).unwrap();
    let f = fixture();
    let (num, den) = (nums(&f["eq51_num"]), nums(&f["eq51_den"]));
    let lead = g.den()[0];
    let den_c: Vec<f64> = g.den().iter().map(|v| v / lead).collect();
    let num_c: Vec<f64> = g.num().iter().map(|v| v / lead).collect();
    assert_eq!(den_c.len(), 8, "denominator {den_c:?}");
    // Printed with 4-5 significant digits: half a unit in the last printed digit is at most 2.5e-4 relative.
    for k in 0..7 {
        let rel = (den_c[k] - den[k]).abs() / den[k].abs();
        assert!(
            rel < 2.5e-4,
            "den[{k}] = {} vs eq. 5.1 {} (rel {rel:.2e})",
            den_c[k],
            den[k]
        );
    }
    // The "~0" constant term is rounding noise on an exact zero (a free integrator).
    assert!(den_c[7].abs() < 1e-9 * den_c[6], "constant term {}", den_c[7]);
    let num_c: Vec<f64> = num_c.into_iter().skip_while(|v| *v == 0.0).collect();
    assert_eq!(num_c.len(), 2, "numerator {num_c:?}");
    for k in 0..2 {
        let rel = (num_c[k] - num[k]).abs() / num[k].abs();
        assert!(
            rel < 2.5e-4,
            "num[{k}] = {} vs eq. 5.1 {} (rel {rel:.2e})",
            num_c[k],
            num[k]
        );
    }
}

#[test]
fn thesis_as_run_trims_where_the_closed_form_of_eq_3_5_says() {
    let p = PlantParams::preset("thesis-as-run").unwrap();
    assert_eq!(p.rolling.flow_law, FlowLaw::ThesisLinear);
    assert!(!p.rolling.bite_condition);
    assert_eq!(p.rolling.entry_thickness_m, 0.5);
    assert_eq!(p.line.output, LineOutput::ExitBranchBitePressure);
    let f = fixture();
    let line = Line::new(&p).unwrap();
    let target_mpa = f["trim_pressure_pa"].as_f64().unwrap() * 1e-6;
    let tr = trim(&line, target_mpa).unwrap();
    let x = f["trim_position_m"].as_f64().unwrap();
    let slope = f["trim_slope_pa_per_m"].as_f64().unwrap();
    assert!((tr.position - x).abs() < 1e-9 * x + 1e-12, "x_L {} vs {x}", tr.position);
    // trim.slope is in output units (MPa) per m
    assert!(
        ((tr.slope * 1e6) - slope).abs() < 1e-5 * slope,
        "slope {} vs {slope}",
        tr.slope * 1e6
    );
    // beyond the default line's bite limit (15.0 mm): the thesis' model has no bite condition
    let default_max = RollingModel::new(PlantParams::default().rolling).unwrap().max_draft();
    assert!(tr.position > default_max, "{} <= {default_max}", tr.position);
}

#[test]
fn the_bite_condition_and_the_flow_law_are_switches() {
    let mut rp = PlantParams::default().rolling;
    let beyond = 1.2 * RollingModel::new(rp.clone()).unwrap().max_draft();
    assert!(matches!(
        RollingModel::new(rp.clone()).unwrap().solve_reduction(beyond),
        Err(PlantError::BiteRefused { .. })
    ));
    rp.bite_condition = false;
    let s = RollingModel::new(rp.clone()).unwrap().solve_reduction(beyond).unwrap();
    assert!(s.contact && s.force_integrated > 0.0 && s.exit_branch_bite_pressure > s.plane_strain_flow_stress);
    // the two readings of eq. 3.4: k eps^n/(n+1) and k eps/(n+1), both at k = 500 MPa, n = 0.25
    let eps = 0.1f64;
    let power = FlowLaw::PowerLaw.mean_flow_stress(500e6, 0.25, eps);
    let linear = FlowLaw::ThesisLinear.mean_flow_stress(500e6, 0.25, eps);
    assert!((power - 500e6 * eps.powf(0.25) / 1.25).abs() < 1e-6);
    assert!((linear - 500e6 * eps / 1.25).abs() < 1e-6);
}

#[test]
fn presets_by_name_and_unknown_names_refused() {
    assert_eq!(PlantParams::preset("default").unwrap(), PlantParams::default());
    let e = PlantParams::preset("thesis-as-ran").unwrap_err().to_string();
    assert!(e.contains("preset") && e.contains("thesis-as-run"), "{e}");
    // the preset file parses as a parameter file too (the TOML route)
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/presets/thesis-as-run.toml")).unwrap();
    assert_eq!(
        PlantParams::from_toml_str(&text).unwrap(),
        PlantParams::preset("thesis-as-run").unwrap()
    );
}
