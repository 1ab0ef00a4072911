"""zener.design: fold curves of the balance in two parameters, the jump-free region and the
optimum damping from the converged orbit, against shooting and the closed forms."""
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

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


# ---- bad input refused up front, every failure a status --------------------------------

P = Params(N=3.0, xi0=0.1, gamma=-0.1)


def test_the_harmonic_bound_is_the_c_cores_unknowns_one_fewer_for_a_fold_curve():
    from zener._solvers import binding
    from zener._solvers.binding import ffi, lib

    def unknowns(H, full_basis=False):
        return binding.hb_settings(H, full_basis, None, 1e-10, 20)[2]

    assert unknowns(design.max_harmonic(fold=False)) == design.MAX_UNKNOWNS == 64
    with pytest.raises(ValueError, match="at most 64 unknowns"):
        unknowns(design.max_harmonic(fold=False) + 1)
    # ln |q| is the 64th: the odd basis's next H (63) has 64 coefficients
    assert unknowns(design.max_harmonic()) <= 63 < unknowns(design.max_harmonic() + 1)
    assert unknowns(design.max_harmonic(full_basis=True), True) == 63
    with pytest.raises(ValueError, match="at most 64 unknowns"):  # 65
        unknowns(design.max_harmonic(full_basis=True) + 1, True)
    # the C core's fold curve refuses one more unknown, before any work
    _, c_settings, dim = binding.hb_settings(63, False, None, 1e-10, 20)
    _, c_cont = binding.continuation_settings((0.1, 10.0), "up", 0.05, 1e-6, 0.2, 0.5)
    c_branch = binding.new_branch(4, 1, keep_unknowns=True)
    guess = ffi.new("double[]", [0.0] * dim)
    rc = lib.zener_hb_fold_continue(binding.c_params(P), c_settings, c_cont, 0, 0.05, 0.2,
                                    0.7, guess, c_branch, ffi.NULL)
    assert str(binding.status_names(rc)) == "bad_input"


@pytest.mark.parametrize("call, bound", [
    (lambda: design.fold_curve(P, "xi0", (0.02, 0.2), H=63), 62),
    (lambda: design.fold_curve(P, "xi0", (0.02, 0.2), H=32, full_basis=True), 31),
    (lambda: design.jump_free(P, "xi0", H=63), 62),
    (lambda: design.jump_free(P, "xi0", H=10 ** 6), 62),
    (lambda: design.jump_map(P, "X0", [1.0], H=10 ** 6), 62),
    (lambda: design.optimum_damping(P, "Z", H=65), 64),
    (lambda: design.optimum_map(P, "gamma", [-0.1], H=10 ** 6), 64),
])
def test_an_H_beyond_the_c_cores_bound_is_refused_naming_H_and_its_bound(call, bound):
    with pytest.raises(ValueError, match=rf"^H must be at most {bound} "):
        call()


@pytest.mark.parametrize("run", [design.jump_map, design.optimum_map])
@pytest.mark.parametrize("over, values, message", [
    ("X0", [1.0, 0.0], r"values\[1\] = 0.0: X0 must be > 0, got 0.0"),
    ("gamma", [-0.1, 1e200], r"values\[1\] = 1e\+200: \|gamma\| must be <="),
])
def test_both_maps_refuse_an_invalid_scanned_value_naming_it(run, over, values, message):
    with pytest.raises(ValueError, match=message):
        run(P, over, values, H=1)


def test_a_fold_curve_that_fills_its_budget_leaves_the_cusp_nan_with_that_status(monkeypatch):
    # fold curves of three points stop "full" before any cusp: the band's ends are not found
    real = design.fold_curve
    monkeypatch.setattr("zener._studies.design.fold_curve",
                        lambda *a, **k: real(*a, **k, max_points=3))
    j = design.jump_free(P, "xi0", H=3)
    assert j.status.tolist() == ["full", "full"] and np.all(np.isnan(j.exact.q))
    assert len(j.advice()) == 2 and j.advice()[0].startswith("full: ")
    m = design.jump_map(P, "X0", [1.0], H=3)
    assert m.status.tolist() == ["full"] and not m.ok[0]
    assert np.isnan(m.columns["xi0_low_exact"][0]) and np.isfinite(m.columns["xi0_low_single"][0])


def test_a_map_row_whose_optimum_fails_carries_its_status_and_the_csv_writes_it(tmp_path):
    m = design.optimum_map(P, "gamma", [-5.0, -0.1], H=3)
    assert m.status.tolist() == ["not_converged", "ok"]
    assert np.isnan(m.columns["xi0_Z_exact"][0]) and np.isfinite(m.columns["xi0_Z_exact"][1])
    assert [line.split(":")[0] for line in m.advice()] == ["gamma = -5.0"]
    m.to_csv(tmp_path / "m.csv")
    rows = [line.split(",") for line in (tmp_path / "m.csv").read_text().splitlines()
            if not line.startswith("#")]
    assert rows[0][-1] == "status" and [r[-1] for r in rows[1:]] == m.status.tolist()


@pytest.mark.parametrize("p, status, message", [
    # N -> 0: the damper decouples and the peak no longer depends on xi0
    (P.replace(N=1e-6), "failed", "Hessian is singular"),
    # N -> oo: the response curve over Omega 0.1 ... 10 cannot be traced
    (P.replace(N=1e6), "failed", "stopped after 0 points"),
    # strong softening: the peak sought runs off below Omega = 0.1
    (P.replace(gamma=-5.0), "not_converged", r"left Omega \(0.1, 10.0\)"),
])
def test_an_optimum_not_found_is_a_design_error_with_the_status_that_stopped_it(
        p, status, message):
    with pytest.raises(design.DesignError, match=message) as e:
        design.optimum_damping(p, "Z", H=3)
    assert e.value.status == status and isinstance(e.value, ValueError)


def test_a_start_far_from_any_fold_is_refused_saying_so():
    with pytest.raises(design.DesignError, match="start is not near a fold") as e:
        design.fold_curve(P, "xi0", (0.02, 0.2), Omega_range=(0.1, 10.0), H=3,
                          start=(5.0, np.zeros(4)))
    assert e.value.status in design.STATUS_MESSAGES


# ---- the invariant: a clear ValueError or an honest status, never NaN with ok ------------

def _log(lo, hi):
    return st.floats(np.log10(lo), np.log10(hi)).map(lambda e: 10.0 ** e)


_CALLS = ("fold_curve", "jump_free", "optimum_damping", "jump_map", "optimum_map")
#: Now and then one parameter no Params takes, or an H beyond the bounds.
_BAD = (("N", 0.0), ("X0", -1.0), ("gamma", float("nan")), ("xi0", float("inf")),
        ("X0", 1e200), ("H", 0), ("H", 65))


@settings(max_examples=30, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(call=st.sampled_from(_CALLS), N=_log(0.3, 30.0), xi0=_log(0.03, 1.0),
       X0=_log(0.3, 3.0), gamma=st.floats(-0.3, 0.3), H=st.sampled_from([1, 3]),
       bad=st.one_of(st.none(), st.none(), st.none(), st.sampled_from(_BAD)))
def test_design_gives_a_clear_error_or_an_honest_status_never_nan_with_ok(
        call, N, xi0, X0, gamma, H, bad):
    over = {"jump_map": "X0", "optimum_map": "gamma"}.get(call)
    values = {"N": N, "xi0": xi0, "gamma": gamma, "X0": X0, "H": H}
    scan = [values[over], values[over] / 2.0] if over else None
    if bad and bad[0] == over:  # the bad value scanned, not in p
        scan[1] = bad[1]
    elif bad:
        values[bad[0]] = bad[1]
    H = values.pop("H")
    try:
        p = Params(**values)
        if call == "fold_curve":
            r = design.fold_curve(p, "xi0", Omega_range=(0.1, 10.0), H=H, max_points=200)
        elif call == "jump_free":
            r = design.jump_free(p, "xi0", H=H)
        elif call == "optimum_damping":
            r = design.optimum_damping(p, "Z", H=H)
        else:
            r = getattr(design, call)(p, over, scan, H=H)
    except design.DesignError as e:
        event(f"{call}: {e.status}")
        assert e.status in design.STATUS_MESSAGES
        return
    except ValueError as e:
        event(f"{call}: ValueError")
        assert re.search(r"\b(N|xi0|gamma|X0|H|fold)\b", str(e)), str(e)
        return
    event(f"{call}: returned")
    if call == "fold_curve":
        assert r.status in design.STATUS_MESSAGES
        assert len(r.q) > 0 and np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.Omega))
    elif call == "jump_free":
        found = r.status == "ok"
        assert set(r.status) <= set(design.STATUS_MESSAGES)
        assert np.all(np.isfinite(r.exact.q[found])) and np.all(np.isnan(r.exact.q[~found]))
    elif call == "optimum_damping":
        assert np.all(np.isfinite([r.xi0, r.peak, r.Omega, r.single_harmonic]))
    else:
        assert set(r.status) <= set(design.STATUS_MESSAGES)
        for name, column in r.columns.items():
            if name.endswith("_exact"):  # found wherever ok and the closed form has one
                single = r.columns[name.replace("_exact", "_single")]
                assert np.all(np.isfinite(column[r.ok & np.isfinite(single)])), name
