"""Continuation as trustworthy as the sweep: steps bounded so no fold is stepped over,
folds that say when their multiplier is not +1, memory that follows the points traced,
and harmonic balance's failures reported as failures."""
import subprocess
import sys
import warnings

import numpy as np
import pytest

import zener
from zener import hb, periodic
from zener._solvers import binding

PAPER = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)  # Fig. 18 (a)
#: Too few harmonics at H = 9 for the jump-down fold (gamma X0^2 = -1.2).
UNDER_RESOLVED = zener.Params(N=3.0, xi0=0.1, gamma=-1.2, X0=1.0)
SOLVERS = {"hb": hb.continuation, "shooting": periodic.continuation}


# ---------------------------------------------------------------- steps


@pytest.mark.parametrize("solver", SOLVERS)
def test_step_long_enough_to_cross_the_resonance_is_refused(solver):
    # ds = 10 from Omega = 0.1 jumped past both folds of Fig. 18 (a) and said "ok"
    with pytest.raises(ValueError, match="ds_max must be <= 1.0.*got 100"):
        SOLVERS[solver](PAPER, (0.1, 100), ds=10, ds_max=100)


@pytest.mark.parametrize("solver", SOLVERS)
def test_largest_step_allowed_still_finds_both_folds_and_the_peak(solver):
    ref = SOLVERS[solver](PAPER, (0.1, 100))
    big = SOLVERS[solver](PAPER, (0.1, 100), ds=hb.DS_LIMIT, ds_max=hb.DS_LIMIT)
    assert ref.status == big.status == "ok"
    assert len(big.folds.Omega) == len(ref.folds.Omega) == 2
    np.testing.assert_allclose(big.folds.Omega, ref.folds.Omega, rtol=1e-8)
    # the resonance peak of the upper branch (3.23) is kept, to the density of the points
    assert np.max(big.X) > 3.2
    np.testing.assert_allclose(np.max(big.X), np.max(ref.X), rtol=2e-3)


def test_fold_curve_refuses_a_step_beyond_the_limit():
    with pytest.raises(ValueError, match="ds_max"):
        zener.design.fold_curve(PAPER, "xi0", (0.02, 0.2), ds=0.5, ds_max=2.0)


# ---------------------------------------------------------------- folds' multipliers


def test_under_resolved_balance_flags_its_fold_whose_multiplier_is_not_one():
    with pytest.warns(RuntimeWarning, match="raise H"):
        b = hb.continuation(UNDER_RESOLVED, H=9)
    f = b.folds
    assert len(f.Omega) == 2
    np.testing.assert_allclose(f.mu_distance, np.abs(f.mu - 1.0), rtol=0, atol=0)
    # the jump-up fold is resolved, the jump-down one has its multiplier near 0, not +1
    assert f.mu_distance[0] < 1e-6 and not f.suspect[0]
    assert f.mu_distance[1] > 0.5 and f.suspect[1]


def test_enough_harmonics_make_the_same_fold_trustworthy():
    # the jump-down fold's multiplier: 1.0 from +1 at H = 9, 0.11 at 15, 1e-5 at 23 (not
    # converged for hb.BALANCE_FOLD_MU_TOL = 1e-6), 1e-8 at 31
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no suspect fold, no warning
        b = hb.continuation(UNDER_RESOLVED, H=31)
    assert len(b.folds.Omega) == 2
    assert not np.any(b.folds.suspect)
    assert np.all(b.folds.mu_distance < hb.BALANCE_FOLD_MU_TOL)


def test_resolved_balance_folds_have_multiplier_one_and_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b = hb.continuation(PAPER, H=9)
    assert not np.any(b.folds.suspect)
    assert np.all(b.folds.mu_distance < 1e-6)


def test_shooting_folds_have_a_multiplier_at_one_by_construction():
    b = periodic.continuation(PAPER)
    f = b.folds
    assert b.status == "ok" and len(f.Omega) == 2 and np.all(f.located)
    assert np.all(f.mu_distance < 1e-6) and not np.any(f.suspect)


def test_distance_of_a_special_point_is_measured_from_where_its_kind_puts_mu():
    from zener._solvers import orbits

    kind = np.array(["fold", "period_doubling", "neimark_sacker", "turn"])
    mu = np.array([1.1, -0.9, 0.6 + 0.8j * 1.05, 0.5])
    np.testing.assert_allclose(orbits.mu_distance(kind, mu), [0.1, 0.1, abs(abs(mu[2]) - 1), 0.5])


def test_auto_warns_only_for_the_harmonics_it_stops_at():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        b = hb.continuation(UNDER_RESOLVED, H="auto")
    assert not np.any(b.folds.suspect)
    assert not [w for w in caught if "far from +1" in str(w.message)]


# ---------------------------------------------------------------- memory


def _spy_branches(monkeypatch) -> list:
    """The C branches the solvers allocate, kept for inspection."""
    made = []
    original = binding.new_branch

    def spy(*args, **kwargs):
        made.append(original(*args, **kwargs))
        return made[-1]

    monkeypatch.setattr(binding, "new_branch", spy)
    return made


def test_branch_memory_follows_the_points_traced_not_max_points(monkeypatch):
    made = _spy_branches(monkeypatch)
    b = hb.continuation(PAPER, (0.1, 0.2), H=63, max_points=10**6)
    assert b.status == "ok" and 2 <= len(b.Omega) < 100
    assert b.coefficients.shape == (len(b.Omega), 64)
    (c,) = made
    # room for a few hundred points, not for a million (which took 540 MB)
    assert len(b.Omega) <= c.capacity <= 256 and c.special_capacity <= 16


def test_grown_branch_is_bitwise_the_curve_of_a_small_first_buffer(monkeypatch):
    made = _spy_branches(monkeypatch)
    a = hb.continuation(PAPER)  # > 256 points: the buffers doubled on the way
    b = hb.continuation(PAPER, max_points=len(a.Omega))  # one buffer of the curve's size
    assert made[0].capacity > 256 and len(a.Omega) > 256
    for name in ("Omega", "X", "s", "dOmega_ds", "coefficients", "multipliers"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(a.folds.Omega, b.folds.Omega)


def test_full_branch_stops_at_max_points_beyond_its_first_buffer():
    b = periodic.continuation(PAPER, max_points=300)
    assert b.status == "full" and len(b.Omega) == 300


# ---------------------------------------------------------------- harmonic balance failures


def test_overflowing_guess_fails_with_a_nan_residual_not_zero():
    r = hb.solve(0.5, PAPER, guess=np.full(10, 1e150))
    assert r.status[0] == "failed"
    assert np.isnan(r.residual[0])


def test_auto_with_no_branch_anywhere_stops_at_once():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "estimate inf" warning
        r = hb.solve([0.1, 0.3, 3.0], PAPER, H="auto", branch="middle")
    assert list(r.status) == ["no_branch"] * 3
    assert r.settings["auto"]["H_tried"] == [1] and not r.settings["auto"]["converged"]


def test_auto_records_that_no_guess_was_given():
    r = hb.solve([0.5, 0.65], PAPER, H="auto")
    assert r.settings["guess_given"] is False
    assert hb.solve(0.5, PAPER, guess=r.coefficients[0]).settings["guess_given"] is True


@pytest.mark.parametrize("one_branch", [True, False])
def test_cli_failed_curve_does_not_claim_no_folds(tmp_path, one_branch):
    """One curve (--one-branch) or every branch (the default): where nothing converges the
    command exits 1 with the reason's sentence and claims nothing about folds."""
    out = tmp_path / "curve.csv"
    run = subprocess.run(
        [sys.executable, "-m", "zener.cli", "hb", "--N", "3", "--xi0", "1e-12", "--gamma", "-0.1",
         "--omega", "0.1:1", "--out", str(out), "--no-progress"]
        + (["--one-branch"] if one_branch else []),
        capture_output=True, text=True,
    )
    assert run.returncode == 1
    assert "no folds" not in run.stdout
    if one_branch:
        assert zener.STATUS_MESSAGES["failed"] in run.stdout
    else:
        assert zener.STATUS_MESSAGES["max_steps"] in run.stdout and "no_orbit: " in run.stdout


def test_cli_marks_a_suspect_fold(tmp_path):
    out = tmp_path / "curve.csv"
    run = subprocess.run(
        [sys.executable, "-m", "zener.cli", "hb", "--N", "3", "--xi0", "0.1", "--gamma", "-1.2",
         "--out", str(out), "--no-progress"],
        capture_output=True, text=True,
    )
    assert run.returncode == 0
    lines = [l for l in run.stdout.splitlines() if l.startswith("fold at")]
    assert len(lines) == 2 and "suspect" not in lines[0] and "suspect" in lines[1]
    assert "RuntimeWarning" not in run.stderr
