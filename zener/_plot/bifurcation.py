"""The bifurcation diagram: every branch of a :class:`zener.periodic.BranchSet`.

Drawing only: the branches come from :func:`zener.periodic.branches` (shooting) or
:func:`zener.hb.branches` (multi-harmonic balance).
"""

from __future__ import annotations

import numpy as np

from .._base.params import Params, check
from .._solvers import harmonic_balance, shooting
from .backend import pyplot
from .drawing import loglog_labels, plot_stability

__all__ = ["figbifurcation", "draw", "FIGBIFURCATION_PARAMS", "SPECIAL_MARKERS"]

#: The figure's isolator: softening at X0 = 1.5 (issue 22), with folds, pitchforks and
#: period doublings in Omega = 0.2-5.
FIGBIFURCATION_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.5)
#: Marker and colour of each kind of special point.
SPECIAL_MARKERS = {
    "fold": ("D", "black"),
    "pitchfork": ("^", "tab:red"),
    "period_doubling": ("s", "tab:purple"),
    "neimark_sacker": ("*", "tab:green"),
    "turn": ("o", "0.4"),
    "cusp": ("P", "0.4"),
}


def draw(bs, ax=None, y: str = "Z"):
    """Draw a BranchSet on ``ax`` (a new figure if None): ``y`` over X0 (``"Z"`` or
    ``"X"``) against Omega, log axes, each branch in its colour (stable solid, unstable
    dashed), special points marked by kind, one legend entry each.  Returns the Axes."""
    if y not in ("Z", "X"):
        raise ValueError(f"y must be 'Z' or 'X', got {y!r}")
    plt = pyplot()
    if ax is None:
        ax = plt.subplots(figsize=(7.5, 5.2))[1]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    # a mirror image has its image's peaks: named in its image's entry, not drawn over it
    images = {o.parent[0]: k for k, o in enumerate(bs.origins) if o.source == "mirror"}
    for k, (b, o) in enumerate(zip(bs.branches, bs.origins)):
        if o.source == "mirror":
            continue
        label = f"branch {k}: {o}"
        if k in images:
            label += f" (and branch {images[k]}, its mirror image)"
        if b.settings.get("period", 1) == 2:
            label += ", period 2T"
        plot_stability(ax, b.Omega, getattr(b, y), b.stable, colors[k % len(colors)], label)
    sp = bs.special
    for kind, (marker, color) in SPECIAL_MARKERS.items():
        m = sp.kind == kind
        if m.any():
            ax.plot(
                sp.Omega[m],
                getattr(sp, y)[m],
                marker,
                color=color,
                ms=6,
                ls="none",
                zorder=5,
                label=f"{kind.replace('_', ' ')} ({np.count_nonzero(m)})",
            )
    ax.plot([], [], color="0.3", ls="--", lw=1.2, label="dashed: unstable (Floquet)")
    loglog_labels(ax, ylabel=f"${y}/X_0$")
    from matplotlib.ticker import FuncFormatter, LogLocator

    # a range of a decade or two: plain labels at 1, 2, 5 of each decade, not 10^k
    ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(FuncFormatter(lambda v, _: ""))
    p = bs.params
    ax.set_title(
        f"{len(bs.branches)} branch(es): N = {p.N:g}, ξ0 = {p.xi0:g}, γ = {p.gamma:g}, "
        f"X0 = {p.X0:g}",
        fontsize=10,
    )
    ax.legend(fontsize=7, loc="best")
    return ax


def figbifurcation(
    Omega_range=(0.2, 5.0), p: Params = FIGBIFURCATION_PARAMS, solver: str = "periodic", bs=None
):
    """The bifurcation diagram of every branch in ``Omega_range``: Z/X0, and on the right
    the branches switched onto at pitchforks and period doublings close up (X/X0 where
    there are none).

    Parameters
    ----------
    Omega_range : (float, float)
        Range of the branches; default 0.2-5.
    p : zener.Params
        The isolator; default :data:`FIGBIFURCATION_PARAMS` (N = 3, xi0 = 0.1,
        gamma = -0.1, X0 = 1.5).
    solver : {"periodic", "hb"}
        Shooting (:func:`zener.periodic.branches`, ``switch_depth=2``: the asymmetric
        pairs and their period-2 branches too) or harmonic balance
        (:func:`zener.hb.branches`, H = 9).
    bs : BranchSet, optional
        Precomputed; then ``Omega_range``, ``p`` and ``solver`` are not used.

    Returns
    -------
    matplotlib.figure.Figure

    References
    ----------
    Eqs. 18 and 21-24 (the starts) of the source paper.
    """
    if bs is None:
        if solver not in ("periodic", "hb"):
            raise ValueError(f"solver must be 'periodic' or 'hb', got {solver!r}")
        if solver == "periodic":  # the period-2 branches too
            bs = shooting.branches(check(p), Omega_range, switch_depth=2)
        else:
            bs = harmonic_balance.branches(check(p), Omega_range)
    plt = pyplot()
    fig, (az, ax) = plt.subplots(1, 2, figsize=(12.5, 6.4))
    draw(bs, az, "Z")
    switched = [
        b
        for b, o in zip(bs.branches, bs.origins)
        if o.source != "cubic" and o.source not in ("rest_sweep", "sweep_up", "sweep_down")
    ]
    if switched:  # the right panel: where the switched branches live, close up
        draw(bs, ax, "Z")
        W = np.concatenate([b.Omega for b in switched])
        Z = np.concatenate([b.Z for b in switched])
        ax.set_xlim(W.min() / 1.05, W.max() * 1.05)
        ax.set_ylim(Z.min() / 1.1, Z.max() * 1.05)
        ax.set_title("the branches born at pitchforks and period doublings, close up", fontsize=10)
        from matplotlib.ticker import FuncFormatter

        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    else:
        draw(bs, ax, "X")
    # one legend for both, below them (the branches' origins are long)
    handles, labels = az.get_legend_handles_labels()
    for a in (az, ax):
        a.get_legend().remove()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    return fig
