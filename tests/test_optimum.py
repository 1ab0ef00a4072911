"""Invariant point and optimum damping, Section 6 and Appendix B of the paper (eqs. 39-48)."""
import numpy as np
import pytest

from zener import Params, hbm, linear, optimum

XI0_SWEEP = np.geomspace(1e-3, 100.0, 61)  # the range of Fig. 15


@pytest.mark.parametrize(
    "N, gamma, X0", [(3.0, -0.1, 1.0), (3.0, -0.1, 2.0), (8.0, -0.3, 0.7), (3.0, 0.02, 1.0), (1.0, 0.01, 1.5)]
)
def test_every_response_curve_from_xi0_1e3_to_100_passes_through_the_invariant_point(N, gamma, X0):
    Wc, Zc = optimum.invariant_point(Params(N, 1.0, gamma, X0))
    for xi0 in XI0_SWEEP:
        Z = hbm.amplitudes(Wc, Params(N, xi0, gamma, X0))
        assert np.nanmin(np.abs(Z - Zc)) / Zc < 1e-10, xi0
    # and it is the only such point: a nearby frequency gives xi0-dependent amplitudes
    Z = [np.nanmin(hbm.amplitudes(1.01 * Wc, Params(N, xi0, gamma, X0))) for xi0 in (0.01, 1.0)]
    assert abs(Z[0] - Z[1]) > 1e-3 * Zc


def test_invariant_point_tends_to_the_linear_relative_invariant_point():
    for N in [0.5, 3.0, 8.0]:
        Wc, Zc = optimum.invariant_point(Params(N, 1.0, 0.0, 2.0))
        Wl, Zl = linear.relative_invariant_point(N)
        assert Wc == pytest.approx(float(Wl), rel=1e-14)
        assert Zc / 2.0 == pytest.approx(float(Zl), rel=1e-14)
        Wg, Zg = optimum.invariant_point(Params(N, 1.0, -1e-9, 2.0))
        assert Zg / 2.0 == pytest.approx(float(Zl), rel=1e-6)


def test_optimal_damping_puts_the_peak_at_the_invariant_point_eq48():
    N, gamma, X0 = 3.0, -0.1, 1.0
    xi = optimum.optimal_damping(N, gamma, X0)
    Wc, Zc = optimum.invariant_point(Params(N, xi, gamma, X0))
    # the cost of eq. 48 vanishes there and is positive on either side
    J = optimum.cost([0.9 * xi, xi, 1.1 * xi], N, gamma, X0)
    assert J[1] < 1e-20 and J[0] > 1e-4 and J[2] > 1e-4
    # a single root at Omega_c (Delta < 0), given by eq. 44 (p > 0, as Appendix B's asinh
    # and sqrt(p) assume; the printed constraint p < 0 would select eq. 43 and has no solution)
    p = Params(N, xi, gamma, X0)
    assert hbm.discriminant(Wc, p) < 0
    a, b, c, d = hbm.coefficients(Wc, p)
    assert (3 * a * c - b**2) / (3 * a**2) > 0
    # the curve's global maximum is the invariant point
    W = np.linspace(0.05, 6.0, 60001)
    Z = hbm.amplitudes(W, p)
    assert np.nanmax(Z) == pytest.approx(Zc, rel=1e-8)
    assert W[np.nanargmax(np.nanmax(Z, axis=1))] == pytest.approx(Wc, abs=2e-4)


def test_optimal_damping_agrees_with_brute_force_minimum_peak():
    N, gamma, X0 = 3.0, -0.1, 1.0
    xi = optimum.optimal_damping(N, gamma, X0)
    grid = np.linspace(0.3, 0.7, 201)
    best, pk = optimum.optimal_damping_bruteforce(N, gamma, X0, grid, np.linspace(0.05, 6.0, 6001))
    assert abs(best - xi) <= grid[1] - grid[0]
    _, Zc = optimum.invariant_point(Params(N, xi, gamma, X0))
    assert pk >= Zc * (1 - 1e-6) and pk == pytest.approx(Zc, rel=1e-4)


def test_optimal_damping_in_the_linear_limit_minimises_the_relative_transmissibility_peak():
    for N in [1.0, 3.0, 8.0]:
        xi = optimum.optimal_damping(N, 0.0, 1.0)
        assert xi == pytest.approx(N / np.sqrt(2 * (N + 1) * (N + 2)), rel=1e-14)
        W = np.linspace(0.05, 2 * np.sqrt(N + 1), 8001)
        grid = np.linspace(0.8 * xi, 1.2 * xi, 81)
        peaks = [np.max(np.abs(linear.relative_transmissibility(W, N, x))) for x in grid]
        assert abs(grid[int(np.argmin(peaks))] - xi) <= grid[1] - grid[0]


def test_fig16_band_of_damping_without_jumps_contains_the_optimum():
    N, gamma, X0 = 3.0, -0.1, 1.0
    W = np.geomspace(0.05, 20.0, 2000)
    xi = np.geomspace(1e-2, 20.0, 120)
    lo, hi = optimum.jump_free_range(N, gamma, X0, W, xi)
    assert lo < optimum.optimal_damping(N, gamma, X0) < hi
    # inside the band one root everywhere; just outside, a three-root (jump) region
    assert np.all(hbm.response(W, Params(N, np.sqrt(lo * hi), gamma, X0)).n_roots == 1)
    below = xi[xi < lo].max()
    above = xi[xi > hi].min()
    assert np.any(hbm.response(W, Params(N, below, gamma, X0)).n_roots == 3)
    assert np.any(hbm.response(W, Params(N, above, gamma, X0)).n_roots == 3)
    sign = optimum.discriminant_map(W, xi, N, gamma, X0)
    assert sign.shape == (xi.size, W.size)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: optimum.invariant_point(Params(3.0, 1.0, 10.0)), "gamma"),
        (lambda: optimum.optimal_damping(3.0, -2.0, 1.0), "gamma"),
        (lambda: optimum.optimal_damping(-3.0, -0.1, 1.0), "N"),
        (lambda: optimum.optimal_damping(3.0, -0.1, 0.0), "X0"),
        (lambda: optimum.optimal_damping(3.0, "x", 1.0), "gamma"),
        (lambda: optimum.cost([0.5, -1.0], 3.0, -0.1, 1.0), "xi0"),
        (lambda: optimum.peak([0.5], 3.0, -0.1, 1.0, [0.0, 1.0]), "Omega"),
    ],
)
def test_bad_input_raises_valueerror_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()
