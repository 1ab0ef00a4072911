"""Stand-in for the ensemble kernel (issue 23 part 5): many starts of one (Omega, p).

Pure SciPy (``solve_ivp``, DOP853), slow; the surface is the one the C kernel's binding
will have, so the escape thresholds can be written against it.  To be replaced by the
ensemble kernel's binding when that branch is merged.

Starts are integrated a forcing period at a time, all together; a start stops at escape
(``|z|/X0`` past the engine's escape bound) or once its stroboscopic map recurs with period
``k <= max_period`` for ``confirm`` periods running.

References
----------
Eqs. 11-12 (the rest start) and 18 (the ODE) of the source paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._base import checks, params
from .._base.params import Params
from . import binding

__all__ = ["rest_plane_starts", "run_starts", "StartResults", "START_STATUSES", "MAX_STEPS"]

START_STATUSES = ("ok", "escaped", "unsettled", "max_steps", "failed", "cancelled")
MAX_STEPS = 10_000_000  # accepted steps per start, over all its periods
ESCAPE_FACTOR = binding.SWEEP_DEFAULTS.escape_factor


@dataclass(frozen=True)
class StartResults(binding.StatusMask):
    """Per start: status, period, last section, orbit sections, escape and settling times.

    Lengths in units of X0 for ``section`` and ``orbit`` (``(z, z', z'')`` at section times
    ``tau0 + k T``), times in ``tau``.
    """

    Omega: float
    params: Params
    phase: float
    starts: np.ndarray
    status: np.ndarray
    period: np.ndarray
    section: np.ndarray
    orbit: np.ndarray
    t_escape: np.ndarray
    t_settled: np.ndarray
    steps: np.ndarray
    settings: dict = field(repr=False)


def rest_plane_starts(Omega: float, p: Params, x, v, phase: float = 0.0) -> np.ndarray:
    """(n, 3) states (z, z', z'') in length units for starts with the mass displaced by ``x``
    and moving at ``v`` relative to the base (units of X0, X0 per unit tau), the damper's
    spring unstretched (z1 = 0, eqs. 11-12), at forcing phase ``phase`` (tau0 = phase/Omega).

    ``x = v = 0`` at phase 0 is the engine's rest start, ``z'' = X0 Omega^2``.
    """
    W = binding.frequency("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    x, v = np.broadcast_arrays(
        *(np.atleast_1d(checks.real_array(n, a)) for n, a in (("x", x), ("v", v)))
    )
    z = p.X0 * x.ravel().astype(np.float64)
    # eq. 11 with z1 = 0 (so eq. 12's damper force is 0): z'' = -z - gamma z^3 - x0''
    zpp = -z - p.gamma * z**3 + p.X0 * W * W * math.cos(phase)
    return np.column_stack([z, p.X0 * v.ravel().astype(np.float64), zpp])


def _rhs(W: float, N: float, alpha: float, g: float, bound: float):
    """Eq. 18 in units of X0, all starts stacked; rows past ``bound`` frozen (escaped)."""

    def f(t, y):
        u = y.reshape(-1, 3)
        z, dz, ddz = u[:, 0], u[:, 1], u[:, 2]
        forcing = alpha * W * W * math.cos(W * t) - W**3 * math.sin(W * t)
        jerk = -alpha * ddz - (N + 1 + 3 * g * z * z) * dz - alpha * (z + g * z**3) + forcing
        out = np.column_stack([dz, ddz, jerk])
        out[~(np.abs(z) <= bound)] = 0.0
        return out.ravel()

    return f


def _change(a: np.ndarray, b: np.ndarray, W: float) -> np.ndarray:
    """The C core's section change: derivatives scaled by Omega, relative to ``b``'s size."""
    s = np.array([1.0, 1.0 / W, 1.0 / (W * W)])
    diff = np.max(np.abs(a - b) * s, axis=-1)
    size = np.max(np.abs(b) * s, axis=-1)
    return np.where(size > 0, diff / np.where(size > 0, size, 1.0), diff)


def run_starts(
    Omega: float,
    p: Params,
    starts,
    phase: float = 0.0,
    *,
    max_periods: int = 400,
    max_period: int = 8,
    recurrence_tol: float = 1e-6,
    confirm: int = 3,
    method: str = "dop853",
    rtol: float = 1e-9,
    atol: float = 1e-9,
    max_steps: int = MAX_STEPS,
    threads=None,
    progress: bool = False,
    cancel=None,
) -> StartResults:
    """Each start (rows of (n, 3), length units, at tau0 = phase/Omega) integrated and
    stopped early: at escape, or once the stroboscopic map recurs (period k <= max_period)
    for ``confirm`` periods; else ``"unsettled"``.  (Stand-in: ``method``, ``threads`` and
    ``progress`` are accepted and ignored; ``t_escape`` is the end of the period in which
    the start escaped.)
    """
    # SciPy is not a dependency of the package (only of the test extra)
    from scipy.integrate import solve_ivp  # type: ignore[import-untyped]

    W = binding.frequency("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    y = np.array(checks.real_array("starts", starts), dtype=np.float64, ndmin=2)
    if y.ndim != 2 or y.shape[1] != 3 or y.shape[0] == 0 or not np.all(np.isfinite(y)):
        raise ValueError(
            f"starts must be a non-empty (n, 3) array of finite numbers, got shape {y.shape}"
        )
    max_periods = checks.integer("max_periods", max_periods, 1)
    max_period = checks.integer("max_period", max_period, 1)
    confirm = checks.integer("confirm", confirm, 1)
    recurrence_tol = checks.positive("recurrence_tol", recurrence_tol)
    n = len(y)
    alpha = p.N / (2.0 * p.xi0)
    g = p.gamma * p.X0**2
    bound = ESCAPE_FACTOR * math.sqrt((p.N + 1) / -g) if g < 0 else math.inf
    T = 2 * math.pi / W
    t0 = phase / W
    f = _rhs(W, p.N, alpha, g, bound)

    u = y / p.X0
    status = np.full(n, "unsettled", dtype=object)
    period = np.zeros(n, dtype=np.int64)
    t_escape = np.full(n, np.nan)
    t_settled = np.full(n, np.nan)
    steps = np.zeros(n, dtype=np.int64)
    history = np.full((max_period + 1, n, 3), np.nan)  # sections, newest first
    history[0] = u
    calm = np.zeros((n, max_period), dtype=np.int64)
    active = np.ones(n, dtype=bool)
    for k in range(max_periods):
        if cancel is not None and cancel.is_set():
            status[active] = "cancelled"
            break
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        a, b = t0 + k * T, t0 + (k + 1) * T
        sol = solve_ivp(f, (a, b), u[idx].ravel(), method="DOP853", rtol=rtol, atol=atol)
        steps[idx] += max(1, (sol.nfev - 1) // 12)
        if not sol.success:
            status[idx] = "failed"
            active[idx] = False
            break
        u[idx] = sol.y[:, -1].reshape(-1, 3)
        history = np.roll(history, 1, axis=0)
        history[0] = u
        gone = idx[
            ~np.all(np.abs(u[idx, :1]) <= bound, axis=1) | ~np.all(np.isfinite(u[idx]), axis=1)
        ]
        status[gone], t_escape[gone], active[gone] = "escaped", b, False
        over = steps > max_steps
        status[over & active], active[over] = "max_steps", False
        idx = np.flatnonzero(active)
        for j in range(1, max_period + 1):
            if k + 1 < j:
                break
            near = _change(u[idx], history[j, idx], W) < recurrence_tol
            calm[idx, j - 1] = np.where(near, calm[idx, j - 1] + 1, 0)
        done = idx[np.any(calm[idx] >= confirm, axis=1)]
        for i in done:
            status[i], period[i], t_settled[i] = "ok", 1 + int(np.argmax(calm[i] >= confirm)), b
        active[done] = False
    orbit = np.transpose(history[1 : max_period + 1][::-1], (1, 0, 2)) * p.X0
    settings = dict(
        max_periods=max_periods,
        max_period=max_period,
        recurrence_tol=recurrence_tol,
        confirm=confirm,
        method=method,
        rtol=rtol,
        atol=atol,
        max_steps=max_steps,
    )
    return StartResults(
        Omega=W,
        params=p,
        phase=phase,
        starts=y,
        status=np.asarray(status, dtype=str),
        period=period,
        section=u * p.X0,
        orbit=orbit,
        t_escape=t_escape,
        t_settled=t_settled,
        steps=steps,
        settings=settings,
    )
