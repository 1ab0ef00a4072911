"""zener: C-accelerated ODE sweeps and harmonic-balance analysis of the nonlinear Zener isolator."""

from . import basins, compare, design, escape, hb, hbm, linear, optimum, periodic, stability
from .engine import STATUS_MESSAGES, SweepResult, TimeSeries, simulate, sweep
from .grid import grid
from .params import Params


def explore(**inputs):
    """The explorer (the designer's workbench) in a Jupyter cell: returns a Panel page of
    live curves (linear, single- and multi-harmonic balance, folds), the design answers
    (jump-free band, optimum damping) and a verification sweep, opened at ``inputs``
    (N, xi0, gamma, X0, Omega_min, Omega_max, H; default the paper's Fig. 18 (a), eqs.
    6, 23-24 and 18).  Needs Panel (``pip install 'zener[explore]'``); ``zener explore``
    serves the same page.  Raises ValueError naming a bad input."""
    from ._app.explorer import explore as page

    return page(**inputs)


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
    "explore",
]
