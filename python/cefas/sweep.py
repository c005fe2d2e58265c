"""``cefas.sweep``: one function over many parameter sets, locally or on Ray.

The work that outgrows one machine (Monte Carlo over plant parameters, seeds and hyperparameters of
``cefas.train``, identification over many data sets) is a function of one parameter set. ``sweep`` runs it
for every set, in one process (``backend="local"``) or as Ray tasks (``backend="ray"``: ``ray.init()`` on
this machine by default, ``address=`` a running cluster, e.g. ``"auto"`` or ``"ray://head:10001"``), and
returns one result per parameter set in the order given. Every cefas function is deterministic for given
inputs and seeds, so the same parameter sets give the same results on either backend (the tests check it).

Ray Tune is the tool for adaptive hyperparameter search: ``examples/python/tune_ddpg.py``.
"""

from __future__ import annotations

import dataclasses
import sys
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence

import numpy as np


class SweepResult(list):
    """The results, one per parameter set and in their order (a ``list``), with the parameter sets in
    ``.params`` and the whole sweep as one table (``table()``: one row per set, the parameters' keys prefixed
    ``param.``; ``to_pandas()`` the same as a DataFrame)."""

    def __init__(self, results: Iterable[Any], params: Sequence[Any], backend: str):
        super().__init__(results)
        self.params = list(params)
        self.backend = backend

    def table(self) -> List[Dict[str, Any]]:
        rows = []
        for p, r in zip(self.params, self):
            row: Dict[str, Any] = {}
            row.update(_flatten("param", p))
            row.update(_flatten(None, r))
            rows.append(row)
        return rows

    def to_pandas(self):
        import pandas as pd  # lazy

        return pd.DataFrame(self.table())


def _flatten(prefix: Optional[str], v: Any) -> Dict[str, Any]:
    """Scalars and small arrays of a result or parameter set as columns."""
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        v = {f.name: getattr(v, f.name) for f in dataclasses.fields(v)}
    if isinstance(v, dict):
        out: Dict[str, Any] = {}
        for k, x in v.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            if isinstance(x, dict) or (dataclasses.is_dataclass(x) and not isinstance(x, type)):
                out.update(_flatten(key, x))
            else:
                out[key] = x
        return out
    return {prefix or "result": v}


def _ray():
    try:
        import ray  # noqa: WPS433 (optional dependency)
    except ImportError as e:
        raise ImportError('backend="ray" needs Ray: pip install "cefas[ray]" (or pip install ray)') from e
    return ray


def ensure_ray(address: Optional[str] = None, num_cpus: Optional[int] = None, **init_kwargs):
    """Starts Ray once: ``ray.init()`` on this machine (``num_cpus`` of it) or connects to ``address``."""
    ray = _ray()
    if not ray.is_initialized():
        kw = dict(include_dashboard=False, log_to_driver=False)
        kw.update(init_kwargs)
        if address is not None:
            ray.init(address=address, **kw)
        else:
            ray.init(num_cpus=num_cpus, **kw)
    return ray


def sweep(fn: Callable[[Any], Any], params: Iterable[Any], backend: str = "local",
          address: Optional[str] = None, num_cpus: Optional[int] = None, task_cpus: float = 1,
          **ray_init_kwargs) -> SweepResult:
    """Runs ``fn(p)`` for every parameter set ``p`` of ``params``: ``backend="local"`` in this process, in
    order; ``backend="ray"`` as Ray tasks (``task_cpus`` CPUs each) on the local Ray instance (started with
    ``ray.init()`` if none is running) or on the cluster at ``address``. Returns a :class:`SweepResult`, one
    result per parameter set in order; an exception in a task is raised here (cefas' own exceptions keep
    their class and ``.field``)."""
    params = list(params)
    if backend == "local":
        return SweepResult([fn(p) for p in params], params, backend)
    if backend != "ray":
        from ._errors import make

        raise make("py", "input", "backend", f"invalid backend = {backend!r}: 'local' or 'ray'")
    ray = ensure_ray(address, num_cpus, **ray_init_kwargs)
    mod = getattr(fn, "__module__", None)
    if mod and mod != "__main__" and not mod.startswith(("cefas", "ray")) and mod in sys.modules:
        # ship the function's module by value: a test or example module is not importable on the workers
        ray.cloudpickle.register_pickle_by_value(sys.modules[mod])
    task = ray.remote(num_cpus=task_cpus)(fn)
    refs = [task.remote(p) for p in params]
    return SweepResult(ray.get(refs), params, backend)


def seeded_samples(n: int, seed: int, nominal: Dict[str, float], spread: float) -> List[Dict[str, float]]:
    """``n`` parameter sets, each nominal value scaled by an independent uniform factor in ``[1 - spread,
    1 + spread]`` (numpy ``default_rng(seed)``): a reproducible Monte Carlo design."""
    rng = np.random.default_rng(seed)
    keys = sorted(nominal)
    out = []
    for _ in range(n):
        f = rng.uniform(1.0 - spread, 1.0 + spread, size=len(keys))
        out.append({k: float(nominal[k] * fk) for k, fk in zip(keys, f)})
    return out
