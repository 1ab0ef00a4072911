"""
Where the isolator stops jumping: design maps
=============================================

How much damping keeps the response free of jumps, for base amplitudes up to X0?  The
ends of the jump-free band of damping from the converged orbit (the cusps of the fold
curves of the balance) beside single-harmonic balance's closed form, and one fold curve:
a jump frequency followed as the damping grows until it vanishes at the cusp.
"""
import matplotlib.pyplot as plt
import numpy as np

import zener

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
m = zener.design.jump_map(p, "X0", np.geomspace(0.3, 3.0, 8))
fc = zener.design.fold_curve(p, "xi0", (0.05, 0.2), (0.1, 10.0))
print("no jump near the first resonance above xi0 =", fc.turns[1][fc.cusps])

fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
for end in ("low", "high"):
    ax.loglog(m.values, m.columns[f"xi0_{end}_exact"], "o-", ms=3,
              label=f"{end} end, exact")
    ax.loglog(m.values, m.columns[f"xi0_{end}_single"], "--", label=f"{end} end, single-harmonic")
ax.set_xlabel(r"$X_0$")
ax.set_ylabel(r"critical $\xi_0$")
ax.set_title("the band between the ends is jump-free")
ax.legend(fontsize=8)
bx.plot(fc.Omega, fc.q, "-")
bx.plot(fc.turns[0].Omega, fc.turns[1], "k*", ms=10, label="cusp")
bx.set_xlabel(r"$\Omega$ of the fold")
bx.set_ylabel(r"$\xi_0$")
bx.set_title("a fold curve: both jump frequencies, meeting at the cusp")
bx.legend()
for a in (ax, bx):
    a.grid(True, which="both", alpha=0.3)
plt.show()
