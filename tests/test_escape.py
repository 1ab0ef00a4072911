"""Escape thresholds (zener.escape): brackets that the engine confirms, honest flags."""

import math
import threading

import numpy as np
import pytest

import zener
from zener._solvers import engine, ensemble
from zener._studies import escape as study

P = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)  # Fig. 18 (a)


def _sweep_status(Omega, X0):
    return str(zener.sweep([Omega], P.replace(X0=float(X0))).status[0])


def test_threshold_from_rest_brackets_the_sweeps_change_from_ok_to_escaped():
    """At Omega = 0.7 the bracket's ends, swept from rest directly, are ok and escaped."""
    r = zener.escape.threshold(0.7, P, (0.5, 2.0), scan=9, tol=1e-2)
    assert r.status[0] == "ok" and r.interval[0]
    assert _sweep_status(0.7, r.X0_lo[0]) == "ok"
    assert _sweep_status(0.7, r.X0_hi[0]) == "escaped"
    assert r.X0_lo[0] <= r.X0[0] <= r.X0_hi[0]


@pytest.mark.parametrize("gamma", [0.0, 0.02])
def test_no_barrier_without_softening_gives_an_infinite_threshold_without_integrating(
    gamma, monkeypatch
):
    def forbidden(*args, **kwargs):
        raise AssertionError("integrated although gamma >= 0")

    monkeypatch.setattr(engine, "sweep", forbidden)
    monkeypatch.setattr(ensemble, "run_starts", forbidden)
    for phase in (None, "worst"):
        r = zener.escape.threshold([0.8, 1.2], P.replace(gamma=gamma), phase=phase)
        assert np.all(r.status == "no_barrier")
        assert np.all(np.isinf(r.X0)) and np.all(np.isinf(r.X0_lo)) and math.isinf(r.barrier)


@pytest.mark.parametrize("tol", [1e-2, 1e-4])
def test_bracket_width_honours_tol_and_x0_has_only_the_digits_it_supports(tol):
    r = zener.escape.threshold([0.7, 1.2], P, (0.5, 2.0), scan=9, tol=tol)
    assert np.all(r.status == "ok")
    assert np.all(r.X0_hi / r.X0_lo - 1 <= tol)
    assert np.all((r.X0_lo <= r.X0) & (r.X0 <= r.X0_hi))
    for x, d, lo, hi in zip(r.X0, r.digits, r.X0_lo, r.X0_hi):
        assert float(f"{x:.{d}g}") == x  # no digit beyond `digits`
        if d > 1:  # one digit fewer would leave the bracket
            shorter = float(f"{math.sqrt(lo * hi):.{d - 1}g}")
            assert not lo <= shorter <= hi


def test_supported_rounds_to_the_fewest_digits_inside_the_bracket():
    value, digits = study.supported([0.7234, 1.0, 2.0], [0.7241, 1.0, np.inf])
    assert value[0] == pytest.approx(0.724, rel=1e-15) and digits[0] == 3
    assert value[1] == 1.0 and digits[1] == 1
    assert np.isnan(value[2]) and digits[2] == 0


def test_escape_that_is_not_monotone_in_x0_is_flagged_not_an_interval():
    """Fig. 18 (a) at Omega = 1: escaped from rest near X0 = 1, bounded again above it
    (the 9 escaped points of the paper's sweep lie in such a window), escaped again
    further up; a monotone frequency (0.7) is not flagged."""
    r = zener.escape.threshold([0.7, 1.0], P, (0.5, 2.0), scan=61, tol=1e-2)
    assert r.interval[0] and r.alternations[0] == 1
    assert not r.interval[1] and r.alternations[1] >= 3
    # the bounded window above the threshold, found directly by the engine
    above = np.geomspace(r.X0_hi[1], 2.0, 40)
    statuses = np.array([_sweep_status(1.0, x) for x in above])
    assert "ok" in statuses and statuses[0] == "escaped"


def test_single_harmonic_estimate_is_where_the_balance_reaches_the_barrier():
    r = zener.escape.threshold([0.8, 1.2], P, (0.5, 5.0), scan=9, tol=1e-3)
    b = 1 / math.sqrt(-P.gamma)
    assert r.barrier == pytest.approx(b, rel=1e-15)
    for W, x in zip(r.Omega, r.X0_hbm):
        below = np.nanmax(zener.hbm.response([W], P.replace(X0=x * (1 - 2e-3))).Z)
        above = np.nanmax(zener.hbm.response([W], P.replace(X0=x * (1 + 2e-3))).Z)
        assert below < b <= above


def test_worst_phase_threshold_brackets_escape_over_the_phases():
    """At X0_hi the reported phase's rest-plane start escapes; at X0_lo none of the
    phases does; the worst case is at most the phase-0 (rest) threshold."""
    phases, settings = 2, dict(max_periods=60)
    r = zener.escape.threshold(1.2, P, (0.6, 1.5), scan=4, tol=5e-2, phase=phases, **settings)
    assert r.status[0] == "ok" and np.isfinite(r.phase[0])

    def status(X0, ph):
        q = P.replace(X0=float(X0))
        start = ensemble.rest_plane_starts(1.2, q, 0.0, 0.0, ph)
        return str(ensemble.run_starts(1.2, q, start, ph, **settings).status[0])

    assert status(r.X0_hi[0], r.phase[0]) == "escaped"
    assert all(status(r.X0_lo[0], ph) != "escaped" for ph in (0.0, math.pi))


def test_rest_plane_start_at_phase_zero_is_the_engines_rest_start():
    y = ensemble.rest_plane_starts(0.8, P.replace(X0=2.0), 0.0, 0.0)
    np.testing.assert_allclose(y, [[0.0, 0.0, 2.0 * 0.8**2]], rtol=1e-15)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(X0_range=(2.0, 1.0)), "X0_range"),
        (dict(X0_range=(0.5, np.inf)), "X0_range"),
        (dict(X0_range=(np.nan, 1.0)), r"X0_range\[0\]"),
        (dict(X0_range=(0.0, 1.0)), r"X0_range\[0\]"),
        (dict(Omega=[]), "Omega"),
        (dict(Omega=[0.8, -1.0]), "Omega"),
        (dict(tol=0.0), "tol"),
        (dict(tol=2.0), "tol"),
        (dict(scan=1), "scan"),
        (dict(phase="best"), "phase"),
        (dict(phase=0), "phase"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = dict(Omega=[0.8], p=P, X0_range=(0.5, 2.0))
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        zener.escape.threshold(**args)


def test_unknown_setting_is_refused_before_anything_runs():
    with pytest.raises(TypeError, match="max_periods"):
        zener.escape.threshold(0.8, P, max_periods=10)  # a run_starts setting, not sweep's


def test_a_cancel_set_before_the_call_integrates_nothing_and_claims_no_bracket():
    """Set before the call: no sweep takes a step (every scan point "cancelled"), so the
    frequency is "cancelled" and its bracket claims nothing the scan did not show."""
    stop = threading.Event()
    stop.set()
    r = zener.escape.threshold([0.7], P, (0.5, 2.0), scan=5, tol=1e-3, cancel=stop)
    assert r.status[0] == "cancelled"
    assert np.isnan(r.X0_lo[0]) and np.isnan(r.X0_hi[0])


def test_result_tables_carry_the_bracket(tmp_path):
    r = zener.escape.threshold([0.7, 1.2], P, (0.5, 2.0), scan=5, tol=1e-2)
    ds = r.to_xarray()
    np.testing.assert_array_equal(ds["X0_lo"].values, r.X0_lo)
    assert list(ds["status"].values) == list(r.status)
    path = tmp_path / "t.csv"
    r.to_csv(path)
    text = path.read_text()
    assert "barrier=" in text and text.count("\n") == 3 + 1 + 2


def test_threshold_map_brackets_the_grid_and_resumes_from_its_store(tmp_path):
    pytest.importorskip("zarr")
    store = tmp_path / "map.zarr"
    W, xi0, X0 = [0.7, 1.2], [0.1, 0.2], [0.8, 1.0, 1.3, 1.7]
    a = zener.escape.threshold_map(W, xi0, P, X0, store=store, t_end=300.0)
    assert a.attrs["tasks_run"] > 0
    b = zener.escape.threshold_map(W, xi0, P, X0, store=store, t_end=300.0)
    assert b.attrs["tasks_run"] == 0 and b.attrs["tasks_reused"] == a.attrs["tasks"]
    for name in ("X0_lo", "X0_hi", "status"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    # the bracket's ends against the engine directly
    for i, w in enumerate(W):
        for j, x in enumerate(xi0):
            q = P.replace(xi0=x)
            lo, hi = float(a["X0_lo"][i, j]), float(a["X0_hi"][i, j])
            if a["status"].values[i, j] == "ok":
                r = [zener.sweep([w], q.replace(X0=v), t_end=300.0).status[0] for v in (lo, hi)]
                assert list(r) == ["ok", "escaped"]
    assert a["status"].values[0, 0] == "ok"


def test_threshold_map_without_softening_computes_nothing(tmp_path):
    store = tmp_path / "none.zarr"
    ds = zener.escape.threshold_map([0.8], [0.1], P.replace(gamma=0.0), [1.0, 2.0], store=store)
    assert np.all(ds["status"].values == "no_barrier") and not store.exists()


ESCAPE = ["escape", "--N", "3", "--xi0", "0.1", "--gamma", "-0.1", "--no-progress"]


def test_cli_escape_writes_the_thresholds_as_csv_and_netcdf(tmp_path, capsys):
    from zener import cli

    csv, nc = tmp_path / "e.csv", tmp_path / "e.nc"
    args = ["--omega", "0.7,1.2", "--X0-range", "0.5,2", "--scan", "9", "--tol", "0.01"]
    assert cli.main(ESCAPE + args + ["--out", str(csv)]) == 0
    assert "2 frequencies: 2 ok" in capsys.readouterr().out
    rows = [line for line in csv.read_text().splitlines() if not line.startswith("#")]
    assert rows[0].startswith("Omega,X0_lo,X0_hi,X0,") and len(rows) == 3
    assert cli.main(ESCAPE + args + ["--out", str(nc)]) == 0
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(nc) as ds:
        r = zener.escape.threshold([0.7, 1.2], P, (0.5, 2.0), scan=9, tol=0.01)
        np.testing.assert_allclose(ds["X0_hi"].values, r.X0_hi, rtol=1e-12)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--X0-range", "2,1"], "X0_range must be increasing"),
        (["--X0-range", "1"], "--X0-range must be LO,HI"),
        (["--phase", "best"], "--phase must be rest, worst or a count"),
        (["--tol", "0"], "tol must be"),
    ],
)
def test_cli_escape_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, extra, message):
    from zener import cli

    out = tmp_path / "e.csv"
    with pytest.raises(SystemExit) as e:
        cli.main(ESCAPE + ["--omega", "0.8", "--out", str(out)] + extra)
    assert e.value.code == 2 and message in capsys.readouterr().err
    assert not out.exists()
