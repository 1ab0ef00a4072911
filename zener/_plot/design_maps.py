""":func:`figdesign`: the design maps from the converged orbit beside single-harmonic
balance (:mod:`zener.design`).
"""

from __future__ import annotations

import numpy as np

from .._base.params import Params, check
from .._studies import design
from .backend import pyplot
from .drawing import scan

__all__ = ["figdesign", "FIGDESIGN_PARAMS"]

#: The design maps: N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1 (gamma and X0 scanned).
FIGDESIGN_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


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
            [design.jump_map(p.replace(gamma=g), "X0", X0, H) for g in scan(gamma)],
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
