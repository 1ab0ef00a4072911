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

**Cusps: where jumps begin, in closed form.**  Eq. 23 is the cubic
``G(w) = A w^3 + B w^2 + C w + D`` in ``w = 3/4 gamma Z^2`` with
``A = alpha^2 + Omega^2``, ``B = 2 (alpha^2 P + Omega^2 Q)``,
``C = alpha^2 P^2 + Omega^2 Q^2``, ``D = -3/4 gamma X0^2 Omega^4 A``
(``P = 1 - Omega^2``, ``Q = N + 1 - Omega^2``; :func:`zener.hbm.amplitudes`).  A cusp
is a triple root, ``G = A (w - w*)^3``: ``B^2 = 3 A C`` and ``D = B^3 / (27 A^2)``.
The first condition holds neither gamma nor X0 and is quadratic in
``r = alpha^2 / Omega^2``: ``P^2 r^2 + (8 P Q - 3 P^2 - 3 Q^2) r + Q^2 = 0``; the
second then gives ``gamma X0^2 = -32 (r P + Q)^3 / (81 (r + 1)^3 Omega^4)``.  So
for given ``N`` and damping the critical ``gamma X0^2`` are explicit at the roots
``Omega`` of the first condition (a quartic in ``Omega^2``), and for given ``N`` and
``gamma X0^2`` the critical dampings are the roots in ``Omega`` of one explicit
function, bracketed on a fixed fine grid and refined to machine precision (no
frequency grid of the caller's enters).
Only ``gamma X0^2`` matters (lengths in units of X0), in the balance of any order.

Every function takes the frequencies first (where it has any), then ``p``, a
:class:`zener.Params`; damping scans go through a broadcasting ``xi0``
argument, evaluated point for point as ``p.replace(xi0=...)`` (``None``, where
it is optional, means ``p.xi0``).

References
----------
Eqs. 23, 39-40, 48 and Appendix B of the source paper.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .._base import checks, params
from . import single_harmonic

__all__ = [
    "invariant_point",
    "optimal_damping",
    "cost",
    "discriminant_map",
    "Cusps",
    "cusps",
    "jump_free_range",
    "peak",
    "optimal_damping_bruteforce",
]

#: The parameters whose critical values for jumps :func:`cusps` gives.
CUSP_PARAMETERS = ("xi0", "X0", "gamma")
#: Frequencies of the bracketing grid of :func:`cusps` (per decade) ...
CUSP_GRID_PER_DECADE = 4000
#: ... over 10^-CUSP_DECADES .. 10^CUSP_DECADES.
CUSP_DECADES = 3
#: Bisections of each bracket: from the grid's spacing to the last bit.
CUSP_BISECTIONS = 60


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
        raise ValueError(
            f"N={N!r}, gamma={gamma!r}, X0={X0!r} put the invariant point "
            f"(Omega_c = {float(Wc):.4g}, Z_c = {float(Zc):.4g}) outside the double "
            f"range"
        )
    return float(Wc), float(Zc)


def _each_damping(p, xi0, fun):
    """``fun(p.replace(xi0=x))`` for each ``x`` of ``xi0`` (``None``: ``p.xi0``), shaped like
    ``xi0``."""
    xi = params.damping(p, xi0)
    if xi0 is None:
        return np.asarray(fun(p), dtype=float)
    out = np.empty(xi.shape)
    for i, x in np.ndenumerate(xi):
        out[i] = fun(p.replace(xi0=x))
    return out


def _damping_grid(xi0):
    """A damping-ratio grid as a flat, non-empty float array, each element > 0."""
    return _nonempty("xi0", checks.positive_array("xi0", xi0).ravel())


def _nonempty(name, arr):
    """``arr`` if it has an element, else ValueError naming ``name``."""
    if arr.size == 0:
        raise ValueError(
            f"{name} must not be empty (a grid to search needs at least one "
            f"point), got an empty array"
        )
    return arr


def _frequency_grid(Omega):
    """A frequency grid to search on: a non-empty float array, each element finite and > 0."""
    return _nonempty("Omega", checks.positive_array("Omega", Omega))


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
    return _invariant(params.check(p))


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
    p = params.check(p)
    N, gamma, X0 = p.N, p.gamma, p.X0
    Wc, Zc = _invariant(p)
    if not 6.0 * gamma * X0 * X0 > -8.0:
        raise ValueError(
            f"gamma * X0^2 must be > -4/3 for an optimum to exist, got {gamma * X0 * X0!r}"
        )
    # Z_c - X0 without the cancellation of the difference (Z_c -> X0 as N grows):
    # X0 (N + 2)(8 + 6 gamma X0^2) / ((N + 4 + sqrt(disc)) (N + sqrt(disc)))
    root = np.sqrt(N * N - 6.0 * gamma * X0 * X0 * (N + 2.0))
    excess = X0 * ((N + 2.0) / (N + 4.0 + root)) * ((8.0 + 6.0 * gamma * X0 * X0) / (N + root))
    alpha = np.sqrt(Zc * (0.5 * N + Wc * Wc)) / np.sqrt(excess)
    xi0 = float(N / (2.0 * alpha))
    if not xi0 > 0.0 or not np.isfinite(alpha):
        raise ValueError(
            f"N={N!r}: the optimum damping N / (2 alpha_opt) underflows "
            f"(alpha_opt = {float(alpha):.3g}); no Params can hold it"
        )
    # > 0, not >= 0: for |gamma| < ~1e-150 eq. 42 (~gamma^2) underflows to 0 on a one-root curve
    if gamma != 0.0 and single_harmonic.discriminant(Wc, p.replace(xi0=xi0)) > 0.0:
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
            Z = single_harmonic.amplitudes(Wc, q)
        if not np.isfinite(Z).any():
            raise ValueError(
                f"N={q.N!r}, gamma={q.gamma!r}, X0={q.X0!r}, xi0={q.xi0!r} put the invariant "
                f"point at Omega_c = {Wc:.4g}, Z_c = {Zc:.4g}, where eq. 24 has no root in "
                f"double precision (its terms ~Omega_c^6, Z_c^2 over- or underflow)"
            )
        return single_harmonic.slope(Wc, q)[np.nanargmin(np.abs(Z - Zc))] ** 2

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
    W = checks.positive_array("Omega", Omega).ravel()
    p = params.check(p)
    xi = _damping_grid(xi0)
    if W.size == 0:
        return np.empty((xi.size, 0))
    return np.array([np.sign(single_harmonic.discriminant(W, p.replace(xi0=x))) for x in xi])


@dataclasses.dataclass(frozen=True)
class Cusps:
    """Critical values of a parameter for jumps: where the two folds of the response
    meet and vanish.

    Attributes
    ----------
    parameter : str
    q : ndarray
        The critical values, ascending.
    Omega : ndarray
        The frequency of each cusp.
    Z : ndarray
        Its amplitude ``Z/X0`` (the triple root of eq. 24).
    jumps_beyond : ndarray of bool
        Whether the response jumps just beyond ``q`` (larger ``|q|``), else just short
        of it.
    """

    parameter: str
    q: np.ndarray
    Omega: np.ndarray
    Z: np.ndarray
    jumps_beyond: np.ndarray


def _cusp_ratio(W2, N):
    """The roots ``r = alpha^2 / Omega^2`` of ``B^2 = 3 A C`` at ``Omega^2 = W2``, shape
    ``(..., 2)``, NaN where not real and positive."""
    P, Q = 1.0 - W2, N + 1.0 - W2
    b = 8.0 * P * Q - 3.0 * P * P - 3.0 * Q * Q
    disc = b * b - 4.0 * P * P * Q * Q
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(disc)
        r = np.stack([(-b - root) / (2.0 * P * P), (-b + root) / (2.0 * P * P)], axis=-1)
    return np.where(np.isfinite(r) & (r > 0.0), r, np.nan)


def _cusp_g(W2, r, N):
    """``gamma X0^2`` of the cusp at ``Omega^2 = W2``, ``alpha^2 = r W2``."""
    P, Q = 1.0 - W2, N + 1.0 - W2
    return -32.0 * (r * P + Q) ** 3 / (81.0 * (r + 1.0) ** 3 * W2 * W2)


def _cusp_Z(W2, r, N, g):
    """``Z/X0`` of the triple root ``w* = -B / (3 A)``, ``w = 3/4 gamma X0^2 (Z/X0)^2``."""
    P, Q = 1.0 - W2, N + 1.0 - W2
    w = -2.0 * (r * P + Q) / (3.0 * (r + 1.0))
    with np.errstate(invalid="ignore"):
        return np.sqrt(w / (single_harmonic.HARMONIC_CUBIC * g))


def _jumps_beyond(p, parameter, q, W):
    """Whether single-harmonic balance has three roots near ``W`` just beyond ``q``."""
    grid = np.geomspace(W / 1.1, W * 1.1, 20001)
    beyond = p.replace(**{parameter: float(q * 1.02)})
    return bool(np.any(single_harmonic.discriminant(grid, beyond) > 0.0))


def cusps(p, parameter: str = "xi0") -> Cusps:
    """The critical values of ``xi0``, ``X0`` or ``gamma`` for jumps, in closed form:
    the triple roots of eq. 24 (see the module docstring).

    Parameters
    ----------
    p : Params
        The other parameters.
    parameter : {"xi0", "X0", "gamma"}, optional

    Returns
    -------
    Cusps
        For ``xi0`` at the paper's Fig. 16 (b) (N = 3, gamma = -0.1, X0 = 1): 0.16803
        near the first resonance and 3.76835 near ``sqrt(N + 1)``, the ends of the
        jump-free band (:func:`jump_free_range`).

    References
    ----------
    Eqs. 23-24, 42 and Fig. 16 of the source paper.
    """
    p = params.check(p)
    parameter = checks.choice("parameter", parameter, CUSP_PARAMETERS)
    N, g = p.N, p.gamma * p.X0 * p.X0
    found = []  # (q, Omega, r)
    if parameter == "xi0":
        if g == 0.0:
            return Cusps(parameter, np.empty(0), np.empty(0), np.empty(0), np.empty(0, dtype=bool))
        W = np.logspace(-CUSP_DECADES, CUSP_DECADES, 2 * CUSP_DECADES * CUSP_GRID_PER_DECADE + 1)
        for k in range(2):

            def excess(w, k=k):
                r = _cusp_ratio(w * w, N)[..., k]
                return _cusp_g(w * w, r, N) - g

            f = excess(W)
            s = np.sign(f)
            i = np.flatnonzero(np.isfinite(f[:-1]) & np.isfinite(f[1:]) & (s[:-1] * s[1:] < 0.0))
            a, b, sa = W[i], W[i + 1], s[i]
            for _ in range(CUSP_BISECTIONS):  # to the last bit: each bracket halves
                m = 0.5 * (a + b)
                same = np.sign(excess(m)) == sa
                a, b = np.where(same, m, a), np.where(same, b, m)
            for w in 0.5 * (a + b):
                r = _cusp_ratio(w * w, N)[k]
                found.append((N / (2.0 * np.sqrt(r) * w), w, r))
    else:
        a2 = p.alpha**2
        # B^2 = 3 A C with alpha^2 fixed: P^2 a2^2 + W2 (8PQ - 3P^2 - 3Q^2) a2 + W2^2 Q^2 = 0,
        # a quartic in W2 = Omega^2 (P = 1 - W2, Q = N + 1 - W2)
        P, Q = np.polynomial.Polynomial([1.0, -1.0]), np.polynomial.Polynomial([N + 1.0, -1.0])
        W2 = np.polynomial.Polynomial([0.0, 1.0])
        quartic = a2 * a2 * P**2 + a2 * W2 * (8.0 * P * Q - 3.0 * P**2 - 3.0 * Q**2) + W2**2 * Q**2
        for root in quartic.roots():
            if abs(root.imag) > 1e-12 * abs(root) or not root.real > 0.0:
                continue
            w2 = root.real
            gc = _cusp_g(w2, a2 / w2, N)
            value = (
                gc / (p.X0 * p.X0)
                if parameter == "gamma"
                else np.sqrt(gc / p.gamma)
                if p.gamma != 0.0 and gc / p.gamma > 0.0
                else np.nan
            )
            if np.isfinite(value):
                found.append((value, np.sqrt(w2), a2 / w2))
    found.sort()
    q = np.array([f[0] for f in found])
    W = np.array([f[1] for f in found])
    r = np.array([f[2] for f in found])
    Z = np.array(
        [
            _cusp_Z(w * w, ri, N, g if parameter == "xi0" else _cusp_g(w * w, ri, N))
            for w, ri in zip(W, r)
        ]
    )
    beyond = np.array([_jumps_beyond(p, parameter, qi, wi) for qi, wi in zip(q, W)], dtype=bool)
    return Cusps(parameter, q, W, Z, beyond)


def jump_free_range(p):
    """The band of damping ratios without jumps (Fig. 16 b): between the cusps of eq. 24.

    Parameters
    ----------
    p : zener.Params
        ``N``, ``gamma`` and ``X0`` are used; ``xi0`` is what the band is of.

    Returns
    -------
    xi0_low, xi0_high : float
        The cusp below which the response jumps (near the first resonance; 0 if
        none) and the one above which it jumps again (near ``sqrt(N + 1)``; inf if
        none): for N = 3, gamma = -0.1, X0 = 1, 0.16803 and 3.76835.  NaN, NaN if
        the response jumps at every damping in between.

    References
    ----------
    Eq. 42 and Fig. 16 of the source paper.
    """
    c = cusps(p, "xi0")
    below, beyond = c.q[~c.jumps_beyond], c.q[c.jumps_beyond]
    lo = float(below.max()) if below.size else 0.0
    hi = float(beyond.min()) if beyond.size else np.inf
    return (lo, hi) if lo < hi else (np.nan, np.nan)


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
        Z = single_harmonic.amplitudes(W, q)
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
