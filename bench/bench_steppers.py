"""Benchmark: work-precision of the engine's steppers against their peers, per core.

Run from the repository root (``make bench`` installs the peers):

    python bench/bench_steppers.py              # bench/results/steppers.{json,md,png}
    python bench/bench_steppers.py --quick      # two points, one tolerance (a smoke test)
    python bench/bench_steppers.py --callgrind  # instructions per step (valgrind)

Each point is eq. 18 in absolute coordinates from rest over the paper's 600 time
units, the steady-state peak X read over the last 10 % (Section 7).  The error is
|X / X_ref - 1| against a tight reference (engine rk8pd at rtol 1e-12, atol 1e-15;
bsimp at the same tolerances where alpha >= 1500).  The CPU time is this process's
(process_time), one thread (the process pinned to one core, XLA and BLAS to one
thread), one point per call.

Contenders: the engine's methods of ENGINE_TRY that the installed engine has (so native
methods added later are measured on a rerun), and the peers of bench/_wp_peers.py whose
import works (numbalsoda, SUNDIALS CVODE, diffrax, jitcode, SciPy).  The tolerance
ladder is every second decade from 1e-3 to 1e-11 (atol = 1e-3 rtol; ``--full-ladder``
every decade), every third (second) decade for a Python right-hand side; a contender's tighter rungs at a point are skipped once one
run there takes over BUDGET_S.  Repetitions go round-robin over all contenders of a
point (drift hits them alike) and each time is the median.  At each accuracy level the
summary gives each contender's cheapest run that reaches it and the ratio best peer /
engine "auto".  Not a test: nothing here asserts a time.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_var] = "1"
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                      "intra_op_parallelism_threads=1")
os.environ.setdefault("JAX_PLATFORMS", "cpu")

import argparse  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from _common import (REPO_DIR, RESULTS_DIR, describe_machine,  # noqa: E402
                     machine_sentence, write_results)
from _wp_peers import T_END, WINDOW, available, diffrax_ensemble  # noqa: E402
import zener  # noqa: E402
from zener.engine import METHODS  # noqa: E402

#: the engine methods measured (those the installed engine has)
ENGINE_TRY = ("rkf45", "rk8pd", "dop853", "bsimp", "msbdf", "rodas5p", "auto")
ENGINE = tuple(m for m in ENGINE_TRY if m in METHODS)
#: --full-ladder: every decade (a Python right-hand side every second one), ~25 min on 2
#: shared cores; the default every second decade (a Python right-hand side every third)
FULL_RTOLS = tuple(10.0 ** -k for k in range(3, 12))
RTOLS = FULL_RTOLS[::2]
PYTHON_RTOLS = FULL_RTOLS[::2]
ATOL_OVER_RTOL = 1e-3
LEVELS = (1e-6, 1e-9)
GAMMA = -0.1
REPEATS = 3
BUDGET_S = 3.0       #: a run longer than this ends the contender's ladder at the point
REPEAT_MAX_S = 0.5   #: runs longer than this are not repeated
#: (label, N, xi0, Omega)
POINTS = [("freq", 3.0, 0.1, W) for W in (0.1, 0.3, 2.0, 10.0, 100.0)] + [
    ("alpha", 3.0, 0.01, 3.0), ("alpha", 3.0, 1e-3, 3.0), ("alpha", 3.0, 1e-4, 3.0),
    ("alpha", 30.0, 1e-4, 3.0), ("alpha", 1e4, 1.0, 3.0)]


def alpha_of(N, xi0):
    return N / (2.0 * xi0)


def engine_run(p, W, method, rtol, atol):
    r = zener.sweep([W], p, method=method, rtol=rtol, atol=atol, threads=1, max_steps=10**9)
    return (float(r.X[0]) if r.ok[0] else np.nan), str(r.method[0]), int(r.steps[0])


def reference(p, W):
    """The tight reference X, and how it was made."""
    tight = dict(rtol=1e-12, atol=1e-15)
    if alpha_of(p.N, p.xi0) >= 1500:
        return engine_run(p, W, "bsimp", **tight)[0], "bsimp 1e-12"
    return engine_run(p, W, "rk8pd", **tight)[0], "rk8pd 1e-12"


def engine_revision() -> str:
    """The last commit that changed the engine (csrc/, zener/), "+dirty" if they differ from it."""
    try:
        rev = subprocess.run(["git", "log", "-1", "--format=%h", "--", "csrc", "zener"],
                             cwd=REPO_DIR, capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "csrc", "zener"],
                               cwd=REPO_DIR, capture_output=True, text=True).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except OSError:
        return "unknown"


# ------------------------------------------------------------------ the runs


def jobs_of(p, W, alpha, rtols, peers, label):
    """(contender, rtol, fn, count) of every run at this point, in ladder order."""
    jobs = []
    for m in ENGINE:
        for rtol in rtols:
            def fn(m=m, rtol=rtol):
                X, used, steps = engine_run(p, W, m, rtol, rtol * ATOL_OVER_RTOL)
                return X, {"steps": steps, "used": used}
            jobs.append((f"engine {m}", rtol, fn, None))
    for peer in peers:
        if not peer.where(alpha, W):
            continue
        if peer.prepare is not None:
            peer.compile_s[label] = peer.prepare(p, W)
        python = PYTHON_RTOLS if len(rtols) == len(FULL_RTOLS) else FULL_RTOLS[::3]
        ladder = python if peer.python_rhs and len(rtols) > 1 else rtols
        for rtol in ladder:
            def fn(peer=peer, rtol=rtol):
                return peer.run(p, W, rtol, rtol * ATOL_OVER_RTOL)
            count = getattr(peer.run, "count", None)
            jobs.append((peer.name, rtol, fn, count and (lambda c=count, r=rtol:
                                                         c(p, W, r, r * ATOL_OVER_RTOL))))
    return jobs


def run_point(label, N, xi0, W, rtols, peers, repeats):
    """Every contender's ladder at one point, repetitions round-robin over the contenders."""
    p = zener.Params(N=N, xi0=xi0, gamma=GAMMA)
    alpha = alpha_of(N, xi0)
    X_ref, how = reference(p, W)
    jobs = jobs_of(p, W, alpha, rtols, peers, label)
    times = {i: [] for i in range(len(jobs))}
    results, over_budget = {}, set()
    for rep in range(repeats):
        for i, (name, rtol, fn, _) in enumerate(jobs):
            if name in over_budget and i not in results:
                continue  # a looser rung of this contender already took over BUDGET_S
            if rep and (i not in results or times[i][0] > REPEAT_MAX_S):
                continue
            c = time.process_time()
            out = fn()
            times[i].append(time.process_time() - c)
            results[i] = out
            if times[i][-1] > BUDGET_S:
                over_budget.add(name)
    runs = []
    for i, (name, rtol, _, count) in enumerate(jobs):
        if i not in results:
            continue
        X, counts = results[i]
        counts = dict(counts, **(count() if count else {}))
        used = counts.pop("used", name.split(" ", 1)[1] if name.startswith("engine") else "")
        runs.append(dict(method=name, used=used, rtol=rtol, cpu_s=statistics.median(times[i]),
                         repeats=len(times[i]), X=X, error=abs(X / X_ref - 1), **counts))
    return dict(label=label, N=N, xi0=xi0, alpha=alpha, Omega=W, X_ref=X_ref, reference=how,
                runs=runs)


def cheapest(runs, name, level):
    ok = [r for r in runs if r["method"] == name and r["error"] <= level]
    return min(ok, key=lambda r: r["cpu_s"]) if ok else None


def _work(r):
    """Steps, else right-hand-side evaluations, as a short string."""
    if r is None:
        return "–"
    if "steps" in r:
        return f"{r['steps']:,} steps"
    return f"{r['nfev']:,} f" if "nfev" in r else "–"


def summary(points):
    rows = []
    for pt in points:
        names = sorted({r["method"] for r in pt["runs"]})
        for level in LEVELS:
            best = {n: cheapest(pt["runs"], n, level) for n in names}
            auto = best.get("engine auto")
            eng = [best[n] for n in names if n.startswith("engine") and best[n]]
            top_engine = min(eng, key=lambda r: r["cpu_s"]) if eng else None
            peer = [best[n] for n in names if not n.startswith("engine") and best[n]]
            top = min(peer, key=lambda r: r["cpu_s"]) if peer else None
            fewest = [r for r in best.values() if r and "steps" in r]
            fewest = min(fewest, key=lambda r: r["steps"]) if fewest else None
            rows.append(dict(
                alpha=pt["alpha"], Omega=pt["Omega"], N=pt["N"], level=level,
                auto=auto and auto["cpu_s"], auto_used=auto and auto["used"],
                auto_work=_work(auto), auto_rtol=auto and auto["rtol"],
                best_engine=top_engine and top_engine["method"],
                best_engine_cpu=top_engine and top_engine["cpu_s"],
                rkf45=best.get("engine rkf45") and best["engine rkf45"]["cpu_s"],
                peer=top and top["method"], peer_cpu=top and top["cpu_s"],
                peer_work=_work(top), peer_rtol=top and top["rtol"],
                fewest_steps=fewest and f"{fewest['method']} {fewest['steps']:,}",
                ratio=(top["cpu_s"] / auto["cpu_s"]) if (top and auto) else None))
    return rows


def _ms(v):
    return "–" if v is None else f"{v * 1e3:.2f} ms"


def markdown(result) -> str:
    m = result["machine"]
    lines = ["# Work-precision: the engine's steppers against their peers", "",
             machine_sentence("bench_steppers.py", m) +
             f"engine commit {result['engine_commit']}, methods {', '.join(result['engine'])}; "
             "CPU per point, one thread; eq. 18 from rest, 600 time units, peak X over the "
             "last 10 %, gamma = -0.1.  Error: |X / X_ref - 1|.  Ladder rtol "
             f"{', '.join(f'{r:g}' for r in result['rtols'])} (atol 1e-3 rtol; a Python "
             f"right-hand side every second rung), medians of up to {result['repeats']} "
             f"round-robin repetitions; whole run {result['wall_s']:.0f} s.", ""]
    if result["left_out"]:
        lines += ["Peers left out (import or setup failed): " + "; ".join(
            f"{k}: {v}" for k, v in result["left_out"].items()), ""]
    lines += ["## At equal accuracy: cheapest run reaching each error level", "",
              "Steps: accepted steps where the contender reports them, else right-hand-side "
              "evaluations (f).", "",
              "| alpha | N | Omega | error <= | engine auto (stepper, rtol, work) | best engine "
              "| best peer (rtol, work) | peer CPU | peer / auto | fewest steps |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["summary"]:
        ratio = "–" if r["ratio"] is None else f"{r['ratio']:.2f}x"
        auto = (f"{_ms(r['auto'])} ({r['auto_used']}, {r['auto_rtol']:g}, {r['auto_work']})"
                if r["auto"] is not None else "–")
        beng = (f"{r['best_engine']} {_ms(r['best_engine_cpu'])}" if r["best_engine"] else "–")
        peer = (f"{r['peer']} ({r['peer_rtol']:g}, {r['peer_work']})" if r["peer"] else "–")
        lines.append(f"| {r['alpha']:g} | {r['N']:g} | {r['Omega']:g} | {r['level']:g} | "
                     f"{auto} | {beng} | {peer} | {_ms(r['peer_cpu'])} | {ratio} | "
                     f"{r['fewest_steps'] or '–'} |")
    if result.get("compile"):
        lines += ["", "## Compile time (not in the CPU above; wall, s; 0.00: XLA's cache, "
                  "the same shapes as a point before)", "",
                  "| contender | per point or once |", "|---|---|"]
        for name, d in result["compile"].items():
            lines.append(f"| {name} | " + ", ".join(f"{k}: {v:.2f}" for k, v in d.items())
                         + " |")
    if result.get("ensemble"):
        e = result["ensemble"]
        lines += ["", "## The Fig. 18 (a) grid at once: a jax.vmap of diffrax against "
                  "zener.sweep (one thread)", "",
                  f"{e['points']} of the {e['grid']} frequencies (those the engine's auto "
                  "sweep does not report escaped), rtol "
                  f"{e['rtol']:g}, atol {e['atol']:g}.  diffrax samples the last "
                  "min(window, 16 periods) at 1024 points per lane.", "",
                  "| contender | compile | CPU | CPU / auto sweep | max rel. dX vs auto | "
                  "steps |", "|---|---|---|---|---|---|"]
        for row in e["rows"]:
            comp = "–" if row["compile_s"] is None else f"{row['compile_s']:.1f} s"
            lines.append(f"| {row['name']} | {comp} | {row['cpu_s']:.3f} s | "
                         f"{row['cpu_s'] / e['rows'][0]['cpu_s']:.2f}x | "
                         f"{row['max_rel_dX']:.1e} | {row['steps']} |")
    if result.get("callgrind"):
        lines += ["", "## Instructions per step (callgrind)", ""] + result["callgrind"]["md"]
    lines += ["", "## Every run", "",
              "| alpha | Omega | contender | rtol | CPU | repeats | error | steps | f evals |",
              "|---|---|---|---|---|---|---|---|---|"]
    for pt in result["points"]:
        for r in pt["runs"]:
            used = f" ({r['used']})" if r["method"] == "engine auto" else ""
            lines.append(f"| {pt['alpha']:g} | {pt['Omega']:g} | {r['method']}{used} | "
                         f"{r['rtol']:g} | {r['cpu_s'] * 1e3:.2f} ms | {r['repeats']} | "
                         f"{r['error']:.1e} | {r.get('steps', '–')} | {r.get('nfev', '–')} |")
    return "\n".join(lines) + "\n"


def plot(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pts = result["points"]
    cols = min(5, len(pts))
    rows = (len(pts) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.4 * rows), squeeze=False)
    names = sorted({r["method"] for pt in pts for r in pt["runs"]})
    colors = {n: f"C{i % 10}" for i, n in enumerate(names)}
    marks = {n: "os^vD<>"[(i // 10) % 7] for i, n in enumerate(names)}
    for ax, pt in zip(axes.flat, pts):
        for n in names:
            rs = sorted((r for r in pt["runs"] if r["method"] == n and np.isfinite(r["error"])),
                        key=lambda r: r["rtol"])
            if rs:
                ax.loglog([r["cpu_s"] for r in rs], [max(r["error"], 1e-16) for r in rs],
                          marks[n] + ("-" if n.startswith("engine") else "--"),
                          color=colors[n], ms=3, lw=1.6 if n == "engine auto" else 0.9,
                          label=n)
        for level in LEVELS:
            ax.axhline(level, color="0.6", lw=0.6, ls=":")
        ax.set_title(f"alpha {pt['alpha']:g}, N {pt['N']:g}, Omega {pt['Omega']:g}", fontsize=8)
        ax.grid(True, which="both", alpha=0.2)
        ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("CPU per point, s", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("error in peak X", fontsize=8)
    for ax in axes.flat[len(pts):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    for ax in axes.flat[:len(pts)]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.legend(list(seen.values()), list(seen.keys()), fontsize=7, loc="lower center",
               ncol=6, frameon=False)
    fig.suptitle(f"Work-precision, engine {result['engine_commit']}", fontsize=9)
    fig.tight_layout(rect=(0, 0.03 + 0.025 * (len(seen) // 6 + 1), 1, 0.97))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def ensemble(quick, rtol=1e-8):
    """diffrax's vmap over the Fig. 18 (a) grid against one zener.sweep of it per method."""
    from zener.compare import FIG18_OMEGA, FIG18_PARAMS
    p = FIG18_PARAMS[0]
    Omega = np.asarray(FIG18_OMEGA)[:4] if quick else np.asarray(FIG18_OMEGA)
    atol = rtol * ATOL_OVER_RTOL
    rows, X_auto = [], None
    for m in [m for m in ("auto", "dop853", "rk8pd") if m in ENGINE] + [
            m for m in ENGINE if m not in ("auto", "dop853", "rk8pd", "rkf45", "bsimp",
                                           "msbdf")]:
        c = time.process_time()
        r = zener.sweep(Omega, p, method=m, rtol=rtol, atol=atol, threads=1)
        cpu = time.process_time() - c
        if X_auto is None:
            ok = np.asarray(r.ok)
            X_auto = np.asarray(r.X)
        dX = np.nanmax(np.abs(np.asarray(r.X)[ok] / X_auto[ok] - 1))
        rows.append(dict(name=f"zener.sweep {m}", compile_s=None, cpu_s=cpu,
                         max_rel_dX=float(dX), steps=f"{int(np.sum(np.asarray(r.steps)[ok])):,}"
                         " in all"))
    for solver in ("Tsit5", "Dopri8"):
        try:
            X, comp, cpu, steps = diffrax_ensemble(Omega[ok], p, rtol, atol, solver)
        except ImportError as e:
            print(f"ensemble: diffrax left out ({e})")
            break
        rows.append(dict(name=f"diffrax {solver} vmap", compile_s=comp, cpu_s=cpu,
                         max_rel_dX=float(np.nanmax(np.abs(X / X_auto[ok] - 1))),
                         steps=f"{steps:,} (slowest lane; every lane pays it)"))
        print(f"ensemble diffrax {solver}: {cpu:.2f} s", flush=True)
    return dict(grid=len(Omega), points=int(ok.sum()), rtol=rtol, atol=atol, rows=rows)


def pin_one_core():
    """Pin this process to one core (the last allowed one): one thread per contender."""
    try:
        cpus = sorted(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpus[-1]})
        return cpus[-1]
    except (AttributeError, OSError):
        return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="two points, one tolerance, one repetition (a smoke test)")
    ap.add_argument("--outdir", default=RESULTS_DIR)
    ap.add_argument("--repeats", type=int, default=REPEATS)
    ap.add_argument("--peers", default="numbalsoda,CVODE,diffrax,jitcode,scipy",
                    help="peer families, comma-separated (default all)")
    ap.add_argument("--full-ladder", action="store_true",
                    help="rtol every decade 1e-3..1e-11 (default every second decade)")
    ap.add_argument("--no-ensemble", action="store_true")
    ap.add_argument("--callgrind", action="store_true",
                    help="only the instruction counts (valgrind), into steppers_callgrind.md")
    args = ap.parse_args(argv)
    if args.callgrind:
        import _wp_callgrind
        return _wp_callgrind.main(args.outdir)
    wall0 = time.perf_counter()
    core = pin_one_core()
    machine = describe_machine()
    families = [f for f in args.peers.split(",") if f]
    todo = [POINTS[2], POINTS[7]] if args.quick else POINTS
    rtols = (1e-8,) if args.quick else FULL_RTOLS if args.full_ladder else RTOLS
    repeats = 1 if args.quick else args.repeats
    peers, left_out = available(families)
    points = []
    for k, (label, N, xi0, W) in enumerate(todo):
        # quick: the peers at the first point only, the engine at both
        # (and not the two that take seconds a run)
        pts_peers = peers if not args.quick else [
            q for q in peers if q.name.startswith("numbalsoda") or (
                k == 0 and q.name not in ("scipy Radau", "diffrax Kvaerno5"))]
        points.append(run_point(f"alpha {alpha_of(N, xi0):g} Omega {W:g}", N, xi0, W, rtols,
                                pts_peers, repeats))
        print(f"alpha {alpha_of(N, xi0):g} Omega {W:g} done "
              f"({time.perf_counter() - wall0:.0f} s)", flush=True)
    ens = None if args.no_ensemble else ensemble(args.quick)
    compile_s = {q.name: q.compile_s for q in peers if q.compile_s}
    result = {"machine": dict(machine, pinned_core=core), "engine_commit": engine_revision(),
              "engine": list(ENGINE), "peers": [q.name for q in peers],
              "left_out": left_out, "t_end": T_END, "window": WINDOW,
              "rtols": list(rtols), "repeats": repeats, "levels": list(LEVELS),
              "points": points, "summary": summary(points), "compile": compile_s,
              "ensemble": ens}
    cg = os.path.join(args.outdir, "steppers_callgrind.json")
    if os.path.exists(cg) and not args.quick:
        import json
        with open(cg, encoding="utf-8") as f:
            result["callgrind"] = json.load(f)
    result["wall_s"] = time.perf_counter() - wall0
    text = markdown(result)
    write_results(args.outdir, "steppers", result, text)
    plot(result, os.path.join(args.outdir, "steppers.png"))
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
