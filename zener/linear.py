"""The linear Zener isolator under base excitation (paper Section 2).

A mass on a spring ``k`` in parallel with a damper ``c`` in series with a
second spring ``N k``.  With ``alpha = N / (2 xi0)`` and the frequency ratio
``Omega = omega / omega0`` the absolute displacement transmissibility is
(eq. 5)

    T = X / X0 = (alpha + j Omega (N + 1)) / (alpha (1 - Omega^2) + j Omega (N + 1 - Omega^2)).

Every function accepts NumPy arrays for ``Omega`` (and for ``N`` and ``xi0``
where stated) and broadcasts.  Frequencies must be finite and > 0, ``N`` and
``xi0`` finite and > 0; a bad value raises ValueError naming the parameter.

References
----------
Eqs. 5-10 and Section 6 (linear invariant point) of the source paper
(``paper/zener-nonlinear-stiffness.md``); Brennan et al., J. Sound Vib. 309
(2008) 823-837 [17].
"""
from __future__ import annotations

import numpy as np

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

#: Isolation frequency of the plain spring-damper isolator, |T| < 1 above it (Section 1).
ISOLATION_FREQUENCY_SPRING_DAMPER = np.sqrt(2.0)


def _check_positive_array(name, value):
    """Return ``value`` as a float ndarray, or raise ValueError naming ``name``.

    Every element must be finite and > 0.  Shared by the analytic modules for
    frequencies, amplitudes and array-valued parameters.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be real numbers, got {value!r}") from None
    bad = ~np.isfinite(arr) | (arr <= 0.0)
    if np.any(bad):
        first = arr[bad].flat[0]
        raise ValueError(f"{name} must be finite and > 0, got {first!r}")
    return arr


def _alpha(N, xi0):
    """``alpha = N / (2 xi0)`` (eq. 5) after validating ``N`` and ``xi0``."""
    N = _check_positive_array("N", N)
    xi0 = _check_positive_array("xi0", xi0)
    return N, N / (2.0 * xi0)


def transmissibility(Omega, N, xi0):
    """Complex absolute displacement transmissibility ``X/X0`` (eq. 5).

    Parameters
    ----------
    Omega : array_like
        Frequency ratio ``omega / omega0`` (> 0).
    N : array_like
        Stiffness ratio ``k2 / k`` (> 0).
    xi0 : array_like
        Damping ratio ``c / (2 m omega0)`` (> 0).

    Returns
    -------
    T : ndarray of complex
        ``X e^{j beta} / X0``, broadcast over the inputs.

    References
    ----------
    Eq. 5 of the source paper.
    """
    W = _check_positive_array("Omega", Omega)
    N, alpha = _alpha(N, xi0)
    num = alpha + 1j * W * (N + 1.0)
    den = alpha * (1.0 - W**2) + 1j * W * (N + 1.0 - W**2)
    return num / den


def magnitude(Omega, N, xi0):
    """Magnitude ``|T|`` of the absolute transmissibility (eq. 6).

    Parameters
    ----------
    Omega, N, xi0 : array_like
        As in :func:`transmissibility`.

    Returns
    -------
    absT : ndarray
        ``|X / X0|``.

    References
    ----------
    Eq. 6 of the source paper.
    """
    W = _check_positive_array("Omega", Omega)
    N, alpha = _alpha(N, xi0)
    num = W**2 * (N + 1.0) ** 2 + alpha**2
    den = alpha**2 * (1.0 - W**2) ** 2 + W**2 * (N + 1.0 - W**2) ** 2
    return np.sqrt(num / den)


def phase(Omega, N, xi0):
    """Phase ``beta`` of ``x`` relative to the base ``x0``, in (-pi, pi] (eq. 7).

    Eq. 7 prints ``beta = atan(num / den)`` with ``num = -alpha N Omega^3`` and
    ``den = -(N+1) Omega^4 + ((N+1)^2 - alpha^2) Omega^2 + alpha^2``; the
    ratio loses the quadrant once ``den < 0``.  Here ``beta = atan2(num, den)``,
    which equals ``angle(T)`` of eq. 5.

    Parameters
    ----------
    Omega, N, xi0 : array_like
        As in :func:`transmissibility`.

    Returns
    -------
    beta : ndarray
        Phase angle in radians, continuous from 0 at low frequency down
        towards -pi at high frequency.

    References
    ----------
    Eqs. 5 and 7 of the source paper.
    """
    W = _check_positive_array("Omega", Omega)
    N, alpha = _alpha(N, xi0)
    num = -alpha * W**3 * N
    den = -(N + 1.0) * W**4 + ((N + 1.0) ** 2 - alpha**2) * W**2 + alpha**2
    return np.arctan2(num, den)


def relative_transmissibility(Omega, N, xi0):
    """Complex relative transmissibility ``Z/X0 = (X - X0)/X0`` (eq. 5 minus 1).

    ``Z / X0 = Omega^2 (alpha + j Omega) / (alpha (1 - Omega^2) + j Omega (N + 1 - Omega^2))``,
    the ``gamma = 0`` case of eq. 23.

    Parameters
    ----------
    Omega, N, xi0 : array_like
        As in :func:`transmissibility`.

    Returns
    -------
    Tz : ndarray of complex
        ``Z e^{j(theta + phi)} / X0``.

    References
    ----------
    Eqs. 5 and 23 (gamma = 0) of the source paper.
    """
    W = _check_positive_array("Omega", Omega)
    N, alpha = _alpha(N, xi0)
    den = alpha * (1.0 - W**2) + 1j * W * (N + 1.0 - W**2)
    return W**2 * (alpha + 1j * W) / den


def denominator_terms(Omega, N, xi0):
    """The terms of the denominator of eq. 6, as plotted in Fig. 2.

    Parameters
    ----------
    Omega, N, xi0 : array_like
        As in :func:`transmissibility`.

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
    W = _check_positive_array("Omega", Omega)
    N, alpha = _alpha(N, xi0)
    damped = alpha**2 * (1.0 - W**2) ** 2
    blocked = W**2 * (N + 1.0 - W**2) ** 2
    return damped, blocked, damped + blocked


def optimal_damping(N):
    """Damping ratio that minimises the peak of ``|T|`` (eq. 8).

    ``xi_opt = N sqrt(2 (N + 2)) / (4 (N + 1))``: the curve whose maximum sits
    at the invariant point of :func:`invariant_point`.

    Parameters
    ----------
    N : array_like
        Stiffness ratio (> 0).

    Returns
    -------
    xi_opt : ndarray
        Optimal damping ratio.

    References
    ----------
    Eq. 8 of the source paper; [16], [17].
    """
    N = _check_positive_array("N", N)
    return N * np.sqrt(2.0 * (N + 2.0)) / (4.0 * (N + 1.0))


def isolation_frequency(N, xi0):
    """Frequency above which ``|T| < 1`` (eq. 9).

    ``Omega_iso^2 = (2(N+1) - alpha^2 + sqrt(D)) / 2`` with
    ``D = (alpha^2 + 2)^2 + 4 N (N + 2 - alpha^2)``, the nonzero root of
    ``|T|^2 = 1``.  For ``alpha^2 > 2 (N + 1)`` the equivalent form
    ``4 alpha^2 / (alpha^2 - 2(N+1) + sqrt(D))`` is used, which avoids the
    cancellation of the printed form at light damping.

    Parameters
    ----------
    N, xi0 : array_like
        Stiffness and damping ratios (> 0).

    Returns
    -------
    Omega_iso : ndarray
        Between ``sqrt(2)`` (``xi0 -> 0``) and ``sqrt(2 (N + 1))`` (``xi0 -> inf``).

    References
    ----------
    Eq. 9 of the source paper.
    """
    N, alpha = _alpha(N, xi0)
    a2 = alpha**2
    s = np.sqrt((a2 + 2.0) ** 2 + 4.0 * N * (N + 2.0 - a2))
    k = a2 - 2.0 * (N + 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(k > 0.0, 4.0 * a2 / (k + s), 0.5 * (s - k))
    return np.sqrt(w)


def isolation_frequency_bounds(N):
    """Limits of eq. 9: ``(sqrt(2), sqrt(2 (N + 1)))`` for ``xi0 -> 0`` and ``xi0 -> inf``.

    Parameters
    ----------
    N : array_like
        Stiffness ratio (> 0).

    Returns
    -------
    Omega_low, Omega_high : ndarray
        Lower and upper bound of the isolation frequency.

    References
    ----------
    Eq. 9 and the text after it in the source paper.
    """
    N = _check_positive_array("N", N)
    return np.full_like(N, ISOLATION_FREQUENCY_SPRING_DAMPER), np.sqrt(2.0 * (N + 1.0))


def asymptote(Omega, N):
    """High-frequency asymptote ``|T| ~ (1 + N) / Omega^2`` (eq. 10).

    Parameters
    ----------
    Omega : array_like
        Frequency ratio (> 0).
    N : array_like
        Stiffness ratio (> 0).

    Returns
    -------
    absT : ndarray
        The asymptote, independent of damping.

    References
    ----------
    Eq. 10 of the source paper.
    """
    W = _check_positive_array("Omega", Omega)
    N = _check_positive_array("N", N)
    return (1.0 + N) / W**2


def invariant_point(N):
    """Point through which ``|T|`` passes for every damping ratio (Section 6).

    ``|T|^2`` of eq. 6 is a ratio of two affine functions of ``alpha^2``; it is
    independent of ``alpha`` where they are proportional,
    ``(N + 1 - Omega^2) = -(N + 1)(1 - Omega^2)``, giving
    ``Omega_c = sqrt(2 (N + 1) / (N + 2))`` and ``|T_c| = (N + 2) / N``.

    Parameters
    ----------
    N : array_like
        Stiffness ratio (> 0).

    Returns
    -------
    Omega_c, T_c : ndarray
        Frequency and absolute transmissibility of the invariant point.

    References
    ----------
    Section 6 (text before eq. 39) and Fig. 14 of the source paper; [16], [17].
    """
    N = _check_positive_array("N", N)
    return np.sqrt(2.0 * (N + 1.0) / (N + 2.0)), (N + 2.0) / N


def relative_invariant_point(N):
    """Point through which ``|Z/X0|`` passes for every damping ratio.

    Eq. 23 with ``gamma = 0`` is independent of ``alpha`` where
    ``(1 - Omega^2)^2 = (N + 1 - Omega^2)^2``: ``Omega_c = sqrt((N + 2) / 2)``,
    ``Z_c / X0 = (N + 2) / N``; the ``gamma -> 0`` limit of eqs. 39-40.

    Parameters
    ----------
    N : array_like
        Stiffness ratio (> 0).

    Returns
    -------
    Omega_c, Zc_over_X0 : ndarray
        Frequency and relative transmissibility of the invariant point.

    References
    ----------
    Eqs. 23 and 39-40 (gamma -> 0) of the source paper.
    """
    N = _check_positive_array("N", N)
    return np.sqrt((N + 2.0) / 2.0), (N + 2.0) / N
