"""Every script of examples/ runs and ends in a figure (so none can rot)."""
import runpy
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("plot_*.py"))


def test_there_are_six_to_ten_examples_each_with_a_title():
    assert 6 <= len(EXAMPLES) <= 10
    for path in EXAMPLES:
        head = path.read_text(encoding="utf-8").split('"""')[1].strip().splitlines()
        assert len(head) >= 3 and set(head[1]) == {"="} and len(head[1]) == len(head[0]), path


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_the_example_runs_and_draws(path, monkeypatch, tmp_path):
    if path.stem == "plot_damping_grid":
        pytest.importorskip("dask.distributed")
    monkeypatch.chdir(tmp_path)
    plt.close("all")
    runpy.run_path(str(path), run_name="__main__")
    figures = [plt.figure(n) for n in plt.get_fignums()]
    assert figures and all(f.axes and any(a.has_data() for a in f.axes) for f in figures)
    plt.close("all")
