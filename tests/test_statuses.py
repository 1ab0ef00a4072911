"""Every status has a sentence (what it means, what to try), from the C core's one table, and
the user sees it where the status is reported: summary(), the command line, the docs."""
import pathlib

import numpy as np

import zener
from zener import Params, cli, engine, periodic
from zener._solvers import binding

DOCS = pathlib.Path(__file__).parent.parent / "docs"


def test_every_status_of_the_c_core_and_python_has_a_sentence():
    assert list(zener.STATUS_MESSAGES) == list(engine.STATUSES) + [binding.NO_BRANCH]
    assert set(periodic.STATUSES) == set(zener.STATUS_MESSAGES)
    for status, sentence in zener.STATUS_MESSAGES.items():
        assert len(sentence) > 20 and sentence.isascii(), status
    # the sentences are the C core's, read through its naming function
    assert zener.STATUS_MESSAGES["max_steps"] == \
        binding.ffi.string(binding.lib.zener_status_message(engine.STATUSES.index("max_steps"))
                           ).decode()
    assert binding.lib.zener_status_message(len(engine.STATUSES)) in (
        binding.ffi.NULL, binding.lib.zener_status_name(len(engine.STATUSES)))


def test_the_advice_says_what_to_try_for_the_statuses_that_say_so():
    m = zener.STATUS_MESSAGES
    assert "max_steps" in m["max_steps"] and "atol" in m["unresolved"]
    assert "max_iter" in m["not_converged"] or "tol" in m["not_converged"]
    assert "max_points" in m["full"]


def test_summary_explains_a_status_that_is_not_ok():
    r = zener.sweep([0.5, 2.0], Params(3.0, 0.1, -0.1), t_end=60.0, max_steps=10)
    assert list(r.status) == ["max_steps", "max_steps"]
    lines = r.summary().splitlines()
    assert lines[0].startswith("2 points: 2 max_steps;")
    assert lines[1] == "  max_steps (2): " + zener.STATUS_MESSAGES["max_steps"]
    ok = zener.sweep([2.0], Params(3.0, 0.1, -0.1), t_end=60.0)
    assert len(ok.summary().splitlines()) == 1 and ok.advice() == []


def test_periodic_results_carry_the_same_advice():
    o = periodic.solve([0.2, 3.0], Params(3.0, 0.1, -0.1), branch="middle")
    assert list(o.status) == ["no_branch", "no_branch"]
    assert o.advice() == ["no_branch (2): " + zener.STATUS_MESSAGES["no_branch"]]
    assert np.all(np.isnan(o.X))


def test_the_command_line_prints_the_sentence(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert cli.main(["sweep", "--N", "3", "--xi0", "0.1", "--omega", "0.5,2", "--t-end", "60",
                     "--max-steps", "10", "--out", str(out), "--no-progress"]) == 0
    assert zener.STATUS_MESSAGES["max_steps"] in capsys.readouterr().out


def test_the_docs_tables_are_generated_from_the_c_tables(monkeypatch):
    """docs/conf.py writes the conventions page's status and method tables from the registry."""
    import runpy
    import sys
    monkeypatch.setattr(sys, "path", list(sys.path))
    runpy.run_path(str(DOCS / "conf.py"))
    statuses = (DOCS / "_generated" / "statuses.md").read_text()
    for status, sentence in zener.design.STATUS_MESSAGES.items():
        assert f"| `{status}` | {sentence} |" in statuses
    assert set(zener.STATUS_MESSAGES) < set(zener.design.STATUS_MESSAGES)
    methods = (DOCS / "_generated" / "methods.md").read_text()
    assert [line.split("`")[1] for line in methods.splitlines()[2:]] == list(engine.METHODS[:-1])
    page = (DOCS / "conventions.md").read_text()
    assert "_generated/statuses.md" in page and "_generated/methods.md" in page
