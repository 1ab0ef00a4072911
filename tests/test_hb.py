"""Multi-harmonic balance (zener.hb) against the closed form, the linear model and shooting."""
import warnings

import numpy as np
import pytest

import zener
from zener import hb, hbm, linear, periodic
from zener._solvers.binding import ffi, lib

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


@pytest.mark.parametrize("full_basis", [0, 1])
def test_analytic_jacobian_is_a_finite_difference_of_the_residual(full_basis):
    """In either basis (the constant's projection factor is half the harmonics')."""
    s = ffi.new("zener_hb_settings *")
    lib.zener_hb_settings_default(s)
    s.full_basis = full_basis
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
    np.testing.assert_allclose(np.abs(r.multipliers[:, 0]), np.abs(s.multipliers[:, 0]),
                               rtol=1e-5)


def _set_distance(a, b):
    """Per row, the largest distance of a multiplier of a from the nearest of b, relative
    to max(1, |mu|) (as sets: a complex pair's order is a convention)."""
    return np.array([max(np.min(np.abs(rb - m)) / max(1.0, abs(m)) for m in ra)
                     for ra, rb in zip(a, b)])


@pytest.mark.parametrize("X0", [1.0, 1.5])
@pytest.mark.parametrize("branch", ["lower", "middle", "upper"])
def test_balance_multipliers_are_shootings_on_fig18a_and_where_the_orbit_is_unstable(X0, branch):
    """At H = 15 the balanced orbit is within 1e-10 of the exact one, so its Floquet
    multipliers are the exact orbit's (shooting from its start): Fig. 18 (a), and X0 = 1.5,
    where the symmetric orbits are unstable (real multipliers up to 47, past the pitchforks
    where the half-period map's real eigenvalue reaches -1).  Worst seen: 1.3e-9 relative
    (X0 = 1.5 at 0.49, |mu| = 3.6); 1e-8 leaves room for either integration's error."""
    p = PAPER.replace(X0=X0)
    W = np.array([0.45, 0.49, 0.55, 0.63, 0.66, 0.7, 0.8, 0.9])
    r = hb.solve(W, p, H=15, branch=branch)
    assert np.count_nonzero(r.ok) >= 3
    s = periodic.solve(W[r.ok], p, y0=r.y0[r.ok])
    assert np.all(s.ok)
    assert np.all(_set_distance(r.multipliers[r.ok], s.multipliers) <= 1e-8)
    np.testing.assert_array_equal(r.stable[r.ok], s.stable)


#: Params(3, 0.02, -0.1): the jump-down fold near 0.2505, reached from the upper branch.
LOW_DAMPING = PAPER.replace(xi0=0.02)
NEAR_JUMP_DOWN = dict(Omega_range=(0.24, 0.3), Omega_start=0.3, branch="upper",
                      direction="down")


def test_a_balance_fold_whose_multiplier_misses_plus_one_by_1e_minus_6_is_not_converged():
    """At a fold of the exact orbit a multiplier is +1.  At xi0 = 0.02 the balance's
    jump-down fold is right to 1e-9 in Omega at H = 31 but its multiplier is 3e-5 to 1e-4
    from +1 (FOLD_MU_TOL = 1e-3 let it pass): the result says the balance is not converged
    there.  Fig. 18 (a) at H = 9 (4.9e-7 and 6e-11 from +1) is not flagged."""
    with pytest.warns(RuntimeWarning, match="not converged there at H = 31"):
        b = hb.continuation(LOW_DAMPING, H=31, **NEAR_JUMP_DOWN)
    f = b.folds
    assert len(f.Omega) == 1 and f.Omega[0] == pytest.approx(0.2504924, rel=1e-6)
    assert hb.BALANCE_FOLD_MU_TOL < f.mu_distance[0] < hb.FOLD_MU_TOL and f.suspect[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ok = hb.continuation(PAPER, (0.5, 1.0), H=9)
    assert len(ok.folds.Omega) == 2 and not np.any(ok.folds.suspect)
    assert np.all(ok.folds.mu_distance < hb.BALANCE_FOLD_MU_TOL)


def test_auto_raises_H_while_a_fold_is_not_converged_and_says_when_it_cannot():
    """H="auto" does not stop while a fold's multiplier is off +1 by more than 1e-6.  At
    xi0 = 0.02 no H up to 63 gets it there (the multiplier is +1 only within a sliver of
    the fold, the neighbouring orbits' are 1e4 and 1e-5, and the single-segment monodromy
    resolves it to 1e-5 only): it ends at H = 63, not converged, and says so."""
    with pytest.warns(RuntimeWarning) as caught:
        b = hb.continuation(LOW_DAMPING, H="auto", **NEAR_JUMP_DOWN)
    said = " ".join(str(w.message) for w in caught)
    assert "stopped at H = 63" in said and "not converged there at H = 63" in said
    auto = b.settings["auto"]
    assert not auto["converged"] and auto["H_tried"][-1] == 63 == b.settings["H"]
    assert b.folds.suspect.tolist() == [True]
    assert b.folds.Omega[0] == pytest.approx(0.2504924, rel=1e-6)


def hill_multipliers(r, p, K=16):
    """Floquet multipliers of harmonic-balance orbits by Hill's method, independent of
    the C core: the eigenvalues lambda of the Hill matrix of the variational equations
    w''' = j0 w + j1 w' - alpha w'' over the period P of A(tau) (T/2 in the odd basis)
    on the harmonics of Omega up to K, the three physical ones chosen by the
    eigenvector's weight centred on harmonic 0, one per family lambda + i m 2 pi / P,
    and the choice checked: their sum is -alpha (trace A, Liouville)."""
    out = np.empty((len(r.Omega), 3), complex)
    full = r.settings["full_basis"]
    g = p.gamma * p.X0 ** 2
    for i, (W, v) in enumerate(zip(r.Omega, r.coefficients)):
        T = 2 * np.pi / W
        P = T if full else T / 2
        w = 2 * np.pi / P
        c = np.zeros(r.settings["H"] + 1)
        sn = np.zeros_like(c)
        if full:
            c[0], v = v[0], v[1:]
        k = np.arange(1, r.settings["H"] + 1, 1 if full else 2)
        c[k], sn[k] = v[0::2], v[1::2]
        M = 512
        kk = np.arange(len(c))[:, None]
        theta = W * P * np.arange(M) / M
        z = c @ np.cos(kk * theta) + sn @ np.sin(kk * theta)
        dz = W * ((kk[:, 0] * sn) @ np.cos(kk * theta) - (kk[:, 0] * c) @ np.sin(kk * theta))
        j0 = -p.alpha * (1 + 3 * g * z * z) - 6 * g * z * dz
        j1 = -(p.N + 1 + 3 * g * z * z)
        F0, F1 = np.fft.fft(j0) / M, np.fft.fft(j1) / M
        m = np.arange(-K, K + 1) if full else np.arange(-(K // 2), K // 2 + 1)
        n = len(m)
        hill = np.zeros((3 * n, 3 * n), complex)
        for a, ma in enumerate(m):
            hill[3 * a, 3 * a + 1] = hill[3 * a + 1, 3 * a + 2] = 1
            hill[3 * a + 2, 3 * a + 2] = -p.alpha
            hill[3 * a:3 * a + 3, 3 * a:3 * a + 3] -= 1j * ma * w * np.eye(3)
            for b, mb in enumerate(m):
                hill[3 * a + 2, 3 * b] += F0[(ma - mb) % M]
                hill[3 * a + 2, 3 * b + 1] += F1[(ma - mb) % M]
        lam, V = np.linalg.eig(hill)
        weight = (np.abs(V) ** 2).reshape(n, 3, -1).sum(axis=1)
        centre = (m[:, None] * weight).sum(axis=0) / weight.sum(axis=0)
        chosen = []  # by centre, one per family (a pair at Im = +-w/2 is one family)
        for j in np.argsort(np.abs(centre)):
            d = lam[j] - np.array(chosen)
            if not np.any((np.abs(d.real) < 1e-6 * p.alpha) &
                          (np.abs((d.imag + w / 2) % w - w / 2) < 1e-6 * w)):
                chosen.append(lam[j])
            if len(chosen) == 3:
                break
        chosen = np.array(chosen)
        assert abs(chosen.sum().real + p.alpha) < 1e-8 * p.alpha
        out[i] = np.exp(chosen * T)
    return out


@pytest.mark.parametrize("p, W, branch, full_basis", [
    (PAPER, JUMP_REGION, "lower", False), (PAPER, JUMP_REGION, "middle", False),
    (PAPER, JUMP_REGION, "upper", False), (PAPER, [0.15, 1.0, 2.0, 20.0], "lower", False),
    (PAPER.replace(xi0=1.0), [0.3, 0.66, 2.0], "lower", False),
    (PAPER, [0.66, 2.0], "upper", True)])
def test_multipliers_agree_with_hills_method(p, W, branch, full_basis):
    """The C core integrates the variational equations along the series (over T/2 in
    the odd basis); Hill's method takes the eigenvalues of their Fourier (Hill) matrix."""
    r = hb.solve(W, p, H=H_EXACT, branch=branch, full_basis=full_basis)
    assert np.all(r.ok)
    hill = hill_multipliers(r, p)
    for mu_c, mu_h in zip(r.multipliers, hill):
        for mu in mu_c:
            assert np.min(np.abs(mu_h - mu)) <= 1e-8 * max(1.0, abs(mu))


def test_located_folds_have_a_multiplier_at_one():
    """At the balance's own fold its Jacobian is singular: a multiplier of the
    linearisation along the series is +1, up to the truncation (H = 9: 5e-7)."""
    b = hb.continuation(PAPER, (0.5, 1.0), H=H_EXACT)
    assert np.all(b.folds.located)
    np.testing.assert_allclose(b.folds.mu, 1.0, atol=1e-6)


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


def test_auto_raises_H_until_the_orbit_stops_changing():
    r = hb.solve(JUMP_REGION, PAPER, H="auto", branch="upper")
    auto = r.settings["auto"]
    assert auto["converged"] and auto["estimate"] <= hb.AUTO_TOL
    assert auto["H_tried"] == [h for h in hb.H_AUTO if h <= r.settings["H"]]
    assert r.branch == "upper" and r.coefficients.shape == (3, r.settings["H"] + 1)
    s = periodic.solve(JUMP_REGION, PAPER, y0=r.y0)
    np.testing.assert_allclose(r.X, s.X, rtol=1e-7)
    # a looser tolerance stops at a lower H, whose estimate is above the tighter one
    loose = hb.solve(JUMP_REGION, PAPER, H="auto", branch="upper", auto_tol=1e-4)
    assert loose.settings["H"] < r.settings["H"]
    assert hb.AUTO_TOL < loose.settings["auto"]["estimate"] <= 1e-4


def test_auto_continuation_and_its_coefficients():
    b = hb.continuation(PAPER, (0.5, 1.0), H="auto")
    s = periodic.continuation(PAPER, (0.5, 1.0))
    assert b.settings["auto"]["converged"]
    np.testing.assert_allclose(b.folds.Omega, s.folds.Omega, rtol=1e-7)
    # each point's coefficients are its balanced orbit: Newton stops at once
    r = hb.solve(b.Omega[::25], PAPER, H=b.settings["H"], guess=b.coefficients[::25])
    assert np.all(r.iterations == 1)
    np.testing.assert_allclose(r.X, b.X[::25], rtol=1e-12)


def test_auto_warns_when_it_runs_out_of_harmonics():
    """One Newton iteration converges nowhere past H = 1 (whose start is its root): the
    caller is told, and as each H starts from the last one's solutions, none left at
    H = 3 means none at any higher H: it stops there."""
    with pytest.warns(RuntimeWarning, match="auto.*no point solved"):
        r = hb.solve(0.66, PAPER, H="auto", max_iter=1)
    auto = r.settings["auto"]
    assert not auto["converged"] and auto["estimate"] == np.inf
    assert auto["H_tried"] == [1, 3] and r.settings["H"] == 3
    assert list(r.status) == ["not_converged"]


@pytest.mark.parametrize("kwargs, name", [
    (dict(H="auto", guess=np.zeros(10)), "guess"), (dict(H="auto", samples=100), "samples"),
    (dict(H="auto", auto_tol=-1.0), "auto_tol"), (dict(H="auto", auto_tol=1e-13), "auto_tol"),
    (dict(H="many"), "H")])
def test_auto_arguments_are_checked(kwargs, name):
    with pytest.raises(ValueError, match=name):
        hb.solve(1.0, PAPER, **kwargs)


# ---- hardening: bounded work, honest statuses ---------------------------------------------

STIFF = zener.Params(5600, 0.036, -0.02, 0.008)  # H = 63: the residual's floor is 1.4e-14


@pytest.mark.parametrize("kwargs, name", [
    (dict(tol=1e-300), "tol"),
    (dict(tol=hb.TOL_MIN / 2), "tol"),
    (dict(max_iter=2**31 - 1), "max_iter"),
    (dict(max_iter=hb.MAX_ITER_MAX + 1), "max_iter"),
])
@pytest.mark.parametrize("call", [
    lambda kw: hb.solve(0.5, PAPER, **kw),
    lambda kw: hb.continuation(PAPER, (0.5, 2.0), **kw),
])
def test_hb_newton_budgets_beyond_their_bounds_are_a_value_error(call, kwargs, name):
    """A tol below double precision with an unbounded max_iter ran for an hour."""
    with pytest.raises(ValueError, match=name):
        call(kwargs)


def test_a_balance_newton_stuck_at_rounding_stops_early_not_converged():
    """tol = 1e-15 is below what H = 63 reaches here (1.4e-14): the residual stops
    decreasing and Newton stops within a few iterations of that, not after max_iter."""
    r = hb.solve(1.0, STIFF, H=63, tol=hb.TOL_MIN, max_iter=hb.MAX_ITER_MAX)
    assert r.status[0] == "not_converged"
    assert r.iterations[0] < 100 and r.residual[0] > hb.TOL_MIN  # all 1000 before
    assert np.isfinite(r.X[0])  # the last iterate's orbit, as for max_iter


def test_an_orbit_whose_multiplier_overflows_is_failed_never_ok():
    """Upper branch beyond the barrier of a very soft spring: the half-period multiplier
    exceeds 1e154 at Omega = 0.005, and its square (the multiplier) overflows."""
    r = hb.solve([0.005, 0.01], zener.Params(0.04, 0.3, -1e6), H=1, branch="upper")
    assert r.status[0] == "failed" and np.isnan(r.X[0]) and np.isnan(r.multipliers[0]).all()
    assert np.all(np.isfinite(r.multipliers[r.ok])) and np.all(np.isfinite(r.X[r.ok]))


@pytest.mark.parametrize("progress", ["no", 1, None, lambda done, total: None])
@pytest.mark.parametrize("call", [
    lambda pr: hb.solve(0.5, PAPER, progress=pr),
    lambda pr: hb.continuation(PAPER, (0.5, 2.0), progress=pr),
    lambda pr: periodic.solve(0.5, PAPER, progress=pr),
    lambda pr: periodic.continuation(PAPER, (0.5, 2.0), progress=pr),
])
def test_progress_must_be_a_bool_at_every_solver(call, progress):
    """"no" showed a bar and a callable was never called."""
    with pytest.raises(ValueError, match="progress must be True or False"):
        call(progress)


@pytest.mark.parametrize("progress", ["no", 1, None])
def test_a_sweeps_progress_is_a_bool_or_a_callable(progress):
    """zener.sweep also takes a callable(done, total) (the explorer's progress bar)."""
    with pytest.raises(ValueError, match=r"progress must be True, False or a callable"):
        zener.sweep([0.5], PAPER, t_end=10.0, progress=progress)
    calls = []
    zener.sweep([0.5, 0.6], PAPER, t_end=10.0, progress=lambda d, t: calls.append((d, t)))
    assert calls[-1] == (2, 2)
