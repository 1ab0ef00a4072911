# The public face of zener._base.params (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.params before the layers moved into folders (0.1.0).
from ._base.params import *  # noqa: F403
from ._base.params import (  # noqa: F401
    __all__,
    __doc__,
)
