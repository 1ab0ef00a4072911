"""
The exact jump frequencies and the unstable branch
==================================================

Where does the response jump?  The periodic orbit of eq. 18 traced by shooting and
continuation through its folds, the unstable middle branch included (Floquet
multipliers), and the folds located where a multiplier passes +1; beside them the
single-harmonic folds, which sit a few per cent off.
"""
import matplotlib.pyplot as plt
import numpy as np

import zener

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)   # the paper's Fig. 18 (a)
branch = zener.periodic.continuation(p, (0.4, 1.2))
single_Omega, _ = zener.hbm.folds(p, (0.4, 1.2))
print("exact folds:", branch.folds.Omega, " single-harmonic:", single_Omega)

fig, ax = plt.subplots(figsize=(7, 4.5))
stable = np.where(branch.stable, branch.X, np.nan)
unstable = np.where(~branch.stable, branch.X, np.nan)
ax.plot(branch.Omega, stable, "-", color="C0", label="stable")
ax.plot(branch.Omega, unstable, "--", color="C0", label="unstable")
ax.plot(branch.folds.Omega, branch.folds.X, "D", color="k",
        label="exact folds: " + ", ".join(f"{w:.4f}" for w in branch.folds.Omega))
for w in single_Omega:
    ax.axvline(w, color="C3", lw=0.8, ls=":")
ax.plot([], [], color="C3", ls=":", label="single-harmonic folds")
ax.set_xlabel(r"$\Omega$")
ax.set_ylabel(r"$X/X_0$")
ax.legend()
ax.grid(True, alpha=0.3)
plt.show()
