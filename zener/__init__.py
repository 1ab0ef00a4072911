"""zener: C-accelerated ODE sweeps and harmonic-balance analysis of the nonlinear Zener isolator."""
from . import compare, hb, hbm, linear, optimum, periodic, stability
from .engine import SweepResult, TimeSeries, simulate, sweep
from .grid import grid
from .params import Params

__all__ = ["Params", "sweep", "simulate", "grid", "SweepResult", "TimeSeries",
           "linear", "hbm", "stability", "optimum", "periodic", "hb", "compare"]
