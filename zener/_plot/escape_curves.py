""":func:`figescape` (the escape-threshold curve) and :func:`figescapemap` (its map over
damping): :mod:`zener.escape` drawn.
"""

from __future__ import annotations

import numpy as np

from .._base.params import Params, check
from .._studies import escape
from .backend import pyplot

__all__ = ["figescape", "figescapemap", "FIGESCAPE_PARAMS", "FIGESCAPEMAP_PARAMS"]

#: Fig. 18 (a)'s isolator: N = 3, xi0 = 0.1, gamma = -0.1 (X0 is what is sought).
FIGESCAPE_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
FIGESCAPEMAP_PARAMS = FIGESCAPE_PARAMS
X0_RANGE = (0.3, 3.0)  # the figure's search range: the barrier is at 3.16


def _bracket(ax, r, color, label, marker):
    """Markers at X0 with the bracket as error bars; open markers where not an interval."""
    ok = r.status == "ok"
    W, X0 = r.Omega[ok], r.X0[ok]
    err = np.vstack([X0 - r.X0_lo[ok], r.X0_hi[ok] - X0])
    ax.errorbar(W, X0, yerr=err, fmt="none", ecolor=color, lw=1.0, capsize=2)
    mono = r.interval[ok]
    ax.plot(W[mono], X0[mono], marker, color=color, ms=4, ls="none", label=label)
    if not mono.all():  # legend entries only for what is drawn
        ax.plot(
            W[~mono],
            X0[~mono],
            marker,
            mfc="white",
            color=color,
            ms=4,
            ls="none",
            label=f"{label}: not an interval in X0",
        )
    above = r.status == "above_range"
    if above.any():
        top = r.settings["X0_range"][1]
        ax.plot(
            r.Omega[above],
            np.full(above.sum(), top),
            "^",
            color=color,
            ms=5,
            ls="none",
            label=f"{label}: no escape up to X0 = {top:g}",
        )


def figescape(Omega=None, p: Params = FIGESCAPE_PARAMS, phase=None, results=None):
    """The escape threshold in X0 against Omega beside the balance and the barrier.

    (a) The smallest X0 that escapes from the engine's rest start (:func:`zener.sweep`,
    eqs. 11-12) with its bracket as error bars (open markers where escape is not
    monotone in X0 along the scan), the worst case over the forcing phase if asked for,
    and the single-harmonic estimate: the X0 at which the largest ``|z|`` of eqs. 23-24
    reaches the barrier.  Shaded: the threshold lies between the single-harmonic folds
    (three branches at ``X0_lo``).  (b) The largest ``|z|`` of the single- and the
    multi-harmonic balance (H = 9) at the threshold's bounded end ``X0_lo``, against the
    barrier ``1/sqrt(-gamma)``: how far below the barrier the steady state sits when the
    transient from rest already escapes.

    Parameters
    ----------
    Omega : array_like, optional
        Frequencies; default 41 from 0.5 to 1.5.
    p : zener.Params
        The isolator (default Fig. 18 (a)'s); its X0 is not used.
    phase : None, "worst" or int
        Also the worst case over the forcing phase (:func:`zener.escape.threshold`).
    results : (ThresholdResult, ThresholdResult or None), optional
        Precomputed from-rest and worst-phase thresholds; then nothing is computed.
    """
    plt = pyplot()
    if results is None:
        p = check(p)
        Omega = np.linspace(0.5, 1.5, 41) if Omega is None else np.asarray(Omega)
        rest = escape.threshold(Omega, p, X0_RANGE)
        worst = None if phase is None else escape.threshold(Omega, p, X0_RANGE, phase=phase)
    else:
        rest, worst = results
    q = rest.params
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12.0, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    three = rest.n_branches == 3
    for axis in (ax, bx):
        for w in rest.Omega[three]:
            step = np.median(np.diff(rest.Omega)) if len(rest.Omega) > 1 else 0.01
            axis.axvspan(w - step / 2, w + step / 2, color="0.92", lw=0)
    _bracket(ax, rest, colors[0], "from rest", "o")
    if worst is not None:
        _bracket(ax, worst, colors[3], f"worst of {worst.settings['phase']} phases", "s")
    hbm = np.isfinite(rest.X0_hbm)
    ax.plot(
        rest.Omega[hbm],
        rest.X0_hbm[hbm],
        "--",
        color=colors[1],
        label="single-harmonic: max |z| reaches the barrier",
    )
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"escape threshold $X_0$")
    ax.set_title(f"(a) escape threshold, N = {q.N:g}, ξ0 = {q.xi0:g}, γ = {q.gamma:g}", fontsize=10)
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=7)
    bx.axhline(rest.barrier, color="k", lw=1.0, label=r"barrier $1/\sqrt{-\gamma}$")
    bx.plot(rest.Omega, rest.Z_hbm, "--", color=colors[1], label="single-harmonic, max |z|")
    bx.plot(rest.Omega, rest.Z_hb, "-", color=colors[2], label="multi-harmonic (H = 9), max |z|")
    bx.set_xlabel(r"$\Omega$")
    bx.set_ylabel(r"largest $|z|$ at $X_0$ = X0_lo (units of length)")
    bx.set_title("(b) the balance at the threshold's bounded end", fontsize=10)
    bx.grid(True, alpha=0.25)
    bx.legend(fontsize=7)
    fig.tight_layout()
    return fig


def figescapemap(
    Omega=None, p: Params = FIGESCAPEMAP_PARAMS, xi0=None, X0=None, store=None, data=None
):
    """The escape threshold from rest over (Omega, xi0), log colour scale
    (:func:`zener.escape.threshold_map`); hatched where escape is not monotone in X0
    along the grid, white where nothing escaped in the grid's range.

    Parameters
    ----------
    Omega : array_like, optional
        Default 31 from 0.5 to 1.5.
    p : zener.Params
        ``N`` and ``gamma`` (default Fig. 18 (a)'s).
    xi0 : array_like, optional
        Default 7 log-spaced from 0.05 to 0.5.
    X0 : array_like, optional
        The grid's amplitudes; default 17 log-spaced from 0.3 to 3.
    store : path, optional
        Zarr store of the grid (resumable).
    data : xarray.Dataset, optional
        A precomputed map; then nothing is computed.
    """
    plt = pyplot()
    if data is None:
        p = check(p)
        Omega = np.linspace(0.5, 1.5, 21) if Omega is None else np.asarray(Omega)
        xi0 = np.geomspace(0.05, 0.5, 7) if xi0 is None else np.asarray(xi0)
        X0 = np.geomspace(0.3, 3.0, 17) if X0 is None else np.asarray(X0)
        data = escape.threshold_map(Omega, xi0, p, X0, store=store, method="auto")
    colors = plt.matplotlib.colors
    W, xis = data["Omega"].values, data["xi0"].values
    values = np.where(np.isfinite(data["X0_hi"].values), data["X0_hi"].values, np.nan)
    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    finite = values[np.isfinite(values)]
    norm = colors.LogNorm(*(finite.min(), finite.max())) if finite.size else None
    mesh = ax.pcolormesh(W, xis, values.T, shading="nearest", norm=norm, cmap="viridis")
    bad = ~data["interval"].values.T
    ax.contourf(W, xis, bad.astype(float), levels=[0.5, 1.5], colors="none", hatches=["//"])
    ax.set_yscale("log")
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"$\xi_0$")
    ax.set_title(
        f"escape threshold from rest (first escaped X0 of the grid), "
        f"N = {data.attrs['N']:g}, γ = {data.attrs['gamma']:g}",
        fontsize=9,
    )
    fig.colorbar(mesh, ax=ax, label=r"$X_0$ (hatched: not an interval in $X_0$)")
    fig.tight_layout()
    return fig
