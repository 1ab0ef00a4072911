"""Physical parameters of the nonlinear Zener isolator (paper Sections 2-3).

The model: a mass on a main spring with stiffness ``k (1 + gamma z^2)`` in
parallel with a damper in series with a second spring ``N k``, excited by base
motion ``x0 = X0 cos(Omega tau)``.  All quantities are nondimensional as in
Section 3.1 of the paper: frequency ratio ``Omega = omega / omega0``, time
``tau = omega0 t``.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from . import checks

__all__ = ["Params", "SQUARE_MAX", "check", "damping"]

#: Largest ``N``, ``|gamma|``, ``X0`` and ``alpha = N / (2 xi0)`` a Params takes: their squares
#: enter eqs. 5-48 (``alpha^2`` in eqs. 5-6, 23-24 and 38, ``gamma^2`` in eqs. 24 and 38,
#: ``X0^2`` in eq. 24, ``N^2`` in eq. 39) and must be finite, ``sqrt(DBL_MAX)`` ~ 1.34e154.
SQUARE_MAX = math.sqrt(sys.float_info.max)


@dataclass(frozen=True)
class Params:
    """Validated, immutable parameters of the nonlinear Zener isolator.

    Parameters
    ----------
    N : float
        Stiffness ratio of the secondary spring, ``k2 = N k`` (> 0).
    xi0 : float
        Damping ratio ``c / (2 m omega0)`` (> 0).
    gamma : float, optional
        Cubic stiffness ratio ``k0 / k``; < 0 softening, > 0 hardening,
        0 linear.  Default 0.
    X0 : float, optional
        Base displacement amplitude (> 0), in the length unit of ``1/sqrt(|gamma|)``.
        Default 1.

    Attributes
    ----------
    alpha : float
        ``N / (2 xi0)``, the damping group of eqs. 5 and 18.

    Raises
    ------
    ValueError
        If a value is not a finite real number (bools, complex values and
        strings are not) or is out of range; the message names the parameter
        and the value.  Every model function squares ``N``, ``gamma``, ``X0``
        or ``alpha`` somewhere, so each of them must be at most
        :data:`SQUARE_MAX` (~1.34e154) in magnitude, and ``alpha`` must not
        underflow to 0: a Params is valid input for every function of the
        package.

    References
    ----------
    Eqs. 5, 11-12 and 18 of the source paper.
    """

    N: float
    xi0: float
    gamma: float = 0.0
    X0: float = 1.0

    def __post_init__(self):
        # frozen dataclass: validated values are stored through object.__setattr__
        object.__setattr__(self, "N", checks.positive("N", self.N))
        object.__setattr__(self, "xi0", checks.positive("xi0", self.xi0))
        object.__setattr__(self, "gamma", checks.real("gamma", self.gamma))
        object.__setattr__(self, "X0", checks.positive("X0", self.X0))
        for name in ("N", "gamma", "X0"):
            value = getattr(self, name)
            if abs(value) > SQUARE_MAX:
                raise ValueError(
                    f"|{name}| must be <= {SQUARE_MAX:.4g} (its square enters the "
                    f"model equations and must be finite), got {value!r}"
                )
        alpha = self.N / (2.0 * self.xi0)
        if not 0.0 < alpha <= SQUARE_MAX:
            raise ValueError(
                f"xi0 must keep alpha = N / (2 xi0) in (0, {SQUARE_MAX:.4g}] (alpha^2 enters "
                f"eqs. 5, 18, 24 and 38 and must be finite and nonzero), got xi0={self.xi0!r} "
                f"with N={self.N!r}: alpha = {alpha!r}"
            )

    @property
    def alpha(self) -> float:
        """``alpha = N / (2 xi0)`` (eq. 5)."""
        return self.N / (2.0 * self.xi0)

    def replace(self, **changes) -> Params:
        """A copy with some fields changed (validated again)."""
        fields = {"N": self.N, "xi0": self.xi0, "gamma": self.gamma, "X0": self.X0}
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"unknown parameter(s): {', '.join(sorted(unknown))}")
        fields.update(changes)
        return Params(**fields)


def check(p) -> Params:
    """``p`` if it is a :class:`Params`, else ValueError (the public boundary's check)."""
    if not isinstance(p, Params):
        raise ValueError(f"p must be a zener.Params, got {type(p).__name__}")
    return p


def damping(p, xi0) -> np.ndarray | float:
    """The damping ratio to evaluate at: ``p.xi0``, or ``xi0`` (array_like, > 0) when given.

    The one way every analytic function scans damping: ``f(Omega, p, xi0=...)``
    broadcasts ``xi0`` against ``Omega`` as NumPy does.
    """
    if xi0 is None:
        return check(p).xi0
    check(p)
    return checks.positive_array("xi0", xi0)
