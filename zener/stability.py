# The public face of zener._analytic.stability (layers and the import rule: CONTRIBUTING.md).
from ._analytic.stability import *  # noqa: F403
from ._analytic.stability import __all__, __doc__  # noqa: F401
