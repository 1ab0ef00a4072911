"""The paper's figures 2-18, each from one function returning a matplotlib Figure.

Drawing only: the analysis each figure shows comes from the analytic modules
(linear, hbm, stability, optimum) and, for Fig. 18, from :mod:`zener.compare`.
Every function defaults to the parameters of its figure's caption; where the
caption leaves a value out, the docstring says which was taken and why.  The
functions take the package's one argument convention: the frequencies first
(``Omega``, a grid, or ``Omega_range``, the ``(lo, hi)`` of traced curves), then
``p``, the isolator (a :class:`zener.Params`, default the figure's ``FIG*_PARAMS``),
then the families the panels or curves draw as keywords named by the field they
vary (``xi0=``, ``gamma=``, ``X0=``: a number or a sequence, each value applied as
``p.replace(field=value)``).  Unstable
harmonic-balance branches (eq. 38 negative) are dashed throughout.  Fig. 18 is
the meeting point of the two halves of the project: C-engine dots (eq. 18
integrated by GSL rkf45) on harmonic-balance curves.

References
----------
Figs. 2-18 of the source paper.
"""

from __future__ import annotations

import numpy as np

from .._analytic import linear, optimum, single_harmonic, stability
from .._base import checks
from .._base.params import Params, check
from .._studies import compare, design
from .._studies.compare import FIG18_GAMMAS, Fig18Data
from .backend import pyplot

__all__ = (
    ["FIGURES", "EXTRA_FIGURES", "figure", "fighb", "figdesign"]
    + [f"fig{n}" for n in range(2, 19)]
    + [f"FIG{n}_PARAMS" for n in range(2, 18)]
    + ["FIG18A_PARAMS", "FIGHB_PARAMS", "FIGDESIGN_PARAMS"]
)

LINEAR_STYLE = dict(color="0.35", lw=0.9, label="linear Zener (eq. 6)")
STABLE_STYLE = dict(lw=1.6, ls="-")
UNSTABLE_STYLE = dict(lw=1.4, ls="--")
INVARIANT_STYLE = dict(marker="o", color="red", ms=7, ls="none", zorder=5)

# The isolator of each figure (its ``p`` default): the caption's values.  A field the figure
# scans (its keyword of the same name) holds the paper's reference value and is replaced by
# each value of the scan; a field the figure does not use is left at the reference value.
#: Fig. 2: N = 3, linear; xi0 scanned.
FIG2_PARAMS = Params(N=3.0, xi0=0.1)
#: Fig. 3: N = 3, linear; xi0 is the surface's second axis.
FIG3_PARAMS = Params(N=3.0, xi0=0.1)
#: Fig. 4: N = 3; gamma scanned (the backbones do not depend on xi0 or X0).
FIG4_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1)
#: Fig. 5: N = 3, X0 = 1; xi0 and gamma scanned.
FIG5_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 6: gamma = -0.1, xi0 = 0.1, N = 3, X0 = 1, the paper's reference case.
FIG6_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 7: the case of Fig. 6.
FIG7_PARAMS = FIG6_PARAMS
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
#: Fig. 14: N = 3, linear; xi0 scanned.
FIG14_PARAMS = Params(N=3.0, xi0=0.1)
#: Fig. 15: N = 3, gamma = -0.1, X0 = 1; xi0 scanned.
FIG15_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 16: N = 3, gamma = -0.1, X0 = 1; xi0 scanned.
FIG16_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 17: N = 3, gamma = -0.1, X0 = 1 (xi0 is what eq. 48 chooses).
FIG17_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
#: Fig. 18: N = 3, xi0 = 0.1, X0 = 1; gamma scanned.  The isolator of panel (a),
#: ``zener.compare.FIG18_PARAMS[0]`` (that name holds both panels').
FIG18A_PARAMS = compare.FIG18_PARAMS[0]
#: The multi-harmonic convergence figure: Fig. 18 (a), as :func:`zener.compare.hb_convergence`.
FIGHB_PARAMS = FIG18A_PARAMS
#: The design maps: N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1 (gamma and X0 scanned).
FIGDESIGN_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


def _scan(values):
    """The values of a scan keyword (a number or a sequence of numbers), as floats."""
    return [float(v) for v in np.ravel(np.asarray(values, dtype=float))]


def _loglog_labels(ax, xlabel=r"$\Omega$", ylabel=None):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.25)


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
    xi0 = _scan(xi0)
    fig, axes = plt.subplots(1, len(xi0), figsize=(5.2 * len(xi0), 4.2), squeeze=False)
    for ax, xi, tag in zip(axes[0], xi0, "abcdef"):
        damped, blocked, total = linear.denominator_terms(W, p.replace(xi0=xi))
        ax.plot(W, damped, label=r"$\alpha^2(1-\Omega^2)^2$")
        ax.plot(W, blocked, label=r"$\Omega^2(N+1-\Omega^2)^2$")
        ax.plot(W, total, "k--", lw=1.2, label="denominator of eq. 6")
        _loglog_labels(ax, ylabel="term")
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


# ---------------------------------------------------------------- helpers


def _plot_stability(ax, x, y, stable, color, label=None, lw_scale=1.0, legend=True):
    """A curve drawn solid where stable and dashed where not (one legend entry)."""
    stable = np.asarray(stable, bool)
    edges = np.flatnonzero(np.diff(stable.astype(int))) + 1
    start = 0
    for stop in list(edges) + [len(x)]:
        seg = slice(start, min(stop + 1, len(x)))  # overlap one point: no gaps at the switch
        style = STABLE_STYLE if stable[start] else UNSTABLE_STYLE
        ax.plot(
            x[seg],
            y[seg],
            color=color,
            ls=style["ls"],
            lw=style["lw"] * lw_scale,
            label=label if (legend and start == 0) else None,
        )
        start = stop


def _unstable_key(ax):
    """One legend entry explaining the dashes."""
    ax.plot([], [], color="0.3", ls="--", lw=1.2, label="dashed: unstable (eq. 38)")


def _plot_hbm(ax, curves, y, color, label=None, lw_scale=1.0, x=None):
    """Draw ``y(r)`` against ``x(r)`` (default Omega) for each traced curve, one legend entry."""
    for i, r in enumerate(curves):
        _plot_stability(
            ax,
            r.Omega if x is None else x(r),
            y(r),
            r.stable,
            color,
            label,
            lw_scale,
            legend=(i == 0),
        )


def _mark_invariant(ax, Omega_c, Y_c, text):
    ax.plot([Omega_c], [Y_c], **INVARIANT_STYLE, label=text)


def _hbm_axes(ax, ylabel, title, ylim=None, fontsize=8, **legend):
    """Finish log-log axes of HBM curves: labels, limits, title, the dashes' key, legend."""
    _loglog_labels(ax, ylabel=ylabel)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_title(title)
    _unstable_key(ax)
    ax.legend(fontsize=fontsize, **legend)


# ---------------------------------------------------------------- backbones, responses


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
    gamma = _scan(gamma)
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
    xi0, gamma = _scan(xi0), _scan(gamma)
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
            _plot_hbm(ax, curves, lambda r: r.Z_over_X0, color, f"γ = {g:g}")
        _hbm_axes(ax, r"$Z/X_0$", f"({tag}) $\\xi_0$ = {xi:g}, N = {p.N:g}, $X_0$ = {p.X0:g}")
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
        _plot_hbm(axes[0, col], curves, amp, "tab:blue", "HBM")
        _hbm_axes(
            axes[0, col],
            name,
            f"({'ab'[col]}) γ = {p.gamma:g}, $\\xi_0$ = {p.xi0:g}, N = {p.N:g}, $X_0$ = {p.X0:g}",
        )
        _plot_hbm(axes[1, col], curves, ph, "tab:blue")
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
        _plot_hbm(ax, curves, thin, "tab:blue", a, lw_scale=0.6)
        _plot_hbm(ax, curves, thick, "tab:orange", b, lw_scale=1.8)
        _hbm_axes(
            ax, "transmissibility", f"({tag}) γ = {p.gamma:g}, $\\xi_0$ = {p.xi0:g}, N = {p.N:g}"
        )
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------- stability (Section 5)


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
    gamma = _scan(gamma)
    fig, axes = plt.subplots(1, len(gamma), figsize=(5.4 * len(gamma), 4.4), squeeze=False)
    for ax, g, tag in zip(axes[0], gamma, "ab"):
        pg = p.replace(gamma=g)
        _instability_map(ax, pg, W, U)
        _plot_hbm(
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
        _unstable_key(ax)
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
    xi0s = _scan(xi0s)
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
    X0s = _scan(X0s)
    fig, ax = plt.subplots(figsize=(6.6, 4.8))
    W_lin = np.geomspace(lo, hi, 1000)
    ax.plot(W_lin, linear.magnitude(W_lin, p), **LINEAR_STYLE)
    colors = plt.get_cmap("viridis")(np.linspace(0.1, 0.85, len(X0s)))
    for X0, color in zip(X0s, colors):
        _plot_hbm(
            ax,
            single_harmonic.response_curves(p.replace(X0=X0), (lo, hi)),
            lambda r: r.X_over_X0,
            color,
            f"$X_0$ = {X0:g}",
        )
    _hbm_axes(ax, r"$X/X_0$", f"{tag} $\\xi_0$ = {p.xi0:g}, γ = {p.gamma:g}, N = {p.N:g}")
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


# ------------------------------------------------------- invariant point, optimum (Section 6)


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
    xi0 = _scan(xi0)
    fig, ax = plt.subplots(figsize=(6.6, 4.8))
    colors = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, len(xi0)))
    for xi, color in zip(xi0, colors):
        ax.plot(W, linear.magnitude(W, p, xi0=xi), color=color, lw=1.2, label=f"$\\xi_0$ = {xi:g}")
    Wc, Tc = linear.invariant_point(p)
    _mark_invariant(ax, float(Wc), float(Tc), f"invariant point ({float(Wc):.3f}, {float(Tc):.3f})")
    ax.annotate(
        "increasing $\\xi_0$",
        xy=(1.0, 2.0),
        xytext=(0.25, 8.0),
        arrowprops=dict(arrowstyle="->"),
        fontsize=9,
    )
    _loglog_labels(ax, ylabel=r"$|T| = X/X_0$")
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
    xi0 = np.geomspace(1e-3, 100.0, 9) if xi0 is None else _scan(xi0)
    fig, ax = plt.subplots(figsize=(6.8, 5.0))
    colors = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, len(xi0)))
    for xi, color in zip(xi0, colors):
        _plot_hbm(
            ax,
            single_harmonic.response_curves(p.replace(xi0=xi), Omega_range),
            lambda r: r.Z_over_X0,
            color,
            f"$\\xi_0$ = {xi:.3g}",
            lw_scale=0.8,
        )
    Wc, Zc = optimum.invariant_point(p)
    _mark_invariant(ax, Wc, Zc / p.X0, f"invariant point ({Wc:.3f}, {Zc / p.X0:.3f})")
    _hbm_axes(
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
    xi0 = _scan(xi0)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.5, 4.6))
    W = np.geomspace(W_lo, W_hi, 2000)
    colors = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(xi0)))
    for k, (xi, color) in enumerate(zip(xi0, colors)):
        pk = p.replace(xi0=xi)
        _plot_hbm(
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
    _hbm_axes(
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
        _plot_hbm(
            ax,
            single_harmonic.response_curves(base.replace(xi0=xi), Omega_range),
            lambda r: r.Z_over_X0,
            color,
            label,
            lw_scale=lw / 1.6,
        )
    Wc, Zc = optimum.invariant_point(base)
    _mark_invariant(ax, Wc, Zc / base.X0, f"invariant point ({Wc:.3f}, {Zc / base.X0:.3f})")
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"$Z/X_0$")
    ax.set_title(f"Optimum damping, γ = {base.gamma:g}, N = {base.N:g}, $X_0$ = {base.X0:g}")
    ax.grid(alpha=0.25, which="both")
    _unstable_key(ax)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------- Fig. 18: engine against HBM

#: Markers of engine points that have no amplitude, by status.
_FAILED_MARKERS = {
    "escaped": ("v", "red"),
    "max_steps": ("s", "purple"),
    "failed": ("X", "black"),
    "bad_input": ("D", "gray"),
    "cancelled": ("P", "gray"),
    "no_memory": ("*", "gray"),
}


#: Inset of the extended Fig. 18: this far around the hysteresis region, in Omega.
ZOOM_MARGIN = 1.25


def _fig18_top(ax, data: Fig18Data):
    """Everything of the upper panel: linear, HBM, engine points (and the exact variant)."""
    p, r = data.params, data.sweep
    W_lin = np.geomspace(r.Omega.min(), r.Omega.max(), 1500)
    ax.plot(W_lin, linear.magnitude(W_lin, p), **LINEAR_STYLE)
    _plot_hbm(ax, data.curves, lambda c: c.X_over_X0, "tab:blue", "HBM (eq. 27)", lw_scale=1.3)
    ok_settled = data.settled
    ok_unsettled = r.ok & ~data.settled
    ax.plot(
        r.Omega[ok_settled],
        r.X[ok_settled],
        "o",
        ms=2.6,
        color="k",
        alpha=0.8,
        label=f"rkf45, settled ({ok_settled.sum()})",
    )
    if ok_unsettled.any():
        ax.plot(
            r.Omega[ok_unsettled],
            r.X[ok_unsettled],
            "o",
            ms=4.5,
            mfc="none",
            color="tab:orange",
            label=f"rkf45, not settled ({ok_unsettled.sum()})",
        )
    strip = ax.get_xaxis_transform()  # x in data, y in axes fraction
    for status, (marker, color) in _FAILED_MARKERS.items():
        sel = r.status == status
        if sel.any():
            where = f"Ω {r.Omega[sel].min():.3g}–{r.Omega[sel].max():.3g}"
            ax.plot(
                r.Omega[sel],
                np.full(sel.sum(), 0.96),
                marker,
                color=color,
                ms=5,
                ls="none",
                transform=strip,
                label=f"{status} ({sel.sum()}, {where})",
            )
    b, up, down = data.exact, data.up, data.down
    if b is not None and up is not None and down is not None:  # fig18_data(..., exact=True)
        _plot_stability(
            ax, b.Omega, b.X, b.stable, "tab:green", "exact periodic (shooting)", lw_scale=0.9
        )
        folds = b.folds
        if len(folds.Omega):
            ax.plot(
                folds.Omega,
                folds.X,
                "D",
                color="tab:green",
                ms=5,
                label="folds: Ω = " + ", ".join(f"{w:.4g}" for w in folds.Omega),
            )
        apart = np.isin(up.Omega, compare.hysteresis_range(data))
        for sw, marker, color, name in (
            (up, "^", "tab:purple", "up"),
            (down, "v", "tab:brown", "down"),
        ):
            sel = apart & sw.ok
            if sel.any():
                ax.plot(
                    sw.Omega[sel],
                    sw.X[sel],
                    marker,
                    mfc="none",
                    color=color,
                    ms=6,
                    label=f"sweep {name}, where up ≠ down ({sel.sum()})",
                )
    _loglog_labels(ax, ylabel=r"$X/X_0$")


def _fig18_zoom(ax, data: Fig18Data):
    """Inset over the jump region (extended figure), when there is one."""
    b = data.exact
    if b is None:
        return
    region = np.concatenate([compare.hysteresis_range(data), b.folds.Omega])
    if region.size == 0:
        return
    lo, hi = region.min() / ZOOM_MARGIN, region.max() * ZOOM_MARGIN
    ins = ax.inset_axes([0.56, 0.50, 0.42, 0.46])
    _fig18_top(ins, data)
    near = (b.Omega >= lo) & (b.Omega <= hi)
    ys = b.X[near]
    ins.set_xscale("linear")
    ins.set_yscale("linear")
    ins.set_xlim(lo, hi)
    ins.set_ylim(ys.min() / 1.15, ys.max() * 1.15)  # > 0: the zoom box lives on log axes
    ins.set_xlabel("")
    ins.set_ylabel("")
    ins.tick_params(labelsize=6)
    ax.indicate_inset_zoom(ins, edgecolor="0.4")


def _fig18_panel(ax, dx, data: Fig18Data, tag: str):
    p, r = data.params, data.sweep
    _fig18_top(ax, data)
    ax.set_title(f"({tag}) γ = {p.gamma:g}, N = {p.N:g}, $\\xi_0$ = {p.xi0:g}, $X_0$ = {p.X0:g}")
    _unstable_key(ax)
    ax.legend(fontsize=7, loc="lower left")
    if data.exact is not None:
        _fig18_zoom(ax, data)

    d = np.abs(data.rel_diff)
    one = data.single & np.isfinite(d)
    many = ~data.single & np.isfinite(d)
    dx.plot(
        r.Omega[one],
        np.maximum(d[one], 1e-16),
        "o",
        ms=3,
        color="k",
        label="|rkf45 / HBM − 1|, HBM single-valued",
    )
    if many.any():
        dx.plot(
            r.Omega[many],
            np.maximum(d[many], 1e-16),
            "o",
            ms=4,
            mfc="none",
            color="tab:red",
            label="|rkf45 / HBM − 1|, HBM multi-valued (nearest stable branch)",
        )
    if data.exact is not None:
        gap = compare.exact_hbm_gap(data)
        dx.plot(
            data.exact.Omega,
            np.maximum(gap, 1e-16),
            color="tab:green",
            lw=1.0,
            label="|HBM / exact − 1| (nearest branch)",
        )
    dx.axhline(0.02, color="0.5", ls=":", lw=1, label="2 %")
    dx.axvline(compare.FIG18_AGREEMENT_OMEGA, color="0.7", lw=0.8)
    _loglog_labels(dx, ylabel="relative difference")
    dx.legend(fontsize=7, loc="upper right")


def fig18(
    Omega=None,
    p: Params = FIG18A_PARAMS,
    gamma=FIG18_GAMMAS,
    progress: bool = False,
    data=None,
    exact: bool = False,
    **sweep_options,
):
    """Fig. 18: absolute transmissibility by numerical integration (dots, eq. 18) and HBM
    (lines, eq. 27).

    Top row: X/X0 over Omega = 0.1-100 (log-log), N = 3, (a) gamma = -0.1, (b) gamma =
    0.01; C-engine points (rkf45, 600 time units, last 10 %) on the HBM curve (stable
    solid, unstable dashed, eq. 38) and the linear Zener curve (eq. 6).  Points that
    escaped or did not settle are drawn distinctly and counted in the legend.  Bottom
    row: the relative difference between engine and HBM where both exist.

    Parameters
    ----------
    Omega : array_like, optional
        Frequencies of the sweeps; default ``zener.compare.FIG18_OMEGA``.
    p : zener.Params
        The isolator; default :data:`FIG18A_PARAMS` (``xi0`` and ``X0`` are not in the
        caption: 0.1 and 1, the paper's reference case).
    gamma : float or sequence of float
        One column per cubic stiffness ratio, each ``p.replace(gamma=value)``; default
        ``zener.compare.FIG18_GAMMAS``.
    progress : bool
        Progress bar for each sweep.
    data : sequence of zener.compare.Fig18Data, optional
        Precomputed panels (from :func:`zener.compare.fig18_data`); then nothing is
        integrated and ``Omega``, ``p``, ``gamma`` and the sweep options are not used.
    exact : bool
        The extended figure: also the exact periodic solution by shooting and
        continuation (stable solid, unstable dashed, folds marked), the up and down
        hysteresis sweeps where they differ, and in the bottom row the gap between
        HBM and the exact solution.
    **sweep_options
        Passed to :func:`zener.sweep`.
    """
    plt = pyplot()
    if data is None:
        p = check(p)
        data = [
            compare.fig18_data(
                p.replace(gamma=g), Omega=Omega, progress=progress, exact=exact, **sweep_options
            )
            for g in _scan(gamma)
        ]
    fig, axes = plt.subplots(
        2,
        len(data),
        figsize=(6.2 * len(data), 8.0),
        squeeze=False,
        gridspec_kw=dict(height_ratios=(2.2, 1.0)),
        sharex="col",
    )
    for k, d in enumerate(data):
        _fig18_panel(axes[0, k], axes[1, k], d, "abcd"[k])
    axes[1, 0].set_xlabel(r"$\Omega$")
    fig.tight_layout()
    return fig


def fighb(
    Omega_range=compare.HB_CONVERGENCE_RANGE, p: Params = FIGHB_PARAMS, H_shown=(1, 3, 5), conv=None
):
    """Multi-harmonic balance converging to the exact orbit in the jump region of Fig. 18 (a).

    Left: X/X0 over the jump region by harmonic balance with ``H_shown`` harmonics
    and by shooting (stable solid, unstable dashed, folds marked).  ``H = 1`` is drawn
    from the closed form (:func:`zener.hbm.response_curves`) with the paper's
    stability, eq. 38: the Floquet multipliers of the variational equations along a
    one-harmonic orbit do not cross +1 at its folds (see :mod:`zener.hb`).  Right: the
    relative error against shooting by ``H`` (:func:`zener.compare.hb_convergence`):
    both fold frequencies, the worst peak X and Z over the three branches at
    Omega = 0.63, 0.66, 0.70, and the largest multiplier.

    Parameters
    ----------
    Omega_range : (float, float)
        The range of the continued curves, holding both folds (the left panel shows
        Omega = 0.55-0.8, the jump region of Fig. 18 (a)); default
        ``zener.compare.HB_CONVERGENCE_RANGE``.
    p : zener.Params
        The isolator; default :data:`FIGHB_PARAMS` (Fig. 18 (a)).
    H_shown : sequence of int
        The curves drawn on the left (each in ``conv.H``).
    conv : zener.compare.HBConvergence, optional
        Precomputed; default :func:`zener.compare.hb_convergence` of ``p`` over
        ``Omega_range``.  When given, its own ``params`` are drawn and ``p`` is not used.
    """
    plt = pyplot()
    c = compare.hb_convergence(check(p), Omega_range=Omega_range) if conv is None else conv
    fig, (ax, ex) = plt.subplots(1, 2, figsize=(12.0, 5.6))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    e = c.exact
    zoom = ax.inset_axes([0.62, 0.05, 0.36, 0.3])  # around the exact lower fold
    closed_form = single_harmonic.response_curves(c.params, Omega_range)
    for axis in (ax, zoom):
        for k, h in enumerate(H_shown):
            color = colors[k % len(colors)]
            if h == 1:  # the paper's curve and its own stability verdict, eq. 38
                _plot_hbm(
                    axis,
                    closed_form,
                    lambda r: r.X_over_X0,
                    color,
                    "H = 1: eqs. 19-29, stability eq. 38" if axis is ax else None,
                )
            else:
                b = c.curves[list(c.H).index(h)]
                _plot_stability(
                    axis, b.Omega, b.X, b.stable, color, f"H = {h}" if axis is ax else None
                )
            folds = c.curves[list(c.H).index(h)].folds
            axis.plot(folds.Omega, folds.X, "o", ms=4, color=color)
        _plot_stability(
            axis,
            e.Omega,
            e.X,
            e.stable,
            "k",
            "exact (shooting)" if axis is ax else None,
            lw_scale=0.8,
        )
        axis.plot(
            e.folds.Omega,
            e.folds.X,
            "D",
            color="k",
            ms=5,
            label=("exact folds: Ω = " + ", ".join(f"{w:.5f}" for w in e.folds.Omega))
            if axis is ax
            else None,
        )
    W_fold, X_fold = e.folds.Omega[1], e.folds.X[1]
    zoom.set_xlim(W_fold - 0.004, W_fold + 0.008)
    zoom.set_ylim(X_fold - 0.12, X_fold + 0.08)
    zoom.tick_params(labelsize=7)
    zoom.xaxis.set_major_locator(plt.MaxNLocator(3))
    zoom.grid(True, alpha=0.25)
    ax.indicate_inset_zoom(zoom, edgecolor="0.5")
    ax.plot([], [], color="0.3", ls="--", lw=1.2, label="dashed: unstable")
    ax.set_xlim(0.55, 0.8)
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"$X/X_0$")
    ax.set_title(
        f"(a) jump region, N = {c.params.N:g}, ξ0 = {c.params.xi0:g}, γ = {c.params.gamma:g}",
        fontsize=10,
    )
    ax.grid(True, alpha=0.25)
    ax.legend(fontsize=8, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    tiny = np.finfo(float).eps

    def worst(a, ref):
        return np.nanmax(np.abs(a / ref - 1.0).reshape(len(c.H), -1), axis=1)

    series = [
        (
            np.abs(c.folds[:, k] / c.folds_exact[k] - 1),
            style,
            f"fold Ω = {c.folds_exact[k]:.4f} (end of the {side} branch)",
        )
        for k, style, side in ((0, "s-", "lower"), (1, "v-", "upper"))
    ]
    series += [
        (worst(c.X, c.X_exact), "o-", "peak X, worst of 3 branches × 3 Ω"),
        (worst(c.Z, c.Z_exact), "^-", "peak Z, likewise"),
        (worst(c.mu, c.mu_exact), "x-", "largest |μ|, likewise"),
    ]
    for y, style, label in series:
        ex.semilogy(c.H, np.maximum(y, tiny), style, label=label)
    ex.axhline(tiny, color="0.6", lw=0.8, ls=":")
    ex.set_xticks(c.H)
    ex.set_xlabel("highest harmonic H")
    ex.set_ylabel("relative error against shooting")
    ex.set_title("(b) convergence in H (floored at machine epsilon)", fontsize=10)
    ex.grid(True, which="both", alpha=0.25)
    ex.legend(fontsize=8, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    fig.tight_layout()
    return fig


def figdesign(
    p: Params = FIGDESIGN_PARAMS,
    gamma=(-0.05, -0.1, -0.2),
    X0=None,
    optimum_gamma=None,
    H: int = 9,
    maps=None,
):
    """Design maps from the converged orbit beside single-harmonic balance.

    (a) The jump-free band of damping against the base amplitude X0 for each gamma:
    below its lower end the response jumps near the first resonance, above its upper
    end near ``sqrt(N + 1)`` (:func:`zener.design.jump_map`; exact: the cusps of the
    fold curves of the balance with ``H`` harmonics, solid; single-harmonic: the
    closed form, dashed).  (b) How far the exact ends lie from the single-harmonic
    ones.  (c) The optimum damping for the peak of relative Z and of absolute X
    against gamma at ``p.X0`` = 1 (:func:`zener.design.optimum_map`), with the paper's
    eq. 48 for Z (single-harmonic: eqs. 23-24 and their cusps; exact: eq. 18).
    No frequency argument: the maps are over damping, gamma and X0.

    Parameters
    ----------
    p : zener.Params
        The isolator (``N``, and ``X0`` for panel (c)); default :data:`FIGDESIGN_PARAMS`.
    gamma : float or sequence of float
        The families of panels (a) and (b), one per cubic stiffness ratio, each
        ``p.replace(gamma=value)``.
    X0 : array_like, optional
        The base amplitudes of panels (a) and (b) (their x axis); default 15 log-spaced
        from 0.2 to 3.
    optimum_gamma : array_like, optional
        The cubic stiffness ratios of panel (c) (its x axis); default 21 from -0.3 to 0.2.
    H : int
        Harmonics of the exact balance.
    maps : (list of DesignMap, DesignMap), optional
        Precomputed jump maps (one per gamma) and the optimum map; then nothing is
        computed and ``p``, ``gamma``, ``X0``, ``optimum_gamma`` and ``H`` are not used.
    """
    plt = pyplot()
    if maps is None:
        p = check(p)
        X0 = np.geomspace(0.2, 3.0, 15) if X0 is None else np.asarray(X0)
        if optimum_gamma is None:
            optimum_gamma = np.linspace(-0.3, 0.2, 21)
        maps = (
            [design.jump_map(p.replace(gamma=g), "X0", X0, H) for g in _scan(gamma)],
            design.optimum_map(p, "gamma", np.asarray(optimum_gamma), H),
        )
    jumps, best = maps
    q = best.params  # the isolator the maps are of
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(16.0, 5.0))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for m, color in zip(jumps, colors):
        g = m.params.gamma
        for end in ("low", "high"):
            ax.loglog(
                m.values,
                m.columns[f"xi0_{end}_exact"],
                "-",
                color=color,
                label=f"γ = {g:g}, exact (H = {m.H})" if end == "low" else None,
            )
            ax.loglog(
                m.values,
                m.columns[f"xi0_{end}_single"],
                "--",
                color=color,
                lw=1.0,
                label=f"γ = {g:g}, single-harmonic" if end == "low" else None,
            )
            shift = 100.0 * (m.columns[f"xi0_{end}_exact"] / m.columns[f"xi0_{end}_single"] - 1)
            bx.semilogx(
                m.values,
                shift,
                "o-" if end == "low" else "s--",
                color=color,
                ms=3,
                label=f"γ = {g:g}, {'lower' if end == 'low' else 'upper'} end",
            )
    for axis in (ax, bx):
        axis.xaxis.set_major_formatter(plt.matplotlib.ticker.FormatStrFormatter("%g"))
        axis.xaxis.set_minor_formatter(plt.matplotlib.ticker.NullFormatter())
        axis.set_xticks([0.2, 0.5, 1.0, 2.0, 3.0])
    ax.text(0.05, 0.06, "jumps near the first resonance", transform=ax.transAxes, fontsize=8)
    ax.text(0.05, 0.93, r"jumps near $\sqrt{N+1}$", transform=ax.transAxes, fontsize=8)
    ax.set_xlabel(r"$X_0$")
    ax.set_ylabel(r"critical $\xi_0$ (the band between is jump-free)")
    ax.set_title(f"(a) jump-free band of damping, N = {q.N:g}", fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7)
    bx.axhline(0.0, color="0.5", lw=0.8)
    bx.set_xlabel(r"$X_0$")
    bx.set_ylabel("exact / single-harmonic - 1 (%)")
    bx.set_title("(b) where the exact band ends lie", fontsize=10)
    bx.grid(True, which="both", alpha=0.25)
    bx.legend(fontsize=7)
    for obj, color in zip(("Z", "X"), colors[3:]):
        cx.plot(
            best.values,
            best.columns[f"xi0_{obj}_exact"],
            "-",
            color=color,
            label=f"min peak {obj}: exact (H = {best.H})",
        )
        cx.plot(
            best.values,
            best.columns[f"xi0_{obj}_single"],
            "--",
            color=color,
            lw=1.0,
            label=f"min peak {obj}: single-harmonic",
        )
    cx.plot(best.values, best.columns["xi0_Z_paper"], "k.", ms=5, label="eq. 48 (the paper, Z)")
    cx.set_xlabel(f"$\\gamma$ ($X_0$ = {q.X0:g})")
    cx.set_ylabel(r"optimum $\xi_0$")
    cx.set_title(f"(c) optimum damping, N = {q.N:g}", fontsize=10)
    cx.grid(True, alpha=0.25)
    cx.legend(fontsize=7)
    fig.tight_layout()
    return fig


#: Every figure of the paper by number.
FIGURES = {
    2: fig2,
    3: fig3,
    4: fig4,
    5: fig5,
    6: fig6,
    7: fig7,
    8: fig8,
    9: fig9,
    10: fig10,
    11: fig11,
    12: fig12,
    13: fig13,
    14: fig14,
    15: fig15,
    16: fig16,
    17: fig17,
    18: fig18,
}
#: Figures beyond the paper's, by name.
EXTRA_FIGURES = {"hb": fighb, "design": figdesign}


def figure(n, **kwargs):
    """Figure ``n`` of the paper (2-18), or one of :data:`EXTRA_FIGURES` by name.

    The equations each figure draws are named by its function (:data:`FIGURES`).

    Parameters
    ----------
    n : int or str
        2-18, or ``"hb"`` (:func:`fighb`) or ``"design"`` (:func:`figdesign`).
    **kwargs
        Passed to the figure's function (``Omega`` or ``Omega_range``, ``p``, its scans
        such as ``xi0=``, ``gamma=``, ``X0=``); none: the paper's figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if n in EXTRA_FIGURES:
        return EXTRA_FIGURES[n](**kwargs)
    if n not in FIGURES:
        raise ValueError(
            f"figure must be one of {min(FIGURES)}-{max(FIGURES)} or "
            f"{', '.join(EXTRA_FIGURES)}, got {n!r}"
        )
    return FIGURES[n](**kwargs)
