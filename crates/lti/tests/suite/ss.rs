//! State-space models: validation, accessors, channels, similarity, stability with a margin, serde.

use cefas_lti::linalg::{self, Mat};
use cefas_lti::{analysis, LtiError, Ss, C64};

fn sys() -> Ss {
    Ss::from_rows(
        &[vec![0.0, 1.0], vec![-2.0, -3.0]],
        &[vec![0.0, 1.0], vec![1.0, 0.0]],
        &[vec![1.0, 0.0]],
        &[vec![0.0, 0.5]],
    )
    .unwrap()
}

#[test]
fn validates_dimensions_and_values() {
    let e = Ss::new(Mat::zeros(2, 3), Mat::zeros(2, 1), Mat::zeros(1, 2), Mat::zeros(1, 1)).unwrap_err();
    assert!(
        matches!(e, LtiError::DimensionMismatch { ref what, .. } if what == "a"),
        "{e}"
    );
    let e = Ss::new(Mat::zeros(2, 2), Mat::zeros(3, 1), Mat::zeros(1, 2), Mat::zeros(1, 1)).unwrap_err();
    assert!(e.to_string().contains("b rows"), "{e}");
    let e = Ss::new(Mat::zeros(2, 2), Mat::zeros(2, 1), Mat::zeros(1, 2), Mat::zeros(2, 1)).unwrap_err();
    assert!(e.to_string().contains('d'), "{e}");
    let mut a = linalg::eye(2);
    a[(1, 0)] = f64::INFINITY;
    let e = Ss::new(a, Mat::zeros(2, 1), Mat::zeros(1, 2), Mat::zeros(1, 1)).unwrap_err();
    assert!(e.to_string().contains("a[1][0]"), "{e}");
    assert!(Ss::discrete(
        linalg::eye(1),
        Mat::zeros(1, 1),
        Mat::zeros(1, 1),
        Mat::zeros(1, 1),
        -0.1
    )
    .is_err());
}

#[test]
fn accessors_channels_similarity() {
    let s = sys();
    assert_eq!((s.n_states(), s.n_inputs(), s.n_outputs()), (2, 2, 1));
    assert!(!s.is_siso());
    let ch = s.channel(0, 1).unwrap();
    assert!(ch.is_siso());
    assert_eq!(ch.d()[(0, 0)], 0.5);
    assert!(s.channel(1, 0).is_err());
    let t = linalg::from_rows("t", &[vec![2.0, 1.0], vec![0.0, 1.0]]).unwrap();
    let st = s.similarity(&t).unwrap();
    for w in [0.0, 1.0, 4.0] {
        let (a, b) = (
            analysis::freq_eval(&s, w).unwrap(),
            analysis::freq_eval(&st, w).unwrap(),
        );
        for j in 0..2 {
            assert!((a[(0, j)] - b[(0, j)]).norm() < 1e-13);
        }
    }
    let mut p = s.poles().unwrap();
    p.sort_by(|a, b| a.re.total_cmp(&b.re));
    assert!((p[0] - C64::new(-2.0, 0.0)).norm() < 1e-14 && (p[1] - C64::new(-1.0, 0.0)).norm() < 1e-14);
    assert!(s.is_stable().unwrap());
    let n = s.neg();
    assert_eq!(n.d()[(0, 1)], -0.5);
    assert!(s.similarity(&Mat::zeros(2, 2)).is_err());
}

#[test]
fn stability_needs_a_margin_above_rounding() {
    // A pole computed at -1e-13 from a matrix with entries of 1e7 is on the boundary, not stable.
    let a = linalg::from_rows("a", &[vec![-1e7, 0.0], vec![0.0, -1e-13]]).unwrap();
    let s = Ss::new(
        a,
        linalg::col_vec(&[1.0, 1.0]),
        linalg::row_vec(&[1.0, 1.0]),
        Mat::zeros(1, 1),
    )
    .unwrap();
    assert!(!s.is_stable().unwrap());
    // A genuinely slow pole of a well-scaled model is stable (tf21_sys has -9.9e-8).
    let a = linalg::from_rows("a", &[vec![-0.75, -7.4e-8], vec![1.0, 0.0]]).unwrap();
    let s = Ss::new(
        a,
        linalg::col_vec(&[1.0, 0.0]),
        linalg::row_vec(&[1.0, 1.0]),
        Mat::zeros(1, 1),
    )
    .unwrap();
    assert!(s.is_stable().unwrap());
}

#[test]
fn serde_round_trip_and_static_gain() {
    let s = sys();
    let j = serde_json::to_string(&s).unwrap();
    let back: Ss = serde_json::from_str(&j).unwrap();
    assert_eq!(back, s);
    let g = Ss::static_gain(linalg::from_rows("d", &[vec![2.0]]).unwrap(), Default::default()).unwrap();
    assert_eq!(g.n_states(), 0);
    assert_eq!(analysis::dc_gain(&g).unwrap()[(0, 0)], 2.0);
    assert!(serde_json::from_str::<Ss>(r#"{"a": [[1]], "b": [[1], [2]], "c": [[1]]}"#).is_err());
}
