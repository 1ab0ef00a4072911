"""zener's special points against an independent NumPy/SciPy code (tools/check_bifurcations.py).

The independent code writes eq. 18 again (relative coordinate, length units), integrates it
and its variational equations by SciPy's DOP853 at rtol 1e-12 and solves the augmented
systems (map(y) - y, det(dmap/dy -/+ I)) by Newton; zener supplies only the start.

Tolerance: the located Omega agree to OMEGA_RTOL = 1e-10 relative. What limits the
independent root is DOP853's error in the test function det (|det| ~1e-14..1e-10 at the
roots); a tenfold looser rtol moves Omega by < 1e-11 (tested below). Over all the points of
docs/validation_bifurcations.md the gap to zener is at most ~3e-12, so 1e-10 (zener's own
location target, issue 22) leaves a margin of 30 for other CPUs' libm and step sequences
and still fails at the 1e-5..1e-7 errors of an interpolated (unrefined) point.
"""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import zener
from zener import periodic

TOOL = Path(__file__).resolve().parent.parent / "tools" / "check_bifurcations.py"
OMEGA_RTOL = 1e-10  # zener's located Omega against the independent root
MU_TOL = 1e-8  # the independent critical eigenvalue's distance from -1


def _load_tool():
    spec = importlib.util.spec_from_file_location("check_bifurcations", TOOL)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


cb = _load_tool()

X0_15 = dict(N=3.0, xi0=0.1, gamma=-0.1, X0=1.5)
XI0_005 = dict(N=3.0, xi0=0.05, gamma=-0.1, X0=1.0)


def test_independent_rhs_is_eq18_with_the_papers_forcing_amplitude_and_phase():
    # the right-hand side -x0''' - alpha x0'' is A cos(Omega tau + phi), A and phi as printed
    m, W = cb.Model(**X0_15), 0.7
    a = m.alpha
    for t in (0.0, 0.3, 2.1):
        jerk = cb._rhs(t, np.zeros(12), m, W)[2]
        A = m.X0 * W**2 * math.sqrt(a**2 + W**2)
        assert jerk == pytest.approx(A * math.cos(W * t + math.atan2(W, a)), rel=1e-13)


def test_independent_monodromy_has_liouvilles_determinant_exp_minus_alpha_T():
    # trace of eq. 18's Jacobian is -alpha: det M = exp(-alpha t), whatever the orbit
    m = cb.Model(**X0_15)
    W = 0.9
    T = 2 * np.pi / W
    _, M = cb.flow([0.3, -1.0, 0.5], W, m, 0.2 * T)
    assert np.linalg.det(M) == pytest.approx(math.exp(-m.alpha * 0.2 * T), rel=1e-9)
    # and it is the flow's derivative: a difference quotient of the flow matches it
    y = np.array([0.3, -1.0, 0.5])
    h = 1e-6
    y1, _ = cb.flow(y, W, m, 0.2 * T)
    y2, _ = cb.flow(y + [h, 0, 0], W, m, 0.2 * T)
    np.testing.assert_allclose((y2 - y1) / h, M[:, 0], rtol=1e-5, atol=1e-7)


@pytest.fixture(scope="module")
def x0_15_branch():
    return periodic.continuation(zener.Params(**X0_15), cb.RANGE)


def _first(b, kind, Omega):
    sp = b.special
    return int(np.flatnonzero((sp.kind == kind) & (np.abs(sp.Omega - Omega) < cb.NEAR))[0])


def _check(b, kind, Omega_near, m):
    i = _first(b, kind, Omega_near)
    W0, y0, _ = cb._start(b, i)
    ind = cb.locate(kind, y0, W0, m)
    assert ind.converged
    rel = abs(b.special.Omega[i] - ind.Omega) / ind.Omega
    assert rel < OMEGA_RTOL, (kind, b.special.Omega[i], ind.Omega, rel)
    assert abs(ind.mu + 1.0) < MU_TOL, ind.mu
    # the independent root is a periodic (or symmetric) orbit, not only a zero of det
    assert ind.residual < 1e-10
    return ind


def test_symmetry_breaking_pitchfork_at_X0_15_is_where_the_independent_half_map_says(
    x0_15_branch,
):
    ind = _check(x0_15_branch, "pitchfork", 0.48846, cb.Model(**X0_15))
    # the critical orbit is symmetric: it is its own half-period image (G(y) = y)
    Gy, _ = cb.point_map(ind.y0, ind.Omega, cb.Model(**X0_15), "half")
    np.testing.assert_allclose(Gy, ind.y0, atol=1e-10)


def test_period_doubling_of_the_asymmetric_pair_at_X0_15_is_where_the_independent_map_says(
    x0_15_branch,
):
    pair = periodic.switch(x0_15_branch, _first(x0_15_branch, "pitchfork", 0.48846))
    ind = _check(pair, "period_doubling", 0.48920, cb.Model(**X0_15))
    # an asymmetric orbit: its half-period image is another orbit
    Gy, _ = cb.point_map(ind.y0, ind.Omega, cb.Model(**X0_15), "half")
    assert np.max(np.abs(Gy - ind.y0)) > 1e-2


def test_pitchfork_where_the_xi0_005_upper_branch_regains_stability_is_independently_located():
    # a short shooting continuation through the point, started from the H = 15 balance's
    # orbit nearby (the whole curve from 0.2 takes ~15 s)
    p = zener.Params(**XI0_005)
    hb = zener.hb.continuation(p, cb.RANGE, H=cb.HB_H)
    pf = hb.special.select("pitchfork")
    j = int(pf.index[np.argmin(np.abs(pf.Omega - 0.74304))])
    b = periodic.continuation(p, (0.72, 0.76), Omega_start=hb.Omega[j], y0=hb.y0[j])
    assert b.status == "ok"
    ind = _check(b, "pitchfork", 0.74304, cb.Model(**XI0_005))
    # the balance (H = 15) puts it there too
    assert abs(pf.Omega[np.argmin(np.abs(pf.Omega - ind.Omega))] / ind.Omega - 1) < OMEGA_RTOL


def test_independent_root_is_its_own_from_a_start_off_zeners_and_at_a_looser_tolerance(
    x0_15_branch,
):
    # the independent Newton does not merely accept zener's Omega: started 1e-4 away it
    # returns to the same root; and a tenfold looser DOP853 tolerance moves it by less
    # than 1e-11 (what supports OMEGA_RTOL: the independent code's own integration error)
    m = cb.Model(**X0_15)
    i = _first(x0_15_branch, "pitchfork", 0.48846)
    W0, y0, _ = cb._start(x0_15_branch, i)
    off = cb.locate("pitchfork", y0, W0 * (1 + 1e-4), m)
    loose = cb.locate("pitchfork", y0, W0, m, rtol=1e-11, atol=1e-13)
    assert off.converged and loose.converged
    assert abs(off.Omega / W0 - 1) < OMEGA_RTOL
    assert abs(loose.Omega / off.Omega - 1) < 1e-11
