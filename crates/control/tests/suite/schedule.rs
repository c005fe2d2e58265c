//! `cefas_control::schedule`: a plant with a driven input and a timed event, and a controller run about an
//! operating point, through the one closed loop.

use cefas_control::schedule::{DeviationController, PlantEvent, ScheduledPlant};
use cefas_control::{simulate, Controller, Reference, SimOptions};
use cefas_lti::system::SsPlant;
use cefas_lti::{Plant, Ss};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// `u = k (r - y)`, recording what it was told was applied.
struct Gain {
    k: f64,
    applied: Vec<f64>,
}

impl Controller for Gain {
    fn n_measurements(&self) -> usize {
        1
    }
    fn n_controls(&self) -> usize {
        1
    }
    fn sample_time(&self) -> f64 {
        0.1
    }
    fn reset(&mut self) {
        self.applied.clear();
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        u[0] = self.k * (r[0] - y[0]);
    }
    fn applied(&mut self, u: &[f64]) {
        self.applied.push(u[0]);
    }
    fn name(&self) -> String {
        "gain".into()
    }
}

#[test]
fn driven_inputs_and_events_act_at_their_times_and_replay_after_a_reset() {
    // two integrators: x1' = u0, x2' = u1, y = x1 + x2; the controller drives u0, u1 is driven to 1 from t = 1
    let sys = Ss::from_rows(
        &[vec![0.0, 0.0], vec![0.0, 0.0]],
        &[vec![1.0, 0.0], vec![0.0, 1.0]],
        &[vec![1.0, 1.0]],
        &[vec![0.0, 0.0]],
    )
    .unwrap();
    let event = PlantEvent {
        t: 2.0,
        label: "x1 set to 5".into(),
        apply: Box::new(|p: &mut SsPlant| {
            let x = [5.0, p.state()[1]];
            let t = p.time();
            p.reset(Some(&x))?;
            // reset restarts the clock: step it back to where it was with a zero input
            p.step(&[0.0, 0.0], t)
        }),
    };
    let driven = vec![(
        1,
        Reference::Step {
            t0: 1.0,
            from: 0.0,
            to: 1.0,
        },
    )];
    let mut plant = ScheduledPlant::new(SsPlant::new(sys), vec![0], driven, vec![event]).unwrap();
    assert_eq!(plant.n_inputs(), 1);
    let mut ctrl = Gain {
        k: 0.0,
        applied: vec![],
    };
    let opts = SimOptions::new(3.0);
    for _ in 0..2 {
        let res = simulate(
            &mut plant,
            &mut ctrl,
            &[Reference::Constant { value: 0.0 }],
            &opts,
            &mut ChaCha8Rng::seed_from_u64(1),
        )
        .unwrap();
        let at = |t: f64| res.y[0][(t / 0.1f64).round() as usize];
        assert!(at(1.0).abs() < 1e-12, "{}", at(1.0));
        assert!(
            (at(1.5) - 0.5).abs() < 1e-9,
            "x2 integrates the driven input: {}",
            at(1.5)
        );
        assert!((at(2.0) - 1.0).abs() < 1e-9, "{}", at(2.0));
        assert!(
            (at(2.1) - 6.1).abs() < 1e-9,
            "the event set x1 = 5 at t = 2: {}",
            at(2.1)
        );
    }
    assert!(ScheduledPlant::new(
        SsPlant::new(Ss::from_rows(&[vec![0.0]], &[vec![1.0, 1.0]], &[vec![1.0]], &[vec![0.0, 0.0]]).unwrap()),
        vec![0],
        vec![],
        vec![]
    )
    .is_err());
}

#[test]
fn deviation_controller_works_about_the_operating_point() {
    let inner = Gain {
        k: 2.0,
        applied: vec![],
    };
    let mut c = DeviationController::new(inner, vec![10.0], vec![100.0])
        .unwrap()
        .with_input_gain(vec![1e3])
        .unwrap();
    let mut u = [0.0];
    c.update(0.0, &[101.0], &[100.5], &mut u);
    // δr - δy = 0.5, δu = 1, u = 10 + 1e3 * 1
    assert!((u[0] - 1010.0).abs() < 1e-12, "{}", u[0]);
    c.applied(&[510.0]);
    assert_eq!(c.inner().applied, vec![0.5]);
    assert!(DeviationController::new(
        Gain {
            k: 1.0,
            applied: vec![]
        },
        vec![0.0, 1.0],
        vec![0.0]
    )
    .is_err());
    assert!(DeviationController::new(
        Gain {
            k: 1.0,
            applied: vec![]
        },
        vec![0.0],
        vec![0.0]
    )
    .unwrap()
    .with_input_gain(vec![0.0])
    .is_err());
}
