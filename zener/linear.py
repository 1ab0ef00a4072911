# The public face of zener._analytic.linear (layers and the import rule: CONTRIBUTING.md).
from ._analytic.linear import *  # noqa: F403
from ._analytic.linear import __all__, __doc__  # noqa: F401
