"""The result types of the periodic solvers and the continuation defaults they share.

Shooting (:mod:`zener.periodic`), multi-harmonic balance (:mod:`zener.hb`) and the fold
curves of :mod:`zener.design` return the same shapes: :class:`PeriodicResult` (one orbit
per frequency), :class:`Branch` (a curve traced by continuation) with its
:class:`SpecialPoints`; the continuation driver's step defaults are the C core's.

References
----------
Eqs. 18 and 30-38 of the source paper (the orbits and their stability).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._base import checks
from .._base.params import Params
from .._output.files import write_table
from .._output.tables import Tables
from . import binding

__all__ = [
    "PeriodicResult",
    "Branch",
    "SpecialPoints",
    "BRANCHES",
    "STATUSES",
    "SPECIAL_KINDS",
    "N_HARMONICS",
    "DS",
    "DS_MIN",
    "DS_MAX",
    "MAX_TURN",
    "MAX_POINTS",
    "MAX_SPECIAL",
    "MAX_CAPACITY",
    "DS_LIMIT",
    "FOLD_MU_TOL",
    "SwitchStart",
    "switch_start",
]

#: Branches of the harmonic-balance solution a guess can be taken from (``Z`` ascending).
BRANCHES = ("lower", "middle", "upper")
#: Status of a point: the C core's, and ``"no_branch"`` where the branch asked for does not exist.
STATUSES = binding.STATUSES + (binding.NO_BRANCH,)
SPECIAL_KINDS = binding.SPECIAL_KINDS
N_HARMONICS = binding.ORBIT["X_h"].shape[0]

DS = binding.CONTINUATION_DEFAULTS.ds
DS_MIN = binding.CONTINUATION_DEFAULTS.ds_min
DS_MAX = binding.CONTINUATION_DEFAULTS.ds_max
#: The largest ``ds_max`` continuation takes (arclength in the orbit's size and ``ln Omega``):
#: a longer step can cross a whole resonance, and its folds, unseen.
DS_LIMIT = binding.DS_LIMIT
MAX_TURN = binding.CONTINUATION_DEFAULTS.max_turn
MAX_POINTS = 20_000
MAX_SPECIAL = 64
#: Largest ``max_points`` / ``max_special`` of :func:`continuation` (the branch buffers
#: grow with the points traced, so a large bound costs nothing until it is used).
MAX_CAPACITY = 1_000_000
#: A fold (or a fold curve's turn or cusp) is ``suspect`` when its critical multiplier is
#: further than this from +1.  At a fold a multiplier is +1 exactly; a converged balance
#: or shooting gets it to 1e-6 or better (5e-7 at ``H = 9`` on Fig. 18 (a), 1e-9 and less
#: once the harmonics suffice), while too few harmonics leave it off by 1e-2 to 1 (the
#: jump-down fold of ``Params(3, 0.1, -1.2)`` at ``H = 9``: 1.7e-5 for +1).  1e-3 sits
#: between the two, three orders of magnitude from each.
FOLD_MU_TOL = 1e-3


@dataclass(frozen=True)
class _Orbits(Tables):
    """Per-orbit arrays shared by :class:`PeriodicResult` and :class:`Branch` (see there),
    and their tables (``to_pandas``, ``to_xarray``)."""

    Omega: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    X_h: np.ndarray
    Z_h: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    y0: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray

    def _arrays(self) -> dict:
        """The per-orbit fields with a second dimension (and the coefficients, if any)."""
        out = {name: getattr(self, name) for name in ("X_h", "Z_h", "multipliers", "y0")}
        coefficients = getattr(self, "coefficients", None)  # harmonic balance's only
        if coefficients is not None:
            out["coefficients"] = coefficients
        return out


@dataclass(frozen=True)
class PeriodicResult(_Orbits, binding.StatusMask):
    """Periodic orbits of eq. 18, one per frequency.

    Attributes
    ----------
    Omega : ndarray
        Frequency ratios.
    X, Z : ndarray
        Peak ``|x|/X0`` and ``|z|/X0`` over one period of the orbit, on the
        continuous (interpolated) solution; NaN where not converged.
    X_h, Z_h : ndarray, shape (n, N_HARMONICS)
        Amplitudes of the harmonics ``k = 1 ... N_HARMONICS`` of ``x/X0`` and
        ``z/X0``; column 0 is what the single-harmonic balance approximates
        (eqs. 23, 27).
    multipliers : ndarray of complex, shape (n, 3)
        Floquet multipliers (eigenvalues of the monodromy), ``|mu|`` descending.
    stable : ndarray of bool
        Every ``|mu| < 1``.
    y0 : ndarray, shape (n, 3)
        ``(z, z', z'')`` at ``tau = 0`` in length units: the orbit's start, a
        valid ``y0`` for :func:`zener.sweep` and for this function.
    iterations, residual, steps : ndarray
        Newton iterations, final ``max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|)``
        (``s_i`` as in :func:`solve`), accepted integrator steps.
    status : ndarray of str
        ``"ok"`` (Newton converged), ``"not_converged"``, ``"escaped"``,
        ``"max_steps"``, ``"failed"``, ``"no_branch"`` (the HBM branch asked for
        does not exist there), ... (:data:`STATUSES`).
    branch : str or None
        The HBM branch the guesses came from (None when ``y0`` was given).
    params : Params
    settings : dict
    wall_time : float
        Seconds the C call took.
    """

    steps: np.ndarray
    status: np.ndarray
    branch: str | None
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0

    def _frame(self):
        columns = {
            name: getattr(self, name)
            for name in ("X", "Z", "stable", "iterations", "residual", "steps", "status")
        }
        return "Omega", self.Omega, columns, self._arrays(), {"branch": str(self.branch)}


@dataclass(frozen=True)
class SpecialPoints:
    """Folds, period doublings and Neimark-Sacker points met along a branch (and turns
    and cusps along a fold curve).

    Attributes
    ----------
    kind : ndarray of str
        ``"fold"`` (``dOmega/ds = 0``, a multiplier at +1), ``"period_doubling"``
        (a real multiplier crossing -1), ``"neimark_sacker"`` (a complex pair
        crossing ``|mu| = 1``), ``"pitchfork"`` (a symmetric orbit's half-period map has
        an eigenvalue -1, its monodromy a multiplier +1 that is not a fold: the symmetry
        (z, tau) -> (-z, tau + T/2) breaks; ``mu`` is the half-period map's, at -1; met
        where the trace passes the symmetric branch's pitchfork, or walks from it onto
        the asymmetric pair, or from one mirror image of the pair to the other),
        ``"branch_point"`` (the residual's Jacobian singular without a turn, not shown to
        be a pitchfork: branches cross); on a fold curve
        (:func:`zener.design.fold_curve`) also ``"turn"`` (its second parameter turns)
        and ``"cusp"`` (a turn where Omega stops too).
    index : ndarray of int
        Lies between branch points ``index`` and ``index + 1``.
    located : ndarray of bool
        Refined to the zero of the kind's test function: the tangent's Omega component
        (folds), det(M_h + I) by Newton on the half-period map (pitchforks), the
        multipliers' det(M + I) (period doublings) or ``|mu| - 1`` (Neimark-Sacker),
        det dF/dv (branch points), each along the branch between its two points;
        otherwise (the refinement failed) linearly interpolated between them.
    s, Omega, X, Z : ndarray
        Arclength, frequency and peak amplitudes (units of X0) there.
    mu : ndarray of complex
        The critical multiplier.
    mu_distance : ndarray
        How far ``mu`` is from where the kind puts it: ``|mu - 1|`` for folds, turns and
        cusps, ``|mu + 1|`` for period doublings and pitchforks, ``| |mu| - 1 |`` for
        Neimark-Sacker points.
    suspect : ndarray of bool
        A fold, turn or cusp whose ``mu_distance`` exceeds :data:`FOLD_MU_TOL`: the orbit
        there is not converged in the harmonics (harmonic balance: raise ``H``), so its
        place and the stability around it are not to be trusted.
    """

    kind: np.ndarray
    index: np.ndarray
    located: np.ndarray
    s: np.ndarray
    Omega: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    mu: np.ndarray
    mu_distance: np.ndarray
    suspect: np.ndarray

    def select(self, kind: str) -> SpecialPoints:
        """The points of one kind."""
        m = self.kind == kind
        return SpecialPoints(*(getattr(self, f)[m] for f in self.__dataclass_fields__))


@dataclass(frozen=True)
class Branch(_Orbits):
    """A response curve traced by continuation, points in order along it.

    Attributes
    ----------
    Omega, X, Z, X_h, Z_h, multipliers, stable, y0, iterations, residual
        As in :class:`PeriodicResult`, per branch point.
    s : ndarray
        Pseudo-arclength from the start, in ``(y_0, y_1/Omega, y_2/Omega^2)/X0``
        (the integrator's state at ``tau = 0``, all of the orbit's size) and
        ``ln Omega``.
    dOmega_ds : ndarray
        Omega component of the unit tangent; its sign changes at each fold.
    special : SpecialPoints
    status : str
        ``"ok"``: traced to the end of the range; ``"not_converged"``: the
        step fell below ``ds_min``; ``"full"``: ``max_points`` reached; else
        why the first orbit was not found (as in :class:`PeriodicResult`).
    params : Params
    settings : dict
    wall_time : float
    coefficients : ndarray or None
        Harmonic balance (:func:`zener.hb.continuation`) only: each point's
        Fourier coefficients, as in :class:`zener.hb.HBResult`.
    segments : ndarray or None
        Shooting (:func:`zener.periodic.continuation`) only: the segments of the
        multiple shooting each point was found with (1: single shooting).
    """

    s: np.ndarray
    dOmega_ds: np.ndarray
    special: SpecialPoints
    status: str
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0
    coefficients: np.ndarray | None = field(default=None, repr=False)
    segments: np.ndarray | None = field(default=None, repr=False)

    def to_csv(self, path) -> None:
        """Write one row per branch point, the special points and settings as ``#`` comments.

        Columns: Omega, X, Z, X_h1 (first harmonic of x/X0), stable (1/0), mu_abs,
        mu_re, mu_im (the largest multiplier), s, dOmega_ds, iterations, residual, and
        segments for shooting's branches.
        Written atomically, as :meth:`zener.SweepResult.to_csv`.
        """
        write_table(path, *self._table())

    def _table(self) -> tuple[list, dict]:
        """The CSV's comment lines and columns."""
        p = self.params
        mu = self.multipliers[:, 0]
        comments = [
            f"zener {self._kind}: N={p.N!r} xi0={p.xi0!r} gamma={p.gamma!r} X0={p.X0!r} "
            f"status={self.status}",
            " ".join(f"{k}={v!r}" for k, v in self.settings.items()),
            "X, Z: peak |x|/X0, |z|/X0 over a period; mu: the largest Floquet multiplier",
        ]
        comments += self._special_lines()
        columns = {
            "Omega": self.Omega,
            "X": self.X,
            "Z": self.Z,
            "X_h1": self.X_h[:, 0],
            "stable": self.stable.astype(int),
            "mu_abs": np.abs(mu),
            "mu_re": mu.real,
            "mu_im": mu.imag,
            "s": self.s,
            "dOmega_ds": self.dOmega_ds,
            "iterations": self.iterations,
            "residual": self.residual,
        }
        if self.segments is not None:
            columns["segments"] = self.segments
        return comments, columns

    _kind = "branch"  # the CSV's first word after "zener"

    def _special_lines(self) -> list:
        """One line per special point, as the CSV's comments and the tables' attribute."""
        sp = self.special
        return [
            f"{k} at Omega={float(w)!r} X={float(x)!r} Z={float(z)!r} mu={complex(m)!r}"
            for k, w, x, z, m in zip(sp.kind, sp.Omega, sp.X, sp.Z, sp.mu)
        ]

    def _frame(self):
        columns = {
            name: getattr(self, name)
            for name in ("Omega", "X", "Z", "stable", "s", "dOmega_ds", "iterations", "residual")
        }
        if self.segments is not None:
            columns["segments"] = self.segments
        return (
            "point",
            np.arange(len(self.Omega)),
            columns,
            self._arrays(),
            {"status": self.status, "special": "\n".join(self._special_lines())},
        )

    @property
    def folds(self) -> SpecialPoints:
        """The fold points (jump frequencies), in order along the branch (a pitchfork,
        where the symmetric orbit loses its symmetry, is not one)."""
        return self.special.select("fold")


def full_basis_coefficients(
    coefficients: np.ndarray, settings: dict, period: int = 1
) -> np.ndarray:
    """Harmonic-balance coefficients (rows) in the full basis of harmonics of
    ``Omega / period`` as far as ``settings["H"]`` reaches: ``c_0``, then ``a_k, b_k`` for
    every ``k``; odd-basis ones (``settings["full_basis"]`` false) are put in their places,
    the even harmonics zero, and a branch of period 1 in a basis of period 2 has its
    harmonic ``k`` of Omega at ``2 k`` (the odd ones zero)."""
    own = int(settings.get("period", 1))
    if settings.get("full_basis", True) and own == period:
        return coefficients
    step, H = period // own, int(settings["H"]) * period // own
    out = np.zeros((coefficients.shape[0], 2 * H + 1))
    for i in range(coefficients.shape[1]):
        if settings.get("full_basis", True):
            k, is_sin = (i + 1) // 2, int(i > 0 and i % 2 == 0)
        else:
            k, is_sin = 2 * (i // 2) + 1, i % 2
        out[:, 0 if k == 0 else 2 * step * k - 1 + is_sin] = coefficients[:, i]
    return out


@dataclass(frozen=True)
class SwitchStart:
    """The checked arguments of a branch switch (:func:`switch_start`)."""

    kind: str  # of the special point switched at
    Omega: float  # its frequency
    index: int  # the branch point nearer it: the critical orbit's Newton start
    continuation: dict  # the continuation settings, for the result's settings
    c_continuation: object  # and as the C core takes them
    max_points: int
    max_special: int


def switch_start(
    branch: Branch, special, side, Omega_range, max_points, max_special, kinds, refusal: str
) -> SwitchStart:
    """What :func:`zener.periodic.switch` and :func:`zener.hb.switch` share, checked
    (a ValueError names the bad one): ``special`` indexes ``branch.special``, whose kind
    is one of ``kinds`` (else ``refusal`` ends the message: what the solver switches at);
    ``side`` is 1 or -1; ``Omega_range`` (``branch``'s if None) holds the special point;
    the continuation's steps are ``branch``'s."""
    sp = branch.special
    n = len(sp.kind)
    special = checks.integer("special", special, 0, max(n - 1, 0))
    if n == 0:
        raise ValueError("special: the branch has no special points")
    kind = str(sp.kind[special])
    if kind not in kinds:
        raise ValueError(f"special point {special} is a {kind}; {refusal}")
    if side not in (1, -1):
        raise ValueError(f"side must be 1 or -1, got {checks.show(side)}")
    st = branch.settings
    cont, c_cont = binding.continuation_settings(
        st["Omega_range"] if Omega_range is None else Omega_range,
        "up",
        st["ds"],
        st["ds_min"],
        st["ds_max"],
        st["max_turn"],
    )
    max_points = checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    max_special = checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    W = float(sp.Omega[special])
    lo, hi = cont["Omega_range"]
    if not lo <= W <= hi:
        raise ValueError(f"the {kind} at Omega = {W!r} lies outside Omega_range {(lo, hi)!r}")
    i = int(sp.index[special])
    i += int(i + 1 < len(branch.Omega) and abs(branch.Omega[i + 1] - W) < abs(branch.Omega[i] - W))
    return SwitchStart(kind, W, i, cont, c_cont, max_points, max_special)
