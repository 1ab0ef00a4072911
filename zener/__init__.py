"""zener: C-accelerated ODE sweeps and harmonic-balance analysis of the nonlinear Zener isolator."""

from . import basins, compare, design, escape, hb, hbm, linear, optimum, periodic, stability
from .engine import STATUS_MESSAGES, SweepResult, TimeSeries, simulate, sweep
from .grid import grid
from .params import Params

try:
    from importlib.metadata import version as _version

    __version__ = _version("zener")
except Exception:  # not installed (a bare source tree on sys.path)
    __version__ = "unknown"

__all__ = [
    "__version__",
    "Params",
    "sweep",
    "simulate",
    "grid",
    "SweepResult",
    "TimeSeries",
    "STATUS_MESSAGES",
    "linear",
    "hbm",
    "stability",
    "optimum",
    "periodic",
    "hb",
    "compare",
    "design",
    "basins",
    "escape",
]
