"""README: its Python example runs as printed and its comments quote what it gives; its
table of results is what bench/readme_numbers.py renders from the committed bench/results/."""
import importlib.util
import re
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
OVERVIEW = ROOT / "docs" / "overview.md"
BENCH_DIR = ROOT / "bench"

#: The example's lines whose comment quotes a result: how the line starts, the quoted text
#: (its numbers are compared), the expression in the example's scope it quotes, and the
#: absolute tolerance the quoted digits allow.
QUOTED = [
    ("r = zener.sweep(", "rkf45, 600 time units",
     "[float(r.settings['t_end'])] if set(r.method) == {'rkf45'} else []", 0),
    ("r.X[r.ok], r.Z[r.ok]", "in the last 10 %", "[100 * r.settings['window']]", 1e-12),
    ('r.Omega[r.status == "escaped"]', "9 points", "[np.count_nonzero(r.status == 'escaped')]", 0),
    ("hb = zener.hbm.response(", "(200, 3), up to 3 branches", "[*hb.X.shape, hb.X.shape[1]]", 0),
    ("jumps, _ = zener.hbm.folds(p)", "0.5890, 0.7227", "jumps", 5e-5),
    ("branch.folds.Omega", "0.7239, 0.6115", "branch.folds.Omega", 5e-5),
    ("tree = zener.periodic.branches(", "3 here", "[len(tree.branches)]", 0),
    ("band.exact.q, band.single_harmonic.q",
     "[0.16461, 3.79957]; single-harmonic: [0.16803, 3.76835]",
     "np.r_[band.exact.q, band.single_harmonic.q]", 5e-6),
    ("zener.basins.integrity(ds).gim", "0.149", "[zener.basins.integrity(ds).gim]", 5e-4),
    ("t.X0, t.interval", "[0.864, 1.186]", "t.X0", 5e-4),
]


def python_example(text: str) -> str:
    return re.search(r"```python\n(.*?)```", text, flags=re.S).group(1)


def numbers(text: str) -> list:
    return [float(v) for v in re.findall(r"(?<![\w.])\d+(?:\.\d+)?", text)]


@pytest.fixture(scope="module")
def readme_numbers():
    """bench/readme_numbers.py as a module (importing bench/_common.py as it does)."""
    sys.path.insert(0, str(BENCH_DIR))
    try:
        spec = importlib.util.spec_from_file_location("readme_numbers",
                                                      BENCH_DIR / "readme_numbers.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(BENCH_DIR))
    return module


def test_the_python_example_runs_and_its_comments_hold():
    block = python_example(README.read_text(encoding="utf-8"))
    scope = {}
    exec(compile(block, "README.md", "exec"), scope)
    lines = block.splitlines()
    for start, quote, expr, atol in QUOTED:
        line = next((ln for ln in lines if ln.startswith(start)), None)
        assert line is not None, f"README's example has no line starting {start!r}"
        assert quote in line.split("#", 1)[1], f"{start!r}: its comment should quote {quote!r}"
        np.testing.assert_allclose(eval(expr, scope), numbers(quote), rtol=0, atol=atol,
                                   err_msg=f"README's example: {start} ... # {quote}")


def test_the_overview_tour_runs():
    """docs/overview.md's "More of the API" (the rest of the former README's example) runs."""
    exec(compile(python_example(OVERVIEW.read_text(encoding="utf-8")), "docs/overview.md",
                 "exec"), {})


def test_every_number_of_the_example_is_checked():
    """No comment of the example quotes a number that QUOTED does not check (equation and
    figure numbers and the arguments' own values aside)."""
    block = python_example(README.read_text(encoding="utf-8"))
    checked = {start for start, *_ in QUOTED}
    for line in block.splitlines():
        if "#" not in line:
            continue
        comment = re.sub(r"(eq\.|Fig\.) \d+( \([ab]\))?", "", line.split("#", 1)[1])
        if numbers(comment):
            assert any(line.startswith(s) for s in checked), f"unchecked numbers: {line!r}"


def test_the_results_table_is_rendered_from_the_committed_results(readme_numbers):
    # deterministic: the committed JSON, no benchmark run, no clock
    text = README.read_text(encoding="utf-8")
    assert readme_numbers.block_of(text) == readme_numbers.render(), (
        "README's table of results is not what bench/results/ gives: run "
        "`python bench/readme_numbers.py --write`")
    assert readme_numbers.main(["--check"]) == 0


def test_readme_names_no_path_outside_the_repository():
    text = README.read_text(encoding="utf-8")
    assert "../" not in text and not re.search(r"(?<![\w.])/(?:work|home|tmp|root)/", text)
