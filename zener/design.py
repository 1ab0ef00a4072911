# The public face of zener._studies.design (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.design before the layers moved into folders (0.1.0).
from ._studies.design import *  # noqa: F403
from ._studies.design import (  # noqa: F401
    DS,
    DS_MAX,
    DS_MIN,
    GRADIENT_STEP,
    HESSIAN_STEP,
    MAX_CAPACITY,
    MAX_SPECIAL,
    MAX_TURN,
    OPTIMUM_ITER,
    OPTIMUM_NOISE,
    OPTIMUM_TOL,
    START_FACTORS,
    Branch,
    Params,
    SpecialPoints,
    __all__,
    __doc__,
    branch_arrays,
    ffi,
)
