# The public face of zener._solvers.engine (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.engine before the layers moved into folders (0.1.0).
from ._solvers.engine import *  # noqa: F403
from ._solvers.engine import (  # noqa: F401
    Params,
    Tables,
    __all__,
    __doc__,
    ffi,
)
