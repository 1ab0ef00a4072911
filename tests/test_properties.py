"""Property tests of the Python API (hypothesis): what must hold for every input, not one.

Kept fast for CI by one settings profile (bounded examples, no deadline); the
engine and shooting run on tiny budgets.  Run with
``pytest tests/test_properties.py --hypothesis-show-statistics`` to see the
number of inputs each property was tried on.
"""
import math
import os
import warnings

import numpy as np
import pytest

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import zener
from zener import hbm, linear, optimum, periodic, stability
from zener._analytic import single_harmonic
from zener.params import SQUARE_MAX

settings.register_profile("zener", max_examples=150, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("hunt", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("ZENER_HYPOTHESIS_PROFILE", "zener"))
FEW = settings(max_examples=max(25, settings().max_examples // 2))

# ---- strategies --------------------------------------------------------------------------

def log_uniform(lo, hi):
    """Floats spread evenly in log between lo and hi (what physical ranges need)."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


#: The wide physical ranges over which the analytic side promises finite (or NaN) results.
N_S = log_uniform(1e-3, 1e3)
XI_S = log_uniform(1e-3, 1e3)
X0_S = log_uniform(1e-3, 1e3)
GAMMA_S = st.one_of(st.just(0.0), log_uniform(1e-300, 10.0),
                    log_uniform(1e-300, 10.0).map(lambda g: -g))
OMEGA_S = log_uniform(1e-4, 1e4)


@st.composite
def params(draw, gamma=GAMMA_S):
    return zener.Params(N=draw(N_S), xi0=draw(XI_S), gamma=draw(gamma), X0=draw(X0_S))


def frequencies(n=8):
    return st.lists(OMEGA_S, min_size=1, max_size=n).map(np.array)


#: Values that are not a real number, of every kind the boundary must refuse.
NOT_REAL = st.one_of(
    st.complex_numbers(allow_nan=False, allow_infinity=False).filter(lambda z: z.imag != 0)
    .flatmap(lambda z: st.sampled_from([z, np.complex128(z), np.array([z]), [1.0, z]])),
    st.text(min_size=0, max_size=5).flatmap(lambda s: st.sampled_from([s, [s], np.array([s])])),
    st.binary(max_size=5).flatmap(lambda b: st.sampled_from([b, [b]])),
    st.booleans().flatmap(lambda b: st.sampled_from([b, np.bool_(b), [b], np.array([b]),
                                                     [2.0, b]])),
    st.just(None), st.just([None]), st.just(object()),
)
#: Real values a positive parameter must refuse (and so name it).
NOT_POSITIVE = st.one_of(st.floats(max_value=0.0, allow_nan=False), st.just(math.nan),
                         st.just(math.inf), st.just(-math.inf), st.integers(max_value=0),
                         st.just(10**400))


# ---- Params ------------------------------------------------------------------------------

@given(params())
def test_params_round_trip_through_replace_and_keep_alpha(p):
    """A Params is equal to itself rebuilt from its fields, and alpha = N / (2 xi0)."""
    q = p.replace()
    assert q == p and zener.Params(p.N, p.xi0, p.gamma, p.X0) == p
    assert q.alpha == p.N / (2.0 * p.xi0) and math.isfinite(q.alpha ** 2)
    assert p.replace(xi0=2 * p.xi0).alpha == pytest.approx(p.alpha / 2, rel=1e-15)


@given(st.sampled_from(["N", "xi0", "gamma", "X0"]), st.one_of(NOT_REAL, NOT_POSITIVE))
def test_params_refuse_bad_values_naming_the_field(field, value):
    """Every non-real value, and every non-positive or non-finite one where > 0 is
    required, is a ValueError naming the field (gamma may be 0 or negative)."""
    if field == "gamma" and isinstance(value, (int, float)) and not isinstance(value, bool) \
            and abs(value) <= SQUARE_MAX:
        return  # a finite real gamma <= 0 is valid
    kwargs = {"N": 3.0, "xi0": 0.1, "gamma": -0.1, "X0": 1.0, field: value}
    with pytest.raises(ValueError, match=field):
        zener.Params(**kwargs)


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=1e-320),
       st.floats(allow_nan=False, allow_infinity=False, min_value=1e-320))
def test_params_either_refuse_or_give_a_usable_alpha(N, xi0):
    """Over the whole float range a Params is either refused (naming xi0 or N) or has
    alpha and alpha^2 finite and > 0: no model function can then overflow alpha^2."""
    try:
        p = zener.Params(N=N, xi0=xi0)
    except ValueError as e:
        assert "xi0" in str(e) or "N" in str(e)
        return
    assert 0.0 < p.alpha and math.isfinite(p.alpha * p.alpha)


# ---- the analytic side: finite where documented, invariants ------------------------------

@given(frequencies(), params())
def test_linear_transmissibility_is_finite_and_its_modulus_is_eq6(W, p):
    """|T| of eq. 5 equals magnitude (eq. 6); the phase is angle(T) (eq. 7 with atan2)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        T = linear.transmissibility(W, p)
        mag = linear.magnitude(W, p)
        beta = linear.phase(W, p)
    assert np.isfinite(T).all() and np.isfinite(mag).all() and (mag > 0).all()
    np.testing.assert_allclose(np.abs(T), mag, rtol=1e-12)
    np.testing.assert_allclose(np.cos(beta - np.angle(T)), 1.0, atol=1e-9)


@given(frequencies(), params())
def test_hbm_roots_satisfy_eq23_and_the_middle_branch_is_unstable(W, p):
    """Every reported amplitude solves eq. 23 (relative residual at rounding level of
    Z^2), there is always at least one (eq. 24 has a positive root since d < 0),
    roots ascend, and where three exist the middle one is unstable by eq. 38."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = hbm.response(W, p)
    Z = r.Z
    assert Z.shape == W.shape + (3,)
    assert np.isfinite(Z[:, 0]).all(), (W, p)
    assert (np.isfinite(Z) == np.isfinite(r.X)).all() and (np.isfinite(Z) == np.isfinite(r.theta)).all()
    found = np.isfinite(Z)
    assert (Z[found] > 0).all()
    u = Z**2
    Wb = np.broadcast_to(W[:, None], Z.shape)
    F, Fu, _, scale = single_harmonic._balance(u, Wb**2, p)
    tol = hbm.ROOT_RTOL * scale + 16 * np.finfo(float).eps * np.abs(u * Fu)
    assert (np.abs(F[found]) <= tol[found]).all()
    three = found.all(axis=1)
    assert (np.diff(Z[three], axis=1) >= 0).all()
    # a middle root strictly between two others is unstable (D < 0 of eq. 38), unless it is
    # a double root to rounding (D ~ 0 then)
    mid = three & (np.diff(Z, axis=1).min(axis=1) > 1e-6 * Z[:, 2])
    if mid.any():
        D = stability.determinant(W[mid], Z[mid, 1], p)
        assert (D < 0).all()
        assert not r.stable[mid, 1].any()


@given(frequencies(4), params(gamma=st.one_of(log_uniform(1e-6, 1.0),
                                               log_uniform(1e-6, 1.0).map(lambda g: -g))))
def test_hbm_root_count_agrees_with_numpy_roots_away_from_double_roots(W, p):
    """Where no two roots of eq. 24 nearly coincide, the count of positive roots is that
    of numpy.roots on the cubic in w = 3/4 gamma Z^2."""
    Z = hbm.amplitudes(W, p)
    g = 0.75 * p.gamma
    for k, w in enumerate(W):
        A, B, C, D = (float(c) for c in single_harmonic._w_cubic(np.array(w), p)[:4])
        r = np.roots([1.0, B / A, C / A, D / A])
        near = np.abs(r[:, None] - r[None, :]) + np.eye(3) * 1e300
        assume(near.min() > 1e-4 * np.abs(r).max())
        pos = np.sum((np.abs(r.imag) < 1e-9 * np.abs(r)) & (r.real / g > 0))
        assert np.isfinite(Z[k]).sum() == pos, (w, p, r)


@given(params(gamma=st.one_of(st.just(0.0), log_uniform(1e-6, 0.05),
                              log_uniform(1e-6, 0.3).map(lambda g: -g))),
       st.lists(log_uniform(1e-3, 1e2), min_size=1, max_size=4))
def test_invariant_point_lies_on_every_dampings_curve(p, xis):
    """Section 6: (Omega_c, Z_c) solves eq. 23 whatever xi0."""
    try:
        Wc, Zc = optimum.invariant_point(p)
    except ValueError as e:
        assert "gamma" in str(e)
        return
    for xi in xis:
        res = hbm.residual(Wc, Zc, p.replace(xi0=xi))
        assert abs(res) < 1e-9, (xi, res)


@given(params(), frequencies(6))
def test_stability_boundary_is_where_eq38_vanishes(p, W):
    lo, hi = stability.boundary(W, p)
    for U in (lo, hi):
        ok = np.isfinite(U)
        if ok.any():
            D = stability.determinant(W[ok], U[ok], p)
            scale = stability.determinant(W[ok], 0.0, p)
            assert (np.abs(D) <= 1e-7 * scale).all()


# ---- rejection messages name the parameter, for every kind of bad input ------------------

P0 = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
ANALYTIC = [
    ("Omega", lambda v: linear.magnitude(v, P0)),
    ("Omega", lambda v: linear.transmissibility(v, P0)),
    ("xi0", lambda v: linear.phase([1.0], P0, xi0=v)),
    ("Omega", lambda v: hbm.response(v, P0)),
    ("Omega", lambda v: hbm.amplitudes(v, P0)),
    ("Z", lambda v: hbm.response_at(1.0, v, P0)),
    ("Z", lambda v: hbm.backbone(v, P0)),
    ("U", lambda v: stability.determinant(1.0, v, P0)),
    ("Omega", lambda v: stability.boundary(v, P0)),
    ("Omega", lambda v: optimum.peak(v, P0)),
    ("xi0", lambda v: optimum.cost(P0, xi0=v)),
    ("Omega_range", lambda v: hbm.folds(P0, (0.1, v))),
]
ENGINE = [
    ("Omega", lambda v: zener.sweep(v, P0, t_end=1.0)),
    ("Omega", lambda v: zener.simulate(v, P0, t_end=1.0)),
    ("Omega", lambda v: periodic.solve(v, P0)),
    ("t_end", lambda v: zener.sweep([1.0], P0, t_end=v)),
    ("rtol", lambda v: zener.sweep([1.0], P0, t_end=1.0, rtol=v)),
    ("atol", lambda v: periodic.solve([1.0], P0, atol=v)),
    ("h0", lambda v: zener.sweep([1.0], P0, t_end=1.0, h0=v)),
    ("y0", lambda v: zener.sweep([1.0], P0, t_end=1.0, y0=[0.0, 0.0, v])),
    ("tol", lambda v: periodic.solve([1.0], P0, tol=v)),
    ("Omega_range", lambda v: periodic.continuation(P0, (0.5, v))),
]


@given(st.sampled_from(ANALYTIC + ENGINE), NOT_REAL)
def test_every_non_real_input_is_refused_naming_the_parameter(case, value):
    name, call = case
    if value is None and name in ("xi0", "h0"):
        return  # None means the default there (p.xi0, the core's first step)
    with pytest.raises(ValueError, match=name):
        call(value)


INTEGERS = [
    ("max_steps", lambda v: zener.sweep([1.0], P0, t_end=1.0, max_steps=v), 1, 2**63 - 1),
    ("threads", lambda v: zener.sweep([1.0], P0, t_end=1.0, threads=v), 1, 2**31 - 1),
    ("max_iter", lambda v: periodic.solve([1.0], P0, max_iter=v), 1, periodic.MAX_ITER_MAX),
    ("steps_per_period", lambda v: periodic.solve([1.0], P0, steps_per_period=v), 8,
     periodic.STEPS_PER_PERIOD_MAX),
    ("samples_per_period", lambda v: zener.simulate(1.0, P0, samples_per_period=v), 2,
     zener.engine.MAX_SAMPLES),
    ("max_points", lambda v: periodic.continuation(P0, (0.5, 2.0), max_points=v), 2,
     periodic.MAX_CAPACITY),
    ("n", lambda v: hbm.folds(P0, n=v), 2, hbm.FOLD_SCAN_MAX),
]


@given(st.sampled_from(INTEGERS), st.one_of(
    st.integers(min_value=2**31, max_value=2**80), st.integers(max_value=0),
    st.integers(min_value=-2**80, max_value=-2**31), st.floats(allow_nan=True), st.booleans(),
    st.just(np.int64(2**62)), st.just(np.uint64(2**64 - 1)), st.text(max_size=3)))
def test_every_bad_integer_is_refused_naming_the_parameter(case, value):
    """Integers beyond their C type (or a bound on an allocation), below their minimum,
    or not integers at all: ValueError naming the parameter, before any C call."""
    name, call, lo, hi = case
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and lo <= value <= hi:
        return
    with pytest.raises(ValueError, match=name):
        call(value)


# ---- engine and shooting on tiny budgets: never raise, always a valid status -------------

ENGINE_PARAMS = params(gamma=st.one_of(st.just(0.0), st.floats(-1.0, 1.0)))


@FEW
@given(ENGINE_PARAMS, st.lists(log_uniform(1e-2, 1e6), min_size=1, max_size=3),
       log_uniform(1e-3, 2.0), st.floats(0.01, 1.0), st.sampled_from(zener.engine.METHODS),
       st.sampled_from([None, "up", "down"]), st.integers(1, 400),
       log_uniform(1e-10, 1e-3), log_uniform(1e-14, 1e-6),
       st.sampled_from(zener.engine.COORDINATES), st.sampled_from([None, 1e-3]))
def test_sweep_on_a_tiny_budget_gives_a_valid_status_and_nan_where_not_ok(
        p, W, t_end, window, method, direction, max_steps, rtol, atol, coordinates, settle):
    """Any valid input on a small budget: no exception, every status a real outcome
    (never "bad_input"), the step budget kept, X finite exactly where ok."""
    r = zener.sweep(W, p, t_end=t_end, window=window, method=method, direction=direction,
                    max_steps=max_steps, rtol=rtol, atol=atol, coordinates=coordinates,
                    settle=settle, threads=2)
    assert set(r.status) <= set(zener.engine.STATUSES) - {"bad_input", "unknown"}
    assert (r.steps <= max_steps).all()
    ok = r.ok
    assert np.isfinite(r.X[ok]).all() and np.isnan(r.X[~ok]).all()


@FEW
@given(ENGINE_PARAMS, log_uniform(1e-2, 1e3), log_uniform(1e-3, 1.0),
       st.integers(2, 16))
def test_simulate_on_a_tiny_budget_samples_what_it_says(p, W, t_end, spp):
    ts = zener.simulate(W, p, t_end=t_end, samples_per_period=spp, max_steps=500)
    assert ts.status in zener.engine.STATUSES and ts.status != "bad_input"
    assert ts.t[0] == 0.0 and ts.t[-1] == t_end and ts.t.size >= 2
    if ts.status == "ok":
        assert np.isfinite(ts.x).all()
        np.testing.assert_allclose(ts.x - ts.z, ts.x0, atol=1e-9 * max(1.0, np.abs(ts.x0).max()))


@FEW
@given(ENGINE_PARAMS, st.lists(log_uniform(1e-1, 1e2), min_size=1, max_size=2),
       st.sampled_from(periodic.BRANCHES), st.integers(1, 3))
def test_shooting_on_a_tiny_budget_gives_a_valid_status(p, W, branch, max_iter):
    r = periodic.solve(W, p, branch=branch, max_iter=max_iter, rtol=1e-6, atol=1e-8,
                       steps_per_period=8)
    assert set(r.status) <= set(periodic.STATUSES) - {"bad_input", "unknown"}
    assert np.isfinite(r.X[r.ok]).all() and (r.iterations <= max_iter).all()


@FEW
@given(ENGINE_PARAMS, log_uniform(0.1, 10.0), st.floats(1.1, 3.0), st.sampled_from(["up", "down"]),
       st.integers(2, 6), st.integers(0, 2))
def test_continuation_on_a_tiny_budget_gives_a_valid_status(p, lo, ratio, direction,
                                                            max_points, max_special):
    try:
        b = periodic.continuation(p, (lo, lo * ratio), direction=direction,
                                  max_points=max_points, max_special=max_special, max_iter=3,
                                  rtol=1e-6, atol=1e-8, steps_per_period=8)
    except ValueError as e:   # the start's HBM branch may not exist: a named, documented refusal
        assert "branch" in str(e)
        return
    assert b.status in periodic.STATUSES and b.status not in ("bad_input", "unknown")
    assert len(b.Omega) <= max_points and len(b.special.Omega) <= max_special
    assert np.all((b.Omega >= lo * (1 - 1e-12)) & (b.Omega <= lo * ratio * (1 + 1e-12)))


@given(st.floats(1e-300, 1e150), st.floats(1e-150, 1e150))
def test_isolation_frequency_lies_between_its_limits_and_has_unit_transmissibility(N, xi0):
    """Eq. 9 over (almost) the whole range a Params takes: sqrt(2) <= Omega_iso <=
    sqrt(2 (N + 1)) (the limits xi0 -> 0 and -> inf), and |T(Omega_iso)| = 1 (eq. 6)."""
    try:
        p = zener.Params(N=N, xi0=xi0)
    except ValueError:
        return
    W = float(linear.isolation_frequency(p))
    lo, hi = linear.isolation_frequency_bounds(p)
    assert lo * (1 - 1e-12) <= W <= hi * (1 + 1e-12)
    if 1e-100 < N < 1e100 and W < 1e50:
        assert float(linear.magnitude(W, p)) == pytest.approx(1.0, rel=1e-6)


@FEW
@given(ENGINE_PARAMS, st.lists(log_uniform(1e-2, 1e2), min_size=1, max_size=3),
       st.sampled_from(zener.hb.BRANCHES), st.integers(1, 15), st.booleans(),
       log_uniform(zener.hb.TOL_MIN, 1e-4), st.integers(1, 40))
def test_harmonic_balance_on_any_budget_gives_an_honest_status(p, W, branch, H, full_basis, tol,
                                                               max_iter):
    """hb.solve within its bounds: a status for every point, and a point is ok only with a
    finite orbit and finite multipliers (never NaN or inf with ok); iterations in budget."""
    r = zener.hb.solve(W, p, H=H, branch=branch, full_basis=full_basis, tol=tol,
                       max_iter=max_iter)
    assert set(r.status) <= set(zener.hb.STATUSES) - {"bad_input", "unknown"}
    ok = r.ok
    assert np.isfinite(r.X[ok]).all() and np.isfinite(r.Z[ok]).all()
    assert np.isfinite(r.multipliers[ok]).all() and np.isfinite(r.coefficients[ok]).all()
    assert (r.iterations <= max_iter).all()


@FEW
@given(st.sampled_from(["jumps", "optimum"]), st.sampled_from(["--X0", "--gamma"]),
       st.one_of(st.text(max_size=12), st.sampled_from(["1:0:3", "0.5:2:2", "-1,1", "nan",
                                                        "1e400", "0", "0.5,1", "1:2:0"])),
       st.one_of(st.integers(-3, 70).map(str), st.sampled_from(["x", "1e6", "9", ""])))
def test_the_design_command_exits_with_a_documented_status_never_a_traceback(
        tmp_path_factory, which, option, values, H):
    """`zener design` on garbled values: 0 (done), 1 (a row failed) or 2 (bad arguments, one
    line), as its help says; never a traceback (an exception escaping main)."""
    from zener import cli
    out = tmp_path_factory.mktemp("design") / "map.csv"
    other = "--gamma" if option == "--X0" else "--X0"
    argv = ["design", which, "--N", "3", option, values, other,
            "-0.1" if other == "--gamma" else "1", "--H", H, "--out", str(out)]
    try:
        code = cli.main(argv)
    except SystemExit as e:   # argparse's own usage errors
        code = e.code
    assert code in (0, 1, 2)
