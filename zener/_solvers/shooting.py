"""Periodic steady states of eq. 18 directly: shooting, Floquet stability, continuation.

For the forcing period ``T = 2 pi / Omega`` the steady state is a fixed point
of the period map, ``phi_T(y0) = y0`` with ``y0 = (z, z', z'')`` at ``tau = 0``.
The C core (``csrc/flow.c``, ``csrc/shoot.c``) finds it by Newton iteration,
the monodromy matrix ``dphi_T/dy0`` coming from the variational equations of
eq. 18 integrated alongside it (GSL, rk8pd by default).  The eigenvalues of
the monodromy are the Floquet multipliers: the orbit is stable when all lie
inside the unit circle; their product is ``exp(-alpha T)``.  Unlike a time
integration from rest, shooting finds the unstable (middle) branch as well,
and pseudo-arclength continuation in ``(y0, ln Omega)`` (``csrc/continue.c``)
traces a whole response curve through its folds, where a multiplier crosses
+1 and the jumps happen.

:func:`solve` starts each frequency from the single-harmonic balance solution
(eqs. 21-22, :func:`zener.hbm.response`) of the branch asked for, or from a
state the caller gives; :func:`continuation` traces the curve.

References
----------
Eqs. 18, 21-23 and 30-38 (stability, here exact rather than single-harmonic)
of the source paper.
"""

from __future__ import annotations

import time

import numpy as np

from .._base import checks, params
from .._base.params import Params
from . import binding, branch_set, orbits
from .binding import ffi, lib
from .branch_set import MATCH_TOL, MAX_BRANCHES, N_STARTS, BranchSet
from .results import (
    BRANCHES,
    DS,
    DS_LIMIT,
    DS_MAX,
    DS_MIN,
    FOLD_MU_TOL,
    MAX_CAPACITY,
    MAX_POINTS,
    MAX_SPECIAL,
    MAX_TURN,
    N_HARMONICS,
    SPECIAL_KINDS,
    STATUSES,
    Branch,
    PeriodicResult,
    SpecialPoints,
)

__all__ = [
    "solve",
    "continuation",
    "branches",
    "BranchSet",
    "PeriodicResult",
    "Branch",
    "SpecialPoints",
    "BRANCHES",
    "STATUSES",
    "SPECIAL_KINDS",
    "N_HARMONICS",
    "RTOL",
    "ATOL",
    "TOL",
    "MAX_ITER",
    "TOL_MIN",
    "MAX_ITER_MAX",
    "STEPS_PER_PERIOD",
    "STEPS_PER_PERIOD_MAX",
    "ESCAPE_FACTOR",
    "DS",
    "DS_MIN",
    "DS_MAX",
    "MAX_TURN",
    "MAX_POINTS",
    "MAX_SPECIAL",
    "MAX_CAPACITY",
    "DS_LIMIT",
    "FOLD_MU_TOL",
]

RTOL = binding.PERIODIC_DEFAULTS.rtol
ATOL = binding.PERIODIC_DEFAULTS.atol  # in units of X0
TOL = binding.PERIODIC_DEFAULTS.tol  # Newton, on max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|)
MAX_ITER = binding.PERIODIC_DEFAULTS.max_iter
STEPS_PER_PERIOD = binding.PERIODIC_DEFAULTS.steps_per_period
#: Smallest ``tol`` (double precision: rounding alone keeps the residual near 1e-16).
TOL_MIN = binding.NEWTON_TOL_MIN
#: Largest ``max_iter`` (a converging Newton needs tens of iterations).
MAX_ITER_MAX = binding.NEWTON_MAX_ITER
#: Largest ``steps_per_period``: the step budget of one period (more cannot fit in it).
STEPS_PER_PERIOD_MAX = binding.STEPS_PER_PERIOD_MAX
ESCAPE_FACTOR = binding.PERIODIC_DEFAULTS.escape_factor


def _harmonic_state(W, Z, psi):
    """``(z, z', z'')`` at ``tau = 0`` of ``z = Z cos(Omega tau + psi)``."""
    return np.stack([Z * np.cos(psi), -Z * W * np.sin(psi), -Z * W**2 * np.cos(psi)], axis=-1)


def _harmonic_guess(W, p, branch):
    """``(z, z', z'')`` at ``tau = 0`` (length units) of the HBM solution, NaN where absent."""
    return _harmonic_state(W, *orbits.harmonic_start(W, p, branch))


def _guesses(W, p, branch, y0):
    if y0 is None:
        return _harmonic_guess(W, p, checks.choice("branch", branch, BRANCHES)), branch
    g = checks.real_array("y0", y0, "real numbers (z, z', z'')")
    if g.shape == (3,):
        g = np.broadcast_to(g, (len(W), 3))
    if g.shape != (len(W), 3) or not np.all(np.isfinite(g)):
        raise ValueError(
            f"y0 must be three finite numbers (z, z', z'') or an array of shape "
            f"({len(W)}, 3), got shape {g.shape}"
        )
    return g, None


def solve(
    Omega,
    p: Params,
    branch: str = "lower",
    y0=None,
    method: str = "rk8pd",
    rtol: float = RTOL,
    atol: float = ATOL,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    steps_per_period: int = STEPS_PER_PERIOD,
    escape_factor: float = ESCAPE_FACTOR,
    coordinates: str = "absolute",
    progress: bool = False,
    cancel=None,
) -> PeriodicResult:
    """The T-periodic orbit of eq. 18 at each frequency, by shooting.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0, at most ``zener_omega_max()`` = 1e8, the
        C core's bound), scalar or 1-D; as many as fit the memory bound
        (``binding.ORBIT_POINT_BYTES`` each, :func:`zener._base.checks.memory`).
    p : Params
    branch : {"lower", "middle", "upper"}, optional
        Harmonic-balance branch (eqs. 21-24, ``Z`` ascending) whose solution is
        the Newton start.  Where only one branch exists ``"lower"`` and
        ``"upper"`` both take it and ``"middle"`` gives status ``"no_branch"``.
        It names the start, not the orbit found: in the jump region, where the
        single-harmonic balance is off by several per cent and its three-root
        range differs from the exact one, Newton may not converge or may land
        on another branch (compare ``X``); :func:`continuation` traces every
        branch there reliably.
    y0 : array_like, optional
        Start instead of the HBM guess: ``(z, z', z'')`` at ``tau = 0`` in
        length units, one for all frequencies or shape ``(n, 3)``.
    method : str, optional
        Stepper for eq. 18 and its variational equations: an explicit Runge-Kutta row of
        the C core's stepper table (``zener._solvers.binding.EXPLICIT_METHODS``; the
        variational equations have no Jacobian).
    rtol, atol : float, optional
        Step control over state and monodromy; ``atol`` is in units of X0
        times the size ``s_i`` of each component.
    tol : float, optional
        Newton stops once ``max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|) <= tol``
        (absolute for small orbits, relative for large ones), with the
        component sizes ``s_i = max(1, Omega)^(i - 2)`` for the absolute state
        ``(x, x', x'')/X0`` (``max(1, Omega)^i`` for ``(z, z', z'')/X0``): all
        O(1) below resonance, ``x ~ Omega^-2`` above it.  At least
        :data:`TOL_MIN` = 1e-15 (the double precision floor).
    max_iter : int, optional
        Newton iterations, at most :data:`MAX_ITER_MAX` = 1000; Newton also stops
        (``"not_converged"``) once its lowest residual has not decreased over 16
        accepted steps in a row.
    steps_per_period : int, optional
        The step is at most ``T / steps_per_period`` (dense-output accuracy of
        the peaks and harmonics); at most :data:`STEPS_PER_PERIOD_MAX`, the step
        budget of one period.
    escape_factor : float, optional
        As in :func:`zener.sweep`: a trial orbit past the softening barrier is
        escaped (Newton then halves its step).
    coordinates : {"absolute", "relative"}, optional
        State carried by the integrator, as in :func:`zener.sweep`.
    progress : bool, optional
        Show a tqdm progress bar.
    cancel : threading.Event, optional
        Setting it stops; unfinished points get status ``"cancelled"``.  Ctrl-C
        stops too (KeyboardInterrupt), within a fraction of a second.

    Returns
    -------
    PeriodicResult

    Raises
    ------
    ValueError
        For any bad argument, naming it and its value.

    References
    ----------
    Eqs. 18 (the ODE), 21-24 (the HBM start) and 30-38 (stability, here from
    the exact monodromy) of the source paper.
    """
    W = binding.frequencies(Omega, point_bytes=binding.ORBIT_POINT_BYTES)
    p = params.check(p)
    progress = checks.progress(progress)
    settings, c_settings = binding.periodic_settings(
        method, rtol, atol, tol, max_iter, steps_per_period, escape_factor, coordinates
    )
    guess, branch_used = _guesses(W, p, branch, y0)
    settings.update(branch=branch_used, y0_given=y0 is not None)
    run = np.all(np.isfinite(guess), axis=1)
    idx = np.flatnonzero(run)
    c_W = np.ascontiguousarray(W[idx])
    c_y0 = np.ascontiguousarray(guess[idx])
    c_orbits = ffi.new("zener_orbit[]", max(len(idx), 1))
    c_params = binding.c_params(p)
    start = time.perf_counter()
    if len(idx):
        binding.run(
            lambda ctl: lib.zener_shoot_many(
                c_params,
                c_settings,
                len(idx),
                ffi.from_buffer("double[]", c_W),
                ffi.from_buffer("double[]", c_y0),
                c_orbits,
                ctl,
            ),
            len(idx),
            progress,
            cancel,
            "shoot",
        )
    wall = time.perf_counter() - start
    return PeriodicResult(
        **orbits.point_fields(c_orbits, W, idx),
        branch=branch_used,
        params=p,
        settings=settings,
        wall_time=wall,
    )


def continuation(
    p: Params,
    Omega_range=(0.1, 100.0),
    Omega_start=None,
    branch: str = "lower",
    y0=None,
    direction: str = "up",
    ds: float = DS,
    ds_min: float = DS_MIN,
    ds_max: float = DS_MAX,
    max_turn: float = MAX_TURN,
    max_points: int = MAX_POINTS,
    max_special: int = MAX_SPECIAL,
    method: str = "rk8pd",
    rtol: float = RTOL,
    atol: float = ATOL,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    steps_per_period: int = STEPS_PER_PERIOD,
    escape_factor: float = ESCAPE_FACTOR,
    coordinates: str = "absolute",
    progress: bool = False,
    cancel=None,
) -> Branch:
    """Trace the periodic response curve of eq. 18 through its folds.

    Pseudo-arclength continuation in ``(y0, ln Omega)``, ``y0 = (x, x', x'')``
    at ``tau = 0`` scaled to ``(x, x'/Omega, x''/Omega^2)/X0``: an Euler predictor
    along the unit tangent, a Newton corrector on the period map with the
    arclength condition, ``dphi_T/dOmega`` from the variational equations.
    Folds (``dOmega/ds = 0``, a multiplier at +1) are located by refining the
    sign change of the tangent's Omega component; period doubling (a real
    multiplier through -1) and Neimark-Sacker (a complex pair through
    ``|mu| = 1``) are flagged between branch points.

    Parameters
    ----------
    p : Params
    Omega_range : (float, float), optional
        The curve is traced until Omega leaves this range; the last point lies
        on the bound.
    Omega_start : float, optional
        Frequency of the first point; default the end of the range the trace
        starts from (``Omega_range[0]`` for ``direction="up"``).
    branch, y0 :
        The first orbit's Newton start, as in :func:`solve`.
    direction : {"up", "down"}, optional
        Initial direction in Omega.
    ds, ds_min, ds_max : float, optional
        First, smallest and largest step in arclength (see ``Branch.s``); ``ds_max`` at
        most :data:`DS_LIMIT` (1: a longer step can cross a whole resonance, its folds
        with it, unseen).
    max_turn : float, optional
        A step is retried shorter when the tangent turns by more (radians).
    max_points, max_special : int, optional
        Most points and special points, each at most :data:`MAX_CAPACITY` (the memory
        follows the points traced, not these bounds).
    method, rtol, atol, tol, max_iter, steps_per_period, escape_factor, coordinates
        As in :func:`solve`.
    progress : bool, optional
        Show a tqdm bar counting branch points (the total is not known).
    cancel : threading.Event, optional

    Returns
    -------
    Branch

    Raises
    ------
    ValueError
        For any bad argument, naming it and its value.

    References
    ----------
    Eqs. 18 and 21-24 (HBM start) of the source paper; the folds are where
    eq. 38 predicts the jumps.
    """
    p = params.check(p)
    progress = checks.progress(progress)
    cont, c_cont = binding.continuation_settings(
        Omega_range, direction, ds, ds_min, ds_max, max_turn
    )
    W0 = orbits.start_frequency(cont, Omega_start, direction)
    max_points = checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    max_special = checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    settings, c_settings = binding.periodic_settings(
        method, rtol, atol, tol, max_iter, steps_per_period, escape_factor, coordinates
    )
    guess, branch_used = _guesses(np.array([W0]), p, branch, y0)
    if not np.all(np.isfinite(guess)):
        raise ValueError(f"branch {branch!r} does not exist at Omega_start = {W0!r}")
    settings.update(cont, Omega_start=W0, branch=branch_used)

    c_branch = binding.new_branch(max_points, max_special)
    c_params = binding.c_params(p)
    c_y0 = ffi.from_buffer("double[]", np.ascontiguousarray(guess[0]))
    start_time = time.perf_counter()
    rc = binding.run(
        lambda ctl: lib.zener_continue(c_params, c_settings, c_cont, W0, c_y0, c_branch, ctl),
        max_points,
        progress,
        cancel,
        "continuation",
    )
    wall = time.perf_counter() - start_time

    fields, specials = orbits.branch_arrays(c_branch, rc)
    return Branch(
        **fields, special=SpecialPoints(**specials), params=p, settings=settings, wall_time=wall
    )


def branches(
    p: Params,
    Omega_range=(0.1, 100.0),
    starts=N_STARTS,
    sweeps: bool = True,
    max_branches: int = MAX_BRANCHES,
    match_tol: float = MATCH_TOL,
    ds: float = DS,
    ds_min: float = DS_MIN,
    ds_max: float = DS_MAX,
    max_turn: float = MAX_TURN,
    max_points: int = MAX_POINTS,
    max_special: int = MAX_SPECIAL,
    method: str = "rk8pd",
    rtol: float = RTOL,
    atol: float = ATOL,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    steps_per_period: int = STEPS_PER_PERIOD,
    escape_factor: float = ESCAPE_FACTOR,
    coordinates: str = "absolute",
    progress: bool = False,
    cancel=None,
) -> BranchSet:
    """Every branch of periodic orbits of eq. 18 in a frequency range, without a start.

    Starts from every real root of the single-harmonic cubic (eqs. 21-24) at ``starts``
    log-spaced frequencies, and (``sweeps``) from a sweep from rest and the slow up and
    down sweeps (:func:`zener.sweep`, ``method="auto"``) on the same grid.  Each start is
    solved (:func:`solve`), tested against the branches already traced (interpolated at
    its Omega on each sheet between folds: ``Z`` and the scaled ``y0`` to ``match_tol``)
    and, if it lies on none, traced in both directions by :func:`continuation`.  An
    isolated branch (a detached resonance, as for hardening at ``N = 3``, ``xi0 = 0.1``,
    ``gamma = 0.05``) is found so, its folds with it.

    Parameters
    ----------
    p : Params
    Omega_range : (float, float), optional
        Range of the branches and of the starts.
    starts : int or array_like, optional
        Number of grid frequencies (at least 2; both ends included), or the frequencies.
    sweeps : bool, optional
        Also start from the sweep from rest and the two hysteresis sweeps.
    max_branches : int, optional
        Most branches traced (status ``"max_branches"`` when reached with starts left).
    match_tol : float, optional
        Relative tolerance of "on a branch already traced" (below 1).
    ds, ds_min, ds_max, max_turn, max_points, max_special
        Each branch's continuation, as in :func:`continuation`.
    method, rtol, atol, tol, max_iter, steps_per_period, escape_factor, coordinates
        As in :func:`solve`.
    progress : bool, optional
        Show a tqdm bar counting the starts tested.
    cancel : threading.Event, optional
        Setting it stops (status ``"cancelled"``, the branches traced so far kept);
        Ctrl-C stops too (KeyboardInterrupt).

    Returns
    -------
    BranchSet

    Raises
    ------
    ValueError
        For any bad argument, naming it and its value.

    References
    ----------
    Eqs. 18, 21-24 (the starts) and 30-38 (stability, here exact) of the source paper.
    """
    p = params.check(p)
    cont, _ = binding.continuation_settings(Omega_range, "up", ds, ds_min, ds_max, max_turn)
    checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    opts = dict(
        method=method,
        rtol=rtol,
        atol=atol,
        tol=tol,
        max_iter=max_iter,
        steps_per_period=steps_per_period,
        escape_factor=escape_factor,
        coordinates=coordinates,
    )
    settings, _ = binding.periodic_settings(*opts.values())
    cancel = checks.event("cancel", cancel)

    def solve_starts(W, y0):
        return solve(W, p, y0=y0, cancel=cancel, **opts)

    def trace(W0, y0, direction):
        return continuation(
            p,
            cont["Omega_range"],
            Omega_start=W0,
            y0=y0,
            direction=direction,
            ds=ds,
            ds_min=ds_min,
            ds_max=ds_max,
            max_turn=max_turn,
            max_points=max_points,
            max_special=max_special,
            cancel=cancel,
            **opts,
        )

    settings.update({k: v for k, v in cont.items() if k != "direction"}, solver="shooting")
    return branch_set.find(
        branch_set.Solver(_harmonic_state, solve_starts, trace),
        p,
        cont["Omega_range"],
        starts,
        sweeps,
        max_branches,
        match_tol,
        progress,
        cancel,
        settings,
    )
