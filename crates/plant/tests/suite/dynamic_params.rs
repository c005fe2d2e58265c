//! Parameters of the dynamic line: defaults, TOML round trip, bad values refused with the field named.

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::{DynamicLine, PlantError};

fn field_of(e: &PlantError) -> String {
    match e {
        PlantError::InvalidParam { field, .. } => field.clone(),
        other => panic!("expected InvalidParam, got {other}"),
    }
}

#[test]
fn defaults_validate_and_round_trip() {
    let p = DynamicLineParams::default();
    p.validate().unwrap();
    let s = p.to_toml_string();
    let q = DynamicLineParams::from_toml_str(&s).unwrap();
    assert_eq!(p, q);
    DynamicLineParams::thesis().validate().unwrap();
}

#[test]
fn bad_configurations_are_refused_with_the_field_named() {
    let cases: &[(&str, &str)] = &[
        (
            "[rolls]\ncontact_conductance_w_per_m2_k = -10.0\n",
            "rolls.contact_conductance_w_per_m2_k",
        ),
        ("[electrical]\nheated_length_m = 0.0\n", "electrical.heated_length_m"),
        ("[strip]\nentry_density = 1.2\n", "strip.entry_density"),
        ("[strip]\nentry_density = 0.0\n", "strip.entry_density"),
        ("[nominal]\nroll_speed_rpm = 0.0\n", "nominal.roll_speed_rpm"),
        (
            "[mechanics]\nstand_stiffness_n_per_m = -1e9\n",
            "mechanics.stand_stiffness_n_per_m",
        ),
        (
            "[mechanics]\ntransmission_ratio = 0.0\n",
            "mechanics.transmission_ratio",
        ),
        ("[thermal]\nemissivity = 1.5\n", "thermal.emissivity"),
        ("[strip]\nentry_temperature_k = 2000.0\n", "strip.entry_temperature_k"),
        ("[nominal]\ndraft_m = 0.05\n", "nominal.draft_m"),
        ("[numerics]\nthermal_step_s = 1e-3\n", "numerics.thermal_step_s"),
        (
            "[actuator]\nscrew_stiffness_n_per_m = 0.0\n",
            "actuator.screw_stiffness_n_per_m",
        ),
        ("[electrical]\npercolation_threshold = 0.7\n", "strip.entry_density"),
    ];
    for (toml, field) in cases {
        let e = DynamicLineParams::from_toml_str(toml).unwrap_err();
        println!("{toml:?} -> {e}");
        assert_eq!(field_of(&e), *field, "{toml}");
    }
    // Unknown keys and wrong types are parse errors naming the key.
    let e = DynamicLineParams::from_toml_str("[thermal]\nradiaton = false\n").unwrap_err();
    assert!(matches!(e, PlantError::Parse(ref m) if m.contains("radiaton")), "{e}");
    let e = DynamicLineParams::from_toml_str("[thermal]\nradiation = 3\n").unwrap_err();
    assert!(matches!(e, PlantError::Parse(_)), "{e}");
    // Construction validates too.
    let mut p = DynamicLineParams::default();
    p.strip.width_m = f64::NAN;
    assert_eq!(field_of(&DynamicLine::new(p).unwrap_err()), "strip.width_m");
}

#[test]
fn losses_off_section_parses() {
    let p = DynamicLineParams::from_toml_str(
        "[thermal]\nradiation = false\nconvection = false\nroll_contact = false\nconstant_properties = true\n",
    )
    .unwrap();
    assert!(!p.thermal.radiation && !p.thermal.convection && !p.thermal.roll_contact);
    assert!(p.thermal.constant_properties);
}
