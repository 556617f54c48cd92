"""Browser tests of the lap time (issue 15) in headless Debian Chromium (dash_duo + selenium).

Select one with ``-k``: laptime_strip, laptime_view, laptime_cancel, laptime_moves.
Every test ends with ``assert not dash_duo.get_logs()`` (no SEVERE browser-console entries).
"""

import json
import re
import time
from pathlib import Path

import pytest
from dash.testing.wait import until
from selenium.webdriver.common.keys import Keys

import dampviz as dv
from test_dashboard_browser import no_console_errors as _no_console_errors
from test_dashboard_browser import start

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
SLOW = 120          # the machine is shared; a sweep of 13 laps takes a few seconds of CPU
LAP_RE = re.compile(r"(\d+\.\d{3}) s")


@pytest.fixture(scope="module", autouse=True)
def warm_numba_kernels():
    """Load the numba kernels (and the grip lap's reference) in the test process first."""
    car = dv.Vehicle.v8_supercar()
    front = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv")
    rear = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv")
    setup = dv.Setup.from_clicks(car, front, rear)
    dv.simulate_lap(setup)
    dv.grip_lap(setup)


def _sid(d):
    return json.dumps(d, sort_keys=True, separators=(",", ":"))


def _thumb(duo, axle="front", adj="ls_bump"):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]);"
        "return e ? e.querySelector('[role=\"slider\"]') : null;",
        _sid({"type": "click", "axle": axle, "adjuster": adj}))


def _slider(duo):
    t = _thumb(duo)
    return None if t is None else int(float(t.get_attribute("aria-valuenow")))


def _text(duo, el_id):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]); return e ? e.textContent : null;", el_id)


def _traces(duo, graph_id):
    """Names of a rendered graph's traces as plotly holds them (None before it renders)."""
    return duo.driver.execute_script(
        "var g = document.getElementById(arguments[0]);"
        "if (!g) return null; var p = g.querySelector('.js-plotly-plot');"
        "if (!p || !p.data) return null; return p.data.map(function (t) {"
        "  return [t.name || '', t.type || 'scatter', (t.x || []).length]; });", graph_id)


def _idle(driver):
    return driver.execute_script(
        "return !document.querySelector('[data-dash-is-loading=\"true\"]') && "
        "!document.querySelector('._dash-loading-callback');")


def _move(duo, key=Keys.ARROW_RIGHT):
    v0 = _slider(duo)
    _thumb(duo).send_keys(key)
    until(lambda: _slider(duo) != v0, timeout=SLOW)


def press_lap_time(duo):
    duo.find_element("#button-laptime").click()
    until(lambda: LAP_RE.search(_text(duo, "laptime-strip") or ""), timeout=SLOW)
    until(lambda: not duo.find_element("#button-laptime").get_attribute("disabled"),
          timeout=SLOW)
    return float(LAP_RE.search(_text(duo, "laptime-strip")).group(1))


def _setup_on_screen(duo):
    fm = dv.DamperModel.from_csv(ROOT / "data/dampers/example_front.csv")
    rm = dv.DamperModel.from_csv(ROOT / "data/dampers/example_rear.csv")
    setup = dv.Setup.from_clicks(dv.Vehicle.v8_supercar(), fm, rm)
    return setup.with_clicks("front", "ls_bump", _slider(duo))


# ---------------------------------------------------------------------------------------------
def test_laptime_strip(dash_duo):
    """The strip shows the lap time on request, its change against the baseline, and says
    "stale" (in the browser, no request) once the slider moves."""
    start(dash_duo)
    assert "not computed" in _text(dash_duo, "laptime-strip")
    dash_duo.find_element("#button-pin-baseline").click()
    dash_duo.wait_for_contains_text("#baseline-label", "pinned", timeout=SLOW)
    _move(dash_duo)
    until(lambda: _idle(dash_duo.driver), timeout=SLOW)
    shown = press_lap_time(dash_duo)
    # the number is the core's grip lap of the setup on screen
    assert shown == pytest.approx(dv.grip_lap(_setup_on_screen(dash_duo)).lap_time_s, abs=6e-4)
    strip = _text(dash_duo, "laptime-strip")
    assert re.search(r"Δ [+-]\d+\.\d ms", strip), strip
    assert "stale" not in (_text(dash_duo, "laptime-status") or "")
    _move(dash_duo, Keys.ARROW_LEFT)
    until(lambda: "stale" in (_text(dash_duo, "laptime-status") or ""), timeout=SLOW)
    assert "stale" in dash_duo.find_element("#laptime-item").get_attribute("class")
    press_lap_time(dash_duo)
    until(lambda: "stale" not in (_text(dash_duo, "laptime-status") or ""), timeout=SLOW)
    _no_console_errors(dash_duo)


def test_laptime_view(dash_duo):
    """Every figure of the lap-time tab renders; the sweep runs in the background with a
    progress bar, and its plot marks the current setup and the fastest point."""
    start(dash_duo)
    dash_duo.find_element("#tab-laptime").click()
    dash_duo.wait_for_contains_text("#laptime-info", "press “Lap time”", timeout=SLOW)
    assert "no driver" in dash_duo.find_element(".laptime-limits").text
    press_lap_time(dash_duo)
    until(lambda: any(t[0] == "time lost per segment" for t in _traces(dash_duo,
                                                                      "graph-laptime-map") or []),
          timeout=SLOW)
    eff = _traces(dash_duo, "graph-laptime-efficiency")
    assert [t[0].split(" ")[0] for t in eff if t[1] == "bar"] == list(dv.CORNERS)
    dash_duo.wait_for_contains_text("#laptime-info", "converged in", timeout=SLOW)
    # the sweep: all damping only (13 laps)
    for box in dash_duo.driver.find_elements("css selector",
                                             "#check-laptime-sweep-adjusters input:checked"):
        box.click()
    # every progress answer the job sends is recorded in the page (not sampled by polling:
    # the last one, "lap 13 of 13", comes with the result, and a label shown between two polls
    # would be missed on a loaded machine)
    dash_duo.driver.execute_script(_PROGRESS_JS, "laptime-sweep-label")
    dash_duo.find_element("#button-laptime-sweep").click()
    until(lambda: dash_duo.find_element("#laptime-sweep-running").is_displayed(), timeout=SLOW)
    until(lambda: "laps in" in (_text(dash_duo, "laptime-sweep-status") or ""), timeout=SLOW)
    seen = dash_duo.driver.execute_script("return window.__progress")
    labels = [s for s in seen if re.fullmatch(r"lap \d+ of 13", s or "")]
    assert "lap 13 of 13" in labels, seen
    until(lambda: not dash_duo.find_element("#laptime-sweep-running").is_displayed(),
          timeout=SLOW)
    names = [t[0] for t in _traces(dash_duo, "graph-laptime-sweep")]
    assert {"all damping (Fig. 6-5)", "fastest, all damping (Fig. 6-5)",
            "current setup"} <= set(names), names
    assert not dash_duo.find_element("#button-laptime-sweep").get_attribute("disabled")
    # the setup moves: the sweep is marked stale in the browser
    _move(dash_duo)
    dash_duo.wait_for_contains_text("#laptime-sweep-stale", "stale", timeout=SLOW)
    _no_console_errors(dash_duo)


def test_laptime_cancel(dash_duo):
    """A running sweep can be cancelled: progress stops, the buttons come back, the figure keeps
    its placeholder and no error shows."""
    start(dash_duo)
    dash_duo.find_element("#tab-laptime").click()
    for box in dash_duo.driver.find_elements(
            "css selector", "#check-laptime-sweep-adjusters input:not(:checked)"):
        box.click()                                     # all four adjusters: 65 laps
    dash_duo.find_element("#button-laptime-sweep").click()
    until(lambda: re.fullmatch(r"lap [1-9]\d* of 65", _text(dash_duo, "laptime-sweep-label")
                               or ""), timeout=SLOW, poll=0.1)
    cancel = dash_duo.find_element("#button-laptime-sweep-cancel")
    assert not cancel.get_attribute("disabled")
    cancel.click()
    dash_duo.wait_for_contains_text("#laptime-sweep-status", "cancelled", timeout=SLOW)
    until(lambda: not dash_duo.find_element("#laptime-sweep-running").is_displayed(),
          timeout=SLOW)
    until(lambda: not dash_duo.find_element("#button-laptime-sweep").get_attribute("disabled"),
          timeout=SLOW)
    time.sleep(2.0)                                     # nothing arrives after the cancel
    assert _traces(dash_duo, "graph-laptime-sweep") in ([], None) or not any(
        t[0].startswith("all damping") for t in _traces(dash_duo, "graph-laptime-sweep"))
    assert "cancelled" in _text(dash_duo, "laptime-sweep-status")
    assert not _text(dash_duo, "alert-error")
    _no_console_errors(dash_duo)


#: record every text the progress label ``arguments[0]`` is sent (in the callbacks' answers)
#: or shown (in the DOM) into window.__progress
_PROGRESS_JS = r"""
var id = arguments[0], key = id + '.children';
window.__progress = [];
if (!window.__progressWrapped) {
  window.__progressWrapped = true;
  var orig = window.fetch;
  window.fetch = function (url, opts) {
    var p = orig.apply(this, arguments), u = String(url && url.url ? url.url : url);
    if (u.indexOf('_dash-update-component') >= 0) {
      p.then(function (r) {
        r.clone().json().then(function (j) {
          if (j && j.progress && j.progress[key] !== undefined) {
            window.__progress.push(j.progress[key]);
          }
        }, function () {});
      }, function () {});
    }
    return p;
  };
  var el = document.getElementById(id);
  new MutationObserver(function () { window.__progress.push(el.textContent); })
    .observe(el, {childList: true, characterData: true, subtree: true});
}
"""

from test_dashboard_browser import _COUNT_JS  # noqa: E402 (what a request answered)


def _requests_of(duo, action):
    duo.driver.execute_script(_COUNT_JS)
    action()
    time.sleep(0.5)
    until(lambda: _idle(duo.driver), timeout=SLOW)
    time.sleep(0.5)
    return duo.driver.execute_script("return window.__cb;")


def test_laptime_moves(dash_duo):
    """On the lap-time tab a slider move sends at most 3 requests (no grip lap: the stale note
    is set in the browser); on another tab it sends none for the lap-time view."""
    start(dash_duo)
    dash_duo.find_element("#tab-laptime").click()
    dash_duo.wait_for_contains_text("#laptime-info", "press “Lap time”", timeout=SLOW)
    press_lap_time(dash_duo)
    dash_duo.wait_for_contains_text("#laptime-info", "converged in", timeout=SLOW)
    sent = _requests_of(dash_duo, lambda: _move(dash_duo))
    assert 1 <= len(sent) <= 3, sent
    assert not any("laptime-strip." in o for o in sent), sent      # the strip is not recomputed
    dash_duo.wait_for_contains_text("#laptime-info", "has moved since", timeout=SLOW)
    dash_duo.find_element("#tab-frf").click()
    until(lambda: _idle(dash_duo.driver), timeout=SLOW)
    sent = _requests_of(dash_duo, lambda: _move(dash_duo, Keys.ARROW_LEFT))
    assert 1 <= len(sent) <= 3, sent
    assert not any("graph-laptime" in o or "laptime-info" in o for o in sent), sent
    _no_console_errors(dash_duo)
