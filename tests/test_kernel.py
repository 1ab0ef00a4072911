"""The native kernel (csrc/kernel.c): method="dop853" and "rodas5p" in the sweeps and
simulate are the project's own stepping loop with eq. 18 inlined, not GSL's evolve and
control.  Their results against tight references (rk8pd; bsimp on stiff points), their
tolerance proportionality, their thread independence and their statuses (escape, the
step budget) are those of any stepper."""

import functools

import numpy as np
import pytest

import zener
from zener._solvers import binding

PAPER_SOFT = zener.Params(3.0, 0.1, -0.1)  # Fig. 18 (a)
PAPER_HARD = zener.Params(3.0, 0.1, 0.01)  # Fig. 18 (b)
T_END = 200.0
NATIVE = [m for m, row in binding.STEPPERS.items() if row["native"]]


@functools.cache
def rk8pd_X(params, Omega, t_end=T_END):
    r = zener.sweep([Omega], params, t_end=t_end, method="rk8pd", rtol=1e-12, atol=1e-15)
    assert r.ok.all(), r.status
    return r.X[0]


@pytest.mark.parametrize(
    "params, Omega",
    [(PAPER_SOFT, 0.5), (PAPER_SOFT, 1.5), (PAPER_SOFT, 4.0), (PAPER_HARD, 0.7), (PAPER_HARD, 2.0)],
)
@pytest.mark.parametrize("method", NATIVE)
def test_native_method_agrees_with_rk8pd_on_fig18_points_to_1e9(params, Omega, method):
    """At rtol 1e-12 the native kernel's window peak is the tight rk8pd one to 1e-9."""
    r = zener.sweep([Omega], params, t_end=T_END, method=method, rtol=1e-12, atol=1e-15)
    assert r.ok.all(), r.status
    assert abs(r.X[0] - rk8pd_X(params, Omega)) <= 1e-9 * rk8pd_X(params, Omega)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
@pytest.mark.parametrize("Omega", [0.3, 2.0, 10.0])
@pytest.mark.parametrize("method", NATIVE)
def test_native_method_error_is_within_100_rtol(Omega, rtol, method):
    """Tolerances mean what they say: the peak's error tracks the rtol asked for."""
    r = zener.sweep([Omega], PAPER_SOFT, t_end=T_END, method=method, rtol=rtol,
                    atol=1e-3 * rtol)
    assert r.ok.all(), r.status
    X_ref = rk8pd_X(PAPER_SOFT, Omega)
    assert abs(r.X[0] - X_ref) / X_ref <= 100.0 * rtol


@pytest.mark.parametrize("method", NATIVE)
def test_native_method_is_bitwise_the_same_for_any_thread_count(method):
    W = np.geomspace(0.3, 30, 11)
    a = zener.sweep(W, PAPER_SOFT, t_end=100.0, method=method, threads=1)
    b = zener.sweep(W, PAPER_SOFT, t_end=100.0, method=method, threads=2)
    for name in ("X", "Z", "X_h1", "beta_h1", "settling", "steps"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert list(a.status) == list(b.status)


@pytest.mark.parametrize("method", NATIVE)
def test_native_method_reports_the_softening_escape(method):
    """Near Omega = 0.9 the mass is thrown over the softening barrier: 'escaped', and
    the points beside it are as if it were absent."""
    full = zener.sweep([0.5, 0.9, 3.0], PAPER_SOFT, t_end=200.0, method=method)
    assert list(full.status) == ["ok", "escaped", "ok"]
    assert np.isnan(full.X[1]) and full.steps[1] > 0
    alone = zener.sweep([0.5, 3.0], PAPER_SOFT, t_end=200.0, method=method)
    assert full.X[[0, 2]].tobytes() == alone.X.tobytes()


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("method", [*NATIVE, "auto"])
def test_sweep_points_stepped_in_lockstep_are_bitwise_their_one_point_sweeps(method, threads):
    """A sweep thread steps four points in lockstep (csrc/integrate.c, zener_sweep_lanes):
    each point, whichever lane and neighbours it had, is bitwise the point swept alone
    (one lane), its status its own; seven points leave lanes idle at the end, and the
    escape at 0.9 frees its lane mid-sweep."""
    W = [0.5, 0.9, 1.3, 2.0, 3.0, 7.0, 20.0]
    full = zener.sweep(W, PAPER_SOFT, t_end=200.0, method=method, threads=threads)
    assert list(full.status) == ["ok", "escaped", "ok", "ok", "ok", "ok", "ok"]
    for i, Omega in enumerate(W):
        alone = zener.sweep([Omega], PAPER_SOFT, t_end=200.0, method=method)
        assert full.status[i] == alone.status[0]
        for name in ("X", "Z", "X_h1", "beta_h1", "settling", "steps"):
            assert getattr(full, name)[i].tobytes() == getattr(alone, name)[0].tobytes(), (
                Omega,
                name,
            )


@pytest.mark.parametrize("method", NATIVE)
def test_native_method_step_budget_is_a_status(method):
    r = zener.sweep([2.0], PAPER_SOFT, t_end=200.0, method=method, max_steps=100)
    assert r.status[0] == "max_steps" and r.steps[0] == 100


@pytest.mark.parametrize("method", NATIVE)
def test_native_method_simulate_agrees_with_its_sweep_and_ends_on_t_end(method):
    """simulate's summary is its sweep's (the same steps), and the last sample, at t_end
    itself, is filled: the kernel's last step ends on t_end."""
    t = np.linspace(0.0, 100.0, 11)
    s = zener.simulate(2.0, PAPER_SOFT, t_end=100.0, t=t, method=method)
    r = zener.sweep([2.0], PAPER_SOFT, t_end=100.0, method=method)
    assert s.X == r.X[0] and np.isfinite(s.x).all()


@pytest.mark.parametrize("xi0, Omega", [(1e-3, 3.0), (1e-4, 3.0), (1e-4, 0.3)])
def test_rodas5p_agrees_with_the_stiff_reference(xi0, Omega):
    """alpha = 1500 and 15000: Rodas5P at rtol 1e-10 gives bsimp's tight window peak
    (rtol 1e-12) to 1e-7."""
    p = PAPER_SOFT.replace(xi0=xi0)
    ref = zener.sweep([Omega], p, t_end=T_END, method="bsimp", rtol=1e-12, atol=1e-15)
    r = zener.sweep([Omega], p, t_end=T_END, method="rodas5p", rtol=1e-10, atol=1e-13)
    assert ref.ok.all() and r.ok.all(), (ref.status, r.status)
    assert abs(r.X[0] / ref.X[0] - 1.0) <= 1e-7


def test_rodas5p_steps_are_not_held_by_the_stiff_mode():
    """alpha = 15000: an explicit stepper's step is held to a few 1 / alpha whatever the
    tolerance (dop853: some 4.7e5 steps over 200 units); the L-stable Rodas5P's is not
    (under 2e4 at the same rtol, 1e-6)."""
    p = PAPER_SOFT.replace(xi0=1e-4)
    rodas = zener.sweep([3.0], p, t_end=T_END, method="rodas5p", rtol=1e-6, atol=1e-9)
    explicit = zener.sweep([3.0], p, t_end=T_END, method="dop853", rtol=1e-6, atol=1e-9)
    assert rodas.ok.all() and explicit.ok.all()
    assert rodas.steps[0] * 20 < explicit.steps[0]
