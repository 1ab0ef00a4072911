# The public face of zener._plot.figures (layers and the import rule: CONTRIBUTING.md).
from ._plot.figures import *  # noqa: F403
from ._plot.figures import __all__, __doc__  # noqa: F401

# importable from here before the layers moved into folders (0.1.0):
from ._plot.figures import (  # noqa: F401
    FIG18_GAMMAS, FIG18_XI0, Fig18Data, INVARIANT_STYLE, LINEAR_STYLE, PAPER_XI0_OPT, Params,
    STABLE_STYLE, UNSTABLE_STYLE, ZOOM_MARGIN, pyplot
)
