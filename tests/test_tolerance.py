"""Tolerances mean what they say: the window peak of method="auto" against a tight reference.

The reference is rk4imp (implicit, so the stiff points are affordable) at rtol 1e-12,
atol 1e-14 over the same t_end and window, so that like is compared with like (a t_end of
200 keeps the references to a second or two; the pinned case has the default 600).
"""

import functools

import pytest

import zener
from zener import engine

#: The contract (DESIGN.md): a method auto may pick is within this many rtol of the reference.
RTOLS_ALLOWED = 100.0
T_END = 200.0

#: (N, xi0, gamma, Omega): auto picks rodas5p (alpha / Omega > 30) ...
STIFF = [
    (3.0, 0.01, 0.1, 1.2),  # alpha = 150, the hardening resonance
    (3.0, 1e-3, -0.1, 0.3),  # alpha = 1500
    (3.0, 1e-4, 0.0, 0.1),  # alpha = 1.5e4
]
#: ... and dop853 here.
NON_STIFF = [
    (3.0, 0.1, -0.1, 1.5),  # Fig. 18 (a)
    (3.0, 0.1, 0.01, 0.7),  # Fig. 18 (b)
    (1.0, 0.2, 0.1, 3.0),
]


@functools.cache
def reference_X(N, xi0, gamma, Omega, t_end=T_END):
    r = zener.sweep(
        [Omega], zener.Params(N, xi0, gamma), t_end=t_end, method="rk4imp", rtol=1e-12, atol=1e-14
    )
    assert r.ok.all(), r.status
    return r.X[0]


def auto_error_in_rtols(point, rtol, t_end=T_END, method="auto"):
    N, xi0, gamma, Omega = point
    r = zener.sweep([Omega], zener.Params(N, xi0, gamma), t_end=t_end, method=method, rtol=rtol)
    assert r.ok.all(), r.status
    X_ref = reference_X(*point, t_end)
    return abs(r.X[0] - X_ref) / X_ref / rtol


@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
@pytest.mark.parametrize("point", STIFF + NON_STIFF)
def test_auto_window_peak_within_100_rtol_of_tight_reference(point, rtol):
    """The peak X of auto's stepper (rodas5p on the stiff points, dop853 on the others) is
    within 100 rtol of the tight reference: its error tracks the tolerance asked for."""
    assert engine.auto_method([point[3]], zener.Params(*point[:3]))[0] == (
        "rodas5p" if point in STIFF else "dop853"
    )
    assert auto_error_in_rtols(point, rtol) <= RTOLS_ALLOWED


def test_bsimp_peak_not_read_from_steps_the_fit_cannot_follow():
    """N = 3, xi0 = 0.002, gamma = -0.1 near the softening resonance, default tolerances:
    bsimp's end states were within 2 rtol, but the peak read over its period / 8 steps was
    3e-5 (3,000 rtol) off; the steps near the window are now bounded by the fit's error."""
    point = (3.0, 0.002, -0.1, 0.1939227447486858)
    assert auto_error_in_rtols(point, 1e-8, t_end=600.0, method="bsimp") <= RTOLS_ALLOWED
    assert auto_error_in_rtols(point, 1e-8, t_end=600.0) <= RTOLS_ALLOWED  # rodas5p
