//! Shared helpers of the cefas-sysid tests.
#![allow(dead_code)]

use std::path::PathBuf;

use serde_json::Value;

pub fn data_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("data")
        .join(name)
}

pub fn fixture(name: &str) -> Value {
    let s = std::fs::read_to_string(data_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    serde_json::from_str(&s).unwrap()
}

pub fn vecf(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The hair-dryer data (u, y), raw.
pub fn hairdryer() -> (Vec<f64>, Vec<f64>) {
    let t = cefas_sysid::data::read_csv_table(&data_path("daisy_hairdryer.csv")).unwrap();
    (t.columns[0].clone(), t.columns[1].clone())
}
