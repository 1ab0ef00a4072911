"""Stability of the periodic response, Section 5 of the paper (eqs. 30-38)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from zener import Params, hbm, stability

SOFT = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
HARD = Params(N=3.0, xi0=0.1, gamma=0.02, X0=1.0)


def det_36_37(W, U, p):
    """Determinant of the 2x2 system of eqs. 36-37, written out from the printed equations."""
    g = p.gamma * U**2
    m11 = p.alpha * (9 / 4 * g + 1 - W**2)
    m12 = W * (3 / 4 * g + p.N + 1 - W**2)
    m21 = -W * (9 / 4 * g + p.N + 1 - W**2)
    m22 = p.alpha * (3 / 4 * g + 1 - W**2)
    return m11 * m22 - m12 * m21


@pytest.mark.parametrize("p", [SOFT, HARD, Params(8.0, 3.0, -0.5, 2.0)])
def test_eq38_is_the_determinant_of_eqs36_37(p):
    W, U = np.meshgrid(np.linspace(0.1, 4.0, 50), np.linspace(0.0, 6.0, 40))
    D = stability.determinant(W, U, p)
    ref = det_36_37(W, U, p)
    np.testing.assert_allclose(D, ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))


@pytest.mark.parametrize("p", [SOFT, HARD])
def test_eq38_is_the_derivative_of_the_eq24_cubic_in_Z_squared(p):
    W, U = np.meshgrid(np.linspace(0.1, 4.0, 30), np.linspace(0.5, 6.0, 30))
    a, b, c, d = hbm.coefficients(W, p)
    u = U**2
    dF = (3 * a * u + 2 * b) * u + c
    np.testing.assert_allclose(stability.determinant(W, U, p), dF, rtol=1e-12)


def test_instability_region_does_not_depend_on_X0():
    W, U = np.meshgrid(np.linspace(0.1, 2.0, 60), np.linspace(0.0, 5.0, 60))
    m1 = stability.unstable(W, U, SOFT)
    assert m1.any() and not m1.all()
    assert np.array_equal(m1, stability.unstable(W, U, SOFT.replace(X0=7.0)))


@pytest.mark.parametrize("p", [SOFT, HARD, Params(3.0, 2.0, -0.1)])
def test_boundary_curves_enclose_exactly_the_unstable_grid_points(p):
    W = np.linspace(0.05, 4.0, 400)
    U = np.linspace(0.01, 10.0, 500)
    lo, hi = stability.boundary(W, p)
    mask = stability.unstable(W[None, :], U[:, None], p)
    inside = (U[:, None] > lo[None, :]) & (U[:, None] < hi[None, :])
    assert np.isfinite(lo).any()
    near = (np.abs(U[:, None] - lo[None, :]) < 1e-9) | (np.abs(U[:, None] - hi[None, :]) < 1e-9)
    assert np.array_equal(mask[~near], inside[~near])
    # on the boundary eq. 38 vanishes
    ok = np.isfinite(lo)
    for Ub in (lo[ok], hi[ok]):
        D = stability.determinant(W[ok], Ub, p)
        scale = stability.determinant(W[ok], 0.0, p)
        np.testing.assert_allclose(D / scale, 0.0, atol=1e-10)


@pytest.mark.parametrize("p", [SOFT, HARD])
def test_boundary_meets_the_traced_response_where_its_tangent_is_vertical(p):
    ds = 2e-3
    W, Z = hbm.trace(p, (1e-2, 2.0), ds=ds)
    dW = np.diff(W)
    turn = np.nonzero(dW[:-1] * dW[1:] < 0)[0] + 1
    assert turn.size == 2
    lo, hi = stability.boundary(W[turn], p)
    dist = np.fmin(np.abs(lo - Z[turn]), np.abs(hi - Z[turn])) / p.X0
    assert np.all(dist < ds)
    # and the traced points between the two turns (the middle branch) are inside the unstable region
    i, j = np.sort(turn)
    mid = slice(i + 3, j - 2)
    assert np.all(stability.unstable(W[mid], Z[mid], p))
    outer = np.r_[0 : i - 3, j + 3 : W.size]
    assert not np.any(stability.unstable(W[outer], Z[outer], p))


def test_eq38_verdicts_hold_for_direct_integration_of_eq18():
    # hardening case, three HBM roots at Omega = 1.27: start eq. 18 exactly on each branch
    p, W = HARD, 1.27
    hb = hbm.response(W, p)
    assert list(hb.stable) == [True, False, True]
    a, N, g = p.alpha, p.N, p.gamma
    A, phi = p.X0 * W**2 * np.sqrt(a * a + W * W), np.arctan2(W, a)

    def rhs(t, y):
        z, z1, z2 = y
        return [z1, z2, A * np.cos(W * t + phi) - a * z2 - (N + 1 + 3 * g * z * z) * z1 - a * (1 + g * z * z) * z]

    T = 2 * np.pi / W
    final = []
    for Z, th in zip(hb.Z, hb.theta):
        psi = phi + th
        y0 = [Z * np.cos(psi), -W * Z * np.sin(psi), -W * W * Z * np.cos(psi)]
        sol = solve_ivp(rhs, (0, 50 * T), y0, rtol=1e-8, atol=1e-10, dense_output=True)
        final.append(np.max(np.abs(sol.sol(np.linspace(45 * T, 50 * T, 1000))[0])))
    final = np.array(final)
    # stable branches stay (to the single-harmonic error), the middle one leaves for the upper
    np.testing.assert_allclose(final[[0, 2]], hb.Z[[0, 2]], rtol=0.03)
    assert abs(final[1] / hb.Z[1] - 1) > 0.1
    assert final[1] == pytest.approx(final[2], rel=1e-3)


def test_light_and_heavy_damping_boundaries_are_the_limits_of_eq38():
    W = np.linspace(0.2, 3.0, 300)
    for xi0, damping in [(1e-7, "low"), (1e7, "high")]:
        p = Params(3.0, xi0, -0.1)
        lo, hi = stability.boundary(W, p)
        ub, ui = stability.limit_boundaries(W, p, damping)
        ok = np.isfinite(lo) & np.isfinite(ui) & np.isfinite(ub)
        assert ok.sum() > 50
        np.testing.assert_allclose(lo[ok], ui[ok], rtol=1e-4)
        np.testing.assert_allclose(hi[ok], ub[ok], rtol=1e-4)


def test_linear_system_has_no_instability():
    p = Params(3.0, 0.1, 0.0)
    lo, hi = stability.boundary(np.linspace(0.1, 5, 50), p)
    assert np.all(np.isnan(lo)) and np.all(np.isnan(hi))
    assert not stability.unstable(np.linspace(0.1, 5, 50), 3.0, p).any()


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: stability.determinant(-1.0, 1.0, SOFT), "Omega"),
        (lambda: stability.determinant(1.0, -1.0, SOFT), "U"),
        (lambda: stability.boundary(np.nan, SOFT), "Omega"),
        (lambda: stability.determinant(1.0, [0.5, np.inf], SOFT), "U"),
        (lambda: stability.determinant(1.0, 1.0, (3.0, 0.1, -0.1)), "p"),
        (lambda: stability.unstable(1.0, 1.0, None), "p"),
        (lambda: stability.boundary(1.0, "SOFT"), "p"),
        (lambda: stability.limit_boundaries(1.0, SOFT.replace(gamma=0.0), "low"), "gamma"),
        (lambda: stability.limit_boundaries(-1.0, SOFT, "low"), "Omega"),
        (lambda: stability.limit_boundaries(1.0, 3.0, "low"), "p"),
        (lambda: stability.limit_boundaries(1.0, SOFT, "medium"), "damping"),
    ],
)
def test_bad_input_raises_valueerror_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def test_complex_amplitudes_are_a_value_error_naming_U():
    """Issue 11 item 5: U = 1+1j was evaluated at U = 1."""
    with pytest.raises(ValueError, match="U"):
        stability.determinant(1.0, np.array([1 + 1j]), SOFT)
    with pytest.raises(ValueError, match="Omega"):
        stability.boundary(np.array([1 + 1j]), SOFT)
