# The public face of zener._analytic.linear (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.linear before the layers moved into folders (0.1.0).
from ._analytic.linear import *  # noqa: F403
from ._analytic.linear import (  # noqa: F401
    __all__,
    __doc__,
)
