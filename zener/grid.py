"""Parameter grids of the C sweep: frequencies x isolator parameters, on Dask, into Zarr.

A grid is the Cartesian product of frequencies ``Omega`` and the parameters
``N, xi0, gamma, X0`` of :class:`zener.Params`.  It is cut into *tasks*: one
parameter set x one block of consecutive frequencies, each task one call of
:func:`zener.sweep`.  Without a client the tasks run here, one after another,
each on all cores of the C core; with a ``dask.distributed.Client`` they run
on that cluster as futures, each on one thread of its worker.

With a store, the process that called :func:`grid` writes every finished task
into a Zarr store as its result arrives: one writer, and each task fills
exactly one chunk of every variable, so no two writes ever touch the same
file.  Workers need no access to the store, and a worker that dies loses only
the task it was running.  A rerun with the same arguments reads what is
there and computes only the missing tasks.

Dask, xarray and Zarr (the ``grid`` extra) are imported only when used.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import json
import os
import time

import numpy as np

from . import _binding, _checks, engine
from .params import Params

__all__ = ["grid", "AXES", "BLOCK", "RETRIES", "CLUSTER_THREADS", "STORE_FORMAT"]

AXES = ("Omega", "N", "xi0", "gamma", "X0")   # dimensions of the Dataset and the store
BLOCK = 25               # frequencies per task: ~0.5 s of one core at the paper's t_end = 600
RETRIES = 2              # extra attempts for a task that raised on a worker
CLUSTER_THREADS = 1      # C threads per task on a cluster: one task per worker thread
STORE_FORMAT = 1         # version of the store layout below
STORE_ATTR = "zener_grid"  # group attribute with the fingerprint; written last at creation
STATUS_NAMES = engine.STATUSES + ("unknown",)  # status codes in the store index this
STATUS_MISSING = -1      # status fill value: the task of that chunk is not stored yet
DEFAULT = "default"      # Dataset attribute value of a setting left at sweep's default
COST_ALPHA = 0.2         # steps per unit time grow ~ Omega + COST_ALPHA * alpha (measured)

# Arguments of zener.sweep that are not settings of the grid: the grid supplies
# them (Omega, p, threads), or they belong to one interactive call.
_NOT_SETTINGS = ("Omega", "p", "threads", "progress", "cancel")
# Settings under which a point depends on its neighbours, so blocks would change results.
_SEQUENTIAL = ("direction",)
# SweepResult fields that are not per-point arrays.
_NOT_POINT_FIELDS = ("Omega", "params", "settings", "wall_time")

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
}


def _extra(name: str):
    """Import a module of the ``grid`` extra, saying how to install it if missing."""
    try:
        return importlib.import_module(name)
    except ImportError as e:
        raise ImportError(f"zener.grid needs {name}: pip install 'zener[grid]'") from e


# ---------------------------------------------------------------- validation

def _check_axis(name: str, values, positive: bool) -> np.ndarray:
    """``values`` as a 1-D float array of distinct finite numbers (> 0 if ``positive``)."""
    try:
        a = np.array(values, dtype=np.float64, ndmin=1)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number or a 1-D array of them, "
                         f"got {values!r}") from None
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
        raise ValueError(f"{name} must not repeat a value (it labels a grid axis), "
                         f"got {a.tolist()!r}")
    return np.ascontiguousarray(a)


def _sweep_defaults() -> dict:
    """The settings the grid forwards to :func:`zener.sweep`, with sweep's defaults.

    Read from sweep's signature, so every setting of the engine is a grid setting.
    """
    params = inspect.signature(engine.sweep).parameters
    return {name: p.default for name, p in params.items()
            if name not in _NOT_SETTINGS + _SEQUENTIAL}


def _check_settings(given: dict) -> dict:
    """All sweep settings, validated by the engine's own checks, defaults filled in."""
    defaults = _sweep_defaults()
    for name, value in given.items():
        if name in _SEQUENTIAL and value is not None:
            raise ValueError(f"{name} is not supported by grid: a sequential sweep makes each "
                             f"frequency depend on the previous one, so it cannot be split "
                             f"into blocks; got {name}={value!r}")
        if name not in defaults and name not in _SEQUENTIAL:
            raise TypeError(f"grid() got an unexpected keyword argument {name!r}; "
                            f"sweep settings are {', '.join(defaults)}")
    settings = {**defaults, **{k: v for k, v in given.items() if k in defaults}}
    core = inspect.signature(_binding.sweep_settings).parameters
    checked, _ = _binding.sweep_settings(**{name: settings[name] for name in core})
    settings.update(checked)
    settings["y0"] = _binding.initial_state(settings["y0"])[1]
    return settings


def _check_progress(progress):
    if not (isinstance(progress, bool) or callable(progress)):
        raise ValueError(f"progress must be True, False or a callable(done, total), "
                         f"got {progress!r}")
    return progress


def _check_client(client):
    if client is None:
        return None
    Client = _extra("distributed").Client
    if not isinstance(client, Client):
        raise ValueError(f"client must be a dask.distributed.Client or None, "
                         f"got {type(client).__name__}")
    return client


def _check_store(store):
    if store is not None and not isinstance(store, (str, os.PathLike)):
        raise ValueError(f"store must be a path (str or os.PathLike) or None, got {store!r}")
    return None if store is None else os.fspath(store)


# ---------------------------------------------------------------- tasks

def _point_fields() -> tuple:
    """Names of the per-point arrays of a SweepResult, in its order."""
    return tuple(f.name for f in dataclasses.fields(engine.SweepResult)
                 if f.name not in _NOT_POINT_FIELDS)


def _field_dtype(name: str):
    """(dtype, fill value) of a variable in the buffers and the store."""
    if name == "status":
        return np.dtype(np.int8), STATUS_MISSING
    if name == "steps":
        return np.dtype(np.int64), -1
    return np.dtype(np.float64), np.nan


def _tasks(shape: tuple, block: int) -> list:
    """Every task as (frequency slice, parameter index), parameter sets outermost."""
    n = shape[0]
    return [(slice(start, min(start + block, n)), index)
            for index in np.ndindex(*shape[1:]) for start in range(0, n, block)]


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
    r = engine.sweep(Omega, Params(N=N, xi0=xi0, gamma=gamma, X0=X0), threads=threads,
                     **settings)
    codes = {name: i for i, name in enumerate(STATUS_NAMES)}
    out = {name: getattr(r, name) for name in fields if name != "status"}
    out["status"] = np.array([codes[s] for s in r.status], dtype=np.int8)
    return out


def _task_args(task, coords: dict, settings: dict, threads, fields: tuple) -> tuple:
    omega, index = task
    values = tuple(float(coords[axis][i]) for axis, i in zip(AXES[1:], index))
    return (coords["Omega"][omega],) + values + (settings, threads, fields)


# ---------------------------------------------------------------- store

def _fingerprint(settings: dict, block: int, fields: tuple) -> dict:
    """What must match for a store to be resumed (besides its coordinates), as JSON."""
    return json.loads(json.dumps({"format": STORE_FORMAT, "settings": settings,
                                  "block": block, "variables": list(fields)}))


def _mismatches(found: dict, wanted: dict) -> list:
    """Human-readable differences between a store's fingerprint and this run's."""
    diffs = []
    for key in ("format", "block", "variables"):
        if found.get(key) != wanted[key]:
            diffs.append(f"{key} {found.get(key)!r} in the store, {wanted[key]!r} now")
    have = found.get("settings", {})
    for key in sorted(set(have) | set(wanted["settings"])):
        if have.get(key) != wanted["settings"].get(key):
            diffs.append(f"{key} {have.get(key)!r} in the store, "
                         f"{wanted['settings'].get(key)!r} now")
    return diffs


def _check_existing(path: str, coords: dict, fingerprint: dict) -> None:
    """Raise ValueError unless the store at ``path`` is this grid's; only reads it."""
    zarr = _extra("zarr")
    try:
        group = zarr.open_group(path, mode="r")
    except Exception as e:  # zarr raises several types for "not a group here"
        raise ValueError(f"store {path!r} exists and is not a Zarr group ({e}); "
                         f"refusing to touch it") from None
    found = group.attrs.get(STORE_ATTR)
    if found is None:
        raise ValueError(f"store {path!r} is not a zener grid store (no {STORE_ATTR!r} "
                         f"attribute; was its creation interrupted?); refusing to touch it")
    diffs = _mismatches(found, fingerprint)
    for axis, values in coords.items():
        stored = group[axis][...] if axis in group else None
        if stored is None or not np.array_equal(stored, values):
            diffs.append(f"coordinate {axis} differs from the store's")
    if diffs:
        raise ValueError(f"store {path!r} was made with different settings or coordinates: "
                         + "; ".join(diffs) + ". Refusing to touch it: use another store "
                         "or delete this one")


def _create_store(path: str, coords: dict, fingerprint: dict, fields: tuple, block: int):
    """A new store: coordinates, empty variables chunked one task per chunk, fingerprint last."""
    zarr = _extra("zarr")
    group = zarr.open_group(path, mode="w-", zarr_format=3)
    for axis, values in coords.items():
        group.create_array(axis, data=values, chunks=values.shape, dimension_names=(axis,))
    shape = tuple(len(coords[axis]) for axis in AXES)
    chunks = (block,) + (1,) * (len(AXES) - 1)
    for name in fields:
        dtype, fill = _field_dtype(name)
        attrs = dict(_VAR_ATTRS.get(name, {}))
        if name == "status":
            attrs.update(flag_values=list(range(len(STATUS_NAMES))),
                         flag_meanings=" ".join(STATUS_NAMES), missing_value=STATUS_MISSING)
        group.create_array(name, shape=shape, chunks=chunks, dtype=dtype, fill_value=fill,
                           dimension_names=AXES, attributes=attrs)
    group.attrs[STORE_ATTR] = fingerprint
    return group


def _open_store(path: str, coords: dict, fingerprint: dict, fields: tuple, block: int):
    """This grid's store at ``path``, created if absent; a foreign one raises ValueError."""
    zarr = _extra("zarr")
    if not os.path.exists(path):
        return _create_store(path, coords, fingerprint, fields, block)
    _check_existing(path, coords, fingerprint)
    return zarr.open_group(path, mode="r+")


def _write_task(arrays: dict, task, result: dict) -> None:
    """Write a task's chunk of every variable, status last: a stored status marks it done."""
    region = _region(task)
    shape = (region[0].stop - region[0].start,) + (1,) * (len(AXES) - 1)
    for name in sorted(arrays, key=lambda n: n == "status"):
        arrays[name][region] = np.reshape(result[name], shape)


# ---------------------------------------------------------------- running

def _run_local(todo: list, args, threads, on_result) -> None:
    """Tasks one after another in this process, each on ``threads`` C threads."""
    for task in todo:
        on_result(task, _run_task(*args(task, threads)))


def _run_cluster(client, todo: list, args, threads, retries: int, on_result) -> None:
    """Tasks as futures on the client's cluster, handled in the order they finish."""
    as_completed = _extra("distributed").as_completed
    futures = {client.submit(_run_task, *args(task, threads), pure=False, retries=retries): task
               for task in todo}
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
    attrs = {name: DEFAULT if value is None else list(value) if isinstance(value, tuple)
             else value for name, value in settings.items()}
    attrs["block"] = block
    return attrs


def _dataset(coords: dict, buffers: dict, attrs: dict):
    xr = _extra("xarray")
    data = {}
    for name, values in buffers.items():
        if name == "status":
            values = np.asarray(STATUS_NAMES)[values]
        data[name] = (AXES, values, _VAR_ATTRS.get(name, {}))
    return xr.Dataset(data, coords={axis: coords[axis] for axis in AXES}, attrs=attrs)


def grid(Omega, N, xi0, gamma=0.0, X0=1.0, *, store=None, client=None, block: int = BLOCK,
         progress=False, threads=None, retries: int = RETRIES, **settings):
    """Sweep eq. 18 over the Cartesian product of frequencies and isolator parameters.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (finite, > 0, distinct), scalar or 1-D.
    N, xi0 : float or array_like
        Stiffness ratio and damping ratio (finite, > 0, distinct), scalar or 1-D.
    gamma : float or array_like, optional
        Cubic stiffness ratio(s) (finite, distinct).  Default 0.
    X0 : float or array_like, optional
        Base amplitude(s) (finite, > 0, distinct).  Default 1.
    store : str or os.PathLike, optional
        Zarr store (a local directory) to write every finished task into as it
        completes.  If it exists it must come from a grid with the same
        coordinates, settings and ``block``; only its missing tasks are then
        computed.  A store from different arguments raises ValueError and is
        not modified.
    client : dask.distributed.Client, optional
        Run the tasks on this cluster.  Default: in this process, one task
        after another, each on all cores.
    block : int, optional
        Frequencies per task (default ``BLOCK`` = 25).  A task should take well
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
        engine.  Attributes: every setting (``"default"`` where sweep's own
        default applies), ``block``, and for this call ``tasks`` (total),
        ``tasks_run`` (computed now), ``tasks_reused`` (found in the store),
        ``wall_time`` (s).

    Raises
    ------
    ValueError
        For a bad argument, naming it and its value, or a store that belongs to
        another grid; before anything runs or is written.
    KeyboardInterrupt
        On Ctrl-C; every task finished before it is in the store.

    References
    ----------
    Eq. 18 of the source paper, integrated by :func:`zener.sweep` (Section 7 setup).
    """
    coords = {"Omega": _check_axis("Omega", Omega, positive=True),
              "N": _check_axis("N", N, positive=True),
              "xi0": _check_axis("xi0", xi0, positive=True),
              "gamma": _check_axis("gamma", gamma, positive=False),
              "X0": _check_axis("X0", X0, positive=True)}
    block = _checks.integer("block", block, 1)
    retries = _checks.integer("retries", retries, 0)
    _checks.threads(threads)
    progress = _check_progress(progress)
    client = _check_client(client)
    path = _check_store(store)
    settings = _check_settings(settings)
    _extra("xarray")  # the result needs it: fail now, not after the computation
    fields = _point_fields()

    shape = tuple(len(coords[axis]) for axis in AXES)
    tasks = _tasks(shape, block)
    buffers = {}
    for name in fields:
        dtype, fill = _field_dtype(name)
        buffers[name] = np.full(shape, fill, dtype=dtype)
    arrays = {}
    if path is not None:
        group = _open_store(path, coords, _fingerprint(settings, block, fields), fields, block)
        arrays = {name: group[name] for name in fields}
        buffers = {name: arrays[name][...] for name in fields}
    todo = sorted((t for t in tasks if not np.all(buffers["status"][_region(t)] >= 0)),
                  key=lambda t: -_cost(t, coords))
    n_reused = len(tasks) - len(todo)

    update, close = _progress_hook(progress, len(tasks), n_reused)
    done = [n_reused]

    def on_result(task, result):
        if arrays:
            _write_task(arrays, task, result)
        region = _region(task)
        for name in fields:
            buffers[name][region] = np.reshape(result[name], buffers[name][region].shape)
        done[0] += 1
        update(done[0])

    def args(task, n_threads):
        return _task_args(task, coords, settings, n_threads, fields)

    start = time.perf_counter()
    try:
        if client is None:
            _run_local(todo, args, threads, on_result)
        else:
            _run_cluster(client, todo, args, CLUSTER_THREADS if threads is None else threads,
                         retries, on_result)
    finally:
        close()
    attrs = _attrs(settings, block)
    attrs.update(tasks=len(tasks), tasks_run=len(todo), tasks_reused=n_reused,
                 wall_time=time.perf_counter() - start)
    return _dataset(coords, buffers, attrs)
