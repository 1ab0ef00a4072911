"""bench/: the RKF45 yardstick reproduces the engine's steps, and the script's quick mode runs."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

import zener

BENCH_SCRIPT = Path(__file__).resolve().parent.parent / "bench" / "bench_sweep.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_sweep", BENCH_SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_yardstick_takes_the_engines_steps_and_finds_its_peak(bench):
    # the same rkf45 stages and GSL's y-control from the same rest state: the
    # same accepted steps, and the same quintic-Hermite peak of x in the window
    p = bench.params(-0.1)
    cfg = dict(t_end=60.0, window=0.1, rtol=1e-8, atol=1e-10)
    y = bench.yardstick_points(bench.build_yardstick(), [2.5], p, cfg, cfg["window"], 1)
    r = zener.sweep([2.5], p, t_end=60.0, rtol=cfg["rtol"], atol=cfg["atol"], threads=1)
    assert y["status"] == [0]
    assert y["steps"] == [int(r.steps[0])]
    assert y["X"][0] == pytest.approx(r.X[0], rel=1e-12)


def test_python_peak_on_the_steps_matches_the_engine(bench):
    # pygslodeiv2 is skipped if absent; SciPy RK45 takes other steps but agrees
    # to its tolerance
    p = bench.params(0.01)
    cfg = dict(t_end=60.0, window=0.1, rtol=1e-8, atol=1e-10)
    _, _, _, X = bench.scipy_point("RK45", p, 2.5, cfg, cfg["window"])
    r = zener.sweep([2.5], p, t_end=60.0, rtol=cfg["rtol"], atol=cfg["atol"], threads=1)
    assert X == pytest.approx(r.X[0], rel=1e-6)


def test_quick_mode_writes_every_result(bench, tmp_path, capsys):
    assert bench.main(["--quick", "--outdir", str(tmp_path)]) == 0
    res = json.loads((tmp_path / "sweep.json").read_text())
    assert set(res["targets"]) == {"engine_vs_scipy_rk45", "X_agreement_rk45",
                                   "threads_speedup", "gsl_per_step_vs_yardstick"}
    rows = res["grid"]["rows"]
    assert rows["yardstick"]["steps_equal"] and rows["yardstick"]["max_rel_dX"] < 1e-12
    assert np.isfinite(res["subset"]["summary"]["scipy RK45"]["ratio"])
    for name in ("sweep.md", "sweep.png", "scaling.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert "| engine 1 thread |" in capsys.readouterr().out


def test_zener_bench_forwards_its_arguments_to_the_script(capsys):
    from zener import cli
    with pytest.raises(SystemExit) as e:
        cli.main(["bench", "--help"])
    assert e.value.code == 0
    assert "usage: zener bench" in capsys.readouterr().out


def test_zener_bench_without_the_source_checkout_is_a_clear_error(monkeypatch, tmp_path,
                                                                  capsys):
    from zener import cli
    monkeypatch.setattr(cli, "BENCH_SCRIPT", tmp_path / "bench" / "bench_sweep.py")
    with pytest.raises(SystemExit) as e:
        cli.main(["bench", "--quick"])
    assert e.value.code == 2
    assert "not found" in capsys.readouterr().err
