//! Parameters: table defaults, TOML parsing, validation errors naming field and value.

use cefas_plant::{PlantError, PlantParams};

#[test]
fn defaults_are_tables_3_1_and_3_2() {
    let p = PlantParams::default();
    assert_eq!(p.rolling.entry_thickness_m, 0.05);
    assert_eq!(p.rolling.roll_radius_m, 0.1778);
    assert_eq!(p.rolling.friction, 0.3);
    assert_eq!(p.rolling.strength_coefficient_pa, 500e6);
    assert_eq!(p.rolling.hardening_exponent, 0.25);
    assert!((p.rolling.width() - 0.1535).abs() < 1e-15);
    assert_eq!(p.actuator.inductance_h, 6.4e-3);
    assert_eq!(p.actuator.load_mass_kg, 2000.0);
    assert_eq!(p.actuator.motor_stiffness_n_per_m, 1e7);
    assert_eq!(p.actuator.voltage_limit_v, 10.0);
    assert_eq!(p.actuator.stroke_m, 0.1524);
    p.validate().unwrap();
}

#[test]
fn toml_round_trip_and_partial_files() {
    let p = PlantParams::default();
    let q = PlantParams::from_toml_str(&p.to_toml_string()).unwrap();
    assert_eq!(p, q);
    let q =
        PlantParams::from_toml_str("[rolling]\nentry_thickness_m = 0.5\n[line]\noutput = \"peak_pressure\"\n").unwrap();
    assert_eq!(q.rolling.entry_thickness_m, 0.5);
    assert_eq!(q.rolling.friction, 0.3);
    assert_eq!(q.line.output, cefas_plant::LineOutput::PeakPressure);
}

fn err(s: &str) -> String {
    PlantParams::from_toml_str(s).unwrap_err().to_string()
}

#[test]
fn bad_values_name_field_and_value() {
    let e = err("[rolling]\nentry_thickness_m = -0.05\n");
    assert!(e.contains("rolling.entry_thickness_m") && e.contains("-0.05"), "{e}");
    let e = err("[rolling]\nentry_thickness_m = 0.0\n");
    assert!(e.contains("rolling.entry_thickness_m") && e.contains('0'), "{e}");
    let e = err("[rolling]\nfriction = 0.0\n");
    assert!(e.contains("rolling.friction"), "{e}");
    let e = err("[rolling]\nfriction = -0.3\n");
    assert!(e.contains("rolling.friction") && e.contains("-0.3"), "{e}");
    let e = err("[rolling]\nfriction = nan\n");
    assert!(e.contains("rolling.friction") && e.contains("NaN"), "{e}");
    let e = err("[actuator]\nload_mass_kg = inf\n");
    assert!(e.contains("actuator.load_mass_kg") && e.contains("inf"), "{e}");
    let e = err("[line]\ninitial_position_m = 0.3\n");
    assert!(e.contains("line.initial_position_m") && e.contains("0.3"), "{e}");
    let p = PlantParams::default();
    let e = p.rolling.validate_reduction("reduction", 0.05).unwrap_err();
    assert!(
        matches!(e, PlantError::InvalidParam { ref field, .. } if field == "reduction"),
        "{e}"
    );
    assert!(p.rolling.validate_reduction("reduction", 0.06).is_err());
    assert!(p.rolling.validate_reduction("reduction", 0.049).is_ok());
}

#[test]
fn unknown_keys_and_wrong_types_are_rejected() {
    let e = err("[rolling]\nfriction_coefficient = 0.3\n");
    assert!(e.contains("friction_coefficient"), "{e}");
    let e = err("[rollin]\nfriction = 0.3\n");
    assert!(e.contains("rollin"), "{e}");
    let e = err("[line]\noutput = \"pressure\"\n");
    assert!(e.contains("pressure"), "{e}");
    let e = err("[actuator]\nstroke_m = \"6 in\"\n");
    assert!(e.contains("stroke_m"), "{e}");
}
