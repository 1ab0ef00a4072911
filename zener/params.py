"""Physical parameters of the nonlinear Zener isolator (paper Sections 2-3).

The model: a mass on a main spring with stiffness ``k (1 + gamma z^2)`` in
parallel with a damper in series with a second spring ``N k``, excited by base
motion ``x0 = X0 cos(Omega tau)``.  All quantities are nondimensional as in
Section 3.1 of the paper: frequency ratio ``Omega = omega / omega0``, time
``tau = omega0 t``.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import _checks

__all__ = ["Params"]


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
        If a value is not a finite real number or is out of range; the
        message names the parameter and the value.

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
        object.__setattr__(self, "N", _checks.positive("N", self.N))
        object.__setattr__(self, "xi0", _checks.positive("xi0", self.xi0))
        object.__setattr__(self, "gamma", _checks.real("gamma", self.gamma))
        object.__setattr__(self, "X0", _checks.positive("X0", self.X0))

    @property
    def alpha(self) -> float:
        """``alpha = N / (2 xi0)`` (eq. 5)."""
        return self.N / (2.0 * self.xi0)

    def replace(self, **changes) -> "Params":
        """A copy with some fields changed (validated again)."""
        fields = {"N": self.N, "xi0": self.xi0, "gamma": self.gamma, "X0": self.X0}
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"unknown parameter(s): {', '.join(sorted(unknown))}")
        fields.update(changes)
        return Params(**fields)

