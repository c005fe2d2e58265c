//! The thesis' printed numbers, in one place: table 5.2's gains and performance rows, tables 3.4 and 5.1,
//! the identified models (from `cefas_plant::catalog`, the one copy of their coefficients) and script B.5's
//! model list.

use anyhow::Result;
use cefas_lti::Tf;
use cefas_plant::catalog;

/// Table 5.2's gains: (plant, kp, ki, kd, N).
pub const THESIS_GAINS: [(&str, f64, f64, f64, f64); 4] = [
    ("line", 6.6e-6, 3e-5, 1e-8, 2896.0),
    ("tf71", -2.3e-7, -2.2e-9, -1.3e-6, 1.0),
    ("tf051", -8.8e-9, -1.9e-10, 0.0, 0.0),
    ("tf21_sys", 1.6e-7, 3.2e-8, -6.1e-8, 1.0),
];

/// Table 5.2's printed performance of the identified models: (model, rise time, settling time, overshoot,
/// stability), as text exactly as printed.
pub const TABLE_5_2_MODELS: [(&str, &str, &str, &str, &str); 3] = [
    ("tf71", "153", "566", "7.06", "Stable"),
    ("tf051", "NaN", "NaN", "NaN", "Unstable"),
    ("tf21_sys", "1.45", "12.4", "13.5", "Stable"),
];

/// Table 5.2's first row, the PID on the first-principles line: (rise time, settling time, overshoot,
/// stability), as printed.
pub const TABLE_5_2_LINE: (&str, &str, &str, &str) = ("0.03", "0.52", "14.7", "Stable");

/// Thesis' values of table 3.4: (name, fit to estimation %, FPE, MSE).
pub const TABLE_3_4: [(&str, f64, f64, f64); 2] =
    [("tf051", 24.51, 1.44e14, 1.39e14), ("tf71", 42.51, 9.75e10, 9.37e10)];

/// Thesis' values of table 5.1: (name, poles, zeros, fit periodic %, fit non-periodic %).
pub const TABLE_5_1: [(&str, usize, usize, f64, f64); 2] =
    [("tf21_sys", 2, 1, 61.75, 39.93), ("tf71_LA", 7, 1, 11.51, 19.76)];

/// The (zone, poles, zeros) list of script B.5.
pub const B5_MODELS: [(&str, usize, usize); 10] = [
    ("data", 7, 1),
    ("data", 4, 3),
    ("data", 7, 3),
    ("data", 1, 1),
    ("data", 5, 1),
    ("data", 4, 1),
    ("data00", 4, 3),
    ("data00", 5, 1),
    ("data00", 1, 1),
    ("data00", 7, 1),
];

/// A thesis model with the thesis' printed numbers.
pub struct ThesisModel {
    /// Name as in the thesis.
    pub name: &'static str,
    /// The transfer function with the printed coefficients (Pa per V).
    pub tf: Tf,
    /// Thesis table it comes from.
    pub table: &'static str,
}

/// The identified models of tables 3.4 and 5.1, coefficients as printed (`cefas_plant::catalog`), in the
/// report's order.
pub fn thesis_models() -> Result<Vec<ThesisModel>> {
    [
        ("tf051", "3.4"),
        ("tf71", "3.4"),
        ("tf21_sys", "5.1"),
        ("tf71_LA", "5.1"),
    ]
    .iter()
    .map(|&(name, table)| {
        let m = catalog::get(name)?;
        Ok(ThesisModel {
            name: m.name,
            tf: m.tf_pa()?,
            table,
        })
    })
    .collect()
}
