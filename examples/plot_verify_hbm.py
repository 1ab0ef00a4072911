"""
Does single-harmonic balance hold for my isolator?
==================================================

The paper's Fig. 18 workflow on your own parameters: integrate eq. 18 with the C engine
at each frequency (600 time units, the steady-state peak over the last 10 %) and set it
beside the single-harmonic balance the paper designs with.  Points thrown over the
softening barrier are reported as ``escaped``, not dropped silently.
"""
import matplotlib.pyplot as plt
import numpy as np

import zener

p = zener.Params(N=3.0, xi0=0.15, gamma=-0.05, X0=1.0)   # your isolator
Omega = np.geomspace(0.2, 20.0, 80)

r = zener.sweep(Omega, p, method="auto")      # "auto": the stepper each point needs
hb = zener.hbm.response(Omega, p)             # up to three single-harmonic branches
print(r.summary())

fig, ax = plt.subplots(figsize=(7, 4.5))
for k in range(3):
    ax.loglog(Omega, hb.X_over_X0[:, k], "-", color="C0", lw=1.2,
              label="single-harmonic balance (eqs. 19-29)" if k == 0 else None)
ax.loglog(r.Omega[r.ok], r.X[r.ok], "o", ms=3, color="C3", label="C engine (eq. 18)")
ax.plot(r.Omega[~r.ok], np.ones((~r.ok).sum()), "x", color="k", label="escaped")
ax.set_xlabel(r"$\Omega$")
ax.set_ylabel(r"$X/X_0$")
ax.set_title(f"N = {p.N:g}, ξ0 = {p.xi0:g}, γ = {p.gamma:g}: worst gap "
             f"{np.nanmax(np.abs(r.X / np.nanmin(hb.X_over_X0, axis=1) - 1)[r.ok]):.1e}")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
plt.show()
