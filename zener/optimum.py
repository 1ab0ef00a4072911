"""Invariant point and optimum damping of the nonlinear Zener isolator (Section 6, Appendix B).

Eq. 23 multiplied out is affine in ``alpha^2``:

    alpha^2 [Z^2 (1 - Omega^2 + g Z^2)^2 - X0^2 Omega^4]
      + Omega^2 [Z^2 (N + 1 - Omega^2 + g Z^2)^2 - X0^2 Omega^4] = 0,   g = 3/4 gamma,

so a point lies on the response curve for every damping ratio exactly when
both brackets vanish.  Since ``N != 0`` that needs
``1 - Omega^2 + g Z^2 = -(N + 1 - Omega^2 + g Z^2) = -N/2`` and
``Z N / 2 = X0 Omega^2``, i.e.

    Omega_c^2 = N Z_c / (2 X0),     3 gamma X0 Z_c^2 - 2 N Z_c + 2 (N + 2) X0 = 0,

whose root continuous with the linear point ``Z_c = X0 (N + 2)/N`` is

    Z_c = (N - sqrt(N^2 - 6 gamma X0^2 (N + 2))) / (3 gamma X0)
        = 2 (N + 2) X0 / (N + sqrt(N^2 - 6 gamma X0^2 (N + 2))).

(Eq. 39 prints ``6 gamma X0 (N - 2)`` under the root.)  The slope of the
curve there, from implicit differentiation of eq. 23, vanishes for

    alpha_opt^2 = Z_c (N/2 + Omega_c^2) / (Z_c - X0),    xi0_opt = N / (2 alpha_opt),

the zero of the cost function of eq. 48.  ``Z`` is a length (unit of ``X0``).

Every function takes the frequencies first (where it has any), then ``p``, a
:class:`zener.Params`; damping scans go through a broadcasting ``xi0``
argument, evaluated point for point as ``p.replace(xi0=...)`` (``None``, where
it is optional, means ``p.xi0``).

References
----------
Eqs. 23, 39-40, 48 and Appendix B of the source paper.
"""
from __future__ import annotations

import numpy as np

from . import _checks, hbm

__all__ = [
    "invariant_point",
    "optimal_damping",
    "cost",
    "discriminant_map",
    "jump_free_range",
    "peak",
    "optimal_damping_bruteforce",
]


def _invariant(p):
    """``(Omega_c, Z_c)`` of a validated ``p``; ValueError if none exists."""
    N, gamma, X0 = p.N, p.gamma, p.X0
    disc = N * N - 6.0 * gamma * X0 * X0 * (N + 2.0)
    if disc < 0.0:
        raise ValueError(
            f"gamma must be <= N^2 / (6 X0^2 (N + 2)) = {N * N / (6.0 * X0 * X0 * (N + 2.0))!r} "
            f"for an invariant point to exist, got {gamma!r}"
        )
    Zc = 2.0 * (N + 2.0) * X0 / (N + np.sqrt(disc))
    Wc = np.sqrt(N * Zc / (2.0 * X0))
    if not (np.isfinite(Wc) and Wc > 0.0 and np.isfinite(Zc) and Zc > 0.0):
        raise ValueError(f"N={N!r}, gamma={gamma!r}, X0={X0!r} put the invariant point "
                         f"(Omega_c = {float(Wc):.4g}, Z_c = {float(Zc):.4g}) outside the double "
                         f"range")
    return float(Wc), float(Zc)


def _each_damping(p, xi0, fun):
    """``fun(p.replace(xi0=x))`` for each ``x`` of ``xi0`` (``None``: ``p.xi0``), shaped like ``xi0``."""
    xi = _checks.damping(p, xi0)
    if xi0 is None:
        return np.asarray(fun(p), dtype=float)
    out = np.empty(xi.shape)
    for i, x in np.ndenumerate(xi):
        out[i] = fun(p.replace(xi0=x))
    return out


def _damping_grid(xi0):
    """A damping-ratio grid as a flat, non-empty float array, each element > 0."""
    return _nonempty("xi0", _checks.positive_array("xi0", xi0).ravel())


def _nonempty(name, arr):
    """``arr`` if it has an element, else ValueError naming ``name``."""
    if arr.size == 0:
        raise ValueError(f"{name} must not be empty (a grid to search needs at least one "
                         f"point), got an empty array")
    return arr


def _frequency_grid(Omega):
    """A frequency grid to search on: a non-empty float array, each element finite and > 0."""
    return _nonempty("Omega", _checks.positive_array("Omega", Omega))


def invariant_point(p):
    """Point ``(Omega_c, Z_c)`` shared by the response curves of every ``xi0``.

    Parameters
    ----------
    p : zener.Params
        ``N``, ``gamma`` and ``X0`` are used; ``xi0`` is not (that is the point).

    Returns
    -------
    Omega_c : float
        Frequency of the invariant point, ``sqrt(N Z_c / (2 X0))``.
    Z_c : float
        Amplitude (length) of the invariant point; ``Z_c / X0 -> (N + 2)/N``
        as ``gamma -> 0``.

    Raises
    ------
    ValueError
        If ``gamma > N^2 / (6 X0^2 (N + 2))`` (hardening too strong: no real point).

    References
    ----------
    Eqs. 23 and 39-40 of the source paper (derived here from eq. 23; the
    printed eqs. 39-40 differ, see docs/validation.md).
    """
    return _invariant(_checks.params(p))


def optimal_damping(p):
    """Damping ratio for which the response has zero slope at the invariant point (eq. 48).

    Every curve passes through ``(Omega_c, Z_c)``, so its peak is at least
    ``Z_c``; the curve whose maximum sits there (``dZ/dOmega = 0`` at
    ``Omega_c``, the zero of eq. 48's cost) has the smallest peak, provided
    that zero-slope point is the curve's global maximum (checked for the
    paper's case against :func:`optimal_damping_bruteforce`).  Setting
    ``dF/dOmega = 0`` for the factored eq. 23 at the invariant point gives
    ``alpha^2 = Z_c (N/2 + Omega_c^2) / (Z_c - X0)`` in closed form.  The
    paper's constraint of a single root (``Delta < 0`` at ``Omega_c``) is
    checked.  Its second constraint is printed as ``p < 0`` (eq. 43), but the
    cost function of Appendix B uses ``asinh`` and ``sqrt(p)``, i.e. eq. 44
    with ``p > 0``, which is what holds at the optimum (for N = 3,
    gamma = -0.1, X0 = 1, ``p > 0`` at ``Omega_c`` only for
    0.232 < xi0 < 3.27, an interval containing the optimum 0.456).

    Parameters
    ----------
    p : zener.Params
        ``N``, ``gamma`` and ``X0`` are used; ``p.xi0`` is what this replaces.

    Returns
    -------
    xi0_opt : float
        ``N / (2 alpha)``.

    Raises
    ------
    ValueError
        If there is no invariant point, if ``Z_c <= X0`` (``gamma X0^2 <= -4/3``:
        no positive ``alpha^2``), or if at the optimum ``Omega_c`` lies in a
        three-root region (the paper's constraint ``Delta < 0`` fails).

    References
    ----------
    Eqs. 39-40, 42, 45, 48 and Appendix B of the source paper.
    """
    p = _checks.params(p)
    N, gamma, X0 = p.N, p.gamma, p.X0
    Wc, Zc = _invariant(p)
    if not 6.0 * gamma * X0 * X0 > -8.0:
        raise ValueError(f"gamma * X0^2 must be > -4/3 for an optimum to exist, got {gamma * X0 * X0!r}")
    # Z_c - X0 without the cancellation of the difference (Z_c -> X0 as N grows):
    # X0 (N + 2)(8 + 6 gamma X0^2) / ((N + 4 + sqrt(disc)) (N + sqrt(disc)))
    root = np.sqrt(N * N - 6.0 * gamma * X0 * X0 * (N + 2.0))
    excess = X0 * ((N + 2.0) / (N + 4.0 + root)) * ((8.0 + 6.0 * gamma * X0 * X0) / (N + root))
    alpha = np.sqrt(Zc * (0.5 * N + Wc * Wc)) / np.sqrt(excess)
    xi0 = float(N / (2.0 * alpha))
    if not xi0 > 0.0 or not np.isfinite(alpha):
        raise ValueError(f"N={N!r}: the optimum damping N / (2 alpha_opt) underflows "
                         f"(alpha_opt = {float(alpha):.3g}); no Params can hold it")
    # > 0, not >= 0: for |gamma| < ~1e-150 eq. 42 (~gamma^2) underflows to 0 on a one-root curve
    if gamma != 0.0 and hbm.discriminant(Wc, p.replace(xi0=xi0)) > 0.0:
        raise ValueError(
            f"for N={N!r}, gamma={gamma!r}, X0={X0!r} the zero-slope curve has three roots at "
            f"Omega_c={Wc!r} (Delta >= 0): the paper's constraint Delta < 0 fails"
        )
    return xi0


def cost(p, xi0=None):
    """Cost function of eq. 48: ``J = (dZ_0/dOmega)^2`` at ``Omega_c``.

    ``Z_0`` is the branch through the invariant point; its slope is computed
    by implicit differentiation of eq. 23 (:func:`zener.hbm.slope`) instead of
    the closed form of Appendix B (eq. B.1).

    Parameters
    ----------
    p : zener.Params
        Model parameters.
    xi0 : array_like, optional
        Damping ratios (> 0) at which to evaluate ``J`` instead of ``p.xi0``.

    Returns
    -------
    J : ndarray
        Of the shape of ``xi0`` (0-d for ``xi0=None``); zero at
        :func:`optimal_damping`.

    References
    ----------
    Eq. 48 and Appendix B of the source paper.
    """
    Wc, Zc = invariant_point(p)

    def slope_squared(q):
        with np.errstate(over="ignore", invalid="ignore"):  # overflow: the case raised below
            Z = hbm.amplitudes(Wc, q)
        if not np.isfinite(Z).any():
            raise ValueError(
                f"N={q.N!r}, gamma={q.gamma!r}, X0={q.X0!r}, xi0={q.xi0!r} put the invariant "
                f"point at Omega_c = {Wc:.4g}, Z_c = {Zc:.4g}, where eq. 24 has no root in "
                f"double precision (its terms ~Omega_c^6, Z_c^2 over- or underflow)")
        return hbm.slope(Wc, q)[np.nanargmin(np.abs(Z - Zc))] ** 2

    return _each_damping(p, xi0, slope_squared)


def discriminant_map(Omega, p, xi0):
    """Sign of the discriminant of eq. 24 on an (xi0, Omega) grid (Fig. 16b).

    Parameters
    ----------
    Omega : array_like
        Frequency grid (> 0), flattened.
    p : zener.Params
        ``N``, ``gamma`` and ``X0`` are used; ``xi0`` is scanned.
    xi0 : array_like
        Damping-ratio grid (> 0), flattened.

    Returns
    -------
    sign : ndarray, shape ``(len(xi0), len(Omega))``
        ``+1`` where eq. 24 has three real roots (jumps possible), ``-1``
        where it has one, from eq. 42.

    References
    ----------
    Eqs. 41-42 and Fig. 16 of the source paper.
    """
    W = _checks.positive_array("Omega", Omega).ravel()
    p = _checks.params(p)
    xi = _damping_grid(xi0)
    if W.size == 0:
        return np.empty((xi.size, 0))
    return np.array([np.sign(hbm.discriminant(W, p.replace(xi0=x))) for x in xi])


def jump_free_range(Omega, p, xi0):
    """Damping ratios for which eq. 24 has a single root at every frequency of a grid.

    The paper (Section 6, Fig. 16b) notes a band of ``xi0`` where the
    discriminant (eq. 42) is negative whatever the frequency: no three-root
    region, no jumps.  This returns that band as seen on the given grids.

    Parameters
    ----------
    Omega : array_like
        Frequency grid (> 0) to check.
    p : zener.Params
        ``N``, ``gamma`` and ``X0`` are used; ``xi0`` is scanned.
    xi0 : array_like
        Ascending damping-ratio grid (> 0).

    Returns
    -------
    xi0_low, xi0_high : float
        Smallest and largest grid ``xi0`` with ``Delta < 0`` at every ``Omega``
        (NaN, NaN if there is none).  The band is assumed contiguous.

    References
    ----------
    Eq. 42 and Fig. 16 of the source paper.
    """
    xi = _damping_grid(xi0)
    ok = np.all(discriminant_map(_frequency_grid(Omega), p, xi) < 0, axis=1)
    if not ok.any():
        return np.nan, np.nan
    return float(xi[ok].min()), float(xi[ok].max())


def peak(Omega, p, xi0=None):
    """Peak amplitude ``max_Omega Z`` over all branches of eq. 24.

    Parameters
    ----------
    Omega : array_like
        Frequency grid (> 0) on which the peak is sought.
    p : zener.Params
        Model parameters.
    xi0 : array_like, optional
        Damping ratios (> 0) at which to find the peak instead of ``p.xi0``.

    Returns
    -------
    Z_peak : ndarray
        Of the shape of ``xi0`` (0-d for ``xi0=None``); a length.  NaN where
        no branch is found on the grid.  ``Omega`` must not be empty.

    References
    ----------
    Eqs. 24 and 48 of the source paper.
    """
    W = _frequency_grid(Omega)

    def highest(q):
        Z = hbm.amplitudes(W, q)
        top = np.max(np.where(np.isfinite(Z), Z, -np.inf))
        return top if top > -np.inf else np.nan

    return _each_damping(p, xi0, highest)


def optimal_damping_bruteforce(Omega, p, xi0):
    """Brute-force cross-check of eq. 48: the ``xi0`` of the grid with the lowest peak.

    Parameters
    ----------
    Omega : array_like
        Frequency grid (> 0) on which each peak is sought.
    p : zener.Params
        ``N``, ``gamma`` and ``X0`` are used; ``xi0`` is scanned.
    xi0 : array_like
        Grid of damping ratios (> 0), flattened.

    Returns
    -------
    xi0_best : float
        Grid value with the smallest peak of ``Z``.
    Z_peak : float
        That peak (a length); bounded below by ``Z_c``.

    References
    ----------
    Eq. 48 of the source paper.
    """
    xi = _damping_grid(xi0)
    pk = peak(Omega, p, xi)
    i = int(np.argmin(pk))
    return float(xi[i]), float(pk[i])
