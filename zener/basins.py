# The public face of zener._studies.basins (the layers: CONTRIBUTING.md).
from ._studies.basins import *  # noqa: F403
from ._studies.basins import (  # noqa: F401
    __all__,
    __doc__,
)
