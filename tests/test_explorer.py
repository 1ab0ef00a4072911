"""The explorer without a browser: what it computes (zener._studies.explorer) against the
modules it comes from, and its page object (zener._app.explorer.Explorer) driven in-process.
The page in a real browser: tests/test_explorer_browser.py."""
import csv
import io
import subprocess
import sys
import threading
import warnings

import numpy as np
import pytest

import zener
from zener import design, hb, hbm, linear
from zener._app import explorer as app
from zener._plot import explorer as picture
from zener._studies import explorer as ex

FIG18A = zener.Params(N=3.0, xi0=0.1, gamma=-0.1, X0=1.0)


# --- inputs --------------------------------------------------------------------------
def test_the_defaults_are_fig18a_over_the_papers_range():
    x = ex.inputs()
    assert x.params == FIG18A and x.Omega_range == (0.1, 100.0) and x.H == 9


@pytest.mark.parametrize(
    "values, field, words",
    [
        (dict(xi0=0), "xi0", "xi0 must be > 0"),
        (dict(xi0="abc"), "xi0", "xi0 must be a number, got 'abc'"),
        (dict(N=-1), "N", "N must be > 0"),
        (dict(X0="0"), "X0", "X0 must be > 0"),
        (dict(gamma="nan"), "gamma", "gamma must be finite"),
        (dict(Omega_min=50, Omega_max=10), "Omega_max", "reversed"),
        (dict(Omega_min=1e-5), "Omega_min", "Omega_min must be within"),
        (dict(H=4), "H", "H must be one of"),
        (dict(H="many"), "H", "H must be one of"),
    ],
)
def test_a_bad_input_is_named_with_its_value(values, field, words):
    with pytest.raises(ex.InputError, match=words) as e:
        ex.inputs(**values)
    assert e.value.field == field and isinstance(e.value, ValueError)


def test_typed_text_and_auto_are_read():
    x = ex.inputs(xi0=" 0.25 ", H="auto", gamma="-0.2")
    assert (x.xi0, x.gamma, x.H) == (0.25, -0.2, "auto")
    with pytest.raises(TypeError, match="unknown input"):
        ex.inputs(damping=0.1)


def test_the_url_query_reads_back_to_the_same_inputs():
    x = ex.inputs(N=2.718281828459045, xi0=0.1234567891234567, gamma=-0.0731, X0=1.7,
                  Omega_min=0.31, Omega_max=7.25, H="auto")
    back, errors = ex.from_query(ex.query(x))
    assert back == x and errors == {}


def test_a_bad_url_value_keeps_its_default_and_says_why():
    x, errors = ex.from_query({"xi0": "0.3", "gamma": "abc", "Omega_min": "50",
                               "Omega_max": "10", "bogus": "1"})
    assert x.xi0 == 0.3 and x.gamma == ex.DEFAULTS["gamma"]
    assert x.Omega_range == (ex.DEFAULTS["Omega_min"], ex.DEFAULTS["Omega_max"])
    assert set(errors) == {"gamma", "Omega_max"} and "number" in errors["gamma"]


# --- curves --------------------------------------------------------------------------
def _points(lines):
    """The finite points of both parts of a Polylines."""
    W = np.concatenate([lines.Omega_stable, lines.Omega_unstable])
    Y = np.concatenate([lines.Y_stable, lines.Y_unstable])
    keep = np.isfinite(W)
    return W[keep], Y[keep]


def test_the_curves_are_those_of_the_modules_they_come_from():
    x = ex.inputs()
    c = ex.curves(x)
    b = hb.continuation(FIG18A, (0.1, 100.0), H=9)
    order = np.argsort(b.folds.Omega)
    np.testing.assert_array_equal(c.multi_harmonic.fold_Omega, b.folds.Omega[order])
    np.testing.assert_array_equal(c.multi_harmonic.fold_X, b.folds.X[order] / FIG18A.X0)
    np.testing.assert_array_equal(c.multi_harmonic.table["Omega"], b.Omega)
    np.testing.assert_array_equal(c.multi_harmonic.table["stable"], b.stable)
    Wf, Zf = hbm.folds(FIG18A, (0.1, 100.0))
    np.testing.assert_array_equal(c.single_harmonic.fold_Omega, Wf)
    np.testing.assert_array_equal(c.single_harmonic.fold_Z, Zf / FIG18A.X0)
    W, Y = _points(c.linear.X)
    np.testing.assert_allclose(Y, linear.magnitude(W, FIG18A), rtol=1e-14)
    assert c.H == 9 and c.message == ""


def test_every_single_harmonic_point_solves_eq23_and_dashes_are_the_unstable_roots():
    c = ex.curves(ex.inputs(), grid_points=400)
    r = c.single_harmonic
    W = r.table["Omega"]
    Z = r.table["Z"] * FIG18A.X0
    assert np.nanmax(np.abs(hbm.residual(W, Z, FIG18A))) < 1e-10
    # three roots between the folds: the middle one unstable (eq. 38), the others stable
    between = (W > r.fold_Omega[0]) & (W < r.fold_Omega[1])
    assert between.any() and r.table["stable"][between].sum() == 2 * between.sum() / 3
    # the dashed polyline holds exactly the unstable points (plus shared switch points)
    Wu, _ = _points(r.Z)
    unstable = set(W[~r.table["stable"]])
    assert unstable <= set(r.Z.Omega_unstable[np.isfinite(r.Z.Omega_unstable)])
    assert len(Wu) >= len(unstable)


def test_a_hardening_curve_that_runs_to_omega_max_is_traced_down_too():
    """gamma > 0 at light damping: the upper branch runs to Omega_max at large amplitude;
    the lower branch at Omega_max is there as well, with its fold."""
    x = ex.inputs(gamma=0.05)
    c = ex.curves(x)
    t = c.multi_harmonic.table
    at_end = np.isclose(t["Omega"], x.Omega_max, rtol=1e-9)
    X_low = hbm.response(np.array([x.Omega_max]), x.params).X[0, 0] / x.X0
    assert np.isclose(t["X"][at_end].min(), X_low, rtol=1e-3)
    assert t["X"][at_end].max() > 100 * X_low
    assert len(c.multi_harmonic.fold_Omega) >= 1


def test_a_balance_not_converged_says_so_instead_of_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning escaping would fail here
        c = ex.curves(ex.inputs(gamma=-1.0, X0=3.0))
    assert "not converged" in c.message and "raise H" in c.message


def test_auto_reports_the_order_it_stopped_at():
    c = ex.curves(ex.inputs(H="auto"))
    assert c.H == hb.continuation(FIG18A, (0.1, 100.0), H="auto").settings["auto"]["H_tried"][-1]
    assert "auto" in c.multi_harmonic.label


# --- design answers ------------------------------------------------------------------
def test_the_design_answers_are_the_design_modules():
    d = ex.design(ex.inputs())
    j = design.jump_free(FIG18A, "xi0", H=9)
    np.testing.assert_array_equal(d.jump_free.exact.q, j.exact.q)
    np.testing.assert_array_equal(d.jump_free.single_harmonic.q, j.single_harmonic.q)
    assert d.optimum_X.xi0 == design.optimum_damping(FIG18A, "X", H=9).xi0
    assert d.optimum_Z.xi0 == design.optimum_damping(FIG18A, "Z", H=9).xi0
    lo, hi = d.band("exact")
    assert d.verdict(lo / 2).startswith("jumps") and d.verdict(hi * 2).startswith("jumps")
    assert d.verdict(np.sqrt(lo * hi)) == "jump-free"


def test_the_design_answers_do_not_depend_on_xi0_so_the_page_may_reuse_them():
    a, b = ex.design(ex.inputs(xi0=0.1)), ex.design(ex.inputs(xi0=0.7))
    assert ex.inputs(xi0=0.1).design_key == ex.inputs(xi0=0.7).design_key
    np.testing.assert_allclose(a.band("exact"), b.band("exact"), rtol=1e-8)
    np.testing.assert_allclose(a.optimum_X.xi0, b.optimum_X.xi0, rtol=1e-8)
    assert ex.inputs(gamma=-0.2).design_key != ex.inputs().design_key


def test_a_design_answer_not_found_is_a_message_not_an_error():
    d = ex.design(ex.inputs(gamma=0.05))  # hardening: the upper cusp of xi0 is not found
    lo, hi = d.band("exact")
    assert np.isfinite(lo) and np.isnan(hi)
    assert d.verdict(lo * 2) == "jump-free" and d.verdict(lo / 2).startswith("jumps")


def test_a_design_answers_warning_is_a_message_not_a_warning():
    """At gamma = -5 the balance at H = 3 warns of a fold off +1 while the optima are
    searched: the note belongs to the answer (on the page), not to a server's log."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d = ex.design(ex.inputs(gamma=-5, H=3))
    assert any("not converged" in m for m in d.messages.values())


# --- verification, export ------------------------------------------------------------
def test_verify_is_the_engines_auto_sweep_and_reports_progress():
    x = ex.inputs(Omega_min=0.5, Omega_max=1.0)
    calls = []
    r = ex.verify(x, points=12, progress=lambda done, total: calls.append((done, total)))
    ref = zener.sweep(np.geomspace(0.5, 1.0, 12), FIG18A, method="auto")
    np.testing.assert_array_equal(r.X, ref.X)
    assert list(r.status) == list(ref.status) and "escaped" in r.status
    assert calls and calls[-1] == (12, 12) and all(t == 12 for _, t in calls)


def test_verify_cancelled_before_it_starts_does_nothing():
    stop = threading.Event()
    stop.set()
    r = ex.verify(ex.inputs(), points=8, cancel=stop)
    assert set(r.status) == {"cancelled"}


def test_the_csv_holds_every_drawn_point_and_the_verified_ones():
    x = ex.inputs(Omega_min=0.5, Omega_max=1.0)
    c = ex.curves(x, grid_points=50)
    r = ex.verify(x, points=6)
    text = ex.to_csv(c, r)
    assert text.startswith("# zener explore: N=3.0, xi0=0.1")
    rows = list(csv.DictReader(io.StringIO(text.split("\n", 1)[1])))
    by = {}
    for row in rows:
        by.setdefault(row["curve"], []).append(row)
    assert len(by[c.linear.label]) == 50
    multi = by[c.multi_harmonic.label]
    np.testing.assert_array_equal([float(m["Omega"]) for m in multi],
                                  c.multi_harmonic.table["Omega"])
    sweep_rows = by["engine sweep (method auto)"]
    assert [s["status"] for s in sweep_rows] == list(r.status)


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("svg", b"<svg")])
def test_the_exported_picture_draws_every_curve(fmt, magic):
    c = ex.curves(ex.inputs(), grid_points=100)
    fig = picture.draw(c, ex.design(ex.inputs()), None)
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert {c.linear.label, c.single_harmonic.label, c.multi_harmonic.label} <= set(labels)
    out = io.BytesIO()
    fig.savefig(out, format=fmt)
    picture.close(fig)
    assert magic in out.getvalue()[:400]


# --- the page object, in-process -----------------------------------------------------
@pytest.fixture(scope="module")
def page():
    return app.Explorer()


def _data(page, key, which="X", part="stable"):
    return page._sources[(which, key, part)].data


def test_the_page_opens_on_the_curves_of_its_inputs(page):
    c = ex.curves(page.current)
    np.testing.assert_array_equal(_data(page, "multi")["Y"], c.multi_harmonic.X.Y_stable)
    np.testing.assert_array_equal(_data(page, "single", "Z", "unstable")["Y"],
                                  c.single_harmonic.Z.Y_unstable)
    assert "Ω = 0.611462" in page.folds_text.object and "Ω = 0.723939" in page.folds_text.object
    assert "jumps (xi0 below the band)" in page.design_text.object


def test_a_bad_entry_shows_its_message_and_keeps_the_picture(page):
    before = (page.current, np.array(_data(page, "multi")["Y"]))
    page.inputs["xi0"].entry.value = "0"
    assert page.inputs["xi0"].message.object.startswith("xi0 must be > 0")
    assert page.inputs["xi0"].message.visible
    assert page.current == before[0]
    np.testing.assert_array_equal(_data(page, "multi")["Y"], before[1])
    page.inputs["Omega_min"].entry.value = "500"  # the range reversed by the end just typed
    assert "reversed" in page.inputs["Omega_min"].message.object
    assert not page.inputs["Omega_max"].message.visible


def test_a_good_entry_redraws_and_clears_the_messages(page):
    page.inputs["xi0"].entry.value = "0.12"
    assert not page.inputs["xi0"].message.visible and not page.inputs["Omega_min"].message.visible
    c = ex.curves(page.current)
    np.testing.assert_array_equal(_data(page, "multi")["Y"], c.multi_harmonic.X.Y_stable)
    folds = c.multi_harmonic.fold_Omega
    assert all(f"Ω = {w:.6g}" in page.folds_text.object for w in folds)
    assert page._xi0_mark.location == 0.12
    assert abs(page.inputs["xi0"].slider.value - np.log10(0.12)) < 1e-12


def test_the_slider_moves_the_entry_on_a_log_scale(page):
    page.inputs["xi0"].slider.value = np.log10(0.2)
    assert page.current.xi0 == 0.2 and page.inputs["xi0"].entry.value == "0.2"
    assert "no fold in the range" in page.folds_text.object
    assert "jump-free" in page.design_text.object


def test_the_page_exports_what_it_shows(page):
    text = page._csv().getvalue()
    assert f"xi0={page.current.xi0!r}" in text.splitlines()[0]
    assert page._picture("png").getvalue()[:4] == b"\x89PNG"


def test_zener_explore_returns_a_page_and_names_a_bad_input():
    layout = zener.explore(xi0=0.3)
    assert "zx-explorer" in layout.css_classes
    with pytest.raises(ValueError, match="xi0 must be > 0"):
        zener.explore(xi0=0)


@pytest.mark.parametrize(
    "args, words",
    [(["--xi0", "0"], "xi0 must be > 0"), (["--port", "70000"], "--port must be within"),
     (["--H", "4"], "H must be one of")],
)
def test_the_command_refuses_bad_input_with_a_message(args, words):
    r = subprocess.run([sys.executable, "-m", "zener.cli", "explore", "--no-show", *args],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and words in r.stderr and "Traceback" not in r.stderr
