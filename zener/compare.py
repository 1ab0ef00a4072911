# The public face of zener._studies.compare (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.compare before the layers moved into folders (0.1.0).
from ._studies.compare import *  # noqa: F403
from ._studies.compare import (  # noqa: F401
    Params,
    __all__,
    __doc__,
)
