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
    "MAX_UNKNOWNS",
    "STATUS_MESSAGES",
    "DesignError",
    "max_harmonic",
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
#: Where the optimum's peak is sought (the response curve) and Newton must stay, in Omega.
OPTIMUM_OMEGA_RANGE = (0.1, 10.0)

#: Unknowns the C core's balance takes (zener.h: at most 64, the continuation driver's
#: ZENER_CONTINUE_MAX_DIM); a fold curve's coefficients one fewer: ln |q| is the last
#: unknown besides ln Omega (csrc/fold.c's MAX_COEFFICIENTS).
MAX_UNKNOWNS = 64
#: Statuses a design quantity adds to those of :data:`zener.STATUS_MESSAGES`: where the
#: search ended without an answer although no solver failed.
NO_CUSP = "no_cusp"
NO_OPTIMUM = "no_optimum"
#: What each status of a design result means: zener.STATUS_MESSAGES and the two above.
STATUS_MESSAGES = {
    **binding.STATUS_MESSAGES,
    NO_CUSP: "no fold curve traced from the folds near the single-harmonic cusp reached a "
    "cusp within a factor 2 of it: try another H, or trace the curve with fold_curve",
    NO_OPTIMUM: "the stationary point of the peak map is not the stable peak minimised over "
    "xi0 (the optimum lies at a jump, which this does not handle)",
}


class DesignError(ValueError):
    """A design quantity not found although the input is valid: ``status`` (a key of
    :data:`STATUS_MESSAGES`) says what stopped it."""

    def __init__(self, status: str, message: str):
        super().__init__(f"{message} (status {status})")
        self.status, self.detail = status, message


def max_harmonic(fold: bool = True, full_basis: bool = False) -> int:
    """The highest ``H`` the C core takes: for a fold curve (``fold``) or the balance alone,
    in the odd or the full basis (``2 ((H + 1) // 2)`` or ``2 H + 1`` unknowns)."""
    unknowns = MAX_UNKNOWNS - 1 if fold else MAX_UNKNOWNS
    return (unknowns - 1) // 2 if full_basis else 2 * (unknowns // 2)


def _harmonics(H, fold: bool = True, full_basis: bool = False) -> int:
    """``H`` checked against :func:`max_harmonic`, before any work."""
    H = checks.integer("H", H, 1)
    top = max_harmonic(fold, full_basis)
    if H > top:
        what = "a fold curve" if fold else "the balance"
        basis = "full" if full_basis else "odd"
        unknowns = MAX_UNKNOWNS - 1 if fold else MAX_UNKNOWNS
        raise ValueError(
            f"H must be at most {top} for {what} in the {basis} basis (the C core takes "
            f"at most {unknowns} unknowns there), got {H!r}"
        )
    return H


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
    if br.status != "ok" and not fold < len(folds.Omega):
        raise DesignError(
            br.status,
            f"the response curve at {p} stopped after {len(br.Omega)} points and "
            f"{len(folds.Omega)} folds, before fold {fold!r}",
        )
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
        Highest harmonic of the balance (``H = 1``: single-harmonic balance), at most
        :func:`max_harmonic`.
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
        For a bad argument, naming it (``H`` above :func:`max_harmonic`: 62 in the odd
        basis, 31 in the full one), before any work, or if ``p`` has no such fold.
    DesignError
        (a ValueError) If no fold was found to start from: the response curve stopped
        before fold ``fold``, or ``start`` is not near a fold (Newton from it failed);
        its ``status`` is the C core's.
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
    # the odd basis's bound where full_basis is not a bool: hb_settings then names it
    H = _harmonics(H, True, full_basis is True or full_basis is np.True_)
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
    if len(fields["Omega"]) == 0 and fields["status"] != "cancelled":
        # the inputs are checked: the corrector from the start found no fold
        how = (
            "wandered out of the parameters' range"
            if fields["status"] == "bad_input"
            else f"failed ({fields['status']})"
        )
        what = (
            "start is not near a fold of the balance"
            if start is not None
            else f"fold {fold!r} of the response curve did not correct to a fold of the balance"
        )
        raise DesignError(
            str(fields["status"]),
            f"{what}: Newton on the balance with the fold condition from Omega = {W0!r}, "
            f"{parameter} = {q0!r} {how}",
        )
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
    status : ndarray of str
        For each cusp, ``"ok"`` where the exact one was found, else what stopped the
        search: the status of the last fold curve or response curve that failed, or
        ``"no_cusp"`` (the curves traced left their range without one); see
        :data:`STATUS_MESSAGES`.
    details : tuple of str
        For each cusp, where the search stopped (``""`` where ``"ok"``).
    curves : tuple of FoldCurve
        The traced fold curves (None where none reached the cusp).
    """

    parameter: str
    single_harmonic: optimum.Cusps
    exact: optimum.Cusps
    shift: np.ndarray
    H: int
    status: np.ndarray
    details: tuple
    curves: tuple = dataclasses.field(repr=False, default=())

    def advice(self) -> list:
        """One line per cusp whose exact value was not found: what stopped it, what to try."""
        return _advice(self.status, self.details)


def _advice(status, details) -> list:
    """One line per entry not ``"ok"``: its status, its sentence, where it stopped."""
    return [f"{st}: {STATUS_MESSAGES[st]} ({d})" for st, d in zip(status, details) if st != "ok"]


#: Factors on a single-harmonic cusp's ``q`` (towards its jump side) at which the exact
#: balance's folds are sought to start a fold curve, tried in turn.
START_FACTORS = (1.3, 1.6, 2.5)


def _exact_cusp(p, parameter, qc, Wc, beyond, H):
    """The cusp of the balance's fold curve near the single-harmonic one ``(qc, Wc)``:
    (q, Omega, Z, curve, status, detail), NaN and what stopped the search where none."""
    Omega_range = (Wc / 3.0, min(Wc * 3.0, 1e3))
    if not Omega_range[0] < Omega_range[1]:
        return (np.nan,) * 3 + (None, "bad_input", f"the cusp's Omega = {Wc!r} is beyond 3e3")
    status, detail = NO_CUSP, f"no cusp near {parameter} = {qc!r}"
    for factor in START_FACTORS:
        qs = qc * (factor if beyond else 1.0 / factor)
        try:
            ps = _with(p, parameter, qs)
        except ValueError as e:
            status, detail = "bad_input", f"the start {parameter} = {qs!r}: {e}"
            continue
        try:
            with warnings.catch_warnings():  # H is the caller's choice; the folds are flagged
                warnings.filterwarnings("ignore", message=harmonic_balance.SUSPECT_WARNING)
                br = harmonic_balance.continuation(ps, Omega_range, H=H)
        except ValueError as e:  # no such single-harmonic branch (inputs are checked)
            status, detail = binding.NO_BRANCH, f"at {parameter} = {qs!r}: {e}"
            continue
        if len(br.folds.Omega) == 0:
            if br.status != "ok":
                status = br.status
                detail = f"the response curve at {parameter} = {qs!r} stopped ({br.status})"
            continue
        k = int(np.argmin(np.abs(np.log(br.folds.Omega / Wc))))
        near = int(np.argmin(np.abs(br.s - br.folds.s[k])))
        start = (float(br.folds.Omega[k]), br.coefficients[near])
        # from just outside the start to well past the single-harmonic cusp, in |q|
        far = qc * (0.5 if beyond else 2.0)
        lo, hi = min(abs(qs), abs(far)) * (1.0 - 1e-9), max(abs(qs), abs(far)) * (1.0 + 1e-9)
        q_range = (lo, hi) if qc > 0 else (-hi, -lo)
        for direction in ("up", "down"):
            try:
                fc = fold_curve(
                    ps, parameter, q_range, Omega_range, H=H, start=start, direction=direction
                )
            except DesignError as e:
                status, detail = e.status, e.detail
                continue
            turns, qt = fc.turns
            cusp = fc.cusps
            if cusp.any():
                j = int(np.argmin(np.abs(np.log(qt[cusp] / qc))))
                return (
                    float(qt[cusp][j]),
                    float(turns.Omega[cusp][j]),
                    float(turns.Z[cusp][j]),
                    fc,
                    "ok",
                    "",
                )
            if fc.status != "ok":  # else it left the range: no cusp on it
                status = fc.status
                detail = (
                    f"the fold curve from {parameter} = {qs!r}, Omega = {start[0]!r} "
                    f"({direction}) stopped after {len(fc.q)} points"
                )
    return np.nan, np.nan, np.nan, None, status, detail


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
        Highest harmonic of the exact side (``H = 1`` reproduces the closed form; at
        most :func:`max_harmonic`, 62).

    Returns
    -------
    JumpFree
        Its ``status`` says, for each cusp, whether the exact one was found.

    Raises
    ------
    ValueError
        For a bad argument, naming it, before any work.
    """
    p = params.check(p)
    H = _harmonics(H)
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
    return JumpFree(
        sh.parameter,
        sh,
        exact,
        q / sh.q - 1.0,
        H,
        np.array([f[4] for f in found], dtype=object).astype(str),
        tuple(f[5] for f in found),
        tuple(f[3] for f in found),
    )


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
        try:
            at = self.p.replace(xi0=float(np.exp(x[1])))
        except ValueError:
            raise DesignError(
                "not_converged", f"Newton on the peak map left the valid xi0 ({np.exp(x[1])!r})"
            ) from None
        r = harmonic_balance.solve(np.exp(x[0]), at, H=self.H, guess=self.guess)
        if not r.ok[0]:
            raise DesignError(
                str(r.status[0]),
                f"the balance failed at Omega = {float(np.exp(x[0]))!r}, "
                f"xi0 = {float(np.exp(x[1]))!r} on the way to the optimum",
            )
        self.guess, self.stable = r.coefficients[0], bool(r.stable[0])
        return float(getattr(r, self.objective)[0])


def _highest(p, objective, H):
    """The highest stable point of the response curve at ``p``: (value, Omega, coefficients)."""
    br = harmonic_balance.continuation(p, OPTIMUM_OMEGA_RANGE, H=H)
    where = f"the response curve at xi0 = {p.xi0!r} over Omega {OPTIMUM_OMEGA_RANGE}"
    if br.status != "ok":
        raise DesignError(br.status, f"{where} stopped after {len(br.Omega)} points")
    if not br.stable.any():
        raise DesignError(NO_OPTIMUM, f"{where} has no stable orbit")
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
        try:
            step = -np.linalg.solve(hess, grad)
        except np.linalg.LinAlgError:  # the peak does not depend on xi0 (or Omega) there
            raise DesignError(
                "failed",
                f"the peak map's Hessian is singular at Omega = {float(np.exp(x[0]))!r}, "
                f"xi0 = {float(np.exp(x[1]))!r}",
            ) from None
        if not np.all(np.isfinite(step)):
            raise DesignError("failed", "the peak map's Newton step is not finite")
        big = np.max(np.abs(step))
        if big > 0.2:  # at most 20 % in Omega or xi0 at once
            step *= 0.2 / big
        x = x + step
        if not np.log(OPTIMUM_OMEGA_RANGE[0]) <= x[0] <= np.log(OPTIMUM_OMEGA_RANGE[1]):
            # the peak sought left the response curve's range (and a solve's cost grows
            # as 1 / Omega)
            raise DesignError(
                "not_converged",
                f"Newton on the peak map left Omega {OPTIMUM_OMEGA_RANGE} "
                f"(at Omega = {float(np.exp(x[0]))!r}, xi0 = {float(np.exp(x[1]))!r})",
            )
        if big < OPTIMUM_TOL or (big < OPTIMUM_NOISE and big >= last):
            break
        last = big
    else:
        raise DesignError(
            "not_converged", f"Newton on the peak map did not converge in {OPTIMUM_ITER} steps"
        )
    return x, hess


def _optimum(p, objective, H, xi0_start):
    _, W, guess = _highest(p.replace(xi0=xi0_start), objective, H)
    f = _PeakMap(p, objective, H, guess)
    x, hess = _saddle(f, np.log([W, xi0_start]))
    peak = f(x)
    W, xi0 = (float(v) for v in np.exp(x))
    if not (f.stable and hess[0, 0] < 0.0 and np.linalg.det(hess) < 0.0):
        raise DesignError(
            NO_OPTIMUM,
            f"the stationary point of the peak map at Omega = {W!r}, xi0 = {xi0!r} "
            f"is not a stable peak minimised over xi0",
        )
    top, W_top, _ = _highest(p.replace(xi0=xi0), objective, H)
    if top > peak * (1.0 + 1e-6):
        raise DesignError(
            NO_OPTIMUM,
            f"at the stationary xi0 = {xi0!r} the response peaks higher elsewhere "
            f"({top!r} at Omega = {W_top!r}, against {peak!r} at {W!r})",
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
        At most :func:`max_harmonic` ``(fold=False)``, 64.

    Returns
    -------
    Optimum

    Raises
    ------
    ValueError
        For a bad argument, naming it, before any work.
    DesignError
        (a ValueError) If no optimum was found, its ``status`` saying why:
        ``"no_optimum"`` where the stationary point found is not the stable peak of its
        curve (the optimum then lies at a jump, which this does not handle), else the
        status of the solve or continuation that failed on the way, or
        ``"not_converged"`` (Newton on the peak map did not converge, or left Omega
        0.1 ... 10), ``"failed"`` (its Hessian singular: the peak does not depend on
        ``xi0``).
    """
    p = params.check(p)
    objective = checks.choice("objective", objective, OBJECTIVES)
    H = _harmonics(H, fold=False)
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
        The quantities, one value per entry of ``values`` (NaN where there is none:
        where the single-harmonic side has none either, or where ``status`` is not ok).
    status : ndarray of str
        What happened at each value: ``"ok"`` (every quantity found), else the status
        of the first search that failed there (:attr:`JumpFree.status`,
        :attr:`DesignError.status`; see :data:`STATUS_MESSAGES`).
    details : tuple of str
        Where each failed search stopped (``""`` where ``"ok"``).
    params : Params
        The other parameters.
    H : int
    wall_time : float
    """

    kind: str
    over: str
    values: np.ndarray
    columns: dict
    status: np.ndarray
    details: tuple
    params: Params
    H: int
    wall_time: float = 0.0

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the values whose status is ``"ok"``."""
        return self.status == "ok"

    def advice(self) -> list:
        """One line per value not ``"ok"``: its status, what it means, where it stopped."""
        return [
            f"{self.over} = {v!r}: {line}"
            for v, st, d in zip(self.values.tolist(), self.status, self.details)
            if st != "ok"
            for line in _advice([st], [d])
        ]

    def to_csv(self, path) -> None:
        """Write one row per value, the parameters as ``#`` comments, atomically."""
        fixed = " ".join(
            f"{k}={getattr(self.params, k)!r}" for k in ("N", "gamma", "X0") if k != self.over
        )
        comments = [
            f"zener design {self.kind} over {self.over}: {fixed} H={self.H}",
            "exact: multi-harmonic balance with H harmonics; single: single-harmonic "
            "balance (closed form or H = 1); NaN: none; status: ok, or what failed there",
        ]
        write_table(path, comments, {self.over: self.values, **self.columns, "status": self.status})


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


def _points(p, over, values):
    """``p`` at each of ``values`` of ``over``, every one checked before any work."""
    out = []
    for i, v in enumerate(values.tolist()):
        try:
            out.append(_with(p, over, v))
        except ValueError as e:
            raise ValueError(f"values[{i}] = {v!r}: {e}") from None
    return out


def _first_failure(statuses, details):
    """A row's status: ``"ok"``, or its first failure's; and where each failure stopped."""
    bad = [(st, d) for st, d in zip(statuses, details) if st != "ok"]
    return (bad[0][0] if bad else "ok"), "; ".join(d for _, d in bad)


def jump_map(p: Params, over: str = "X0", values=None, H: int = harmonic_balance.H) -> DesignMap:
    """The ends of the jump-free band of ``xi0`` against ``X0`` or ``gamma``
    (:func:`jump_free` at each value), exact and single-harmonic.

    Columns ``xi0_low_exact``, ``xi0_low_single`` (jumps below: near the first
    resonance), ``xi0_high_exact``, ``xi0_high_single`` (jumps above: near
    ``sqrt(N + 1)``); each row's status ``"ok"`` where every exact cusp was found,
    else the first :attr:`JumpFree.status` that is not.  Every value, ``H`` (at most
    :func:`max_harmonic`, 62) and ``p`` are checked before any work: ValueError naming
    the bad one.
    """
    p = params.check(p)
    over = checks.choice("over", over, ("X0", "gamma"))
    values = _values("values", np.geomspace(0.2, 2.0, 10) if values is None else values)
    H = _harmonics(H)
    points = _points(p, over, values)
    begin = time.perf_counter()
    found = [jump_free(q, "xi0", H) for q in points]
    rows = [_band_ends(j) for j in found]
    columns = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    status, details = zip(*(_first_failure(j.status, j.details) for j in found))
    return DesignMap(
        "jumps",
        over,
        values,
        columns,
        np.array(status, dtype=object).astype(str),
        details,
        p,
        H,
        time.perf_counter() - begin,
    )


def optimum_map(
    p: Params, over: str = "gamma", values=None, H: int = harmonic_balance.H
) -> DesignMap:
    """The optimum damping for ``Z`` and for ``X`` against ``gamma`` or ``X0``
    (:func:`optimum_damping` at each value): columns ``xi0_Z_exact``,
    ``xi0_Z_single``, ``xi0_Z_paper`` (eq. 48), ``peak_Z_exact``, ``peak_Z_single``,
    and the same for ``X`` (``xi0_X_paper`` is eq. 8, the linear rule).  NaN where
    no optimum was found (the row's status then says why: ``"no_optimum"`` where it is
    not a smooth stable peak, see :func:`optimum_damping`).  Every value, ``H`` (at
    most :func:`max_harmonic` ``(fold=False)``, 64) and ``p`` are checked before any
    work: ValueError naming the bad one.
    """
    p = params.check(p)
    over = checks.choice("over", over, ("gamma", "X0"))
    values = _values("values", np.linspace(-0.3, 0.2, 11) if values is None else values)
    H = _harmonics(H, fold=False)
    points = _points(p, over, values)
    begin = time.perf_counter()
    columns = {}
    failures: list[list[tuple[str, str]]] = [[] for _ in points]
    for obj in OBJECTIVES:
        found: list[Optimum | None] = []
        for q, fail in zip(points, failures):
            try:
                found.append(optimum_damping(q, obj, H))
            except DesignError as e:
                found.append(None)
                fail.append((e.status, f"{obj}: {e.detail}"))
        for name, attr in (("exact", "xi0"), ("single", "single_harmonic"), ("paper", "paper")):
            columns[f"xi0_{obj}_{name}"] = np.array(
                [getattr(o, attr) if o else np.nan for o in found]
            )
        for name, attr in (("exact", "peak"), ("single", "single_harmonic_peak")):
            columns[f"peak_{obj}_{name}"] = np.array(
                [getattr(o, attr) if o else np.nan for o in found]
            )
    status, details = zip(*(_first_failure(*zip(*f)) if f else ("ok", "") for f in failures))
    return DesignMap(
        "optimum",
        over,
        values,
        columns,
        np.array(status, dtype=object).astype(str),
        details,
        p,
        H,
        time.perf_counter() - begin,
    )
