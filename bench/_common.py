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


def eq18_rhs(p, Omega: float):
    """Eq. 18 in absolute coordinates, ``f(t, y) -> dy/dt``, written as a user would.

    State ``y = (x, x', x'')/X0``; the same right-hand side as the engine's
    default (``rhs`` in csrc/model.c), for the Python peers.
    """
    a, N1, g, W = p.N / (2.0 * p.xi0), p.N + 1.0, p.gamma * p.X0 ** 2, Omega

    def rhs(t, y):
        c, s = math.cos(W * t), math.sin(W * t)
        z, dz = y[0] - c, y[1] + W * s
        return [y[1], y[2],
                -a * y[2] - N1 * y[1] - a * y[0] - g * z * z * (3.0 * dz + a * z)
                + a * c - N1 * W * s]

    return rhs


def eq18_jacobian(p, Omega: float):
    """Its Jacobian ``J(t, y)`` (rows (0 1 0), (0 0 1) and eq. 18's gradient)."""
    a, N1, g, W = p.N / (2.0 * p.xi0), p.N + 1.0, p.gamma * p.X0 ** 2, Omega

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
