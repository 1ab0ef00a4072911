# The public face of zener._plot.figures (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.figures before the layers moved into folders (0.1.0).
from ._plot.figures import *  # noqa: F403
from ._plot.figures import (  # noqa: F401
    FIG18_GAMMAS,
    INVARIANT_STYLE,
    LINEAR_STYLE,
    PAPER_XI0_OPT,
    STABLE_STYLE,
    UNSTABLE_STYLE,
    ZOOM_MARGIN,
    Fig18Data,
    Params,
    __all__,
    __doc__,
    pyplot,
)
from ._studies.compare import (  # noqa: F401
    FIG18_XI0,
)
