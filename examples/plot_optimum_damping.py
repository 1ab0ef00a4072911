"""
The optimum damping, for relative and for absolute motion
=========================================================

Which damping keeps the peak lowest?  For the relative motion Z (the paper's objective,
eq. 48) and for the absolute transmissibility X, from the converged orbit
(multi-harmonic balance) beside single-harmonic balance, and the three curves around
the optimum.
"""
import matplotlib.pyplot as plt

import zener

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
best = {obj: zener.design.optimum_damping(p, obj) for obj in ("Z", "X")}
for obj, o in best.items():
    print(f"min peak {obj}: xi0 = {o.xi0:.5f} (single-harmonic {o.single_harmonic:.5f}), "
          f"peak {o.peak:.4f}")

fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
for ax, (obj, o) in zip(axes, best.items()):
    for f, style in ((0.5, ":"), (1.0, "-"), (2.0, "--")):
        b = zener.hb.continuation(p.replace(xi0=o.xi0 * f), (0.3, 4.0))
        ax.plot(b.Omega, getattr(b, obj), style, label=f"ξ0 = {o.xi0 * f:.3f}")
    ax.axhline(o.peak, color="0.5", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(f"${obj}/X_0$")
    ax.set_title(f"optimum for {obj}: ξ0 = {o.xi0:.4f}")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
plt.show()
