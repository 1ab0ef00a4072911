# The public face of zener._analytic.optimum (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.optimum before the layers moved into folders (0.1.0).
from ._analytic.optimum import *  # noqa: F403
from ._analytic.optimum import (  # noqa: F401
    CUSP_BISECTIONS,
    CUSP_DECADES,
    CUSP_GRID_PER_DECADE,
    CUSP_PARAMETERS,
    __all__,
    __doc__,
)
