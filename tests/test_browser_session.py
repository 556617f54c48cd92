"""Browser tests of issue 14 (sessions, undo, sheet exports, accessibility, theme, per-corner
cards) in headless Debian Chromium.

Select one with ``-k``: reload, undo, sessionfile, xlsx, csvresave, axe, theme, corners.
Every test ends with no SEVERE browser-console entry.
"""

import base64
import io
import json
import time
from pathlib import Path

import pytest
from dash.testing.wait import until
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.keys import Keys

import dampviz as dv
from test_baseline_helpers import confirm_proposal
from test_dashboard_browser import (SLOW, _thumb, idle, no_console_errors, open_tab, readout,
                                    slider_value, start, text_of, upload,
                                    warm_numba_kernels)  # noqa: F401 (module fixture)
from test_sheet_format import excel_resave

pytestmark = pytest.mark.browser
ROOT = Path(__file__).resolve().parents[1]


def _persisted(duo):
    return duo.driver.execute_script(
        "return JSON.parse(window.sessionStorage.getItem('store-persist'));")


def _value(duo, cid):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]); if (!e) return null;"
        "var i = e.querySelector('input:checked') || e.querySelector('input') || e;"
        "return i.value;", cid)


def _move(duo, axle, adj, key=Keys.ARROW_RIGHT):
    v = slider_value(duo, axle, adj)
    _thumb(duo, axle, adj).send_keys(key)
    nv = v + (1 if key == Keys.ARROW_RIGHT else -1)
    until(lambda: slider_value(duo, axle, adj) == nv, timeout=10)
    until(lambda: readout(duo, axle, adj).startswith(f"{nv} clicks"), timeout=SLOW)
    return nv


def _reload(duo):
    duo.driver.refresh()
    duo.wait_for_contains_text("#summary-strip", "R front", timeout=SLOW)
    until(lambda: slider_value(duo, "front", "ls_bump") is not None, timeout=SLOW)


def test_reload(dash_duo):
    """A reload keeps the setup, baseline, notes and view options; New session clears them."""
    start(dash_duo)
    d0 = slider_value(dash_duo, "front", "ls_bump")
    v1 = _move(dash_duo, "front", "ls_bump")
    dash_duo.find_element("#button-pin-baseline").click()
    until(lambda: "baseline pinned" in text_of(dash_duo, "#baseline-label"), timeout=10)
    v2 = _move(dash_duo, "rear", "hs_rebound", Keys.ARROW_LEFT)
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    dash_duo.driver.find_element("css selector", "#radio-curves-at input[value='wheel']").click()
    open_tab(dash_duo, "tab-sheet")
    notes = dash_duo.find_element("#input-sheet-notes")
    notes.send_keys("wet track, 12°C")
    notes.send_keys(Keys.TAB)
    until(lambda: (_persisted(dash_duo) or {}).get("notes") == "wet track, 12°C", timeout=10)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)

    _reload(dash_duo)
    until(lambda: slider_value(dash_duo, "front", "ls_bump") == v1, timeout=SLOW)
    until(lambda: slider_value(dash_duo, "rear", "hs_rebound") == v2, timeout=SLOW)
    assert readout(dash_duo, "rear", "hs_rebound").startswith(f"{v2} clicks")
    assert "baseline pinned" in text_of(dash_duo, "#baseline-label")
    until(lambda: dash_duo.find_element("#input-sheet-notes").get_attribute("value")
          == "wet track, 12°C", timeout=10)
    assert _persisted(dash_duo)["view"]["tabs-views"] == "tab-sheet"
    dash_duo.wait_for_contains_text("#table-setup", "FL", timeout=SLOW)     # the sheet tab is open
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    until(lambda: _value(dash_duo, "radio-curves-at") == "wheel", timeout=10)
    assert text_of(dash_duo, "#alert-error") == ""

    dash_duo.find_element("#button-new-session").click()
    time.sleep(1.0)
    until(lambda: slider_value(dash_duo, "front", "ls_bump") == d0, timeout=SLOW)
    dash_duo.wait_for_contains_text("#baseline-label", "no baseline pinned", timeout=SLOW)
    assert (_persisted(dash_duo) or {}).get("notes", "") == ""          # emptied
    open_tab(dash_duo, "tab-sheet")
    assert dash_duo.find_element("#input-sheet-notes").get_attribute("value") == ""
    no_console_errors(dash_duo)


def test_undo(dash_duo):
    """Undo and redo of setup changes with the buttons and with Ctrl+Z / Ctrl+Shift+Z; the
    history reaches back over more than 50 steps."""
    start(dash_duo)
    assert dash_duo.find_element("#button-undo").get_attribute("disabled")
    v0 = slider_value(dash_duo, "front", "hs_bump")
    v1 = _move(dash_duo, "front", "hs_bump")
    v2 = _move(dash_duo, "front", "hs_bump")
    dash_duo.find_element("#button-undo").click()
    until(lambda: slider_value(dash_duo, "front", "hs_bump") == v1, timeout=SLOW)
    dash_duo.find_element("#button-undo").click()
    until(lambda: slider_value(dash_duo, "front", "hs_bump") == v0, timeout=SLOW)
    until(lambda: readout(dash_duo, "front", "hs_bump").startswith(f"{v0} clicks"), timeout=SLOW)
    body = dash_duo.driver.find_element("css selector", "body")
    ActionChains(dash_duo.driver).key_down(Keys.CONTROL).key_down(Keys.SHIFT).send_keys_to_element(
        body, "z").key_up(Keys.SHIFT).key_up(Keys.CONTROL).perform()
    until(lambda: slider_value(dash_duo, "front", "hs_bump") == v1, timeout=SLOW)
    ActionChains(dash_duo.driver).key_down(Keys.CONTROL).send_keys_to_element(
        body, "z").key_up(Keys.CONTROL).perform()
    until(lambda: slider_value(dash_duo, "front", "hs_bump") == v0, timeout=SLOW)
    assert v2 == v0 + 2
    # 55 slider steps, back and forth on the rear LS rebound: all 55 undo (on the sheet tab,
    # the cheapest view)
    open_tab(dash_duo, "tab-sheet")
    lo = slider_value(dash_duo, "rear", "ls_rebound")
    thumb = _thumb(dash_duo, "rear", "ls_rebound")
    def depth():
        return dash_duo.driver.execute_script("return window.dash_clientside.dampviz.depth();")
    seq = []
    for i in range(55):
        key = Keys.ARROW_RIGHT if (i // 5) % 2 == 0 else Keys.ARROW_LEFT
        n0 = depth()
        thumb.send_keys(key)
        seq.append(key)
        until(lambda: depth() > n0, timeout=SLOW)      # each answered move: one step
    expect = lo + sum(1 if k == Keys.ARROW_RIGHT else -1 for k in seq)
    until(lambda: slider_value(dash_duo, "rear", "ls_rebound") == expect, timeout=SLOW)
    n_past = depth()
    assert n_past >= 55, n_past
    # a burst of presses sooner than their answers: a move whose request the next one
    # superseded is kept (the session gets every slider's click) in the step of that one
    n0 = depth()
    for _ in range(4):
        thumb.send_keys(Keys.ARROW_RIGHT)
        time.sleep(0.02)
    until(lambda: slider_value(dash_duo, "rear", "ls_rebound") == expect + 4, timeout=SLOW)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    until(lambda: readout(dash_duo, "rear", "ls_rebound").startswith(f"{expect + 4} clicks"),
          timeout=SLOW)
    assert 1 <= depth() - n0 <= 4
    until(lambda: ((_persisted(dash_duo) or {}).get("session") or {}).get("clicks", {})
          .get("corners", {}).get("RR", {}).get("clicks", {}).get("ls_rebound") == expect + 4,
          timeout=10)                                  # the saved session has all four
    for _ in range(depth() - n0):                     # back to before the burst
        dash_duo.find_element("#button-undo").click()
        time.sleep(0.1)
    until(lambda: slider_value(dash_duo, "rear", "ls_rebound") == expect, timeout=SLOW)
    for _ in range(55):
        dash_duo.find_element("#button-undo").click()
        time.sleep(0.1)
    until(lambda: slider_value(dash_duo, "rear", "ls_rebound") == lo, timeout=SLOW)
    until(lambda: slider_value(dash_duo, "front", "hs_bump") == v0, timeout=SLOW)
    no_console_errors(dash_duo)


def _download(duo, pattern):
    folder = Path(duo.download_path)
    until(lambda: list(folder.glob(pattern)), timeout=60)
    path = next(folder.glob(pattern))
    until(lambda: path.stat().st_size > 0 and not list(folder.glob("*.crdownload")), timeout=30)
    return path


def _pin_and_move(duo):
    dash_duo = duo
    dash_duo.find_element("#button-pin-baseline").click()
    until(lambda: "baseline pinned" in text_of(dash_duo, "#baseline-label"), timeout=10)
    return _move(dash_duo, "front", "ls_rebound")


def test_xlsx(dash_duo):
    """Export Excel: the workbook reads back with the setup on screen and the pinned baseline."""
    import pandas as pd

    start(dash_duo)
    base = dv.Setup.from_clicks(dv.Vehicle.v8_supercar(), *_models_pair())
    v = _pin_and_move(dash_duo)
    open_tab(dash_duo, "tab-sheet")
    dash_duo.wait_for_contains_text("#table-setup", "FL", timeout=SLOW)
    dash_duo.find_element("#button-export-xlsx").click()
    path = _download(dash_duo, "*.xlsx")
    assert "V8_Supercar" in path.name
    df = pd.read_excel(path, sheet_name="Setup", header=4, nrows=4)
    assert list(df.iloc[:, 0]) == ["FL", "FR", "RL", "RR"]
    import openpyxl
    ws = openpyxl.load_workbook(path)["Setup"]
    text = " ".join(str(c) for row in ws.iter_rows(values_only=True) for c in row if c is not None)
    assert "baseline" in text.lower() and str(v) in text
    assert base.corner("FL").clicks["ls_rebound"] == v - 1
    no_console_errors(dash_duo)


def _models_pair():
    return (dv.DamperModel.from_csv(ROOT / "data/dampers/example_front.csv"),
            dv.DamperModel.from_csv(ROOT / "data/dampers/example_rear.csv"))


def test_csvresave(dash_duo, tmp_path):
    """Export CSV with a pinned baseline, save it again as Excel would, import it: the sliders
    and the sheet's baseline are the setups exported."""
    start(dash_duo)
    v = _pin_and_move(dash_duo)
    open_tab(dash_duo, "tab-sheet")
    dash_duo.wait_for_contains_text("#table-setup", "FL", timeout=SLOW)
    dash_duo.find_element("#button-export-csv").click()
    path = _download(dash_duo, "*.csv")
    raw = path.read_bytes()
    assert raw.startswith(b"\xef\xbb\xbf")                         # UTF-8 with a BOM
    sheet = dv.read_setup_sheet(path)
    assert sheet.setup.corner("FL").clicks["ls_rebound"] == v
    assert sheet.baselines["A"].corner("FL").clicks["ls_rebound"] == v - 1
    resaved = tmp_path / "resaved.csv"
    resaved.write_text(excel_resave(raw.decode("utf-8-sig")), encoding="utf-8-sig", newline="")
    assert dv.read_setup_sheet(resaved).setup == sheet.setup
    _move(dash_duo, "front", "ls_rebound", Keys.ARROW_LEFT)       # away from the exported setup
    upload(dash_duo, "upload-setup", resaved)
    confirm_proposal(dash_duo)               # issue 26: the import waits for its "Apply"
    until(lambda: slider_value(dash_duo, "front", "ls_rebound") == v, timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def test_sessionfile(dash_duo, tmp_path):
    """Save session -> change everything -> open the file again: the setup and notes come back;
    a file that is not a session names itself in alert-error and changes nothing."""
    start(dash_duo)
    v = _move(dash_duo, "rear", "ls_bump")
    dash_duo.find_element("#button-save-session").click()
    path = _download(dash_duo, "dampviz_session_*.json")
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert doc["format"] == "dampviz-session"
    w = _move(dash_duo, "rear", "ls_bump")
    bad = tmp_path / "not_a_session.json"
    bad.write_text('{"format": "something else"}', encoding="utf-8")
    upload(dash_duo, "upload-session", bad)
    dash_duo.wait_for_contains_text("#alert-error", "not_a_session.json: not a dampviz session",
                                    timeout=SLOW)
    assert slider_value(dash_duo, "rear", "ls_bump") == w
    upload(dash_duo, "upload-session", path)
    confirm_proposal(dash_duo)               # issue 26: a session file waits for its "Apply"
    until(lambda: slider_value(dash_duo, "rear", "ls_bump") == v, timeout=SLOW)
    dash_duo.wait_for_contains_text("#session-note", "Restored session file", timeout=SLOW)
    until(lambda: text_of(dash_duo, "#alert-error") == "", timeout=10)
    no_console_errors(dash_duo)


def _corner_thumb(duo, corner, adj):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]);"
        "return e ? e.querySelector('[role=\"slider\"]') : null;",
        json.dumps({"type": "click", "corner": corner, "adjuster": adj}, sort_keys=True,
                   separators=(",", ":")))


def test_corners(dash_duo):
    """Per-corner mode hides the axle cards while it is on; its corner sliders exist only then,
    start at the session's clicks, and move one corner."""
    start(dash_duo)
    assert dash_duo.find_element("#panel-axles").is_displayed()
    assert _corner_thumb(dash_duo, "FL", "ls_bump") is None        # not mounted while off
    v = slider_value(dash_duo, "front", "ls_bump")
    dash_duo.driver.find_element("css selector", "#check-per-corner input").click()
    until(lambda: not dash_duo.find_element("#panel-axles").is_displayed(), timeout=SLOW)
    until(lambda: dash_duo.find_element("#panel-corners").is_displayed(), timeout=SLOW)
    until(lambda: _corner_thumb(dash_duo, "FL", "ls_bump") is not None, timeout=SLOW)
    fl = _corner_thumb(dash_duo, "FL", "ls_bump")
    assert int(float(fl.get_attribute("aria-valuenow"))) == v
    strip0 = text_of(dash_duo, "#summary-strip")
    fl.send_keys(Keys.ARROW_RIGHT)
    until(lambda: text_of(dash_duo, "#summary-strip") != strip0, timeout=SLOW)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    fr = _corner_thumb(dash_duo, "FR", "ls_bump")
    assert int(float(fl.get_attribute("aria-valuenow"))) == v + 1
    assert int(float(fr.get_attribute("aria-valuenow"))) == v       # one corner moved
    until(lambda: _saved_clicks(dash_duo, "FL", "ls_bump") == v + 1, timeout=10)
    assert _saved_clicks(dash_duo, "FR", "ls_bump") == v
    dash_duo.driver.find_element("css selector", "#check-per-corner input").click()
    until(lambda: dash_duo.find_element("#panel-axles").is_displayed(), timeout=SLOW)
    until(lambda: _corner_thumb(dash_duo, "FL", "ls_bump") is None, timeout=SLOW)
    until(lambda: slider_value(dash_duo, "front", "ls_bump") == v + 1, timeout=SLOW)
    # a rear axle move now: the front's corners keep their own clicks (the axle slider shows
    # FL's; the server takes only the clicks the shown sliders change)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    r = slider_value(dash_duo, "rear", "ls_bump")
    _thumb(dash_duo, "rear", "ls_bump").send_keys(Keys.ARROW_LEFT)
    until(lambda: _saved_clicks(dash_duo, "RR", "ls_bump") == r - 1, timeout=SLOW)
    assert _saved_clicks(dash_duo, "RL", "ls_bump") == r - 1
    assert (_saved_clicks(dash_duo, "FL", "ls_bump"), _saved_clicks(dash_duo, "FR", "ls_bump")) \
        == (v + 1, v)
    no_console_errors(dash_duo)


def _saved_clicks(duo, corner, adj):
    """A corner's click as the tab's saved state holds it (None before it is saved)."""
    p = _persisted(duo) or {}
    try:
        return p["session"]["clicks"]["corners"][corner]["clicks"][adj]
    except (KeyError, TypeError):
        return None


def test_a_move_then_a_tab_at_once_keeps_the_move(dash_duo):
    """A tab opened while a move's request is in flight supersedes it (one callback answers
    every view): the move still reaches the session, the readout and the saved state."""
    start(dash_duo)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    v = slider_value(dash_duo, "front", "hs_rebound")
    _thumb(dash_duo, "front", "hs_rebound").send_keys(Keys.ARROW_RIGHT)
    dash_duo.find_element("#tab-rig").click()
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    until(lambda: readout(dash_duo, "front", "hs_rebound").startswith(f"{v + 1} clicks"),
          timeout=SLOW)
    until(lambda: _saved_clicks(dash_duo, "FR", "hs_rebound") == v + 1, timeout=SLOW)
    assert _saved_clicks(dash_duo, "FL", "hs_rebound") == v + 1
    assert "tab--selected" in dash_duo.find_element("#tab-rig").get_attribute("class")
    no_console_errors(dash_duo)


def test_theme(dash_duo):
    """The dark theme applies to the page and the plots and is remembered over a reload."""
    start(dash_duo)
    theme = "return document.documentElement.getAttribute('data-theme');"
    bg = "return getComputedStyle(document.body).backgroundColor;"
    until(lambda: dash_duo.driver.execute_script(theme) == "light", timeout=10)
    light_bg = dash_duo.driver.execute_script(bg)
    dash_duo.find_element("#toggle-theme").click()
    until(lambda: dash_duo.driver.execute_script(theme) == "dark", timeout=10)
    assert dash_duo.driver.execute_script(bg) != light_bg
    assert "invert" in dash_duo.driver.execute_script(
        "var p = document.querySelector('#graph-frf .plot-container');"
        "return p ? getComputedStyle(p).filter : '';")
    _reload(dash_duo)
    until(lambda: dash_duo.driver.execute_script(theme) == "dark", timeout=10)
    assert dash_duo.find_element("#toggle-theme").text == "Light theme"
    dash_duo.find_element("#toggle-theme").click()
    until(lambda: dash_duo.driver.execute_script(theme) == "light", timeout=10)
    no_console_errors(dash_duo)


def test_axe(dash_duo):
    """axe-core finds no serious or critical violation on the page (FRF and sheet tabs); the view
    tabs are reachable with Tab and switch with the arrow keys; slider thumbs are named."""
    from axe_selenium_python import Axe

    start(dash_duo)
    drv = dash_duo.driver
    def names():
        return drv.execute_script(
            "return Array.prototype.map.call(document.querySelectorAll('[role=\"slider\"]'),"
            " function (t) { return t.getAttribute('aria-label'); });")
    assert names() and all(names()), names()
    assert "Front LS bump, clicks from closed" in names()
    # the corner sliders (mounted in per-corner mode) are named too, and pass axe below
    drv.find_element("css selector", "#check-per-corner input").click()
    until(lambda: "FL LS bump, clicks from closed" in names(), timeout=SLOW)
    assert all(names()) and len(names()) == 24, names()
    tab = dash_duo.find_element("#tab-frf")
    assert tab.get_attribute("tabindex") == "0" and tab.get_attribute("role") == "tab"
    tab.send_keys(Keys.ARROW_RIGHT)
    until(lambda: "tab--selected" in dash_duo.find_element("#tab-criterion").get_attribute("class"),
          timeout=10)
    assert drv.switch_to.active_element.get_attribute("id") == "tab-criterion"
    found = {}
    for tab_id in ("tab-frf", "tab-sheet"):
        open_tab(dash_duo, tab_id)
        until(lambda: idle(drv), timeout=SLOW)
        axe = Axe(drv)
        axe.inject()
        res = axe.run(options={"resultTypes": ["violations"]})
        bad = [(v["id"], v["impact"], [n["target"] for n in v["nodes"]][:3])
               for v in res["violations"] if v["impact"] in ("serious", "critical")]
        found[tab_id] = bad
    print("AXE", json.dumps(found))
    assert found == {"tab-frf": [], "tab-sheet": []}, found
    no_console_errors(dash_duo)
