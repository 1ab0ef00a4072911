"""Single-harmonic balance of the nonlinear Zener isolator (paper Section 4, Appendix A).

With ``z = Z cos(Omega tau + phi + theta)`` in eq. 18 and ``g = 3/4 gamma``,
balancing the first harmonic gives eqs. 21-22,

    alpha Z (1 - Omega^2 + g Z^2)      =  A cos(theta),
    -Omega Z (N + 1 - Omega^2 + g Z^2) =  A sin(theta),    A = X0 Omega^2 sqrt(alpha^2 + Omega^2),

whose sum of squares is eq. 23, a cubic in ``Z^2`` (eq. 24, coefficients of
Appendix A) or in ``Omega^2`` (eq. 25).

Units: ``Z``, ``X``, ``X1``, ``Z1`` (and ``X0``) are lengths, in the unit in
which ``gamma`` is ``k0 / k`` (``1/length^2``), exactly as in eqs. 23-29
(Appendix A's ``d`` carries ``X0^2``).  The ratios ``Z/X0`` etc. that the paper
plots and that :func:`zener.sweep` returns are the ``*_over_X0`` properties of
:class:`Response`.

References
----------
Eqs. 18-29, 41-47 and Appendix A of the source paper.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._base import checks, params
from .cubic import (
    DOUBLE_ROOT_TOL,
    NEWTON_STEPS,
    bracketed_newton,
    closed_form,
    cubic_roots,
    depressed,
    depressed_roots,
    newton,
    scaled_discriminant,
)
from .stability import determinant

__all__ = [
    "HARMONIC_CUBIC",
    "TRACE_DIRECTIONS",
    "NEWTON_STEPS",
    "DOUBLE_ROOT_TOL",
    "ROOT_RTOL",
    "TRACE_HALVINGS",
    "FOLD_BISECTIONS",
    "FOLD_SCAN_MAX",
    "ROOT_ULPS",
    "Response",
    "response_curves",
    "coefficients",
    "frequency_coefficients",
    "cubic_roots",
    "amplitudes",
    "residual",
    "response",
    "response_at",
    "discriminant",
    "folds",
    "backbone",
    "slope",
    "trace",
]

#: First-harmonic weight of ``cos^3``: ``cos^3 x = 3/4 cos x + 1/4 cos 3x`` (eq. 19).
HARMONIC_CUBIC = 0.75
#: Directions of :func:`trace`, as of :func:`zener.periodic.continuation`: up in Omega from
#: the lowest root at the low end of the range, or down from the high end.
TRACE_DIRECTIONS = ("up", "down")
#: Largest relative residual of eq. 23, ``|F| / (X0^2 Omega^4 (alpha^2 + Omega^2))``,
#: for which a polished root is reported, beyond the residual that rounding ``Z^2`` to
#: the nearest double alone can cause (``ROOT_ULPS`` ulps times ``|dF/d(Z^2)|``).
ROOT_RTOL = 1e-8
#: Ulps of ``Z^2`` whose change of ``F`` a reported root's residual may also reach: at the
#: far-off hardening branches (``Z ~ 1e6 X0``) one ulp of ``Z^2`` moves eq. 23 by ~1e-7.
ROOT_ULPS = 8.0
#: Bracketed Newton steps on the cubic in ``w = 3/4 gamma Z^2`` (after the closed form).
BRACKET_STEPS = 4
#: Step halvings allowed in one continuation step of :func:`trace`.
TRACE_HALVINGS = 30
#: Bisection steps locating a sign change of the discriminant (eq. 42) in :func:`folds`.
FOLD_BISECTIONS = 60
#: Most scan points of :func:`folds` (its grid is allocated at once).
FOLD_SCAN_MAX = 10_000_000


def _omega(Omega, p):
    """Validated frequencies, after checking that ``p`` is a Params."""
    params.check(p)
    return checks.positive_array("Omega", Omega)


def _curve_amplitude(Z):
    """Amplitudes on a curve: a float ndarray, each element > 0 or NaN, or ValueError naming
    ``Z``."""
    Z = checks.real_array("Z", Z)
    bad = np.isinf(Z) | (Z <= 0.0)
    if np.any(bad):
        raise ValueError(f"Z must be > 0 (or NaN), got {Z[bad].flat[0]!r}")
    return Z


def coefficients(Omega, p):
    """Coefficients of eq. 24, ``a Z^6 + b Z^4 + c Z^2 + d = 0`` (Appendix A).

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (> 0), any shape.
    p : zener.Params
        All four fields enter: ``N``, ``xi0`` (through ``alpha``), ``gamma``, ``X0``.

    Returns
    -------
    a, b, c, d : ndarray
        ``a = (alpha^2 + Omega^2)(3/4 gamma)^2``,
        ``b = 3/2 gamma (alpha^2 (1 - Omega^2) + Omega^2 (N + 1 - Omega^2))``,
        ``c = alpha^2 (1 - Omega^2)^2 + Omega^2 (N + 1 - Omega^2)^2``,
        ``d = -X0^2 Omega^4 (alpha^2 + Omega^2)``.

    References
    ----------
    Eqs. 23-24 and Appendix A of the source paper.
    """
    W = _omega(Omega, p)
    return _coefficients(W, p)


def _coefficients(W, p):
    g = HARMONIC_CUBIC * p.gamma
    a2 = p.alpha**2
    W2 = W**2
    P = 1.0 - W2
    Q = p.N + 1.0 - W2
    a = (a2 + W2) * g**2
    b = 2.0 * g * (a2 * P + W2 * Q)
    c = a2 * P**2 + W2 * Q**2
    d = -(p.X0**2) * W2**2 * (a2 + W2)
    return a, b, c, d


def frequency_coefficients(Z, p):
    """Coefficients of eq. 25, ``a1 Omega^6 + b1 Omega^4 + c1 Omega^2 + d1 = 0``.

    Derived from eq. 23 with ``s = 1 + 3/4 gamma Z^2`` and
    ``r = N + 1 + 3/4 gamma Z^2``:
    ``a1 = Z^2 - X0^2``, ``b1 = alpha^2 (Z^2 - X0^2) - 2 Z^2 r``,
    ``c1 = Z^2 r^2 - 2 alpha^2 Z^2 s``, ``d1 = alpha^2 Z^2 s^2``.
    Appendix A prints ``b1`` with ``2 Z r``; the ``Z^2`` here follows from
    eq. 23 (``Z^2`` multiplies the whole denominator).

    Parameters
    ----------
    Z : array_like
        Relative amplitude (> 0), a length.
    p : zener.Params
        Model parameters.

    Returns
    -------
    a1, b1, c1, d1 : ndarray

    References
    ----------
    Eqs. 23, 25 and Appendix A of the source paper.
    """
    Z = checks.positive_array("Z", Z)
    return _frequency_coefficients(Z, params.check(p))


def _frequency_coefficients(Z, p):
    g = HARMONIC_CUBIC * p.gamma
    a2 = p.alpha**2
    u = Z**2
    s = 1.0 + g * u
    r = p.N + 1.0 + g * u
    a1 = u - p.X0**2
    b1 = a2 * a1 - 2.0 * u * r
    c1 = u * r**2 - 2.0 * a2 * u * s
    d1 = a2 * u * s**2
    return a1, b1, c1, d1


def _balance(u, W2, p):
    """Factored eq. 23: ``F = u S(u) - X0^2 W^4 (alpha^2 + W^2)`` and its partials.

    ``S = alpha^2 (P + g u)^2 + W^2 (Q + g u)^2`` with ``P = 1 - W^2``,
    ``Q = N + 1 - W^2``.  Returns ``F``, ``dF/du`` (= eq. 38 at ``U^2 = u``),
    ``dF/dW2`` and the scale ``X0^2 W^4 (alpha^2 + W^2)`` used for relative
    residuals.  The factored form keeps ``F`` accurate where the expanded
    cubic of eq. 24 cancels (near the backbone).
    """
    g = HARMONIC_CUBIC * p.gamma
    a2 = p.alpha**2
    e1 = 1.0 - W2 + g * u
    e2 = p.N + 1.0 - W2 + g * u
    S = a2 * e1**2 + W2 * e2**2
    scale = p.X0**2 * W2**2 * (a2 + W2)
    F = u * S - scale
    Fu = S + 2.0 * g * u * (a2 * e1 + W2 * e2)
    Fw = u * (-2.0 * a2 * e1 + e2**2 - 2.0 * W2 * e2) - p.X0**2 * W2 * (2.0 * a2 + 3.0 * W2)
    return F, Fu, Fw, scale


def _balance_u(u, W2, R, p):
    """``F`` and ``dF/du`` of the factored eq. 23 with ``R = X0^2 W^4 (alpha^2 + W^2)`` given.

    The Newton corrector of :func:`amplitudes`; same expressions as
    :func:`_balance` without the frequency derivative.
    """
    g = HARMONIC_CUBIC * p.gamma
    a2 = p.alpha**2
    e1 = 1.0 - W2 + g * u
    e2 = e1 + p.N
    S = a2 * e1**2 + W2 * e2**2
    return u * S - R, S + 2.0 * g * u * (a2 * e1 + W2 * e2)


def amplitudes(Omega, p):
    """Real positive roots ``Z`` of eq. 24 at each frequency, sorted ascending.

    Eq. 24 is solved as the cubic in ``w = 3/4 gamma Z^2`` (see
    :func:`_w_cubic`), whose coefficients do not carry gamma, so any
    ``|gamma| > 0`` down to the smallest double gives the right roots (in
    ``Z^2`` the leading coefficient is ``~gamma^2`` and its monic form
    overflows for ``|gamma| < ~1e-60``).  How many roots are real is decided by
    the sign of the factored eq. 23 at the cubic's critical points (where
    eq. 38 vanishes), which is right for near-double pairs, where the sign of
    the discriminant is rounding noise.  The roots are the closed forms of
    eqs. 43-47 (for ``gamma == 0`` the linear root ``Z^2 = -d / c``),
    refined inside their brackets between the critical points and polished by
    Newton steps on the factored eq. 23.  A root whose residual stays above
    :data:`ROOT_RTOL` (relative) plus what rounding ``Z^2`` to a double alone
    causes (:data:`ROOT_ULPS` ulps) is dropped.  Accuracy: the relative
    residual of eq. 23 is at rounding level (~1e-15) for amplitudes of order
    ``X0``; for the far-off hardening branches near the second backbone
    (``Z > 1e5 X0`` at ``Omega ~ 1e3``) one ulp of ``Z^2`` moves it by ~1e-7,
    and the roots there are resolved to a few ulps.  Where the terms of
    eq. 23 overflow (``Omega`` beyond ~1e38, or ``Omega^6 X0^2`` beyond the
    double range) the result is NaN.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (> 0), any shape; the roots get a trailing axis.
    p : zener.Params
        Model parameters; for ``gamma == 0`` there is one (linear) root.

    Returns
    -------
    Z : ndarray, shape ``Omega.shape + (3,)``
        Amplitudes (lengths), ascending, NaN where a branch does not exist.

    References
    ----------
    Eqs. 23-24, 41-47 and Appendix A of the source paper.
    """
    return _amplitudes(_omega(Omega, p), p)


def _w_cubic(W, p):
    """Eq. 23 as a cubic in ``w = g Z^2`` (``g = 3/4 gamma``): ``G(w) = w S(w) - g R``.

    ``S(w) = alpha^2 (P + w)^2 + Omega^2 (Q + w)^2`` with ``P = 1 - Omega^2``,
    ``Q = N + 1 - Omega^2``, and ``R = X0^2 Omega^4 (alpha^2 + Omega^2)``; ``G = g F``
    with ``F`` the factored eq. 23 in ``u = Z^2``.  Coefficients of
    ``A w^3 + B w^2 + C w + D``: ``A = alpha^2 + Omega^2``,
    ``B = 2 (alpha^2 P + Omega^2 Q)``, ``C = alpha^2 P^2 + Omega^2 Q^2``,
    ``D = -g R``.  Only ``D`` carries gamma, so, unlike eq. 24 in ``Z^2`` (whose
    leading coefficient is ``~gamma^2``), the cubic stays well scaled however
    small gamma is.  Returns the coefficients, ``R``, and ``G(w)`` with its first
    derivative as a function (factored, accurate where the expanded form cancels).
    """
    g = HARMONIC_CUBIC * p.gamma
    a2 = p.alpha * p.alpha
    W2 = W * W
    P = 1.0 - W2
    Q = p.N + 1.0 - W2
    A = a2 + W2
    B = 2.0 * (a2 * P + W2 * Q)
    C = a2 * P * P + W2 * Q * Q
    R = p.X0 * p.X0 * W2 * W2 * A
    gR = g * R

    def G(w, P=P, Q=Q, W2=W2, gR=gR):
        e1, e2 = P + w, Q + w
        S = a2 * e1 * e1 + W2 * e2 * e2
        return w * S - gR, S + 2.0 * w * (a2 * e1 + W2 * e2)

    return A, B, C, -gR, R, G


def _w_roots(W, p):
    """Real roots ``w`` of the cubic of :func:`_w_cubic`, ascending, NaN-padded, shape ``(..., 3)``.

    The count comes from the critical points ``w1 < w2`` of ``G`` (the roots of
    ``G' = 3A w^2 + 2B w + C``, i.e. of eq. 38): three real roots exactly when
    ``G(w1) >= 0 >= G(w2)``, with ``G`` evaluated in its factored form.  That
    decides near-double pairs correctly where the sign of ``4p^3 + 27q^2``
    (eq. 42 after eq. 45) is rounding noise.  The closed forms (eqs. 43-46)
    and the local quadratic at each critical point give the starts; a
    bracketed Newton on ``G`` keeps each root between its critical points.
    """
    A, B, C, D, R, G0 = _w_cubic(W, p)
    G = _w_cubic(W[..., None], p)[-1]  # broadcasts over a trailing axis of roots
    inf = np.inf
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        disc = B * B - 3.0 * A * C
        crit = disc > 0.0
        s = -(B + np.copysign(np.sqrt(np.where(crit, disc, 0.0)), B))
        wa, wb = s / (3.0 * A), C / s
        w1, w2 = np.fmin(wa, wb), np.fmax(wa, wb)
        G12 = G(np.stack([w1, w2], axis=-1))[0]
        G1, G2 = G12[..., 0], G12[..., 1]
        crit &= np.isfinite(G1) & np.isfinite(G2)
        three = crit & (G1 >= 0.0) & (G2 <= 0.0)
        shift, pp, qq = depressed(A, B, C, D)
        w = depressed_roots(pp, qq, three) - shift[..., None]
        # w = t - shift cancels for a root much smaller than the shift (the physical root
        # when gamma is small: w ~ g R / C); the linear root -D / C is the better start there
        wl = -D / C
        one = ~three
        w0 = w[..., 0]
        take = one & (~np.isfinite(w0) | (np.abs(G0(wl)[0]) < np.abs(G0(w0)[0])))
        w[..., 0] = np.where(take, wl, w0)
        # one real root: that start, polished later on eq. 23 itself; three: each root
        # kept in its bracket (-inf, w1], [w1, w2], [w2, inf) by a bracketed Newton from
        # the best of the closed form, the linear root and the local quadratic
        # G(w_k) + G''(w_k) (w - w_k)^2 / 2 at the extrema (the start of a near-double pair)
        t = np.flatnonzero(three.ravel())
        if t.size:
            At, Bt = A.ravel()[t], B.ravel()[t]
            v1, v2 = w1.ravel()[t], w2.ravel()[t]
            Gt = _w_cubic(W.ravel()[t, None], p)[-1]
            wt = np.sort(w.reshape(-1, 3)[t], axis=-1)
            d1 = np.sqrt(np.abs(2.0 * G1.ravel()[t] / (6.0 * At * v1 + 2.0 * Bt)))
            d2 = np.sqrt(np.abs(2.0 * G2.ravel()[t] / (6.0 * At * v2 + 2.0 * Bt)))
            lo = np.stack([np.full(t.size, -inf), v1, v2], axis=-1)
            hi = np.stack([v1, v2, np.full(t.size, inf)], axis=-1)
            for alt in (
                np.stack([v1 - d1, v1 + d1, v2 + d2], axis=-1),
                np.stack([v1 - d1, v2 - d2, v2 + d2], axis=-1),
                np.repeat(wl.ravel()[t, None], 3, axis=-1),
            ):
                inside = (alt > lo) & (alt < hi) & np.isfinite(alt)
                cur_in = (wt > lo) & (wt < hi) & np.isfinite(wt)
                take = inside & (~cur_in | (np.abs(Gt(alt)[0]) < np.abs(Gt(wt)[0])))
                wt = np.where(take, alt, wt)
            w.reshape(-1, 3)[t] = bracketed_newton(wt, lo, hi, Gt, BRACKET_STEPS)[0]
    return w, R


def _amplitudes(W, p):
    if p.gamma == 0.0:
        a, b, c, d = _coefficients(W, p)
        u = np.full(W.shape + (3,), np.nan)
        u[..., 0] = -d / c
        return np.sqrt(u)
    w, R = _w_roots(W, p)
    g = HARMONIC_CUBIC * p.gamma
    u = w / g
    # |g R| below the normal range (|gamma| ~ 1e-300): the root near w = 0 is a subnormal w
    # with few significant bits; start it from the linear root R / C instead
    sub = np.abs(g * R) < np.finfo(float).tiny
    if np.any(sub):
        flat_u, flat_w = u.reshape(-1, 3), w.reshape(-1, 3)
        rows = np.flatnonzero(sub.ravel() & np.isfinite(flat_w).any(axis=-1))
        k = np.nanargmin(np.abs(flat_w[rows]), axis=-1)
        flat_u[rows, k] = R.ravel()[rows] / _w_cubic(W.ravel()[rows], p)[2]
        u = flat_u.reshape(u.shape)
    u[~(u > 0.0)] = np.nan
    real = np.isfinite(u)
    W2 = np.broadcast_to((W * W)[..., None], u.shape)[real]
    Rr = np.broadcast_to(R[..., None], u.shape)[real]
    ur, f = newton(u[real], lambda v: _balance_u(v, W2, Rr, p))
    # a root whose residual is above rounding level is not a root of eq. 23
    Fu = _balance_u(ur, W2, Rr, p)[1]
    with np.errstate(over="ignore", invalid="ignore"):
        tol = ROOT_RTOL * Rr + ROOT_ULPS * np.finfo(float).eps * np.abs(ur * Fu)
    ur[~(np.abs(f) <= tol)] = np.nan
    u[real] = ur
    u[~(u > 0.0)] = np.nan
    Z = np.sqrt(u)
    # only rows with several roots need sorting; a single root is already in column 0
    multi = np.isfinite(Z[..., 1]) | np.isfinite(Z[..., 2])
    Z[multi] = np.sort(Z[multi], axis=-1)
    return Z


def residual(Omega, Z, p):
    """Relative residual of eq. 23: ``(Z/X0)^2 / rhs(Omega, Z) - 1``.

    Parameters
    ----------
    Omega, Z : array_like
        Points of the ``(Omega, Z)`` plane, broadcast against each other:
        frequency ratios (> 0) and amplitudes (lengths; NaN propagates).
    p : zener.Params
        Model parameters.

    Returns
    -------
    r : ndarray
        Zero where ``Z`` solves eq. 23 (and so eq. 24).

    References
    ----------
    Eqs. 23-24 of the source paper.
    """
    W = _omega(Omega, p)
    Z = checks.real_array("Z", Z)
    F, _, _, scale = _balance(Z**2, W**2, p)
    return F / scale


def _over_X0(field, doc):
    """A read-only property ``field / X0`` of :class:`Response`."""
    return property(lambda self: getattr(self, field) / self.X0, doc=doc)


@dataclass(frozen=True)
class Response:
    """Harmonic-balance response, up to three branches per frequency.

    From :func:`response`, arrays have shape ``Omega.shape + (3,)``; the last
    axis holds the branches sorted by ``Z`` ascending, NaN (and ``stable``
    False) where a branch does not exist.  In a one-root region the root is
    in column 0; in a three-root region the columns are lower, middle
    (unstable) and upper branch.  From :func:`response_at`, arrays have the
    shape of the given points.

    Attributes
    ----------
    Omega : ndarray
        Frequency ratios.
    Z : ndarray
        Relative displacement amplitude ``|x - x0|`` (length), eqs. 23-24.
    X : ndarray
        Absolute displacement amplitude (length), eq. 27.
    theta : ndarray
        Phase of ``z`` relative to the forcing of eq. 18, from eqs. 21-22 with
        ``atan2`` (radians).
    beta : ndarray
        Phase of ``x`` relative to the base ``x0`` (eq. 28 with ``atan2``).
    X1 : ndarray
        Amplitude of ``x1`` (length): ``|Z1 e^{j(theta+phi)} + X0|``, from eq. 2.
    Z1 : ndarray
        Amplitude of ``z1 = x1 - x0`` (length), eq. 29.
    stable : ndarray of bool
        Eq. 38 positive at ``U = Z``.
    X0 : float
        Base amplitude, for the ratios.
    """

    Omega: np.ndarray
    Z: np.ndarray
    X: np.ndarray
    theta: np.ndarray
    beta: np.ndarray
    X1: np.ndarray
    Z1: np.ndarray
    stable: np.ndarray
    X0: float

    Z_over_X0 = _over_X0(
        "Z", "Relative transmissibility ``Z / X0`` (the ``r.Z`` of :func:`zener.sweep`)."
    )
    X_over_X0 = _over_X0(
        "X", "Absolute transmissibility ``X / X0`` (the ``r.X`` of :func:`zener.sweep`)."
    )
    X1_over_X0 = _over_X0("X1", "``X1 / X0`` (Fig. 7a).")
    Z1_over_X0 = _over_X0("Z1", "``Z1 / X0`` (Fig. 7b).")

    @property
    def n_roots(self):
        """Number of branches at each frequency (1 or 3; 2 only at a fold)."""
        return np.sum(np.isfinite(self.Z), axis=-1)


def response(Omega, p):
    """Harmonic-balance response of eq. 18 at each frequency, all branches.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (> 0), any shape; a branch axis of length 3 is appended.
    p : zener.Params
        Model parameters.

    Returns
    -------
    Response
        ``Z`` from eq. 24 (eqs. 41-47), ``theta`` from eqs. 21-22,
        ``phi = atan2(Omega, alpha)`` (Section 3.1),
        ``X`` and ``beta`` from ``X e^{j beta} = Z e^{j(theta+phi)} + X0``
        (eqs. 27-28), ``Z1`` from eq. 29 (eq. 12 in phasors:
        ``Z1 = j 2 xi0 Omega Z / (N + j 2 xi0 Omega)``), ``X1 = |Z1 + X0|``
        (eq. 2; eq. 29 as printed drops the ``X0``), ``stable`` from eq. 38.

    References
    ----------
    Eqs. 18-29 and 38 of the source paper.
    """
    W = _omega(Omega, p)
    Z = _amplitudes(W, p)
    return _response(np.broadcast_to(W[..., None], Z.shape), Z, p, W)


def response_at(Omega, Z, p):
    """Response quantities at given points ``(Omega, Z)`` of the curve, e.g. from :func:`trace`.

    The same eqs. 21-22 and 27-29 and eq. 38 as :func:`response`, evaluated
    at amplitudes the caller already has (so that a traced curve can be
    drawn as X, phases, X1, Z1 and coloured by stability, Figs. 5-7).

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (> 0).
    Z : array_like
        Amplitudes (lengths) on the curve, broadcast against ``Omega``; NaN
        entries stay NaN.
    p : zener.Params
        Model parameters.

    Returns
    -------
    Response
        Arrays of the broadcast shape of ``Omega`` and ``Z`` (no branch axis).

    References
    ----------
    Eqs. 21-22, 27-29 and 38 of the source paper.
    """
    W = _omega(Omega, p)
    W, Z = np.broadcast_arrays(W, _curve_amplitude(Z))
    return _response(W, Z, p, W)


def _response(W, Z, p, W_out):
    """Eqs. 21-22, 27-29, 38 on the finite entries of ``Z`` (``W`` broadcast to ``Z``)."""
    on = np.isfinite(Z)
    Wf = W[on]
    Zf = Z[on]
    g = HARMONIC_CUBIC * p.gamma
    e1 = 1.0 - Wf**2 + g * Zf**2
    e2 = e1 + p.N
    # eqs. 21-22: A cos(theta) ~ alpha e1, A sin(theta) ~ -Omega e2; phi = atan2(Omega, alpha)
    h = np.hypot(p.alpha * e1, Wf * e2) * np.hypot(p.alpha, Wf)
    zr = Zf * (p.alpha * p.alpha * e1 + Wf * Wf * e2) / h  # Z cos(theta + phi)
    zi = -Zf * (p.alpha * Wf * p.N) / h  # Z sin(theta + phi); e2 - e1 = N
    xr = zr + p.X0  # eqs. 27-28: X e^{j beta} = Z e^{j(theta+phi)} + X0
    # eq. 29 from eq. 12: Z1 e^{j..} = k Z e^{j(theta+phi)}, k = j w / (N + j w), w = 2 xi0 Omega
    w = 2.0 * p.xi0 * Wf
    den = p.N * p.N + w * w
    kr, ki = w * w / den, w * p.N / den
    z1r, z1i = kr * zr - ki * zi, kr * zi + ki * zr

    def scatter(values, fill=np.nan):
        out = np.full(Z.shape, fill, dtype=np.asarray(values).dtype)
        out[on] = values
        return out

    return Response(
        Omega=W_out,
        Z=Z,
        X=scatter(np.hypot(xr, zi)),
        theta=scatter(np.arctan2(-Wf * e2, p.alpha * e1)),
        beta=scatter(np.arctan2(zi, xr)),
        X1=scatter(np.hypot(z1r + p.X0, z1i)),
        Z1=scatter(Zf * w / np.sqrt(den)),
        stable=scatter(determinant(Wf, Zf, p) > 0.0, False),
        X0=p.X0,
    )


def discriminant(Omega, p):
    """Discriminant of the cubic in ``Z^2`` (eq. 42).

    ``Delta = 18abcd - 4b^3 d + b^2 c^2 - 4ac^3 - 27a^2 d^2``; ``Delta > 0``:
    three real roots (possible jumps), ``Delta < 0``: one.  Identically zero
    for ``gamma == 0`` (``a = b = 0``).  Evaluated as the same quantity
    ``g^2 A^4 (-(4p^3 + 27q^2))`` of the cubic in ``w = g Z^2`` (``g = 3/4 gamma``,
    ``A = alpha^2 + Omega^2``, ``p``, ``q`` of its monic depressed form, eq. 45),
    with exact power-of-two scaling: the terms of the printed form reach
    ``Omega^24`` and overflow (to inf - inf = NaN) from ``Omega ~ 1e12``, while
    this keeps the sign everywhere and the value until it is beyond the
    float range (then +-inf, or 0 for ``|gamma| < ~1e-150``).

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (> 0), any shape.
    p : zener.Params
        Model parameters, through the coefficients of :func:`coefficients`.

    Returns
    -------
    Delta : ndarray

    References
    ----------
    Eqs. 41-42 and Fig. 16(b) of the source paper.
    """
    W = _omega(Omega, p)
    if p.gamma == 0.0:
        return np.zeros(W.shape)
    A, B, C, D = _w_cubic(W, p)[:4]
    _, pp, qq = depressed(A, B, C, D)
    with np.errstate(divide="ignore", invalid="ignore"):
        size = np.fmax(np.sqrt(np.abs(pp)), np.cbrt(np.abs(qq)))
    _, e = np.frexp(np.where(np.isfinite(size) & (size > 0.0), size, 1.0))
    t1, t2 = scaled_discriminant(pp, qq)  # the same scaling 2^e
    fg, eg = np.frexp(HARMONIC_CUBIC * p.gamma)
    fA, eA = np.frexp(A)
    with np.errstate(over="ignore", under="ignore"):
        return np.ldexp(-(t1 + t2) * (fg * fg) * (fA * fA) * (fA * fA), 2 * eg + 4 * eA + 6 * e)


def _monic_discriminant(W, p):
    """``-(4p^3 + 27q^2)`` of eq. 45 for the cubic in ``w = 3/4 gamma Z^2``, exactly rescaled.

    Same sign as eq. 42 (the roots in ``Z^2`` are those in ``w`` over ``3/4 gamma``),
    without its overflow and underflow: eq. 42 in ``Z^2`` carries ``gamma^2`` and
    ``4p^3`` of the monic cubic in ``Z^2`` overflows once ``|gamma| < ~1e-60``.
    """
    A, B, C, D = _w_cubic(W, p)[:4]
    _, pp, qq = depressed(A, B, C, D)
    t1, t2 = scaled_discriminant(pp, qq)
    return -(t1 + t2)


def folds(p, Omega_range=(1e-2, 1e2), n=4000):
    """Fold (jump) frequencies: where two positive roots of eq. 24 merge.

    The discriminant (eq. 42, scaled by ``a^-4``) is scanned on ``n``
    log-spaced frequencies, each sign change is refined by bisection, and the
    double root ``t = -3q / (2p)`` of the depressed cubic gives the amplitude.
    Only folds at a positive double root ``Z^2`` are returned.  These are the
    points where eq. 38 vanishes on the response curve (vertical tangents).

    Parameters
    ----------
    p : zener.Params
        Model parameters; none are found for ``gamma == 0``.
    Omega_range : (float, float), optional
        Frequency range searched, ``(Omega_min, Omega_max)`` with
        ``0 < Omega_min < Omega_max``.
    n : int, optional
        Number of scan points (2 ... :data:`FOLD_SCAN_MAX`); folds closer than
        the scan spacing can be missed in pairs.

    Returns
    -------
    Omega_f, Z_f : ndarray
        Fold frequencies, ascending, and the amplitude (length) of the merging
        pair.

    References
    ----------
    Eqs. 38, 42, 45 of the source paper.
    """
    p = params.check(p)
    lo, hi = checks.frequency_range(Omega_range)
    n = checks.integer("n", n, 2, FOLD_SCAN_MAX)
    if p.gamma == 0.0:
        return np.empty(0), np.empty(0)
    W = np.geomspace(lo, hi, n)
    s = np.sign(_monic_discriminant(W, p))
    i = np.nonzero(s[:-1] * s[1:] < 0.0)[0]
    a, b = W[i], W[i + 1]
    sa = s[i]
    for _ in range(FOLD_BISECTIONS):
        m = 0.5 * (a + b)
        same = np.sign(_monic_discriminant(m, p)) == sa
        a = np.where(same, m, a)
        b = np.where(same, b, m)
    Wf = 0.5 * (a + b)
    shift, pp, qq = depressed(*_w_cubic(Wf, p)[:4])
    u = (-1.5 * qq / pp - shift) / (HARMONIC_CUBIC * p.gamma)
    keep = u > 0.0
    return Wf[keep], np.sqrt(u[keep])


def backbone(Z, p):
    """Backbone curves: free-vibration frequency versus amplitude (eqs. 21-22, A = 0).

    ``Omega_1 = sqrt(1 + 3/4 gamma Z^2)`` (eq. 21, first resonance, the
    light-damping limit) and ``Omega_2 = sqrt(N + 1 + 3/4 gamma Z^2)``
    (eq. 22, second resonance, the heavy-damping limit).  For ``gamma < 0``
    they reach ``Omega = 0`` at ``Z = sqrt(-4 / (3 gamma))`` and
    ``Z = sqrt(-4 (N + 1) / (3 gamma))`` (printed without the minus sign).

    Parameters
    ----------
    Z : array_like
        Amplitude (> 0), a length.
    p : zener.Params
        ``N`` and ``gamma`` are used.

    Returns
    -------
    Omega_1, Omega_2 : ndarray
        NaN where the radicand is negative.

    References
    ----------
    Eqs. 21-22 and Fig. 4 of the source paper.
    """
    Z = checks.positive_array("Z", Z)
    g = HARMONIC_CUBIC * params.check(p).gamma * Z**2
    with np.errstate(invalid="ignore"):
        return np.sqrt(1.0 + g), np.sqrt(p.N + 1.0 + g)


def slope(Omega, p):
    """Slope ``dZ/dOmega`` of every branch of eq. 24, by implicit differentiation.

    ``dZ/dOmega = -(dF/dOmega) / (dF/dZ) = -(2 Omega F_w) / (2 Z F_u)`` with
    ``F`` the factored eq. 23 in ``u = Z^2``, ``w = Omega^2``; infinite at folds
    (``F_u = 0``, eq. 38).  This is the ``dZ_0/dOmega`` of eq. 48.

    Parameters
    ----------
    Omega : array_like
        Frequency ratios (> 0), any shape.
    p : zener.Params
        Model parameters; the branches are those of :func:`amplitudes`.

    Returns
    -------
    dZ_dOmega : ndarray, shape ``Omega.shape + (3,)``
        Same branch layout as :func:`amplitudes`; NaN where no branch.

    References
    ----------
    Eqs. 23-24, 38 and 48 of the source paper.
    """
    W = _omega(Omega, p)
    Z = _amplitudes(W, p)
    Wb = W[..., None]
    _, Fu, Fw, _ = _balance(Z**2, Wb**2, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        return -(Wb * Fw) / (Z * Fu)


def _frequencies_at(Z, p):
    """Positive roots ``Omega`` of eq. 25 at one amplitude ``Z`` (length), polished."""
    a1, b1, c1, d1 = _frequency_coefficients(np.asarray([Z]), p)
    w = closed_form(a1, b1, c1, d1)

    def fun(v):
        F, _, Fw, _ = _balance(Z * Z, v, p)
        return F, Fw

    w = newton(w, fun)[0][0]
    return np.sqrt(w[w > 0.0])


def _correct(Wp, Zp, fix_omega, p):
    """Put the predicted point back on eq. 23: solve eq. 24 at fixed Omega or eq. 25 at fixed Z."""
    if fix_omega:
        if Wp <= 0.0:
            return None
        cand = _amplitudes(np.asarray([Wp]), p)[0]
        cand = cand[np.isfinite(cand)]
        return None if cand.size == 0 else (Wp, float(cand[np.argmin(np.abs(cand - Zp))]))
    cand = _frequencies_at(Zp, p) if Zp > 0.0 else np.empty(0)
    return None if cand.size == 0 else (float(cand[np.argmin(np.abs(cand - Wp))]), Zp)


def _step(W, Z, t, h, p):
    """One continuation step of length <= h along the unit tangent t in (Omega, Z/X0).

    The corrector fixes the coordinate the tangent moves fastest in, then the
    other one; a correction farther than the step from the prediction (strong
    curvature, or a jump to another branch) halves the step.
    """
    for _ in range(TRACE_HALVINGS):
        Wp, Zp = W + h * t[0], Z + h * t[1] * p.X0
        primary = abs(t[0]) >= abs(t[1])
        for fix_omega in (primary, not primary):
            pt = _correct(Wp, Zp, fix_omega, p)
            if pt is not None and np.hypot(pt[0] - Wp, (pt[1] - Zp) / p.X0) <= h:
                return pt
        h *= 0.5
    return None


def trace(p, Omega_range=(1e-2, 10.0), Z_max=None, ds=1e-2, max_points=200_000, direction="up"):
    """Trace the response curve through its folds as one ordered polyline.

    Natural-parameter continuation with parameter switching: from the
    lowest root of eq. 24 at one end of ``Omega_range``, each step predicts
    along the tangent of ``F(Omega, Z) = 0`` (eq. 23), in the plane
    ``(Omega, Z/X0)`` with step ``ds``, and corrects exactly on the curve:
    where the curve is flatter than 45 degrees ``Omega`` is fixed and eq. 24
    is solved for ``Z``, elsewhere ``Z`` is fixed and eq. 25 is solved for
    ``Omega`` (if that has no root near the prediction, the other one is
    tried, then the step is halved, so sharp peaks next to folds are
    followed).  Near a fold (vertical tangent) the parameter is ``Z``, so
    folds are passed smoothly; near a peak it is ``Omega``.  Only the
    connected curve through the starting point is followed (isolated
    branches are not); where a branch runs off past ``Z_max`` (a hardening
    upper branch at light effective damping), ``direction="down"`` traces
    the rest from the other end.

    Parameters
    ----------
    p : zener.Params
        Model parameters.
    Omega_range : (float, float), optional
        ``(Omega_min, Omega_max)``, ``0 < Omega_min < Omega_max``: the trace
        starts at one end and stops once the curve leaves the range.
    Z_max : float, optional
        Stop once ``Z`` exceeds this length (> 0); default ``100 X0``.
    ds : float, optional
        Step length in the ``(Omega, Z/X0)`` plane (> 0).
    max_points : int, optional
        Upper bound on the number of points (>= 2).
    direction : {"up", "down"}, optional
        Start from the lowest root at ``Omega_range[0]`` and go up in
        frequency (default), or from the lowest root at ``Omega_range[1]``
        and go down; as in :func:`zener.periodic.continuation`.

    Returns
    -------
    Omega, Z : ndarray
        Points along the curve in order (``Z`` a length); every point solves
        eq. 23 to rounding.

    References
    ----------
    Eqs. 23-25 and Appendix A of the source paper.
    """
    p = params.check(p)
    lo, hi = checks.frequency_range(Omega_range)
    zmax = 100.0 * p.X0 if Z_max is None else checks.positive("Z_max", Z_max)
    h = checks.positive("ds", ds)
    max_points = checks.integer("max_points", max_points, 2)
    up = checks.choice("direction", direction, TRACE_DIRECTIONS) == "up"
    X0 = p.X0
    W = lo if up else hi
    Z = float(_amplitudes(np.asarray([W]), p)[0, 0])
    pts = [(W, Z)]
    prev = np.array([1.0 if up else -1.0, 0.0])
    while len(pts) < max_points and lo <= W <= hi and Z <= zmax:
        _, Fu, Fw, _ = _balance(Z * Z, W * W, p)
        t = np.array([-(2.0 * Z * X0) * Fu, 2.0 * W * Fw])  # (dOmega, d(Z/X0)) up to scale
        t /= np.hypot(*t)
        if t @ prev < 0.0:
            t = -t
        nxt = _step(W, Z, t, h, p)
        if nxt is None:
            break
        prev = np.array([nxt[0] - W, (nxt[1] - Z) / X0])
        W, Z = nxt
        pts.append(nxt)
    out = np.array(pts)
    return out[:, 0], out[:, 1]


def response_curves(p, Omega_range=(0.1, 10.0)):
    """The response curve of ``p`` in order, through its folds, with every quantity (eqs. 23-29).

    Usually one polyline, traced up in frequency from ``Omega_range[0]``; two when a
    branch runs off to large amplitude before ``Omega_range[1]`` (a hardening upper
    branch), the second traced down from ``Omega_range[1]``.

    Parameters
    ----------
    p : zener.Params
    Omega_range : (float, float)
        Frequencies ``(Omega_min, Omega_max)`` the curve spans.

    Returns
    -------
    list of Response
        One or two curves, each along its polyline (eqs. 23-29).
    """
    Omega_max = checks.frequency_range(Omega_range)[1]
    W, Z = trace(p, Omega_range)
    curves = [response_at(W, Z, p)]
    Z_end = amplitudes(np.array([Omega_max]), p)[0, 0]  # lowest root at the far end
    if W[-1] < Omega_max or not np.isclose(Z[-1], Z_end, rtol=1e-3):
        W, Z = trace(p, Omega_range, direction="down")
        curves.append(response_at(W, Z, p))
    return curves
