"""Escape thresholds: the smallest base amplitude X0 that throws the mass over its barrier.

For a softening spring (gamma < 0) the restoring force of eq. 18 reverses beyond
``|z| = 1 / sqrt(-gamma)``; past it the motion runs away.  :func:`threshold` finds, per
frequency, the smallest X0 at which the motion escapes: from the engine's rest start
(eqs. 11-12, :func:`zener.sweep`: the curve a test rig meets), or in the worst case over
the forcing phase (rest-plane starts at several phases, the ensemble's ``run_starts``).

The escaping set of amplitudes need not be an interval (the basin boundaries are fractal):
an amplitude above one that escapes can stay bounded again.  So the threshold is a bracket,
``X0_lo`` (bounded) and ``X0_hi`` (escaped), found by a log-spaced scan over ``X0_range``
and a bisection of the scan's first bounded-to-escaped step; ``alternations`` counts the
changes between bounded and escaped along the scan and ``interval`` is False when there is
more than one.  A bounded scan below the bracket does not prove that no smaller amplitude
escapes: between two scan points a thin escaping set can hide.  ``X0`` is the bracket's
geometric mean rounded to the fewest significant digits that stay inside the bracket.

Beside the threshold, for the designer: the barrier, the single-harmonic balance's largest
``|z|`` (eqs. 23-24) and the X0 at which it reaches the barrier (the single-harmonic
estimate of the threshold), and the multi-harmonic balance's largest ``|z|``.

:func:`threshold_map` maps the threshold from rest over (Omega, xi0) on a grid of X0 values
through :func:`zener.grid` (Dask, resumable Zarr store).

Dynamics in units of X0 depend on ``gamma X0^2`` only (eq. 18 scaled by X0), so the
threshold in X0 is ``1/sqrt(-gamma)`` times a function of ``Omega, N, xi0``.

References
----------
Eqs. 11-12 (the rest state), 18 (the ODE), 23-24 (single-harmonic amplitude) of the source
paper.  J. M. T. Thompson, "Chaotic phenomena triggering the escape from a potential well",
Proc. R. Soc. Lond. A 421 (1989) 195-225 (escape curves).
"""

from __future__ import annotations

import importlib
import inspect
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._analytic import single_harmonic
from .._base import checks, params
from .._base.params import Params
from .._output.files import write_table
from .._output.tables import Tables
from .._solvers import binding, engine, ensemble, harmonic_balance
from . import grid as grid_study

__all__ = [
    "threshold",
    "threshold_map",
    "barrier",
    "supported",
    "ThresholdResult",
    "X0_RANGE",
    "SCAN",
    "SCAN_MAX",
    "SCAN_BYTES",
    "TOL",
    "TOL_MIN",
    "PHASES",
    "PHASES_MAX",
    "STATUSES",
    "BOUNDED",
]

X0_RANGE = (0.1, 10.0)  # default search range of X0 (length units)
SCAN = 41  # X0 values of the first scan, log-spaced over X0_range (ratio 1.12 per step)
SCAN_MAX = 100_000
SCAN_BYTES = 64  # per frequency and scan value: its status (a str object) and phase
TOL = 1e-3  # bisection until X0_hi / X0_lo - 1 <= tol
TOL_MIN = 1e-12  # beyond this the bracket is below the integration's own resolution
PHASES = 16  # forcing phases of phase="worst", evenly spaced over one period
PHASES_MAX = 4096
#: Per frequency: "ok" (a bracket), "above_range" (no escape up to X0_range[1]),
#: "below_range" (escaped at X0_range[0] already), "no_barrier" (gamma >= 0: escape
#: does not exist, nothing integrated), "failed" (an integration neither bounded nor
#: escaped: its status in ``failures``), "cancelled".
STATUSES = ("ok", "above_range", "below_range", "no_barrier", "failed", "cancelled")
#: Integration statuses counted as bounded (not escaped): the sweep's ``ok`` and
#: ``unresolved`` (integrated, amplitude below the tolerance), the ensemble's ``ok`` and
#: ``unsettled`` (still bounded at the end of its budget).
BOUNDED = ("ok", "unresolved", "unsettled")

_SWEEP_SETTINGS = tuple(
    n
    for n in inspect.signature(engine.sweep).parameters
    if n not in ("Omega", "p", "threads", "progress", "cancel", "direction", "y0")
)
_START_SETTINGS = tuple(
    n
    for n in inspect.signature(ensemble.run_starts).parameters
    if n not in ("Omega", "p", "starts", "phase", "threads", "progress", "cancel")
)


def barrier(p: Params) -> float:
    """The softening barrier ``|z| = 1 / sqrt(-gamma)`` in length units (the unit of X0),
    where the main spring's force ``z + gamma z^3`` peaks; inf for ``gamma >= 0``.

    References
    ----------
    Eq. 18 of the source paper (its restoring term ``alpha (1 + gamma z^2) z``).
    """
    p = params.check(p)
    return 1.0 / math.sqrt(-p.gamma) if p.gamma < 0 else math.inf


def supported(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The bracket's geometric mean to the fewest significant digits that stay inside
    ``[lo, hi]``, and that number of digits (0 where the bracket is not finite).

    No digit beyond what the bracket supports: ``supported(0.7234, 0.7241)`` is
    ``(0.724, 3)``.
    """
    lo, hi = np.broadcast_arrays(np.asarray(lo, float), np.asarray(hi, float))
    value = np.full(lo.shape, np.nan)
    digits = np.zeros(lo.shape, dtype=np.int64)
    for i in np.ndindex(lo.shape):
        a, b = float(lo[i]), float(hi[i])
        if not (math.isfinite(a) and math.isfinite(b) and 0 < a <= b):
            value[i] = math.inf if a == math.inf else np.nan
            continue
        mid = math.sqrt(a * b)
        for d in range(1, 18):
            r = float(f"{mid:.{d}g}")
            if a <= r <= b:
                value[i], digits[i] = r, d
                break
    return value, digits


@dataclass(frozen=True)
class ThresholdResult(Tables):
    """The escape threshold in X0 at each frequency, as a bracket.

    Attributes
    ----------
    Omega : ndarray
        Frequency ratios.
    X0_lo, X0_hi : ndarray
        Bracket (length units): bounded at ``X0_lo``, escaped at ``X0_hi``.  ``above_range``:
        ``(X0_range[1], inf)``; ``below_range``: ``(nan, X0_range[0])``; ``no_barrier``:
        ``(inf, inf)``; ``failed`` and ``cancelled``: the last X0 shown bounded (NaN if
        none) and NaN.
    X0 : ndarray
        The bracket's geometric mean to ``digits`` significant digits, the fewest that stay
        inside it (:func:`supported`); inf for ``no_barrier`` and ``above_range``.
    digits : ndarray of int
    alternations : ndarray of int
        Changes between bounded and escaped along the scan.
    interval : ndarray of bool
        At most one change on the scan: escape looked monotone in X0 at its resolution
        (not a proof).  False: the escaping set is not an interval.
    phase : ndarray
        Worst case: the forcing phase (radians) that escaped at ``X0_hi``; NaN from rest.
    status : ndarray of str
        One of :data:`STATUSES`.
    failures : ndarray of str
        The integration status that made a point ``failed`` (else "").
    barrier : float
        ``1 / sqrt(-gamma)`` (length; inf for gamma >= 0).
    X0_hbm : ndarray
        Single-harmonic estimate of the threshold: the smallest X0 (bracketed to ``tol``,
        geometric mean) at which the largest ``|z|`` of eqs. 23-24 reaches the barrier;
        inf where it does not within ``X0_range``.
    Z_hbm, Z_hb : ndarray
        Largest ``|z|`` (length) of the single-harmonic balance (any branch) and of the
        multi-harmonic balance (lower and upper branch, ``H`` = 9) at ``X0_lo``.
    n_branches : ndarray of int
        Single-harmonic branches at ``X0_lo`` (3 between the folds, where jumps happen).
    params : Params
        ``X0`` of it is not used (X0 is the unknown).
    settings : dict
    wall_time : float
    """

    Omega: np.ndarray
    X0_lo: np.ndarray
    X0_hi: np.ndarray
    X0: np.ndarray
    digits: np.ndarray
    alternations: np.ndarray
    interval: np.ndarray
    phase: np.ndarray
    status: np.ndarray
    failures: np.ndarray
    X0_hbm: np.ndarray
    Z_hbm: np.ndarray
    Z_hb: np.ndarray
    n_branches: np.ndarray
    barrier: float
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0

    _COLUMNS = (
        "X0_lo",
        "X0_hi",
        "X0",
        "digits",
        "alternations",
        "interval",
        "phase",
        "status",
        "failures",
        "X0_hbm",
        "Z_hbm",
        "Z_hb",
        "n_branches",
    )

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the frequencies with a bracket (status ``"ok"``)."""
        return self.status == "ok"

    def _frame(self):
        columns = {name: np.asarray(getattr(self, name)) for name in self._COLUMNS}
        return "Omega", self.Omega, columns, {}, {"barrier": self.barrier}

    def table(self) -> str:
        """Plain-text table: Omega, bracket, X0 (supported digits), interval, estimate."""
        lines = [
            f"{'Omega':>8} {'X0_lo':>10} {'X0_hi':>10} {'X0':>9} {'alt':>3} "
            f"{'interval':>8} {'X0_hbm':>8}  status"
        ]
        for i, W in enumerate(self.Omega):
            lines.append(
                f"{W:8.4g} {self.X0_lo[i]:10.5g} {self.X0_hi[i]:10.5g} {self.X0[i]:9.6g} "
                f"{self.alternations[i]:3d} {bool(self.interval[i])!s:>8} "
                f"{self.X0_hbm[i]:8.4g}  {self.status[i]}"
            )
        return "\n".join(lines)

    def to_csv(self, path) -> None:
        """One row per frequency; parameters, settings and the barrier as ``#`` comments.
        Written atomically, as :meth:`zener.SweepResult.to_csv`."""
        p = self.params
        comments = [
            f"zener escape: N={p.N!r} xi0={p.xi0!r} gamma={p.gamma!r} barrier={self.barrier!r}",
            " ".join(f"{k}={v!r}" for k, v in self.settings.items()),
            "X0_lo bounded, X0_hi escaped (length units); X0: the digits the bracket supports",
        ]
        columns = {"Omega": self.Omega}
        for name in self._COLUMNS:
            v = np.asarray(getattr(self, name))
            columns[name] = v.astype(np.int8) if v.dtype == bool else v
        write_table(path, comments, columns)


# ---------------------------------------------------------------- checks


def _x0_range(value) -> tuple[float, float]:
    lo, hi = checks.pair("X0_range", value)
    lo, hi = checks.positive("X0_range[0]", lo), checks.positive("X0_range[1]", hi)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"X0_range must be finite, got {checks.show(value)}")
    if hi <= lo:
        raise ValueError(f"X0_range must be increasing (lo < hi), got {checks.show(value)}")
    return lo, hi


def _tol(value) -> float:
    tol = checks.positive("tol", value)
    if not TOL_MIN <= tol < 1.0:
        raise ValueError(f"tol must be in [{TOL_MIN:g}, 1) (relative bracket width), got {tol!r}")
    return tol


def _phases(value):
    """None (from rest) or the forcing phases (radians) of the worst case."""
    if value is None:
        return None
    if isinstance(value, str):
        checks.choice("phase", value, ("worst",))
        n = PHASES
    else:
        n = checks.integer("phase", value, 1, PHASES_MAX)
    return 2 * math.pi * np.arange(n) / n


def _settings(given: dict, phases) -> dict:
    allowed = _SWEEP_SETTINGS if phases is None else _START_SETTINGS
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        engine_name = "zener.sweep" if phases is None else "run_starts"
        raise TypeError(
            f"threshold() got unexpected setting(s) {', '.join(unknown)}; the settings of "
            f"{engine_name} it takes are {', '.join(allowed)}"
        )
    return dict(given)


# ---------------------------------------------------------------- the search


def _from_rest(settings, threads, cancel):
    """Test of escape from rest: one :func:`zener.sweep` over the frequencies given."""

    def test(W, p):
        r = engine.sweep(W, p, threads=threads, cancel=cancel, **settings)
        return r.status, np.full(len(W), np.nan)

    return test


def _worst_phase(phases, settings, threads, cancel):
    """Test of escape at any phase: per frequency, the rest-plane start ``x = v = 0`` at
    each phase in turn (stopping at the first that escapes)."""

    def test(W, p):
        status = np.full(len(W), "ok", dtype=object)
        phase = np.full(len(W), np.nan)
        for i, w in enumerate(W):
            for ph in phases:
                start = ensemble.rest_plane_starts(w, p, 0.0, 0.0, ph)
                s = str(
                    ensemble.run_starts(
                        w, p, start, ph, threads=threads, cancel=cancel, **settings
                    ).status[0]
                )
                if s not in BOUNDED:
                    status[i], phase[i] = s, ph
                    if s == "escaped":
                        break
        return np.asarray(status, dtype=str), phase

    return test


def _steps(ratio: float, tol: float) -> int:
    """Bisection steps (in log X0) that take a bracket of ``ratio`` to ``1 + tol``."""
    return max(0, math.ceil(math.log2(math.log(ratio) / math.log1p(tol))))


def _search(W, p, grid, tol, test, tick, cancel):
    """Scan ``grid`` (one test per X0 over all frequencies), then bisect each frequency's
    first bounded-to-escaped step; each step one test per distinct midpoint."""
    n, m = len(W), len(grid)
    status = np.empty((n, m), dtype=object)
    phase = np.full((n, m), np.nan)
    for k, X0 in enumerate(grid):
        status[:, k], phase[:, k] = test(W, p.replace(X0=float(X0)))
        tick()
    escaped = status == "escaped"
    bad = ~escaped & ~np.isin(status.astype(str), BOUNDED)
    alternations = np.count_nonzero(np.diff(escaped.astype(np.int8), axis=1), axis=1)
    first = np.where(escaped.any(axis=1), np.argmax(escaped, axis=1), m)
    lo = np.where(first > 0, grid[np.maximum(first - 1, 0)], np.nan)
    hi = np.where(first < m, grid[np.minimum(first, m - 1)], np.inf)
    out_phase = np.where(first < m, phase[np.arange(n), np.minimum(first, m - 1)], np.nan)
    result = np.where(first == m, "above_range", np.where(first == 0, "below_range", "ok"))
    result = result.astype(object)
    failures = np.full(n, "", dtype=object)
    for i in range(n):  # a failure below the first escape leaves the bracket unknown
        below = np.flatnonzero(bad[i, : min(first[i] + 1, m)])
        if below.size:
            j = below[0]
            failures[i] = str(status[i, j])
            result[i] = "cancelled" if failures[i] == "cancelled" else "failed"
            # what the scan showed: bounded up to the X0 before the failure, nothing above
            lo[i], hi[i] = (grid[j - 1] if j > 0 else np.nan), np.nan
    open_ = result == "ok"
    while np.any(open_ & (hi / lo - 1 > tol)):
        if cancel is not None and cancel.is_set():
            result[open_] = "cancelled"
            break
        todo = np.flatnonzero(open_ & (hi / lo - 1 > tol))
        mid = np.sqrt(lo[todo] * hi[todo])
        for X0 in np.unique(mid):
            idx = todo[mid == X0]
            s, ph = test(W[idx], p.replace(X0=float(X0)))
            esc = s == "escaped"
            hi[idx[esc]], out_phase[idx[esc]] = X0, ph[esc]
            ok = np.isin(s, BOUNDED)
            lo[idx[ok]] = X0
            fail = ~esc & ~ok
            failures[idx[fail]] = s[fail]
            result[idx[fail]] = np.where(s[fail] == "cancelled", "cancelled", "failed")
            open_[idx[fail]] = False
        tick()
    return dict(
        X0_lo=lo,
        X0_hi=hi,
        alternations=alternations,
        phase=out_phase,
        status=np.asarray(result, dtype=str),
        failures=np.asarray(failures, dtype=str),
    )


def _hbm_test(limit: float):
    """Test of the single-harmonic estimate: "escaped" where the largest ``|z|`` of
    eqs. 23-24 (any branch) reaches ``limit``."""

    def test(W, p):
        Z = single_harmonic.response(W, p).Z
        Z = np.max(np.where(np.isnan(Z), -np.inf, Z), axis=-1)
        return np.where(Z >= limit, "escaped", "ok"), np.full(len(W), np.nan)

    return test


def _largest_z(W, p, X0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest single- and multi-harmonic ``|z|`` (length) and the single-harmonic branch
    count, each frequency at its own ``X0`` (NaN where X0 is not finite)."""
    n = len(W)
    Z_hbm, Z_hb = np.full(n, np.nan), np.full(n, np.nan)
    count = np.zeros(n, dtype=np.int64)
    for i in np.flatnonzero(np.isfinite(X0)):
        q = p.replace(X0=float(X0[i]))
        r = single_harmonic.response(W[i : i + 1], q)
        Z_hbm[i], count[i] = np.nanmax(r.Z[0]), int(r.n_roots[0])
        best = [
            harmonic_balance.solve(W[i : i + 1], q, branch=b).Z[0] * q.X0
            for b in ("lower", "upper")
        ]
        if np.any(np.isfinite(best)):
            Z_hb[i] = np.nanmax(best)
    return Z_hbm, Z_hb, count


def _progress(progress: bool, total: int, desc: str):
    if not progress:
        return (lambda: None), (lambda: None)
    from tqdm.auto import tqdm

    bar = tqdm(total=total, desc=desc, unit="step")
    return (lambda: bar.update(1)), bar.close


def threshold(
    Omega,
    p: Params,
    X0_range=X0_RANGE,
    *,
    scan: int = SCAN,
    tol: float = TOL,
    phase=None,
    threads=None,
    progress: bool = False,
    cancel=None,
    **settings,
) -> ThresholdResult:
    """The smallest base amplitude X0 at which the motion escapes, per frequency.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0), scalar or 1-D.
    p : Params
        The isolator; its ``X0`` is not used (X0 is what is sought).
    X0_range : (float, float), optional
        Search range of X0 (finite, ``0 < lo < hi``), default :data:`X0_RANGE`.
    scan : int, optional
        X0 values of the first scan, log-spaced over ``X0_range`` (default :data:`SCAN`):
        its resolution is what ``interval`` and ``alternations`` can see.
    tol : float, optional
        Bisection until ``X0_hi / X0_lo - 1 <= tol`` (default 1e-3; at least
        :data:`TOL_MIN`).
    phase : None, "worst" or int, optional
        None: from the engine's rest start (:func:`zener.sweep`, eqs. 11-12).  "worst":
        the worst case over :data:`PHASES` (16) forcing phases, evenly spaced over a
        period; an int: over that many.  At each phase the start is the rest-plane start
        ``x = v = 0`` (the mass at rest relative to the base, springs unstretched) at
        ``tau0 = phase / Omega``, integrated by the ensemble's ``run_starts`` (stopped at
        escape or a recurring stroboscopic map); a phase escapes when that start does.
        The threshold is then the smallest over the phases, ``phase`` the one that gave it.
    threads : int, optional
        C threads of each integration (default all cores).
    progress : bool, optional
        A tqdm bar over the scan's and the bisection's steps.
    cancel : threading.Event, optional
        Setting it stops the search; open frequencies get status "cancelled".
    **settings
        Settings of :func:`zener.sweep` (from rest: ``t_end``, ``window``, ``method``,
        ``rtol``, ``atol``, ...) or of ``run_starts`` (worst phase: ``max_periods``,
        ``rtol``, ...), the same for every integration.

    Returns
    -------
    ThresholdResult

    Raises
    ------
    ValueError
        For a bad argument, naming it and its value, before anything runs.
    TypeError
        For a setting the engine used does not take.

    Notes
    -----
    With ``gamma >= 0`` the force never reverses and nothing escapes: every frequency gets
    status "no_barrier" and an infinite threshold, and nothing is integrated.  The scan
    calls :func:`zener.sweep` once per X0 over every frequency (sweep takes one Params per
    call); each bisection step once per distinct midpoint X0.

    References
    ----------
    Eqs. 11-12, 18 and 23-24 of the source paper; Thompson (1989), escape curves.
    """
    W = binding.frequencies(Omega)
    p = params.check(p)
    lo_hi = _x0_range(X0_range)
    scan = checks.integer("scan", scan, 2, SCAN_MAX)
    tol = _tol(tol)
    phases = _phases(phase)
    progress = checks.progress(progress)
    cancel = checks.event("cancel", cancel)
    checks.threads(threads, binding.C_INT_MAX)
    settings = _settings(settings, phases)
    checks.memory("Omega x scan", len(W) * scan, SCAN_BYTES, "scan points")
    record = dict(
        X0_range=lo_hi,
        scan=scan,
        tol=tol,
        phase="rest" if phases is None else len(phases),
        **settings,
    )
    n = len(W)
    start = time.perf_counter()
    b = barrier(p)
    if p.gamma >= 0:
        inf = np.full(n, np.inf)
        return ThresholdResult(
            Omega=W,
            X0_lo=inf,
            X0_hi=inf,
            X0=inf,
            digits=np.zeros(n, dtype=np.int64),
            alternations=np.zeros(n, dtype=np.int64),
            interval=np.ones(n, dtype=bool),
            phase=np.full(n, np.nan),
            status=np.full(n, "no_barrier"),
            failures=np.full(n, ""),
            X0_hbm=inf,
            Z_hbm=np.full(n, np.nan),
            Z_hb=np.full(n, np.nan),
            n_branches=np.zeros(n, dtype=np.int64),
            barrier=b,
            params=p,
            settings=record,
            wall_time=time.perf_counter() - start,
        )
    grid = np.geomspace(*lo_hi, scan)
    test = (
        _from_rest(settings, threads, cancel)
        if phases is None
        else _worst_phase(phases, settings, threads, cancel)
    )
    tick, close = _progress(progress, scan + _steps(grid[1] / grid[0], tol), "escape")
    try:
        found = _search(W, p, grid, tol, test, tick, cancel)
    finally:
        close()
    estimate = _search(W, p, grid, tol, _hbm_test(b), lambda: None, None)
    X0_hbm = np.where(
        estimate["status"] == "ok",
        np.sqrt(estimate["X0_lo"] * estimate["X0_hi"]),
        np.where(estimate["status"] == "below_range", estimate["X0_hi"], np.inf),
    )
    X0, digits = supported(found["X0_lo"], found["X0_hi"])
    X0 = np.where(found["status"] == "above_range", np.inf, X0)
    Z_hbm, Z_hb, count = _largest_z(W, p, found["X0_lo"])
    return ThresholdResult(
        Omega=W,
        X0=X0,
        digits=digits,
        interval=found["alternations"] <= 1,
        X0_hbm=X0_hbm,
        Z_hbm=Z_hbm,
        Z_hb=Z_hb,
        n_branches=count,
        barrier=b,
        params=p,
        settings=record,
        wall_time=time.perf_counter() - start,
        **found,
    )


# ---------------------------------------------------------------- the map


def _axis(name: str, values) -> np.ndarray:
    """``values`` as a 1-D array of distinct finite numbers > 0 (a grid axis)."""
    a = checks.frequencies(values, name)
    if np.unique(a).size != a.size:
        raise ValueError(f"{name} must not repeat a value (a grid axis), got {a.tolist()!r}")
    return a


def _xarray():
    try:
        return importlib.import_module("xarray")
    except ImportError as e:
        raise ImportError(
            "zener.escape.threshold_map needs xarray: pip install 'zener[grid]'"
        ) from e


def threshold_map(
    Omega,
    xi0,
    p: Params,
    X0_values,
    *,
    store=None,
    client=None,
    progress=False,
    threads=None,
    **settings,
):
    """The escape threshold from rest over (Omega, xi0), on a grid of X0 values.

    The sweep points of ``(Omega, xi0, X0)`` (at ``p.N`` and ``p.gamma``) are computed by
    :func:`zener.grid` (Dask, a resumable Zarr ``store``); the threshold at each
    ``(Omega, xi0)`` is then the first escaped X0 along the X0 axis, bracketed by the grid
    value before it.

    Parameters
    ----------
    Omega, xi0 : array_like
        Frequency ratios and damping ratios (finite, > 0, distinct).
    p : Params
        ``N`` and ``gamma`` of the isolator (its ``xi0`` and ``X0`` are not used).
    X0_values : array_like
        Base amplitudes (finite, > 0, distinct, at least two), any order (sorted here).
    store, client, progress, threads, **settings
        As in :func:`zener.grid`.

    Returns
    -------
    xarray.Dataset
        Dimensions ``(Omega, xi0)``: ``X0_lo`` (the largest grid X0 below the first
        escape: bounded), ``X0_hi`` (the first escaped; inf if none), ``X0`` (the digits
        the bracket supports, :func:`supported`), ``alternations``, ``interval``,
        ``status`` (as :func:`threshold`'s, without bisection); attributes the parameters,
        ``barrier`` and the grid's settings.  With ``gamma >= 0``: "no_barrier" everywhere,
        nothing computed, no store written.

    References
    ----------
    Eqs. 11-12 and 18 of the source paper, integrated by :func:`zener.sweep`.
    """
    p = params.check(p)
    X0s = np.sort(_axis("X0_values", X0_values))
    if X0s.size < 2:
        raise ValueError(f"X0_values must hold at least two amplitudes, got {X0s.tolist()!r}")
    W, xis = _axis("Omega", Omega), _axis("xi0", xi0)
    xr = _xarray()
    shape = (len(W), len(xis))
    attrs = {"N": p.N, "gamma": p.gamma, "barrier": barrier(p)}
    if p.gamma >= 0:
        inf = np.full(shape, np.inf)
        data = dict(
            X0_lo=inf,
            X0_hi=inf,
            X0=inf,
            alternations=np.zeros(shape, np.int64),
            interval=np.ones(shape, bool),
            status=np.full(shape, "no_barrier"),
        )
        return xr.Dataset(
            {k: (("Omega", "xi0"), v) for k, v in data.items()},
            coords={"Omega": W, "xi0": xis},
            attrs=attrs,
        )
    ds = grid_study.grid(
        W,
        p.N,
        xis,
        p.gamma,
        X0s,
        store=store,
        client=client,
        progress=progress,
        threads=threads,
        **settings,
    )
    status = ds["status"].isel(N=0, gamma=0).transpose("Omega", "xi0", "X0").values
    escaped = status == "escaped"
    bad = ~escaped & ~np.isin(status, BOUNDED)
    m = len(X0s)
    alternations = np.count_nonzero(np.diff(escaped.astype(np.int8), axis=-1), axis=-1)
    first = np.where(escaped.any(axis=-1), np.argmax(escaped, axis=-1), m)
    lo = np.where(first > 0, X0s[np.maximum(first - 1, 0)], np.nan)
    hi = np.where(first < m, X0s[np.minimum(first, m - 1)], np.inf)
    result = np.where(first == m, "above_range", np.where(first == 0, "below_range", "ok"))
    upto = np.arange(m) <= first[..., None]
    result = np.where((bad & upto).any(axis=-1), "failed", result)
    X0, _ = supported(lo, hi)
    X0 = np.where(result == "above_range", np.inf, X0)
    data = dict(
        X0_lo=lo,
        X0_hi=hi,
        X0=X0,
        alternations=alternations,
        interval=alternations <= 1,
        status=result.astype(str),
    )
    attrs.update({k: v for k, v in ds.attrs.items() if k not in attrs})
    return xr.Dataset(
        {k: (("Omega", "xi0"), v) for k, v in data.items()},
        coords={"Omega": W, "xi0": xis, "X0_values": X0s},
        attrs=attrs,
    )
