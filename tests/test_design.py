"""zener.design: fold curves of the balance in two parameters, the jump-free region and the
optimum damping from the converged orbit, against shooting and the closed forms."""
import numpy as np
import pytest

from zener import Params, design, hb, linear, optimum, periodic

FIG18A = Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


@pytest.fixture(scope="module")
def curve():
    """The fold curve in xi0 through the jump-up fold of Fig. 18 (a) at H = 15, up in Omega
    to the cusp and back along the jump-down fold to xi0 = 0.08."""
    return design.fold_curve(FIG18A, "xi0", q_range=(0.08, 0.2), Omega_range=(0.1, 10.0), H=15)


def test_the_curve_turns_at_one_cusp_and_ends_on_its_bound(curve):
    assert curve.status == "ok"
    turns, q = curve.turns
    assert len(q) == 1 and curve.cusps.tolist() == [True]
    assert curve.q.max() <= q[0] < curve.q.max() * (1 + 1e-3)  # the extremum, between points
    assert curve.q[-1] == pytest.approx(0.08, rel=1e-14)
    # a fold of the balance at every point: a multiplier at +1
    assert np.max(np.min(np.abs(curve.multipliers - 1.0), axis=1)) < 1e-9


@pytest.mark.parametrize("xi0", [0.08, 0.15])
def test_the_folds_of_shooting_lie_on_the_fold_curve(xi0):
    at = FIG18A.replace(xi0=xi0)
    exact = periodic.continuation(at, (0.45, 0.8)).folds
    assert np.all(np.abs(exact.mu - 1.0) < 1e-6)
    direction = "up" if xi0 > FIG18A.xi0 else "down"  # towards xi0 on both arms
    q_range = (min(xi0, 0.09), max(xi0, 0.11))
    for fold in (0, 1):  # the jump-up and the jump-down fold, each traced to q = xi0 exactly
        fc = design.fold_curve(FIG18A, "xi0", q_range=q_range, Omega_range=(0.1, 10.0), H=15,
                               fold=fold, direction=direction)
        assert fc.q[-1] == pytest.approx(xi0, rel=1e-14)
        assert np.min(np.abs(exact.Omega / fc.Omega[-1] - 1.0)) < 1e-6


def test_shooting_from_points_of_the_jump_up_arm_finds_a_multiplier_at_plus_one(curve):
    # up to the cusp the balanced orbit is shooting's fixed point already; beyond it
    # (the jump-down arm, Z > 2.3) shooting's Newton at a fold settles y0 only to
    # sqrt(tol) along the null vector, and so its multiplier (see the issue note)
    arm = np.flatnonzero(curve.s <= curve.turns[0].s[0])
    for i in arm[::4]:
        r = periodic.solve(curve.Omega[i], FIG18A.replace(xi0=float(curve.q[i])),
                           y0=curve.y0[i])
        assert r.status[0] == "ok"
        assert np.min(np.abs(r.multipliers[0] - 1.0)) < 1e-6, i


def test_at_the_cusp_the_two_folds_merge_as_a_cusp_does():
    j = design.jump_free(FIG18A, "xi0", H=9)
    q_c, W_c = j.exact.q[0], j.exact.Omega[0]
    assert not j.exact.jumps_beyond[0]  # jumps below the lower end of the band
    gaps = []
    for eps in (1e-3, 1e-4):
        folds = hb.continuation(FIG18A.replace(xi0=q_c * (1 - eps)), (0.7, 0.82), H=9).folds
        assert len(folds.Omega) == 2
        assert np.all(np.abs(folds.Omega / W_c - 1) < 10 * eps)
        gaps.append(abs(folds.Omega[0] - folds.Omega[1]))
    # two simple zeros of dOmega/ds merging into a double one: the gap goes as eps^(3/2)
    assert 10 ** 1.5 / 1.3 < gaps[0] / gaps[1] < 10 ** 1.5 * 1.3
    assert len(hb.continuation(FIG18A.replace(xi0=q_c * (1 + 1e-4)), (0.7, 0.82),
                               H=9).folds.Omega) == 0


@pytest.mark.parametrize("parameter", ["xi0", "X0", "gamma"])
def test_one_harmonic_reproduces_the_closed_form_boundary(parameter):
    j = design.jump_free(FIG18A, parameter, H=1)
    assert j.single_harmonic.q.size >= 1
    np.testing.assert_allclose(j.exact.q, j.single_harmonic.q, rtol=1e-10)
    np.testing.assert_allclose(j.exact.Omega, j.single_harmonic.Omega, rtol=1e-6)


def test_the_exact_band_differs_from_the_single_harmonic_one():
    j = design.jump_free(FIG18A, "xi0", H=9)
    assert np.all(np.isfinite(j.exact.q))
    assert np.all(np.abs(j.shift) > 1e-3)  # a few per cent, not rounding
    # and the exact lower end is the cusp of the fold curve through Fig. 18 (a)'s folds
    assert j.exact.q[0] == pytest.approx(
        design.fold_curve(FIG18A, "xi0", (0.05, 0.2), (0.1, 10.0), H=9).turns[1][0], rel=1e-9)


def test_without_the_cubic_term_there_is_no_fold_and_the_optimum_for_X_is_eq_8():
    p = FIG18A.replace(gamma=0.0)
    for xi0 in (0.01, 0.1, 1.0, 10.0):
        assert len(hb.continuation(p.replace(xi0=xi0), (0.1, 10.0), H=3).folds.Omega) == 0
    with pytest.raises(ValueError, match="fold must be one of the 0 folds"):
        design.fold_curve(p, "xi0")
    assert design.jump_free(p, "xi0").single_harmonic.q.size == 0
    o = design.optimum_damping(p, "X", H=3)
    assert o.xi0 == pytest.approx(linear.optimal_damping(p), rel=1e-8)
    assert o.single_harmonic == pytest.approx(linear.optimal_damping(p), rel=1e-8)


def test_the_single_harmonic_optimum_for_Z_is_eq_48_and_the_exact_one_lower():
    o = design.optimum_damping(FIG18A, "Z", H=9)
    assert o.single_harmonic == pytest.approx(optimum.optimal_damping(FIG18A), rel=1e-8)
    assert o.paper == optimum.optimal_damping(FIG18A)
    # the optimum is a saddle of the peak map: a worse damping has a higher peak
    for f in (0.9, 1.1):
        br = hb.continuation(FIG18A.replace(xi0=o.xi0 * f), (0.5, 4.0), H=9)
        assert np.max(br.Z[br.stable]) > o.peak
    assert 1e-4 < abs(o.shift) < 0.05


def test_fold_curve_csv_has_the_parameter_column(curve, tmp_path):
    out = tmp_path / "fold.csv"
    curve.to_csv(out)
    lines = out.read_text().splitlines()
    header = next(line for line in lines if not line.startswith("#"))
    assert header.split(",")[:3] == ["Omega", "xi0", "X"]
    rows = np.loadtxt(out, delimiter=",", comments="#", skiprows=1 + lines.index(header))
    np.testing.assert_allclose(rows[:, 1], curve.q, rtol=1e-15)
    cusp = [line for line in lines if line.startswith("# cusp at Omega=")]
    assert len(cusp) == 1 and f"xi0={float(curve.turns[1][0])!r}" in cusp[0]


@pytest.mark.parametrize("call, name", [
    (lambda: design.fold_curve(FIG18A, "alpha"), "parameter"),
    (lambda: design.fold_curve(FIG18A, "xi0", q_range=(-1.0, 1.0)), "q_range"),
    (lambda: design.fold_curve(FIG18A, "xi0", q_range=(0.2, 0.3)), "q_range"),
    (lambda: design.fold_curve(FIG18A, "xi0", q_range=5), "q_range"),
    (lambda: design.fold_curve(FIG18A, "xi0", fold=7, Omega_range=(0.1, 10.0)), "fold"),
    (lambda: design.fold_curve(FIG18A, "xi0", H=0), "H"),
    (lambda: design.jump_free(FIG18A, "N"), "parameter"),
    (lambda: design.optimum_damping(FIG18A, "peak"), "objective"),
])
def test_bad_input_names_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def test_fold_curves_in_X0_gamma_and_N_are_folds_and_X0_and_gamma_enter_as_gamma_X0_squared():
    # ranges where fifteen harmonics resolve the orbit (beyond, on the jump-down arm's large
    # amplitudes, the series converges to nothing physical: multipliers of 1e15)
    ranges = {"X0": (0.3, 1.3), "gamma": (-0.17, -0.01), "N": (1.0, 10.0)}
    curves = {q: design.fold_curve(FIG18A, q, ranges[q], Omega_range=(0.1, 10.0), H=15)
              for q in ranges}
    for q, fc in curves.items():
        assert fc.status == "ok", q
        assert len(fc.q) > 10
        assert np.max(np.min(np.abs(fc.multipliers - 1.0), axis=1)) < 1e-6, q
    # the balance sees gamma X0^2 only: the same cusp, in either parameter
    (_, X0_c), (_, gamma_c) = curves["X0"].turns, curves["gamma"].turns
    assert X0_c.size == gamma_c.size == 1
    assert FIG18A.gamma * X0_c[0] ** 2 == pytest.approx(gamma_c[0] * FIG18A.X0 ** 2, rel=1e-9)
