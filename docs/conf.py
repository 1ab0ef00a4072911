"""Sphinx configuration of the zener documentation site (`make docs`)."""
import os
import sys
from pathlib import Path

import zener

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))  # the benchmark scripts' shared helpers
os.environ.setdefault("MPLBACKEND", "Agg")

project = "zener"
author = "the zener developers"
copyright = "2026, the zener developers (GPL-3.0-or-later)"
release = version = zener.__version__

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py",
                    "auto_examples/*.zip", "auto_examples/*.md5", "**/sg_execution_times.rst"]
myst_enable_extensions = ["dollarmath"]

autodoc_default_options = {"members": True, "inherited-members": False}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_validation_checks = set()

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "within_subsection_order": "FileNameSortKey",
}



def _write_if_changed(path: Path, text: str) -> None:
    """Write a generated page part only when it changed (Sphinx rebuilds what changed)."""
    if not path.exists() or path.read_text() != text:
        path.parent.mkdir(exist_ok=True)
        path.write_text(text)


def _registry_tables() -> None:
    """The conventions page's tables, from the C core's status and stepper tables
    (zener.STATUS_MESSAGES with zener.design's two, zener._solvers.binding.STEPPERS): never
    typed twice."""
    from zener._solvers.binding import STEPPERS
    # the solvers' statuses, then those the design studies add (no_cusp, no_optimum)
    rows = [f"| `{s}` | {m} |" for s, m in zener.design.STATUS_MESSAGES.items()]
    _write_if_changed(ROOT / "docs" / "_generated" / "statuses.md",
                      "| status | what it means, what to try |\n|---|---|\n" + "\n".join(rows) + "\n")
    rows = [f"| `{m}` | {'explicit' if r['explicit'] else 'implicit'} | "
            f"{'yes' if r['jacobian'] else 'no'} | {r['order']} | "
            f"{'native kernel' if r['native'] else 'GSL'} |" for m, r in STEPPERS.items()]
    _write_if_changed(ROOT / "docs" / "_generated" / "methods.md",
                      "| method | kind | reads the Jacobian | order | sweep and simulate loop |\n"
                      "|---|---|---|---|---|\n" + "\n".join(rows) + "\n")


_registry_tables()

html_theme = "pydata_sphinx_theme"
html_title = f"zener {release}"
html_static_path = ["_static"]
html_css_files = ["custom.css"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
