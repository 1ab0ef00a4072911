"""Benchmark: work-precision of the engine's steppers against numbalsoda and SciPy, per core.

Run from the repository root (``make bench`` installs numba, numbalsoda and gfortran):

    python bench/bench_steppers.py            # writes bench/results/steppers.{json,md,png}
    python bench/bench_steppers.py --quick    # two points, one tolerance (a smoke test)

Each point is eq. 18 in absolute coordinates from rest over the paper's 600 time
units, the steady-state peak X read over the last 10 % (Section 7).  The error is
|X / X_ref - 1| against a tight reference (engine rk8pd at rtol 1e-12, atol 1e-15;
bsimp at the same tolerances where alpha >= 1500, checked against rk8pd where both
run).  The CPU time is this process's, one thread, one point per call.  Peers:

- numbalsoda's dop853 and lsoda (C++ and Fortran, the right-hand side a numba cfunc,
  no Python in the loop), sampled at 256 points per period over the window;
- SciPy's solve_ivp LSODA, DOP853 and Radau (analytic Jacobian) at rtol 1e-8 only,
  where Omega <= 10, and DOP853 only where alpha <= 150 (elsewhere each takes minutes
  per point: Radau 330 s at Omega = 100).

A peer's peak is read off its samples of (x, x', x'') as the engine reads its own: the
quintic Hermite interpolant on the interval where x' changes sign, its extremum by
bisection (see sampled_peak).  Points: the Fig. 18 (a) isolator (N = 3, xi0 = 0.1, gamma = -0.1) at
Omega 0.1 to 100 (the jump region left out: from rest those points escape), and
alpha = N / (2 xi0) from 15 to 1.5e5 at Omega = 3, with N up to 1e4.  At each
accuracy level the summary gives each contender's cheapest run that reaches it and
the ratio best peer / engine "auto".  Not a test: nothing here asserts a time.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from _common import (RESULTS_DIR, describe_machine, eq18_cfunc, eq18_coefficients,  # noqa: E402
                     eq18_jacobian, eq18_rhs, machine_sentence, write_results)
import zener  # noqa: E402

T_END, WINDOW = 600.0, 0.1
RTOLS = (1e-6, 1e-8, 1e-10)
ATOL_OVER_RTOL = 1e-3
ENGINE = ("rkf45", "rk8pd", "dop853", "bsimp", "msbdf", "auto")
LEVELS = (1e-6, 1e-8)
SAMPLES_PER_PERIOD = 256
GAMMA = -0.1
#: (label, N, xi0, Omega)
POINTS = [("freq", 3.0, 0.1, W) for W in (0.1, 0.3, 2.0, 10.0, 100.0)] + [
    ("alpha", 3.0, 0.01, 3.0), ("alpha", 3.0, 1e-3, 3.0), ("alpha", 3.0, 1e-4, 3.0),
    ("alpha", 30.0, 1e-4, 3.0), ("alpha", 1e4, 1.0, 3.0)]


def alpha_of(N, xi0):
    return N / (2.0 * xi0)


def cpu(fn):
    """(result, CPU seconds): the median of up to 7 runs, as many as fit in 0.5 s (one
    if a run takes longer): on this shared host a single run can take twice the time."""
    times, out = [], None
    for _ in range(7):
        c = time.process_time()
        out = fn()
        times.append(time.process_time() - c)
        if sum(times) > 0.5:
            break
    return out, float(np.median(times))


def engine_run(p, W, method, rtol, atol):
    r = zener.sweep([W], p, method=method, rtol=rtol, atol=atol, threads=1, max_steps=10**9)
    return (float(r.X[0]) if r.ok[0] else np.nan), str(r.method[0])


def reference(p, W):
    """The tight reference X, and how it was made."""
    tight = dict(rtol=1e-12, atol=1e-15)
    if alpha_of(p.N, p.xi0) >= 1500:
        return engine_run(p, W, "bsimp", **tight)[0], "bsimp 1e-12"
    return engine_run(p, W, "rk8pd", **tight)[0], "rk8pd 1e-12"


# ------------------------------------------------------------------ peers


def window_times(W):
    T = 2 * np.pi / W
    n = int(np.ceil(T_END * WINDOW / T * SAMPLES_PER_PERIOD)) + 1
    return np.concatenate(([0.0], np.linspace(T_END * (1 - WINDOW), T_END, n)))


def sampled_peak(t, Y):
    """Largest |x| of a solution sampled as rows (x, x', x''): the largest sample, then
    on the interval beside it where x' changes sign the quintic Hermite interpolant
    (the engine's own dense output, dense.h) and its extremum by bisection on the
    slope; its error, (2 pi / 256)^6 / 46080 ~ 1e-13, is below every error compared."""
    x = Y[:, 0]
    i = int(np.argmax(np.abs(x)))
    best = abs(x[i])
    for j in (i - 1, i):
        if j < 0 or j + 1 >= len(x) or np.sign(Y[j, 1]) == np.sign(Y[j + 1, 1]):
            continue
        h = t[j + 1] - t[j]
        p0, v0, a0 = Y[j, 0], h * Y[j, 1], h * h * Y[j, 2]
        p1, v1, a1 = Y[j + 1, 0], h * Y[j + 1, 1], h * h * Y[j + 1, 2]
        c = [p0, v0, 0.5 * a0, -10 * p0 - 6 * v0 - 1.5 * a0 + 0.5 * a1 - 4 * v1 + 10 * p1,
             15 * p0 + 8 * v0 + 1.5 * a0 - a1 + 7 * v1 - 15 * p1,
             -6 * p0 - 3 * v0 - 0.5 * a0 + 0.5 * a1 - 3 * v1 + 6 * p1]
        value = np.polynomial.Polynomial(c)
        slope = value.deriv()
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if np.sign(slope(mid)) == np.sign(slope(lo)):
                lo = mid
            else:
                hi = mid
        best = max(best, abs(value(0.5 * (lo + hi))))
    return float(best)


def scipy_run(p, W, method, rtol, atol):
    from scipy.integrate import solve_ivp
    te = window_times(W)
    kw = dict(jac=eq18_jacobian(p, W)) if method == "Radau" else {}
    s = solve_ivp(eq18_rhs(p, W), (0, T_END), [1.0, 0.0, 0.0], method=method, t_eval=te,
                  rtol=rtol, atol=atol, **kw)
    return sampled_peak(te[1:], s.y[:, 1:].T) if s.success else np.nan


_NB = {}


def _numba_rhs():
    """The address of eq. 18's cfunc (bench/_common.py), compiled and warmed up once."""
    if "rhs" not in _NB:
        import numbalsoda as nb
        _NB["rhs"] = eq18_cfunc().address
        for solver in (nb.dop853, nb.lsoda):  # the first call compiles its wrapper: not timed
            solver(_NB["rhs"], np.array([1.0, 0.0, 0.0]), np.linspace(0.0, 1.0, 3),
                   data=np.array([15.0, 4.0, -0.1, 2.0]), rtol=1e-6, atol=1e-9, mxstep=10**9)
    return _NB["rhs"]


def numbalsoda_run(p, W, method, rtol, atol):
    import numbalsoda
    data = np.array(eq18_coefficients(p, W))
    te = window_times(W)
    u0 = np.array([1.0, 0.0, 0.0])
    solver = numbalsoda.dop853 if method == "dop853" else numbalsoda.lsoda
    usol, ok = solver(_numba_rhs(), u0, te, data=data, rtol=rtol, atol=atol, mxstep=10**9)
    return sampled_peak(te[1:], usol[1:]) if ok else np.nan


def peers(alpha, Omega):
    """(name, runner, method, rtols) of every peer run at this alpha and Omega."""
    out = []
    try:
        import numbalsoda  # noqa: F401
        _numba_rhs()  # compiled and warmed up here, outside the timings
        out += [("numbalsoda dop853", numbalsoda_run, "dop853", RTOLS),
                ("numbalsoda lsoda", numbalsoda_run, "lsoda", RTOLS)]
    except ImportError:
        pass
    if Omega <= 10:
        out += [("scipy LSODA", scipy_run, "LSODA", (1e-8,)),
                ("scipy Radau", scipy_run, "Radau", (1e-8,))]
        if alpha <= 150:
            out.append(("scipy DOP853", scipy_run, "DOP853", (1e-8,)))
    return out


# ------------------------------------------------------------------ the runs


def run_point(label, N, xi0, W, rtols, with_scipy=True):
    p = zener.Params(N=N, xi0=xi0, gamma=GAMMA)
    alpha = alpha_of(N, xi0)
    X_ref, how = reference(p, W)
    runs = []
    for m in ENGINE:
        for rtol in rtols:
            (X, used), c = cpu(lambda: engine_run(p, W, m, rtol, rtol * ATOL_OVER_RTOL))
            runs.append(dict(method=f"engine {m}", used=used, rtol=rtol, cpu_s=c, X=X,
                             error=abs(X / X_ref - 1)))
    for name, fn, m, peer_rtols in peers(alpha, W):
        if not with_scipy and name.startswith("scipy"):
            continue
        for rtol in [r for r in peer_rtols if r in rtols]:
            X, c = cpu(lambda: fn(p, W, m, rtol, rtol * ATOL_OVER_RTOL))
            runs.append(dict(method=name, used=m, rtol=rtol, cpu_s=c, X=X,
                             error=abs(X / X_ref - 1)))
    return dict(label=label, N=N, xi0=xi0, alpha=alpha, Omega=W, X_ref=X_ref, reference=how,
                runs=runs)


def cheapest(runs, name, level):
    ok = [r for r in runs if r["method"] == name and r["error"] <= level]
    return min(ok, key=lambda r: r["cpu_s"]) if ok else None


def summary(points):
    rows = []
    for pt in points:
        names = sorted({r["method"] for r in pt["runs"]})
        for level in LEVELS:
            best = {n: cheapest(pt["runs"], n, level) for n in names}
            auto = best.get("engine auto")
            peer = [best[n] for n in names if not n.startswith("engine") and best[n]]
            top = min(peer, key=lambda r: r["cpu_s"]) if peer else None
            rows.append(dict(alpha=pt["alpha"], Omega=pt["Omega"], N=pt["N"], level=level,
                             auto=auto and auto["cpu_s"], auto_used=auto and auto["used"],
                             rkf45=best.get("engine rkf45") and best["engine rkf45"]["cpu_s"],
                             peer=top and top["method"], peer_cpu=top and top["cpu_s"],
                             ratio=(top["cpu_s"] / auto["cpu_s"]) if (top and auto) else None))
    return rows


def markdown(result) -> str:
    m = result["machine"]
    lines = ["# Work-precision: the engine's steppers against numbalsoda and SciPy", "",
             machine_sentence("bench_steppers.py", m) +
             "CPU per point, one thread; eq. 18 from rest, 600 time units, peak X over the "
             "last 10 %, gamma = -0.1.  Error: |X / X_ref - 1|.", "",
             "## At equal accuracy: cheapest run reaching each error level", "",
             "| alpha | N | Omega | error <= | engine auto (stepper) | engine rkf45 | best peer "
             "| peer CPU | peer / auto |", "|---|---|---|---|---|---|---|---|---|"]
    fmt = (lambda v: "–" if v is None else f"{v * 1e3:.2f} ms")
    for r in result["summary"]:
        ratio = "–" if r["ratio"] is None else f"{r['ratio']:.2f}x"
        lines.append(f"| {r['alpha']:g} | {r['N']:g} | {r['Omega']:g} | {r['level']:g} | "
                     f"{fmt(r['auto'])} ({r['auto_used'] or '–'}) | {fmt(r['rkf45'])} | "
                     f"{r['peer'] or '–'} | {fmt(r['peer_cpu'])} | {ratio} |")
    lines += ["", "## Every run", "",
              "| alpha | Omega | contender | rtol | CPU | error |", "|---|---|---|---|---|---|"]
    for pt in result["points"]:
        for r in pt["runs"]:
            used = f" ({r['used']})" if r["method"] == "engine auto" else ""
            lines.append(f"| {pt['alpha']:g} | {pt['Omega']:g} | {r['method']}{used} | "
                         f"{r['rtol']:g} | {r['cpu_s'] * 1e3:.2f} ms | {r['error']:.1e} |")
    return "\n".join(lines) + "\n"


def plot(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pts = result["points"]
    cols = 5
    fig, axes = plt.subplots((len(pts) + cols - 1) // cols, cols, figsize=(3.4 * cols, 6.4),
                             squeeze=False)
    names = sorted({r["method"] for pt in pts for r in pt["runs"]})
    colors = {n: f"C{i % 10}" for i, n in enumerate(names)}
    for ax, pt in zip(axes.flat, pts):
        for n in names:
            rs = sorted((r for r in pt["runs"] if r["method"] == n and np.isfinite(r["error"])),
                        key=lambda r: r["rtol"])
            if rs:
                ax.loglog([max(r["error"], 1e-16) for r in rs], [r["cpu_s"] for r in rs],
                          "o-" if n.startswith("engine") else "s--", color=colors[n], ms=3,
                          lw=1, label=n)
        ax.set_title(f"alpha {pt['alpha']:g}, N {pt['N']:g}, Omega {pt['Omega']:g}", fontsize=8)
        ax.grid(True, which="both", alpha=0.2)
        ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("error in peak X", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("CPU per point, s", fontsize=8)
    for ax in axes.flat[len(pts):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=6, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="two points, one tolerance")
    ap.add_argument("--outdir", default=RESULTS_DIR)
    args = ap.parse_args(argv)
    machine = describe_machine()
    todo = [POINTS[2], POINTS[7]] if args.quick else POINTS
    rtols = (1e-8,) if args.quick else RTOLS
    points = []
    for label, N, xi0, W in todo:
        points.append(run_point(label, N, xi0, W, rtols, with_scipy=not args.quick))
        print(f"alpha {alpha_of(N, xi0):g} Omega {W:g} done", flush=True)
    result = {"machine": machine, "t_end": T_END, "window": WINDOW, "points": points,
              "summary": summary(points)}
    text = markdown(result)
    write_results(args.outdir, "steppers", result, text)
    plot(result, os.path.join(args.outdir, "steppers.png"))
    print(text)


if __name__ == "__main__":
    main()
