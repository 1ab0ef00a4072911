"""
A transient in time
===================

``zener.simulate`` samples one frequency's solution in time: the mass, the relative
displacement and the internal coordinate between damper and second spring, from rest
until the steady state.
"""
import matplotlib.pyplot as plt
import numpy as np

import zener

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
t = np.linspace(0.0, 120.0, 3000)
ts = zener.simulate(1.5, p, t_end=120.0, t=t)
print(f"status {ts.status}, steady-state X = {ts.X:.4f}, Z = {ts.Z:.4f}")

fig, ax = plt.subplots(figsize=(8, 4))
ax.plot(ts.t, ts.x0, color="0.6", lw=0.8, label="base $x_0$")
ax.plot(ts.t, ts.x, label="mass $x$")
ax.plot(ts.t, ts.z, label="relative $z = x - x_0$")
ax.set_xlabel(r"$\tau$")
ax.set_ylabel("displacement (units of $X_0$)")
ax.legend(loc="upper right")
ax.grid(True, alpha=0.3)
plt.show()
