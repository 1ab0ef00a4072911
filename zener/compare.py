# The public face of zener._studies.compare (layers and the import rule: CONTRIBUTING.md).
from ._studies.compare import *  # noqa: F403
from ._studies.compare import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._studies.compare import (  # noqa: F401
    Params
)
