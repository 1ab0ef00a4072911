"""What every benchmark script of bench/ shares: where results go, the machine, timing.

The scripts run from a source checkout (``make bench``, or ``python bench/NAME.py``,
which puts this directory on ``sys.path``).  Nothing heavy is imported here at module
level: bench_hbm.py pins the BLAS threads before NumPy is first imported.
"""
from __future__ import annotations

import json
import math
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Any, NamedTuple

BENCH_DIR = Path(__file__).resolve().parent
REPO_DIR = BENCH_DIR.parent
RESULTS_DIR = BENCH_DIR / "results"


# --------------------------------------------------------------------------- the machine


def cpu_model() -> str:
    """The CPU's model name (from /proc/cpuinfo), else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def load() -> float:
    """One-minute load average of the machine."""
    return os.getloadavg()[0]


def versions() -> dict:
    """Python's and NumPy's versions."""
    import numpy as np
    return {"python": platform.python_version(), "numpy": np.__version__}


def describe_machine() -> dict:
    """The machine a result is measured on: CPU, cores, load now, platform, versions."""
    return {"cpu": cpu_model(), "cores": os.cpu_count(), "load": load(),
            "platform": platform.platform(), **versions()}


def machine_sentence(script: str, m: dict) -> str:
    """How a result file says where it ran: ``python bench/SCRIPT`` on the machine ``m``."""
    return (f"`python bench/{script}` on {m['cpu']} ({m['cores']} cores, load "
            f"{m['load']:.2f} at the start), Python {m['python']}, NumPy {m['numpy']}; ")


# --------------------------------------------------------------------------- timing


class Timing(NamedTuple):
    """Medians over the repeats of one measurement, and the last run's result."""

    wall: float          #: median wall time, s
    cpu: float           #: median CPU time of this process (all its threads), s
    walls: list          #: wall time of every run, s
    result: Any          #: what the last run returned


def median_time(fn, repeats: int) -> Timing:
    """Run ``fn()`` ``repeats`` times; the median wall and CPU times and the last result.

    Each run's result is released before the next run starts, so a large result
    does not change the memory the next one finds.
    """
    wall, cpu, out = [], [], None
    for _ in range(repeats):
        out = None
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return Timing(statistics.median(wall), statistics.median(cpu), wall, out)


# --------------------------------------------------------------------------- eq. 18 for peers
#
# Eq. 18 for every Python peer is written once, in eq18_jerk_cs (eq18_jerk on floats), so
# SciPy and pygslodeiv2 call it as it is, numba compiles the same function (njit) into
# numbalsoda's cfunc, JAX traces it for diffrax and symengine for jitcode.  The forms below only place its value where each solver expects it.


def eq18_coefficients(p, Omega: float) -> tuple:
    """``(alpha, N + 1, gamma X0^2, Omega)``: the four numbers eq. 18 takes in the state
    ``(x, x', x'')/X0`` (numbalsoda's ``data``)."""
    return (p.N / (2.0 * p.xi0), p.N + 1.0, p.gamma * p.X0 ** 2, float(Omega))


def eq18_jerk_cs(x, dx, ddx, c, s, a, N1, g, W):
    """The third derivative of ``x`` by eq. 18 in absolute coordinates, ``x = z + cos(W t)``,
    given ``c = cos(W t)`` and ``s = sin(W t)``.

    Lengths over X0; ``(a, N1, g, W)`` are :func:`eq18_coefficients`.  Only arithmetic,
    so the same function serves floats, numba, JAX arrays (diffrax) and symengine
    symbols (jitcode).
    """
    z, dz = x - c, dx + W * s
    return -a * ddx - N1 * dx - a * x - g * z * z * (3.0 * dz + a * z) + a * c - N1 * W * s


def eq18_jerk(t, x, dx, ddx, a, N1, g, W):
    """:func:`eq18_jerk_cs` at time ``t``: the same right-hand side as the engine's default
    (``rhs`` in csrc/model.c), written as a user would."""
    return eq18_jerk_cs(x, dx, ddx, math.cos(W * t), math.sin(W * t), a, N1, g, W)


def eq18_rhs(p, Omega: float):
    """Eq. 18 as ``f(t, y) -> dy/dt`` (SciPy's ``solve_ivp``), state ``y = (x, x', x'')/X0``."""
    a, N1, g, W = eq18_coefficients(p, Omega)

    def rhs(t, y):
        return [y[1], y[2], eq18_jerk(t, y[0], y[1], y[2], a, N1, g, W)]

    return rhs


def eq18_rhs_inplace(p, Omega: float):
    """Eq. 18 as ``f(t, y, out)`` filling ``out`` (pygslodeiv2's form)."""
    a, N1, g, W = eq18_coefficients(p, Omega)

    def rhs(t, y, out):
        out[0] = y[1]
        out[1] = y[2]
        out[2] = eq18_jerk(t, y[0], y[1], y[2], a, N1, g, W)

    return rhs


def eq18_cfunc(count: bool = False):
    """Eq. 18 as a numba cfunc of numbalsoda's signature ``rhs(t, y, dy, data)``, with
    ``data`` = :func:`eq18_coefficients`: :func:`eq18_jerk_cs` compiled by ``numba.njit``.
    With ``count``, ``data[4]`` is incremented at every call (the evaluations; not for timing).

    Needs numba and numbalsoda; compiling takes seconds, so call it once.  The stores
    come one by one, ``dy[2]`` last, as in a hand-written cfunc: computing the jerk
    before storing ``dy[0]`` and ``dy[1]`` makes numbalsoda's dop853 measurably slower.
    """
    from numba import cfunc, njit
    from numbalsoda import lsoda_sig

    jerk = njit(eq18_jerk_cs)

    def rhs(t, y, dy, d):
        if count:  # a compile-time constant: numba drops the branch
            d[4] += 1.0
        dy[0] = y[1]
        dy[1] = y[2]
        dy[2] = jerk(y[0], y[1], y[2], math.cos(d[3] * t), math.sin(d[3] * t),
                     d[0], d[1], d[2], d[3])

    return cfunc(lsoda_sig)(rhs)


def eq18_jacobian(p, Omega: float):
    """Its Jacobian ``J(t, y)``: rows (0 1 0), (0 0 1) and the gradient of :func:`eq18_jerk`."""
    a, N1, g, W = eq18_coefficients(p, Omega)

    def jac(t, y):
        c, s = math.cos(W * t), math.sin(W * t)
        z, dz = y[0] - c, y[1] + W * s
        return [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0],
                [-a * (1.0 + 3.0 * g * z * z) - 6.0 * g * z * dz, -(N1 + 3.0 * g * z * z), -a]]

    return jac


# --------------------------------------------------------------------------- output


def write_results(outdir, stem: str, result: dict, markdown: str, indent: int = 2) -> None:
    """``stem.json`` (``result``, indented, newline-terminated) and ``stem.md`` in ``outdir``."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    (outdir / f"{stem}.json").write_text(json.dumps(result, indent=indent) + "\n",
                                         encoding="utf-8")
    (outdir / f"{stem}.md").write_text(markdown, encoding="utf-8")
