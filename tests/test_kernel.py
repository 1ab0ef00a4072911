"""The native kernel (csrc/kernel.c): method="dop853" in the sweeps and simulate is the
project's own stepping loop with eq. 18 inlined, not GSL's evolve and control.  Its
results against a tight rk8pd reference, its tolerance proportionality, its thread
independence and its statuses (escape, the step budget) are those of any stepper."""

import functools

import numpy as np
import pytest

import zener
from zener._solvers import binding

PAPER_SOFT = zener.Params(3.0, 0.1, -0.1)  # Fig. 18 (a)
PAPER_HARD = zener.Params(3.0, 0.1, 0.01)  # Fig. 18 (b)
T_END = 200.0


@functools.cache
def rk8pd_X(params, Omega, t_end=T_END):
    r = zener.sweep([Omega], params, t_end=t_end, method="rk8pd", rtol=1e-12, atol=1e-15)
    assert r.ok.all(), r.status
    return r.X[0]


@pytest.mark.parametrize(
    "params, Omega",
    [(PAPER_SOFT, 0.5), (PAPER_SOFT, 1.5), (PAPER_SOFT, 4.0), (PAPER_HARD, 0.7), (PAPER_HARD, 2.0)],
)
def test_native_dop853_agrees_with_rk8pd_on_fig18_points_to_1e9(params, Omega):
    """At rtol 1e-12 the native kernel's window peak is the tight rk8pd one to 1e-9."""
    r = zener.sweep([Omega], params, t_end=T_END, method="dop853", rtol=1e-12, atol=1e-15)
    assert r.ok.all(), r.status
    assert abs(r.X[0] - rk8pd_X(params, Omega)) <= 1e-9 * rk8pd_X(params, Omega)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
@pytest.mark.parametrize("Omega", [0.3, 2.0, 10.0])
def test_native_dop853_error_is_within_100_rtol(Omega, rtol):
    """Tolerances mean what they say: the peak's error tracks the rtol asked for."""
    r = zener.sweep([Omega], PAPER_SOFT, t_end=T_END, method="dop853", rtol=rtol,
                    atol=1e-3 * rtol)
    assert r.ok.all(), r.status
    X_ref = rk8pd_X(PAPER_SOFT, Omega)
    assert abs(r.X[0] - X_ref) / X_ref <= 100.0 * rtol


def test_native_dop853_is_bitwise_the_same_for_any_thread_count():
    W = np.geomspace(0.3, 30, 11)
    a = zener.sweep(W, PAPER_SOFT, t_end=100.0, method="dop853", threads=1)
    b = zener.sweep(W, PAPER_SOFT, t_end=100.0, method="dop853", threads=2)
    for name in ("X", "Z", "X_h1", "beta_h1", "settling", "steps"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert list(a.status) == list(b.status)


def test_native_dop853_reports_the_softening_escape():
    """Near Omega = 0.9 the mass is thrown over the softening barrier: 'escaped', and
    the points beside it are as if it were absent."""
    full = zener.sweep([0.5, 0.9, 3.0], PAPER_SOFT, t_end=200.0, method="dop853")
    assert list(full.status) == ["ok", "escaped", "ok"]
    assert np.isnan(full.X[1]) and full.steps[1] > 0
    alone = zener.sweep([0.5, 3.0], PAPER_SOFT, t_end=200.0, method="dop853")
    assert full.X[[0, 2]].tobytes() == alone.X.tobytes()


def test_native_dop853_step_budget_is_a_status():
    r = zener.sweep([2.0], PAPER_SOFT, t_end=200.0, method="dop853", max_steps=100)
    assert r.status[0] == "max_steps" and r.steps[0] == 100


def test_native_dop853_simulate_agrees_with_its_sweep_and_ends_on_t_end():
    """simulate's summary is its sweep's (the same steps), and the last sample, at t_end
    itself, is filled: the kernel's last step ends on t_end."""
    t = np.linspace(0.0, 100.0, 11)
    s = zener.simulate(2.0, PAPER_SOFT, t_end=100.0, t=t, method="dop853")
    r = zener.sweep([2.0], PAPER_SOFT, t_end=100.0, method="dop853")
    assert s.X == r.X[0] and np.isfinite(s.x).all()
