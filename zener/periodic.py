# The public face of zener._solvers.shooting (layers and the import rule: CONTRIBUTING.md).
from ._solvers.shooting import *  # noqa: F403
from ._solvers.shooting import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._solvers.shooting import (  # noqa: F401
    Params, ffi
)
from ._output.tables import (  # noqa: F401
    Tables
)
