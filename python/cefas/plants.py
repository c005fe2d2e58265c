"""The plants: the registry (``cefas_plant::registry``), the linear actuator, the static line and the dynamic
line, and open-loop simulation of any of them.

``names()`` lists the built-in plants; ``linear_model(name)`` is the model their controllers are designed
on; ``actuator(params)`` the actuator's voltage -> load-position model with parameters overriding table
3.2's; ``simulate(name, u, dt, params)`` steps the plant (``cefas_lti::Plant``) with the input held over each
sample. Parameters are dicts with the keys of the TOML parameter files (``default_params(kind)``).
"""

from __future__ import annotations

import json as _json
from typing import Any, Dict, List, Optional

import numpy as np

from . import _cefas
from .results import LinearModel, PlantInfo, Simulation


def entries() -> List[PlantInfo]:
    """Every built-in plant, in registry order."""
    return [PlantInfo(**d) for d in _json.loads(_cefas.plant_entries())]


def names() -> List[str]:
    """The names of the built-in plants."""
    return [e.name for e in entries()]


def info(name: str) -> PlantInfo:
    """One plant's registry entry (a :class:`cefas.PlantError` naming ``plant`` if unknown)."""
    for e in entries():
        if e.name == name:
            return e
    _cefas.plant_linear_model(name)  # raises the registry's error naming the known plants
    raise AssertionError("unreachable")


def linear_model(name: str) -> LinearModel:
    """The linear model controllers are designed on, about its operating point ``(u0, y0)``."""
    m, u0, y0, note = _cefas.plant_linear_model(name)
    return LinearModel(m, u0, y0, note)


def default_params(kind: str) -> Dict[str, Any]:
    """Default parameters: ``"line"`` (``[rolling]``, ``[actuator]``, ``[line]``), ``"actuator"`` or
    ``"dynamic_line"``."""
    return _json.loads(_cefas.plant_default_params(kind))


def actuator(params: Optional[Dict[str, float]] = None, reduced: bool = False):
    """The linear actuator, voltage -> load position (``cefas_plant::Actuator::ss_position``), a state-space
    :class:`cefas.LTI`; ``params`` override table 3.2's values (``ActuatorParams`` keys)."""
    return _cefas.actuator_model(None if params is None else _json.dumps(params), bool(reduced))


def simulate(name: str, u, dt: float, params: Optional[Dict[str, Any]] = None) -> Simulation:
    """Open-loop simulation of a registry plant: ``u`` ``(inputs, N)`` (or ``(N,)``) held over each sample of
    ``dt`` seconds; ``params`` override the line's or the dynamic line's defaults. ``t, y = simulate(...)``
    with ``N + 1`` samples from ``t = 0``."""
    u = np.asarray(u, dtype=float)
    if u.ndim == 1:
        u = u.reshape(1, -1)
    t, y, names_ = _cefas.plant_simulate(name, np.ascontiguousarray(u), float(dt),
                                         None if params is None else _json.dumps(params))
    return Simulation(t, y, list(names_))
