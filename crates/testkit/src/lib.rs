#![doc = include_str!("../README.md")]

use faer::Mat;
use serde_json::Value;

/// A matrix from a fixture's nested lists (row-major; `[]` or `[[]]` is an empty matrix). Panics on a
/// malformed fixture: fixtures are committed files, and a test should stop at the first bad one.
pub fn fixture_mat(v: &Value) -> Mat<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .expect("fixture matrix: a list of rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("fixture matrix: each row a list")
                .iter()
                .map(|x| x.as_f64().expect("fixture matrix: numbers"))
                .collect()
        })
        .collect();
    let nr = rows.len();
    let nc = rows.first().map_or(0, |r| r.len());
    assert!(rows.iter().all(|r| r.len() == nc), "fixture matrix: ragged rows");
    Mat::from_fn(nr, nc, |i, j| rows[i][j])
}

/// A vector of numbers from a fixture list.
pub fn fixture_vec(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("fixture vector: a list")
        .iter()
        .map(|x| x.as_f64().expect("fixture vector: numbers"))
        .collect()
}

/// `||a - b||_F / ||b||_F` (with `||b||_F` floored at 1e-300).
pub fn rel_fro(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let d = a - b;
    d.norm_l2() / b.norm_l2().max(1e-300)
}
