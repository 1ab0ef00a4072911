"""Invariant point and optimum damping, Section 6 and Appendix B of the paper (eqs. 39-48)."""
import numpy as np
import pytest

import zener._analytic.optimum
from zener import Params, hbm, linear, optimum

XI0_SWEEP = np.geomspace(1e-3, 100.0, 61)  # the range of Fig. 15
FIG17 = Params(N=3.0, xi0=0.5, gamma=-0.1, X0=1.0)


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
        Wl, Zl = linear.relative_invariant_point(Params(N, 1.0))
        assert Wc == pytest.approx(Wl, rel=1e-14)
        assert Zc / 2.0 == pytest.approx(Zl, rel=1e-14)
        Wg, Zg = optimum.invariant_point(Params(N, 1.0, -1e-9, 2.0))
        assert Zg / 2.0 == pytest.approx(Zl, rel=1e-6)


def test_optimal_damping_puts_the_peak_at_the_invariant_point_eq48():
    N, gamma, X0 = 3.0, -0.1, 1.0
    xi = optimum.optimal_damping(Params(N, 1.0, gamma, X0))
    Wc, Zc = optimum.invariant_point(Params(N, xi, gamma, X0))
    # the cost of eq. 48 vanishes there and is positive on either side
    J = optimum.cost(Params(N, 1.0, gamma, X0), xi0=[0.9 * xi, xi, 1.1 * xi])
    assert J[1] < 1e-20 and J[0] > 1e-4 and J[2] > 1e-4
    assert optimum.cost(Params(N, xi, gamma, X0)) < 1e-20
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
    p = Params(3.0, 1.0, -0.1, 1.0)
    xi = optimum.optimal_damping(p)
    grid = np.linspace(0.3, 0.7, 201)
    best, pk = optimum.optimal_damping_bruteforce(np.linspace(0.05, 6.0, 6001), p, grid)
    assert abs(best - xi) <= grid[1] - grid[0]
    _, Zc = optimum.invariant_point(p.replace(xi0=xi))
    assert pk >= Zc * (1 - 1e-6) and pk == pytest.approx(Zc, rel=1e-4)


def test_optimal_damping_in_the_linear_limit_minimises_the_relative_transmissibility_peak():
    for N in [1.0, 3.0, 8.0]:
        p = Params(N, 1.0, 0.0, 1.0)
        xi = optimum.optimal_damping(p)
        assert xi == pytest.approx(N / np.sqrt(2 * (N + 1) * (N + 2)), rel=1e-14)
        W = np.linspace(0.05, 2 * np.sqrt(N + 1), 8001)
        grid = np.linspace(0.8 * xi, 1.2 * xi, 81)
        peaks = np.max(np.abs(linear.relative_transmissibility(W[None, :], p, xi0=grid[:, None])), axis=1)
        assert abs(grid[int(np.argmin(peaks))] - xi) <= grid[1] - grid[0]


def _three_roots_near(Omega, p):
    """Whether eq. 24 has three roots somewhere within 10 % of Omega (a fine grid: near a
    cusp the three-root sliver is narrow)."""
    return bool(np.any(hbm.response(np.geomspace(Omega / 1.1, Omega * 1.1, 200_001),
                                    p).n_roots == 3))


def test_fig16_band_of_damping_without_jumps_ends_at_the_cusps_and_contains_the_optimum():
    N, gamma, X0 = 3.0, -0.1, 1.0
    p = Params(N, 1.0, gamma, X0)
    lo, hi = optimum.jump_free_range(p)
    assert lo < optimum.optimal_damping(p) < hi
    # inside the band one root everywhere; just outside each end, three roots somewhere
    W = np.geomspace(0.05, 20.0, 20_000)
    assert np.all(hbm.response(W, Params(N, np.sqrt(lo * hi), gamma, X0)).n_roots == 1)
    c = optimum.cusps(p, "xi0")
    np.testing.assert_array_equal(c.q, [lo, hi])
    for q, Wc, outside in ((lo, c.Omega[0], 1 - 1e-3), (hi, c.Omega[1], 1 + 1e-3)):
        assert _three_roots_near(Wc, p.replace(xi0=q * outside))
        assert not _three_roots_near(Wc, p.replace(xi0=q / outside))
        # the cusp itself: eq. 24's three roots merge there (a triple root)
        Z = hbm.amplitudes(Wc, p.replace(xi0=q))
        Zc = c.Z[c.q == q][0] * X0
        assert np.nanmax(np.abs(Z - Zc)) < 1e-4 * Zc
    # the old grid scan (Fig. 16 b's first version) printed 4.08: three roots there
    assert _three_roots_near(1.62, p.replace(xi0=3.78))
    sign = optimum.discriminant_map(W[::20], p, np.geomspace(1e-2, 20.0, 120))
    xi = np.geomspace(1e-2, 20.0, 120)
    assert sign.shape == (xi.size, W[::20].size)
    # row i is the sign of eq. 42 at xi[i]: three roots (+1) exactly where a jump region is
    for i in (0, int(np.argmin(np.abs(xi - lo))), xi.size - 1):
        q = p.replace(xi0=xi[i])
        np.testing.assert_array_equal(sign[i], np.sign(hbm.discriminant(W[::20], q)))
        assert np.array_equal(sign[i] > 0, hbm.response(W[::20], q).n_roots == 3)


@pytest.mark.parametrize("per_decade", [500, 16_000])
def test_the_band_does_not_depend_on_the_bracketing_grid(monkeypatch, per_decade):
    p = Params(3.0, 1.0, -0.1, 1.0)
    band = optimum.jump_free_range(p)
    monkeypatch.setattr(zener._analytic.optimum, "CUSP_GRID_PER_DECADE", per_decade)
    np.testing.assert_allclose(optimum.jump_free_range(p), band, rtol=4e-16)


@pytest.mark.parametrize("parameter", ["X0", "gamma"])
def test_critical_amplitude_and_nonlinearity_are_the_cusps_and_agree_with_the_damping_ones(
        parameter):
    p = Params(3.0, 0.1, -0.1, 1.0)
    c = optimum.cusps(p, parameter)
    assert c.q.size >= 1
    for q, Wc, beyond in zip(c.q, c.Omega, c.jumps_beyond):
        at = p.replace(**{parameter: float(q)})
        # the same cusp seen in xi0: at the critical value, 0.1 is a critical damping
        assert np.min(np.abs(optimum.cusps(at, "xi0").q / 0.1 - 1)) < 1e-12
        jumpy, calm = (1 + 1e-3, 1 - 1e-3) if beyond else (1 - 1e-3, 1 + 1e-3)
        assert _three_roots_near(Wc, p.replace(**{parameter: float(q * jumpy)}))
        assert not _three_roots_near(Wc, p.replace(**{parameter: float(q * calm)}))


def test_no_cusp_and_no_jump_without_the_cubic_term():
    p = Params(3.0, 0.1, 0.0, 1.0)
    assert optimum.cusps(p, "xi0").q.size == 0
    assert optimum.jump_free_range(p) == (0.0, np.inf)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: optimum.invariant_point(Params(3.0, 1.0, 10.0)), "gamma"),
        (lambda: optimum.optimal_damping(Params(3.0, 1.0, -2.0, 1.0)), "gamma"),
        (lambda: optimum.optimal_damping((3.0, -0.1, 1.0)), "p"),
        (lambda: optimum.invariant_point(None), "p"),
        (lambda: optimum.cost(FIG17, xi0=[0.5, -1.0]), "xi0"),
        (lambda: optimum.cost(FIG17, xi0=np.nan), "xi0"),
        (lambda: optimum.cost("FIG17"), "p"),
        (lambda: optimum.peak([0.0, 1.0], FIG17), "Omega"),
        (lambda: optimum.peak([0.5, 1.0], FIG17, xi0=[0.5, 0.0]), "xi0"),
        (lambda: optimum.peak([0.5, 1.0], 3.0, xi0=0.5), "p"),
        (lambda: optimum.discriminant_map([0.5, 1.0], FIG17, [0.1, -0.1]), "xi0"),
        (lambda: optimum.discriminant_map([0.5, -1.0], FIG17, [0.1]), "Omega"),
        (lambda: optimum.discriminant_map([0.5, 1.0], {"N": 3.0}, [0.1]), "p"),
        (lambda: optimum.jump_free_range((3.0, -0.1, 1.0)), "p"),
        (lambda: optimum.cusps(FIG17, "N"), "parameter"),
        (lambda: optimum.optimal_damping_bruteforce([0.5, 1.0], FIG17, [np.inf]), "xi0"),
    ],
)
def test_bad_input_raises_valueerror_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def test_the_xi0_argument_of_cost_and_peak_is_p_replace_xi0_point_for_point():
    W = np.linspace(0.05, 6.0, 601)
    xi = np.array([[0.05, 0.3], [0.456, 2.0]])
    J = optimum.cost(FIG17, xi0=xi)
    pk = optimum.peak(W, FIG17, xi0=xi)
    assert J.shape == pk.shape == xi.shape
    for i, x in np.ndenumerate(xi):
        q = FIG17.replace(xi0=x)
        assert J[i] == optimum.cost(q)
        assert pk[i] == optimum.peak(W, q) == np.nanmax(hbm.amplitudes(W, q))
    # xi0=None is p.xi0
    assert optimum.cost(FIG17) == optimum.cost(FIG17, xi0=FIG17.xi0)
    assert optimum.peak(W, FIG17) == optimum.peak(W, FIG17, xi0=FIG17.xi0)
    # the brute force picks the grid point of the lowest peak
    best, Zp = optimum.optimal_damping_bruteforce(W, FIG17, xi)
    assert (best, Zp) == (float(xi.flat[np.argmin(pk)]), float(pk.min()))


def test_invariant_point_and_optimum_do_not_depend_on_p_xi0():
    for xi0 in (1e-3, 0.5, 100.0):
        q = FIG17.replace(xi0=xi0)
        assert optimum.invariant_point(q) == optimum.invariant_point(FIG17)
        assert optimum.optimal_damping(q) == optimum.optimal_damping(FIG17)


PAPER = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


@pytest.mark.parametrize("call, name", [
    (lambda: optimum.peak([], PAPER), "Omega"),
    (lambda: optimum.optimal_damping_bruteforce([], PAPER, [0.1, 0.2]), "Omega"),
    (lambda: optimum.optimal_damping_bruteforce([1.0], PAPER, []), "xi0"),
    (lambda: optimum.peak(np.array([1.0 + 1j]), PAPER), "Omega"),
    (lambda: optimum.cost(PAPER, xi0=["0.1"]), "xi0"),
    (lambda: optimum.cost(PAPER.replace(N=1e100)), "N"),
])
def test_empty_non_real_and_out_of_range_input_names_the_right_parameter(call, name):
    """Issue 11 Lesser: peak(Omega=[]) said "zero-size array", cost with a huge N named
    Omega (the invariant point's frequency, which the caller never gave) or failed
    with "All-NaN slice"; complex values were truncated."""
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def test_optimum_holds_for_a_stiff_second_spring():
    """N = 1e14: Z_c - X0 ~ 2 X0 / N cancels in the difference; the cancellation-free
    form still gives the zero-slope optimum (eq. 48: the cost vanishes there)."""
    p = PAPER.replace(N=1e14)
    xi = optimum.optimal_damping(p)
    assert optimum.cost(p, xi0=xi) < 1e-12 * optimum.cost(p, xi0=2 * xi)
