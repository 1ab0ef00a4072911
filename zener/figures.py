# The public face of zener._plot.figures (the layers: CONTRIBUTING.md): its names, and
# those that were importable from zener.figures before the layers moved into folders (0.1.0).
from ._base.params import Params  # noqa: F401
from ._plot.backend import pyplot  # noqa: F401
from ._plot.figures import *  # noqa: F403
from ._plot.figures import (  # noqa: F401
    INVARIANT_STYLE,
    LINEAR_STYLE,
    STABLE_STYLE,
    UNSTABLE_STYLE,
    __all__,
    __doc__,
)
from ._plot.optimum_damping import PAPER_XI0_OPT  # noqa: F401
from ._plot.verification import ZOOM_MARGIN  # noqa: F401
from ._studies.compare import (  # noqa: F401
    FIG18_GAMMAS,
    FIG18_XI0,
    Fig18Data,
)
