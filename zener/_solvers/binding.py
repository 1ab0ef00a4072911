"""The C core's Python side, once: ffi and lib, defaults and names read from C,
result dtypes, the settings structs, and the threaded runner.

Private to the package.  :mod:`zener.engine` and :mod:`zener.periodic` are its
public faces (and :mod:`zener.grid` builds on it), so its names carry no
leading underscore.  Everything the C core defines (defaults, method, status
and coordinate names, struct layouts) is read from ``zener._core`` rather than
written again here; arguments are checked with :mod:`zener._base.checks`.
"""

from __future__ import annotations

import os
import queue
import threading
import time
from typing import Any

import numpy as np

from .._base import checks
from .._core import ffi, lib

__all__ = [
    "ffi",
    "lib",
    "names",
    "METHODS",
    "STEPPERS",
    "EXPLICIT_METHODS",
    "COORDINATES",
    "STATUSES",
    "SPECIAL_KINDS",
    "DIRECTIONS",
    "NO_BRANCH",
    "STATUS_MESSAGES",
    "SWEEP_DEFAULTS",
    "PERIODIC_DEFAULTS",
    "CONTINUATION_DEFAULTS",
    "POINT",
    "ORBIT",
    "BRANCH_POINT",
    "SPECIAL_POINT",
    "OMEGA_MAX",
    "CORE_VERSION",
    "DS_LIMIT",
    "C_INT_MAX",
    "C_LONG_MAX",
    "C_SIZE_MAX",
    "NEWTON_TOL_MIN",
    "NEWTON_MAX_ITER",
    "SEGMENTS_MAX",
    "STEPS_PER_PERIOD_MAX",
    "dtype",
    "records",
    "status_names",
    "StatusMask",
    "c_params",
    "c_int",
    "c_long",
    "frequencies",
    "frequency",
    "initial_state",
    "sweep_settings",
    "periodic_settings",
    "continuation_settings",
    "ensemble_settings",
    "ENSEMBLE_DEFAULTS",
    "ENSEMBLE_PERIOD_MAX",
    "NATIVE_METHODS",
    "START",
    "newton_budget",
    "new_branch",
    "branch_unknowns",
    "run",
]

PROGRESS_POLL_S = 0.1  # how often the waiting thread looks at the C counter
JOIN_POLL_S = 0.05  # how often a thread waiting for the cancelled worker looks again
DIRECTIONS = ("up", "down")  # continuation and sequential sweeps: ascending, descending Omega


def names(name_of) -> tuple:
    """The names a C naming function gives codes 0, 1, ... until NULL or ``"unknown"``."""
    found: list[str] = []
    while True:
        c = name_of(len(found))
        if c == ffi.NULL or ffi.string(c) == b"unknown":
            return tuple(found)
        found.append(ffi.string(c).decode())


#: GSL steppers (enum zener_method, in order).
METHODS = names(lib.zener_method_name)
#: The C core's stepper table (model.c), a row per stepper ("auto" is none): whether it is an
#: explicit Runge-Kutta method, whether it reads eq. 18's Jacobian, its order, and whether
#: the sweeps and simulate run it on the native kernel (csrc/kernel.c) rather than GSL's loop.
STEPPERS = {
    m: {
        "explicit": bool(lib.zener_method_explicit(i)),
        "jacobian": bool(lib.zener_method_needs_jacobian(i)),
        "order": int(lib.zener_method_order(i)),
        "native": bool(lib.zener_method_native(i)),
    }
    for i, m in enumerate(METHODS)
    if m != "auto"
}
#: The explicit Runge-Kutta ones, all the periodic solvers take.
EXPLICIT_METHODS = tuple(m for m, row in STEPPERS.items() if row["explicit"])
#: The native ones (the project's own stepping loop), all the ensembles take.
NATIVE_METHODS = tuple(m for m, row in STEPPERS.items() if row["native"])
#: method="auto" is stiff where alpha / Omega exceeds this (zener_method_for).
AUTO_STIFFNESS = lib.zener_auto_stiffness()


def methods_used(c_params, c_settings, Omega) -> np.ndarray:
    """The stepper of each frequency (zener_method_for), as names."""
    codes = [lib.zener_method_for(c_params, c_settings, float(w)) for w in Omega]
    return np.array([METHODS[c] for c in codes])


#: State the integrator carries (enum zener_coordinates, in order).
COORDINATES = names(lib.zener_coordinates_name)
#: Status of every result and return code of every C function (enum zener_status, in order).
STATUSES = names(lib.zener_status_name)
#: A periodic solver's point with no guess: the single-harmonic branch asked for does not
#: exist there (the one status the Python side adds to the C core's).
NO_BRANCH = "no_branch"
#: What each status means and what to try: the C core's sentences (zener_status_message) and
#: the one for NO_BRANCH; summary(), the command line and the docs show them.
STATUS_MESSAGES = {
    **dict(zip(STATUSES, names(lib.zener_status_message), strict=True)),
    NO_BRANCH: "the single-harmonic balance has no such branch at this frequency: "
    "ask for another branch, or give y0 (a state on the orbit)",
}
#: Special points of a continued branch (enum zener_special_kind, in order).
SPECIAL_KINDS = names(lib.zener_special_name)


def _default(ctype: str, fill):
    """A new C settings struct filled with the core's defaults."""
    c = ffi.new(f"{ctype} *")
    fill(c)
    return c


def _sweep_default():
    return _default("zener_settings", lib.zener_settings_default)


def _periodic_default():
    return _default("zener_periodic_settings", lib.zener_periodic_settings_default)


def _continuation_default():
    return _default("zener_continuation_settings", lib.zener_continuation_settings_default)


def _ensemble_default():
    return _default("zener_ensemble_settings", lib.zener_ensemble_settings_default)


#: The C defaults, read-only by convention (the builders below start from fresh copies).
SWEEP_DEFAULTS = _sweep_default()
ENSEMBLE_DEFAULTS = _ensemble_default()
#: The longest recurrence an ensemble looks for (zener_ensemble_period_max()).
ENSEMBLE_PERIOD_MAX = int(lib.zener_ensemble_period_max())
PERIODIC_DEFAULTS = _periodic_default()
CONTINUATION_DEFAULTS = _continuation_default()

#: The largest frequency ratio the C core takes (``zener_omega_max()``; bad_input above it).
OMEGA_MAX = float(lib.zener_omega_max())
#: The C core's identity: a hash of its sources and headers, and GSL's version (zener.h).
CORE_VERSION = ffi.string(lib.zener_version()).decode()
#: The largest continuation step ``ds_max`` the core takes (zener_continuation_ds_limit).
DS_LIMIT = float(lib.zener_continuation_ds_limit())
#: Loosest rtol and atol the core takes (ZENER_BAD_INPUT above).
TOLERANCE_MAX = float(lib.zener_tolerance_max())
#: Smallest Newton tol of the periodic solvers (zener_newton_tol_min(): about 4.5 units in
#: the last place of 1, below which rounding alone keeps the residual).
NEWTON_TOL_MIN = float(lib.zener_newton_tol_min())
#: Largest Newton max_iter (zener_newton_max_iter(): a converging Newton needs tens; a
#: Newton whose residual stops decreasing stops early anyway, "not_converged").
NEWTON_MAX_ITER = int(lib.zener_newton_max_iter())
#: Most multiple-shooting segments of a continuation (zener_segments_max()).
SEGMENTS_MAX = int(lib.zener_segments_max())
#: Largest steps_per_period of shooting: its per-period step budget (more steps than
#: that cannot fit in a period).
STEPS_PER_PERIOD_MAX = int(PERIODIC_DEFAULTS.max_steps)
#: Ranges of the C integer types the settings are passed in.
C_INT_MAX = 2 ** (8 * ffi.sizeof("int") - 1) - 1
C_LONG_MAX = 2 ** (8 * ffi.sizeof("long") - 1) - 1
C_SIZE_MAX = 2 ** (8 * ffi.sizeof("size_t")) - 1


def c_int(name: str, value, minimum: int) -> int:
    """An integer argument passed to C as ``int``: in ``[minimum, INT_MAX]``."""
    return checks.integer(name, value, minimum, C_INT_MAX)


def c_long(name: str, value, minimum: int) -> int:
    """An integer argument passed to C as ``long``: in ``[minimum, LONG_MAX]``."""
    return checks.integer(name, value, minimum, C_LONG_MAX)


def _omega_bound(W: np.ndarray, name: str) -> None:
    """ValueError naming ``name`` if a frequency is above the C core's :data:`OMEGA_MAX`."""
    high = W > OMEGA_MAX
    if np.any(high):
        i = int(np.flatnonzero(high)[0])
        where = name if W.ndim == 0 else f"{name}[{i}]"
        raise ValueError(
            f"{name} must be <= {OMEGA_MAX:g} (the C core's bound, "
            f"zener_omega_max()), got {where} = {float(W.flat[i])!r}"
        )


def frequencies(value, name: str = "Omega", point_bytes: int = 0) -> np.ndarray:
    """Frequencies handed to C: as :func:`zener._base.checks.frequencies`, each <=
    :data:`OMEGA_MAX`; with ``point_bytes``, as many as fit the memory bound at that many
    bytes each (:func:`zener._base.checks.memory`)."""
    W = checks.frequencies(value, name)
    _omega_bound(W, name)
    if point_bytes:
        checks.memory(name, W.size, point_bytes, "frequencies")
    return W


def frequency(name: str, value) -> float:
    """One frequency handed to C: finite, > 0 and <= :data:`OMEGA_MAX`."""
    W = checks.positive(name, value)
    _omega_bound(np.asarray(W), name)
    return W


_SCALARS = {
    "double": np.dtype(np.float64),
    "int": np.dtype(np.intc),
    "long": np.dtype(f"i{ffi.sizeof('long')}"),
}


def dtype(ctype: str) -> np.dtype:
    """NumPy structured dtype with the layout of a C struct of the core (nested structs, arrays)."""
    names, formats, offsets = [], [], []
    for name, f in ffi.typeof(ctype).fields:
        t, shape = f.type, tuple[int, ...]()
        if t.kind == "array":
            shape, t = (t.length,), t.item
        fmt = dtype(t.cname) if t.kind == "struct" else _SCALARS[t.cname]
        names.append(name)
        formats.append((fmt, shape) if shape else fmt)
        offsets.append(f.offset)
    return np.dtype(
        {"names": names, "formats": formats, "offsets": offsets, "itemsize": ffi.sizeof(ctype)}
    )


POINT = dtype("zener_point")
ORBIT = dtype("zener_orbit")
BRANCH_POINT = dtype("zener_branch_point")
SPECIAL_POINT = dtype("zener_special_point")
START = dtype("zener_start")
#: Bytes a sweep takes per frequency (the C points, their records, the result's status and
#: method strings and copies; measured: 270), for the memory check before any work.
SWEEP_POINT_BYTES = 2 * POINT.itemsize + 128
#: ... and an orbit solve (periodic.solve: the C orbits, the records, the start guesses, the
#: result's arrays; measured: 764); hb.solve adds 16 bytes per unknown (guess, coefficients).
ORBIT_POINT_BYTES = 4 * ORBIT.itemsize


def records(array, dt: np.dtype, count: int = -1) -> np.ndarray:
    """The first ``count`` (all: -1) elements of a C array of structs, viewed with dtype ``dt``."""
    return np.frombuffer(ffi.buffer(array), dtype=dt, count=count)


def status_names(codes, extra: tuple = ()) -> np.ndarray:
    """Status codes as names: ``STATUSES``, then ``extra`` (codes the caller adds), else "unknown".

    A scalar code gives a 0-d result (``str()`` of it is the name).
    """
    names = np.array(STATUSES + tuple(extra) + ("unknown",))
    codes = np.asarray(codes)
    known = (codes >= 0) & (codes < len(names) - 1)
    return names[np.where(known, codes, len(names) - 1)]


class StatusMask:
    """Mixin of the result classes: ``ok``, counts and advice from their ``status`` array."""

    status: np.ndarray

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the points whose status is ``"ok"`` (their results are valid)."""
        return self.status == "ok"

    def counts(self) -> dict:
        """Number of points per status present, in the order of :data:`STATUS_MESSAGES`."""
        return {
            s: int(np.count_nonzero(self.status == s))
            for s in STATUS_MESSAGES
            if np.any(self.status == s)
        }

    def advice(self) -> list:
        """One line per status other than ``"ok"`` present: what it means, what to try."""
        return [f"{s} ({n}): {STATUS_MESSAGES[s]}" for s, n in self.counts().items() if s != "ok"]


def c_params(p):
    """A zener_params filled from a :class:`zener.Params`."""
    c = ffi.new("zener_params *")
    c.N, c.xi0, c.gamma, c.X0 = p.N, p.xi0, p.gamma, p.X0
    return c


def initial_state(y0):
    """``y0`` as (C ``double[3]`` or NULL, the tuple recorded in the settings or None).

    ``y0``: None for the rest state of eqs. 11-12, or ``(z, z', z'')`` at
    ``tau = 0`` in length units.
    """
    if y0 is None:
        return ffi.NULL, None
    v = np.array(
        checks.real_array("y0", y0, "three real numbers (z, z', z'')"), dtype=np.float64
    ).ravel()
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(
            f"y0 must be three finite numbers (z, z', z'') at tau = 0, got {checks.show(y0)}"
        )
    return ffi.from_buffer("double[]", v), tuple(float(a) for a in v)


def newton_budget(tol, max_iter) -> dict:
    """Checked Newton ``tol`` (>= :data:`NEWTON_TOL_MIN`) and ``max_iter`` (1 ..
    :data:`NEWTON_MAX_ITER`) of the periodic solvers."""
    tol = checks.positive("tol", tol)
    if tol < NEWTON_TOL_MIN:
        raise ValueError(
            f"tol must be >= {NEWTON_TOL_MIN!r} (double precision: rounding alone keeps "
            f"the residual near 1e-16), got {tol!r}"
        )
    return dict(tol=tol, max_iter=checks.integer("max_iter", max_iter, 1, NEWTON_MAX_ITER))


def _integration(method, rtol, atol, escape_factor, coordinates, methods=METHODS) -> dict:
    """The settings every integration has, checked (zener_settings and zener_periodic_settings)."""
    escape_factor = checks.real("escape_factor", escape_factor)
    if escape_factor <= 1.0:
        raise ValueError(f"escape_factor must be > 1, got {escape_factor!r}")
    tolerances = {}
    for name, value in (("rtol", rtol), ("atol", atol)):
        tolerances[name] = checks.positive(name, value)
        if tolerances[name] > TOLERANCE_MAX:
            raise ValueError(
                f"{name} must be <= {TOLERANCE_MAX!r} (looser tolerances give "
                f"results that mean nothing), got {value!r}"
            )
    return dict(
        method=checks.choice("method", method, methods),
        **tolerances,
        escape_factor=escape_factor,
        coordinates=checks.choice("coordinates", coordinates, COORDINATES),
    )


def _fill(c, settings: dict, fields) -> None:
    """Copy ``fields`` of checked settings into the C struct ``c``, names as their codes."""
    codes = {"method": METHODS, "coordinates": COORDINATES}
    for name in fields:
        value = settings[name]
        setattr(c, name, codes[name].index(value) if name in codes else value)


def sweep_settings(
    t_end, window, method, rtol, atol, h0, max_steps, escape_factor, coordinates, settle=None
):
    """Checked sweep settings as (dict for the result, filled zener_settings).

    The arguments are those of :func:`zener.sweep`; ``h0`` and ``settle`` None
    mean the core's choice (first step) and the fixed window.
    """
    t_end = checks.positive("t_end", t_end)
    window = checks.real("window", window)
    if not 0.0 < window <= 1.0:
        raise ValueError(f"window must be in (0, 1], got {window!r}")
    if not lib.zener_window_check(t_end, window):
        raise ValueError(
            f"window must be long enough to resolve in floating point at "
            f"t_end = {t_end!r} (window * t_end at least 1024 units in the last "
            f"place of t_end), got {window!r}"
        )
    shared = _integration(method, rtol, atol, escape_factor, coordinates)
    settings = dict(
        t_end=t_end,
        window=window,
        method=shared["method"],
        rtol=shared["rtol"],
        atol=shared["atol"],
        h0=None if h0 is None else checks.positive("h0", h0),
        max_steps=c_long("max_steps", max_steps, 1),
        escape_factor=shared["escape_factor"],
        coordinates=shared["coordinates"],
        settle=None if settle is None else checks.positive("settle", settle),
    )
    c = _sweep_default()
    _fill(c, settings, ("t_end", "window", "max_steps") + tuple(shared))
    c.h0 = 0.0 if h0 is None else settings["h0"]
    c.settle_tol = 0.0 if settle is None else settings["settle"]
    return settings, c


def periodic_settings(
    method, rtol, atol, tol, max_iter, steps_per_period, escape_factor, coordinates
):
    """Checked shooting settings as (dict for the result, filled zener_periodic_settings).

    The arguments are those of :func:`zener.periodic.solve`; the method must be
    explicit (the variational equations have no Jacobian).
    """
    shared = _integration(method, rtol, atol, escape_factor, coordinates, EXPLICIT_METHODS)
    settings = dict(
        method=shared["method"],
        rtol=shared["rtol"],
        atol=shared["atol"],
        **newton_budget(tol, max_iter),
        steps_per_period=checks.integer(
            "steps_per_period", steps_per_period, 8, STEPS_PER_PERIOD_MAX
        ),
        escape_factor=shared["escape_factor"],
        coordinates=shared["coordinates"],
    )
    c = _periodic_default()
    _fill(c, settings, settings)
    return settings, c


def ensemble_settings(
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
):
    """Checked ensemble settings as (dict for the result, filled zener_ensemble_settings).

    The arguments are those of :func:`zener._solvers.ensemble.run_starts`; the method must
    be native (the kernel steps the starts).
    """
    shared = _integration(method, rtol, atol, escape_factor, coordinates, NATIVE_METHODS)
    recurrence_tol = checks.positive("recurrence_tol", recurrence_tol)
    if recurrence_tol >= 1.0:
        raise ValueError(
            f"recurrence_tol must be < 1 (a relative change of sections), got {recurrence_tol!r}"
        )
    settings = dict(
        **shared,
        max_periods=c_long("max_periods", max_periods, 1),
        max_period=checks.integer("max_period", max_period, 1, ENSEMBLE_PERIOD_MAX),
        recurrence_tol=recurrence_tol,
        confirm=c_int("confirm", confirm, 1),
        max_steps=c_long("max_steps", max_steps, 1),
    )
    c = _ensemble_default()
    _fill(c, settings, settings)
    return settings, c


def segments(value) -> int:
    """Continuation's multiple-shooting segments checked: ``"auto"`` (0 to the core) or an
    integer in ``[1, SEGMENTS_MAX]``."""
    if isinstance(value, str):
        checks.choice("segments", value, ("auto",))
        return 0
    return checks.integer("segments", value, 1, SEGMENTS_MAX)


def _hb_default():
    return _default("zener_hb_settings", lib.zener_hb_settings_default)


HB_DEFAULTS = _hb_default()
#: The balance's bounds (csrc/continue.h's ZENER_CONTINUE_MAX_DIM unknowns, csrc/hb.h's
#: ZENER_HB_MAX_SAMPLES samples per period), which zener_hb_settings_check enforces.
HB_MAX_UNKNOWNS = 64
HB_MAX_SAMPLES = 4096


def hb_settings(H, full_basis, samples, tol, max_iter, period=1):
    """Checked harmonic-balance settings as (dict for the result, filled zener_hb_settings, dim).

    The arguments are those of :func:`zener.hb.solve`; ``samples`` None chooses
    ``4 H + 1``; ``period`` 2: harmonics of Omega / 2 (a switched period-2 branch's, full
    basis; the dict does not hold it: the switch's settings do).
    """
    H = c_int("H", H, 1)
    if not isinstance(full_basis, (bool, np.bool_)):
        raise ValueError(f"full_basis must be True or False, got {checks.show(full_basis)}")
    settings = dict(
        H=H,
        full_basis=bool(full_basis),
        samples=0 if samples is None else c_int("samples", samples, 4 * H + 1),
        **newton_budget(tol, max_iter),
    )
    c = _hb_default()
    c.H, c.full_basis, c.samples = H, int(settings["full_basis"]), settings["samples"]
    c.period = period
    c.tol, c.max_iter = settings["tol"], settings["max_iter"]
    dim = int(lib.zener_hb_dim(c))
    if dim == 0:
        raise ValueError(
            f"H = {H} with full_basis = {full_basis} and samples = {samples!r} "
            f"are not valid settings (at most 64 unknowns, 4 H + 1 <= samples "
            f"<= 4096)"
        )
    settings["samples"] = settings["samples"] or 4 * H + 1
    return settings, c, dim


def continuation_settings(Omega_range, direction, ds, ds_min, ds_max, max_turn):
    """Checked continuation settings as (dict for the result, filled zener_continuation_settings).

    The arguments are those of :func:`zener.periodic.continuation`; ``direction``
    is ``"up"`` or ``"down"``.
    """
    lo, hi = checks.frequency_range(Omega_range)
    _omega_bound(np.asarray(hi), "Omega_range[1]")
    direction = checks.choice("direction", direction, DIRECTIONS)
    ds_min = checks.positive("ds_min", ds_min)
    ds = checks.positive("ds", ds)
    ds_max = checks.positive("ds_max", ds_max)
    if not ds_min <= ds <= ds_max:
        raise ValueError(f"need ds_min <= ds <= ds_max, got {ds_min!r}, {ds!r}, {ds_max!r}")
    if ds_max > DS_LIMIT:
        raise ValueError(
            f"ds_max must be <= {DS_LIMIT!r} (arclength in units of the orbit's size and "
            f"ln Omega: a longer step can cross a whole resonance and its folds unseen), "
            f"got {ds_max!r}"
        )
    settings = dict(
        Omega_range=(lo, hi),
        direction=direction,
        ds=ds,
        ds_min=ds_min,
        ds_max=ds_max,
        max_turn=checks.positive("max_turn", max_turn),
    )
    c = _continuation_default()
    c.Omega_min, c.Omega_max = lo, hi
    c.direction = 1 if direction == "up" else -1
    _fill(c, settings, ("ds", "ds_min", "ds_max", "max_turn"))
    return settings, c


def new_branch(max_points: int, max_special: int, keep_unknowns: bool = False):
    """A zener_branch for up to ``max_points`` branch points and ``max_special`` special
    points, its buffers the C core's (zener_branch_alloc): they start small and grow as
    the trace needs, so the memory follows the points traced, not ``max_points``.

    ``keep_unknowns``: also keep each point's and special point's unknowns (read them
    with :func:`branch_unknowns`).  The struct is freed when the returned object is
    garbage collected.
    """
    branch = lib.zener_branch_alloc(max_points, max_special, int(keep_unknowns))
    if branch == ffi.NULL:
        raise MemoryError(f"no memory for a branch of max_points = {max_points}")
    return ffi.gc(branch, lib.zener_branch_free)


def branch_unknowns(branch, dim: int, special: bool = False) -> np.ndarray:
    """A copy of a traced branch's unknowns, ``dim`` per row: a row per point (per
    special point if ``special``), NaN rows if they were not kept."""
    n = branch.n_special if special else branch.n_points
    buffer = branch.special_unknowns if special else branch.unknowns
    if buffer == ffi.NULL or n == 0:
        return np.full((n, dim), np.nan)
    return np.frombuffer(ffi.buffer(buffer, n * dim * 8), dtype=np.float64).reshape(n, dim).copy()


class _Workers:
    """Worker threads kept between C calls: handing a call to an idle one costs some
    7 us of CPU, starting a thread some 50 us (of a one-point sweep's 250 us).  One
    worker per call running at once; a worker is named ``zener-<desc>`` while it runs a
    call and :data:`IDLE_WORKER` while it waits.  A forked child starts with none."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._idle: list = []  # the inboxes of idle workers
        os.register_at_fork(after_in_child=self._forget)

    def _forget(self) -> None:
        self._lock = threading.Lock()
        self._idle = []

    def submit(self, job, name: str) -> None:
        """Run ``job(park)`` on an idle worker (a new one if none is), named ``name``
        meanwhile: ``job`` must not raise, and calls ``park()`` (which makes the worker
        idle again) before it signals its end, so that the next call finds it idle."""
        with self._lock:
            inbox = self._idle.pop() if self._idle else None
        if inbox is None:
            inbox = queue.SimpleQueue()
            threading.Thread(
                target=self._serve, args=(inbox,), name=IDLE_WORKER, daemon=True
            ).start()
        inbox.put((job, name))

    def _serve(self, inbox) -> None:
        me = threading.current_thread()

        def park() -> None:
            me.name = IDLE_WORKER
            with self._lock:
                self._idle.append(inbox)

        while True:
            job, me.name = inbox.get()
            job(park)


#: The name of a worker thread between calls (see :func:`run`).
IDLE_WORKER = "zener idle worker"
_WORKERS = _Workers()


def run(call, total: int, progress, cancel, desc: str) -> int:
    """Run ``call(zener_progress *)`` in a worker thread (the GIL is released inside
    the C call) while this thread shows progress (a tqdm bar for True; a
    callable(done, total) is called at each poll and once at the end) and watches for
    Ctrl-C.

    On KeyboardInterrupt (or any other exception raised in this thread while
    it waits) the C core is told to stop, which it does within a fraction of
    a second; this thread then waits until the worker has really finished,
    whatever further interrupts arrive meanwhile, and re-raises the first one.
    No C work outlives the call: the worker (a thread kept for the next call,
    :class:`_Workers`) is idle again when this returns.  ``cancel`` (a
    ``threading.Event``) stops the core the same way without raising.  An
    exception inside the worker (the call itself failing) is raised here, as
    itself.  Returns the C call's return code.

    The waiting never uses ``Thread.join``: on Python 3.11 a join interrupted by a
    signal marks the thread stopped although it is still running (bpo-45274).  The
    worker reports the end of the call through a flag and a lock of its own.
    """
    cancel = checks.event("cancel", cancel)
    progress = checks.progress(progress, callback=True)
    ctl = ffi.new("zener_progress *")
    # an event already set stops the core before its first step, however short the work
    ctl.cancel = int(cancel is not None and cancel.is_set())
    state: dict[str, Any] = {"finished": False}
    done = threading.Lock()  # held while the worker runs the call; released by it at the end
    done.acquire()

    def work(park):
        try:
            state["rc"] = call(ctl)
        except BaseException as e:  # surfaces in the caller as itself
            state["error"] = e
        finally:
            park()
            state["finished"] = True
            done.release()

    bar = None
    submitted = False
    try:
        if progress is True:
            from tqdm.auto import tqdm

            bar = tqdm(total=total, desc=desc, unit="pt", leave=False)
        _WORKERS.submit(work, f"zener-{desc}")
        submitted = True
        while not done.acquire(timeout=PROGRESS_POLL_S):
            if cancel is not None and cancel.is_set():
                ctl.cancel = 1
            if bar is not None:
                bar.update(ctl.done - bar.n)
            elif callable(progress):
                progress(ctl.done, total)
    except BaseException:
        ctl.cancel = 1
        if submitted:
            _wait_for(state)
        raise
    finally:
        if bar is not None:
            bar.update(ctl.done - bar.n)
            bar.close()
    if callable(progress) and "error" not in state:
        progress(ctl.done, total)
    if "error" in state:
        raise state["error"]
    return state["rc"]


def _wait_for(state: dict):
    """Wait until the worker has finished its call, whatever exceptions arrive in this
    thread meanwhile (a second Ctrl-C: the C core has been told to cancel, so the wait
    is short); the first exception raised stays the one in flight."""
    while not state["finished"]:
        try:
            time.sleep(JOIN_POLL_S)
        except BaseException:
            pass
