# The public face of zener._studies.grid (layers and the import rule: CONTRIBUTING.md).
from ._studies.grid import *  # noqa: F403
from ._studies.grid import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._studies.grid import (  # noqa: F401
    COST_ALPHA, DEFAULT, DIGEST, DIGEST_MISSING, LOCK_SUFFIX, PENDING_ATTR, Params,
    REPORT_TASKS, STATUS_MISSING, STATUS_NAMES, STORE_ATTR
)
