"""Python face of the C sweep engine: eq. 18 integrated by GSL, whole frequency grids at once.

The physics lives in the C core (``csrc/``); this module validates input,
hands NumPy buffers to ``zener._core`` (cffi, the GIL released for the call),
shows progress, turns Ctrl-C into a clean cancel, and wraps the results.
"""
from __future__ import annotations

import math
import os
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from ._core import ffi, lib
from .params import Params, check_finite, check_positive

__all__ = ["sweep", "simulate", "SweepResult", "TimeSeries", "METHODS", "COORDINATES",
           "STATUSES"]

METHODS = ("rkf45", "rkck", "rk8pd", "rk4", "rk2")
COORDINATES = {"absolute": lib.ZENER_ABSOLUTE, "relative": lib.ZENER_RELATIVE}
STATUSES = tuple(ffi.string(lib.zener_status_name(i)).decode()
                 for i in range(lib.ZENER_NO_MEMORY + 1))

_C_DEFAULTS = ffi.new("zener_settings *")
lib.zener_settings_default(_C_DEFAULTS)
T_END = _C_DEFAULTS.t_end            # paper: 600 units of nondimensional time
WINDOW = _C_DEFAULTS.window          # paper: the last 10 %
RTOL = _C_DEFAULTS.rtol
ATOL = _C_DEFAULTS.atol              # in units of X0
MAX_STEPS = _C_DEFAULTS.max_steps
ESCAPE_FACTOR = _C_DEFAULTS.escape_factor
SAMPLES_PER_PERIOD = 64              # simulate(): default sampling of the time series
PROGRESS_POLL_S = 0.1                # how often the waiting thread looks at the C counter

DIRECTIONS = (None, "up", "down")

_POINT_FIELDS = ("X", "Z", "X_h1", "beta_h1", "periods", "settling", "t_settled", "steps",
                 "status")
_POINT_DTYPE = np.dtype({
    "names": list(_POINT_FIELDS),
    "formats": [np.float64] * 7 + [np.dtype(f"i{ffi.sizeof('long')}"), np.intc],
    "offsets": [ffi.offsetof("zener_point", f) for f in _POINT_FIELDS],
    "itemsize": ffi.sizeof("zener_point"),
})


@dataclass(frozen=True)
class SweepResult:
    """Steady state of eq. 18 at each frequency of a sweep.

    Attributes
    ----------
    Omega : ndarray
        Frequency ratios, as given.
    X, Z : ndarray
        Peak ``|x|/X0`` and ``|z|/X0`` over the window, taken on the continuous
        (interpolated) solution; NaN where ``status`` is not ``"ok"``.
    X_h1, beta_h1 : ndarray
        Amplitude (over X0) and phase of the first harmonic of ``x`` over the
        whole forcing periods at the end of the window: ``x ~ X0 X_h1
        cos(Omega tau + beta_h1)``; NaN if the window holds less than one period.
    periods : ndarray
        Forcing periods the window holds (the paper's 60 time units hold less
        than one at Omega = 0.1).
    settling : ndarray
        ``|P1 - P2| / P2`` with P1, P2 the peak ``|x|`` in the first and second
        half of the window: near 0 once the transient has died out.
    t_settled : ndarray
        With ``settle``: time each point needed until its period-to-period change
        fell below the tolerance (NaN if it never did: the fixed window was used).
    steps : ndarray
        Accepted integrator steps per point.
    status : ndarray of str
        ``"ok"``, ``"escaped"`` (thrown past the softening barrier),
        ``"max_steps"``, ``"failed"`` (GSL error), ``"bad_input"``,
        ``"cancelled"``, ``"no_memory"``.
    params : Params
    settings : dict
        Every integration setting used (t_end, window, method, tolerances, ...).
    wall_time : float
        Seconds the sweep took.
    """

    Omega: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    X_h1: np.ndarray
    beta_h1: np.ndarray
    periods: np.ndarray
    settling: np.ndarray
    t_settled: np.ndarray
    steps: np.ndarray
    status: np.ndarray
    params: Params
    settings: dict = field(repr=False)
    wall_time: float = 0.0

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the points whose results are valid."""
        return self.status == "ok"

    def counts(self) -> dict:
        """Number of points per status, in the order of ``STATUSES``."""
        return {s: int(np.count_nonzero(self.status == s)) for s in STATUSES
                if np.any(self.status == s)}

    def summary(self) -> str:
        """One line: points per status, total steps, wall time."""
        parts = ", ".join(f"{n} {s}" for s, n in self.counts().items())
        return (f"{len(self.Omega)} points: {parts}; {int(self.steps.sum())} steps; "
                f"{self.wall_time:.2f} s")

    def to_csv(self, path) -> None:
        """Write one row per frequency, with status, and the settings as ``#`` comments.

        The file appears only when complete (written beside it, then renamed).
        """
        p = self.params
        header = [f"zener sweep: N={p.N!r} xi0={p.xi0!r} gamma={p.gamma!r} X0={p.X0!r}",
                  " ".join(f"{k}={v!r}" for k, v in self.settings.items()),
                  "X, Z: peak |x|/X0, |z|/X0 over the window; X_h1, beta_h1: first harmonic of x",
                  ",".join(("Omega",) + _POINT_FIELDS)]
        tmp = f"{os.fspath(path)}.part"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write("\n".join("# " + h for h in header[:-1]) + "\n" + header[-1] + "\n")
            for i in range(len(self.Omega)):
                nums = [self.Omega[i], self.X[i], self.Z[i], self.X_h1[i], self.beta_h1[i],
                        self.periods[i], self.settling[i], self.t_settled[i]]
                f.write(",".join(f"{v:.17g}" for v in nums) +
                        f",{int(self.steps[i])},{self.status[i]}\n")
        os.replace(tmp, path)


@dataclass(frozen=True)
class TimeSeries:
    """One frequency's solution sampled in time (lengths in the unit of X0).

    Attributes
    ----------
    t : ndarray
        Nondimensional time ``tau``.
    x, z, x1, x0 : ndarray
        Mass displacement, relative displacement ``z = x - x0``, the internal
        coordinate ``x1`` between damper and second spring (eqs. 2, 12, 29),
        and the base motion ``X0 cos(Omega tau)``.  NaN after a failure.
    X, Z : float
        Steady-state peaks over the window, as in :class:`SweepResult`.
    status : str
    steps : int
    """

    Omega: float
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    x1: np.ndarray
    x0: np.ndarray
    X: float
    Z: float
    status: str
    steps: int


def _check_omega(Omega) -> np.ndarray:
    try:
        W = np.array(Omega, dtype=np.float64, ndmin=1)
    except (TypeError, ValueError):
        raise ValueError(f"Omega must be an array of real numbers, got {Omega!r}") from None
    if W.ndim != 1:
        raise ValueError(f"Omega must be a scalar or 1-D array, got shape {W.shape}")
    if W.size == 0:
        raise ValueError("Omega must hold at least one frequency, got an empty array")
    bad = ~(np.isfinite(W) & (W > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"Omega must be finite and > 0, got Omega[{i}] = {W[i]!r}")
    return np.ascontiguousarray(W)


def _settings(t_end, window, method, rtol, atol, h0, max_steps, escape_factor, coordinates,
              settle=None):
    """Validated settings as (dict for the result, filled zener_settings)."""
    t_end = check_positive("t_end", t_end)
    window = check_finite("window", window)
    if not 0.0 < window <= 1.0:
        raise ValueError(f"window must be in (0, 1], got {window!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    rtol = check_positive("rtol", rtol)
    atol = check_positive("atol", atol)
    h0 = 0.0 if h0 is None else check_positive("h0", h0)
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) \
            or max_steps <= 0:
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    escape_factor = check_finite("escape_factor", escape_factor)
    if escape_factor <= 1.0:
        raise ValueError(f"escape_factor must be > 1, got {escape_factor!r}")
    if coordinates not in COORDINATES:
        raise ValueError(f"coordinates must be one of {', '.join(COORDINATES)}; "
                         f"got {coordinates!r}")
    settle = 0.0 if settle is None else check_positive("settle", settle)
    c = ffi.new("zener_settings *")
    lib.zener_settings_default(c)
    c.settle_tol = settle
    c.t_end, c.window, c.method = t_end, window, METHODS.index(method)
    c.rtol, c.atol, c.h0, c.max_steps = rtol, atol, h0, int(max_steps)
    c.escape_factor, c.coordinates = escape_factor, COORDINATES[coordinates]
    settings = dict(t_end=t_end, window=window, method=method, rtol=rtol, atol=atol,
                    h0=None if h0 == 0.0 else h0, max_steps=int(max_steps),
                    escape_factor=escape_factor, coordinates=coordinates,
                    settle=None if settle == 0.0 else settle)
    return settings, c


def _check_params(p) -> Params:
    if not isinstance(p, Params):
        raise ValueError(f"p must be a zener.Params, got {type(p).__name__}")
    return p


def _c_params(p: Params):
    c = ffi.new("zener_params *")
    c.N, c.xi0, c.gamma, c.X0 = p.N, p.xi0, p.gamma, p.X0
    return c


def _c_initial_state(y0):
    if y0 is None:
        return ffi.NULL, None
    v = np.array(y0, dtype=np.float64).ravel()
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"y0 must be three finite numbers (z, z', z'') at tau = 0, got {y0!r}")
    return ffi.from_buffer("double[]", v), tuple(float(a) for a in v)


def _check_threads(threads) -> int:
    if threads is None:
        return 0  # the C core takes every online core
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
    return int(threads)


def _run(call, total: int, progress: bool, cancel, desc: str) -> int:
    """Run ``call(zener_progress *)`` in a thread (the GIL is released inside
    the C call) while this thread shows progress and watches for Ctrl-C.

    On KeyboardInterrupt the C core is told to stop, which it does within about
    a thousand steps; the worker is joined, then the interrupt re-raised.
    ``cancel`` (a ``threading.Event``) stops it the same way without raising.
    """
    ctl = ffi.new("zener_progress *")
    outcome = {}

    def work():
        outcome["rc"] = call(ctl)

    worker = threading.Thread(target=work, name="zener-sweep", daemon=True)
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=total, desc=desc, unit="pt", leave=False)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(PROGRESS_POLL_S)
            if cancel is not None and cancel.is_set():
                ctl.cancel = 1
            if bar is not None:
                bar.update(ctl.done - bar.n)
    except BaseException:
        ctl.cancel = 1
        worker.join()
        raise
    finally:
        if bar is not None:
            bar.close()
    return outcome["rc"]


def sweep(Omega, p: Params, t_end: float = T_END, window: float = WINDOW,
          method: str = "rkf45", rtol: float = RTOL, atol: float = ATOL, h0=None,
          max_steps: int = MAX_STEPS, y0=None, coordinates: str = "absolute",
          escape_factor: float = ESCAPE_FACTOR, direction=None, settle=None, threads=None,
          progress: bool = False, cancel=None) -> SweepResult:
    """Integrate eq. 18 from rest at every frequency and read off the steady state.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0), 1-D.
    p : Params
        Isolator parameters.
    t_end : float, optional
        Nondimensional integration time (paper: 600).
    window : float, optional
        Fraction of ``t_end``, at the end, over which the steady state is read
        (paper: 0.1).
    method : {"rkf45", "rkck", "rk8pd", "rk4", "rk2"}, optional
        GSL explicit stepper (paper: rkf45).
    rtol, atol : float, optional
        Step-control tolerances; ``atol`` is in units of X0.
    h0 : float, optional
        First step; default ``min(0.01, 0.01 T)`` with ``T = 2 pi / Omega``.
    max_steps : int, optional
        Step budget per point; a point that exhausts it has status ``"max_steps"``.
    y0 : sequence of 3 floats, optional
        ``(z, z', z'')`` at ``tau = 0`` in length units, the same for every
        frequency.  Default: the physical rest state of eqs. 11-12 (no spring
        stretched, mass at rest relative to the base), ``z = z' = 0`` and
        ``z'' = X0 Omega^2``.
    coordinates : {"absolute", "relative"}, optional
        State carried by the integrator: ``(x, x', x'')`` (default; keeps the
        small ``|x|`` above resonance accurate) or ``(z, z', z'')`` as eq. 18 is
        printed (``x = z + x0`` then loses digits to cancellation).
    escape_factor : float, optional
        For ``gamma < 0`` a point has escaped once ``|z|/X0`` passes
        ``escape_factor * sqrt((N + 1) / (-gamma X0^2))``, beyond the softening
        barrier of the stiffest (damper-blocked) spring.
    direction : {None, "up", "down"}, optional
        None (default): every frequency starts from rest, independently and in
        parallel.  "up" / "down": a slow experimental sweep in ascending /
        descending Omega, each frequency starting from the previous one's end
        state with the base motion's phase continued (after a point that is not
        ok, the next starts from rest).  Shows the jump-up and jump-down
        frequencies of the hysteresis region; runs on one thread.
    settle : float, optional
        Opt-in early steady state: stop a point once its state changes by less
        than ``settle`` (relative) from one forcing period to the next, twice
        running, then read the steady state over 4 periods (``t_settled`` says
        when).  Default None: the paper's fixed ``t_end`` and ``window``.
    threads : int, optional
        Worker threads; default all online cores.  Results do not depend on it.
    progress : bool, optional
        Show a tqdm progress bar.
    cancel : threading.Event, optional
        Setting it stops the sweep; unfinished points get status ``"cancelled"``.

    Returns
    -------
    SweepResult

    Raises
    ------
    ValueError
        For any bad argument, naming it and its value, before anything runs.
    KeyboardInterrupt
        On Ctrl-C, after the C core has stopped (within about a thousand steps).

    References
    ----------
    Eqs. 11-12 (initial state) and 18 (the ODE) of the source paper; Section 7
    (600 time units, last 10 %, rkf45).
    """
    W = _check_omega(Omega)
    p = _check_params(p)
    settings, c_settings = _settings(t_end, window, method, rtol, atol, h0, max_steps,
                                     escape_factor, coordinates, settle)
    c_y0, y0_used = _c_initial_state(y0)
    n_threads = _check_threads(threads)
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be None, 'up' or 'down'; got {direction!r}")
    settings.update(y0=y0_used, direction=direction, threads=threads)
    c_params = _c_params(p)
    points = ffi.new("zener_point[]", len(W))
    order = np.arange(len(W)) if direction is None else np.argsort(W, kind="stable")
    if direction == "down":
        order = order[::-1]
    W_run = np.ascontiguousarray(W[order])
    c_W = ffi.from_buffer("double[]", W_run)
    if direction is None:
        def call(ctl):
            return lib.zener_sweep(c_params, c_settings, len(W), c_W, c_y0, n_threads, points, ctl)
    else:
        def call(ctl):
            return lib.zener_sweep_sequential(c_params, c_settings, len(W), c_W, c_y0, points, ctl)

    start = time.perf_counter()
    _run(call, len(W), progress, cancel, "sweep" if direction is None else f"sweep {direction}")
    wall = time.perf_counter() - start

    rec = np.empty(len(W), dtype=_POINT_DTYPE)
    rec[order] = np.frombuffer(ffi.buffer(points), dtype=_POINT_DTYPE)
    status = np.array(STATUSES + ("unknown",), dtype=object)[
        np.clip(rec["status"], 0, len(STATUSES))].astype(str)
    return SweepResult(Omega=W, X=rec["X"], Z=rec["Z"], X_h1=rec["X_h1"],
                       beta_h1=rec["beta_h1"], periods=rec["periods"],
                       settling=rec["settling"], t_settled=rec["t_settled"],
                       steps=rec["steps"].astype(np.int64),
                       status=status, params=p, settings=settings, wall_time=wall)


def simulate(Omega: float, p: Params, t_end: float = T_END, t=None,
             samples_per_period: int = SAMPLES_PER_PERIOD, window: float = WINDOW,
             method: str = "rkf45", rtol: float = RTOL, atol: float = ATOL, h0=None,
             max_steps: int = MAX_STEPS, y0=None, coordinates: str = "absolute",
             escape_factor: float = ESCAPE_FACTOR) -> TimeSeries:
    """Integrate eq. 18 at one frequency and return the sampled time series.

    Parameters
    ----------
    Omega : float
        Frequency ratio (> 0).
    p : Params
    t_end : float, optional
        Nondimensional end time.
    t : array_like, optional
        Ascending sample times in ``[0, t_end]``.  Default: ``samples_per_period``
        per forcing period over ``[0, t_end]``.
    samples_per_period : int, optional
        Sampling density when ``t`` is not given.
    window, method, rtol, atol, h0, max_steps, y0, coordinates, escape_factor
        As in :func:`sweep`.

    Returns
    -------
    TimeSeries
        Samples are read off the interpolant of each accepted step (quintic
        Hermite in the state), so they do not perturb the step sequence: the
        peaks ``X``, ``Z`` equal those of :func:`sweep` at the same settings.

    References
    ----------
    Eqs. 2 and 11-12 (x1), 18 (the ODE) of the source paper.
    """
    W = check_positive("Omega", Omega)
    p = _check_params(p)
    _, c_settings = _settings(t_end, window, method, rtol, atol, h0, max_steps, escape_factor,
                              coordinates)
    c_y0, _ = _c_initial_state(y0)
    if t is None:
        if isinstance(samples_per_period, bool) or not isinstance(samples_per_period,
                                                                  (int, np.integer)) \
                or samples_per_period < 2:
            raise ValueError(f"samples_per_period must be an integer >= 2, "
                             f"got {samples_per_period!r}")
        n = max(2, int(math.ceil(t_end * W / (2 * math.pi) * samples_per_period)) + 1)
        ts = np.linspace(0.0, float(t_end), n)
    else:
        ts = np.array(t, dtype=np.float64, ndmin=1)
        if ts.ndim != 1 or ts.size == 0 or not np.all(np.isfinite(ts)) \
                or ts[0] < 0 or ts[-1] > t_end or np.any(np.diff(ts) < 0):
            raise ValueError(f"t must be a non-empty ascending array in [0, t_end={t_end!r}]")
        ts = np.ascontiguousarray(ts)
    x, z, x1 = (np.empty_like(ts) for _ in range(3))
    out = ffi.new("zener_point *")
    c_params = _c_params(p)
    buf = [ffi.from_buffer("double[]", a) for a in (ts, x, z, x1)]
    _run(lambda ctl: lib.zener_simulate(c_params, c_settings, W, c_y0, len(ts), *buf, out,
                                        ctl),
         1, False, None, "simulate")
    X0 = p.X0
    return TimeSeries(Omega=W, t=ts, x=X0 * x, z=X0 * z, x1=X0 * x1,
                      x0=X0 * np.cos(W * ts), X=out.X, Z=out.Z,
                      status=STATUSES[out.status], steps=int(out.steps))
