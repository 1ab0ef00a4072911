"""
Which starts are safe: basins of attraction
===========================================

At Fig. 18 (a)'s parameters the softening isolator has two stable periodic orbits at
Omega = 0.65, and a potential barrier.  A coarse grid of initial displacements and
velocities of the mass (relative to the base, the rest of the model at rest) is
classified by the orbit each start settles onto, or by its escape over the barrier;
the integrity measures say how much of the plane is safe.
"""
import matplotlib.pyplot as plt

import zener
from zener.figures import figbasin

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
ds = zener.basins.basin(0.65, p, resolution=31)
m = zener.basins.integrity(ds)
print("attractors' peak X/X0:", ds.attrs["attractor_X"])
print(f"safe area {m.gim:.3f}, integrity factor {m.integrity_factor:.3f}, LIM {m.lim}")

fig = figbasin(data=ds)
plt.show()
