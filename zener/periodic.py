"""Periodic steady states of eq. 18 directly: shooting, Floquet stability, continuation.

For the forcing period ``T = 2 pi / Omega`` the steady state is a fixed point
of the period map, ``phi_T(y0) = y0`` with ``y0 = (z, z', z'')`` at ``tau = 0``.
The C core (``csrc/periodic.c``) finds it by Newton iteration, the monodromy
matrix ``dphi_T/dy0`` coming from the variational equations of eq. 18
integrated alongside it (GSL, rk8pd by default).  The eigenvalues of the
monodromy are the Floquet multipliers: the orbit is stable when all lie inside
the unit circle; their product is ``exp(-alpha T)``.  Unlike a time
integration from rest, shooting finds the unstable (middle) branch as well, and
pseudo-arclength continuation in ``(y0, ln Omega)`` traces a whole response
curve through its folds, where a multiplier crosses +1 and the jumps happen.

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

from . import hbm
from ._core import ffi, lib
from .engine import COORDINATES, METHODS, _c_params, _check_omega, _run
from .params import Params, check_finite, check_positive

__all__ = ["solve", "continuation", "PeriodicResult", "Branch", "SpecialPoints", "BRANCHES",
           "STATUSES", "SPECIAL_KINDS", "N_HARMONICS"]

#: Branches of the harmonic-balance solution a guess can be taken from (``Z`` ascending).
BRANCHES = ("lower", "middle", "upper")
#: Status of a point: the C core's, and ``"no_branch"`` where the branch asked for does not exist.
STATUSES = tuple(ffi.string(lib.zener_periodic_status_name(i)).decode()
                 for i in range(lib.ZENER_PERIODIC_FULL + 1)) + ("no_branch",)
SPECIAL_KINDS = tuple(ffi.string(lib.zener_special_name(i)).decode()
                      for i in range(lib.ZENER_NEIMARK_SACKER + 1))
N_HARMONICS = len(ffi.new("zener_orbit *").X_h)

_C_DEFAULTS = ffi.new("zener_periodic_settings *")
lib.zener_periodic_settings_default(_C_DEFAULTS)
RTOL = _C_DEFAULTS.rtol
ATOL = _C_DEFAULTS.atol               # in units of X0
TOL = _C_DEFAULTS.tol                 # Newton, on max_i |phi_T(y0)_i - y0_i| / (s_i + |y0_i|)
MAX_ITER = _C_DEFAULTS.max_iter
STEPS_PER_PERIOD = _C_DEFAULTS.steps_per_period
ESCAPE_FACTOR = _C_DEFAULTS.escape_factor
_C_CONTINUATION = ffi.new("zener_continuation_settings *")
lib.zener_continuation_settings_default(_C_CONTINUATION)
DS = _C_CONTINUATION.ds
DS_MIN = _C_CONTINUATION.ds_min
DS_MAX = _C_CONTINUATION.ds_max
MAX_TURN = _C_CONTINUATION.max_turn
MAX_POINTS = 20_000
MAX_SPECIAL = 64


def _dtype(ctype: str) -> np.dtype:
    """NumPy structured dtype matching a C struct of the core (nested structs and arrays)."""
    names, formats, offsets = [], [], []
    for name, f in ffi.typeof(ctype).fields:
        t = f.type
        shape = ()
        if t.kind == "array":
            shape, t = (t.length,), t.item
        if t.kind == "struct":
            fmt = _dtype(t.cname)
        else:
            fmt = np.dtype({"double": np.float64, "int": np.intc,
                            "long": f"i{ffi.sizeof('long')}"}[t.cname])
        names.append(name)
        formats.append((fmt, shape) if shape else fmt)
        offsets.append(f.offset)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets,
                     "itemsize": ffi.sizeof(ctype)})


_ORBIT = _dtype("zener_orbit")
_BRANCH_POINT = _dtype("zener_branch_point")
_SPECIAL = _dtype("zener_special_point")


@dataclass(frozen=True)
class PeriodicResult:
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
        ``"converged"``, ``"not_converged"``, ``"escaped"``, ``"failed"``,
        ``"no_branch"`` (the HBM branch asked for does not exist there), ...
    branch : str or None
        The HBM branch the guesses came from (None when ``y0`` was given).
    params : Params
    settings : dict
    wall_time : float
        Seconds the C call took.
    """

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
    steps: np.ndarray
    status: np.ndarray
    branch: str | None
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the converged orbits."""
        return self.status == "converged"


@dataclass(frozen=True)
class SpecialPoints:
    """Folds, period doublings and Neimark-Sacker points met along a branch.

    Attributes
    ----------
    kind : ndarray of str
        ``"fold"`` (``dOmega/ds = 0``, a multiplier at +1), ``"period_doubling"``
        (a real multiplier crossing -1), ``"neimark_sacker"`` (a complex pair
        crossing ``|mu| = 1``).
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
class Branch:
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
        ``"converged"``: traced to the end of the range; ``"not_converged"``:
        the step fell below ``ds_min``; ``"full"``: ``max_points`` reached; ...
    params : Params
    settings : dict
    wall_time : float
    """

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
    s: np.ndarray
    dOmega_ds: np.ndarray
    special: SpecialPoints
    status: str
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0

    @property
    def folds(self) -> SpecialPoints:
        """The fold points (jump frequencies), in order along the branch."""
        return self.special.select("fold")


def _check_int(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _check_params(p) -> Params:
    if not isinstance(p, Params):
        raise ValueError(f"p must be a zener.Params, got {type(p).__name__}")
    return p


def _settings(method, rtol, atol, tol, max_iter, steps_per_period, escape_factor, coordinates):
    """Validated shooting settings as (dict for the result, filled zener_periodic_settings)."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    if coordinates not in COORDINATES:
        raise ValueError(f"coordinates must be one of {', '.join(COORDINATES)}; "
                         f"got {coordinates!r}")
    settings = dict(method=method, rtol=check_positive("rtol", rtol),
                    atol=check_positive("atol", atol), tol=check_positive("tol", tol),
                    max_iter=_check_int("max_iter", max_iter, 1),
                    steps_per_period=_check_int("steps_per_period", steps_per_period, 8),
                    escape_factor=check_finite("escape_factor", escape_factor),
                    coordinates=coordinates)
    if settings["escape_factor"] <= 1.0:
        raise ValueError(f"escape_factor must be > 1, got {escape_factor!r}")
    c = ffi.new("zener_periodic_settings *")
    lib.zener_periodic_settings_default(c)
    c.method, c.coordinates = METHODS.index(method), COORDINATES[coordinates]
    for k in ("rtol", "atol", "tol", "max_iter", "steps_per_period", "escape_factor"):
        setattr(c, k, settings[k])
    return settings, c


def _harmonic_guess(W, p, branch):
    """``(z, z', z'')`` at ``tau = 0`` (length units) of the HBM solution, NaN where absent.

    ``z = Z cos(Omega tau + phi + theta)`` with ``Z``, ``theta`` from eqs. 21-23
    and ``phi = atan2(Omega, alpha)`` (Section 3.1); in a one-root region the
    only root serves as ``"lower"`` and ``"upper"``, ``"middle"`` is absent.
    """
    r = hbm.response(W, p)
    n_roots = r.n_roots
    column = {"lower": np.zeros_like(n_roots), "middle": np.ones_like(n_roots),
              "upper": np.maximum(n_roots - 1, 0)}[branch]
    rows = np.arange(len(W))
    Z, theta = r.Z[rows, column], r.theta[rows, column]
    if branch == "middle":
        Z = np.where(n_roots == 3, Z, np.nan)
    psi = np.arctan2(W, p.alpha) + theta
    return np.stack([Z * np.cos(psi), -Z * W * np.sin(psi), -Z * W**2 * np.cos(psi)], axis=-1)


def _guesses(W, p, branch, y0):
    if y0 is None:
        if branch not in BRANCHES:
            raise ValueError(f"branch must be one of {', '.join(BRANCHES)}; got {branch!r}")
        return _harmonic_guess(W, p, branch), branch
    try:
        g = np.array(y0, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"y0 must be real numbers (z, z', z''), got {y0!r}") from None
    if g.shape == (3,):
        g = np.broadcast_to(g, (len(W), 3))
    if g.shape != (len(W), 3) or not np.all(np.isfinite(g)):
        raise ValueError(f"y0 must be three finite numbers (z, z', z'') or an array of shape "
                         f"({len(W)}, 3), got shape {g.shape}")
    return g, None


def _status_names(codes):
    return np.array(STATUSES, dtype=object)[np.clip(codes, 0, len(STATUSES) - 1)].astype(str)


def _orbit_arrays(rec):
    """Per-orbit arrays from a structured array of zener_orbit."""
    return dict(Omega=rec["Omega"].copy(), X=rec["X"].copy(), Z=rec["Z"].copy(),
                X_h=rec["X_h"].copy(), Z_h=rec["Z_h"].copy(),
                multipliers=rec["mu_re"] + 1j * rec["mu_im"], stable=rec["stable"] != 0,
                y0=rec["y0"].copy(), iterations=rec["iterations"].astype(np.int64),
                residual=rec["residual"].copy())


def solve(Omega, p: Params, branch: str = "lower", y0=None, method: str = "rk8pd",
          rtol: float = RTOL, atol: float = ATOL, tol: float = TOL, max_iter: int = MAX_ITER,
          steps_per_period: int = STEPS_PER_PERIOD, escape_factor: float = ESCAPE_FACTOR,
          coordinates: str = "absolute", progress: bool = False, cancel=None) -> PeriodicResult:
    """The T-periodic orbit of eq. 18 at each frequency, by shooting.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0), scalar or 1-D.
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
        GSL stepper for eq. 18 and its variational equations.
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
        Newton iterations.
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
    W = _check_omega(Omega)
    p = _check_params(p)
    settings, c_settings = _settings(method, rtol, atol, tol, max_iter, steps_per_period,
                                     escape_factor, coordinates)
    guess, branch_used = _guesses(W, p, branch, y0)
    settings.update(branch=branch_used, y0_given=y0 is not None)
    run = np.all(np.isfinite(guess), axis=1)
    idx = np.flatnonzero(run)
    c_W = np.ascontiguousarray(W[idx])
    c_y0 = np.ascontiguousarray(guess[idx])
    orbits = ffi.new("zener_orbit[]", max(len(idx), 1))
    c_params = _c_params(p)
    start = time.perf_counter()
    if len(idx):
        _run(lambda ctl: lib.zener_shoot_many(c_params, c_settings, len(idx),
                                              ffi.from_buffer("double[]", c_W),
                                              ffi.from_buffer("double[]", c_y0), orbits, ctl),
             len(idx), progress, cancel, "shoot")
    wall = time.perf_counter() - start

    rec = np.zeros(len(W), dtype=_ORBIT)  # points without a guess: "no_branch", NaN
    for name in ("X", "Z", "residual", "X_h", "Z_h", "mu_re", "mu_im", "y0"):
        rec[name] = np.nan
    rec["status"] = STATUSES.index("no_branch")
    rec[idx] = np.frombuffer(ffi.buffer(orbits), dtype=_ORBIT, count=len(idx))
    arrays = _orbit_arrays(rec)
    arrays["Omega"] = W
    return PeriodicResult(**arrays, steps=rec["steps"].astype(np.int64),
                          status=_status_names(rec["status"]), branch=branch_used, params=p,
                          settings=settings, wall_time=wall)


def _range(Omega_range):
    try:
        lo, hi = (float(v) for v in Omega_range)
    except (TypeError, ValueError):
        raise ValueError(f"Omega_range must be two numbers (Omega_min, Omega_max), "
                         f"got {Omega_range!r}") from None
    lo = check_positive("Omega_range[0]", lo)
    hi = check_positive("Omega_range[1]", hi)
    if hi <= lo:
        raise ValueError(f"Omega_range must be increasing, got {Omega_range!r}")
    return lo, hi


def continuation(p: Params, Omega_range=(0.1, 100.0), start=None, branch: str = "lower",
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
    start : float, optional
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
        Capacity of the output.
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
    p = _check_params(p)
    lo, hi = _range(Omega_range)
    if direction not in ("up", "down"):
        raise ValueError(f"direction must be 'up' or 'down', got {direction!r}")
    W0 = (lo if direction == "up" else hi) if start is None else check_positive("start", start)
    if not lo <= W0 <= hi:
        raise ValueError(f"start must lie in Omega_range {Omega_range!r}, got {W0!r}")
    ds_min = check_positive("ds_min", ds_min)
    ds = check_positive("ds", ds)
    ds_max = check_positive("ds_max", ds_max)
    if not ds_min <= ds <= ds_max:
        raise ValueError(f"need ds_min <= ds <= ds_max, got {ds_min!r}, {ds!r}, {ds_max!r}")
    max_turn = check_positive("max_turn", max_turn)
    max_points = _check_int("max_points", max_points, 2)
    max_special = _check_int("max_special", max_special, 0)
    settings, c_settings = _settings(method, rtol, atol, tol, max_iter, steps_per_period,
                                     escape_factor, coordinates)
    guess, branch_used = _guesses(np.array([W0]), p, branch, y0)
    if not np.all(np.isfinite(guess)):
        raise ValueError(f"branch {branch!r} does not exist at start = {W0!r}")
    cs = ffi.new("zener_continuation_settings *")
    lib.zener_continuation_settings_default(cs)
    cs.Omega_min, cs.Omega_max, cs.ds, cs.ds_min, cs.ds_max = lo, hi, ds, ds_min, ds_max
    cs.max_turn = max_turn
    settings.update(Omega_range=(lo, hi), start=W0, branch=branch_used, direction=direction,
                    ds=ds, ds_min=ds_min, ds_max=ds_max, max_turn=max_turn)

    points = ffi.new("zener_branch_point[]", max_points)
    special = ffi.new("zener_special_point[]", max(max_special, 1))
    n_points, n_special = ffi.new("size_t *"), ffi.new("size_t *")
    c_params = _c_params(p)
    c_y0 = ffi.from_buffer("double[]", np.ascontiguousarray(guess[0]))
    start_time = time.perf_counter()
    rc = _run(lambda ctl: lib.zener_continue(c_params, c_settings, cs, W0, c_y0,
                                             1 if direction == "up" else -1, max_points, points,
                                             n_points, max_special, special, n_special, ctl),
              max_points, progress, cancel, "continuation")
    wall = time.perf_counter() - start_time

    pts = np.frombuffer(ffi.buffer(points), dtype=_BRANCH_POINT, count=n_points[0])
    sp = np.frombuffer(ffi.buffer(special), dtype=_SPECIAL, count=n_special[0])
    arrays = _orbit_arrays(pts["orbit"])
    specials = SpecialPoints(
        kind=np.array(SPECIAL_KINDS, dtype=object)[sp["kind"]].astype(str),
        index=sp["index"].astype(np.int64), located=sp["located"] != 0, s=sp["s"].copy(),
        Omega=sp["Omega"].copy(), X=sp["X"].copy(), Z=sp["Z"].copy(),
        mu=sp["mu_re"] + 1j * sp["mu_im"])
    return Branch(**arrays, s=pts["s"].copy(), dOmega_ds=pts["dOmega_ds"].copy(),
                  special=specials, status=STATUSES[rc] if 0 <= rc < len(STATUSES) else "unknown",
                  params=p, settings=settings, wall_time=wall)
