"""The C engine through its Python face: physics checks that can fail, statuses, input checks."""
import signal
import subprocess
import sys
import os
import threading
import time

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import zener
from zener import engine
from zener._solvers import binding

PAPER_SOFT = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


def eq6_magnitude(Omega, N, xi0):
    """|T| of eq. 6, written out independently of zener.linear."""
    a = N / (2 * xi0)
    num = Omega**2 * (N + 1) ** 2 + a**2
    den = a**2 * (1 - Omega**2) ** 2 + Omega**2 * (N + 1 - Omega**2) ** 2
    return np.sqrt(num / den)


def eq5_phase(Omega, N, xi0):
    a = N / (2 * xi0)
    return np.angle((1j * Omega * (N + 1) + a) / (a * (1 - Omega**2) + 1j * Omega * (N + 1 - Omega**2)))


@pytest.mark.parametrize("xi0", [0.1, 0.5])
def test_linear_case_matches_eq6(xi0):
    """gamma = 0: the steady-state peak of x is exactly |T| of eq. 6 (and the first
    harmonic carries the phase of eq. 5), from 0.2 to 50."""
    W = np.geomspace(0.2, 50, 12)
    r = zener.sweep(W, zener.Params(N=3.0, xi0=xi0, gamma=0.0, X0=1.0))
    assert r.ok.all(), r.status
    T = eq6_magnitude(W, 3.0, xi0)
    np.testing.assert_allclose(r.X, T, rtol=1e-5)
    np.testing.assert_allclose(r.X_h1, T, rtol=1e-5)
    np.testing.assert_allclose(np.cos(r.beta_h1 - eq5_phase(W, 3.0, xi0)), 1.0, atol=1e-9)


def test_linear_amplitude_scales_with_X0():
    """gamma = 0: X/X0 does not depend on X0."""
    W = [0.5, 3.0]
    a = zener.sweep(W, zener.Params(N=3.0, xi0=0.3, X0=1.0))
    b = zener.sweep(W, zener.Params(N=3.0, xi0=0.3, X0=250.0))
    np.testing.assert_allclose(a.X, b.X, rtol=1e-7)


def test_peak_comes_from_the_continuous_solution():
    """With a high-order stepper taking few steps per period, the peak of the
    accepted step points alone understates |T| by percent; the interpolated
    peak still matches eq. 6."""
    W = np.array([3.0, 12.0, 30.0])
    p = zener.Params(N=3.0, xi0=0.2, gamma=0.0)
    r = zener.sweep(W, p, method="rk8pd", rtol=1e-9, atol=1e-12)
    steps_per_period = r.steps / (r.settings["t_end"] * W / (2 * np.pi))
    assert steps_per_period.max() < 40  # coarse steps, so the check below means something
    np.testing.assert_allclose(r.X, eq6_magnitude(W, 3.0, 0.2), rtol=1e-6)


def two_dof_rhs(N, xi0, gamma, X0, Omega):
    """Eqs. 11-12 in nondimensional time, state (z, z', z1): separately written."""
    a = N / (2 * xi0)

    def f(t, y):
        z, v, z1 = y
        return [v, -z - gamma * z**3 - N * z1 + X0 * Omega**2 * np.cos(Omega * t), v - a * z1]
    return f


@pytest.mark.parametrize("p, Omega", [(PAPER_SOFT, 2.2), (zener.Params(3.0, 0.3, 0.05, 2.0), 1.4)])
def test_eq18_matches_two_first_order_equations_11_12(p, Omega):
    """The third-order eq. 18 and the two-DOF eqs. 11-12 (integrated separately by
    SciPy from the same rest state) give the same nonlinear trajectory and steady state."""
    t_end = 120.0
    t = np.linspace(0.0, t_end, 4001)
    ref = solve_ivp(two_dof_rhs(p.N, p.xi0, p.gamma, p.X0, Omega), (0, t_end), [0, 0, 0],
                    method="DOP853", rtol=1e-11, atol=1e-13, t_eval=t, dense_output=True)
    ts = zener.simulate(Omega, p, t_end=t_end, t=t, rtol=1e-10, atol=1e-12)
    assert ts.status == "ok"
    scale = np.abs(ref.y[0]).max()
    np.testing.assert_allclose(ts.z, ref.y[0], atol=1e-7 * scale)
    np.testing.assert_allclose(ts.x1 - ts.x0, ref.y[2], atol=1e-6 * scale)
    z_window = ref.sol(np.linspace(0.75 * t_end, t_end, 40001))[0]  # ~2000 samples a period
    r = zener.sweep([Omega], p, t_end=t_end, window=0.25, rtol=1e-10, atol=1e-12)
    assert r.Z[0] == pytest.approx(np.abs(z_window).max() / p.X0, rel=1e-5)


def test_softening_escape_is_reported_and_the_rest_of_the_sweep_is_unaffected():
    """Paper parameters, gamma = -0.1: near Omega = 0.9 the mass is thrown over the
    softening barrier.  That point is 'escaped'; the others are as if it were absent."""
    full = zener.sweep([0.5, 0.9, 3.0], PAPER_SOFT, t_end=200.0)
    assert list(full.status) == ["ok", "escaped", "ok"]
    assert np.isnan(full.X[1]) and full.steps[1] > 0
    alone = zener.sweep([0.5, 3.0], PAPER_SOFT, t_end=200.0)
    assert full.X[[0, 2]].tobytes() == alone.X.tobytes()
    # really escaped: a bound 50 times further out is passed as well
    assert zener.sweep([0.9], PAPER_SOFT, t_end=200.0, escape_factor=100.0).status[0] == "escaped"


def test_thread_count_does_not_change_a_bit():
    W = np.geomspace(0.3, 30, 11)
    a = zener.sweep(W, PAPER_SOFT, t_end=100.0, threads=1)
    b = zener.sweep(W, PAPER_SOFT, t_end=100.0, threads=2)
    for name in ("X", "Z", "X_h1", "beta_h1", "settling", "steps"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert list(a.status) == list(b.status)


def test_simulate_agrees_with_sweep_and_starts_at_rest():
    ts = zener.simulate(2.5, PAPER_SOFT, t_end=100.0)
    r = zener.sweep([2.5], PAPER_SOFT, t_end=100.0)
    assert ts.X == r.X[0] and ts.Z == r.Z[0] and ts.steps == r.steps[0]
    assert ts.x[0] == PAPER_SOFT.X0 and ts.z[0] == 0.0 and ts.x1[0] == pytest.approx(PAPER_SOFT.X0)
    np.testing.assert_allclose(ts.x - ts.z, ts.x0, atol=1e-12)
    window = ts.t >= 90.0
    assert np.abs(ts.x[window]).max() <= ts.X * (1 + 1e-12)
    assert np.abs(ts.x[window]).max() == pytest.approx(ts.X, rel=2e-3)  # 64 samples per period


def test_absolute_coordinates_avoid_the_cancellation_of_eq18():
    """Above resonance x = z + x0 is a small difference of numbers near X0: eq. 18's
    own state loses those digits, the absolute state does not (checked against eq. 6)."""
    W = np.array([50.0, 100.0])
    p = zener.Params(N=3.0, xi0=0.1)
    T = eq6_magnitude(W, 3.0, 0.1)
    err_abs = np.abs(zener.sweep(W, p, coordinates="absolute").X / T - 1).max()
    err_rel = np.abs(zener.sweep(W, p, coordinates="relative").X / T - 1).max()
    assert err_abs < 1e-5
    assert err_rel > 30 * err_abs


def test_window_bookkeeping():
    """periods = t_end window Omega / (2 pi); no first harmonic when the window
    holds less than one period (the paper's setup at Omega = 0.1)."""
    r = zener.sweep([0.1, 1.0], zener.Params(N=3.0, xi0=0.3))
    np.testing.assert_allclose(r.periods, 60.0 * np.array([0.1, 1.0]) / (2 * np.pi))
    assert np.isnan(r.X_h1[0]) and np.isfinite(r.X_h1[1])
    assert r.ok.all() and r.settling[1] < 1e-6


def test_step_budget_is_a_status():
    r = zener.sweep([1.0, 2.0], PAPER_SOFT, max_steps=50)
    assert list(r.status) == ["max_steps", "max_steps"] and (r.steps == 50).all()
    assert np.isnan(r.X).all() and not r.ok.any()


def test_cancel_from_another_thread_returns_promptly():
    """A sweep of several seconds, cancelled after 0.3 s, returns within 0.5 s of
    the cancel; unfinished points say 'cancelled'."""
    cancel = threading.Event()
    W = np.full(16, 80.0)
    timer = threading.Timer(0.3, cancel.set)
    timer.start()
    start = time.perf_counter()
    r = zener.sweep(W, PAPER_SOFT, t_end=6000.0, threads=2, cancel=cancel)
    elapsed = time.perf_counter() - start
    timer.join()
    assert elapsed < 0.3 + 0.5 + 0.5  # cancel + promise + slack for a loaded machine
    assert (r.status == "cancelled").any()
    assert set(r.status) <= {"ok", "cancelled"}


def test_to_csv_round_trip(tmp_path):
    r = zener.sweep([0.5, 0.9, 4.0], PAPER_SOFT, t_end=100.0)
    path = tmp_path / "s.csv"
    r.to_csv(path)
    text = path.read_text()
    assert "gamma=-0.1" in text and "method='rkf45'" in text
    rows = [line for line in text.splitlines() if not line.startswith("#")]
    data = np.genfromtxt(rows, delimiter=",", names=True, dtype=None, encoding="utf-8")
    np.testing.assert_array_equal(data["Omega"], r.Omega)
    np.testing.assert_array_equal(data["X"], r.X)
    assert list(data["status"]) == list(r.status)
    assert not (tmp_path / "s.csv.part").exists()


BAD_SWEEP_ARGS = [
    ({"Omega": [1.0, -2.0]}, "Omega"),
    ({"Omega": [1.0, np.nan]}, "Omega"),
    ({"Omega": []}, "Omega"),
    ({"Omega": [[1.0]]}, "Omega"),
    ({"t_end": 0.0}, "t_end"),
    ({"t_end": np.inf}, "t_end"),
    ({"window": 0.0}, "window"),
    ({"window": 1.5}, "window"),
    ({"rtol": 0.0}, "rtol"),
    ({"atol": -1e-9}, "atol"),
    ({"method": "euler"}, "method"),
    ({"h0": -1.0}, "h0"),
    ({"max_steps": 0}, "max_steps"),
    ({"threads": 0}, "threads"),
    ({"coordinates": "polar"}, "coordinates"),
    ({"y0": [0.0, 1.0]}, "y0"),
    ({"escape_factor": 1.0}, "escape_factor"),
]


@pytest.mark.parametrize("change, name", BAD_SWEEP_ARGS)
def test_bad_sweep_input_is_a_value_error_naming_it(change, name):
    kwargs = {"Omega": [1.0], "p": PAPER_SOFT, **change}
    with pytest.raises(ValueError, match=name):
        zener.sweep(**kwargs)


@pytest.mark.parametrize("field, value", [("N", 0.0), ("N", -1.0), ("xi0", 0.0), ("xi0", np.nan),
                                          ("gamma", np.inf), ("X0", 0.0), ("X0", "one")])
def test_bad_params_are_a_value_error_naming_them(field, value):
    kwargs = {"N": 3.0, "xi0": 0.1, "gamma": -0.1, "X0": 1.0, field: value}
    with pytest.raises(ValueError, match=field):
        zener.Params(**kwargs)


def test_params_are_frozen_and_derive_alpha():
    p = zener.Params(N=3, xi0=0.1)
    assert p.alpha == pytest.approx(15.0)
    with pytest.raises(AttributeError):
        p.N = 4.0
    with pytest.raises(ValueError, match="xi0"):
        p.replace(xi0=-1)


def test_simulate_rejects_bad_sample_times():
    with pytest.raises(ValueError, match="t must"):
        zener.simulate(1.0, PAPER_SOFT, t_end=10.0, t=[0.0, 11.0])
    with pytest.raises(ValueError, match="Omega"):
        zener.simulate(0.0, PAPER_SOFT)


def test_statuses_are_named_as_documented():
    assert engine.STATUSES[:6] == ("ok", "escaped", "max_steps", "failed", "bad_input", "cancelled")


def test_up_and_down_sweeps_differ_in_the_fold_region_only():
    """Softening, no escape (X0 = 0.8): a slow sweep up and one down land on different
    branches inside the hysteresis region and agree outside it."""
    p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=0.8)
    W = np.linspace(0.5, 1.3, 33)
    up = zener.sweep(W, p, direction="up", t_end=200.0)
    down = zener.sweep(W, p, direction="down", t_end=200.0)
    assert up.ok.all() and down.ok.all()
    differ = np.abs(up.X / down.X - 1) > 0.05
    assert differ.any() and np.all((W[differ] > 0.65) & (W[differ] < 0.8))
    outside = (W < 0.6) | (W > 1.0)
    np.testing.assert_allclose(up.X[outside], down.X[outside], rtol=1e-6)
    # results come back in the caller's order, whatever the sweep order
    shuffled = zener.sweep(W[::-1], p, direction="up", t_end=200.0)
    assert shuffled.X[::-1].tobytes() == up.X.tobytes()


def test_continued_state_is_the_same_in_both_coordinates():
    """Going on from the previous frequency carries the mass state (x, x', spring
    forces); in eq. 18's coordinates z' and z'' change with the base motion."""
    p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=0.8)
    W = np.linspace(0.6, 0.9, 7)
    a = zener.sweep(W, p, direction="down", t_end=100.0)
    b = zener.sweep(W, p, direction="down", t_end=100.0, coordinates="relative")
    np.testing.assert_allclose(a.X, b.X, rtol=1e-7)


def test_early_steady_state_agrees_with_the_fixed_window():
    """settle=tol stops each point once its estimated distance from the steady state
    is below tol; the peak then agrees with the paper setup's to about tol."""
    W = np.geomspace(0.3, 60, 9)
    p = zener.Params(N=3.0, xi0=0.1, gamma=0.01)
    fixed = zener.sweep(W, p)
    early = zener.sweep(W, p, settle=1e-6)
    assert early.ok.all() and np.all(early.t_settled < 600.0)
    assert np.isnan(fixed.t_settled).all()
    np.testing.assert_allclose(early.X, fixed.X, rtol=1e-5)
    assert early.steps.sum() < 0.6 * fixed.steps.sum()
    np.testing.assert_allclose(early.periods, 4.0)


@pytest.mark.parametrize("change, name", [({"direction": "sideways"}, "direction"),
                                          ({"settle": 0.0}, "settle")])
def test_bad_sweep_mode_is_a_value_error(change, name):
    with pytest.raises(ValueError, match=name):
        zener.sweep([1.0], PAPER_SOFT, **change)


def test_default_tolerances_keep_the_small_isolated_amplitude_accurate():
    """gamma != 0 far above resonance (|x| ~ 4e-4 X0): the default atol (units of X0)
    must not let truncation error, rectified by the cubic term, offset x.  Against a
    converged rk8pd run the default peak X holds to 1e-6 (it was 5.3e-6 with atol 1e-10)."""
    W = [60.0, 100.0]
    ref = zener.sweep(W, PAPER_SOFT, method="rk8pd", rtol=1e-12, atol=1e-14)
    r = zener.sweep(W, PAPER_SOFT)
    np.testing.assert_allclose(r.X, ref.X, rtol=1e-6)


# Fig. 18(a) grid: peaks recorded (as float.hex) with the code before the consolidation of
# issue 10, on one machine; compared with a tolerance, never bitwise (another CPU's libm differs).
FIG18_GRID = np.geomspace(0.1, 100.0, 200)
SWEEP_X = {0: "0x1.0295a10784788p+0", 75: "0x1.96d63bbd1231cp-1", 90: "0x1.fcd39a196c707p-3",
           100: "0x1.091a53152858ep-3", 120: "0x1.68113c5bb4f34p-5"}


def test_sweep_matches_the_recorded_values_to_rounding():
    """Since the forcing is evaluated by zener_forcing (one sincos per reference time,
    model.h) the right-hand side differs from cos/sin per stage at the rounding level:
    the peaks move by at most 1e-11 relative (rtol is 1e-8), the escaped point stays."""
    r = zener.sweep(FIG18_GRID[list(SWEEP_X)], PAPER_SOFT)
    recorded = np.array([float.fromhex(x) for x in SWEEP_X.values()])
    np.testing.assert_allclose(r.X, recorded, rtol=5e-11)
    assert zener.sweep(FIG18_GRID[[60]], PAPER_SOFT).status[0] == "escaped"


# ---- issue 11: hardening of the Python boundary -------------------------------------------

CHILD_SWEEP = """
import signal, sys, threading, time
import numpy as np
import zener
p = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
print("ready", flush=True)
try:
    try:
        zener.sweep(np.full(8, 80.0), p, t_end=1e7, threads=2)
        print("finished uninterrupted", flush=True)
        sys.exit(3)
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
except KeyboardInterrupt:   # the second Ctrl-C landed in the first handler
    signal.signal(signal.SIGINT, signal.SIG_IGN)
alive = [t.name for t in threading.enumerate() if t.name.startswith("zener-")]
cpu = time.process_time(); time.sleep(0.3); cpu = time.process_time() - cpu
print(f"alive={alive} cpu={cpu:.3f}", flush=True)
"""


def test_ctrl_c_twice_returns_only_after_the_c_worker_has_stopped():
    """Issue 11 item 3: a child runs a long sweep and gets SIGINT twice.  The
    KeyboardInterrupt reaches the caller only once the worker thread is gone
    (on f537282, Python 3.11's interrupted join marked the worker stopped, the
    second join returned at once and the C core went on), no core stays busy
    after it, and the process exits within a few seconds."""
    child = subprocess.Popen([sys.executable, "-c", CHILD_SWEEP], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True,
                             # a background job inherits SIGINT ignored: restore the default
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(0.5)                       # well inside the C sweep
        child.send_signal(signal.SIGINT)
        time.sleep(0.01)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=5)
    finally:
        child.kill()
    assert child.returncode == 0, err
    assert "alive=[]" in out, out
    assert float(out.split("cpu=")[1]) < 0.1, out   # nothing left integrating


def test_runner_waits_for_a_slow_worker_whatever_interrupts_arrive():
    """The runner's contract, with a worker that takes 1.2 s to honour cancel:
    interrupts at 0.2 s and 0.4 s (real SIGINTs to the main thread) make the
    runner set cancel at once, wait for the worker's end, then raise the first
    KeyboardInterrupt; no worker thread is left."""
    seen = {}

    def slow(ctl):
        end = time.monotonic() + 1.2
        while time.monotonic() < end:
            time.sleep(0.01)
        seen["cancel"] = ctl.cancel
        return 0

    main = threading.main_thread().ident
    kicks = [threading.Timer(t, signal.pthread_kill, (main, signal.SIGINT)) for t in (0.2, 0.4)]
    raised = []
    start = time.monotonic()
    for k in kicks:
        k.start()
    try:
        try:
            binding.run(slow, 1, False, None, "slow")
        except KeyboardInterrupt:
            raised.append(time.monotonic() - start)
            alive = [t for t in threading.enumerate() if t.name == "zener-slow"]
        for k in kicks:
            k.join()
    except KeyboardInterrupt:   # a runner that returned early meets the second one here
        raised.append("late")
    time.sleep(0.05)
    assert len(raised) == 1 and raised[0] >= 1.2, raised
    assert seen["cancel"] == 1
    assert alive == []


def test_c_calls_reuse_one_idle_worker_thread():
    """binding.run hands each C call to a kept worker (starting a thread cost some 50 us of
    a one-point sweep's 250): fifty calls in a row leave one idle worker, named as such,
    and none named as running; a call runs in a worker, not in the caller's thread."""
    def idle():
        return [t for t in threading.enumerate() if t.name == binding.IDLE_WORKER]

    where = []
    binding.run(lambda ctl: where.append(threading.current_thread().name) or 0, 1, False, None,
                "probe")
    before = len(idle())
    for _ in range(50):
        zener.sweep([2.0], PAPER_SOFT, t_end=1.0, threads=1)
    assert where == ["zener-probe"]
    assert len(idle()) == before >= 1
    assert not [t for t in threading.enumerate() if t.name.startswith("zener-")]


def test_a_forked_child_runs_sweeps_without_the_parents_workers():
    """A worker thread does not survive fork: the child starts its own."""
    zener.sweep([2.0], PAPER_SOFT, t_end=1.0, threads=1)  # the parent has an idle worker
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: one sweep, its status through the pipe, then out
        try:
            status = zener.sweep([2.0], PAPER_SOFT, t_end=1.0, threads=1).status[0]
            os.write(write, str(status).encode())
        finally:
            os._exit(0)
    os.close(write)
    _, code = os.waitpid(pid, 0)
    with os.fdopen(read) as f:
        assert f.read() == "ok" and code == 0


def test_an_exception_in_the_worker_is_raised_as_itself():
    """Issue 11 item 4: the worker's failure surfaces as that exception (it was KeyError 'rc')."""
    def broken(ctl):
        raise OverflowError("from the worker")
    with pytest.raises(OverflowError, match="from the worker"):
        binding.run(broken, 1, False, None, "broken")


@pytest.mark.parametrize("change, name", [
    ({"threads": 2**31}, "threads"),
    ({"threads": 10**30}, "threads"),
    ({"max_steps": 2**63}, "max_steps"),
    ({"max_steps": -(2**70)}, "max_steps"),
    ({"max_steps": 1e6}, "max_steps"),
    ({"max_steps": True}, "max_steps"),
])
def test_integers_beyond_their_c_type_are_a_value_error_naming_them(change, name):
    """Issue 11 item 4: threads (C int) and max_steps (C long) are range-checked
    at the boundary, with the range in the message (was a crash in the worker
    thread, KeyError 'rc', or OverflowError)."""
    with pytest.raises(ValueError, match=name) as e:
        zener.sweep([1.0], PAPER_SOFT, t_end=1.0, **change)
    value = change[name]
    if type(value) is int and value > 0:   # too large: the message gives the C type's bound
        top = binding.C_INT_MAX if name == "threads" else binding.C_LONG_MAX
        assert str(top) in str(e.value)


@pytest.mark.parametrize("Omega", [np.array([1 + 2j]), np.complex128(1.0), [1.0, 2 + 0j], "2",
                                   ["2"], b"2", True, [True, 2.0], np.array([True]),
                                   [1.0, None], np.array(["1.0"])])
def test_sweep_rejects_non_real_frequencies(Omega):
    """Issue 11 item 5: complex input was run at its real part (Omega = 1 for
    1+2j), strings and bools were numbers; each is now a ValueError naming Omega."""
    with pytest.raises(ValueError, match="Omega"):
        zener.sweep(Omega, PAPER_SOFT, t_end=1.0)


@pytest.mark.parametrize("change, name", [({"rtol": "1e-6"}, "rtol"), ({"t_end": 1 + 0j}, "t_end"),
                                          ({"h0": True}, "h0"), ({"y0": [0, 0, 1j]}, "y0"),
                                          ({"y0": ["0", "0", "0"]}, "y0"),
                                          ({"window": np.array([0.1])}, "window")])
def test_sweep_settings_reject_non_real_values(change, name):
    with pytest.raises(ValueError, match=name):
        zener.sweep([1.0], PAPER_SOFT, **change)


@pytest.mark.parametrize("field, value", [("N", np.complex128(3 + 1j)), ("xi0", "0.1"),
                                          ("gamma", True), ("X0", np.array([1.0])),
                                          ("gamma", 10**400), ("N", 1e200), ("xi0", 1e-160),
                                          ("gamma", -1e155)])
def test_params_reject_non_real_and_unrepresentable_values(field, value):
    """Issue 11 items 5 and Lesser: complex, string, bool and array values, and values
    whose squares (N, gamma, X0, alpha = N / (2 xi0)) cannot be finite, are ValueErrors
    naming the field (10**400 was an OverflowError; xi0 = 1e-160 passed and overflowed
    alpha^2 in hbm and periodic)."""
    kwargs = {"N": 3.0, "xi0": 0.1, "gamma": -0.1, "X0": 1.0, field: value}
    with pytest.raises(ValueError, match=field):
        zener.Params(**kwargs)


def test_params_near_the_square_bound_are_usable():
    """alpha = 1.5e150 (xi0 = 1e-150, just inside the bound): alpha^2 is finite, and
    linear, hbm and the periodic guesses give finite answers (xi0 = 1e-160 was an
    OverflowError in hbm and periodic; it is now refused by Params)."""
    p = zener.Params(N=3.0, xi0=1e-150, gamma=-0.1)
    assert np.isfinite(p.alpha**2) and p.alpha <= zener.params.SQUARE_MAX
    W = [0.5, 2.0]
    assert np.isfinite(zener.linear.magnitude(W, p)).all()
    assert np.isfinite(zener.hbm.response(W, p).Z[:, 0]).all()


@pytest.mark.parametrize("Omega", [1e5, 1e200, 1.7e308])
def test_simulate_names_omega_and_bounds_the_samples(Omega):
    """Issue 11 item 12: simulate(1e5) asked for 6.1e8 samples (4.55 GiB per array);
    1e200 and 1.7e308 failed without naming Omega.  Above the C core's bound the
    message names Omega; below it, too many samples are refused with the way to ask
    for fewer."""
    with pytest.raises(ValueError) as e:
        zener.simulate(Omega, PAPER_SOFT)
    msg = str(e.value)
    if Omega > engine.OMEGA_MAX:
        assert "Omega" in msg and "1e+08" in msg
    else:
        assert "MAX_SAMPLES" in msg and "t=" in msg and "samples_per_period" in msg \
            and "t_end" in msg


def test_simulate_at_high_omega_with_fewer_samples_runs():
    ts = zener.simulate(1e5, PAPER_SOFT, t_end=0.01, samples_per_period=4)
    assert ts.t.size <= engine.MAX_SAMPLES and ts.status == "ok"
    with pytest.raises(ValueError, match="samples_per_period"):
        zener.simulate(1.0, PAPER_SOFT, samples_per_period=2**40)
    with pytest.raises(ValueError, match="t must"):
        zener.simulate(1.0, PAPER_SOFT, t=np.zeros(engine.MAX_SAMPLES + 1))


def test_omega_above_the_c_bound_is_refused_naming_it():
    """Lesser: Omega above zener_omega_max() (1e8) passed Python's checks and came back
    bad_input from C; now it is a ValueError naming Omega, its index and the bound,
    and the bound is the C core's own."""
    assert engine.OMEGA_MAX == binding.lib.zener_omega_max() == 1e8
    assert binding.lib.zener_omega_check(engine.OMEGA_MAX)
    assert zener.sweep([engine.OMEGA_MAX], zener.Params(3.0, 0.1), t_end=1e-6).status[0] != \
        "bad_input"
    with pytest.raises(ValueError, match=r"Omega\[1\] = 150000000\.0"):
        zener.sweep([1.0, 1.5e8], PAPER_SOFT, t_end=1.0)


# ---- issue 13: more GSL steppers, the analytic Jacobian ------------------------------

IMPLICIT = tuple(m for m, row in binding.STEPPERS.items() if not row["explicit"])
# every row of the stepper table that can reach rtol 1e-10 in reasonable work: the implicit
# ones and the explicit ones of order 5 and more (rk2 and rk4 would need millions of steps)
ACCURATE = tuple(m for m, row in binding.STEPPERS.items()
                 if m != "rkf45" and (not row["explicit"] or row["order"] >= 5))
STIFF = PAPER_SOFT.replace(xi0=0.001)   # alpha = N / (2 xi0) = 1500
STEPPER_SETUP = dict(t_end=200.0, rtol=1e-10, atol=1e-13, threads=1)


@pytest.fixture(scope="module")
def stepper_references():
    """rkf45 at the test's tolerances on non-stiff points, and a tight rk8pd on a stiff one."""
    W, W_stiff = [0.3, 2.0, 20.0], [3.0]
    return (W, zener.sweep(W, PAPER_SOFT, **STEPPER_SETUP), W_stiff,
            zener.sweep(W_stiff, STIFF, t_end=200.0, method="rk8pd", rtol=1e-12, atol=1e-14))


@pytest.mark.parametrize("method", ACCURATE)
def test_each_accurate_stepper_reproduces_rkf45_and_the_stiff_reference(method, stepper_references):
    W, rk, W_stiff, tight = stepper_references
    r = zener.sweep(W, PAPER_SOFT, method=method, **STEPPER_SETUP)
    assert np.all(r.ok) and r.settings["method"] == method
    np.testing.assert_allclose(r.X, rk.X, rtol=1e-7)
    s = zener.sweep(W_stiff, STIFF, method=method, **STEPPER_SETUP)
    assert np.all(s.ok)
    np.testing.assert_allclose(s.X, tight.X, rtol=1e-6)


def test_every_method_is_listed_and_the_periodic_solvers_take_the_explicit_ones():
    # the paper's rkf45 first; the implicit ones are GSL's four, then the native rodas5p
    assert engine.METHODS == (
        ("rkf45", "rkck", "rk8pd", "rk4", "rk2") + IMPLICIT[:4] + ("dop853", "rodas5p", "auto")
    )
    assert set(ACCURATE) == {"rkck", "rk8pd", "dop853"} | set(IMPLICIT)
    assert IMPLICIT == ("rk4imp", "bsimp", "msadams", "msbdf", "rodas5p")
    with pytest.raises(ValueError,
                       match="method must be one of " + ", ".join(binding.EXPLICIT_METHODS) + ";"):
        zener.periodic.solve(1.0, PAPER_SOFT, method="msbdf")
    with pytest.raises(ValueError, match="method must be one of"):
        zener.sweep([1.0], PAPER_SOFT, method="radau")


def test_auto_picks_by_stiffness_and_says_so(stepper_references):
    """alpha = 15 and 1.5e4 at the same frequency: dop853 and rodas5p; the stiff point
    still matches the tight reference."""
    W = [3.0]
    soft, stiff = PAPER_SOFT, PAPER_SOFT.replace(xi0=1e-4)
    assert list(engine.auto_method(W, soft)) == ["dop853"]
    assert list(engine.auto_method(W, stiff)) == ["rodas5p"]
    # the rule's boundary: alpha / Omega against AUTO_STIFFNESS
    p = PAPER_SOFT.replace(xi0=3.0 / (2 * engine.AUTO_STIFFNESS * 4.0))  # alpha / 4 = 30
    assert list(engine.auto_method([3.9, 4.1], p)) == ["rodas5p", "dop853"]
    r = zener.sweep(W + [0.4], soft, method="auto", threads=1, t_end=200.0)
    assert list(r.method) == ["dop853", "rodas5p"] and r.settings["method"] == "auto"
    _, _, W_stiff, tight = stepper_references
    s = zener.sweep(W_stiff, STIFF, method="auto", t_end=200.0, rtol=1e-10, atol=1e-13)
    assert list(s.method) == ["rodas5p"]
    np.testing.assert_allclose(s.X, tight.X, rtol=1e-6)
    assert list(zener.sweep(W, soft, t_end=20.0).method) == ["rkf45"]  # the default
