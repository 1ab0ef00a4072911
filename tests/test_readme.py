"""README's Python example runs as printed, and its commented results are what it gives."""
import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_python_example_runs_and_its_comments_hold():
    text = README.read_text(encoding="utf-8")
    block = re.search(r"```python\n(.*?)```", text, flags=re.S).group(1)
    scope = {}
    exec(compile(block, "README.md", "exec"), scope)
    # the numbers its comments quote
    np.testing.assert_allclose(scope["branch"].folds.Omega, [0.7239, 0.6115], atol=5e-5)
    assert np.count_nonzero(scope["r"].status == "escaped") == 9
    np.testing.assert_allclose(scope["band"].single_harmonic.q, [0.16803, 3.76835], atol=5e-6)
    np.testing.assert_allclose(scope["band"].exact.q, [0.16461, 3.79957], atol=5e-6)
    assert abs(scope["best"].xi0 - 0.45448) < 5e-6 and abs(scope["best"].paper - 0.45633) < 5e-6
    assert abs(scope["fc"].turns[1][0] - 0.16461) < 5e-6
