# The public face of zener._analytic.single_harmonic (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.hbm before the layers moved into folders (0.1.0).
from ._analytic.single_harmonic import *  # noqa: F403
from ._analytic.single_harmonic import (  # noqa: F401
    BRACKET_STEPS,
    __all__,
    __doc__,
    bracketed_newton,
    closed_form,
    depressed,
    depressed_roots,
    determinant,
    newton,
    scaled_discriminant,
)
