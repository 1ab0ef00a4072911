"""Design maps: where the isolator jumps, and which damping is optimal, from the exact orbit.

The paper answers the designer's questions from single-harmonic balance at one
parameter set at a time: whether the response jumps (eq. 42), the jump-free band
of damping (Fig. 16 b), the optimum damping (eq. 48).  Here each answer comes
twice, side by side: from single-harmonic balance in closed form, and from the
multi-harmonic balance (:mod:`zener.hb`), which converges to the exact periodic
orbit.

**Fold curves.**  A fold of the balance (a jump frequency) at one parameter set
is continued in two parameters, ``(Omega, q)`` with ``q`` any of ``xi0``, ``X0``,
``gamma``, ``N`` (:func:`fold_curve`; the C core's ``zener_hb_fold_continue``: the
balance with a bordered fold condition, traced by the continuation driver of
:func:`zener.hb.continuation`).  Where the two folds of a branch meet and vanish
the curve has a cusp: ``q`` turns there and Omega stops (the tangent lies in the
coefficients alone), and ``q`` is critical: beyond it the response has no jump.

**Single-harmonic cusps** are triple roots of eq. 24, in closed form
(:func:`zener.optimum.cusps`); only ``gamma X0^2`` matters there (lengths in units of
X0), as in the balance of any order.

**Optimum damping.**  For the peak of relative ``Z`` (the paper's objective, eq.
48) or of absolute ``X`` over frequency, the optimum is the saddle of the peak map
``(Omega, xi0) -> Z`` (a maximum in Omega, a minimum over ``xi0``) of the balanced
orbit, found by Newton on its gradient (central differences of orbits solved to
``1e-12``), and checked to be the curve's highest stable point.

References
----------
Eqs. 23-24, 42, 48 and Fig. 16 of the source paper; W. Govaerts, Numerical Methods
for Bifurcations of Dynamical Equilibria, SIAM (2000), Section 3.4 (the bordered
fold condition).
"""

from __future__ import annotations

import dataclasses
import time
import warnings

import numpy as np

from .._analytic import linear, optimum
from .._base import checks, params
from .._base.params import Params
from .._output.files import write_table
from .._solvers import binding, harmonic_balance
from .._solvers.binding import ffi, lib
from .._solvers.orbits import branch_arrays
from .._solvers.results import (
    DS,
    DS_MAX,
    DS_MIN,
    MAX_CAPACITY,
    MAX_SPECIAL,
    MAX_TURN,
    Branch,
    SpecialPoints,
)

__all__ = [
    "PARAMETERS",
    "OBJECTIVES",
    "FoldCurve",
    "JumpFree",
    "Optimum",
    "DesignMap",
    "fold_curve",
    "jump_free",
    "optimum_damping",
    "jump_map",
    "optimum_map",
    "MAX_POINTS",
]

#: The parameters a fold curve can be continued in (enum zener_parameter's names).
PARAMETERS = binding.names(lib.zener_parameter_name)
#: Objectives of :func:`optimum_damping`: the peak of relative ``Z`` or of absolute ``X``.
OBJECTIVES = ("Z", "X")
#: Default capacity of a fold curve.
MAX_POINTS = 2000
#: Central-difference steps of the optimum's peak map, in (ln Omega, ln xi0):
#: the gradient's (truncation ~1e-11) and the Hessian's.
GRADIENT_STEP = 1e-5
HESSIAN_STEP = 1e-4
#: Newton on the gradient stops once the step is below this (in logs), or below
#: OPTIMUM_NOISE and no smaller than the last (the differences' noise floor) ...
OPTIMUM_TOL = 1e-11
OPTIMUM_NOISE = 1e-8
#: ... or after this many iterations.
OPTIMUM_ITER = 40


def _with(p: Params, parameter: str, value: float) -> Params:
    return p.replace(**{parameter: float(value)})


# ---------------------------------------------------------------- fold curves


@dataclasses.dataclass(frozen=True)
class FoldCurve(Branch):
    """A fold curve of the balance in ``(Omega, q)``: :class:`zener.periodic.Branch`
    (each point's orbit the balanced orbit at its ``Omega`` and ``q``, one of its
    multipliers +1; ``coefficients`` that orbit's) plus

    Attributes
    ----------
    parameter : str
        ``q``'s name, one of :data:`PARAMETERS`.
    q : ndarray
        Its value at each point.
    special_q : ndarray
        Its value at each special point: ``"fold"`` ones are the curve's turning
        points in Omega, ``"turn"`` ones those in ``q``, ``"cusp"`` ones the turns
        where Omega stops as well (see :attr:`turns`, :attr:`cusps`).
    """

    parameter: str = "xi0"
    q: np.ndarray = dataclasses.field(default_factory=lambda: np.empty(0))
    special_q: np.ndarray = dataclasses.field(default_factory=lambda: np.empty(0))

    _kind = "fold curve"

    @property
    def turns(self) -> tuple[SpecialPoints, np.ndarray]:
        """The turning points in ``q`` (kinds ``"turn"`` and ``"cusp"``) and ``q`` there:
        the critical values for jumps."""
        m = np.isin(self.special.kind, ("turn", "cusp"))
        return SpecialPoints(
            *(getattr(self.special, f)[m] for f in self.special.__dataclass_fields__)
        ), self.special_q[m]

    @property
    def cusps(self) -> np.ndarray:
        """For each turn (see :attr:`turns`), whether it is a cusp: Omega stops there too
        (the tangent lies in the coefficients alone), where the two folds of a branch
        meet and vanish."""
        return self.turns[0].kind == "cusp"

    def _frame(self):
        dim, index, columns, arrays, extra = super()._frame()
        columns = {"Omega": columns.pop("Omega"), self.parameter: self.q, **columns}
        return dim, index, columns, arrays, {**extra, "parameter": self.parameter}

    def _special_lines(self):
        return [
            f"{line} {self.parameter}={float(q)!r}"
            for line, q in zip(super()._special_lines(), self.special_q)
        ]

    def _table(self):
        comments, columns = super()._table()
        columns = {"Omega": columns.pop("Omega"), self.parameter: self.q, **columns}
        comments[0] += f" parameter={self.parameter}"
        return comments, columns


def _start_fold(p, Omega_range, H, fold):
    """(Omega, coefficients) of fold number ``fold`` of the balance at ``p``: located by
    :func:`zener.hb.continuation`, the coefficients those of the nearest branch point."""
    br = harmonic_balance.continuation(p, Omega_range, H=H)
    folds = br.folds
    if not 0 <= fold < len(folds.Omega):
        raise ValueError(
            f"fold must be one of the {len(folds.Omega)} folds of the balance at "
            f"{p} in Omega_range {Omega_range!r} (0 ... {len(folds.Omega) - 1}), "
            f"got {fold!r}"
        )
    near = np.argmin(np.abs(br.s - folds.s[fold]))
    return float(folds.Omega[fold]), br.coefficients[near]


def fold_curve(
    p: Params,
    parameter: str = "xi0",
    q_range=None,
    Omega_range=(0.1, 100.0),
    H: int = harmonic_balance.H,
    fold: int = 0,
    start=None,
    direction: str = "up",
    ds: float = DS,
    ds_min: float = DS_MIN,
    ds_max: float = DS_MAX,
    max_turn: float = MAX_TURN,
    max_points: int = MAX_POINTS,
    max_special: int = MAX_SPECIAL,
    full_basis: bool = False,
    samples=None,
    tol: float = harmonic_balance.TOL,
    max_iter: int = harmonic_balance.MAX_ITER,
    progress: bool = False,
    cancel=None,
) -> FoldCurve:
    """Trace a fold (jump frequency) of the balance in two parameters, ``(Omega, q)``.

    Parameters
    ----------
    p : Params
        The parameters; the curve starts at one of their folds.
    parameter : {"xi0", "X0", "gamma", "N"}, optional
        ``q``, the second parameter.
    q_range : (float, float), optional
        The curve is traced until ``q`` leaves this range (of ``q``'s sign; default
        ``q / 10 ... 10 q``) or Omega leaves ``Omega_range``.
    Omega_range : (float, float), optional
        Where the start's folds are sought (by :func:`zener.hb.continuation`) and the
        curve traced.
    H : int, optional
        Highest harmonic of the balance (``H = 1``: single-harmonic balance).
    fold : int, optional
        Which of those folds to start from, in order along the response curve.
    start : (float, array_like), optional
        ``(Omega, coefficients)`` near a fold instead (then nothing is sought).
    direction : {"up", "down"}, optional
        Initial direction in Omega along the fold curve.
    ds, ds_min, ds_max, max_turn, max_points, max_special
        As in :func:`zener.hb.continuation` (arclength in the coefficients,
        ``ln |q|`` and ``ln Omega``).
    full_basis, samples, tol, max_iter
        The balance, as in :func:`zener.hb.solve`.
    progress, cancel
        As in :func:`zener.periodic.continuation`.

    Returns
    -------
    FoldCurve

    Raises
    ------
    ValueError
        For a bad argument, naming it, or if ``p`` has no such fold.
    """
    p = params.check(p)
    parameter = checks.choice("parameter", parameter, PARAMETERS)
    q0 = getattr(p, parameter)
    if q_range is None:
        q_range = tuple(sorted((q0 / 10.0, q0 * 10.0)))
    lo, hi = (
        checks.real(f"q_range[{i}]", v) for i, v in enumerate(checks.pair("q_range", q_range))
    )
    if not (lo < hi and lo * q0 > 0.0 and hi * q0 > 0.0 and lo <= q0 <= hi):
        raise ValueError(
            f"q_range must be an increasing pair of {parameter}'s sign around "
            f"{parameter} = {q0!r}, got {q_range!r}"
        )
    H = checks.integer("H", H, 1)
    settings, c_settings, dim = binding.hb_settings(H, full_basis, samples, tol, max_iter)
    if start is None:
        W0, guess = _start_fold(p, Omega_range, H, checks.integer("fold", fold, 0))
    else:
        W0, guess = checks.pair("start", start)
        W0 = binding.frequency("start[0]", W0)
        guess = checks.real_array("start[1]", guess, "Fourier coefficients")
        if guess.shape != (dim,) or not np.all(np.isfinite(guess)):
            raise ValueError(f"start[1] must be {dim} finite coefficients, got shape {guess.shape}")
    cont, c_cont = binding.continuation_settings(
        Omega_range, direction, ds, ds_min, ds_max, max_turn
    )
    if not cont["Omega_range"][0] <= W0 <= cont["Omega_range"][1]:
        raise ValueError(f"the start's Omega {W0!r} must lie in Omega_range {Omega_range!r}")
    max_points = checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    max_special = checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    settings.update(cont, parameter=parameter, q_range=(lo, hi), Omega_start=W0)
    c_branch = binding.new_branch(max_points, max_special, keep_unknowns=True)
    c_params = binding.c_params(p)
    c_guess = ffi.from_buffer("double[]", np.ascontiguousarray(guess, dtype=float))
    index = PARAMETERS.index(parameter)
    begin = time.perf_counter()
    rc = binding.run(
        lambda ctl: lib.zener_hb_fold_continue(
            c_params, c_settings, c_cont, index, lo, hi, W0, c_guess, c_branch, ctl
        ),
        max_points,
        progress,
        cancel,
        "fold curve",
    )
    wall = time.perf_counter() - begin
    fields, specials = branch_arrays(c_branch, rc)
    unknowns = binding.branch_unknowns(c_branch, dim + 1)
    special_unknowns = binding.branch_unknowns(c_branch, dim + 1, special=True)
    sign = np.sign(q0)
    return FoldCurve(
        **fields,
        special=SpecialPoints(**specials),
        params=p,
        settings=settings,
        wall_time=wall,
        coefficients=unknowns[:, :dim].copy(),
        parameter=parameter,
        q=sign * np.exp(unknowns[:, dim]),
        special_q=sign * np.exp(special_unknowns[:, dim]),
    )


# ---------------------------------------------------------------- jump-free region


@dataclasses.dataclass(frozen=True)
class JumpFree:
    """The critical values of a parameter for jumps, single-harmonic and exact.

    Attributes
    ----------
    parameter : str
    single_harmonic : zener.optimum.Cusps
        In closed form (:func:`zener.optimum.cusps`).
    exact : zener.optimum.Cusps
        The cusps of the fold curves of the balance with ``H`` harmonics, one per
        single-harmonic cusp, in the same order (NaN where none was found).
    shift : ndarray
        ``exact.q / single_harmonic.q - 1``.
    H : int
    curves : tuple of FoldCurve
        The traced fold curves.
    """

    parameter: str
    single_harmonic: optimum.Cusps
    exact: optimum.Cusps
    shift: np.ndarray
    H: int
    curves: tuple = dataclasses.field(repr=False, default=())


#: Factors on a single-harmonic cusp's ``q`` (towards its jump side) at which the exact
#: balance's folds are sought to start a fold curve, tried in turn.
START_FACTORS = (1.3, 1.6, 2.5)


def _exact_cusp(p, parameter, qc, Wc, beyond, H):
    """The cusp of the balance's fold curve near the single-harmonic one ``(qc, Wc)``."""
    Omega_range = (Wc / 3.0, min(Wc * 3.0, 1e3))
    for factor in START_FACTORS:
        qs = qc * (factor if beyond else 1.0 / factor)
        ps = _with(p, parameter, qs)
        try:
            with warnings.catch_warnings():  # H is the caller's choice; the folds are flagged
                warnings.filterwarnings("ignore", message=harmonic_balance.SUSPECT_WARNING)
                br = harmonic_balance.continuation(ps, Omega_range, H=H)
        except ValueError:
            continue
        if len(br.folds.Omega) == 0:
            continue
        k = int(np.argmin(np.abs(np.log(br.folds.Omega / Wc))))
        near = int(np.argmin(np.abs(br.s - br.folds.s[k])))
        start = (float(br.folds.Omega[k]), br.coefficients[near])
        # from just outside the start to well past the single-harmonic cusp, in |q|
        far = qc * (0.5 if beyond else 2.0)
        lo, hi = min(abs(qs), abs(far)) * (1.0 - 1e-9), max(abs(qs), abs(far)) * (1.0 + 1e-9)
        q_range = (lo, hi) if qc > 0 else (-hi, -lo)
        for direction in ("up", "down"):
            fc = fold_curve(
                ps, parameter, q_range, Omega_range, H=H, start=start, direction=direction
            )
            turns, qt = fc.turns
            cusp = fc.cusps
            if cusp.any():
                j = int(np.argmin(np.abs(np.log(qt[cusp] / qc))))
                return (
                    float(qt[cusp][j]),
                    float(turns.Omega[cusp][j]),
                    float(turns.Z[cusp][j]),
                    fc,
                )
    return np.nan, np.nan, np.nan, None


def jump_free(p: Params, parameter: str = "xi0", H: int = harmonic_balance.H) -> JumpFree:
    """Where the response stops jumping: the critical ``xi0``, ``X0`` or ``gamma``, by
    single-harmonic balance (closed form) and by the balance with ``H`` harmonics (the
    cusps of its fold curves), side by side.

    For ``xi0`` the values are the ends of the jump-free band: near the first
    resonance (jumps below) and near the blocked-damper resonance ``sqrt(N + 1)``
    (jumps above).  For ``X0`` and ``gamma`` they are the amplitude or the
    nonlinearity beyond which jumps appear, at ``p.xi0``.

    Parameters
    ----------
    p : Params
    parameter : {"xi0", "X0", "gamma"}, optional
    H : int, optional
        Highest harmonic of the exact side (``H = 1`` reproduces the closed form).

    Returns
    -------
    JumpFree
    """
    p = params.check(p)
    H = checks.integer("H", H, 1)
    sh = optimum.cusps(p, parameter)
    found = [
        _exact_cusp(p, parameter, q, W, b, H) for q, W, b in zip(sh.q, sh.Omega, sh.jumps_beyond)
    ]
    q = np.array([f[0] for f in found])
    exact = optimum.Cusps(
        sh.parameter,
        q,
        np.array([f[1] for f in found]),
        np.array([f[2] for f in found]),
        sh.jumps_beyond.copy(),
    )
    return JumpFree(sh.parameter, sh, exact, q / sh.q - 1.0, H, tuple(f[3] for f in found))


# ---------------------------------------------------------------- optimum damping


@dataclasses.dataclass(frozen=True)
class Optimum:
    """The damping that minimises the peak of ``Z`` or ``X`` over frequency.

    Attributes
    ----------
    objective : str
        ``"Z"`` (relative motion, the paper's eq. 48) or ``"X"`` (absolute
        transmissibility).
    xi0 : float
        The optimum by the balance with ``H`` harmonics.
    peak : float
        The smallest peak (``Z/X0`` or ``X/X0``), reached at ``Omega``.
    Omega : float
    H : int
    single_harmonic, single_harmonic_peak : float
        The same by single-harmonic balance (``H = 1``).
    paper : float
        The paper's rule: eq. 48 for ``Z`` (NaN where it has no solution), eq. 8
        (the linear isolator's) for ``X``.
    shift : float
        ``xi0 / single_harmonic - 1``.
    """

    objective: str
    xi0: float
    peak: float
    Omega: float
    H: int
    single_harmonic: float
    single_harmonic_peak: float
    paper: float
    shift: float


class _PeakMap:
    """``(ln Omega, ln xi0) -> Z`` or ``X`` of the balanced orbit, each solve started
    from the last one's coefficients."""

    def __init__(self, p, objective, H, guess):
        self.p, self.objective, self.H, self.guess = p, objective, H, guess

    def __call__(self, x):
        r = harmonic_balance.solve(
            np.exp(x[0]), self.p.replace(xi0=float(np.exp(x[1]))), H=self.H, guess=self.guess
        )
        if not r.ok[0]:
            raise ValueError(
                f"the balance failed ({r.status[0]}) at Omega = {np.exp(x[0])!r}, "
                f"xi0 = {np.exp(x[1])!r} on the way to the optimum"
            )
        self.guess, self.stable = r.coefficients[0], bool(r.stable[0])
        return float(getattr(r, self.objective)[0])


def _highest(br, objective):
    """The highest stable point of a branch: (value, Omega, coefficients)."""
    value = np.where(br.stable, getattr(br, objective), -np.inf)
    i = int(np.argmax(value))
    return value[i], br.Omega[i], br.coefficients[i]


def _saddle(f, x):
    """Newton on the gradient of f (central differences) from x: the point where f is
    stationary, with the Hessian there."""
    h, k = GRADIENT_STEP, HESSIAN_STEP
    e = np.eye(2)
    last = np.inf
    for _ in range(OPTIMUM_ITER):
        grad = np.array([(f(x + h * e[i]) - f(x - h * e[i])) / (2.0 * h) for i in range(2)])
        f0 = f(x)
        hess = np.empty((2, 2))
        for i in range(2):
            hess[i, i] = (f(x + k * e[i]) - 2.0 * f0 + f(x - k * e[i])) / (k * k)
        hess[0, 1] = hess[1, 0] = (
            f(x + k * (e[0] + e[1]))
            - f(x + k * (e[0] - e[1]))
            - f(x - k * (e[0] - e[1]))
            + f(x - k * (e[0] + e[1]))
        ) / (4 * k * k)
        step = -np.linalg.solve(hess, grad)
        big = np.max(np.abs(step))
        if big > 0.2:  # at most 20 % in Omega or xi0 at once
            step *= 0.2 / big
        x = x + step
        if big < OPTIMUM_TOL or (big < OPTIMUM_NOISE and big >= last):
            break
        last = big
    else:
        raise ValueError(f"Newton on the peak map did not converge in {OPTIMUM_ITER} steps")
    return x, hess


def _optimum(p, objective, H, xi0_start):
    br = harmonic_balance.continuation(p.replace(xi0=xi0_start), (0.1, 10.0), H=H)
    _, W, guess = _highest(br, objective)
    f = _PeakMap(p, objective, H, guess)
    x, hess = _saddle(f, np.log([W, xi0_start]))
    peak = f(x)
    W, xi0 = (float(v) for v in np.exp(x))
    if not (f.stable and hess[0, 0] < 0.0 and np.linalg.det(hess) < 0.0):
        raise ValueError(
            f"the stationary point of the peak map at Omega = {W!r}, xi0 = {xi0!r} "
            f"is not a stable peak minimised over xi0"
        )
    top, W_top, _ = _highest(
        harmonic_balance.continuation(p.replace(xi0=xi0), (0.1, 10.0), H=H), objective
    )
    if top > peak * (1.0 + 1e-6):
        raise ValueError(
            f"at the stationary xi0 = {xi0!r} the response peaks higher elsewhere "
            f"({top!r} at Omega = {W_top!r}, against {peak!r} at {W!r})"
        )
    return xi0, peak, W


def optimum_damping(p: Params, objective: str = "Z", H: int = harmonic_balance.H) -> Optimum:
    """The damping ratio with the smallest peak of ``Z`` (relative) or ``X``
    (absolute) over frequency, on the stable orbits, by the balance with ``H``
    harmonics and by single-harmonic balance, beside the paper's rule.

    Parameters
    ----------
    p : Params
        ``N``, ``gamma`` and ``X0``; ``p.xi0`` is what this replaces.
    objective : {"Z", "X"}, optional
    H : int, optional

    Returns
    -------
    Optimum

    Raises
    ------
    ValueError
        If the stationary point found is not the stable peak of its curve (the
        optimum then lies at a jump, which this does not handle).
    """
    p = params.check(p)
    objective = checks.choice("objective", objective, OBJECTIVES)
    H = checks.integer("H", H, 1)
    try:
        paper = optimum.optimal_damping(p) if objective == "Z" else linear.optimal_damping(p)
    except ValueError:
        paper = np.nan
    start = paper if np.isfinite(paper) else p.xi0
    xi_1, peak_1, W_1 = _optimum(p, objective, 1, start)
    xi0, peak, W = _optimum(p, objective, H, xi_1) if H != 1 else (xi_1, peak_1, W_1)
    return Optimum(objective, xi0, peak, W, H, xi_1, peak_1, float(paper), xi0 / xi_1 - 1.0)


# ---------------------------------------------------------------- design maps


@dataclasses.dataclass(frozen=True)
class DesignMap:
    """A design quantity as a function of one parameter, exact and single-harmonic.

    Attributes
    ----------
    kind : str
        ``"jumps"`` (:func:`jump_map`) or ``"optimum"`` (:func:`optimum_map`).
    over : str
        The parameter varied, the first column.
    values : ndarray
        Its values.
    columns : dict of str to ndarray
        The quantities, one value per entry of ``values`` (NaN where there is none).
    params : Params
        The other parameters.
    H : int
    wall_time : float
    """

    kind: str
    over: str
    values: np.ndarray
    columns: dict
    params: Params
    H: int
    wall_time: float = 0.0

    def to_csv(self, path) -> None:
        """Write one row per value, the parameters as ``#`` comments, atomically."""
        fixed = " ".join(
            f"{k}={getattr(self.params, k)!r}" for k in ("N", "gamma", "X0") if k != self.over
        )
        comments = [
            f"zener design {self.kind} over {self.over}: {fixed} H={self.H}",
            "exact: multi-harmonic balance with H harmonics; single: single-harmonic "
            "balance (closed form or H = 1); NaN: none",
        ]
        write_table(path, comments, {self.over: self.values, **self.columns})


def _band_ends(j: JumpFree):
    """(lower end, upper end) of the jump-free band of xi0, single-harmonic and exact."""
    out = {}
    for end in ("low", "high"):
        for name, c in (("exact", j.exact), ("single", j.single_harmonic)):
            q = c.q[c.jumps_beyond == (end == "high")]
            out[f"xi0_{end}_{name}"] = (
                float(q.max() if end == "low" else q.min()) if q.size else np.nan
            )
    return out


def _values(name, values):
    v = checks.real_array(name, values).ravel()
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite numbers, at least one, got {checks.show(values)}")
    return v


def jump_map(p: Params, over: str = "X0", values=None, H: int = harmonic_balance.H) -> DesignMap:
    """The ends of the jump-free band of ``xi0`` against ``X0`` or ``gamma``
    (:func:`jump_free` at each value), exact and single-harmonic.

    Columns ``xi0_low_exact``, ``xi0_low_single`` (jumps below: near the first
    resonance), ``xi0_high_exact``, ``xi0_high_single`` (jumps above: near
    ``sqrt(N + 1)``).
    """
    p = params.check(p)
    over = checks.choice("over", over, ("X0", "gamma"))
    values = _values("values", np.geomspace(0.2, 2.0, 10) if values is None else values)
    begin = time.perf_counter()
    rows = [_band_ends(jump_free(_with(p, over, v), "xi0", H)) for v in values]
    columns = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    return DesignMap(
        "jumps", over, values, columns, p, checks.integer("H", H, 1), time.perf_counter() - begin
    )


def optimum_map(
    p: Params, over: str = "gamma", values=None, H: int = harmonic_balance.H
) -> DesignMap:
    """The optimum damping for ``Z`` and for ``X`` against ``gamma`` or ``X0``
    (:func:`optimum_damping` at each value): columns ``xi0_Z_exact``,
    ``xi0_Z_single``, ``xi0_Z_paper`` (eq. 48), ``peak_Z_exact``, ``peak_Z_single``,
    and the same for ``X`` (``xi0_X_paper`` is eq. 8, the linear rule).  NaN where the
    optimum is not a smooth stable peak (see :func:`optimum_damping`).
    """
    p = params.check(p)
    over = checks.choice("over", over, ("gamma", "X0"))
    values = _values("values", np.linspace(-0.3, 0.2, 11) if values is None else values)
    H = checks.integer("H", H, 1)
    begin = time.perf_counter()
    columns = {}
    for obj in OBJECTIVES:
        found: list[Optimum | None] = []
        for v in values:
            try:
                found.append(optimum_damping(_with(p, over, v), obj, H))
            except ValueError:
                found.append(None)
        for name, attr in (("exact", "xi0"), ("single", "single_harmonic"), ("paper", "paper")):
            columns[f"xi0_{obj}_{name}"] = np.array(
                [getattr(o, attr) if o else np.nan for o in found]
            )
        for name, attr in (("exact", "peak"), ("single", "single_harmonic_peak")):
            columns[f"peak_{obj}_{name}"] = np.array(
                [getattr(o, attr) if o else np.nan for o in found]
            )
    return DesignMap("optimum", over, values, columns, p, H, time.perf_counter() - begin)
