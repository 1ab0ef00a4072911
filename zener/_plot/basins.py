"""The basin of attraction and the erosion profile of the softening isolator.

Drawing only: the basins and the integrity measures come from :mod:`zener.basins`.
"""

from __future__ import annotations

import numpy as np

from .._base.params import Params, check
from .._studies import basins
from .backend import pyplot

__all__ = [
    "figbasin",
    "figerosion",
    "draw_basin",
    "FIGBASIN_PARAMS",
    "FIGEROSION_PARAMS",
    "FIGBASIN_OMEGA",
    "FIGEROSION_X0",
    "ESCAPED_COLOR",
    "UNSETTLED_COLOR",
    "FAILED_COLOR",
]

#: Fig. 18 (a)'s isolator: N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1.
FIGBASIN_PARAMS = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
FIGEROSION_PARAMS = FIGBASIN_PARAMS
#: Where the rest start escapes although a bounded orbit exists (issue 23).
FIGBASIN_OMEGA = 0.8
#: The erosion profile's base amplitudes, up to Fig. 18 (a)'s X0 = 1 and a little beyond.
FIGEROSION_X0 = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2)
ESCAPED_COLOR = "0.85"
UNSETTLED_COLOR = "black"
FAILED_COLOR = "tab:red"
#: Colours of the attractors' basins, in order of the attractors (ascending X).
ATTRACTOR_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")


def draw_basin(ds, ax=None):
    """Draw a basin Dataset (:func:`zener.basins.basin`) on ``ax`` (a new figure if None):
    one colour per attractor, escaped light grey, unsettled black, failed red; the
    attractors' section points marked.  Returns the Axes."""
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    plt = pyplot()
    if ax is None:
        ax = plt.subplots(figsize=(6.4, 5.6))[1]
    xname, vname = str(ds.attrs["plane"]).split(",")
    label = np.asarray(ds["label"].transpose(vname, xname))
    periods = np.atleast_1d(ds.attrs["attractor_period"])
    X = np.atleast_1d(ds.attrs["attractor_X"])
    m = periods.size
    special = [
        (basins.LABELS["cancelled"], "0.5", "cancelled"),
        (basins.LABELS["failed"], FAILED_COLOR, "failed"),
        (basins.LABELS["unsettled"], UNSETTLED_COLOR, "unsettled"),
        (basins.LABELS["escaped"], ESCAPED_COLOR, "escaped"),
    ]
    colors = [c for _, c, _ in special] + [
        ATTRACTOR_COLORS[k % len(ATTRACTOR_COLORS)] for k in range(m)
    ]
    xs, vs = ds[xname].values, ds[vname].values
    dx, dv = (xs[-1] - xs[0]) / (xs.size - 1), (vs[-1] - vs[0]) / (vs.size - 1)
    extent = (xs[0] - dx / 2, xs[-1] + dx / 2, vs[0] - dv / 2, vs[-1] + dv / 2)
    ax.imshow(
        label - basins.LABELS["cancelled"],
        origin="lower",
        extent=extent,
        aspect="auto",
        cmap=ListedColormap(colors),
        vmin=-0.5,
        vmax=len(colors) - 0.5,
        interpolation="nearest",
    )
    owner = np.atleast_1d(ds.attrs["section_label"])
    sx, sv = np.atleast_1d(ds.attrs["section_x"]), np.atleast_1d(ds.attrs["section_v"])
    handles = []
    for k in range(m):
        color = ATTRACTOR_COLORS[k % len(ATTRACTOR_COLORS)]
        n = np.count_nonzero(label == k)
        handles.append(
            Patch(color=color, label=f"attractor {k}: period {periods[k]}, X/X0 = {X[k]:.4g} ({n})")
        )
        sel = owner == k
        ax.plot(sx[sel], sv[sel], "o", mfc=color, mec="black", ms=7, mew=1.2, zorder=5)
    for code, color, name in special[::-1]:
        n = np.count_nonzero(label == code)
        if n or name == "escaped":
            handles.append(Patch(facecolor=color, edgecolor="0.5", label=f"{name} ({n})"))
    handles.append(
        Line2D([], [], marker="o", ls="none", mfc="white", mec="black", label="section points")
    )
    ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.9)
    ax.set_xlim(extent[:2])
    ax.set_ylim(extent[2:])
    unit = "relative" if xname == "x" else "absolute"
    ax.set_xlabel(f"initial displacement {xname}/X0 ({unit})")
    ax.set_ylabel(f"initial velocity {vname}/X0 ({unit})")
    ax.set_title(
        f"Ω = {ds.attrs['Omega']:g}, phase {ds.attrs['phase']:g}: N = {ds.attrs['N']:g}, "
        f"ξ0 = {ds.attrs['xi0']:g}, γ = {ds.attrs['gamma']:g}, X0 = {ds.attrs['X0']:g}",
        fontsize=10,
    )
    return ax


def figbasin(
    Omega: float = FIGBASIN_OMEGA,
    p: Params = FIGBASIN_PARAMS,
    resolution=101,
    x_range=basins.DEFAULT_RANGE,
    v_range=basins.DEFAULT_RANGE,
    phase: float = 0.0,
    data=None,
    progress: bool = False,
):
    """The basins of attraction of the rest plane at one frequency.

    Parameters
    ----------
    Omega : float
        Default 0.8, where the rest start of Fig. 18 (a) escapes.
    p : zener.Params
        Default :data:`FIGBASIN_PARAMS` (Fig. 18 (a)).
    resolution : int or pair, optional
        Grid points per axis (default 101: the gallery's, modest).
    x_range, v_range, phase : optional
        As in :func:`zener.basins.basin`.
    data : xarray.Dataset, optional
        A precomputed basin; then the other arguments are not used.
    progress : bool, optional

    Returns
    -------
    matplotlib.figure.Figure

    References
    ----------
    Eqs. 11-12 and 18 of the source paper; Soliman & Thompson 1989 (zener.basins).
    """
    if data is None:
        data = basins.basin(Omega, check(p), x_range, v_range, resolution, phase, progress=progress)
    fig, ax = pyplot().subplots(figsize=(7.0, 6.0))
    draw_basin(data, ax)
    m = basins.integrity(data)
    ax.text(
        0.01,
        0.01,
        f"safe {100 * m.gim:.1f} % (GIM); integrity factor {m.integrity_factor:.3f}; "
        "LIM " + ", ".join(f"{v:.3f}" for v in m.lim),
        transform=ax.transAxes,
        fontsize=7,
        va="bottom",
        bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"),
    )
    fig.tight_layout()
    return fig


def figerosion(
    Omega: float = FIGBASIN_OMEGA,
    p: Params = FIGEROSION_PARAMS,
    X0=FIGEROSION_X0,
    resolution=41,
    window: float = 3.0,
    data=None,
    progress: bool = False,
):
    """The erosion profile: the integrity measures against the base amplitude.

    Parameters
    ----------
    Omega : float
        Default 0.8.
    p : zener.Params
        Default :data:`FIGEROSION_PARAMS` (Fig. 18 (a); its X0 is replaced by each of
        ``X0``).
    X0 : sequence of float, optional
        Base amplitudes (ascending); default :data:`FIGEROSION_X0`, 0.1 to 1.2.
    resolution : int or pair, optional
        Grid points per axis of each basin (default 41).
    window : float, optional
        Half-width of the fixed physical window of starts (``x`` and ``v``), in length
        units: at X0 = 1 it is the basin figure's window (3).
    data : xarray.Dataset, optional
        A precomputed :func:`zener.basins.erosion`.
    progress : bool, optional

    Returns
    -------
    matplotlib.figure.Figure

    References
    ----------
    Thompson 1989; Soliman & Thompson 1989; Lenci & Rega 2011 (zener.basins).
    """
    if data is None:
        X0s = np.asarray(X0, dtype=float)
        r = (-window / X0s[0], window / X0s[0])
        data = basins.erosion(Omega, check(p), X0s, r, r, resolution, progress=progress)
    fig, ax = pyplot().subplots(figsize=(7.0, 4.8))
    X0s = data["X0"].values
    for name, label, style in (
        ("gim_normalised", "GIM: safe area (global)", "o-"),
        ("integrity_factor_normalised", "IF: largest safe disc", "s-"),
        ("lim_normalised", "LIM: disc around the rest start's attractor", "^-"),
    ):
        ax.plot(X0s, data[name].values, style, label=label, ms=4)
    ax.set_xlabel("base amplitude X0")
    ax.set_ylabel("measure / its value at the first X0")
    ax.set_ylim(-0.05, 1.1)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title(
        f"erosion at Ω = {data.attrs['Omega']:g}: N = {data.attrs['N']:g}, "
        f"ξ0 = {data.attrs['xi0']:g}, γ = {data.attrs['gamma']:g}",
        fontsize=10,
    )
    fig.tight_layout()
    return fig
