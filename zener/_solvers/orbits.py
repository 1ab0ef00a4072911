"""What the periodic-orbit modules share (:mod:`zener.periodic`, :mod:`zener.hb`).

The single-harmonic start of a branch and the conversion of the C core's orbit
and branch records into NumPy arrays.
"""

from __future__ import annotations

import numpy as np

from .._analytic import single_harmonic
from . import binding
from .results import FOLD_MU_TOL

__all__ = [
    "harmonic_start",
    "point_fields",
    "orbit_arrays",
    "special_arrays",
    "start_frequency",
    "branch_arrays",
]


def harmonic_start(W, p, branch):
    """``(Z, psi)`` of the HBM solution ``z = Z cos(Omega tau + psi)``, NaN where absent.

    ``Z`` (length) and ``theta`` from eqs. 21-23, ``psi = phi + theta`` with
    ``phi = atan2(Omega, alpha)`` (Section 3.1); in a one-root region the only
    root serves as ``"lower"`` and ``"upper"``, ``"middle"`` is absent.
    """
    r = single_harmonic.response(W, p)
    n_roots = r.n_roots
    column = {
        "lower": np.zeros_like(n_roots),
        "middle": np.ones_like(n_roots),
        "upper": np.maximum(n_roots - 1, 0),
    }[branch]
    rows = np.arange(len(W))
    Z, theta = r.Z[rows, column], r.theta[rows, column]
    if branch == "middle":
        Z = np.where(n_roots == 3, Z, np.nan)
    return Z, np.arctan2(W, p.alpha) + theta


def point_fields(c_orbits, W, idx) -> dict:
    """A periodic result's per-point fields (as :func:`orbit_arrays`, with ``Omega = W``,
    ``steps`` and ``status``) from the C core's orbits of the points ``idx``, those that had a
    start; the others are ``no_branch``, their amplitudes NaN."""
    rec = np.zeros(len(W), dtype=binding.ORBIT)
    for name in ("X", "Z", "residual", "X_h", "Z_h", "mu_re", "mu_im", "y0"):
        rec[name] = np.nan
    rec["status"] = len(binding.STATUSES)  # the first code past the C core's: NO_BRANCH
    rec[idx] = binding.records(c_orbits, binding.ORBIT, len(idx))
    fields = orbit_arrays(rec)
    fields.update(
        Omega=W,
        steps=rec["steps"].astype(np.int64),
        status=binding.status_names(rec["status"], (binding.NO_BRANCH,)),
    )
    return fields


def orbit_arrays(rec):
    """Per-orbit arrays from a structured array of zener_orbit."""
    return dict(
        Omega=rec["Omega"].copy(),
        X=rec["X"].copy(),
        Z=rec["Z"].copy(),
        X_h=rec["X_h"].copy(),
        Z_h=rec["Z_h"].copy(),
        multipliers=rec["mu_re"] + 1j * rec["mu_im"],
        stable=rec["stable"] != 0,
        y0=rec["y0"].copy(),
        iterations=rec["iterations"].astype(np.int64),
        residual=rec["residual"].copy(),
    )


#: Special points whose critical multiplier is +1 (a fold of the branch, or a branch point).
FOLD_KINDS = ("fold", "turn", "cusp", "branch_point")


def mu_distance(kind, mu) -> np.ndarray:
    """Distance of each critical multiplier from where its kind puts it (+1 for folds,
    -1 for period doublings and pitchforks (the half-period map's multiplier), the unit
    circle for Neimark-Sacker points)."""
    kind, mu = np.asarray(kind), np.asarray(mu)
    return np.where(
        np.isin(kind, FOLD_KINDS),
        np.abs(mu - 1.0),
        np.where(
            np.isin(kind, ("period_doubling", "pitchfork")),
            np.abs(mu + 1.0),
            np.abs(np.abs(mu) - 1.0),
        ),
    )


def special_arrays(sp):
    """The fields of :class:`zener.periodic.SpecialPoints` from zener_special_point records."""
    kind = np.array(binding.SPECIAL_KINDS, dtype=object)[sp["kind"]].astype(str)
    mu = sp["mu_re"] + 1j * sp["mu_im"]
    distance = mu_distance(kind, mu)
    return dict(
        kind=kind,
        index=sp["index"].astype(np.int64),
        located=sp["located"] != 0,
        s=sp["s"].copy(),
        Omega=sp["Omega"].copy(),
        X=sp["X"].copy(),
        Z=sp["Z"].copy(),
        mu=mu,
        mu_distance=distance,
        suspect=np.isin(kind, FOLD_KINDS) & ~(distance <= FOLD_MU_TOL),
    )


def start_frequency(cont: dict, Omega_start, direction: str) -> float:
    """The first point's frequency of a continuation: ``Omega_start``, or the end of
    the checked range ``cont["Omega_range"]`` the trace starts from."""
    lo, hi = cont["Omega_range"]
    if Omega_start is None:
        return lo if direction == "up" else hi
    W0 = binding.frequency("Omega_start", Omega_start)
    if not lo <= W0 <= hi:
        raise ValueError(f"Omega_start must lie in Omega_range {cont['Omega_range']!r}, got {W0!r}")
    return W0


def _records(array, dt, count):
    """``count`` structs of a C array as a structured array (a copy; empty if none)."""
    if count == 0:
        return np.zeros(0, dtype=dt)
    return np.frombuffer(binding.ffi.buffer(array, count * dt.itemsize), dtype=dt).copy()


def branch_arrays(c_branch, rc, segments: bool = False) -> tuple[dict, dict]:
    """(fields of :class:`zener.periodic.Branch` but ``special``, fields of its
    ``SpecialPoints``) from a traced zener_branch and the trace's status ``rc``;
    ``segments``: with each point's shooting segments too."""
    pts = _records(c_branch.points, binding.BRANCH_POINT, c_branch.n_points)
    sp = _records(c_branch.special, binding.SPECIAL_POINT, c_branch.n_special)
    fields = dict(
        orbit_arrays(pts["orbit"]),
        s=pts["s"].copy(),
        dOmega_ds=pts["dOmega_ds"].copy(),
        status=str(binding.status_names(rc)),
    )
    if segments:
        fields["segments"] = pts["segments"].astype(np.int64)
    return fields, special_arrays(sp)
