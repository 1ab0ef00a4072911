"""Many starts at one frequency, classified by where they go: the C core's ensemble kernel.

Each start is integrated by the native kernel (``csrc/ensemble.c``) until it escapes over
the softening barrier or its stroboscopic map (the state once per forcing period) recurs
with some period k; the starts are shared over threads with the GIL released, and Ctrl-C
stops them within a step.  This module builds the starts of a plane of initial states
(:func:`rest_plane_starts`), checks the arguments, runs the kernel (:func:`run_starts`) and
wraps its records (:class:`StartResults`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .._base import checks, params
from .._base.params import Params
from . import binding
from .binding import ffi, lib

__all__ = [
    "rest_plane_starts",
    "run_starts",
    "StartResults",
    "STATUSES",
    "METHODS",
    "MAX_PERIODS",
    "MAX_PERIOD",
    "PERIOD_MAX",
    "RECURRENCE_TOL",
    "CONFIRM",
    "RTOL",
    "ATOL",
    "MAX_STEPS",
    "ESCAPE_FACTOR",
]

#: What a start can end as (the engine's status names, zener_status_name): "ok" (settled
#: onto a period-k recurrence of the stroboscopic map), "escaped", "unsettled" (max_periods
#: used up with no recurrence), "max_steps", "failed", "cancelled".
STATUSES = ("ok", "escaped", "unsettled", "max_steps", "failed", "cancelled")
#: The steppers an ensemble takes: the native ones (the kernel's own loop).
METHODS = binding.NATIVE_METHODS
_D = binding.ENSEMBLE_DEFAULTS
METHOD = binding.METHODS[_D.method]  # dop853: the fastest native explicit stepper
MAX_PERIODS = int(_D.max_periods)
MAX_PERIOD = int(_D.max_period)
PERIOD_MAX = binding.ENSEMBLE_PERIOD_MAX
RECURRENCE_TOL = float(_D.recurrence_tol)
CONFIRM = int(_D.confirm)
RTOL = float(_D.rtol)
ATOL = float(_D.atol)  # in units of X0
MAX_STEPS = int(_D.max_steps)
ESCAPE_FACTOR = float(_D.escape_factor)
#: Bytes per start (the C record, the orbit buffer at PERIOD_MAX, the result's arrays), for
#: the memory check before any work.
START_BYTES = 2 * binding.START.itemsize + 2 * 8 * 3 * PERIOD_MAX + 256


@dataclass(frozen=True)
class StartResults(binding.StatusMask):
    """The fate of each start of :func:`run_starts` (arrays over the starts, in order).

    Attributes
    ----------
    Omega, params, phase
        The frequency, the isolator and the forcing phase the starts were taken at.
    starts : ndarray, shape (n, 3)
        ``(z, z', z'')`` of each start at ``tau0 = phase / Omega``, length units, as given.
    status : ndarray of str, shape (n,)
        One of :data:`STATUSES`.
    period : ndarray of int, shape (n,)
        k of the recurrence (1: a T-periodic attractor), 0 unless ``"ok"``.
    section : ndarray, shape (n, 3)
        The last section point reached (the state at ``tau0 + m T``), length units; NaN
        unless ``"ok"`` or ``"unsettled"``.
    orbit : ndarray, shape (n, max_period, 3)
        For ``"ok"``, the attractor's k section points: row j the one at ``tau0 + m T``
        with ``m = j`` modulo k (rows k and on NaN); NaN otherwise.
    t_escape : ndarray, shape (n,)
        Time from the start to the step that passed the escape bound (NaN if none).
    t_settled : ndarray, shape (n,)
        Time from the start to the first section of the recurrence that settled it (NaN
        if none).
    periods : ndarray of int, shape (n,)
        Forcing periods (sections) each start was followed for.
    steps : ndarray of int, shape (n,)
        Accepted steps.
    settings : dict
        Every argument as used.
    wall_time : float
        Seconds the call took.
    """

    Omega: float
    params: Params
    phase: float
    starts: np.ndarray
    status: np.ndarray
    period: np.ndarray
    section: np.ndarray
    orbit: np.ndarray
    t_escape: np.ndarray
    t_settled: np.ndarray
    periods: np.ndarray
    steps: np.ndarray
    settings: dict = field(default_factory=dict)
    wall_time: float = float("nan")

    def __len__(self) -> int:
        return len(self.status)


def rest_plane_starts(Omega: float, p: Params, x, v, phase: float = 0.0) -> np.ndarray:
    """Starts in the plane of the mass's displacement and velocity, the rest at rest.

    The states ``(z, z', z'')`` (length units, as ``zener_solve``'s ``y0``) of starts with
    the mass displaced by ``x`` and moving at ``v`` relative to the base (``z = x - x0``,
    ``z' = x' - x0'``; the mass's absolute state is ``x0 + z``), taken at ``tau0 = phase /
    Omega``, where the base is at ``x0 = X0 cos(phase)``, and every other part of the
    model at the rest the engine's rest start defines.

    Eqs. 11-12 in nondimensional time, lengths kept,

    ``z'' = -z - gamma z^3 - 2 xi0 (z' - z1') - x0''``,  ``2 xi0 (z' - z1') = N z1``,

    with ``z1 = x1 - x0``, ``x1`` the end of the damper at the second spring.  That
    point's rest: the second spring unstretched, ``z1 = 0``; eq. 12 then gives
    ``z1' = z'``, the damper moving with the mass (``x1' = x'``, carrying no force), and
    eq. 11 leaves

    ``z'' = -z - gamma z^3 - x0''(tau0)``,  ``x0''(tau0) = -X0 Omega^2 cos(phase)``.

    At ``x = v = 0`` this is ``z = z' = 0``, ``z'' = X0 Omega^2 cos(phase)``: at phase 0
    the engine's rest start (``zener_initial_state`` with ``y0`` NULL; the same bits when
    X0 is a power of 2, since the core divides by X0).

    Parameters
    ----------
    Omega : float
        Frequency ratio (finite, > 0, at most the C core's bound).
    p : Params
        Isolator parameters.
    x, v : array_like
        The mass's displacement and velocity relative to the base, in units of X0 (and of
        X0 per unit of nondimensional time ``tau``); broadcast together, finite.
    phase : float, optional
        The forcing phase at the start (radians).

    Returns
    -------
    ndarray, shape (n, 3)
        One start per element of the broadcast ``x`` and ``v`` (in C order).

    References
    ----------
    Eqs. 11-12 (the two-degree-of-freedom model in relative coordinates) and 18 of the
    source paper.
    """
    W = binding.frequency("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    xs = checks.real_array("x", x)
    vs = checks.real_array("v", v)
    for name, a in (("x", xs), ("v", vs)):
        if not np.all(np.isfinite(a)):
            bad = a[~np.isfinite(a)].flat[0]
            raise ValueError(f"{name} must be finite, got {bad!r}")
    try:
        xs, vs = np.broadcast_arrays(xs, vs)
    except ValueError:
        raise ValueError(
            f"x and v must broadcast together, got shapes {xs.shape} and {vs.shape}"
        ) from None
    z = p.X0 * xs.ravel()
    dz = p.X0 * vs.ravel()
    ddz = -z - p.gamma * z**3 + p.X0 * (W * W) * np.cos(phase)
    return np.stack([z, dz, ddz], axis=-1)


def _starts(starts) -> np.ndarray:
    """``starts`` as a C-contiguous (n, 3) float array of finite states, or ValueError."""
    a = checks.real_array("starts", starts, "an (n, 3) array of states (z, z', z'')")
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(
            f"starts must be an (n, 3) array of states (z, z', z''), got shape {a.shape}"
        )
    bad = ~np.all(np.isfinite(a), axis=1)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"starts must be finite, got starts[{i}] = {a[i].tolist()!r}")
    checks.memory("starts", a.shape[0], START_BYTES, "starts")
    return np.ascontiguousarray(a, dtype=np.float64)


def run_starts(
    Omega: float,
    p: Params,
    starts,
    phase: float = 0.0,
    *,
    max_periods: int = MAX_PERIODS,
    max_period: int = MAX_PERIOD,
    recurrence_tol: float = RECURRENCE_TOL,
    confirm: int = CONFIRM,
    method: str = METHOD,
    rtol: float = RTOL,
    atol: float = ATOL,
    max_steps: int = MAX_STEPS,
    escape_factor: float = ESCAPE_FACTOR,
    coordinates: str = "absolute",
    threads=None,
    progress: bool = False,
    cancel=None,
) -> StartResults:
    """Integrate each start and stop it at escape or once its stroboscopic map recurs.

    Each start (a row of ``starts``, ``(z, z', z'')`` in length units) is taken at ``tau0 =
    phase / Omega`` (the forcing stays ``x0 = X0 cos(Omega tau)``) and integrated with eq. 18
    by the C core's native kernel until

    - it escapes: ``|z|/X0`` passes the engine's escape bound (``escape_factor`` times the
      barrier of the damper-blocked spring, as :func:`zener.sweep`'s), ``"escaped"`` with
      ``t_escape``; or
    - its section (the state at ``tau0 + m T``, ``T = 2 pi / Omega``, stepped onto exactly)
      recurs: the smallest ``k <= max_period`` whose section k periods back is within
      ``recurrence_tol`` (the engine's section measure: the largest change of ``(z, z' /
      Omega, z'' / Omega^2)`` relative to their size), the sections in between distinct from
      it (changes above ``sqrt(recurrence_tol)``), the same k ``confirm`` sections in a row:
      ``"ok"``, period k, the k section points in ``orbit``; or
    - a budget runs out: ``max_periods`` periods (``"unsettled"``, never merged with the
      others) or ``max_steps`` steps (``"max_steps"``).

    A recurrence bounds the change over k periods, not the distance from the attractor: a
    transient that shrinks by rho per period is still about ``recurrence_tol / (1 - rho^k)``
    from it.

    Parameters
    ----------
    Omega : float
        Frequency ratio (finite, > 0, at most the C core's bound).
    p : Params
        Isolator parameters.
    starts : array_like, shape (n, 3)
        The starts' ``(z, z', z'')`` at ``tau0``, length units, finite (see
        :func:`rest_plane_starts`).
    phase : float, optional
        The forcing phase at the start (radians, finite): ``tau0 = phase / Omega``.
    max_periods : int, optional
        Forcing periods a start is followed at most (>= 1).
    max_period : int, optional
        Longest recurrence looked for, 1 .. :data:`PERIOD_MAX`.
    recurrence_tol : float, optional
        In (0, 1).
    confirm : int, optional
        Recurrences of the same k in a row that settle a start (>= 1).
    method : str, optional
        A native stepper, one of :data:`METHODS`; default dop853, the fastest explicit one
        (rodas5p, implicit, for stiff points: ``alpha / Omega`` large, ``alpha = N / (2
        xi0)``).
    rtol, atol : float, optional
        Step-control tolerances (``atol`` in units of X0).
    max_steps : int, optional
        Step budget per start.
    escape_factor : float, optional
        As :func:`zener.sweep`'s (> 1).
    coordinates : {"absolute", "relative"}, optional
        The state the integrator carries, as :func:`zener.sweep`'s.
    threads : int, optional
        Worker threads; default all online cores.  Results do not depend on it (bitwise).
    progress : bool, optional
        Show a tqdm progress bar (starts done).
    cancel : threading.Event, optional
        Setting it stops the work within a step; unfinished starts get ``"cancelled"``.

    Returns
    -------
    StartResults

    Raises
    ------
    ValueError
        For any bad argument, naming it and its value, before anything runs.
    KeyboardInterrupt
        On Ctrl-C, once the C core has stopped (within a step of each thread).

    References
    ----------
    Eqs. 11-12 (the starts) and 18 (the ODE) of the source paper.
    """
    W = binding.frequency("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    if not np.isfinite(phase / W):
        raise ValueError(f"phase / Omega must be finite, got phase = {phase!r}, Omega = {W!r}")
    y = _starts(starts)
    settings, c_settings = binding.ensemble_settings(
        method,
        rtol,
        atol,
        max_periods,
        max_period,
        recurrence_tol,
        confirm,
        max_steps,
        escape_factor,
        coordinates,
    )
    n_threads = checks.threads(threads, binding.C_INT_MAX)
    progress = checks.progress(progress)
    cancel = checks.event("cancel", cancel)
    settings.update(phase=phase, threads=threads)
    n, P = y.shape[0], settings["max_period"]
    c_params = binding.c_params(p)
    out = ffi.new("zener_start[]", max(n, 1))
    orbit = np.full((n, P, 3), np.nan)
    c_starts = ffi.from_buffer("double[]", y)
    c_orbit = ffi.from_buffer("double[]", orbit) if n else ffi.NULL

    def call(ctl):
        return lib.zener_ensemble(
            c_params, c_settings, W, phase, n, c_starts, n_threads, out, c_orbit, ctl
        )

    start = time.perf_counter()
    binding.run(call, n, progress, cancel, "ensemble")
    wall = time.perf_counter() - start
    rec = binding.records(out, binding.START, n)
    return StartResults(
        Omega=W,
        params=p,
        phase=phase,
        starts=y.copy(),
        status=binding.status_names(rec["status"]),
        period=rec["period"].astype(np.int64),
        section=rec["section"].copy(),
        orbit=orbit,
        t_escape=rec["t_escape"].copy(),
        t_settled=rec["t_settled"].copy(),
        periods=rec["periods"].astype(np.int64),
        steps=rec["steps"].astype(np.int64),
        settings=settings,
        wall_time=wall,
    )
