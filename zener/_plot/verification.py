"""Fig. 18 (Section 7 of the paper) and :func:`fighb`: the verification figures.

Fig. 18 is the meeting point of the two halves of the project: C-engine dots (eq. 18
integrated by GSL rkf45) on harmonic-balance curves (:mod:`zener.compare`);
:func:`fighb` shows multi-harmonic balance converging to the exact orbit by shooting.
"""

from __future__ import annotations

import numpy as np

from .._analytic import linear, single_harmonic
from .._base.params import Params, check
from .._studies import compare
from .._studies.compare import FIG18_GAMMAS, Fig18Data
from .backend import pyplot
from .drawing import LINEAR_STYLE, loglog_labels, plot_hbm, plot_stability, scan, unstable_key

__all__ = ["fig18", "fighb", "FIG18A_PARAMS", "FIGHB_PARAMS", "ZOOM_MARGIN"]

#: Fig. 18: N = 3, xi0 = 0.1, X0 = 1; gamma scanned.  The isolator of panel (a),
#: ``zener.compare.FIG18_PARAMS[0]`` (that name holds both panels').
FIG18A_PARAMS = compare.FIG18_PARAMS[0]
#: The multi-harmonic convergence figure: Fig. 18 (a), as :func:`zener.compare.hb_convergence`.
FIGHB_PARAMS = FIG18A_PARAMS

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
    plot_hbm(ax, data.curves, lambda c: c.X_over_X0, "tab:blue", "HBM (eq. 27)", lw_scale=1.3)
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
        plot_stability(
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
    loglog_labels(ax, ylabel=r"$X/X_0$")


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
    unstable_key(ax)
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
    loglog_labels(dx, ylabel="relative difference")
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
            for g in scan(gamma)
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
                plot_hbm(
                    axis,
                    closed_form,
                    lambda r: r.X_over_X0,
                    color,
                    "H = 1: eqs. 19-29, stability eq. 38" if axis is ax else None,
                )
            else:
                b = c.curves[list(c.H).index(h)]
                plot_stability(
                    axis, b.Omega, b.X, b.stable, color, f"H = {h}" if axis is ax else None
                )
            folds = c.curves[list(c.H).index(h)].folds
            axis.plot(folds.Omega, folds.X, "o", ms=4, color=color)
        plot_stability(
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
