"""Every branch of periodic orbits in a frequency range: starts, deduplication, the set.

Shooting (:func:`zener.periodic.branches`) and multi-harmonic balance
(:func:`zener.hb.branches`) share this machinery; each gives it three callables (a
:class:`Solver`): solve a batch of starts, read the start vector of a solved orbit, and
trace a branch from one.  Starts come from every real root of the single-harmonic cubic
(eqs. 21-24) on a log grid of the range, from a sweep from rest (:func:`zener.sweep`) and
from both slow hysteresis sweeps (``direction="up"`` and ``"down"``) on the same grid.
Each start is first solved; the orbit found is tested against the branches already traced
(:func:`on_branches`: interpolated in ``ln Omega`` on each monotone piece of a branch, so a
branch with folds is tested on each of its sheets) and traced, in both directions, only if
it lies on none.  This deduplication, not deflation, is used: it costs one interpolation per
start, needs no change of the solvers' residuals, and the starts that lie on a branch are
counted on it (:attr:`BranchSet.confirmed`), which says how well the grid covers it.

References
----------
Eqs. 18, 21-24 (the cubic's roots, the starts) and 30-38 (stability) of the source paper.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .._analytic import single_harmonic
from .._base import checks
from .._base.params import Params
from .._output.files import write_table
from .._output.tables import Tables
from . import engine, orbits
from .results import Branch, SpecialPoints, full_basis_coefficients

__all__ = [
    "BranchSet",
    "Origin",
    "Connection",
    "SetSpecialPoints",
    "Solver",
    "find",
    "on_branches",
    "join",
    "SOURCES",
    "N_STARTS",
    "MATCH_TOL",
    "DUPLICATE_FRACTION",
    "CONNECT_TOL",
    "MAX_BRANCHES",
    "SET_STATUS_MESSAGES",
    "SWEEP_SETTLE",
    "GIVE_UP",
    "SWITCH_KINDS",
    "SWITCH_DEPTH",
]

#: Where a branch's start came from (:attr:`Origin.source`); ``"switch"`` is for branches
#: switched onto at a special point of another (:attr:`Origin.parent`), ``"mirror"`` for
#: the mirror image of a switched asymmetric branch.
SOURCES = ("cubic", "rest_sweep", "sweep_up", "sweep_down", "switch", "mirror")
#: Special-point kinds branches are switched at (:attr:`Solver.switch`).
SWITCH_KINDS = ("pitchfork", "period_doubling")
#: Default depth of the tree of switched branches: the asymmetric pairs of the branches
#: found from starts (1); 2 adds the period-2 branches of those pairs, at some 4x the
#: cost of the rest on the X0 = 1.5 case (its corrector takes 4-5 iterations a point,
#: the step stays near 0.005), so it is asked for.
SWITCH_DEPTH = 1
#: Grid frequencies (log-spaced, both ends included) of the cubic's roots and the sweeps.
N_STARTS = 16
#: A solved start is on a branch when its ``Z`` and its scaled ``y0`` (``(z, z'/Omega,
#: z''/Omega^2)``) are both within this, relative, of the branch interpolated at its Omega.
#: Distinct branches at one frequency differ by far more; the interpolation between
#: continuation points errs by far less (1e-4 on the resonance peak of Fig. 18 (a)).
MATCH_TOL = 1e-2
#: A newly traced branch whose points lie on the branches already traced (to MATCH_TOL)
#: at least this often is a duplicate (its start was missed by the test) and dropped.
DUPLICATE_FRACTION = 0.9
#: Two branches meet at special points of one kind whose Omega and Z agree to this,
#: relative (located points agree to 1e-10; interpolated ones, as period doublings, to
#: about 1e-4).
CONNECT_TOL = 1e-3
#: The sweeps' ``settle`` (:func:`zener.sweep`): a start needs only to lie in an orbit's
#: basin (it is solved by Newton next), not the paper's 600 time units.
SWEEP_SETTLE = 1e-6
#: Default bound on the number of branches traced.
MAX_BRANCHES = 16
#: What a set's own statuses (:attr:`BranchSet.status`) mean and what to try.
SET_STATUS_MESSAGES = {
    "ok": "every start was tested",
    "max_branches": "max_branches was reached with starts left untested: raise max_branches",
    "cancelled": "stopped on request; the branches traced so far are kept",
    "no_orbit": "no start converged to an orbit (settings['start_statuses'] counts why; "
    "the solver gives up after GIVE_UP frequencies without one)",
}
#: Frequencies of starts tried, from the low end, before a set with no orbit at all gives
#: up (status ``"no_orbit"``): a solver that fails there (say ``max_steps`` at an extreme
#: stiffness) would fail slowly at every other start too.
GIVE_UP = 3


@dataclass(frozen=True)
class Origin:
    """Where a branch of a :class:`BranchSet` came from.

    Attributes
    ----------
    source : str
        One of :data:`SOURCES`: ``"cubic"`` (a root of the single-harmonic cubic),
        ``"rest_sweep"`` (the sweep from rest), ``"sweep_up"``, ``"sweep_down"`` (the
        slow hysteresis sweeps), ``"switch"`` (switched onto at ``parent``), ``"mirror"``
        (the mirror image of the asymmetric branch ``parent[0]``).
    Omega : float
        Frequency of the start.
    root : str or None
        The cubic's root (``"lower"``, ``"middle"``, ``"upper"``), for ``"cubic"``.
    parent : (int, int) or None
        ``(branch id, index into that branch's special points)`` of the pitchfork or
        period doubling a switched branch leaves from (``(branch id, -1)`` for a mirror
        image: the branch it is the image of); None for a branch found from a start.
    depth : int
        0 for a branch found from a start, its parent's depth + 1 for a switched one (a
        mirror image has its image's).
    kind : str or None
        The kind of the special point a switched branch (or its mirror image) was born at.
    """

    source: str
    Omega: float
    root: str | None = None
    parent: tuple[int, int] | None = None
    depth: int = 0
    kind: str | None = None

    def __str__(self) -> str:
        what = {
            "cubic": f"cubic root {self.root!r}",
            "rest_sweep": "sweep from rest",
            "sweep_up": "sweep up",
            "sweep_down": "sweep down",
            "switch": f"born at the {(self.kind or '').replace('_', ' ')} "
            f"(special point {self.parent[1] if self.parent else None}) of branch "
            f"{self.parent[0] if self.parent else None}",
            "mirror": f"mirror image of branch {self.parent[0] if self.parent else None}",
        }[self.source]
        return f"{what} at Omega={self.Omega:.6g}"


@dataclass(frozen=True)
class Connection:
    """Two branches sharing a special point: ``special[index]`` of branch ``branch`` and
    ``special[other_index]`` of branch ``other`` (``branch < other``)."""

    branch: int
    index: int
    other: int
    other_index: int
    kind: str
    Omega: float


@dataclass(frozen=True)
class SetSpecialPoints(SpecialPoints):
    """:class:`zener.periodic.SpecialPoints` of every branch of a set, with ``branch``,
    each point's branch id (``index`` is into that branch's points)."""

    branch: np.ndarray

    def select(self, kind: str) -> SetSpecialPoints:
        m = self.kind == kind
        return SetSpecialPoints(*(getattr(self, f)[m] for f in self.__dataclass_fields__))


@dataclass(frozen=True)
class Solver:
    """What :func:`find` needs of a solver.

    ``guess(W, Z, psi)``: the solver's Newton starts (one row per ``W``) from the
    single-harmonic orbit ``z = Z cos(Omega tau + psi)`` (``Z`` in length units);
    ``solve(W, guesses)``: a PeriodicResult from them; ``trace(W0, guess, direction)``: a
    :class:`Branch` from one (the raw start, as ``continuation`` takes its own: the branch
    through the low end is then that of ``continuation(p, Omega_range)``).  Optional:
    ``switch(branch, i)``, the Branch leaving its special point ``i`` (a pitchfork or a
    period doubling), and ``mirror(branch)``, a switched asymmetric branch's mirror image;
    ``switch_kinds``, the special-point kinds ``switch`` leaves from (harmonic balance
    above ``H = 15``: pitchforks only, its period-2 basis would not fit).
    """

    guess: Callable
    solve: Callable
    trace: Callable
    switch: Callable | None = None
    mirror: Callable | None = None
    switch_kinds: tuple = SWITCH_KINDS


def _scaled_y0(Omega, y0):
    W = np.asarray(Omega, float)[..., None]
    return np.asarray(y0, float) / np.concatenate([np.ones_like(W), W, W**2], axis=-1)


def _pieces(Omega):
    """``(start, stop)`` of the runs of a branch where Omega is monotone (split at folds)."""
    d = np.sign(np.diff(Omega))
    cuts = np.flatnonzero(d[1:] * d[:-1] < 0) + 1
    edges = np.concatenate([[0], cuts, [len(Omega) - 1]])
    return [(int(a), int(b) + 1) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def on_branches(Omega, Z, y0, branches, tol: float = MATCH_TOL) -> np.ndarray:
    """The id of the branch each orbit ``(Omega, Z, y0)`` lies on, -1 where none.

    Each branch is cut at its folds into pieces monotone in Omega and interpolated
    linearly in ``ln Omega`` on each (several sheets at one Omega, past folds, are each
    tested); an orbit is on it when ``Z`` and the scaled ``y0`` (``(z, z'/Omega,
    z''/Omega^2)``) agree to ``tol``, relative.
    """
    Omega, Z = np.atleast_1d(np.asarray(Omega, float)), np.atleast_1d(np.asarray(Z, float))
    y = _scaled_y0(Omega, np.atleast_2d(y0))
    found = np.full(len(Omega), -1)
    lnW = np.log(Omega)
    for k, b in enumerate(branches):
        yb = _scaled_y0(b.Omega, b.y0)
        for a, c in _pieces(b.Omega):
            w = np.log(b.Omega[a:c])
            order = np.argsort(w)
            w = w[order]
            inside = (found < 0) & (lnW >= w[0]) & (lnW <= w[-1])
            if not inside.any():
                continue
            x = lnW[inside]
            Zi = np.interp(x, w, b.Z[a:c][order])
            yi = np.stack([np.interp(x, w, yb[a:c, j][order]) for j in range(3)], axis=-1)
            dZ = np.abs(Z[inside] - Zi) <= tol * np.maximum(np.abs(Z[inside]), np.abs(Zi))
            scale = np.maximum(np.linalg.norm(y[inside], axis=-1), np.linalg.norm(yi, axis=-1))
            dy = np.linalg.norm(y[inside] - yi, axis=-1) <= tol * scale
            hit = np.flatnonzero(inside)[dZ & dy]
            found[hit] = k
    return found


def join(down: Branch, up: Branch) -> Branch:
    """One branch from two traces from the same start, ``down`` reversed then ``up``
    (the start once): points in order along the branch, ``s`` from its first point,
    ``dOmega_ds`` and the special points' indices and arclengths mapped to it."""
    m = len(down.Omega)
    rev = slice(m - 1, 0, -1)  # down's points but its first (the start, up's first)

    def cat(a, b):
        return np.concatenate([a[rev], b])

    fields = {
        name: cat(getattr(down, name), getattr(up, name))
        for name in ("Omega", "X", "Z", "X_h", "Z_h", "multipliers", "stable", "y0")
        + ("iterations", "residual")
    }
    s_end = down.s[-1]
    fields["s"] = np.concatenate([s_end - down.s[rev], s_end + up.s])
    fields["dOmega_ds"] = cat(-down.dOmega_ds, up.dOmega_ds)
    sd, su = down.special, up.special
    back = slice(None, None, -1)
    sp = {
        f: np.concatenate([getattr(sd, f)[back], getattr(su, f)])
        for f in SpecialPoints.__dataclass_fields__
    }
    sp["index"] = np.concatenate([m - 2 - sd.index[back], m - 1 + su.index])
    sp["s"] = np.concatenate([s_end - sd.s[back], s_end + su.s])
    coefficients = segments = None
    if up.coefficients is not None and down.coefficients is not None:
        coefficients = cat(down.coefficients, up.coefficients)
    if up.segments is not None and down.segments is not None:
        segments = cat(down.segments, up.segments)
    bad = [b.status for b in (down, up) if b.status != "ok"]
    return Branch(
        **fields,
        special=SpecialPoints(**sp),
        status=bad[0] if bad else "ok",
        params=up.params,
        settings={**up.settings, "direction": "both"},
        wall_time=down.wall_time + up.wall_time,
        coefficients=coefficients,
        segments=segments,
    )


def connections(branches, tol: float = CONNECT_TOL) -> tuple[Connection, ...]:
    """Pairs of branches with a special point of one kind in common (Omega and Z to
    ``tol``, relative)."""
    out: list[Connection] = []
    for i, a in enumerate(branches):
        for j in range(i + 1, len(branches)):
            b = branches[j].special
            for ia in range(len(a.special.kind)):
                w, z, kind = a.special.Omega[ia], a.special.Z[ia], a.special.kind[ia]
                if any(  # a branch passing the point twice meets the other there once
                    (c.branch, c.other, c.kind) == (i, j, kind) and abs(c.Omega - w) <= tol * w
                    for c in out
                ):
                    continue
                near = (
                    (b.kind == kind)
                    & (np.abs(b.Omega - w) <= tol * w)
                    & (np.abs(b.Z - z) <= tol * np.maximum(np.abs(z), np.abs(b.Z)))
                )
                for ib in np.flatnonzero(near)[:1]:
                    out.append(Connection(i, ia, j, int(ib), str(kind), float(w)))
    return tuple(out)


def _sweep_starts(s, p):
    """``(W, Z, psi)`` single-harmonic starts of the ok points of a sweep: ``z = x - x0``
    with ``x ~ X0 X_h1 cos(Omega tau + beta_h1)``."""
    ok = s.ok & np.isfinite(s.X_h1) & np.isfinite(s.beta_h1)
    c = s.X_h1[ok] * np.exp(1j * s.beta_h1[ok]) - 1.0
    return s.Omega[ok], p.X0 * np.abs(c), np.angle(c)


def _starts(p, W, sweeps, cancel):
    """Every start: ``(W, Z, psi, origins)`` ordered by Omega (cubic roots first at equal
    Omega), so the first is at the low end of the range."""
    Ws, Zs, psis, origins = [], [], [], []
    n_roots = single_harmonic.response(W, p).n_roots
    for root in ("lower", "middle", "upper"):
        keep = n_roots == 3 if root != "lower" else np.ones(len(W), bool)
        Z, psi = orbits.harmonic_start(W[keep], p, root)
        Ws.append(W[keep])
        Zs.append(Z)
        psis.append(psi)
        origins += [Origin("cubic", float(w), root) for w in W[keep]]
    if sweeps:
        for source, direction in (("rest_sweep", None), ("sweep_up", "up"), ("sweep_down", "down")):
            if cancel is not None and cancel.is_set():
                break
            s = engine.sweep(
                W, p, method="auto", direction=direction, settle=SWEEP_SETTLE, cancel=cancel
            )
            w, Z, psi = _sweep_starts(s, p)
            Ws.append(w)
            Zs.append(Z)
            psis.append(psi)
            origins += [Origin(source, float(x)) for x in w]
    W_all, Z_all, psi_all = (np.concatenate(a) for a in (Ws, Zs, psis))
    order = np.argsort(W_all, kind="stable")
    return W_all[order], Z_all[order], psi_all[order], [origins[i] for i in order]


def _trace_both(solver, W0, start, lo, hi):
    """The whole branch through a start: both directions, joined (one where W0 is an end,
    or where the first closed on itself)."""
    if W0 <= lo:
        return solver.trace(W0, start, "up")
    if W0 >= hi:
        return solver.trace(W0, start, "down")
    down = solver.trace(W0, start, "down")
    if down.status == "ok" and lo * (1 + 1e-9) < down.Omega[-1] < hi * (1 - 1e-9):
        return down  # ended inside the range: closed on itself, the whole branch
    return join(down, solver.trace(W0, start, "up"))


class _Switcher:
    """Switching at every pitchfork and period doubling of a set's branches, as they are
    found (so that a later start on a switched branch counts as confirming it).  Each
    special point once: the kind and Omega (to 1e-8) of those done, and of those a
    switched branch ends at (it has reached them), are skipped.  A period-2 branch is
    not switched from; an asymmetric pair's mirror image is listed and not switched from
    (its special points are the pair's, mirrored).  A switched branch lying on the
    branches already traced (a start found it first) is not kept."""

    def __init__(self, solver, depth_max, match_tol, cancel):
        self.solver, self.depth_max, self.match_tol, self.cancel = (
            solver,
            depth_max,
            match_tol,
            cancel,
        )
        self.done: list[tuple[str, float]] = []
        self.next = 0  # the first branch not yet switched from

    def _seen(self, kind, W):
        return any(k == kind and abs(w - W) <= 1e-8 * W for k, w in self.done)

    def _add(self, branches, origins, confirmed, b, origin, max_branches):
        if len(branches) >= max_branches:
            return "max_branches"
        branches.append(b)
        origins.append(origin)
        confirmed.append(0)
        return "ok"

    def run(self, branches, origins, confirmed, max_branches) -> str:
        """Switch from the branches not yet switched from (and from what that finds);
        the set's status."""
        if self.solver.switch is None or self.depth_max == 0:
            return "ok"
        while self.next < len(branches):
            k = self.next
            self.next += 1
            b, depth = branches[k], origins[k].depth
            if (
                depth >= self.depth_max
                or origins[k].source == "mirror"
                or b.settings.get("period", 1) != 1
            ):
                continue
            for i, (kind, W) in enumerate(zip(b.special.kind, b.special.Omega)):
                if kind not in self.solver.switch_kinds or self._seen(kind, W):
                    continue
                if self.cancel is not None and self.cancel.is_set():
                    return "cancelled"
                self.done.append((str(kind), float(W)))
                child = self.solver.switch(b, i)
                if child.status == "cancelled":
                    return "cancelled"
                self.done.extend(
                    (str(c), float(w))
                    for c, w in zip(child.special.kind, child.special.Omega)
                    if c == kind
                )
                if len(child.Omega) < 2 or (
                    np.mean(
                        on_branches(child.Omega, child.Z, child.y0, branches, self.match_tol) >= 0
                    )
                    >= DUPLICATE_FRACTION
                ):
                    continue
                origin = Origin("switch", float(W), parent=(k, i), depth=depth + 1, kind=str(kind))
                status = self._add(branches, origins, confirmed, child, origin, max_branches)
                if status == "ok" and kind == "pitchfork" and self.solver.mirror is not None:
                    image = Origin(
                        "mirror",
                        float(W),
                        parent=(len(branches) - 1, -1),
                        depth=depth + 1,
                        kind=str(kind),
                    )
                    status = self._add(
                        branches, origins, confirmed, self.solver.mirror(child), image, max_branches
                    )
                if status != "ok":
                    return status
        return "ok"


def find(
    solver: Solver,
    p: Params,
    Omega_range,
    starts=N_STARTS,
    sweeps: bool = True,
    max_branches: int = MAX_BRANCHES,
    match_tol: float = MATCH_TOL,
    progress: bool = False,
    cancel=None,
    settings: dict | None = None,
    switch_depth: int = 0,
) -> BranchSet:
    """Every branch in ``Omega_range`` that a start reaches (see the module's docstring),
    and (``switch_depth`` > 0, a solver that switches) those born at their pitchforks and
    period doublings, to that depth.

    ``Omega_range`` is checked by the caller; ``starts`` is a number of grid frequencies
    (log-spaced over the range, both ends included) or the frequencies themselves.
    """
    import time

    lo, hi = Omega_range
    if isinstance(starts, (int, np.integer)) and not isinstance(starts, bool):
        W = np.geomspace(lo, hi, checks.integer("starts", starts, 2, 10_000))
    else:
        W = np.unique(checks.frequencies(starts, "starts"))
        if W.min() < lo or W.max() > hi:
            raise ValueError(f"starts must lie in Omega_range {Omega_range!r}, got {starts!r}")
    max_branches = checks.integer("max_branches", max_branches, 1, 10_000)
    switch_depth = checks.integer("switch_depth", switch_depth, 0, 100)
    match_tol = checks.positive("match_tol", match_tol)
    if not match_tol < 1:
        raise ValueError(f"match_tol must be below 1, got {match_tol!r}")
    progress = checks.progress(progress)
    cancel = checks.event("cancel", cancel)
    if not isinstance(sweeps, (bool, np.bool_)):
        raise ValueError(f"sweeps must be True or False, got {sweeps!r}")

    t0 = time.perf_counter()
    switcher = _Switcher(solver, switch_depth, match_tol, cancel)
    Ws, Zs, psis, origins = _starts(p, W, sweeps, cancel)
    guesses = solver.guess(Ws, Zs, psis)
    branches: list[Branch] = []
    kept: list[Origin] = []
    confirmed: list[int] = []
    counts: dict[str, int] = {}
    status = "ok"
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(Ws), desc="branches", unit="start", leave=False)
    try:
        # one frequency's starts at a time, low to high: a solver that fails on the first
        # GIVE_UP frequencies is not asked about the rest (each failure can cost a second)
        for n_done, w in enumerate(np.unique(Ws)):
            if status != "ok":
                break
            if not branches and not counts.get("ok") and n_done == GIVE_UP:
                status = "no_orbit"
                break
            group = np.flatnonzero(Ws == w)
            solved = solver.solve(Ws[group], guesses[group])
            for name in solved.status:
                counts[str(name)] = counts.get(str(name), 0) + 1
            for j, i in enumerate(group):
                if bar is not None:
                    bar.update(1)
                if cancel is not None and cancel.is_set():
                    status = "cancelled"
                    break
                if not solved.ok[j]:
                    continue
                k = on_branches(w, solved.Z[j], solved.y0[j], branches, match_tol)[0]
                if k >= 0:
                    confirmed[k] += 1
                    continue
                if len(branches) == max_branches:
                    status = "max_branches"
                    break
                b = _trace_both(solver, float(w), guesses[i], lo, hi)
                if b.status == "cancelled":
                    status = "cancelled"
                    break
                if branches and len(b.Omega):
                    on = on_branches(b.Omega, b.Z, b.y0, branches, match_tol)
                    if np.mean(on >= 0) >= DUPLICATE_FRACTION:
                        continue  # a sheet already traced, its start missed by the test
                branches.append(b)
                kept.append(origins[i])
                confirmed.append(1)
                status = switcher.run(branches, kept, confirmed, max_branches)
                if status != "ok":
                    break
    finally:
        if bar is not None:
            bar.close()
    if status == "ok" and not branches:
        status = "no_orbit"
    settings = dict(settings or {})
    settings.update(
        Omega_range=(lo, hi),
        starts=len(W),
        sweeps=bool(sweeps),
        max_branches=max_branches,
        match_tol=match_tol,
        switch_depth=switch_depth,
        n_starts_tried=len(Ws),
        start_statuses=counts,
    )
    return BranchSet(
        branches=tuple(branches),
        origins=tuple(kept),
        connections=connections(branches),
        confirmed=np.array(confirmed, dtype=np.int64),
        status=status,
        params=p,
        settings=settings,
        wall_time=time.perf_counter() - t0,
    )


@dataclass(frozen=True)
class BranchSet(Tables):
    """Every branch of periodic orbits found in a frequency range, with their connectivity.

    Attributes
    ----------
    branches : tuple of Branch
        The branches, branch id = position; the first is the one through the low end of
        the range.
    origins : tuple of Origin
        Where each branch's start came from (``origins[i].parent`` is None for every
        branch found from a start; branch switching fills it).
    connections : tuple of Connection
        Branches that share a special point (Omega and Z to :data:`CONNECT_TOL`).
    confirmed : ndarray of int
        How many of the solved starts lie on each branch (its own included): 1 says the
        grid of starts reached it once only (a finer ``starts`` is a check); 0 for a
        switched branch.
    status : str
        ``"ok"``; ``"max_branches"`` (the bound was reached with starts left untested);
        ``"cancelled"``; ``"no_orbit"`` (no start converged: ``settings["start_statuses"]``
        counts why) (:data:`SET_STATUS_MESSAGES`).
    params : Params
    settings : dict
        The options, ``n_starts_tried`` and ``start_statuses`` (the solved starts'
        statuses, counted).
    wall_time : float
        Seconds, the sweeps and the starts included.
    """

    branches: tuple
    origins: tuple
    connections: tuple
    confirmed: np.ndarray
    status: str
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0

    def __len__(self) -> int:
        return len(self.branches)

    def __iter__(self):
        return iter(self.branches)

    def __getitem__(self, i) -> Branch:
        return self.branches[i]

    @property
    def special(self) -> SetSpecialPoints:
        """The special points of every branch, branch by branch (``.branch`` the id)."""
        fields = SpecialPoints.__dataclass_fields__
        parts = [b.special for b in self.branches]
        data = {
            f: np.concatenate([getattr(sp, f) for sp in parts])
            if parts
            else np.zeros(0, dtype=object if f == "kind" else float)
            for f in fields
        }
        data["branch"] = np.concatenate(
            [np.full(len(sp.kind), k, dtype=np.int64) for k, sp in enumerate(parts)]
            or [np.zeros(0, dtype=np.int64)]
        )
        return SetSpecialPoints(**data)

    @property
    def folds(self) -> SetSpecialPoints:
        """The folds of every branch."""
        return self.special.select("fold")

    def summary(self) -> str:
        """A few lines: each branch (id, origin, points, Omega and Z ranges, stable share,
        status, special points by kind), the connections, the set's status."""
        p = self.params
        lines = [
            f"{len(self.branches)} branch(es) in Omega {self.settings['Omega_range']} "
            f"(N={p.N:g} xi0={p.xi0:g} gamma={p.gamma:g} X0={p.X0:g}), status {self.status}; "
            f"starts {self.settings['start_statuses']} of {self.settings['n_starts_tried']}, "
            f"{self.wall_time:.3g} s"
        ]
        for k, (b, o) in enumerate(zip(self.branches, self.origins)):
            kinds, counts = np.unique(b.special.kind, return_counts=True)
            special = ", ".join(f"{c} {kd}" for kd, c in zip(kinds, counts)) or "no special point"
            lines.append(
                f"  branch {k}: from {o}; {len(b.Omega)} points, Omega "
                f"{b.Omega.min():.4g}-{b.Omega.max():.4g}, Z/X0 "
                f"{np.nanmin(b.Z):.4g}-{np.nanmax(b.Z):.4g}, {np.mean(b.stable):.0%} stable, "
                f"status {b.status}; {special}; {self.confirmed[k]} start(s) on it"
            )
        for c in self.connections:
            lines.append(
                f"  branches {c.branch} and {c.other} meet at the {c.kind} at Omega={c.Omega:.8g}"
            )
        return "\n".join(lines)

    def _columns(self) -> dict:
        ids = np.concatenate(
            [np.full(len(b.Omega), k, dtype=np.int64) for k, b in enumerate(self.branches)]
            or [np.zeros(0, dtype=np.int64)]
        )
        out = {"branch": ids}
        tables = [b._table()[1] for b in self.branches]
        if tables:
            out.update({name: np.concatenate([t[name] for t in tables]) for name in tables[0]})
        return out

    def _comments(self) -> list:
        p = self.params
        lines = [
            f"zener branches: N={p.N!r} xi0={p.xi0!r} gamma={p.gamma!r} X0={p.X0!r} "
            f"status={self.status} branches={len(self.branches)}",
            " ".join(f"{k}={v!r}" for k, v in self.settings.items()),
            "branch: the branch id; X, Z: peak |x|/X0, |z|/X0 over a period; "
            "mu: the largest Floquet multiplier",
        ]
        for k, (b, o) in enumerate(zip(self.branches, self.origins)):
            lines.append(f"branch {k}: from {o}; status={b.status}")
            lines += [f"branch {k}: {line}" for line in b._special_lines()]
        lines += [
            f"connection: branches {c.branch} and {c.other} at the {c.kind} at Omega={c.Omega!r}"
            for c in self.connections
        ]
        return lines

    def to_csv(self, path) -> None:
        """Write every branch's points, one row each with a ``branch`` column (the id)
        first, then the columns of :meth:`zener.periodic.Branch.to_csv`; the origins,
        special points (``branch k: fold at ...``) and connections as ``#`` comments.
        Written atomically."""
        write_table(path, self._comments(), self._columns())

    def _frame(self):
        bs = self.branches
        columns = {
            "branch": self._columns()["branch"],
            **{
                name: np.concatenate([getattr(b, name) for b in bs]) if bs else np.zeros(0)
                for name in ("Omega", "X", "Z", "stable", "s", "dOmega_ds")
                + ("iterations", "residual")
            },
        }
        parts = [b._arrays() for b in bs]
        attrs = {"status": self.status, "comments": "\n".join(self._comments()[2:])}
        if len({a["coefficients"].shape[1] for a in parts if "coefficients" in a}) > 1:
            # a balance's switched branches are full basis, the others odd, period-2 ones
            # in harmonics of Omega / 2: one layout, the finest
            period = max(int(b.settings.get("period", 1)) for b in bs)
            for a, b in zip(parts, bs):
                a["coefficients"] = full_basis_coefficients(a["coefficients"], b.settings, period)
            if period == 2:
                attrs["coefficients"] = (
                    "harmonics of Omega/2 (c_0, then a_k, b_k): a period-1 branch's "
                    "harmonic k of Omega at 2 k"
                )
        arrays = {n: np.concatenate([a[n] for a in parts]) for n in (parts[0] if parts else {})}
        return "point", np.arange(len(columns["branch"])), columns, arrays, attrs

    def plot(self, ax=None, y: str = "Z"):
        """The bifurcation diagram on ``ax`` (a new figure if None): ``y`` (``"Z"`` or
        ``"X"``, over X0) against Omega, log axes, stable solid, unstable dashed, a colour
        per branch, special points marked by kind.  Returns the Axes.  Needs matplotlib.

        Drawing lives in the figures layer (:func:`zener.figures.figbifurcation` draws the
        same with :func:`zener._plot.bifurcation.draw`); it is reached at call time, as
        matplotlib is only needed to draw.
        """
        import importlib

        draw = importlib.import_module("zener._plot.bifurcation").draw
        return draw(self, ax=ax, y=y)
