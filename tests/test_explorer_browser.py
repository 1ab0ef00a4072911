"""The explorer's page in a real browser: headless Chromium (Debian's ``chromium``, which
``make test`` installs) driven by Playwright against ``zener explore`` in a subprocess.

Without a Chromium these tests skip, unless ``ZENER_BROWSER_TESTS=required`` (as ``make
test`` sets), where they fail.  ``ZENER_SCREENSHOT=path.png`` saves the page as the first
test sees it (the docs' screenshot: ``make screenshot``).
"""
import os
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from zener import hb
from zener._studies import explorer as ex

CHROMIUM_PATHS = ("/usr/lib/chromium/chromium", "/usr/bin/chromium", "/usr/bin/chromium-browser")
START_TIMEOUT_S = 90
WAIT_MS = 30_000  # the longest any page change may take (a shared, loaded machine)


def _chromium():
    for path in [os.environ.get("ZENER_CHROMIUM", "")] + list(CHROMIUM_PATHS):
        if path and os.access(path, os.X_OK):
            return path
    return shutil.which("chromium")


def _require_browser(reason: str):
    if os.environ.get("ZENER_BROWSER_TESTS") == "required":
        pytest.fail(f"browser tests required (ZENER_BROWSER_TESTS=required), but {reason}")
    pytest.skip(reason)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """``zener explore`` on a free port; yields (base URL, path of its log)."""
    if _chromium() is None:
        _require_browser("no Chromium found (apt-get install chromium)")
    log_path = tmp_path_factory.mktemp("explore") / "server.log"
    port = _free_port()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "zener.cli", "explore", "--no-show", "--port", str(port)],
            stdout=log, stderr=subprocess.STDOUT,
        )
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        try:
            socket.create_connection(("localhost", port), timeout=1).close()
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                pytest.fail(f"zener explore did not start: {log_path.read_text()}")
            time.sleep(0.2)
    yield f"http://localhost:{port}/", log_path
    proc.terminate()
    proc.wait(timeout=30)


try:
    from playwright.sync_api import sync_playwright
except ImportError:  # the browser fixture skips (or fails where required)
    sync_playwright = None


@pytest.fixture(scope="module")
def browser(server):
    if sync_playwright is None:
        _require_browser("Playwright is not installed (pip install playwright)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=_chromium(), args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture
def page(browser, server):
    """A fresh page; after the test, no console error and no traceback in the server log."""
    url, log_path = server
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    pg = context.new_page()
    pg.set_default_timeout(WAIT_MS)
    pg.errors = []
    pg.on("console", lambda m: pg.errors.append(m.text) if m.type == "error" else None)
    pg.on("pageerror", lambda e: pg.errors.append(str(e)))
    yield pg
    context.close()
    assert pg.errors == []
    log = log_path.read_text()
    assert "Traceback" not in log and "ERROR" not in log, log


def open_page(pg, url):
    pg.goto(url)
    pg.wait_for_selector(".zx-folds >> text=Jump frequencies")


def text(pg, selector: str) -> str:
    """The visible text of a Panel pane (rendered into its shadow root)."""
    return pg.locator(selector).evaluate(
        "e => Array.from((e.shadowRoot || e).children)"
        ".filter(c => c.tagName !== 'STYLE').map(c => c.innerText).join('\\n')"
    )


def wait_text(pg, selector: str, predicate, what: str):
    deadline = time.monotonic() + WAIT_MS / 1000
    while True:
        t = text(pg, selector)
        if predicate(t):
            return t
        if time.monotonic() > deadline:
            raise AssertionError(f"{selector} never showed {what}; it shows: {t!r}")
        time.sleep(0.05)


def source(pg, name: str) -> dict:
    """The data of a named ColumnDataSource of the page, as the browser holds it."""
    return pg.evaluate(
        "name => { const m = Bokeh.documents[0].get_model_by_name(name);"
        " const data = m.data instanceof Map ? Array.from(m.data) : Object.entries(m.data);"
        " const d = {}; for (const [k, v] of data) d[k] = Array.from(v, x => x === null ? NaN : x);"
        " return d; }",
        name,
    )


def settled_value(pg, selector: str, initial: str, quiet_s: float = 1.0) -> str:
    """The value of an input once it has left ``initial`` and not changed for ``quiet_s``."""
    box = pg.locator(selector)
    deadline = time.monotonic() + WAIT_MS / 1000
    value, since = box.input_value(), time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(0.1)
        now = box.input_value()
        if now != value:
            value, since = now, time.monotonic()
        elif value != initial and time.monotonic() - since > quiet_s:
            return value
    raise AssertionError(f"{selector} did not settle away from {initial!r}: {value!r}")


def entry(pg, name: str, value: str):
    box = pg.locator(f".zx-input-{name} input")
    box.fill(value)
    box.press("Enter")


def printed_folds(W) -> list:
    return [f"Ω = {w:.6g}" for w in np.sort(W)]


def test_the_page_loads_with_fig18a_and_its_folds(page, server):
    open_page(page, server[0])
    folds = text(page, ".zx-folds")
    b = hb.continuation(ex.inputs().params, (0.1, 100.0), H=9)
    assert all(f in folds for f in printed_folds(b.folds.Omega))
    # the design answers follow the curves, computed once the page is open
    wait_text(page, ".zx-design", lambda t: "jumps (xi0 below the band)" in t, "the verdict")
    shot = os.environ.get("ZENER_SCREENSHOT")
    if shot:
        page.wait_for_timeout(1000)  # let the canvas settle
        page.screenshot(path=shot, full_page=True)


def test_moving_the_xi0_slider_redraws_the_curve_and_the_folds(page, server):
    open_page(page, server[0])
    before_folds = text(page, ".zx-folds")
    before = source(page, "multi-X-stable")
    handle = page.locator(".zx-slider-xi0 .noUi-handle")
    handle.focus()
    for _ in range(6):  # six steps of 0.005 in log10(xi0)
        handle.press("ArrowRight")
    xi0 = float(settled_value(page, ".zx-input-xi0 input", "0.1"))
    assert 0.1 < xi0 < 0.11  # six steps of 0.005 in log10 (the entry follows at 4 digits)
    expected = hb.continuation(ex.inputs(xi0=xi0).params, (0.1, 100.0), H=9)
    want = printed_folds(expected.folds.Omega)
    folds = wait_text(page, ".zx-folds", lambda t: t != before_folds and all(w in t for w in want),
                      f"the folds of xi0 = {xi0}: {want}")
    assert folds != before_folds
    after = source(page, "multi-X-stable")
    c = ex.curves(ex.inputs(xi0=xi0))
    np.testing.assert_allclose(after["Y"], c.multi_harmonic.X.Y_stable, rtol=1e-12)
    assert len(after["Y"]) != len(before["Y"]) or not np.allclose(after["Y"], before["Y"])


def test_an_invalid_entry_shows_its_message_and_keeps_the_picture(page, server):
    open_page(page, server[0])
    folds = text(page, ".zx-folds")
    before = source(page, "multi-X-stable")
    entry(page, "xi0", "0")
    wait_text(page, ".zx-message-xi0", lambda t: "xi0 must be > 0" in t, "its message")
    entry(page, "gamma", "soft")
    wait_text(page, ".zx-message-gamma", lambda t: "gamma must be a number" in t, "its message")
    entry(page, "Omega_max", "0.05")
    wait_text(page, ".zx-message-Omega_max", lambda t: "reversed" in t, "its message")
    page.wait_for_timeout(300)
    assert text(page, ".zx-folds") == folds
    np.testing.assert_array_equal(source(page, "multi-X-stable")["Y"], before["Y"])
    entry(page, "Omega_max", "50")  # a good value clears the messages
    wait_text(page, ".zx-message-xi0", lambda t: t.strip() == "", "no message")


def test_the_url_carries_the_state_and_a_shared_link_reopens_it(page, server, browser):
    open_page(page, server[0])
    entry(page, "gamma", "-0.15")
    entry(page, "X0", "0.8")
    page.wait_for_function("() => window.location.search.includes('X0=0.8')")
    assert "gamma=-0.15" in page.url
    link = page.url
    x = ex.inputs(gamma=-0.15, X0=0.8)
    want = printed_folds(hb.continuation(x.params, (0.1, 100.0), H=9).folds.Omega)
    wait_text(page, ".zx-folds", lambda t: all(w in t for w in want), f"the folds {want}")
    other = browser.new_page()
    try:
        open_page(other, link)
        assert other.locator(".zx-input-gamma input").input_value() == "-0.15"
        assert other.locator(".zx-input-X0 input").input_value() == "0.8"
        assert all(w in text(other, ".zx-folds") for w in want)
    finally:
        other.close()


def test_verify_overlays_the_engines_points_with_the_escaped_ones_marked(page, server):
    open_page(page, server[0] + "?Omega_min=0.5&Omega_max=1.0")
    page.locator(".zx-verify-points input").fill("12")
    page.locator(".zx-verify-points input").press("Enter")
    page.locator(".zx-verify button").click()
    status = wait_text(page, ".zx-verify-status", lambda t: "12 frequencies" in t, "the result")
    r = ex.verify(ex.inputs(Omega_min=0.5, Omega_max=1.0), points=12)
    ok, escaped = int((r.status == "ok").sum()), int((r.status == "escaped").sum())
    assert f"{ok} ok" in status and f"{escaped} escaped" in status and escaped > 0
    np.testing.assert_allclose(source(page, "verify-X-ok")["Y"], r.X[r.status == "ok"], rtol=1e-12)
    assert len(source(page, "verify-X-escaped")["Omega"]) == escaped


def test_verify_can_be_cancelled_and_never_blocks_the_page(page, server):
    open_page(page, server[0] + "?Omega_max=1000")
    page.locator(".zx-verify-points input").fill("2000")
    page.locator(".zx-verify-points input").press("Enter")
    page.locator(".zx-verify button").click()
    wait_text(page, ".zx-verify-status", lambda t: "sweeping 2000" in t, "the sweep running")
    # while it runs, the page still answers an input (and the sweep's points would then
    # belong to old inputs: it says so when it ends)
    before = text(page, ".zx-folds")
    entry(page, "xi0", "0.12")
    want = printed_folds(hb.continuation(ex.inputs(xi0=0.12, Omega_max=1000).params,
                                         (0.1, 1000.0), H=9).folds.Omega)
    wait_text(page, ".zx-folds", lambda t: t != before and all(w in t for w in want),
              "the new folds while the sweep runs")
    assert page.locator(".zx-cancel button").is_enabled()  # still running
    page.locator(".zx-cancel button").click()
    wait_text(page, ".zx-verify-status", lambda t: "dropped" in t, "the sweep's end")
    assert page.locator(".zx-verify button").is_enabled()
    # a second sweep, cancelled without changing anything: its finished points are drawn
    page.locator(".zx-verify button").click()
    wait_text(page, ".zx-verify-status", lambda t: "sweeping 2000" in t, "the sweep running")
    page.locator(".zx-cancel button").click()
    status = wait_text(page, ".zx-verify-status", lambda t: t.startswith("cancelled"), "cancelled")
    assert "2000 frequencies" in status and "cancelled" in status.split(":", 1)[1]
