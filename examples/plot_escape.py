"""
At which base amplitude the mass is thrown over its barrier
===========================================================

The softening isolator of Fig. 18 (a) escapes over its potential barrier when the base
amplitude X0 is large enough.  The threshold from the engine's rest start is found per
frequency as a bracket (bounded at ``X0_lo``, escaped at ``X0_hi``), and the worst case
over the forcing phase at which the motion starts lowers it; the single-harmonic balance's
estimate (the X0 at which its largest ``|z|`` reaches the barrier) is far from safe.
The scan here is coarse (17 values): at Omega = 0.8 it brackets 0.95 and misses the thin
escaping window at 0.864 that the default scan of 41 finds, which is why a bracket is a
bracket at the scan's resolution and ``interval`` is no proof.
"""
import matplotlib.pyplot as plt
import numpy as np

import zener
from zener.figures import figescape

p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
Omega = np.linspace(0.6, 1.4, 9)
rest = zener.escape.threshold(Omega, p, (0.3, 3.0), scan=17, tol=1e-2)
worst = zener.escape.threshold(Omega, p, (0.3, 3.0), scan=17, tol=1e-2, phase=8)
print(rest.table())
print("worst phase:", worst.X0)

fig = figescape(p=p, results=(rest, worst))
plt.show()
