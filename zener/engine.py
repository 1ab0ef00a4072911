# The public face of zener._solvers.engine (layers and the import rule: CONTRIBUTING.md).
from ._solvers.engine import *  # noqa: F403
from ._solvers.engine import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._solvers.engine import (  # noqa: F401
    Params, Tables, ffi
)
