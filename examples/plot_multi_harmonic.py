"""
Multi-harmonic balance converging to the exact orbit
====================================================

The paper designs with one harmonic.  ``zener.hb`` balances H harmonics and converges
to the periodic orbit shooting finds: here the jump region of Fig. 18 (a) with H = 1, 3
and 9 beside the exact curve, and ``H="auto"``'s choice.
"""
import matplotlib.pyplot as plt

import zener

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
exact = zener.periodic.continuation(p, (0.5, 0.85))
fig, ax = plt.subplots(figsize=(7, 4.5))
for H in (1, 3, 9):
    b = zener.hb.continuation(p, (0.5, 0.85), H=H)
    ax.plot(b.Omega, b.X, label=f"H = {H}: folds " + ", ".join(f"{w:.4f}" for w in b.folds.Omega))
ax.plot(exact.Omega, exact.X, "k--", lw=1, label="shooting: folds " +
        ", ".join(f"{w:.4f}" for w in exact.folds.Omega))
auto = zener.hb.solve([0.63], p, H="auto", branch="upper")
print("H='auto' chose H =", auto.settings["H"])
ax.set_xlabel(r"$\Omega$")
ax.set_ylabel(r"$X/X_0$")
ax.legend(fontsize=8)
ax.grid(True, alpha=0.3)
plt.show()
