"""Harmonic balance at symmetry-breaking pitchforks (issue 22 parts 1 and 3): the full
basis locates them, zener.hb.switch follows the asymmetric pair, zener.hb.mirror maps it,
zener.hb.branches lists all three, each against shooting."""

import numpy as np
import pytest

import zener
from zener import hb, periodic

SOFTER = zener.Params(N=3, xi0=0.1, gamma=-0.1, X0=1.5)
RANGE = (0.2, 5)
H = 15
#: Shooting's, to the digits the issue gives (the tests compare with shooting's own run).
PITCHFORKS = [0.48846203, 0.92637452]
PERIOD_DOUBLINGS = [0.48920031, 0.87183027]


def _unique(W, rtol=1e-9):
    """Omega values, those within rtol of one before dropped (a trace passing one twice)."""
    out = []
    for w in np.sort(W):
        if not out or abs(w - out[-1]) > rtol * w:
            out.append(w)
    return np.array(out)


@pytest.fixture(scope="module")
def shooting():
    sym = periodic.continuation(SOFTER, RANGE)
    i = int(np.flatnonzero(np.abs(sym.special.Omega - 0.48846) < 1e-4)[0])
    return sym, periodic.switch(sym, i)


@pytest.fixture(scope="module")
def balance():
    return hb.continuation(SOFTER, RANGE, H=H)


@pytest.fixture(scope="module")
def pair(balance):
    return hb.switch(balance, _index(balance, "pitchfork", 0.48846))


def _index(b, kind, Omega):
    near = (b.special.kind == kind) & (np.abs(b.special.Omega - Omega) < 1e-4)
    return int(np.flatnonzero(near)[0])


def _even(coefficients):
    """Columns of the even harmonics (c_0 included) of full-basis coefficients."""
    H_full = (coefficients.shape[1] - 1) // 2
    k = np.concatenate([[0], np.repeat(np.arange(1, H_full + 1), 2)])
    return k % 2 == 0


def test_full_basis_branch_points_at_symmetric_orbits_are_located_pitchforks(shooting):
    # before: branch points (no classify hook), the second interpolated 3e-4 off
    b = hb.continuation(SOFTER, RANGE, H=H, full_basis=True)
    assert "branch_point" not in set(b.special.kind)
    pf = b.special.select("pitchfork")
    assert len(pf.Omega) == 2 and np.all(pf.located)
    np.testing.assert_allclose(np.sort(pf.Omega), PITCHFORKS, rtol=1e-7)
    np.testing.assert_allclose(
        np.sort(pf.Omega), _unique(shooting[0].special.select("pitchfork").Omega), rtol=1e-8
    )
    # the half-period map's eigenvalue, as shooting reports it
    np.testing.assert_allclose(pf.mu.real, -1.0, atol=1e-6)
    assert not np.any(pf.suspect)
    # the folds of the symmetric branch stay folds
    np.testing.assert_allclose(np.sort(b.folds.Omega), np.sort(shooting[0].folds.Omega), rtol=1e-8)


def test_switch_follows_the_asymmetric_pair_to_the_other_pitchfork_as_shooting(pair, shooting):
    a, s = pair, shooting[1]
    assert a.status == "ok" and list(a.special.kind) == [
        "period_doubling",
        "period_doubling",
        "pitchfork",
    ]
    assert a.settings["switched_at"] == "pitchfork" and a.settings["period"] == 1
    assert a.settings["full_basis"] is True and a.settings["side"] == 1
    assert a.settings["switched_Omega"] == pytest.approx(PITCHFORKS[0], rel=1e-7)
    np.testing.assert_allclose(a.special.Omega[:2], PERIOD_DOUBLINGS, rtol=1e-7)
    np.testing.assert_allclose(a.special.Omega, s.special.Omega, rtol=1e-8)
    np.testing.assert_allclose(a.special.mu.real, -1.0, atol=1e-6)
    assert np.all(a.special.located)
    # asymmetric orbits: even harmonics (the mean of z first) grown from zero
    c = a.coefficients
    assert c.shape == (len(a.Omega), 2 * H + 1)
    inner = slice(5, -5)
    assert np.all(np.abs(c[inner][:, _even(c)]).max(axis=1) > 1e-3)
    assert np.all(c[inner, 0] > 0)  # side 1: the mean of z grows
    # the same peaks as shooting's pair at the same frequency
    W = a.Omega[len(a.Omega) // 2]
    r = periodic.solve(W, SOFTER, y0=a.y0[len(a.Omega) // 2])
    assert r.status[0] == "ok"
    np.testing.assert_allclose(r.Z[0], a.Z[len(a.Omega) // 2], rtol=1e-7)


def test_switch_from_the_full_basis_branch_finds_the_same_pair(pair):
    full = hb.continuation(SOFTER, RANGE, H=H, full_basis=True)
    b = hb.switch(full, _index(full, "pitchfork", 0.48846))
    assert b.status == "ok"
    np.testing.assert_allclose(b.special.Omega, pair.special.Omega, rtol=1e-10)


def test_mirror_negates_the_even_harmonics_and_is_the_other_side(balance, pair):
    m = hb.mirror(pair)
    even = _even(pair.coefficients)
    np.testing.assert_array_equal(m.coefficients[:, even], -pair.coefficients[:, even])
    np.testing.assert_array_equal(m.coefficients[:, ~even], pair.coefficients[:, ~even])
    assert m.settings["side"] == -1
    np.testing.assert_array_equal(m.Z, pair.Z)
    # a balanced orbit of its own: Newton from it stays put, its start the series'
    i = len(pair.Omega) // 2
    r = hb.solve(pair.Omega[i], SOFTER, H=H, full_basis=True, guess=m.coefficients[i])
    assert r.status[0] == "ok" and r.iterations[0] <= 2
    np.testing.assert_allclose(r.coefficients[0], m.coefficients[i], atol=1e-9)
    np.testing.assert_allclose(r.y0[0], m.y0[i], rtol=1e-9, atol=1e-12)
    assert np.abs(m.y0[i] - pair.y0[i]).max() > 1e-3
    # the other side of the switch is the mirror image
    other = hb.switch(balance, _index(balance, "pitchfork", 0.48846), side=-1)
    np.testing.assert_allclose(other.special.Omega, pair.special.Omega, rtol=1e-10)
    j = len(other.Omega) // 2
    k = int(np.argmin(np.abs(m.Omega - other.Omega[j])))
    assert other.coefficients[j, 0] < 0 and m.coefficients[k, 0] < 0


def test_branches_lists_the_symmetric_branch_the_pair_and_its_mirror_as_shooting(tmp_path):
    s = hb.branches(SOFTER, RANGE, H=H)
    ref = periodic.branches(SOFTER, RANGE)
    assert s.status == "ok" and len(s) == 3
    assert [o.source for o in s.origins] == ["cubic", "switch", "mirror"]
    assert [o.source for o in ref.origins] == ["cubic", "switch", "mirror"]
    for b, r in zip(s.branches, ref.branches):
        assert list(b.special.kind) == list(r.special.kind)
        np.testing.assert_allclose(b.special.Omega, r.special.Omega, rtol=1e-8)
    sym, p1, p2 = s.branches
    assert sym.coefficients.shape[1] == 16 and p1.coefficients.shape[1] == 31
    np.testing.assert_array_equal(p2.coefficients[:, 0], -p1.coefficients[:, 0])
    # tables of branches of two bases: the CSV (no coefficients) and the dataset (the
    # odd basis put in the full one)
    s.to_csv(tmp_path / "set.csv")
    lines = [x for x in (tmp_path / "set.csv").read_text().splitlines() if not x.startswith("#")]
    assert lines[0].startswith("branch,Omega,")
    rows = lines[1:]
    assert len(rows) == sum(len(b.Omega) for b in s.branches)
    assert [int(x.split(",")[0]) for x in rows] == [
        k for k, b in enumerate(s.branches) for _ in b.Omega
    ]
    xr = pytest.importorskip("xarray")
    assert xr is not None
    ds = s.to_xarray()
    c = ds["coefficients"].values
    assert c.shape == (len(rows), 31)
    n0 = len(sym.Omega)
    np.testing.assert_array_equal(c[:n0, 1], sym.coefficients[:, 0])  # a_1
    np.testing.assert_array_equal(c[:n0, 5], sym.coefficients[:, 2])  # a_3
    assert np.all(c[:n0, _even(c[:1])] == 0.0)
    np.testing.assert_array_equal(c[n0 : n0 + len(p1.Omega)], p1.coefficients)


def test_switch_depth_zero_keeps_the_symmetric_branch_alone():
    s = hb.branches(SOFTER, RANGE, H=H, switch_depth=0)
    assert len(s) == 1 and s.origins[0].source == "cubic"


def test_hb_switch_names_what_it_refuses(balance, pair, shooting):
    fold = int(np.flatnonzero(balance.special.kind == "fold")[0])
    with pytest.raises(ValueError, match="is a fold; the balance switches at a pitchfork or a"):
        hb.switch(balance, fold)
    with pytest.raises(ValueError, match="special"):
        hb.switch(balance, len(balance.special.kind))
    with pytest.raises(ValueError, match="side"):
        hb.switch(balance, _index(balance, "pitchfork", 0.48846), side=2)
    with pytest.raises(ValueError, match="Omega_range"):
        hb.switch(balance, _index(balance, "pitchfork", 0.48846), Omega_range=(1.0, 2.0))
    with pytest.raises(ValueError, match="zener.hb.continuation"):
        hb.switch(shooting[0], 0)
    with pytest.raises(ValueError, match="zener.hb.switch"):
        hb.mirror(balance)
    with pytest.raises(ValueError, match="zener.hb.switch"):
        hb.mirror(shooting[1])
    with pytest.raises(ValueError, match="switch_depth"):
        hb.branches(SOFTER, RANGE, H=H, switch_depth=-1)
