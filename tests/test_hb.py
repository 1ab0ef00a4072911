"""Multi-harmonic balance (zener.hb) against the closed form, the linear model and shooting."""
import numpy as np
import pytest

import zener
from zener import hb, hbm, linear, periodic
from zener._binding import ffi, lib

PAPER = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)   # Fig. 18 (a)
#: Points of Fig. 18 (a), three in the multi-valued region.
JUMP_REGION = np.array([0.63, 0.66, 0.7])
H_EXACT = 9


@pytest.mark.parametrize("branch", ["lower", "middle", "upper"])
def test_one_harmonic_reproduces_the_closed_form_hbm_eqs_19_29(branch):
    W = np.array([0.3, 0.62, 0.65, 0.68, 0.72, 3.0])
    r = hb.solve(W, PAPER, H=1, branch=branch)
    ref = hbm.response(W, PAPER)
    col = {"lower": 0, "middle": 1, "upper": np.maximum(ref.n_roots - 1, 0)}[branch]
    rows = np.arange(len(W))
    Z, X = ref.Z[rows, col], ref.X_over_X0[rows, col]
    exists = np.isfinite(Z) & ((ref.n_roots == 3) | (branch != "middle"))
    assert np.all(r.ok == exists) and exists.sum() >= 3
    # hbm's X is |Z e^{j(theta+phi)} + X0|: for one harmonic the peak of |x| as well
    np.testing.assert_allclose(r.Z[exists], Z[exists] / PAPER.X0, rtol=1e-12)
    np.testing.assert_allclose(r.X[exists], X[exists], rtol=1e-12)
    np.testing.assert_allclose(r.Z_h[exists, 0], r.Z[exists], rtol=1e-12)


@pytest.mark.parametrize("full_basis", [False, True])
def test_linear_case_matches_eq5_exactly(full_basis):
    p = PAPER.replace(gamma=0.0)
    W = np.array([0.1, 0.5, 1.0, 2.0, 10.0, 100.0])
    r = hb.solve(W, p, H=5, full_basis=full_basis)
    assert np.all(r.ok)
    T = np.abs(linear.transmissibility(W, p))
    np.testing.assert_allclose(r.X_h[:, 0], T, rtol=1e-12)
    np.testing.assert_allclose(r.X, T, rtol=1e-10)
    np.testing.assert_array_equal(r.X_h[:, 1:], 0.0)   # every other harmonic vanishes
    assert np.max(np.abs(r.coefficients[:, 2 + int(full_basis):])) == 0.0


def test_even_coefficients_vanish_in_the_full_basis():
    r = hb.solve(JUMP_REGION, PAPER, H=6, full_basis=True, branch="upper")
    odd = hb.solve(JUMP_REGION, PAPER, H=5, branch="upper")
    assert np.all(r.ok) and np.all(odd.ok)
    c = r.coefficients   # c_0, (a_1, b_1), (a_2, b_2), ...
    even = np.concatenate([c[:, :1], c[:, 3:5], c[:, 7:9], c[:, 11:13]], axis=1)
    assert np.max(np.abs(even)) < 1e-13
    np.testing.assert_allclose(r.Z, odd.Z, rtol=1e-12)


def test_analytic_jacobian_is_a_finite_difference_of_the_residual():
    s = ffi.new("zener_hb_settings *")
    lib.zener_hb_settings_default(s)
    dim = lib.zener_hb_dim(s)
    c_p = ffi.new("zener_params *", {"N": 3.0, "xi0": 0.1, "gamma": -0.1, "X0": 1.0})
    v = 0.6 * np.cos(np.arange(dim) + 0.3) / (1.0 + np.arange(dim))
    W = 0.68

    def F(v, W, J=None):
        out = np.empty(dim)
        assert lib.zener_hb_residual(c_p, s, W, ffi.from_buffer("double[]", v),
                                     ffi.from_buffer("double[]", out),
                                     ffi.NULL if J is None else ffi.from_buffer("double[]", J)) == 0
        return out

    J = np.empty(dim * (dim + 1))
    F(v, W, J)
    J = J.reshape(dim, dim + 1)
    h = 1e-6
    Jd = np.empty_like(J)
    for l in range(dim):
        e = np.zeros(dim)
        e[l] = h
        Jd[:, l] = (F(v + e, W) - F(v - e, W)) / (2 * h)
    Jd[:, dim] = (F(v, W * np.exp(h)) - F(v, W * np.exp(-h))) / (2 * h)
    assert np.max(np.abs(J - Jd)) <= 1e-7 * np.max(np.abs(J))


def test_fewer_than_4H_plus_1_samples_are_refused_and_more_change_nothing():
    H = 7
    with pytest.raises(ValueError, match="samples"):
        hb.solve(0.66, PAPER, H=H, samples=4 * H)
    base = hb.solve(JUMP_REGION, PAPER, H=H, branch="upper")
    more = hb.solve(JUMP_REGION, PAPER, H=H, branch="upper", samples=8 * H + 3)
    np.testing.assert_allclose(more.coefficients, base.coefficients, rtol=0, atol=1e-13)
    assert base.settings["samples"] == 4 * H + 1


@pytest.mark.parametrize("branch", ["lower", "middle", "upper"])
def test_nine_harmonics_match_shooting_in_the_jump_region(branch):
    """Shooting is refined from the balanced orbit's start (from the one-harmonic root
    it misses the upper branch at 0.63 and 0.66, see zener.periodic.solve)."""
    r = hb.solve(JUMP_REGION, PAPER, H=H_EXACT, branch=branch)
    s = periodic.solve(JUMP_REGION, PAPER, y0=r.y0)
    assert np.all(r.ok) and np.all(s.ok)
    np.testing.assert_allclose(r.X, s.X, rtol=1e-6)
    np.testing.assert_allclose(r.Z, s.Z, rtol=1e-6)
    np.testing.assert_allclose(r.X_h, s.X_h, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(r.stable, branch != "middle")
    np.testing.assert_array_equal(s.stable, branch != "middle")
    # near the lower fold the unstable multiplier is sensitive to the truncation:
    # 2e-4 off at H = 9 (Omega = 0.63, middle), 6e-8 at H = 15
    r15 = hb.solve(JUMP_REGION, PAPER, H=15, branch=branch)
    np.testing.assert_allclose(np.abs(r15.multipliers[:, 0]), np.abs(s.multipliers[:, 0]),
                               rtol=1e-5)
    if branch != "middle":
        np.testing.assert_allclose(np.abs(r.multipliers[:, 0]), np.abs(s.multipliers[:, 0]),
                                   rtol=1e-5)


def test_continued_curve_has_the_folds_of_shooting():
    b = hb.continuation(PAPER, (0.5, 1.0), H=H_EXACT)
    s = periodic.continuation(PAPER, (0.5, 1.0))
    assert b.status == "ok" and s.status == "ok"
    assert len(b.folds.Omega) == len(s.folds.Omega) == 2
    np.testing.assert_allclose(b.folds.Omega, s.folds.Omega, rtol=1e-6)
    np.testing.assert_allclose(b.folds.X, s.folds.X, rtol=1e-6)
    # the middle branch, between the folds, is the unstable one
    between = (b.s > b.special.s[0]) & (b.s < b.special.s[1])
    assert between.any() and not b.stable[between].any() and b.stable[~between].any()


@pytest.mark.parametrize("p, W", [(PAPER, [5.0, 10.0, 50.0]),
                                  (PAPER.replace(xi0=1.0), [0.3, 0.66, 2.0])])
def test_multipliers_obey_liouville(p, W):
    """prod mu = det(monodromy) = exp(trace A T) = exp(-alpha T) (where exp(-alpha T) is
    not below the rounding of the largest multiplier)."""
    r = hb.solve(W, p, branch="upper")
    assert np.all(r.ok)
    T = 2 * np.pi / r.Omega
    np.testing.assert_allclose(np.prod(r.multipliers, axis=1).real, np.exp(-p.alpha * T),
                               rtol=1e-7)


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="H"):
        hb.solve(1.0, PAPER, H=0)
    with pytest.raises(ValueError, match="guess"):
        hb.solve(1.0, PAPER, guess=[1.0, 2.0])
    with pytest.raises(ValueError, match="full_basis"):
        hb.solve(1.0, PAPER, full_basis=2)
    r = hb.solve([0.3, 0.66], PAPER, branch="middle")
    assert list(r.status) == ["no_branch", "ok"]
