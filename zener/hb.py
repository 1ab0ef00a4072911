"""Multi-harmonic balance of eq. 18: periodic orbits as truncated Fourier series.

The relative displacement is sought as ``z/X0 = c_0 + sum_k a_k cos(k Omega tau) +
b_k sin(k Omega tau)`` over the odd harmonics ``k = 1, 3, ... <= H`` (default)
or, with ``full_basis``, the constant and every ``k = 1 ... H`` (``H`` is the
highest harmonic).  The C core (``csrc/hb.c``) balances each harmonic of eq. 18,
the cubic terms ``gamma (3 z^2 z' + alpha z^3) = gamma (d/dtau + alpha) z^3`` by
alternating frequency-time with at least ``4 H + 1`` samples per period (so the
projection of ``z^3`` on the harmonics is exact), solves by Newton with the
analytic Jacobian, and continues the balance through its folds with the same
pseudo-arclength driver as shooting (:func:`zener.periodic.continuation`).
Stability comes from the Floquet multipliers: the variational equations of eq. 18
are integrated over one period (GSL rk8pd, shooting's defaults) along the
trajectory from the balanced orbit's start ``y0``, and the monodromy's eigenvalues
taken (``csrc/flow.c``).  Near a fold the multiplier is sensitive to the
truncation: on the middle branch at ``Omega = 0.63`` (Fig. 18 (a)) it is 2e-4 off
the exact one at ``H = 9`` and 6e-8 at ``H = 15``.

``H = 1`` is the single-harmonic balance of eqs. 19-29 (:mod:`zener.hbm`); as
``H`` grows the orbit converges to the exact periodic one (:mod:`zener.periodic`).

References
----------
Eqs. 18 (the ODE) and 19-29 (the single-harmonic balance, here the start and the
``H = 1`` case) of the source paper.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from . import _binding, _checks, _orbits
from ._binding import ffi, lib
from .params import Params
from .periodic import (BRANCHES, DS, DS_MAX, DS_MIN, MAX_CAPACITY, MAX_POINTS, MAX_SPECIAL,
                       MAX_TURN, STATUSES, Branch, PeriodicResult, SpecialPoints)

__all__ = ["solve", "continuation", "HBResult", "H", "TOL", "MAX_ITER"]

#: Default highest harmonic.
H = 9
TOL = _binding.HB_DEFAULTS.tol   # Newton, on the largest scaled balance residual
MAX_ITER = _binding.HB_DEFAULTS.max_iter


@dataclass(frozen=True)
class HBResult(PeriodicResult):
    """Harmonic-balance orbits, one per frequency: :class:`zener.periodic.PeriodicResult`
    (``residual`` is the largest scaled balance residual, ``steps`` those of the
    stability integration) plus

    Attributes
    ----------
    coefficients : ndarray, shape (n, dim)
        Fourier coefficients of ``z/X0``: ``c_0`` first in the full basis, then
        ``a_k, b_k`` for each harmonic ``k`` ascending.
    """

    coefficients: np.ndarray = None


def _a1_index(full_basis: bool) -> int:
    return 1 if full_basis else 0


def _guesses(W, p, branch, guess, dim, full_basis):
    """Newton starts (n, dim): the single-harmonic root of the branch, or the caller's."""
    if guess is None:
        Z, psi = _orbits.harmonic_start(W, p, _checks.choice("branch", branch, BRANCHES))
        g = np.zeros((len(W), dim))
        j = _a1_index(full_basis)
        g[:, j] = Z / p.X0 * np.cos(psi)
        g[:, j + 1] = -Z / p.X0 * np.sin(psi)
        return g, branch
    g = _checks.real_array("guess", guess, "real numbers (Fourier coefficients)")
    if g.shape == (dim,):
        g = np.broadcast_to(g, (len(W), dim))
    if g.shape != (len(W), dim) or not np.all(np.isfinite(g)):
        raise ValueError(f"guess must be {dim} finite coefficients or an array of shape "
                         f"({len(W)}, {dim}), got shape {g.shape}")
    return np.ascontiguousarray(g, dtype=float), None


def solve(Omega, p: Params, H: int = H, branch: str = "lower", guess=None,
          full_basis: bool = False, samples=None, tol: float = TOL,
          max_iter: int = MAX_ITER) -> HBResult:
    """The periodic orbit of eq. 18 at each frequency by multi-harmonic balance.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0, at most 1e8), scalar or 1-D.
    p : Params
    H : int, optional
        Highest harmonic (at most 64 unknowns: ``H <= 63`` odd, ``H <= 31`` full).
    branch : {"lower", "middle", "upper"}, optional
        Single-harmonic branch (eqs. 21-24, :func:`zener.hbm.response`) whose
        closed-form root is the Newton start; ``"middle"`` gives ``"no_branch"``
        where only one root exists.
    guess : array_like, optional
        Start instead: the coefficients (see :class:`HBResult`), one set for all
        frequencies or shape ``(n, dim)``.
    full_basis : bool, optional
        The constant and all harmonics instead of the odd ones.
    samples : int, optional
        AFT samples per period, at least ``4 H + 1`` (the default).
    tol, max_iter : optional
        Newton stops once the largest scaled residual is ``<= tol``.

    Returns
    -------
    HBResult

    Raises
    ------
    ValueError
        For any bad argument, naming it and its value.

    References
    ----------
    Eqs. 18 and 19-29 of the source paper.
    """
    W = _binding.frequencies(Omega)
    p = _checks.params(p)
    settings, c_settings, dim = _binding.hb_settings(H, full_basis, samples, tol, max_iter)
    g, branch_used = _guesses(W, p, branch, guess, dim, settings["full_basis"])
    settings.update(branch=branch_used, guess_given=guess is not None)
    rec = np.zeros(len(W), dtype=_binding.ORBIT)
    coefficients = np.full((len(W), dim), np.nan)
    c_params = _binding.c_params(p)
    orbit = ffi.new("zener_orbit *")
    v_out = ffi.new("double[]", dim)
    start = time.perf_counter()
    for i in range(len(W)):
        if not np.all(np.isfinite(g[i])):
            for name in ("X", "Z", "residual", "X_h", "Z_h", "mu_re", "mu_im", "y0"):
                rec[name][i] = np.nan
            rec["Omega"][i] = W[i]
            rec["status"][i] = STATUSES.index("no_branch")
            continue
        lib.zener_hb_solve(c_params, c_settings, float(W[i]),
                           ffi.from_buffer("double[]", np.ascontiguousarray(g[i])), v_out, orbit)
        rec[i] = _binding.records(orbit, _binding.ORBIT, 1)[0]
        coefficients[i] = np.frombuffer(ffi.buffer(v_out), dtype=float, count=dim)
    wall = time.perf_counter() - start
    arrays = _orbits.orbit_arrays(rec)
    arrays["Omega"] = W
    return HBResult(**arrays, steps=rec["steps"].astype(np.int64),
                    status=_binding.status_names(rec["status"], STATUSES[-1:]),
                    branch=branch_used, params=p, settings=settings, wall_time=wall,
                    coefficients=coefficients)


def continuation(p: Params, Omega_range=(0.1, 100.0), H: int = H, Omega_start=None,
                 branch: str = "lower", guess=None, direction: str = "up",
                 ds: float = DS, ds_min: float = DS_MIN, ds_max: float = DS_MAX,
                 max_turn: float = MAX_TURN, max_points: int = MAX_POINTS,
                 max_special: int = MAX_SPECIAL,
                 full_basis: bool = False, samples=None, tol: float = TOL,
                 max_iter: int = MAX_ITER, progress: bool = False, cancel=None) -> Branch:
    """Trace the harmonic-balance response curve of eq. 18 through its folds.

    The pseudo-arclength driver of :func:`zener.periodic.continuation` on the
    balance residual in ``(coefficients, ln Omega)``.  Parameters as in
    :func:`zener.periodic.continuation` and :func:`solve`; ``Branch.s`` is the
    arclength in the coefficients of ``z/X0`` and ``ln Omega``.

    Returns
    -------
    zener.periodic.Branch

    References
    ----------
    Eqs. 18 and 19-29 of the source paper.
    """
    p = _checks.params(p)
    cont, c_cont = _binding.continuation_settings(Omega_range, direction, ds, ds_min, ds_max,
                                                  max_turn)
    W0 = _orbits.start_frequency(cont, Omega_start, direction)
    max_points = _checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    max_special = _checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    settings, c_settings, dim = _binding.hb_settings(H, full_basis, samples, tol, max_iter)
    g, branch_used = _guesses(np.array([W0]), p, branch, guess, dim, settings["full_basis"])
    if not np.all(np.isfinite(g)):
        raise ValueError(f"branch {branch!r} does not exist at Omega_start = {W0!r}")
    settings.update(cont, Omega_start=W0, branch=branch_used)
    c_branch, points, special = _binding.new_branch(max_points, max_special)
    c_params = _binding.c_params(p)
    c_guess = ffi.from_buffer("double[]", np.ascontiguousarray(g[0]))
    start = time.perf_counter()
    rc = _binding.run(lambda ctl: lib.zener_hb_continue(c_params, c_settings, c_cont, W0,
                                                        c_guess, c_branch, ctl),
                      max_points, progress, cancel, "hb continuation")
    wall = time.perf_counter() - start
    fields, specials = _orbits.branch_arrays(c_branch, points, special, rc)
    return Branch(**fields, special=SpecialPoints(**specials), params=p, settings=settings,
                  wall_time=wall)
