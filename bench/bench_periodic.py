"""Benchmark: periodic steady states by shooting (zener.periodic) against the 600-unit rkf45 sweep.

Run from the repository root:

    python bench/bench_periodic.py      # writes bench/results/periodic.json and periodic.md

The Fig. 18(a) curve (N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1) on the paper's
grid ``Omega = geomspace(0.1, 100, 200)``:

- ``zener.sweep`` with the paper setup (rkf45, 600 time units from rest, the
  last 10 % read), one thread;
- ``zener.periodic.solve``, one thread: every grid point from the HBM lower
  branch (one orbit per point, like the sweep), and that plus the upper and
  middle branches where HBM has three roots (every orbit the curve has there).

Times are medians of repeated runs.  Agreement: where the sweep settled (status
ok, at least two periods in the window, peak change between the window's
halves below SETTLED), the sweep's peak X against the nearest stable shooting
orbit; points differing by more than 1e-6 are integrated again over the same
600 units with rk8pd at rtol 1e-12 (TIGHT), to tell the sweep's own error from
the shooting's.  Then the whole curve by continuation (its fold frequencies against the
HBM folds of eq. 42 and the jumps of slow up/down sweeps of the time engine,
``zener.sweep(direction=...)`` on a 0.0005-spaced grid) and the largest error of the HBM X (eq. 27) against the
exact periodic solution, by frequency band, along the continued curve.  Not a
test: nothing here asserts a time.
"""
from __future__ import annotations

import os
import platform

import numpy as np

from _common import RESULTS_DIR, cpu_model, median_time, versions, write_results
from zener import Params, hbm, periodic, sweep

PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
GRID = np.geomspace(0.1, 100.0, 200)
REPEATS_SWEEP = 3
REPEATS_SHOOT = 7
SETTLED = 1e-6
AGREE = 1e-6
TIGHT = dict(method="rk8pd", rtol=1e-12, atol=1e-15)
BANDS = [(0.1, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 10.0), (10.0, 100.0)]
JUMP_GRID = np.arange(0.55, 0.8 + 1e-9, 0.0005)


def shoot_curve(W, p):
    """Every orbit on the grid: lower branch everywhere, upper and middle where HBM has three roots."""
    three = hbm.response(W, p).n_roots == 3
    return [periodic.solve(W, p, branch="lower"),
            periodic.solve(W[three], p, branch="upper"),
            periodic.solve(W[three], p, branch="middle")], three


def stable_orbits(W, results, three):
    """Per grid point, the peak X of every converged stable orbit found there."""
    found = [[] for _ in W]
    where = [np.arange(len(W)), np.flatnonzero(three), np.flatnonzero(three)]
    for r, idx in zip(results, where):
        for k, i in enumerate(idx):
            if r.ok[k] and r.stable[k]:
                found[i].append(r.X[k])
    return found


def agreement(sw, found):
    settled = sw.ok & (sw.periods >= 2.0) & (sw.settling < SETTLED)
    rel = np.full(len(sw.Omega), np.nan)
    for i in np.flatnonzero(settled):
        if found[i]:
            rel[i] = min(abs(x - sw.X[i]) / sw.X[i] for x in found[i])
    return settled, rel


def sweep_jumps(p):
    """Largest jump in Z between consecutive ok points of slow up and down sweeps (X loops)."""
    out = {}
    for direction in ("up", "down"):
        r = sweep(JUMP_GRID, p, direction=direction)
        order = np.argsort(JUMP_GRID) if direction == "up" else np.argsort(-JUMP_GRID)
        order = order[r.ok[order]]
        W, Z = JUMP_GRID[order], r.Z[order]
        k = int(np.argmax(np.abs(np.diff(Z))))
        out[direction] = {"between_Omega": [float(W[k]), float(W[k + 1])],
                          "Z": [float(Z[k]), float(Z[k + 1])],
                          "escaped_Omega": [float(w) for w in JUMP_GRID[~r.ok]]}
    return out


def hbm_error_by_band(branch, p):
    """Largest relative error of HBM X (eq. 27) against the exact orbit, nearest HBM branch."""
    hb = hbm.response(branch.Omega, p)
    X_hbm = hb.X_over_X0
    out = []
    for lo, hi in BANDS:
        row = {"band": [lo, hi]}
        m = (branch.Omega >= lo) & (branch.Omega <= hi)
        for name, exact in (("peak", branch.X), ("first_harmonic", branch.X_h[:, 0])):
            err = np.nanmin(np.abs(X_hbm[m] - exact[m, None]), axis=1) / exact[m]
            k = int(np.nanargmax(err))
            row[f"max_rel_err_vs_{name}"] = float(err[k])
            row[f"at_Omega_{name}"] = float(branch.Omega[m][k])
            stable = branch.stable[m]
            row[f"max_rel_err_vs_{name}_stable_only"] = float(np.nanmax(err[stable]))
        row["points"] = int(m.sum())
        out.append(row)
    return out


def main():
    load_start = os.getloadavg()
    p = PARAMS
    shoot_curve(GRID[40:70], p)  # warm-up, over the three-root region
    t_lower, c_lower, lower_runs, _ = median_time(lambda: periodic.solve(GRID, p), REPEATS_SHOOT)
    t_shoot, c_shoot, shoot_runs, (results, three) = median_time(lambda: shoot_curve(GRID, p),
                                                                 REPEATS_SHOOT)
    t_sweep, c_sweep, sweep_runs, sw = median_time(lambda: sweep(GRID, p, threads=1),
                                                   REPEATS_SWEEP)
    t_sweep_all, _, _, _ = median_time(lambda: sweep(GRID, p), 1)
    found = stable_orbits(GRID, results, three)
    settled, rel = agreement(sw, found)
    unmatched = [float(GRID[i]) for i in np.flatnonzero(settled) if not found[i]]
    recheck = np.flatnonzero(rel > AGREE)
    rel_tight = np.full(len(GRID), np.nan)
    if recheck.size:
        tight = sweep(GRID[recheck], p, **TIGHT)
        for k, i in enumerate(recheck):
            if tight.ok[k]:
                rel_tight[i] = min(abs(x - tight.X[k]) / tight.X[k] for x in found[i])

    t_cont, _, _, branch = median_time(lambda: periodic.continuation(p, (0.1, 100.0)), 3)
    folds = branch.folds
    hbm_folds, hbm_fold_Z = hbm.folds(p, (0.1, 100.0))
    bands = hbm_error_by_band(branch, p)
    jumps = sweep_jumps(p)
    lo_f, hi_f = (float(folds.Omega.min()), float(folds.Omega.max())) if len(folds.Omega) else (0, 0)
    inside = int(np.count_nonzero((GRID[three] > lo_f) & (GRID[three] < hi_f)))
    load_end = os.getloadavg()

    statuses = {}
    for name, r in zip(("lower", "upper", "middle"), results):
        statuses[name] = {str(s): int(np.count_nonzero(r.status == s)) for s in np.unique(r.status)}
    result = {
        "grid": {"n": len(GRID), "Omega": [0.1, 100.0], "spacing": "log",
                 "params": {"N": p.N, "xi0": p.xi0, "gamma": p.gamma, "X0": p.X0}},
        "sweep": {"settings": "rkf45, t_end 600, window 0.1, rtol 1e-8, atol 1e-10, from rest",
                  "threads": 1, "median_s": t_sweep, "cpu_median_s": c_sweep,
                  "runs_s": sweep_runs,
                  "all_threads_s": t_sweep_all, "counts": sw.counts(),
                  "steps": int(sw.steps.sum())},
        "shooting": {"settings": periodic.solve(1.0, p).settings, "threads": 1,
                     "median_s": t_shoot, "cpu_median_s": c_shoot, "runs_s": shoot_runs,
                     "lower_branch_only_median_s": t_lower,
                     "lower_branch_only_cpu_median_s": c_lower,
                     "lower_branch_only_runs_s": lower_runs,
                     "orbits": int(len(GRID) + 2 * three.sum()),
                     "three_root_points": int(three.sum()),
                     "three_root_points_with_three_exact_orbits": inside, "status": statuses,
                     "steps": int(sum(r.steps.sum() for r in results)),
                     "max_iterations": int(max(r.iterations.max() for r in results))},
        "speedup_vs_sweep_1_thread": t_sweep / t_shoot,
        "speedup_vs_sweep_1_thread_one_orbit_per_point": t_sweep / t_lower,
        "cpu_speedup_vs_sweep_1_thread": c_sweep / c_shoot,
        "cpu_speedup_vs_sweep_1_thread_one_orbit_per_point": c_sweep / c_lower,
        "agreement": {"settled_points": int(settled.sum()),
                      "compared_points": int(np.isfinite(rel).sum()),
                      "max_rel_diff_X": float(np.nanmax(rel)),
                      "at_Omega": float(GRID[int(np.nanargmax(rel))]),
                      "settled_without_stable_orbit": unmatched,
                      "criterion": f"ok, periods >= 2, settling < {SETTLED:g}",
                      "points_within_1e-6": int(np.count_nonzero(rel <= AGREE)),
                      "rechecked_Omega": [float(w) for w in GRID[recheck]],
                      "rechecked_settings": TIGHT,
                      "max_rel_diff_X_after_recheck": (float(np.nanmax(rel_tight))
                                                       if recheck.size else None),
                      "per_point": {"Omega": GRID.tolist(), "sweep_X": sw.X.tolist(),
                                    "sweep_settling": sw.settling.tolist(),
                                    "sweep_status": sw.status.tolist(),
                                    "rel_diff": rel.tolist(),
                                    "rel_diff_tight_sweep": rel_tight.tolist()}},
        "continuation": {"median_s": t_cont, "points": len(branch.Omega),
                         "status": branch.status,
                         "folds": [{"Omega": float(w), "X": float(x), "Z": float(z),
                                    "multiplier": [float(m.real), float(m.imag)]}
                                   for w, x, z, m in zip(folds.Omega, folds.X, folds.Z,
                                                         folds.mu)],
                         "other_special_points": [str(k) for k in branch.special.kind
                                                  if k != "fold"],
                         "unstable_Omega_range": [float(branch.Omega[~branch.stable].min()),
                                                  float(branch.Omega[~branch.stable].max())]},
        "hbm_folds": {"Omega": [float(w) for w in hbm_folds],
                      "Z": [float(z) for z in hbm_fold_Z]},
        "hbm_error_by_band": bands,
        "sweep_jumps": jumps,
        "machine": {"cpu": cpu_model(), "logical_cores": os.cpu_count(),
                    "platform": platform.platform(), "load_start": load_start,
                    "load_end": load_end},
        "versions": versions(),
        "command": "python bench/bench_periodic.py",
    }
    write_results(RESULTS_DIR, "periodic", result, report(result))
    print(report(result))


def recheck_span(W):
    return f"[{min(W):.3g}, {max(W):.3g}]" if W else "none"


def fmt(v):
    return "n/a" if v is None else f"{v:.1e}"


def report(r):
    a, c, sh, sw = r["agreement"], r["continuation"], r["shooting"], r["sweep"]
    fold_rows = "\n".join(
        f"| {f['Omega']:.6f} | {f['X']:.4f} | {f['Z']:.4f} | {f['multiplier'][0]:.9f} |"
        for f in c["folds"])
    hbm_f = ", ".join(f"{w:.6f}" for w in r["hbm_folds"]["Omega"])
    band_rows = "\n".join(
        f"| {b['band'][0]:g}-{b['band'][1]:g} | {b['points']} | {b['max_rel_err_vs_peak']:.2e} "
        f"(Omega {b['at_Omega_peak']:.4f}) | {b['max_rel_err_vs_peak_stable_only']:.2e} | "
        f"{b['max_rel_err_vs_first_harmonic']:.2e} | "
        f"{b['max_rel_err_vs_first_harmonic_stable_only']:.2e} |"
        for b in r["hbm_error_by_band"])
    jump_lines = "\n".join(
        f"- {d}: largest jump between Omega = {j['between_Omega'][0]:.4f} and {j['between_Omega'][1]:.4f} "
        f"(Z {j['Z'][0]:.3f} -> {j['Z'][1]:.3f}); escaped points: "
        f"{recheck_span(j['escaped_Omega'])} ({len(j['escaped_Omega'])})"
        for d, j in r["sweep_jumps"].items())
    m = r["machine"]
    return f"""# Benchmark: periodic orbits by shooting vs the 600-unit rkf45 sweep

Command: `python bench/bench_periodic.py` (writes this file and `periodic.json`).

Fig. 18(a): N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1, `Omega = geomspace(0.1, 100, 200)`. One thread
each; medians of {len(sh['runs_s'])} (shooting) and {len(sw['runs_s'])} (sweep) runs.

| Method | Orbits | Steps | Median wall time | Median CPU time |
|---|---|---|---|---|
| `zener.sweep`, rkf45, 600 units from rest (paper setup) | {r['grid']['n']} | {sw['steps']:,} | {sw['median_s']:.3f} s | {sw['cpu_median_s']:.3f} s |
| `zener.periodic.solve`, lower branch (one orbit per point, as the sweep) | {r['grid']['n']} | | {sh['lower_branch_only_median_s']:.3f} s | {sh['lower_branch_only_cpu_median_s']:.3f} s |
| `zener.periodic.solve`, all HBM branches (+ upper, middle where HBM has 3 roots) | {sh['orbits']} | {sh['steps']:,} | {sh['median_s']:.3f} s | {sh['cpu_median_s']:.3f} s |

Speed-up of shooting over the sweep, one orbit per point: **{r['speedup_vs_sweep_1_thread_one_orbit_per_point']:.0f}x**
wall, **{r['cpu_speedup_vs_sweep_1_thread_one_orbit_per_point']:.0f}x** CPU; with every HBM branch:
{r['speedup_vs_sweep_1_thread']:.0f}x wall, {r['cpu_speedup_vs_sweep_1_thread']:.0f}x CPU (target: 50x). CPU time
(all threads of the process) is the steadier measure on this shared 2-core machine, whose other jobs
move the wall times. The sweep on all cores took {sw['all_threads_s']:.3f} s wall. Shooting statuses: {sh['status']}; at most
{sh['max_iterations']} Newton iterations. Of the {sh['three_root_points']} grid points where HBM has three roots,
{sh['three_root_points_with_three_exact_orbits']} lie between the exact folds (below); Newton started from the HBM
upper/middle branch there can fail, the HBM being off by several per cent in the jump region;
continuation (below) finds every branch.

Agreement where the sweep settled ({a['criterion']}; {a['settled_points']} of {r['grid']['n']}
points, {a['compared_points']} compared): largest relative difference in peak X between the sweep
and the nearest stable shooting orbit **{a['max_rel_diff_X']:.1e}** (at Omega = {a['at_Omega']:.4f});
{a['points_within_1e-6']} points agree to 1e-6. Settled points without a stable orbit:
{a['settled_without_stable_orbit'] or 'none'}. The {len(a['rechecked_Omega'])} points beyond 1e-6 (Omega in
{recheck_span(a['rechecked_Omega'])}) integrated again for 600 units with rk8pd at rtol 1e-12: largest
difference from shooting then **{fmt(a['max_rel_diff_X_after_recheck'])}**, so the excess is the paper-setup
sweep's own error (rkf45 at rtol 1e-8 over up to 10^4 periods), not the shooting's.

## Folds (jump frequencies)

Continuation over [0.1, 100] (pseudo-arclength in (y0, ln Omega)): {c['points']} points,
{c['median_s']:.3f} s, status {c['status']}; unstable between Omega = {c['unstable_Omega_range'][0]:.6f}
and {c['unstable_Omega_range'][1]:.6f}. Other special points: {c['other_special_points'] or 'none'}.

| Fold Omega (exact) | X | Z | multiplier |
|---|---|---|---|
{fold_rows}

HBM folds (eq. 42 discriminant): {hbm_f}.

Slow sweeps of the time engine (`zener.sweep(direction=...)`, Omega step 0.0005 on [0.55, 0.8]):
{jump_lines}

## HBM error against the exact periodic solution

Along the continued curve (stable and unstable parts), HBM X of eq. 27 from the nearest HBM
branch at the same Omega, relative to the exact orbit's peak |x|/X0 and to its first-harmonic
amplitude.

| Omega band | points | vs peak X (all) | vs peak X (stable) | vs 1st harmonic (all) | vs 1st harmonic (stable) |
|---|---|---|---|---|---|
{band_rows}

Machine: {m['cpu']}, {m['logical_cores']} logical cores; {m['platform']}; load average
{m['load_start'][0]:.2f} at start, {m['load_end'][0]:.2f} at end. Python {r['versions']['python']},
NumPy {r['versions']['numpy']}.
"""


if __name__ == "__main__":
    main()
