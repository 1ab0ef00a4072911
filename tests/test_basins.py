"""Attractors, basins and integrity measures (zener.basins): the physics each can get wrong.

Grids are coarse (tens to a few hundred starts) so that the suite stays bearable on any
ensemble runner; the physics checked does not depend on the resolution.
"""
import math

import numpy as np
import pytest

pytest.importorskip("scipy")
xr = pytest.importorskip("xarray")

from scipy.integrate import solve_ivp  # noqa: E402

import zener  # noqa: E402
from zener import basins  # noqa: E402
from zener._solvers import ensemble  # noqa: E402

FIG18A = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


@pytest.fixture(scope="module")
def basin_065():
    """Fig. 18 (a) at Omega = 0.65: two stable orbits and the unstable middle one."""
    return basins.basin(0.65, FIG18A, resolution=(21, 21))


def test_plane_origin_at_phase_zero_is_the_engines_rest_start():
    """x = v = 0 at phase 0: z = z' = 0 and z'' = X0 Omega^2 (eq. 11 with z1 = 0)."""
    p = FIG18A.replace(X0=0.7)
    y = ensemble.rest_plane_starts(0.8, p, 0.0, 0.0)
    np.testing.assert_allclose(y, [[0.0, 0.0, 0.7 * 0.8**2]], rtol=1e-15, atol=0)


def test_linear_isolator_has_one_attractor_the_eq5_steady_state_whose_basin_is_the_plane():
    """gamma = 0: every start of the plane settles onto the one linear steady state, whose
    peak X/X0 is |T| of eq. 5; the plane is all safe (GIM 1) and its integrity factor is
    at least the plane's half-width (1 in the scaled units)."""
    p = FIG18A.replace(gamma=0.0)
    ds = basins.basin(0.8, p, resolution=(9, 9))
    assert np.all(ds["label"].values == 0)
    X = ds.attrs["attractor_X"]
    assert np.size(X) == 1 and np.atleast_1d(ds.attrs["attractor_period"])[0] == 1
    assert abs(float(np.ravel(X)[0]) - abs(zener.linear.transmissibility(0.8, p))) < 1e-6
    m = basins.integrity(ds)
    assert m.gim == 1.0 and m.gim_normalised == 1.0
    assert m.integrity_factor >= 1.0
    assert m.lim[0] > 0.5  # the section point is well inside the (whole-plane) basin


@pytest.mark.parametrize("gamma", [0.0, 0.05])
def test_nothing_escapes_without_a_barrier(gamma):
    """gamma >= 0 has no potential barrier: no start of a wide plane escapes."""
    p = FIG18A.replace(gamma=gamma)
    ds = basins.basin(1.2, p, (-6.0, 6.0), (-6.0, 6.0), resolution=(7, 7), branches=False)
    assert ds.attrs["n_escaped"] == 0
    assert np.all(ds["label"].values >= 0)


def _crossings_by_continuation(W, p):
    """(X, Z, stable) of each orbit of the continued curve at W, refined by shooting,
    ascending in Z: computed here apart from zener.basins."""
    b = zener.periodic.continuation(p, (0.5, 1.0))
    i = np.flatnonzero(np.diff(np.sign(b.Omega - W)) != 0)
    f = ((W - b.Omega[i]) / (b.Omega[i + 1] - b.Omega[i]))[:, None]
    o = zener.periodic.solve(np.full(i.size, W), p, y0=b.y0[i] + f * (b.y0[i + 1] - b.y0[i]))
    assert o.ok.all()
    k = np.argsort(o.Z)
    return o.X[k], o.Z[k], o.stable[k]


def test_fig18a_at_0_65_has_two_stable_attractors_the_upper_and_lower_branches(basin_065):
    """Three coexisting period-1 orbits: the basin finds exactly two attractors, both
    stable, on the lower and upper continuation branches to 1e-6 in peak X; the unstable
    middle orbit is not an attractor."""
    X, Z, stable = _crossings_by_continuation(0.65, FIG18A)
    assert list(stable) == [True, False, True]
    found = np.sort(np.atleast_1d(basin_065.attrs["attractor_X"]))
    assert found.size == 2
    assert np.all(np.atleast_1d(basin_065.attrs["attractor_stable"]) == 1)
    assert np.all(np.atleast_1d(basin_065.attrs["attractor_mu_abs"]) < 1.0)
    np.testing.assert_allclose(found, np.sort([X[0], X[2]]), rtol=0, atol=1e-6)
    assert np.min(np.abs(found - X[1])) > 0.1
    assert sorted(np.atleast_1d(basin_065.attrs["attractor_crossing"])) == [0, 2]


def test_attractor_table_matches_the_branch_set_crossings():
    """attractors(): the period-1 attractors point at the BranchSet crossing whose X
    they match, and each start is counted once."""
    a = basins.attractors(0.65, FIG18A)
    assert len(a) == 2 and set(a.crossing) == {0, 2} and np.all(a.branch == 0)
    np.testing.assert_allclose(a.X, a.branch_X, rtol=0, atol=1e-6)
    c = a.counts()
    assert sum(c.values()) == basins.DEFAULT_GRID**2
    assert a.to_xarray().sizes["attractor"] == 2


def _long_integration(W, p, x, v, periods):
    """Eq. 18 written here apart from the package, all starts as one system, SciPy
    DOP853 at rtol 1e-12; a start is frozen once past the engine's escape bound."""
    a, N, g = p.N / (2 * p.xi0), p.N, p.gamma * p.X0**2
    bound = 2.0 * math.sqrt((N + 1) / -g)

    def f(t, y):
        z, dz, ddz = y[0::3], y[1::3], y[2::3]
        jerk = (-a * ddz - (N + 1 + 3 * g * z * z) * dz - a * (1 + g * z * z) * z
                + W * W * (a * math.cos(W * t) - W * math.sin(W * t)))
        live = np.abs(z) <= bound
        out = np.empty_like(y)
        out[0::3], out[1::3], out[2::3] = (np.where(live, q, 0.0) for q in (dz, ddz, jerk))
        return out

    y0 = np.stack([x, v, -x - g * x**3 + W * W], axis=1).ravel()
    sol = solve_ivp(f, (0.0, periods * 2 * math.pi / W), y0, method="DOP853",
                    rtol=1e-12, atol=1e-12)
    assert sol.status == 0
    end = sol.y[:, -1].reshape(-1, 3)
    return end, np.abs(end[:, 0]) > bound


def test_basin_agrees_with_long_integrations_away_from_its_boundaries(basin_065):
    """200 random starts: the label of the grid cell each lies in equals the outcome of
    an independent 60-period integration (escaped, or the attractor its end state is
    nearest, at the section), wherever that cell and its neighbours share one label."""
    ds = basin_065
    rng = np.random.default_rng(23)
    x, v = rng.uniform(-3, 3, 200), rng.uniform(-3, 3, 200)
    end, escaped = _long_integration(0.65, FIG18A, x, v, 60)
    sx = np.atleast_1d(ds.attrs["section_x"])
    sv = np.atleast_1d(ds.attrs["section_v"])
    owner = np.atleast_1d(ds.attrs["section_label"])
    d = np.hypot(end[:, None, 0] - sx, end[:, None, 1] - sv)
    expected = np.where(escaped, -1, owner[np.argmin(d, axis=1)])
    assert np.all(escaped | (np.min(d, axis=1) < 1e-4))  # every bounded end is on one
    label = ds["label"].values
    xs, vs = ds["x"].values, ds["v"].values
    i, j = np.abs(xs[:, None] - x).argmin(0), np.abs(vs[:, None] - v).argmin(0)
    checked = 0
    for n in range(200):
        around = label[max(i[n] - 1, 0):i[n] + 2, max(j[n] - 1, 0):j[n] + 2]
        if np.all(around == around.flat[0]):
            assert label[i[n], j[n]] == expected[n], (x[n], v[n])
            checked += 1
    assert checked >= 100  # most starts lie away from a boundary at this resolution


def test_rest_cell_matches_a_sweep_from_rest():
    """The cell at x = v = 0 is the engine's rest start: at Omega = 0.8 zener.sweep
    from rest escapes and so does that cell; at 0.65 it settles onto the attractor
    whose peak the sweep's window shows."""
    for W in (0.65, 0.8):
        ds = basins.basin(W, FIG18A, resolution=(3, 3), branches=False)
        rest = int(ds["label"].sel(x=0.0, v=0.0))
        r = zener.sweep(W, FIG18A, method="dop853", rtol=1e-10, atol=1e-10)
        if r.status[0] == "escaped":
            assert rest == basins.LABELS["escaped"]
        else:
            assert rest >= 0
            X = np.atleast_1d(ds.attrs["attractor_X"])[rest]
            assert abs(X - r.X[0]) < 1e-4


def test_an_exhausted_budget_is_unsettled_never_an_attractor():
    """Two periods cannot show a recurrence confirmed over three: every bounded start is
    unsettled (label -2) and no attractor is made of them."""
    ds = basins.basin(0.65, FIG18A, resolution=(5, 5), max_periods=2, branches=False)
    label = ds["label"].values
    assert np.size(ds.attrs["attractor_period"]) == 0
    assert set(np.unique(label)) <= {basins.LABELS["escaped"], basins.LABELS["unsettled"]}
    assert ds.attrs["n_unsettled"] > 0


def _synthetic(label, xs, vs, sections):
    """A basin Dataset of the given labels with attractors' section points (x, v, owner)."""
    sx, sv, owner = (np.array(c, dtype=float) for c in zip(*sections)) if sections else ([],) * 3
    m = int(np.max(owner) + 1) if sections else 0
    return xr.Dataset(
        {"label": (("x", "v"), label)}, coords={"x": xs, "v": vs},
        attrs={"plane": "x,v", "attractor_period": np.ones(m, int), "section_x": sx,
               "section_v": sv, "section_label": np.asarray(owner, int)})


def test_integrity_measures_of_a_half_safe_plane():
    """Left half attractor 0, right half escaped: GIM 1/2; the largest safe disc has
    radius 1/2 of the half-width (the half-square [-1, 0] x [-1, 1]); a section point at
    the left half's centre has that LIM, one on the edge of its basin none."""
    xs = vs = np.linspace(-1.0, 1.0, 201)
    label = np.where(xs[:, None] < 0, 0, -1) * np.ones((1, vs.size), int)
    ds = _synthetic(label, xs, vs, [(-0.5, 0.0, 0), (-0.01, 0.9, 1)])
    ds["label"].values[(np.abs(xs + 0.01) < 1e-9), :] = 1  # a thin basin of attractor 1
    m = basins.integrity(ds)
    assert abs(m.gim - 100 / 201) < 1e-12
    assert abs(m.integrity_factor - 0.5) <= m.cell + 1e-12
    assert abs(m.lim[0] - 0.49) <= m.cell + 1e-12
    assert m.lim[1] <= m.cell + 1e-12
    assert basins.integrity(ds, reference=0.5).gim_normalised == pytest.approx(2 * m.gim)


def test_erosion_is_one_at_small_X0_and_fig18a_erodes_by_X0_1():
    """At small X0 the isolator is linear and the whole (fixed physical) window is safe:
    every measure normalised by the first is 1; at X0 = 1 and Omega = 0.8 most of the
    window around rest escapes (the rest start itself does)."""
    e = basins.erosion(0.8, FIG18A, [0.01, 0.02, 1.0], (-30.0, 30.0), (-30.0, 30.0),
                       resolution=(7, 7))
    np.testing.assert_allclose(e["gim"].values[:2], 1.0, rtol=0, atol=0)
    np.testing.assert_allclose(e["gim_normalised"].values[:2], 1.0, rtol=0, atol=0)
    np.testing.assert_allclose(e["integrity_factor_normalised"].values[:2], 1.0, rtol=1e-12)
    assert e["gim_normalised"].values[2] < 0.5
    assert np.isnan(e["lim"].values[2])  # the rest cell escaped


def test_basin_writes_netcdf_and_csv(tmp_path):
    """The Dataset reads back from netCDF label for label; the CSV has a row per start."""
    ds = basins.basin(0.8, FIG18A.replace(gamma=0.0), resolution=(4, 3), branches=False)
    basins.to_netcdf(ds, tmp_path / "b.nc")
    back = xr.open_dataset(tmp_path / "b.nc")
    np.testing.assert_array_equal(back["label"].values, ds["label"].values)
    assert back.attrs["plane"] == "x,v"
    basins.to_csv(ds, tmp_path / "b.csv")
    rows = [r for r in (tmp_path / "b.csv").read_text().splitlines() if not r.startswith("#")]
    assert rows[0].split(",")[:3] == ["x", "v", "label"] and len(rows) == 1 + 12
    a = basins.attractors(0.8, FIG18A.replace(gamma=0.0), branches=False)
    a.to_csv(tmp_path / "a.csv")
    assert "attractor,period,X" in (tmp_path / "a.csv").read_text()


@pytest.mark.parametrize("kwargs, message", [
    ({"x_range": (1.0, 1.0)}, "x_range must be an increasing pair"),
    ({"v_range": (2.0, -2.0)}, "v_range must be an increasing pair"),
    ({"x_range": (0.0, math.inf)}, "x_range[1] must be finite"),
    ({"v_range": (math.nan, 1.0)}, "v_range[0] must be finite"),
    ({"resolution": 0}, "resolution[0] must be an integer in [2, 1024], got 0"),
    ({"resolution": (10**12, 3)}, "resolution[0] must be an integer in [2, 1024]"),
    ({"resolution": (3, 1.5)}, "resolution[1] must be an integer"),
    ({"plane": ("z", "w")}, "plane must be one of"),
    ({"phase": math.inf}, "phase must be finite"),
])
def test_bad_basin_input_is_a_clear_error(kwargs, message):
    with pytest.raises(ValueError) as e:
        basins.basin(0.8, FIG18A, **kwargs)
    assert message in str(e.value)


def test_bad_erosion_and_integrity_input_is_a_clear_error():
    with pytest.raises(ValueError, match="X0_values must be a non-empty ascending"):
        basins.erosion(0.8, FIG18A, [1.0, 0.5])
    with pytest.raises(ValueError, match="X0_values must be finite and > 0"):
        basins.erosion(0.8, FIG18A, [0.0, 0.5])
    with pytest.raises(ValueError, match="Omega must be > 0"):
        basins.attractors(-1.0, FIG18A)
    ds = _synthetic(np.zeros((3, 3), int), np.arange(3.0), np.arange(3.0), [])
    with pytest.raises(ValueError, match="reference must be > 0"):
        basins.integrity(ds, reference=0.0)


def test_cli_basin_writes_each_format_and_prints_the_attractors(tmp_path, capsys):
    """zener basin: the CSV of basin() row for row, the netCDF and the figure; the
    attractor of the linear isolator and the safe area are printed."""
    from zener import cli
    args = ["basin", "--N", "3", "--xi0", "0.1", "--gamma", "0", "--omega", "0.8",
            "--resolution", "3:4", "--x-range", "-2:2", "--no-progress"]
    for name in ("b.csv", "b.nc", "b.png"):
        assert cli.main(args + ["--out", str(tmp_path / name)]) == 0
    printed = capsys.readouterr().out
    assert "attractor 0: period 1" in printed and "safe area (GIM) 1 of the plane" in printed
    rows = [r for r in (tmp_path / "b.csv").read_text().splitlines() if not r.startswith("#")]
    assert len(rows) == 1 + 12
    assert xr.open_dataset(tmp_path / "b.nc")["label"].shape == (3, 4)
    assert (tmp_path / "b.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("extra, message", [
    (["--resolution", "0"], "resolution[0] must be an integer in [2, 1024], got 0"),
    (["--resolution", "1000000000000"], "resolution[0] must be an integer in [2, 1024]"),
    (["--x-range", "1:1"], "x_range must be an increasing pair"),
    (["--v-range", "0:inf"], "v_range[1] must be finite"),
    (["--x-range", "1"], "--x-range must be LOW:HIGH"),
])
def test_cli_basin_bad_input_exits_2_with_a_message(tmp_path, capsys, extra, message):
    from zener import cli
    with pytest.raises(SystemExit) as e:
        cli.main(["basin", "--N", "3", "--xi0", "0.1", "--omega", "0.8", "--no-progress",
                  "--out", str(tmp_path / "b.csv"), *extra])
    assert e.value.code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "b.csv").exists()


def test_basin_and_erosion_figures_draw_their_data():
    """The basin figure: one image, a marker per section point; the erosion figure: the
    three normalised measures against X0."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from zener import figures
    ds = basins.basin(0.65, FIG18A, resolution=(9, 9), branches=False)
    fig = figures.figure("basin", data=ds)
    try:
        ax = fig.axes[0]
        assert len(ax.get_images()) == 1
        marked = [line for line in ax.get_lines() if len(line.get_xdata())]
        assert sum(len(line.get_xdata()) for line in marked) == np.size(ds.attrs["section_x"])
    finally:
        plt.close(fig)
    e = basins.erosion(0.8, FIG18A, [0.01, 1.0], (-30.0, 30.0), (-30.0, 30.0), resolution=(5, 5))
    fig = figures.figure("erosion", data=e)
    try:
        lines = fig.axes[0].get_lines()
        assert len(lines) == 3
        np.testing.assert_array_equal(lines[0].get_ydata(), e["gim_normalised"].values)
    finally:
        plt.close(fig)


def test_half_period_symmetry_maps_the_attractors_at_phase_pi_onto_minus_those_at_0():
    """Eq. 18 is invariant under (z, tau) -> (-z, tau + T/2): the symmetric orbits of
    Fig. 18 (a) at 0.65 cross the section at phase pi at minus their section points at
    phase 0 (identified, though not refined by shooting, which starts at tau = 0)."""
    a0 = basins.attractors(0.65, FIG18A, branches=False)
    api = basins.attractors(0.65, FIG18A, phase=math.pi, branches=False)
    assert len(a0) == len(api) == 2
    assert np.all(np.isnan(api.X)) and not api.refined.any()
    for y in a0.points[:, 0]:
        d = np.max(np.abs(api.points[:, 0] + y) / (1.0, 0.65, 0.65**2), axis=1)
        assert d.min() < 1e-4


def test_absolute_plane_is_the_relative_plane_shifted_by_the_base_motion():
    """x_abs = x + cos(phase), v_abs = v - Omega sin(phase): both planes give one start."""
    from zener._studies import basins as private
    W, phase = 0.8, 0.7
    x, v = np.array([0.3, -1.0]), np.array([0.5, 2.0])
    rel = private.plane_starts(W, FIG18A, ("x", "v"), x, v, phase)
    ab = private.plane_starts(W, FIG18A, ("x_abs", "v_abs"), x + math.cos(phase),
                              v - W * math.sin(phase), phase)
    np.testing.assert_allclose(ab, rel, rtol=0, atol=1e-14)
    np.testing.assert_allclose(private.to_plane(W, FIG18A, ("x_abs", "v_abs"), ab, phase),
                               np.stack([x + math.cos(phase), v - W * math.sin(phase)], 1),
                               rtol=0, atol=1e-14)


def test_a_set_cancel_event_leaves_every_start_cancelled_not_an_attractor():
    """cancel (a threading.Event) stops the work: the starts not finished are labelled
    cancelled (-4), and an erosion stops before its next X0 (NaN there)."""
    import threading
    cancel = threading.Event()
    cancel.set()
    ds = basins.basin(0.65, FIG18A, resolution=(4, 4), cancel=cancel, branches=False)
    assert np.all(ds["label"].values == basins.LABELS["cancelled"])
    assert ds.attrs["n_cancelled"] == 16 and np.size(ds.attrs["attractor_period"]) == 0
    e = basins.erosion(0.65, FIG18A, [0.5, 1.0], resolution=(3, 3), cancel=cancel)
    assert np.all(np.isnan(e["gim"].values))
