"""Benchmark: vectorised harmonic balance (zener.hbm.response) against a per-point numpy.roots loop.

Run from the repository root:

    python bench/bench_hbm.py            # writes bench/results/hbm.json and bench/results/hbm.md

Both methods solve eq. 24 on the same grid of 10^6 log-spaced frequencies
(N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1, the Fig. 6 case, which has a
three-root region).  ``hbm.response`` is timed on the whole grid (it also
computes phases, X, X1, Z1 and stability); the loop, which only finds the
amplitudes Z, is timed on every 100th point (10^4 points) and scaled by 100
to the full grid.  Times are medians of repeated runs (after a full-size warm-up) on one core (BLAS
threads pinned to 1 before NumPy is imported).  Not a test: nothing here
asserts a time.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import platform  # noqa: E402

import numpy as np  # noqa: E402

from _common import RESULTS_DIR, cpu_model, median_time, versions, write_results  # noqa: E402
from zener import Params, hbm  # noqa: E402

N_POINTS = 1_000_000
LOOP_STRIDE = 100
REPEATS_VECTOR = 9
REPEATS_LOOP = 3
PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


def roots_loop(W, p):
    """Per-point reference: numpy.roots of eq. 24 at each frequency, real positive Z ascending."""
    out = np.full((W.size, 3), np.nan)
    for i, w in enumerate(W):
        r = np.roots(hbm.coefficients(w, p))
        r = np.sort(r.real[(np.abs(r.imag) <= 1e-9 * np.abs(r)) & (r.real > 0.0)])
        out[i, : r.size] = np.sqrt(r)
    return out


def main():
    W = np.geomspace(1e-2, 1e2, N_POINTS)
    sub = W[::LOOP_STRIDE]
    hbm.response(W, PARAMS)  # warm-up at full size (allocator, page faults)
    roots_loop(sub[:100], PARAMS)
    t_resp, _, all_resp, _ = median_time(lambda: hbm.response(W, PARAMS), REPEATS_VECTOR)
    t_amp, _, _, _ = median_time(lambda: hbm.amplitudes(W, PARAMS), REPEATS_VECTOR)
    t_loop_sub, _, all_loop, _ = median_time(lambda: roots_loop(sub, PARAMS), REPEATS_LOOP)
    t_loop = t_loop_sub * LOOP_STRIDE
    Zv = hbm.amplitudes(sub, PARAMS)
    Zl = roots_loop(sub, PARAMS)
    same_count = bool(np.array_equal(np.isfinite(Zv), np.isfinite(Zl)))
    agree = float(np.nanmax(np.abs(Zv / Zl - 1.0)))
    result = {
        "grid": {"n": N_POINTS, "Omega": [1e-2, 1e2], "spacing": "log",
                 "params": {"N": PARAMS.N, "xi0": PARAMS.xi0, "gamma": PARAMS.gamma, "X0": PARAMS.X0}},
        "response_median_s": t_resp,
        "response_runs_s": all_resp,
        "amplitudes_median_s": t_amp,
        "roots_loop_subset_points": int(sub.size),
        "roots_loop_subset_median_s": t_loop_sub,
        "roots_loop_subset_runs_s": all_loop,
        "roots_loop_scaled_s": t_loop,
        "speedup_response_vs_loop": t_loop / t_resp,
        "loop_vs_vector_max_rel_diff_Z": agree,
        "loop_vs_vector_same_branch_count": same_count,
        "machine": {"cpu": cpu_model(), "logical_cores": os.cpu_count(), "threads_used": 1,
                    "platform": platform.platform(), "load_average_1_5_15_min_at_end": list(os.getloadavg())},
        "versions": versions(),
        "command": "python bench/bench_hbm.py",
    }
    md = f"""# Benchmark: `zener.hbm.response` vs a per-point `numpy.roots` loop

Command: `python bench/bench_hbm.py` (writes this file and `hbm.json`).

Eq. 24 on {N_POINTS:,} log-spaced frequencies in [0.01, 100], N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1
(the Fig. 6 case, with a three-root region). One core; medians of {REPEATS_VECTOR} (vectorised) and
{REPEATS_LOOP} (loop) runs.

| Method | Points timed | Median time | Time for 10^6 points |
|---|---|---|---|
| `hbm.response` (Z, theta, X, beta, X1, Z1, stable) | {N_POINTS:,} | {t_resp:.3f} s | {t_resp:.3f} s |
| `hbm.amplitudes` (Z only) | {N_POINTS:,} | {t_amp:.3f} s | {t_amp:.3f} s |
| `numpy.roots` loop (Z only) | {sub.size:,} (every {LOOP_STRIDE}th) | {t_loop_sub:.3f} s | {t_loop:.1f} s (scaled x{LOOP_STRIDE}) |

Speed-up of `hbm.response` over the loop: **{t_loop / t_resp:.0f}x** (measured in one run).
On the {sub.size:,} common points the two agree to {agree:.1e} relative in Z, same branch count: {same_count}.

Machine: {cpu_model()}, {os.cpu_count()} logical cores (1 used); {platform.platform()};
load average at the end of the run {", ".join(f"{x:.2f}" for x in os.getloadavg())} (1, 5, 15 min; other work shares the cores);
Python {platform.python_version()}, NumPy {np.__version__}.
"""
    write_results(RESULTS_DIR, "hbm", result, md)
    print(md)


if __name__ == "__main__":
    main()
