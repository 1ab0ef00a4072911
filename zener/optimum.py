# The public face of zener._analytic.optimum (layers and the import rule: CONTRIBUTING.md).
from ._analytic.optimum import *  # noqa: F403
from ._analytic.optimum import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._analytic.optimum import (  # noqa: F401
    CUSP_BISECTIONS, CUSP_DECADES, CUSP_GRID_PER_DECADE, CUSP_PARAMETERS
)
