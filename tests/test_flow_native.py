"""The periodic solvers on the native DOP853 loop of csrc/flow.c (method "dop853"; issue 21,
part 3): the same orbits as rk8pd through GSL, the escape and cancel statuses kept.  The
monodromy and dphi_T/dOmega against finite differences of the period map are ctest's
(csrc/tests/test_shoot.c: the period map is not exposed to Python)."""

import threading

import numpy as np
import pytest

from zener import Params, periodic

P = Params(3.0, 0.1, -0.1)  # Fig. 18 (a)
#: Fig. 18 (a) frequencies: below, in (0.65: three orbits) and above the jump region.
FIG18_OMEGA = np.array([0.3, 0.65, 1.0, 2.0, 5.0, 20.0])
TIGHT = dict(rtol=1e-12, atol=1e-12, tol=1e-13)


@pytest.mark.parametrize("branch", ["lower", "upper"])
def test_native_dop853_orbits_and_multipliers_are_rk8pds_at_tight_tolerance(branch):
    native = periodic.solve(FIG18_OMEGA, P, branch=branch, method="dop853", **TIGHT)
    gsl = periodic.solve(FIG18_OMEGA, P, branch=branch, method="rk8pd", **TIGHT)
    assert list(native.status) == ["ok"] * len(FIG18_OMEGA) == list(gsl.status)
    np.testing.assert_allclose(native.X, gsl.X, rtol=1e-9)
    np.testing.assert_allclose(native.y0, gsl.y0, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(native.multipliers, gsl.multipliers, rtol=0, atol=1e-9)


def test_native_dop853_continuation_folds_are_rk8pds():
    native = periodic.continuation(P, (0.1, 100.0), method="dop853", **TIGHT)
    gsl = periodic.continuation(P, (0.1, 100.0), method="rk8pd", **TIGHT)
    assert list(native.special.kind) == ["fold", "fold"] == list(gsl.special.kind)
    np.testing.assert_allclose(native.special.Omega, gsl.special.Omega, rtol=1e-9)


def test_native_dop853_orbit_does_not_depend_on_the_points_solved_before():
    # the flow's per-frequency control scale is cached from point to point
    both = periodic.solve([5.0, 0.65], P, method="dop853")
    alone = periodic.solve([0.65], P, method="dop853")
    assert both.X[1] == alone.X[0] and both.steps[1] == alone.steps[0]
    np.testing.assert_array_equal(both.multipliers[1], alone.multipliers[0])


def test_native_dop853_guess_beyond_the_softening_barrier_is_escaped():
    r = periodic.solve([1.0], Params(3.0, 0.1, -0.5, 2.0), y0=(60.0, 0.0, 0.0), method="dop853")
    assert r.status[0] == "escaped" and np.isnan(r.X[0])


def test_native_dop853_capped_period_ends_at_T_in_exactly_steps_per_period_steps():
    # far above resonance every step is at the cap T / 64: no sliver step after the 64th
    r = periodic.solve([50.0], P, method="dop853", steps_per_period=64, max_iter=1)
    assert r.steps[0] == 64


def test_native_dop853_period_map_is_cancelled_within_its_steps():
    # one orbit of ~7 s (3 periods of 1e6 steps): only the flow's per-step check can stop it
    cancel = threading.Event()
    timer = threading.Timer(0.3, cancel.set)
    timer.start()
    try:
        r = periodic.solve(
            [2.0], P, method="dop853", steps_per_period=periodic.STEPS_PER_PERIOD_MAX, cancel=cancel
        )
    finally:
        timer.cancel()
    assert r.status[0] == "cancelled"
