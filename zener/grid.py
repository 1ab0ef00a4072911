# The public face of zener._studies.grid (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.grid before the layers moved into folders (0.1.0).
from ._studies.grid import *  # noqa: F403
from ._studies.grid import (  # noqa: F401
    COST_ALPHA,
    DEFAULT,
    DIGEST,
    DIGEST_MISSING,
    LOCK_SUFFIX,
    PENDING_ATTR,
    REPORT_TASKS,
    STATUS_MISSING,
    STATUS_NAMES,
    STORE_ATTR,
    Params,
    __all__,
    __doc__,
)
