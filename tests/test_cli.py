"""The zener command: CSV output, summary, errors, and Ctrl-C."""
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from zener import cli

LONG_SWEEP = ["sweep", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--omega", "80:90:40",
              "--t-end", "20000", "--threads", "2", "--no-progress"]


def test_sweep_writes_one_row_per_frequency_with_status(tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    rc = cli.main(["sweep", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--X0", "1",
                   "--omega", "0.5:5:4", "--log", "--t-end", "100", "--no-progress",
                   "--out", str(out)])
    assert rc == 0
    rows = [l for l in out.read_text().splitlines() if not l.startswith("#")]
    assert rows[0].split(",")[0] == "Omega" and rows[0].endswith("status")
    assert len(rows) == 5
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


SUBCOMMANDS = ["sweep", "figure", "figures", "grid"]


def test_help_lists_exactly_the_subcommands_and_each_has_help(capsys, monkeypatch):
    """`zener --help` names the four subcommands of the package (benchmarks live in the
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


def _start_and_interrupt(argv):
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)  # past start-up (imports), well inside the multi-second sweep
    assert proc.poll() is None, proc.communicate()
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=10)
    return proc.returncode, time.perf_counter() - sent, out, err


def test_ctrl_c_stops_the_cli_cleanly_and_writes_nothing(tmp_path):
    out = tmp_path / "long.csv"
    rc, latency, _, err = _start_and_interrupt(
        [sys.executable, "-m", "zener.cli", *LONG_SWEEP, "--out", str(out)])
    assert rc == cli.EXIT_INTERRUPTED, err
    assert "interrupted; nothing written" in err
    assert latency < 0.5 + 0.5  # the promise, plus slack for a loaded machine
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_in_python_raises_keyboard_interrupt():
    code = ("import numpy as np, zener\n"
            "zener.sweep(np.full(40, 85.0), zener.Params(3, 0.1, -0.1), t_end=20000.0)\n")
    rc, latency, _, err = _start_and_interrupt([sys.executable, "-c", code])
    assert rc != 0 and "KeyboardInterrupt" in err
    assert latency < 1.0
