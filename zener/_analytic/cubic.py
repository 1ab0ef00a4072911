"""Vectorised real roots of cubics: the closed forms of eqs. 41-47 and Newton polishing.

Private: shared by :mod:`zener.hbm` (eq. 24 in ``Z^2``, eq. 25 in ``Omega^2``)
and exposed to users as :func:`zener.hbm.cubic_roots`.  Nothing here knows
the physics; every function works element by element on NumPy arrays.

References
----------
Eqs. 41-47 of the source paper; Zwillinger, CRC Standard Mathematical Tables
and Formulae (2002) [18].
"""

from __future__ import annotations

import numpy as np

from .._base import checks

__all__ = [
    "NEWTON_STEPS",
    "DOUBLE_ROOT_TOL",
    "depressed",
    "scaled_discriminant",
    "depressed_roots",
    "quadratic_roots",
    "closed_form",
    "horner",
    "newton",
    "bracketed_newton",
    "cubic_roots",
]

#: Newton steps polishing the closed-form roots of eqs. 43-47.
NEWTON_STEPS = 2
#: Relative size of ``4p^3 + 27q^2`` below which eq. 46 (three real roots) is used.
DOUBLE_ROOT_TOL = 16.0 * np.finfo(float).eps


def depressed(a, b, c, d):
    """Shift ``b/(3a)`` and ``p``, ``q`` of the depressed cubic (eq. 45)."""
    B = b / a
    C = c / a
    D = d / a
    shift = B / 3.0
    pp = C - B * shift
    qq = (2.0 * B * B * B - 9.0 * B * C) / 27.0 + D
    return shift, pp, qq


def scaled_discriminant(pp, qq):
    """``4p^3`` and ``27q^2`` of eq. 45 after the exact rescaling ``t -> t / k``.

    ``k`` is a power of two near ``max(|p|^(1/2), |q|^(1/3))``, so ``p / k^2`` and
    ``q / k^3`` are O(1) and exact: the sign of ``4p^3 + 27q^2`` (eq. 42 up to a
    positive factor) is kept where the unscaled cubes would overflow (``|p| > 1e102``).
    """
    pp, qq = np.asarray(pp, dtype=float), np.asarray(qq, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        size = np.fmax(np.sqrt(np.abs(pp)), np.cbrt(np.abs(qq)))
    _, e = np.frexp(np.where(np.isfinite(size) & (size > 0.0), size, 1.0))
    ps, qs = np.ldexp(pp, -2 * e), np.ldexp(qq, -3 * e)
    return 4.0 * ps * ps * ps, 27.0 * qs * qs


def depressed_roots(pp, qq, three=None):
    """Real roots of ``t^3 + p t + q = 0``, shape ``(..., 3)``, NaN where complex.

    Three real roots (``4p^3 + 27q^2 < 0``, or zero to rounding) by eq. 46, in descending order;
    otherwise the single real root by eq. 43 (``p < 0``), eq. 44 (``p > 0``)
    or ``-cbrt(q)`` (``p = 0``, or where eqs. 43-44 overflow) in column 0.
    Each formula is evaluated only on the elements it applies to.  ``three``
    (a boolean array) gives the classification instead, for a caller that can
    decide it more accurately than the sign of ``4p^3 + 27q^2`` (near a double
    root that sign is rounding noise).
    """
    if three is None:
        # a double root (4p^3 + 27q^2 = 0 to rounding) is kept as a pair by eq. 46
        t1, t2 = scaled_discriminant(pp, qq)
        three = t1 + t2 <= DOUBLE_ROOT_TOL * (np.abs(t1) + t2)
    three = np.asarray(three, dtype=bool)
    neg = (pp < 0.0) & ~three
    pos = pp > 0.0
    single = np.full(pp.shape, np.nan)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # eq. 43
        pn, qn = pp[neg], qq[neg]
        single[neg] = (
            -2.0
            * np.sign(qn)
            * np.sqrt(-pn / 3.0)
            * np.cosh(np.arccosh(-1.5 * np.abs(qn) / pn * np.sqrt(-3.0 / pn)) / 3.0)
        )
        # eq. 44
        pq, qp = pp[pos], qq[pos]
        single[pos] = (
            -2.0 * np.sqrt(pq / 3.0) * np.sinh(np.arcsinh(1.5 * qp / pq * np.sqrt(3.0 / pq)) / 3.0)
        )
        fix = ~three & ~np.isfinite(single)
        single[fix] = -np.cbrt(qq[fix])
        # eq. 46
        p3, q3 = pp[three], qq[three]
        m = 2.0 * np.sqrt(-p3 / 3.0)
        ang = np.arccos(np.clip(1.5 * q3 / p3 * np.sqrt(-3.0 / p3), -1.0, 1.0)) / 3.0
        t3 = m[:, None] * np.cos(ang[:, None] - np.arange(3) * (2.0 * np.pi / 3.0))
    out = np.full(pp.shape + (3,), np.nan)
    out[..., 0] = single
    out[three] = t3
    return out


def quadratic_roots(b, c, d):
    """Real roots of ``b x^2 + c x + d`` (b may be 0), shape ``(..., 3)``, NaN-padded."""
    out = np.full(np.shape(b) + (3,), np.nan)
    disc = c * c - 4.0 * b * d
    with np.errstate(invalid="ignore", divide="ignore"):
        q = -0.5 * (c + np.copysign(np.sqrt(disc), c))
        lin = b == 0.0
        out[..., 0] = np.where(lin, -d / c, q / b)
        out[..., 1] = np.where(lin | (disc < 0.0), np.nan, d / q)
    out[..., 0] = np.where(~lin & (disc < 0.0), np.nan, out[..., 0])
    return out


def closed_form(a, b, c, d):
    """Unpolished real roots (eqs. 43-47), quadratic where ``a == 0``; shape ``(..., 3)``."""
    cubic = a != 0.0
    x = quadratic_roots(b, c, d)
    if np.any(cubic):
        with np.errstate(invalid="ignore", divide="ignore"):
            shift, pp, qq = depressed(a[cubic], b[cubic], c[cubic], d[cubic])
        x[cubic] = depressed_roots(pp, qq) - shift[..., None]
    return x


def horner(x, a, b, c, d):
    """``a x^3 + b x^2 + c x + d`` and its derivative at ``x``."""
    f = ((a * x + b) * x + c) * x + d
    df = (3.0 * a * x + 2.0 * b) * x + c
    return f, df


def newton(x, fun):
    """Safeguarded Newton polishing: keep a step only where it lowers ``|f|``.

    ``fun(x)`` returns ``(f, df/dx)``.  Returns the polished ``x`` and the
    residual ``f`` there, after :data:`NEWTON_STEPS` steps.
    """
    return bracketed_newton(x, -np.inf, np.inf, fun, NEWTON_STEPS)


def bracketed_newton(x, lo, hi, fun, steps):
    """Safeguarded Newton kept inside ``(lo, hi)`` (either bound may be infinite).

    A step that would leave the bracket goes halfway to the bound it crosses
    instead; a step is kept only where it lowers ``|f|``.
    Used for roots whose bracket is known (between the critical points of a
    cubic), so that the two roots of a near-double pair never merge.
    Returns the polished ``x`` and ``f`` there.
    """
    f, df = fun(x)
    for _ in range(steps):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            xn = x - f / df
            xn = np.where(xn <= lo, 0.5 * (x + lo), np.where(xn >= hi, 0.5 * (x + hi), xn))
        xn = np.where(np.isfinite(xn), xn, x)
        fn, dfn = fun(xn)
        better = np.abs(fn) < np.abs(f)
        x = np.where(better, xn, x)
        f = np.where(better, fn, f)
        df = np.where(better, dfn, df)
    return x, f


def cubic_roots(a, b, c, d):
    """Real roots of ``a x^3 + b x^2 + c x + d = 0``, vectorised (eqs. 41-47).

    The closed forms of eqs. 43-46 are evaluated for every element at once;
    elements with ``a == 0`` are solved as quadratics (or linear equations).
    The roots are then polished by :data:`NEWTON_STEPS` safeguarded Newton steps
    on the cubic itself (a step is kept only if it lowers ``|residual|``),
    which removes the cancellation of ``x = t - b/(3a)`` (eq. 47) for roots
    small compared with ``b/(3a)``.

    Parameters
    ----------
    a, b, c, d : array_like
        Real coefficients, broadcast against each other.

    Returns
    -------
    x : ndarray, shape ``broadcast_shape + (3,)``
        Real roots sorted ascending, NaN-padded where fewer than three are real.

    References
    ----------
    Eqs. 41-47 of the source paper; Zwillinger, CRC Standard Mathematical
    Tables and Formulae (2002) [18].
    """
    # real coefficients only: a complex one would lose its imaginary part
    a, b, c, d = np.broadcast_arrays(
        *(checks.real_array(name, v) for name, v in zip("abcd", (a, b, c, d)))
    )
    x = closed_form(a, b, c, d)
    x, _ = newton(x, lambda v: horner(v, a[..., None], b[..., None], c[..., None], d[..., None]))
    return np.sort(x, axis=-1)
