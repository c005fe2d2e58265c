"""The exception classes: every cefas crate's typed error as a Python exception naming the field.

The hierarchy has two axes. By crate: ``LtiError``, ``ControlError``, ``SysidError``, ``PlantError``,
``RlError``, ``ReportError`` (the ``cefas_thesis`` study and report). By kind: ``InputError`` (also a
``ValueError``: what the caller gave is wrong; ``.field`` names the argument, parameter or key),
``NumericalError`` (also an ``ArithmeticError``: a method failed; the message has its figures),
``UnsupportedError`` (also a ``NotImplementedError``), ``PlantFailure`` (the plant refused a state: a refused
bite, a closed gap, a melted strip) and ``CefasIOError`` (also an ``OSError``). A raised error is an instance
of one class of each axis, e.g. ``LtiInputError(LtiError, InputError)``, so ``except cefas.InputError`` and
``except cefas.LtiError`` both catch it. All derive from ``CefasError``.
"""

from __future__ import annotations

from typing import Dict, Optional, Tuple, Type


class CefasError(Exception):
    """Base of every cefas error. ``field``: what the error names (or None); ``crate``: which crate raised it;
    ``kind``: input, numerical, unsupported, plant or io."""

    crate: str = ""
    kind: str = ""

    def __init__(self, message: str, field: Optional[str] = None):
        super().__init__(message)
        self.message = message
        self.field = field

    def __reduce__(self):  # picklable across Ray workers
        return (make, (self.crate, self.kind, self.field, self.message))


class InputError(CefasError, ValueError):
    """What the caller gave is wrong (shape, value, unknown key); ``.field`` names it."""

    kind = "input"


class NumericalError(CefasError, ArithmeticError):
    """A numerical method failed (no stabilizing solution, no convergence, a singular matrix), with figures."""

    kind = "numerical"


class UnsupportedError(CefasError, NotImplementedError):
    """The operation is not defined for this model (e.g. margins of a MIMO model)."""

    kind = "unsupported"


class PlantFailure(CefasError):
    """A plant refused a state while it was simulated (bite refused, gap closed, strip melted, ...)."""

    kind = "plant"


class CefasIOError(CefasError, OSError):
    """A file could not be read or written (data files, checkpoints)."""

    kind = "io"


class LtiError(CefasError):
    """An error of cefas-lti (models, analysis, responses, matrix equations)."""

    crate = "lti"


class ControlError(CefasError):
    """An error of cefas-control (LQR, Kalman, LQG, PID)."""

    crate = "control"


class SysidError(CefasError):
    """An error of cefas-sysid (data, tfest, ARX, OE, N4SID)."""

    crate = "sysid"


class PlantError(CefasError):
    """An error of cefas-plant (parameters, the line, the dynamic line)."""

    crate = "plant"


class RlError(CefasError):
    """An error of cefas-rl (training configuration, policies, checkpoints)."""

    crate = "rl"


class ReportError(CefasError):
    """An error of cefas-thesis (the study's configurations, the report's scenario)."""

    crate = "thesis"


_CRATES: Dict[str, Type[CefasError]] = {
    c.crate: c for c in (LtiError, ControlError, SysidError, PlantError, RlError, ReportError)
}
_KINDS: Dict[str, Type[CefasError]] = {
    k.kind: k for k in (InputError, NumericalError, UnsupportedError, PlantFailure, CefasIOError)
}
_MADE: Dict[Tuple[str, str], Type[CefasError]] = {}


def error_class(crate: str, kind: str) -> Type[CefasError]:
    """The class raised for an error of ``crate`` and ``kind`` (e.g. ``LtiInputError``)."""
    key = (crate, kind)
    cls = _MADE.get(key)
    if cls is None:
        c = _CRATES.get(crate, CefasError)
        k = _KINDS.get(kind, NumericalError)
        if c is CefasError:  # the package's own checks (no crate): the kind's class alone
            _MADE[key] = k
            return k
        name = c.__name__.replace("Error", "") + k.__name__.replace("Cefas", "")
        cls = type(name, (c, k), {"__module__": "cefas", "crate": crate, "kind": kind})
        _MADE[key] = cls
    return cls


def make(crate: str, kind: str, field: Optional[str], message: str) -> CefasError:
    """The exception for a Rust error (called by the extension module)."""
    return error_class(crate, kind)(message, field)
