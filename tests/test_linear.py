"""Linear Zener isolator, Section 2 of the paper (eqs. 5-10, invariant point)."""
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from zener import linear

N_VALUES = [0.5, 3.0, 8.0]


def _peak(N, xi0):
    """Maximum of eq. 6 over Omega: dense grid, then a bounded local refinement."""
    W = np.linspace(0.05, 2.0 * np.sqrt(N + 1.0), 4001)
    i = int(np.argmax(linear.magnitude(W, N, xi0)))
    res = minimize_scalar(
        lambda w: -linear.magnitude(w, N, xi0), bounds=(W[max(i - 1, 0)], W[i + 1]), method="bounded",
        options={"xatol": 1e-12},
    )
    return -res.fun


def test_eq6_is_the_modulus_of_eq5():
    W = np.geomspace(0.01, 100.0, 500)
    for N in N_VALUES:
        for xi0 in [0.01, 0.3, 10.0]:
            T = linear.transmissibility(W, N, xi0)
            np.testing.assert_allclose(linear.magnitude(W, N, xi0), np.abs(T), rtol=1e-13)


def test_eq7_phase_has_the_quadrant_of_eq5():
    W = np.geomspace(0.01, 100.0, 500)
    N, xi0 = 3.0, 0.1
    beta = linear.phase(W, N, xi0)
    np.testing.assert_allclose(beta, np.angle(linear.transmissibility(W, N, xi0)), atol=1e-13)
    # the printed atan of eq. 7 folds the phase into (-pi/2, pi/2); above resonance it is off by pi
    alpha = N / (2 * xi0)
    printed = np.arctan(-alpha * W**3 * N / (-(N + 1) * W**4 + ((N + 1) ** 2 - alpha**2) * W**2 + alpha**2))
    assert np.all(beta[W > 3.0] < -np.pi / 2)
    np.testing.assert_allclose(printed[W > 3.0], beta[W > 3.0] + np.pi, atol=1e-12)


def test_relative_transmissibility_is_T_minus_one():
    W = np.geomspace(0.01, 100.0, 300)
    Tz = linear.relative_transmissibility(W, 3.0, 0.2)
    np.testing.assert_allclose(Tz, linear.transmissibility(W, 3.0, 0.2) - 1.0, rtol=1e-12, atol=1e-14)


def test_fig2_denominator_terms_sum_to_eq6_denominator_and_vanish_at_the_two_resonances():
    N, xi0 = 3.0, 0.1
    W = np.array([1.0, 2.0, 0.7])
    damped, blocked, total = linear.denominator_terms(W, N, xi0)
    assert damped[0] == 0.0 and blocked[1] == 0.0
    np.testing.assert_allclose(total, damped + blocked)
    T = linear.magnitude(W, N, xi0)
    alpha = N / (2 * xi0)
    np.testing.assert_allclose(T**2 * total, W**2 * (N + 1) ** 2 + alpha**2, rtol=1e-13)


@pytest.mark.parametrize("N", N_VALUES)
def test_eq8_is_the_damping_that_minimises_the_numerical_peak_of_eq6(N):
    res = minimize_scalar(lambda x: _peak(N, x), bounds=(0.05, 3.0), method="bounded", options={"xatol": 1e-9})
    assert res.x == pytest.approx(float(linear.optimal_damping(N)), rel=2e-4)
    # at the optimum the peak is the invariant-point value (N + 2)/N
    assert res.fun == pytest.approx((N + 2) / N, rel=1e-6)


@pytest.mark.parametrize("N", N_VALUES)
@pytest.mark.parametrize("xi0", [1e-4, 0.05, 0.5, 5.0, 1e4])
def test_eq9_is_the_numerical_unit_crossing_of_eq6(N, xi0):
    root = brentq(lambda w: linear.magnitude(w, N, xi0) - 1.0, 1.0, 1e3, xtol=1e-14, rtol=1e-14)
    assert float(linear.isolation_frequency(N, xi0)) == pytest.approx(root, rel=1e-10)
    lo, hi = linear.isolation_frequency_bounds(N)
    assert lo <= root <= hi


def test_eq9_tends_to_its_bounds_sqrt2_and_sqrt_2N_plus_2():
    N = 3.0
    lo, hi = linear.isolation_frequency_bounds(N)
    assert float(linear.isolation_frequency(N, 1e-8)) == pytest.approx(float(lo), rel=1e-10)
    assert float(linear.isolation_frequency(N, 1e8)) == pytest.approx(float(hi), rel=1e-10)
    assert float(lo) == pytest.approx(np.sqrt(2.0)) and float(hi) == pytest.approx(np.sqrt(8.0))


def test_eq10_is_the_high_frequency_limit_of_eq6():
    # |T| Omega^2 / (N + 1) = 1 + O(Omega^-2): the error falls 100x per decade and vanishes
    for N in N_VALUES:
        for xi0 in [0.01, 1.0, 100.0]:
            W = np.array([1e2, 1e3, 1e4]) * max(1.0, N / xi0)
            err = np.abs(linear.magnitude(W, N, xi0) / linear.asymptote(W, N) - 1.0)
            assert err[2] < 1e-6
            np.testing.assert_allclose(err[1:] / err[:-1], 1e-2, rtol=0.05)


@pytest.mark.parametrize("N", N_VALUES)
def test_all_curves_pass_through_the_linear_invariant_point(N):
    Wc, Tc = linear.invariant_point(N)
    xi = np.geomspace(1e-3, 100.0, 41)
    np.testing.assert_allclose(linear.magnitude(Wc, N, xi), Tc, rtol=1e-12)
    assert float(Tc) == pytest.approx((N + 2) / N)
    Wr, Zr = linear.relative_invariant_point(N)
    np.testing.assert_allclose(np.abs(linear.relative_transmissibility(Wr, N, xi)), Zr, rtol=1e-12)


def test_functions_broadcast_over_arrays():
    W = np.geomspace(0.1, 10, 7)[:, None]
    N = np.array([1.0, 3.0, 8.0])
    assert linear.transmissibility(W, N, 0.1).shape == (7, 3)
    assert linear.isolation_frequency(N[:, None], np.array([0.1, 1.0])).shape == (3, 2)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: linear.transmissibility(-1.0, 3.0, 0.1), "Omega"),
        (lambda: linear.magnitude([1.0, np.nan], 3.0, 0.1), "Omega"),
        (lambda: linear.phase(1.0, 0.0, 0.1), "N"),
        (lambda: linear.isolation_frequency(3.0, -0.1), "xi0"),
        (lambda: linear.optimal_damping("three"), "N"),
        (lambda: linear.asymptote(1.0, np.inf), "N"),
    ],
)
def test_bad_input_raises_valueerror_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()
