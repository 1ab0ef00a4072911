"""Figs. 4-7 (Section 4 of the paper): backbones and responses by single-harmonic balance,
eqs. 19-29; unstable parts (eq. 38 negative) dashed.
"""

from __future__ import annotations

import numpy as np

from .._analytic import linear, single_harmonic
from .._base import checks
from .._base.params import Params, check
from .backend import pyplot
from .drawing import hbm_axes, plot_hbm, scan

__all__ = [
    "fig4",
    "fig5",
    "fig6",
    "fig7",
    "FIG4_PARAMS",
    "FIG5_PARAMS",
    "FIG6_PARAMS",
    "FIG7_PARAMS",
]

# The isolator of each figure (its ``p`` default): the caption's values.  A field the figure
# scans (its keyword of the same name) holds the paper's reference value and is replaced by
# each value of the scan; a field the figure does not use is left at the reference value.
#: Fig. 4: N = 3; gamma scanned (the backbones do not depend on xi0 or X0).
FIG4_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1)
#: Fig. 5: N = 3, X0 = 1; xi0 and gamma scanned.
FIG5_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 6: gamma = -0.1, xi0 = 0.1, N = 3, X0 = 1, the paper's reference case.
FIG6_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 7: the case of Fig. 6.
FIG7_PARAMS = FIG6_PARAMS


def fig4(p: Params = FIG4_PARAMS, gamma=(-0.1, 0.02), Z_max: float = 8.0):
    """Fig. 4: backbone curves (eqs. 21-22 with A = 0), N = 3, for two gamma.

    Thick blue: first resonance ``Omega^2 = 1 + 3/4 gamma Z^2``; thin red:
    second, ``Omega^2 = N + 1 + 3/4 gamma Z^2``.  The caption gives no gamma
    values; -0.1 and 0.02 are those of Fig. 5.  No frequency argument: Omega is
    what the backbone gives for each amplitude.

    Parameters
    ----------
    p : zener.Params
        The isolator (``N`` is used); default :data:`FIG4_PARAMS`.
    gamma : float or sequence of float
        One panel per cubic stiffness ratio, each ``p.replace(gamma=value)``.
    Z_max : float
        The amplitudes drawn, ``0 < Z <= Z_max`` (units of ``X0``).
    """
    plt = pyplot()
    p = check(p)
    Z = np.linspace(1e-3, Z_max, 800)
    gamma = scan(gamma)
    fig, axes = plt.subplots(1, len(gamma), figsize=(5.2 * len(gamma), 4.2), squeeze=False)
    for ax, g, tag in zip(axes[0], gamma, "abcd"):
        W1, W2 = single_harmonic.backbone(Z, p.replace(gamma=g))
        ax.plot(
            W1, Z, color="tab:blue", lw=2.6, label=r"1st: $\Omega^2 = 1 + \frac{3}{4}\gamma Z^2$"
        )
        ax.plot(
            W2, Z, color="tab:red", lw=1.0, label=r"2nd: $\Omega^2 = N+1+\frac{3}{4}\gamma Z^2$"
        )
        ax.set_xlabel(r"$\Omega$")
        ax.set_ylabel(r"amplitude $Z$ (units of $X_0$)")
        ax.set_title(f"({tag}) $\\gamma$ = {g:g}, N = {p.N:g}")
        ax.set_xlim(0, None)
        ax.grid(alpha=0.25)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def fig5(Omega_range=(0.1, 10.0), p: Params = FIG5_PARAMS, xi0=(0.1, 10.0), gamma=(-0.1, 0.02)):
    """Fig. 5: relative transmissibility Z/X0 by harmonic balance (eqs. 23-24), N = 3,
    (a) xi0 = 0.1, (b) xi0 = 10, softening gamma = -0.1 (blue, bends left) and hardening
    0.02 (red, bends right), against the linear model (thin black, eq. 5 minus 1).
    X0 = 1 (not in the caption; Fig. 6's value).

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies the curves span (:func:`zener.hbm.response_curves`).
    p : zener.Params
        The isolator (``N`` and ``X0`` are used); default :data:`FIG5_PARAMS`.
    xi0 : float or sequence of float
        One panel per damping ratio, each ``p.replace(xi0=value)``.
    gamma : float or sequence of float
        One curve per cubic stiffness ratio in each panel (the first two are drawn,
        blue and red), each ``p.replace(xi0=..., gamma=value)``.
    """
    plt = pyplot()
    p = check(p)
    lo, hi = checks.frequency_range(Omega_range)
    xi0, gamma = scan(xi0), scan(gamma)
    fig, axes = plt.subplots(1, len(xi0), figsize=(5.4 * len(xi0), 4.4), squeeze=False)
    W_lin = np.geomspace(lo, hi, 1500)
    for ax, xi, tag in zip(axes[0], xi0, "abcd"):
        ax.plot(
            W_lin,
            np.abs(linear.relative_transmissibility(W_lin, p.replace(xi0=xi))),
            color="k",
            lw=0.7,
            label="linear (γ = 0)",
        )
        for g, color in zip(gamma, ("tab:blue", "tab:red")):
            curves = single_harmonic.response_curves(p.replace(xi0=xi, gamma=g), (lo, hi))
            plot_hbm(ax, curves, lambda r: r.Z_over_X0, color, f"γ = {g:g}")
        hbm_axes(ax, r"$Z/X_0$", f"({tag}) $\\xi_0$ = {xi:g}, N = {p.N:g}, $X_0$ = {p.X0:g}")
    fig.tight_layout()
    return fig


def fig6(Omega_range=(0.1, 10.0), p: Params = FIG6_PARAMS):
    """Fig. 6: (a) X/X0 and beta, (b) Z/X0 and theta, gamma = -0.1, xi0 = 0.1, N = 3, X0 = 1;
    the unstable part of the curve (eq. 38) dashed.  Amplitudes from eqs. 23-24 and 27,
    phases from atan2 (eqs. 21-22, 28), unwrapped along the curve (eqs. 26 and 28 as
    printed use atan and lose the quadrant).

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies the curve spans (:func:`zener.hbm.response_curves`).
    p : zener.Params
        The isolator; default :data:`FIG6_PARAMS`.
    """
    plt = pyplot()
    p = check(p)
    curves = single_harmonic.response_curves(p, Omega_range)
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 7.0), sharex=True)
    for col, (amp, ph, name, phname) in enumerate(
        (
            (lambda r: r.X_over_X0, lambda r: np.unwrap(r.beta), r"$X/X_0$", r"$\beta$ (rad)"),
            (lambda r: r.Z_over_X0, lambda r: np.unwrap(r.theta), r"$Z/X_0$", r"$\theta$ (rad)"),
        )
    ):
        plot_hbm(axes[0, col], curves, amp, "tab:blue", "HBM")
        hbm_axes(
            axes[0, col],
            name,
            f"({'ab'[col]}) γ = {p.gamma:g}, $\\xi_0$ = {p.xi0:g}, N = {p.N:g}, $X_0$ = {p.X0:g}",
        )
        plot_hbm(axes[1, col], curves, ph, "tab:blue")
        axes[1, col].set_xscale("log")
        axes[1, col].set_xlabel(r"$\Omega$")
        axes[1, col].set_ylabel(phname)
        axes[1, col].grid(alpha=0.25)
    fig.tight_layout()
    return fig


def fig7(Omega_range=(0.1, 10.0), p: Params = FIG7_PARAMS):
    """Fig. 7: (a) X/X0 (thin, eq. 27) and X1/X0 (thick), (b) Z/X0 (thin, eqs. 23-24) and
    Z1/X0 (thick, eq. 29), same case as Fig. 6.  X1 includes the base term eq. 29 drops
    (see docs/validation.md).

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies the curve spans (:func:`zener.hbm.response_curves`).
    p : zener.Params
        The isolator; default :data:`FIG7_PARAMS` (that of Fig. 6).
    """
    plt = pyplot()
    p = check(p)
    curves = single_harmonic.response_curves(p, Omega_range)
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2))
    for ax, (thin, thick, a, b), tag in zip(
        axes,
        (
            (lambda r: r.X_over_X0, lambda r: r.X1_over_X0, r"$X/X_0$", r"$X_1/X_0$"),
            (lambda r: r.Z_over_X0, lambda r: r.Z1_over_X0, r"$Z/X_0$", r"$Z_1/X_0$"),
        ),
        "ab",
    ):
        plot_hbm(ax, curves, thin, "tab:blue", a, lw_scale=0.6)
        plot_hbm(ax, curves, thick, "tab:orange", b, lw_scale=1.8)
        hbm_axes(
            ax, "transmissibility", f"({tag}) γ = {p.gamma:g}, $\\xi_0$ = {p.xi0:g}, N = {p.N:g}"
        )
    fig.tight_layout()
    return fig
