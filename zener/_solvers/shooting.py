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
state the caller gives; :func:`continuation` traces the curve; :func:`switch` traces the
branch that leaves one of its pitchforks (the asymmetric pair) or period doublings (the
period-2 branch), and :func:`mirror` maps such a branch onto its other half.

References
----------
Eqs. 18, 21-23 and 30-38 (stability, here exact rather than single-harmonic)
of the source paper.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from .._base import checks, params
from .._base.params import Params
from . import binding, branch_set, orbits
from .binding import ffi, lib
from .branch_set import MATCH_TOL, MAX_BRANCHES, N_STARTS, SWITCH_DEPTH, BranchSet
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
    switch_start,
)

__all__ = [
    "solve",
    "continuation",
    "switch",
    "mirror",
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
    segments="auto",
    progress: bool = False,
    cancel=None,
) -> Branch:
    """Trace the periodic response curve of eq. 18 through its folds.

    Pseudo-arclength continuation in ``(y0, ln Omega)``, ``y0 = (x, x', x'')``
    at ``tau = 0`` scaled to ``(x, x'/Omega, x''/Omega^2)/X0``: an Euler predictor
    along the unit tangent, a Newton corrector on the period map with the
    arclength condition, ``dphi_T/dOmega`` from the variational equations.
    Folds (``dOmega/ds = 0``, a multiplier at +1) are located by refining the
    sign change of the tangent's Omega component (where the orbit's symmetry does not change);
    symmetry-breaking pitchforks where the orbit's symmetry changes or ``det dF/dv``
    changes sign without a turn (then by Newton on the half-period map); period doubling
    (a real multiplier through -1) and Neimark-Sacker (a complex pair through
    ``|mu| = 1``) at the zero of their test function along the branch (see
    ``SpecialPoints``).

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
    segments : "auto" or int, optional
        Multiple shooting: each orbit as K segments of ``T/K``, each from its own start,
        matched end to start (``csrc/multishoot.c``); 1 is single shooting.  Where the
        largest multiplier is huge (1e7 a period on the middle branch at ``xi0 = 0.02``)
        single shooting's Newton stalls.  ``"auto"`` starts with single shooting (the
        same orbits as ever while the orbit is mildly unstable) and, once
        ``|mu|^(1/K)`` passes 30, goes on from that point with K chosen so that each
        segment grows by at most 10 (``Branch.segments`` says which per point); an
        integer in ``[1, 21]`` fixes K.  The multipliers are the eigenvalues of the
        product of the segments' monodromies.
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
    c_settings.segments = binding.segments(segments)
    settings.update(segments=segments if c_settings.segments == 0 else c_settings.segments)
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

    fields, specials = orbits.branch_arrays(c_branch, rc, segments=True)
    return Branch(
        **fields, special=SpecialPoints(**specials), params=p, settings=settings, wall_time=wall
    )


#: Special-point kinds :func:`switch` leaves from.
SWITCH_KINDS = ("pitchfork", "period_doubling")


def _settings_of(b: Branch):
    """Checked shooting settings (dict, C struct) of the branch ``b`` was traced with."""
    st = b.settings
    return binding.periodic_settings(
        st["method"],
        st["rtol"],
        st["atol"],
        st["tol"],
        st["max_iter"],
        st["steps_per_period"],
        st["escape_factor"],
        st["coordinates"],
    )


def _switched(b, name: str) -> str:
    """The kind ``b`` was switched at (a Branch of :func:`switch`), else a ValueError."""
    if not isinstance(b, Branch) or b.settings.get("switched_at") not in SWITCH_KINDS:
        raise ValueError(f"{name} must be a Branch returned by zener.periodic.switch")
    return b.settings["switched_at"]


def switch(
    branch: Branch,
    special: int,
    side: int = 1,
    Omega_range=None,
    max_points: int = MAX_POINTS,
    max_special: int = MAX_SPECIAL,
    progress: bool = False,
    cancel=None,
) -> Branch:
    """Trace the branch that leaves a pitchfork or a period doubling of ``branch``.

    At a pitchfork (``"pitchfork"``) the symmetric orbit loses its symmetry
    ``(z, tau) -> (-z, tau + T/2)`` and an asymmetric pair of orbits, mirror images of
    each other, branches off; at a period doubling (``"period_doubling"``) a branch of
    period-2 orbits (period ``2 T``) does.  The critical orbit is found again (Newton on
    the half-period or the period map with the multiplier condition, from the nearer
    branch point), then the new branch is traced from it along the critical eigenvector
    (the half-period map's for -1, the monodromy's for -1) in the direction ``side``,
    until it meets another branch (its last special point: a pitchfork, or the period
    doubling where a period-2 branch ends) or leaves the range: the asymmetric pair as
    :func:`continuation` traces (by multiple shooting where its multiplier is large), the
    period-2 branch by single shooting over ``2 T``.  Each half of the new branch is the
    other's image under the symmetry: :func:`mirror`.

    Parameters
    ----------
    branch : Branch
        From :func:`continuation` (or :func:`switch`: a period-2 branch's own points are
        not switched from, its special points are the period-1 branch's).
    special : int
        Index into ``branch.special`` of a ``"pitchfork"`` or ``"period_doubling"``.
    side : {1, -1}, optional
        Which half: along the eigenvector or against it.
    Omega_range : (float, float), optional
        Default: ``branch``'s.
    max_points, max_special, progress, cancel
        As in :func:`continuation`; the integration and continuation settings are
        ``branch``'s.

    Returns
    -------
    Branch
        Its ``settings`` say where it came from: ``switched_at`` (the kind),
        ``switched_Omega``, ``side``, and ``period`` (1 for the asymmetric pair, 2 for a
        period-2 branch: its ``X``, ``Z`` are the peaks over ``2 T``, ``multipliers``
        those of ``phi_T`` twice, ``X_h``/``Z_h`` the harmonics of Omega, ``y0`` its
        start).

    Raises
    ------
    ValueError
        For a branch not from shooting's continuation, an index out of range or of
        another kind, or a bad side, range or bound.
    """
    if not isinstance(branch, Branch) or branch.coefficients is not None:
        raise ValueError(
            "branch must be a Branch of zener.periodic.continuation (a harmonic balance "
            "branch switches by zener.hb.switch)"
        )
    if branch.settings.get("period", 1) != 1:
        raise ValueError("branch is a period-2 branch; switch from the period-1 branch")
    at = switch_start(
        branch,
        special,
        side,
        Omega_range,
        max_points,
        max_special,
        SWITCH_KINDS,
        "switch leaves from a pitchfork or a period doubling",
    )
    progress = checks.progress(progress)
    settings, c_settings = _settings_of(branch)
    settings.update(
        at.continuation,
        switched_at=at.kind,
        switched_Omega=at.Omega,
        side=side,
        period=1 if at.kind == "pitchfork" else 2,
    )

    c_branch = binding.new_branch(at.max_points, at.max_special)
    c_params = binding.c_params(branch.params)
    c_y0 = ffi.from_buffer("double[]", np.ascontiguousarray(branch.y0[at.index], dtype=float))
    c_kind = SPECIAL_KINDS.index(at.kind)
    start_time = time.perf_counter()
    rc = binding.run(
        lambda ctl: lib.zener_continue_switch(
            c_params, c_settings, at.c_continuation, c_kind, at.Omega, c_y0, side, c_branch, ctl
        ),
        at.max_points,
        progress,
        cancel,
        "switch",
    )
    wall = time.perf_counter() - start_time
    fields, specials = orbits.branch_arrays(c_branch, rc, segments=True)
    return Branch(
        **fields,
        special=SpecialPoints(**specials),
        params=branch.params,
        settings=settings,
        wall_time=wall,
    )


def mirror(branch: Branch) -> Branch:
    """The other half of a branch from :func:`switch`: each orbit's image under the symmetry.

    For the asymmetric pair of a pitchfork, the mirror image ``(z, tau) -> (-z, tau + T/2)``
    (the start ``-phi_{T/2}(y0)``); for a period-2 branch, the shift by one period (the
    start ``phi_T(y0)``).  Frequencies, peaks, harmonics' amplitudes, multipliers,
    stability and special points are the same; ``y0`` is mapped (one half or whole period
    integrated per point) and ``settings["side"]`` flipped.
    """
    kind = _switched(branch, "branch")
    st = branch.settings
    _, c_settings = _settings_of(branch)
    n = len(branch.Omega)
    W = np.ascontiguousarray(branch.Omega, dtype=float)
    y0 = np.ascontiguousarray(branch.y0, dtype=float)
    out = np.full((n, 3), np.nan)
    rc = lib.zener_orbit_image(
        binding.c_params(branch.params),
        c_settings,
        SPECIAL_KINDS.index(kind),
        n,
        ffi.from_buffer("double[]", W),
        ffi.from_buffer("double[]", y0),
        ffi.from_buffer("double[]", out),
    )
    if rc != 0 and np.any(np.isfinite(y0).all(axis=1) & ~np.isfinite(out).all(axis=1)):
        raise RuntimeError(
            f"mirror: a point's image could not be integrated ({binding.status_names(rc)})"
        )
    return dataclasses.replace(branch, y0=out, settings={**st, "side": -st["side"]})


def branches(
    p: Params,
    Omega_range=(0.1, 100.0),
    starts=N_STARTS,
    sweeps: bool = True,
    max_branches: int = MAX_BRANCHES,
    match_tol: float = MATCH_TOL,
    switch_depth: int = SWITCH_DEPTH,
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
    ``gamma = 0.05``) is found so, its folds with it.  Then, to ``switch_depth``, the
    branches born at their pitchforks and period doublings (:func:`switch`, each special
    point once, each branch as it is found): the asymmetric pairs (each with its
    :func:`mirror` image) and, on those, the period-2 branches.  A branch that closes on
    itself (an asymmetric pair and its mirror image joined at their pitchforks, as a start
    on one finds them) is traced once round.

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
    switch_depth : int, optional
        Depth of the tree of switched branches (``origins[k].depth``): 0 none, 1
        (default) the asymmetric pairs, 2 their period-2 branches too (on the X0 = 1.5
        case 4.7 s of CPU against 1.1 s for depth 1).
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

    def switch_at(b, i):
        return switch(b, i, max_points=max_points, max_special=max_special, cancel=cancel)

    settings.update({k: v for k, v in cont.items() if k != "direction"}, solver="shooting")
    return branch_set.find(
        branch_set.Solver(_harmonic_state, solve_starts, trace, switch_at, mirror),
        p,
        cont["Omega_range"],
        starts,
        sweeps,
        max_branches,
        match_tol,
        progress,
        cancel,
        settings,
        switch_depth,
    )
