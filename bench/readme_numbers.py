"""README's numbers, rendered from the committed benchmark results (bench/results/*.json).

README.md carries no typed result: its table of results stands between two HTML comments
and is this script's output, each row naming the command that measures it again and the
result file it is read from.

    python bench/readme_numbers.py            # print the block
    python bench/readme_numbers.py --write    # put it into README.md, between the markers
    python bench/readme_numbers.py --check    # exit status 1 if README.md's block differs

After ``make bench`` (which rewrites bench/results/), run it with ``--write``;
tests/test_readme.py fails while README's block is not what the committed results give.
Nothing here runs a benchmark or reads a clock.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

from _common import REPO_DIR, RESULTS_DIR

README = REPO_DIR / "README.md"
BEGIN = ("<!-- numbers: rendered by `python bench/readme_numbers.py --write` from "
         "bench/results/*.json; do not edit by hand -->")
END = "<!-- end of numbers -->"


def _load(stem: str, results_dir: Path) -> dict:
    return json.loads((results_dir / f"{stem}.json").read_text(encoding="utf-8"))


def _time(s: float) -> str:
    """Seconds as ms below 1 s, else s, three significant digits."""
    return f"{s * 1e3:.3g} ms" if s < 1.0 else f"{s:.3g} s"


def _times(r: float) -> str:
    """A ratio as ``127x`` (two significant digits below 10)."""
    return f"{r:.2g}x" if r < 10 else f"{r:.0f}x"


def _error(e: float) -> str:
    """A relative error as ``3.1e-7``."""
    mantissa, exponent = f"{e:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _source(script: str, stem: str) -> str:
    return f"`python bench/{script}`, `bench/results/{stem}.md`"


def rows(results_dir: Path = RESULTS_DIR) -> list:
    """(what, result, how to reproduce it) for every row of README's table."""
    sweep, periodic, hb = (_load(s, results_dir) for s in ("sweep", "periodic", "hb"))
    steppers, hbm, design = (_load(s, results_dir) for s in ("steppers", "hbm", "design"))
    basin = _load("basin", results_dir)

    grid, targets = sweep["grid"]["rows"], sweep["targets"]
    n_points, cores = grid["engine 1 thread"]["points"], sweep["machine"]["cores"]
    rk45 = targets["engine_vs_scipy_rk45"]
    h9 = next(r for r in hb["cost"] if r["method"] == "harmonic balance H = 9")
    ratios = [r["ratio"] for r in steppers["summary"] if r["ratio"] is not None]
    alphas = [pt["alpha"] for pt in steppers["points"]]
    levels = sorted({r["level"] for r in steppers["summary"]}, reverse=True)
    levels = " and ".join(f"{v:.0e}".replace("e-0", "e-") for v in levels)
    setup = sweep["setup"]
    fold_curve = design["rows"][0]
    return [
        (f"Fig. 18 (a), {n_points} frequencies, {setup['method']} over {setup['t_end']:g} time "
         f"units: the sweep on 1 thread / on {cores}",
         f"{_time(grid['engine 1 thread']['wall'])} / {_time(grid['engine all threads']['wall'])}",
         _source("bench_sweep.py", "sweep")),
        ("the engine against SciPy's RK45 with a Python right-hand side at the same "
         "tolerances: time per point, and the largest difference in peak X",
         f"{_times(rk45['value'])} faster (at worst {_times(rk45['min_per_point'])}); "
         f"{_error(targets['X_agreement_rk45']['value'])}",
         _source("bench_sweep.py", "sweep")),
        ("the same grid's periodic orbits by shooting (`zener.periodic.solve`): CPU time "
         "against the sweep, and the largest difference in peak X where the sweep settled",
         f"{_times(periodic['cpu_speedup_vs_sweep_1_thread_one_orbit_per_point'])} less; "
         f"{_error(periodic['agreement']['max_rel_diff_X'])}",
         _source("bench_periodic.py", "periodic")),
        ("multi-harmonic balance, H = 9, the whole curve through both folds: the folds' "
         "error against shooting, and its speed against shooting",
         f"{_error(max(h9['fold_error']))}; {_times(h9['speedup_vs_shooting'])} faster",
         _source("bench_hb.py", "hb")),
        ('`method="auto"` against the best peer (numbalsoda with a numba right-hand side, '
         "CVODE, diffrax, jitcode, SciPy) at "
         f"equal accuracy (errors {levels}), alpha = N / (2 xi0) from {min(alphas):g} to "
         f"{max(alphas):g}: the best peer's time / auto's",
         f"{min(ratios):.2f}x to {max(ratios):.2f}x, median {statistics.median(ratios):.2f}x",
         _source("bench_steppers.py", "steppers")),
        (f"the paper's harmonic balance (eq. 24) on {hbm['grid']['n']:,} frequencies, "
         "against a `numpy.roots` loop",
         f"{_time(hbm['response_median_s'])}, {_times(hbm['speedup_response_vs_loop'])} faster",
         _source("bench_hbm.py", "hbm")),
        (f"a jump frequency continued in damping ({fold_curve['what']}), to its cusp",
         f"{_time(fold_curve['wall_s'])} for {fold_curve['points']} points",
         _source("bench_design.py", "design")),
        (f"a {basin['plane']['n']} x {basin['plane']['n']} basin of attraction (Fig. 18 (a), "
         f"Omega = {basin['Omega']:g}, every start to escape or a recurrence) on {cores} "
         f"threads; CPU per start against {basin['subsample']['peer']['name']} (numba "
         f"right-hand side, the same early stop) and {basin['subsample']['diffrax']['name']}, "
         "at the same classification",
         f"{_time(basin['engine'][str(cores)]['wall_s'])}; "
         f"{_times(basin['subsample']['ratio'])} and "
         f"{_times(basin['subsample']['ratio_diffrax'])} less",
         _source("bench_basin.py", "basin")),
    ]


def render(results_dir: Path = RESULTS_DIR) -> str:
    """README's block, markers included."""
    sweep = _load("sweep", results_dir)
    m = sweep["machine"]
    lines = [BEGIN,
             f"Measured on {m['cpu']} ({m['cores']} cores, shared: times move by tens of "
             "percent between runs, ratios less), one thread unless said; each results "
             "file names its load and versions.", "",
             "| result | value | measured by, results file |", "|---|---|---|"]
    lines += [f"| {what} | {value} | {how} |" for what, value, how in rows(results_dir)]
    lines.append(END)
    return "\n".join(lines)


def block_of(text: str) -> str:
    """The block between the markers of ``text``, markers included (ValueError if absent)."""
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        raise ValueError(f"README has no block between {BEGIN!r} and {END!r}")
    return text[start:end + len(END)]


def write(readme: Path = README, results_dir: Path = RESULTS_DIR) -> bool:
    """Put the rendered block into ``readme``; whether anything changed."""
    text = readme.read_text(encoding="utf-8")
    new = text.replace(block_of(text), render(results_dir))
    if new != text:
        readme.write_text(new, encoding="utf-8")
    return new != text


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="update README.md's block")
    mode.add_argument("--check", action="store_true",
                      help="exit status 1 if README.md's block differs from the results")
    args = parser.parse_args(argv)
    if args.write:
        print("README.md: updated" if write() else "README.md: already up to date")
    elif args.check:
        if block_of(README.read_text(encoding="utf-8")) != render():
            print("README.md's numbers differ from bench/results/: run "
                  "`python bench/readme_numbers.py --write`", file=sys.stderr)
            return 1
        print("README.md's numbers are those of bench/results/")
    else:
        print(render())
    return 0


if __name__ == "__main__":
    sys.exit(main())
