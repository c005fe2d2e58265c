"""cefas.sweep on a local Ray instance gives the same results, in the same order, as the same work run
sequentially in this process: a Monte Carlo over 16 actuator-parameter samples and a 4-trial DDPG seed sweep."""

import numpy as np
import pytest

import cefas
from cefas.sweep import seeded_samples

ray = pytest.importorskip("ray")

NOMINAL = {
    "load_mass_kg": 2000.0,
    "screw_stiffness_n_per_m": 1.8e5,
    "screw_damping_n_s_per_m": 1.2e3,
    "resistance_ohm": 2.2,
}

# the smallest training that exercises everything: 3 episodes of up to 200 steps with updates, tiny networks
TINY = {
    "agent": {"actor_hidden": [8], "critic_state_hidden": [8], "critic_common": 8, "minibatch": 16,
              "buffer_length": 1000, "learning_starts": 16},
    "env": {"final_time": 20.0},
    "train": {"max_episodes": 3, "eval_every": 0, "eval_references": 2},
}


def monte_carlo(params):
    """One Monte Carlo sample: the actuator with these parameters, its poles and the closed position loop's
    step characteristics under a proportional gain."""
    g = cefas.plants.actuator(params)
    cl = cefas.feedback(g * 20.0, 1)
    info = cefas.stepinfo(cl)
    p = cefas.poles(g)
    return {"poles": np.sort_complex(p), "rise_time": info.rise_time, "overshoot": info.overshoot,
            "dcgain": cefas.dcgain(cl)}


def train_seed(seed):
    r = cefas.train("tf21_sys", seed=seed, config=TINY, eval_references=2)
    return {"seed": seed, "weights": r.weights_checksum, "rewards": r.rewards,
            "iae": r.evaluation["summary"]["mean_iae"]}


@pytest.fixture(scope="module")
def local_ray():
    from cefas.sweep import ensure_ray

    ensure_ray(num_cpus=2)
    yield ray
    ray.shutdown()


def same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(np.asarray(a[k]), np.asarray(b[k]), err_msg=k)


def test_monte_carlo_on_ray_equals_sequential(local_ray):
    params = seeded_samples(16, seed=7, nominal=NOMINAL, spread=0.2)
    seq = [monte_carlo(p) for p in params]
    res = cefas.sweep(monte_carlo, params, backend="ray")
    assert len(res) == 16 and res.params == params
    for a, b in zip(res, seq):
        same(a, b)
    loc = cefas.sweep(monte_carlo, params, backend="local")
    for a, b in zip(loc, seq):
        same(a, b)
    rows = res.table()
    assert len(rows) == 16 and "param.load_mass_kg" in rows[0] and "rise_time" in rows[0]
    # the samples differ, so the results do
    assert len({r["rise_time"] for r in rows}) > 1


def test_ddpg_seed_sweep_on_ray_equals_sequential(local_ray):
    seeds = [1, 2, 3, 4]
    seq = [train_seed(s) for s in seeds]
    res = cefas.sweep(train_seed, seeds, backend="ray")
    assert [r["seed"] for r in res] == seeds
    for a, b in zip(res, seq):
        same(a, b)
    assert len({r["weights"] for r in res}) == 4  # different seeds, different agents


def test_errors_cross_ray_with_their_class(local_ray):
    def bad(p):
        return cefas.plants.actuator({"load_mass_kg": p})

    with pytest.raises(cefas.InputError) as e:
        cefas.sweep(bad, [1.0, -1.0], backend="ray")
    assert "load_mass_kg" in e.value.field


def test_unknown_backend_is_refused():
    with pytest.raises(cefas.InputError) as e:
        cefas.sweep(lambda p: p, [1], backend="dask")
    assert e.value.field == "backend"
