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
Stability comes from the Floquet multipliers of the balanced orbit: the
variational equations of eq. 18 are integrated along the series itself (DOP853,
the engine's own, over half a period in the odd basis, whose orbits have
``z(tau + T/2) = -z(tau)``, in the state ``(z, z', u)``, ``u = z'' + z + g z^3 -
Omega^2 cos``, where their Jacobian varies in one entry) and the monodromy's
eigenvalues taken; the tests check them against Hill's method (the eigenvalues of
the Fourier matrix of the same equations), Liouville's identity, and shooting's
(:mod:`zener.periodic`) at ``H = 15`` to 1e-8.  At a fold of the balance a multiplier is
then +1 up to the truncation (5e-7 at ``H = 9`` on Fig. 18 (a)).  At low ``H``
these are the multipliers of a poor orbit: along a one-harmonic orbit they are far
off and do not reach +1 at its folds (Fig. 18 (a): 0.957 and 0.004); the paper's
single-harmonic stability is eq. 38 (:mod:`zener.stability`).  Use ``H >= 7`` (or
``"auto"``) where stability matters.

Odd harmonics hold only symmetric orbits, ``z(tau + T/2) = -z(tau)``; at a pitchfork,
where such an orbit loses that symmetry, :func:`switch` traces the asymmetric pair born
there in the full basis and :func:`mirror` gives its other half (the even harmonics
negated).  At a period doubling :func:`switch` traces the period-2 branch in harmonics of
``Omega / 2`` (``settings["period"]`` 2, ``2 H`` of them) and :func:`mirror` gives its
shift by one period (the odd harmonics negated).

``H="auto"`` raises ``H`` through :data:`H_AUTO` until the highest retained
harmonic and the change of the result from the previous ``H`` are both below
``auto_tol``, and records the estimate it stopped at in ``settings["auto"]``.

``H = 1`` is the single-harmonic balance of eqs. 19-29 (:mod:`zener.hbm`); as
``H`` grows the orbit converges to the exact periodic one (:mod:`zener.periodic`).

References
----------
Eqs. 18 (the ODE) and 19-29 (the single-harmonic balance, here the start and the
``H = 1`` case) of the source paper.
"""

from __future__ import annotations

import dataclasses
import time
import warnings

import numpy as np

from .._base import checks, params
from .._base.params import Params
from . import binding, branch_set, orbits
from .binding import ffi, lib
from .branch_set import MATCH_TOL, MAX_BRANCHES, N_STARTS, SWITCH_DEPTH, BranchSet
from .results import (
    BRANCHES,
    DS,
    DS_MAX,
    DS_MIN,
    FOLD_MU_TOL,  # noqa: F401 (zener.hb re-exports it; shooting's fold test)
    MAX_CAPACITY,
    MAX_POINTS,
    MAX_SPECIAL,
    MAX_TURN,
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
    "branches",
    "switch",
    "mirror",
    "HBResult",
    "H",
    "H_AUTO",
    "AUTO_TOL",
    "TOL",
    "MAX_ITER",
    "TOL_MIN",
    "MAX_ITER_MAX",
    "STATUSES",
    "BALANCE_FOLD_MU_TOL",
]

#: Default highest harmonic.
H = 9
#: The highest harmonics ``H="auto"`` tries, in order (odd: the odd basis gains a harmonic
#: at each).
H_AUTO = (1, 3, 5, 7, 9, 11, 13, 15, 19, 23, 27, 31, 39, 47, 55, 63)
#: ``H="auto"`` stops once the highest harmonic's amplitude relative to the peak of
#: ``z`` and the relative change of the result are below this.
AUTO_TOL = 1e-8
TOL = binding.HB_DEFAULTS.tol  # Newton, on the largest scaled balance residual
MAX_ITER = binding.HB_DEFAULTS.max_iter
#: Smallest ``tol`` (double precision: rounding alone keeps the residual near 1e-16).
TOL_MIN = binding.NEWTON_TOL_MIN
#: Largest ``max_iter`` (a converging Newton needs tens of iterations).
MAX_ITER_MAX = binding.NEWTON_MAX_ITER
#: A fold of the balance is ``suspect`` (not converged in the harmonics there) when its
#: critical multiplier is further than this from +1 (the balance's own test, tighter than
#: :data:`FOLD_MU_TOL`): at a fold of the exact orbit a multiplier is +1, and a balance
#: whose fold is right to 1e-9 gets it to 5e-7 or better (Fig. 18 (a), H = 9: 4.9e-7 and
#: 6e-11), while ``Params(3, 0.02, -0.1)``'s jump-down fold near 0.2505 is 1.0 off at
#: H = 9, 0.81 at H = 21 and 3e-5 at H = 31.
BALANCE_FOLD_MU_TOL = 1e-6


@dataclasses.dataclass(frozen=True)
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

    coefficients: np.ndarray | None = None


def _a1_index(full_basis: bool) -> int:
    return 1 if full_basis else 0


def _guesses(W, p, branch, guess, dim, full_basis):
    """Newton starts (n, dim): the single-harmonic root of the branch, or the caller's."""
    if guess is None:
        Z, psi = orbits.harmonic_start(W, p, checks.choice("branch", branch, BRANCHES))
        g = np.zeros((len(W), dim))
        j = _a1_index(full_basis)
        g[:, j] = Z / p.X0 * np.cos(psi)
        g[:, j + 1] = -Z / p.X0 * np.sin(psi)
        return g, branch
    g = checks.real_array("guess", guess, "real numbers (Fourier coefficients)")
    if g.shape == (dim,):
        g = np.broadcast_to(g, (len(W), dim))
    rows_ok = g.ndim == 2 and np.all(np.isfinite(g) | np.isnan(g).all(axis=-1, keepdims=True))
    if g.shape != (len(W), dim) or not rows_ok:
        raise ValueError(
            f"guess must be {dim} finite coefficients or an array of shape "
            f"({len(W)}, {dim}) of finite rows (or rows of NaN: no start), "
            f"got shape {g.shape}"
        )
    return np.ascontiguousarray(g, dtype=float), None


def _auto_check(H_arg, guess, samples, tol, auto_tol):
    """auto_tol checked when H is "auto" (which takes no guess or samples)."""
    if not (isinstance(H_arg, str) and H_arg == "auto"):
        return None
    if guess is not None or samples is not None:
        raise ValueError(
            'H="auto" chooses the start and the samples itself: give no guess and no samples'
        )
    auto_tol = checks.positive("auto_tol", auto_tol)
    if auto_tol < checks.positive("tol", tol):
        raise ValueError(
            f"auto_tol = {auto_tol!r} is below Newton's tol = {tol!r}, which "
            f"bounds what the change of a harmonic can show"
        )
    return auto_tol


def _auto(run, estimate, full_basis, auto_tol, hopeless=None):
    """Results of run(H) for H in H_AUTO (within the basis) until estimate(previous,
    result) <= auto_tol, or at once if hopeless(result) (no higher H can do better);
    the last one, with settings["auto"] saying how it stopped."""
    H_max = 31 if full_basis else 63
    tried, previous, est = [], None, np.inf
    for H_try in [h for h in H_AUTO if h <= H_max]:
        result = run(H_try)
        tried.append(H_try)
        if hopeless is not None and hopeless(result):
            result.settings["auto"] = dict(
                tol=auto_tol, estimate=float(est), H_tried=tried, converged=False
            )
            if np.any(result.status != binding.NO_BRANCH):  # else the statuses say it all
                warnings.warn(
                    f'H="auto" stopped at H = {H_try}: no point solved there, and each '
                    f"higher H starts from its solutions (statuses: {result.counts()})",
                    RuntimeWarning,
                    stacklevel=3,
                )
            return result
        if previous is not None:
            est = estimate(previous, result)
            if est <= auto_tol:
                break
        previous = result
    converged = bool(est <= auto_tol)
    if not converged:
        warnings.warn(
            f'H="auto" stopped at H = {tried[-1]} with the estimate {est:.3g} above '
            f"auto_tol = {auto_tol:g}",
            RuntimeWarning,
            stacklevel=3,
        )
    result.settings["auto"] = dict(
        tol=auto_tol, estimate=float(est), H_tried=tried, converged=converged
    )
    return result


def _relative_change(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.abs(b - a) / np.maximum(np.abs(a), np.finfo(float).tiny)


def _highest_harmonic(coefficients, Z):
    """Amplitude of the highest retained harmonic relative to the peak of z."""
    return np.hypot(coefficients[:, -2], coefficients[:, -1]) / Z


def _solve_estimate(previous, result):
    """Largest of the highest harmonic and the change of X, Z and the largest multiplier,
    over the points the previous H solved (inf if one of them is lost)."""
    was = previous.ok
    if not was.any() or not np.all(result.ok[was]):
        return np.inf
    mu_p, mu = previous.multipliers[was, 0], result.multipliers[was, 0]
    return float(
        max(
            np.max(_highest_harmonic(result.coefficients[was], result.Z[was])),
            np.max(_relative_change(previous.X[was], result.X[was])),
            np.max(_relative_change(previous.Z[was], result.Z[was])),
            np.max(np.abs(mu - mu_p) / np.maximum(1.0, np.abs(mu_p))),
        )
    )


def _branch_estimate(previous, result):
    """Largest of the highest harmonic along the curve and the change of its folds
    (Omega and X) and of its peak X (inf if a fold appears or vanishes, or is suspect:
    its multiplier further than BALANCE_FOLD_MU_TOL from +1)."""
    if result.status != "ok" or len(result.folds.Omega) != len(previous.folds.Omega):
        return np.inf
    if np.any(result.folds.suspect):
        return np.inf
    changes = [
        _relative_change(previous.folds.Omega, result.folds.Omega),
        _relative_change(previous.folds.X, result.folds.X),
        _relative_change(np.max(previous.X), np.max(result.X)),
    ]
    tail = _highest_harmonic(result.coefficients, result.Z)
    return float(max(np.max(tail), *(np.max(c, initial=0.0) for c in changes)))


def solve(
    Omega,
    p: Params,
    H: int = H,
    branch: str = "lower",
    guess=None,
    full_basis: bool = False,
    samples=None,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    auto_tol: float = AUTO_TOL,
    progress: bool = False,
    cancel=None,
) -> HBResult:
    """The periodic orbit of eq. 18 at each frequency by multi-harmonic balance.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0, at most 1e8), scalar or 1-D.
    p : Params
    H : int or "auto", optional
        Highest harmonic (at most 64 unknowns: ``H <= 63`` odd, ``H <= 31`` full).
        ``"auto"``: each ``H`` of :data:`H_AUTO` in turn, each started from the
        previous one's solution, until the highest harmonic (relative to the peak
        of ``z``) and the change of X, Z and the largest multiplier at every point
        are at most ``auto_tol``; ``settings["H"]`` is the ``H`` it stopped at and
        ``settings["auto"]`` holds the estimate, the ``H`` tried and whether it
        converged (a RuntimeWarning if not; none, and no higher ``H`` tried, when no
        point is solved at all, e.g. every status ``"no_branch"``).
    branch : {"lower", "middle", "upper"}, optional
        Single-harmonic branch (eqs. 21-24, :func:`zener.hbm.response`) whose
        closed-form root is the Newton start; ``"middle"`` gives ``"no_branch"``
        where only one root exists.
    guess : array_like, optional
        Start instead: the coefficients (see :class:`HBResult`), one set for all
        frequencies or shape ``(n, dim)``; a row of NaN is no start (``"no_branch"``).
    full_basis : bool, optional
        The constant and all harmonics instead of the odd ones.
    samples : int, optional
        AFT samples per period, at least ``4 H + 1`` (the default).
    tol, max_iter : optional
        Newton stops once the largest scaled residual is ``<= tol``
        (``tol >= TOL_MIN`` = 1e-15, the double precision floor), after
        ``max_iter`` iterations (at most :data:`MAX_ITER_MAX` = 1000), or once the
        residual has not decreased over 16 iterations in a row (``"not_converged"``).
    auto_tol : float, optional
        The tolerance of ``H="auto"``.
    progress : bool, optional
        Show a tqdm progress bar.
    cancel : threading.Event, optional
        Setting it stops; unfinished points get status ``"cancelled"``.  Ctrl-C
        stops too (KeyboardInterrupt), within a fraction of a second.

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
    progress = checks.progress(progress)
    cancel = checks.event("cancel", cancel)
    auto_tol = _auto_check(H, guess, samples, tol, auto_tol)
    if auto_tol is not None:
        W = binding.frequencies(Omega)
        last = [None]

        def run(H_try):
            start = None
            if last[0] is not None:  # the previous solution, the new harmonics zero
                start = np.zeros(
                    (len(W), binding.hb_settings(H_try, full_basis, None, tol, max_iter)[2])
                )
                start[:, : last[0].coefficients.shape[1]] = last[0].coefficients
                start[~last[0].ok] = np.nan
            r = solve(
                W,
                p,
                H_try,
                branch,
                start,
                full_basis,
                None,
                tol,
                max_iter,
                progress=progress,
                cancel=cancel,
            )
            last[0] = dataclasses.replace(  # the start is auto's, not the caller's guess
                r, branch=branch, settings={**r.settings, "branch": branch, "guess_given": False}
            )
            return last[0]

        # each H starts from the last one's solutions: once none is left, none comes back
        return _auto(run, _solve_estimate, full_basis, auto_tol, lambda r: not r.ok.any())
    W = binding.frequencies(Omega)
    p = params.check(p)
    settings, c_settings, dim = binding.hb_settings(H, full_basis, samples, tol, max_iter)
    checks.memory("Omega", len(W), binding.ORBIT_POINT_BYTES + 16 * dim, "frequencies")
    g, branch_used = _guesses(W, p, branch, guess, dim, settings["full_basis"])
    settings.update(branch=branch_used, guess_given=guess is not None)
    idx = np.flatnonzero(np.all(np.isfinite(g), axis=1))  # rows of NaN: no start
    c_W = np.ascontiguousarray(W[idx])
    c_guess = np.ascontiguousarray(g[idx], dtype=float)
    c_coefficients = np.full((max(len(idx), 1), dim), np.nan)
    c_orbits = ffi.new("zener_orbit[]", max(len(idx), 1))
    c_params = binding.c_params(p)
    start = time.perf_counter()
    if len(idx):
        binding.run(
            lambda ctl: lib.zener_hb_solve_many(
                c_params,
                c_settings,
                len(idx),
                ffi.from_buffer("double[]", c_W),
                ffi.from_buffer("double[]", c_guess),
                ffi.from_buffer("double[]", c_coefficients),
                c_orbits,
                ctl,
            ),
            len(idx),
            progress,
            cancel,
            "hb",
        )
    wall = time.perf_counter() - start
    coefficients = np.full((len(W), dim), np.nan)
    coefficients[idx] = c_coefficients[: len(idx)]
    return HBResult(
        **orbits.point_fields(c_orbits, W, idx),
        branch=branch_used,
        params=p,
        settings=settings,
        wall_time=wall,
        coefficients=coefficients,
    )


def continuation(
    p: Params,
    Omega_range=(0.1, 100.0),
    H: int = H,
    Omega_start=None,
    branch: str = "lower",
    guess=None,
    direction: str = "up",
    ds: float = DS,
    ds_min: float = DS_MIN,
    ds_max: float = DS_MAX,
    max_turn: float = MAX_TURN,
    max_points: int = MAX_POINTS,
    max_special: int = MAX_SPECIAL,
    full_basis: bool = False,
    samples=None,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    progress: bool = False,
    cancel=None,
    auto_tol: float = AUTO_TOL,
) -> Branch:
    """Trace the harmonic-balance response curve of eq. 18 through its folds.

    The pseudo-arclength driver of :func:`zener.periodic.continuation` on the
    balance residual in ``(coefficients, ln Omega)``.  Parameters as in
    :func:`zener.periodic.continuation` and :func:`solve`; ``Branch.s`` is the
    arclength in the coefficients of ``z/X0`` and ``ln Omega``, and
    ``Branch.coefficients`` holds each point's.  ``H="auto"`` traces the curve at
    each ``H`` of :data:`H_AUTO` until the highest harmonic along it and the change
    of its folds (Omega and X) and of its peak X are at most ``auto_tol`` and no fold
    is suspect (``settings["auto"]`` as in :func:`solve`).  A fold whose multiplier is
    further than :data:`BALANCE_FOLD_MU_TOL` (1e-6) from +1 is ``suspect``
    (``Branch.folds.suspect``): the balance is not converged there (the ``H``
    harmonics do not resolve the orbit, so its place and the multipliers near it are
    not to be trusted), and a RuntimeWarning says to raise ``H``.

    Returns
    -------
    zener.periodic.Branch

    References
    ----------
    Eqs. 18 and 19-29 of the source paper.
    """
    progress = checks.progress(progress)
    cancel = checks.event("cancel", cancel)
    auto_tol = _auto_check(H, guess, samples, tol, auto_tol)
    if auto_tol is not None:

        def run(H_try):
            with warnings.catch_warnings():  # only the H it stops at is the result's
                warnings.filterwarnings("ignore", message=SUSPECT_WARNING)
                return continuation(
                    p,
                    Omega_range,
                    H_try,
                    Omega_start,
                    branch,
                    None,
                    direction,
                    ds,
                    ds_min,
                    ds_max,
                    max_turn,
                    max_points,
                    max_special,
                    full_basis,
                    None,
                    tol,
                    max_iter,
                    progress,
                    cancel,
                )

        result = _auto(run, _branch_estimate, full_basis, auto_tol)
        _warn_suspect(result)
        return result
    p = params.check(p)
    cont, c_cont = binding.continuation_settings(
        Omega_range, direction, ds, ds_min, ds_max, max_turn
    )
    W0 = orbits.start_frequency(cont, Omega_start, direction)
    max_points = checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    max_special = checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    settings, c_settings, dim = binding.hb_settings(H, full_basis, samples, tol, max_iter)
    g, branch_used = _guesses(np.array([W0]), p, branch, guess, dim, settings["full_basis"])
    if not np.all(np.isfinite(g)):
        raise ValueError(f"branch {branch!r} does not exist at Omega_start = {W0!r}")
    settings.update(cont, Omega_start=W0, branch=branch_used)
    c_branch = binding.new_branch(max_points, max_special, keep_unknowns=True)
    c_params = binding.c_params(p)
    c_guess = ffi.from_buffer("double[]", np.ascontiguousarray(g[0]))
    start = time.perf_counter()
    rc = binding.run(
        lambda ctl: lib.zener_hb_continue(c_params, c_settings, c_cont, W0, c_guess, c_branch, ctl),
        max_points,
        progress,
        cancel,
        "hb continuation",
    )
    wall = time.perf_counter() - start
    return _balance_branch(c_branch, rc, dim, p, settings, wall)


def branches(
    p: Params,
    Omega_range=(0.1, 100.0),
    H: int = H,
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
    full_basis: bool = False,
    samples=None,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    switch_depth: int = SWITCH_DEPTH,
    progress: bool = False,
    cancel=None,
) -> BranchSet:
    """Every harmonic-balance branch of eq. 18 in a frequency range, without a start.

    As :func:`zener.periodic.branches` (the starts: the single-harmonic cubic's roots,
    eqs. 21-24, and the sweeps; each solved by :func:`solve`, deduplicated, traced by
    :func:`continuation` in both directions), with ``H`` harmonics (an integer:
    ``"auto"`` chooses ``H`` per curve) and the balance's options as in :func:`solve`.
    With ``switch_depth = 1`` (default) the branches born at the special points of those
    found from starts are traced too (:func:`switch`, full basis): the asymmetric pair at
    each pitchfork of a symmetric branch, listed with its :func:`mirror` image, and the
    period-2 branch (harmonics of ``Omega / 2``, ``settings["period"]`` 2) at each period
    doubling; ``switch_depth = 2`` adds those born on the switched ones (the period-2
    branches of the pairs), as :func:`zener.periodic.branches` does (a period-2 branch is
    not switched from; with ``H`` above 15, whose period-2 basis would exceed 64 unknowns,
    the period doublings are not switched at).  The others share the basis of
    ``full_basis``.

    Returns
    -------
    zener.periodic.BranchSet

    Raises
    ------
    ValueError
        For any bad argument, naming it and its value.

    References
    ----------
    Eqs. 18 and 19-29 of the source paper.
    """
    if isinstance(H, str):
        raise ValueError(f"H must be an integer for branches (the set shares one basis), got {H!r}")
    p = params.check(p)
    cont, _ = binding.continuation_settings(Omega_range, "up", ds, ds_min, ds_max, max_turn)
    checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    settings, _, dim = binding.hb_settings(H, full_basis, samples, tol, max_iter)
    switch_depth = checks.integer("switch_depth", switch_depth, 0, 100)
    cancel = checks.event("cancel", cancel)
    opts = dict(H=H, full_basis=full_basis, samples=samples, tol=tol, max_iter=max_iter)

    def start(W, Z, psi):
        g = np.zeros((len(W), dim))
        j = _a1_index(settings["full_basis"])
        g[:, j], g[:, j + 1] = Z / p.X0 * np.cos(psi), -Z / p.X0 * np.sin(psi)
        return g

    def solve_starts(W, g):
        return solve(W, p, guess=g, cancel=cancel, **opts)

    def trace(W0, guess, direction):
        return continuation(
            p,
            cont["Omega_range"],
            Omega_start=W0,
            guess=guess,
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

    settings.update({k: v for k, v in cont.items() if k != "direction"}, solver="hb")
    # a period-2 basis of 2 H harmonics must fit: above H = 15 the pitchforks alone
    kinds = SWITCH_KINDS if 4 * H + 1 <= binding.HB_MAX_UNKNOWNS else ("pitchfork",)
    return branch_set.find(
        branch_set.Solver(start, solve_starts, trace, switch_at, mirror, switch_kinds=kinds),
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


#: Special-point kinds :func:`switch` leaves from: the asymmetric pair at a pitchfork, the
#: period-2 branch (harmonics of Omega / 2) at a period doubling.
SWITCH_KINDS = ("pitchfork", "period_doubling")


def _series_start(
    coefficients: np.ndarray, W: np.ndarray, X0: float, period: int = 1
) -> np.ndarray:
    """The orbit start y0 = X0 (z, z', z'') at tau = 0 (length units, as zener_orbit's) of
    full-basis coefficients (rows) in harmonics of W / period at the frequencies W:
    z' = (Omega / period) dz/dtheta."""
    H = (coefficients.shape[1] - 1) // 2
    k = np.arange(1, H + 1)
    a, b = coefficients[:, 1::2], coefficients[:, 2::2]
    w = W / period
    z = coefficients[:, 0] + a.sum(axis=1)
    dz = (k * b).sum(axis=1)
    d2z = -(k**2 * a).sum(axis=1)
    return X0 * np.stack([z, w * dz, w**2 * d2z], axis=1)


def _mirror_signs(dim: int, period: int = 1) -> np.ndarray:
    """Per full-basis coefficient, the factor of the map onto the other half: -(-1)^k for
    z -> -z(tau + T/2) (period 1: harmonic k's cos and sin pick up (-1)^k under the
    half-period shift; c_0 is k = 0), (-1)^k for tau -> tau + T (period 2: harmonic k of
    Omega / 2 shifted by half its period)."""
    k = np.concatenate([[0], np.repeat(np.arange(1, (dim - 1) // 2 + 1), 2)])
    return (-((-1.0) ** k)) if period == 1 else (-1.0) ** k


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
    """Trace the branch that leaves a pitchfork or a period doubling of a balance ``branch``.

    At a symmetry-breaking pitchfork the symmetric orbit (odd harmonics only) loses its
    symmetry ``(z, tau) -> (-z, tau + T/2)`` and a pair of asymmetric orbits, mirror
    images of each other, branches off; their even harmonics (``c_0`` included) grow from
    zero, so the new branch is traced in the full basis whatever ``branch``'s.  At a
    period doubling (a multiplier -1) an orbit of period ``2 T`` branches off; in
    harmonics of ``Omega / 2`` (``2 H`` of them, the full basis: the same resolution in
    time) the parent orbit has the even ones only, harmonic ``k`` of Omega being ``2 k``
    of ``Omega / 2``, and the period-2 orbit grows odd ones.  The special point is found
    again (Newton on the balance of the modes the orbit keeps with the bordered
    singularity of the Jacobian's block of those it lacks, in (coefficients, ln Omega),
    from the nearer branch point), then the branch is traced from it along ``side`` times
    the null vector of the full Jacobian (the lost modes only) until it meets another
    branch (its last special point: the pitchfork where the pair rejoins the symmetric
    branch, the period doubling where the period-2 branch rejoins a period-1 one) or
    leaves the range.  The other half is :func:`mirror`.  As :func:`zener.periodic.switch`,
    whose branches it matches (at ``H = 15`` on ``Params(3, 0.1, -0.1, 1.5)``: the pair's
    period doublings and pitchforks to 1e-10 relative in Omega, the period-2 branch's
    peaks to 1e-6).  A period-2 branch's own special points (folds, period doublings to
    period 4) are listed; it is not switched from.

    Parameters
    ----------
    branch : Branch
        From :func:`continuation` (either basis) or :func:`switch` (period 1).
    special : int
        Index into ``branch.special`` of a ``"pitchfork"`` or a ``"period_doubling"``.
    side : {1, -1}, optional
        Which half: at a pitchfork 1 is the one whose mean of ``z`` grows; at a period
        doubling the two are shifts of each other by ``T``, 1 the one along the null
        vector's largest component.
    Omega_range : (float, float), optional
        Default: ``branch``'s.
    max_points, max_special, progress, cancel
        As in :func:`continuation`; ``H``, ``samples``, ``tol``, ``max_iter`` and the
        continuation's steps are ``branch``'s (doubled ``H`` and ``samples`` for a
        period-2 branch).

    Returns
    -------
    Branch
        Full-basis ``coefficients`` (in harmonics of ``Omega / 2`` for a period-2 branch:
        ``c_0``, then ``a_k, b_k`` of ``cos(k Omega tau / 2)``, ``sin(k Omega tau / 2)``,
        ``k = 1 .. 2 H``); ``settings`` say where it came from: ``switched_at`` (the
        kind), ``switched_Omega``, ``side`` and ``period`` (1 for the asymmetric pair, 2
        for a period-2 branch: ``settings["H"]`` is then ``2 H``, its ``X``, ``Z`` the
        peaks over ``2 T``, ``multipliers`` those of the monodromy over ``2 T``,
        ``X_h``/``Z_h`` the harmonics of Omega, ``y0`` its start, as shooting's).

    Raises
    ------
    ValueError
        For a branch not from harmonic balance or of period 2, an index out of range or
        of another kind, a bad side, range or bound, or (at a period doubling) an ``H``
        whose period-2 basis exceeds 64 unknowns (``H > 15``) or ``samples`` doubled
        beyond 4096.

    References
    ----------
    Eq. 18 of the source paper, and its symmetry under ``x0 = X0 cos(Omega tau)``.
    """
    if not isinstance(branch, Branch) or branch.coefficients is None:
        raise ValueError(
            "branch must be a Branch of zener.hb.continuation (shooting's branches: "
            "zener.periodic.switch)"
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
        "the balance switches at a pitchfork or a period doubling",
    )
    progress = checks.progress(progress)
    cancel = checks.event("cancel", cancel)
    st = branch.settings
    _, c_settings, _ = binding.hb_settings(
        st["H"], st["full_basis"], st["samples"], st["tol"], st["max_iter"]
    )
    period = 2 if at.kind == "period_doubling" else 1
    if period == 2:
        most = binding.HB_MAX_UNKNOWNS
        if 4 * st["H"] + 1 > most:
            raise ValueError(
                f"H = {st['H']} is too many harmonics to switch at a period doubling: the "
                f"period-2 branch takes 2 H = {2 * st['H']} harmonics of Omega/2, "
                f"{4 * st['H'] + 1} unknowns, beyond the {most} the balance takes "
                f"(H <= {(most - 1) // 4})"
            )
        if 2 * st["samples"] > binding.HB_MAX_SAMPLES:
            raise ValueError(
                f"samples = {st['samples']} doubled for the period-2 branch exceeds "
                f"{binding.HB_MAX_SAMPLES}"
            )
    settings, _, dim = binding.hb_settings(
        period * st["H"], True, period * st["samples"], st["tol"], st["max_iter"], period
    )
    settings.update(
        at.continuation, switched_at=at.kind, switched_Omega=at.Omega, side=side, period=period
    )
    c_branch = binding.new_branch(at.max_points, at.max_special, keep_unknowns=True)
    c_params = binding.c_params(branch.params)
    c_start = ffi.from_buffer(
        "double[]", np.ascontiguousarray(branch.coefficients[at.index], dtype=float)
    )
    c_kind = SPECIAL_KINDS.index(at.kind)
    start_time = time.perf_counter()
    rc = binding.run(
        lambda ctl: lib.zener_hb_continue_switch(
            c_params, c_settings, at.c_continuation, c_kind, at.Omega, c_start, side, c_branch, ctl
        ),
        at.max_points,
        progress,
        cancel,
        "hb switch",
    )
    wall = time.perf_counter() - start_time
    return _balance_branch(c_branch, rc, dim, branch.params, settings, wall)


def mirror(branch: Branch) -> Branch:
    """The other half of a branch from :func:`switch`: each orbit's image under the symmetry.

    For the asymmetric pair of a pitchfork, the mirror image ``(z, tau) -> (-z, tau +
    T/2)``: harmonic ``k`` of ``z`` times ``-(-1)^k`` (the even ones, ``c_0`` included,
    negated; the odd ones the same); for a period-2 branch, the shift by one period ``tau
    -> tau + T``: harmonic ``k`` of ``Omega / 2`` times ``(-1)^k`` (the odd ones negated),
    as :func:`zener.periodic.mirror`.  ``y0`` is that series' start.  Frequencies, peaks,
    harmonics' amplitudes, multipliers, stability and special points are the same (no
    balance is solved); ``settings["side"]`` is flipped.

    Raises
    ------
    ValueError
        For a branch not returned by :func:`switch`.
    """
    if (
        not isinstance(branch, Branch)
        or branch.coefficients is None
        or branch.settings.get("switched_at") not in SWITCH_KINDS
    ):
        raise ValueError("branch must be a Branch returned by zener.hb.switch")
    period = branch.settings["period"]
    c = branch.coefficients * _mirror_signs(branch.coefficients.shape[1], period)
    y0 = _series_start(c, np.asarray(branch.Omega, float), branch.params.X0, period)
    settings = {**branch.settings, "side": -branch.settings["side"]}
    return dataclasses.replace(branch, coefficients=c, y0=y0, settings=settings)


#: The start of the warning of a curve with suspect folds (filtered inside H="auto").
SUSPECT_WARNING = "hb.continuation: the multiplier of"


def _balance_branch(c_branch, rc, dim, p, settings, wall) -> Branch:
    """The Branch of a traced balance (its coefficients, dim per point), its folds judged
    by BALANCE_FOLD_MU_TOL and warned of when suspect."""
    fields, specials = orbits.branch_arrays(c_branch, rc)
    specials["suspect"] = np.isin(specials["kind"], orbits.FOLD_KINDS) & ~(
        specials["mu_distance"] <= BALANCE_FOLD_MU_TOL
    )
    result = Branch(
        **fields,
        special=SpecialPoints(**specials),
        params=p,
        settings=settings,
        wall_time=wall,
        coefficients=binding.branch_unknowns(c_branch, dim),
    )
    _warn_suspect(result, stacklevel=4)  # the caller of continuation or switch
    return result


def _warn_suspect(b: Branch, stacklevel: int = 3) -> None:
    """A RuntimeWarning if a fold of ``b`` is suspect (its multiplier far from +1), at the
    line ``stacklevel`` frames up (the public call's caller)."""
    sp = b.special
    if not np.any(sp.suspect):
        return
    bad = sp.suspect
    where = ", ".join(
        f"Omega = {w:.6g} ({d:.2g})" for w, d in zip(sp.Omega[bad], sp.mu_distance[bad])
    )
    warnings.warn(
        f"{SUSPECT_WARNING} {np.count_nonzero(bad)} fold(s) is far from +1 "
        f"(more than BALANCE_FOLD_MU_TOL = {BALANCE_FOLD_MU_TOL:g}) at {where}: the balance "
        f"is not converged there at H = {b.settings['H']} harmonics; raise H "
        f'(or H="auto")',
        RuntimeWarning,
        stacklevel=stacklevel,
    )
