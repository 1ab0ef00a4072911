"""matplotlib set-up shared by the figures and the command line."""

from __future__ import annotations

#: Backends that draw to files; any other is replaced by Agg unless matplotlib is interactive.
FILE_BACKENDS = ("agg", "pdf", "svg", "ps", "cairo")


def pyplot():
    """``matplotlib.pyplot`` on a non-interactive backend unless one was chosen already."""
    import matplotlib

    if matplotlib.get_backend().lower() not in FILE_BACKENDS and not matplotlib.is_interactive():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
