"""The explorer's picture as a file (its PNG and SVG export): the page's two response
plots and its design strip, drawn by matplotlib from the same
:class:`zener._studies.explorer.Curves` the page shows."""

from __future__ import annotations

import math

import numpy as np

from .._studies.explorer import OPEN_BAND_END
from .backend import pyplot
from .drawing import LINEAR_STYLE, STABLE_STYLE, UNSTABLE_STYLE, loglog_labels

__all__ = ["draw", "close", "COLORS"]

#: The page's colours (zener._app.explorer.COLORS draws with the same).
COLORS = {"linear": "#666666", "single": "#1f77b4", "multi": "#d62728"}


def _response(ax, c, which: str, verified) -> None:
    for key, r in (
        ("linear", c.linear),
        ("single", c.single_harmonic),
        ("multi", c.multi_harmonic),
    ):
        if r is None:
            continue
        lines = getattr(r, which)
        lw = LINEAR_STYLE["lw"] if key == "linear" else STABLE_STYLE["lw"]
        ax.plot(lines.Omega_stable, lines.Y_stable, color=COLORS[key], lw=lw, ls="-", label=r.label)
        if np.isfinite(lines.Y_unstable).any():
            ax.plot(
                lines.Omega_unstable,
                lines.Y_unstable,
                color=COLORS[key],
                lw=UNSTABLE_STYLE["lw"],
                ls=UNSTABLE_STYLE["ls"],
            )
        if key != "linear" and len(r.fold_Omega):
            ax.plot(
                r.fold_Omega,
                getattr(r, f"fold_{which}"),
                ls="none",
                marker="x" if key == "single" else "o",
                mfc="none",
                color=COLORS[key],
                label=f"folds ({'single' if key == 'single' else 'multi'}-harmonic)",
            )
    if verified is not None:
        status = np.asarray(verified.status)
        ok = status == "ok"
        ax.plot(
            verified.Omega[ok],
            np.asarray(getattr(verified, which))[ok],
            "o",
            color="k",
            ms=3.5,
            label="engine sweep (method auto)",
        )
        esc = status == "escaped"
        if esc.any():
            top = ax.get_ylim()[1]
            ax.plot(
                verified.Omega[esc],
                np.full(int(esc.sum()), top),
                "v",
                color="#ff7f0e",
                clip_on=False,
                label="escaped",
            )
    loglog_labels(ax, ylabel=f"{which}/X0")
    ax.set_xlim(c.inputs.Omega_min, c.inputs.Omega_max)


def draw(c, answers=None, verified=None):
    """A matplotlib Figure of the explorer's state: X/X0 and Z/X0 against Omega (dashed
    unstable, folds marked, verified points), and, given ``answers``, the jump-free band
    and optimum of xi0 with the current xi0 marked."""
    plt = pyplot()
    fig = plt.figure(figsize=(11, 6.2), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=[3, 1])
    ax_X, ax_Z = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    _response(ax_X, c, "X", verified)
    _response(ax_Z, c, "Z", verified)
    ax_X.legend(fontsize=7, loc="lower left")
    x = c.inputs
    fig.suptitle(
        f"N = {x.N:g}, xi0 = {x.xi0:g}, gamma = {x.gamma:g}, X0 = {x.X0:g}; dashed: unstable",
        fontsize=10,
    )
    ax = fig.add_subplot(grid[1, :])
    if answers is not None:
        bands = [answers.band("single_harmonic"), answers.band("exact")]
        for y, (lo, hi) in enumerate(bands):
            if math.isfinite(lo):
                ax.plot(
                    [lo, hi if math.isfinite(hi) else OPEN_BAND_END],
                    [y, y],
                    lw=10,
                    color="#9ecae1",
                    solid_capstyle="butt",
                )
        for o in (answers.optimum_X, answers.optimum_Z):
            if o is not None:
                ax.plot([o.xi0], [2], "D", color="#2ca02c")
                ax.annotate(o.objective, (o.xi0, 2), textcoords="offset points", xytext=(6, -4))
        ax.set_yticks(
            [0, 1, 2], ["jump-free, single-harmonic", f"jump-free, H = {answers.H}", "optimum"]
        )
    ax.axvline(x.xi0, color="#d62728", lw=1.5, label=f"xi0 = {x.xi0:g}")
    ax.set_xscale("log")
    ax.set_xlabel("xi0")
    ax.set_ylim(-0.6, 2.6)
    ax.legend(fontsize=7, loc="upper right")
    return fig


def close(fig) -> None:
    """Free a figure from :func:`draw`."""
    pyplot().close(fig)
