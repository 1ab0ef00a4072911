"""
A damping study on a grid, stored and resumable
===============================================

Sweep the product of frequencies and damping ratios with ``zener.grid`` on a Dask
cluster (here a local one in threads), each finished task written to a Zarr store as it
completes: rerunning the same call reuses what is stored and verified.  Needs the
``grid`` extra.
"""
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from dask.distributed import Client, LocalCluster

import zener

Omega = np.geomspace(0.2, 10.0, 40)
xi0 = np.geomspace(0.03, 3.0, 8)
store = Path(tempfile.mkdtemp()) / "damping.zarr"
with LocalCluster(n_workers=2, threads_per_worker=1, processes=False) as cluster, \
        Client(cluster) as client:
    ds = zener.grid(Omega, N=3.0, xi0=xi0, gamma=-0.05, store=store, client=client,
                    method="auto", t_end=300.0)
again = zener.grid(Omega, N=3.0, xi0=xi0, gamma=-0.05, store=store, method="auto",
                   t_end=300.0)          # everything reused from the store
print(f"{again.attrs['tasks_reused']} of {again.attrs['tasks']} tasks reused")

X = ds.X.sel(N=3.0, gamma=-0.05, X0=1.0)
fig, ax = plt.subplots(figsize=(7, 4.5))
mesh = ax.pcolormesh(Omega, xi0, np.log10(X.transpose("xi0", "Omega").values),
                     shading="nearest")
fig.colorbar(mesh, label=r"$\log_{10} X/X_0$")
escaped = (ds.status.sel(N=3.0, gamma=-0.05, X0=1.0) == "escaped").transpose("xi0", "Omega")
rows, cols = np.nonzero(escaped.values)
ax.plot(Omega[cols], xi0[rows], "kx", ms=5, label="escaped: thrown over the barrier from rest")
ax.legend(loc="lower left", fontsize=8)
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel(r"$\Omega$")
ax.set_ylabel(r"$\xi_0$")
ax.set_title("peak transmissibility over frequency and damping")
plt.show()
