# The public face of zener._solvers.harmonic_balance (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.hb before the layers moved into folders (0.1.0).
from ._solvers.harmonic_balance import *  # noqa: F403
from ._solvers.harmonic_balance import (  # noqa: F401
    BRANCHES,
    DS,
    DS_MAX,
    DS_MIN,
    FOLD_MU_TOL,
    MAX_CAPACITY,
    MAX_POINTS,
    MAX_SPECIAL,
    MAX_TURN,
    Branch,
    Params,
    PeriodicResult,
    SpecialPoints,
    __all__,
    __doc__,
    ffi,
)
from ._solvers.results import DS_LIMIT  # noqa: F401
