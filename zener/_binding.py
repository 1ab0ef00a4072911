"""The C core's Python side, once: ffi and lib, defaults and names read from C,
result dtypes, the settings structs, and the threaded runner.

Private to the package.  :mod:`zener.engine` and :mod:`zener.periodic` are its
public faces (and :mod:`zener.grid` builds on it), so its names carry no
leading underscore.  Everything the C core defines (defaults, method, status
and coordinate names, struct layouts) is read from ``zener._core`` rather than
written again here; arguments are checked with :mod:`zener._checks`.
"""
from __future__ import annotations

import threading

import numpy as np

from . import _checks
from ._core import ffi, lib

__all__ = ["ffi", "lib", "METHODS", "COORDINATES", "STATUSES", "SPECIAL_KINDS", "DIRECTIONS",
           "SWEEP_DEFAULTS", "PERIODIC_DEFAULTS", "CONTINUATION_DEFAULTS", "POINT", "ORBIT",
           "BRANCH_POINT", "SPECIAL_POINT", "dtype", "records", "status_names", "StatusMask",
           "c_params",
           "initial_state", "sweep_settings", "periodic_settings", "continuation_settings",
           "new_branch", "run"]

PROGRESS_POLL_S = 0.1   # how often the waiting thread looks at the C counter
DIRECTIONS = ("up", "down")   # continuation and sequential sweeps: ascending, descending Omega


def _names(name_of) -> tuple:
    """The names a C naming function gives codes 0, 1, ... until NULL or ``"unknown"``."""
    names = []
    while True:
        c = name_of(len(names))
        if c == ffi.NULL or ffi.string(c) == b"unknown":
            return tuple(names)
        names.append(ffi.string(c).decode())


#: GSL steppers (enum zener_method, in order).
METHODS = _names(lib.zener_method_name)
#: State the integrator carries (enum zener_coordinates, in order).
COORDINATES = _names(lib.zener_coordinates_name)
#: Status of every result and return code of every C function (enum zener_status, in order).
STATUSES = _names(lib.zener_status_name)
#: Special points of a continued branch (enum zener_special_kind, in order).
SPECIAL_KINDS = _names(lib.zener_special_name)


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


#: The C defaults, read-only by convention (the builders below start from fresh copies).
SWEEP_DEFAULTS = _sweep_default()
PERIODIC_DEFAULTS = _periodic_default()
CONTINUATION_DEFAULTS = _continuation_default()

_SCALARS = {"double": np.dtype(np.float64), "int": np.dtype(np.intc),
            "long": np.dtype(f"i{ffi.sizeof('long')}")}


def dtype(ctype: str) -> np.dtype:
    """NumPy structured dtype with the layout of a C struct of the core (nested structs, arrays)."""
    names, formats, offsets = [], [], []
    for name, f in ffi.typeof(ctype).fields:
        t, shape = f.type, ()
        if t.kind == "array":
            shape, t = (t.length,), t.item
        fmt = dtype(t.cname) if t.kind == "struct" else _SCALARS[t.cname]
        names.append(name)
        formats.append((fmt, shape) if shape else fmt)
        offsets.append(f.offset)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets,
                     "itemsize": ffi.sizeof(ctype)})


POINT = dtype("zener_point")
ORBIT = dtype("zener_orbit")
BRANCH_POINT = dtype("zener_branch_point")
SPECIAL_POINT = dtype("zener_special_point")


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
    """Mixin of the result classes: ``ok`` from their ``status`` array."""

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the points whose status is ``"ok"`` (their results are valid)."""
        return self.status == "ok"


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
    v = np.array(y0, dtype=np.float64).ravel()
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"y0 must be three finite numbers (z, z', z'') at tau = 0, got {y0!r}")
    return ffi.from_buffer("double[]", v), tuple(float(a) for a in v)


def _integration(method, rtol, atol, escape_factor, coordinates) -> dict:
    """The settings every integration has, checked (zener_settings and zener_periodic_settings)."""
    escape_factor = _checks.real("escape_factor", escape_factor)
    if escape_factor <= 1.0:
        raise ValueError(f"escape_factor must be > 1, got {escape_factor!r}")
    return dict(method=_checks.choice("method", method, METHODS),
                rtol=_checks.positive("rtol", rtol), atol=_checks.positive("atol", atol),
                escape_factor=escape_factor,
                coordinates=_checks.choice("coordinates", coordinates, COORDINATES))


def _fill(c, settings: dict, fields) -> None:
    """Copy ``fields`` of checked settings into the C struct ``c``, names as their codes."""
    codes = {"method": METHODS, "coordinates": COORDINATES}
    for name in fields:
        value = settings[name]
        setattr(c, name, codes[name].index(value) if name in codes else value)


def sweep_settings(t_end, window, method, rtol, atol, h0, max_steps, escape_factor, coordinates,
                   settle=None):
    """Checked sweep settings as (dict for the result, filled zener_settings).

    The arguments are those of :func:`zener.sweep`; ``h0`` and ``settle`` None
    mean the core's choice (first step) and the fixed window.
    """
    t_end = _checks.positive("t_end", t_end)
    window = _checks.real("window", window)
    if not 0.0 < window <= 1.0:
        raise ValueError(f"window must be in (0, 1], got {window!r}")
    shared = _integration(method, rtol, atol, escape_factor, coordinates)
    settings = dict(t_end=t_end, window=window, method=shared["method"], rtol=shared["rtol"],
                    atol=shared["atol"], h0=None if h0 is None else _checks.positive("h0", h0),
                    max_steps=_checks.integer("max_steps", max_steps, 1),
                    escape_factor=shared["escape_factor"], coordinates=shared["coordinates"],
                    settle=None if settle is None else _checks.positive("settle", settle))
    c = _sweep_default()
    _fill(c, settings, ("t_end", "window", "max_steps") + tuple(shared))
    c.h0 = 0.0 if h0 is None else settings["h0"]
    c.settle_tol = 0.0 if settle is None else settings["settle"]
    return settings, c


def periodic_settings(method, rtol, atol, tol, max_iter, steps_per_period, escape_factor,
                      coordinates):
    """Checked shooting settings as (dict for the result, filled zener_periodic_settings).

    The arguments are those of :func:`zener.periodic.solve`.
    """
    shared = _integration(method, rtol, atol, escape_factor, coordinates)
    settings = dict(method=shared["method"], rtol=shared["rtol"], atol=shared["atol"],
                    tol=_checks.positive("tol", tol),
                    max_iter=_checks.integer("max_iter", max_iter, 1),
                    steps_per_period=_checks.integer("steps_per_period", steps_per_period, 8),
                    escape_factor=shared["escape_factor"], coordinates=shared["coordinates"])
    c = _periodic_default()
    _fill(c, settings, settings)
    return settings, c


def continuation_settings(Omega_range, direction, ds, ds_min, ds_max, max_turn):
    """Checked continuation settings as (dict for the result, filled zener_continuation_settings).

    The arguments are those of :func:`zener.periodic.continuation`; ``direction``
    is ``"up"`` or ``"down"``.
    """
    lo, hi = _checks.frequency_range(Omega_range)
    direction = _checks.choice("direction", direction, DIRECTIONS)
    ds_min = _checks.positive("ds_min", ds_min)
    ds = _checks.positive("ds", ds)
    ds_max = _checks.positive("ds_max", ds_max)
    if not ds_min <= ds <= ds_max:
        raise ValueError(f"need ds_min <= ds <= ds_max, got {ds_min!r}, {ds!r}, {ds_max!r}")
    settings = dict(Omega_range=(lo, hi), direction=direction, ds=ds, ds_min=ds_min,
                    ds_max=ds_max, max_turn=_checks.positive("max_turn", max_turn))
    c = _continuation_default()
    c.Omega_min, c.Omega_max = lo, hi
    c.direction = 1 if direction == "up" else -1
    _fill(c, settings, ("ds", "ds_min", "ds_max", "max_turn"))
    return settings, c


def new_branch(max_points: int, max_special: int):
    """A zener_branch with room for ``max_points`` branch points and ``max_special`` special points.

    Returns (branch, points, special): the C struct and its two buffers, which
    the caller keeps alive as long as the struct is used.
    """
    points = ffi.new("zener_branch_point[]", max_points)
    special = ffi.new("zener_special_point[]", max(max_special, 1))
    branch = ffi.new("zener_branch *", {"max_points": max_points, "points": points,
                                        "max_special": max_special, "special": special})
    return branch, points, special


def run(call, total: int, progress: bool, cancel, desc: str) -> int:
    """Run ``call(zener_progress *)`` in a thread (the GIL is released inside
    the C call) while this thread shows progress and watches for Ctrl-C.

    On KeyboardInterrupt the C core is told to stop, which it does within about
    a thousand steps; the worker is joined, then the interrupt re-raised.
    ``cancel`` (a ``threading.Event``) stops it the same way without raising.
    Returns the C call's return code.
    """
    ctl = ffi.new("zener_progress *")
    outcome = {}

    def work():
        outcome["rc"] = call(ctl)

    worker = threading.Thread(target=work, name=f"zener-{desc}", daemon=True)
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
