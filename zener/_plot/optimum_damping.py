"""Figs. 14-17 (Section 6 of the paper): the invariant points, linear (eq. 6) and
nonlinear (eqs. 39-40), the discriminant of eq. 24 (eq. 42) and the optimum damping
(eqs. 41-48).
"""

from __future__ import annotations

import numpy as np

from .._analytic import linear, optimum, single_harmonic
from .._base import checks
from .._base.params import Params, check
from .backend import pyplot
from .drawing import hbm_axes, loglog_labels, mark_invariant, plot_hbm, scan, unstable_key

__all__ = [
    "fig14",
    "fig15",
    "fig16",
    "fig17",
    "FIG14_PARAMS",
    "FIG15_PARAMS",
    "FIG16_PARAMS",
    "FIG17_PARAMS",
    "PAPER_XI0_OPT",
]

# The isolator of each figure (its ``p`` default): the caption's values.  A field the figure
# scans (its keyword of the same name) holds the paper's reference value and is replaced by
# each value of the scan; a field the figure does not use is left at the reference value.
#: Fig. 14: N = 3, linear; xi0 scanned.
FIG14_PARAMS = Params(N=3.0, xi0=0.1)
#: Fig. 15: N = 3, gamma = -0.1, X0 = 1; xi0 scanned.
FIG15_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 16: N = 3, gamma = -0.1, X0 = 1; xi0 scanned.
FIG16_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 17: N = 3, gamma = -0.1, X0 = 1 (xi0 is what eq. 48 chooses).
FIG17_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


def fig14(Omega=None, p: Params = FIG14_PARAMS, xi0=(0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 5.0)):
    """Fig. 14: linear ``|T|`` (eq. 6) for several damping ratios, N = 3; every curve passes
    through the invariant point ``|T_c| = (N+2)/N`` at Omega_c = sqrt(2(N+1)/(N+2)) (red dot,
    Section 6).

    Parameters
    ----------
    Omega : array_like, optional
        Frequency grid; default 1200 log-spaced from 0.1 to 10.
    p : zener.Params
        The isolator (``N`` is used); default :data:`FIG14_PARAMS`.
    xi0 : float or sequence of float
        One curve per damping ratio, in place of ``p.xi0``.
    """
    plt = pyplot()
    p = check(p)
    W = np.geomspace(0.1, 10.0, 1200) if Omega is None else np.asarray(Omega, float)
    xi0 = scan(xi0)
    fig, ax = plt.subplots(figsize=(6.6, 4.8))
    colors = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, len(xi0)))
    for xi, color in zip(xi0, colors):
        ax.plot(W, linear.magnitude(W, p, xi0=xi), color=color, lw=1.2, label=f"$\\xi_0$ = {xi:g}")
    Wc, Tc = linear.invariant_point(p)
    mark_invariant(ax, float(Wc), float(Tc), f"invariant point ({float(Wc):.3f}, {float(Tc):.3f})")
    ax.annotate(
        "increasing $\\xi_0$",
        xy=(1.0, 2.0),
        xytext=(0.25, 8.0),
        arrowprops=dict(arrowstyle="->"),
        fontsize=9,
    )
    loglog_labels(ax, ylabel=r"$|T| = X/X_0$")
    ax.set_title(f"Linear Zener, N = {p.N:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def fig15(Omega_range=(0.1, 10.0), p: Params = FIG15_PARAMS, xi0=None):
    """Fig. 15: relative transmissibility Z/X0 (eqs. 23-24) for xi0 from 1e-3 to 100 (nine
    values), X0 = 1, N = 3, gamma = -0.1; all pass through the nonlinear invariant point
    (red dot, eqs. 39-40 derived from eq. 23; the printed eq. 39 is misprinted,
    docs/validation.md).

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies the curves span (:func:`zener.hbm.response_curves`).
    p : zener.Params
        The isolator; default :data:`FIG15_PARAMS`.
    xi0 : float or sequence of float, optional
        One curve per damping ratio, each ``p.replace(xi0=value)``; default nine
        log-spaced from 1e-3 to 100.
    """
    plt = pyplot()
    p = check(p)
    xi0 = np.geomspace(1e-3, 100.0, 9) if xi0 is None else scan(xi0)
    fig, ax = plt.subplots(figsize=(6.8, 5.0))
    colors = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, len(xi0)))
    for xi, color in zip(xi0, colors):
        plot_hbm(
            ax,
            single_harmonic.response_curves(p.replace(xi0=xi), Omega_range),
            lambda r: r.Z_over_X0,
            color,
            f"$\\xi_0$ = {xi:.3g}",
            lw_scale=0.8,
        )
    Wc, Zc = optimum.invariant_point(p)
    mark_invariant(ax, Wc, Zc / p.X0, f"invariant point ({Wc:.3f}, {Zc / p.X0:.3f})")
    hbm_axes(
        ax,
        r"$Z/X_0$",
        f"γ = {p.gamma:g}, N = {p.N:g}, $X_0$ = {p.X0:g}",
        ylim=(1e-2, 1e2),
        fontsize=7,
        ncol=2,
    )
    fig.tight_layout()
    return fig


def fig16(
    Omega_range=(0.1, 10.0), p: Params = FIG16_PARAMS, xi0=(0.02, 0.05, 0.1, 0.3, 1.0, 3.0, 10.0)
):
    """Fig. 16: (a) relative transmissibility (eqs. 23-24) for several xi0 with red bars
    under the frequency ranges where the discriminant (eq. 42) is positive (three roots,
    jumps); (b) the sign of the discriminant of eq. 24 over (Omega, xi0), with the
    jump-free band of xi0 (between the cusps of eq. 24).

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies of both panels: the curves span it, the discriminant is drawn on
        2000 (a) and 300 (b) log-spaced points across it.
    p : zener.Params
        The isolator; default :data:`FIG16_PARAMS` (``p.xi0`` is not used: panel (b)
        scans it).
    xi0 : float or sequence of float
        The curves of panel (a), each ``p.replace(xi0=value)``.
    """
    plt = pyplot()
    p = check(p)
    W_lo, W_hi = checks.frequency_range(Omega_range)
    xi0 = scan(xi0)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.5, 4.6))
    W = np.geomspace(W_lo, W_hi, 2000)
    colors = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(xi0)))
    for k, (xi, color) in enumerate(zip(xi0, colors)):
        pk = p.replace(xi0=xi)
        plot_hbm(
            ax,
            single_harmonic.response_curves(pk, (W_lo, W_hi)),
            lambda r: r.Z_over_X0,
            color,
            f"$\\xi_0$ = {xi:g}",
            lw_scale=0.8,
        )
        three = single_harmonic.discriminant(W, pk) > 0
        y = 1.3e-2 * 1.25**k
        ax.plot(np.where(three, W, np.nan), np.full_like(W, y), color="red", lw=3)
    ax.plot([], [], color="red", lw=3, label=r"$\Delta > 0$ (eq. 42)")
    hbm_axes(
        ax,
        r"$Z/X_0$",
        f"(a) γ = {p.gamma:g}, N = {p.N:g}, $X_0$ = {p.X0:g}",
        ylim=(1e-2, 1e2),
        fontsize=7,
        ncol=2,
    )

    xi_grid = np.geomspace(1e-2, 1e2, 240)
    W_grid = np.geomspace(W_lo, W_hi, 300)
    sign = optimum.discriminant_map(W_grid, p, xi_grid)  # the damping scanned
    bx.contourf(W_grid, xi_grid, sign, levels=[-1.5, 0.0, 1.5], colors=["#dfe8f5", "#f4a6a6"])
    lo, hi = optimum.jump_free_range(p)  # the cusps of eq. 24, in closed form
    for v in (lo, hi):
        bx.axhline(v, color="k", lw=0.8, ls="--")
    bx.plot([], [], color="#f4a6a6", lw=8, label=r"$\Delta > 0$: three roots")
    bx.plot([], [], color="#dfe8f5", lw=8, label=r"$\Delta < 0$: one root")
    bx.plot([], [], color="k", ls="--", lw=0.8, label=f"jump-free $\\xi_0$ ∈ [{lo:.3g}, {hi:.3g}]")
    bx.set_xscale("log")
    bx.set_yscale("log")
    bx.set_xlabel(r"$\Omega$")
    bx.set_ylabel(r"$\xi_0$")
    bx.set_title("(b) sign of the discriminant of eq. 24")
    bx.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    return fig


#: The paper's optimum for N = 3, gamma = -0.1, X0 = 1 (Section 6); ours differs.
PAPER_XI0_OPT = 0.523


def fig17(Omega_range=(0.2, 4.0), p: Params = FIG17_PARAMS):
    """Fig. 17: relative displacement (eqs. 23-24) at the optimum damping of eq. 48 beside
    its neighbours (half and twice it), N = 3, gamma = -0.1, X0 = 1, with the invariant
    point (eqs. 39-40).  Ours is xi0_opt = 0.456 (the curve whose maximum sits at the
    invariant point); the paper prints 0.523 (:data:`PAPER_XI0_OPT`), drawn for comparison.

    Parameters
    ----------
    Omega_range : (float, float)
        Frequencies the curves span (:func:`zener.hbm.response_curves`).
    p : zener.Params
        The isolator; default :data:`FIG17_PARAMS` (``p.xi0`` is not used: eq. 48
        chooses it).
    """
    plt = pyplot()
    base = check(p)  # xi0 is what eq. 48 chooses
    xi_opt = optimum.optimal_damping(base)
    cases = [
        (0.5 * xi_opt, "tab:blue", 1.0),
        (xi_opt, "k", 2.2),
        (PAPER_XI0_OPT, "tab:orange", 1.0),
        (2.0 * xi_opt, "tab:green", 1.0),
    ]
    fig, ax = plt.subplots(figsize=(6.6, 4.8))
    for xi, color, lw in cases:
        label = f"$\\xi_0$ = {xi:.3f}" + (
            " (optimum, eq. 48)"
            if xi == xi_opt
            else " (paper's optimum)"
            if xi == PAPER_XI0_OPT
            else ""
        )
        plot_hbm(
            ax,
            single_harmonic.response_curves(base.replace(xi0=xi), Omega_range),
            lambda r: r.Z_over_X0,
            color,
            label,
            lw_scale=lw / 1.6,
        )
    Wc, Zc = optimum.invariant_point(base)
    mark_invariant(ax, Wc, Zc / base.X0, f"invariant point ({Wc:.3f}, {Zc / base.X0:.3f})")
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"$Z/X_0$")
    ax.set_title(f"Optimum damping, γ = {base.gamma:g}, N = {base.N:g}, $X_0$ = {base.X0:g}")
    ax.grid(alpha=0.25, which="both")
    unstable_key(ax)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
