//! Replay buffer: ring semantics and uniform sampling statistics.

use cefas_rl::replay::{Batch, ReplayBuffer};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn ring_buffer_overwrites_the_oldest() {
    let mut b = ReplayBuffer::new(3, 2, 1).unwrap();
    assert!(b.is_empty());
    for i in 0..5 {
        let x = i as f64;
        b.push(&[x, -x], &[x * 10.0], x, &[x + 1.0, 0.0], i == 4);
    }
    assert_eq!(b.len(), 3);
    // slots: 0 <- 3, 1 <- 4, 2 <- 2
    let (s, a, r, s2, t) = b.get(0);
    assert_eq!(
        (s, a, r, s2, t),
        (&[3.0, -3.0][..], &[30.0][..], 3.0, &[4.0, 0.0][..], false)
    );
    assert!(b.get(1).4);
    assert_eq!(b.get(2).2, 2.0);
    assert_eq!(b.head(), 2);
    let arrays = b.arrays().map(|a| a.to_vec());
    let c = ReplayBuffer::from_arrays(3, 2, 1, b.head(), arrays).unwrap();
    assert_eq!(b, c);
    assert!(ReplayBuffer::new(0, 1, 1).is_err());
}

#[test]
fn sampling_is_uniform_and_rows_stay_together() {
    let n = 10;
    let mut b = ReplayBuffer::new(100, 1, 1).unwrap();
    for i in 0..n {
        let x = i as f64;
        b.push(&[x], &[2.0 * x], 3.0 * x, &[x + 0.5], false);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut batch = Batch::new(64, 1, 1);
    let mut counts = vec![0usize; n];
    let draws = 2000;
    for _ in 0..draws {
        b.sample(&mut rng, &mut batch);
        for k in 0..64 {
            let x = batch.obs[k];
            assert_eq!(batch.act[k], 2.0 * x);
            assert_eq!(batch.rew[k], 3.0 * x);
            assert_eq!(batch.next_obs[k], x + 0.5);
            counts[x as usize] += 1;
        }
    }
    // chi-square with 9 degrees of freedom: 99.9 % quantile 27.9
    let total = (draws * 64) as f64;
    let expected = total / n as f64;
    let chi2: f64 = counts.iter().map(|&c| (c as f64 - expected).powi(2) / expected).sum();
    assert!(chi2 < 27.9, "chi2 {chi2} counts {counts:?}");
}
