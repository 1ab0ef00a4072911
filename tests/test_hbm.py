"""Harmonic balance, Section 4 and Appendix A of the paper (eqs. 19-29, 41-47)."""
from fractions import Fraction

import numpy as np
import pytest

from zener import Params, hbm, linear, stability

CASES = [
    Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0),  # Figs. 5a, 6, 7: softening, jumps
    Params(N=3.0, xi0=0.1, gamma=0.02, X0=1.0),  # Fig. 5a: hardening, jumps
    Params(N=3.0, xi0=10.0, gamma=-0.1, X0=1.0),  # Fig. 5b: heavy damping, second resonance
    Params(N=8.0, xi0=1.0, gamma=-0.1, X0=3.0),  # Fig. 13
    Params(N=3.0, xi0=0.01, gamma=1.0, X0=0.5),
]
OMEGA = np.geomspace(0.05, 50.0, 3001)


def eq23_rhs(W, Z, p):
    """(Z/X0)^2 from the right-hand side of eq. 23, written out independently."""
    g = 0.75 * p.gamma
    a2 = p.alpha**2
    den = a2 * (1 - W**2 + g * Z**2) ** 2 + W**2 * (p.N + 1 - W**2 + g * Z**2) ** 2
    return W**4 * (a2 + W**2) / den


def eq24_poly(W, Z, p):
    a, b, c, d = hbm.coefficients(W, p)
    u = Z**2
    return ((a * u + b) * u + c) * u + d, np.abs(d)


@pytest.mark.parametrize("p", CASES)
def test_roots_of_eq24_satisfy_eq23_to_1e10_relative(p):
    Z = hbm.amplitudes(OMEGA, p)
    W = OMEGA[:, None]
    ok = np.isfinite(Z)
    rel = (Z / p.X0) ** 2 / eq23_rhs(W, Z, p) - 1.0
    assert np.max(np.abs(rel[ok])) < 1e-10


@pytest.mark.parametrize("p", CASES)
def test_roots_of_eq24_agree_with_numpy_roots(p):
    W = OMEGA[::10]
    Z = hbm.amplitudes(W, p)
    for w, z in zip(W, Z):
        r = np.roots(hbm.coefficients(w, p))
        r = np.sort(r.real[(np.abs(r.imag) <= 1e-7 * np.abs(r)) & (r.real > 0)])
        zz = z[np.isfinite(z)]
        assert zz.size == r.size
        np.testing.assert_allclose(zz**2, r, rtol=1e-6)


def test_cubic_roots_closed_form_matches_numpy_roots_and_handles_degenerate_cases():
    rng = np.random.default_rng(3)
    coef = rng.normal(size=(2000, 4))
    x = hbm.cubic_roots(*coef.T)
    for row, xr in zip(coef, x):
        r = np.roots(row)
        r = np.sort(r.real[np.abs(r.imag) < 1e-9])
        got = xr[np.isfinite(xr)]
        assert got.size == r.size
        np.testing.assert_allclose(got, r, rtol=1e-9, atol=1e-9)
    # a double root at 1 and a simple root at -2: (x - 1)^2 (x + 2) = x^3 - 3x + 2
    np.testing.assert_allclose(hbm.cubic_roots(1.0, 0.0, -3.0, 2.0)[[0, -1]], [-2.0, 1.0], atol=1e-7)
    # a = 0: quadratic; a = b = 0: linear
    np.testing.assert_allclose(hbm.cubic_roots(0.0, 1.0, -3.0, 2.0)[:2], [1.0, 2.0])
    np.testing.assert_allclose(hbm.cubic_roots(0.0, 0.0, 2.0, -1.0)[0], 0.5)
    # tiny root next to huge ones: eq. 47's shift b/(3a) would cancel without polishing
    x = hbm.cubic_roots(1.0, -2e8, 1e16, -1e16 * 1e-6)
    assert x[0] == pytest.approx(1e-6, rel=1e-12)


def test_gamma_zero_reproduces_the_linear_relative_and_absolute_transmissibility():
    for xi0 in [0.05, 0.5, 5.0]:
        for gamma in [0.0, 1e-12]:
            p = Params(N=3.0, xi0=xi0, gamma=gamma, X0=1.0)
            hb = hbm.response(OMEGA, p)
            Tz = linear.relative_transmissibility(OMEGA, p)
            np.testing.assert_allclose(hb.Z_over_X0[:, 0], np.abs(Tz), rtol=1e-9)
            np.testing.assert_allclose(hb.X_over_X0[:, 0], linear.magnitude(OMEGA, p), rtol=1e-8)
            np.testing.assert_allclose(hb.beta[:, 0], linear.phase(OMEGA, p), atol=1e-8)
            phi = np.arctan2(OMEGA, p.alpha)
            dphase = np.angle(np.exp(1j * (hb.theta[:, 0] + phi)) / Tz)
            np.testing.assert_allclose(dphase, 0.0, atol=1e-8)
            assert np.all(np.isnan(hb.Z[:, 1:])) if gamma == 0.0 else True


def _hbm_single_dof(W, Omega2, p):
    """Real roots Z of the HBM of z'' + Omega2 z + gamma z^3 = Omega^2 X0 cos: u (Omega2 - W^2 + g u)^2 = X0^2 W^4."""
    g = 0.75 * p.gamma
    out = []
    for w in W:
        e = Omega2 - w**2
        r = np.roots([g**2, 2 * g * e, e**2, -(p.X0**2) * w**4])
        out.append(np.sort(np.sqrt(r.real[(np.abs(r.imag) < 1e-9) & (r.real > 0)])))
    return out


@pytest.mark.parametrize("gamma", [-0.1, 0.05])
def test_light_damping_tends_to_the_duffing_oscillator_of_eq15(gamma):
    W = np.geomspace(0.1, 5.0, 60)
    p = Params(N=3.0, xi0=1e-7, gamma=gamma, X0=1.0)
    Z = hbm.amplitudes(W, p)
    for z, ref in zip(Z, _hbm_single_dof(W, 1.0, p)):
        zz = z[np.isfinite(z)]
        assert zz.size == ref.size
        np.testing.assert_allclose(zz, ref, rtol=1e-5)


@pytest.mark.parametrize("gamma", [-0.1, 0.05])
def test_heavy_damping_tends_to_eq17_with_resonance_at_sqrt_N_plus_1(gamma):
    W = np.geomspace(0.1, 5.0, 60)
    p = Params(N=3.0, xi0=1e7, gamma=gamma, X0=1.0)
    Z = hbm.amplitudes(W, p)
    for z, ref in zip(Z, _hbm_single_dof(W, p.N + 1.0, p)):
        zz = z[np.isfinite(z)]
        assert zz.size == ref.size
        np.testing.assert_allclose(zz, ref, rtol=1e-5)
    # the small-amplitude resonance of the blocked-damper system is at sqrt(N + 1)
    lin = Params(N=3.0, xi0=1e3, gamma=0.0)
    W = np.linspace(1.5, 2.5, 100001)
    assert W[np.argmax(hbm.amplitudes(W, lin)[:, 0])] == pytest.approx(2.0, abs=1e-4)


@pytest.mark.parametrize("p", CASES)
def test_theta_solves_eqs21_22_and_X_beta_solve_eqs27_28(p):
    hb = hbm.response(OMEGA, p)
    W = OMEGA[:, None]
    g = 0.75 * p.gamma
    A = p.X0 * W**2 * np.sqrt(p.alpha**2 + W**2)
    ok = np.isfinite(hb.Z)
    lhs21 = p.alpha * hb.Z * (1 - W**2 + g * hb.Z**2)
    lhs22 = -W * hb.Z * (p.N + 1 - W**2 + g * hb.Z**2)
    np.testing.assert_allclose((lhs21 - A * np.cos(hb.theta))[ok] / A[ok.any(1)].repeat(ok.sum(1)), 0, atol=1e-10)
    np.testing.assert_allclose((lhs22 - A * np.sin(hb.theta))[ok] / A[ok.any(1)].repeat(ok.sum(1)), 0, atol=1e-10)
    phi = np.arctan(W / p.alpha)
    X27 = np.sqrt(hb.Z**2 + p.X0**2 + 2 * hb.Z * p.X0 * np.cos(hb.theta + phi))
    # eq. 27 cancels where X << Z ~ X0 (isolation region): compare on the scale Z + X0
    np.testing.assert_allclose((hb.X - X27)[ok] / (hb.Z + p.X0)[ok], 0.0, atol=1e-12)
    beta = np.arctan2(np.sin(hb.theta + phi), np.cos(hb.theta + phi) + p.X0 / hb.Z)
    np.testing.assert_allclose(np.angle(np.exp(1j * (hb.beta - beta)))[ok], 0.0, atol=1e-10)
    assert np.all(np.isnan(hb.X[~ok])) and not np.any(hb.stable[~ok])


def test_X1_and_Z1_follow_from_eqs_2_and_12():
    p = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
    hb = hbm.response(OMEGA, p)
    W = OMEGA[:, None]
    k = 2 * p.xi0 * W / np.sqrt(p.N**2 + 4 * p.xi0**2 * W**2)
    np.testing.assert_allclose(hb.Z1, k * hb.Z, rtol=1e-12)  # eq. 29 as printed
    # x1 = z1 + x0; the damper-free limit leaves the second spring unloaded (x1 -> x0),
    # the blocked damper makes x1 -> x
    W = np.array([0.5, 3.0])
    soft = hbm.response(W, p.replace(xi0=1e-9))
    np.testing.assert_allclose(soft.X1_over_X0[:, 0], 1.0, rtol=1e-7)
    stiff = hbm.response(W, p.replace(xi0=1e9))
    np.testing.assert_allclose(stiff.X1[:, 0], stiff.X[:, 0], rtol=1e-7)
    # linear case: x1 from eq. 2 in phasors, (j 2 xi0 Omega X + N X0) / (N + j 2 xi0 Omega)
    lin = Params(N=3.0, xi0=0.3, gamma=0.0)
    T = linear.transmissibility(OMEGA, lin)
    jw = 2j * 0.3 * OMEGA
    np.testing.assert_allclose(hbm.response(OMEGA, lin).X1[:, 0], np.abs((jw * T + 3.0) / (3.0 + jw)), rtol=1e-9)


def test_eq25_is_the_same_polynomial_as_eq24():
    rng = np.random.default_rng(7)
    for p in CASES:
        W = rng.uniform(0.1, 5.0, 200)
        Z = rng.uniform(0.1, 5.0, 200) * p.X0
        f24, _ = eq24_poly(W, Z, p)
        a1, b1, c1, d1 = hbm.frequency_coefficients(Z, p)
        w = W**2
        f25 = ((a1 * w + b1) * w + c1) * w + d1
        scale = np.abs(a1 * w**3) + np.abs(b1 * w**2) + np.abs(c1 * w) + np.abs(d1)
        np.testing.assert_allclose((f24 - f25) / scale, 0.0, atol=1e-13)


@pytest.mark.parametrize("p", CASES[:4])
def test_traced_curve_satisfies_eq24_and_is_one_connected_polyline(p):
    W, Z = hbm.trace(p, (1e-2, 8.0), ds=5e-3)
    f, scale = eq24_poly(W, Z, p)
    a, b, c, d = hbm.coefficients(W, p)
    terms = np.abs(a * Z**6) + np.abs(b * Z**4) + np.abs(c * Z**2) + scale
    assert np.max(np.abs(f) / terms) < 1e-12
    assert np.max(np.abs(hbm.residual(W, Z, p))) < 1e-10
    step = np.hypot(np.diff(W), np.diff(Z) / p.X0)
    assert np.max(step) < 1.5 * 5e-3
    assert W[0] == pytest.approx(1e-2) and W[-1] >= 8.0


def test_trace_of_the_linear_case_is_the_linear_relative_transmissibility():
    lin = Params(3.0, 0.1, 0.0)
    W, Z = hbm.trace(lin, (1e-2, 5.0), ds=1e-2)
    np.testing.assert_allclose(Z, np.abs(linear.relative_transmissibility(W, lin)), rtol=1e-12)
    assert np.all(np.diff(W) > 0)


@pytest.mark.parametrize("p", CASES[:2])
def test_trace_passes_through_every_fold_and_the_folds_are_where_eq38_vanishes(p):
    ds = 2e-3
    W, Z = hbm.trace(p, (1e-2, 2.0), ds=ds)
    dW = np.diff(W)
    turn = np.nonzero(dW[:-1] * dW[1:] < 0)[0] + 1
    Wf, Zf = hbm.folds(p, (0.05, 8.0))
    assert turn.size == Wf.size == 2
    order = np.argsort(W[turn])
    np.testing.assert_allclose(W[turn][order], Wf, rtol=1e-5)
    np.testing.assert_allclose(Z[turn][order] / p.X0, Zf / p.X0, atol=ds)
    # eq. 38 boundary at the fold frequency meets the traced curve
    lo, hi = stability.boundary(Wf, p)
    bound = np.where(np.abs(lo - Zf) < np.abs(hi - Zf), lo, hi)
    np.testing.assert_allclose(bound, Zf, rtol=1e-5)
    np.testing.assert_allclose(stability.determinant(Wf, Zf, p) / stability.determinant(Wf, 0.5 * Zf, p), 0.0, atol=1e-6)


@pytest.mark.parametrize("p", CASES[:2] + [CASES[4]])
def test_middle_branch_of_a_three_root_region_is_the_unstable_one(p):
    hb = hbm.response(OMEGA, p)
    three = hb.n_roots == 3
    assert three.any()
    assert np.all(hb.stable[three] == [True, False, True])
    assert np.all(hb.stable[hb.n_roots == 1, 0])


@pytest.mark.parametrize("p", CASES)
def test_discriminant_sign_of_eq42_counts_the_real_roots(p):
    W = OMEGA[::7]
    delta = hbm.discriminant(W, p)
    r = np.array([np.sum(np.abs(np.roots(hbm.coefficients(w, p)).imag) < 1e-9) for w in W])
    clear = np.abs(delta) > 1e-8 * np.max(np.abs(delta))
    assert np.all((delta[clear] > 0) == (r[clear] == 3))


def test_backbones_are_eqs21_22_with_zero_forcing():
    p = Params(N=3.0, xi0=0.1, gamma=-0.1)
    Z = np.linspace(0.1, 10.0, 100)
    W1, W2 = hbm.backbone(Z, p)
    ok1, ok2 = np.isfinite(W1), np.isfinite(W2)
    np.testing.assert_allclose((1 - W1**2 + 0.75 * p.gamma * Z**2)[ok1], 0.0, atol=1e-12)
    np.testing.assert_allclose((p.N + 1 - W2**2 + 0.75 * p.gamma * Z**2)[ok2], 0.0, atol=1e-12)
    # softening: zero frequency at Z = sqrt(-4/(3 gamma)) and sqrt(-4 (N+1)/(3 gamma))
    z1, z2 = np.sqrt(-4 / (3 * p.gamma)), np.sqrt(-4 * (p.N + 1) / (3 * p.gamma))
    assert np.all(np.isnan(W1[Z > z1])) and np.all(ok1[Z < z1])
    assert np.all(np.isnan(W2[Z > z2])) and np.all(ok2[Z < z2])
    # the light-damping response peak lies on the first backbone
    lp = p.replace(xi0=0.01, X0=0.01)
    W = np.linspace(0.9, 1.1, 200001)
    Z = np.nanmax(hbm.amplitudes(W, lp), axis=1)
    i = np.argmax(Z)
    assert W[i] < 0.995  # bent to the left, and on the backbone
    assert W[i] == pytest.approx(float(hbm.backbone(Z[i], lp)[0]), rel=2e-4)


def test_response_at_traced_points_matches_response_and_marks_the_middle_branch_unstable():
    p = CASES[0]
    W, Z = hbm.trace(p, (1e-2, 3.0), ds=5e-3)
    along = hbm.response_at(W, Z, p)
    assert along.X.shape == W.shape
    grid = hbm.response(W, p)
    k = np.nanargmin(np.abs(grid.Z - Z[:, None]), axis=1)
    rows = np.arange(W.size)
    for name in ["X", "theta", "beta", "X1", "Z1"]:
        np.testing.assert_allclose(getattr(along, name), getattr(grid, name)[rows, k], rtol=1e-7, atol=1e-9)
    assert np.array_equal(along.stable, grid.stable[rows, k])
    # stable, then one unstable stretch between the two folds, then stable again
    changes = np.count_nonzero(np.diff(along.stable.astype(int)))
    assert changes == 2 and along.stable[0] and along.stable[-1]


def test_slope_matches_finite_differences():
    p = Params(N=3.0, xi0=0.5, gamma=-0.1)
    W = np.array([0.5, 1.0, 1.5, 3.0])
    h = 1e-6
    fd = (hbm.amplitudes(W + h, p) - hbm.amplitudes(W - h, p)) / (2 * h)
    np.testing.assert_allclose(hbm.slope(W, p)[:, 0], fd[:, 0], rtol=1e-6)


def test_response_arrays_have_branch_axis_last_and_ratios_divide_by_X0():
    p = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=2.0)
    W = np.geomspace(0.1, 10, 12).reshape(3, 4)
    hb = hbm.response(W, p)
    for name in ["Z", "X", "theta", "beta", "X1", "Z1", "stable"]:
        assert getattr(hb, name).shape == (3, 4, 3)
    np.testing.assert_allclose(hb.Z_over_X0, hb.Z / 2.0)
    np.testing.assert_allclose(hb.X_over_X0, hb.X / 2.0)
    z = hb.Z.reshape(-1, 3)
    assert np.all(np.diff(z, axis=1)[np.isfinite(np.diff(z, axis=1))] > 0)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: hbm.response([1.0, -2.0], Params(3.0, 0.1, -0.1)), "Omega"),
        (lambda: hbm.response(0.0, Params(3.0, 0.1, -0.1)), "Omega"),
        (lambda: Params(3.0, 0.0, -0.1), "xi0"),
        (lambda: Params(3.0, 0.1, np.nan), "gamma"),
        (lambda: Params(3.0, 0.1, -0.1, X0=-1.0), "X0"),
        (lambda: hbm.backbone(-1.0, Params(3.0, 0.1, -0.1)), "Z"),
        (lambda: hbm.response_at(1.0, -1.0, Params(3.0, 0.1, -0.1)), "Z"),
        (lambda: hbm.frequency_coefficients(0.0, Params(3.0, 0.1, -0.1)), "Z"),
        (lambda: hbm.response(1.0, (3.0, 0.1, -0.1)), "p"),
        (lambda: hbm.amplitudes(1.0, None), "p"),
        (lambda: hbm.coefficients(1.0, "p"), "p"),
        (lambda: hbm.slope(1.0, 3.0), "p"),
        (lambda: hbm.backbone(1.0, {"N": 3.0}), "p"),
        (lambda: hbm.trace(Params(3.0, 0.1, -0.1), ds=0.0), "ds"),
        (lambda: hbm.trace(Params(3.0, 0.1, -0.1), Z_max=-1.0), "Z_max"),
        (lambda: hbm.trace(Params(3.0, 0.1, -0.1), max_points=1), "max_points"),
        (lambda: hbm.trace(Params(3.0, 0.1, -0.1), (1e-2, 1e-3)), "Omega_range"),
        (lambda: hbm.trace(Params(3.0, 0.1, -0.1), (0.0, 1.0)), "Omega_range"),
        (lambda: hbm.trace(Params(3.0, 0.1, -0.1), 10.0), "Omega_range"),
        (lambda: hbm.trace(Params(3.0, 0.1, -0.1), direction="high"), "direction"),
        (lambda: hbm.trace(None), "p"),
        (lambda: hbm.folds(Params(3.0, 0.1, -0.1), n=1), "n"),
        (lambda: hbm.folds(Params(3.0, 0.1, -0.1), n=40.5), "n"),
        (lambda: hbm.folds(Params(3.0, 0.1, -0.1), (5.0, 1.0)), "Omega_range"),
        (lambda: hbm.folds("p", (0.1, 1.0)), "p"),
    ],
)
def test_bad_input_raises_valueerror_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def _turns(W):
    """Indices where a traced polyline reverses in Omega (its folds)."""
    dW = np.diff(W)
    return np.nonzero(dW[:-1] * dW[1:] < 0)[0] + 1


def test_trace_down_starts_on_the_lowest_root_at_the_top_of_the_range_and_goes_down():
    lo, hi, ds = 0.2, 4.0, 5e-3
    # one connected curve in the range (Fig. 5a hardening): "down" is the "up" trace run backwards
    p = CASES[1]
    Wu, Zu = hbm.trace(p, (lo, hi), ds=ds, direction="up")
    Wd, Zd = hbm.trace(p, (lo, hi), ds=ds, direction="down")
    assert Wu[0] == lo and Zu[0] == hbm.amplitudes(lo, p)[0] and Wu[1] > lo
    assert Wd[0] == hi and Zd[0] == hbm.amplitudes(hi, p)[0] and Wd[1] < hi
    for W, Z in ((Wu, Zu), (Wd, Zd)):
        assert np.max(np.abs(hbm.residual(W, Z, p))) < 1e-10
    near = [np.min(np.hypot(Wu - w, (Zu - z) / p.X0)) for w, z in zip(Wd, Zd)]
    assert np.max(near) < ds
    np.testing.assert_allclose(np.sort(Wd[_turns(Wd)]), np.sort(Wu[_turns(Wu)]), rtol=1e-6)
    # lighter damping: the upper branch leaves the range at the top, so "up" follows it out and
    # never sees the fold; "down" follows the lower branch back to that fold and turns there
    q = Params(N=3.0, xi0=0.05, gamma=0.05, X0=1.0)
    Wf, _ = hbm.folds(q, (lo, hi))
    Wu, Zu = hbm.trace(q, (lo, hi), ds=ds, direction="up")
    Wd, Zd = hbm.trace(q, (lo, hi), ds=ds, direction="down")
    assert Wf.size == 1 and _turns(Wu).size == 0 and Wu[-1] >= hi
    assert Zu[-1] > 10 * Zd[0]
    assert _turns(Wd).size == 1
    np.testing.assert_allclose(Wd[_turns(Wd)], Wf, rtol=1e-5)


def test_trace_and_folds_defaults_are_their_documented_ranges():
    p = CASES[0]
    W, Z = hbm.trace(p)
    assert W[0] == 1e-2 and W[-1] >= 10.0 and np.all(W[:-1] <= 10.0)
    assert np.array_equal(W, hbm.trace(p, (1e-2, 10.0), direction="up")[0])
    np.testing.assert_array_equal(hbm.folds(p)[0], hbm.folds(p, (1e-2, 1e2), n=4000)[0])
    assert hbm.folds(p)[0].size == 2 and hbm.folds(p.replace(gamma=0.0))[0].size == 0



def test_response_curves_cover_the_range_in_one_polyline_or_two_where_a_branch_runs_off():
    lo, hi = 0.2, 4.0
    # softening Fig. 18(a): one polyline from lo through both folds to hi
    p = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
    (one,) = hbm.response_curves(p, (lo, hi))
    W = one.Omega
    assert W[0] == lo and W[-1] >= hi and _turns(W).size == 2
    assert np.max(np.abs(hbm.residual(W, one.Z, p))) < 1e-10
    # light hardening: the upper branch leaves the range, a second polyline comes down from hi
    q = Params(N=3.0, xi0=0.05, gamma=0.05, X0=1.0)
    up, down = hbm.response_curves(q, (lo, hi))
    assert up.Omega[0] == lo and down.Omega[0] == hi and _turns(down.Omega).size == 1
    for r in (up, down):
        assert np.max(np.abs(hbm.residual(r.Omega, r.Z, q))) < 1e-10
    with pytest.raises(ValueError, match="Omega_range"):
        hbm.response_curves(p, (4.0, 0.2))


# ---- issue 11 -------------------------------------------------------------------------------

def _exact_eq23(u, W, p):
    """Eq. 23 multiplied out, ``u S(u) - X0^2 W^4 (alpha^2 + W^2)``, in exact rational
    arithmetic on the double inputs (the reference the float roots are judged by)."""
    u, W = Fraction(u), Fraction(W)
    N, xi0, g, X0 = (Fraction(v) for v in (p.N, p.xi0, p.gamma, p.X0))
    g *= Fraction(3, 4)
    a2 = (N / (2 * xi0)) ** 2
    W2 = W * W
    e1 = 1 - W2 + g * u
    return u * (a2 * e1 * e1 + W2 * (e1 + N) ** 2) - X0 * X0 * W2 * W2 * (a2 + W2)


def test_near_coincident_far_roots_are_all_found_and_are_roots_of_eq23():
    """Issue 11 Lesser: at Omega = 760 this hardening case has a near-double pair of
    far roots (Z ~ 9.94e5 X0, 5e-8 apart relative) besides the physical one; the
    sign of 4p^3 + 27q^2 was rounding noise there and two roots were dropped.
    The count now comes from the critical points of the factored eq. 23.  Each
    reported Z^2 brackets a sign change of the exact eq. 23 within 1e-9 relative,
    the three brackets are disjoint, and numpy.roots agrees to 1e-6."""
    p = Params(1.3526, 2.3403, 7.8e-7, 0.0525)
    W = 760.0
    Z = hbm.amplitudes([W], p)[0]
    assert np.isfinite(Z).all()
    u = Z**2
    for k in range(3):
        lo, hi = u[k] * (1 - 1e-9), u[k] * (1 + 1e-9)
        assert _exact_eq23(lo, W, p) * _exact_eq23(hi, W, p) < 0, k
    assert np.all(u[1:] * (1 - 1e-9) > u[:-1] * (1 + 1e-9))
    ref = np.sort(np.roots(hbm.coefficients(W, p)).real)
    np.testing.assert_allclose(u, ref, rtol=1e-6)


@pytest.mark.parametrize("gamma", [1e-30, -4e-62, 1e-200, -5e-324])
def test_tiny_gamma_gives_the_linear_root(gamma):
    """|gamma| far below rounding: eq. 24 in Z^2 has a ~gamma^2 leading coefficient
    whose monic form overflows; the root must still be the linear one (eq. 23 with
    gamma = 0), with no other branch and no warning."""
    import warnings
    p = Params(3.0, 0.1, gamma, 1.0)
    W = np.geomspace(0.01, 1000.0, 301)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Z = hbm.amplitudes(W, p)
        Wf, _ = hbm.folds(p)
    np.testing.assert_allclose(Z[:, 0], np.abs(linear.relative_transmissibility(W, p)),
                               rtol=1e-12)
    assert np.isnan(Z[:, 1:]).all() and Wf.size == 0


@pytest.mark.parametrize("call, name", [
    (lambda: hbm.response(np.array([1 + 1j]), Params(3.0, 0.1, -0.1)), "Omega"),
    (lambda: hbm.response("1", Params(3.0, 0.1, -0.1)), "Omega"),
    (lambda: hbm.response([True, 2.0], Params(3.0, 0.1, -0.1)), "Omega"),
    (lambda: hbm.residual(1.0, 1 + 1j, Params(3.0, 0.1, -0.1)), "Z"),
    (lambda: hbm.response_at(1.0, np.array([1j]), Params(3.0, 0.1, -0.1)), "Z"),
    (lambda: hbm.cubic_roots(1.0, 2j, 0.0, 1.0), "b"),
    (lambda: hbm.folds(Params(3.0, 0.1, -0.1), n=10**12), "n"),
    (lambda: hbm.trace(Params(3.0, 0.1, -0.1), ("0.1", 1.0)), "Omega_range"),
])
def test_non_real_and_oversized_input_is_a_value_error_naming_it(call, name):
    """Issue 11 item 5: complex values were silently truncated (1+1j ran at 1)."""
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def test_discriminant_keeps_its_sign_where_the_printed_form_overflows():
    """Eq. 42 printed has terms ~Omega^20: at Omega = 1e17 they overflow.  The
    evaluation through the cubic in w equals the printed form where that is finite
    and gives a signed value there (+-inf once beyond the float range), not NaN."""
    p = Params(3.0, 0.1, -0.1, 1.0)
    W = np.geomspace(0.3, 3.0, 9)
    a, b, c, d = hbm.coefficients(W, p)
    printed = 18 * a * b * c * d - 4 * b**3 * d + b**2 * c**2 - 4 * a * c**3 - 27 * a**2 * d**2
    np.testing.assert_allclose(hbm.discriminant(W, p), printed, rtol=1e-10)
    with np.errstate(over="ignore", invalid="ignore"):
        a, b, c, d = hbm.coefficients([1e17], p)
        assert not np.isfinite(18 * a * b * c * d - 4 * b**3 * d + b**2 * c**2 - 4 * a * c**3
                        - 27 * a**2 * d**2)
    assert not np.isnan(hbm.discriminant([1e17], p)[0])   # +-inf: beyond the float range
