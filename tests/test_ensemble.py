"""The ensemble kernel's binding (zener._solvers.ensemble): starts of a plane of initial
states, classified by escape or recurrence of the stroboscopic map."""

import threading

import numpy as np
import pytest

import zener
from zener._solvers import ensemble
from zener._solvers.ensemble import rest_plane_starts, run_starts

FIG18A = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


def scaled_distance(a, b, Omega):
    """max_i |a_i - b_i| / Omega^i over the last axis: the components weighed alike."""
    s = np.array([1.0, 1.0 / Omega, 1.0 / Omega**2])
    return np.max(np.abs(np.asarray(a) - np.asarray(b)) * s, axis=-1)


def grid_starts(Omega, p, lo=-2.0, hi=2.0, n=5, phase=0.0):
    x, v = np.meshgrid(np.linspace(lo, hi, n), np.linspace(lo, hi, n))
    return rest_plane_starts(Omega, p, x, v, phase)


def test_rest_plane_origin_at_phase_0_is_the_engines_rest_start_bitwise():
    """x = v = 0 at phase 0 is z = z' = 0, z'' = X0 Omega^2 (eqs. 11-12 with z1 = 0): the
    sweep from it is bitwise the sweep from the engine's own rest start (y0 None)."""
    for p in (FIG18A, FIG18A.replace(X0=2.0)):
        start = rest_plane_starts(2.0, p, 0.0, 0.0)
        assert start.shape == (1, 3)
        np.testing.assert_array_equal(start[0], [0.0, 0.0, p.X0 * 4.0])
        for method in ("rkf45", "dop853"):
            a = zener.sweep([2.0], p, t_end=60.0, method=method)
            b = zener.sweep([2.0], p, t_end=60.0, method=method, y0=tuple(start[0]))
            assert a.status[0] == b.status[0] == "ok"
            assert a.X.tobytes() == b.X.tobytes() and a.steps[0] == b.steps[0]


def test_rest_plane_starts_follow_eq_11_with_the_second_spring_unstretched():
    """z = X0 x, z' = X0 v and z'' = -z - gamma z^3 - x0''(tau0), x0'' = -X0 Omega^2
    cos(phase): eq. 11 with z1 = 0 (eq. 12: the damper then carries no force)."""
    p = FIG18A.replace(X0=1.5)
    s = rest_plane_starts(0.7, p, [[0.5, -1.0]], [[0.2], [0.0]], phase=1.0)
    assert s.shape == (4, 3)
    z, dz = 1.5 * np.array([0.5, -1.0, 0.5, -1.0]), 1.5 * np.array([0.2, 0.2, 0.0, 0.0])
    np.testing.assert_allclose(s[:, 0], z, rtol=1e-15)
    np.testing.assert_allclose(s[:, 1], dz, rtol=1e-15)
    np.testing.assert_allclose(
        s[:, 2], -z + 0.1 * z**3 + 1.5 * 0.49 * np.cos(1.0), rtol=1e-14, atol=1e-15
    )


def test_hardening_or_linear_nothing_escapes_and_gamma_0_settles_on_eq5():
    """gamma >= 0 has no barrier: nothing escapes, even from far out.  gamma = 0: every
    start settles with period 1 on the one steady state, eq. 5's x = X0 Re(T e^{i Omega
    tau}), whose section at tau = 0 is z = X0 (Re T - 1), z' = -X0 Omega Im T,
    z'' = -Omega^2 z."""
    W = 0.8
    hard = FIG18A.replace(gamma=0.1)
    r = run_starts(W, hard, grid_starts(W, hard, -6.0, 6.0, 5), max_periods=2000)
    assert not np.any(r.status == "escaped") and np.all(r.ok)
    linear = FIG18A.replace(gamma=0.0)
    r = run_starts(
        W, linear, grid_starts(W, linear, -6.0, 6.0, 5), recurrence_tol=1e-10, max_periods=2000
    )
    assert np.all(r.ok) and np.all(r.period == 1)
    T = complex(zener.linear.transmissibility(W, linear))
    z = linear.X0 * (T.real - 1.0)
    exact = np.array([z, -linear.X0 * W * T.imag, -(W**2) * z])
    assert np.max(scaled_distance(r.orbit[:, 0], exact, W)) < 1e-7
    assert np.all(np.isnan(r.orbit[:, 1:])) and np.all(np.isnan(r.t_escape))


@pytest.fixture(scope="module")
def fig18a_065():
    W = 0.65
    starts = grid_starts(W, FIG18A, -2.5, 2.5, 7)
    return W, run_starts(W, FIG18A, starts, recurrence_tol=1e-10, max_periods=3000)


def test_fig18a_065_two_attractors_are_the_upper_and_lower_shooting_orbits(fig18a_065):
    """Fig. 18 (a) at Omega = 0.65 has three period-1 orbits; the starts settle on two
    distinct attractors, the stable upper and lower ones of zener.periodic (their y0 at
    phase 0, to 1e-6), and never on the unstable middle one."""
    W, r = fig18a_065
    assert np.count_nonzero(r.ok) >= 10 and np.all(r.period[r.ok] == 1)
    found = r.orbit[r.ok, 0]
    orbits = {b: zener.periodic.solve(W, FIG18A, branch=b) for b in ("lower", "upper")}
    near = {}
    for b, o in orbits.items():
        assert o.status[0] == "ok" and o.stable[0]
        near[b] = scaled_distance(found, o.y0[0], W) < 1e-6
    assert np.all(near["lower"] | near["upper"])
    assert np.any(near["lower"]) and np.any(near["upper"])
    middle = zener.periodic.solve(W, FIG18A, branch="middle")
    if middle.status[0] == "ok":
        assert not middle.stable[0]
        assert np.all(scaled_distance(found, middle.y0[0], W) > 1e-3)


def test_start_far_out_escapes_in_finite_time(fig18a_065):
    """x = 10 X0 lies beyond the barrier |z| = 1/sqrt(-gamma): the mass runs away."""
    W = 0.65
    r = run_starts(W, FIG18A, rest_plane_starts(W, FIG18A, [10.0, -10.0], 0.0))
    assert np.all(r.status == "escaped")
    assert np.all(np.isfinite(r.t_escape) & (r.t_escape > 0.0))
    assert np.all(np.isnan(r.section)) and np.all(r.period == 0)
    assert np.all(np.isnan(r.t_settled))
    _, grid = fig18a_065
    esc = grid.status == "escaped"
    assert np.any(esc) and np.all(np.isfinite(grid.t_escape[esc]))
    assert np.all(np.isnan(grid.t_escape[~esc]))


def test_recurrence_and_t_settled_hold_on_a_direct_simulation(fig18a_065):
    """A settled start integrated alone by zener.simulate: its z at the last section is
    the ensemble's, and from t_settled on z recurs with the ensemble's period."""
    W, r = fig18a_065
    i = int(np.flatnonzero(r.ok)[len(np.flatnonzero(r.ok)) // 2])
    T = 2.0 * np.pi / W
    m = np.arange(r.periods[i] + 1)
    ts = zener.simulate(
        W,
        FIG18A,
        t_end=m[-1] * T,
        t=m * T,
        method="dop853",
        rtol=1e-11,
        atol=1e-12,
        y0=tuple(r.starts[i]),
    )
    assert ts.status == "ok"
    assert abs(ts.z[-1] * FIG18A.X0 - r.section[i, 0]) < 1e-6
    k, first = r.period[i], int(round(r.t_settled[i] / T))
    assert 1 <= first <= r.periods[i]
    assert np.max(np.abs(ts.z[first + k :] - ts.z[first:-k])) < 1e-6


def test_mirror_start_at_phase_pi_has_the_mirror_fate():
    """Eq. 18 is invariant under (z, tau) -> (-z, tau + T/2): the start -y at phase pi
    (tau0 = T/2) follows the mirror image of y's trajectory from phase 0, so it escapes at
    the same time or settles on the mirrored section points."""
    W = 0.8
    y = grid_starts(W, FIG18A, -2.0, 2.0, 4)
    mirror = rest_plane_starts(W, FIG18A, -y[:, 0], -y[:, 1], np.pi)
    np.testing.assert_allclose(mirror, -y, rtol=1e-14, atol=1e-14)
    a = run_starts(W, FIG18A, y, recurrence_tol=1e-10, max_periods=3000)
    b = run_starts(W, FIG18A, mirror, np.pi, recurrence_tol=1e-10, max_periods=3000)
    assert list(a.status) == list(b.status) and {"ok", "escaped"} <= set(a.status)
    esc = a.status == "escaped"
    # escape is seen at the end of a step: the times agree to a step (at most T / 8)
    assert np.max(np.abs(b.t_escape[esc] - a.t_escape[esc])) <= 2.0 * np.pi / W / 8.0
    assert np.max(scaled_distance(b.orbit[a.ok, 0], -a.orbit[a.ok, 0], W)) < 1e-6


def test_threads_1_and_2_give_bitwise_the_same_arrays():
    W = 0.8
    starts = grid_starts(W, FIG18A, -3.0, 3.0, 6, phase=0.3)
    a = run_starts(W, FIG18A, starts, 0.3, threads=1)
    b = run_starts(W, FIG18A, starts, 0.3, threads=2)
    for name in ("section", "orbit", "t_escape", "t_settled", "steps", "period", "periods"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert list(a.status) == list(b.status)


def test_period_2_attractor_between_the_period_doublings():
    """At X0 = 1.5 shooting's asymmetric branch (from the pitchfork near Omega = 0.926)
    doubles its period near 0.872; the period-2 branch switched onto there is stable near
    0.869 (zener.periodic.switch).  A start near it settles with period 2, one of its two
    section points the branch's y0, the other distinct."""
    p = FIG18A.replace(X0=1.5)
    b = zener.periodic.continuation(p, (0.3, 1.2))
    pitch = int(np.flatnonzero(b.special.kind == "pitchfork")[-1])
    asym = zener.periodic.switch(b, pitch)
    pd = int(np.flatnonzero(asym.special.kind == "period_doubling")[0])
    two = zener.periodic.switch(asym, pd, Omega_range=(0.855, 0.88))
    stable = np.flatnonzero(two.stable)
    if stable.size == 0:
        pytest.fail("no stable period-2 orbit on the switched branch")
    j = stable[np.argmin(np.abs(two.multipliers[stable]).max(axis=1))]
    W, y0 = float(two.Omega[j]), two.y0[j]
    r = run_starts(W, p, [y0 * (1.0 + 1e-3)], recurrence_tol=1e-11, max_periods=3000)
    assert r.status[0] == "ok" and r.period[0] == 2
    d = scaled_distance(r.orbit[0, :2], y0, W)
    assert d.min() < 1e-6 and d.max() > 1e-2
    assert np.all(np.isnan(r.orbit[0, 2:]))


def test_budgets_give_unsettled_and_max_steps_never_a_hang():
    W = 0.65
    starts = rest_plane_starts(W, FIG18A, [0.3, 0.6], 0.0)
    r = run_starts(W, FIG18A, starts, max_periods=2)
    assert np.all(r.status == "unsettled") and np.all(r.periods == 2)
    assert np.all(np.isfinite(r.section)) and np.all(np.isnan(r.orbit))
    r = run_starts(W, FIG18A, starts, max_steps=5)
    assert np.all(r.status == "max_steps") and np.all(r.steps == 5)


def test_cancel_stops_endless_work_with_cancelled_statuses():
    """Starts that would run for ever (no recurrence can meet the tolerance, budgets
    unbounded) stop once the cancel event is set: within a step, the rest cancelled."""
    W = 0.8
    starts = grid_starts(W, FIG18A, -1.0, 1.0, 4)
    later = threading.Event()
    many = np.repeat(starts, 200, axis=0)
    timer = threading.Timer(0.2, later.set)
    timer.start()
    r = run_starts(
        W, FIG18A, many, cancel=later, confirm=10**6, max_periods=10**9, max_steps=10**9, threads=2
    )
    timer.cancel()
    assert np.any(r.status == "cancelled") and not np.any(r.ok)
    assert set(r.status) <= {"cancelled", "escaped"}


def test_empty_starts_give_empty_results():
    r = run_starts(0.8, FIG18A, np.empty((0, 3)))
    assert len(r) == 0 and r.orbit.shape == (0, ensemble.MAX_PERIOD, 3)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(starts=[[0.0, 0.0]]), "starts"),
        (dict(starts=[0.0, 0.0, 1.0]), "starts"),
        (dict(starts=[[0.0, np.nan, 1.0]]), "starts"),
        (dict(starts=[[0.0, np.inf, 1.0]]), "starts"),
        (dict(phase=np.inf), "phase"),
        (dict(Omega=0.0), "Omega"),
        (dict(max_periods=0), "max_periods"),
        (dict(max_period=0), "max_period"),
        (dict(max_period=ensemble.PERIOD_MAX + 1), "max_period"),
        (dict(recurrence_tol=0.0), "recurrence_tol"),
        (dict(recurrence_tol=1.0), "recurrence_tol"),
        (dict(confirm=0), "confirm"),
        (dict(max_steps=0), "max_steps"),
        (dict(method="rkf45"), "method"),
        (dict(rtol=1.0), "rtol"),
        (dict(threads=0), "threads"),
        (dict(escape_factor=1.0), "escape_factor"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = dict(Omega=0.8, p=FIG18A, starts=[[0.0, 0.0, 0.64]])
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        run_starts(**args)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(x=np.nan), "x"),
        (dict(v=[0.0, np.inf]), "v"),
        (dict(x=[1.0, 2.0], v=[1.0, 2.0, 3.0]), "broadcast"),
        (dict(phase=np.nan), "phase"),
        (dict(Omega=-1.0), "Omega"),
    ],
)
def test_rest_plane_bad_input_names_the_parameter(kwargs, name):
    args = dict(Omega=0.8, p=FIG18A, x=0.0, v=0.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        rest_plane_starts(**args)
