"""The zener command: CSV output, summary, errors, and Ctrl-C."""
import errno
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import zener
from zener import cli, engine

# A sweep of several seconds; its progress bar (on stderr) shows when it has started.
LONG_SWEEP = ["sweep", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--omega", "80:90:40",
              "--t-end", "20000", "--threads", "2"]


def test_sweep_writes_one_row_per_frequency_with_status(tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    rc = cli.main(["sweep", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--X0", "1",
                   "--omega", "0.5:5:4", "--log", "--t-end", "100", "--no-progress",
                   "--out", str(out)])
    assert rc == 0
    rows = [l for l in out.read_text().splitlines() if not l.startswith("#")]
    assert rows[0].split(",")[0] == "Omega" and rows[0].endswith("status,method,unsettled")
    assert len(rows) == 5 and all(r.split(",")[-2] == "rkf45" for r in rows[1:])
    np.testing.assert_allclose([float(r.split(",")[0]) for r in rows[1:]],
                               np.geomspace(0.5, 5, 4))
    printed = capsys.readouterr().out
    assert "4 points:" in printed and f"wrote {out}" in printed


def test_sweep_reports_escaped_points(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert cli.main(["sweep", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--omega",
                     "0.5,0.9", "--t-end", "200", "--no-progress", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "1 ok, 1 escaped" in printed and "0.9 (escaped)" in printed


@pytest.mark.parametrize("args, message", [
    (["--N", "0", "--xi0", "0.1", "--omega", "1"], "N must be > 0"),
    (["--N", "3", "--xi0", "0.1", "--omega", "1:x"], "--omega must be"),
    (["--N", "3", "--xi0", "0.1", "--omega", "1", "--window", "2"], "window"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as e:
        cli.main(["sweep", *args, "--no-progress", "--out", str(tmp_path / "x.csv")])
    assert e.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


SUBCOMMANDS = ["sweep", "figure", "figures", "grid", "hb", "periodic", "design", "basin",
               "escape", "explore"]


def test_help_lists_exactly_the_subcommands_and_each_has_help(capsys, monkeypatch):
    """`zener --help` names the subcommands of the package (benchmarks live in the
    checkout, `make bench`), and each one's --help works, wherever the package is installed."""
    monkeypatch.setenv("COLUMNS", "120")  # argparse wraps to the terminal: one entry per line
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    listed = text.split("positional arguments:", 1)[1].split("\n\n", 1)[0]
    assert re.findall(r"^    (\w+)\b", listed, flags=re.M) == SUBCOMMANDS
    for name in SUBCOMMANDS:
        with pytest.raises(SystemExit) as e:
            cli.main([name, "--help"])
        assert e.value.code == 0, name
        assert capsys.readouterr().out.startswith(f"usage: zener {name} "), name


def test_sweep_help_explains_the_columns(capsys):
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    text = capsys.readouterr().out
    assert "--omega" in text and "escaped" in text and "settling" in text


def _default_sigint():
    """In the child: SIGINT back to its default disposition.  A job started in the
    background by a non-interactive shell (as `make test` may run) inherits SIGINT
    ignored, and Python then installs no KeyboardInterrupt handler."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(argv, **kwargs):
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint, **kwargs)


def _start_and_interrupt(argv, sig=signal.SIGINT):
    """Start ``argv``, wait until its progress bar appears (the sweep has started, however
    long the imports took on a loaded machine), then send ``sig``."""
    proc = _start(argv)
    try:
        first = proc.stderr.read(1)  # the bar's first character
        time.sleep(0.3)  # well inside the multi-second sweep
        assert proc.poll() is None, proc.communicate()
        sent = time.perf_counter()
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
        proc.wait()
    return proc.returncode, time.perf_counter() - sent, out, first + err


@pytest.mark.parametrize("sig, code, word", [
    (signal.SIGINT, cli.EXIT_INTERRUPTED, "interrupted"),
    (signal.SIGTERM, cli.EXIT_TERMINATED, "terminated (SIGTERM)"),
])
def test_ctrl_c_or_sigterm_stops_the_cli_cleanly_and_writes_nothing(tmp_path, sig, code, word):
    out = tmp_path / "long.csv"
    rc, latency, _, err = _start_and_interrupt(
        [sys.executable, "-m", "zener.cli", *LONG_SWEEP, "--out", str(out)], sig)
    assert rc == code, err
    assert f"{word}; nothing written" in err
    assert latency < 0.5 + 0.5  # the promise, plus slack for a loaded machine
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_in_python_raises_keyboard_interrupt():
    code = ("import numpy as np, zener\n"
            "zener.sweep(np.full(40, 85.0), zener.Params(3, 0.1, -0.1), t_end=20000.0,\n"
            "            progress=True)\n")
    rc, latency, _, err = _start_and_interrupt([sys.executable, "-c", code])
    assert rc != 0 and "KeyboardInterrupt" in err
    assert latency < 1.0


def test_help_documents_the_exit_codes_and_the_signals(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = capsys.readouterr().out
    for code, meaning in ((2, "bad arguments"), (71, "out of memory"), (74, "I/O error"),
                          (75, "another run"), (130, "SIGINT"), (143, "SIGTERM")):
        assert re.search(rf"^\s+{code}\s+.*{meaning}", text, flags=re.M), code


# ---------------------------------------------------------------- output paths, atomic writes

def _no_work(monkeypatch):
    """Make any computation fail the test: the path checks must come first."""
    def computed(*args, **kwargs):
        raise AssertionError("work started before the output path was checked")
    monkeypatch.setattr(zener._solvers.engine, "sweep", computed)
    monkeypatch.setattr(zener._studies.compare, "fig18_data", computed)


SWEEP = ["sweep", "--N", "3", "--xi0", "0.1", "--omega", "1,2", "--t-end", "20",
         "--no-progress"]


@pytest.mark.parametrize("argv, message", [
    (SWEEP + ["--out", "{tmp}/missing/a.csv"], "--out: directory '{tmp}/missing' does not exist"),
    (SWEEP + ["--out", "{tmp}"], "--out: '{tmp}' is a directory, not a file"),
    (SWEEP + ["--out", ""], "--out must be a path, got an empty string"),
    (SWEEP + ["--out", "/dev/null"], "--out: '/dev/null' exists and is not a regular file"),
    (["figure", "18", "--out", "{tmp}/f.png", "--csv", "{tmp}/missing/pre", "--no-progress"],
     "--csv: directory '{tmp}/missing' does not exist"),
    (["figure", "18", "--out", "{tmp}/missing/f.png", "--no-progress"],
     "--out: directory '{tmp}/missing' does not exist"),
    (["figure", "2", "--out", "{tmp}"], "--out: '{tmp}' is a directory"),
    (["figures", "--outdir", "/proc/nope", "--no-progress"],
     "--outdir: cannot write in directory '/proc'"),
    (["figures", "--outdir", "{tmp}/a/b", "--no-progress"],
     "--outdir: directory '{tmp}/a' does not exist"),
    (["grid", "--omega", "1,2", "--N", "3", "--xi0", "0.1", "--no-progress", "--out",
      "{tmp}/a/g.zarr"], "--out: directory '{tmp}/a' does not exist"),
])
def test_unusable_output_path_exits_2_naming_the_option_before_any_work(
        tmp_path, capsys, monkeypatch, argv, message):
    _no_work(monkeypatch)
    (tmp_path / "keep").write_text("")
    with pytest.raises(SystemExit) as e:
        cli.main([a.format(tmp=tmp_path) for a in argv])
    assert e.value.code == cli.EXIT_USAGE
    assert message.format(tmp=tmp_path) in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["keep"]  # no .part, no tree, no store


@pytest.mark.parametrize("argv, message", [
    (SWEEP + ["--threads", "99999999999"], "threads must be a positive integer"),
    (SWEEP + ["--max-steps", str(2 ** 63)], "max_steps must be an integer in"),
])
def test_oversized_integer_exits_2_with_the_message(tmp_path, capsys, argv, message):
    with pytest.raises(SystemExit) as e:
        cli.main(argv + ["--out", str(tmp_path / "a.csv")])
    assert e.value.code == cli.EXIT_USAGE
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_figure_is_written_atomically_and_an_old_one_kept_if_drawing_fails(tmp_path,
                                                                          monkeypatch):
    import matplotlib.figure
    out = tmp_path / "fig2.png"
    assert cli.main(["figure", "2", "--out", str(out)]) == 0
    good = out.read_bytes()
    assert good.startswith(b"\x89PNG") and [p.name for p in tmp_path.iterdir()] == ["fig2.png"]

    def broken_savefig(self, fname, **kwargs):
        with open(fname, "wb") as f:
            f.write(b"\x89PNG half")
        raise KeyboardInterrupt
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken_savefig)
    assert cli.main(["figure", "2", "--out", str(out)]) == cli.EXIT_INTERRUPTED
    assert out.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["fig2.png"]


# A child that runs `zener sweep` on a made-up 200,000-point result (no integration),
# so that its CSV write lasts long enough (~1.5 s) to be interrupted.
WRITE_CHILD = """
import dataclasses, sys
import numpy as np
import zener
from zener import cli
from zener._solvers import engine
n = 200_000
def sweep(Omega, p, **kwargs):
    W = np.linspace(1.0, 2.0, n)
    made = {"steps": np.zeros(n, dtype=np.int64), "status": np.full(n, "ok"), "params": p,
            "settings": {}, "wall_time": 0.0}
    return engine.SweepResult(**{f.name: made.get(f.name, W)
                                 for f in dataclasses.fields(engine.SweepResult)})
engine.sweep = sweep
to_csv = engine.SweepResult.to_csv
def announced(self, path):
    print("writing", flush=True)
    to_csv(self, path)
engine.SweepResult.to_csv = announced
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, cli.EXIT_INTERRUPTED),
                                       (signal.SIGTERM, cli.EXIT_TERMINATED)])
def test_signal_during_the_csv_write_leaves_no_partial_file_and_the_old_one(tmp_path, sig,
                                                                           code):
    out = tmp_path / "sweep.csv"
    out.write_text("old\n")
    proc = _start([sys.executable, "-c", WRITE_CHILD, *SWEEP, "--out", str(out)])
    try:
        assert proc.stdout.readline().strip() == "writing", proc.communicate()
        time.sleep(0.3)  # inside the write
        assert proc.poll() is None, "the write ended before the signal: make it longer"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == code, err
    assert "nothing written" in err  # true now: no partial file left
    assert [p.name for p in tmp_path.iterdir()] == ["sweep.csv"]
    assert out.read_text() == "old\n"


def test_interrupt_after_some_files_names_the_complete_ones(tmp_path, capsys, monkeypatch):
    from zener._plot import figures
    real = figures.figure

    def figure(number):
        if number == 4:
            raise KeyboardInterrupt
        return real(number)
    monkeypatch.setattr(figures, "figure", figure)
    outdir = tmp_path / "figs"
    assert cli.main(["figures", "--outdir", str(outdir), "--no-progress"]) == \
        cli.EXIT_INTERRUPTED
    err = capsys.readouterr().err
    assert f"interrupted; wrote only {outdir / 'fig2.png'}, {outdir / 'fig3.png'} (complete)" \
        in err
    assert sorted(p.name for p in outdir.iterdir()) == ["fig2.png", "fig3.png"]


HB = ["hb", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--no-progress"]


def test_hb_writes_the_curve_with_its_folds(tmp_path, capsys):
    """zener hb: the curve of zener.hb.continuation, row for row, the folds in comments."""
    from zener import hb
    out = tmp_path / "curve.csv"
    assert cli.main(HB + ["--omega", "0.5:1", "--H", "9", "--one-branch", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    b = hb.continuation(zener.Params(N=3, xi0=0.1, gamma=-0.1), (0.5, 1.0), H=9)
    text = out.read_text()
    folds = [line for line in text.splitlines() if line.startswith("# fold at")]
    assert len(folds) == 2 and f"Omega={float(b.folds.Omega[0])!r}" in folds[0]
    assert f"fold at Omega = {b.folds.Omega[1]:.8f}" in printed
    rows = [line.split(",") for line in text.splitlines() if not line.startswith("#")]
    data = {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}
    np.testing.assert_array_equal(data["X"], b.X)
    np.testing.assert_array_equal(data["stable"], b.stable.astype(int))
    np.testing.assert_array_equal(data["mu_abs"], np.abs(b.multipliers[:, 0]))


def test_hb_writes_every_branch_of_a_detached_response_by_default(tmp_path, capsys):
    """zener hb without --one-branch: the isolated hardening branch too, a branch column."""
    out = tmp_path / "branches.csv"
    args = ["hb", "--N", "3", "--xi0", "0.1", "--gamma", "0.05", "--no-progress"]
    assert cli.main(args + ["--omega", "0.2:20", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "2 branch(es)" in printed and re.search(r"^fold at Omega = 1\.39.*\(branch 1\)", printed,
                                                   flags=re.M)
    rows = [line.split(",") for line in out.read_text().splitlines() if not line.startswith("#")]
    assert rows[0][:2] == ["branch", "Omega"] and {r[0] for r in rows[1:]} == {"0", "1"}


def test_periodic_writes_the_asymmetric_pair_born_at_each_pitchfork(tmp_path, capsys):
    """zener periodic: every branch by shooting, the pair switched onto at the pitchfork
    and its mirror image, every special point printed and in the CSV's comments."""
    out = tmp_path / "branches.csv"
    args = ["periodic", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--X0", "1.5"]
    assert cli.main(args + ["--omega", "0.2:5", "--no-progress", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "3 branch(es)" in printed and "from mirror image of branch 1" in printed
    assert re.search(r"^pitchfork at Omega = 0\.488462.*\(branch 0\)", printed, flags=re.M)
    assert re.search(r"^period_doubling at Omega = 0\.8718302.*\(branch 1\)", printed,
                     flags=re.M)
    text = out.read_text()
    assert "# connection: branches 0 and 1 at the pitchfork at Omega=0.92637" in text
    rows = [line.split(",") for line in text.splitlines() if not line.startswith("#")]
    assert rows[0][:2] == ["branch", "Omega"] and {r[0] for r in rows[1:]} == {"0", "1", "2"}


def test_periodic_refuses_a_bad_switch_depth(tmp_path):
    with pytest.raises(SystemExit) as e:
        cli.main(["periodic", "--N", "3", "--xi0", "0.1", "--switch-depth", "-1",
                  "--out", str(tmp_path / "x.csv")])
    assert e.value.code == 2


def test_hb_auto_says_which_H_it_chose(tmp_path, capsys):
    out = tmp_path / "curve.csv"
    assert cli.main(HB + ["--omega", "0.5:1", "--H", "auto", "--out", str(out)]) == 0
    assert re.search(r"^H = 15 \(auto: estimate .*tried \[1, 3, 5, 7, 9, 11, 13, 15\]\)",
                     capsys.readouterr().out, flags=re.M)
    assert "H=15 " in out.read_text()


@pytest.mark.parametrize("args, message", [
    (["--omega", "1"], "--omega must be LOW:HIGH"), (["--H", "x"], "an integer or 'auto'"),
    (["--H", "0"], "H must be"), (["--omega", "2:1"], "Omega_range")])
def test_hb_bad_input_exits_2_with_a_message(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as e:
        cli.main(HB + args + ["--out", str(tmp_path / "x.csv")])
    assert e.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_design_writes_the_map_and_prints_it(tmp_path, capsys):
    """zener design: the map of zener.design, row for row."""
    from zener import design
    out = tmp_path / "jumps.csv"
    assert cli.main(["design", "jumps", "--N", "3", "--gamma", "-0.1", "--X0", "0.5,2",
                     "--out", str(out)]) == 0
    m = design.jump_map(zener.Params(N=3, xi0=0.1, gamma=-0.1, X0=1.0), "X0", [0.5, 2.0])
    text = out.read_text()
    assert text.startswith("# zener design jumps over X0: N=3.0 gamma=-0.1 H=9\n")
    rows = [line.split(",") for line in text.splitlines() if not line.startswith("#")]
    assert rows[0] == ["X0", *m.columns, "status"]
    for k, name in enumerate(m.columns, start=1):
        np.testing.assert_array_equal([float(r[k]) for r in rows[1:]], m.columns[name])
    assert [r[-1] for r in rows[1:]] == m.status.tolist() == ["ok", "ok"]
    assert "2 values in" in capsys.readouterr().out


def test_design_exits_1_when_a_row_fails_and_the_csv_holds_every_row_with_its_status(
        tmp_path, capsys):
    # at gamma = -5 Newton on the peak map of Z leaves Omega 0.1 ... 10; at -0.1 all is found
    out = tmp_path / "optimum.csv"
    assert cli.main(["design", "optimum", "--N", "3", "--X0", "1", "--gamma", "-5,-0.1",
                     "--H", "3", "--out", str(out)]) == 1
    printed = capsys.readouterr().out
    assert "gamma = -5.0: not_converged: " in printed and "1 failed" in printed
    rows = [line.split(",") for line in out.read_text().splitlines()
            if not line.startswith("#")]
    assert [r[-1] for r in rows[1:]] == ["not_converged", "ok"]
    assert rows[1][1] == "nan" and float(rows[2][1]) > 0  # xi0_Z_exact


@pytest.mark.parametrize("args, message", [
    (["jumps", "--N", "3"], "exactly one of --X0 and --gamma"),
    (["optimum", "--N", "3", "--X0", "1,2", "--gamma", "0,0.1"], "exactly one of"),
    (["jumps", "--N", "3", "--X0", "1:x:3"], "--X0 must be START:STOP:NUM"),
    (["jumps", "--N", "-3", "--X0", "1,2"], "N must be > 0"),
    # every scanned value and H checked before any work, in both maps
    (["optimum", "--N", "3", "--X0", "1:0:3"], "values[2] = 0.0: X0 must be > 0"),
    (["jumps", "--N", "3", "--X0", "1:0:3"], "values[2] = 0.0: X0 must be > 0"),
    (["optimum", "--N", "3", "--X0", "1,2", "--H", "1000000"], "H must be at most 64"),
    (["jumps", "--N", "3", "--X0", "1,2", "--H", "63"], "H must be at most 62")])
def test_design_bad_input_exits_2_with_a_message(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as e:
        cli.main(["design"] + args + ["--out", str(tmp_path / "x.csv")])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "x.csv").exists()


# ---------------------------------------------------------------- names, full disks, sizes

def _long(tmp_path, total: int, ext: str) -> str:
    return str(tmp_path / ("a" * (total - len(ext)) + ext))


@pytest.mark.parametrize("argv", [SWEEP, ["figure", "2"]])
def test_an_output_name_near_the_file_system_limit_is_written(tmp_path, capsys, argv):
    """On eb55359 names of 232-255 bytes passed the check, then the 24 bytes longer
    temporary failed after all the work: an OSError traceback, exit 1."""
    out = _long(tmp_path, 250, ".csv" if argv is SWEEP else ".png")
    assert cli.main(argv + ["--out", out]) == 0
    assert [str(p) for p in tmp_path.iterdir()] == [out]


@pytest.mark.parametrize("argv, length, message", [
    (SWEEP, 256, "--out: the file name 'aaaaaaaaaaaaaaaaaaaa...aaaaaaaaaaaaa.csv' is 256 bytes "
                 "long, more than the 255 the file system of '{tmp}' takes (PC_NAME_MAX)"),
    (["grid", "--omega", "1,2", "--N", "3", "--xi0", "0.1", "--no-progress"], 251,
     "--out: the lock file's name 'aaaaaaaaaaaaaaaaaaaa...aaaaaaaaaaaa.lock' is 256 bytes long, "
     "more than the 255"),
])
def test_an_output_name_beyond_the_file_system_limit_exits_2_before_any_work(
        tmp_path, capsys, monkeypatch, argv, length, message):
    """A grid store of 251 bytes fits, its lock file (+ '.lock') does not: on eb55359 the
    grid failed on the lock with an OSError traceback."""
    _no_work(monkeypatch)
    with pytest.raises(SystemExit) as e:
        cli.main(argv + ["--out", _long(tmp_path, length, ".csv" if argv is SWEEP else "")])
    assert e.value.code == cli.EXIT_USAGE
    assert message.format(tmp=tmp_path) in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def _disk_full(monkeypatch):
    """The CSV writers' files go to /dev/full: ENOSPC on write, as on a full disk."""
    from zener._output import files
    real = open

    def open_full(path, mode="r", *args, **kwargs):
        return real("/dev/full" if "w" in mode else path, mode, *args, **kwargs)
    monkeypatch.setattr(files, "open", open_full, raising=False)


def _full_savefig(self, fname, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("argv, name", [(SWEEP, "out.csv"), (["figure", "2"], "fig2.png"),
                                        (HB + ["--omega", "0.5:0.6", "--H", "3"], "out.csv")])
def test_a_full_disk_exits_74_with_one_line_naming_the_path_and_keeps_the_old_file(
        tmp_path, capsys, monkeypatch, argv, name):
    import matplotlib.figure
    _disk_full(monkeypatch)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", _full_savefig)
    out = tmp_path / name
    out.write_text("old\n")
    with pytest.raises(SystemExit) as e:
        cli.main(argv + ["--out", str(out)])
    assert e.value.code == cli.EXIT_IO == 74
    err = capsys.readouterr().err
    assert err == (f"zener {argv[0]}: error: cannot write {str(out)!r}: No space left on "
                   f"device; nothing written\n")
    assert out.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == [name]


def test_a_full_disk_during_a_grid_exits_74_and_the_rerun_resumes(tmp_path, capsys,
                                                                  monkeypatch):
    pytest.importorskip("zarr")
    from zener._studies import grid
    real, calls = grid._write_task, []

    def write_task(*args):
        calls.append(1)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp_path / "g.zarr/X"))
        real(*args)
    monkeypatch.setattr(grid, "_write_task", write_task)
    argv = ["grid", "--omega", "1:2:4", "--N", "3", "--xi0", "0.1,0.2,0.3", "--t-end", "20",
            "--block", "2", "--no-progress", "--out", str(tmp_path / "g.zarr")]
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == cli.EXIT_IO
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err
    assert f"the finished tasks are in {tmp_path / 'g.zarr'}: rerun the same command" in err
    monkeypatch.setattr(grid, "_write_task", real)
    assert cli.main(argv) == 0
    assert "6 tasks: 4 run, 2 already stored" in capsys.readouterr().out


def test_out_of_memory_exits_71_with_one_line_naming_the_size_option(tmp_path, capsys,
                                                                     monkeypatch):
    def sweep(*args, **kwargs):
        raise MemoryError
    monkeypatch.setattr(zener._solvers.engine, "sweep", sweep)
    with pytest.raises(SystemExit) as e:
        cli.main(SWEEP + ["--out", str(tmp_path / "a.csv")])
    assert e.value.code == cli.EXIT_NO_MEMORY == 71
    assert capsys.readouterr().err == ("zener sweep: error: out of memory: ask for fewer points "
                                       "(--omega); nothing written\n")


@pytest.mark.parametrize("argv, message", [
    (["sweep", "--N", "3", "--xi0", "0.1", "--omega", "0.1:100:10000000000", "--log"],
     "--omega: 10000000000 values would need about 2.53e+03 GiB (272 bytes each), more than"),
    (["grid", "--N", "3", "--xi0", "0.1", "--omega", "0.1:100:10000000000"],
     "--omega: 10000000000 values would need"),
    (["grid", "--N", "1:3:3000", "--xi0", "0.1:1:3000", "--omega", "0.1:100:3000"],
     "Omega x N x xi0 x gamma x X0: 27000000000 grid points (3000 x 3000 x 3000 x 1 x 1)"),
])
def test_a_request_beyond_the_memory_bound_exits_2_naming_the_option_before_any_work(
        tmp_path, capsys, monkeypatch, argv, message):
    """On eb55359 `zener sweep --omega 0.1:100:10000000000` ended in a MemoryError
    traceback (numpy's geomspace of 80 GB)."""
    _no_work(monkeypatch)
    with pytest.raises(SystemExit) as e:
        cli.main(argv + ["--no-progress", "--out", str(tmp_path / "a")])
    assert e.value.code == cli.EXIT_USAGE
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
