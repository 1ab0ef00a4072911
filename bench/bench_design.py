"""Benchmark: the design maps of zener.design, exact beside single-harmonic.

Run from the repository root:

    python bench/bench_design.py          # writes bench/results/design.json and design.md
    python bench/bench_design.py --quick  # few repeats (a smoke test)

On one thread (BLAS pinned to one): a fold curve of the balance (H = 9) in xi0 over
a decade, 0.02 to 0.2, through the cusp of Fig. 18 (a)'s folds (points, median wall and
CPU time, the cusp); one jump_free and one optimum_damping call (each both sides: the
closed form or H = 1, and H = 9); and the whole design figure (zener.figures.figdesign:
three jump maps of 15 X0 values and an optimum map of 21 gamma values).  Not a test:
nothing here asserts a time.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402

from _common import (RESULTS_DIR, describe_machine, machine_sentence, median_time,  # noqa: E402
                     write_results)
from zener import Params, design, figures  # noqa: E402

PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)  # Fig. 18 (a)
DECADE = (0.02, 0.2)
H = 9
REPEATS = 11


def rows(repeats: int) -> list:
    out = []
    t = median_time(lambda: design.fold_curve(PARAMS, "xi0", DECADE, (0.1, 10.0), H=H), repeats)
    fc = t.result
    out.append({"what": f"fold curve in xi0 over {DECADE[0]}-{DECADE[1]}, H = {H}",
                "points": len(fc.q), "wall_s": t.wall, "cpu_s": t.cpu,
                "detail": f"cusp at xi0 = {fc.turns[1][fc.cusps][0]:.6f}"})
    t = median_time(lambda: design.jump_free(PARAMS, "xi0", H=H), repeats)
    out.append({"what": "jump_free(xi0): both band ends, closed form and H = 9",
                "points": sum(len(c.q) for c in t.result.curves), "wall_s": t.wall,
                "cpu_s": t.cpu,
                "detail": "ends " + ", ".join(f"{q:.6f}" for q in t.result.exact.q)})
    t = median_time(lambda: design.optimum_damping(PARAMS, "Z", H=H), repeats)
    out.append({"what": "optimum_damping(Z): H = 1 and H = 9", "points": None,
                "wall_s": t.wall, "cpu_s": t.cpu, "detail": f"xi0 = {t.result.xi0:.6f}"})
    t = median_time(lambda: figures.figdesign(), max(1, repeats // 5))
    figures.pyplot().close(t.result)
    out.append({"what": "the design figure (zener figure design)", "points": None,
                "wall_s": t.wall, "cpu_s": t.cpu, "detail": "3 x 15 jump maps, 21 optima x 2"})
    return out


def markdown(result) -> str:
    m = result["machine"]
    lines = ["# Design maps: cost", "",
             machine_sentence("bench_design.py", m) +
             f"one thread, median of {result['repeats']} runs (the figure: of "
             f"{max(1, result['repeats'] // 5)}).", "",
             "| what | points | wall | CPU | result |", "|---|---|---|---|---|"]
    for r in result["rows"]:
        pts = "" if r["points"] is None else str(r["points"])
        lines.append(f"| {r['what']} | {pts} | {1e3 * r['wall_s']:.1f} ms | "
                     f"{1e3 * r['cpu_s']:.1f} ms | {r['detail']} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="few repeats (a smoke test)")
    ap.add_argument("--outdir", default=RESULTS_DIR)
    args = ap.parse_args(argv)
    repeats = 1 if args.quick else REPEATS
    machine = describe_machine()
    result = {"machine": machine, "repeats": repeats, "rows": rows(repeats)}
    text = markdown(result)
    write_results(args.outdir, "design", result, text)
    print(text)
    return 0


if __name__ == "__main__":
    main()
