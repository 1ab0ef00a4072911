"""Benchmark: every branch in a range (zener.periodic.branches, zener.hb.branches) against
one branch's continuation.

Run from the repository root:

    python bench/bench_branches.py    # writes bench/results/branches.json and branches.md

For each case (the softening X0 = 1.5 case of issue 22 over Omega 0.2-5, the target; the
detached hardening response over 0.2-20; Fig. 18 (a) over 0.1-100) and each solver
(shooting; harmonic balance at H = 9), on one thread: the median wall and CPU time of one
branch traced from the low end (``continuation``) and of the all-branches call with its
defaults (16 grid frequencies, the sweeps) and without the sweeps, the branches found,
and the ratio to the one branch.  The target: the all-branches call on the X0 = 1.5
case within 10x of one branch.  Not a test: nothing here asserts a time.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402

from _common import (RESULTS_DIR, describe_machine, machine_sentence, median_time,  # noqa: E402
                     write_results)

import zener  # noqa: E402
from zener import hb, periodic  # noqa: E402

CASES = {
    "X0 = 1.5 (softening)": (zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.5), (0.2, 5.0)),
    "detached (hardening)": (zener.Params(N=3.0, xi0=0.1, gamma=0.05, X0=1.0), (0.2, 20.0)),
    "Fig. 18 (a)": (zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0), (0.1, 100.0)),
}
SOLVERS = {"shooting": periodic, "hb H=9": hb}
REPEATS = {"shooting": 3, "hb H=9": 7}


def rows(repeats: dict, cases: dict) -> list:
    out = []
    for case, (p, rng) in cases.items():
        for name, mod in SOLVERS.items():
            n = repeats[name]
            one = median_time(lambda: mod.continuation(p, rng), n)
            every = median_time(lambda: mod.branches(p, rng), n)
            bare = median_time(lambda: mod.branches(p, rng, sweeps=False), n)
            out.append({
                "case": case, "solver": name, "one_wall": one.wall, "one_cpu": one.cpu,
                "all_wall": every.wall, "all_cpu": every.cpu, "bare_wall": bare.wall,
                "branches": len(every.result), "branches_bare": len(bare.result),
                "folds": sorted(float(w) for w in every.result.folds.Omega),
                "ratio": every.wall / one.wall, "ratio_bare": bare.wall / one.wall,
            })
    return out


def markdown(result: dict) -> str:
    lines = [
        "# Every branch in a range against one branch",
        "",
        machine_sentence("bench_branches.py", result["machine"])
        + "medians of "
        + ", ".join(f"{n} runs ({k})" for k, n in result["repeats"].items())
        + ", one thread.",
        "",
        "| case | solver | one branch (s) | all branches (s) | ratio | without sweeps (s) | "
        "ratio | branches | folds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        folds = ", ".join(f"{w:.5f}" for w in r["folds"])
        lines.append(
            f"| {r['case']} | {r['solver']} | {r['one_wall']:.3g} | {r['all_wall']:.3g} | "
            f"{r['ratio']:.1f}x | {r['bare_wall']:.3g} | {r['ratio_bare']:.1f}x | "
            f"{r['branches']} | {folds} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one run of the target case")
    ap.add_argument("--outdir", default=RESULTS_DIR)
    args = ap.parse_args(argv)
    repeats = {k: 1 for k in REPEATS} if args.quick else REPEATS
    cases = dict(list(CASES.items())[:1]) if args.quick else CASES
    result = {"machine": describe_machine(), "repeats": repeats, "rows": rows(repeats, cases)}
    text = markdown(result)
    write_results(args.outdir, "branches", result, text)
    print(text)


if __name__ == "__main__":
    main()
