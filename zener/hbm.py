# The public face of zener._analytic.single_harmonic (layers and the import rule: CONTRIBUTING.md).
from ._analytic.single_harmonic import *  # noqa: F403
from ._analytic.single_harmonic import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._analytic.single_harmonic import (  # noqa: F401
    BRACKET_STEPS, bracketed_newton, closed_form, depressed, depressed_roots, determinant,
    newton, scaled_discriminant
)
