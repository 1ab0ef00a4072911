"""Stability of the harmonic-balance response (paper Section 5).

A periodic response ``u = U cos(Omega tau)`` of eq. 18 is perturbed by
``e = A cos(Omega tau) + B sin(Omega tau)``.  Linearising eq. 18 about ``u``
gives

    e''' + alpha e'' + (N + 1 + 3 gamma u^2) e' + (alpha (1 + 3 gamma u^2) + 6 gamma u u') e = 0

(eq. 34 without the spurious ``2 e`` of its printed ``e'`` coefficient), and
balancing the first harmonic gives eqs. 36-37.  Their determinant is eq. 38,

    D(Omega, U) = 27/16 gamma^2 (alpha^2 + Omega^2) U^4
                  + 3 gamma (alpha^2 (1 - Omega^2) + Omega^2 (N + 1 - Omega^2)) U^2
                  + alpha^2 (1 - Omega^2)^2 + Omega^2 (N + 1 - Omega^2)^2,

which is exactly ``dF/d(Z^2)`` of the cubic ``F = a Z^6 + b Z^4 + c Z^2 + d`` of
eq. 24 at ``Z = U``.  ``D < 0`` is the instability region: there a
perturbation of the response frequency grows (saddle-node type), and its
boundary ``D = 0`` is where two roots of eq. 24 merge, the vertical tangents
(folds) of the response curve.  The criterion does not depend on ``X0``.
It only detects this fold instability, not secondary (Hopf, period-doubling)
ones.

Amplitudes ``U`` are lengths, in the unit of ``X0`` (the same as ``Z`` of
:func:`zener.hbm.response`).

References
----------
Eqs. 30-38 and Figs. 8-11 of the source paper.
"""

from __future__ import annotations

import numpy as np

from .._base import checks, params

__all__ = [
    "STABILITY_U4",
    "STABILITY_U2",
    "DAMPING_LIMITS",
    "determinant",
    "unstable",
    "boundary",
    "limit_boundaries",
]

#: Coefficient of ``gamma^2 (alpha^2 + Omega^2) U^4`` in eq. 38: ``3 (3/4)^2``.
STABILITY_U4 = 27.0 / 16.0
#: Coefficient of ``gamma (...) U^2`` in eq. 38: ``4 (3/4)``.
STABILITY_U2 = 3.0
#: The two damping limits of :func:`limit_boundaries`: ``xi0 -> 0`` and ``xi0 -> inf`` (Fig. 9).
DAMPING_LIMITS = ("low", "high")


def _amplitude(U):
    """``U`` as a float ndarray, every element finite and >= 0, or ValueError naming ``U``."""
    U = checks.real_array("U", U)
    bad = ~np.isfinite(U) | (U < 0.0)
    if np.any(bad):
        raise ValueError(f"U must be finite and >= 0, got {U[bad].flat[0]!r}")
    return U


def determinant(Omega, U, p):
    """Eq. 38: the determinant of the linearised balance, eqs. 36-37.

    Parameters
    ----------
    Omega : array_like
        Frequency ratio (> 0).
    U : array_like
        Amplitude of the response whose stability is asked (>= 0), a length
        in the unit of ``X0``; broadcast against ``Omega``.
    p : zener.Params
        ``N``, ``xi0`` and ``gamma`` are used; ``X0`` is not (eq. 38 does not
        contain it).

    Returns
    -------
    D : ndarray
        Eq. 38; ``D > 0`` stable, ``D < 0`` unstable.

    References
    ----------
    Eqs. 36-38 of the source paper.
    """
    W = checks.positive_array("Omega", Omega)
    U = _amplitude(U)
    p = params.check(p)
    # in w = 3/4 gamma U^2: 3 A w^2 + 4 h w + C (see boundary); the form in U^2 has a
    # leading coefficient ~gamma^2 that loses its digits to underflow for |gamma| < ~1e-154
    a2 = p.alpha * p.alpha
    W2 = W * W
    P, Q = 1.0 - W2, p.N + 1.0 - W2
    w = 0.75 * p.gamma * (U * U)
    return (3.0 * (a2 + W2) * w + 4.0 * (a2 * P + W2 * Q)) * w + (a2 * P * P + W2 * Q * Q)


def unstable(Omega, U, p):
    """Instability mask of eq. 38 on a grid of the (Omega, U) plane.

    Parameters
    ----------
    Omega, U : array_like
        Broadcast against each other, e.g. ``Omega[None, :]`` and
        ``U[:, None]`` for an image with ``U`` along the rows.
    p : zener.Params
        As in :func:`determinant`.

    Returns
    -------
    mask : ndarray of bool
        True where eq. 38 is negative (the filled regions of Figs. 8-11).

    References
    ----------
    Eq. 38 and Figs. 8-11 of the source paper.
    """
    return determinant(Omega, U, p) < 0.0


def boundary(Omega, p):
    """Boundary of the instability region: the roots ``U`` of eq. 38 at each Omega.

    Eq. 38 is a quadratic in ``U^2``; its real positive roots bound the
    unstable band ``U_low < U < U_high``.  It is solved in ``w = 3/4 gamma U^2``,
    where it reads ``3 A w^2 + 4 h w + C`` without gamma (``A``, ``h``, ``C`` as
    in eq. 38 with ``gamma = 1``), in the cancellation-free form
    ``q = -(2h + sign(h) sqrt(4h^2 - 3AC))``, ``w = q / (3A), C / q``.

    Parameters
    ----------
    Omega : array_like
        Frequency ratio (> 0).
    p : zener.Params
        As in :func:`determinant`.

    Returns
    -------
    U_low, U_high : ndarray
        Lower and upper boundary amplitude, NaN where the vertical line at
        this Omega does not cross the unstable region (always NaN for
        ``gamma == 0``).

    References
    ----------
    Eq. 38 and Figs. 8-11 of the source paper.
    """
    W = checks.positive_array("Omega", Omega)
    p = params.check(p)
    nan = np.full(W.shape, np.nan)
    if p.gamma == 0.0:
        return nan, nan.copy()
    # eq. 38 in w = 3/4 gamma U^2 is 3 A w^2 + 4 h w + C with A = alpha^2 + Omega^2,
    # h = alpha^2 P + Omega^2 Q, C = alpha^2 P^2 + Omega^2 Q^2: free of gamma, so its roots
    # stay accurate for any |gamma| (in U^2 the leading coefficient is ~gamma^2)
    a2 = p.alpha * p.alpha
    W2 = W * W
    P, Q = 1.0 - W2, p.N + 1.0 - W2
    A, h, C = a2 + W2, a2 * P + W2 * Q, a2 * P * P + W2 * Q * Q
    disc = 4.0 * h * h - 3.0 * A * C
    g = 0.75 * p.gamma
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        q = -(2.0 * h + np.copysign(np.sqrt(disc), h))
        r1 = q / (3.0 * A) / g
        r2 = C / q / g
    lo = np.fmin(r1, r2)
    hi = np.fmax(r1, r2)
    ok = (disc >= 0.0) & (lo > 0.0)
    # qc > 0, so both U^2 roots have the sign of qb: both positive or both negative.
    return np.where(ok, np.sqrt(np.where(ok, lo, 1.0)), nan), np.where(
        ok, np.sqrt(np.where(ok, hi, 1.0)), nan
    )


def limit_boundaries(Omega, p, damping):
    """Instability boundaries in the light- and heavy-damping limits (Fig. 9).

    Eq. 38 divided by ``alpha^2`` factorises for ``xi0 -> 0`` (``alpha -> inf``)
    into ``(1 - Omega^2 + 9/4 gamma U^2)(1 - Omega^2 + 3/4 gamma U^2)``, and
    divided by ``Omega^2`` for ``xi0 -> inf`` (``alpha -> 0``) into
    ``(N + 1 - Omega^2 + 9/4 gamma U^2)(N + 1 - Omega^2 + 3/4 gamma U^2)``.  The
    unstable band lies between the two curves; the ``3/4`` one is the backbone
    (eqs. 21-22 with ``A = 0``).

    Parameters
    ----------
    Omega : array_like
        Frequency ratio (> 0).
    p : zener.Params
        ``N`` and ``gamma`` (nonzero) are used; ``xi0`` is not (the limit
        replaces it), nor is ``X0``.
    damping : {"low", "high"}
        Which limit: ``xi0 -> 0`` or ``xi0 -> inf``.

    Returns
    -------
    U_backbone, U_inner : ndarray
        ``U`` on the curves ``Omega0^2 - Omega^2 + 3/4 gamma U^2 = 0`` and
        ``... + 9/4 gamma U^2 = 0`` with ``Omega0^2 = 1`` (low) or ``N + 1``
        (high); NaN where ``U^2 < 0``.

    References
    ----------
    Eq. 38 and Fig. 9 of the source paper.
    """
    W = checks.positive_array("Omega", Omega)
    p = params.check(p)
    if p.gamma == 0.0:
        raise ValueError("p.gamma must be nonzero for an instability boundary, got 0.0")
    # squared frequency of the resonance the limit bends: 1 (damper free) or N + 1 (blocked)
    w0 = 1.0 if checks.choice("damping", damping, DAMPING_LIMITS) == "low" else p.N + 1.0
    with np.errstate(invalid="ignore"):
        u_bb = np.sqrt((W**2 - w0) / (0.75 * p.gamma))
        u_in = np.sqrt((W**2 - w0) / (2.25 * p.gamma))
    return u_bb, u_in
