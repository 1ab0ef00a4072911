"""The paper's figures: each renders headless with its series; Fig. 18's analysis
(zener.compare) holds the physics."""
import inspect

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import zener._studies.compare  # noqa: E402
from zener import Params, cli, compare, figures, hbm  # noqa: E402

FIG18_QUICK = np.geomspace(0.1, 100, 24)

# Legend entries per axes, from what each caption asks to draw ("key" is the one
# entry explaining dashed = unstable, "inv" the invariant point).
EXPECTED_LEGEND = {
    2: [3, 3],                 # two terms of eq. 6 and their sum, per damping
    3: [0],                    # one surface
    4: [2, 2],                 # two backbones per gamma
    5: [4, 4],                 # linear + two gammas + key
    6: [2, 2, 0, 0],           # HBM + key on the magnitudes, phases unlabelled
    7: [3, 3],                 # thin + thick + key
    8: [3, 3],                 # region + response + key
    9: [2],                    # light- and heavy-damping regions
    10: [4], 11: [4],          # four damping values
    12: [6], 13: [6],          # linear + four X0 + key
    14: [8],                   # seven dampings + inv
    15: [11],                  # nine dampings + inv + key
    16: [9, 3],                # seven dampings + Delta bars + key; two signs + band
    17: [6],                   # four dampings + inv + key
    18: [5, 4, 3, 3],          # linear, HBM, settled, escaped (a only), key; diffs: 2 kinds + 2 %
}


def _figure(n):
    return figures.figure(n, Omega=FIG18_QUICK) if n == 18 else figures.figure(n)


@pytest.mark.parametrize("n", sorted(figures.FIGURES))
def test_every_figure_renders_headless_with_its_series(n):
    fig = _figure(n)
    try:
        legends = [len(ax.get_legend().get_texts()) if ax.get_legend() else 0 for ax in fig.axes
                   if ax.get_label() != "<colorbar>"]
        assert legends == EXPECTED_LEGEND[n]
        plotted = [line for ax in fig.axes for line in ax.get_lines() if len(line.get_xdata())]
        assert plotted or n == 3
        for line in plotted:
            y = np.asarray(line.get_ydata(), dtype=float)
            assert np.isfinite(y).any() and not np.isinf(y).any(), line.get_label()
        for ax in fig.axes:
            assert ax.get_xlabel() or ax.name == "3d" or n == 6  # shared x: bottom row labelled
        fig.canvas.draw()
    finally:
        plt.close(fig)


def test_fig18_engine_agrees_with_stable_hbm_above_omega_2():
    """Where HBM is single-valued and Omega > 2, the rkf45 peak is within 2 % of the
    stable HBM branch (HBM drops higher harmonics, so not closer than that by design)."""
    W = np.geomspace(2.0, 100.0, 16)
    for p in compare.FIG18_PARAMS:
        d = compare.fig18_data(p, Omega=W)
        sel = d.single & d.sweep.ok
        assert sel.sum() >= 8  # gamma = 0.01: HBM gains a far branch above Omega ~ 17
        assert np.all(np.abs(d.rel_diff[sel]) < 0.02), (p.gamma, d.rel_diff[sel])


def test_nearest_branch_holds_a_point_against_the_closest_existing_branch():
    """Where HBM has several branches an engine peak is compared with the closest one;
    where there is no branch, or no engine peak, there is nothing to compare (NaN)."""
    branches = np.array([[1.0, 2.0, 3.0], [np.nan, 5.0, np.nan], [np.nan] * 3, [1.0, 2.0, 3.0]])
    got = compare.nearest_branch(branches, [2.6, 1.0, 1.0, np.nan])
    np.testing.assert_array_equal(got, [3.0, 5.0, np.nan, np.nan])


def test_fig18_rel_diff_is_against_the_nearest_stable_branch():
    """Fig. 18's bottom row: the engine peak over the stable HBM branch nearest it, minus 1;
    the unstable middle branch of the jump region is never the reference."""
    W = np.array([0.65, 0.7, 3.0])  # three HBM roots at the first two (gamma = -0.1)
    d = compare.fig18_data(Params(3.0, 0.1, -0.1), Omega=W, t_end=200.0)
    assert list(d.single) == [False, False, True] and d.sweep.ok.all()
    X, hb, stable = d.sweep.X, d.at_sweep.X_over_X0, d.at_sweep.stable
    reference = X / (1.0 + d.rel_diff)
    for i in range(len(W)):
        k = int(np.nanargmin(np.abs(hb[i] - reference[i])))
        assert reference[i] == pytest.approx(hb[i, k], rel=1e-12) and stable[i, k]
        assert abs(X[i] - hb[i, k]) == np.nanmin(np.abs(X[i] - hb[i][stable[i]]))


def test_figures_are_listed_by_number():
    assert figures.FIGURES == {n: getattr(figures, f"fig{n}") for n in range(2, 19)}


#: The module constant each figure's ``p`` defaults to.
DEFAULT_PARAMS = {**{n: f"FIG{n}_PARAMS" for n in range(2, 18)}, 18: "FIG18A_PARAMS",
                  "hb": "FIGHB_PARAMS", "design": "FIGDESIGN_PARAMS",
                  "bifurcation": "FIGBIFURCATION_PARAMS", "basin": "FIGBASIN_PARAMS",
                  "erosion": "FIGEROSION_PARAMS",
                  "escape": "FIGESCAPE_PARAMS", "escapemap": "FIGESCAPEMAP_PARAMS"}


@pytest.mark.parametrize("key", [*figures.FIGURES, *figures.EXTRA_FIGURES])
def test_every_figure_takes_frequencies_then_p(key):
    """The package's one convention: ``Omega`` or ``Omega_range`` first (where the figure
    has a frequency argument), then ``p`` defaulting to the figure's constant; no
    parameter of the isolator as a float argument of its own."""
    fn = {**figures.FIGURES, **figures.EXTRA_FIGURES}[key]
    names = list(inspect.signature(fn).parameters)
    k = names.index("p")
    assert names[:k] in ([], ["Omega"], ["Omega_range"]), names
    default = inspect.signature(fn).parameters["p"].default
    assert isinstance(default, Params) and default is getattr(figures, DEFAULT_PARAMS[key])
    assert not {"N", "gammas", "xi0s", "X0s"} & set(names), names


def _hbm_points(ax):
    """Every (Omega, y) point drawn on ``ax``, duplicates (segment joins) removed."""
    lines = [line.get_xydata() for line in ax.get_lines() if len(line.get_xdata())]
    return np.unique(np.vstack(lines), axis=0)


def _curve_points(p, y):
    curves = hbm.response_curves(p)
    return np.unique(np.vstack([np.column_stack([r.Omega, y(r)]) for r in curves]), axis=0)


def test_fig6_draws_the_hbm_curve_of_the_p_it_is_given():
    """A hardening p (gamma = 0.02, not the caption's -0.1): panel (a) is its curve,
    point for point, and the title says so; ``figure(6, ...)`` forwards ``p``."""
    p = figures.FIG6_PARAMS.replace(gamma=0.02)
    fig = figures.figure(6, p=p)
    try:
        ax = fig.axes[0]  # (a) X/X0
        expected = _curve_points(p, lambda r: r.X_over_X0)
        default = _curve_points(figures.FIG6_PARAMS, lambda r: r.X_over_X0)
        assert expected.shape != default.shape or not np.array_equal(expected, default)
        np.testing.assert_array_equal(_hbm_points(ax), expected)
        assert ax.get_title().startswith("(a) γ = 0.02, $\\xi_0$ = 0.1, N = 3")
    finally:
        plt.close(fig)


def test_a_scan_keyword_takes_one_value_applied_to_p():
    """fig12 with ``X0=0.5`` and another xi0 in ``p``: one HBM family, that of
    ``p.replace(X0=0.5)``, beside the linear curve (legend: linear, X0 = 0.5, key)."""
    p = figures.FIG12_PARAMS.replace(xi0=0.2)
    fig = figures.fig12(p=p, X0=0.5)
    try:
        ax = fig.axes[0]
        assert [t.get_text() for t in ax.get_legend().get_texts()][1] == "$X_0$ = 0.5"
        linear, *hbm_lines, key = ax.get_lines()
        assert not len(key.get_xdata())
        drawn = np.unique(np.vstack([line.get_xydata() for line in hbm_lines]), axis=0)
        np.testing.assert_array_equal(drawn, _curve_points(p.replace(X0=0.5),
                                                           lambda r: r.X_over_X0))
    finally:
        plt.close(fig)


def test_fig18_counts_what_it_cannot_plot():
    """Escaped points are not dropped: they are drawn and counted in the legend."""
    d = compare.fig18_data(Params(3.0, 0.1, -0.1), Omega=[0.5, 0.9, 3.0], t_end=200.0)
    assert list(d.sweep.status) == ["ok", "escaped", "ok"]
    fig = figures.fig18(data=[d])
    try:
        texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert any(t.startswith("escaped (1") for t in texts), texts
    finally:
        plt.close(fig)


def test_fig18_agreement_table_by_band():
    d = compare.fig18_data(Params(3.0, 0.1, 0.01), Omega=FIG18_QUICK)
    rows = compare.fig18_agreement(d)
    assert [r["band"] for r in rows] == list(compare.FIG18_BANDS)
    assert sum(r["n"] for r in rows) >= 15
    for r in rows:
        if r["n"]:
            assert 0 <= r["median"] <= r["worst"]


@pytest.mark.parametrize("ext, magic", [(".png", b"\x89PNG"), (".pdf", b"%PDF"), (".svg", b"<?xml")])
def test_cli_writes_an_image_of_the_requested_format(tmp_path, ext, magic):
    out = tmp_path / f"fig4{ext}"
    assert cli.main(["figure", "4", "--out", str(out)]) == 0
    data = out.read_bytes()
    assert data.startswith(magic) and len(data) > 1000
    assert list(tmp_path.iterdir()) == [out]


def test_cli_rejects_an_unknown_format_and_figure(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["figure", "4", "--out", str(tmp_path / "fig.bmp")])
    assert e.value.code == 2 and "--out must end in" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        cli.main(["figure", "1", "--out", str(tmp_path / "fig.png")])
    assert e.value.code == 2
    assert list(tmp_path.iterdir()) == []


def test_figure_number_is_checked():
    with pytest.raises(ValueError, match="figure must be one of 2-18"):
        figures.figure(19)


def test_fig18_exact_marks_the_folds_that_the_hysteresis_sweeps_bracket():
    """Extended Fig. 18: where both slow sweeps stay bounded, they part ways only between
    the two folds of the exact periodic solution (to within the grid spacing), and the
    figure zooms there.  (Past the upper fold the jump can throw the mass over the
    barrier: such points count as apart too, and are drawn as escaped.)"""
    W = np.linspace(0.5, 0.9, 33)
    d = compare.fig18_data(Params(3.0, 0.1, -0.1), Omega=W, exact=True, t_end=300.0)
    folds = np.sort(d.exact.folds.Omega)
    assert folds.size == 2
    both = d.up.ok & d.down.ok
    apart = W[both & np.isin(W, compare.hysteresis_range(d))]
    step = W[1] - W[0]
    assert apart.size >= 3
    assert folds[0] - step <= apart.min() and apart.max() <= folds[1] + step
    fig = figures.fig18(data=[d])
    try:
        assert len(fig.axes[0].child_axes) == 1  # the zoom on the jump region
        texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert any(t.startswith("folds: Ω = ") for t in texts)
    finally:
        plt.close(fig)


def test_cli_exact_is_for_figure_18_only(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["figure", "4", "--exact", "--out", str(tmp_path / "f.png")])
    assert e.value.code == 2 and "--exact is for figure 18 only" in capsys.readouterr().err


def test_cli_fig18_writes_its_sweeps_as_csv(tmp_path, monkeypatch, capsys):
    """`zener figure 18 --csv PREFIX` (the demo) writes each panel's sweep; a small grid
    stands in for the 200 points."""
    monkeypatch.setattr(zener._studies.compare, "FIG18_OMEGA", np.geomspace(0.5, 20, 6))
    out = tmp_path / "fig18.png"
    assert cli.main(["figure", "18", "--out", str(out), "--csv", str(tmp_path / "sweep"),
                     "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "where HBM is single-valued" in printed
    for g in compare.FIG18_GAMMAS:
        rows = [l for l in (tmp_path / f"sweep_gamma{g:g}.csv").read_text().splitlines()
                if not l.startswith("#")]
        assert len(rows) == 1 + 6 and rows[0].startswith("Omega,")
    assert out.read_bytes().startswith(b"\x89PNG")


def test_fighb_draws_the_convergence_it_is_given():
    """The jump-region curves (H = 1, 3, 5 and shooting, zoomed at the lower fold) and
    the error by H, which falls by orders of magnitude from H = 1 to 15."""
    conv = compare.hb_convergence()
    fig = figures.figure("hb", conv=conv)
    try:
        (ax, ex), (zoom,) = fig.axes, fig.axes[0].child_axes
        assert len(ax.get_legend().get_texts()) == 6 and len(ex.get_legend().get_texts()) == 5
        assert len(zoom.get_lines()) == len(ax.get_lines()) - 1  # all but the legend's key
        for line in ex.get_lines()[:5]:
            y = np.asarray(line.get_ydata())
            np.testing.assert_array_equal(line.get_xdata(), conv.H)
            assert y[-1] < 1e-8 * y[0]
        fig.canvas.draw()
    finally:
        plt.close(fig)
    with pytest.raises(ValueError, match="hb"):
        figures.figure("nope")


def test_figdesign_draws_the_maps_it_is_given():
    """(a) both band ends, exact and single-harmonic, per gamma; (b) their gap in per
    cent; (c) the optimum for Z and X and eq. 48."""
    from zener import design
    base = Params(3.0, 0.1, -0.1, 1.0)
    X0 = np.array([0.5, 1.0, 2.0])
    jumps = [design.jump_map(base.replace(gamma=g), "X0", X0) for g in (-0.05, -0.1)]
    best = design.optimum_map(base, "gamma", [-0.2, 0.0, 0.1])
    fig = figures.figure("design", maps=(jumps, best))
    try:
        ax, bx, cx = fig.axes
        assert len(ax.get_lines()) == 8 and len(bx.get_lines()) == 5  # 4 gaps and zero
        np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(),
                                      jumps[0].columns["xi0_low_exact"])
        gap = 100 * (jumps[1].columns["xi0_high_exact"] / jumps[1].columns["xi0_high_single"] - 1)
        np.testing.assert_allclose(bx.get_lines()[3].get_ydata(), gap, rtol=1e-15)
        assert np.all(np.abs(gap) > 0.1)  # the exact ends are not the single-harmonic ones
        np.testing.assert_array_equal(cx.get_lines()[-1].get_ydata(), best.columns["xi0_Z_paper"])
        fig.canvas.draw()
    finally:
        plt.close(fig)
