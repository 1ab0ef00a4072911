"""Issue 11, C side, seen from Python: bounded work per step, cancellation within a
fraction of a second, and no "ok" without a measurement.

Each reproducer is the one of the issue as run on f537282; the slow ones run in a
child process with a timeout, so that a regression fails instead of hanging.
"""
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import zener
from zener import engine, periodic

PAPER = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
CANCEL_AFTER_S = 0.3
CANCEL_LATENCY_S = 0.5        # the bound on honouring the cancel flag
CHILD_TIMEOUT_S = 30.0        # f537282 took > 30 s and > 100 s on the two reproducers

# Omega = 1e8 with a first step of 0.42 (7e6 forcing periods), rk4: on f537282 each
# accepted step was split into ceil(16 h / T) pieces for the peak scan.
LONG_STEP = ("zener.sweep([1e8], zener.Params(1.35252, 0.230205, 0, 0.521055), t_end=8.4665, "
             "window=0.1696, method='rk4', rtol=1.23e-7, atol=1.38e-12, h0=0.4224, "
             "max_steps={max_steps}, y0=[-2.0527, -2.7060, 2.0666]{extra})")


def _in_child(expression: str) -> str:
    """The repr of ``expression``'s status array, evaluated in a fresh interpreter."""
    code = f"import zener\ntry:\n    print([str(s) for s in {expression}.status])\nexcept ValueError as e:\n" \
           f"    print('ValueError', e)\n"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=CHILD_TIMEOUT_S, check=True)
    return done.stdout.strip()


def test_a_step_many_forcing_periods_long_is_not_taken():
    """Steps are held to T / 8: the 8.5 time units need 1e9 steps, so the budget of
    20000 runs out at once (f537282: > 30 s, then "ok" from a made-up peak)."""
    start = time.perf_counter()
    out = _in_child(LONG_STEP.format(max_steps=20000, extra=""))
    assert out == "['max_steps']"
    assert time.perf_counter() - start < CHILD_TIMEOUT_S / 3


def test_absurd_tolerances_are_refused_before_any_work():
    """rtol = atol = 1e10 controls nothing (f537282: > 100 s at Omega = 1e6)."""
    out = _in_child("zener.sweep([1e6], zener.Params(3.0, 0.1, -0.1, 1.0), rtol=1e10, "
                    "atol=1e10, method='rk4', window=1.0)")
    assert out.startswith("ValueError") or out == "['bad_input']"


def _cancel_latency(call):
    """Seconds from setting the Event passed to ``call`` to its return, and its result."""
    cancel = threading.Event()
    set_at = []
    timer = threading.Timer(CANCEL_AFTER_S, lambda: (set_at.append(time.perf_counter()),
                                                     cancel.set()))
    timer.start()
    try:
        result = call(cancel)
    finally:
        timer.cancel()
    returned = time.perf_counter()
    assert set_at, "the call finished before the cancel: nothing measured"
    return returned - set_at[0], result


def test_sweep_cancel_is_honoured_within_half_a_second():
    """f537282 polled the flag every 1024 steps, each up to seconds long: set at 3 s,
    the long-step reproducer returned at 45.8 s with status "ok"."""
    p = zener.Params(1.35252, 0.230205, 0, 0.521055)
    latency, r = _cancel_latency(lambda cancel: zener.sweep(
        [1e8], p, t_end=8.4665, window=0.1696, method="rk4", rtol=1.23e-7, atol=1.38e-12,
        h0=0.4224, max_steps=10**12, y0=[-2.0527, -2.7060, 2.0666], cancel=cancel))
    assert r.status[0] == "cancelled" and np.isnan(r.X[0])
    assert latency < CANCEL_LATENCY_S


def test_shooting_cancel_stops_inside_the_period_map():
    """A period map of 1e6 steps (the most steps_per_period takes, the period's budget;
    the first guess's map alone takes seconds): f537282 looked at the flag only between
    points."""
    latency, o = _cancel_latency(lambda cancel: periodic.solve(
        [2.0], PAPER, steps_per_period=periodic.STEPS_PER_PERIOD_MAX, cancel=cancel))
    assert o.status[0] == "cancelled"
    assert latency < CANCEL_LATENCY_S


@pytest.mark.parametrize("window", [1e-17, 1e-16])
def test_a_window_too_short_to_measure_is_never_ok(window):
    """f537282: window 1e-17 of t_end 60 gave "ok" with X = Z = 0 and periods 0,
    1e-16 a settling of inf."""
    try:
        r = zener.sweep([2.0, 0.5], PAPER, window=window, t_end=60.0)
    except ValueError as e:
        assert "window" in str(e)
    else:
        assert list(r.status) == ["bad_input", "bad_input"] and np.isnan(r.X).all()


def test_shortest_window_taken_is_measured():
    r = zener.sweep([2.0, 0.5], PAPER, window=1e-12, t_end=60.0)
    assert r.ok.all() and np.all(r.X > 0) and np.all(np.isfinite(r.settling))


def test_amplitude_below_the_absolute_tolerance_is_unresolved_not_ok():
    """gamma = 0, Omega = 1000: eq. 6 gives |x|/X0 = 4.0e-6, 0.04 of atol = 1e-4;
    f537282 said "ok" with X = 1.2e-3, 305 times that."""
    assert "unresolved" in engine.STATUSES
    p = zener.Params(N=3.0, xi0=0.1, gamma=0.0, X0=1.0)
    r = zener.sweep([1000.0], p, rtol=1e-4, atol=1e-4)
    assert r.status[0] == "unresolved" and not r.ok[0] and np.isnan(r.X[0])
