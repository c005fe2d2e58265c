//! IdData: CSV/XLSX import with column selection, errors naming row and column, slicing, merging, CSV export.

use crate::common::data_path;
use cefas_sysid::data::{parse_csv_table, read, Column, Layout};
use cefas_sysid::{IdData, SysidError};

fn layout(y: &str, u: &str, ts: Option<f64>, time: Option<&str>) -> Layout {
    Layout {
        outputs: vec![Column::parse(y)],
        inputs: vec![Column::parse(u)],
        time: time.map(Column::parse),
        ts,
        ..Layout::default()
    }
}

#[test]
fn csv_with_header_by_name_and_index() {
    let d = read(
        &data_path("daisy_hairdryer.csv"),
        &layout("y_outlet_air_temp", "0", Some(0.08), None),
    )
    .unwrap();
    assert_eq!(d.len(0), 1000);
    assert_eq!(d.ts(), 0.08);
    assert_eq!(d.output_names, vec!["y_outlet_air_temp"]);
    assert_eq!(d.input_names, vec!["u_heater_voltage"]);
    assert_eq!(d.u(0, 0)[0], 6.41);
    assert!((d.y(0, 0)[0] - 4.7660989).abs() < 1e-12);
    // case-insensitive names
    let t = parse_csv_table("Time,U,Y\n0,1,2\n0.5,3,4\n1.0,5,6\n").unwrap();
    let d = layout("y", "u", None, Some("time")).apply(&t).unwrap();
    assert_eq!(d.ts(), 0.5);
    assert_eq!(d.y(0, 0), &[2.0, 4.0, 6.0]);
}

#[test]
fn csv_without_header_and_other_separators() {
    let t = parse_csv_table("1;2\n3;4\n5;6\n").unwrap();
    assert!(!t.has_header);
    let d = layout("1", "0", Some(1.0), None).apply(&t).unwrap();
    assert_eq!(d.u(0, 0), &[1.0, 3.0, 5.0]);
    let t = parse_csv_table("1 2\n3   4\n").unwrap();
    assert_eq!(t.columns[1], vec![2.0, 4.0]);
}

#[test]
fn bad_files_name_row_and_column() {
    let ragged = parse_csv_table("a,b\n1,2\n3\n").unwrap_err();
    assert_eq!(
        ragged,
        SysidError::RaggedRow {
            row: 3,
            expected: 2,
            found: 1
        }
    );
    match parse_csv_table("a,b\n1,2\n3,x\n").unwrap_err() {
        SysidError::Cell { row, column, .. } => assert_eq!((row, column.as_str()), (3, "b")),
        e => panic!("{e}"),
    }
    match parse_csv_table("a,b\n1,NaN\n").unwrap_err() {
        SysidError::Cell { row, column, reason } => {
            assert_eq!((row, column.as_str()), (2, "b"));
            assert!(reason.contains("non-finite"));
        }
        e => panic!("{e}"),
    }
    match parse_csv_table("a,b\n1,\n").unwrap_err() {
        SysidError::Cell { row, reason, .. } => assert_eq!((row, reason.as_str()), (2, "empty cell")),
        e => panic!("{e}"),
    }
    let t = parse_csv_table("t,u,y\n0,1,1\n0.1,1,1\n0.25,1,1\n").unwrap();
    match layout("y", "u", None, Some("t")).apply(&t).unwrap_err() {
        SysidError::NonUniformTime { row, column, .. } => assert_eq!((row, column.as_str()), (4, "t")),
        e => panic!("{e}"),
    }
    let e = layout("nope", "u", Some(1.0), None).apply(&t).unwrap_err();
    assert!(
        e.to_string().contains("nope") && e.to_string().contains("available"),
        "{e}"
    );
    assert!(layout("y", "u", None, None).apply(&t).is_err(), "no sample time");
}

#[test]
fn slicing_merging_and_export() {
    let d = IdData::siso(
        (0..10).map(f64::from).collect(),
        (0..10).map(|k| f64::from(k) * 2.0).collect(),
        0.1,
    )
    .unwrap()
    .with_names(&["p"], &["v"])
    .unwrap();
    let s = d.slice(2..5).unwrap();
    assert_eq!(s.y(0, 0), &[2.0, 3.0, 4.0]);
    assert!(d.slice(5..20).is_err());
    let m = d.merge(&s).unwrap();
    assert_eq!(m.n_experiments(), 2);
    assert_eq!(m.total_len(), 13);
    assert_eq!(m.experiment(1).unwrap().y(0, 0), &[2.0, 3.0, 4.0]);
    let other_ts = IdData::siso(vec![1.0, 2.0], vec![1.0, 2.0], 0.2).unwrap();
    assert!(d.merge(&other_ts).is_err());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.csv");
    d.write_csv(&path, 0).unwrap();
    let back = read(&path, &layout("p", "v", None, Some("time"))).unwrap();
    assert!((back.ts() - 0.1).abs() < 1e-12);
    assert_eq!(back.y(0, 0), d.y(0, 0));
    assert_eq!(back.u(0, 0), d.u(0, 0));
}

#[test]
fn nan_in_constructed_data_is_rejected() {
    let e = IdData::siso(vec![1.0, f64::NAN], vec![0.0, 0.0], 1.0).unwrap_err();
    assert!(e.to_string().contains("row 2"), "{e}");
    assert!(IdData::siso(vec![1.0], vec![0.0, 0.0], 1.0).is_err());
    assert!(IdData::siso(vec![1.0], vec![0.0], 0.0).is_err());
}

#[test]
fn xlsx_in_the_script_b4_layout() {
    // written by tools/gen_sysid.py with openpyxl: time, p(-1.25,0), p(0,0), LA movement
    let d = read(&data_path("b4_layout.xlsx"), &Layout::script_b4()).unwrap();
    assert_eq!(d.n_outputs(), 2);
    assert_eq!(d.n_inputs(), 1);
    assert_eq!(d.len(0), 101);
    assert!((d.ts() - 0.1).abs() < 1e-9);
    assert_eq!(d.output_units, vec!["Pa", "Pa"]);
    assert_eq!(d.input_units, vec!["m"]);
    assert!(
        (d.y(0, 0)[3] - (-5.0)).abs() < 1e-9,
        "a negative pressure kept until preprocessing"
    );
    assert!((d.u(0, 0)[10] - 0.001 * 10.0f64.sin()).abs() < 1e-12);
    let clipped = cefas_sysid::preprocess::clip_negative_outputs(&d);
    assert_eq!(clipped.y(0, 0)[3], 0.0);
}
