"""Benchmark: the explorer's interaction budget (``zener explore``) on Fig. 18 (a) at H = 9.

Run from the repository root:

    python bench/bench_explorer.py    # writes bench/results/explorer.json and explorer.md

The budget (from the explorer's issue): from a slider change to the redrawn plot, at most
100 ms of server-side compute at H = 9 on Fig. 18 (a) (N = 3, xi0 = 0.1, gamma = -0.1,
X0 = 1, Omega 0.1 to 100); heavier work (verify) never blocks the page.  Three parts:

- A slider step of xi0, server side: an ``Explorer()`` in this process (no server loop, so
  ``_changed`` recomputes synchronously: input check, ``ex.curves``, drawing into the Bokeh
  sources; the design answers are reused, they do not depend on xi0) driven over a drag
  (41 values log-spaced 0.08 to 0.125 and back), each call timed (wall and CPU): median,
  90th percentile, max against the budget; the median broken down into ``ex.curves``
  alone, ``zener.hb.continuation`` alone and ``_draw_curves`` alone.
- A slider step of gamma (0.01 at a time): the design answers are recomputed each time.
  In this process they run in the same call; the served page draws the curves first and
  computes the design answers afterwards, off the event loop, so the curves part is the
  one the budget is about and the design part is reported apart.
- End to end in headless Chromium (Debian's, /usr/lib/chromium/chromium; skipped without
  it): ``zener explore`` as a subprocess, Playwright pressing ArrowRight on the xi0
  slider's handle 20 times, each timed until the printed folds change (websocket and
  rendering included: a browser round trip, not the server budget); then the same 5 times
  while a verification sweep (400 points, Omega_max 1000) runs, which shows whether the
  sweep blocks the page; then the sweep is cancelled.

BLAS is pinned to one thread (the curves are small dense solves).  Not a test: nothing
here asserts a time; the pass / fail text only compares the run's numbers to the budget.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import socket  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402
from unittest import mock  # noqa: E402

import numpy as np  # noqa: E402
from _common import REPO_DIR, RESULTS_DIR, describe_machine, load, machine_sentence, write_results  # noqa: E402

from zener import hb  # noqa: E402
from zener._app.explorer import Explorer  # noqa: E402
from zener._solvers import harmonic_balance  # noqa: E402
from zener._studies import explorer as ex  # noqa: E402

BUDGET_S = 0.100
RANGE = (0.1, 100.0)
H = 9
XI0_DRAG = np.geomspace(0.08, 0.125, 41)
GAMMA_STEPS = np.round(np.concatenate([np.arange(-0.09, -0.045, 0.01),     # -0.09 .. -0.05
                                       np.arange(-0.06, -0.155, -0.01),    # back to -0.15
                                       np.arange(-0.14, -0.095, 0.01)]), 2)  # and to -0.10
BROWSER_STEPS = 20
VERIFY_STEPS = 5
VERIFY_POINTS = 400
VERIFY_OMEGA_MAX = 1000
CHROMIUM = Path("/usr/lib/chromium/chromium")
ZENER = REPO_DIR / ".venv" / "bin" / "zener"
# a Panel pane's text: its shadow root's children but the stylesheets
PANE_TEXT = ("e => Array.from((e.shadowRoot || e).children).filter(c => c.tagName !== 'STYLE')"
             ".map(c => c.innerText).join('\\n')")


def stats(values) -> dict:
    """Median, 90th percentile (linear interpolation) and max of ``values`` (seconds)."""
    a = np.asarray(values, float)
    return {"median_s": float(np.median(a)), "p90_s": float(np.percentile(a, 90)),
            "max_s": float(a.max()), "n": len(a)}


def timed(fn):
    """``(wall, cpu, result)`` of one call of ``fn()``."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


# --------------------------------------------------------------------------- server side


def xi0_drag() -> dict:
    """Every ``_changed("xi0", v)`` of the drag timed, then each part alone on the same values."""
    app = Explorer()  # Fig. 18 (a) at H = 9: the page's defaults
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        app._changed("xi0", XI0_DRAG[0])  # the jump to the drag's start: not a slider step
    values = np.concatenate([XI0_DRAG[1:], XI0_DRAG[-2::-1]])
    walls, cpus, warned = [], [], 0
    for v in values:
        wall, cpu, _ = timed(lambda v=v: app._changed("xi0", float(v)))
        walls.append(wall)
        cpus.append(cpu)
        # the balance's "not converged at this H" note, shown on the page above the plots
        warned += "not converged" in app.curves.message
    # the parts, each alone over the same values (median over them)
    parts = {"curves": [], "continuation": [], "draw": []}
    xs = [ex.with_inputs(app.current, xi0=float(v)) for v in values]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # hb.continuation alone warns
        for x in xs:
            wall, _, c = timed(lambda x=x: ex.curves(x))
            parts["curves"].append(wall)
            parts["continuation"].append(timed(lambda x=x: hb.continuation(x.params, RANGE,
                                                                            H=H))[0])
            parts["draw"].append(timed(lambda c=c: app._draw_curves(c))[0])
        # how many continuations each ex.curves runs (up only, or up and down); untimed
        runs = []
        with mock.patch.object(harmonic_balance, "continuation",
                               wraps=harmonic_balance.continuation) as spy:
            for x in xs:
                spy.reset_mock()
                c = ex.curves(x)
                runs.append(spy.call_count)
    return {"values": values.tolist(), "walls": walls, "cpus": cpus, "wall": stats(walls),
            "cpu": stats(cpus), "calls_warned": warned,
            "parts_median_s": {k: float(np.median(v)) for k, v in parts.items()},
            "continuations_per_curves": sorted(set(runs)),
            "points": len(c.multi_harmonic.table["Omega"]), "folds": app.folds_text.object}


def gamma_steps() -> dict:
    """Every ``_changed("gamma", g)`` timed (curves, drawing and design answers in one call
    here), then the curves with their drawing and the design answers alone at each g."""
    app = Explorer()
    walls, cpus, messages = [], [], set()
    plot, plot_cpu, design, design_cpu = [], [], [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for g in GAMMA_STEPS:
            wall, cpu, _ = timed(lambda g=g: app._changed("gamma", float(g)))
            walls.append(wall)
            cpus.append(cpu)
            x = app.current
            w_c, c_c, c = timed(lambda x=x: ex.curves(x))
            w_p, c_p, _ = timed(lambda c=c: app._draw_curves(c))
            plot.append(w_c + w_p)
            plot_cpu.append(c_c + c_p)
            w_d, c_d, d = timed(lambda x=x: ex.design(x))
            design.append(w_d)
            design_cpu.append(c_d)
            messages.update(f"gamma {g:g}: {k}: {m}" for k, m in d.messages.items())
    return {"values": GAMMA_STEPS.tolist(), "walls": walls, "cpus": cpus, "wall": stats(walls),
            "cpu": stats(cpus), "plot": stats(plot), "plot_cpu": stats(plot_cpu),
            "design": stats(design), "design_cpu": stats(design_cpu),
            "design_messages": sorted(messages)}


# --------------------------------------------------------------------------- the browser


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def start_server(port: int, logfile) -> subprocess.Popen:
    """``zener explore`` on ``port``, its output into ``logfile``, once it says it serves."""
    server = subprocess.Popen([str(ZENER), "explore", "--port", str(port), "--no-show"],
                              stdout=logfile, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 60
    while "serving" not in Path(logfile.name).read_text():
        if server.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"zener explore did not start: {Path(logfile.name).read_text()}")
        time.sleep(0.1)
    return server


def browser() -> dict:
    """Round trips in headless Chromium: ArrowRight on the xi0 slider to changed folds."""
    if not CHROMIUM.exists():
        return {"skipped": "no chromium"}
    if not ZENER.exists():
        return {"skipped": f"no {ZENER}"}
    from playwright.sync_api import sync_playwright

    port = free_port()
    out: dict = {"port": port}
    with tempfile.NamedTemporaryFile("w+", suffix=".log") as logfile:
        server = start_server(port, logfile)
        try:
            with sync_playwright() as pw:
                chrome = pw.chromium.launch(executable_path=str(CHROMIUM), args=["--no-sandbox"])
                try:
                    out.update(browser_session(chrome.new_page(), port))
                finally:
                    chrome.close()
        finally:
            server.terminate()
            server.wait(10)
            log_text = Path(logfile.name).read_text()
            out["server_log_warnings"] = log_text.count("RuntimeWarning")
    return out


def browser_session(page, port: int) -> dict:
    def text(loc) -> str:
        return loc.evaluate(PANE_TEXT).strip()

    folds, status = page.locator(".zx-folds"), page.locator(".zx-verify-status")
    xi0 = page.locator(".zx-input-xi0 input")
    t0 = time.perf_counter()
    page.goto(f"http://localhost:{port}/")
    page.wait_for_function(f"e => ({PANE_TEXT})(e).includes('multi-harmonic')",
                           arg=folds.element_handle())
    opened = time.perf_counter() - t0
    handle = page.locator(".zx-slider-xi0 .noUi-handle")
    # in the page: the time of the key press and of the folds pane's first change after it
    # (performance.now), so that Playwright's own messaging can be told apart
    page.evaluate("""([h, f]) => {
        window.zxKey = 0; window.zxFold = 0;
        h.addEventListener('keydown', () => {
            window.zxKey = performance.now(); window.zxFold = 0; }, true);
        new MutationObserver(() => { if (window.zxKey && !window.zxFold)
                                         window.zxFold = performance.now(); })
            .observe(f.shadowRoot || f, {subtree: true, childList: true, characterData: true});
    }""", [handle.element_handle(), folds.element_handle()])

    def step() -> tuple:
        """One ArrowRight on the focused xi0 handle, timed until the folds' text changes
        (and the same in the page); then a pause (untimed) so that the design pane's update
        lands before the next."""
        handle.focus()
        before = text(folds)
        t = time.perf_counter()
        handle.press("ArrowRight")
        page.wait_for_function(f"([e, b]) => ({PANE_TEXT})(e).trim() !== b",
                               arg=[folds.element_handle(), before], polling="raf")
        dt = time.perf_counter() - t
        in_page = page.evaluate("() => window.zxFold - window.zxKey") / 1e3
        time.sleep(0.3)
        return dt, in_page

    xi0_start = xi0.input_value()
    idle, idle_page = zip(*[step() for _ in range(BROWSER_STEPS)])
    xi0_end = xi0.input_value()

    # a long verification sweep, and slider steps while it runs
    omega_max = page.locator(".zx-input-Omega_max input")
    omega_max.fill(str(VERIFY_OMEGA_MAX))
    omega_max.press("Enter")
    page.wait_for_function(  # the plots' x ranges follow once the new curves are drawn
        "m => { for (const r of Bokeh.documents[0].all_models) "
        "if (r.constructor.__name__ === 'Range1d' && r.end === m) return true; return false; }",
        arg=VERIFY_OMEGA_MAX)
    points = page.locator(".zx-verify-points input")
    points.fill(str(VERIFY_POINTS))
    points.press("Enter")
    page.locator(".zx-verify button").click()
    page.wait_for_function(f"e => ({PANE_TEXT})(e).includes('sweeping')",
                           arg=status.element_handle())
    during, during_page = zip(*[step() for _ in range(VERIFY_STEPS)])
    status_before_cancel = text(status)
    progress = page.locator(".zx-progress progress").evaluate("e => [e.value, e.max]")
    t = time.perf_counter()
    page.locator(".zx-cancel button").click()
    # the status settles on the sweep's outcome: wait for neither "sweeping" nor "cancelling"
    page.wait_for_function(
        f"e => {{ const t = ({PANE_TEXT})(e); return t.trim() !== '' && "
        "!t.includes('sweeping') && !t.includes('cancelling'); }",
        arg=status.element_handle(), timeout=120_000)
    cancel_s = time.perf_counter() - t
    final = text(status)
    return {"open_s": opened, "xi0_start": xi0_start, "xi0_end": xi0_end,
            "idle_walls": idle, "idle": stats(idle), "idle_in_page": stats(idle_page),
            "during_verify_walls": during, "during_verify": stats(during),
            "during_verify_in_page": stats(during_page),
            "status_before_cancel": status_before_cancel, "progress_before_cancel": progress,
            "cancel_to_status_s": cancel_s, "final_status": final,
            "said_cancelled": "cancelled" in final}


# --------------------------------------------------------------------------- the report


def ms(s: float) -> str:
    return f"{s * 1e3:.1f} ms"


def verdict(s: float) -> str:
    return (f"**within** the {ms(BUDGET_S)} budget" if s <= BUDGET_S
            else f"**over** the {ms(BUDGET_S)} budget")


def markdown(r: dict) -> str:
    m, d, g, b = r["machine"], r["xi0"], r["gamma"], r["browser"]
    p = d["parts_median_s"]
    lines = [
        "# The explorer's interaction budget on Fig. 18 (a) at H = 9",
        "",
        machine_sentence("bench_explorer.py", m)
        + f"load {r['load_end']:.2f} at the end; N = 3, xi0 = 0.1, gamma = -0.1, X0 = 1, "
        f"Omega {RANGE[0]:g} to {RANGE[1]:g}, H = {H}; BLAS on one thread.  One run; the budget: "
        f"at most {ms(BUDGET_S)} of server-side compute from a slider change to the redrawn "
        "plot.",
        "",
        "## A slider step of xi0, server side",
        "",
        f"`Explorer()` in this process, `_changed(\"xi0\", v)` over a drag of {d['wall']['n']} "
        f"steps (xi0 {XI0_DRAG[0]:g} to {XI0_DRAG[-1]:g}, {len(XI0_DRAG)} values log-spaced, and "
        "back): input check, `ex.curves` (linear and single-harmonic on 1500 frequencies, "
        "multi-harmonic balance), drawing into the sources; the design answers reused.",
        "",
        "| | median | 90th percentile | max |",
        "|---|---|---|---|",
        f"| wall | {ms(d['wall']['median_s'])} | {ms(d['wall']['p90_s'])} | "
        f"{ms(d['wall']['max_s'])} |",
        f"| CPU | {ms(d['cpu']['median_s'])} | {ms(d['cpu']['p90_s'])} | "
        f"{ms(d['cpu']['max_s'])} |",
        "",
        f"Median {verdict(d['wall']['median_s'])}; max {verdict(d['wall']['max_s'])}.",
        "",
        "The median broken down (each part alone, over the same values):",
        "",
        "| part | median wall |",
        "|---|---|",
        f"| `ex.curves(x)` | {ms(p['curves'])} |",
        f"| of which `zener.hb.continuation(p, (0.1, 100), H=9)` | {ms(p['continuation'])} |",
        f"| `app._draw_curves(c)` | {ms(p['draw'])} |",
        "",
        f"`ex.curves` ran {' or '.join(map(str, d['continuations_per_curves']))} "
        f"continuation(s) per call ({d['points']} balance points at xi0 = "
        f"{d['values'][-1]:.4g}); "
        f"{d['calls_warned']} of the {d['wall']['n']} steps showed the balance's note on the "
        "page (a fold multiplier far from +1: not converged at H = 9, at low xi0).",
        "",
        "## A slider step of gamma, server side",
        "",
        f"`_changed(\"gamma\", g)` for g = {', '.join(f'{v:g}' for v in g['values'])} "
        "(0.01 a step): the design answers (`ex.design`: jump-free band, optimum damping for X "
        "and Z) depend on gamma and are recomputed every time.  Here, without a server loop, "
        "one call does it all; the served page draws the curves first and computes the design "
        "answers after, off the event loop (`asyncio.to_thread`), so the redrawn plot waits "
        "only for the curves part.",
        "",
        "| | median | 90th percentile | max |",
        "|---|---|---|---|",
        f"| `_changed` wall (curves, drawing and design) | {ms(g['wall']['median_s'])} | "
        f"{ms(g['wall']['p90_s'])} | {ms(g['wall']['max_s'])} |",
        f"| `_changed` CPU | {ms(g['cpu']['median_s'])} | {ms(g['cpu']['p90_s'])} | "
        f"{ms(g['cpu']['max_s'])} |",
        *(f"| {name} {kind} | {ms(g[key]['median_s'])} | {ms(g[key]['p90_s'])} | "
          f"{ms(g[key]['max_s'])} |"
          for name, base in (("curves part: `ex.curves` + `_draw_curves`, alone,", "plot"),
                             ("design part: `ex.design`, alone,", "design"))
          for kind, key in (("wall", base), ("CPU", base + "_cpu"))),
        "",
        f"Curves part (to the redrawn plot): median {verdict(g['plot']['median_s'])}, max "
        f"{verdict(g['plot']['max_s'])}.  The design answers follow "
        f"{ms(g['design']['median_s'])} later (median).",
    ]
    if g["design_messages"]:
        lines += ["", "Design answers not found: " + "; ".join(g["design_messages"]) + "."]
    lines += ["", "## End to end in headless Chromium", ""]
    if "skipped" in b:
        lines.append(f"Skipped: {b['skipped']}.")
        return "\n".join(lines) + "\n"
    lines += [
        f"`zener explore --port P --no-show` as a subprocess (the page opened in "
        f"{b['open_s']:.2f} s), Playwright on Debian's Chromium, headless, on the same "
        f"{m['cores']} cores as the server.  A round trip: ArrowRight on the focused xi0 "
        "slider handle (log10 xi0 + 0.005) until the text of the printed folds changes, "
        "timed with `time.perf_counter` around the key press and a `wait_for_function` "
        "polled at each animation frame; it holds the websocket, the server's compute and "
        "the rendering, so it is not the server budget.",
        "",
        "In the page: from the keydown event to the folds pane's first DOM change "
        "(`performance.now`, a MutationObserver), without Playwright's messaging.",
        "",
        "| round trip | steps | median | max | in the page: median | max |",
        "|---|---|---|---|---|---|",
        f"| idle page (xi0 {b['xi0_start']} to {b['xi0_end']}) | {b['idle']['n']} | "
        f"{ms(b['idle']['median_s'])} | {ms(b['idle']['max_s'])} | "
        f"{ms(b['idle_in_page']['median_s'])} | {ms(b['idle_in_page']['max_s'])} |",
        f"| while a verify sweep runs ({VERIFY_POINTS} points, Omega_max = {VERIFY_OMEGA_MAX}) | "
        f"{b['during_verify']['n']} | {ms(b['during_verify']['median_s'])} | "
        f"{ms(b['during_verify']['max_s'])} | {ms(b['during_verify_in_page']['median_s'])} | "
        f"{ms(b['during_verify_in_page']['max_s'])} |",
        "",
        f"Each round trip of the idle page, in order: "
        f"{', '.join(f'{w * 1e3:.0f}' for w in b['idle_walls'])} ms; during the sweep: "
        f"{', '.join(f'{w * 1e3:.0f}' for w in b['during_verify_walls'])} ms.",
        "",
        f"The verify status before cancel: \"{b['status_before_cancel']}\" (progress "
        f"{b['progress_before_cancel'][0]} of {b['progress_before_cancel'][1]}); after the cancel "
        f"button, {b['cancel_to_status_s']:.2f} s until it settled on: "
        f"\"{b['final_status'].splitlines()[0]}\""
        + (" (it says cancelled)." if b["said_cancelled"] else
           " (it does not say cancelled: the xi0 steps changed the inputs during the sweep, "
           "so its points were dropped, and that message replaces the cancellation's)."
           if "inputs changed" in b["final_status"] else " (it does not say cancelled)."),
        "",
        f"The server's log held {b['server_log_warnings']} RuntimeWarning(s) of the balance.",
    ]
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--outdir", default=RESULTS_DIR)
    ap.add_argument("--no-browser", action="store_true", help="the server-side parts only")
    args = ap.parse_args(argv)
    machine = describe_machine()
    if machine["load"] > 0.5 * (machine["cores"] or 1):
        print(f"warning: load average {machine['load']:.2f}: the machine is busy, timings "
              "will be noisy", flush=True)
    result = {"machine": machine, "budget_s": BUDGET_S, "H": H, "Omega_range": RANGE}
    result["xi0"] = xi0_drag()
    print(f"xi0 step: median {ms(result['xi0']['wall']['median_s'])}", flush=True)
    result["gamma"] = gamma_steps()
    print(f"gamma step: median {ms(result['gamma']['wall']['median_s'])}", flush=True)
    result["browser"] = {"skipped": "--no-browser"} if args.no_browser else browser()
    result["load_end"] = load()
    text = markdown(result)
    write_results(args.outdir, "explorer", result, text)
    print(text)


if __name__ == "__main__":
    main()
