"""Seeds and hyperparameters of the DDPG agent: every combination of seed and actor learning rate trained on
tf21_sys (a short run per trial; raise --episodes for a real study), one row per trial with the final average
reward and the delivered policy's mean steady-state error on the 20 evaluation references.

    python examples/python/seed_sweep_train.py --ray --episodes 20
"""

import argparse
import itertools

import cefas


def trial(p):
    config = {"agent": {"actor_optimizer": {"learning_rate": p["actor_lr"]}}}
    r = cefas.train("tf21_sys", seed=p["seed"], episodes=p["episodes"], config=config)
    s = r.evaluation["summary"]
    return {"final_average_reward": r.final_average_reward,
            "mean_sse_pct": s["mean_steady_state_error_pct"], "terminations": s["terminations"],
            "weights": r.weights_checksum}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ray", action="store_true")
    ap.add_argument("--address", default=None)
    ap.add_argument("--episodes", type=int, default=5)
    a = ap.parse_args()
    grid = [{"seed": s, "actor_lr": lr, "episodes": a.episodes}
            for s, lr in itertools.product([1, 2, 3, 4], [1e-4, 1e-3])]
    res = cefas.sweep(trial, grid, backend="ray" if a.ray else "local", address=a.address)
    for row in res.table():
        print(row)


if __name__ == "__main__":
    main()
