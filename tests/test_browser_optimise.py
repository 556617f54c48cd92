"""Browser tests of the optimiser tab and the "nearest clicks" buttons (issue 13) in headless
Debian Chromium (dash_duo + selenium).

Select one with ``-k``: optimise_cancel, optimise_apply, optimise_nearest, optimise_moves.
The optimisations are kept small (few adjusters unlocked, a small budget): the machine is shared.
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
from test_baseline_helpers import confirm_proposal
from test_dashboard_browser import no_console_errors as _no_console_errors
from test_dashboard_browser import start

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
SLOW = 180          # the machine is shared; one candidate costs a lap and a rig run
PROGRESS_RE = re.compile(r"(\d+) of ≤ (\d+) candidates · (\d+) laps · best objective "
                         r"(\d+\.\d{4})")


@pytest.fixture(scope="module", autouse=True)
def warm_numba_kernels():
    """Load the numba kernels in the test process first (the job's process forks from it)."""
    car = dv.Vehicle.v8_supercar()
    front = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv")
    rear = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv")
    setup = dv.Setup.from_clicks(car, front, rear)
    dv.simulate_lap(setup)
    dv.seven_post_cpl(car, setup=setup, method="time")


def _sid(d):
    return json.dumps(d, sort_keys=True, separators=(",", ":"))


def _thumb(duo, axle="front", adj="ls_bump"):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]);"
        "return e ? e.querySelector('[role=\"slider\"]') : null;",
        _sid({"type": "click", "axle": axle, "adjuster": adj}))


def _slider(duo, axle="front", adj="ls_bump"):
    t = _thumb(duo, axle, adj)
    return None if t is None else int(float(t.get_attribute("aria-valuenow")))


def _sliders(duo):
    """axle -> "LS bump/HS bump/LS rebound/HS rebound" clicks shown on the sliders."""
    return {axle: "/".join(str(_slider(duo, axle, a)) for a in dv.ADJUSTERS)
            for axle in dv.AXLES}


def _readouts(duo):
    """axle -> clicks the readouts under the sliders name (they follow the session store)."""
    out = {}
    for axle in dv.AXLES:
        got = []
        for a in dv.ADJUSTERS:
            txt = _text(duo, _sid({"type": "click-readout", "axle": axle, "adjuster": a})) or ""
            got.append(txt.split(" clicks")[0])
        out[axle] = "/".join(got)
    return out


def _text(duo, el_id):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]); return e ? e.textContent : null;", el_id)


def _idle(driver):
    return driver.execute_script(
        "return !document.querySelector('[data-dash-is-loading=\"true\"]') && "
        "!document.querySelector('._dash-loading-callback');")


def _move(duo, key=Keys.ARROW_RIGHT, axle="front", adj="ls_bump"):
    v0 = _slider(duo, axle, adj)
    _thumb(duo, axle, adj).send_keys(key)
    until(lambda: _slider(duo, axle, adj) != v0, timeout=SLOW)


def open_tab(duo):
    duo.find_element("#tab-optimise").click()
    duo.wait_for_element("#button-optimise", timeout=SLOW)


def _lock(duo, axle, adjusters):
    boxes = duo.driver.find_elements("css selector", f"#check-optimise-lock-{axle} input")
    for box, adj in zip(boxes, dv.ADJUSTERS):
        if adj in adjusters and not box.is_selected():
            box.click()


def _type(duo, el_id, value):
    el = duo.find_element(f"#{el_id}")
    duo.clear_input(el)
    el.send_keys(str(value))
    until(lambda: duo.find_element(f"#{el_id}").get_attribute("value") == str(value),
          timeout=SLOW)


def _best_row(duo):
    """Cells of the candidates table's best row (marked "best")."""
    return duo.driver.execute_script(
        "var rows = document.querySelectorAll('#table-optimise tbody tr');"
        "for (var i = 0; i < rows.length; i++) { var c = rows[i].querySelectorAll('td');"
        "  if (c[c.length - 1].textContent === 'best') {"
        "    return Array.prototype.map.call(c, function (x) { return x.textContent; }); } }"
        "return null;")


def _wait_done(duo):
    until(lambda: not duo.find_element("#optimise-running").is_displayed(), timeout=SLOW)
    until(lambda: not duo.find_element("#button-optimise").get_attribute("disabled"),
          timeout=SLOW)


# ---------------------------------------------------------------------------------------------
def test_optimise_cancel(dash_duo):
    """A running optimisation shows its progress moving (candidates, laps, best objective), and
    "Cancel" stops it cleanly with the best so far shown and applicable."""
    start(dash_duo)
    open_tab(dash_duo)
    _lock(dash_duo, "rear", ["hs_bump", "hs_rebound"])
    dash_duo.find_element("#button-optimise").click()
    until(lambda: dash_duo.find_element("#optimise-running").is_displayed(), timeout=SLOW)
    seen = []

    def moved():
        m = PROGRESS_RE.search(_text(dash_duo, "optimise-progress-label") or "")
        if m and (not seen or seen[-1] != m.groups()):
            seen.append(m.groups())
        return len(seen) >= 2
    until(moved, timeout=SLOW, poll=0.1)
    assert int(seen[-1][0]) > int(seen[0][0]) and seen[0][1] == "400", seen
    value = dash_duo.find_element("#progress-optimise").get_attribute("value")
    assert float(value) >= 1.0
    cancel = dash_duo.find_element("#button-cancel-optimise")
    assert not cancel.get_attribute("disabled")
    cancel.click()
    dash_duo.wait_for_contains_text("#optimise-status", "cancelled: best so far", timeout=SLOW)
    _wait_done(dash_duo)
    status = _text(dash_duo, "optimise-status")
    n = int(re.search(r"(\d+) candidates", status).group(1))
    assert int(seen[-1][0]) <= n < 400, (status, seen)       # stopped long before the budget
    assert _best_row(dash_duo) is not None
    assert not dash_duo.find_element("#button-apply-optimum").get_attribute("disabled")
    assert not _text(dash_duo, "alert-error")
    _no_console_errors(dash_duo)


def test_optimise_apply(dash_duo):
    """From a setup four clicks harder on the front LS bump, a small optimisation (front LS
    bump alone) finds a better setup; "Apply" pins the screen as the baseline and the sliders
    show the optimum's clicks."""
    start(dash_duo)
    for _ in range(4):
        _move(dash_duo, Keys.ARROW_LEFT)
    until(lambda: _idle(dash_duo.driver), timeout=SLOW)
    before = _sliders(dash_duo)
    assert before["front"].startswith("0/"), before
    open_tab(dash_duo)
    _lock(dash_duo, "front", ["hs_bump", "ls_rebound", "hs_rebound"])
    _lock(dash_duo, "rear", list(dv.ADJUSTERS))
    _type(dash_duo, "input-optimise-budget", 8)
    dash_duo.find_element("#button-optimise").click()
    dash_duo.wait_for_contains_text("#optimise-status", "optimum:", timeout=SLOW)
    _wait_done(dash_duo)
    best = _best_row(dash_duo)
    assert best is not None and best[0] != "0", best          # not the start
    front, rear = best[1], best[2]
    assert rear == before["rear"] and front != before["front"]
    assert front.split("/")[1:] == before["front"].split("/")[1:]     # only LS bump moved
    assert float(best[3]) < 2.0                                # below the start's objective
    dash_duo.find_element("#button-apply-optimum").click()
    confirm_proposal(dash_duo, "A")        # issue 26: the engineer says where the old setup goes
    until(lambda: _sliders(dash_duo) == {"front": front, "rear": rear}, timeout=SLOW)
    until(lambda: _readouts(dash_duo) == {"front": front, "rear": rear}, timeout=SLOW)
    dash_duo.wait_for_contains_text("#baseline-label", "kept", timeout=SLOW)
    label = _text(dash_duo, "baseline-label")
    assert f"front {before['front']}, rear {before['rear']}" in label, label
    dash_duo.wait_for_contains_text("#optimise-stale", "the sliders show this optimum",
                                    timeout=SLOW)
    assert not _text(dash_duo, "alert-error")
    _no_console_errors(dash_duo)


def test_optimise_bad_objective(dash_duo):
    """An impossible objective is refused in the banner before any job starts."""
    start(dash_duo)
    open_tab(dash_duo)
    _lock(dash_duo, "front", list(dv.ADJUSTERS))
    _lock(dash_duo, "rear", list(dv.ADJUSTERS))
    dash_duo.find_element("#button-optimise").click()
    dash_duo.wait_for_contains_text("#alert-error", "every adjuster is locked", timeout=SLOW)
    time.sleep(1.0)
    assert not dash_duo.find_element("#optimise-running").is_displayed()
    assert "press “Optimise”" in _text(dash_duo, "optimise-status")
    _no_console_errors(dash_duo)


def test_optimise_nearest(dash_duo):
    """The R and rig views' "Set nearest clicks to this optimum" move the sliders to the clicks
    they name, and pin nothing."""
    start(dash_duo)
    for tab, button, note in (("#tab-criterion", "#button-r-nearest-clicks", "r-nearest-note"),
                              ("#tab-rig", "#button-rig-nearest-clicks", "rig-nearest-note")):
        dash_duo.find_element(tab).click()
        until(lambda: _idle(dash_duo.driver), timeout=SLOW)
        dash_duo.find_element(button).click()
        confirm_proposal(dash_duo)         # issue 26: one confirmation step, no slot
        dash_duo.wait_for_contains_text(f"#{note}", "nothing pinned", timeout=SLOW)
        text = _text(dash_duo, note)
        want = dict(re.findall(r"(front|rear) \d+ N·s/m → clicks ([\d/]+)", text))
        assert set(want) == {"front", "rear"}, text
        until(lambda: _sliders(dash_duo) == want, timeout=SLOW)
        until(lambda: _readouts(dash_duo) == want, timeout=SLOW)     # the session moved too
    assert "no baseline pinned" in _text(dash_duo, "baseline-label")
    _no_console_errors(dash_duo)


from test_dashboard_browser import _COUNT_JS  # noqa: E402 (what a request answered)


def test_optimise_moves(dash_duo):
    """On the optimiser tab a slider move sends no request of the optimiser (its stale note is
    set in the browser) and at most 3 in all."""
    start(dash_duo)
    open_tab(dash_duo)
    until(lambda: _idle(dash_duo.driver), timeout=SLOW)
    dash_duo.driver.execute_script(_COUNT_JS)
    _move(dash_duo)
    time.sleep(0.5)
    until(lambda: _idle(dash_duo.driver), timeout=SLOW)
    time.sleep(0.5)
    sent = dash_duo.driver.execute_script("return window.__cb;")
    assert len(sent) <= 3, sent
    # the move's one answer writes the "what the browser shows" store (sent); no output of the
    # optimiser itself (its table, result, progress or the nearest clicks)
    assert not any("optimise" in o or "nearest" in o for o in sent), sent
    _no_console_errors(dash_duo)
