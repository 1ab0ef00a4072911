"""Benchmark: continuation through very unstable orbits, single against multiple shooting.

Run from the repository root:

    python bench/bench_multishoot.py    # writes bench/results/multishoot.json and multishoot.md

``zener.periodic.continuation(Params(N=3, xi0, gamma=-0.1, X0=1), (0.2, 1.0))`` at
xi0 = 0.05 (largest multiplier ~270 a period on the middle branch) and 0.02 (~1e7), with
``segments=1`` (single shooting: the solver before multiple shooting) and ``"auto"``
(the default).  Times are medians of repeated runs, one thread; with each, the trace's
status, its points, the segments used and its folds.  Not a test: nothing here asserts a
time.
"""
from __future__ import annotations

import sys

import numpy as np

from _common import RESULTS_DIR, describe_machine, machine_sentence, median_time, write_results
from zener import Params, periodic

CASES = (0.05, 0.02)
SEGMENTS = (1, "auto")
REPEATS = 3


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    repeats = 1 if "--quick" in argv else REPEATS
    machine = describe_machine()
    rows = []
    for xi0 in CASES:
        p = Params(N=3.0, xi0=xi0, gamma=-0.1, X0=1.0)
        for seg in SEGMENTS:
            t = median_time(lambda: periodic.continuation(p, (0.2, 1.0), segments=seg), repeats)
            b = t.result
            rows.append(dict(
                xi0=xi0, segments=seg, wall_s=t.wall, cpu_s=t.cpu, status=b.status,
                points=len(b.Omega), last_Omega=float(b.Omega[-1]),
                segments_used=sorted({int(k) for k in b.segments}),
                mu_max=float(np.nanmax(np.abs(b.multipliers[:, 0]))),
                folds=[float(w) for w in b.folds.Omega],
            ))
            print(rows[-1])
    md = ["# Multiple shooting: the low-damping curves, single shooting against segments=\"auto\"",
          "",
          machine_sentence("bench_multishoot.py", machine)
          + f"medians of {repeats} runs, one thread; N = 3, gamma = -0.1, X0 = 1, Omega 0.2-1.",
          "",
          "| xi0 | segments | wall (s) | CPU (s) | status | points | last Omega | K used | folds |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['xi0']} | {r['segments']} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | "
                  f"{r['status']} | {r['points']} | {r['last_Omega']:.4f} | "
                  f"{r['segments_used']} | {', '.join(f'{w:.6f}' for w in r['folds'])} |")
    write_results(RESULTS_DIR, "multishoot",
                  dict(machine=machine, repeats=repeats, rows=rows),
                  "\n".join(md) + "\n")


if __name__ == "__main__":
    main()
