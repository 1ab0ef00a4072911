"""bench/: the RKF45 yardstick reproduces the engine's steps, and the script's quick mode runs."""
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import zener

BENCH_DIR = Path(__file__).resolve().parent.parent / "bench"


def load_script(name: str, *argv):
    """bench/NAME.py as a module, importing bench/_common.py as the script does; with
    argv, its main(argv) run too (with bench/ on the path, as from the shell)."""
    sys.path.insert(0, str(BENCH_DIR))
    try:
        spec = importlib.util.spec_from_file_location(name, BENCH_DIR / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        if argv:
            module.main(list(argv))
    finally:
        sys.path.remove(str(BENCH_DIR))
    return module


@pytest.fixture(scope="module")
def bench():
    """bench/bench_sweep.py as a module."""
    return load_script("bench_sweep")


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


def test_every_script_takes_the_machine_and_timing_from_common(bench):
    """One description of the machine and one timer for the whole suite (bench/_common.py)."""
    import _common
    calls = iter(range(3))
    t = _common.median_time(lambda: next(calls), 3)
    assert t.result == 2 and len(t.walls) == 3 and t.wall == sorted(t.walls)[1]
    assert bench.cpu_model is _common.cpu_model and bench.load is _common.load
    for script in sorted(BENCH_DIR.glob("bench_*.py")):
        assert "from _common import" in script.read_text(), script.name


def test_hb_quick_mode_writes_both_tables(tmp_path, capsys):
    """bench/bench_hb.py --quick: the accuracy table converges, every method has a row."""
    module = load_script("bench_hb", "--quick", "--outdir", str(tmp_path))
    res = json.loads((tmp_path / "hb.json").read_text())
    errors = [max(r["fold_error"]) for r in res["convergence"]["rows"]]
    assert errors[0] > 1e-2 and errors[-1] < 1e-12 and errors == sorted(errors, reverse=True)
    methods = [r["method"] for r in res["cost"]]
    assert len(methods) == 2 + len(module.H_COST) + 1 and methods[-1].startswith("shooting")
    accurate = [r for r in res["cost"] if r["method"].startswith(
        ("harmonic balance H = 9", "harmonic balance H = 15", "harmonic balance H = auto"))]
    assert len(accurate) == 3 and all(max(r["fold_error"]) < 1e-6 for r in accurate)
    assert "| harmonic balance H = 9 |" in (tmp_path / "hb.md").read_text()


def test_design_quick_mode_times_every_map(tmp_path):
    """bench/bench_design.py --quick: the fold curve over a decade reaches its cusp, and
    every row is written."""
    load_script("bench_design", "--quick", "--outdir", str(tmp_path))
    res = json.loads((tmp_path / "design.json").read_text())
    assert [r["what"].split(" ")[0] for r in res["rows"]] == ["fold", "jump_free(xi0):",
                                                             "optimum_damping(Z):", "the"]
    curve = res["rows"][0]
    assert curve["points"] > 50 and curve["detail"].startswith("cusp at xi0 = 0.1646")
    assert "| fold curve in xi0" in (tmp_path / "design.md").read_text()


def test_steppers_quick_mode_runs_every_engine_stepper(tmp_path):
    """bench/bench_steppers.py --quick: every engine contender on a soft and a stiff point,
    accurate against the reference, and "auto" on the stepper its rule names."""
    module = load_script("bench_steppers", "--quick", "--outdir", str(tmp_path))
    res = json.loads((tmp_path / "steppers.json").read_text())
    soft, stiff = res["points"]
    assert soft["alpha"] == 15 and stiff["alpha"] == 15000
    for pt, chosen in ((soft, "dop853"), (stiff, "rodas5p")):
        runs = {r["method"]: r for r in pt["runs"]}
        assert {f"engine {m}" for m in module.ENGINE} <= set(runs)
        assert runs["engine auto"]["used"] == chosen
        assert runs["engine auto"]["error"] < 1e-6 and runs["engine rkf45"]["error"] < 1e-8
    assert (tmp_path / "steppers.png").stat().st_size > 0
    assert "| 15000 | 3 | 3 |" in (tmp_path / "steppers.md").read_text()


def test_every_python_peer_integrates_the_one_eq18_of_common():
    """SciPy's, pygslodeiv2's and numbalsoda's right-hand sides are eq18_jerk of
    bench/_common.py (one definition), so the peers integrate the same equation in the same
    coordinates; no script writes eq. 18 again."""
    import ctypes

    sys.path.insert(0, str(BENCH_DIR))
    try:
        import _common
    finally:
        sys.path.remove(str(BENCH_DIR))
    p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.5)
    t, y = 1.7, np.array([0.4, -0.3, 0.9])
    jerk = _common.eq18_jerk(t, *y, *_common.eq18_coefficients(p, 2.5))
    # z = x - x0 with the base motion cos(Omega t) (over X0), eq. 18 solved for z''' + x0'''
    W, c, s = 2.5, np.cos(2.5 * t), np.sin(2.5 * t)
    z, dz, ddz = y[0] - c, y[1] + W * s, y[2] + W * W * c
    a, g = p.alpha, p.gamma * p.X0 ** 2
    A, phi = W * W * np.hypot(a, W), np.arctan2(W, a)
    dddz = (A * np.cos(W * t + phi) - a * ddz - (p.N + 1 + 3 * g * z * z) * dz
            - a * (1 + g * z * z) * z)
    assert jerk == pytest.approx(dddz + W ** 3 * s, rel=1e-12)
    assert _common.eq18_rhs(p, 2.5)(t, y) == [y[1], y[2], jerk]
    out = np.zeros(3)
    _common.eq18_rhs_inplace(p, 2.5)(t, y, out)
    assert out.tolist() == [y[1], y[2], jerk]
    for script in ("bench_sweep.py", "bench_steppers.py"):
        assert "dz + a * z" not in (BENCH_DIR / script).read_text(), script
    pytest.importorskip("numba")
    pytest.importorskip("numbalsoda")
    dbl = ctypes.POINTER(ctypes.c_double)
    data, dy = np.array(_common.eq18_coefficients(p, 2.5)), np.zeros(3)
    _common.eq18_cfunc().ctypes(t, y.ctypes.data_as(dbl), dy.ctypes.data_as(dbl),
                                data.ctypes.data_as(dbl))
    # compiled by LLVM, not CPython: the same operations, to rounding
    assert dy.tolist() == pytest.approx([y[1], y[2], jerk], rel=1e-14)
