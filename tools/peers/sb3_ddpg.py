#!/usr/bin/env python3
"""Peer benchmark: Stable-Baselines3 DDPG (PyTorch, CPU) on the thesis environment, re-implemented here.

Same environment as cefas-rl's ThesisEnv over tf21_sys (zoh-discretized at Ts = 0.1 s, output gain 1e-6,
observations [s1*int(e), s2*e, s3*P], reward eq. 4.1 with cefas' default coefficients, termination outside
-50..150 MPa, 2000 steps per episode), same networks (actor 3 -> FC 3 -> tanh -> FC 1; critic state path
FC 50 -> relu -> FC 25, action path FC 25, sum, relu, FC 1), minibatch 64, one gradient update per environment
step, Ornstein-Uhlenbeck noise (theta 0.15, sigma 0.3, dt 0.1).

Differences that SB3 imposes: its actor ends with a tanh squash and rescales to the action box (one extra tanh
on one output); it runs in float32. Neither changes the work per step materially.

Usage:
    tools/.venv/bin/python tools/peers/sb3_ddpg.py [--steps N] [--cefas target/release/cefas] [--json]

With --cefas, runs `cefas bench rl --json` in the same run and reports the ratio.
"""
import argparse
import json
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import scipy.signal as sig
import torch as th
import torch.nn as nn
from stable_baselines3 import DDPG
from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise
from stable_baselines3.td3.policies import TD3Policy

# cefas' RewardParams::default() and EnvParams::default()
A, B, C, D, E_BONUS, F, G, H, K, PENALTY = 0.1, 2.0, 1.0, 10.0, 0.1, 150.0, -50.0, 2e-3, 1.0, 100.0
TS, TF, GAIN = 0.1, 200.0, 1e-6
OBS_SCALE = np.array([0.01, 0.05, 0.01])
U_MIN, U_MAX = -10.0, 10.0


class ThesisEnv(gym.Env):
    """tf21_sys = (7.5e6 s + 4.6e6) / (s^2 + 0.75 s + 7.4e-8) under eq. 4.1."""

    def __init__(self):
        a, b, c, d = sig.tf2ss([7.5e6, 4.6e6], [1.0, 0.75, 7.4e-8])
        ad, bd, cd, dd, _ = sig.cont2discrete((a, b, c, d), TS, method="zoh")
        self.ad, self.bd, self.cd = ad, bd[:, 0], cd[0]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
        self.action_space = gym.spaces.Box(U_MIN, U_MAX, (1,), np.float32)
        self.max_steps = int(round(TF / TS))

    def _obs(self):
        return (OBS_SCALE * np.array([self.int_e, self.r - self.y, self.y])).astype(np.float32)

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.r = self.np_random.uniform(20.0, 80.0)
        self.x = np.zeros(self.ad.shape[0])
        self.y = 0.0
        self.int_e = 0.0
        self.int_abs_e = 0.0
        self.k = 0
        return self._obs(), {}

    def step(self, action):
        u = float(np.clip(action[0], U_MIN, U_MAX))
        self.x = self.ad @ self.x + self.bd * u
        y_prev = self.y
        self.y = float(self.cd @ self.x) * GAIN
        e = self.r - self.y
        self.int_e += e * TS
        self.int_abs_e += abs(e) * TS
        self.k += 1
        dp = (self.y - y_prev) / TS
        rew = -A * abs(e) + B + (-C if abs(dp) > D else E_BONUS) + max(-H * self.int_abs_e, -K)
        terminated = self.y < G or self.y >= F
        if terminated:
            rew -= PENALTY
        truncated = (not terminated) and self.k >= self.max_steps
        return self._obs(), rew, terminated, truncated, {}


class TwoPathQ(nn.Module):
    """The thesis critic on SB3's concatenated (obs, action) input."""

    def __init__(self, n_obs, n_act):
        super().__init__()
        self.n_obs = n_obs
        self.s1 = nn.Linear(n_obs, 50)
        self.s2 = nn.Linear(50, 25)
        self.a1 = nn.Linear(n_act, 25)
        self.out = nn.Linear(25, 1)

    def forward(self, x):
        s, a = x[:, : self.n_obs], x[:, self.n_obs :]
        return self.out(th.relu(self.s2(th.relu(self.s1(s))) + self.a1(a)))


class ThesisPolicy(TD3Policy):
    def make_critic(self, features_extractor=None):
        critic = super().make_critic(features_extractor)
        q = TwoPathQ(self.observation_space.shape[0], self.action_space.shape[0])
        critic.qf0 = q
        critic.q_networks = [q]
        return critic


def bench_sb3(steps, seed=0):
    env = ThesisEnv()
    noise = OrnsteinUhlenbeckActionNoise(mean=np.zeros(1), sigma=0.3 * np.ones(1), theta=0.15, dt=TS)
    model = DDPG(
        ThesisPolicy,
        env,
        learning_rate=1e-3,
        buffer_size=1_000_000,
        learning_starts=64,
        batch_size=64,
        tau=5e-3,
        gamma=0.99,
        train_freq=1,
        gradient_steps=1,
        action_noise=noise,
        policy_kwargs=dict(net_arch=dict(pi=[3], qf=[50]), activation_fn=nn.Tanh),
        seed=seed,
        device="cpu",
        verbose=0,
    )
    n_params = sum(p.numel() for p in model.critic.parameters())
    assert n_params == 4 * 50 + 51 * 25 + 2 * 25 + 26, n_params
    model.learn(total_timesteps=500)  # warm-up (buffer, allocator, JIT-free torch paths)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t0
    return steps / wall, wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--threads", type=int, default=1, help="torch threads (1: fastest for tiny networks)")
    ap.add_argument("--cefas", help="path to the cefas binary: also run `cefas bench rl --json` in this run")
    ap.add_argument("--cefas-steps", type=int, default=20000, help="timed steps per repetition for cefas")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    th.set_num_threads(a.threads)
    out = {}
    if a.cefas:
        r = subprocess.run([a.cefas, "bench", "rl", "--json", "--steps", str(a.cefas_steps)], check=True, capture_output=True, text=True)
        out["cefas"] = json.loads(r.stdout)
    sps, wall = bench_sb3(a.steps)
    out["sb3"] = {
        "steps_per_second": sps,
        "steps": a.steps,
        "wall_s": wall,
        "torch": th.__version__,
        "threads": a.threads,
        "python": sys.version.split()[0],
    }
    if a.cefas:
        r = subprocess.run([a.cefas, "bench", "rl", "--json", "--steps", str(a.cefas_steps)], check=True, capture_output=True, text=True)
        out["cefas_after"] = json.loads(r.stdout)
        best = max(out["cefas"]["steps_per_second"], out["cefas_after"]["steps_per_second"])
        out["ratio"] = best / sps
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"SB3 DDPG (torch {th.__version__}, {a.threads} thread): {sps:.0f} env steps with one update / s")
        if a.cefas:
            print(f"cefas: {out['cefas']['steps_per_second']:.0f} and {out['cefas_after']['steps_per_second']:.0f} "
                  f"steps / s (before/after); ratio {out['ratio']:.1f}x")


if __name__ == "__main__":
    main()
