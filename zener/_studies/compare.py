"""Fig. 18 analysis: the C engine held against harmonic balance, and the agreement bands;
and multi-harmonic balance held against the exact orbit.

Fig. 18 of the paper is where the two halves of the project meet: the
steady-state peaks of eq. 18 integrated by the C engine (GSL rkf45, 600 time
units, the last 10 % read) on the single-harmonic balance curves (eqs. 19-29).
This module computes what that figure shows and what the command line reports:
the engine sweep of a panel beside the HBM prediction (:func:`fig18_data`), the
relative difference from the nearest stable HBM branch, its median and worst
value per frequency band (:func:`fig18_agreement`), and, for the extended
figure, the exact periodic solution by shooting and continuation with the
frequencies where slow up and down sweeps part (:func:`hysteresis_range`).
Drawing is :func:`zener.figures.fig18`.  :func:`hb_convergence` measures how
multi-harmonic balance (:mod:`zener.hb`) converges in ``H`` to the exact orbit of
shooting (:mod:`zener.periodic`) on Fig. 18 (a): folds, peaks on all three
branches in the jump region, the largest multiplier (drawn by
:func:`zener.figures.fighb`, tabulated in docs/validation.md).

References
----------
Section 7 and Fig. 18 of the source paper.
"""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .._analytic import single_harmonic
from .._base import checks, params
from .._base.params import Params
from .._solvers import engine, harmonic_balance, shooting

__all__ = [
    "FIG18_OMEGA",
    "FIG18_XI0",
    "FIG18_GAMMAS",
    "FIG18_PARAMS",
    "SETTLED",
    "FIG18_AGREEMENT_OMEGA",
    "FIG18_BANDS",
    "HYSTERESIS",
    "Fig18Data",
    "fig18_data",
    "nearest_branch",
    "exact_hbm_gap",
    "hysteresis_range",
    "fig18_agreement",
    "HB_CONVERGENCE_H",
    "HB_CONVERGENCE_OMEGA",
    "HB_CONVERGENCE_RANGE",
    "HBConvergence",
    "hb_convergence",
]

#: Frequency grid of Fig. 18 (Section 7: 0.1 to 100).
FIG18_OMEGA = np.geomspace(0.1, 100.0, 200)
#: Fig. 18 caption gives N and gamma only; xi0 = 0.1 and X0 = 1 are the values of
#: Figs. 5(a)-8, the paper's reference case.
FIG18_XI0 = 0.1
FIG18_GAMMAS = (-0.1, 0.01)
#: The isolator of each panel of Fig. 18: N = 3, (a) gamma = -0.1, (b) gamma = 0.01.
FIG18_PARAMS = tuple(Params(N=3.0, xi0=FIG18_XI0, gamma=g, X0=1.0) for g in FIG18_GAMMAS)
#: A point counts as settled when the peak changed less than this between the
#: two halves of the window.
SETTLED = 1e-3
#: Fig. 18's honest check: the engine peak against the stable HBM branch, where
#: HBM is single-valued and Omega > 2 (HBM drops the higher harmonics).
FIG18_AGREEMENT_OMEGA = 2.0
FIG18_BANDS = ((0.1, 1.0), (1.0, 2.0), (2.0, 10.0), (10.0, 100.0))
#: Up and down sweeps count as on different branches where their peaks differ by more.
HYSTERESIS = 1e-2


@dataclass(frozen=True)
class Fig18Data:
    """One panel of Fig. 18: the C-engine sweep and the HBM prediction it is held against.

    Attributes
    ----------
    params : Params
    sweep : engine.SweepResult
        rkf45, 600 time units, last 10 % (the paper's setup, Section 7).
    curves : list of single_harmonic.Response
        The traced HBM curve (ordered, through the folds; one or two polylines).
    at_sweep : single_harmonic.Response
        HBM branches at the sweep's frequencies.
    rel_diff : ndarray
        Engine X over the nearest stable HBM branch, minus 1 (NaN where either is missing).
    single : ndarray of bool
        Where HBM is single-valued.
    settled : ndarray of bool
        Engine points that are ok and changed less than ``SETTLED`` across the window.
    exact : shooting.Branch or None
        With ``exact=True``: the periodic solution of eq. 18 itself, by shooting and
        continuation through the folds (stable and unstable parts).
    up, down : engine.SweepResult or None
        With ``exact=True``: slow sweeps up and down in frequency (each point from
        the previous one's end state), which show the hysteresis.
    """

    params: Params
    sweep: engine.SweepResult
    curves: list
    at_sweep: single_harmonic.Response
    rel_diff: np.ndarray
    single: np.ndarray
    settled: np.ndarray
    exact: shooting.Branch | None = None
    up: engine.SweepResult | None = None
    down: engine.SweepResult | None = None


def nearest_branch(branches, X):
    """Per frequency, the value of the branch nearest ``X``.

    Parameters
    ----------
    branches : array_like, shape (n, k)
        Up to ``k`` branch values at each of ``n`` frequencies, NaN where a
        branch does not exist (as the arrays of :func:`zener.hbm.response`).
    X : array_like, shape (n,)
        The value to match at each frequency.

    Returns
    -------
    ndarray, shape (n,)
        ``branches[i, j]`` with ``j`` minimising ``|branches[i, j] - X[i]|``; NaN
        where no branch exists or ``X[i]`` is NaN.
    """
    branches = np.asarray(branches, dtype=float)
    X = np.asarray(X, dtype=float)
    distance = np.abs(branches - X[:, None])
    k = np.argmin(np.where(np.isnan(distance), np.inf, distance), axis=1)
    return np.where(np.isnan(X), np.nan, branches[np.arange(len(X)), k])


def fig18_data(
    p: Params, Omega=None, progress: bool = False, exact: bool = False, **sweep_options
) -> Fig18Data:
    """Run the engine sweep of one Fig. 18 panel and compare it with HBM.

    Parameters
    ----------
    p : Params
        The isolator (Fig. 18: ``FIG18_PARAMS``, N = 3, gamma = -0.1 or 0.01; xi0 and
        X0 are not in the caption, see ``FIG18_XI0``).
    Omega : array_like, optional
        Frequencies; default ``FIG18_OMEGA`` (200 log-spaced, 0.1 to 100).
    progress : bool
        Progress bar for the sweep.
    exact : bool
        Also trace the exact periodic solution (:func:`zener.periodic.continuation`)
        and run the up and down hysteresis sweeps (in parallel, one thread each).
    **sweep_options
        Passed to :func:`zener.sweep` (t_end, window, method, rtol, ...).

    Returns
    -------
    Fig18Data

    References
    ----------
    Eqs. 18, 27 and 38, Section 7 and Fig. 18 of the source paper.
    """
    p = params.check(p)
    W = FIG18_OMEGA if Omega is None else np.asarray(Omega, float)
    r = engine.sweep(W, p, progress=progress, **sweep_options)
    at = single_harmonic.response(r.Omega, p)
    chosen = nearest_branch(np.where(at.stable, at.X_over_X0, np.nan), r.X)
    Omega_range = (float(W.min()), float(W.max()))
    extra: dict = {}
    if exact:
        extra["exact"] = shooting.continuation(p, Omega_range)
        with ThreadPoolExecutor(max_workers=2) as pool:
            up, down = (
                pool.submit(engine.sweep, W, p, direction=d, **sweep_options)
                for d in ("up", "down")
            )
            extra["up"], extra["down"] = up.result(), down.result()
    return Fig18Data(
        params=p,
        sweep=r,
        curves=single_harmonic.response_curves(p, Omega_range),
        at_sweep=at,
        rel_diff=r.X / chosen - 1.0,
        single=at.n_roots == 1,
        settled=r.ok & (r.settling < SETTLED),
        **extra,
    )


def exact_hbm_gap(data: Fig18Data) -> np.ndarray:
    """``|HBM / exact - 1|`` along the exact periodic solution of an extended panel.

    HBM X (eq. 27) from the nearest branch, stable or not (the exact curve has an
    unstable part too), at each point of ``data.exact``.

    Returns
    -------
    ndarray
        One value per point of ``data.exact.Omega``.
    """
    b = data.exact
    if b is None:
        raise ValueError("data has no exact solution: make it with fig18_data(..., exact=True)")
    X_hb = single_harmonic.response(b.Omega, data.params).X_over_X0
    return np.abs(nearest_branch(X_hb, b.X) / b.X - 1.0)


def hysteresis_range(data: Fig18Data) -> np.ndarray:
    """Frequencies where the up and down sweeps ended on different branches (or one escaped).

    Returns
    -------
    Omega : ndarray
        Sorted; the jump-up and jump-down frequencies lie at its ends, to within
        the grid spacing.
    """
    up, down = data.up, data.down
    if up is None or down is None:
        raise ValueError("data has no up and down sweeps: make it with fig18_data(..., exact=True)")
    with np.errstate(invalid="ignore"):
        apart = np.abs(up.X / down.X - 1.0) > HYSTERESIS
    apart |= up.ok != down.ok
    return np.sort(up.Omega[apart])


def fig18_agreement(data: Fig18Data, bands=FIG18_BANDS) -> list:
    """Median and worst ``|engine / HBM - 1|`` per frequency band, where HBM is single-valued.

    Returns
    -------
    list of dict
        One per band: ``band``, ``n`` (points compared), ``median``, ``worst``,
        ``Omega_worst``.
    """
    rows = []
    d = np.abs(data.rel_diff)
    W = data.sweep.Omega
    for lo, hi in bands:
        sel = (W >= lo) & (W <= hi) & data.single & np.isfinite(d)
        rows.append(
            dict(
                band=(lo, hi),
                n=int(sel.sum()),
                median=float(np.median(d[sel])) if sel.any() else np.nan,
                worst=float(d[sel].max()) if sel.any() else np.nan,
                Omega_worst=float(W[sel][np.argmax(d[sel])]) if sel.any() else np.nan,
            )
        )
    return rows


#: The highest harmonics of the convergence study (the issue's table).
HB_CONVERGENCE_H = (1, 3, 5, 7, 9, 15)
#: Its frequencies, all three branches existing there (Fig. 18 (a)).
HB_CONVERGENCE_OMEGA = (0.63, 0.66, 0.70)
#: The range each curve is traced over: the jump region with both folds.
HB_CONVERGENCE_RANGE = (0.5, 1.0)


@dataclass(frozen=True)
class HBConvergence:
    """Multi-harmonic balance against the exact orbit, by highest harmonic ``H``.

    Attributes
    ----------
    params : Params
    H : ndarray of int, shape (k,)
    Omega : ndarray, shape (m,)
        Where the three branches are compared.
    branches : tuple of str
        ``("lower", "middle", "upper")``: axis 1 of X, Z, mu.
    X, Z, mu : ndarray, shape (k, 3, m)
        Peaks and the largest ``|mu|`` by harmonic balance (NaN where a branch
        was not found).
    X_exact, Z_exact, mu_exact : ndarray, shape (3, m)
        The same by shooting (:func:`zener.periodic.solve`, refined from the
        ``H = 15`` orbit's start).
    folds : ndarray, shape (k, 2)
        Fold frequencies of each curve over :data:`HB_CONVERGENCE_RANGE` (NaN if
        it has not two).
    folds_exact : ndarray, shape (2,)
        Those of :func:`zener.periodic.continuation`.
    curves : tuple of zener.periodic.Branch
        The harmonic-balance curves, one per ``H``, and ``exact`` the shooting one.
    exact : zener.periodic.Branch
    """

    params: Params
    H: np.ndarray
    Omega: np.ndarray
    branches: tuple
    X: np.ndarray
    Z: np.ndarray
    mu: np.ndarray
    X_exact: np.ndarray
    Z_exact: np.ndarray
    mu_exact: np.ndarray
    folds: np.ndarray
    folds_exact: np.ndarray
    curves: tuple
    exact: shooting.Branch


def _two_folds(branch) -> np.ndarray:
    f = branch.folds.Omega
    return f if len(f) == 2 else np.full(2, np.nan)


def hb_convergence(
    p: Params = FIG18_PARAMS[0],
    H=HB_CONVERGENCE_H,
    Omega=HB_CONVERGENCE_OMEGA,
    Omega_range=HB_CONVERGENCE_RANGE,
) -> HBConvergence:
    """Harmonic balance at each ``H`` against shooting: folds, peaks, multipliers.

    Parameters
    ----------
    p : Params
        Default Fig. 18 (a).
    H : sequence of int
        Highest harmonics (odd basis).
    Omega : sequence of float
        Frequencies where all three branches exist (the exact middle branch is
        refined from the ``H = 15`` one).
    Omega_range : (float, float)
        The range of the continued curves, holding both folds.
    """
    H = np.array([checks.integer("H", h, 1) for h in H])
    W = checks.positive_array("Omega", Omega)
    branches = shooting.BRANCHES
    shape = (len(H), len(branches), len(W))
    X, Z, mu = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    X_exact, Z_exact, mu_exact = (np.full(shape[1:], np.nan) for _ in range(3))
    for j, b in enumerate(branches):
        reference = harmonic_balance.solve(W, p, H=15, branch=b)
        s = shooting.solve(W, p, y0=reference.y0)
        ok = s.ok & reference.ok
        X_exact[j, ok], Z_exact[j, ok] = s.X[ok], s.Z[ok]
        mu_exact[j, ok] = np.abs(s.multipliers[ok, 0])
        for i, h in enumerate(H):
            r = harmonic_balance.solve(W, p, H=int(h), branch=b)
            X[i, j, r.ok], Z[i, j, r.ok] = r.X[r.ok], r.Z[r.ok]
            mu[i, j, r.ok] = np.abs(r.multipliers[r.ok, 0])
    with warnings.catch_warnings():  # low H on purpose: the study shows its error
        warnings.filterwarnings("ignore", message=harmonic_balance.SUSPECT_WARNING)
        curves = tuple(harmonic_balance.continuation(p, Omega_range, H=int(h)) for h in H)
    exact = shooting.continuation(p, Omega_range)
    return HBConvergence(
        params=p,
        H=H,
        Omega=W,
        branches=branches,
        X=X,
        Z=Z,
        mu=mu,
        X_exact=X_exact,
        Z_exact=Z_exact,
        mu_exact=mu_exact,
        folds=np.array([_two_folds(c) for c in curves]),
        folds_exact=_two_folds(exact),
        curves=curves,
        exact=exact,
    )
