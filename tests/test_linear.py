"""Linear Zener isolator, Section 2 of the paper (eqs. 5-10, invariant point)."""
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from zener import Params, linear

N_VALUES = [0.5, 3.0, 8.0]


def P(N, xi0=1.0):
    """Parameters of the linear model (gamma and X0 play no part in it)."""
    return Params(N=N, xi0=xi0)


def _peak(N, xi0):
    """Maximum of eq. 6 over Omega: dense grid, then a bounded local refinement."""
    p = P(N, xi0)
    W = np.linspace(0.05, 2.0 * np.sqrt(N + 1.0), 4001)
    i = int(np.argmax(linear.magnitude(W, p)))
    res = minimize_scalar(
        lambda w: -linear.magnitude(w, p), bounds=(W[max(i - 1, 0)], W[i + 1]), method="bounded",
        options={"xatol": 1e-12},
    )
    return -res.fun


def test_eq6_is_the_modulus_of_eq5():
    W = np.geomspace(0.01, 100.0, 500)
    for N in N_VALUES:
        for xi0 in [0.01, 0.3, 10.0]:
            T = linear.transmissibility(W, P(N, xi0))
            np.testing.assert_allclose(linear.magnitude(W, P(N, xi0)), np.abs(T), rtol=1e-13)


def test_eq7_phase_has_the_quadrant_of_eq5():
    W = np.geomspace(0.01, 100.0, 500)
    N, xi0 = 3.0, 0.1
    beta = linear.phase(W, P(N, xi0))
    np.testing.assert_allclose(beta, np.angle(linear.transmissibility(W, P(N, xi0))), atol=1e-13)
    # the printed atan of eq. 7 folds the phase into (-pi/2, pi/2); above resonance it is off by pi
    alpha = N / (2 * xi0)
    printed = np.arctan(-alpha * W**3 * N / (-(N + 1) * W**4 + ((N + 1) ** 2 - alpha**2) * W**2 + alpha**2))
    assert np.all(beta[W > 3.0] < -np.pi / 2)
    np.testing.assert_allclose(printed[W > 3.0], beta[W > 3.0] + np.pi, atol=1e-12)


def test_relative_transmissibility_is_T_minus_one():
    W = np.geomspace(0.01, 100.0, 300)
    Tz = linear.relative_transmissibility(W, P(3.0, 0.2))
    np.testing.assert_allclose(Tz, linear.transmissibility(W, P(3.0, 0.2)) - 1.0, rtol=1e-12, atol=1e-14)


def test_fig2_denominator_terms_sum_to_eq6_denominator_and_vanish_at_the_two_resonances():
    N, xi0 = 3.0, 0.1
    W = np.array([1.0, 2.0, 0.7])
    damped, blocked, total = linear.denominator_terms(W, P(N, xi0))
    assert damped[0] == 0.0 and blocked[1] == 0.0
    np.testing.assert_allclose(total, damped + blocked)
    T = linear.magnitude(W, P(N, xi0))
    alpha = N / (2 * xi0)
    np.testing.assert_allclose(T**2 * total, W**2 * (N + 1) ** 2 + alpha**2, rtol=1e-13)


@pytest.mark.parametrize("N", N_VALUES)
def test_eq8_is_the_damping_that_minimises_the_numerical_peak_of_eq6(N):
    res = minimize_scalar(lambda x: _peak(N, x), bounds=(0.05, 3.0), method="bounded", options={"xatol": 1e-9})
    xi_opt = linear.optimal_damping(P(N))
    assert isinstance(xi_opt, float)
    assert res.x == pytest.approx(xi_opt, rel=2e-4)
    # at the optimum the peak is the invariant-point value (N + 2)/N
    assert res.fun == pytest.approx((N + 2) / N, rel=1e-6)


@pytest.mark.parametrize("N", N_VALUES)
@pytest.mark.parametrize("xi0", [1e-4, 0.05, 0.5, 5.0, 1e4])
def test_eq9_is_the_numerical_unit_crossing_of_eq6(N, xi0):
    p = P(N, xi0)
    root = brentq(lambda w: linear.magnitude(w, p) - 1.0, 1.0, 1e3, xtol=1e-14, rtol=1e-14)
    assert float(linear.isolation_frequency(p)) == pytest.approx(root, rel=1e-10)
    lo, hi = linear.isolation_frequency_bounds(p)
    assert lo <= root <= hi


def test_eq9_tends_to_its_bounds_sqrt2_and_sqrt_2N_plus_2():
    p = P(3.0)
    lo, hi = linear.isolation_frequency_bounds(p)
    assert isinstance(lo, float) and isinstance(hi, float)
    assert float(linear.isolation_frequency(p, xi0=1e-8)) == pytest.approx(lo, rel=1e-10)
    assert float(linear.isolation_frequency(p, xi0=1e8)) == pytest.approx(hi, rel=1e-10)
    assert lo == pytest.approx(np.sqrt(2.0)) and hi == pytest.approx(np.sqrt(8.0))


def test_eq10_is_the_high_frequency_limit_of_eq6():
    # |T| Omega^2 / (N + 1) = 1 + O(Omega^-2): the error falls 100x per decade and vanishes
    for N in N_VALUES:
        for xi0 in [0.01, 1.0, 100.0]:
            W = np.array([1e2, 1e3, 1e4]) * max(1.0, N / xi0)
            err = np.abs(linear.magnitude(W, P(N, xi0)) / linear.asymptote(W, P(N, xi0)) - 1.0)
            assert err[2] < 1e-6
            np.testing.assert_allclose(err[1:] / err[:-1], 1e-2, rtol=0.05)


@pytest.mark.parametrize("N", N_VALUES)
def test_all_curves_pass_through_the_linear_invariant_point(N):
    p = P(N)
    Wc, Tc = linear.invariant_point(p)
    assert isinstance(Wc, float) and isinstance(Tc, float)
    xi = np.geomspace(1e-3, 100.0, 41)
    np.testing.assert_allclose(linear.magnitude(Wc, p, xi0=xi), Tc, rtol=1e-12)
    assert Tc == pytest.approx((N + 2) / N)
    Wr, Zr = linear.relative_invariant_point(p)
    np.testing.assert_allclose(np.abs(linear.relative_transmissibility(Wr, p, xi0=xi)), Zr, rtol=1e-12)


def test_linear_functions_ignore_gamma_and_X0():
    W = np.geomspace(0.1, 10, 50)
    p, q = P(3.0, 0.2), Params(N=3.0, xi0=0.2, gamma=-0.4, X0=5.0)
    for f in (linear.transmissibility, linear.magnitude, linear.phase, linear.relative_transmissibility,
              linear.asymptote):
        assert np.array_equal(f(W, p), f(W, q))
    for f in (linear.isolation_frequency, linear.optimal_damping, linear.isolation_frequency_bounds,
              linear.invariant_point, linear.relative_invariant_point):
        assert np.array_equal(f(p), f(q))


XI_SCAN = np.array([1e-3, 0.05, 0.3, 2.0, 1e3])


@pytest.mark.parametrize(
    "name", ["transmissibility", "magnitude", "phase", "relative_transmissibility", "denominator_terms"]
)
def test_the_xi0_argument_is_p_replace_xi0_point_for_point(name):
    f = getattr(linear, name)
    p = P(3.0, 0.1)
    W = np.geomspace(0.05, 50.0, 301)

    def terms(result):  # denominator_terms returns three arrays, the others one
        return result if isinstance(result, tuple) else (result,)

    scan = terms(f(W[None, :], p, xi0=XI_SCAN[:, None]))
    for i, x in enumerate(XI_SCAN):
        for got, ref in zip(scan, terms(f(W, p.replace(xi0=x)))):
            np.testing.assert_array_equal(np.broadcast_to(got, (XI_SCAN.size, W.size))[i], ref)
    # and xi0=None is p.xi0
    for none, given in zip(terms(f(W, p, xi0=None)), terms(f(W, p, xi0=p.xi0))):
        np.testing.assert_array_equal(none, given)


def test_isolation_frequency_broadcasts_over_xi0_as_p_replace_does():
    p = P(3.0, 0.1)
    xi = np.geomspace(1e-4, 1e4, 12).reshape(3, 4)
    scan = linear.isolation_frequency(p, xi0=xi)
    assert scan.shape == (3, 4)
    np.testing.assert_array_equal(scan, [[linear.isolation_frequency(p.replace(xi0=x)) for x in row] for row in xi])


def test_functions_broadcast_frequencies_against_xi0():
    W = np.geomspace(0.1, 10, 7)[:, None]
    assert linear.transmissibility(W, P(3.0), xi0=np.array([0.1, 1.0, 3.0])).shape == (7, 3)
    assert linear.magnitude(W.reshape(7, 1, 1), P(3.0), xi0=np.ones((2, 5))).shape == (7, 2, 5)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: linear.transmissibility(-1.0, P(3.0, 0.1)), "Omega"),
        (lambda: linear.magnitude([1.0, np.nan], P(3.0, 0.1)), "Omega"),
        (lambda: linear.phase(1.0, 3.0), "p"),
        (lambda: linear.phase(1.0, {"N": 3.0, "xi0": 0.1}), "p"),
        (lambda: linear.isolation_frequency(P(3.0), xi0=-0.1), "xi0"),
        (lambda: linear.magnitude(1.0, P(3.0), xi0=[0.1, np.nan]), "xi0"),
        (lambda: linear.transmissibility(1.0, P(3.0), xi0="heavy"), "xi0"),
        (lambda: linear.denominator_terms(1.0, P(3.0), xi0=0.0), "xi0"),
        (lambda: linear.optimal_damping(3.0), "p"),
        (lambda: linear.isolation_frequency_bounds(None), "p"),
        (lambda: linear.asymptote(1.0, 3.0), "p"),
        (lambda: linear.invariant_point("three"), "p"),
        (lambda: linear.relative_invariant_point(8), "p"),
        (lambda: Params(N=0.0, xi0=0.1), "N"),
    ],
)
def test_bad_input_raises_valueerror_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


@pytest.mark.parametrize("Omega", [np.array([1 + 2j]), np.complex64(1.0), "2", [b"2"], True,
                                   np.array([True, False]), [0.5, True], [1.0, None]])
def test_non_real_frequencies_are_a_value_error_naming_omega(Omega):
    """Issue 11 item 5: complex Omega was evaluated at its real part (|T| at 1 for
    1+2j), strings and bools were numbers."""
    p = Params(N=3.0, xi0=0.1)
    for f in (linear.transmissibility, linear.magnitude, linear.phase, linear.asymptote):
        with pytest.raises(ValueError, match="Omega"):
            f(Omega, p)


def test_non_real_damping_scan_is_a_value_error_naming_xi0():
    with pytest.raises(ValueError, match="xi0"):
        linear.magnitude([1.0], Params(N=3.0, xi0=0.1), xi0=np.array([0.1 + 1j]))
