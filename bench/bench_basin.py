"""Benchmark: a basin of attraction of Fig. 18 (a) through the ensemble kernel, and a peer.

A 256 x 256 grid of starts in the plane of the mass's displacement and velocity relative
to the base (``rest_plane_starts``: the rest of the model at rest, eqs. 11-12), x and v in
[-4, 4] X0 (the safe basin of Fig. 18 (a) at Omega = 0.8 and its escape boundary: the
region holds some 87 % of the safe starts of a [-8, 8] probe, the rest thin fingers
beyond), is classified by ``zener._solvers.ensemble.run_starts`` (the C kernel, dop853,
early stop at escape or at a period-k recurrence of the stroboscopic map) on 1 and 2
threads: wall time and time per start.

The peer: the same classification written with numbalsoda (its dop853 on a numba cfunc
of eq. 18, ``_common.eq18_cfunc``), the same early stop (a call per forcing period onto
the section, the same escape bound and recurrence test in Python), on a random subsample
of the starts, one thread.  Both are checked against a tight reference (the kernel at rtol
1e-12, recurrence_tol 1e-9) on that subsample: the fraction of starts classified alike
(escaped, or settled onto the same attractor), so that the CPU per start is compared at
equal classification accuracy.  The second peer: diffrax's Dopri8 under ``jax.vmap`` over
the same subsample, one jit-compiled call (``diffrax_ensemble``: escape a terminating
event; a vmapped lane cannot stop at its recurrence, so settled lanes run the horizon the
kernel needed and the same rule classifies their sections); skipped if JAX is missing.

Results go to ``bench/results/basin.json`` and ``basin.md``.  Run ``python
bench/bench_basin.py`` from the checkout (about 20 s on 2 cores; ``--quick``: a 64 x 64
grid and a small subsample).  Not a test: nothing here asserts a time.
"""
from __future__ import annotations

import argparse
import contextlib
import math
import os
import subprocess
import sys
import time

import numpy as np

import zener
from _common import (REPO_DIR, RESULTS_DIR, describe_machine, eq18_coefficients, eq18_cfunc,
                     machine_sentence, median_time, write_results)
from zener._solvers import ensemble

P = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)  # Fig. 18 (a)
OMEGA = 0.8
PLANE = (-4.0, 4.0)          # x and v, units of X0
GRID = 256
SUBSAMPLE = 400              # starts of the peer comparison
SETTINGS = dict(rtol=1e-9, atol=1e-9, recurrence_tol=1e-6, confirm=3, max_periods=400,
                max_period=8)
REFERENCE = dict(SETTINGS, rtol=1e-12, atol=1e-12, recurrence_tol=1e-9, max_periods=3000)
SAME_ATTRACTOR = 1e-3        # section points this close (scaled) are one attractor
REPEATS = 3


def plane(n: int):
    x, v = np.meshgrid(np.linspace(*PLANE, n), np.linspace(*PLANE, n))
    return ensemble.rest_plane_starts(OMEGA, P, x, v)


def scaled(a, W=OMEGA):
    return np.asarray(a) * np.array([1.0, 1.0 / W, 1.0 / W**2])


def labels(status, section, attractors):
    """Per start: -1 escaped, -2 anything else not settled, else the index of the
    attractor (rows of ``attractors``, section points) its section point is nearest to."""
    out = np.full(len(status), -2)
    out[status == "escaped"] = -1
    ok = status == "ok"
    if np.any(ok):
        d = np.max(np.abs(scaled(section[ok])[:, None, :] - scaled(attractors)[None]), axis=2)
        out[ok] = np.where(d.min(axis=1) < SAME_ATTRACTOR, d.argmin(axis=1), -3)
    return out


def change(a_, b_):
    """The kernel's section measure: the scaled max difference relative to b's size."""
    sa, sb = scaled(a_), scaled(b_)
    size = np.max(np.abs(sb))
    return np.max(np.abs(sa - sb)) / size if size > 0 else np.max(np.abs(sa - sb))


def recurrence(sections, m):
    """The period k of section m's recurrence (0: none): the smallest k <= max_period with
    the section measure <= tol, the sections between distinct (above sqrt(tol))."""
    tol = SETTINGS["recurrence_tol"]
    for k in range(1, min(SETTINGS["max_period"], m) + 1):
        d = change(sections[m], sections[m - k])
        if d <= tol:
            return k
        if d <= math.sqrt(tol):
            return 0
    return 0


def sections_classify(sections):
    """(status, section) of one start from its sections (an iterable: the start, then one
    per period; a non-finite one once escaped), read one at a time so that a lazy one
    stops at the verdict: the kernel's rule, the same k ``confirm`` times in a row."""
    seen = []
    run_k = run = 0
    for m, sec in enumerate(sections):
        if not np.all(np.isfinite(sec)):
            return "escaped", None
        seen.append(sec)
        if m == 0:
            continue
        kk = recurrence(seen, m)
        run = run + 1 if (kk > 0 and kk == run_k) else int(kk > 0)
        run_k = kk
        if run >= SETTINGS["confirm"]:
            return "ok", sec
    return "unsettled", seen[-1]


# ------------------------------------------------------------------ the numbalsoda peer


def numbalsoda_classifier():
    """``classify(start) -> (status, section)`` with numbalsoda's dop853, the kernel's
    early stop written in Python: a call per period onto the section, escape at |z|
    beyond the engine's bound (at 8 points per period, or a failed call), the recurrence
    rule of ``sections_classify`` applied as each section comes."""
    # dop853.f reports each escape's failed step on unit 6: unbuffered, so that
    # quiet_stdout silences it (read when libgfortran loads, with numbalsoda)
    os.environ.setdefault("GFORTRAN_UNBUFFERED_PRECONNECTED", "y")
    import numbalsoda as nb

    address = eq18_cfunc().address
    a, N1, g, W = eq18_coefficients(P, OMEGA)
    data = np.array([a, N1, g, W])
    T = 2.0 * math.pi / W
    bound = 2.0 * math.sqrt((P.N + 1.0) / (-g))  # escape_factor 2, as the kernel's
    s = SETTINGS
    grid = np.linspace(0.0, T, 9)
    nb.dop853(address, np.array([1.0, 0.0, -W * W]), grid, data=data, rtol=1e-6, atol=1e-9)

    def periods(start):
        """The start, then its section after each period; NaN once it escapes."""
        yield start
        y = np.array([start[0] + 1.0, start[1], start[2] - W * W])  # x = z + cos(W t)
        for m in range(1, s["max_periods"] + 1):
            t0 = (m - 1) * T
            usol, ok = nb.dop853(address, y, t0 + grid, data=data, rtol=s["rtol"],
                                 atol=s["atol"], mxstep=10**7)
            z = usol[:, 0] - np.cos(W * (t0 + grid))
            if not ok or not np.all(np.isfinite(usol)) or np.any(np.abs(z) > bound):
                yield np.full(3, np.nan)
                return
            y = usol[-1].copy()
            c = math.cos(W * (t0 + T))
            yield np.array([y[0] - c, y[1] + W * math.sin(W * (t0 + T)), y[2] + W * W * c])

    def classify(start):
        return sections_classify(periods(start))

    return classify


# ------------------------------------------------------------------ the diffrax peer


def diffrax_ensemble(n_periods: int):
    """``(compile_s, run(starts) -> sections)``: diffrax's Dopri8 (the pair the kernel's
    dop853 is, in JAX) on eq. 18 (``_common.eq18_jerk_cs``), ``jax.vmap`` over the starts,
    one jit-compiled call.  A lane stops at escape (a terminating event at |z| beyond the
    engine's bound, tested at every step's end); it cannot stop at a recurrence (a vmapped
    loop runs until its last lane is done), so every settled lane runs ``n_periods``, and
    the recurrence rule is applied to its saved sections afterwards (``sections_classify``)."""
    import jax

    jax.config.update("jax_enable_x64", True)
    import diffrax
    import jax.numpy as jnp

    from _common import eq18_jerk_cs

    a, N1, g, W = eq18_coefficients(P, OMEGA)
    T = 2.0 * math.pi / W
    bound = 2.0 * math.sqrt((P.N + 1.0) / (-g))  # escape_factor 2, as the kernel's
    ts = T * np.arange(1, n_periods + 1)

    def vf(t, y, args):
        return jnp.stack([y[1], y[2], eq18_jerk_cs(y[0], y[1], y[2], jnp.cos(W * t),
                                                   jnp.sin(W * t), a, N1, g, W)])

    def escaped(t, y, args, **kwargs):
        return jnp.abs(y[0] - jnp.cos(W * t)) > bound

    def solve(y0):
        sol = diffrax.diffeqsolve(
            diffrax.ODETerm(vf), diffrax.Dopri8(), t0=0.0, t1=float(ts[-1]), dt0=None, y0=y0,
            saveat=diffrax.SaveAt(ts=jnp.array(ts)),
            stepsize_controller=diffrax.PIDController(rtol=SETTINGS["rtol"],
                                                      atol=SETTINGS["atol"]),
            event=diffrax.Event(escaped), max_steps=10**6, throw=False)
        return sol.ys, sol.result == diffrax.RESULTS.event_occurred

    batched = jax.jit(jax.vmap(solve))

    def absolute(starts):  # x = z + cos(W t), as the numbalsoda peer
        return jnp.array(np.column_stack([starts[:, 0] + 1.0, starts[:, 1], starts[:, 2] - W * W]))

    def run(starts):
        ys, hit = batched(absolute(starts))
        ys, hit = np.asarray(ys), np.asarray(hit)
        c, sn = np.cos(W * ts), np.sin(W * ts)
        sec = np.stack([ys[..., 0] - c, ys[..., 1] + W * sn, ys[..., 2] + W * W * c], axis=-1)
        sec[hit] = np.nan  # an escaped lane: its sections past the event are not the orbit's
        return np.concatenate([starts[:, None, :], sec], axis=1)

    def lower(starts):
        return batched.lower(absolute(starts)).compile()

    return lower, run


@contextlib.contextmanager
def quiet_stdout():
    """File descriptor 1 to /dev/null meanwhile (Fortran writes there, not to sys.stdout)."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def engine_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO_DIR,
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="64 x 64 grid, 40 peer starts")
    ap.add_argument("--outdir", default=str(RESULTS_DIR))
    args = ap.parse_args(argv)
    n = 64 if args.quick else GRID
    sub = 40 if args.quick else SUBSAMPLE
    machine = describe_machine()
    t_all = time.perf_counter()

    starts = plane(n)
    runs = {}
    for threads in (1, 2):
        tm = median_time(lambda th=threads: ensemble.run_starts(OMEGA, P, starts, threads=th,
                                                                **SETTINGS),
                         1 if threads == 1 and not args.quick else REPEATS)
        runs[threads] = tm
        print(f"engine, {threads} thread(s): {tm.wall:.2f} s wall, {tm.cpu:.2f} s CPU, "
              f"{1e6 * tm.wall / len(starts):.1f} us per start", flush=True)
    r = runs[2].result
    counts = r.counts()
    ok = r.ok
    attractors = []
    for sec in r.section[ok]:
        if not any(np.max(np.abs(scaled(sec) - scaled(a_))) < SAME_ATTRACTOR for a_ in attractors):
            attractors.append(sec)
    attractors = np.array(attractors).reshape(-1, 3)
    print(f"classes: {counts}; attractors {len(attractors)}", flush=True)

    # the peer and the reference on a subsample
    rng = np.random.default_rng(23)
    pick = np.sort(rng.choice(len(starts), size=sub, replace=False))
    ref = ensemble.run_starts(OMEGA, P, starts[pick], **REFERENCE)
    ref_labels = labels(ref.status, ref.section, attractors)
    eng_sub = ensemble.run_starts(OMEGA, P, starts[pick], threads=1, **SETTINGS)
    eng_labels = labels(eng_sub.status, eng_sub.section, attractors)
    eng_sub_cpu = median_time(lambda: ensemble.run_starts(OMEGA, P, starts[pick], threads=1,
                                                          **SETTINGS), REPEATS).cpu
    peer = {"name": "numbalsoda dop853"}
    try:
        c0 = time.perf_counter()
        classify = numbalsoda_classifier()
        peer["compile_s"] = time.perf_counter() - c0
        c1, w1 = time.process_time(), time.perf_counter()
        with quiet_stdout():  # dop853.f reports each escape's failed step on stdout
            out = [classify(starts[i]) for i in pick]
        peer["cpu_s"] = time.process_time() - c1
        peer["wall_s"] = time.perf_counter() - w1
        st = np.array([o[0] for o in out])
        secs = np.array([o[1] if o[1] is not None else np.full(3, np.nan) for o in out])
        peer_labels = labels(st, secs, attractors)
        peer["agreement"] = float(np.mean(peer_labels == ref_labels))
        peer["per_start_us"] = 1e6 * peer["cpu_s"] / sub
    except ImportError as e:
        peer["missing"] = str(e)
    dx = {"name": "diffrax Dopri8, jax.vmap"}
    try:
        horizon = int(np.max(eng_sub.periods[eng_sub.ok])) + 1 if np.any(eng_sub.ok) else 50
        dx["periods"] = horizon
        lower, run = diffrax_ensemble(horizon)
        c0 = time.perf_counter()
        lower(starts[pick])
        dx["compile_s"] = time.perf_counter() - c0
        run(starts[pick])  # the first call of the compiled function, not timed
        c1, w1 = time.process_time(), time.perf_counter()
        sections = run(starts[pick])
        dx["cpu_s"] = time.process_time() - c1
        dx["wall_s"] = time.perf_counter() - w1
        out = [sections_classify(sec) for sec in sections]
        st = np.array([o[0] for o in out])
        secs = np.array([o[1] if o[1] is not None else np.full(3, np.nan) for o in out])
        dx["agreement"] = float(np.mean(labels(st, secs, attractors) == ref_labels))
        dx["per_start_us"] = 1e6 * dx["cpu_s"] / sub
    except ImportError as e:
        dx["missing"] = str(e)
    eng_agree = float(np.mean(eng_labels == ref_labels))
    eng_per_start = 1e6 * eng_sub_cpu / sub
    ratio = peer.get("per_start_us", math.nan) / eng_per_start
    print(f"subsample {sub}: engine {eng_per_start:.0f} us/start (agreement {eng_agree:.4f}), "
          f"peer {peer.get('per_start_us', math.nan):.0f} us/start (agreement "
          f"{peer.get('agreement', math.nan):.4f}): ratio {ratio:.1f}; diffrax "
          f"{dx.get('per_start_us', math.nan):.0f} us/start (agreement "
          f"{dx.get('agreement', math.nan):.4f})", flush=True)

    result = {
        "machine": machine,
        "commit": engine_commit(),
        "params": dict(N=P.N, xi0=P.xi0, gamma=P.gamma, X0=P.X0),
        "Omega": OMEGA,
        "plane": {"x": PLANE, "v": PLANE, "n": n},
        "settings": SETTINGS,
        "engine": {
            str(th): {"wall_s": tm.wall, "cpu_s": tm.cpu, "walls": tm.walls,
                      "per_start_us": 1e6 * tm.wall / len(starts)}
            for th, tm in runs.items()
        },
        "classes": counts,
        "attractors": attractors.tolist(),
        "steps": {"mean": float(r.steps.mean()), "ok_mean_periods": float(r.periods[ok].mean())
                  if np.any(ok) else None},
        "subsample": {"starts": sub, "reference": REFERENCE, "engine_per_start_us": eng_per_start,
                      "engine_agreement": eng_agree, "peer": peer, "ratio": ratio,
                      "diffrax": dx,
                      "ratio_diffrax": dx.get("per_start_us", math.nan) / eng_per_start},
        "whole_run_s": time.perf_counter() - t_all,
    }
    e1, e2 = runs[1], runs[2]
    md = [
        "# Basin of attraction: the ensemble kernel and a peer",
        "",
        machine_sentence("bench_basin.py", machine)
        + f"engine commit {result['commit']}; Fig. 18 (a) (N = 3, xi0 = 0.1, gamma = -0.1, "
        f"X0 = 1) at Omega = {OMEGA}, a {n} x {n} grid of `rest_plane_starts` with x and v in "
        f"[{PLANE[0]:g}, {PLANE[1]:g}] X0, `run_starts` at rtol = atol = {SETTINGS['rtol']:g}, "
        f"recurrence_tol {SETTINGS['recurrence_tol']:g}, confirm {SETTINGS['confirm']}, "
        f"max_periods {SETTINGS['max_periods']}, dop853; whole run "
        f"{result['whole_run_s']:.0f} s.",
        "",
        "| run | wall | CPU | per start (wall) | per start (CPU) |",
        "|---|---|---|---|---|",
        f"| engine, 1 thread | {e1.wall:.2f} s | {e1.cpu:.2f} s | "
        f"{1e6 * e1.wall / len(starts):.0f} us | {1e6 * e1.cpu / len(starts):.0f} us |",
        f"| engine, 2 threads | {e2.wall:.2f} s | {e2.cpu:.2f} s | "
        f"{1e6 * e2.wall / len(starts):.0f} us | {1e6 * e2.cpu / len(starts):.0f} us |",
        "",
        "The wall time with 2 threads is bounded by the cores the machine leaves free (its load "
        f"was {machine['load']:.2f} at the start); on two free cores it is about the CPU time "
        f"over 2, {e2.cpu / 2:.1f} s (the starts are independent and shared out one at a time).",
        "",
        f"Classes: {', '.join(f'{k} {v}' for k, v in counts.items())}; "
        f"{len(attractors)} attractor(s), section points "
        + ", ".join("(" + ", ".join(f"{c:.5f}" for c in a_) + ")" for a_ in attractors)
        + f"; mean steps per start {r.steps.mean():.0f}"
        + (f", settled starts after {r.periods[ok].mean():.1f} periods on average."
           if np.any(ok) else "."),
        "",
        f"## Per start against numbalsoda and diffrax, at equal classification accuracy ({sub} random "
        "starts, one thread)",
        "",
        "Agreement: the fraction of starts classified as the reference does (the kernel at "
        f"rtol {REFERENCE['rtol']:g}, recurrence_tol {REFERENCE['recurrence_tol']:g}): "
        "escaped, or settled on the same attractor.",
        "",
        "| contender | CPU per start | agreement |",
        "|---|---|---|",
        f"| engine (`run_starts`, dop853) | {eng_per_start:.0f} us | {eng_agree:.4f} |",
    ]
    if "per_start_us" in peer:
        md.append(f"| numbalsoda dop853 (numba cfunc, same early stop in Python; compile "
                  f"{peer['compile_s']:.1f} s apart) | {peer['per_start_us']:.0f} us | "
                  f"{peer['agreement']:.4f} |")
    else:
        md.append(f"| numbalsoda | not installed ({peer['missing']}) | |")
    if "per_start_us" in dx:
        md.append(f"| diffrax Dopri8, `jax.vmap` over the starts (one jit-compiled call, "
                  f"compile {dx['compile_s']:.1f} s apart; escape a terminating event, every "
                  f"settled lane run {dx['periods']} periods: a vmapped loop cannot stop a lane "
                  f"at its recurrence) | {dx['per_start_us']:.0f} us | {dx['agreement']:.4f} |")
    md.append("")
    if "per_start_us" in peer:
        md.append(f"Ratio numbalsoda / engine per start: {ratio:.1f}x.")
    if "per_start_us" in dx:
        md.append("Ratio diffrax / engine per start (CPU, all of JAX's threads counted): "
                  f"{result['subsample']['ratio_diffrax']:.1f}x.")
    else:
        md.append(f"diffrax (`jax.vmap`) is not run: {dx['missing']}.")
    md.append("")
    write_results(args.outdir, "basin", result, "\n".join(md))
    print(f"wrote {args.outdir}/basin.json, basin.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
