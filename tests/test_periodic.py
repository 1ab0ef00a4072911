"""Periodic orbits by shooting and continuation (zener.periodic, csrc/shoot.c)."""
import numpy as np
import pytest

import zener
from zener import linear, periodic

PAPER = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)   # Fig. 18(a)
LINEAR = zener.Params(N=3.0, xi0=0.1, gamma=0.0, X0=1.0)


@pytest.fixture(scope="module")
def paper_branch():
    return periodic.continuation(PAPER, (0.3, 3.0))


def test_linear_orbit_matches_eq6():
    W = np.geomspace(0.1, 100.0, 9)
    r = periodic.solve(W, LINEAR)
    assert np.all(r.status == "ok")
    T = np.abs(linear.transmissibility(W, LINEAR))
    np.testing.assert_allclose(r.X, T, rtol=1e-9, atol=0)
    np.testing.assert_allclose(r.X_h[:, 0], T, rtol=1e-9, atol=0)
    assert np.all(r.X_h[:, 1:] < 1e-9 * T[:, None])  # a linear orbit has no higher harmonics
    Zr = np.abs(linear.relative_transmissibility(W, LINEAR))
    np.testing.assert_allclose(r.Z, Zr, rtol=1e-9, atol=0)


@pytest.mark.parametrize("xi0", [0.1, 1.0])
def test_linear_multipliers_are_exp_lambda_T(xi0):
    p = LINEAR.replace(xi0=xi0)
    W = np.array([0.5, 1.7, 4.0])
    r = periodic.solve(W, p)
    # eigenvalues of x''' + alpha x'' + (N + 1) x' + alpha x = 0
    lam = np.roots([1.0, p.alpha, p.N + 1.0, p.alpha])
    for k, w in enumerate(W):
        got = r.multipliers[k]
        # each exp(lambda T) among the three (conjugates in either order)
        for mu in np.exp(lam * 2 * np.pi / w):
            assert np.min(np.abs(got - mu)) < 1e-8 * max(1.0, abs(mu))
        assert r.stable[k]


def test_multiplier_product_is_exp_minus_alpha_T():
    # Liouville: the trace of the Jacobian of eq. 18 is -alpha, on any orbit
    # (alpha = 1.5 keeps exp(-alpha T) well above rounding)
    p = PAPER.replace(xi0=1.0)
    W = np.array([1.0, 2.0, 4.0])
    r = periodic.solve(W, p, branch="upper")
    assert np.all(r.ok) and np.all(r.X_h[:, 2] > 1e-4)  # nonlinear: a third harmonic
    prod = np.prod(r.multipliers, axis=1)
    np.testing.assert_allclose(prod.real, np.exp(-p.alpha * 2 * np.pi / W), rtol=1e-6)


def test_matches_time_engine_where_settled():
    W = np.array([0.3, 0.5, 1.0, 1.5, 2.5, 5.0])
    sw = zener.sweep(W, PAPER)
    settled = sw.ok & (sw.settling < 1e-8) & (sw.periods >= 2)
    assert settled.sum() >= 4
    orbits = [periodic.solve(W, PAPER, branch=b) for b in ("lower", "upper")]
    for k in np.flatnonzero(settled):
        X = [o.X[k] for o in orbits if o.ok[k] and o.stable[k]]
        assert min(abs(x - sw.X[k]) / sw.X[k] for x in X) < 1e-6


def test_middle_branch_is_unstable():
    r = {b: periodic.solve([0.65], PAPER, branch=b) for b in periodic.BRANCHES}
    assert all(r[b].ok[0] for b in r)
    assert np.abs(r["middle"].multipliers[0, 0]) > 1.0 and not r["middle"].stable[0]
    assert r["lower"].stable[0] and r["upper"].stable[0]
    # three distinct orbits at one frequency: the jump region
    X = sorted(r[b].X[0] for b in r)
    assert np.min(np.diff(X)) > 1e-2


def test_middle_branch_absent_outside_fold_region():
    r = periodic.solve([0.2, 3.0], PAPER, branch="middle")
    assert list(r.status) == ["no_branch", "no_branch"]
    assert np.all(np.isnan(r.X))


def test_continuation_folds_at_tangent_sign_change(paper_branch):
    b = paper_branch
    assert b.status == "ok"
    assert b.Omega[0] == pytest.approx(0.3) and b.Omega[-1] == pytest.approx(3.0)
    folds = b.folds
    assert len(folds.Omega) == 2 and np.all(folds.located)
    turns = np.flatnonzero(np.sign(b.dOmega_ds[:-1]) != np.sign(b.dOmega_ds[1:]))
    assert len(turns) == 2
    for k, Wf in zip(turns, folds.Omega):
        # cubic Hermite of Omega(s) on [s_k, s_k+1], at the zero of the linearly
        # interpolated slope
        s0, s1 = b.s[k], b.s[k + 1]
        d0, d1 = b.dOmega_ds[k], b.dOmega_ds[k + 1]
        h = s1 - s0
        u = d0 / (d0 - d1)
        h00, h10, h01, h11 = (2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u,
                              -2 * u**3 + 3 * u**2, u**3 - u**2)
        W_turn = h00 * b.Omega[k] + h10 * h * d0 + h01 * b.Omega[k + 1] + h11 * h * d1
        assert abs(W_turn - Wf) < 1e-4
    np.testing.assert_allclose(folds.mu, 1.0, atol=1e-6)   # a multiplier at +1
    # stability changes at each fold: the part between them is the unstable middle branch
    lo, hi = turns
    assert not np.any(b.stable[lo + 2:hi])
    assert np.all(b.stable[:lo]) and np.all(b.stable[hi + 2:])


def test_continuation_down_finds_the_same_folds(paper_branch):
    down = periodic.continuation(PAPER, (0.3, 3.0), direction="down")
    assert down.status == "ok" and down.Omega[-1] == pytest.approx(0.3)
    np.testing.assert_allclose(np.sort(down.folds.Omega), np.sort(paper_branch.folds.Omega),
                               rtol=1e-8)


def test_continuation_follows_a_growing_hardening_branch():
    # amplitude and x'' grow along the branch; the arclength must still advance in Omega
    b = periodic.continuation(PAPER.replace(gamma=0.5), (0.1, 20.0), max_points=5000)
    assert b.status == "ok" and b.Omega[-1] == pytest.approx(20.0)
    assert np.all(np.diff(b.Omega) > 0) and len(b.folds.Omega) == 0


def test_period_doubling_flagged_where_a_multiplier_crosses_minus_one():
    # strong softening: the branch snakes towards the barrier and orbits lose
    # stability through mu = -1 as well as through folds
    # (single shooting: it walks onto the asymmetric pair at the pitchfork, where they are)
    b = periodic.continuation(zener.Params(N=1.0, xi0=0.1, gamma=-0.3), (0.3, 1.5),
                              max_points=5000, segments=1)
    assert b.status == "ok"
    pd = b.special.select("period_doubling")
    assert len(pd.Omega) >= 2

    def beyond_minus_one(mu):
        return np.any((np.abs(mu.imag) == 0) & (mu.real < -1.0))

    for i, mu, W in zip(pd.index, pd.mu, pd.Omega):
        assert beyond_minus_one(b.multipliers[i]) != beyond_minus_one(b.multipliers[i + 1])
        assert mu.imag == 0 and abs(mu.real + 1.0) < 0.3
        assert min(b.Omega[i], b.Omega[i + 1]) <= W <= max(b.Omega[i], b.Omega[i + 1])
    # and nowhere else
    crossings = [k for k in range(len(b.Omega) - 1)
                 if beyond_minus_one(b.multipliers[k]) != beyond_minus_one(b.multipliers[k + 1])]
    assert sorted(crossings) == sorted(pd.index.tolist())


def test_continuation_agrees_with_shooting(paper_branch):
    b = paper_branch
    k = np.argsort(np.abs(b.Omega - 2.0))[0]
    r = periodic.solve([b.Omega[k]], PAPER)
    assert r.X[0] == pytest.approx(b.X[k], rel=1e-8)


def test_returned_state_is_periodic_for_the_time_engine():
    r = periodic.solve([1.0], PAPER)
    T = 2 * np.pi
    ts = zener.simulate(1.0, PAPER, t_end=T, t=[0.0, T], y0=r.y0[0], rtol=1e-11, atol=1e-13)
    assert abs(ts.x[1] - ts.x[0]) < 1e-7


@pytest.mark.parametrize("kwargs, name", [
    (dict(Omega=-1.0), "Omega"),
    (dict(Omega=[1.0, np.nan]), "Omega"),
    (dict(branch="top"), "branch"),
    (dict(y0=[1.0, 2.0]), "y0"),
    (dict(tol=0.0), "tol"),
    (dict(rtol=-1e-9), "rtol"),
    (dict(method="euler"), "method"),
    (dict(max_iter=0), "max_iter"),
    (dict(steps_per_period=4), "steps_per_period"),
    (dict(escape_factor=1.0), "escape_factor"),
    (dict(coordinates="polar"), "coordinates"),
])
def test_solve_bad_input_raises(kwargs, name):
    args = dict(Omega=1.0, p=PAPER)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        periodic.solve(**args)


@pytest.mark.parametrize("kwargs, name", [
    (dict(Omega_range=(2.0, 1.0)), "Omega_range"),
    (dict(Omega_range=(0.0, 1.0)), "Omega_range"),
    (dict(Omega_start=5.0), "Omega_start"),
    (dict(direction="sideways"), "direction"),
    (dict(ds=1.0, ds_max=0.1), "ds"),
    (dict(max_points=1), "max_points"),
    (dict(branch="middle"), "branch"),
    (dict(segments=0), "segments"),
    (dict(segments=22), "segments"),
    (dict(segments="many"), "segments"),
    (dict(segments=2.0), "segments"),
    (dict(segments=True), "segments"),
])
def test_continuation_bad_input_raises(kwargs, name):
    args = dict(p=PAPER, Omega_range=(0.5, 2.0))
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        periodic.continuation(**args)


def test_params_must_be_params():
    with pytest.raises(ValueError, match="p must be"):
        periodic.solve(1.0, {"N": 3})


# Fig. 18(a) grid: shooting's peaks and folds recorded (as float.hex) with the code before the
# consolidation of issue 10, on one machine. Another CPU's libm takes other code paths (1.7e-14
# relative seen on an AMD EPYC at index 90), so they are held to 1e-12: "nothing changed", far
# below the Newton tolerance (1e-10) and far above rounding.
RECORDED_RTOL = 1e-12
FIG18_GRID = np.geomspace(0.1, 100.0, 200)
SHOOT_LOWER_X = {0: "0x1.0295a107845a8p+0", 60: "0x1.07712d5bec809p+1",
                 75: "0x1.96d63bbd2e063p-1", 90: "0x1.fcd39a19d2ff1p-3",
                 120: "0x1.68113c5dcba74p-5"}
FOLD_OMEGA = ("0x1.72a82d41b27b6p-1", "0x1.3911907a887e7p-1")
FOLD_LAST_INDEX = 160   # the second fold lies between branch points 160 and 161


def test_shooting_and_folds_are_those_of_before_the_consolidation():
    idx = list(SHOOT_LOWER_X)
    r = periodic.solve(FIG18_GRID[idx], PAPER)
    recorded = [float.fromhex(x) for x in SHOOT_LOWER_X.values()]
    np.testing.assert_allclose(r.X, recorded, rtol=RECORDED_RTOL, atol=0)
    # the branch up to just past its second fold is the start of the whole Fig. 18 trace
    b = periodic.continuation(PAPER, (0.1, 100.0), max_points=FOLD_LAST_INDEX + 2)
    assert b.status == "full"
    np.testing.assert_allclose(b.folds.Omega, [float.fromhex(x) for x in FOLD_OMEGA],
                               rtol=RECORDED_RTOL, atol=0)


# ---- issue 11 -------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, name", [
    (dict(max_iter=2**31), "max_iter"),
    (dict(steps_per_period=2**31), "steps_per_period"),
    (dict(max_iter=np.int64(2**40)), "max_iter"),
    (dict(steps_per_period=True), "steps_per_period"),
])
def test_shooting_integers_beyond_c_int_are_a_value_error_naming_them(kwargs, name):
    """Issue 11 item 4: max_iter and steps_per_period are C ints; 2**31 was an
    OverflowError from cffi, now a ValueError with the range."""
    with pytest.raises(ValueError, match=rf"{name} must be an integer.*2147483647|{name}"):
        periodic.solve([1.0], PAPER, **kwargs)


@pytest.mark.parametrize("Omega", [np.array([1 + 2j]), "1.0", [True], np.array([1.0, 2.0], dtype=object) + 1j])
def test_shooting_rejects_non_real_frequencies(Omega):
    """Issue 11 item 5: complex frequencies were shot at their real part."""
    with pytest.raises(ValueError, match="Omega"):
        periodic.solve(Omega, PAPER)


@pytest.mark.parametrize("kwargs, name", [
    (dict(Omega_range=(0.5, 2e8)), "Omega_range"),
    (dict(Omega_range=(0.5, 2e8), Omega_start=1e9), "Omega"),
    (dict(Omega_range=(0.5, "2")), "Omega_range"),
    (dict(Omega_range=(0.5, 2 + 0j)), "Omega_range"),
    (dict(max_points=10**12), "max_points"),
    (dict(max_special=2**64), "max_special"),
    (dict(y0=[0.0, 1j, 0.0]), "y0"),
])
def test_continuation_bounds_are_checked_at_the_boundary(kwargs, name):
    """Omega above the C core's zener_omega_max() is refused before any work (it came
    back "bad_input" from C); the branch buffers' capacity is bounded (10**12 points
    would be allocated and zeroed up front)."""
    args = dict(p=PAPER, Omega_range=(0.5, 2.0))
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        periodic.continuation(**args)


def test_shooting_above_the_c_frequency_bound_names_omega():
    with pytest.raises(ValueError, match=r"Omega\[0\] = 200000000\.0.*|Omega.*1e\+08"):
        periodic.solve([2e8], PAPER)


def test_tiny_softening_shoots_the_linear_orbit_without_warnings():
    """Issue 11 Lesser: at gamma = -4e-62 the HBM guess overflowed 4p^3 of the cubic in
    Z^2 (leading coefficient ~gamma^2) and leaked RuntimeWarnings; the cubic is now
    solved in w = 3/4 gamma Z^2, whose coefficients do not carry gamma.  The orbit is
    the linear one (eq. 6)."""
    import warnings
    p = PAPER.replace(gamma=-4e-62)
    W = np.array([0.5, 1.0, 3.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = periodic.solve(W, p)
    assert r.ok.all()
    np.testing.assert_allclose(r.X, np.abs(linear.transmissibility(W, p)), rtol=1e-9)


# ---- hardening: bounded work --------------------------------------------------------------

@pytest.mark.parametrize("kwargs, name", [
    (dict(tol=1e-300), "tol"),
    (dict(tol=periodic.TOL_MIN / 2), "tol"),
    (dict(max_iter=periodic.MAX_ITER_MAX + 1), "max_iter"),
    (dict(steps_per_period=periodic.STEPS_PER_PERIOD_MAX + 1), "steps_per_period"),
])
@pytest.mark.parametrize("call", [
    lambda kw: periodic.solve(0.5, PAPER, **kw),
    lambda kw: periodic.continuation(PAPER, (0.5, 2.0), **kw),
])
def test_shooting_budgets_beyond_their_bounds_are_a_value_error(call, kwargs, name):
    with pytest.raises(ValueError, match=name):
        call(kwargs)


def test_a_wandering_shooting_newton_stops_once_its_residual_stops_decreasing():
    """From a start far from any orbit the residual stalls near 0.4 (it ran all 1000
    iterations): Newton gives up after 16 accepted steps without a new lowest residual."""
    y0 = [-0.04828722601986447, 1.3367620465346877, -0.6797391034262988]
    r = periodic.solve(0.72, PAPER, y0=y0, max_iter=periodic.MAX_ITER_MAX)
    assert r.status[0] == "not_converged" and r.residual[0] > 0.1
    assert r.iterations[0] < 500  # 16 stalled steps, each with at most 10 halvings


@pytest.fixture(scope="module")
def symmetry_breaking_branch():
    # X0 = 1.5: the symmetric branch loses its symmetry in two pitchforks, which the trace
    # passes (multiple shooting, |mu| > 30 there) or where it walks onto the asymmetric
    # branch, the tangent turning as at a fold (single shooting): pitchforks either way
    return periodic.continuation(zener.Params(N=3, xi0=0.1, gamma=-0.1, X0=1.5), (0.2, 5))


@pytest.mark.parametrize("Omega_pf", [0.48846, 0.92637])
def test_symmetry_breaking_pitchfork_is_not_called_a_fold(symmetry_breaking_branch, Omega_pf):
    sp = symmetry_breaking_branch.special
    pf = sp.select("pitchfork")
    near = np.abs(pf.Omega - Omega_pf) < 1e-4
    # the trace passes each pitchfork twice (onto the asymmetric pair, and back), and
    # locates it the same each time
    assert near.sum() >= 1
    assert np.ptp(pf.Omega[near]) <= 1e-10 * Omega_pf
    # the half-period map's eigenvalue, at -1 (the monodromy's +1 is its square)
    assert np.all(np.abs(pf.mu[near] + 1.0) < 1e-6)
    assert np.all(pf.located[near]) and np.all(pf.mu_distance[near] < 1e-6)
    assert not np.any(pf.suspect[near])
    folds = symmetry_breaking_branch.folds
    assert not np.any(np.abs(folds.Omega - Omega_pf) < 1e-4)


def test_pitchforks_of_the_symmetric_branch_are_found_where_no_turn_shows_them():
    # xi0 = 0.05: near 0.41299 single shooting passes a pitchfork with a tangent that flips
    # for one point (two "folds" before); near 0.743 it passes one without any turn, where
    # only the stability changes (nothing reported before)
    b = periodic.continuation(
        zener.Params(N=3, xi0=0.05, gamma=-0.1, X0=1.0), (0.2, 5), segments=1
    )
    assert b.status == "ok"
    np.testing.assert_allclose(np.sort(b.folds.Omega), [0.41267707, 0.71121949], rtol=1e-7)
    pf = b.special.select("pitchfork")
    np.testing.assert_allclose(np.sort(pf.Omega), [0.41299391, 0.74303796], rtol=1e-7)
    assert np.all(pf.located) and np.all(np.abs(pf.mu + 1.0) < 1e-6)
    # stability changes at each special point and nowhere else
    flips = np.nonzero(b.stable[1:] != b.stable[:-1])[0]
    assert len(flips) == len(b.special.Omega)


def test_jump_frequencies_of_fig18a_stay_folds(paper_branch):
    # the symmetric branch's own turning points: M_h's eigenvalue +1, not -1
    assert "pitchfork" not in set(paper_branch.special.kind)
    folds = paper_branch.folds
    assert len(folds.Omega) == 2
    assert np.all(np.abs(folds.mu - 1.0) < 1e-6)


def _special_index(b, kind, Omega):
    return int(np.flatnonzero((b.special.kind == kind) & (np.abs(b.special.Omega - Omega) < 1e-4))[0])


@pytest.fixture(scope="module")
def asymmetric_pair(symmetry_breaking_branch):
    b = symmetry_breaking_branch
    return periodic.switch(b, _special_index(b, "pitchfork", 0.48846))


def test_switch_at_a_pitchfork_follows_the_asymmetric_pair_to_the_other_pitchfork(
    symmetry_breaking_branch, asymmetric_pair
):
    parent, a = symmetry_breaking_branch, asymmetric_pair
    assert a.status == "ok" and a.settings["switched_at"] == "pitchfork"
    assert a.settings["period"] == 1
    # it ends at the other pitchfork of the symmetric branch, doubling its period twice
    assert list(a.special.kind) == ["period_doubling", "period_doubling", "pitchfork"]
    W = a.special.Omega[2]
    assert np.min(np.abs(parent.special.select("pitchfork").Omega - W)) < 1e-9 * W
    np.testing.assert_allclose(a.special.Omega[:2], [0.48920031, 0.87183027], rtol=1e-7)
    # single shooting walks onto the pair at the pitchfork: the same period doublings
    walked = periodic.continuation(parent.params, (0.2, 5), segments=1).special
    for W in a.special.Omega[:2]:
        assert np.min(np.abs(walked.select("period_doubling").Omega - W)) < 1e-9 * W
    # its orbits are not symmetric: their half-period images are other orbits
    m = periodic.mirror(a)
    inner = slice(10, -10)
    assert np.all(np.abs(m.y0[inner] - a.y0[inner]).max(axis=1) > 1e-3)
    # ...that are periodic orbits too (re-converged with at most one Newton iteration),
    # with the same peaks; and the image of the image is the orbit itself
    for i in (20, len(a.Omega) // 2):
        r = periodic.solve(a.Omega[i], a.params, y0=m.y0[i])
        assert r.status[0] == "ok" and r.iterations[0] <= 2
        np.testing.assert_allclose([r.X[0], r.Z[0]], [a.X[i], a.Z[i]], rtol=1e-7)
    np.testing.assert_allclose(periodic.mirror(m).y0, a.y0, rtol=1e-6, atol=1e-7)
    assert m.settings["side"] == -a.settings["side"]


@pytest.mark.parametrize("Omega_pd", [0.48920, 0.87183])
def test_period_doubling_is_located_where_the_multiplier_crosses_minus_one(
    asymmetric_pair, Omega_pd
):
    # the asymmetric pair's period doublings, located on the branch: the orbits just
    # below and above, shot independently from the branch's nearest point, have their
    # real multiplier on either side of -1
    b = asymmetric_pair
    pd = b.special.select("period_doubling")
    near = np.abs(pd.Omega - Omega_pd) < 1e-4
    assert near.sum() == 1 and np.all(pd.located[near])
    assert np.all(np.abs(pd.mu[near] + 1.0) < 1e-8)
    W, index = pd.Omega[near][0], pd.index[near][0]
    crossing = []
    for W_side in (W * (1 - 1e-7), W * (1 + 1e-7)):
        r = periodic.solve(W_side, b.params, y0=b.y0[index])
        assert r.status[0] == "ok"
        mu = r.multipliers[0]
        crossing.append(mu[np.argmin(np.abs(mu + 1.0))].real + 1.0)
    assert crossing[0] * crossing[1] < 0.0


def test_switch_at_a_period_doubling_follows_the_period_2_branch(asymmetric_pair):
    parent = asymmetric_pair
    pd_low = _special_index(parent, "period_doubling", 0.48920)
    halves = [periodic.switch(parent, pd_low, side=side) for side in (1, -1)]
    for b in halves:
        assert b.status == "ok" and b.settings["period"] == 2
        # the period-2 branch joins the doublings at 0.48920 and 0.87183 and doubles
        # again (period 4) on the way
        assert b.special.kind[-1] == "period_doubling"
        assert abs(b.special.Omega[-1] / 0.87183027 - 1) < 1e-7
        assert abs(b.special.mu[-1] + 1) < 1e-8
        np.testing.assert_allclose(
            np.sort(b.special.Omega), [0.48935503, 0.86485695, 0.87183027], rtol=1e-7
        )
        # a period-2 orbit: shifted by one period it is another start, shifted twice itself
        shifted = periodic.mirror(b)
        inner = slice(10, -10)
        assert np.all(np.abs(shifted.y0[inner] - b.y0[inner]).max(axis=1) > 1e-4)
        np.testing.assert_allclose(periodic.mirror(shifted).y0, b.y0, rtol=1e-6, atol=1e-7)


def test_switch_names_what_it_refuses(symmetry_breaking_branch, asymmetric_pair):
    b = symmetry_breaking_branch
    fold = int(np.flatnonzero(b.special.kind == "fold")[0])
    with pytest.raises(ValueError, match="is a fold"):
        periodic.switch(b, fold)
    with pytest.raises(ValueError, match="special"):
        periodic.switch(b, len(b.special.kind))
    with pytest.raises(ValueError, match="side"):
        periodic.switch(b, _special_index(b, "pitchfork", 0.48846), side=0)
    with pytest.raises(ValueError, match="harmonic balance"):
        periodic.switch(zener.hb.continuation(PAPER, (0.5, 1.0)), 0)
    with pytest.raises(ValueError, match="switch"):
        periodic.mirror(b)


def test_balance_in_odd_harmonics_finds_the_pitchforks_shooting_finds(symmetry_breaking_branch):
    # the odd basis holds only symmetric orbits and cannot see the symmetry-breaking mode
    # in its Jacobian; its Floquet multiplier crossing +1 without a turn is the pitchfork
    b = zener.hb.continuation(symmetry_breaking_branch.params, (0.2, 5), H=15)
    pf = b.special.select("pitchfork")
    assert len(pf.Omega) == 2 and np.all(pf.located)
    np.testing.assert_allclose(np.abs(pf.mu + 1.0), 0.0, atol=1e-6)
    shooting_pf = np.unique(np.round(symmetry_breaking_branch.special.select("pitchfork").Omega, 9))
    np.testing.assert_allclose(np.sort(pf.Omega), shooting_pf, rtol=1e-8)
    np.testing.assert_allclose(
        np.sort(b.folds.Omega), np.sort(symmetry_breaking_branch.folds.Omega), rtol=1e-8
    )


# N = 3, xi0 = 0.02: the middle branch's largest multiplier reaches ~1e7 a period.
VERY_UNSTABLE = zener.Params(N=3.0, xi0=0.02, gamma=-0.1, X0=1.0)


def test_multiple_shooting_traces_a_branch_whose_multiplier_is_1e7_through_its_folds():
    """Single shooting stalled at Omega = 0.325 (not_converged, |mu| 1.7e5) on the middle
    branch; multiple shooting ("auto") completes it through the fold near 0.25, and both
    folds agree with harmonic balance at H = 31 (which puts them to ~1e-12 there, the
    issue's independent code; 1e-9 leaves room for shooting's rtol = 1e-10)."""
    b = periodic.continuation(VERY_UNSTABLE, (0.2, 1.0))
    assert b.status == "ok"
    assert b.Omega[-1] == 1.0
    assert np.nanmax(np.abs(b.multipliers[:, 0])) > 1e6
    assert b.segments[0] == 1 and b.segments.max() > 1
    assert np.all(np.diff(b.segments) >= 0)
    hb = zener.hb.continuation(VERY_UNSTABLE, (0.2, 1.0), H=31)
    assert len(b.folds.Omega) == 2 and len(hb.folds.Omega) == 2
    assert np.allclose(b.folds.Omega, hb.folds.Omega, rtol=1e-9, atol=0)
    assert np.all(b.folds.mu_distance < 1e-3)


def test_automatic_segments_keep_single_shooting_where_the_orbit_is_mildly_unstable():
    """Fig. 18 (a) (|mu| <= 4.4): "auto" is single shooting, the same numbers bit for bit
    (within one run), and fixed segments find the same curve (folds to 1e-9)."""
    auto = periodic.continuation(PAPER, (0.3, 1.0))
    single = periodic.continuation(PAPER, (0.3, 1.0), segments=1)
    assert np.all(auto.segments == 1)
    assert np.array_equal(auto.X, single.X) and np.array_equal(auto.s, single.s)
    assert np.array_equal(auto.multipliers, single.multipliers)
    three = periodic.continuation(PAPER, (0.3, 1.0), segments=3)
    assert three.status == "ok" and np.all(three.segments == 3)
    assert np.allclose(three.folds.Omega, single.folds.Omega, rtol=1e-9, atol=0)
    assert abs(three.X[-1] - single.X[-1]) < 1e-8 * single.X[-1]
    assert "segments" in three.to_pandas().columns
