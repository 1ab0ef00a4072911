"""SweepResult.unsettled: an ok point whose window still holds the transient is flagged,
counted by the summary, printed by the CLI and carried by every export (issue 22, part 7)."""
import numpy as np
import pytest

import zener
from zener import cli, engine, periodic

# Lightly damped hardening isolator of issue 22: the sweep from rest has not settled in 600
# units at Omega = 5 (slowest Floquet multiplier 0.9875 a period).
LIGHT = zener.Params(N=3.0, xi0=0.01, gamma=0.05, X0=1.0)
FIG18A = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


@pytest.fixture(scope="module")
def light():
    return zener.sweep([0.1, 5.0], LIGHT)


def test_point_still_in_its_transient_is_flagged_and_is_off_the_periodic_orbit(light):
    orbit = periodic.solve([5.0], LIGHT, branch="lower")
    assert orbit.ok.all() and abs(orbit.multipliers[0, 0]) > 0.98  # the slow decay
    assert light.status[1] == "ok" and light.unsettled[1]
    # kept, not NaN: the honest peak of the motion integrated, which is not the orbit's
    assert np.isfinite(light.X[1]) and light.Z[1] / orbit.Z[0] - 1 > 1e-3
    assert light.X[1] / orbit.X[0] - 1 > 10 * engine.UNSETTLED


def test_settled_point_is_not_flagged_and_agrees_with_the_periodic_orbit():
    r = zener.sweep([2.0], FIG18A)
    orbit = periodic.solve([2.0], FIG18A, branch="lower")
    assert r.ok.all() and not r.unsettled.any()
    np.testing.assert_allclose(r.X, orbit.X, rtol=engine.UNSETTLED / 100)


def test_window_of_too_few_periods_is_not_judged(light):
    # at Omega = 0.1 the window holds 0.95 periods: the halves' peaks are different phases
    assert light.periods[0] < engine.UNSETTLED_PERIODS
    assert light.settling[0] * light.X[0] / light.Z[0] > engine.UNSETTLED
    assert light.status[0] == "ok" and not light.unsettled[0]


def test_settling_of_z_below_resonance_weighs_x_over_z():
    # Omega = 0.2466 (2.35 periods in the window): the transient is 4e-5 of X but 1.3e-3
    # of Z, 16 times smaller than X there; settling alone (on x) would pass it
    r = zener.sweep([0.2466], LIGHT)
    orbit = periodic.solve([0.2466], LIGHT)
    assert r.settling[0] < engine.UNSETTLED < r.settling[0] * r.X[0] / r.Z[0]
    assert r.unsettled[0] and abs(r.Z[0] / orbit.Z[0] - 1) > 5 * engine.UNSETTLED


def test_failed_points_are_not_counted_as_unsettled():
    r = zener.sweep([0.5, 0.9], FIG18A, t_end=200.0)
    assert list(r.status) == ["ok", "escaped"] and not r.unsettled.any()


def test_summary_counts_the_unsettled_points_and_says_what_to_do(light):
    text = light.summary()
    assert "2 ok (1 unsettled)" in text
    line = [a for a in light.advice() if a.startswith("unsettled (1):")]
    assert len(line) == 1 and all(w in line[0] for w in ("t_end", "settle=", "zener.periodic"))
    assert not any(a.startswith("unsettled") for a in zener.sweep([2.0], FIG18A).advice())


def test_cli_sweep_prints_the_advice_and_writes_the_flag(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert cli.main(["sweep", "--N", "3", "--xi0", "0.01", "--gamma", "0.05", "--X0", "1",
                     "--omega", "2,5", "--no-progress", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "2 ok (1 unsettled)" in printed or "2 ok (2 unsettled)" in printed
    assert "unsettled (" in printed and "zener.periodic" in printed
    assert "unsettled at Omega = " in printed and "5" in printed.split("unsettled at")[1]
    rows = [r for r in out.read_text().splitlines() if not r.startswith("#")]
    assert rows[0].split(",")[-1] == "unsettled"
    assert rows[2].split(",")[-1] == "1"


def test_exports_carry_the_flag(light, tmp_path):
    pytest.importorskip("pandas")
    pytest.importorskip("xarray")
    np.testing.assert_array_equal(light.to_pandas()["unsettled"].values, light.unsettled)
    ds = light.to_xarray()
    assert ds["unsettled"].dtype == bool
    np.testing.assert_array_equal(ds["unsettled"].values, light.unsettled)
    light.to_csv(tmp_path / "s.csv")
    lines = (tmp_path / "s.csv").read_text().splitlines()
    header = next(i for i, l in enumerate(lines) if l.startswith("Omega,"))
    col = lines[header].split(",").index("unsettled")
    assert [int(l.split(",")[col]) for l in lines[header + 1:]] == [0, 1]


def test_grid_dataset_derives_the_flag_and_its_store_resumes_unchanged(tmp_path):
    pytest.importorskip("zarr")
    pytest.importorskip("xarray")
    from zener._studies import grid as grid_module

    assert "unsettled" not in grid_module._point_fields()  # not stored: same fingerprint
    store = str(tmp_path / "g.zarr")
    first = grid_module.grid([0.5, 5.0], N=3, xi0=[0.01, 0.1], gamma=0.05, store=store)
    again = grid_module.grid([0.5, 5.0], N=3, xi0=[0.01, 0.1], gamma=0.05, store=store)
    assert again.attrs["tasks_reused"] == again.attrs["tasks"] > 0
    flags = first.unsettled.sel(N=3.0, gamma=0.05, X0=1.0)
    assert flags.sel(xi0=0.01).values.all() and not flags.sel(xi0=0.1).values.any()
    np.testing.assert_array_equal(again.unsettled.values, first.unsettled.values)


def test_cli_sweep_help_explains_the_unsettled_column(capsys):
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "unsettled = 1 where the point is ok" in text and "--settle" in text
