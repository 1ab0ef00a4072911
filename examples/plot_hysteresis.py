"""
Hysteresis from slow up and down sweeps
=======================================

A slow experimental sweep: each frequency starts from the previous one's end state,
with the base motion's phase continued.  Going up, the response stays on the upper
branch until it jumps down; going down it jumps up elsewhere.  Between the two jumps
both states exist.
"""
import matplotlib.pyplot as plt
import numpy as np

import zener

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.05, X0=1.0)
Omega = np.linspace(0.5, 1.2, 60)
up = zener.sweep(Omega, p, direction="up", t_end=300.0, method="auto")
down = zener.sweep(Omega, p, direction="down", t_end=300.0, method="auto")
differ = np.abs(up.X - down.X) > 1e-3 * up.X
print("the sweeps differ at Omega =", np.round(Omega[differ], 3))

fig, ax = plt.subplots(figsize=(7, 4.5))
ax.plot(up.Omega, up.X, "^-", ms=3, label="sweep up")
ax.plot(down.Omega, down.X, "v-", ms=3, label="sweep down")
ax.set_xlabel(r"$\Omega$")
ax.set_ylabel(r"$X/X_0$")
ax.legend()
ax.grid(True, alpha=0.3)
plt.show()
