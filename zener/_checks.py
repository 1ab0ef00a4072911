"""Argument checks of the public boundary, once for every module.

Each check returns the value in the form the caller computes with, or raises
ValueError with a message that names the parameter and the bad value, as
``scipy.integrate._ivp.common`` does for the solvers.  Nothing here knows any
physics.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["real", "positive", "positive_array", "frequencies", "integer", "choice",
           "params", "threads", "frequency_range", "damping"]


def real(name: str, value) -> float:
    """``value`` as a finite float."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return v


def positive(name: str, value) -> float:
    """``value`` as a finite float > 0."""
    v = real(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {v!r}")
    return v


def positive_array(name: str, value) -> np.ndarray:
    """``value`` as a float ndarray of any shape, every element finite and > 0."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be real numbers, got {value!r}") from None
    bad = ~np.isfinite(arr) | (arr <= 0.0)
    if np.any(bad):
        first = arr[bad].flat[0]
        raise ValueError(f"{name} must be finite and > 0, got {first!r}")
    return arr


def frequencies(value, name: str = "Omega") -> np.ndarray:
    """A scalar or 1-D array of frequencies as a contiguous, non-empty 1-D float array > 0."""
    try:
        W = np.array(value, dtype=np.float64, ndmin=1)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, got {value!r}") from None
    if W.ndim != 1:
        raise ValueError(f"{name} must be a scalar or 1-D array, got shape {W.shape}")
    if W.size == 0:
        raise ValueError(f"{name} must hold at least one frequency, got an empty array")
    bad = ~(np.isfinite(W) & (W > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name} must be finite and > 0, got {name}[{i}] = {W[i]!r}")
    return np.ascontiguousarray(W)


def integer(name: str, value, minimum: int) -> int:
    """``value`` as an int >= ``minimum`` (bools are not integers here)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def choice(name: str, value, options):
    """``value`` if it is one of ``options``."""
    if value not in options:
        listed = ", ".join(repr(o) if o is None else str(o) for o in options)
        raise ValueError(f"{name} must be one of {listed}; got {value!r}")
    return value


def params(p):
    """``p`` if it is a :class:`zener.Params`."""
    from .params import Params  # params.py builds on this module
    if not isinstance(p, Params):
        raise ValueError(f"p must be a zener.Params, got {type(p).__name__}")
    return p


def threads(value) -> int:
    """Worker threads: a positive int, or None for every online core (0 for the C core)."""
    if value is None:
        return 0
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"threads must be a positive integer or None, got {value!r}")
    return int(value)


def frequency_range(value, name: str = "Omega_range") -> tuple[float, float]:
    """Two increasing frequencies ``(Omega_min, Omega_max)``, both > 0."""
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be two numbers (Omega_min, Omega_max), "
                         f"got {value!r}") from None
    lo = positive(f"{name}[0]", lo)
    hi = positive(f"{name}[1]", hi)
    if hi <= lo:
        raise ValueError(f"{name} must be increasing, got {value!r}")
    return lo, hi


def damping(p, xi0) -> np.ndarray | float:
    """The damping ratio to evaluate at: ``p.xi0``, or ``xi0`` (array_like, > 0) when given.

    The one way every analytic function scans damping: ``f(Omega, p, xi0=...)``
    broadcasts ``xi0`` against ``Omega`` as NumPy does.
    """
    if xi0 is None:
        return params(p).xi0
    params(p)
    return positive_array("xi0", xi0)
