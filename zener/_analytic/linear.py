"""The linear Zener isolator under base excitation (paper Section 2).

A mass on a spring ``k`` in parallel with a damper ``c`` in series with a
second spring ``N k``.  With ``alpha = N / (2 xi0)`` and the frequency ratio
``Omega = omega / omega0`` the absolute displacement transmissibility is
(eq. 5)

    T = X / X0 = (alpha + j Omega (N + 1)) / (alpha (1 - Omega^2) + j Omega (N + 1 - Omega^2)).

Every function takes the frequencies first (an array of any shape, finite and
> 0), then ``p``, a :class:`zener.Params`, of which only ``N`` and ``xi0`` are
used: the linear model ignores ``p.gamma`` and ``p.X0`` (the ratios ``X/X0``,
``Z/X0`` do not depend on ``X0``).  A damping scan goes through the
broadcasting keyword ``xi0`` (``None`` means ``p.xi0``):
``magnitude(Omega[None, :], p, xi0=xi[:, None])`` is, row by row,
``magnitude(Omega, p.replace(xi0=x))``.  A scan over ``N`` is
``p.replace(N=...)``.  A bad value raises ValueError naming the parameter.

References
----------
Eqs. 5-10 and Section 6 (linear invariant point) of the source paper
(``paper/zener-nonlinear-stiffness.md``); Brennan et al., J. Sound Vib. 309
(2008) 823-837 [17].
"""

from __future__ import annotations

import numpy as np

from .._base import checks, params

__all__ = [
    "ISOLATION_FREQUENCY_SPRING_DAMPER",
    "transmissibility",
    "magnitude",
    "phase",
    "relative_transmissibility",
    "denominator_terms",
    "optimal_damping",
    "isolation_frequency",
    "isolation_frequency_bounds",
    "asymptote",
    "invariant_point",
    "relative_invariant_point",
]

#: Isolation frequency of the plain spring-damper isolator, ``|T| < 1`` above it (Section 1).
ISOLATION_FREQUENCY_SPRING_DAMPER = np.sqrt(2.0)


def _ratio(p):
    """Stiffness ratio ``N`` of a validated ``p`` as a float array."""
    return np.asarray(params.check(p).N, dtype=float)


def _group(p, xi0):
    """``N`` and ``alpha = N / (2 xi0)`` (eq. 5), ``xi0`` by the rule of :func:`_checks.damping`."""
    xi = np.asarray(params.damping(p, xi0), dtype=float)
    N = _ratio(p)
    return N, N / (2.0 * xi)


def _inputs(Omega, p, xi0):
    """Validated ``Omega`` and the ``N``, ``alpha`` of eq. 5."""
    W = checks.positive_array("Omega", Omega)
    return (W,) + _group(p, xi0)


def transmissibility(Omega, p, xi0=None):
    """Complex absolute displacement transmissibility ``X/X0`` (eq. 5).

    Parameters
    ----------
    Omega : array_like
        Frequency ratio ``omega / omega0`` (> 0).
    p : zener.Params
        ``N`` (stiffness ratio ``k2 / k``) and ``xi0`` are used.
    xi0 : array_like, optional
        Damping ratios ``c / (2 m omega0)`` (> 0) to use instead of ``p.xi0``,
        broadcast against ``Omega``.

    Returns
    -------
    T : ndarray of complex
        ``X e^{j beta} / X0``, of the broadcast shape of ``Omega`` and ``xi0``.

    References
    ----------
    Eq. 5 of the source paper.
    """
    W, N, alpha = _inputs(Omega, p, xi0)
    num = alpha + 1j * W * (N + 1.0)
    den = alpha * (1.0 - W**2) + 1j * W * (N + 1.0 - W**2)
    return num / den


def magnitude(Omega, p, xi0=None):
    """Magnitude ``|T|`` of the absolute transmissibility (eq. 6).

    Parameters
    ----------
    Omega, p, xi0 :
        As in :func:`transmissibility`, whose modulus this is.

    Returns
    -------
    absT : ndarray
        ``|X / X0|``.

    References
    ----------
    Eq. 6 of the source paper.
    """
    W, N, alpha = _inputs(Omega, p, xi0)
    # eq. 6 as a ratio of hypot()s: the same value, without overflowing the squares
    # (|T| ~ (N + 1) / Omega^2 stays right up to Omega ~ 1e100 instead of becoming 0)
    num = np.hypot(W * (N + 1.0), alpha)
    den = np.hypot(alpha * (1.0 - W**2), W * (N + 1.0 - W**2))
    return num / den


def phase(Omega, p, xi0=None):
    """Phase ``beta`` of ``x`` relative to the base ``x0``, in (-pi, pi] (eq. 7).

    Eq. 7 prints ``beta = atan(num / den)`` with ``num = -alpha N Omega^3`` and
    ``den = -(N+1) Omega^4 + ((N+1)^2 - alpha^2) Omega^2 + alpha^2``; the
    ratio loses the quadrant once ``den < 0``.  Here ``beta = atan2(num, den)``,
    which equals ``angle(T)`` of eq. 5.

    Parameters
    ----------
    Omega, p, xi0 :
        As in :func:`transmissibility`.  The phase is ``angle(T)``.

    Returns
    -------
    beta : ndarray
        Phase angle in radians, continuous from 0 at low frequency down
        towards -pi at high frequency.

    References
    ----------
    Eqs. 5 and 7 of the source paper.
    """
    W, N, alpha = _inputs(Omega, p, xi0)
    num = -alpha * W**3 * N
    den = -(N + 1.0) * W**4 + ((N + 1.0) ** 2 - alpha**2) * W**2 + alpha**2
    return np.arctan2(num, den)


def relative_transmissibility(Omega, p, xi0=None):
    """Complex relative transmissibility ``Z/X0 = (X - X0)/X0`` (eq. 5 minus 1).

    ``Z / X0 = Omega^2 (alpha + j Omega) / (alpha (1 - Omega^2) + j Omega (N + 1 - Omega^2))``,
    the ``gamma = 0`` case of eq. 23.

    Parameters
    ----------
    Omega, p, xi0 :
        As in :func:`transmissibility` (``Tz = T - 1``).

    Returns
    -------
    Tz : ndarray of complex
        ``Z e^{j(theta + phi)} / X0``.

    References
    ----------
    Eqs. 5 and 23 (gamma = 0) of the source paper.
    """
    W, N, alpha = _inputs(Omega, p, xi0)
    den = alpha * (1.0 - W**2) + 1j * W * (N + 1.0 - W**2)
    return W**2 * (alpha + 1j * W) / den


def denominator_terms(Omega, p, xi0=None):
    """The terms of the denominator of eq. 6, as plotted in Fig. 2.

    Parameters
    ----------
    Omega, p, xi0 :
        As in :func:`transmissibility`; each term broadcasts on its own:
        ``blocked`` does not contain ``xi0`` and keeps the shape of ``Omega``.

    Returns
    -------
    damped : ndarray
        ``alpha^2 (1 - Omega^2)^2``: vanishes at ``Omega = 1``, dominates for
        light damping (large ``alpha``).
    blocked : ndarray
        ``Omega^2 (N + 1 - Omega^2)^2``: vanishes at ``Omega = sqrt(N + 1)``,
        dominates for heavy damping (small ``alpha``, damper blocked).
    total : ndarray
        Their sum, the full denominator of eq. 6.

    References
    ----------
    Eq. 6 and Fig. 2 of the source paper.
    """
    W, N, alpha = _inputs(Omega, p, xi0)
    damped = alpha**2 * (1.0 - W**2) ** 2
    blocked = W**2 * (N + 1.0 - W**2) ** 2
    return damped, blocked, damped + blocked


def optimal_damping(p):
    """Damping ratio that minimises the peak of ``|T|`` (eq. 8).

    ``xi_opt = N sqrt(2 (N + 2)) / (4 (N + 1))``: the curve whose maximum sits
    at the invariant point of :func:`invariant_point`.

    Parameters
    ----------
    p : zener.Params
        Only ``N`` is used (``p.xi0`` is what this replaces).

    Returns
    -------
    xi_opt : float
        Optimal damping ratio.

    References
    ----------
    Eq. 8 of the source paper; [16], [17].
    """
    N = _ratio(p)
    return float(N * np.sqrt(2.0 * (N + 2.0)) / (4.0 * (N + 1.0)))


def isolation_frequency(p, xi0=None):
    """Frequency above which ``|T| < 1`` (eq. 9).

    ``Omega_iso^2 = (2(N+1) - alpha^2 + sqrt(D)) / 2`` with
    ``D = (alpha^2 + 2)^2 + 4 N (N + 2 - alpha^2)``, the nonzero root of
    ``|T|^2 = 1``.  For ``alpha^2 > 2 (N + 1)`` the equivalent form
    ``4 alpha^2 / (alpha^2 - 2(N+1) + sqrt(D))`` is used, which avoids the
    cancellation of the printed form at light damping.

    Parameters
    ----------
    p : zener.Params
        ``N`` and ``xi0`` are used.
    xi0 : array_like, optional
        Damping ratios (> 0) to use instead of ``p.xi0``.

    Returns
    -------
    Omega_iso : float or ndarray
        Of the shape of ``xi0`` (a scalar for ``xi0=None``); between
        ``sqrt(2)`` (``xi0 -> 0``) and ``sqrt(2 (N + 1))`` (``xi0 -> inf``).

    References
    ----------
    Eq. 9 of the source paper.
    """
    N, alpha = _group(p, xi0)
    a2 = alpha**2
    # D = (alpha^2 + 2)^2 + 4 N (N + 2 - alpha^2) = (alpha^2 - 2N + 2)^2 + 16 N: as a sum of
    # squares through hypot it neither cancels nor overflows (the printed form's
    # (alpha^2 + 2)^2 overflows for alpha > ~1e77 and gave Omega_iso = 0 there)
    s = np.hypot(a2 - 2.0 * N + 2.0, 4.0 * np.sqrt(N))
    k = a2 - 2.0 * (N + 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        # 4 alpha^2 / (k + s), scaled so that neither 4 alpha^2 nor k + s can overflow
        w = np.where(k > 0.0, a2 / (0.25 * k + 0.25 * s), 0.5 * (s - k))
    return np.sqrt(w)


def isolation_frequency_bounds(p):
    """Limits of eq. 9: ``(sqrt(2), sqrt(2 (N + 1)))`` for ``xi0 -> 0`` and ``xi0 -> inf``.

    Parameters
    ----------
    p : zener.Params
        Only ``N`` is used; ``xi0`` is what the limits are taken over.

    Returns
    -------
    Omega_low, Omega_high : float
        Lower and upper bound of the isolation frequency.

    References
    ----------
    Eq. 9 and the text after it in the source paper.
    """
    N = _ratio(p)
    return float(ISOLATION_FREQUENCY_SPRING_DAMPER), float(np.sqrt(2.0 * (N + 1.0)))


def asymptote(Omega, p):
    """High-frequency asymptote ``|T| ~ (1 + N) / Omega^2`` (eq. 10).

    Parameters
    ----------
    Omega : array_like
        Frequency ratio (> 0).
    p : zener.Params
        Only ``N`` is used: the asymptote does not depend on damping.

    Returns
    -------
    absT : ndarray
        The asymptote, of the shape of ``Omega``.

    References
    ----------
    Eq. 10 of the source paper.
    """
    W = checks.positive_array("Omega", Omega)
    return (1.0 + _ratio(p)) / W**2


def invariant_point(p):
    """Point through which ``|T|`` passes for every damping ratio (Section 6).

    ``|T|^2`` of eq. 6 is a ratio of two affine functions of ``alpha^2``; it is
    independent of ``alpha`` where they are proportional,
    ``(N + 1 - Omega^2) = -(N + 1)(1 - Omega^2)``, giving
    ``Omega_c = sqrt(2 (N + 1) / (N + 2))`` and ``|T_c| = (N + 2) / N``.

    Parameters
    ----------
    p : zener.Params
        Only ``N`` is used (``xi0`` is not: that is the point).

    Returns
    -------
    Omega_c : float
        Frequency of the invariant point.
    T_c : float
        Absolute transmissibility ``|X / X0|`` there.

    References
    ----------
    Section 6 (text before eq. 39) and Fig. 14 of the source paper; [16], [17].
    """
    N = _ratio(p)
    return float(np.sqrt(2.0 * (N + 1.0) / (N + 2.0))), float((N + 2.0) / N)


def relative_invariant_point(p):
    """Point through which ``|Z/X0|`` passes for every damping ratio.

    Eq. 23 with ``gamma = 0`` is independent of ``alpha`` where
    ``(1 - Omega^2)^2 = (N + 1 - Omega^2)^2``: ``Omega_c = sqrt((N + 2) / 2)``,
    ``Z_c / X0 = (N + 2) / N``; the ``gamma -> 0`` limit of eqs. 39-40.

    Parameters
    ----------
    p : zener.Params
        Only ``N`` is used; the point lies on the ``Z/X0`` curve of every
        ``xi0`` (and any ``X0``, the model being linear).

    Returns
    -------
    Omega_c : float
        Frequency of the invariant point of the relative motion.
    Zc_over_X0 : float
        Relative transmissibility ``|Z / X0|`` there.

    References
    ----------
    Eqs. 23 and 39-40 (gamma -> 0) of the source paper.
    """
    N = _ratio(p)
    return float(np.sqrt((N + 2.0) / 2.0)), float((N + 2.0) / N)
