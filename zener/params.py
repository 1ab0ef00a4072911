# The public face of zener._base.params (layers and the import rule: CONTRIBUTING.md).
from ._base.params import *  # noqa: F403
from ._base.params import __all__, __doc__  # noqa: F401
