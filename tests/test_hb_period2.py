"""Harmonic balance at period doublings (issue 22 part 3): zener.hb.switch onto the period-2
branch in harmonics of Omega/2, zener.hb.mirror (the shift by one period), zener.hb.branches
to depth 2, each against shooting's period-2 branch (zener.periodic.switch)."""

import numpy as np
import pytest

import zener
from zener import hb, periodic
from zener._solvers import binding

SOFTER = zener.Params(N=3, xi0=0.1, gamma=-0.1, X0=1.5)
RANGE = (0.2, 5)
H = 15
#: The asymmetric pair's period doublings (shooting's, to the digits the issue gives).
PERIOD_DOUBLINGS = [0.48920031, 0.87183027]


def _index(b, kind, Omega):
    near = (b.special.kind == kind) & (np.abs(b.special.Omega - Omega) < 1e-4)
    return int(np.flatnonzero(near)[0])


def _odd(dim):
    """Columns of the odd harmonics (of Omega/2) of full-basis coefficients."""
    k = np.concatenate([[0], np.repeat(np.arange(1, (dim - 1) // 2 + 1), 2)])
    return k % 2 == 1


@pytest.fixture(scope="module")
def pair():
    b = hb.continuation(SOFTER, RANGE, H=H)
    return hb.switch(b, _index(b, "pitchfork", 0.48846))


@pytest.fixture(scope="module")
def period2(pair):
    return hb.switch(pair, _index(pair, "period_doubling", PERIOD_DOUBLINGS[0]))


@pytest.fixture(scope="module")
def shooting():
    sym = periodic.continuation(SOFTER, RANGE)
    spair = periodic.switch(sym, _index(sym, "pitchfork", 0.48846))
    return spair, periodic.switch(spair, _index(spair, "period_doubling", PERIOD_DOUBLINGS[0]))


def test_period_doublings_located_in_harmonics_of_half_omega_are_shootings(
    pair, period2, shooting
):
    spair = shooting[0]
    other = hb.switch(pair, _index(pair, "period_doubling", PERIOD_DOUBLINGS[1]))
    located = [period2.settings["switched_Omega"], other.settings["switched_Omega"]]
    ref = spair.special.select("period_doubling").Omega
    np.testing.assert_allclose(located, ref, rtol=1e-8)
    np.testing.assert_allclose(located, PERIOD_DOUBLINGS, rtol=1e-7)
    st = period2.settings
    assert st["switched_at"] == "period_doubling" and st["period"] == 2
    assert st["H"] == 2 * H and st["full_basis"] is True and st["samples"] == 2 * (4 * H + 1)
    assert period2.status == "ok" and period2.coefficients.shape == (len(period2.Omega), 4 * H + 1)
    # a period-2 orbit: the odd harmonics of Omega/2 grown from zero along the branch
    c = period2.coefficients[5:-5]
    assert np.all(np.abs(c[:, _odd(c.shape[1])]).max(axis=1) > 1e-3)


def test_period2_branch_peaks_and_its_period4_doublings_are_shootings(period2, shooting):
    b, s = period2, shooting[1]
    # its own special points: two doublings to period 4, then the period doubling where
    # it rejoins the pair (the other one), each located by both solvers
    assert list(b.special.kind) == list(s.special.kind) == ["period_doubling"] * 3
    assert np.all(b.special.located)
    np.testing.assert_allclose(b.special.Omega, s.special.Omega, rtol=1e-8)
    np.testing.assert_allclose(b.special.Omega[-1], PERIOD_DOUBLINGS[1], rtol=1e-7)
    # the peaks over 2T there, at three frequencies
    np.testing.assert_allclose(b.special.Z, s.special.Z, rtol=1e-6)
    np.testing.assert_allclose(b.special.X, s.special.X, rtol=1e-6)


def test_period_doubling_multiplier_is_minus_one_and_the_period2_monodromy_starts_at_plus_one(
    pair, period2
):
    # the pair's orbit at the period doubling the balance located: a multiplier -1
    W = period2.settings["switched_Omega"]
    i = int(pair.special.index[_index(pair, "period_doubling", PERIOD_DOUBLINGS[0])])
    r = hb.solve(W, SOFTER, H=H, full_basis=True, guess=pair.coefficients[i])
    assert r.status[0] == "ok"
    assert np.min(np.abs(r.multipliers[0] + 1.0)) < 1e-6
    # the period-2 branch's multipliers are the monodromy over 2T: that -1 squared near
    # its start, and the period-1 map's other multiplier squared
    mu = period2.multipliers[0]
    assert np.min(np.abs(mu - 1.0)) < 1e-2
    np.testing.assert_allclose(np.abs(mu[1]), np.abs(r.multipliers[0, 1]) ** 2, rtol=1e-2)
    # the hook located the end on the period map: -1
    assert abs(period2.special.mu[-1] + 1.0) < 1e-6


def test_mirror_of_period2_branch_is_its_shift_by_one_period_and_solves_the_balance(period2):
    m = hb.mirror(period2)
    odd = _odd(period2.coefficients.shape[1])
    np.testing.assert_array_equal(m.coefficients[:, odd], -period2.coefficients[:, odd])
    np.testing.assert_array_equal(m.coefficients[:, ~odd], period2.coefficients[:, ~odd])
    assert m.settings["side"] == -1 and m.settings["period"] == 2
    np.testing.assert_array_equal(m.Z, period2.Z)
    i = len(period2.Omega) // 2
    W = float(period2.Omega[i])
    # a balanced orbit of the same period-2 balance: its residual vanishes
    _, c_settings, dim = binding.hb_settings(
        2 * H, True, None, period2.settings["tol"], period2.settings["max_iter"], period=2
    )
    F = np.full(dim, np.nan)
    v = np.ascontiguousarray(m.coefficients[i])
    rc = binding.lib.zener_hb_residual(
        binding.c_params(SOFTER),
        c_settings,
        W,
        binding.ffi.from_buffer("double[]", v),
        binding.ffi.from_buffer("double[]", F),
        binding.ffi.NULL,
    )
    assert rc == 0 and np.max(np.abs(F)) < 1e-10
    # and another orbit: the original's state one period T (half the basis's period) on
    c, w = period2.coefficients[i], W / 2
    k = np.arange(1, 2 * H + 1)
    theta = w * 2 * np.pi / W  # pi
    cos, sin = np.cos(k * theta), np.sin(k * theta)
    z = c[0] + c[1::2] @ cos + c[2::2] @ sin
    dz = w * (k * (c[2::2] * cos - c[1::2] * sin)).sum()
    d2z = -(w**2) * (k**2 * (c[1::2] * cos + c[2::2] * sin)).sum()
    np.testing.assert_allclose(m.y0[i], SOFTER.X0 * np.array([z, dz, d2z]), rtol=1e-9, atol=1e-12)
    assert np.abs(m.y0[i] - period2.y0[i]).max() > 1e-2


def test_branches_to_depth_two_list_the_period2_branch_born_at_a_period_doubling():
    s = hb.branches(SOFTER, (0.3, 1.2), H=H, switch_depth=2)
    assert s.status == "ok"
    born = [k for k, o in enumerate(s.origins) if o.kind == "period_doubling"]
    assert len(born) == 1
    o, b = s.origins[born[0]], s.branches[born[0]]
    assert o.source == "switch" and o.depth == 2 and b.settings["period"] == 2
    assert s.origins[o.parent[0]].kind == "pitchfork"
    assert o.Omega == pytest.approx(PERIOD_DOUBLINGS[0], rel=1e-7)
    assert list(b.special.kind) == ["period_doubling"] * 3
    # depth 1 stops at the pair
    assert all(o.kind != "period_doubling" for o in hb.branches(SOFTER, (0.3, 1.2), H=H).origins)
    # one table: every branch in harmonics of Omega/2, the period-1 ones at even places
    xr = pytest.importorskip("xarray")
    assert xr is not None
    c = s.to_xarray()["coefficients"].values
    assert c.shape[1] == 4 * H + 1
    n0 = len(s.branches[0].Omega)
    np.testing.assert_array_equal(c[:n0, 3], s.branches[0].coefficients[:, 0])  # a_1 -> a_2
    assert np.all(c[:n0, _odd(c.shape[1])] == 0.0)


def test_switch_at_a_period_doubling_refuses_an_H_whose_period2_basis_is_too_large(period2):
    b = hb.continuation(SOFTER, (0.4, 1.0), H=16)
    pair16 = hb.switch(b, _index(b, "pitchfork", 0.48846))
    with pytest.raises(ValueError, match="H = 16 .*period-2 branch takes 2 H = 32"):
        hb.switch(pair16, _index(pair16, "period_doubling", PERIOD_DOUBLINGS[0]))
    with pytest.raises(ValueError, match="period-2 branch; switch from the period-1"):
        hb.switch(period2, 0)
