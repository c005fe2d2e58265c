//! Experience replay: a ring buffer of transitions `(s, a, r, s', terminal)` sampled uniformly.
//!
//! Storage is flat and preallocated (`capacity` rows); once full, the oldest transition is overwritten (MATLAB's
//! `ExperienceBufferLength`). Sampling draws `batch` indices uniformly with replacement, as MATLAB's and
//! Stable-Baselines3's buffers do.

use rand::Rng;

use crate::error::{Result, RlError};

/// A ring buffer of transitions.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBuffer {
    capacity: usize,
    n_obs: usize,
    n_act: usize,
    len: usize,
    head: usize,
    obs: Vec<f64>,
    act: Vec<f64>,
    rew: Vec<f64>,
    next_obs: Vec<f64>,
    terminal: Vec<f64>,
}

/// A sampled minibatch, in preallocated row-major arrays.
#[derive(Debug, Clone)]
pub struct Batch {
    /// Rows.
    pub size: usize,
    /// Observations (size × n_obs).
    pub obs: Vec<f64>,
    /// Actions (size × n_act).
    pub act: Vec<f64>,
    /// Rewards.
    pub rew: Vec<f64>,
    /// Next observations.
    pub next_obs: Vec<f64>,
    /// 1 where the transition ended the episode by termination (not truncation), else 0.
    pub terminal: Vec<f64>,
}

impl Batch {
    /// Buffers for `size` rows.
    pub fn new(size: usize, n_obs: usize, n_act: usize) -> Self {
        Batch {
            size,
            obs: vec![0.0; size * n_obs],
            act: vec![0.0; size * n_act],
            rew: vec![0.0; size],
            next_obs: vec![0.0; size * n_obs],
            terminal: vec![0.0; size],
        }
    }
}

impl ReplayBuffer {
    /// An empty buffer for `capacity` transitions. Memory is reserved lazily up to `capacity` (a 10⁶ buffer that
    /// only ever holds 10⁴ transitions costs 10⁴ rows).
    pub fn new(capacity: usize, n_obs: usize, n_act: usize) -> Result<Self> {
        if capacity == 0 {
            return Err(RlError::invalid(
                "ReplayBuffer.capacity",
                capacity,
                "must be at least 1",
            ));
        }
        Ok(ReplayBuffer {
            capacity,
            n_obs,
            n_act,
            len: 0,
            head: 0,
            obs: Vec::new(),
            act: Vec::new(),
            rew: Vec::new(),
            next_obs: Vec::new(),
            terminal: Vec::new(),
        })
    }
    /// Capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }
    /// True when nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Index the next transition is written to.
    pub fn head(&self) -> usize {
        self.head
    }
    /// Stores one transition (overwriting the oldest when full).
    pub fn push(&mut self, s: &[f64], a: &[f64], r: f64, s2: &[f64], terminal: bool) {
        let (no, na) = (self.n_obs, self.n_act);
        let t = if terminal { 1.0 } else { 0.0 };
        if self.head == self.rew.len() {
            // still growing
            self.obs.extend_from_slice(&s[..no]);
            self.act.extend_from_slice(&a[..na]);
            self.rew.push(r);
            self.next_obs.extend_from_slice(&s2[..no]);
            self.terminal.push(t);
        } else {
            let i = self.head;
            self.obs[i * no..(i + 1) * no].copy_from_slice(&s[..no]);
            self.act[i * na..(i + 1) * na].copy_from_slice(&a[..na]);
            self.rew[i] = r;
            self.next_obs[i * no..(i + 1) * no].copy_from_slice(&s2[..no]);
            self.terminal[i] = t;
        }
        self.head = (self.head + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }
    /// The `i`-th stored transition in storage order: `(s, a, r, s', terminal)`.
    pub fn get(&self, i: usize) -> (&[f64], &[f64], f64, &[f64], bool) {
        let (no, na) = (self.n_obs, self.n_act);
        (
            &self.obs[i * no..(i + 1) * no],
            &self.act[i * na..(i + 1) * na],
            self.rew[i],
            &self.next_obs[i * no..(i + 1) * no],
            self.terminal[i] != 0.0,
        )
    }
    /// Fills `batch` with `batch.size` transitions drawn uniformly with replacement. Needs a non-empty buffer.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R, batch: &mut Batch) {
        let (no, na) = (self.n_obs, self.n_act);
        for k in 0..batch.size {
            let i = rng.random_range(0..self.len);
            batch.obs[k * no..(k + 1) * no].copy_from_slice(&self.obs[i * no..(i + 1) * no]);
            batch.act[k * na..(k + 1) * na].copy_from_slice(&self.act[i * na..(i + 1) * na]);
            batch.rew[k] = self.rew[i];
            batch.next_obs[k * no..(k + 1) * no].copy_from_slice(&self.next_obs[i * no..(i + 1) * no]);
            batch.terminal[k] = self.terminal[i];
        }
    }
    /// The flat arrays (observations, actions, rewards, next observations, terminal flags), for checkpoints.
    pub fn arrays(&self) -> [&[f64]; 5] {
        [&self.obs, &self.act, &self.rew, &self.next_obs, &self.terminal]
    }
    /// Rebuilds a buffer from [`ReplayBuffer::arrays`] and its head.
    pub fn from_arrays(
        capacity: usize,
        n_obs: usize,
        n_act: usize,
        head: usize,
        arrays: [Vec<f64>; 5],
    ) -> Result<Self> {
        let [obs, act, rew, next_obs, terminal] = arrays;
        let n = rew.len();
        if n > capacity
            || obs.len() != n * n_obs
            || act.len() != n * n_act
            || next_obs.len() != n * n_obs
            || terminal.len() != n
            || head > n
            || (n < capacity && head != n)
        {
            return Err(RlError::invalid(
                "ReplayBuffer arrays",
                n,
                "inconsistent lengths or head",
            ));
        }
        Ok(ReplayBuffer {
            capacity,
            n_obs,
            n_act,
            len: n,
            head: if n == capacity { head % capacity } else { head },
            obs,
            act,
            rew,
            next_obs,
            terminal,
        })
    }
}
