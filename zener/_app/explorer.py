"""The explorer's page: a Panel app over :mod:`zener._studies.explorer`.

Panel rather than a bare Bokeh server: the same object is served by ``zener explore`` and
shown in a Jupyter cell by :func:`zener.explore`, and Panel brings the page's plumbing
(the URL's query, file downloads, async callbacks that keep the page responsive) while
the plots stay plain Bokeh figures fed by ``ColumnDataSource``s.

Every number drawn or printed comes from ``zener._studies.explorer``; this module only
wires inputs to it and its results to the page.  Work runs off the server's event loop
(``asyncio.to_thread``), so a verification sweep never blocks the page, and input
changes that arrive while a curve is computed are coalesced: the page always ends on the
latest inputs.
"""

from __future__ import annotations

import asyncio
import contextlib
import io
import logging
import math
import threading
import urllib.parse
import webbrowser

import numpy as np
import panel as pn
from bokeh.models import (
    ColumnDataSource,
    CustomJSTickFormatter,
    Legend,
    Range1d,
    Span,
)
from bokeh.plotting import figure

from .._plot import explorer as explorer_figure
from .._solvers.binding import STATUS_MESSAGES
from .._studies import explorer as ex

__all__ = ["Explorer", "explore", "serve", "TITLE", "COLORS", "VERIFY_MAX_POINTS"]

TITLE = "zener explore"
#: One colour per method: the exported picture's (zener._plot.explorer), and the sweep's.
COLORS = {**explorer_figure.COLORS, "verify": "black"}
#: The largest verification sweep the page runs.
VERIFY_MAX_POINTS = 2000
#: How often the page reads the verification sweep's progress, in ms.
PROGRESS_PERIOD_MS = 150
#: A slider's step: in log10 of the value on a log slider (0.005: 1.16 % per step).
SLIDER_STEP = 0.005
#: Significant digits of the printed folds and design answers.
DIGITS = 6

log = logging.getLogger("zener.explore")

LABELS = {
    "N": "N = k2/k (secondary spring)",
    "xi0": "xi0 (damping ratio)",
    "gamma": "gamma = k0/k (cubic stiffness; < 0 softening)",
    "X0": "X0 (base amplitude)",
    "Omega_min": "Omega min",
    "Omega_max": "Omega max",
    "H": "H (harmonics of the balance)",
}

STYLESHEET = """
.zx-message { color: #b00020; font-size: 0.9em; margin-top: -6px; }
"""


def _entry_number(text) -> float:
    """An accepted entry's number (the explorer's inputs checked it already)."""
    return float(str(text).strip())


def _fmt(value: float, digits: int = DIGITS) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


class ParameterInput:
    """A numeric input: a slider (log or linear) and a typed entry, kept in step, and a
    message line under them for the value's error."""

    def __init__(self, name: str, value: float, on_change):
        lo, hi, scale = ex.SLIDERS[name]
        self.name, self.log = name, scale == "log"
        self._on_change = on_change
        self._syncing = False
        # the slider's ends on its step's grid, so that round values (xi0 = 0.1) are on it
        ends = (math.log10(lo), math.log10(hi)) if self.log else (lo, hi)
        start = math.floor(ends[0] / SLIDER_STEP + 1e-9) * SLIDER_STEP
        end = math.ceil(ends[1] / SLIDER_STEP - 1e-9) * SLIDER_STEP
        log_labels = CustomJSTickFormatter(
            code="return Number(Math.pow(10, tick).toPrecision(3)).toString()"
        )
        self.slider = pn.widgets.FloatSlider(
            label="",
            start=start,
            end=end,
            step=SLIDER_STEP,
            value=self._to_slider(value),
            show_value=False,
            css_classes=[f"zx-slider-{name}"],
            sizing_mode="stretch_width",
            **({"format": log_labels} if self.log else {}),
        )
        self.entry = pn.widgets.TextInput(
            label=LABELS[name],
            value=repr(float(value)),
            css_classes=[f"zx-input-{name}"],
            sizing_mode="stretch_width",
        )
        self.message = pn.pane.Str(
            "",
            css_classes=[f"zx-message-{name}", "zx-message"],
            visible=False,
            stylesheets=[STYLESHEET],
        )
        self.slider.param.watch(self._slid, "value")
        self.entry.param.watch(self._typed, "value")
        self.layout = pn.Column(self.entry, self.slider, self.message, sizing_mode="stretch_width")

    def _to_slider(self, value: float) -> float:
        lo, hi, _ = ex.SLIDERS[self.name]
        v = min(max(value, lo), hi) if math.isfinite(value) else lo
        return math.log10(v) if self.log and v > 0 else v

    @contextlib.contextmanager
    def _quiet(self):
        """Change the widgets without their watchers calling back."""
        self._syncing = True
        try:
            yield
        finally:
            self._syncing = False

    def _slid(self, event) -> None:
        if self._syncing:
            return
        value = float(f"{10.0**event.new if self.log else event.new:.4g}")
        with self._quiet():
            self.entry.value = repr(value)
        self._on_change(self.name, value)

    def _typed(self, event) -> None:
        if self._syncing:
            return
        if self._on_change(self.name, event.new):
            with self._quiet():
                self.slider.value = self._to_slider(_entry_number(event.new))

    def show(self, value: float) -> None:
        """Show an accepted ``value`` in both widgets, without calling back."""
        with self._quiet():
            self.entry.value = repr(float(value))
            self.slider.value = self._to_slider(float(value))

    def error(self, message: str) -> None:
        self.message.object = message
        self.message.visible = bool(message)


def _empty_lines() -> dict:
    return dict(Omega=[], Y=[])


class Explorer:
    """One page of the explorer (one per browser session or notebook cell).

    ``query`` is the URL's query (``{name: value}``) to open with; ``url`` whether to
    keep the page's URL in step with the inputs (a served page; not in a notebook).
    """

    def __init__(self, query: dict | None = None, url: bool = False):
        self.current, errors = ex.from_query(query or {})
        self._url = url
        self._busy = False
        self._dirty = False
        self._design_key: tuple | None = None
        self.curves: ex.Curves | None = None
        self.answers: ex.DesignAnswers | None = None
        self.verified: tuple | None = None  # (inputs, SweepResult) of the drawn sweep
        self._cancel: threading.Event | None = None
        self._doc = pn.state.curdoc  # the served page's document (None in a notebook)

        x = self.current
        self.inputs = {
            name: ParameterInput(name, getattr(x, name), self._changed) for name in ex.SLIDERS
        }
        self.H = pn.widgets.Select(
            label=LABELS["H"],
            options=[str(h) for h in ex.H_CHOICES],
            value=str(x.H),
            css_classes=["zx-input-H"],
            sizing_mode="stretch_width",
        )
        self.H.param.watch(lambda e: self._changed("H", e.new), "value")
        self.H_message = pn.pane.Str(
            "", css_classes=["zx-message-H", "zx-message"], visible=False, stylesheets=[STYLESHEET]
        )
        for name, message in errors.items():
            self._message(name, message)

        self.folds_text = pn.pane.Markdown(
            "", css_classes=["zx-folds"], sizing_mode="stretch_width"
        )
        self.design_text = pn.pane.Markdown(
            "computing the design answers ...",
            css_classes=["zx-design"],
            sizing_mode="stretch_width",
        )
        self.status_text = pn.pane.Markdown(
            "", css_classes=["zx-status"], sizing_mode="stretch_width"
        )

        self._sources: dict[tuple, ColumnDataSource] = {}
        self.fig_X = self._response_figure("X / X0 (transmissibility)", "X")
        self.fig_Z = self._response_figure("Z / X0 (relative)", "Z")
        self.fig_design = self._design_figure()

        self.verify_points = pn.widgets.IntInput(
            label="points",
            value=ex.VERIFY_POINTS,
            start=2,
            end=VERIFY_MAX_POINTS,
            width=90,
            css_classes=["zx-verify-points"],
        )
        self.verify_button = pn.widgets.Button(
            label="Verify (engine sweep, method auto)", color="primary", css_classes=["zx-verify"]
        )
        self.cancel_button = pn.widgets.Button(
            label="Cancel", disabled=True, css_classes=["zx-cancel"]
        )
        self.progress = pn.indicators.Progress(
            value=0, max=1, visible=False, width=200, css_classes=["zx-progress"]
        )
        self.verify_text = pn.pane.Markdown(
            "", css_classes=["zx-verify-status"], sizing_mode="stretch_width"
        )
        self.verify_button.on_click(self._verify)
        self.cancel_button.on_click(self._cancel_verify)

        self.download_csv = pn.widgets.FileDownload(
            callback=self._csv,
            filename="zener-explore.csv",
            label="CSV",
            css_classes=["zx-download-csv"],
        )
        self.download_png = pn.widgets.FileDownload(
            callback=lambda: self._picture("png"),
            filename="zener-explore.png",
            label="PNG",
            css_classes=["zx-download-png"],
        )
        self.download_svg = pn.widgets.FileDownload(
            callback=lambda: self._picture("svg"),
            filename="zener-explore.svg",
            label="SVG",
            css_classes=["zx-download-svg"],
        )

        sidebar = pn.Column(
            "### Isolator",
            *[self.inputs[k].layout for k in ("N", "xi0", "gamma", "X0")],
            "### Frequency range and balance",
            *[self.inputs[k].layout for k in ("Omega_min", "Omega_max")],
            self.H,
            self.H_message,
            "### Verify",
            pn.Row(self.verify_points, self.verify_button),
            pn.Row(self.cancel_button, self.progress),
            self.verify_text,
            "### Export",
            pn.Row(self.download_csv, self.download_png, self.download_svg),
            width=340,
        )
        main = pn.Column(
            self.status_text,
            pn.Row(
                pn.pane.Bokeh(self.fig_X, sizing_mode="stretch_width"),
                pn.pane.Bokeh(self.fig_Z, sizing_mode="stretch_width"),
                sizing_mode="stretch_width",
            ),
            pn.Row(self.folds_text, sizing_mode="stretch_width"),
            pn.pane.Bokeh(self.fig_design, sizing_mode="stretch_width"),
            self.design_text,
            sizing_mode="stretch_width",
        )
        self.layout = pn.Row(
            sidebar, main, sizing_mode="stretch_width", css_classes=["zx-explorer"]
        )
        # the first curves, computed here so that they are there when the page opens
        self._draw_curves(ex.curves(self.current))
        if self._served():  # the design answers (~150 ms) once it is open, off the loop
            pn.state.onload(lambda: pn.state.execute(self.refresh))
        else:
            self._draw_design(ex.design(self.current))

    # --- figures -------------------------------------------------------------------
    def _response_figure(self, title: str, which: str):
        f = figure(
            title=title,
            x_axis_type="log",
            y_axis_type="log",
            height=380,
            sizing_mode="stretch_width",
            x_axis_label="Omega",
            y_axis_label=f"{which} / X0",
            tools="pan,wheel_zoom,box_zoom,reset,save,hover",
            toolbar_location="above",
        )
        f.x_range = Range1d(self.current.Omega_min, self.current.Omega_max)
        legend_items = []
        for key, label, color in (
            ("linear", "linear Zener (eq. 6)", COLORS["linear"]),
            ("single", "single-harmonic balance", COLORS["single"]),
            ("multi", "multi-harmonic balance", COLORS["multi"]),
        ):
            # named, so that a test can read them from the page (Bokeh's get_model_by_name)
            stable = ColumnDataSource(_empty_lines(), name=f"{key}-{which}-stable")
            unstable = ColumnDataSource(_empty_lines(), name=f"{key}-{which}-unstable")
            self._sources[(which, key, "stable")] = stable
            self._sources[(which, key, "unstable")] = unstable
            width = 1.2 if key == "linear" else 2.0
            r1 = f.line("Omega", "Y", source=stable, color=color, line_width=width)
            r2 = f.line(
                "Omega", "Y", source=unstable, color=color, line_width=width, line_dash="dashed"
            )
            legend_items.append((label, [r1, r2]))
        for key, marker, color, label in (
            ("single", "x", COLORS["single"], "folds, single-harmonic"),
            ("multi", "circle", COLORS["multi"], "folds, multi-harmonic"),
        ):
            src = ColumnDataSource(_empty_lines(), name=f"{key}-{which}-folds")
            self._sources[(which, key, "folds")] = src
            r = f.scatter(
                "Omega",
                "Y",
                source=src,
                marker=marker,
                size=10,
                color=color,
                fill_alpha=0.3 if marker == "circle" else 1.0,
            )
            legend_items.append((label, [r]))
        ok = ColumnDataSource(_empty_lines(), name=f"verify-{which}-ok")
        escaped = ColumnDataSource(_empty_lines(), name=f"verify-{which}-escaped")
        self._sources[(which, "verify", "ok")] = ok
        self._sources[(which, "verify", "escaped")] = escaped
        r_ok = f.scatter("Omega", "Y", source=ok, marker="circle", size=6, color="black")
        r_esc = f.scatter(
            "Omega", "Y", source=escaped, marker="inverted_triangle", size=9, color="#ff7f0e"
        )
        legend_items.append(("engine sweep (auto)", [r_ok]))
        legend_items.append(("escaped (drawn at the top)", [r_esc]))
        if which == "X":  # one legend for both plots: same colours, and Z's lower left is busy
            legend = Legend(
                items=legend_items,
                click_policy="hide",
                label_text_font_size="8pt",
                location="bottom_left",
                background_fill_alpha=0.7,
                spacing=0,
                padding=4,
            )
            f.add_layout(legend, "center")
        return f

    def _design_figure(self):
        rows = ["optimum", "exact", "single-harmonic"]
        f = figure(
            title="Jump-free band and optimum of xi0 (for these N, gamma, X0)",
            x_axis_type="log",
            y_range=rows,
            x_range=Range1d(0.01, 10),
            height=190,
            sizing_mode="stretch_width",
            x_axis_label="xi0",
            tools="save",
            toolbar_location=None,
        )
        self._band = ColumnDataSource(dict(x0=[], x1=[], y=[]))
        self._optimum = ColumnDataSource(dict(x=[], y=[], label=[]))
        f.segment("x0", "y", "x1", "y", source=self._band, line_width=14, color="#9ecae1")
        f.scatter("x", "y", source=self._optimum, marker="diamond", size=14, color="#2ca02c")
        f.text(
            "x",
            "y",
            text="label",
            source=self._optimum,
            x_offset=8,
            y_offset=-18,
            text_font_size="9pt",
        )
        self._xi0_mark = Span(
            location=self.current.xi0, dimension="height", line_color="#d62728", line_width=2
        )
        f.add_layout(self._xi0_mark)
        return f

    # --- input changes -------------------------------------------------------------
    def _message(self, name: str, message: str) -> None:
        if name == "H":
            self.H_message.object = message
            self.H_message.visible = bool(message)
        else:
            self.inputs[name].error(message)

    def _clear_messages(self) -> None:
        for name in ex.DEFAULTS:
            self._message(name, "")

    def _changed(self, name: str, value) -> bool:
        """Take a new value of input ``name``: True if accepted (and a redraw scheduled),
        False if refused (its message shown, the picture kept)."""
        try:
            new = ex.with_inputs(self.current, **{name: value})
        except ex.InputError as e:
            # a reversed range is the fault of the end just typed
            range_fields = ("Omega_min", "Omega_max")
            self._message(name if {name, e.field} <= set(range_fields) else e.field, str(e))
            return False
        self._clear_messages()
        self.current = new
        for k, w in self.inputs.items():
            if k != name:
                w.show(getattr(new, k))
        if self._url and pn.state.location is not None:
            pn.state.location.update_query(**ex.query(new))
        self._schedule()
        return True

    def _served(self) -> bool:
        return self._doc is not None and self._doc.session_context is not None

    def _schedule(self) -> None:
        if self._served():
            pn.state.execute(self.refresh)
        else:  # a notebook without a server loop: compute here
            self._refresh_now()

    async def _apply(self, draw, *args) -> None:
        """Run ``draw(*args)`` holding the page's document lock (Bokeh models may change
        only under it; the awaiting coroutine does not hold it), and wait for it."""
        if not self._served():
            draw(*args)
            return
        done = asyncio.get_running_loop().create_future()

        def locked():
            try:
                draw(*args)
            finally:
                if not done.done():
                    done.set_result(None)

        self._doc.add_next_tick_callback(locked)
        await done

    def _refresh_now(self) -> None:
        """:meth:`refresh` in the calling thread (no server loop)."""
        x = self.current
        try:
            self._draw_curves(ex.curves(x))
        except ex.InputError as e:
            self._message(e.field, str(e))
            return
        self._draw_design(ex.design(x) if x.design_key != self._design_key else self.answers)

    async def refresh(self) -> None:
        """Recompute for the current inputs off the event loop; if the inputs change
        meanwhile, compute again for the newest ones when this is done."""
        if self._busy:
            self._dirty = True
            return
        self._busy = True
        try:
            while True:
                self._dirty = False
                x = self.current
                try:
                    c = await asyncio.to_thread(ex.curves, x)
                except ex.InputError as e:  # a value the solver refuses: keep the picture
                    self._message(e.field, str(e))
                    return
                await self._apply(self._draw_curves, c)
                if self._dirty:
                    continue
                if x.design_key != self._design_key:
                    self.design_text.object = "computing the design answers ..."
                    d = await asyncio.to_thread(ex.design, x)
                    if self._dirty:
                        continue
                    await self._apply(self._draw_design, d)
                else:
                    await self._apply(self._draw_design, self.answers)
                if not self._dirty:
                    break
        except Exception as e:  # a bug: say so on the page, keep the last picture
            log.error("explorer: %s: %s", type(e).__name__, e)
            self.status_text.object = f"**Internal error** ({type(e).__name__}): {e}"
        finally:
            self._busy = False

    # --- drawing -------------------------------------------------------------------
    def _draw_curves(self, c: ex.Curves) -> None:
        x = c.inputs
        self.curves = c
        if self.verified is not None and self.verified[0] != x:
            self._clear_verified()
        responses = {"linear": c.linear, "single": c.single_harmonic, "multi": c.multi_harmonic}
        for which in ("X", "Z"):
            for key, r in responses.items():
                lines = getattr(r, which) if r is not None else None
                for part in ("stable", "unstable"):
                    src = self._sources[(which, key, part)]
                    if lines is None:
                        src.data = _empty_lines()
                    else:
                        src.data = dict(
                            Omega=getattr(lines, f"Omega_{part}"), Y=getattr(lines, f"Y_{part}")
                        )
                if key != "linear":
                    src = self._sources[(which, key, "folds")]
                    src.data = (
                        _empty_lines()
                        if r is None
                        else dict(Omega=r.fold_Omega, Y=getattr(r, f"fold_{which}"))
                    )
        for f in (self.fig_X, self.fig_Z):
            f.x_range.start, f.x_range.end = x.Omega_min, x.Omega_max
        self.status_text.object = f"**Multi-harmonic balance:** {c.message}" if c.message else ""
        self.folds_text.object = self._folds_markdown(c)

    def _folds_markdown(self, c: ex.Curves) -> str:
        def line(r: ex.Response | None, name: str) -> str:
            if r is None:
                return f"- {name}: not traced"
            if len(r.fold_Omega) == 0:
                return f"- {name}: no fold in the range (no jump)"
            points = ", ".join(
                f"Ω = {_fmt(W)} (X/X0 = {_fmt(X, 4)})" for W, X in zip(r.fold_Omega, r.fold_X)
            )
            return f"- {name}: {points}"

        H = f"H = {c.H}" + (", auto" if c.inputs.H == "auto" else "")
        return "\n".join(
            [
                "**Jump frequencies (folds)**",
                line(c.multi_harmonic, f"multi-harmonic ({H})"),
                line(c.single_harmonic, "single-harmonic"),
            ]
        )

    def _draw_design(self, d: ex.DesignAnswers | None) -> None:
        if d is None:
            return
        self.answers, self._design_key = d, self.current.design_key
        xi0 = self.current.xi0
        rows_x0, rows_x1, rows_y = [], [], []
        lo_hi = {"single-harmonic": d.band("single_harmonic"), "exact": d.band("exact")}
        for row, (lo, hi) in lo_hi.items():
            if math.isfinite(lo):
                rows_x0.append(lo)
                rows_x1.append(hi if math.isfinite(hi) else ex.OPEN_BAND_END)
                rows_y.append(row)
        self._band.data = dict(x0=rows_x0, x1=rows_x1, y=rows_y)
        opt = [(o.xi0, f"{o.objective}") for o in (d.optimum_X, d.optimum_Z) if o is not None]
        self._optimum.data = dict(
            x=[o[0] for o in opt], y=["optimum"] * len(opt), label=[o[1] for o in opt]
        )
        self._xi0_mark.location = xi0
        ends = [
            v
            for v in (*lo_hi["single-harmonic"], *lo_hi["exact"], *(o[0] for o in opt))
            if math.isfinite(v)
        ] + [xi0]
        self.fig_design.x_range.start, self.fig_design.x_range.end = min(ends) / 2, max(ends) * 2
        self.design_text.object = self._design_markdown(d, xi0)

    def _design_markdown(self, d: ex.DesignAnswers, xi0: float) -> str:
        (s_lo, s_hi), (e_lo, e_hi) = d.band("single_harmonic"), d.band("exact")

        def band(lo, hi):
            if not math.isfinite(lo):
                return "not found"
            return f"{_fmt(lo)} ≤ xi0 ≤ {_fmt(hi)}" if math.isfinite(hi) else f"xi0 ≥ {_fmt(lo)}"

        def optimum(o, name):
            if o is None:
                return (
                    f"| optimum xi0 for {name} | — | — | {d.messages.get('optimum_' + name, '')} |"
                )
            note = d.messages.get("optimum_" + name, "")
            return (
                f"| optimum xi0 for {name} | {_fmt(o.single_harmonic)} | {_fmt(o.xi0)} | "
                f"peak {name}/X0 = {_fmt(o.peak, 4)} at Ω = {_fmt(o.Omega, 4)}"
                + (f"; {note}" if note else "")
                + " |"
            )

        rows = [
            f"**Design answers** (exact: balance at H = {d.H}); current xi0 = {_fmt(xi0)}: "
            f"**{d.verdict(xi0)}**",
            "",
            "| | single-harmonic | exact | |",
            "|---|---|---|---|",
            f"| jump-free band | {band(s_lo, s_hi)} | {band(e_lo, e_hi)} | "
            f"{d.messages.get('jump_free', '')} |",
            optimum(d.optimum_X, "X"),
            optimum(d.optimum_Z, "Z"),
        ]
        return "\n".join(rows)

    # --- verification --------------------------------------------------------------
    def _clear_verified(self) -> None:
        self.verified = None
        for which in ("X", "Z"):
            self._sources[(which, "verify", "ok")].data = _empty_lines()
            self._sources[(which, "verify", "escaped")].data = _empty_lines()
        self.verify_text.object = ""

    async def _verify(self, event=None) -> None:
        if self._cancel is not None:
            return
        x = self.current
        points = int(self.verify_points.value or ex.VERIFY_POINTS)
        cancel = threading.Event()
        self._cancel = cancel
        state = {"done": 0, "total": points}
        self.verify_button.disabled = True
        self.cancel_button.disabled = False
        self.progress.max, self.progress.value, self.progress.visible = points, 0, True
        self.verify_text.object = f"sweeping {points} frequencies ..."

        def progressed(done, total):
            state.update(done=done, total=total)

        def show_progress():
            self.progress.value = min(int(state["done"]), points)

        poll = pn.state.add_periodic_callback(show_progress, period=PROGRESS_PERIOD_MS)
        try:
            r = await asyncio.to_thread(ex.verify, x, points, progressed, cancel)
        except Exception as e:
            log.error("explorer verify: %s: %s", type(e).__name__, e)
            self.verify_text.object = f"**verify failed** ({type(e).__name__}): {e}"
            return
        finally:
            poll.stop()
            self._cancel = None
            self.verify_button.disabled = False
            self.cancel_button.disabled = True
            self.progress.visible = False
        await self._apply(self._draw_verified, x, r, cancel.is_set())

    def _cancel_verify(self, event=None) -> None:
        if self._cancel is not None:
            self._cancel.set()
            self.verify_text.object = "cancelling ..."

    def _draw_verified(self, x: ex.Inputs, r, cancelled: bool) -> None:
        if x != self.current:  # the inputs moved on while it ran: its points belong elsewhere
            head = "cancelled: " if cancelled else ""
            self.verify_text.object = (
                f"{head}the inputs changed during the sweep: its points were dropped"
            )
            return
        self.verified = (x, r)
        status = np.asarray(r.status)
        for which in ("X", "Z"):
            Y = np.asarray(getattr(r, which))
            ok = status == "ok"
            self._sources[(which, "verify", "ok")].data = dict(Omega=r.Omega[ok], Y=Y[ok])
            esc = status == "escaped"
            top = self._top(which)
            self._sources[(which, "verify", "escaped")].data = dict(
                Omega=r.Omega[esc], Y=np.full(int(esc.sum()), top)
            )
        counts = ", ".join(f"{n} {s}" for s, n in zip(*np.unique(status, return_counts=True)))
        head = "cancelled: " if cancelled else ""
        notes = [f"{s}: {STATUS_MESSAGES[s]}" for s in np.unique(status) if s not in ("ok",)]
        self.verify_text.object = (
            f"{head}{len(status)} frequencies: {counts} ({r.wall_time:.2f} s)"
            + "".join(f"\n- {n}" for n in notes)
        )

    def _top(self, which: str) -> float:
        """Where the escaped points are drawn: above every curve's highest point."""
        c = self.curves
        assert c is not None  # the page draws its first curves when it is built
        values = [
            np.nanmax(getattr(r, which).Y_stable, initial=0.0)
            for r in (c.linear, c.single_harmonic, c.multi_harmonic)
            if r is not None
        ]
        return 1.5 * max([v for v in values if math.isfinite(v)] or [1.0])

    # --- export --------------------------------------------------------------------
    def _csv(self):
        verified = self.verified[1] if self.verified is not None else None
        return io.StringIO(ex.to_csv(self.curves, verified))

    def _picture(self, fmt: str):
        verified = self.verified[1] if self.verified is not None else None
        fig = explorer_figure.draw(self.curves, self.answers, verified)
        out = io.BytesIO()
        fig.savefig(out, format=fmt, dpi=150)
        explorer_figure.close(fig)
        out.seek(0)
        return out


def _page(defaults: dict):
    """A new page for a browser session, opened at the URL's query (else ``defaults``)."""
    args = pn.state.session_args or {}
    query = {k: (v[0].decode() if isinstance(v[0], bytes) else v[0]) for k, v in args.items() if v}
    return Explorer(query or defaults, url=True).layout


def explore(**inputs):
    """The explorer in a Jupyter cell (or any Panel context): returns the page, opened at
    ``inputs`` (N, xi0, gamma, X0, Omega_min, Omega_max, H; default Fig. 18 (a)).
    Raises ValueError (:class:`zener._studies.explorer.InputError`) naming a bad input."""
    x = ex.inputs(**inputs)
    pn.extension()
    return Explorer(ex.query(x)).layout


def serve(port: int = 5006, address: str = "localhost", show: bool = True, **inputs) -> None:
    """Serve the explorer at ``http://address:port/`` until interrupted (Ctrl-C), opening
    a browser tab at ``inputs`` if ``show``; pages opened without a query start there too.
    Raises ValueError naming a bad input before anything is served."""
    defaults = ex.query(ex.inputs(**inputs))
    query = f"?{urllib.parse.urlencode(defaults)}" if inputs else ""
    link = f"http://{address}:{port}/{query}"
    pn.extension()
    logging.getLogger("bokeh").setLevel(logging.WARNING)
    server = pn.serve(
        lambda: _page(defaults),
        port=port,
        address=address,
        show=False,
        title=TITLE,
        verbose=False,
        start=False,
        websocket_origin=[f"{address}:{port}", f"localhost:{port}", f"127.0.0.1:{port}"],
    )
    print(f"zener explore: serving {link} (Ctrl-C stops)", flush=True)
    if show:
        server.io_loop.add_callback(webbrowser.open, link)
    server.start()
    try:
        server.io_loop.start()
    finally:
        server.stop()
