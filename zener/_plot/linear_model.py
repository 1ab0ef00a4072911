"""Figs. 2-3 (Section 2 of the paper, the model): the linear Zener isolator, eqs. 5-10."""

from __future__ import annotations

import numpy as np

from .._analytic import linear
from .._base.params import Params, check
from .backend import pyplot
from .drawing import loglog_labels, scan

__all__ = ["fig2", "fig3", "FIG2_PARAMS", "FIG3_PARAMS"]

# The isolator of each figure (its ``p`` default): the caption's values.  A field the figure
# scans (its keyword of the same name) holds the paper's reference value and is replaced by
# each value of the scan; a field the figure does not use is left at the reference value.
#: Fig. 2: N = 3, linear; xi0 scanned.
FIG2_PARAMS = Params(N=3.0, xi0=0.1)
#: Fig. 3: N = 3, linear; xi0 is the surface's second axis.
FIG3_PARAMS = Params(N=3.0, xi0=0.1)


def fig2(Omega=None, p: Params = FIG2_PARAMS, xi0=(0.1, 4.0)):
    """Fig. 2: the terms of the denominator of eq. 6, (a) xi0 = 0.1, (b) xi0 = 4.0, N = 3.

    The light-damping term ``alpha^2 (1 - Omega^2)^2`` vanishes at Omega = 1,
    the damper-blocked term ``Omega^2 (N + 1 - Omega^2)^2`` at sqrt(N + 1);
    whichever dominates sets the resonance.

    Parameters
    ----------
    Omega : array_like, optional
        Frequency grid; default 800 log-spaced from 0.1 to 10.
    p : zener.Params
        The isolator (``N`` is used); default :data:`FIG2_PARAMS`.
    xi0 : float or sequence of float
        One panel per damping ratio, each ``p.replace(xi0=value)``.
    """
    plt = pyplot()
    p = check(p)
    W = np.geomspace(0.1, 10.0, 800) if Omega is None else np.asarray(Omega, float)
    xi0 = scan(xi0)
    fig, axes = plt.subplots(1, len(xi0), figsize=(5.2 * len(xi0), 4.2), squeeze=False)
    for ax, xi, tag in zip(axes[0], xi0, "abcdef"):
        damped, blocked, total = linear.denominator_terms(W, p.replace(xi0=xi))
        ax.plot(W, damped, label=r"$\alpha^2(1-\Omega^2)^2$")
        ax.plot(W, blocked, label=r"$\Omega^2(N+1-\Omega^2)^2$")
        ax.plot(W, total, "k--", lw=1.2, label="denominator of eq. 6")
        loglog_labels(ax, ylabel="term")
        ax.set_ylim(1e-3, None)
        ax.set_title(f"({tag}) $\\xi_0$ = {xi:g}, N = {p.N:g}")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def fig3(Omega=None, p: Params = FIG3_PARAMS, xi0=None):
    """Fig. 3: surface of the linear absolute transmissibility ``|T|`` (eq. 6) over
    (Omega, xi0), N = 3.

    Axes are log10 of Omega, xi0 and ``|T|`` (the paper's surface spans decades).

    Parameters
    ----------
    Omega : array_like, optional
        Frequency grid (first axis); default 160 log-spaced from 0.1 to 10.
    p : zener.Params
        The isolator (``N`` is used); default :data:`FIG3_PARAMS`.
    xi0 : array_like, optional
        Damping grid (second axis), in place of ``p.xi0``; default 120 log-spaced from
        0.01 to 10.
    """
    plt = pyplot()
    p = check(p)
    W = np.geomspace(0.1, 10.0, 160) if Omega is None else np.asarray(Omega, float)
    xi = np.geomspace(0.01, 10.0, 120) if xi0 is None else np.asarray(xi0, float)
    WW, XX = np.meshgrid(W, xi)
    T = linear.magnitude(WW, p, xi0=XX)
    fig = plt.figure(figsize=(7.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(
        np.log10(WW),
        np.log10(XX),
        np.log10(T),
        cmap="viridis",
        rstride=2,
        cstride=2,
        linewidth=0,
        antialiased=True,
    )
    ax.set_xlabel(r"$\log_{10}\Omega$")
    ax.set_ylabel(r"$\log_{10}\xi_0$")
    ax.set_zlabel(r"$\log_{10}|T|$")
    ax.set_title(f"Linear Zener transmissibility, N = {p.N:g}")
    ax.view_init(elev=28, azim=-60)
    return fig
