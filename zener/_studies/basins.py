"""Attractors, basins of attraction and dynamic integrity of the forced isolator.

With a softening spring (gamma < 0) eq. 18 has a potential barrier: a start may settle
onto one of several coexisting periodic orbits or be thrown over the barrier.  This
module classifies many starts of one ``(Omega, p)`` with the ensemble runner
(:func:`zener._solvers.ensemble.run_starts`: each start stops at escape or once its
stroboscopic map recurs), identifies the attractors they reach by their section points
(:func:`attractors`), maps the basins over a plane of starts (:func:`basin`), and
measures how much of the plane is safe and how robust each attractor is
(:func:`integrity`), and how that erodes as the base amplitude grows (:func:`erosion`).

The plane of starts ("x", "v") holds the mass's displacement and velocity relative to
the base, ``x = z/X0`` and ``v = z'/X0`` (``z' = dz/dtau``), at forcing phase ``phase``
(``tau0 = phase / Omega``), with the second spring unstretched (``z1 = 0``, eqs. 11-12):
``x = v = 0`` at phase 0 is the engine's rest start.  The plane ("x_abs", "v_abs") holds
the absolute ones, ``x/X0 = z/X0 + cos(phase)`` and ``x'/X0 = z'/X0 - Omega sin(phase)``.

The integrity measures (:func:`integrity`), in the plane scaled to the square
``[-1, 1]^2`` (each axis by its half-width):

- global integrity measure (GIM): the area of the safe basin (every start that settled
  onto an attractor: not escaped, not unsettled), as a fraction of the plane (Soliman &
  Thompson 1989), and normalised by a reference (by default its small-X0 value, 1: the
  linear limit has one attractor whose basin is the whole plane);
- local integrity measure (LIM) of each attractor: the radius of the largest disc
  centred on its section point(s) inside its own basin (Lenci & Rega 2003);
- integrity factor (IF): the radius of the largest disc anywhere inside the safe basin
  (Lenci & Rega 2003), from the Euclidean distance transform of the safe cells.

References
----------
Eqs. 11-12 (the rest start) and 18 (the ODE) of the source paper.
M. S. Soliman and J. M. T. Thompson, "Integrity measures quantifying the erosion of
smooth and fractal basins of attraction", J. Sound Vib. 135 (1989) 453-475.
J. M. T. Thompson, "Chaotic phenomena triggering the escape from a potential well",
Proc. R. Soc. Lond. A 421 (1989) 195-225.
S. Lenci and G. Rega, "Optimal control of nonregular dynamics in a Duffing oscillator",
Nonlinear Dyn. 33 (2003) 71-86; and "Load carrying capacity of systems within a global
safety perspective. Part I", Int. J. Non-Linear Mech. 46 (2011) 1232-1239.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._base import checks, params
from .._base.params import Params
from .._output import files
from .._output.files import write_table
from .._output.tables import Tables, netcdf_attributes
from .._solvers import engine, ensemble, shooting

__all__ = [
    "attractors",
    "basin",
    "integrity",
    "erosion",
    "to_csv",
    "to_netcdf",
    "Attractors",
    "Integrity",
    "PLANES",
    "LABELS",
    "DEFAULT_RANGE",
    "DEFAULT_GRID",
    "DEFAULT_RESOLUTION",
    "MAX_RESOLUTION",
    "IDENTIFY_TOL",
    "BRANCH_TOL",
    "BRANCH_SPAN",
    "MAX_PERIODS",
    "MAX_PERIOD",
    "RECURRENCE_TOL",
    "CONFIRM",
]

#: Planes of starts: the names of their two axes -> which displacement they hold.
PLANES = {("x", "v"): "relative", ("x_abs", "v_abs"): "absolute"}
#: Labels of a basin that are not an attractor's index.
LABELS = {"escaped": -1, "unsettled": -2, "failed": -3, "cancelled": -4}
#: Default range of each axis of the plane, in units of X0 (the barrier of Fig. 18 (a),
#: ``1/sqrt(-gamma X0^2)``, is at 3.16).
DEFAULT_RANGE = (-3.0, 3.0)
#: Default starts of :func:`attractors`: a DEFAULT_GRID x DEFAULT_GRID grid of the plane
#: ("x", "v") over DEFAULT_RANGE.
DEFAULT_GRID = 16
DEFAULT_RESOLUTION = (101, 101)
#: Largest number of grid points per axis of :func:`basin` (a million starts in all).
MAX_RESOLUTION = 1024
#: Two starts reached the same attractor when any of their section points lie this
#: close (max over ``(z, z', z'')/X0`` scaled by ``max(1, Omega)^i``): a hundred times
#: the ensemble's recurrence tolerance, far below the distance of distinct orbits.
IDENTIFY_TOL = 1e-4
#: A period-1 attractor is on a continuation branch where their peaks X/X0 agree to this
#: (relative to max(1, X)), both refined by shooting.
BRANCH_TOL = 1e-6
#: The continuation traced for the match covers Omega / BRANCH_SPAN to Omega * BRANCH_SPAN.
BRANCH_SPAN = 1.5
#: The ensemble's budget and recurrence test (the defaults of ``run_starts``): periods
#: per start, the longest period looked for, the recurrence distance (as IDENTIFY_TOL's)
#: and the periods in a row it must hold.
MAX_PERIODS = 400
MAX_PERIOD = 8
RECURRENCE_TOL = 1e-6
CONFIRM = 3
#: Peak sampling of a period-k attractor (engine.simulate over k periods, window 1).
PEAK_RTOL = 1e-10


def _require(module: str):
    try:
        return __import__(module, fromlist=["_"])
    except ImportError:
        raise ImportError(f"{module} is needed for this (pip install 'zener[basins]')") from None


def _sizes(W: float) -> np.ndarray:
    return max(1.0, W) ** np.arange(3)


# ---------------------------------------------------------------- identification


def identify(orbit: np.ndarray, period: np.ndarray, ok: np.ndarray, W: float, X0: float, tol):
    """Group the settled starts by attractor: two starts are on the same one when any of
    their section points coincide to ``tol``.  Returns (group of each start, -1 if not
    settled; number of groups), groups numbered by their first start."""
    spatial = _require("scipy.spatial")
    sparse = _require("scipy.sparse")
    csgraph = _require("scipy.sparse.csgraph")
    idx = np.flatnonzero(ok)
    group = np.full(len(ok), -1, dtype=np.int64)
    if idx.size == 0:
        return group, 0
    k = period[idx]
    owner = np.repeat(np.arange(idx.size), k)
    pts = np.concatenate([orbit[i, :n] for i, n in zip(idx, k)]) / (X0 * _sizes(W))
    pairs = spatial.cKDTree(pts).query_pairs(tol, p=np.inf, output_type="ndarray")
    a, b = owner[pairs[:, 0]], owner[pairs[:, 1]]
    graph = sparse.coo_matrix((np.ones(a.size), (a, b)), shape=(idx.size, idx.size))
    _, comp = csgraph.connected_components(graph, directed=False)
    # number the groups by their first start, so the numbering does not depend on scipy's
    first: dict[int, int] = {}
    for c in comp:
        first.setdefault(int(c), len(first))
    group[idx] = [first[int(c)] for c in comp]
    return group, len(first)


@dataclass(frozen=True)
class Attractors(Tables):
    """The attractors reached from a set of starts of one ``(Omega, p)``.

    Attributes
    ----------
    Omega, phase : float
        Frequency ratio and forcing phase of the starts (radians).
    period : ndarray of int, shape (m,)
        Period of each attractor in forcing periods (1: a T-periodic orbit).
    points : ndarray, shape (m, max_period, 3)
        Its section points ``(z, z', z'')`` (length units) at ``tau0 + j T``, in order;
        rows from ``period`` on are NaN.
    y0 : ndarray, shape (m, 3)
        Its first section point (the shooting's orbit start for period 1 at phase 0).
    X, Z : ndarray, shape (m,)
        Peak ``|x|/X0`` and ``|z|/X0`` over the orbit: from shooting for period 1, from
        :func:`zener.simulate` over ``period`` forcing periods otherwise; NaN at a phase
        other than 0 (shooting and the engine start at ``tau = 0``).
    multipliers : ndarray of complex, shape (m, 3)
        Floquet multipliers of a period-1 attractor refined by shooting
        (:func:`zener.periodic.solve` from its section point), ``|mu|`` descending; NaN
        for period k > 1 (shooting over kT exists only as the switch at a period
        doubling of a branch, :func:`zener.periodic.switch`, not from a given state) and
        at a phase other than 0.
    stable : ndarray of bool
        Every ``|mu| < 1`` (False where the multipliers are NaN).
    refined : ndarray of bool
        Shooting converged from the section point (period 1, phase 0).
    count : ndarray of int
        Starts that reached it.
    branch, crossing : ndarray of int
        For a period-1 attractor: the index in ``branches`` (a
        :class:`zener.periodic.BranchSet`) of the continuation branch it is on, and which
        of that branch's crossings of ``Omega`` (0-based, by ascending Z: in Fig. 18 (a)'s
        jump region 0 lower, 1 middle, 2 upper); -1 if none matched to
        :data:`BRANCH_TOL`.
    branch_X : ndarray
        The matched crossing's X (NaN if none).
    label : ndarray of int, shape (n,)
        Per start: the index of its attractor, or a code of :data:`LABELS`.
    status : ndarray of str, shape (n,)
        Per start, the ensemble's status.
    branches : BranchSet or None
        The continuation matched against.
    params : Params
    settings : dict
    wall_time : float
    """

    Omega: float
    phase: float
    period: np.ndarray
    points: np.ndarray
    y0: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    refined: np.ndarray
    count: np.ndarray
    branch: np.ndarray
    crossing: np.ndarray
    branch_X: np.ndarray
    label: np.ndarray
    status: np.ndarray
    branches: object = field(repr=False)
    params: Params = field(repr=False)
    settings: dict = field(repr=False)
    wall_time: float = 0.0

    def __len__(self) -> int:
        return len(self.period)

    def counts(self) -> dict:
        """Starts per outcome: each attractor's count under its index, and
        ``escaped``, ``unsettled``, ``failed``, ``cancelled``."""
        out: dict = {int(i): int(c) for i, c in enumerate(self.count)}
        for name, code in LABELS.items():
            out[name] = int(np.count_nonzero(self.label == code))
        return out

    def summary(self) -> str:
        """One line per attractor, then the starts that reached none."""
        lines = [
            f"{len(self)} attractor(s) at Omega={self.Omega:g}, phase={self.phase:g} "
            f"({self.params}) from {self.label.size} starts"
        ]
        for i in range(len(self)):
            mu = np.abs(self.multipliers[i, 0])
            on = (
                f", branch {self.branch[i]} crossing {self.crossing[i]}"
                if self.branch[i] >= 0
                else ""
            )
            lines.append(
                f"  {i}: period {self.period[i]}, X = {self.X[i]:.6g}, Z = {self.Z[i]:.6g}, "
                f"|mu|max = {mu:.3g}, {self.count[i]} starts{on}"
            )
        c = self.counts()
        lines.append("  " + ", ".join(f"{c[name]} {name}" for name in LABELS))
        return "\n".join(lines)

    def _frame(self):
        columns = {
            name: getattr(self, name)
            for name in (
                "period",
                "X",
                "Z",
                "stable",
                "refined",
                "count",
                "branch",
                "crossing",
                "branch_X",
            )
        }
        extra = {"Omega": self.Omega, "phase": self.phase}
        extra.update({f"n_{k}": v for k, v in self.counts().items() if isinstance(k, str)})
        arrays = {"multipliers": self.multipliers, "y0": self.y0}
        return "attractor", np.arange(len(self)), columns, arrays, extra

    def to_csv(self, path) -> None:
        """Write the table (one row per attractor, its first section point and largest
        multiplier) as CSV; the parameters and the counts as ``#`` comments."""
        p, c = self.params, self.counts()
        comments = [
            f"zener.basins.attractors at Omega={self.Omega!r}, phase={self.phase!r}",
            f"N={p.N!r} xi0={p.xi0!r} gamma={p.gamma!r} X0={p.X0!r}",
            ", ".join(f"{c[n]} {n}" for n in LABELS) + f" of {self.label.size} starts",
        ]
        mu = self.multipliers[:, 0]
        columns = {
            "attractor": np.arange(len(self)),
            "period": self.period,
            "X": self.X,
            "Z": self.Z,
            "mu_abs": np.abs(mu),
            "mu_re": mu.real,
            "mu_im": mu.imag,
            "stable": self.stable.astype(int),
            "count": self.count,
            "branch": self.branch,
            "crossing": self.crossing,
            "y0_z": self.y0[:, 0],
            "y0_dz": self.y0[:, 1],
            "y0_ddz": self.y0[:, 2],
        }
        write_table(path, comments, columns)


def _at_phase_zero(phase: float) -> bool:
    return abs(math.remainder(phase, 2.0 * math.pi)) < 1e-12


def _refine(W: float, p: Params, k: int, y: np.ndarray, phase: float):
    """(X, Z, multipliers, refined, y0) of the attractor through section point ``y``."""
    nan3 = np.full(3, np.nan + 0j)
    if not _at_phase_zero(phase):
        return np.nan, np.nan, nan3, False, y
    if k == 1:
        o = shooting.solve(W, p, y0=y)
        if o.ok[0]:
            return float(o.X[0]), float(o.Z[0]), o.multipliers[0], True, o.y0[0]
    T = 2.0 * math.pi / W
    ts = engine.simulate(
        W,
        p,
        t_end=k * T,
        t=np.array([0.0, k * T]),
        window=1.0,
        method="dop853",
        rtol=PEAK_RTOL,
        atol=PEAK_RTOL,
        y0=y,
    )
    return ts.X, ts.Z, nan3, False, y


def _crossings(b, W: float, p: Params) -> np.ndarray:
    """X of the orbits where branch ``b`` crosses ``Omega``, refined by shooting from the
    interpolated start, in ascending order of Z (lower, middle, upper)."""
    Om, y0 = np.asarray(b.Omega), np.asarray(b.y0)
    s = np.sign(Om - W)
    i = np.flatnonzero(s[:-1] * s[1:] <= 0)
    if i.size == 0:
        return np.array([])
    f = ((W - Om[i]) / np.where(Om[i + 1] != Om[i], Om[i + 1] - Om[i], 1.0))[:, None]
    o = shooting.solve(np.full(i.size, W), p, y0=y0[i] + f * (y0[i + 1] - y0[i]))
    X, Z = o.X[o.ok], o.Z[o.ok]
    # a crossing at a grid point is found twice: keep one of each orbit
    _, first = np.unique(np.round(Z, 9), return_index=True)
    return X[first]


def _default_branches(W: float, p: Params):
    return shooting.branches(p, (W / BRANCH_SPAN, W * BRANCH_SPAN))


def _match(X: float, crossings) -> tuple[int, int, float]:
    for j, Xs in enumerate(crossings):
        hit = np.flatnonzero(np.abs(Xs - X) <= BRANCH_TOL * max(1.0, X))
        if hit.size:
            return j, int(hit[0]), float(Xs[hit[0]])
    return -1, -1, np.nan


def _labels(status: np.ndarray, group: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Per start: its attractor's index (``order`` maps group -> index), or a LABELS code."""
    label = np.full(status.shape, LABELS["failed"], dtype=np.int64)
    for name in ("escaped", "unsettled", "cancelled"):
        label[status == name] = LABELS[name]
    ok = group >= 0
    label[ok] = order[group[ok]]
    return label


def classify(
    W: float, p: Params, res, branches=None, tol: float = IDENTIFY_TOL, wall_time: float = 0.0
) -> Attractors:
    """The attractors of an ensemble run ``res`` (a StartResults), refined and matched."""
    X0 = p.X0
    group, m = identify(res.orbit, res.period, res.ok, W, X0, tol)
    period = np.zeros(m, dtype=np.int64)
    count = np.bincount(group[group >= 0], minlength=m)
    points = np.full((m, res.orbit.shape[1], 3), np.nan)
    for g in range(m):
        members = np.flatnonzero(group == g)
        ks = res.period[members]
        period[g] = np.bincount(ks).argmax()  # the same for all but a degenerate tie
        first = members[ks == period[g]][0]
        points[g] = res.orbit[first]
    refined = [_refine(W, p, int(period[g]), points[g, 0], res.phase) for g in range(m)]
    X = np.array([r[0] for r in refined], dtype=float).reshape(m)
    Z = np.array([r[1] for r in refined], dtype=float).reshape(m)
    mu = np.array([r[2] for r in refined], dtype=complex).reshape(m, 3)
    ok_shoot = np.array([r[3] for r in refined], dtype=bool).reshape(m)
    y0 = np.array([r[4] for r in refined], dtype=float).reshape(m, 3)
    stable = ok_shoot & np.all(np.abs(np.nan_to_num(mu, nan=np.inf)) < 1.0, axis=1)
    branch = np.full(m, -1, dtype=np.int64)
    crossing = np.full(m, -1, dtype=np.int64)
    branch_X = np.full(m, np.nan)
    one = ok_shoot & (period == 1)
    if one.any() and branches is not False:
        if branches is None:
            branches = _default_branches(W, p)
        crossings = [
            _crossings(b, W, p) if b.settings.get("period", 1) == 1 else np.array([])
            for b in branches
        ]
        for i in np.flatnonzero(one):
            branch[i], crossing[i], branch_X[i] = _match(float(X[i]), crossings)
    # attractors by ascending peak (the unknown last), then by their starts
    order_g = np.lexsort((-count, np.nan_to_num(X, nan=np.inf)))
    order = np.empty(m, dtype=np.int64)
    order[order_g] = np.arange(m)
    o = order_g
    return Attractors(
        Omega=W,
        phase=res.phase,
        period=period[o],
        points=points[o],
        y0=y0[o],
        X=X[o],
        Z=Z[o],
        multipliers=mu[o],
        stable=stable[o],
        refined=ok_shoot[o],
        count=count[o],
        branch=branch[o],
        crossing=crossing[o],
        branch_X=branch_X[o],
        label=_labels(res.status, group, order),
        status=res.status,
        branches=branches if branches is not False else None,
        params=p,
        settings={**res.settings, "identify_tol": tol},
        wall_time=wall_time,
    )


def _run_options(max_periods, max_period, recurrence_tol, confirm, threads, progress, cancel):
    return dict(
        max_periods=max_periods,
        max_period=max_period,
        recurrence_tol=recurrence_tol,
        confirm=confirm,
        threads=threads,
        progress=checks.progress(progress),
        cancel=cancel,
    )


def attractors(
    Omega: float,
    p: Params,
    starts=None,
    phase: float = 0.0,
    *,
    branches=None,
    tol: float = IDENTIFY_TOL,
    max_periods: int = MAX_PERIODS,
    max_period: int = MAX_PERIOD,
    recurrence_tol: float = RECURRENCE_TOL,
    confirm: int = CONFIRM,
    threads=None,
    progress: bool = False,
    cancel=None,
) -> Attractors:
    """The attractors that many starts of one ``(Omega, p)`` settle onto.

    Each start is integrated until it escapes or its stroboscopic map (the state at
    ``tau0 + m T``) recurs with a period ``k <= max_period``
    (:func:`zener._solvers.ensemble.run_starts`); the settled starts are grouped by
    their section points (two starts are on the same attractor if any of their orbit
    points coincide to ``tol``); starts that did not settle within the budget are
    counted as ``unsettled`` and never merged into an attractor.

    Parameters
    ----------
    Omega : float
        Frequency ratio (> 0).
    p : Params
    starts : array_like, shape (n, 3), optional
        States ``(z, z', z'')`` in length units at ``tau0 = phase / Omega``.  Default:
        the :data:`DEFAULT_GRID` x :data:`DEFAULT_GRID` grid of the rest plane
        (``x``, ``v`` over :data:`DEFAULT_RANGE`, see :func:`basin`).
    phase : float, optional
        Forcing phase of the starts, radians.
    branches : BranchSet, False or None, optional
        Continuation the period-1 attractors are matched with (a
        :class:`zener.periodic.BranchSet`, e.g. from :func:`zener.periodic.branches` or
        :func:`zener.hb.branches`); None: :func:`zener.periodic.branches` over
        ``Omega / BRANCH_SPAN`` to ``Omega * BRANCH_SPAN``; False: no match.
    tol : float, optional
        Identification distance (:data:`IDENTIFY_TOL`).
    max_periods, max_period, recurrence_tol, confirm : optional
        The budget and the recurrence test of ``run_starts``.
    threads, progress, cancel : optional
        As in :func:`zener.sweep`; Ctrl-C stops within a fraction of a second.

    Returns
    -------
    Attractors

    References
    ----------
    Eq. 18 (the ODE) and eqs. 30-38 (stability, here from the exact monodromy) of the
    source paper.
    """
    W = checks.positive("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    tol = checks.positive("tol", tol)
    if starts is None:
        g = np.linspace(*DEFAULT_RANGE, DEFAULT_GRID)
        xs, vs = np.meshgrid(g, g, indexing="ij")
        starts = ensemble.rest_plane_starts(W, p, xs, vs, phase)
    start = time.perf_counter()
    res = ensemble.run_starts(
        W,
        p,
        starts,
        phase,
        **_run_options(max_periods, max_period, recurrence_tol, confirm, threads, progress, cancel),
    )
    return classify(W, p, res, branches, tol, time.perf_counter() - start)


# ---------------------------------------------------------------- basins


def _check_range(name: str, value) -> tuple[float, float]:
    lo, hi = checks.pair(name, value)
    lo, hi = checks.real(f"{name}[0]", lo), checks.real(f"{name}[1]", hi)
    if not hi > lo:
        raise ValueError(
            f"{name} must be an increasing pair (an empty plane otherwise), got {value!r}"
        )
    return lo, hi


def _check_resolution(value) -> tuple[int, int]:
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        value = (value, value)
    nx, nv = checks.pair("resolution", value)
    return (
        checks.integer("resolution[0]", nx, 2, MAX_RESOLUTION),
        checks.integer("resolution[1]", nv, 2, MAX_RESOLUTION),
    )


def _check_plane(value) -> tuple[str, str]:
    plane = tuple(value) if isinstance(value, (tuple, list)) else value
    if plane not in PLANES:
        listed = ", ".join(str(k) for k in PLANES)
        raise ValueError(f"plane must be one of {listed}; got {value!r}")
    return plane


def plane_starts(W: float, p: Params, plane, xs, vs, phase: float) -> np.ndarray:
    """The (n, 3) starts of the plane's points (xs, vs)."""
    if PLANES[plane] == "absolute":
        xs, vs = xs - math.cos(phase), vs + W * math.sin(phase)
    return ensemble.rest_plane_starts(W, p, xs, vs, phase)


def to_plane(W: float, p: Params, plane, y: np.ndarray, phase: float) -> np.ndarray:
    """States ``(..., 3)`` (length units) as the plane's coordinates ``(..., 2)``."""
    u = np.asarray(y)[..., :2] / p.X0
    if PLANES[plane] == "absolute":
        u = u + np.array([math.cos(phase), -W * math.sin(phase)])
    return u


def basin(
    Omega: float,
    p: Params,
    x_range=DEFAULT_RANGE,
    v_range=DEFAULT_RANGE,
    resolution=DEFAULT_RESOLUTION,
    phase: float = 0.0,
    plane=("x", "v"),
    *,
    branches=None,
    tol: float = IDENTIFY_TOL,
    max_periods: int = MAX_PERIODS,
    max_period: int = MAX_PERIOD,
    recurrence_tol: float = RECURRENCE_TOL,
    confirm: int = CONFIRM,
    threads=None,
    progress: bool = False,
    cancel=None,
):
    """The basins of attraction over a grid of the plane of starts.

    Parameters
    ----------
    Omega : float
        Frequency ratio (> 0).
    p : Params
    x_range, v_range : pair of float, optional
        Bounds of the plane's two axes (finite, increasing), in units of X0 (the
        velocity per unit of nondimensional time).
    resolution : int or pair of int, optional
        Grid points per axis, each in ``[2, MAX_RESOLUTION]`` (:data:`MAX_RESOLUTION`
        = 1024).
    phase : float, optional
        Forcing phase of the starts, radians (``tau0 = phase / Omega``).
    plane : ("x", "v") or ("x_abs", "v_abs"), optional
        The mass's displacement and velocity relative to the base (default; ``x = v =
        0`` at phase 0 is the engine's rest start) or absolute; the second spring
        unstretched, eq. 11 giving ``z''`` (:data:`PLANES`).
    branches, tol, max_periods, max_period, recurrence_tol, confirm, threads, progress, \
cancel : optional
        As in :func:`attractors`.

    Returns
    -------
    xarray.Dataset
        Coordinates the plane's two axes; ``label`` (int: the attractor's index in the
        ``attractor_*`` attributes, -1 escaped, -2 unsettled, -3 failed or ran out of
        steps, -4 cancelled), ``t_escape``, ``t_settled`` (nondimensional time from the
        start, NaN if none), ``period`` (0 unless settled); attributes: the parameters,
        Omega, phase, plane, ranges, settings, the attractors' table (``attractor_period``,
        ``attractor_X``, ``attractor_Z``, ``attractor_mu_abs``, ``attractor_stable``,
        ``attractor_count``, ``attractor_branch``, ``attractor_crossing``) and their
        section points in plane coordinates (``section_x``, ``section_v``,
        ``section_label``).  :func:`to_netcdf` and :func:`to_csv` write it.

    Raises
    ------
    ValueError
        For an empty plane, non-finite bounds, a resolution out of range, or any other
        bad argument, naming it and its value.

    References
    ----------
    Eqs. 11-12 (the plane's rest state) and 18 of the source paper.
    """
    xr = _require("xarray")
    W = checks.positive("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    plane = _check_plane(plane)
    xlo, xhi = _check_range("x_range", x_range)
    vlo, vhi = _check_range("v_range", v_range)
    nx, nv = _check_resolution(resolution)
    checks.memory("resolution", nx * nv, 512, "starts")
    xs = np.linspace(xlo, xhi, nx)
    vs = np.linspace(vlo, vhi, nv)
    gx, gv = np.meshgrid(xs, vs, indexing="ij")
    start = time.perf_counter()
    res = ensemble.run_starts(
        W,
        p,
        plane_starts(W, p, plane, gx, gv, phase),
        phase,
        **_run_options(max_periods, max_period, recurrence_tol, confirm, threads, progress, cancel),
    )
    a = classify(W, p, res, branches, tol, time.perf_counter() - start)
    shape = (nx, nv)
    sec_owner = np.repeat(np.arange(len(a)), a.period)
    sec = np.concatenate([a.points[i, :k] for i, k in enumerate(a.period)] or [np.zeros((0, 3))])
    uv = to_plane(W, p, plane, sec, phase)
    ax, av = plane
    attrs = {
        "N": p.N,
        "xi0": p.xi0,
        "gamma": p.gamma,
        "X0": p.X0,
        "Omega": W,
        "phase": phase,
        "plane": f"{ax},{av}",
        "x_range": np.array([xlo, xhi]),
        "v_range": np.array([vlo, vhi]),
        "labels": "; ".join(f"{v} {k}" for k, v in LABELS.items()),
        "wall_time": a.wall_time,
        "attractor_period": a.period,
        "attractor_X": a.X,
        "attractor_Z": a.Z,
        "attractor_mu_abs": np.abs(a.multipliers[:, 0]),
        "attractor_stable": a.stable.astype(np.int64),
        "attractor_count": a.count,
        "attractor_branch": a.branch,
        "attractor_crossing": a.crossing,
        "section_x": uv[:, 0],
        "section_v": uv[:, 1],
        "section_label": sec_owner,
    }
    attrs.update({f"n_{k}": int(np.count_nonzero(a.label == v)) for k, v in LABELS.items()})
    for key, value in a.settings.items():
        attrs[f"setting_{key}"] = value if isinstance(value, (int, float, str)) else repr(value)
    dims = (ax, av)
    return xr.Dataset(
        {
            "label": (dims, a.label.reshape(shape)),
            "t_escape": (dims, res.t_escape.reshape(shape)),
            "t_settled": (dims, res.t_settled.reshape(shape)),
            "period": (dims, res.period.reshape(shape)),
        },
        coords={ax: xs, av: vs},
        attrs=netcdf_attributes(attrs),
    )


def to_netcdf(ds, path) -> None:
    """Write a basin (or erosion) Dataset to netCDF, atomically."""
    with files.atomic_path(path, "path", (".nc",)) as tmp:
        ds.to_netcdf(tmp)


def to_csv(ds, path) -> None:
    """Write a basin (or erosion) Dataset as CSV, atomically: one row per grid point (per
    X0), the scalar attributes as ``#`` comments, array attributes as comma lists."""
    comments = []
    for k, v in ds.attrs.items():
        text = ",".join(f"{x:.17g}" if isinstance(x, float) else str(x) for x in np.ravel(v))
        comments.append(f"{k}: {text}")
    frame = ds.to_dataframe().reset_index()
    columns = {name: frame[name].to_numpy() for name in frame.columns}
    write_table(path, comments, columns)


# ---------------------------------------------------------------- integrity


@dataclass(frozen=True)
class Integrity:
    """Integrity measures of one basin (see :func:`integrity`).

    Attributes
    ----------
    gim : float
        Global integrity measure: the safe fraction of the plane.
    gim_normalised : float
        ``gim / reference``.
    reference : float
    integrity_factor : float
        Radius of the largest disc inside the safe basin (plane scaled to ``[-1, 1]^2``).
    integrity_centre : tuple of float
        Its centre, in the plane's coordinates.
    lim : ndarray
        Local integrity measure of each attractor (NaN if its section points lie outside
        the plane).
    cell : float
        The grid's resolution in the scaled units (the larger spacing): the measures'
        radii are good to about one cell.
    """

    gim: float
    gim_normalised: float
    reference: float
    integrity_factor: float
    integrity_centre: tuple
    lim: np.ndarray
    cell: float


def _padded_edt(mask: np.ndarray, sampling) -> np.ndarray:
    """Distance of each cell to the nearest cell outside ``mask``, the plane's outside
    counting as outside (one ring of cells beyond the edge)."""
    ndimage = _require("scipy.ndimage")
    padded = np.pad(mask, 1, constant_values=False)
    return ndimage.distance_transform_edt(padded, sampling=sampling)[1:-1, 1:-1]


def integrity(ds, reference: float | None = None) -> Integrity:
    """Global and local integrity measures and the integrity factor of a basin.

    The plane is scaled to the square ``[-1, 1]^2`` (each axis by its half-width) and
    the outside of the plane counts as unsafe.

    Parameters
    ----------
    ds : xarray.Dataset
        A basin from :func:`basin`.
    reference : float, optional
        The safe fraction GIM is normalised by; default 1, its small-X0 value (the
        linear limit has one attractor whose basin is the whole plane).

    Returns
    -------
    Integrity

    References
    ----------
    Soliman & Thompson 1989 (GIM); Lenci & Rega 2003, 2011 (LIM, IF): see the module.
    """
    reference = 1.0 if reference is None else checks.positive("reference", reference)
    ax, av = str(ds.attrs["plane"]).split(",")
    label = np.asarray(ds["label"].transpose(ax, av))
    xs, vs = np.asarray(ds[ax]), np.asarray(ds[av])
    hx, hv = (xs[-1] - xs[0]) / 2.0, (vs[-1] - vs[0]) / 2.0
    sampling = ((xs[1] - xs[0]) / hx, (vs[1] - vs[0]) / hv)
    safe = label >= 0
    gim = float(np.count_nonzero(safe) / safe.size)
    d = _padded_edt(safe, sampling)
    i, j = np.unravel_index(int(np.argmax(d)), d.shape)
    m = len(np.atleast_1d(ds.attrs["attractor_period"]))
    lim = np.full(m, np.nan)
    sx = np.atleast_1d(ds.attrs["section_x"])
    sv = np.atleast_1d(ds.attrs["section_v"])
    owner = np.atleast_1d(ds.attrs["section_label"])
    for a in range(m):
        da = _padded_edt(label == a, sampling)
        inside = [
            (x, v)
            for x, v, o in zip(sx, sv, owner)
            if o == a and xs[0] <= x <= xs[-1] and vs[0] <= v <= vs[-1]
        ]
        if len(inside) == int(np.count_nonzero(owner == a)) and inside:
            r = [da[np.abs(xs - x).argmin(), np.abs(vs - v).argmin()] for x, v in inside]
            lim[a] = float(min(r))
    return Integrity(
        gim=gim,
        gim_normalised=gim / reference,
        reference=reference,
        integrity_factor=float(d[i, j]),
        integrity_centre=(float(xs[i]), float(vs[j])),
        lim=lim,
        cell=float(max(sampling)),
    )


def erosion(
    Omega: float,
    p: Params,
    X0_values,
    x_range=DEFAULT_RANGE,
    v_range=DEFAULT_RANGE,
    resolution=(41, 41),
    phase: float = 0.0,
    plane=("x", "v"),
    *,
    max_periods: int = MAX_PERIODS,
    threads=None,
    progress: bool = False,
    cancel=None,
):
    """Erosion profiles: the integrity measures of the basin as the base amplitude grows.

    At each ``X0`` of ``X0_values`` the basin of ``p.replace(X0=X0)`` is computed over
    one physical window of starts: the ranges are in units of the first X0, and passed
    to :func:`basin` as ``range * X0_values[0] / X0``, so the scaled plane of
    :func:`integrity` is the same window at every X0.

    Parameters
    ----------
    Omega : float
    p : Params
    X0_values : array_like
        Base amplitudes (finite, > 0, ascending), at least one.
    x_range, v_range, resolution, phase, plane, max_periods, threads, cancel : optional
        As in :func:`basin` (the ranges in units of the first X0).
    progress : bool, optional
        A progress bar over the X0 values.

    Returns
    -------
    xarray.Dataset
        Over ``X0``: ``gim`` (safe fraction), ``integrity_factor``, ``lim`` (the local
        measure of the attractor of the grid cell nearest the rest start ``x = v = 0``,
        NaN if that cell is not safe), ``n_attractors``, ``escaped`` (fraction), and
        ``gim_normalised``, ``integrity_factor_normalised``, ``lim_normalised`` (each
        over its value at the first X0).

    References
    ----------
    Thompson 1989 and Soliman & Thompson 1989 (erosion profiles); Lenci & Rega 2011:
    see the module.
    """
    xr = _require("xarray")
    W = checks.positive("Omega", Omega)
    p = params.check(p)
    X0s = np.array(checks.positive_array("X0_values", X0_values), dtype=float, ndmin=1)
    if X0s.ndim != 1 or X0s.size == 0 or np.any(np.diff(X0s) <= 0):
        raise ValueError(f"X0_values must be a non-empty ascending 1-D array, got {X0_values!r}")
    plane = _check_plane(plane)
    x_range, v_range = _check_range("x_range", x_range), _check_range("v_range", v_range)
    progress = checks.progress(progress)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=X0s.size, desc="X0", leave=False)
    out = {k: np.full(X0s.size, np.nan) for k in ("gim", "integrity_factor", "lim", "escaped")}
    n_attr = np.zeros(X0s.size, dtype=np.int64)
    try:
        for i, X0 in enumerate(X0s):
            if cancel is not None and cancel.is_set():
                break  # the X0 values not reached stay NaN
            s = X0s[0] / X0
            ds = basin(
                W,
                p.replace(X0=float(X0)),
                (x_range[0] * s, x_range[1] * s),
                (v_range[0] * s, v_range[1] * s),
                resolution,
                phase,
                plane,
                branches=False,
                max_periods=max_periods,
                threads=threads,
                cancel=cancel,
            )
            m = integrity(ds)
            ax, av = plane
            label = np.asarray(ds["label"].transpose(ax, av))
            rest = label[np.abs(ds[ax].values).argmin(), np.abs(ds[av].values).argmin()]
            out["gim"][i] = m.gim
            out["integrity_factor"][i] = m.integrity_factor
            out["lim"][i] = m.lim[rest] if rest >= 0 else np.nan
            out["escaped"][i] = float(np.mean(label == LABELS["escaped"]))
            n_attr[i] = m.lim.size
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    data = {k: ("X0", v) for k, v in out.items()}
    data["n_attractors"] = ("X0", n_attr)
    for k in ("gim", "integrity_factor", "lim"):
        first = out[k][0]
        data[f"{k}_normalised"] = ("X0", out[k] / first if first > 0 else np.full(X0s.size, np.nan))
    attrs = {
        "N": p.N,
        "xi0": p.xi0,
        "gamma": p.gamma,
        "Omega": W,
        "phase": phase,
        "plane": f"{plane[0]},{plane[1]}",
        "x_range": np.array(x_range),
        "v_range": np.array(v_range),
        "ranges_in_units_of": "the first X0",
        "resolution": np.array(_check_resolution(resolution)),
    }
    return xr.Dataset(data, coords={"X0": X0s}, attrs=netcdf_attributes(attrs))
