//! The Plant contract: an `SsPlant` advanced sample by sample with the input held reproduces the zoh `lsim`
//! trajectory exactly (same discretization, same recurrence), for continuous and discrete models.

use cefas_lti::linalg::Mat;
use cefas_lti::response::time::{lsim, Hold};
use cefas_lti::{Plant, Ss, SsPlant};

fn sys3() -> Ss {
    Ss::from_rows(
        &[vec![-0.5, 1.0, 0.0], vec![-1.0, -0.5, 0.3], vec![0.0, 0.2, -2.0]],
        &[vec![1.0, 0.0], vec![0.0, 0.5], vec![0.3, 1.0]],
        &[vec![1.0, 0.0, 1.0], vec![0.0, 2.0, 0.0]],
        &[vec![0.0, 0.0], vec![0.0, 0.0]],
    )
    .unwrap()
}

fn inputs(nt: usize) -> Vec<Vec<f64>> {
    vec![
        (0..nt).map(|k| (0.3 * k as f64).sin()).collect(),
        (0..nt).map(|k| if (k / 7) % 2 == 0 { 1.0 } else { -0.5 }).collect(),
    ]
}

#[test]
fn ss_plant_equals_zoh_lsim_exactly() {
    let sys = sys3();
    let dt = 0.05;
    let nt = 200;
    let t: Vec<f64> = (0..nt).map(|k| k as f64 * dt).collect();
    let u = inputs(nt);
    let x0 = [0.2, -0.1, 0.4];
    let r = lsim(&sys, &u, &t, Some(&x0), Hold::Zoh, true).unwrap();
    let xs = r.x.unwrap();
    let mut p = SsPlant::new(sys.clone());
    p.reset(Some(&x0)).unwrap();
    let mut y = vec![0.0; 2];
    for k in 0..nt {
        for i in 0..3 {
            assert_eq!(p.state()[i], xs[i][k], "state {i} at sample {k}");
        }
        p.output(&mut y);
        for i in 0..2 {
            assert_eq!(y[i], r.y[i][k], "output {i} at sample {k}");
        }
        assert!((p.time() - t[k]).abs() < 1e-12);
        p.step(&[u[0][k], u[1][k]], dt).unwrap();
    }
}

#[test]
fn ss_plant_discrete_model_and_errors() {
    let sys = sys3();
    let sd = cefas_lti::discretize::c2d_zoh(&sys, 0.1).unwrap();
    let nt = 50;
    let t: Vec<f64> = (0..nt).map(|k| k as f64 * 0.1).collect();
    let u = inputs(nt);
    let r = lsim(&sd, &u, &t, None, Hold::Zoh, true).unwrap();
    let xs = r.x.unwrap();
    let mut p = SsPlant::new(sd);
    assert_eq!((p.n_inputs(), p.n_outputs(), p.n_states()), (2, 2, 3));
    for k in 0..nt {
        for i in 0..3 {
            assert_eq!(p.state()[i], xs[i][k]);
        }
        p.step(&[u[0][k], u[1][k]], 0.1).unwrap();
    }
    assert!(p.step(&[0.0, 0.0], 0.2).unwrap_err().to_string().contains("dt"));
    assert!(p.step(&[0.0], 0.1).is_err());
    assert!(p.step(&[f64::NAN, 0.0], 0.1).is_err());
    assert!(p.reset(Some(&[1.0])).is_err());
    p.reset(None).unwrap();
    assert_eq!(p.state(), &[0.0, 0.0, 0.0]);
    assert_eq!(p.time(), 0.0);
    assert_eq!(p.output_names(), vec!["y0".to_string(), "y1".to_string()]);
}

#[test]
fn ss_plant_with_feedthrough_matches_states_and_held_output() {
    // With D != 0 the plant's output after step(u_k) is C x[k+1] + D u_k (input last applied).
    let sys = Ss::new(
        Mat::from_fn(1, 1, |_, _| -1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 0.5),
    )
    .unwrap();
    let nt = 30;
    let t: Vec<f64> = (0..nt).map(|k| k as f64 * 0.1).collect();
    let u: Vec<f64> = (0..nt).map(|k| k as f64 * 0.1).collect();
    let r = lsim(&sys, std::slice::from_ref(&u), &t, None, Hold::Zoh, true).unwrap();
    let xs = r.x.unwrap();
    let mut p = SsPlant::new(sys);
    let mut y = [0.0];
    for k in 0..nt - 1 {
        p.step(&[u[k]], 0.1).unwrap();
        assert_eq!(p.state()[0], xs[0][k + 1]);
        p.output(&mut y);
        assert!((y[0] - (xs[0][k + 1] + 0.5 * u[k])).abs() < 1e-15);
    }
}
