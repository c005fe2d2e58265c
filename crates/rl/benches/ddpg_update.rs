//! Environment steps with one DDPG update each (thesis networks, minibatch 64) on tf21_sys.

use cefas_lti::{convert::tf2ss, Plant, SsPlant, Tf};
use cefas_rl::{Agent, DdpgParams, Env, EnvParams, ThesisEnv};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn tf21() -> SsPlant {
    SsPlant::new(tf2ss(&Tf::new(&[7.5e6, 4.6e6], &[1.0, 0.75, 7.4e-8]).unwrap()).unwrap())
}

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut env = ThesisEnv::new(tf21(), EnvParams::default()).unwrap();
    let mut agent = Agent::new(DdpgParams::default(), 3, 1, &mut rng).unwrap();
    let (mut o, mut o2, mut a) = ([0.0; 3], [0.0; 3], [0.0; 1]);
    env.reset(&mut rng, &mut o).unwrap();
    let mut step = |env: &mut ThesisEnv<SsPlant>, agent: &mut Agent, rng: &mut ChaCha8Rng| {
        agent.explore(&o, rng, &mut a);
        let st = env.step(&a, &mut o2).unwrap();
        agent.remember(&o, &a, st.reward, &o2, st.terminated);
        agent.update(rng);
        o = o2;
        if st.terminated || st.truncated {
            env.reset(rng, &mut o).unwrap();
        }
    };
    for _ in 0..1000 {
        step(&mut env, &mut agent, &mut rng);
    }
    let _ = env.plant().n_states();
    c.bench_function("ddpg_env_step_with_update", |b| {
        b.iter(|| step(&mut env, &mut agent, &mut rng))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
