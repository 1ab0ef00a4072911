"""zener: C-accelerated ODE sweeps and harmonic-balance analysis of the nonlinear Zener isolator."""
from .params import Params
from .engine import SweepResult, TimeSeries, simulate, sweep

__all__ = ["Params", "sweep", "simulate", "SweepResult", "TimeSeries"]
