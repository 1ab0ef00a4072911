"""The paper's figures 2-18, each from one function returning a matplotlib Figure.

Drawing only: the analysis each figure shows comes from the analytic modules
(linear, hbm, stability, optimum) and, for Fig. 18, from :mod:`zener.compare`.
Every function defaults to the parameters of its figure's caption; where the
caption leaves a value out, the docstring says which was taken and why.  The
functions take the package's one argument convention: the frequencies first
(``Omega``, a grid, or ``Omega_range``, the ``(lo, hi)`` of traced curves), then
``p``, the isolator (a :class:`zener.Params`, default the figure's ``FIG*_PARAMS``),
then the families the panels or curves draw as keywords named by the field they
vary (``xi0=``, ``gamma=``, ``X0=``: a number or a sequence, each value applied as
``p.replace(field=value)``).  Unstable
harmonic-balance branches (eq. 38 negative) are dashed throughout.  Fig. 18 is
the meeting point of the two halves of the project: C-engine dots (eq. 18
integrated by GSL rkf45) on harmonic-balance curves.

References
----------
Figs. 2-18 of the source paper.
"""
# The code of each figure lives in the module of its part of the paper (zener/_plot/):
# drawing (styles and helpers shared by all), linear_model (Figs. 2-3), harmonic_response
# (Figs. 4-7), stability_regions (Figs. 8-13), optimum_damping (Figs. 14-17), verification
# (Fig. 18, fighb), design_maps (figdesign), bifurcation (figbifurcation), basins
# (figbasin, figerosion) and escape_curves (figescape, figescapemap).  This module
# is the registry: FIGURES, EXTRA_FIGURES and figure(), with every figure function,
# FIG*_PARAMS and style re-exported.

from __future__ import annotations

# Re-exported: __all__ is built, so the linters cannot see that it names these.
from .basins import FIGBASIN_PARAMS, FIGEROSION_PARAMS, figbasin, figerosion  # noqa: F401
from .bifurcation import FIGBIFURCATION_PARAMS, figbifurcation  # noqa: F401
from .design_maps import FIGDESIGN_PARAMS, figdesign  # noqa: F401
from .drawing import (  # noqa: F401  the styles, names of zener.figures
    INVARIANT_STYLE,
    LINEAR_STYLE,
    STABLE_STYLE,
    UNSTABLE_STYLE,
)
from .escape_curves import (  # noqa: F401
    FIGESCAPE_PARAMS,
    FIGESCAPEMAP_PARAMS,
    figescape,
    figescapemap,
)
from .harmonic_response import (  # noqa: F401
    FIG4_PARAMS,
    FIG5_PARAMS,
    FIG6_PARAMS,
    FIG7_PARAMS,
    fig4,
    fig5,
    fig6,
    fig7,
)
from .linear_model import FIG2_PARAMS, FIG3_PARAMS, fig2, fig3  # noqa: F401
from .optimum_damping import (  # noqa: F401
    FIG14_PARAMS,
    FIG15_PARAMS,
    FIG16_PARAMS,
    FIG17_PARAMS,
    fig14,
    fig15,
    fig16,
    fig17,
)
from .stability_regions import (  # noqa: F401
    FIG8_PARAMS,
    FIG9_PARAMS,
    FIG10_PARAMS,
    FIG11_PARAMS,
    FIG12_PARAMS,
    FIG13_PARAMS,
    fig8,
    fig9,
    fig10,
    fig11,
    fig12,
    fig13,
)
from .verification import FIG18A_PARAMS, FIGHB_PARAMS, fig18, fighb  # noqa: F401

__all__ = (
    ["FIGURES", "EXTRA_FIGURES", "figure", "fighb", "figdesign", "figbifurcation"]
    + ["figbasin", "figerosion"]
    + ["figescape", "figescapemap", "FIGESCAPE_PARAMS", "FIGESCAPEMAP_PARAMS"]
    + [f"fig{n}" for n in range(2, 19)]
    + [f"FIG{n}_PARAMS" for n in range(2, 18)]
    + ["FIG18A_PARAMS", "FIGHB_PARAMS", "FIGDESIGN_PARAMS", "FIGBIFURCATION_PARAMS"]
    + ["FIGBASIN_PARAMS", "FIGEROSION_PARAMS"]
)

#: Every figure of the paper by number.
FIGURES = {
    2: fig2,
    3: fig3,
    4: fig4,
    5: fig5,
    6: fig6,
    7: fig7,
    8: fig8,
    9: fig9,
    10: fig10,
    11: fig11,
    12: fig12,
    13: fig13,
    14: fig14,
    15: fig15,
    16: fig16,
    17: fig17,
    18: fig18,
}
#: Figures beyond the paper's, by name.
EXTRA_FIGURES = {
    "hb": fighb,
    "design": figdesign,
    "bifurcation": figbifurcation,
    "basin": figbasin,
    "erosion": figerosion,
    "escape": figescape,
    "escapemap": figescapemap,
}


def figure(n, **kwargs):
    """Figure ``n`` of the paper (2-18), or one of :data:`EXTRA_FIGURES` by name.

    The equations each figure draws are named by its function (:data:`FIGURES`).

    Parameters
    ----------
    n : int or str
        2-18, or ``"hb"`` (:func:`fighb`), ``"design"`` (:func:`figdesign`),
        ``"bifurcation"`` (:func:`figbifurcation`, every branch of a range), ``"basin"``
        (:func:`figbasin`, the basins of attraction at Omega = 0.8), ``"erosion"``
        (:func:`figerosion`, the integrity measures against X0), ``"escape"``
        (:func:`figescape`, the escape threshold) or ``"escapemap"`` (:func:`figescapemap`).
    **kwargs
        Passed to the figure's function (``Omega`` or ``Omega_range``, ``p``, its scans
        such as ``xi0=``, ``gamma=``, ``X0=``); none: the paper's figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if n in EXTRA_FIGURES:
        return EXTRA_FIGURES[n](**kwargs)
    if n not in FIGURES:
        raise ValueError(
            f"figure must be one of {min(FIGURES)}-{max(FIGURES)} or "
            f"{', '.join(EXTRA_FIGURES)}, got {n!r}"
        )
    return FIGURES[n](**kwargs)
