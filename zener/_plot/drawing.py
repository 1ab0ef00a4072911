"""What the figures of every section share: the line styles and the drawing helpers.

Log-log axes (:func:`loglog_labels`), curves solid where stable and dashed where not
(:func:`plot_stability`, eq. 38), harmonic-balance curves traced through their folds
(:func:`plot_hbm`, :func:`hbm_axes`), the dashes' legend key and the invariant-point marker.
Drawing only: the data come from the caller.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "LINEAR_STYLE",
    "STABLE_STYLE",
    "UNSTABLE_STYLE",
    "INVARIANT_STYLE",
    "scan",
    "loglog_labels",
    "plot_stability",
    "unstable_key",
    "plot_hbm",
    "mark_invariant",
    "hbm_axes",
]

LINEAR_STYLE = dict(color="0.35", lw=0.9, label="linear Zener (eq. 6)")
STABLE_STYLE = dict(lw=1.6, ls="-")
UNSTABLE_STYLE = dict(lw=1.4, ls="--")
INVARIANT_STYLE = dict(marker="o", color="red", ms=7, ls="none", zorder=5)


def scan(values):
    """The values of a scan keyword (a number or a sequence of numbers), as floats."""
    return [float(v) for v in np.ravel(np.asarray(values, dtype=float))]


def loglog_labels(ax, xlabel=r"$\Omega$", ylabel=None):
    """Log-log axes with their labels and a light grid."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.25)


def plot_stability(ax, x, y, stable, color, label=None, lw_scale=1.0, legend=True):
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


def unstable_key(ax):
    """One legend entry explaining the dashes."""
    ax.plot([], [], color="0.3", ls="--", lw=1.2, label="dashed: unstable (eq. 38)")


def plot_hbm(ax, curves, y, color, label=None, lw_scale=1.0, x=None):
    """Draw ``y(r)`` against ``x(r)`` (default Omega) for each traced curve, one legend entry."""
    for i, r in enumerate(curves):
        plot_stability(
            ax,
            r.Omega if x is None else x(r),
            y(r),
            r.stable,
            color,
            label,
            lw_scale,
            legend=(i == 0),
        )


def mark_invariant(ax, Omega_c, Y_c, text):
    """The invariant point ``(Omega_c, Y_c)`` as a red dot, with its legend entry."""
    ax.plot([Omega_c], [Y_c], **INVARIANT_STYLE, label=text)


def hbm_axes(ax, ylabel, title, ylim=None, fontsize=8, **legend):
    """Finish log-log axes of HBM curves: labels, limits, title, the dashes' key, legend."""
    loglog_labels(ax, ylabel=ylabel)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_title(title)
    unstable_key(ax)
    ax.legend(fontsize=fontsize, **legend)
