"""Python face of the C sweep engine: eq. 18 integrated by GSL, whole frequency grids at once.

The physics lives in the C core (``csrc/``) and its Python side in
:mod:`zener._solvers.binding`; this module checks the arguments, runs the sweep with
progress and Ctrl-C, and wraps the results.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._base import checks, params
from .._base.params import Params
from .._output.files import write_table
from .._output.tables import Tables
from . import binding
from .binding import COORDINATES, METHODS, STATUS_MESSAGES, STATUSES, ffi, lib

__all__ = [
    "sweep",
    "simulate",
    "auto_method",
    "SweepResult",
    "TimeSeries",
    "METHODS",
    "AUTO_STIFFNESS",
    "COORDINATES",
    "STATUSES",
    "DIRECTIONS",
    "MAX_SAMPLES",
    "SAMPLE_BYTES",
    "OMEGA_MAX",
    "T_END",
    "WINDOW",
    "RTOL",
    "ATOL",
    "MAX_STEPS",
    "ESCAPE_FACTOR",
    "SAMPLES_PER_PERIOD",
    "STATUS_MESSAGES",
    "UNSETTLED",
    "UNSETTLED_PERIODS",
    "UNSETTLED_ADVICE",
    "unsettled",
]

T_END = binding.SWEEP_DEFAULTS.t_end  # paper: 600 units of nondimensional time
WINDOW = binding.SWEEP_DEFAULTS.window  # paper: the last 10 %
RTOL = binding.SWEEP_DEFAULTS.rtol
ATOL = binding.SWEEP_DEFAULTS.atol  # in units of X0
MAX_STEPS = binding.SWEEP_DEFAULTS.max_steps
ESCAPE_FACTOR = binding.SWEEP_DEFAULTS.escape_factor
OMEGA_MAX = binding.OMEGA_MAX  # the C core's largest frequency ratio
#: method="auto" takes rodas5p where alpha / Omega exceeds this, else dop853.
AUTO_STIFFNESS = binding.AUTO_STIFFNESS
SAMPLES_PER_PERIOD = 64  # simulate(): default sampling of the time series
#: simulate(): most samples of one time series (each of t, x, z, x1, x0 is an array this long:
#: 80 MB each at the limit; the default sampling reaches it at Omega ~ 1600 with t_end = 600,
#: and at Omega = 1e5 would ask for 6.1e8).
MAX_SAMPLES = 10_000_000
#: simulate(): bytes per sample (t, x, z, x1 and the scaled copies, x0: ten float64 at most
#: alive at once), for the memory check (checks.memory) beside MAX_SAMPLES.
SAMPLE_BYTES = 80

#: Sweep order: every point from rest (None), or a slow sweep up or down in Omega.
DIRECTIONS = (None,) + binding.DIRECTIONS

#: A point is flagged ``unsettled`` where its settling estimate, ``settling * max(1, X / Z)``,
#: exceeds this.  Measured: settled points sit at 1e-6 and below (Fig. 18 (a) at the paper's
#: settings: at most 2.8e-7, its integration error), and a point flagged is off the periodic
#: orbit by about the estimate or more (docs/guide.md, "settling").
UNSETTLED = 1e-4
#: ... judged only where the window holds at least this many forcing periods (each half a
#: whole period): with fewer, the halves' peaks are of different phases of one cycle.
UNSETTLED_PERIODS = 2.0
#: What the summary says of unsettled points.
UNSETTLED_ADVICE = (
    f"ok, but the peak |x| still changed by more than {UNSETTLED:g} across the window (settling, "
    "scaled to the smaller of X and Z): the transient has not died out and X, Z can be off by "
    "several times that; integrate longer (t_end), stop at a steady state (settle=1e-8), or "
    "solve the periodic orbit itself (zener.periodic.solve); with a loose rtol the "
    "integration's own error shows here too"
)


def unsettled(settling, periods, status, X, Z) -> np.ndarray:
    """Boolean mask: ``ok`` points whose window holds at least :data:`UNSETTLED_PERIODS`
    periods and whose ``settling * max(1, X / Z)`` exceeds :data:`UNSETTLED`.

    ``settling`` compares peaks of ``|x|``; the same transient weighs ``X / Z`` times more
    in ``Z`` where ``Z < X`` (below resonance), hence the scaling.
    """
    s, X, Z = (np.asarray(a, dtype=np.float64) for a in (settling, X, Z))
    with np.errstate(divide="ignore", invalid="ignore"):
        estimate = s * np.maximum(1.0, X / Z)
    judged = (np.asarray(status) == "ok") & (np.asarray(periods) >= UNSETTLED_PERIODS)
    # NaN > UNSETTLED is False; Z = 0 with settling > 0 gives inf, flagged
    return judged & (estimate > UNSETTLED)


_POINT_FIELDS: tuple[str, ...] = (
    binding.POINT.names or ()
)  # per-point results, in the C struct's (and the CSV's) order


@dataclass(frozen=True)
class SweepResult(binding.StatusMask, Tables):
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
    unsettled : ndarray of bool
        Property (derived from settling, periods, status, X and Z, not stored): ``ok``
        points whose ``settling * max(1, X / Z)`` exceeds :data:`UNSETTLED` (1e-4), where
        the window holds at least :data:`UNSETTLED_PERIODS` (2) periods (below that
        settling is not judged and the flag is False): the transient has not died out,
        X and Z are kept but may be off the steady state by several times the estimate.
        :meth:`summary` counts them.
    t_settled : ndarray
        With ``settle``: time each point needed until its period-to-period change
        fell below the tolerance (NaN if it never did: the fixed window was used).
    steps : ndarray
        Accepted integrator steps per point.
    status : ndarray of str
        ``"ok"``, ``"escaped"`` (thrown past the softening barrier, or the
        solution became non-finite), ``"max_steps"``, ``"failed"`` (GSL error),
        ``"bad_input"``, ``"cancelled"``, ``"no_memory"``, ``"unresolved"``
        (integrated, but the peak X is below 100 atol: the tolerance cannot
        resolve it; amplitudes NaN).
    params : Params
    settings : dict
        Every integration setting used (t_end, window, method, tolerances, ...).
    wall_time : float
        Seconds the sweep took.
    method : ndarray of str
        The stepper each point was integrated with: ``settings["method"]``, or with
        ``"auto"`` the one it chose there (:func:`auto_method`).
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
    method: np.ndarray | None = field(default=None, repr=False)

    @property
    def unsettled(self) -> np.ndarray:
        """``ok`` points that had not settled in the window (:func:`unsettled`)."""
        return unsettled(self.settling, self.periods, self.status, self.X, self.Z)

    def advice(self) -> list:
        """One line per status other than ``"ok"`` present, and one for the unsettled
        points if any: what it means, what to try."""
        n = int(np.count_nonzero(self.unsettled))
        return super().advice() + ([f"unsettled ({n}): {UNSETTLED_ADVICE}"] if n else [])

    def summary(self) -> str:
        """Points per status (and how many ``ok`` ones are unsettled), total steps, wall
        time; then, for each status other than ``"ok"`` present, and for the unsettled
        points, a line saying what it means and what to try."""
        n = int(np.count_nonzero(self.unsettled))
        parts = ", ".join(
            f"{k} {s}" + (f" ({n} unsettled)" if s == "ok" and n else "")
            for s, k in self.counts().items()
        )
        head = (
            f"{len(self.Omega)} points: {parts}; {int(self.steps.sum())} steps; "
            f"{self.wall_time:.2f} s"
        )
        return "\n".join([head] + ["  " + line for line in self.advice()])

    def _frame(self):
        columns = {name: np.asarray(getattr(self, name)) for name in _POINT_FIELDS + ("method",)}
        columns["unsettled"] = self.unsettled
        return "Omega", self.Omega, columns, {}, {}

    def to_csv(self, path) -> None:
        """Write one row per frequency, with status (and, last, ``unsettled`` as 0 or 1), and
        the settings as ``#`` comments.

        The write is atomic (:func:`zener._output.files.atomic_file`): a temporary
        file in the target's directory, renamed onto ``path`` once complete and
        removed on any failure or interrupt, so ``path`` is either the complete
        CSV or as it was before.  ValueError, naming ``path``, if it is empty, a
        directory, or its directory does not exist or cannot be written.
        """
        p = self.params
        comments = [
            f"zener sweep: N={p.N!r} xi0={p.xi0!r} gamma={p.gamma!r} X0={p.X0!r}",
            " ".join(f"{k}={v!r}" for k, v in self.settings.items()),
            "X, Z: peak |x|/X0, |z|/X0 over the window; X_h1, beta_h1: first harmonic of x",
            f"unsettled: 1 where ok but settling * max(1, X/Z) > {UNSETTLED:g} (not settled)",
        ]
        columns = {
            name: np.asarray(getattr(self, name))
            for name in ("Omega",) + _POINT_FIELDS + ("method",)
        }
        columns["unsettled"] = self.unsettled.astype(np.int8)
        write_table(path, comments, columns)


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


def sweep(
    Omega,
    p: Params,
    t_end: float = T_END,
    window: float = WINDOW,
    method: str = "rkf45",
    rtol: float = RTOL,
    atol: float = ATOL,
    h0=None,
    max_steps: int = MAX_STEPS,
    y0=None,
    coordinates: str = "absolute",
    escape_factor: float = ESCAPE_FACTOR,
    direction=None,
    settle=None,
    threads=None,
    progress: bool = False,
    cancel=None,
) -> SweepResult:
    """Integrate eq. 18 from rest at every frequency and read off the steady state.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0, at most ``zener_omega_max()`` = 1e8, the
        C core's bound), scalar or 1-D; as many as fit the memory bound
        (``binding.SWEEP_POINT_BYTES`` each, :func:`zener._base.checks.memory`).
    p : Params
        Isolator parameters.
    t_end : float, optional
        Nondimensional integration time (paper: 600).
    window : float, optional
        Fraction of ``t_end``, at the end, over which the steady state is read
        (paper: 0.1).
    method : str, optional
        A row of the C core's stepper table, one of :data:`METHODS` (paper: rkf45): the
        explicit Runge-Kutta ones, or an implicit one for stiff points (large
        ``alpha = N / (2 xi0)``), which may read the analytic Jacobian of eq. 18 (the
        table's properties: the Conventions page of the docs, or
        ``zener._solvers.binding.STEPPERS``).  ``"auto"`` chooses per point (:func:`auto_method`;
        ``SweepResult.method`` says which): recommended for parameter studies and grids.
    rtol, atol : float, optional
        Step-control tolerances; ``atol`` is in units of X0.  With the steppers
        ``"auto"`` picks (dop853, rodas5p) the peak X is within 100 rtol of a tight
        reference (rtol 1e-6 to 1e-10); msadams and msbdf control only the local error,
        and on stiff points their X can be some 1e3 (msbdf) to 1e6 (msadams) rtol off.
    h0 : float, optional
        First step; default ``min(0.01, 0.01 T)`` with ``T = 2 pi / Omega``.
    max_steps : int, optional
        Step budget per point (a C ``long``); a point that exhausts it has status
        ``"max_steps"``.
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
        Worker threads (a C ``int``; the core uses at most one per point);
        default all online cores.  Results do not depend on it.
    progress : bool or callable, optional
        Show a tqdm progress bar (True), or call ``progress(done, total)`` (points
        finished, points in all) from the calling thread every 0.1 s and once at
        the end (a callable: the explorer's progress bar).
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
        On Ctrl-C, only once the C core has stopped (it is told to at the first
        Ctrl-C; further ones while it stops are ignored).

    References
    ----------
    Eqs. 11-12 (initial state) and 18 (the ODE) of the source paper; Section 7
    (600 time units, last 10 %, rkf45).
    """
    W = binding.frequencies(Omega, point_bytes=binding.SWEEP_POINT_BYTES)
    p = params.check(p)
    settings, c_settings = binding.sweep_settings(
        t_end, window, method, rtol, atol, h0, max_steps, escape_factor, coordinates, settle
    )
    c_y0, y0_used = binding.initial_state(y0)
    n_threads = checks.threads(threads, binding.C_INT_MAX)
    direction = checks.choice("direction", direction, DIRECTIONS)
    progress = checks.progress(progress, callback=True)
    settings.update(y0=y0_used, direction=direction, threads=threads)
    c_params = binding.c_params(p)
    points = ffi.new("zener_point[]", len(W))
    order = np.arange(len(W)) if direction is None else np.argsort(W, kind="stable")
    if direction == "down":
        order = order[::-1]
    c_W = ffi.from_buffer("double[]", np.ascontiguousarray(W[order]))
    if direction is None:

        def call(ctl):
            return lib.zener_sweep(c_params, c_settings, len(W), c_W, c_y0, n_threads, points, ctl)
    else:

        def call(ctl):
            return lib.zener_sweep_sequential(c_params, c_settings, len(W), c_W, c_y0, points, ctl)

    start = time.perf_counter()
    binding.run(
        call, len(W), progress, cancel, "sweep" if direction is None else f"sweep {direction}"
    )
    wall = time.perf_counter() - start

    rec = np.empty(len(W), dtype=binding.POINT)
    rec[order] = binding.records(points, binding.POINT)
    return SweepResult(
        Omega=W,
        X=rec["X"],
        Z=rec["Z"],
        X_h1=rec["X_h1"],
        beta_h1=rec["beta_h1"],
        periods=rec["periods"],
        settling=rec["settling"],
        t_settled=rec["t_settled"],
        steps=rec["steps"].astype(np.int64),
        status=binding.status_names(rec["status"]),
        params=p,
        settings=settings,
        wall_time=wall,
        method=binding.methods_used(c_params, c_settings, W),
    )


def auto_method(Omega, p: Params) -> np.ndarray:
    """The stepper ``method="auto"`` integrates each frequency with.

    rodas5p (Rodas5P, a Rosenbrock method with the analytic Jacobian) where the
    damper's relaxation rate is stiff against the motion, ``alpha / Omega >
    AUTO_STIFFNESS`` (``alpha = N / (2 xi0)``), else dop853; both run in the C core's
    native kernel.  The threshold is where rodas5p overtook dop853 at equal
    tolerance, rtol 1e-6 and 1e-8 (``bench/results/steppers.md``).
    """
    W = binding.frequencies(Omega)
    settings, c_settings = binding.sweep_settings(
        T_END, WINDOW, "auto", RTOL, ATOL, None, MAX_STEPS, ESCAPE_FACTOR, "absolute"
    )
    return binding.methods_used(binding.c_params(params.check(p)), c_settings, W)


def simulate(
    Omega: float,
    p: Params,
    t_end: float = T_END,
    t=None,
    samples_per_period: int = SAMPLES_PER_PERIOD,
    window: float = WINDOW,
    method: str = "rkf45",
    rtol: float = RTOL,
    atol: float = ATOL,
    h0=None,
    max_steps: int = MAX_STEPS,
    y0=None,
    coordinates: str = "absolute",
    escape_factor: float = ESCAPE_FACTOR,
) -> TimeSeries:
    """Integrate eq. 18 at one frequency and return the sampled time series.

    Parameters
    ----------
    Omega : float
        Frequency ratio (> 0, at most ``zener_omega_max()`` = 1e8).
    p : Params
    t_end : float, optional
        Nondimensional end time.
    t : array_like, optional
        Ascending sample times in ``[0, t_end]``, at most :data:`MAX_SAMPLES`.
        Default: ``samples_per_period`` per forcing period over ``[0, t_end]``,
        which must come to at most :data:`MAX_SAMPLES` samples (at high Omega
        or long ``t_end`` ask for fewer: pass ``t``, a smaller
        ``samples_per_period`` or a shorter ``t_end``).
    samples_per_period : int, optional
        Sampling density when ``t`` is not given (>= 2).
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
    W = binding.frequency("Omega", Omega)
    p = params.check(p)
    settings, c_settings = binding.sweep_settings(
        t_end, window, method, rtol, atol, h0, max_steps, escape_factor, coordinates
    )
    t_end = settings["t_end"]
    c_y0, _ = binding.initial_state(y0)
    if t is None:
        samples_per_period = checks.integer(
            "samples_per_period", samples_per_period, 2, MAX_SAMPLES
        )
        periods = t_end * W / (2 * math.pi)  # a float: may be inf, or far beyond any int
        wanted = periods * samples_per_period + 2.0
        if not wanted <= MAX_SAMPLES:
            raise ValueError(
                f"simulate: {periods:.4g} forcing periods (Omega={W!r}, t_end={t_end!r}) at "
                f"samples_per_period={samples_per_period} would be {wanted:.4g} samples, more "
                f"than MAX_SAMPLES = {MAX_SAMPLES}; ask for fewer: sample times t=..., a "
                f"smaller samples_per_period or a shorter t_end"
            )
        n = max(2, int(math.ceil(periods * samples_per_period)) + 1)
        checks.memory("samples_per_period", n, SAMPLE_BYTES, "samples")
        ts = np.linspace(0.0, t_end, n)
    else:
        ts = np.array(checks.real_array("t", t), dtype=np.float64, ndmin=1)
        if (
            ts.ndim != 1
            or ts.size == 0
            or not np.all(np.isfinite(ts))
            or ts[0] < 0
            or ts[-1] > t_end
            or np.any(np.diff(ts) < 0)
        ):
            raise ValueError(f"t must be a non-empty ascending array in [0, t_end={t_end!r}]")
        if ts.size > MAX_SAMPLES:
            raise ValueError(
                f"t must hold at most MAX_SAMPLES = {MAX_SAMPLES} samples, got {ts.size}"
            )
        checks.memory("t", ts.size, SAMPLE_BYTES, "samples")
        ts = np.ascontiguousarray(ts)
    x, z, x1 = (np.empty_like(ts) for _ in range(3))
    out = ffi.new("zener_point *")
    c_params = binding.c_params(p)
    buf = [ffi.from_buffer("double[]", a) for a in (ts, x, z, x1)]
    binding.run(
        lambda ctl: lib.zener_simulate(c_params, c_settings, W, c_y0, len(ts), *buf, out, ctl),
        1,
        False,
        None,
        "simulate",
    )
    X0 = p.X0
    return TimeSeries(
        Omega=W,
        t=ts,
        x=X0 * x,
        z=X0 * z,
        x1=X0 * x1,
        x0=X0 * np.cos(W * ts),
        X=out.X,
        Z=out.Z,
        status=str(binding.status_names(out.status)),
        steps=int(out.steps),
    )
