//! The report's one table type (`report::document::Table`): the order-sweep table of `cefas identify sweep`
//! rendered as Markdown and CSV by the same renderer as every report table.

use cefas_sysid::sweep::SweepRow;
use cefas_thesis::report::document::Table;

fn row(name: &str, p: usize, z: usize, fit: f64) -> SweepRow {
    SweepRow {
        name: name.into(),
        n_poles: p,
        n_zeros: z,
        delay: 0,
        fit_estimation: fit + 1.0,
        fit_validation: fit,
        fit_cross: vec![fit - 5.0],
        mse: 1.5e-3,
        fpe: 1.6e-3,
        aic: -12.25,
        stable: true,
        num: vec![1.0],
        den: vec![1.0, 1.0],
    }
}

#[test]
fn sweep_table_renders_ranked_rows() {
    let t = Table::from_sweep(&[row("tf21", 2, 1, 97.5), row("tf10", 1, 0, 90.0)], &["all"]);
    assert_eq!(t.header.len(), 12);
    assert_eq!(t.header[7], "fit all (%)");
    let md = t.to_markdown();
    let lines: Vec<&str> = md.lines().collect();
    assert_eq!(lines.len(), 4, "{md}");
    assert!(lines[0].starts_with("| rank | model | poles | zeros | delay |"), "{md}");
    assert!(
        lines[2].starts_with("| 1 | tf21 | 2 | 1 | 0 | 98.5 | 97.5 | 92.5 |"),
        "{md}"
    );
    assert!(
        lines[3].contains("| 2 | tf10 |") && lines[3].ends_with("| yes |"),
        "{md}"
    );
    let csv = t.to_csv(None).unwrap();
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(&first[..5], ["1", "tf21", "2", "1", "0"], "{csv}");
    let nums: Vec<f64> = first[5..11].iter().map(|v| v.parse().unwrap()).collect();
    assert_eq!(nums, [98.5, 97.5, 92.5, 1.5e-3, 1.6e-3, -12.25], "{csv}");
}
