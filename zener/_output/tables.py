"""Results as a pandas DataFrame or an xarray Dataset (the optional extra ``tables``).

One mixin, :class:`Tables`, gives :class:`zener.SweepResult`,
:class:`zener.periodic.PeriodicResult` and :class:`zener.periodic.Branch` (and the
classes built on them) ``to_pandas()`` and ``to_xarray()``.  Each class says what it
holds through ``_frame()``: the dimension, its coordinate values, the per-point
columns, and the per-point arrays with a second dimension (harmonics, multipliers,
...).  The parameters, the settings, the wall time (and a branch's status) become
attributes, so the table records how it was computed.
"""

from __future__ import annotations

import numpy as np

#: Second dimensions of the per-point arrays: name -> (dimension, its coordinate values
#: or None, the DataFrame's column names for its entries).
SECOND_DIMS = {
    "X_h": ("harmonic", np.arange(1, 6), lambda n: [f"X_h{k}" for k in range(1, n + 1)]),
    "Z_h": ("harmonic", np.arange(1, 6), lambda n: [f"Z_h{k}" for k in range(1, n + 1)]),
    "multipliers": ("multiplier", np.arange(3), lambda n: [f"mu{k}" for k in range(1, n + 1)]),
    "y0": ("component", np.array(["z", "dz", "ddz"]), lambda n: ["y0_z", "y0_dz", "y0_ddz"]),
    "coefficients": ("coefficient", None, lambda n: [f"c{k}" for k in range(n)]),
}


def _require(module: str):
    try:
        return __import__(module)
    except ImportError:
        raise ImportError(f"{module} is needed for this (pip install 'zener[tables]')") from None


def attributes(result) -> dict:
    """The parameters, settings and wall time as attributes a netCDF file can hold
    (numbers and strings; anything else as its repr)."""
    p = result.params
    out = {
        "N": p.N,
        "xi0": p.xi0,
        "gamma": p.gamma,
        "X0": p.X0,
        "wall_time": float(result.wall_time),
    }
    for key, value in result.settings.items():
        ok = isinstance(value, (bool, int, float, str)) and not isinstance(value, np.generic)
        out[f"setting_{key}"] = value if ok else repr(value)
    return out


def netcdf_attributes(attrs: dict) -> dict:
    """``attrs`` with every bool as the string ``"True"`` or ``"False"``: netCDF has no bool
    type (its engines store one as the int8 0 or 1), so as strings the Dataset and the file
    read back agree -- the convention of None, already the string ``"None"``."""
    return {k: str(bool(v)) if isinstance(v, (bool, np.bool_)) else v for k, v in attrs.items()}


class Tables:
    """Mixin: ``to_pandas`` and ``to_xarray`` from the class's ``_frame()``."""

    def _frame(self):  # pragma: no cover - every user defines it
        """(dimension, its values, {name: 1-D column}, {name: 2-D array}, extra attributes)."""
        raise NotImplementedError

    def to_pandas(self):
        """A DataFrame, one row per point indexed by the dimension (``Omega`` or ``point``);
        a 2-D field as one column per entry (``X_h1`` ... ``X_h5``, ``mu1`` ... ``mu3``
        complex, ``y0_z``, ``y0_dz``, ``y0_ddz``, the coefficients ``c0`` ...); ``attrs``
        the parameters and settings.  Needs pandas."""
        pd = _require("pandas")
        dim, index, columns, arrays, extra = self._frame()
        data = dict(columns)
        for name, a in arrays.items():
            data.update(zip(SECOND_DIMS[name][2](a.shape[1]), a.T))
        df = pd.DataFrame(data, index=pd.Index(index, name=dim))
        df.attrs = {**attributes(self), **extra}
        return df

    def to_xarray(self):
        """A Dataset over the dimension (``Omega`` or ``point``), the 2-D fields over a
        second one (``harmonic``, ``multiplier``, ``component``, ``coefficient``), attrs the
        parameters and settings: ready for ``to_netcdf`` (the complex multipliers as
        ``mu_re`` and ``mu_im``; bool and None settings as the strings ``"True"``,
        ``"False"``, ``"None"``, which netCDF keeps).  Needs xarray."""
        xr = _require("xarray")
        dim, index, columns, arrays, extra = self._frame()
        variables = {name: (dim, np.asarray(v)) for name, v in columns.items()}
        coords = {dim: index}
        for name, a in arrays.items():
            second, values, _ = SECOND_DIMS[name]
            if np.iscomplexobj(a):
                variables["mu_re"], variables["mu_im"] = (
                    ((dim, second), a.real),
                    ((dim, second), a.imag),
                )
            else:
                variables[name] = ((dim, second), a)
            if values is not None:
                coords[second] = values
        attrs = netcdf_attributes({**attributes(self), **extra})
        return xr.Dataset(variables, coords=coords, attrs=attrs)
