# The public face of zener._studies.design (layers and the import rule: CONTRIBUTING.md).
from ._studies.design import *  # noqa: F403
from ._studies.design import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._studies.design import (  # noqa: F401
    Branch, DS, DS_MAX, DS_MIN, GRADIENT_STEP, HESSIAN_STEP, MAX_CAPACITY, MAX_SPECIAL,
    MAX_TURN, OPTIMUM_ITER, OPTIMUM_NOISE, OPTIMUM_TOL, Params, START_FACTORS, SpecialPoints,
    branch_arrays, ffi
)
