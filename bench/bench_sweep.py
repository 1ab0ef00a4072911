"""Benchmark: one frequency sweep of eq. 18 through the C engine and its peers.

The same sweep -- the paper's Fig. 18 parameters (N = 3, xi0 = 0.1, X0 = 1),
the same frequency grid, t_end, window, initial state (rest, absolute
coordinates), rtol and atol -- is run through

1. the C engine (``zener.sweep``), 1 thread and all threads;
2. SciPy ``solve_ivp`` with RK45 (the like-for-like peer), DOP853 and LSODA,
   with a plain Python right-hand side;
3. pygslodeiv2 (GSL's odeiv2 driven from Python callbacks), rkf45, if installed;
4. ``bench/yardstick.c``, a hand-written fully inlined RKF45 loop in C with
   GSL's error control: what one step of this 3-state system costs at the limit.

For each: wall time per frequency point (median of repeats), accepted steps,
nanoseconds per step and the largest relative difference of the steady-state
peak X from the engine's.  The Python peers run on a subset of the grid
(compared point for point), the C rows on the whole grid.  Also measured: the
engine's wall time against the number of points, t_end and Omega.

Results go to ``bench/results/sweep.json``, ``sweep.md``, ``sweep.png`` and
``scaling.png``.  Run ``python bench/bench_sweep.py`` from the checkout (about 3
minutes on 2 cores; ``make bench`` runs it with the other benchmarks); ``--full``
runs every peer on the whole grid.  Not a test: nothing here asserts a time.
"""
from __future__ import annotations

import argparse
import importlib
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import zener
from _common import (BENCH_DIR, REPO_DIR, RESULTS_DIR, cpu_model, eq18_rhs, eq18_rhs_inplace,
                     load, versions, write_results)
from zener import engine

YARDSTICK_SRC = BENCH_DIR / "yardstick.c"
BUILD_DIR = REPO_DIR / "build" / "bench"
YARDSTICK_CFLAGS = ("-O3", "-Wall", "-Wextra")  # the engine's CMake Release build is -O3

# The sweep: Fig. 18 of the paper, (a) softening by default.
N, XI0, X0 = 3.0, 0.1, 1.0
GAMMA = -0.1
GRID = (0.1, 100.0, 200)                      # geomspace(start, stop, num)
SUBSET_TARGETS = (0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0)  # Python peers: nearest ok grid points
TINY_WINDOW = 1e-6                            # about one step: the stepping without the analysis
REPEATS = 3                                   # C measurements: median of this many
PY_POINT_BUDGET_S = 2.0                       # Python peers: repeat a point while under this budget
SCIPY_METHODS = ("RK45", "DOP853", "LSODA")
SAMPLES_PER_STEP = 16                         # peak search of the Python peers, before refinement

# Scaling of the engine (all threads, except the Omega scan: 1 thread per point).
SCALING_POINTS = (50, 200, 800)
SCALING_T_END = (150.0, 600.0, 2400.0)
SCALING_T_END_GRID = 50
SCALING_OMEGA = np.geomspace(0.1, 100.0, 13)

QUICK = dict(grid=(0.5, 20.0, 8), t_end=60.0, subset=(0.5, 5.0), scaling_points=(4, 8),
             scaling_t_end=(30.0, 60.0), scaling_t_end_grid=4,
             scaling_omega=np.geomspace(0.5, 20.0, 3), repeats=1)

TARGET_SPEEDUP_RK45 = 100.0
TARGET_X_AGREEMENT = 1e-6
TARGET_THREAD_SPEEDUP = 1.8
TARGET_GSL_VS_YARDSTICK = 2.0


# --------------------------------------------------------------------------- setup


def params(gamma: float) -> zener.Params:
    """The Fig. 18 isolator with cubic stiffness ratio ``gamma``."""
    return zener.Params(N=N, xi0=XI0, gamma=gamma, X0=X0)


def first_step(Omega: float) -> float:
    """The engine's default first step, ``min(0.01, 0.01 T)`` with ``T = 2 pi / Omega``."""
    return min(1e-2, 1e-2 * 2.0 * math.pi / Omega)


def rest_state() -> np.ndarray:
    """Rest state (eqs. 11-12) in absolute coordinates: x = X0, x' = 0, x'' = 0, over X0."""
    return np.array([1.0, 0.0, 0.0])


def machine_info() -> dict:
    """CPU model, cores and the versions that matter for the numbers."""
    import scipy

    def tool(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True,
                                  check=True).stdout.splitlines()[0].strip()
        except (OSError, subprocess.CalledProcessError, IndexError):
            return None

    try:
        import pygslodeiv2
        pygsl = pygslodeiv2.__version__
    except ImportError:
        pygsl = None
    head = tool(["git", "-C", str(REPO_DIR), "rev-parse", "--short", "HEAD"])
    dirty = tool(["git", "-C", str(REPO_DIR), "status", "--porcelain", "csrc"])
    return dict(cpu=cpu_model(), cores=os.cpu_count(), platform=platform.platform(),
                source=f"{head}{' with uncommitted csrc/ changes' if dirty else ''}",
                **versions(), scipy=scipy.__version__, gsl=tool(["gsl-config", "--version"]),
                cc=tool([compiler(), "--version"]), pygslodeiv2=pygsl,
                zener=getattr(zener, "__version__", None))


def compiler() -> str:
    """The system C compiler: ``$CC``, else ``cc``."""
    return os.environ.get("CC", "cc")


def build_yardstick() -> Path:
    """Build ``bench/yardstick.c`` through CMake, target ``yardstick`` (linked with the
    engine's zener_core: its right-hand side, forcing and dense output), into
    ``build/bench/`` with ``YARDSTICK_CFLAGS``; CMake rebuilds what a change touched."""
    cmake = shutil.which("cmake", path=str(Path(sys.executable).parent)) or shutil.which("cmake")
    if cmake is None:
        raise RuntimeError("cmake not found (`make setup` installs it into .venv)")
    if shutil.which(compiler()) is None:
        raise RuntimeError(f"no C compiler: {compiler()!r} not found (set CC)")
    quiet = dict(check=True, stdout=subprocess.DEVNULL)
    subprocess.run([cmake, "-S", str(REPO_DIR), "-B", str(BUILD_DIR), "-DCMAKE_BUILD_TYPE=Release",
                    f"-DCMAKE_C_FLAGS_RELEASE={' '.join(YARDSTICK_CFLAGS)}",
                    "-DBUILD_TESTING=OFF", "-DZENER_BENCH=ON"], **quiet)
    subprocess.run([cmake, "--build", str(BUILD_DIR), "--target", "yardstick"], **quiet)
    return BUILD_DIR / "yardstick"


# --------------------------------------------------------------------------- C rows


def engine_sweep(Omega, p, cfg, window, threads, repeats) -> dict:
    """Median wall time of one whole engine sweep, with its steps and X."""
    walls, cpus, loads = [], [], []
    for _ in range(repeats):
        loads.append(load())
        cpu = time.process_time()
        r = zener.sweep(Omega, p, t_end=cfg["t_end"], window=window, rtol=cfg["rtol"],
                        atol=cfg["atol"], threads=threads)
        cpus.append(time.process_time() - cpu)
        walls.append(r.wall_time)
    return dict(wall=statistics.median(walls), walls=walls, cpu=statistics.median(cpus),
                loads=loads, steps=r.steps.tolist(), X=r.X.tolist(), status=r.status.tolist())


def engine_points(Omega, p, cfg, window, repeats) -> dict:
    """Per point, 1 thread: median wall time of ``zener.sweep([Omega_i])``."""
    walls, steps, X = [], [], []
    for W in Omega:
        w = []
        for _ in range(repeats):
            r = zener.sweep([W], p, t_end=cfg["t_end"], window=window, rtol=cfg["rtol"],
                            atol=cfg["atol"], threads=1)
            w.append(r.wall_time)
        walls.append(statistics.median(w))
        steps.append(int(r.steps[0]))
        X.append(float(r.X[0]))
    return dict(wall=walls, steps=steps, X=X)


def yardstick_points(exe, Omega, p, cfg, window, repeats) -> dict:
    """Per point: the yardstick's median wall and CPU time (timed inside C), steps and X."""
    values = (p.N, p.xi0, p.gamma, p.X0, cfg["t_end"], window, cfg["rtol"], cfg["atol"])
    args = [str(exe)] + [repr(float(v)) for v in values]
    args += [str(repeats)] + [repr(float(W)) for W in Omega]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    rows = [line.split() for line in out.splitlines()]
    return dict(wall=[float(r[4]) * 1e-9 for r in rows], cpu=[float(r[5]) * 1e-9 for r in rows],
                steps=[int(r[1]) for r in rows],
                X=[float(r[2]) for r in rows], status=[int(r[3]) for r in rows])


# --------------------------------------------------------------------------- Python peers


def _quintic(t, y):
    """Coefficients (6, n) of the quintic Hermite of x on each step, in s in [0, 1]."""
    h = np.diff(t)
    p0, p1 = y[0, :-1], y[0, 1:]
    v0, v1 = h * y[1, :-1], h * y[1, 1:]
    a0, a1 = h * h * y[2, :-1], h * h * y[2, 1:]
    return np.array([p0, v0, 0.5 * a0,
                     -10 * p0 - 6 * v0 - 1.5 * a0 + 0.5 * a1 - 4 * v1 + 10 * p1,
                     15 * p0 + 8 * v0 + 1.5 * a0 - a1 + 7 * v1 - 15 * p1,
                     -6 * p0 - 3 * v0 - 0.5 * a0 + 0.5 * a1 - 3 * v1 + 6 * p1])


def _horner(c, s):
    return c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))


def window_peak(t, y, t_window: float) -> float:
    """Peak ``|x|`` over ``[t_window, t[-1]]`` on the quintic Hermite through the steps.

    The state carries x, x' and x'', so the accepted steps of any solver give
    the same interpolant the engine uses.  Each step in the window is sampled
    at ``SAMPLES_PER_STEP`` points; the best step and its neighbours are then
    refined exactly (real roots of the quartic slope).

    Parameters
    ----------
    t : ndarray, shape (n,)
        Accepted step times, ascending.
    y : ndarray, shape (3, n)
        State ``(x, x', x'')/X0`` at those times.
    t_window : float
        Start of the window.
    """
    first = max(int(np.searchsorted(t, t_window, side="right")) - 1, 0)
    t, y = t[first:], y[:, first:]
    c = _quintic(t, y)
    sa = np.clip((t_window - t[:-1]) / np.diff(t), 0.0, 1.0)
    s = sa + (1.0 - sa) * np.linspace(0.0, 1.0, SAMPLES_PER_STEP)[:, None]
    v = np.abs(_horner(c[:, None, :], s))
    peak = float(v.max())
    best = int(np.unravel_index(np.argmax(v), v.shape)[1])
    for j in range(max(best - 1, 0), min(best + 2, c.shape[1])):
        cj = c[:, j]
        roots = np.roots([5 * cj[5], 4 * cj[4], 3 * cj[3], 2 * cj[2], cj[1]])
        r = roots.real[(abs(roots.imag) < 1e-12) & (roots.real >= sa[j]) & (roots.real <= 1)]
        if r.size:
            peak = max(peak, float(np.abs(_horner(cj[:, None], r)).max()))
    return peak


def scipy_point(method, p, Omega, cfg, window):
    """One point through ``solve_ivp``: (wall, accepted steps, rhs calls, X)."""
    from scipy.integrate import solve_ivp

    start = time.perf_counter()
    sol = solve_ivp(eq18_rhs(p, Omega), (0.0, cfg["t_end"]), rest_state(), method=method,
                    rtol=cfg["rtol"], atol=cfg["atol"])
    X = window_peak(sol.t, sol.y, cfg["t_end"] * (1.0 - window))
    wall = time.perf_counter() - start
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp {method} failed at Omega={Omega}: {sol.message}")
    return wall, sol.t.size - 1, int(sol.nfev), X


def pygsl_point(p, Omega, cfg, window):
    """One point through pygslodeiv2 rkf45 with the engine's first step and step budget."""
    from pygslodeiv2 import integrate_adaptive

    start = time.perf_counter()
    t, y, info = integrate_adaptive(eq18_rhs_inplace(p, Omega), None, rest_state(), 0.0,
                                    cfg["t_end"], cfg["atol"], cfg["rtol"],
                                    dx0=first_step(Omega), method="rkf45",
                                    nsteps=engine.MAX_STEPS)
    X = window_peak(np.asarray(t), np.asarray(y).T, cfg["t_end"] * (1.0 - window))
    wall = time.perf_counter() - start
    return wall, len(t) - 1, int(info["nfev"]), X


def python_points(point_fn, Omega, budget_s, **kw) -> dict:
    """Run ``point_fn`` at each Omega, repeated while its cumulative time < ``budget_s``."""
    walls, steps, nfev, X, reps = [], [], [], [], []
    for W in Omega:
        w = []
        while not w or (sum(w) < budget_s and len(w) < REPEATS):
            wall, n, f, x = point_fn(Omega=W, **kw)
            w.append(wall)
        walls.append(statistics.median(w))
        steps.append(n)
        nfev.append(f)
        X.append(x)
        reps.append(len(w))
    return dict(wall=walls, steps=steps, nfev=nfev, X=X, repeats=reps)


def pygsl_available() -> str | None:
    """None if pygslodeiv2 imports, else why not."""
    try:
        importlib.import_module("pygslodeiv2")
    except ImportError as e:
        return f"pygslodeiv2 not importable: {e}"
    return None


# --------------------------------------------------------------------------- the run


def subset(Omega, ok, targets):
    """Indices of the ok grid points nearest (in log) to each target, without repeats."""
    idx = np.flatnonzero(ok)
    chosen = []
    for w in targets:
        i = int(idx[np.argmin(np.abs(np.log(Omega[idx] / w)))])
        if i not in chosen:
            chosen.append(i)
    return sorted(chosen)


def summarise(row: dict, ref_X, ref_wall) -> dict:
    """Per-point time, steps, ns per step, X difference and time ratio of one row."""
    wall, steps, X = (np.asarray(row[k], dtype=float) for k in ("wall", "steps", "X"))
    rel_all = np.abs(X - ref_X) / np.abs(ref_X)
    rel = rel_all[np.isfinite(rel_all)]
    return dict(points=len(wall), time_per_point=float(wall.mean()),
                rel_dX_per_point=[None if not np.isfinite(v) else float(v) for v in rel_all],
                steps_per_point=float(steps.mean()),
                ns_per_step=float(1e9 * wall.sum() / steps.sum()),
                max_rel_dX=float(rel.max()) if rel.size else None,
                ratio=float(wall.sum() / np.sum(ref_wall)),
                ratio_per_point=(wall / np.asarray(ref_wall)).tolist())


def grid_runs(exe, W, p, cfg):
    """The C rows on the whole grid, each as a function running one sweep."""
    def sweep(window, threads):
        return lambda: engine_sweep(W, p, cfg, window, threads, 1)

    def yardstick(window):
        def run():
            r = yardstick_points(exe, W, p, cfg, window, 1)
            return dict(wall=float(np.sum(r["wall"])), cpu=float(np.sum(r["cpu"])),
                        steps=r["steps"], X=r["X"])
        return run

    return {"engine 1 thread": sweep(cfg["window"], 1),
            "engine all threads": sweep(cfg["window"], None),
            "engine 1 thread, tiny window": sweep(TINY_WINDOW, 1),
            "yardstick": yardstick(cfg["window"]),
            "yardstick, tiny window": yardstick(TINY_WINDOW)}


def run_grid(exe, W, p, cfg, repeats, log) -> dict:
    """The C rows on the whole grid: engine 1 and all threads, tiny window, yardstick.

    The rows take turns within each repeat, so a change in the machine's load
    during the run hits all of them alike; each row reports its median.
    """
    runs = grid_runs(exe, W, p, cfg)
    walls = {name: [] for name in runs}
    cpus = {name: [] for name in runs}
    loads = {name: [] for name in runs}
    rows = {}
    for k in range(repeats):
        log(f"C rows on {len(W)} points, repeat {k + 1} of {repeats}: " + ", ".join(runs))
        for name, run_once in runs.items():
            loads[name].append(load())
            rows[name] = run_once()
            walls[name].append(rows[name]["wall"])
            cpus[name].append(rows[name]["cpu"])
    for name in rows:
        rows[name].update(wall=statistics.median(walls[name]), walls=walls[name],
                          cpu=statistics.median(cpus[name]), loads=loads[name])
    ref = rows["engine 1 thread"]
    ok = np.asarray(ref["status"]) == "ok"
    summary = {}
    for name, r in rows.items():
        same_window = "engine 1 thread, tiny window" if "tiny" in name else "engine 1 thread"
        ref_X = np.asarray(rows[same_window]["X"])
        steps = np.asarray(r["steps"], dtype=float)
        X = np.asarray(r["X"])
        rel = np.abs(X[ok] - ref_X[ok]) / np.abs(ref_X[ok])
        summary[name] = dict(points=len(W), wall=r["wall"], time_per_point=r["wall"] / len(W),
                             steps_per_point=float(steps.mean()),
                             ns_per_step=1e9 * r["wall"] / steps.sum(),
                             cpu_ns_per_step=1e9 * r["cpu"] / steps.sum(),
                             max_rel_dX=float(np.nanmax(rel)) if rel.size else None,
                             ratio=r["wall"] / ref["wall"],
                             steps_equal=bool(np.array_equal(steps, np.asarray(ref["steps"]))),
                             walls=r["walls"], loads=r["loads"])
    return dict(rows=summary, ok=ok.tolist(), steps=ref["steps"], status=ref["status"],
                X=ref["X"], counts={k: ref["status"].count(k) for k in sorted(set(ref["status"]))})


def run_subset(exe, W, p, cfg, repeats, budget_s, log) -> dict:
    """Every peer, point for point on the frequencies ``W`` (all ok in the engine)."""
    rows = {}
    log(f"engine per point, {len(W)} points, x{repeats}")
    rows["engine 1 thread"] = engine_points(W, p, cfg, cfg["window"], repeats)
    r = engine_sweep(W, p, cfg, cfg["window"], None, repeats)
    rows["engine all threads"] = dict(wall=[r["wall"] / len(W)] * len(W), steps=r["steps"],
                                      X=r["X"])
    rows["yardstick"] = yardstick_points(exe, W, p, cfg, cfg["window"], repeats)
    why = pygsl_available()
    if why is None:
        log(f"pygslodeiv2 rkf45, {len(W)} points")
        rows["pygslodeiv2 rkf45"] = python_points(pygsl_point, W, budget_s, p=p, cfg=cfg,
                                                  window=cfg["window"])
    for m in SCIPY_METHODS:
        log(f"scipy {m}, {len(W)} points")
        rows[f"scipy {m}"] = python_points(scipy_point, W, budget_s, method=m, p=p, cfg=cfg,
                                           window=cfg["window"])
    ref = rows["engine 1 thread"]
    ref_X, ref_wall = np.asarray(ref["X"]), np.asarray(ref["wall"])
    summary = {name: summarise(r, ref_X, ref_wall) for name, r in rows.items()}
    return dict(Omega=W.tolist(), rows=rows, summary=summary, pygslodeiv2=why or "used")


def run_scaling(W_grid, p, cfg, spec, log) -> dict:
    """Engine wall time against number of points, t_end and Omega."""
    out = dict(points=[], t_end=[], omega=[], t_end_grid=spec["t_end_grid"])
    for n in spec["points"]:
        W = np.geomspace(W_grid[0], W_grid[-1], n)
        log(f"scaling: {n} points, all threads")
        r = engine_sweep(W, p, cfg, cfg["window"], None, 1)
        out["points"].append(dict(n=n, wall=r["wall"], steps=int(np.sum(r["steps"]))))
    W = np.geomspace(W_grid[0], W_grid[-1], spec["t_end_grid"])
    for t_end in spec["t_end"]:
        log(f"scaling: t_end {t_end:g}, {len(W)} points, all threads")
        r = engine_sweep(W, p, dict(cfg, t_end=t_end), cfg["window"], None, 1)
        out["t_end"].append(dict(t_end=t_end, wall=r["wall"], steps=int(np.sum(r["steps"]))))
    log(f"scaling: Omega, {len(spec['omega'])} single points, 1 thread")
    r = engine_points(spec["omega"], p, cfg, cfg["window"], 1)
    for W, wall, steps, X in zip(spec["omega"], r["wall"], r["steps"], r["X"]):
        out["omega"].append(dict(Omega=float(W), wall=wall, steps=steps,
                                 steps_per_time=steps / cfg["t_end"], ok=bool(np.isfinite(X))))
    return out


def targets(grid: dict, sub: dict) -> dict:
    """Each target of issue 5: the measured figure and whether it is met."""
    s, g = sub["summary"], grid["rows"]
    rk45 = s["scipy RK45"]
    speed = rk45["ratio"]
    agree = rk45["max_rel_dX"]
    threads = g["engine 1 thread"]["wall"] / g["engine all threads"]["wall"]
    # the least disturbed repeat of each, and how many cores the threads actually got
    threads_best = min(g["engine 1 thread"]["walls"]) / min(g["engine all threads"]["walls"])
    cores_used = g["engine all threads"]["cpu_ns_per_step"] / \
        g["engine all threads"]["ns_per_step"]
    # per step: CPU time of 1-thread runs, which a shared machine disturbs less than wall time
    engine_tiny, yard_tiny = g["engine 1 thread, tiny window"], g["yardstick, tiny window"]
    per_step = engine_tiny["cpu_ns_per_step"] / yard_tiny["cpu_ns_per_step"]
    per_step_wall = engine_tiny["ns_per_step"] / yard_tiny["ns_per_step"]
    per_step_window = g["engine 1 thread"]["cpu_ns_per_step"] / g["yardstick"]["cpu_ns_per_step"]
    return {
        "engine_vs_scipy_rk45": dict(value=speed, min_per_point=min(rk45["ratio_per_point"]),
                                     target=TARGET_SPEEDUP_RK45,
                                     met=bool(speed >= TARGET_SPEEDUP_RK45)),
        "X_agreement_rk45": dict(value=agree, target=TARGET_X_AGREEMENT,
                                 met=bool(agree is not None and agree <= TARGET_X_AGREEMENT)),
        "threads_speedup": dict(value=threads, best_of_repeats=threads_best,
                                cores_used=cores_used, threads=os.cpu_count(),
                                target=TARGET_THREAD_SPEEDUP,
                                met=bool(threads >= TARGET_THREAD_SPEEDUP)),
        "gsl_per_step_vs_yardstick": dict(value=per_step, wall=per_step_wall,
                                          with_window=per_step_window,
                                          target=TARGET_GSL_VS_YARDSTICK,
                                          met=bool(per_step <= TARGET_GSL_VS_YARDSTICK)),
    }


def run(args, log) -> dict:
    """The whole benchmark; returns everything that goes into sweep.json."""
    q = QUICK if args.quick else {}
    cfg = dict(t_end=q.get("t_end", engine.T_END), window=engine.WINDOW, rtol=engine.RTOL,
               atol=engine.ATOL)
    repeats = args.repeats or q.get("repeats", REPEATS)
    grid = q.get("grid", GRID)
    W = np.geomspace(*grid)
    p = params(args.gamma)
    exe = build_yardstick()
    load_start = load()
    g = run_grid(exe, W, p, cfg, repeats, log)
    ok = np.asarray(g["ok"])
    idx = np.flatnonzero(ok) if args.full else subset(W, ok, q.get("subset", SUBSET_TARGETS))
    sub = run_subset(exe, W[idx], p, cfg, repeats, PY_POINT_BUDGET_S, log)
    spec = dict(points=q.get("scaling_points", SCALING_POINTS),
                t_end=q.get("scaling_t_end", SCALING_T_END),
                t_end_grid=q.get("scaling_t_end_grid", SCALING_T_END_GRID),
                omega=q.get("scaling_omega", SCALING_OMEGA))
    scaling = {} if args.no_scaling else run_scaling(W, p, cfg, spec, log)
    return dict(
        command=" ".join(["python", "bench/bench_sweep.py"] + list(args.argv)),
        date=time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        machine=machine_info(), load_start=load_start, load_end=load(),
        setup=dict(N=p.N, xi0=p.xi0, gamma=p.gamma, X0=p.X0, grid=list(grid), **cfg,
                   method="rkf45", coordinates="absolute", initial_state="rest (eqs. 11-12)",
                   tiny_window=TINY_WINDOW, repeats=repeats,
                   python_point_budget_s=PY_POINT_BUDGET_S,
                   yardstick_cflags=list(YARDSTICK_CFLAGS)),
        grid=g, subset=dict(indices=[int(i) for i in idx], **sub), scaling=scaling,
        targets=targets(g, sub))


# --------------------------------------------------------------------------- output


def _fmt_time(s: float) -> str:
    return f"{s * 1e3:.3g} ms" if s < 1.0 else f"{s:.3g} s"


def _fmt_rel(v) -> str:
    return "—" if v is None else ("0" if v == 0 else f"{v:.1e}")


def markdown(res: dict) -> str:
    """The Markdown report: machine, the two tables, per-point ratios, targets."""
    m, st = res["machine"], res["setup"]
    lines = [
        "# zener benchmark: one Fig. 18 sweep, engine vs peers", "",
        f"`{res['command']}` — {res['date']}", "",
        f"Machine: {m['cpu']}, {m['cores']} cores; Python {m['python']}, NumPy {m['numpy']}, "
        f"SciPy {m['scipy']}, GSL {m['gsl']}, {m['cc']}, pygslodeiv2 {m['pygslodeiv2']}. "
        f"Engine source {m['source']}. "
        f"Load average {res['load_start']:.2f} at start, {res['load_end']:.2f} at end.", "",
        f"Sweep: N={st['N']:g}, xi0={st['xi0']:g}, gamma={st['gamma']:g}, X0={st['X0']:g}; "
        f"Omega = geomspace({st['grid'][0]:g}, {st['grid'][1]:g}, {st['grid'][2]}); "
        f"t_end={st['t_end']:g}, window={st['window']:g}, rkf45, rtol={st['rtol']:g}, "
        f"atol={st['atol']:g}, absolute coordinates from rest.", "",
        f"## Peers, point for point on {len(res['subset']['Omega'])} frequencies", "",
        "Omega = " + ", ".join(f"{w:.4g}" for w in res["subset"]["Omega"]) + ".", "",
        "| peer | time / point | steps / point | ns / step | max rel. ΔX vs engine | "
        "time / engine (1 thread) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name, s in res["subset"]["summary"].items():
        lines.append(f"| {name} | {_fmt_time(s['time_per_point'])} | "
                     f"{s['steps_per_point']:.0f} | {s['ns_per_step']:.0f} | "
                     f"{_fmt_rel(s['max_rel_dX'])} | {s['ratio']:.3g} |")
    others = [n for n in res["subset"]["summary"] if n != "engine 1 thread"]
    lines += ["", "Per point, peer time / engine (1 thread) time:", "",
              "| Omega | engine steps | engine time | " + " | ".join(others) + " |",
              "|---:|---:|---:|" + "---:|" * len(others)]
    rows = res["subset"]["rows"]
    for i, w in enumerate(res["subset"]["Omega"]):
        ratios = [f"{res['subset']['summary'][n]['ratio_per_point'][i]:.3g}" for n in others]
        lines.append(f"| {w:.4g} | {rows['engine 1 thread']['steps'][i]} | "
                     f"{_fmt_time(rows['engine 1 thread']['wall'][i])} | "
                     + " | ".join(ratios) + " |")
    lines += ["", "Per point, relative difference of X from the engine's:", "",
              "| Omega | engine X | " + " | ".join(others) + " |",
              "|---:|---:|" + "---:|" * len(others)]
    for i, w in enumerate(res["subset"]["Omega"]):
        lines.append(f"| {w:.4g} | {rows['engine 1 thread']['X'][i]:.10g} | " + " | ".join(
            _fmt_rel(res["subset"]["summary"][n]["rel_dX_per_point"][i]) for n in others) + " |")
    g = res["grid"]
    lines += ["", f"## C rows on the whole {st['grid'][2]}-point grid", "",
              "Points per status: " + ", ".join(f"{n} {k}" for k, n in g["counts"].items())
              + " (escaped: thrown over the softening barrier; the Python peers run only "
              "on ok points). Window = the default 10 %, or a tiny window "
              f"({st['tiny_window']:g} of t_end, about one step) to time the stepping alone.", "",
              "| run | sweep time | time / point | ns / step | CPU ns / step | "
              "max rel. ΔX vs engine (same window) | "
              "same steps | time / engine (1 thread) |",
              "|---|---:|---:|---:|---:|---:|:-:|---:|"]
    for name, s in g["rows"].items():
        lines.append(f"| {name} | {_fmt_time(s['wall'])} | {_fmt_time(s['time_per_point'])} | "
                     f"{s['ns_per_step']:.0f} | {s['cpu_ns_per_step']:.0f} | "
                     f"{_fmt_rel(s['max_rel_dX'])} | "
                     f"{'yes' if s['steps_equal'] else 'no'} | {s['ratio']:.3g} |")
    if res["scaling"]:
        sc = res["scaling"]
        lines += ["", "## Scaling of the engine", "",
                  "| points (all threads) | wall | steps |", "|---:|---:|---:|"]
        lines += [f"| {r['n']} | {_fmt_time(r['wall'])} | {r['steps']} |" for r in sc["points"]]
        lines += ["", "| t_end (all threads) | wall | steps |", "|---:|---:|---:|"]
        lines += [f"| {r['t_end']:g} | {_fmt_time(r['wall'])} | {r['steps']} |"
                  for r in sc["t_end"]]
        lines += ["", "| Omega (1 thread) | wall | steps | steps / unit time |",
                  "|---:|---:|---:|---:|"]
        lines += [f"| {r['Omega']:.3g} | {_fmt_time(r['wall'])} | {r['steps']} | "
                  f"{r['steps_per_time']:.0f}{'' if r['ok'] else ' (escaped)'} |"
                  for r in sc["omega"]]
    t = res["targets"]
    lines += ["", "## Targets", "",
              "- engine (1 thread) vs SciPy RK45, time ratio: "
              f"{t['engine_vs_scipy_rk45']['value']:.0f}x "
              f"overall, {t['engine_vs_scipy_rk45']['min_per_point']:.0f}x at the worst point "
              f"(target >= {TARGET_SPEEDUP_RK45:g}x): "
              f"{'met' if t['engine_vs_scipy_rk45']['met'] else 'missed'}",
              f"- X agreement with RK45: {_fmt_rel(t['X_agreement_rk45']['value'])} "
              f"(target <= {TARGET_X_AGREEMENT:g}): "
              f"{'met' if t['X_agreement_rk45']['met'] else 'missed'}",
              f"- {t['threads_speedup']['threads']} threads vs 1 on the grid: "
              f"{t['threads_speedup']['value']:.2f}x (best repeats: "
              f"{t['threads_speedup']['best_of_repeats']:.2f}x; CPU time / wall time of the "
              f"threaded run: {t['threads_speedup']['cores_used']:.2f} cores; "
              f"target >= {TARGET_THREAD_SPEEDUP:g}x): "
              f"{'met' if t['threads_speedup']['met'] else 'missed'}",
              f"- GSL per-step cost / yardstick (1 thread, tiny window, CPU time): "
              f"{t['gsl_per_step_vs_yardstick']['value']:.2f} (wall time: "
              f"{t['gsl_per_step_vs_yardstick']['wall']:.2f}; with the default window, CPU: "
              f"{t['gsl_per_step_vs_yardstick']['with_window']:.2f}; target <= "
              f"{TARGET_GSL_VS_YARDSTICK:g}): "
              f"{'met' if t['gsl_per_step_vs_yardstick']['met'] else 'missed'}", ""]
    return "\n".join(lines)


def plot_bars(res: dict, path: Path) -> None:
    """Bar chart: time per point of every peer on the subset, log scale, ratio on top."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = res["subset"]["summary"]
    names = list(s)
    t = [s[n]["time_per_point"] for n in names]
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    bars = ax.bar(range(len(names)), t, color=["C0" if n.startswith(("engine", "yardstick"))
                                               else "C1" for n in names])
    for b, n in zip(bars, names):
        ax.annotate(f"{s[n]['ratio']:.3g}x", (b.get_x() + b.get_width() / 2, b.get_height()),
                    ha="center", va="bottom", fontsize=8)
    ax.set_yscale("log")
    ax.set_xticks(range(len(names)), names, rotation=30, ha="right")
    ax.set_ylabel("wall time per frequency point [s]")
    st = res["setup"]
    ax.set_title(f"Fig. 18 sweep, gamma={st['gamma']:g}, {len(res['subset']['Omega'])} "
                 f"frequencies, t_end={st['t_end']:g}, rtol={st['rtol']:g} "
                 "(label: time / engine 1 thread)", fontsize=9)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_scaling(res: dict, path: Path) -> None:
    """Three panels: engine wall time vs points, vs t_end, and steps and time vs Omega."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = res["scaling"]
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.8), layout="constrained")
    for a, key, x in ((ax[0], "points", "n"), (ax[1], "t_end", "t_end")):
        xs = np.array([r[x] for r in sc[key]], dtype=float)
        ws = np.array([r["wall"] for r in sc[key]])
        a.loglog(xs, ws, "o-", label="measured")
        a.loglog(xs, ws[0] * xs / xs[0], "k:", label="linear")
        a.set_xticks(xs, [f"{v:g}" for v in xs])
        a.tick_params(axis="x", which="minor", labelbottom=False)
        a.set_ylabel("sweep wall time [s] (all threads)")
        a.legend(fontsize=8)
    ax[0].set_xlabel("frequency points (t_end = 600)")
    ax[1].set_xlabel(f"t_end ({sc['t_end_grid']} points)")
    W = np.array([r["Omega"] for r in sc["omega"]])
    ok = np.array([r["ok"] for r in sc["omega"]])
    ax[2].loglog(W[ok], [r["steps_per_time"] for r, k in zip(sc["omega"], ok) if k], "o-",
                 label="steps / unit time")
    ax[2].set_xlabel("Omega (1 point, 1 thread, t_end = 600)")
    ax[2].set_ylabel("accepted steps per unit time")
    b = ax[2].twinx()
    b.loglog(W[ok], [r["wall"] for r, k in zip(sc["omega"], ok) if k], "s--", color="C1",
             label="wall time")
    b.set_ylabel("wall time per point [s]", color="C1")
    fig.suptitle("zener engine scaling", fontsize=10)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write(res: dict, outdir: Path) -> None:
    """sweep.json, sweep.md, sweep.png and (if measured) scaling.png in ``outdir``."""
    write_results(outdir, "sweep", res, markdown(res), indent=1)
    plot_bars(res, outdir / "sweep.png")
    if res["scaling"]:
        plot_scaling(res, outdir / "scaling.png")


# --------------------------------------------------------------------------- CLI


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bench_sweep.py", description=__doc__.split("\n\n")[0],
        epilog="Columns: see bench/README.md.  Results go to bench/results/ unless --outdir.")
    parser.add_argument("--full", action="store_true",
                        help="every peer on the whole grid (SciPy takes tens of minutes)")
    parser.add_argument("--quick", action="store_true",
                        help="a few-second smoke run on a tiny grid (for tests; not a benchmark)")
    parser.add_argument("--gamma", type=float, default=GAMMA,
                        help="cubic stiffness ratio: -0.1 is Fig. 18(a), 0.01 Fig. 18(b) "
                             "(default %(default)s)")
    parser.add_argument("--repeats", type=int, default=None,
                        help=f"repeats of each C measurement, median reported (default {REPEATS})")
    parser.add_argument("--no-scaling", action="store_true", help="skip the scaling runs")
    parser.add_argument("--outdir", type=Path, default=RESULTS_DIR,
                        help="where to write the results (default bench/results)")
    return parser


def main(argv=None) -> int:
    """Run the benchmark, print the tables, write the results; 0 on success."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    if args.repeats is not None and args.repeats < 1:
        raise SystemExit(f"bench_sweep.py: --repeats must be >= 1, got {args.repeats}")
    if load() > 0.5 * (os.cpu_count() or 1):
        print(f"warning: load average {load():.2f}: the machine is busy, timings will be noisy",
              file=sys.stderr)
    start = time.perf_counter()

    def log(msg):
        print(f"[{time.perf_counter() - start:6.1f} s] {msg}", file=sys.stderr, flush=True)

    res = run(args, log)
    write(res, args.outdir)
    print(markdown(res))
    print(f"wrote {args.outdir}/sweep.json, sweep.md, sweep.png"
          + (", scaling.png" if res["scaling"] else "")
          + f" in {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
