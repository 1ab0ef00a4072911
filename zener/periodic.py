# The public face of zener._solvers.shooting (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.periodic before the layers moved into folders (0.1.0).
from ._output.tables import (  # noqa: F401
    Tables,
)
from ._solvers.shooting import *  # noqa: F403
from ._solvers.shooting import (  # noqa: F401
    Params,
    __all__,
    __doc__,
    ffi,
)
