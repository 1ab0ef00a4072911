"""Many starts of one (Omega, p), each stopped at escape or once its stroboscopic map recurs.

STAND-IN, pure NumPy/SciPy, for the C ensemble kernel of issue 23 (engineer ENS): the
same Python surface, slow.  All active starts are integrated together as one system
(``scipy.integrate.solve_ivp``, DOP853), one forcing period at a time; a start leaves the
system when it escapes (an event on ``|z|``), when its section points recur, or when the
budget of periods is used up.  To be replaced by ENS's module at the merge.

References
----------
Eqs. 11-12 (the rest start) and 18 (the ODE) of the source paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .._base import checks, params
from .._base.params import Params

__all__ = ["STATUSES", "StartResults", "rest_plane_starts", "run_starts"]

#: Per-start status names.
STATUSES = ("ok", "escaped", "unsettled", "max_steps", "failed", "cancelled")
MAX_PERIODS = 400
MAX_PERIOD = 8
RECURRENCE_TOL = 1e-6
CONFIRM = 3
MAX_STEPS = 10_000_000
ESCAPE_FACTOR = 2.0  # the C core's default: |z| / X0 > 2 sqrt((N + 1) / -g) is escaped
STANDIN_RTOL = 1e-10  # the stand-in's own tolerance, whatever rtol is asked for
#: Starts integrated as one system: each escape restarts the solver for all of them, so the
#: cost grows as the square of a chunk; per-step overhead favours large ones.
CHUNK = 2048


def _scaled_rest(Omega, g, x, v, phase):
    """``(z, z', z'')/X0`` with ``z/X0 = x``, ``z'/X0 = v`` and ``z1 = 0`` (eq. 11)."""
    x, v = np.broadcast_arrays(np.asarray(x, float), np.asarray(v, float))
    ddz = -x - g * x**3 + Omega**2 * math.cos(phase)
    return np.stack([x.ravel(), v.ravel(), ddz.ravel()], axis=1)


def rest_plane_starts(Omega: float, p: Params, x, v, phase: float = 0.0) -> np.ndarray:
    """(n, 3) states ``(z, z', z'')`` in length units with ``z/X0 = x``, ``z'/X0 = v`` (the
    mass's displacement and velocity relative to the base) and the second spring
    unstretched (``z1 = 0``), at forcing phase ``phase``: ``x = v = 0`` at phase 0 is the
    engine's rest start ``(0, 0, X0 Omega^2)``.

    References
    ----------
    Eqs. 11-12 of the source paper.
    """
    W = checks.positive("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    return p.X0 * _scaled_rest(W, p.gamma * p.X0**2, x, v, phase)


@dataclass(frozen=True)
class StartResults:
    """Classification of each start (see :func:`run_starts`)."""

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

    @property
    def ok(self) -> np.ndarray:
        return self.status == "ok"


def _rhs(W, a, N, g):
    def f(t, y):
        z, dz, ddz = y[0::3], y[1::3], y[2::3]
        out = np.empty_like(y)
        out[0::3] = dz
        out[1::3] = ddz
        out[2::3] = (
            -a * ddz
            - (N + 1.0 + 3.0 * g * z * z) * dz
            - a * (1.0 + g * z * z) * z
            + W * W * (a * np.cos(W * t) - W * np.sin(W * t))
        )
        return out

    return f


def _sizes(W):
    """Component scales of the recurrence distance: ``max(1, Omega)^i`` for ``z^(i)``."""
    return max(1.0, W) ** np.arange(3)


def run_starts(
    Omega: float,
    p: Params,
    starts,
    phase: float = 0.0,
    *,
    max_periods: int = MAX_PERIODS,
    max_period: int = MAX_PERIOD,
    recurrence_tol: float = RECURRENCE_TOL,
    confirm: int = CONFIRM,
    method: str = "dop853",
    rtol: float = 1e-9,
    atol: float = 1e-9,
    max_steps: int = MAX_STEPS,
    threads=None,
    progress: bool = False,
    cancel=None,
) -> StartResults:
    """Integrate each start (rows of ``starts``, (n, 3), length units, at ``tau0 = phase /
    Omega``) until it escapes, its stroboscopic map recurs with period ``k <= max_period``
    to ``recurrence_tol`` for ``confirm`` periods in a row ("ok"), or ``max_periods``
    periods have passed ("unsettled").

    References
    ----------
    Eq. 18 of the source paper.
    """
    W = checks.positive("Omega", Omega)
    p = params.check(p)
    phase = checks.real("phase", phase)
    max_periods = checks.integer("max_periods", max_periods, 1, 10**7)
    max_period = checks.integer("max_period", max_period, 1, 64)
    confirm = checks.integer("confirm", confirm, 1, 1000)
    recurrence_tol = checks.positive("recurrence_tol", recurrence_tol)
    max_steps = checks.integer("max_steps", max_steps, 1)
    checks.threads(threads)
    progress = checks.progress(progress)
    cancel = checks.event("cancel", cancel)
    y0 = checks.real_array("starts", starts, "an (n, 3) array of states")
    y0 = np.array(y0, dtype=float, ndmin=2)
    if y0.ndim != 2 or y0.shape[1] != 3:
        raise ValueError(f"starts must be an (n, 3) array of states, got shape {y0.shape}")
    X0, n = p.X0, len(y0)
    a, N, g = p.N / (2.0 * p.xi0), p.N, p.gamma * X0**2
    bound = ESCAPE_FACTOR * math.sqrt((N + 1.0) / -g) if g < 0 else math.inf
    T, t0 = 2.0 * math.pi / W, phase / W
    sizes = _sizes(W)
    f = _rhs(W, a, N, g)

    status = np.full(n, "unsettled", dtype=object)
    status[~np.all(np.isfinite(y0), axis=1)] = "failed"
    period = np.zeros(n, dtype=np.int64)
    section = np.full((n, 3), np.nan)
    orbit = np.full((n, max_period, 3), np.nan)
    t_escape = np.full(n, np.nan)
    t_settled = np.full(n, np.nan)
    steps = np.zeros(n, dtype=np.int64)
    depth = max_period + confirm
    history = np.full((n, depth, 3), np.nan)  # the last sections, newest last
    todo = np.flatnonzero(status == "unsettled")
    y = y0 / X0
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n, desc="starts", leave=False)
    for active in np.array_split(todo, max(1, math.ceil(todo.size / CHUNK))):
        for m in range(1, max_periods + 1):
            if cancel is not None and cancel.is_set():
                status[active] = "cancelled"
                break
            if active.size == 0:
                break
            t, t_end = t0 + (m - 1) * T, t0 + m * T
            while active.size and t < t_end:

                def escape(tt, yy):
                    return bound - np.max(np.abs(yy[0::3]))

                escape.terminal = True  # type: ignore[attr-defined]
                sol = solve_ivp(
                    f,
                    (t, t_end),
                    y[active].ravel(),
                    method="DOP853",
                    rtol=STANDIN_RTOL,
                    atol=1e-12,
                    events=escape if math.isfinite(bound) else None,
                )
                steps[active] += max(len(sol.t) - 1, 0)
                yy = sol.y[:, -1].reshape(-1, 3)
                y[active] = yy
                t = float(sol.t[-1])
                if sol.status == 1:  # an escape
                    out = np.abs(yy[:, 0]) >= bound * (1 - 1e-9)
                    if not out.any():
                        out[np.argmax(np.abs(yy[:, 0]))] = True
                    status[active[out]] = "escaped"
                    t_escape[active[out]] = t - t0
                    active = active[~out]
                    if bar is not None:
                        bar.update(int(out.sum()))
                elif sol.status != 0:
                    status[active] = "failed"
                    active = active[:0]
                over = steps[active] > max_steps
                status[active[over]] = "max_steps"
                active = active[~over]
            if active.size == 0:
                continue
            history[active, :-1] = history[active, 1:]
            history[active, -1] = y[active]
            section[active] = y[active]
            new = history[active]
            done = np.zeros(active.size, dtype=bool)
            for k in range(1, max_period + 1):
                d = np.max(np.abs(new[:, k:] - new[:, :-k]) / sizes, axis=2)  # (n, depth - k)
                ok = np.all(d[:, -confirm:] <= recurrence_tol, axis=1) & ~done
                if ok.any():
                    i = active[ok]
                    status[i] = "ok"
                    period[i] = k
                    orbit[i, :k] = new[ok, depth - k :]
                    t_settled[i] = (m - confirm - k + 1) * T
                done |= ok
            if bar is not None:
                bar.update(int(done.sum()))
            active = active[~done]
    if bar is not None:
        bar.close()
    keep = (status == "ok") | (status == "unsettled")
    section[~keep] = np.nan
    return StartResults(
        Omega=W,
        params=p,
        phase=phase,
        starts=y0,
        status=status.astype(str),
        period=period,
        section=X0 * section,
        orbit=X0 * orbit,
        t_escape=t_escape,
        t_settled=t_settled,
        steps=steps,
        settings=dict(
            max_periods=max_periods,
            max_period=max_period,
            recurrence_tol=recurrence_tol,
            confirm=confirm,
            method="dop853 (scipy stand-in)",
            rtol=STANDIN_RTOL,
            atol=atol,
            max_steps=max_steps,
        ),
    )
