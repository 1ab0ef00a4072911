"""Every branch in a range (issue 22 part 4): zener.periodic.branches, zener.hb.branches."""

import threading

import numpy as np
import pytest

import zener
from zener import hb, periodic
from zener._solvers import branch_set

#: Hardening with a detached resonance: above Omega ~ 1.4 an isolated branch (the low
#: orbit, Z ~ 1, and its unstable partner) coexists with the resonant one.
DETACHED = zener.Params(N=3.0, xi0=0.1, gamma=0.05, X0=1.0)
DETACHED_RANGE = (0.2, 20.0)
FIG18A = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)
SOLVERS = {"periodic": periodic.branches, "hb": hb.branches}


@pytest.fixture(scope="module", params=sorted(SOLVERS))
def detached(request):
    return SOLVERS[request.param](DETACHED, DETACHED_RANGE)


def _isolated(bs):
    """The branch that does not reach the low end of the range."""
    (k,) = [k for k, b in enumerate(bs) if b.Omega.min() > 1.0]
    return bs[k]


def test_detached_hardening_response_has_two_branches_found_by_default(detached):
    assert detached.status == "ok" and len(detached) == 2
    main, isolated = detached[0], _isolated(detached)
    assert main.Omega.min() == pytest.approx(DETACHED_RANGE[0])
    assert main.Z.max() > 100 and len(main.folds.Omega) == 0
    assert all(o.parent is None for o in detached.origins)


def test_detached_branch_fold_is_located_at_its_lowest_frequency(detached):
    isolated = _isolated(detached)
    f = isolated.folds
    assert len(f.Omega) == 1 and f.located[0]
    assert 1.3 < f.Omega[0] < 1.5
    # the fold is the branch's turning point: no point of it lies below
    assert f.Omega[0] <= isolated.Omega.min() * (1 + 1e-9)
    assert abs(f.mu[0] - 1) < 1e-3


def test_shooting_and_balance_agree_on_the_detached_fold():
    a = _isolated(periodic.branches(DETACHED, DETACHED_RANGE, sweeps=False)).folds.Omega
    b = _isolated(hb.branches(DETACHED, DETACHED_RANGE, sweeps=False)).folds.Omega
    assert a[0] == pytest.approx(b[0], rel=1e-4)


def test_sweep_from_rest_above_the_detached_fold_lands_on_the_isolated_branch(detached):
    isolated = _isolated(detached)
    W = 3.0
    s = zener.sweep(W, DETACHED, method="auto")
    assert s.ok[0]
    sheets = [  # Z of each sheet of the isolated branch at W
        np.interp(np.log(W), np.log(b.Omega[a:c][np.argsort(b.Omega[a:c])]),
                  b.Z[a:c][np.argsort(b.Omega[a:c])])
        for b in [isolated] for a, c in branch_set._pieces(b.Omega)
    ]
    assert min(abs(z - s.Z[0]) / z for z in sheets) < 5e-3
    main = detached[0]
    assert abs(np.interp(W, main.Omega, main.Z) - s.Z[0]) > 1.0  # not the resonant one


@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_fig18a_is_one_branch_with_both_folds_and_no_duplicate(solver):
    bs = SOLVERS[solver](FIG18A, (0.1, 100.0))
    assert bs.status == "ok" and len(bs) == 1
    assert bs.confirmed[0] > 10  # every start found its way onto it
    assert np.allclose(np.sort(bs.folds.Omega), [0.61146, 0.72394], rtol=1e-4)


def test_on_branches_tells_each_sheet_past_a_fold_apart(detached):
    """A point of each sheet of the isolated branch is on it; the same Omega with the
    other sheet's Z is on the other branch or none, not mixed up."""
    isolated = _isolated(detached)
    k = [b is isolated for b in detached].index(True)
    found = branch_set.on_branches(isolated.Omega, isolated.Z, isolated.y0, detached.branches)
    assert np.all(found == k)
    y0 = isolated.y0[:1] * 3.0  # three times the orbit: no branch
    assert branch_set.on_branches(isolated.Omega[:1], isolated.Z[:1] * 3, y0, detached.branches)[0] == -1


def test_join_keeps_the_branch_in_order_with_its_fold():
    down = periodic.continuation(DETACHED, DETACHED_RANGE, Omega_start=3.0, branch="lower",
                                 direction="down")
    up = periodic.continuation(DETACHED, DETACHED_RANGE, Omega_start=3.0, y0=down.y0[0])
    b = branch_set.join(down, up)
    assert len(b.Omega) == len(down.Omega) + len(up.Omega) - 1
    assert np.all(np.diff(b.s) > 0) and b.s[0] == 0
    (i,) = b.folds.index
    assert b.Omega[i] >= b.folds.Omega[0] <= b.Omega[i + 1]
    assert b.s[i] <= b.folds.s[0] <= b.s[i + 1]


def test_max_branches_stops_with_its_status():
    bs = hb.branches(DETACHED, DETACHED_RANGE, max_branches=1, sweeps=False)
    assert len(bs) == 1 and bs.status == "max_branches"


def test_cancel_stops_before_any_branch():
    cancel = threading.Event()
    cancel.set()
    bs = periodic.branches(DETACHED, DETACHED_RANGE, cancel=cancel)
    assert bs.status == "cancelled" and len(bs) == 0


def test_branch_set_writes_every_branch_with_its_id(detached, tmp_path):
    path = tmp_path / "b.csv"
    detached.to_csv(path)
    lines = path.read_text().splitlines()
    header = [line for line in lines if not line.startswith("#")][0].split(",")
    assert header[:2] == ["branch", "Omega"]
    ids = [int(line.split(",")[0]) for line in lines if line[0].isdigit()]
    assert sorted(set(ids)) == [0, 1] and len(ids) == sum(len(b.Omega) for b in detached)
    assert any(line.startswith("# branch 1: fold at Omega=") for line in lines)
    assert "2 branch(es)" in detached.summary()
    assert len(detached.special.branch) == len(detached.special.kind) == 1


def test_branch_set_tables_hold_every_point_with_its_branch(detached):
    pytest.importorskip("xarray")
    ds = detached.to_xarray()
    n = sum(len(b.Omega) for b in detached)
    assert ds.sizes["point"] == n and set(np.unique(ds["branch"].values)) == {0, 1}
    np.testing.assert_array_equal(ds["Z"].values[ds["branch"].values == 1], detached[1].Z)
    assert detached.to_pandas().shape[0] == n


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(max_branches=0), "max_branches"),
        (dict(starts=1), "starts"),
        (dict(starts=[0.1, 50.0]), "starts"),
        (dict(match_tol=2.0), "match_tol"),
        (dict(match_tol=-1.0), "match_tol"),
        (dict(sweeps="yes"), "sweeps"),
        (dict(Omega_range=(2.0, 1.0)), "Omega_range"),
        (dict(max_points=1), "max_points"),
    ],
)
@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_branches_bad_input_raises(solver, kwargs, name):
    kwargs = {"Omega_range": (0.2, 20.0), **kwargs}
    with pytest.raises(ValueError, match=name):
        SOLVERS[solver](DETACHED, **kwargs)


def test_hb_branches_need_one_basis():
    with pytest.raises(ValueError, match="H"):
        hb.branches(DETACHED, DETACHED_RANGE, H="auto")


@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_the_branch_through_the_low_end_is_continuations_own(solver):
    """The set adds branches; it does not change the one continuation traces (same run:
    bitwise)."""
    module = {"periodic": periodic, "hb": hb}[solver]
    one = module.continuation(FIG18A, (0.1, 100.0))
    first = SOLVERS[solver](FIG18A, (0.1, 100.0), sweeps=False)[0]
    np.testing.assert_array_equal(first.Omega, one.Omega)
    np.testing.assert_array_equal(first.y0, one.y0)
    np.testing.assert_array_equal(first.folds.Omega, one.folds.Omega)


SOFTER = zener.Params(N=3, xi0=0.1, gamma=-0.1, X0=1.5)


@pytest.fixture(scope="module")
def softer_set():
    return periodic.branches(SOFTER, (0.2, 5))


def test_branches_switch_onto_the_asymmetric_pair_and_list_its_mirror(softer_set):
    s = softer_set
    assert s.status == "ok"
    # the symmetric branch, the pair born at its pitchfork, and the pair's mirror image
    assert [o.source for o in s.origins] == ["cubic", "switch", "mirror"]
    sym, pair, image = s.branches
    i_pf = s.origins[1].parent[1]
    assert s.origins[1].parent[0] == 0 and sym.special.kind[i_pf] == "pitchfork"
    assert s.origins[2].parent == (1, -1) and s.origins[1].depth == s.origins[2].depth == 1
    np.testing.assert_allclose(np.sort(sym.special.select("pitchfork").Omega),
                               [0.48846203, 0.92637452], rtol=1e-7)
    np.testing.assert_allclose(pair.special.select("period_doubling").Omega,
                               [0.48920031, 0.87183027], rtol=1e-7)
    np.testing.assert_array_equal(image.Z, pair.Z)
    assert np.abs(image.y0 - pair.y0).max() > 1e-3
    # the pair meets the symmetric branch at the far pitchfork, and its mirror image at
    # each period doubling and that pitchfork; each meeting listed once
    met = {(c.branch, c.other, c.kind, round(c.Omega, 6)) for c in s.connections}
    assert (0, 1, "pitchfork", 0.926375) in met and (1, 2, "period_doubling", 0.4892) in met
    assert len(met) == len(s.connections)


def test_a_start_on_the_asymmetric_pair_is_not_traced_again(softer_set):
    # a start at 0.898 lands on the pair: it confirms the switched branch (before, traced
    # anew from it, the pair and its mirror image went round their loop to max_points)
    assert softer_set.confirmed[1] >= 1 and len(softer_set.branches) == 3
    alone = periodic.branches(SOFTER, (0.2, 5), switch_depth=0)
    assert [o.source for o in alone.origins] == ["cubic", "cubic"]
    loop = alone.branches[1]
    # closed on itself: the pair and its mirror image, each with its two period
    # doublings, joined at the two pitchforks, once round from where the trace last
    # changed its shooting segments (a little more than once round from its start)
    assert loop.status == "ok" and len(loop.Omega) < 2000
    kinds = list(loop.special.kind)
    assert 4 <= kinds.count("period_doubling") <= 6 and 2 <= kinds.count("pitchfork") <= 3


def test_switch_depth_two_adds_the_period_2_branch():
    s = periodic.branches(SOFTER, (0.4, 1.0), sweeps=False, starts=4, switch_depth=2)
    period = [b.settings.get("period", 1) for b in s.branches]
    assert period.count(2) == 1
    k = period.index(2)
    assert s.origins[k].depth == 2 and s.branches[k].special.kind[-1] == "period_doubling"


def test_switch_depth_is_checked():
    with pytest.raises(ValueError, match="switch_depth"):
        periodic.branches(SOFTER, (0.2, 5), switch_depth=-1)
