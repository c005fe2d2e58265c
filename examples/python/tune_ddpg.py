"""Ray Tune over the DDPG hyperparameters (actor and critic learning rates, discount, OU noise), each trial a
`cefas.train` run on tf21_sys reporting its final average reward and the delivered policy's mean steady-state
error; the best configuration printed at the end. Needs `pip install "cefas[ray]"` (Ray Tune).

    python examples/python/tune_ddpg.py --samples 8 --episodes 10
"""

import argparse

import cefas


def trainable(config):
    agent = {
        "actor_optimizer": {"learning_rate": config["actor_lr"]},
        "critic_optimizer": {"learning_rate": config["critic_lr"]},
        "discount": config["discount"],
    }
    r = cefas.train("tf21_sys", seed=config["seed"], episodes=config["episodes"], config={"agent": agent})
    s = r.evaluation["summary"]
    return {"final_average_reward": r.final_average_reward,
            "mean_sse_pct": s["mean_steady_state_error_pct"], "terminations": s["terminations"]}


def main():
    from ray import tune  # noqa: WPS433

    from cefas.sweep import ensure_ray

    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--address", default=None)
    a = ap.parse_args()
    ensure_ray(a.address)  # ray.init() locally, or connect to a cluster
    space = {
        "actor_lr": tune.loguniform(1e-5, 1e-3),
        "critic_lr": tune.loguniform(1e-4, 1e-2),
        "discount": tune.uniform(0.95, 0.999),
        "seed": tune.randint(1, 1000),
        "episodes": a.episodes,
    }
    tuner = tune.Tuner(trainable, param_space=space,
                       tune_config=tune.TuneConfig(num_samples=a.samples, metric="final_average_reward",
                                                   mode="max"))
    results = tuner.fit()
    best = results.get_best_result()
    print("best config:", {k: v for k, v in best.config.items()})
    print("best result:", {k: best.metrics[k] for k in ("final_average_reward", "mean_sse_pct", "terminations")})


if __name__ == "__main__":
    main()
