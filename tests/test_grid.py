"""zener.grid: Cartesian parameter grids, locally and on a real Dask cluster, into Zarr.

Short integrations (t_end of 30-200) keep this file fast; the physics is the
same code path as the paper's 600 time units.
"""
import importlib
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed")
xr = pytest.importorskip("xarray")
zarr = pytest.importorskip("zarr")

import zener
from zener import cli
from zener.grid import grid

# The module itself, also once zener/__init__.py exports the function as zener.grid.
grid_module = importlib.import_module("zener._studies.grid")

# 3 frequency blocks x 4 parameter sets = 12 tasks; gamma = -0.1 at xi0 = 0.1
# throws the mass over the softening barrier near Omega = 0.83 (an escaped point).
GRID = dict(Omega=np.geomspace(0.5, 5.0, 12), N=3.0, xi0=[0.1, 0.5], gamma=[-0.1, 0.05],
            t_end=30.0, block=4)
N_TASKS = 12
# Longer tasks for killing a worker while several are still running: 20 tasks.
SLOW_GRID = dict(Omega=np.geomspace(0.5, 5.0, 20), N=3.0, xi0=[0.1, 0.5], gamma=[-0.1, 0.05],
                 t_end=200.0, block=4)


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def local():
    return grid(**GRID)


def data_only(ds):
    """The Dataset without its attributes (which include this call's task counts)."""
    out = ds.copy()
    out.attrs = {}
    return out


def store_contents(path):
    """Everything a store holds: group attributes, and every array's metadata and values."""
    g = zarr.open_group(path, mode="r")
    arrays = {name: (a.metadata.to_dict(), a[...]) for name, a in g.arrays()}
    return dict(g.attrs), arrays


def assert_same_store(a, b):
    attrs_a, arrays_a = store_contents(a)
    attrs_b, arrays_b = store_contents(b)
    assert attrs_a == attrs_b
    assert arrays_a.keys() == arrays_b.keys()
    for name in arrays_a:
        assert arrays_a[name][0] == arrays_b[name][0], name
        np.testing.assert_array_equal(arrays_a[name][1], arrays_b[name][1], err_msg=name)


def file_snapshot(path):
    """Every file under ``path`` with its modification time and bytes."""
    return {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in Path(path).rglob("*")
            if p.is_file()}


def stored_tasks(path, block):
    """Tasks whose digest (written after their values) is in the store."""
    digest = zarr.open_group(path, mode="r")["digest"][...]
    n = digest.shape[0]
    return sum(int(np.all(digest[s:s + block, i, j, k, l] != 0))
               for s in range(0, n, block) for i, j, k, l in np.ndindex(*digest.shape[1:]))


def test_grid_column_is_the_plain_sweep_at_those_parameters(local):
    r = zener.sweep(GRID["Omega"], zener.Params(N=3.0, xi0=0.1, gamma=-0.1), t_end=30.0)
    col = local.sel(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
    for name in ("X", "Z", "X_h1", "beta_h1", "periods", "settling", "steps"):
        np.testing.assert_array_equal(col[name].values, getattr(r, name), err_msg=name)
    np.testing.assert_array_equal(col.status.values, r.status)
    assert local.X.dims == ("Omega", "N", "xi0", "gamma", "X0")
    assert local.attrs["t_end"] == 30.0 and local.attrs["block"] == 4
    assert local.attrs["tasks"] == N_TASKS == local.attrs["tasks_run"]


def test_escaped_point_is_a_status_in_the_data_not_a_failed_task(local):
    status = local.status.sel(xi0=0.1, gamma=-0.1).values.ravel()
    assert "escaped" in status and "ok" in status
    assert np.isnan(local.X.where(local.status != "ok")).all()


def test_grid_on_the_cluster_equals_the_local_grid_value_for_value(client, local):
    on_cluster = grid(**GRID, client=client)
    xr.testing.assert_identical(data_only(on_cluster), data_only(local))
    assert on_cluster.attrs["tasks_run"] == N_TASKS


def test_task_that_raises_on_a_worker_is_retried(client, local, tmp_path):
    def fail_first_sweep_here():  # runs in each worker process: its next sweep raises
        from zener._solvers import engine
        real = getattr(engine.sweep, "real", engine.sweep)

        def sweep(*args, **kwargs):
            engine.sweep = real
            raise RuntimeError("injected failure of this worker's next task")
        sweep.real = real
        engine.sweep = sweep

    def restore():
        from zener._solvers import engine
        engine.sweep = getattr(engine.sweep, "real", engine.sweep)

    client.run(fail_first_sweep_here)
    try:
        with pytest.raises(RuntimeError, match="injected failure"):
            grid(**GRID, client=client, retries=0, store=tmp_path / "g.zarr")
        client.run(fail_first_sweep_here)
        ds = grid(**GRID, client=client, store=tmp_path / "g.zarr")  # default: 2 retries
    finally:
        client.run(restore)
    xr.testing.assert_identical(data_only(ds), data_only(local))
    assert ds.attrs["tasks_reused"] + ds.attrs["tasks_run"] == N_TASKS


def test_killed_worker_loses_nothing_and_the_run_equals_the_local_one(client, tmp_path):
    pids = client.run(os.getpid)
    killed = []

    def kill_a_busy_worker(done, total):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys and w in pids]
        assert busy, "no task running when the worker was to be killed"
        os.kill(pids[busy[0]], signal.SIGKILL)
        killed.append((busy[0], done))

    store = tmp_path / "killed.zarr"
    ds = grid(**SLOW_GRID, client=client, store=store, progress=kill_a_busy_worker)
    assert killed and killed[0][1] < ds.attrs["tasks"]
    reference = grid(**SLOW_GRID, store=tmp_path / "local.zarr")
    xr.testing.assert_identical(data_only(ds), data_only(reference))
    assert_same_store(store, tmp_path / "local.zarr")
    client.wait_for_workers(2, timeout=60)
    assert client.run(os.getpid).values() != pids.values()  # the nanny restarted it


def test_interrupted_local_run_then_rerun_computes_only_the_missing_tasks(tmp_path,
                                                                           monkeypatch):
    reference = tmp_path / "uninterrupted.zarr"
    grid(**GRID, store=reference)

    def interrupt_after_5(done, total):
        if done == 5:
            raise KeyboardInterrupt  # as Ctrl-C would, between two tasks

    store = tmp_path / "resumed.zarr"
    with pytest.raises(KeyboardInterrupt):
        grid(**GRID, store=store, progress=interrupt_after_5)
    assert stored_tasks(store, GRID["block"]) == 5

    executed = []
    run_task = grid_module._run_task
    monkeypatch.setattr(grid_module, "_run_task",
                        lambda *a, **k: executed.append(a[0]) or run_task(*a, **k))
    ds = grid(**GRID, store=store)
    assert len(executed) == ds.attrs["tasks_run"] == N_TASKS - 5 == 7
    assert ds.attrs["tasks_reused"] == 5
    assert_same_store(store, reference)
    xr.testing.assert_identical(data_only(ds), data_only(grid(**GRID)))


def test_process_killed_with_sigkill_resumes_to_the_uninterrupted_store(tmp_path):
    reference = tmp_path / "uninterrupted.zarr"
    grid(**GRID, store=reference)
    store = tmp_path / "killed.zarr"
    script = textwrap.dedent(f"""
        import time, numpy as np
        from zener.grid import grid
        def tick(done, total):
            print(done, flush=True)
            time.sleep(0.3)
        grid(np.geomspace(0.5, 5.0, 12), N=3.0, xi0=[0.1, 0.5], gamma=[-0.1, 0.05],
             t_end=30.0, block=4, store={str(store)!r}, progress=tick)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        while proc.stdout.readline().strip() != "3":
            assert proc.poll() is None, "the grid process ended before it was killed"
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(30)
        proc.stdout.close()
    n_stored = stored_tasks(store, GRID["block"])
    assert 3 <= n_stored < N_TASKS
    ds = grid(**GRID, store=store)
    assert ds.attrs["tasks_run"] == N_TASKS - n_stored
    assert_same_store(store, reference)


@pytest.mark.parametrize("change, message", [
    (dict(t_end=31.0), "t_end 30.0 in the store, 31.0 now"),
    (dict(Omega=np.geomspace(0.5, 6.0, 12)), "coordinate Omega differs"),
    (dict(gamma=[-0.1]), "coordinate gamma differs"),
    (dict(block=6), "block 4 in the store, 6 now"),
    (dict(method="rk8pd"), "method 'rkf45' in the store, 'rk8pd' now"),
])
def test_store_made_with_other_settings_is_refused_and_untouched(tmp_path, change, message):
    store = tmp_path / "grid.zarr"
    grid(**GRID, store=store)
    before = file_snapshot(store)
    with pytest.raises(ValueError, match="different settings") as e:
        grid(**{**GRID, **change}, store=store)
    assert message in str(e.value) and "Refusing to touch it" in str(e.value)
    assert file_snapshot(store) == before


def test_directory_that_is_not_a_grid_store_is_refused_and_untouched(tmp_path):
    store = tmp_path / "other"
    store.mkdir()
    (store / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not a Zarr group"):
        grid(**GRID, store=store)
    assert [p.name for p in store.iterdir()] == ["notes.txt"]


@pytest.mark.parametrize("change, message", [
    (dict(Omega=[]), "Omega must hold at least one value"),
    (dict(Omega=[1.0, -2.0]), r"Omega must be finite and > 0, got Omega\[1\] = -2.0"),
    (dict(N=0.0), "N must be finite and > 0"),
    (dict(xi0=[0.1, np.nan]), r"xi0 must be finite and > 0, got xi0\[1\] = nan"),
    (dict(gamma="soft"), "gamma must be a real number"),
    (dict(X0=[[1.0]]), "X0 must be a scalar or 1-D array"),
    (dict(xi0=[0.1, 0.1]), "xi0 must not repeat a value"),
    (dict(block=0), "block must be an integer >= 1, got 0"),
    (dict(retries=-1), "retries must be an integer >= 0"),
    (dict(threads=0), "threads must be a positive integer"),
    (dict(t_end=-1.0), "t_end must be > 0"),
    (dict(method="euler"), "method must be one of"),
    (dict(y0=[0.0, 1.0]), "y0 must be three finite numbers"),
    (dict(settle=-1.0), "settle must be > 0"),
    (dict(direction="up"), "direction is not supported by grid"),
    (dict(threads=2 ** 31), "threads must be a positive integer <= 2147483647"),
    (dict(threads=99999999999), "threads must be a positive integer"),
    (dict(max_steps=2 ** 63), "max_steps must be an integer in"),
    (dict(Omega=[1.0, 1e9]), r"Omega must be <= 1e\+08"),
    (dict(gamma=[1 + 2j]), "gamma must be a real number"),
    (dict(N=1e100, xi0=[0.1, 1e-100]), "alpha"),
    (dict(store=3), "store must be a path"),
    (dict(client="tcp://127.0.0.1:8786"), "client must be a dask.distributed.Client"),
    (dict(progress="yes"), "progress must be True, False or a callable"),
])
def test_bad_input_raises_valueerror_naming_the_parameter(tmp_path, change, message):
    store = tmp_path / "never.zarr"
    with pytest.raises(ValueError, match=message):
        grid(**{**GRID, "store": store, **change})
    assert list(tmp_path.iterdir()) == []  # no store, no lock file: checked before anything


def test_zener_and_its_cli_import_without_the_grid_extra():
    script = textwrap.dedent("""
        import sys
        for name in ("dask", "distributed", "xarray", "zarr"):
            sys.modules[name] = None  # as if not installed
        import zener, zener.cli
        from zener.grid import grid
        zener.cli.build_parser()
        try:
            grid([1.0], N=3.0, xi0=0.1)
        except ImportError as e:
            print(e)
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True).stdout
    assert "zener.grid needs xarray: pip install 'zener[grid]'" in out


def test_unknown_setting_is_a_typeerror():
    with pytest.raises(TypeError, match="unexpected keyword argument 'tend'"):
        grid(**GRID, tend=30.0)


def test_cli_grid_applies_each_log_to_the_range_before_it(tmp_path, capsys):
    out = tmp_path / "grid.zarr"
    args = ["grid", "--omega", "1:3:3", "--N", "3", "--xi0", "0.01:1:3", "--log",
            "--gamma", "-0.1,0.01", "--t-end", "30", "--block", "2", "--no-progress",
            "--out", str(out)]
    assert cli.main(args) == 0
    ds = xr.open_zarr(out, consolidated=False)
    np.testing.assert_allclose(ds.Omega, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(ds.xi0, [0.01, 0.1, 1.0])
    np.testing.assert_allclose(ds.gamma, [-0.1, 0.01])
    printed = capsys.readouterr().out
    assert "12 tasks: 12 run, 0 already stored; 18 points:" in printed
    assert cli.main(args) == 0
    assert "12 tasks: 0 run, 12 already stored" in capsys.readouterr().out


def test_cli_grid_issue_example_syntax_parses(tmp_path, capsys):
    out = tmp_path / "g.zarr"
    assert cli.main(["grid", "--omega", "0.5:5:2", "--log", "--xi0", "0.1:1:2", "--log",
                     "--N", "3", "--gamma", "-0.1,0.01", "--t-end", "30", "--no-progress",
                     "--out", str(out)]) == 0
    ds = xr.open_zarr(out, consolidated=False)
    np.testing.assert_allclose(ds.Omega, [0.5, 5.0])
    np.testing.assert_allclose(ds.xi0, [0.1, 1.0])
    assert f"wrote {out}" in capsys.readouterr().out


def test_cli_grid_on_a_scheduler_equals_the_local_grid(client, local, tmp_path, capsys):
    out = tmp_path / "g.zarr"
    assert cli.main(["grid", "--omega", "0.5:5:12", "--log", "--N", "3", "--xi0", "0.1,0.5",
                     "--gamma", "-0.1,0.05", "--t-end", "30", "--block", "4", "--no-progress",
                     "--scheduler", client.scheduler.address, "--out", str(out)]) == 0
    assert "12 tasks: 12 run" in capsys.readouterr().out
    stored = xr.open_zarr(out, consolidated=False).load()
    for name in ("X", "Z", "steps", "settling"):
        np.testing.assert_array_equal(stored[name].values, local[name].values, err_msg=name)


@pytest.mark.parametrize("args, message", [
    (["--log", "--omega", "1"], "--log must follow a range option"),
    (["--omega", "1:x"], "--omega must be START:STOP:NUM"),
    (["--omega", "1", "--xi0", "0:1:3", "--log"], "--xi0 must be START:STOP:NUM"),
])
def test_cli_grid_bad_input_exits_2_with_a_message(tmp_path, capsys, args, message):
    base = {"--omega": "1", "--N": "3", "--xi0": "0.1"}
    given = [a for a in args if a.startswith("--")]
    extra = [x for k, v in base.items() if k not in given for x in (k, v)]
    with pytest.raises(SystemExit) as e:
        cli.main(["grid", *args, *extra, "--no-progress", "--out", str(tmp_path / "x.zarr")])
    assert e.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.zarr").exists()


# ---------------------------------------------------------------- store integrity (issue 11)

def chunk_file(store, name, task_chunk):
    """The file of one chunk: ``task_chunk`` = (frequency block, i_N, i_xi0, i_gamma, i_X0)."""
    return Path(store, name, "c", *map(str, task_chunk))


# Two tasks of GRID: the middle frequency block at (xi0=0.5, gamma=0.05), all ok, and the
# last block at (xi0=0.1, gamma=-0.1).
TASK_A, TASK_B = (1, 0, 1, 1, 0), (2, 0, 0, 0, 0)
TASK_A_NAME = "N=3.0 xi0=0.5 gamma=0.05 X0=1.0 Omega[4:8]"
TASK_B_NAME = "N=3.0 xi0=0.1 gamma=-0.1 X0=1.0 Omega[8:12]"
DATA_ARRAYS = ("X", "Z", "X_h1", "beta_h1", "periods", "settling", "t_settled", "steps",
               "status", "digest")


@pytest.fixture(scope="module")
def reference_store(tmp_path_factory):
    path = tmp_path_factory.mktemp("reference") / "grid.zarr"
    grid(**GRID, store=path)
    return path


@pytest.fixture
def stored(tmp_path, reference_store):
    """A fresh copy of a complete store, to damage."""
    import shutil
    path = tmp_path / "grid.zarr"
    shutil.copytree(reference_store, path)
    return path


def flip_a_byte(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))


def truncate(path):
    path.write_bytes(path.read_bytes()[:7])


def zero(path):
    path.write_bytes(bytes(len(path.read_bytes())))


def empty(path):
    path.write_bytes(b"")


def resume_expecting_damage(store, *names):
    """Rerun on a damaged store: one StoreDamageWarning naming ``names``; the rerun computes
    exactly those tasks and ends with the store and Dataset of an undamaged run."""
    with pytest.warns(grid_module.StoreDamageWarning) as caught:
        ds = grid(**GRID, store=store)
    assert len(caught) == 1
    message = str(caught[0].message)
    for name in names:
        assert name in message, message
    assert f"{len(names)} stored task(s) failed verification" in message
    assert ds.attrs["tasks_run"] == ds.attrs["tasks_damaged"] == len(names)
    assert ds.attrs["tasks_reused"] == N_TASKS - len(names)
    return ds, message


def test_every_chunk_carries_a_crc32c_checksum(reference_store):
    g = zarr.open_group(reference_store, mode="r")
    for name, array in g.arrays():
        codecs = [c["name"] for c in array.metadata.to_dict()["codecs"]]
        assert codecs[-1] == "crc32c", (name, codecs)  # last: it covers the compressed bytes


@pytest.mark.parametrize("damage", [flip_a_byte, truncate, zero, empty])
@pytest.mark.parametrize("name", ["X", "status", "digest"])
def test_damaged_chunk_fails_its_checksum_and_the_task_is_recomputed_with_a_warning(
        stored, reference_store, local, damage, name):
    damage(chunk_file(stored, name, TASK_A))
    ds, message = resume_expecting_damage(stored, TASK_A_NAME)
    assert f"{name} chunk: checksum mismatch" in message
    xr.testing.assert_identical(data_only(ds), data_only(local))
    assert_same_store(stored, reference_store)


def test_deleted_chunk_with_its_status_kept_does_not_pass_as_nan(stored, reference_store, local):
    chunk_file(stored, "X", TASK_A).unlink()  # on f537282: "ok" with X = NaN
    ds, message = resume_expecting_damage(stored, TASK_A_NAME)
    assert "do not match its digest" in message
    assert not np.isnan(ds.X.sel(xi0=0.5, gamma=0.05)).any()
    xr.testing.assert_identical(data_only(ds), data_only(local))
    assert_same_store(stored, reference_store)


@pytest.mark.parametrize("names", [("X",), DATA_ARRAYS], ids=["one variable", "whole task"])
def test_chunks_swapped_between_two_tasks_are_detected(stored, reference_store, local, names):
    for name in names:
        a, b = chunk_file(stored, name, TASK_A), chunk_file(stored, name, TASK_B)
        data_a, data_b = a.read_bytes(), b.read_bytes()
        a.write_bytes(data_b)
        b.write_bytes(data_a)  # each file still passes its checksum: it is a valid chunk
    ds, _ = resume_expecting_damage(stored, TASK_A_NAME, TASK_B_NAME)
    xr.testing.assert_identical(data_only(ds), data_only(local))
    assert_same_store(stored, reference_store)


def test_damaged_coordinate_is_refused_with_the_command_to_fix_it(stored):
    flip_a_byte(chunk_file(stored, "Omega", (0,)))
    with pytest.raises(ValueError, match="coordinate Omega is damaged") as e:
        grid(**GRID, store=stored)
    assert f"rm -r {stored}" in str(e.value)


HOLD_THE_STORE = """
import sys, time, numpy as np
from zener.grid import grid
def tick(done, total):
    print(done, flush=True)
    time.sleep(30)  # holds the store (and its lock) until killed
grid(np.geomspace(0.5, 5.0, 12), N=3.0, xi0=[0.1, 0.5], gamma=[-0.1, 0.05], t_end=30.0,
     block=4, store=sys.argv[1], progress=tick)
"""


def test_second_writer_is_refused_naming_the_holder_and_a_killed_holder_frees_the_store(
        tmp_path, reference_store, capsys):
    store = tmp_path / "grid.zarr"
    holder = subprocess.Popen([sys.executable, "-c", HOLD_THE_STORE, str(store)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "1", "the holder ended early"
        before = file_snapshot(store)
        with pytest.raises(grid_module.StoreLockedError) as e:
            grid(**GRID, store=store)
        assert f"store {str(store)!r} is being written by another zener grid run " \
               f"(pid {holder.pid};" in str(e.value)
        argv = ["grid", "--omega", "0.5:5:12", "--log", "--N", "3", "--xi0", "0.1,0.5",
                "--gamma", "-0.1,0.05", "--t-end", "30", "--block", "4", "--no-progress",
                "--out", str(store)]
        with pytest.raises(SystemExit) as e:
            cli.main(argv)
        assert e.value.code == cli.EXIT_BUSY == 75
        assert f"(pid {holder.pid};" in capsys.readouterr().err
        assert file_snapshot(store) == before  # the loser touched nothing
        holder.kill()  # SIGKILL: the kernel releases its flock
    finally:
        holder.kill()
        holder.wait(30)
        holder.stdout.close()
    ds = grid(**GRID, store=store)
    assert ds.attrs["tasks_reused"] == 1 and ds.attrs["tasks_run"] == N_TASKS - 1
    assert_same_store(store, reference_store)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.zarr"]  # lock file removed


def test_two_runs_started_together_compute_each_task_once(tmp_path, reference_store):
    store = tmp_path / "grid.zarr"
    script = textwrap.dedent(f"""
        import numpy as np
        from zener.grid import grid, StoreLockedError
        try:
            ds = grid(np.geomspace(0.5, 5.0, 12), N=3.0, xi0=[0.1, 0.5], gamma=[-0.1, 0.05],
                      t_end=30.0, block=4, store={str(store)!r})
            print("ran", ds.attrs["tasks_run"])
        except StoreLockedError as e:
            print("locked")
    """)
    procs = [subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [p.communicate(timeout=60) for p in procs]
    outs = sorted(out.strip() for out, _ in results)
    assert all(p.returncode == 0 for p in procs), results
    # Either the second found the store locked, or it started after the first had finished.
    assert outs in (["locked", f"ran {N_TASKS}"], ["ran 0", f"ran {N_TASKS}"]), results
    assert_same_store(store, reference_store)


def test_store_killed_during_creation_is_created_again_on_the_rerun(tmp_path, reference_store):
    store = tmp_path / "grid.zarr"
    script = textwrap.dedent(f"""
        import importlib, os, signal, numpy as np
        grid_module = importlib.import_module("zener._studies.grid")
        # SIGKILL at the last step of creation: every array there, the store not marked done
        grid_module._complete = lambda group, fingerprint: os.kill(os.getpid(), signal.SIGKILL)
        grid_module.grid(np.geomspace(0.5, 5.0, 12), N=3.0, xi0=[0.1, 0.5],
                         gamma=[-0.1, 0.05], t_end=30.0, block=4, store={str(store)!r})
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    assert "zener_grid" not in zarr.open_group(store, mode="r").attrs
    with pytest.warns(grid_module.StoreDamageWarning, match="its creation had been "
                                                            "interrupted"):
        ds = grid(**GRID, store=store)  # on f537282: refused, every time
    assert ds.attrs["tasks_run"] == N_TASKS
    assert_same_store(store, reference_store)


def test_interrupted_creation_holding_other_files_is_reported_with_the_command(tmp_path):
    store = tmp_path / "grid.zarr"
    g = zarr.create_group(store, attributes={grid_module.PENDING_ATTR: {}})
    g.create_array("mine", shape=(2,), dtype="f8")
    with pytest.raises(ValueError, match="its creation was interrupted") as e:
        grid(**GRID, store=store)
    assert "'mine' (not a part of a grid store)" in str(e.value)
    assert f"rm -r {store}" in str(e.value)
    assert (store / "mine").is_dir()


def test_zarr_group_of_someone_else_is_refused_and_untouched(tmp_path):
    store = tmp_path / "other.zarr"
    zarr.create_group(store, attributes={"owner": "someone"})
    before = file_snapshot(store)
    with pytest.raises(ValueError, match="is not a zener grid store"):
        grid(**GRID, store=store)
    assert file_snapshot(store) == before


def test_store_whose_parent_is_missing_is_refused_and_no_tree_created(tmp_path):
    with pytest.raises(ValueError, match="store: directory .* does not exist"):
        grid(**GRID, store=tmp_path / "a" / "b" / "grid.zarr")
    assert list(tmp_path.iterdir()) == []


def test_cli_grid_oversized_threads_exits_2_and_creates_no_store(tmp_path, capsys):
    out = tmp_path / "g.zarr"
    with pytest.raises(SystemExit) as e:
        cli.main(["grid", "--omega", "1,2", "--N", "3", "--xi0", "0.1", "--t-end", "30",
                  "--threads", "99999999999", "--no-progress", "--out", str(out)])
    assert e.value.code == 2
    assert "threads must be a positive integer" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_cli_grid_reports_damaged_tasks_on_stderr(stored, capsys):
    flip_a_byte(chunk_file(stored, "X", TASK_A))
    argv = ["grid", "--omega", "0.5:5:12", "--log", "--N", "3", "--xi0", "0.1,0.5",
            "--gamma", "-0.1,0.05", "--t-end", "30", "--block", "4", "--no-progress",
            "--out", str(stored)]
    assert cli.main(argv) == 0
    out, err = capsys.readouterr()
    assert "12 tasks: 1 run (1 of them found damaged in the store), 11 already stored" in out
    assert f"zener grid: warning: store {str(stored)!r}: 1 stored task(s) failed" in err
    assert TASK_A_NAME in err and "X chunk: checksum mismatch" in err


# ---------------------------------------------------------------- store metadata, engine version

def edit_metadata(store, name, change):
    """Apply ``change`` to the parsed zarr.json of array ``name`` ("" for the group)."""
    path = Path(store, name, "zarr.json")
    metadata = json.loads(path.read_text())
    change(metadata)
    path.write_text(json.dumps(metadata, indent=2))


def fingerprint_of(store):
    return json.loads(Path(store, "zarr.json").read_text())["attributes"]["zener_grid"]


def without_crc32c(metadata):
    metadata["codecs"] = [c for c in metadata["codecs"] if c["name"] != "crc32c"]


def without_zstd(metadata):
    metadata["codecs"] = [c for c in metadata["codecs"] if c["name"] != "zstd"]


def big_endian(metadata):
    metadata["codecs"][0]["configuration"]["endian"] = "big"


def test_clean_rerun_on_an_intact_store_reuses_every_task_and_writes_nothing(stored, local):
    before = file_snapshot(stored)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = grid(**GRID, store=stored)
    assert ds.attrs["tasks_run"] == 0 and ds.attrs["tasks_reused"] == N_TASKS
    assert file_snapshot(stored) == before  # bytes and modification times
    xr.testing.assert_identical(data_only(ds), data_only(local))


@pytest.mark.parametrize("name", ["X", "status", "digest", "Omega"])
def test_array_without_its_checksum_codec_is_refused_untouched_with_the_command_to_fix_it(
        stored, name):
    edit_metadata(stored, name, without_crc32c)  # on eb55359 X: all recomputed, unchecksummed
    before = file_snapshot(stored)
    kind = "coordinate" if name == "Omega" else "variable"
    with pytest.raises(ValueError, match=f"{kind} {name} is stored without its CRC32C "
                                         f"checksum") as e:
        grid(**GRID, store=stored)
    assert "cannot be repaired in place" in str(e.value) and f"rm -r {stored}" in str(e.value)
    assert file_snapshot(stored) == before


@pytest.mark.parametrize("name, change, shown", [
    ("X", without_zstd, "codecs"),
    ("steps", big_endian, "codecs"),
    ("X", lambda m: m.update(data_type="float32"), "data_type 'float32' in its zarr.json, "
                                                    "'float64' expected"),
    ("digest", lambda m: m["chunk_grid"]["configuration"].update(chunk_shape=[2, 1, 1, 1, 1]),
     "chunk_grid"),
    ("gamma", lambda m: m.update(data_type="float32"), "coordinate gamma"),
], ids=["no zstd", "big-endian", "dtype", "chunks", "coordinate dtype"])
def test_metadata_that_changes_how_chunks_are_read_is_refused_untouched(stored, name, change,
                                                                       shown):
    edit_metadata(stored, name, change)
    before = file_snapshot(stored)
    with pytest.raises(ValueError, match="is altered or damaged") as e:
        grid(**GRID, store=stored)
    assert shown in str(e.value) and f"rm -r {stored}" in str(e.value)
    assert file_snapshot(stored) == before


@pytest.mark.parametrize("name, change, shown", [
    ("X", lambda m: m.update(fill_value=0.0), "X fill_value 0.0 in the store, 'NaN' expected"),
    ("status", lambda m: m.update(fill_value=0), "status fill_value 0 in the store, -1 expected"),
    ("digest", lambda m: m.update(fill_value=7), "digest fill_value 7 in the store, 0 expected"),
    ("status", lambda m: m["attributes"].update(flag_meanings="escaped ok"),
     "status attribute flag_meanings 'escaped ok' in the store, 'ok escaped max_steps"),
    ("status", lambda m: m["attributes"].update(flag_values=[1, 0]),
     "status attribute flag_values [1, 0] in the store, [0, 1, 2"),
    ("status", lambda m: m["attributes"].pop("missing_value"),
     "status attribute missing_value 'absent' in the store, -1 expected"),
    ("X", lambda m: m.update(dimension_names=["xi0", "Omega", "N", "gamma", "X0"]),
     "X dimension_names ['xi0', 'Omega'"),
    ("Omega", lambda m: m.update(fill_value=1.0), "Omega fill_value 1.0 in the store, 0.0"),
], ids=["X fill", "status fill", "digest fill", "flag_meanings", "flag_values",
        "missing_value", "dimension_names", "coordinate fill"])
def test_altered_metadata_that_changes_no_stored_value_is_restored_with_a_warning(
        stored, reference_store, local, name, change, shown):
    edit_metadata(stored, name, change)  # on eb55359: passed unnoticed, and stayed
    with pytest.warns(grid_module.StoreDamageWarning) as caught:
        ds = grid(**GRID, store=stored)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert f"the metadata of {name} had been altered and is restored" in message, message
    assert shown in message, message
    assert ds.attrs["tasks_run"] == 0 and ds.attrs["tasks_reused"] == N_TASKS
    xr.testing.assert_identical(data_only(ds), data_only(local))
    assert_same_store(stored, reference_store)


def test_altered_fill_value_is_restored_before_a_deleted_chunk_is_read(stored, reference_store,
                                                                       local):
    edit_metadata(stored, "X", lambda m: m.update(fill_value=1.0))
    chunk_file(stored, "X", TASK_A).unlink()  # would read as X = 1.0, a plausible value
    with pytest.warns(grid_module.StoreDamageWarning) as caught:
        ds = grid(**GRID, store=stored)
    messages = [str(w.message) for w in caught]
    assert len(messages) == 2 and "X fill_value 1.0 in the store" in messages[0]
    assert TASK_A_NAME in messages[1] and "do not match its digest" in messages[1]
    assert ds.attrs["tasks_run"] == ds.attrs["tasks_damaged"] == 1
    xr.testing.assert_identical(data_only(ds), data_only(local))
    assert_same_store(stored, reference_store)


def test_store_records_the_engine_version_of_zener_and_of_its_c_core(reference_store):
    from zener._core import ffi, lib
    core = ffi.string(lib.zener_version()).decode()
    assert fingerprint_of(reference_store)["engine"] == {"zener": zener.__version__,
                                                         "core": core}
    assert core.startswith("core ") and " gsl " in core


def fake_engine(key):
    def change(metadata):
        metadata["attributes"]["zener_grid"].setdefault("engine", {})[key] = "0.0.1-other"
    return change


@pytest.mark.parametrize("key", ["zener", "core"])
def test_store_made_by_another_engine_version_is_computed_again_with_a_warning(
        stored, reference_store, local, key):
    edit_metadata(stored, "", fake_engine(key))  # on eb55359: all 12 tasks reused
    with pytest.warns(grid_module.StoreVersionWarning) as caught:
        ds = grid(**GRID, store=stored)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert "was made by another version of the engine" in message and "0.0.1-other" in message
    assert "every task is computed again" in message
    assert ds.attrs["tasks_run"] == N_TASKS and ds.attrs["tasks_reused"] == 0
    xr.testing.assert_identical(data_only(ds), data_only(local))
    assert_same_store(stored, reference_store)  # the fingerprint now this engine's


def test_recomputing_a_store_of_another_engine_interrupted_resumes_without_its_old_tasks(
        stored, reference_store):
    edit_metadata(stored, "", fake_engine("core"))

    def interrupt_after_3(done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.warns(grid_module.StoreVersionWarning), pytest.raises(KeyboardInterrupt):
        grid(**GRID, store=stored, progress=interrupt_after_3)
    assert stored_tasks(stored, GRID["block"]) == 3  # the old ones are gone
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = grid(**GRID, store=stored)
    assert ds.attrs["tasks_reused"] == 3 and ds.attrs["tasks_run"] == N_TASKS - 3
    assert_same_store(stored, reference_store)


def test_store_of_another_engine_stopped_before_its_new_fingerprint_is_cleared_again(
        stored, reference_store, monkeypatch):
    edit_metadata(stored, "", fake_engine("core"))

    def stop(group, fingerprint):
        raise KeyboardInterrupt  # as a kill after the old tasks were deleted

    with monkeypatch.context() as m:
        m.setattr(grid_module, "_complete", stop)
        with pytest.warns(grid_module.StoreVersionWarning), pytest.raises(KeyboardInterrupt):
            grid(**GRID, store=stored)
    assert stored_tasks(stored, GRID["block"]) == 0
    with pytest.warns(grid_module.StoreVersionWarning):
        ds = grid(**GRID, store=stored)  # still the old fingerprint: the same warning
    assert ds.attrs["tasks_run"] == N_TASKS
    assert_same_store(stored, reference_store)


@pytest.mark.parametrize("offset, by", [(-1, "an older"), (1, "a newer")])
def test_store_of_another_format_is_refused_untouched_with_the_command_to_fix_it(stored, offset,
                                                                                 by):
    fmt = grid_module.STORE_FORMAT + offset

    def change(metadata):
        metadata["attributes"]["zener_grid"]["format"] = fmt
        if offset < 0:
            del metadata["attributes"]["zener_grid"]["engine"]  # as format 2 had none

    edit_metadata(stored, "", change)
    before = file_snapshot(stored)
    with pytest.raises(ValueError, match=f"has store format {fmt}, made by {by} zener; this "
                                         f"one reads and writes format "
                                         f"{grid_module.STORE_FORMAT} only") as e:
        grid(**GRID, store=stored)
    assert f"rm -r {stored}" in str(e.value)
    assert file_snapshot(stored) == before


def test_core_version_hash_changes_with_the_content_of_any_c_file(tmp_path):
    cmake = shutil.which("cmake", path=str(Path(sys.executable).parent)) or shutil.which("cmake")
    if cmake is None:
        pytest.skip("cmake not found")
    root = Path(__file__).resolve().parents[1]
    names = ["csrc/model.c", "csrc/zener.h"]
    for name in names:
        (tmp_path / name).parent.mkdir(exist_ok=True)
        shutil.copy(root / name, tmp_path / name)
    out = tmp_path / "hash.h"

    def core_hash():
        subprocess.run([cmake, f"-DROOT={tmp_path}", f"-DFILES={'|'.join(names)}",
                        f"-DOUT={out}", "-P", str(root / "tools" / "core_hash.cmake")],
                       check=True)
        return out.read_text()

    original = core_hash()
    assert core_hash() == original and "#define ZENER_CORE_HASH" in original
    for name in names:
        text = (tmp_path / name).read_text()
        (tmp_path / name).write_text(text + "\n")  # one byte more
        assert core_hash() != original, name
        (tmp_path / name).write_text(text)
        assert core_hash() == original


def test_cli_grid_reports_a_store_of_another_engine_on_stderr(stored, capsys):
    edit_metadata(stored, "", fake_engine("zener"))
    argv = ["grid", "--omega", "0.5:5:12", "--log", "--N", "3", "--xi0", "0.1,0.5",
            "--gamma", "-0.1,0.05", "--t-end", "30", "--block", "4", "--no-progress",
            "--out", str(stored)]
    assert cli.main(argv) == 0
    out, err = capsys.readouterr()
    assert "12 tasks: 12 run, 0 already stored" in out
    assert f"zener grid: warning: store {str(stored)!r} was made by another version of the " \
           f"engine (zener 0.0.1-other" in err
