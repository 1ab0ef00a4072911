# The public face of zener._studies.escape (the layers: CONTRIBUTING.md).
from ._studies.escape import *  # noqa: F403
from ._studies.escape import __all__, __doc__  # noqa: F401
