"""Benchmark: multi-harmonic balance (zener.hb) between the closed form and exact shooting.

Run from the repository root:

    python bench/bench_hb.py          # writes bench/results/hb.json and hb.md

On Fig. 18 (a) (N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1), two tables:

- Accuracy, by highest harmonic H (zener.compare.hb_convergence): both fold
  frequencies, and the worst relative error of peak X, peak Z and the largest
  Floquet multiplier |mu| on each branch at Omega = 0.63, 0.66, 0.70, all against
  the exact orbit of shooting (zener.periodic).  The table of docs/validation.md.
- Cost of the whole curve, Omega 0.1 to 100 through both folds, on one thread (BLAS
  pinned to one thread, the C core is single-threaded here): the closed-form
  single-harmonic answer (zener.hbm.response on 307 frequencies and zener.hbm.folds;
  and the curve traced through its folds, zener.hbm.response_curves), harmonic
  balance continued at H = 1, 3, 5, 9, 15 and "auto" (zener.hb.continuation), and
  the shooting continuation (zener.periodic.continuation), all with the default
  continuation settings; median wall and CPU time, points, fold frequencies and
  their relative difference from shooting.  Not a test: nothing here asserts a time.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402

import numpy as np  # noqa: E402

from _common import (RESULTS_DIR, describe_machine, machine_sentence, median_time,  # noqa: E402
                     write_results)
from zener import compare, hb, hbm, periodic  # noqa: E402

PARAMS = compare.FIG18_PARAMS[0]
RANGE = (0.1, 100.0)
H_COST = (1, 3, 5, 9, 15, "auto")
REPEATS_HB = 21
REPEATS_SHOOT = 5
CLOSED_FORM_POINTS = 307  # as many frequencies as the H = 9 curve has points


def convergence_rows(c) -> list:
    """One dict per H: the folds and their errors, the worst errors per branch."""
    rows = []
    for i, h in enumerate(c.H):
        row = {"H": int(h), "folds": c.folds[i].tolist(),
               "fold_error": np.abs(c.folds[i] / c.folds_exact - 1).tolist()}
        for name, a, ref in (("X", c.X, c.X_exact), ("Z", c.Z, c.Z_exact),
                             ("mu", c.mu, c.mu_exact)):
            row[f"{name}_error"] = {b: float(np.nanmax(np.abs(a[i, j] / ref[j] - 1)))
                                    for j, b in enumerate(c.branches)}
        rows.append(row)
    return rows


def cost_rows(repeats_hb: int, repeats_shoot: int) -> tuple:
    """(rows, shooting's folds): every method over RANGE with its time and folds."""
    t = median_time(lambda: periodic.continuation(PARAMS, RANGE), repeats_shoot)
    exact = t.result
    ref = exact.folds.Omega

    def row(method, timing, points, folds):
        folds = np.asarray(folds, float)
        err = (np.abs(folds / ref - 1).tolist() if len(folds) == len(ref) else None)
        return {"method": method, "wall_s": timing.wall, "cpu_s": timing.cpu, "points": points,
                "folds": folds.tolist(), "fold_error": err,
                "speedup_vs_shooting": t.wall / timing.wall}

    rows = []
    W = np.geomspace(*RANGE, CLOSED_FORM_POINTS)
    c = median_time(lambda: (hbm.response(W, PARAMS), hbm.folds(PARAMS, RANGE)), repeats_hb)
    rows.append(row(f"closed-form single-harmonic: hbm.response on {CLOSED_FORM_POINTS} "
                    f"frequencies + hbm.folds", c, CLOSED_FORM_POINTS,
                    np.sort(c.result[1][0])[::-1]))
    c = median_time(lambda: hbm.response_curves(PARAMS, RANGE), repeats_shoot)
    rows.append(row("closed-form single-harmonic traced: hbm.response_curves", c,
                    sum(len(r.Omega) for r in c.result), np.sort(rows[0]["folds"])[::-1]))
    for h in H_COST:
        b = median_time(lambda: hb.continuation(PARAMS, RANGE, H=h), repeats_hb)
        name = f"harmonic balance H = {h}" + (
            f" (chose {b.result.settings['H']})" if h == "auto" else "")
        rows.append(row(name, b, len(b.result.Omega), b.result.folds.Omega))
    rows.append(row("shooting (periodic.continuation)", t, len(exact.Omega), ref))
    return rows, ref


def convergence_table(c: dict) -> list:
    """Markdown lines of the accuracy table (the "convergence" part of the results),
    also docs/validation.md's (bench/validate_analytic.py)."""
    lines = [
        f"Exact folds (shooting, zener.periodic.continuation): Omega = "
        f"{c['folds_exact'][0]:.10f} and {c['folds_exact'][1]:.10f}.  Peaks and multiplier: "
        f"the worst relative error over Omega = {', '.join(f'{w:g}' for w in c['Omega'])} "
        "on each branch (lower / middle / upper), against the shooting orbit there.",
        "",
        "| H | fold 1 | error | fold 2 | error | X error (l / m / u) | Z error (l / m / u) "
        "| largest abs(mu) error (l / m / u) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in c["rows"]:
        per = {k: " / ".join(f"{r[k][b]:.1e}" for b in ("lower", "middle", "upper"))
               for k in ("X_error", "Z_error", "mu_error")}
        lines.append(f"| {r['H']} | {r['folds'][0]:.8f} | {r['fold_error'][0]:.1e} | "
                     f"{r['folds'][1]:.8f} | {r['fold_error'][1]:.1e} | {per['X_error']} | "
                     f"{per['Z_error']} | {per['mu_error']} |")
    return lines


def convergence(p=PARAMS) -> dict:
    """The accuracy part of the results (zener.compare.hb_convergence), as plain data."""
    conv = compare.hb_convergence(p)
    return {"Omega": conv.Omega.tolist(), "folds_exact": conv.folds_exact.tolist(),
            "rows": convergence_rows(conv)}


def markdown(result) -> str:
    m = result["machine"]
    lines = [
        "# Multi-harmonic balance: accuracy and cost on Fig. 18 (a)",
        "",
        machine_sentence("bench_hb.py", m) +
        "N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1.",
        "",
        "## Accuracy against shooting, by highest harmonic H",
        "",
        *convergence_table(result["convergence"]),
    ]
    lines += [
        "",
        "## Cost of the whole curve, Omega 0.1 to 100 through both folds, one thread",
        "",
        f"Medians of {result['repeats_hb']} runs ({result['repeats_shoot']} for shooting); "
        "default continuation settings (ds_max = 0.05, max_turn = 0.2).  The speed-up is "
        "shooting's wall time over the method's, measured in this run.",
        "",
        "| method | wall | CPU | points | per point | folds | fold error vs shooting "
        "| speed-up vs shooting |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in result["cost"]:
        err = ("–" if r["fold_error"] is None else
               " / ".join(f"{e:.1e}" for e in r["fold_error"]))
        lines.append(
            f"| {r['method']} | {r['wall_s'] * 1e3:.1f} ms | {r['cpu_s'] * 1e3:.1f} ms | "
            f"{r['points']} | {r['wall_s'] / r['points'] * 1e6:.0f} µs | "
            f"{', '.join(f'{w:.6f}' for w in r['folds'])} | {err} | "
            f"{r['speedup_vs_shooting']:.1f}x |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="few repeats (a smoke test)")
    ap.add_argument("--outdir", default=RESULTS_DIR)
    args = ap.parse_args(argv)
    repeats_hb, repeats_shoot = (3, 1) if args.quick else (REPEATS_HB, REPEATS_SHOOT)
    machine = describe_machine()
    cost, _ = cost_rows(repeats_hb, repeats_shoot)
    result = {"machine": machine, "repeats_hb": repeats_hb, "repeats_shoot": repeats_shoot,
              "convergence": convergence(), "cost": cost}
    text = markdown(result)
    write_results(args.outdir, "hb", result, text)
    print(text)


if __name__ == "__main__":
    main()
