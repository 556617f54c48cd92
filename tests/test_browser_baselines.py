"""Browser test of issue 14 item 2: three pinned setups (A, B, C) overlaid on the views with
distinct dash styles, the summary strip's reference, and the pins surviving a reload.
Headless Debian Chromium; ends with no SEVERE console entry."""

import json
from pathlib import Path

import pytest
from dash.testing.wait import until
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

from test_browser_session import _move, _persisted, _reload, _value
from test_dashboard_browser import (SLOW, idle, no_console_errors, open_tab, start, text_of,
                                    upload, warm_numba_kernels)  # noqa: F401 (module fixture)

pytestmark = pytest.mark.browser

_TRACES_JS = """
var g = document.getElementById(arguments[0]);
var p = g && g.querySelector('.js-plotly-plot');
if (!p || !p.data) { return null; }
return p.data.filter(function (t) { return t.mode !== 'markers'; }).map(function (t) {
    return [t.name || '', (t.line && t.line.dash) || 'solid', t.yaxis || 'y'];
});
"""


def _baseline_dashes(duo, graph_id, suffix):
    """{slot: set of dash styles} of the graph's traces named "... baseline <slot>"."""
    out = {}
    for name, dash, _ya in duo.driver.execute_script(_TRACES_JS, graph_id) or []:
        for slot in "ABC":
            if name.endswith(f"{suffix}{slot}"):
                out.setdefault(slot, set()).add(dash)
    return out


def _click_slot(duo, kind, slot):
    """Click a pattern-id slot button (Dash writes its id as sorted, compact JSON)."""
    cid = json.dumps({"slot": slot, "type": kind}, separators=(",", ":"), sort_keys=True)
    duo.driver.find_element(By.XPATH, f"//*[@id='{cid}']").click()


def _pin(duo, slot, n_lines):
    _click_slot(duo, "button-pin-slot", slot)
    until(lambda: text_of(duo, "#baseline-label").count("baseline pinned") == n_lines,
          timeout=10)


def test_three_baselines(dash_duo):
    start(dash_duo)
    open_tab(dash_duo, "tab-frf", "graph-frf")
    dash_duo.find_element("#button-pin-baseline").click()        # the reference slot: A
    until(lambda: text_of(dash_duo, "#baseline-label").startswith("A (dashed, reference)"),
          timeout=10)
    _move(dash_duo, "front", "ls_bump")
    _pin(dash_duo, "B", 2)
    _move(dash_duo, "front", "ls_bump")
    _pin(dash_duo, "C", 3)
    _move(dash_duo, "rear", "hs_rebound", Keys.ARROW_LEFT)
    want = {"A": {"dash"}, "B": {"dot"}, "C": {"dashdot"}}
    until(lambda: _baseline_dashes(dash_duo, "graph-frf", "· baseline ") == want, timeout=SLOW)
    label = text_of(dash_duo, "#baseline-label")
    assert label.splitlines()[1].startswith("B (dotted): baseline pinned"), label
    # the strip measures its changes against the chosen reference
    dash_duo.wait_for_contains_text("#summary-strip", "baseline A", timeout=SLOW)
    dash_duo.driver.find_element("css selector", "#radio-baseline-ref input[value='C']").click()
    dash_duo.wait_for_contains_text("#summary-strip", "baseline C", timeout=SLOW)
    until(lambda: "C (dash-dot, reference)" in text_of(dash_duo, "#baseline-label"), timeout=10)
    # the same pins on the other views
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    until(lambda: _baseline_dashes(dash_duo, "graph-damper-curves", "· baseline ") == want,
          timeout=SLOW)
    open_tab(dash_duo, "tab-criterion", "graph-criterion")
    until(lambda: _baseline_dashes(dash_duo, "graph-criterion", "· baseline ") == want,
          timeout=SLOW)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    until(lambda: _baseline_dashes(dash_duo, "graph-histogram", "baseline ") == want,
          timeout=SLOW)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    # a reload keeps the three pins and the reference
    until(lambda: sum(1 for v in ((_persisted(dash_duo) or {}).get("baselines") or {}).values()
                      if v) == 3, timeout=10)
    _reload(dash_duo)
    until(lambda: text_of(dash_duo, "#baseline-label").count("baseline pinned") == 3,
          timeout=SLOW)
    until(lambda: _value(dash_duo, "radio-baseline-ref") == "C", timeout=10)
    dash_duo.wait_for_contains_text("#summary-strip", "baseline C", timeout=SLOW)
    # clearing B takes it off the views; the reference stays C
    open_tab(dash_duo, "tab-frf", "graph-frf")
    _click_slot(dash_duo, "button-unpin-slot", "B")
    until(lambda: _baseline_dashes(dash_duo, "graph-frf", "· baseline ") ==
          {"A": {"dash"}, "C": {"dashdot"}}, timeout=SLOW)
    assert "B (" not in text_of(dash_duo, "#baseline-label")
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def _names(duo, graph_id):
    return [n for n, _d, _y in duo.driver.execute_script(_TRACES_JS, graph_id) or []]


def test_two_logs(dash_duo):
    """Two logs side by side: the first kept for comparison, the second uploaded, both drawn
    (the compared one named in the legend and given its own table); then the simulated lap
    beside the log."""
    root = Path(__file__).resolve().parents[1] / "data" / "logs"
    first, second = root / "simulated_lap_b5.txt", root / "simulated_lap_motec.csv"
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    upload(dash_duo, "upload-log", first)
    dash_duo.wait_for_contains_text("#hist-info", f"uploaded log {first.name}", timeout=SLOW)
    dash_duo.find_element("#button-hist-keep-log").click()
    dash_duo.wait_for_contains_text("#hist-kept-note", f"kept: {first.name}", timeout=10)
    dash_duo.wait_for_contains_text("#hist-info", "the kept log is the log shown", timeout=SLOW)
    upload(dash_duo, "upload-log", second)
    dash_duo.wait_for_contains_text("#hist-info", f"uploaded log {second.name}", timeout=SLOW)
    dash_duo.wait_for_contains_text("#hist-info", f"compared with uploaded log {first.name}",
                                    timeout=SLOW)
    until(lambda: f"compare: uploaded log {first.name}" in " ".join(
        _names(dash_duo, "graph-histogram")), timeout=SLOW)
    dash_duo.wait_for_contains_text("#table-hist-compare", f"Compared: uploaded log {first.name}",
                                    timeout=SLOW)
    assert "RR" in text_of(dash_duo, "#table-hist-compare")
    # the kept log and the choice survive a reload of the tab (they are in the saved session)
    dash_duo.driver.refresh()
    dash_duo.wait_for_contains_text("#hist-kept-note", f"kept: {first.name}", timeout=SLOW)
    dash_duo.wait_for_contains_text("#table-hist-compare", f"Compared: uploaded log {first.name}",
                                    timeout=SLOW)
    # the simulated lap beside the log
    dash_duo.driver.find_element("css selector", "#radio-hist-compare input[value='lap']").click()
    until(lambda: any(n.startswith("compare: simulated lap") for n in
                      _names(dash_duo, "graph-histogram")), timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)
