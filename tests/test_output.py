"""zener._output.files: output paths checked before the work, every file written atomically."""
import dataclasses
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
