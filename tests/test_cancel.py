"""Ctrl-C stops every long-running entry point within a second (DESIGN.md, "Bounded work:
cancellation is honoured within a fraction of a second").

Each case runs in a child Python on inputs that keep it busy for several seconds (many
points, long integrations, H = 63); the child prints "started" just before the call, is
sent SIGINT half a second later, and must be gone, with a KeyboardInterrupt, within
CANCEL_BOUND_S of the signal.  The bound is the documented contract, not a speed
measurement: an uncancellable call runs on for seconds to minutes.
"""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

from zener import Params, hb

#: The contract: the child is gone this long after SIGINT.
CANCEL_BOUND_S = 1.0
#: SIGINT this long after the child says it has started the call.
RUNNING_S = 0.5

P = "Params(3.0, 0.1, -0.1)"
STIFF = "Params(5600, 0.036, -0.02, 0.008)"  # H = 63 balance: seconds per orbit
CASES = {
    "sweep": "zener.sweep(np.linspace(0.5, 2.0, 64), P, t_end=20000.0, threads=2)",
    "sweep (native dop853)": "zener.sweep(np.linspace(0.5, 2.0, 64), P, t_end=50000.0, "
    "threads=2, method='dop853')",
    "periodic.solve": "periodic.solve(np.linspace(0.3, 3.0, 40), P, steps_per_period=100000)",
    "periodic.continuation": "periodic.continuation(P, (0.1, 100.0), steps_per_period=20000)",
    "hb.solve": f"hb.solve(np.full(4, 0.0045), {STIFF}, H=63)",
    "hb.continuation": f"hb.continuation({STIFF}, (0.003, 0.1), H=63)",
    "design.fold_curve": "design.fold_curve(P, 'xi0', q_range=(0.01, 0.2), "
    "Omega_range=(0.1, 10.0), H=61, ds_max=0.02)",  # 61: the largest odd H of a fold curve
    "design.jump_free": "design.jump_free(P, 'xi0', H=61)",
    "design.optimum_damping": "design.optimum_damping(P, H=63)",
    "grid": "zener.grid(np.linspace(0.5, 2.0, 32), [3.0], [0.1, 0.2], gamma=-0.1, "
    "t_end=20000.0, threads=2)",
}


def _child(call: str) -> str:
    return textwrap.dedent(f"""
        import numpy as np
        import zener
        from zener import Params, design, hb, periodic
        P = {P}
        print("started", flush=True)
        {call}
        print("finished", flush=True)
    """)


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
@pytest.mark.parametrize("name", list(CASES))
def test_ctrl_c_stops_the_long_call_within_a_second(name):
    child = subprocess.Popen(
        [sys.executable, "-c", _child(CASES[name])],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "started", child.stderr.read()
        time.sleep(RUNNING_S)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        try:
            child.wait(timeout=CANCEL_BOUND_S)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{name} still running {CANCEL_BOUND_S} s after SIGINT")
        late = time.monotonic() - sent
        out, err = child.communicate()
        assert "finished" not in out, f"{name} ended before the signal: make it slower"
        assert "KeyboardInterrupt" in err, err
        assert late <= CANCEL_BOUND_S
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()


def test_the_cancel_event_stops_harmonic_balance_leaving_points_cancelled():
    """hb.solve took no cancel (nor ran through the runner that watches it)."""
    cancel = threading.Event()
    timer = threading.Timer(0.3, cancel.set)
    timer.start()
    try:
        r = hb.solve(np.full(4, 0.0045), Params(5600, 0.036, -0.02, 0.008), H=63, cancel=cancel)
    finally:
        timer.cancel()
    assert r.status[-1] == "cancelled" and np.isnan(r.X[-1])
