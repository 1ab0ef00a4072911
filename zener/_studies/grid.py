"""Parameter grids of the C sweep: frequencies x isolator parameters, on Dask, into Zarr.

A grid is the Cartesian product of frequencies ``Omega`` and the parameters
``N, xi0, gamma, X0`` of :class:`zener.Params`.  It is cut into *tasks*: one
parameter set x one block of consecutive frequencies, each task one call of
:func:`zener.sweep`.  Without a client the tasks run here, one after another,
each on all cores of the C core; with a ``dask.distributed.Client`` they run
on that cluster as futures, each on one thread of its worker.

With a store, the process that called :func:`grid` writes every finished task
into a Zarr store as its result arrives, each task exactly one chunk of every
variable.  Workers need no access to the store, and a worker that dies loses
only the task it was running.  One process writes a store at a time: a lock
file beside it, held with ``flock`` (the kernel drops it when its holder dies).
Every chunk carries a CRC32C checksum, and every task a digest of its
coordinates, the grid's settings, the engine's version and its values, written
last: a rerun with the same arguments checks every array's metadata against
what it would create, reads what is there, keeps the tasks that verify, and
computes the rest, naming in a warning any stored task that failed.  A store
made by another engine version is computed again in full.

Dask, xarray and Zarr (the ``grid`` extra) are imported only when used.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import hashlib
import importlib
import importlib.metadata
import inspect
import itertools
import json
import math
import os
import re
import shlex
import shutil
import time
import warnings

import numpy as np

from .._base import checks
from .._base.params import Params
from .._output import files
from .._solvers import binding, engine

__all__ = [
    "grid",
    "check",
    "AXES",
    "BLOCK",
    "RETRIES",
    "CLUSTER_THREADS",
    "STORE_FORMAT",
    "StoreDamageWarning",
    "StoreVersionWarning",
    "StoreLockedError",
]

AXES = ("Omega", "N", "xi0", "gamma", "X0")  # dimensions of the Dataset and the store
BLOCK = 25  # frequencies per task: ~0.5 s of one core at the paper's t_end = 600
RETRIES = 2  # extra attempts for a task that raised on a worker
CLUSTER_THREADS = 1  # C threads per task on a cluster: one task per worker thread
STORE_FORMAT = 3  # version of the store layout (2: checksums, digests; 3: engine version)
STORE_ATTR = "zener_grid"  # group attribute with the fingerprint; written last at creation
PENDING_ATTR = "zener_grid_creating"  # group attribute while the store is being created
DIGEST = "digest"  # store-only variable: each task's digest, written after its values
DIGEST_MISSING = 0  # digest fill value: no task stored in that chunk (never a digest)
LOCK_SUFFIX = ".lock"  # the lock file is the store's path plus this, beside the store
REPORT_TASKS = 10  # damaged tasks named one by one in a warning
STATUS_NAMES = engine.STATUSES + ("unknown",)  # status codes in the store index this
STATUS_MISSING = -1  # status fill value: the task of that chunk is not stored yet
DEFAULT = "default"  # Dataset attribute value of a setting left at sweep's default
COST_ALPHA = 0.2  # steps per unit time grow ~ Omega + COST_ALPHA * alpha (measured)
TASK_BYTES = 256  # a task's entries in the task lists (tuples, slices, ints), for memory

# Arguments of zener.sweep that are not settings of the grid: the grid supplies
# them (Omega, p, threads), or they belong to one interactive call.
_NOT_SETTINGS = ("Omega", "p", "threads", "progress", "cancel")
# Settings under which a point depends on its neighbours, so blocks would change results.
_SEQUENTIAL = ("direction",)
# SweepResult fields that are not per-point arrays stored in the grid (``method`` follows
# from the settings and the parameters: zener.engine.auto_method with method "auto").
_NOT_POINT_FIELDS = ("Omega", "params", "settings", "wall_time", "method")

_VAR_ATTRS = {
    "X": {"long_name": "peak |x|/X0 over the window"},
    "Z": {"long_name": "peak |z|/X0 over the window"},
    "X_h1": {"long_name": "first-harmonic amplitude of x over X0"},
    "beta_h1": {"long_name": "first-harmonic phase of x", "units": "rad"},
    "periods": {"long_name": "forcing periods in the window"},
    "settling": {"long_name": "|P1 - P2| / P2, peaks of |x| in the window's halves"},
    "t_settled": {"long_name": "time until the period-to-period change met settle"},
    "steps": {"long_name": "accepted integrator steps"},
    "status": {"long_name": "point status"},
    "unsettled": {
        "long_name": "ok, but settling * max(1, X/Z) > zener.engine.UNSETTLED (not settled)"
    },
}
# Derived from the stored variables when a grid is returned, never stored: a store's
# variables (and so its fingerprint) are those of format 3, which resumes as before.
_DERIVED_FROM = ("settling", "periods", "status", "X", "Z")


def _extra(name: str):
    """Import a module of the ``grid`` extra, saying how to install it if missing."""
    try:
        return importlib.import_module(name)
    except ImportError as e:
        raise ImportError(f"zener.grid needs {name}: pip install 'zener[grid]'") from e


# ---------------------------------------------------------------- validation


def _check_axis(name: str, values, positive: bool) -> np.ndarray:
    """``values`` as a 1-D float array of distinct finite numbers (> 0 if ``positive``)."""
    a = checks.real_array(name, values, "a real number or a 1-D array of them")
    a = np.array(a, dtype=np.float64, ndmin=1)
    if a.ndim != 1:
        raise ValueError(f"{name} must be a scalar or 1-D array, got shape {a.shape}")
    if a.size == 0:
        raise ValueError(f"{name} must hold at least one value, got an empty array")
    bad = ~np.isfinite(a) | ((a <= 0) if positive else False)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        rule = "finite and > 0" if positive else "finite"
        raise ValueError(f"{name} must be {rule}, got {name}[{i}] = {float(a[i])!r}")
    if np.unique(a).size != a.size:
        raise ValueError(
            f"{name} must not repeat a value (it labels a grid axis), got {a.tolist()!r}"
        )
    return np.ascontiguousarray(a)


def _check_coords(coords: dict) -> dict:
    """The axes checked as the engine will check them: the frequencies against the C core's
    bound, and every parameter set as a :class:`zener.Params` (which bounds ``N / xi0``)."""
    binding.frequencies(coords["Omega"], "Omega")
    for values in itertools.product(*(coords[axis] for axis in AXES[1:])):
        Params(**{axis: float(v) for axis, v in zip(AXES[1:], values)})
    return coords


def _sweep_defaults() -> dict:
    """The settings the grid forwards to :func:`zener.sweep`, with sweep's defaults.

    Read from sweep's signature, so every setting of the engine is a grid setting.
    """
    parameters = inspect.signature(engine.sweep).parameters
    return {
        name: p.default for name, p in parameters.items() if name not in _NOT_SETTINGS + _SEQUENTIAL
    }


def _check_settings(given: dict) -> dict:
    """All sweep settings, validated by the engine's own checks, defaults filled in."""
    defaults = _sweep_defaults()
    for name, value in given.items():
        if name in _SEQUENTIAL and value is not None:
            raise ValueError(
                f"{name} is not supported by grid: a sequential sweep makes each "
                f"frequency depend on the previous one, so it cannot be split "
                f"into blocks; got {name}={value!r}"
            )
        if name not in defaults and name not in _SEQUENTIAL:
            raise TypeError(
                f"grid() got an unexpected keyword argument {name!r}; "
                f"sweep settings are {', '.join(defaults)}"
            )
    settings = {**defaults, **{k: v for k, v in given.items() if k in defaults}}
    core = inspect.signature(binding.sweep_settings).parameters
    checked, _ = binding.sweep_settings(**{name: settings[name] for name in core})
    settings.update(checked)
    settings["y0"] = binding.initial_state(settings["y0"])[1]
    return settings


def _check_progress(progress):
    return checks.progress(progress, callback=True)


def _check_client(client):
    if client is None:
        return None
    Client = _extra("distributed").Client
    if not isinstance(client, Client):
        raise ValueError(
            f"client must be a dask.distributed.Client or None, got {type(client).__name__}"
        )
    return client


def store_path(store, option: str = "store"):
    """The store's absolute path (or None): its parent an existing writable directory (for
    the store and its lock file), the path itself a directory or absent, its name and its
    lock file's name within the file system's limit; ValueError naming ``option``."""
    if store is None:
        return None
    if not isinstance(store, (str, os.PathLike)):
        raise ValueError(f"{option} must be a path (str or os.PathLike) or None, got {store!r}")
    path = files.check_parent(option, store)
    if os.path.lexists(path) and not os.path.isdir(path):
        raise ValueError(f"{option} {path!r} exists and is not a directory; refusing to touch it")
    lock = _lock_path(path)
    files.check_name(option, os.path.dirname(lock), os.path.basename(lock), "lock file's name")
    return path


def _check_size(axes: dict, block: int) -> None:
    """ValueError unless the grid's arrays fit the memory bound (:func:`checks.memory`):
    per point its values twice (the results, and what a resumed store holds), and its share
    of a task's bookkeeping (:data:`TASK_BYTES`)."""
    shape = [len(axes[axis]) for axis in AXES]
    values = sum(_field_dtype(name)[0].itemsize for name in _point_fields())
    checks.memory(
        " x ".join(AXES),
        math.prod(shape),
        2 * values + -(-TASK_BYTES // block),
        f"grid points ({' x '.join(map(str, shape))})",
    )


# ---------------------------------------------------------------- tasks


def _point_fields() -> tuple:
    """Names of the per-point arrays of a SweepResult, in its order."""
    return tuple(
        f.name for f in dataclasses.fields(engine.SweepResult) if f.name not in _NOT_POINT_FIELDS
    )


def _field_dtype(name: str):
    """(dtype, fill value) of a variable in the buffers and the store."""
    if name == "status":
        return np.dtype(np.int8), STATUS_MISSING
    if name == "steps":
        return np.dtype(np.int64), -1
    if name == DIGEST:
        return np.dtype(np.uint64), DIGEST_MISSING
    return np.dtype(np.float64), np.nan


def _tasks(shape: tuple, block: int) -> list:
    """Every task as (frequency slice, parameter index), parameter sets outermost."""
    n = shape[0]
    return [
        (slice(start, min(start + block, n)), index)
        for index in np.ndindex(*shape[1:])
        for start in range(0, n, block)
    ]


def _cost(task, coords: dict) -> float:
    """Relative cost of a task, for running the longest first (a short tail on a cluster).

    Accepted steps per unit time grow about as ``Omega + COST_ALPHA * alpha``,
    ``alpha = N / (2 xi0)``: steps per forcing period, and the fast mode of the
    damper in series with the second spring.
    """
    omega, (i_N, i_xi0, _, _) = task
    alpha = coords["N"][i_N] / (2.0 * coords["xi0"][i_xi0])
    return float(np.sum(coords["Omega"][omega] + COST_ALPHA * alpha))


def _region(task) -> tuple:
    """The index of a task's points in arrays of dimensions ``AXES``."""
    omega, index = task
    return (omega,) + tuple(slice(i, i + 1) for i in index)


def _run_task(Omega, N, xi0, gamma, X0, settings: dict, threads, fields: tuple) -> dict:
    """One task: :func:`zener.sweep` over a block of frequencies at one parameter set.

    Runs on a worker; returns the per-point arrays named in ``fields``, status
    as codes into ``STATUS_NAMES``.  An escaped point is a status, not an error.
    """
    r = engine.sweep(Omega, Params(N=N, xi0=xi0, gamma=gamma, X0=X0), threads=threads, **settings)
    codes = {name: i for i, name in enumerate(STATUS_NAMES)}
    out = {name: getattr(r, name) for name in fields if name != "status"}
    # tolist: Python strings, not numpy.str_ ones (see zener._output.files.write_table)
    out["status"] = np.array([codes[s] for s in r.status.tolist()], dtype=np.int8)
    return out


def _task_args(task, coords: dict, settings: dict, threads, fields: tuple) -> tuple:
    omega, index = task
    values = tuple(float(coords[axis][i]) for axis, i in zip(AXES[1:], index))
    return (coords["Omega"][omega],) + values + (settings, threads, fields)


# ---------------------------------------------------------------- store: lock


class StoreLockedError(RuntimeError):
    """The store is being written by another process (its lock is held)."""


class StoreDamageWarning(UserWarning):
    """Stored tasks or metadata that failed verification; the tasks are computed again, the
    metadata restored."""


class StoreVersionWarning(StoreDamageWarning):
    """The store was made by another version of the engine; all its tasks are computed again."""


def _lock_path(path: str) -> str:
    """The lock file of the store at ``path``: beside it, so the store holds only Zarr nodes
    (xarray and zarr warn about any other file in a group); symbolic links resolved, so
    every path to one store names one lock."""
    return os.path.realpath(path) + LOCK_SUFFIX


def _holder(fd: int) -> str:
    """The pid a lock holder wrote into the lock file, as text for a message."""
    try:
        text = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
    except OSError:
        text = ""
    return f"pid {text}" if text.isdigit() else "a process that has not written its pid yet"


@contextlib.contextmanager
def _store_lock(path: str):
    """Hold the store's lock (``flock`` on its lock file) for the duration; or raise.

    The kernel releases an ``flock`` when its holder exits, however it exits,
    so a killed run never leaves the store locked.  A second writer does not
    wait: it gets :class:`StoreLockedError` at once, naming the store and the
    holder's pid.  The holder deletes the lock file when it is done; a process
    that locked a file just deleted that way sees that the path no longer
    names its file, and starts over.
    """
    lock = _lock_path(path)
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise StoreLockedError(
                f"store {path!r} is being written by another zener grid run ({holder}; "
                f"lock file {lock!r}); one writer at a time: wait for it to finish (or stop "
                f"it), then run this again to resume"
            ) from None
        except BaseException:
            os.close(fd)
            raise
        try:
            here, ours = os.stat(lock), os.fstat(fd)
            current = (here.st_dev, here.st_ino) == (ours.st_dev, ours.st_ino)
        except FileNotFoundError:
            current = False
        if current:
            break
        os.close(fd)  # locked a file its previous holder had just removed
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(lock)
        os.close(fd)


# ---------------------------------------------------------------- store: layout


def _codecs() -> tuple:
    """Chunk codecs: zstd, then a CRC32C of the compressed bytes (checked on every read)."""
    codecs = _extra("zarr").codecs
    return codecs.ZstdCodec(), codecs.Crc32cCodec()


def _engine() -> dict:
    """The engine's identity: the package's version, and the C core's (a hash of its sources
    and headers, compiled in), which changes with the core even where the version does not."""
    try:
        version = importlib.metadata.version("zener")
    except importlib.metadata.PackageNotFoundError:  # a bare source tree on sys.path
        version = "unknown"
    return {"zener": version, "core": binding.CORE_VERSION}


def _fingerprint(settings: dict, block: int, fields: tuple) -> dict:
    """What must match for a store's tasks to be reused (besides its coordinates), as JSON.
    Every task's digest starts from it, so a task is tied to the engine that computed it."""
    return json.loads(
        json.dumps(
            {
                "format": STORE_FORMAT,
                "engine": _engine(),
                "settings": settings,
                "block": block,
                "variables": list(fields),
            }
        )
    )


def _mismatches(found: dict, wanted: dict) -> list:
    """Human-readable differences between a store's fingerprint and this run's (the format
    and the engine are examined apart)."""
    diffs = []
    for key in ("block", "variables"):
        if found.get(key) != wanted[key]:
            diffs.append(f"{key} {found.get(key)!r} in the store, {wanted[key]!r} now")
    have = found.get("settings", {})
    for key in sorted(set(have) | set(wanted["settings"])):
        if have.get(key) != wanted["settings"].get(key):
            diffs.append(
                f"{key} {have.get(key)!r} in the store, {wanted['settings'].get(key)!r} now"
            )
    return diffs


def _short(error: BaseException) -> str:
    """A chunk or metadata read error in a few words."""
    text = str(error)
    if "checksum" in text.lower():
        return "checksum mismatch"
    text = f"{type(error).__name__}: {text}" if text else type(error).__name__
    return text if len(text) <= 80 else text[:77] + "..."


def _delete_hint(path: str) -> str:
    return f"delete it and run again: rm -r {shlex.quote(path)}"


def _store_state(path: str) -> str:
    """``"absent"``, ``"empty"`` (a directory), ``"pending"`` (creation interrupted) or
    ``"complete"``; ValueError for anything that is not a zener grid store.  Only reads."""
    if not os.path.lexists(path):
        return "absent"
    if not os.path.isdir(path):
        raise ValueError(f"store {path!r} exists and is not a directory; refusing to touch it")
    if not os.listdir(path):
        return "empty"
    zarr = _extra("zarr")
    try:
        group = zarr.open_group(path, mode="r")
        attrs = group.attrs.asdict()
    except Exception as e:  # zarr raises several types for "not a group here"
        raise ValueError(
            f"store {path!r} exists and is not a Zarr group ({_short(e)}); refusing to touch it"
        ) from None
    if STORE_ATTR in attrs:
        return "complete"
    if PENDING_ATTR in attrs:
        return "pending"
    raise ValueError(
        f"store {path!r} is not a zener grid store (no {STORE_ATTR!r} "
        f"attribute); refusing to touch it. If it is one whose creation was "
        f"interrupted (by a zener older than store format {STORE_FORMAT}), " + _delete_hint(path)
    )


_ZARR_TEMP = re.compile(r".*\.[0-9a-f]{32}\.partial$")  # zarr's own temporary files


def _repair_pending(path: str, fields: tuple) -> None:
    """Empty a store whose creation was interrupted, so it can be created afresh.

    Such a store holds no task (tasks are written only once creation is
    complete); anything else in it -- a chunk of a variable, a file zarr did
    not make -- and it is reported, not deleted.
    """
    ours = {"zarr.json", *AXES, *fields, DIGEST}
    entries = os.listdir(path)
    foreign = [e for e in entries if e not in ours and not _ZARR_TEMP.match(e)]
    chunks = [
        name
        for name in (*fields, DIGEST)
        if any(files for _, _, files in os.walk(os.path.join(path, name, "c")))
    ]
    if foreign or chunks:
        what = ", ".join(
            [f"{e!r} (not a part of a grid store)" for e in foreign]
            + [f"chunks of {name}" for name in chunks]
        )
        raise ValueError(
            f"store {path!r}: its creation was interrupted ({STORE_ATTR!r} "
            f"attribute missing) but it holds {what}; not repairing it "
            f"automatically: " + _delete_hint(path)
        )
    for entry in entries:
        full = os.path.join(path, entry)
        if os.path.isdir(full) and not os.path.islink(full):
            shutil.rmtree(full)
        else:
            os.unlink(full)


def _build(where, coords: dict, fields: tuple, block: int, attributes: dict):
    """A group at ``where`` (a path or a zarr store) with this grid's arrays: the
    coordinates, and the variables empty, chunked one task per chunk."""
    zarr = _extra("zarr")
    group = zarr.create_group(where, zarr_format=3, attributes=attributes)
    for axis, values in coords.items():
        group.create_array(
            axis, data=values, chunks=values.shape, dimension_names=(axis,), compressors=_codecs()
        )
    shape = tuple(len(coords[axis]) for axis in AXES)
    chunks = (block,) + (1,) * (len(AXES) - 1)
    for name in fields + (DIGEST,):
        dtype, fill = _field_dtype(name)
        attrs: dict[str, object] = dict(_VAR_ATTRS.get(name, {}))
        if name == "status":
            attrs.update(
                flag_values=list(range(len(STATUS_NAMES))),
                flag_meanings=" ".join(STATUS_NAMES),
                missing_value=STATUS_MISSING,
            )
        group.create_array(
            name,
            shape=shape,
            chunks=chunks,
            dtype=dtype,
            fill_value=fill,
            dimension_names=AXES,
            attributes=attrs,
            compressors=_codecs(),
        )
    return group


def _create_store(path: str, coords: dict, fingerprint: dict, fields: tuple, block: int):
    """A new store: its arrays, then the fingerprint, which replaces the "being created"
    mark in one write."""
    group = _build(path, coords, fields, block, {PENDING_ATTR: fingerprint})
    _complete(group, fingerprint)
    return group


def _writable(array):
    """``array`` set to write every chunk, even one all at the fill value (an all-NaN X of
    a task that escaped everywhere): every stored task has a file in every variable."""
    return array.with_config({"write_empty_chunks": True})


def _complete(group, fingerprint: dict) -> None:
    """Mark a store complete (the last step of its creation)."""
    group.attrs.put({STORE_ATTR: fingerprint})


# Array metadata that changes no stored byte (fill_value only fills chunks never written,
# and every stored task has all of its chunks): restored in place when altered.  Any
# other difference (data type, shape, chunks, codecs) changes how the chunks were written.
_RESTORABLE = ("fill_value", "attributes", "dimension_names")
# A coordinate's shape (and so its one chunk) is compared through its values.
_COORDINATE_SHAPE = ("shape", "chunk_grid")


def _metadata(array) -> dict:
    """An array's metadata as the JSON of its ``zarr.json``, as this zarr reads it."""
    return json.loads(json.dumps(array.metadata.to_dict()))


def _layout(coords: dict, fields: tuple, block: int) -> dict:
    """Every array's metadata as :func:`_create_store` makes it, by name."""
    group = _build(_extra("zarr").storage.MemoryStore(), coords, fields, block, {})
    return {name: _metadata(array) for name, array in group.arrays()}


def _codec_names(metadata: dict) -> list:
    return [c.get("name") if isinstance(c, dict) else c for c in metadata.get("codecs", [])]


def _layout_diffs(path: str, name: str, found: dict, wanted: dict, skip=()) -> list:
    """How an array's metadata differs from this grid's, as restorable differences (text);
    ValueError for a difference in how its chunks are stored."""
    what = f"coordinate {name}" if name in AXES else f"variable {name}"
    diffs = []
    for key in sorted(set(found) | set(wanted)):
        if key in skip or found.get(key) == wanted.get(key):
            continue
        if key == "attributes" and isinstance(found.get(key), dict):
            have, want = found[key], wanted[key]
            diffs += [
                f"{name} attribute {k} {have.get(k, 'absent')!r} in the store, "
                f"{want.get(k, 'absent')!r} expected"
                for k in sorted(set(have) | set(want))
                if have.get(k) != want.get(k)
            ]
        elif key in _RESTORABLE:
            diffs.append(f"{name} {key} {found.get(key)!r} in the store, {wanted[key]!r} expected")
        elif key == "codecs" and "crc32c" not in _codec_names(found):
            raise ValueError(
                f"store {path!r}: {what} is stored without its CRC32C checksum (codecs "
                f"{', '.join(map(str, _codec_names(found)))}; this zener writes "
                f"{', '.join(_codec_names(wanted))}), so its chunks cannot be verified; "
                f"it cannot be repaired in place: " + _delete_hint(path)
            )
        else:
            raise ValueError(
                f"store {path!r}: the metadata of {what} is altered or damaged: {key} "
                f"{found.get(key, 'absent')!r} in its zarr.json, {wanted.get(key)!r} "
                f"expected, so its chunks cannot be read as written: " + _delete_hint(path)
            )
    return diffs


def _check_format(path: str, found) -> None:
    """ValueError unless the store's fingerprint is of this zener's store format."""
    fmt = found.get("format") if isinstance(found, dict) else None
    if fmt != STORE_FORMAT:
        by = "another"
        if isinstance(fmt, int):
            by = "an older" if fmt < STORE_FORMAT else "a newer"
        raise ValueError(
            f"store {path!r} has store format {fmt!r}, made by {by} zener; this one reads "
            f"and writes format {STORE_FORMAT} only, so it cannot resume it (not touched): "
            + _delete_hint(path)
        )


def _clear_tasks(path: str, fields: tuple) -> None:
    """Delete every stored task's chunks, the digests first; the arrays stay."""
    for name in (DIGEST, *fields):
        with contextlib.suppress(FileNotFoundError):
            shutil.rmtree(os.path.join(path, name, "c"))


def _check_existing(path: str, coords: dict, fingerprint: dict, fields: tuple, block: int):
    """(arrays, new) of this grid in the complete store at ``path``, or ValueError.

    Only reads until every check that refuses a store has passed; then restores
    altered metadata that changes no stored byte (fill values, attributes,
    dimension names), and empties a store made by another engine version (then
    ``new``), each with a warning.
    """
    zarr = _extra("zarr")
    group = zarr.open_group(path, mode="r")
    found = group.attrs[STORE_ATTR]
    _check_format(path, found)
    layout = _layout(coords, fields, block)
    diffs = _mismatches(found, fingerprint)
    if not diffs:
        for axis, values in coords.items():
            try:
                array = group[axis]
                metadata = _metadata(array)
            except KeyError:
                diffs.append(f"coordinate {axis} differs from the store's")
                continue
            except Exception as e:
                raise ValueError(
                    f"store {path!r}: coordinate {axis} is damaged ({_short(e)}); "
                    f"without it the stored tasks cannot be placed: " + _delete_hint(path)
                ) from None
            _layout_diffs(path, axis, metadata, layout[axis], skip=_COORDINATE_SHAPE)
            try:
                stored = array[...]
            except Exception as e:
                raise ValueError(
                    f"store {path!r}: coordinate {axis} is damaged ({_short(e)}); "
                    f"without it the stored tasks cannot be placed: " + _delete_hint(path)
                ) from None
            if not np.array_equal(stored, values):
                diffs.append(f"coordinate {axis} differs from the store's")
    if diffs:
        raise ValueError(
            f"store {path!r} was made with different settings or coordinates: "
            + "; ".join(diffs)
            + ". Refusing to touch it: use another store "
            "or delete this one"
        )
    restore = {}
    for name in (*AXES, *fields, DIGEST):
        try:
            metadata = _metadata(group[name])
        except Exception as e:
            raise ValueError(
                f"store {path!r}: variable {name} is missing or damaged ({_short(e)}); "
                + _delete_hint(path)
            ) from None
        diffs = _layout_diffs(path, name, metadata, layout[name])
        if diffs:
            restore[name] = diffs
    for name in restore:
        with files.atomic_file(os.path.join(path, name, "zarr.json")) as f:
            json.dump(layout[name], f, indent=2)
    if restore:
        warnings.warn(
            f"store {path!r}: the metadata of {', '.join(restore)} had been altered and is "
            f"restored (it changes no stored value; the tasks are verified as always): "
            + "; ".join(d for diffs in restore.values() for d in diffs),
            StoreDamageWarning,
            stacklevel=5,
        )
    group = zarr.open_group(path, mode="r+")
    new = found.get("engine") != fingerprint["engine"]
    if new:
        warnings.warn(
            f"store {path!r} was made by another version of the engine "
            f"({_describe_engine(found.get('engine'))}; this is "
            f"{_describe_engine(fingerprint['engine'])}): none of its tasks is reused, "
            f"every task is computed again",
            StoreVersionWarning,
            stacklevel=5,
        )
        _clear_tasks(path, fields)
        _complete(group, fingerprint)  # after the tasks are gone: a kill before clears again
    return {name: _writable(group[name]) for name in fields + (DIGEST,)}, new


def _describe_engine(engine) -> str:
    if isinstance(engine, dict):
        return f"zener {engine.get('zener')}, C {engine.get('core')}"
    return f"engine {engine!r}"


def _open_store(path: str, coords: dict, fingerprint: dict, fields: tuple, block: int):
    """(arrays, new) of this grid's store at ``path``, created if absent or if its creation
    was interrupted; ValueError for a foreign or damaged one.  Call with the lock held."""
    state = _store_state(path)
    if state == "pending":
        _repair_pending(path, fields)
        warnings.warn(
            f"store {path!r}: its creation had been interrupted (no task was "
            f"stored); created it again",
            StoreDamageWarning,
            stacklevel=4,
        )
        state = "empty"
    if state in ("absent", "empty"):
        group = _create_store(path, coords, fingerprint, fields, block)
        return {name: _writable(group[name]) for name in fields + (DIGEST,)}, True
    return _check_existing(path, coords, fingerprint, fields, block)


# ---------------------------------------------------------------- store: tasks


def _digest_key(fingerprint: dict):
    """The hash state every task digest starts from: the grid's fingerprint."""
    text = json.dumps(fingerprint, sort_keys=True, separators=(",", ":"))
    return hashlib.blake2b(text.encode("utf-8"), digest_size=8, person=b"zener-grid")


def _digest(key, task, coords: dict, values: dict, fields: tuple) -> int:
    """A task's digest: its coordinates and every field's values (little-endian bytes, one
    NaN bit pattern), hashed on top of ``key``; never ``DIGEST_MISSING``."""
    h = key.copy()
    omega, index = task
    h.update(np.ascontiguousarray(coords["Omega"][omega], dtype="<f8").tobytes())
    h.update(np.array([coords[axis][i] for axis, i in zip(AXES[1:], index)], dtype="<f8").tobytes())
    for name in fields:
        v = np.ravel(values[name])
        if v.dtype.kind == "f":
            v = np.where(np.isnan(v), np.nan, v)
        h.update(name.encode("ascii") + b"\0")
        h.update(np.ascontiguousarray(v, dtype=v.dtype.newbyteorder("<")).tobytes())
    return int.from_bytes(h.digest(), "little") or 1


def _read_store(arrays: dict, tasks: list, shape: tuple) -> tuple:
    """(values of every variable, {index in ``tasks``: [unreadable chunks]}).

    Each variable is read whole; if that fails (a chunk whose checksum does
    not match, or that does not decode), it is read again task by task, and
    the chunks that fail are listed by task, their points left at the fill value.
    """
    values: dict[str, np.ndarray] = {}
    unreadable: dict[int, list] = {}
    for name, array in arrays.items():
        try:
            values[name] = array[...]
            continue
        except Exception:
            pass
        dtype, fill = _field_dtype(name)
        buffer = np.full(shape, fill, dtype=dtype)
        for i, task in enumerate(tasks):
            region = _region(task)
            try:
                buffer[region] = array[region]
            except Exception as e:
                unreadable.setdefault(i, []).append(f"{name} chunk: {_short(e)}")
        values[name] = buffer
    return values, unreadable


def _verify(values: dict, unreadable: dict, tasks: list, coords: dict, key, fields: tuple) -> tuple:
    """(stored, {damaged: reason}), tasks by index in ``tasks``: a task is stored when
    every chunk of it decodes and its digest is that of its coordinates and values."""
    stored, damaged = set(), {}
    for i, task in enumerate(tasks):
        region = _region(task)
        digest = values[DIGEST][region].ravel()
        if i in unreadable:
            damaged[i] = "; ".join(unreadable[i])
        elif np.all(digest == DIGEST_MISSING):
            if np.any(values["status"][region] != STATUS_MISSING):
                damaged[i] = (
                    "incomplete: values but no digest (a run stopped between "
                    "two chunk writes, or the digest chunk was deleted)"
                )
        elif np.any(digest != digest[0]) or int(digest[0]) != _digest(
            key, task, coords, {name: values[name][region] for name in fields}, fields
        ):
            damaged[i] = (
                "its chunks do not match its digest (a chunk altered, deleted, "
                "or copied from another task)"
            )
        else:
            stored.add(i)
    return stored, damaged


def _describe_task(task, coords: dict) -> str:
    """A task as its parameter values and frequency block."""
    omega, index = task
    W = coords["Omega"][omega]
    values = " ".join(f"{axis}={float(coords[axis][i])!r}" for axis, i in zip(AXES[1:], index))
    return f"{values} Omega[{omega.start}:{omega.stop}] ({float(W[0])!r} to {float(W[-1])!r})"


def _damage_report(path: str, tasks: list, damaged: dict, coords: dict) -> str:
    """The warning for damaged tasks (by index in ``tasks``): which, and why."""
    listed = [
        f"{_describe_task(tasks[i], coords)}: {why}"
        for i, why in sorted(damaged.items())[:REPORT_TASKS]
    ]
    more = f"; and {len(damaged) - REPORT_TASKS} more" if len(damaged) > REPORT_TASKS else ""
    return (
        f"store {path!r}: {len(damaged)} stored task(s) failed verification and are "
        f"computed again: " + "; ".join(listed) + more
    )


def _write_task(arrays: dict, task, values: dict, digest: int) -> None:
    """Write a task's chunk of every variable, its digest last: the digest marks it stored."""
    region = _region(task)
    shape = (region[0].stop - region[0].start,) + (1,) * (len(AXES) - 1)
    for name, array in arrays.items():
        if name != DIGEST:
            array[region] = np.reshape(values[name], shape)
    arrays[DIGEST][region] = np.full(shape, digest, dtype=np.uint64)


# ---------------------------------------------------------------- running


def _run_local(todo: list, args, threads, on_result) -> None:
    """Tasks one after another in this process, each on ``threads`` C threads."""
    for task in todo:
        on_result(task, _run_task(*args(task, threads)))


def _run_cluster(client, todo: list, args, threads, retries: int, on_result) -> None:
    """Tasks as futures on the client's cluster, handled in the order they finish."""
    as_completed = _extra("distributed").as_completed
    futures = {
        client.submit(_run_task, *args(task, threads), pure=False, retries=retries): task
        for task in todo
    }
    try:
        for future in as_completed(futures):
            on_result(futures.pop(future), future.result())
    except BaseException:
        client.cancel(list(futures))
        raise


def _progress_hook(progress, total: int, initial: int):
    """(update(done), close()) for a tqdm bar, a callable(done, total), or nothing."""
    if progress is True:
        from tqdm.auto import tqdm

        bar = tqdm(total=total, initial=initial, desc="grid", unit="task")
        return (lambda done: bar.update(done - bar.n)), bar.close
    if callable(progress):
        return (lambda done: progress(done, total)), (lambda: None)
    return (lambda done: None), (lambda: None)


def _attrs(settings: dict, block: int) -> dict:
    """Dataset attributes recording the settings (``DEFAULT`` for sweep's own defaults)."""
    attrs = {
        name: DEFAULT if value is None else list(value) if isinstance(value, tuple) else value
        for name, value in settings.items()
    }
    attrs["block"] = block
    return attrs


def _dataset(coords: dict, buffers: dict, attrs: dict):
    xr = _extra("xarray")
    data = {}
    for name, values in buffers.items():
        if name == "status":
            values = np.asarray(STATUS_NAMES)[values]
        data[name] = (AXES, values, _VAR_ATTRS.get(name, {}))
    if all(name in data for name in _DERIVED_FROM):
        flag = engine.unsettled(*(data[name][1] for name in _DERIVED_FROM))
        data["unsettled"] = (AXES, flag, _VAR_ATTRS["unsettled"])
    return xr.Dataset(data, coords={axis: coords[axis] for axis in AXES}, attrs=attrs)


def grid(
    Omega,
    N,
    xi0,
    gamma=0.0,
    X0=1.0,
    *,
    store=None,
    client=None,
    block: int = BLOCK,
    progress=False,
    threads=None,
    retries: int = RETRIES,
    **settings,
):
    """Sweep eq. 18 over the Cartesian product of frequencies and isolator parameters.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0, distinct), scalar or 1-D.  The grid's points
        (the product of every axis's length) must fit the memory bound
        (:func:`zener._base.checks.memory`) at about 140 bytes each.
    N, xi0 : float or array_like
        Stiffness ratio and damping ratio (finite, > 0, distinct), scalar or 1-D.
    gamma : float or array_like, optional
        Cubic stiffness ratio(s) (finite, distinct).  Default 0.
    X0 : float or array_like, optional
        Base amplitude(s) (finite, > 0, distinct).  Default 1.
    store : str or os.PathLike, optional
        Zarr store (a local directory) to write every finished task into as it
        completes; its parent directory must exist.  If it exists it must come
        from a grid with the same coordinates, settings and ``block``; the
        tasks stored in it that verify (every chunk's CRC32C checksum, and the
        task's digest of its coordinates, settings, engine version and values)
        are reused, the others computed, with a :class:`StoreDamageWarning`
        naming any stored task that failed.  Each array's metadata must be what
        this function creates: altered fill values and attributes are restored
        (with a warning), other differences refused.  A store made by another
        engine version (``zener.__version__`` or the C core's
        ``zener_version()``) is computed again in full, with a
        :class:`StoreVersionWarning`.  A store from different arguments, or of
        another store format, raises ValueError and is not modified.  One process
        writes a store at a time: the run holds ``flock`` on ``STORE.lock`` beside it.
    client : dask.distributed.Client, optional
        Run the tasks on this cluster.  Default: in this process, one task
        after another, each on all cores.
    block : int, optional
        Frequencies per task (default ``BLOCK`` = 25; more than ``len(Omega)``
        counts as ``len(Omega)``).  A task should take well
        over the ~1 ms a Dask task costs, and there should be several tasks per
        worker thread.  Tasks run longest first (cost estimated from Omega and
        ``alpha = N / (2 xi0)``), which keeps the tail of a cluster run short.
    progress : bool or callable, optional
        True: a tqdm bar over tasks.  A callable is called as
        ``progress(done, total)`` (in tasks, the stored ones included) after
        each task is stored; an exception it raises stops the run, with
        everything stored so far kept.
    threads : int, optional
        C threads per task.  Default: all cores without a client;
        ``CLUSTER_THREADS`` (1) on a cluster, where each worker thread runs its
        own task, so more would oversubscribe the cores.  Results do not depend
        on it.
    retries : int, optional
        On a cluster, how often a task that raised is run again before the
        grid fails (a task lost with a dead worker is rescheduled by Dask
        anyway).
    **settings
        Any setting of :func:`zener.sweep` (``t_end``, ``window``, ``method``,
        ``rtol``, ``atol``, ``h0``, ``max_steps``, ``y0``, ``coordinates``,
        ``escape_factor``, ``settle``, ...), the same for every task; not
        ``direction``: a sequential sweep cannot be cut into blocks.

    Returns
    -------
    xarray.Dataset
        Dimensions ``(Omega, N, xi0, gamma, X0)``; variables X, Z, X_h1,
        beta_h1, periods, settling, steps and status (strings, as in
        :class:`zener.SweepResult`) and any further per-point field of the
        engine; and ``unsettled`` (bool, :attr:`zener.SweepResult.unsettled`),
        derived from the stored settling, periods, status, X and Z, not stored
        itself (so stores resume as before).  Attributes: every setting
        (``"default"`` where sweep's own default applies), ``block``, and for
        this call ``tasks`` (total),
        ``tasks_run`` (computed now), ``tasks_reused`` (found in the store and
        verified), ``tasks_damaged`` (found but failed verification, so among
        ``tasks_run``), ``wall_time`` (s).

    Raises
    ------
    ValueError
        For a bad argument, naming it and its value, or a store that belongs to
        another grid or store format, or is damaged beyond its tasks
        (coordinates, or metadata that changes how chunks are read, such as a
        missing checksum codec); before anything runs or is written.
    StoreLockedError
        If another process is writing the store (its pid in the message).
    KeyboardInterrupt
        On Ctrl-C; every task finished before it is in the store.

    Warns
    -----
    StoreDamageWarning
        For stored tasks that failed verification (each named by its parameter
        values and frequency block, with the reason), for altered metadata that
        is restored, and for a store whose creation had been interrupted, which
        is created again.
    StoreVersionWarning
        For a store made by another engine version: every task is computed again.

    References
    ----------
    Eq. 18 of the source paper, integrated by :func:`zener.sweep` (Section 7 setup).
    """
    a = _arguments(
        Omega, N, xi0, gamma, X0, store, client, block, progress, threads, retries, settings
    )
    coords, block, path, settings = a["coords"], a["block"], a["path"], a["settings"]
    fields = _point_fields()
    shape = tuple(len(coords[axis]) for axis in AXES)
    tasks = _tasks(shape, block)
    with contextlib.nullcontext() if path is None else _store_lock(path):
        return _compute(
            coords,
            tasks,
            shape,
            fields,
            block,
            path,
            settings,
            a["client"],
            a["progress"],
            threads,
            a["retries"],
        )


def _arguments(
    Omega, N, xi0, gamma, X0, store, client, block, progress, threads, retries, settings: dict
) -> dict:
    """Every argument of :func:`grid` checked, before anything runs or is written."""
    axes = {
        "Omega": _check_axis("Omega", Omega, positive=True),
        "N": _check_axis("N", N, positive=True),
        "xi0": _check_axis("xi0", xi0, positive=True),
        "gamma": _check_axis("gamma", gamma, positive=False),
        "X0": _check_axis("X0", X0, positive=True),
    }
    block = min(checks.integer("block", block, 1), len(axes["Omega"]))  # one task per set at most
    _check_size(axes, block)  # before the parameter sets are checked one by one
    coords = _check_coords(axes)
    checked = dict(
        coords=coords,
        block=block,
        retries=checks.integer("retries", retries, 0),
        threads=checks.threads(threads, binding.C_INT_MAX),
        progress=_check_progress(progress),
        client=_check_client(client),
        path=store_path(store),
        settings=_check_settings(settings),
    )
    _extra("xarray")  # the result needs it: fail now, not after the computation
    if checked["path"] is not None:
        _extra("zarr")
    return checked


def check(
    Omega,
    N,
    xi0,
    gamma=0.0,
    X0=1.0,
    *,
    store=None,
    client=None,
    block: int = BLOCK,
    progress=False,
    threads=None,
    retries: int = RETRIES,
    **settings,
) -> None:
    """Raise what :func:`grid` would raise for these arguments, without running or writing.

    The checks :func:`grid` makes first (values, settings, the store's path);
    the store's contents and its lock are examined by :func:`grid` itself.
    The ``zener grid`` command calls this before it connects to a scheduler.
    """
    _arguments(Omega, N, xi0, gamma, X0, store, client, block, progress, threads, retries, settings)


def _compute(
    coords, tasks, shape, fields, block, path, settings, client, progress, threads, retries
):
    """The body of :func:`grid` once its arguments are checked (and the store locked)."""
    buffers = {}
    for name in fields:
        dtype, fill = _field_dtype(name)
        buffers[name] = np.full(shape, fill, dtype=dtype)
    arrays, stored, damaged = {}, set(), {}
    fingerprint = _fingerprint(settings, block, fields)
    key = _digest_key(fingerprint)
    if path is not None:
        arrays, new = _open_store(path, coords, fingerprint, fields, block)
        if not new:
            values, unreadable = _read_store(arrays, tasks, shape)
            stored, damaged = _verify(values, unreadable, tasks, coords, key, fields)
            for i in stored:
                region = _region(tasks[i])
                for name in fields:
                    buffers[name][region] = values[name][region]
            if damaged:
                warnings.warn(
                    _damage_report(path, tasks, damaged, coords), StoreDamageWarning, stacklevel=3
                )
    todo = sorted(
        (t for i, t in enumerate(tasks) if i not in stored), key=lambda t: -_cost(t, coords)
    )
    n_reused = len(stored)

    update, close = _progress_hook(progress, len(tasks), n_reused)
    done = [n_reused]

    def on_result(task, result):
        region = _region(task)
        values = {
            name: np.reshape(
                np.asarray(result[name], dtype=buffers[name].dtype), buffers[name][region].shape
            )
            for name in fields
        }
        if arrays:
            _write_task(arrays, task, values, _digest(key, task, coords, values, fields))
        for name in fields:
            buffers[name][region] = values[name]
        done[0] += 1
        update(done[0])

    def args(task, n_threads):
        return _task_args(task, coords, settings, n_threads, fields)

    start = time.perf_counter()
    try:
        if client is None:
            _run_local(todo, args, threads, on_result)
        else:
            _run_cluster(
                client,
                todo,
                args,
                CLUSTER_THREADS if threads is None else threads,
                retries,
                on_result,
            )
    finally:
        close()
    attrs = _attrs(settings, block)
    attrs.update(
        tasks=len(tasks),
        tasks_run=len(todo),
        tasks_reused=n_reused,
        tasks_damaged=len(damaged),
        wall_time=time.perf_counter() - start,
    )
    return _dataset(coords, buffers, attrs)
