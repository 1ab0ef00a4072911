"""Argument checks of the public boundary, once for every module.

Each check returns the value in the form the caller computes with, or raises
ValueError with a message that names the parameter and the bad value, as
``scipy.integrate._ivp.common`` does for the solvers.  Nothing here knows any
physics.

What counts as a real number: Python and NumPy ints and floats (and other
objects ``float()`` takes, such as ``fractions.Fraction``), in scalars, lists
and arrays.  Not real numbers, anywhere, in any container: bools (``True`` is
not the frequency 1), complex values (their imaginary part would be dropped),
strings and bytes (``"2"`` is text, not a number), None, dates.  An integer
too large for a float (``10**400``) is a number, but not a finite one.
"""

from __future__ import annotations

import math
import os

import numpy as np

__all__ = [
    "real",
    "positive",
    "real_array",
    "positive_array",
    "frequencies",
    "integer",
    "choice",
    "threads",
    "frequency_range",
    "event",
    "progress",
    "pair",
    "show",
    "memory",
    "memory_bound",
]

#: Longest rendering of a bad value inside a message.
SHOW_CHARS = 80
#: Share of the physical memory the arrays of one call may take (:func:`memory`): a bigger
#: request is refused before any work, not left to fail midway with a MemoryError (or to
#: the kernel's out-of-memory killer, Linux overcommitting).
MEMORY_SHARE = 0.5
#: The bound where the physical memory is unknown (no ``os.sysconf``): 4 GiB.
MEMORY_FALLBACK = 4 * 2**30
#: NumPy dtype kinds that hold real numbers (float, signed and unsigned int).
_REAL_KINDS = "fiu"
#: What each rejected dtype kind is called in a message.
_KIND_NAMES = {
    "b": "a bool",
    "c": "a complex number",
    "U": "a string",
    "S": "bytes",
    "M": "a date",
    "m": "a time interval",
    "V": "a structured value",
}
#: Scalar types that are never real numbers here (np.bool_ is not a subclass of bool).
_NOT_REAL = (bool, np.bool_, complex, np.complexfloating, str, bytes, np.datetime64, np.timedelta64)


def show(value) -> str:
    """``repr(value)``, cut to :data:`SHOW_CHARS` (and safe for ints of any size)."""
    try:
        text = repr(value)
    except Exception:  # e.g. int too large for str() (sys.set_int_max_str_digits)
        text = f"<{type(value).__name__}>"
    return text if len(text) <= SHOW_CHARS else text[: SHOW_CHARS - 3] + "..."


def _what(value) -> str:
    """What a rejected value is, for a message: "a bool", "a complex number", ..."""
    if isinstance(value, (bool, np.bool_)):
        return "a bool"
    if isinstance(value, (complex, np.complexfloating)):
        return "a complex number"
    if isinstance(value, (str, np.str_)):
        return "a string"
    if isinstance(value, (bytes, np.bytes_)):
        return "bytes"
    if isinstance(value, np.ndarray):
        return _KIND_NAMES.get(value.dtype.kind, f"a {value.dtype} value")
    return f"a {type(value).__name__}"


def _nested_non_real(value):
    """The first element of nested lists/tuples that NumPy would silently turn into a
    number although it is not one (a bool beside floats, a bool array), else None."""
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, (list, tuple)):
            stack.extend(v)
        elif isinstance(v, (bool, np.bool_)):
            return v
        elif isinstance(v, np.ndarray) and v.dtype.kind not in _REAL_KINDS:
            return v
    return None


def _element_float(x) -> float:
    """One element of an object array as a float (inf for ints beyond the float range)."""
    if x is None or isinstance(x, _NOT_REAL):
        raise TypeError(_what(x))
    try:
        return float(x)
    except OverflowError:  # an int beyond the float range is a number, not a finite one
        return (math.inf if x > 0 else -math.inf) if isinstance(x, int) else math.nan


def real_array(name: str, value, shape_hint: str = "real numbers") -> np.ndarray:
    """``value`` as a float64 ndarray (any shape, NaN and inf kept), or ValueError.

    Rejects bools, complex values, strings, bytes, None and dates, alone or
    inside arrays and (nested) lists, with a message naming ``name``.
    """
    if isinstance(value, _NOT_REAL) or value is None:
        raise ValueError(f"{name} must be {shape_hint}, got {_what(value)}: {show(value)}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be {shape_hint}, got {show(value)}") from None
    kind = arr.dtype.kind
    if kind in _REAL_KINDS:
        bad = _nested_non_real(value) if isinstance(value, (list, tuple)) else None
        if bad is not None:
            raise ValueError(
                f"{name} must be {shape_hint}, got {_what(bad)} among them: {show(bad)}"
            )
        return arr.astype(np.float64, copy=False)
    if kind == "O":
        out = np.empty(arr.shape, dtype=np.float64)
        for i, x in np.ndenumerate(arr):
            try:
                out[i] = _element_float(x)
            except (TypeError, ValueError):
                raise ValueError(
                    f"{name} must be {shape_hint}, got {_what(x)} among them: {show(x)}"
                ) from None
        return out
    first = arr.flat[0] if arr.size else arr
    raise ValueError(f"{name} must be {shape_hint}, got {_what(arr)}: {show(first)}")


def real(name: str, value) -> float:
    """``value`` as a finite float: one real number (a 0-d array is one, a 1-element list is
    not)."""
    arr = real_array(name, value, "a real number")
    if arr.ndim != 0:
        raise ValueError(
            f"{name} must be a real number (a scalar), got an array of shape "
            f"{arr.shape}: {show(value)}"
        )
    v = float(arr)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {show(value)}")
    return v


def positive(name: str, value) -> float:
    """``value`` as a finite float > 0."""
    v = real(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {v!r}")
    return v


def positive_array(name: str, value) -> np.ndarray:
    """``value`` as a float ndarray of any shape, every element finite and > 0."""
    arr = real_array(name, value)
    bad = ~np.isfinite(arr) | (arr <= 0.0)
    if np.any(bad):
        first = arr[bad].flat[0]
        raise ValueError(f"{name} must be finite and > 0, got {first!r}")
    return arr


def frequencies(value, name: str = "Omega") -> np.ndarray:
    """A scalar or 1-D array of frequencies as a contiguous, non-empty 1-D float array > 0."""
    W = np.array(
        real_array(name, value, "a scalar or 1-D array of real numbers"), dtype=np.float64, ndmin=1
    )
    if W.ndim != 1:
        raise ValueError(f"{name} must be a scalar or 1-D array, got shape {W.shape}")
    if W.size == 0:
        raise ValueError(f"{name} must hold at least one frequency, got an empty array")
    bad = ~(np.isfinite(W) & (W > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name} must be finite and > 0, got {name}[{i}] = {W[i]!r}")
    return np.ascontiguousarray(W)


def integer(name: str, value, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int in ``[minimum, maximum]`` (bools are not integers here).

    ``maximum`` None: no upper bound (only for integers that never reach C and
    bound no allocation).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {_what(value)}: {show(value)}")
    v = int(value)
    if v < minimum or (maximum is not None and v > maximum):
        bound = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name} must be an integer {bound}, got {show(v)}")
    return v


def choice(name: str, value, options):
    """The option ``value`` equals (a string, or None where None is an option)."""
    for o in options:
        if (o is None and value is None) or (
            isinstance(o, str) and isinstance(value, str) and value == o
        ):
            return o
    listed = ", ".join(repr(o) if o is None else str(o) for o in options)
    raise ValueError(f"{name} must be one of {listed}; got {show(value)}")


def threads(value, maximum: int | None = None) -> int:
    """Worker threads: an int in ``[1, maximum]``, or None for every online core (0 for C)."""
    if value is None:
        return 0
    if (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, (int, np.integer))
        or value < 1
        or (maximum is not None and value > maximum)
    ):
        top = "" if maximum is None else f" <= {maximum}"
        raise ValueError(f"threads must be a positive integer{top} or None, got {show(value)}")
    return int(value)


def event(name: str, value):
    """``value`` if it is None or has ``is_set()`` (a ``threading.Event``)."""
    if value is not None and not callable(getattr(value, "is_set", None)):
        raise ValueError(
            f"{name} must be a threading.Event (or None), got {type(value).__name__}: {show(value)}"
        )
    return value


def progress(value, callback: bool = False):
    """``value`` as a bool (True, False or their NumPy forms: a bar or none), or, where
    ``callback``, also a callable(done, total) returned as is; ValueError otherwise
    ("no" is a truthy string, not a choice)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if callback and callable(value):
        return value
    wanted = "True, False or a callable(done, total)" if callback else "True or False"
    raise ValueError(f"progress must be {wanted}, got {_what(value)}: {show(value)}")


def pair(name: str, value) -> tuple:
    """``value`` unpacked as two items, or ValueError naming ``name``."""
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair, got {show(value)}") from None
    return a, b


def frequency_range(value, name: str = "Omega_range") -> tuple[float, float]:
    """Two increasing frequencies ``(Omega_min, Omega_max)``, both > 0."""
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{name} must be two numbers (Omega_min, Omega_max), got {show(value)}")
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be two numbers (Omega_min, Omega_max), got {show(value)}"
        ) from None
    lo = positive(f"{name}[0]", lo)
    hi = positive(f"{name}[1]", hi)
    if hi <= lo:
        raise ValueError(f"{name} must be increasing, got {show(value)}")
    return lo, hi


def memory_bound() -> int:
    """Bytes one call may ask for: :data:`MEMORY_SHARE` of the physical memory
    (``os.sysconf``: ``SC_PHYS_PAGES`` x ``SC_PAGE_SIZE``), or :data:`MEMORY_FALLBACK`."""
    try:
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return MEMORY_FALLBACK
    return int(total * MEMORY_SHARE) if total > 0 else MEMORY_FALLBACK


def memory(name: str, count, bytes_each: int, what: str = "points") -> int:
    """``count`` as an int, if ``count`` items of ``bytes_each`` bytes fit :func:`memory_bound`;
    else ValueError naming ``name``, the request and the bound (before anything is made)."""
    count = int(count)
    need, bound = count * bytes_each, memory_bound()
    if need > bound:
        raise ValueError(
            f"{name}: {count} {what} would need about {need / 2**30:.3g} GiB "
            f"({bytes_each} bytes each), more than the {bound / 2**30:.3g} GiB one call may "
            f"take ({MEMORY_SHARE:g} of the physical memory); ask for fewer"
        )
    return count
