"""The peers of bench_steppers.py: eq. 18 (bench/_common.py) through each peer's own solver.

A peer is a :class:`Peer`: its name, where it runs (some take minutes per point
elsewhere), whether its ladder is the full one or every second rung (a Python
right-hand side), and ``run(p, W, rtol, atol) -> (X, counts)`` with ``counts`` a dict
of what the peer reports (``steps``, ``nfev``).  :func:`available` builds those whose
import works and says which do not; compiling (numba, XLA, jitcode's C) happens there
or per point in ``prepare``, outside the timings, and is reported as ``compile_s``.

Every peer samples (x, x', x'') at :func:`window_times` (256 per forcing period over
the window) and the peak is read off the samples by :func:`sampled_peak`, as the
engine reads its own.
"""
from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from _common import eq18_cfunc, eq18_coefficients, eq18_jacobian, eq18_jerk, eq18_jerk_cs

T_END, WINDOW = 600.0, 0.1
SAMPLES_PER_PERIOD = 256
U0 = (1.0, 0.0, 0.0)


def window_times(W):
    """0, then 256 samples per forcing period over the last 10 % of T_END."""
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


@dataclass
class Peer:
    name: str
    run: Callable            #: run(p, W, rtol, atol) -> (X, counts)
    where: Callable          #: where(alpha, W) -> bool: the points it runs at
    python_rhs: bool = False  #: a Python right-hand side: every second rung of the ladder
    prepare: Optional[Callable] = None  #: prepare(p, W) -> compile seconds, before timing
    compile_s: dict = field(default_factory=dict)  #: per point label, or "once"


def _everywhere(alpha, W):
    return True


def _python_stiff(alpha, W):
    # a Python right-hand side at Omega = 100 or an implicit method at alpha 1.5e5 takes
    # minutes a point
    return W <= 10 and alpha <= 1500


def _python_explicit(alpha, W):
    return W <= 10 and alpha <= 150


# ------------------------------------------------------------------ numbalsoda

def numbalsoda_peers() -> list:
    import numbalsoda as nb
    c0 = time.perf_counter()
    address = eq18_cfunc().address
    counter = eq18_cfunc(count=True).address
    for solver in (nb.dop853, nb.lsoda):  # the first call compiles its wrapper
        solver(address, np.array(U0), np.linspace(0.0, 1.0, 3),
               data=np.array([15.0, 4.0, -0.1, 2.0, 0.0]), rtol=1e-6, atol=1e-9, mxstep=10**9)
    compile_s = time.perf_counter() - c0

    def make(solver):
        def run(p, W, rtol, atol):
            data = np.array(eq18_coefficients(p, W) + (0.0,))
            te = window_times(W)
            usol, ok = solver(address, np.array(U0), te, data=data, rtol=rtol, atol=atol,
                              mxstep=10**9)
            return (sampled_peak(te[1:], usol[1:]) if ok else np.nan), {}

        def count(p, W, rtol, atol):  # an untimed run with the counting cfunc
            data = np.array(eq18_coefficients(p, W) + (0.0,))
            solver(counter, np.array(U0), window_times(W), data=data, rtol=rtol, atol=atol,
                   mxstep=10**9)
            return {"nfev": int(data[4])}
        run.count = count
        return run

    return [Peer("numbalsoda dop853", make(nb.dop853), _everywhere,
                 compile_s={"once": compile_s}),
            Peer("numbalsoda lsoda", make(nb.lsoda), _everywhere, compile_s={"once": compile_s})]


# ------------------------------------------------------------------ SUNDIALS CVODE

def cvode_peers() -> list:
    from sksundae import cvode

    def make(method):
        def run(p, W, rtol, atol):
            a, N1, g, WW = eq18_coefficients(p, W)
            jf = eq18_jacobian(p, W)

            def rhs(t, y, yp):
                yp[0] = y[1]
                yp[1] = y[2]
                yp[2] = eq18_jerk(t, y[0], y[1], y[2], a, N1, g, WW)

            def jac(t, y, yp, JJ):
                JJ[:, :] = jf(t, y)

            te = window_times(W)
            s = cvode.CVODE(rhs, method=method, rtol=rtol, atol=atol, jacfn=jac,
                            max_num_steps=10**9).solve(te, np.array(U0))
            X = sampled_peak(te[1:], s.y[1:]) if s.success else np.nan
            return X, {"nfev": int(s.nfev)}
        return run

    return [Peer(f"CVODE {m}", make(m), _python_stiff if m == "BDF" else _python_explicit,
                 python_rhs=True) for m in ("BDF", "Adams")]


# ------------------------------------------------------------------ diffrax

def diffrax_peers() -> list:
    import jax
    jax.config.update("jax_enable_x64", True)
    import diffrax
    import jax.numpy as jnp

    def vf(t, y, args):
        a, N1, g, W = args
        return jnp.stack([y[1], y[2], eq18_jerk_cs(y[0], y[1], y[2], jnp.cos(W * t),
                                                   jnp.sin(W * t), a, N1, g, W)])

    term = diffrax.ODETerm(vf)

    def solver_fn(solver, max_steps):
        def solve(args, ts, rtol, atol):
            sol = diffrax.diffeqsolve(
                term, solver, t0=0.0, t1=T_END, dt0=None, y0=jnp.array(U0), args=args,
                saveat=diffrax.SaveAt(ts=ts),
                stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol),
                max_steps=max_steps, throw=False)
            return sol.ys, sol.stats["num_accepted_steps"], sol.stats["num_steps"]
        return solve

    out = []
    for name, solver, where in (("Tsit5", diffrax.Tsit5(), _explicit_compiled),
                                ("Dopri8", diffrax.Dopri8(), _explicit_compiled),
                                ("Kvaerno5", diffrax.Kvaerno5(), _everywhere)):
        jitted = jax.jit(solver_fn(solver, 10**7))
        compiled = {}

        def prepare(p, W, jitted=jitted, compiled=compiled):
            te = window_times(W)
            args = jnp.array(eq18_coefficients(p, W))
            c0 = time.perf_counter()
            compiled[W] = jitted.lower(args, jnp.array(te), 1e-6, 1e-9).compile()
            return time.perf_counter() - c0

        def run(p, W, rtol, atol, compiled=compiled):
            te = window_times(W)
            ys, acc, att = compiled[W](jnp.array(eq18_coefficients(p, W)), jnp.array(te),
                                       rtol, atol)
            ys = np.asarray(ys)
            ok = np.all(np.isfinite(ys))
            return (sampled_peak(te[1:], ys[1:]) if ok else np.nan), {
                "steps": int(acc), "attempts": int(att)}
        out.append(Peer(f"diffrax {name}", run, where, prepare=prepare))
    out[0].ensemble = solver_fn  # for the ensemble: the same solve, vmapped
    return out


def _explicit_compiled(alpha, W):
    # stability-bound at alpha 1.5e5: 10^7 steps a run
    return alpha <= 1500


def diffrax_ensemble(Omega, p, rtol, atol, solver_name, periods=16, samples=1024):
    """Fig. 18 (a)'s grid as one ``jax.vmap`` of a diffrax solve, one thread.

    Each lane samples (x, x', x'') at ``samples`` times over the last
    ``min(window, periods forcing periods)``: one array shape for every frequency (the
    window's 256 per period would need 244,000 samples at Omega = 100 for every lane).
    Returns (X per point, compile s, CPU s of the run including the peak reading,
    steps of the slowest lane).
    """
    import jax
    jax.config.update("jax_enable_x64", True)
    import diffrax
    import jax.numpy as jnp

    solver = {"Tsit5": diffrax.Tsit5(), "Dopri8": diffrax.Dopri8(),
              "Kvaerno5": diffrax.Kvaerno5()}[solver_name]

    def vf(t, y, args):
        a, N1, g, W = args
        return jnp.stack([y[1], y[2], eq18_jerk_cs(y[0], y[1], y[2], jnp.cos(W * t),
                                                   jnp.sin(W * t), a, N1, g, W)])

    def solve(args, ts):
        sol = diffrax.diffeqsolve(
            diffrax.ODETerm(vf), solver, t0=0.0, t1=T_END, dt0=None, y0=jnp.array(U0),
            args=args, saveat=diffrax.SaveAt(ts=ts),
            stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol),
            max_steps=10**7, throw=False)
        return sol.ys, sol.stats["num_accepted_steps"]

    Omega = np.asarray(Omega, dtype=float)
    span = np.minimum(T_END * WINDOW, periods * 2 * np.pi / Omega)
    ts = T_END - span[:, None] * np.linspace(1.0, 0.0, samples)[None, :]
    args = np.array([eq18_coefficients(p, W) for W in Omega])
    batched = jax.jit(jax.vmap(solve))
    c0 = time.perf_counter()
    compiled = batched.lower(jnp.array(args), jnp.array(ts)).compile()
    compile_s = time.perf_counter() - c0
    c0 = time.process_time()
    ys, steps = compiled(jnp.array(args), jnp.array(ts))
    ys = np.asarray(ys)
    X = np.array([sampled_peak(ts[i], ys[i]) if np.all(np.isfinite(ys[i])) else np.nan
                  for i in range(len(Omega))])
    return X, compile_s, time.process_time() - c0, int(np.max(np.asarray(steps)))


# ------------------------------------------------------------------ jitcode

def jitcode_peers() -> list:
    import symengine as se
    from jitcode import jitcode, t, y
    c0 = time.perf_counter()
    a, N1, g, W = se.symbols("a N1 g W")
    f = [y(1), y(2), eq18_jerk_cs(y(0), y(1), y(2), se.cos(W * t), se.sin(W * t), a, N1, g, W)]
    ode = jitcode(f, control_pars=[a, N1, g, W], verbose=False)
    # symengine's simplify needs SymPy, which nothing else here does
    ode.generate_f_C(simplify=False)
    ode.generate_jac_sym(simplify=False)
    ode.generate_jac_C()
    # setuptools builds the module in the working directory, and finds the repository's
    # packages there: build in a temporary one
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            ode.compile_C()
        finally:
            os.chdir(here)
    compile_s = time.perf_counter() - c0

    def run(p, W, rtol, atol):
        # scipy.integrate.ode's Fortran DOP853 on jitcode's compiled C right-hand side;
        # Python only between output samples.  (Its "lsoda" and "LSODA" give X off by 10 %
        # or NaN here: left out.)
        ode.set_integrator("dop853", rtol=rtol, atol=atol, nsteps=10**9)
        ode.set_parameters(*eq18_coefficients(p, W))
        ode.set_initial_value(list(U0), 0.0)
        te = window_times(W)
        Y = np.array([ode.integrate(tt) for tt in te[1:]])
        return (sampled_peak(te[1:], Y) if np.all(np.isfinite(Y)) else np.nan), {}

    return [Peer("jitcode dop853", run, _python_explicit, compile_s={"once": compile_s})]


# ------------------------------------------------------------------ SciPy

def scipy_peers() -> list:
    from scipy.integrate import solve_ivp

    def make(method, jac):
        def run(p, W, rtol, atol):
            from _common import eq18_rhs
            te = window_times(W)
            kw = dict(jac=eq18_jacobian(p, W)) if jac else {}
            s = solve_ivp(eq18_rhs(p, W), (0, T_END), list(U0), method=method, t_eval=te,
                          rtol=rtol, atol=atol, **kw)
            X = sampled_peak(te[1:], s.y[:, 1:].T) if s.success else np.nan
            return X, {"nfev": int(s.nfev)}
        return run

    return [Peer("scipy LSODA", make("LSODA", True), _python_stiff, python_rhs=True),
            Peer("scipy Radau", make("Radau", True), _python_stiff, python_rhs=True),
            Peer("scipy DOP853", make("DOP853", False), _python_explicit, python_rhs=True)]


FAMILIES = {"numbalsoda": numbalsoda_peers, "CVODE": cvode_peers, "diffrax": diffrax_peers,
            "jitcode": jitcode_peers, "scipy": scipy_peers}


def available(families=tuple(FAMILIES)) -> tuple:
    """(peers, notes): every peer of ``families`` whose import and setup work, and a note
    per family that does not (the benchmark goes on without it)."""
    peers, notes = [], {}
    for fam in families:
        try:
            peers += FAMILIES[fam]()
        except (Exception, SystemExit) as e:  # ImportError; setuptools' exit for jitcode
            notes[fam] = f"{type(e).__name__}: {e}".splitlines()[0][:200]
            print(f"peer {fam} left out: {notes[fam]}", flush=True)
    return peers, notes


__all__ = ["Peer", "available", "diffrax_ensemble", "sampled_peak", "window_times",
           "T_END", "WINDOW"]
