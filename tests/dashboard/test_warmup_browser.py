"""In the browser: a page loaded while the numba kernels are prepared shows the buttons that
start kernel work (warmup.KERNEL_BUTTONS) disabled beside the "preparing" note, and enables
them once the kernels are ready. Headless Chromium."""

import threading

import pytest
from dash.testing.wait import until

from dampviz.dashboard import create_app, ids, warmup
from test_dashboard_browser import open_tab

pytestmark = pytest.mark.browser


#: the tab each button is on (the lap-time button sits beside the strip, on every tab)
_TAB = {ids.BUTTON_LAPTIME: None, ids.LAPTIME_SWEEP_BUTTON: "tab-laptime",
        ids.BUTTON_OPTIMISE: "tab-optimise",
        ids.BUTTON_REPORT: "tab-sheet", ids.BUTTON_PRINT: "tab-sheet"}


def _disabled(duo):
    """{button: disabled} of every kernel button, opening each button's tab to read it (a tab's
    content is in the page only while the tab is open)."""
    out = {}
    for b in warmup.KERNEL_BUTTONS:
        if _TAB[b]:
            open_tab(duo, _TAB[b])
        until(lambda: duo.driver.execute_script(
            "return document.getElementById(arguments[0]) !== null;", b), timeout=30)
        out[b] = duo.driver.execute_script(
            "return document.getElementById(arguments[0]).disabled;", b)
    return out


def test_kernel_buttons_wait_for_the_kernels(dash_duo, monkeypatch):
    app = create_app(warm=False)                    # marks them ready: take that back
    monkeypatch.setattr(warmup, "_READY", threading.Event())
    dash_duo.start_server(app)
    dash_duo.wait_for_contains_text("#summary-strip", "preparing", timeout=30)
    assert set(_TAB) == set(warmup.KERNEL_BUTTONS)
    assert _disabled(dash_duo) == {b: True for b in warmup.KERNEL_BUTTONS}
    warmup.mark_ready()                              # the page's poll sees it within a second
    dash_duo.wait_for_contains_text("#summary-strip", "R front", timeout=120)
    assert _disabled(dash_duo) == {b: False for b in warmup.KERNEL_BUTTONS}
