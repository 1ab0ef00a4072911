"""zener._output.files: output paths checked before the work, every file written atomically."""
import dataclasses
import errno
import os
import stat
import subprocess

import numpy as np
import pytest

from zener import Params, engine
from zener._output.files import (Terminated, atomic_file, atomic_path, check_directory, check_file,
                           write_table)


def files(directory):
    return sorted(p.name for p in directory.iterdir())


def test_atomic_file_replaces_the_target_only_when_complete(tmp_path):
    target = tmp_path / "a.csv"
    target.write_text("old\n")
    with atomic_file(target) as f:
        f.write("new\n")
        assert target.read_text() == "old\n"  # not yet: the content is in a temporary file
        assert len(files(tmp_path)) == 2
    assert target.read_text() == "new\n"
    assert files(tmp_path) == ["a.csv"]


@pytest.mark.parametrize("error", [RuntimeError("disk full"), KeyboardInterrupt(), Terminated()])
def test_failure_or_interrupt_midway_removes_the_temporary_and_keeps_the_old_file(tmp_path,
                                                                                  error):
    target = tmp_path / "a.csv"
    target.write_text("old\n")
    with pytest.raises(type(error)):
        with atomic_file(target) as f:
            f.write("half a fi")
            raise error
    assert target.read_text() == "old\n"
    assert files(tmp_path) == ["a.csv"]


def test_new_file_gets_the_permissions_open_would_give(tmp_path):
    umask = os.umask(0o022)
    try:
        with atomic_file(tmp_path / "a.csv") as f:
            f.write("x")
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "a.csv").stat().st_mode) == 0o644  # not mkstemp's 0o600


def test_a_symbolic_link_is_written_through(tmp_path):
    real = tmp_path / "real.csv"
    real.write_text("old")
    (tmp_path / "link.csv").symlink_to(real)
    with atomic_file(tmp_path / "link.csv") as f:
        f.write("new")
    assert (tmp_path / "link.csv").is_symlink() and real.read_text() == "new"


def test_atomic_path_keeps_the_extension_for_writers_that_choose_the_format_by_name(tmp_path):
    with atomic_path(tmp_path / "fig.svg") as tmp:
        assert tmp.endswith(".svg") and os.path.dirname(tmp) == str(tmp_path)
        with open(tmp, "w") as f:
            f.write("<svg/>")
    assert (tmp_path / "fig.svg").read_text() == "<svg/>"


@pytest.mark.parametrize("path, message", [
    ("", "--out must be a path, got an empty string"),
    ("{tmp}", "is a directory, not a file"),
    ("{tmp}/missing/a.csv", "does not exist (create it first)"),
    ("{tmp}/file.txt/a.csv", "is not a directory"),
    ("/dev/null", "exists and is not a regular file"),
    ("/proc/a.csv", "--out: cannot write in directory '/proc'"),
])
def test_unusable_file_path_is_a_valueerror_naming_the_option(tmp_path, path, message):
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ValueError, match="--out") as e:
        check_file("--out", path.format(tmp=tmp_path))
    assert message in str(e.value)
    assert files(tmp_path) == ["file.txt"]


def test_suffix_check_names_the_allowed_extensions(tmp_path):
    with pytest.raises(ValueError, match=r"--out must end in \.png, \.pdf"):
        check_file("--out", tmp_path / "fig.txt", (".png", ".pdf"))


def test_directory_check_accepts_a_new_directory_under_an_existing_parent_only(tmp_path):
    assert check_directory("--outdir", tmp_path / "new") == str(tmp_path / "new")
    assert not (tmp_path / "new").exists()  # checked, not created
    with pytest.raises(ValueError, match="--outdir: directory .* does not exist"):
        check_directory("--outdir", tmp_path / "a" / "b")
    (tmp_path / "f").write_text("x")
    with pytest.raises(ValueError, match="exists and is not a directory"):
        check_directory("--outdir", tmp_path / "f")
    with pytest.raises(ValueError, match="--outdir: cannot write in directory '/proc'"):
        check_directory("--outdir", "/proc/nope")


def _result(n, **given):
    """A SweepResult of ``n`` made-up points (no integration), fields as named in ``given``."""
    W = np.linspace(1.0, 2.0, n)
    made = {"steps": np.zeros(n, dtype=np.int64), "status": np.full(n, "ok"),
            "params": Params(3.0, 0.1), "settings": {}, "wall_time": 0.0}
    return engine.SweepResult(**{f.name: given.get(f.name, made.get(f.name, W))
                                 for f in dataclasses.fields(engine.SweepResult)})


class _Interrupting(str):
    """A status that raises KeyboardInterrupt when written, as Ctrl-C would mid-write."""

    def __str__(self):
        raise KeyboardInterrupt

    __format__ = __str__


def test_to_csv_interrupted_midway_leaves_the_old_file_and_no_partial_one(tmp_path):
    target = tmp_path / "sweep.csv"
    target.write_text("old\n")
    status = np.full(1000, "ok", dtype=object)
    status[600] = _Interrupting("ok")
    with pytest.raises(KeyboardInterrupt):
        _result(1000, status=status).to_csv(target)
    assert target.read_text() == "old\n"
    assert files(tmp_path) == ["sweep.csv"]  # on f537282: a truncated sweep.csv.part too


def test_a_signal_during_a_write_is_never_lost(tmp_path):
    """SIGINT from another process while a long table is written interrupts the write.
    Reading a NumPy string array element by element, as to_csv did on 4960481, loses
    such a signal most of the times it lands there (NumPy 2.4.6): the handler runs but
    its KeyboardInterrupt vanishes and the write completes."""
    target = tmp_path / "table.csv"
    n = 3_000_000  # about 3 s of writing, the signal comes after 0.3 s
    columns = {"status": np.full(n, "ok"), "method": np.full(n, "rk8pd")}
    for attempt in range(5):
        killer = subprocess.Popen(["sh", "-c", f"sleep 0.3; kill -INT {os.getpid()}"])
        try:
            with pytest.raises(KeyboardInterrupt):
                write_table(target, ["comment"], columns)
            killer.wait()
        except KeyboardInterrupt:
            pytest.fail("the signal arrived after the write had ended: make it longer")
        assert files(tmp_path) == []


@pytest.mark.parametrize("path, message", [
    ("", "path must be a path"),
    ("{tmp}", "is a directory"),
    ("{tmp}/missing/a.csv", "does not exist"),
])
def test_to_csv_refuses_an_unusable_path_with_a_valueerror_and_leaves_nothing(tmp_path, path,
                                                                              message):
    with pytest.raises(ValueError, match=message):
        _result(3).to_csv(path.format(tmp=tmp_path))
    assert files(tmp_path) == []


# ---------------------------------------------------------------- names and the file system

def _name(total: int, ext: str = ".csv") -> str:
    return "a" * (total - len(ext)) + ext


@pytest.mark.parametrize("length", [232, 240, 255])
def test_a_name_up_to_the_file_system_limit_is_written_through_a_temporary_that_fits(
        tmp_path, length):
    """The temporary's copy of the name is shortened: on eb55359 the temporary was 24
    bytes longer than the target, so names of 232-255 bytes failed after the work."""
    assert os.pathconf(tmp_path, "PC_NAME_MAX") == 255
    target = tmp_path / _name(length)
    target.write_text("old\n")
    with atomic_file(target) as f:
        f.write("new\n")
        (tmp,) = [p for p in files(tmp_path) if p.startswith(".zener-")]
        assert len(tmp) <= 255 and tmp.endswith(".csv")
    assert target.read_text() == "new\n" and files(tmp_path) == [target.name]
    _result(3).to_csv(target)  # SweepResult.to_csv, Branch.to_csv: the same writer
    assert files(tmp_path) == [target.name]


@pytest.mark.parametrize("name", [_name(256), "é" * 126 + ".csv"])  # 256, 256 bytes (UTF-8)
def test_a_name_beyond_the_file_system_limit_is_a_valueerror_naming_the_option_and_limit(
        tmp_path, name):
    with pytest.raises(ValueError, match=r"--out: the file name .* is 256 bytes long, more than "
                                         r"the 255 .*\(PC_NAME_MAX\)"):
        check_file("--out", tmp_path / name)
    with pytest.raises(ValueError, match="--outdir: the file name"):
        check_directory("--outdir", tmp_path / name)
    assert files(tmp_path) == []


def test_an_extension_too_long_for_any_temporary_name_is_refused_before_the_work(tmp_path):
    with pytest.raises(ValueError, match="--out: the extension .* leaves no room"):
        check_file("--out", tmp_path / ("a." + "x" * 240))


# ---------------------------------------------------------------- a full disk

def _disk_full(monkeypatch):
    """Send every file the writers open for writing to /dev/full: the kernel answers each
    write with ENOSPC, as on a full file system (no root, no tiny mount needed)."""
    from zener._output import files as module
    real = open

    def open_full(path, mode="r", *args, **kwargs):
        return real("/dev/full" if "w" in mode else path, mode, *args, **kwargs)
    monkeypatch.setattr(module, "open", open_full, raising=False)


def test_a_full_disk_raises_an_outputerror_naming_the_target_and_keeps_the_old_file(
        tmp_path, monkeypatch):
    from zener._output import files as module
    target = tmp_path / "sweep.csv"
    target.write_text("old\n")
    _disk_full(monkeypatch)
    with pytest.raises(module.OutputError) as e:
        _result(1000).to_csv(target)
    assert isinstance(e.value, OSError) and e.value.errno == errno.ENOSPC
    assert str(e.value) == f"cannot write {str(target)!r}: No space left on device"
    assert target.read_text() == "old\n" and files(tmp_path) == ["sweep.csv"]


def test_a_long_table_is_written_row_for_row_in_chunks(tmp_path, monkeypatch):
    """write_table converts TABLE_ROWS rows to Python objects at a time (not the whole
    table, several times its arrays' memory); the file is the same at any chunk size."""
    from zener._output import files as module
    columns = {"x": np.arange(10) / 3.0, "status": np.array(["ok", "escaped"] * 5)}
    write_table(tmp_path / "one.csv", ["c"], columns)
    monkeypatch.setattr(module, "TABLE_ROWS", 3)
    write_table(tmp_path / "chunks.csv", ["c"], columns)
    text = (tmp_path / "chunks.csv").read_text()
    assert text == (tmp_path / "one.csv").read_text()
    assert text.splitlines()[1:3] == ["x,status", "0,ok"] and len(text.splitlines()) == 12


# ---------------------------------------------------------------- sizes checked before work

def _bound(monkeypatch, bytes_):
    from zener._base import checks
    monkeypatch.setattr(checks, "memory_bound", lambda: bytes_)


def test_the_memory_bound_is_half_the_physical_memory():
    from zener._base import checks
    physical = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert checks.memory_bound() == int(physical * checks.MEMORY_SHARE)
    assert checks.MEMORY_SHARE == 0.5


def test_a_sweep_beyond_the_memory_bound_is_a_valueerror_naming_omega_before_any_work(
        monkeypatch):
    from zener._solvers import binding
    _bound(monkeypatch, 10 * binding.SWEEP_POINT_BYTES)
    p = Params(3.0, 0.1)
    assert engine.sweep(np.linspace(1, 2, 10), p, t_end=1.0).ok.all()  # at the bound: runs
    with pytest.raises(ValueError, match=r"^Omega: 11 frequencies would need about .* GiB "
                                         r"\(272 bytes each\), more than the .* GiB one call "
                                         r"may take \(0.5 of the physical memory\)"):
        engine.sweep(np.linspace(1, 2, 11), p, t_end=1.0)


@pytest.mark.parametrize("solve", ["periodic", "hb"])
def test_orbit_solves_beyond_the_memory_bound_are_a_valueerror_naming_omega(monkeypatch, solve):
    from zener import hb, periodic
    _bound(monkeypatch, 10_000)
    run = periodic.solve if solve == "periodic" else hb.solve
    with pytest.raises(ValueError, match="^Omega: 100 frequencies would need"):
        run(np.linspace(1, 2, 100), Params(3.0, 0.1))


def test_simulate_beyond_the_memory_bound_is_a_valueerror_naming_the_sampling(monkeypatch):
    _bound(monkeypatch, 1000 * engine.SAMPLE_BYTES)
    p = Params(3.0, 0.1)
    with pytest.raises(ValueError, match="^samples_per_period: 1020 samples would need"):
        engine.simulate(1.0, p, t_end=100.0, samples_per_period=64)  # 15.9 periods
    with pytest.raises(ValueError, match="^t: 1001 samples would need"):
        engine.simulate(1.0, p, t_end=30.0, t=np.linspace(0, 30, 1001))
    assert engine.simulate(1.0, p, t_end=30.0, t=np.linspace(0, 30, 1000)).t.size == 1000


def test_a_grid_beyond_the_memory_bound_is_a_valueerror_naming_its_axes_before_any_work(
        monkeypatch, tmp_path):
    pytest.importorskip("xarray")
    from zener._studies import grid
    _bound(monkeypatch, 10_000)
    with pytest.raises(ValueError, match=r"^Omega x N x xi0 x gamma x X0: 1000 grid points "
                                         r"\(10 x 10 x 10 x 1 x 1\) would need"):
        grid.grid(np.linspace(1, 2, 10), np.linspace(1, 3, 10), np.linspace(0.1, 1, 10),
                  store=tmp_path / "g.zarr")
    assert files(tmp_path) == []
