# The public face of zener._solvers.harmonic_balance (layers and the import rule: CONTRIBUTING.md).
from ._solvers.harmonic_balance import *  # noqa: F403
from ._solvers.harmonic_balance import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._solvers.harmonic_balance import (  # noqa: F401
    BRANCHES, Branch, DS, DS_MAX, DS_MIN, MAX_CAPACITY, MAX_POINTS, MAX_SPECIAL, MAX_TURN,
    Params, PeriodicResult, STATUSES, SpecialPoints, ffi
)
