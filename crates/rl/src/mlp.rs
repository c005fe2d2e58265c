//! Small fully connected networks with exact gradients and preallocated buffers.
//!
//! Parameters live outside the network objects, in one flat `Vec<f64>` per network, so that the same structure
//! (and its buffers) evaluates the online and the target parameters, and Adam, soft updates, gradient clipping,
//! checksums and checkpoints all work on plain slices. A dense layer with `n_in` inputs and `n_out` outputs stores
//! its weights row-major (`W[o][i]` at `offset + o * n_in + i`) followed by its `n_out` biases; over a batch of
//! row vectors `x` (batch × n_in, row-major) it computes
//!
//! $$ y_{k,o} = b_o + \sum_i W_{o,i} x_{k,i}, $$
//!
//! and its backward pass accumulates $\partial L/\partial W_{o,i} = \sum_k \delta_{k,o} x_{k,i}$,
//! $\partial L/\partial b_o = \sum_k \delta_{k,o}$ and writes $\partial L/\partial x_{k,i} = \sum_o \delta_{k,o}
//! W_{o,i}$. Initialization follows MATLAB's `fullyConnectedLayer` defaults: Glorot (Xavier) uniform weights,
//! zero biases.
//!
//! Every buffer is sized for a maximum batch at construction: `forward` and `backward` allocate nothing.
//! The measured choice of a hand-written network over a framework is recorded in `docs/dependencies.md`.

use rand::Rng;
use serde::{Deserialize, Serialize};

/// An elementwise activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// `f(z) = z`.
    Identity,
    /// `f(z) = max(z, 0)` (derivative taken as 0 at 0).
    Relu,
    /// `f(z) = tanh z`.
    Tanh,
}

impl Activation {
    #[inline]
    fn apply(self, v: &mut [f64]) {
        match self {
            Activation::Identity => {}
            Activation::Relu => v.iter_mut().for_each(|z| *z = z.max(0.0)),
            Activation::Tanh => v.iter_mut().for_each(|z| *z = z.tanh()),
        }
    }
    /// Multiplies `d` by the derivative, written in terms of the activation's output `y`.
    #[inline]
    fn backprop(self, y: &[f64], d: &mut [f64]) {
        match self {
            Activation::Identity => {}
            Activation::Relu => d.iter_mut().zip(y).for_each(|(d, &y)| {
                if y <= 0.0 {
                    *d = 0.0
                }
            }),
            Activation::Tanh => d.iter_mut().zip(y).for_each(|(d, &y)| *d *= 1.0 - y * y),
        }
    }
}

/// Where one dense layer sits in a flat parameter vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dense {
    /// Inputs.
    pub n_in: usize,
    /// Outputs.
    pub n_out: usize,
    /// Index of `W[0][0]`; the biases follow the weights.
    pub offset: usize,
}

impl Dense {
    /// Number of parameters (weights and biases).
    pub fn n_params(&self) -> usize {
        self.n_out * (self.n_in + 1)
    }
    /// Range of the weights in the flat vector.
    pub fn weights(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.n_in * self.n_out
    }
    /// Range of the biases in the flat vector.
    pub fn biases(&self) -> std::ops::Range<usize> {
        let w = self.offset + self.n_in * self.n_out;
        w..w + self.n_out
    }
    /// Glorot-uniform weights, zero biases (MATLAB's defaults).
    pub fn init<R: Rng + ?Sized>(&self, p: &mut [f64], rng: &mut R) {
        let lim = (6.0 / (self.n_in + self.n_out) as f64).sqrt();
        for w in &mut p[self.weights()] {
            *w = rng.random_range(-lim..lim);
        }
        p[self.biases()].iter_mut().for_each(|b| *b = 0.0);
    }
    /// `y = x Wᵀ + b` over `batch` rows.
    ///
    /// Each output is `b_o + W_{o,0} x_0 + W_{o,1} x_1 + …`, summed in that order; four rows of the batch are
    /// computed together (four independent sums in flight instead of one latency-bound chain), which changes the
    /// speed, not the rounding.
    #[inline]
    pub fn forward(&self, p: &[f64], x: &[f64], batch: usize, y: &mut [f64]) {
        const R: usize = 4;
        let (ni, no) = (self.n_in, self.n_out);
        let w = &p[self.weights()];
        let b = &p[self.biases()];
        let full = batch / R * R;
        for k0 in (0..full).step_by(R) {
            let xs = &x[k0 * ni..(k0 + R) * ni];
            let (x0, rest) = xs.split_at(ni);
            let (x1, rest) = rest.split_at(ni);
            let (x2, x3) = rest.split_at(ni);
            for o in 0..no {
                let wo = &w[o * ni..(o + 1) * ni];
                let mut s = [b[o]; R];
                for i in 0..ni {
                    let wi = wo[i];
                    s[0] += wi * x0[i];
                    s[1] += wi * x1[i];
                    s[2] += wi * x2[i];
                    s[3] += wi * x3[i];
                }
                for (r, v) in s.iter().enumerate() {
                    y[(k0 + r) * no + o] = *v;
                }
            }
        }
        for k in full..batch {
            let xk = &x[k * ni..(k + 1) * ni];
            let yk = &mut y[k * no..(k + 1) * no];
            for o in 0..no {
                let wo = &w[o * ni..(o + 1) * ni];
                let mut s = b[o];
                for i in 0..ni {
                    s += wo[i] * xk[i];
                }
                yk[o] = s;
            }
        }
    }
    /// Backward pass: accumulates parameter gradients into `g` (when given) and writes the input gradient into
    /// `dx` (when given).
    #[inline]
    pub fn backward(
        &self,
        p: &[f64],
        x: &[f64],
        dy: &[f64],
        batch: usize,
        g: Option<&mut [f64]>,
        dx: Option<&mut [f64]>,
    ) {
        const C: usize = 8;
        let (ni, no) = (self.n_in, self.n_out);
        if let Some(g) = g {
            let (gw, gb) = g[self.offset..self.offset + self.n_params()].split_at_mut(ni * no);
            // each gradient sums its batch terms in batch order; C weights of a row are accumulated in registers
            for k in 0..batch {
                for (g, &d) in gb.iter_mut().zip(&dy[k * no..(k + 1) * no]) {
                    *g += d;
                }
            }
            for o in 0..no {
                let gwo = &mut gw[o * ni..(o + 1) * ni];
                let mut i0 = 0;
                while i0 + C <= ni {
                    let mut acc = [0.0; C];
                    acc.copy_from_slice(&gwo[i0..i0 + C]);
                    for k in 0..batch {
                        let d = dy[k * no + o];
                        let xk = &x[k * ni + i0..k * ni + i0 + C];
                        for j in 0..C {
                            acc[j] += d * xk[j];
                        }
                    }
                    gwo[i0..i0 + C].copy_from_slice(&acc);
                    i0 += C;
                }
                for (i, g) in gwo.iter_mut().enumerate().skip(i0) {
                    let mut a = *g;
                    for k in 0..batch {
                        a += dy[k * no + o] * x[k * ni + i];
                    }
                    *g = a;
                }
            }
        }
        if let Some(dx) = dx {
            let w = &p[self.weights()];
            for k in 0..batch {
                let dyk = &dy[k * no..(k + 1) * no];
                let dxk = &mut dx[k * ni..(k + 1) * ni];
                // each input gradient sums over the outputs in order, from 0
                let mut i0 = 0;
                while i0 + C <= ni {
                    let mut acc = [0.0; C];
                    for (o, &d) in dyk.iter().enumerate() {
                        let wo = &w[o * ni + i0..o * ni + i0 + C];
                        for j in 0..C {
                            acc[j] += d * wo[j];
                        }
                    }
                    dxk[i0..i0 + C].copy_from_slice(&acc);
                    i0 += C;
                }
                for (i, v) in dxk.iter_mut().enumerate().skip(i0) {
                    let mut a = 0.0;
                    for (o, &d) in dyk.iter().enumerate() {
                        a += d * w[o * ni + i];
                    }
                    *v = a;
                }
            }
        }
    }

    /// [`Dense::forward`] through the transposed weights `wt` (a scratch buffer of `n_in * n_out`, overwritten):
    /// the same sums in the same order, C outputs at a time in registers (vectorized over the outputs).
    #[inline]
    pub fn forward_t(&self, p: &[f64], x: &[f64], batch: usize, y: &mut [f64], wt: &mut [f64]) {
        const C: usize = 8;
        let (ni, no) = (self.n_in, self.n_out);
        if no < C {
            return self.forward(p, x, batch, y);
        }
        let w = &p[self.weights()];
        let b = &p[self.biases()];
        let wt = &mut wt[..ni * no];
        for o in 0..no {
            for i in 0..ni {
                wt[i * no + o] = w[o * ni + i];
            }
        }
        for k in 0..batch {
            let xk = &x[k * ni..(k + 1) * ni];
            let yk = &mut y[k * no..(k + 1) * no];
            let mut o0 = 0;
            while o0 + C <= no {
                let mut acc = [0.0; C];
                acc.copy_from_slice(&b[o0..o0 + C]);
                for (i, &xi) in xk.iter().enumerate() {
                    let row = &wt[i * no + o0..i * no + o0 + C];
                    for j in 0..C {
                        acc[j] += row[j] * xi;
                    }
                }
                yk[o0..o0 + C].copy_from_slice(&acc);
                o0 += C;
            }
            for o in o0..no {
                let mut s = b[o];
                for (i, &xi) in xk.iter().enumerate() {
                    s += wt[i * no + o] * xi;
                }
                yk[o] = s;
            }
        }
    }
}

/// A chain of dense layers, each followed by its activation.
#[derive(Debug, Clone)]
pub struct Mlp {
    layers: Vec<Dense>,
    acts: Vec<Activation>,
    max_batch: usize,
    /// `outs[0]` is a copy of the input, `outs[l + 1]` the activated output of layer `l`.
    outs: Vec<Vec<f64>>,
    deltas: Vec<Vec<f64>>,
    /// Transposed weights of the widest layer (scratch of [`Dense::forward_t`]).
    wt: Vec<f64>,
}

impl Mlp {
    /// A network with layer widths `sizes` (input first) and one activation per layer, whose parameters start at
    /// `offset` of the flat vector, with buffers for batches of up to `max_batch` rows.
    pub fn new(sizes: &[usize], acts: &[Activation], offset: usize, max_batch: usize) -> Self {
        assert!(
            sizes.len() >= 2 && acts.len() == sizes.len() - 1,
            "Mlp::new: one activation per layer"
        );
        let mut layers = Vec::with_capacity(acts.len());
        let mut off = offset;
        for l in 0..acts.len() {
            let d = Dense {
                n_in: sizes[l],
                n_out: sizes[l + 1],
                offset: off,
            };
            off += d.n_params();
            layers.push(d);
        }
        let outs: Vec<Vec<f64>> = sizes.iter().map(|&n| vec![0.0; n * max_batch]).collect();
        let deltas = outs.clone();
        let wt = vec![0.0; layers.iter().map(|d| d.n_in * d.n_out).max().unwrap_or(0)];
        Mlp {
            layers,
            acts: acts.to_vec(),
            max_batch,
            outs,
            deltas,
            wt,
        }
    }
    /// The layers (for per-tensor gradient clipping and introspection).
    pub fn layers(&self) -> &[Dense] {
        &self.layers
    }
    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.layers.iter().map(Dense::n_params).sum()
    }
    /// Input width.
    pub fn n_in(&self) -> usize {
        self.layers[0].n_in
    }
    /// Output width.
    pub fn n_out(&self) -> usize {
        self.layers[self.layers.len() - 1].n_out
    }
    /// Largest batch the buffers hold.
    pub fn max_batch(&self) -> usize {
        self.max_batch
    }
    /// Initializes this network's parameters in `p`.
    pub fn init<R: Rng + ?Sized>(&self, p: &mut [f64], rng: &mut R) {
        for l in &self.layers {
            l.init(p, rng);
        }
    }
    /// Forward pass over `batch` rows of `x`; returns the output (batch × n_out).
    pub fn forward(&mut self, p: &[f64], x: &[f64], batch: usize) -> &[f64] {
        debug_assert!(batch <= self.max_batch);
        let n0 = self.n_in() * batch;
        self.outs[0][..n0].copy_from_slice(&x[..n0]);
        for l in 0..self.layers.len() {
            let (lo, hi) = self.outs.split_at_mut(l + 1);
            let d = self.layers[l];
            let y = &mut hi[0][..d.n_out * batch];
            d.forward_t(p, &lo[l], batch, y, &mut self.wt);
            self.acts[l].apply(y);
        }
        self.output(batch)
    }
    /// The output of the last forward pass.
    pub fn output(&self, batch: usize) -> &[f64] {
        let l = self.layers.len();
        &self.outs[l][..self.n_out() * batch]
    }
    /// Backward pass for the last forward pass, given `dout = ∂L/∂output`; accumulates parameter gradients into
    /// `g` (when given) and writes `∂L/∂input` into `dx` (when given).
    pub fn backward(
        &mut self,
        p: &[f64],
        dout: &[f64],
        batch: usize,
        mut g: Option<&mut [f64]>,
        dx: Option<&mut [f64]>,
    ) {
        let nl = self.layers.len();
        let no = self.n_out() * batch;
        self.deltas[nl][..no].copy_from_slice(&dout[..no]);
        self.acts[nl - 1].backprop(&self.outs[nl][..no], &mut self.deltas[nl][..no]);
        let mut dx = dx;
        for l in (0..nl).rev() {
            let d = self.layers[l];
            let (lo, hi) = self.deltas.split_at_mut(l + 1);
            let dy = &hi[0][..d.n_out * batch];
            let x = &self.outs[l][..d.n_in * batch];
            if l > 0 {
                let dxl = &mut lo[l][..d.n_in * batch];
                d.backward(p, x, dy, batch, g.as_deref_mut(), Some(dxl));
                self.acts[l - 1].backprop(x, dxl);
            } else {
                d.backward(p, x, dy, batch, g.as_deref_mut(), dx.take());
            }
        }
    }
}

/// The thesis' critic: a state path (`FC(50) → relu → FC(25)` by default), an action path (`FC(25)`), their sum,
/// `relu`, and `FC(1)`.
///
/// Parameters, in the flat vector: the state path's layers, the action layer, the output layer.
#[derive(Debug, Clone)]
pub struct Critic {
    state: Mlp,
    action: Mlp,
    head: Mlp,
    common: usize,
    h: Vec<f64>,
    dh: Vec<f64>,
}

impl Critic {
    /// A critic for `n_obs` observations and `n_act` actions, with hidden state widths `state_hidden`, a common
    /// width `common`, and buffers for batches of up to `max_batch` rows.
    pub fn new(n_obs: usize, n_act: usize, state_hidden: &[usize], common: usize, max_batch: usize) -> Self {
        let mut sizes = vec![n_obs];
        sizes.extend_from_slice(state_hidden);
        sizes.push(common);
        let mut acts = vec![Activation::Relu; state_hidden.len()];
        acts.push(Activation::Identity);
        let state = Mlp::new(&sizes, &acts, 0, max_batch);
        let action = Mlp::new(&[n_act, common], &[Activation::Identity], state.n_params(), max_batch);
        let head = Mlp::new(
            &[common, 1],
            &[Activation::Identity],
            state.n_params() + action.n_params(),
            max_batch,
        );
        Critic {
            state,
            action,
            head,
            common,
            h: vec![0.0; common * max_batch],
            dh: vec![0.0; common * max_batch],
        }
    }
    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.state.n_params() + self.action.n_params() + self.head.n_params()
    }
    /// Every dense layer, in parameter order.
    pub fn layers(&self) -> Vec<Dense> {
        self.state
            .layers()
            .iter()
            .chain(self.action.layers())
            .chain(self.head.layers())
            .copied()
            .collect()
    }
    /// Observation width.
    pub fn n_obs(&self) -> usize {
        self.state.n_in()
    }
    /// Action width.
    pub fn n_act(&self) -> usize {
        self.action.n_in()
    }
    /// Initializes the parameters in `p`.
    pub fn init<R: Rng + ?Sized>(&self, p: &mut [f64], rng: &mut R) {
        self.state.init(p, rng);
        self.action.init(p, rng);
        self.head.init(p, rng);
    }
    /// `Q(s, a)` over `batch` rows; returns the `batch` values.
    pub fn forward(&mut self, p: &[f64], s: &[f64], a: &[f64], batch: usize) -> &[f64] {
        let n = self.common * batch;
        let so = self.state.forward(p, s, batch);
        self.h[..n].copy_from_slice(&so[..n]);
        let ao = self.action.forward(p, a, batch);
        for (h, &a) in self.h[..n].iter_mut().zip(ao) {
            *h = (*h + a).max(0.0);
        }
        self.head.forward(p, &self.h[..n], batch)
    }
    /// Backward pass for the last forward pass given `dq = ∂L/∂Q`; accumulates parameter gradients into `g` (when
    /// given) and writes `∂L/∂a` into `da` (when given).
    pub fn backward(&mut self, p: &[f64], dq: &[f64], batch: usize, mut g: Option<&mut [f64]>, da: Option<&mut [f64]>) {
        let n = self.common * batch;
        self.head
            .backward(p, dq, batch, g.as_deref_mut(), Some(&mut self.dh[..n]));
        for (d, &h) in self.dh[..n].iter_mut().zip(&self.h[..n]) {
            if h <= 0.0 {
                *d = 0.0;
            }
        }
        // the state path only carries parameter gradients (the actor's step asks for ∂Q/∂a alone: skip it)
        if g.is_some() {
            self.state.backward(p, &self.dh[..n], batch, g.as_deref_mut(), None);
        }
        self.action.backward(p, &self.dh[..n], batch, g, da);
    }
}

/// `target ← τ source + (1 − τ) target`, elementwise (DDPG's target smoothing).
pub fn soft_update(target: &mut [f64], source: &[f64], tau: f64) {
    for (t, &s) in target.iter_mut().zip(source) {
        *t = tau * s + (1.0 - tau) * *t;
    }
}

/// 64-bit FNV-1a over the bit patterns of the values: the checksum reported for trained weights.
pub fn checksum(parts: &[&[f64]]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for p in parts {
        for v in p.iter() {
            for b in v.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x100000001b3);
            }
        }
    }
    h
}
