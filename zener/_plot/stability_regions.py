"""Figs. 8-13 (Section 5 of the paper): stability of the periodic response, eqs. 30-38,
its regions in the (Omega, U) plane and its limits in damping (Figs. 8-11), and the
effect of the base amplitude (Figs. 12-13).
"""

from __future__ import annotations

import numpy as np

from .._analytic import linear, single_harmonic, stability
from .._base import checks
from .._base.params import Params, check
from .backend import pyplot
from .drawing import LINEAR_STYLE, hbm_axes, plot_hbm, scan, unstable_key

__all__ = [
    "fig8",
    "fig9",
    "fig10",
    "fig11",
    "fig12",
    "fig13",
    "FIG8_PARAMS",
    "FIG9_PARAMS",
    "FIG10_PARAMS",
    "FIG11_PARAMS",
    "FIG12_PARAMS",
    "FIG13_PARAMS",
]

# The isolator of each figure (its ``p`` default): the caption's values.  A field the figure
# scans (its keyword of the same name) holds the paper's reference value and is replaced by
# each value of the scan; a field the figure does not use is left at the reference value.
#: Fig. 8: N = 3, xi0 = 0.1, X0 = 1; gamma scanned.
FIG8_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 9: N = 3, gamma = -0.1 (the two limits of xi0 do not use p.xi0).
FIG9_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1)
#: Fig. 10: N = 3, gamma = -0.1; xi0 scanned (low damping).
FIG10_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1)
#: Fig. 11: N = 3, gamma = -0.1; xi0 scanned (high damping).
FIG11_PARAMS = Params(N=3.0, xi0=10.0, gamma=-0.1)
#: Fig. 12: xi0 = 0.1, gamma = -0.1, N = 3; X0 scanned.
FIG12_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 13: xi0 = 1, gamma = -0.1, N = 8; X0 scanned.
FIG13_PARAMS = Params(N=8.0, xi0=1.0, gamma=-0.1, X0=1.0)


def _instability_map(ax, p, W, U, color="red", alpha=0.35, label="unstable (eq. 38 < 0)"):
    mask = stability.unstable(W[None, :], U[:, None], p)
    ax.contourf(W, U, mask.astype(float), levels=[0.5, 1.5], colors=[color], alpha=alpha)
    ax.plot([], [], color=color, alpha=alpha, lw=8, label=label)
    lo, hi = stability.boundary(W, p)
    ax.plot(W, lo, color=color, lw=0.8)
    ax.plot(W, hi, color=color, lw=0.8)


def fig8(Omega=None, p: Params = FIG8_PARAMS, gamma=(-0.1, 0.02)):
    """Fig. 8: instability regions (red, eq. 38 < 0) in the (Omega, U) plane, (a) gamma < 0,
    (b) gamma > 0, N = 3, xi0 = 0.1, X0 = 1, with the response curve Z (eqs. 23-24) on top:
    the boundary meets it where it has vertical tangents.  gamma = -0.1 and 0.02 as in
    Fig. 5.

    Parameters
    ----------
    Omega : array_like, optional
        Frequency grid of the map (increasing); the response curve spans its range.
        Default 500 linearly spaced from 0.05 to 3.
    p : zener.Params
        The isolator; default :data:`FIG8_PARAMS`.
    gamma : float or sequence of float
        One panel per cubic stiffness ratio, each ``p.replace(gamma=value)``.
    """
    plt = pyplot()
    p = check(p)
    W = np.linspace(0.05, 3.0, 500) if Omega is None else checks.positive_array("Omega", Omega)
    U = np.linspace(0.01, 8.0, 400)
    gamma = scan(gamma)
    fig, axes = plt.subplots(1, len(gamma), figsize=(5.4 * len(gamma), 4.4), squeeze=False)
    for ax, g, tag in zip(axes[0], gamma, "ab"):
        pg = p.replace(gamma=g)
        _instability_map(ax, pg, W, U)
        plot_hbm(
            ax,
            single_harmonic.response_curves(pg, (W[0], W[-1])),
            lambda r: r.Z,
            "tab:blue",
            "response Z (HBM)",
        )
        ax.set_xlim(W[0], W[-1])
        ax.set_ylim(0, U[-1])
        ax.set_xlabel(r"$\Omega$")
        ax.set_ylabel(r"$U$, $Z$ (units of $X_0$)")
        ax.set_title(f"({tag}) γ = {g:g}, $\\xi_0$ = {p.xi0:g}, N = {p.N:g}")
        unstable_key(ax)
        ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


def fig9(Omega=None, p: Params = FIG9_PARAMS):
    """Fig. 9: instability regions in the light-damping (blue) and heavy-damping (red)
    limits of eq. 38, N = 3, gamma = -0.1, between the backbone (3/4, eqs. 21-22 with
    A = 0) and the 9/4 curve.

    Parameters
    ----------
    Omega : array_like, optional
        Frequency grid; default 800 linearly spaced from 0.01 to 2.5.
    p : zener.Params
        The isolator (``N`` and ``gamma`` are used: the limits are those of ``xi0``);
        default :data:`FIG9_PARAMS`.
    """
    plt = pyplot()
    p = check(p)
    W = np.linspace(0.01, 2.5, 800) if Omega is None else checks.positive_array("Omega", Omega)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for damping, color, name in (
        ("low", "tab:blue", r"$\xi_0 \to 0$: $1-\Omega^2$"),
        ("high", "tab:red", r"$\xi_0 \to \infty$: $N+1-\Omega^2$"),
    ):
        back, inner = stability.limit_boundaries(W, p, damping)
        ax.fill_between(
            W,
            np.nan_to_num(inner, nan=0.0),
            np.where(np.isnan(back), np.nan, back),
            color=color,
            alpha=0.35,
            label=f"{name} $+\\frac{{9}}{{4}}\\gamma U^2$ … $+\\frac{{3}}{{4}}\\gamma U^2$",
        )
        ax.plot(W, back, color=color, lw=1.2)
        ax.plot(W, inner, color=color, lw=0.8, ls=":")
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"$U$ (units of $X_0$)")
    ax.set_title(f"Instability limits, γ = {p.gamma:g}, N = {p.N:g}")
    ax.set_ylim(0, 9)
    ax.grid(alpha=0.25)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _instability_family(W, p, xi0s, title, cmap, U_max):
    plt = pyplot()
    xi0s = scan(xi0s)
    U = np.linspace(0.01, U_max, 500)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    colors = plt.get_cmap(cmap)(np.linspace(0.35, 0.95, len(xi0s)))
    for xi, color in zip(xi0s, colors):
        _instability_map(
            ax, p.replace(xi0=xi), W, U, color=color, alpha=0.3, label=f"$\\xi_0$ = {xi:g}"
        )
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"$U$ (units of $X_0$)")
    ax.set_title(title)
    ax.grid(alpha=0.25)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def fig10(Omega=None, p: Params = FIG10_PARAMS, xi0=(0.02, 0.05, 0.1, 0.15)):
    """Fig. 10: instability regions (eq. 38 < 0) for low damping, gamma = -0.1, N = 3; they
    shrink as xi0 grows.  The caption gives no xi0 values: four below the jump-free band
    (which starts at xi0 = 0.168 for X0 = 1, docs/validation.md).

    Parameters
    ----------
    Omega : array_like, optional
        Frequency grid; default 500 linearly spaced from 0.01 to 1.2.
    p : zener.Params
        The isolator; default :data:`FIG10_PARAMS`.
    xi0 : float or sequence of float
        One region per damping ratio, each ``p.replace(xi0=value)``.
    """
    W = np.linspace(0.01, 1.2, 500) if Omega is None else checks.positive_array("Omega", Omega)
    p = check(p)
    return _instability_family(
        W, p, xi0, f"Low damping, γ = {p.gamma:g}, N = {p.N:g}", "Blues", U_max=4.5
    )


def fig11(Omega=None, p: Params = FIG11_PARAMS, xi0=(4.0, 6.0, 10.0, 20.0)):
    """Fig. 11: instability regions (eq. 38 < 0) for high damping, gamma = -0.1, N = 3; they
    grow again as xi0 grows (the damper blocks, the second resonance sqrt(N+1) takes over).
    xi0 values chosen above the jump-free band (which ends at xi0 = 3.76 for X0 = 1).

    Parameters
    ----------
    Omega : array_like, optional
        Frequency grid; default 500 linearly spaced from 0.01 to 2.2.
    p : zener.Params
        The isolator; default :data:`FIG11_PARAMS`.
    xi0 : float or sequence of float
        One region per damping ratio, each ``p.replace(xi0=value)``.
    """
    W = np.linspace(0.01, 2.2, 500) if Omega is None else checks.positive_array("Omega", Omega)
    p = check(p)
    return _instability_family(
        W, p, xi0, f"High damping, γ = {p.gamma:g}, N = {p.N:g}", "Reds", U_max=8.0
    )


# ---------------------------------------------------------------- base amplitude (Figs. 12-13)


def _x0_family(Omega_range, p, X0s, tag):
    plt = pyplot()
    p = check(p)
    lo, hi = checks.frequency_range(Omega_range)
    X0s = scan(X0s)
    fig, ax = plt.subplots(figsize=(6.6, 4.8))
    W_lin = np.geomspace(lo, hi, 1000)
    ax.plot(W_lin, linear.magnitude(W_lin, p), **LINEAR_STYLE)
    colors = plt.get_cmap("viridis")(np.linspace(0.1, 0.85, len(X0s)))
    for X0, color in zip(X0s, colors):
        plot_hbm(
            ax,
            single_harmonic.response_curves(p.replace(X0=X0), (lo, hi)),
            lambda r: r.X_over_X0,
            color,
            f"$X_0$ = {X0:g}",
        )
    hbm_axes(ax, r"$X/X_0$", f"{tag} $\\xi_0$ = {p.xi0:g}, γ = {p.gamma:g}, N = {p.N:g}")
    fig.tight_layout()
    return fig


def fig12(Omega_range=(0.1, 10.0), p: Params = FIG12_PARAMS, X0=(0.25, 0.5, 1.0, 1.5)):
    """Fig. 12: absolute transmissibility X/X0 (eq. 27) for several base amplitudes,
    xi0 = 0.1, gamma = -0.1, N = 3, against the linear Zener (eq. 6): resonance and
    high-frequency X/X0 fall as X0 grows, at the price of a jump region.  The caption gives
    no X0 values.

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies the curves span (:func:`zener.hbm.response_curves`).
    p : zener.Params
        The isolator; default :data:`FIG12_PARAMS`.
    X0 : float or sequence of float
        One curve per base amplitude, each ``p.replace(X0=value)``.
    """
    return _x0_family(Omega_range, p, X0, "Base amplitude,")


def fig13(Omega_range=(0.1, 10.0), p: Params = FIG13_PARAMS, X0=(1.0, 2.0, 3.0, 4.0)):
    """Fig. 13: as Fig. 12 (eqs. 27 and 6) with heavy damping, xi0 = 1, gamma = -0.1, N = 8:
    no jumps, and large X0 is needed for a visible nonlinear effect.  The caption gives no
    X0 values.

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies the curves span (:func:`zener.hbm.response_curves`).
    p : zener.Params
        The isolator; default :data:`FIG13_PARAMS`.
    X0 : float or sequence of float
        One curve per base amplitude, each ``p.replace(X0=value)``.
    """
    return _x0_family(Omega_range, p, X0, "Base amplitude,")
