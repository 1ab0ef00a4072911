"""Results that travel: to_pandas and to_xarray carry every field, the parameters and the
settings; the Dataset goes to netCDF and back; zener --version; the declared license."""
import importlib.metadata
import sys
from pathlib import Path

import numpy as np
import pytest

import zener
from zener import cli, design, hb, periodic

xr = pytest.importorskip("xarray")
pd = pytest.importorskip("pandas")
P = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def results():
    return {"sweep": zener.sweep([0.5, 1.0, 2.0], P, t_end=100.0),
            "orbits": periodic.solve([0.5, 2.0], P),
            "branch": hb.continuation(P, (0.5, 1.0), H=5),
            "fold": design.fold_curve(P, "xi0", (0.05, 0.2), (0.1, 10.0), H=5)}


def test_a_sweep_is_a_frame_and_a_dataset_over_omega(results, tmp_path):
    r = results["sweep"]
    df, ds = r.to_pandas(), r.to_xarray()
    assert df.index.name == "Omega" and np.array_equal(df.index, r.Omega)
    for name in ("X", "Z", "X_h1", "beta_h1", "periods", "settling", "t_settled", "steps"):
        np.testing.assert_array_equal(df[name], getattr(r, name))
        np.testing.assert_array_equal(ds[name].values, getattr(r, name))
    assert list(df["status"]) == list(r.status) and list(ds["method"].values) == list(r.method)
    assert df.attrs["xi0"] == ds.attrs["xi0"] == P.xi0
    assert ds.attrs["setting_t_end"] == 100.0 and ds.attrs["setting_method"] == "rkf45"
    path = tmp_path / "sweep.nc"
    ds.to_netcdf(path)
    back = xr.open_dataset(path)
    np.testing.assert_array_equal(back["X"].values, r.X)
    assert back.attrs["gamma"] == P.gamma
    back.close()


def test_orbits_keep_harmonics_multipliers_and_start(results, tmp_path):
    o = results["orbits"]
    df, ds = o.to_pandas(), o.to_xarray()
    assert ds["X_h"].dims == ("Omega", "harmonic") and list(ds["harmonic"].values) == [1, 2, 3, 4, 5]
    np.testing.assert_array_equal(ds["mu_re"].values + 1j * ds["mu_im"].values, o.multipliers)
    np.testing.assert_array_equal(df["mu1"], o.multipliers[:, 0])
    np.testing.assert_array_equal(df[["y0_z", "y0_dz", "y0_ddz"]].values, o.y0)
    np.testing.assert_array_equal(df["X_h3"], o.X_h[:, 2])
    ds.to_netcdf(tmp_path / "orbits.nc")  # complex split, so netCDF takes it


def _netcdf_engine():
    for module, engine in (("netCDF4", "netcdf4"), ("scipy", "scipy")):
        try:
            __import__(module)
            return engine
        except ImportError:
            pass
    pytest.skip("neither netCDF4 nor scipy is installed")


def test_bool_settings_survive_the_netcdf_round_trip(results, tmp_path):
    """netCDF has no bool: on eb55359 to_xarray's False (full_basis, y0_given) came back
    from the file as the int8 0.  As the strings "True"/"False" (like None's "None") the
    Dataset and the file agree, value and type."""
    engine = _netcdf_engine()
    for key in ("orbits", "branch"):
        ds = results[key].to_xarray()
        flags = {k: v for k, v in ds.attrs.items()
                 if k in ("setting_full_basis", "setting_y0_given")}
        assert flags and set(flags.values()) == {"False"}, ds.attrs
        path = tmp_path / f"{key}.nc"
        ds.to_netcdf(path, engine=engine)
        with xr.open_dataset(path, engine=engine) as back:
            for name, value in ds.attrs.items():
                assert type(back.attrs[name]) is type(value) or not isinstance(value, str), name
                assert back.attrs[name] == value, name
    assert results["branch"].to_pandas().attrs["setting_full_basis"] is False  # unchanged


def test_a_branch_is_over_its_points_with_status_specials_and_coefficients(results):
    for key in ("branch", "fold"):
        b = results[key]
        df, ds = b.to_pandas(), b.to_xarray()
        assert df.index.name == "point" and len(df) == len(b.Omega)
        np.testing.assert_array_equal(ds["Omega"].values, b.Omega)  # not monotonic: a variable
        np.testing.assert_array_equal(ds["coefficients"].values, b.coefficients)
        np.testing.assert_array_equal(df["stable"], b.stable)
        assert ds.attrs["status"] == b.status
        assert ds.attrs["special"].count("\n") + 1 == len(b.special.kind)
    fc = results["fold"]
    np.testing.assert_array_equal(fc.to_pandas()["xi0"], fc.q)
    assert fc.to_xarray().attrs["parameter"] == "xi0"


def test_without_pandas_the_error_says_what_to_install(results, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"zener\[tables\]"):
        results["sweep"].to_pandas()


def test_version_is_the_installed_one(capsys):
    assert zener.__version__ == importlib.metadata.version("zener")
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out == f"zener {zener.__version__}\n"


def test_the_declared_license_is_gsl_s():
    """The extension links GSL (GPL-3.0-or-later): the package declares that license and
    ships its text."""
    assert importlib.metadata.metadata("zener")["License"] == "GPL-3.0-or-later"
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert "GNU GENERAL PUBLIC LICENSE" in text[:200] and "Version 3, 29 June 2007" in text[:300]
