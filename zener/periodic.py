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
from dataclasses import dataclass, field

import numpy as np

from . import _binding, _checks, _orbits
from ._binding import ffi, lib
from ._tables import Tables
from .params import Params

__all__ = ["solve", "continuation", "PeriodicResult", "Branch", "SpecialPoints", "BRANCHES",
           "STATUSES", "SPECIAL_KINDS", "N_HARMONICS"]

#: Branches of the harmonic-balance solution a guess can be taken from (``Z`` ascending).
BRANCHES = ("lower", "middle", "upper")
#: Status of a point: the C core's, and ``"no_branch"`` where the branch asked for does not exist.
STATUSES = _binding.STATUSES + ("no_branch",)
SPECIAL_KINDS = _binding.SPECIAL_KINDS
N_HARMONICS = _binding.ORBIT["X_h"].shape[0]

RTOL = _binding.PERIODIC_DEFAULTS.rtol
ATOL = _binding.PERIODIC_DEFAULTS.atol   # in units of X0
TOL = _binding.PERIODIC_DEFAULTS.tol   # Newton, on max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|)
MAX_ITER = _binding.PERIODIC_DEFAULTS.max_iter
STEPS_PER_PERIOD = _binding.PERIODIC_DEFAULTS.steps_per_period
ESCAPE_FACTOR = _binding.PERIODIC_DEFAULTS.escape_factor
DS = _binding.CONTINUATION_DEFAULTS.ds
DS_MIN = _binding.CONTINUATION_DEFAULTS.ds_min
DS_MAX = _binding.CONTINUATION_DEFAULTS.ds_max
MAX_TURN = _binding.CONTINUATION_DEFAULTS.max_turn
MAX_POINTS = 20_000
MAX_SPECIAL = 64
#: Largest ``max_points`` / ``max_special`` of :func:`continuation`: the branch buffers are
#: allocated (and zeroed) up front, ~230 MB at this bound.
MAX_CAPACITY = 1_000_000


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
        if getattr(self, "coefficients", None) is not None:
            out["coefficients"] = self.coefficients
        return out


@dataclass(frozen=True)
class PeriodicResult(_Orbits, _binding.StatusMask):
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
        columns = {name: getattr(self, name)
                   for name in ("X", "Z", "stable", "iterations", "residual", "steps", "status")}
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
        crossing ``|mu| = 1``); on a fold curve (:func:`zener.design.fold_curve`)
        also ``"turn"`` (its second parameter turns) and ``"cusp"`` (a turn where
        Omega stops too).
    index : ndarray of int
        Lies between branch points ``index`` and ``index + 1``.
    located : ndarray of bool
        Refined until the tangent's Omega component vanishes (folds); otherwise
        linearly interpolated between the two branch points.
    s, Omega, X, Z : ndarray
        Arclength, frequency and peak amplitudes (units of X0) there.
    mu : ndarray of complex
        The critical multiplier.
    """

    kind: np.ndarray
    index: np.ndarray
    located: np.ndarray
    s: np.ndarray
    Omega: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    mu: np.ndarray

    def select(self, kind: str) -> "SpecialPoints":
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
    """

    s: np.ndarray
    dOmega_ds: np.ndarray
    special: SpecialPoints
    status: str
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0
    coefficients: np.ndarray = field(default=None, repr=False)

    def to_csv(self, path) -> None:
        """Write one row per branch point, the special points and settings as ``#`` comments.

        Columns: Omega, X, Z, X_h1 (first harmonic of x/X0), stable (1/0), mu_abs,
        mu_re, mu_im (the largest multiplier), s, dOmega_ds, iterations, residual.
        Written atomically, as :meth:`zener.SweepResult.to_csv`.
        """
        from ._output import write_table
        write_table(path, *self._table())

    def _table(self) -> tuple[list, dict]:
        """The CSV's comment lines and columns."""
        p = self.params
        mu = self.multipliers[:, 0]
        comments = [f"zener {self._kind}: N={p.N!r} xi0={p.xi0!r} gamma={p.gamma!r} X0={p.X0!r} "
                    f"status={self.status}",
                    " ".join(f"{k}={v!r}" for k, v in self.settings.items()),
                    "X, Z: peak |x|/X0, |z|/X0 over a period; mu: the largest Floquet "
                    "multiplier"]
        comments += self._special_lines()
        columns = {"Omega": self.Omega, "X": self.X, "Z": self.Z, "X_h1": self.X_h[:, 0],
                   "stable": self.stable.astype(int), "mu_abs": np.abs(mu), "mu_re": mu.real,
                   "mu_im": mu.imag, "s": self.s, "dOmega_ds": self.dOmega_ds,
                   "iterations": self.iterations, "residual": self.residual}
        return comments, columns

    _kind = "branch"  # the CSV's first word after "zener"

    def _special_lines(self) -> list:
        """One line per special point, as the CSV's comments and the tables' attribute."""
        sp = self.special
        return [f"{k} at Omega={float(w)!r} X={float(x)!r} Z={float(z)!r} mu={complex(m)!r}"
                for k, w, x, z, m in zip(sp.kind, sp.Omega, sp.X, sp.Z, sp.mu)]

    def _frame(self):
        columns = {name: getattr(self, name) for name in ("Omega", "X", "Z", "stable", "s",
                                                          "dOmega_ds", "iterations", "residual")}
        return ("point", np.arange(len(self.Omega)), columns, self._arrays(),
                {"status": self.status, "special": "\n".join(self._special_lines())})

    @property
    def folds(self) -> SpecialPoints:
        """The fold points (jump frequencies), in order along the branch."""
        return self.special.select("fold")


def _harmonic_guess(W, p, branch):
    """``(z, z', z'')`` at ``tau = 0`` (length units) of the HBM solution, NaN where absent."""
    Z, psi = _orbits.harmonic_start(W, p, branch)
    return np.stack([Z * np.cos(psi), -Z * W * np.sin(psi), -Z * W**2 * np.cos(psi)], axis=-1)


def _guesses(W, p, branch, y0):
    if y0 is None:
        return _harmonic_guess(W, p, _checks.choice("branch", branch, BRANCHES)), branch
    g = _checks.real_array("y0", y0, "real numbers (z, z', z'')")
    if g.shape == (3,):
        g = np.broadcast_to(g, (len(W), 3))
    if g.shape != (len(W), 3) or not np.all(np.isfinite(g)):
        raise ValueError(f"y0 must be three finite numbers (z, z', z'') or an array of shape "
                         f"({len(W)}, 3), got shape {g.shape}")
    return g, None


def solve(Omega, p: Params, branch: str = "lower", y0=None, method: str = "rk8pd",
          rtol: float = RTOL, atol: float = ATOL, tol: float = TOL, max_iter: int = MAX_ITER,
          steps_per_period: int = STEPS_PER_PERIOD, escape_factor: float = ESCAPE_FACTOR,
          coordinates: str = "absolute", progress: bool = False, cancel=None) -> PeriodicResult:
    """The T-periodic orbit of eq. 18 at each frequency, by shooting.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0, at most ``zener_omega_max()`` = 1e8, the
        C core's bound), scalar or 1-D.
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
    method : {"rkf45", "rkck", "rk8pd", "rk4", "rk2"}, optional
        GSL stepper for eq. 18 and its variational equations (explicit Runge-Kutta:
        the variational equations have no Jacobian).
    rtol, atol : float, optional
        Step control over state and monodromy; ``atol`` is in units of X0
        times the size ``s_i`` of each component.
    tol : float, optional
        Newton stops once ``max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|) <= tol``
        (absolute for small orbits, relative for large ones), with the
        component sizes ``s_i = max(1, Omega)^(i - 2)`` for the absolute state
        ``(x, x', x'')/X0`` (``max(1, Omega)^i`` for ``(z, z', z'')/X0``): all
        O(1) below resonance, ``x ~ Omega^-2`` above it.
    max_iter : int, optional
        Newton iterations (a C ``int``).
    steps_per_period : int, optional
        The step is at most ``T / steps_per_period`` (dense-output accuracy of
        the peaks and harmonics).
    escape_factor : float, optional
        As in :func:`zener.sweep`: a trial orbit past the softening barrier is
        escaped (Newton then halves its step).
    coordinates : {"absolute", "relative"}, optional
        State carried by the integrator, as in :func:`zener.sweep`.
    progress : bool, optional
        Show a tqdm progress bar.
    cancel : threading.Event, optional
        Setting it stops; unfinished points get status ``"cancelled"``.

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
    W = _binding.frequencies(Omega)
    p = _checks.params(p)
    settings, c_settings = _binding.periodic_settings(method, rtol, atol, tol, max_iter,
                                                      steps_per_period, escape_factor, coordinates)
    guess, branch_used = _guesses(W, p, branch, y0)
    settings.update(branch=branch_used, y0_given=y0 is not None)
    run = np.all(np.isfinite(guess), axis=1)
    idx = np.flatnonzero(run)
    c_W = np.ascontiguousarray(W[idx])
    c_y0 = np.ascontiguousarray(guess[idx])
    orbits = ffi.new("zener_orbit[]", max(len(idx), 1))
    c_params = _binding.c_params(p)
    start = time.perf_counter()
    if len(idx):
        _binding.run(lambda ctl: lib.zener_shoot_many(c_params, c_settings, len(idx),
                                                      ffi.from_buffer("double[]", c_W),
                                                      ffi.from_buffer("double[]", c_y0), orbits,
                                                      ctl),
                     len(idx), progress, cancel, "shoot")
    wall = time.perf_counter() - start

    rec = np.zeros(len(W), dtype=_binding.ORBIT)  # points without a guess: "no_branch", NaN
    for name in ("X", "Z", "residual", "X_h", "Z_h", "mu_re", "mu_im", "y0"):
        rec[name] = np.nan
    rec["status"] = STATUSES.index("no_branch")
    rec[idx] = _binding.records(orbits, _binding.ORBIT, len(idx))
    arrays = _orbits.orbit_arrays(rec)
    arrays["Omega"] = W
    return PeriodicResult(**arrays, steps=rec["steps"].astype(np.int64),
                          status=_binding.status_names(rec["status"], STATUSES[-1:]),
                          branch=branch_used, params=p, settings=settings, wall_time=wall)


def continuation(p: Params, Omega_range=(0.1, 100.0), Omega_start=None, branch: str = "lower",
                 y0=None, direction: str = "up", ds: float = DS, ds_min: float = DS_MIN,
                 ds_max: float = DS_MAX, max_turn: float = MAX_TURN,
                 max_points: int = MAX_POINTS, max_special: int = MAX_SPECIAL,
                 method: str = "rk8pd", rtol: float = RTOL, atol: float = ATOL,
                 tol: float = TOL, max_iter: int = MAX_ITER,
                 steps_per_period: int = STEPS_PER_PERIOD, escape_factor: float = ESCAPE_FACTOR,
                 coordinates: str = "absolute", progress: bool = False, cancel=None) -> Branch:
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
        First, smallest and largest step in arclength (see ``Branch.s``).
    max_turn : float, optional
        A step is retried shorter when the tangent turns by more (radians).
    max_points, max_special : int, optional
        Capacity of the output, each at most :data:`MAX_CAPACITY`.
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
    p = _checks.params(p)
    cont, c_cont = _binding.continuation_settings(Omega_range, direction, ds, ds_min, ds_max,
                                                  max_turn)
    W0 = _orbits.start_frequency(cont, Omega_start, direction)
    max_points = _checks.integer("max_points", max_points, 2, MAX_CAPACITY)
    max_special = _checks.integer("max_special", max_special, 0, MAX_CAPACITY)
    settings, c_settings = _binding.periodic_settings(method, rtol, atol, tol, max_iter,
                                                      steps_per_period, escape_factor, coordinates)
    guess, branch_used = _guesses(np.array([W0]), p, branch, y0)
    if not np.all(np.isfinite(guess)):
        raise ValueError(f"branch {branch!r} does not exist at Omega_start = {W0!r}")
    settings.update(cont, Omega_start=W0, branch=branch_used)

    c_branch, points, special = _binding.new_branch(max_points, max_special)
    c_params = _binding.c_params(p)
    c_y0 = ffi.from_buffer("double[]", np.ascontiguousarray(guess[0]))
    start_time = time.perf_counter()
    rc = _binding.run(lambda ctl: lib.zener_continue(c_params, c_settings, c_cont, W0, c_y0,
                                                     c_branch, ctl),
                      max_points, progress, cancel, "continuation")
    wall = time.perf_counter() - start_time

    fields, specials = _orbits.branch_arrays(c_branch, points, special, rc)
    return Branch(**fields, special=SpecialPoints(**specials), params=p, settings=settings,
                  wall_time=wall)
