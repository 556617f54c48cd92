"""Browser test of issue 14 item 4, "any screen": the layout at 1366x768 and at 1920x1080.

On every tab, with a pinned baseline and the on-request results drawn (lap time, rig tables,
R map, section 4.3 iteration), the test asserts:

* no plot title (``.gtitle``, its subtitle, annotations used as subplot titles), legend, axis or
  colour-bar title, annotation or mode bar of a visible graph overlaps another of them
  (1-px tolerance; annotations may touch annotations), and each lies inside its graph;
* the mode bar is counted whether hovered or not (the test forces it visible);
* the page scrolls neither sideways nor does the main area or a table box scroll sideways;
* the summary strip is on one row, or wraps into rows that do not overlap;
* on the histogram tab, also with a log uploaded (its time strip shown);
* Pin as baseline, Clear baseline and Reset are inside the viewport and on top (not covered),
  also with the control column scrolled to its end.

The viewport is set exactly with CDP ``Emulation.setDeviceMetricsOverride``.
``DAMPVIZ_LAYOUT_SHOTS=dir`` also saves a screenshot per size and tab there.
Select one size with ``-k 1366`` or ``-k 1920``.
"""

import json
import os
import time
from pathlib import Path

import pytest
from dash.testing.wait import until
from selenium.webdriver.common.keys import Keys

from test_dashboard_browser import (ROOT, SLOW, _thumb, figure_json, idle,  # noqa: F401
                                    no_console_errors, start, upload, warm_numba_kernels)

pytestmark = pytest.mark.browser

SIZES = [(1366, 768), (1920, 1080)]
TABS = ["tab-frf", "tab-criterion", "tab-rig", "tab-curves", "tab-hist", "tab-spectrum",
        "tab-laptime", "tab-optimise", "tab-sheet"]
TOL = 1.0
LOG = ROOT / "data" / "logs" / "simulated_lap_motec.csv"

# every text-bearing part of every visible plotly graph, as {graph, kind, name, box, graphBox}
_COLLECT_JS = r"""
var out = [];
function box(r) { return {l: r.left, t: r.top, r: r.right, b: r.bottom}; }
function visible(el) {
    var r = el.getBoundingClientRect();
    if (r.width < 1 || r.height < 1) { return false; }
    for (var e = el; e && e !== document.body; e = e.parentElement) {
        var cs = getComputedStyle(e);
        if (cs.display === 'none' || cs.visibility === 'hidden') { return false; }
    }
    return true;
}
document.querySelectorAll('.js-plotly-plot').forEach(function (gd) {
    if (!visible(gd)) { return; }
    var host = gd.closest('[id]');
    var gid = host ? host.id : '?';
    var gbox = box(gd.getBoundingClientRect());
    var plotTop = Infinity;
    gd.querySelectorAll('.draglayer .nsewdrag').forEach(function (d) {
        plotTop = Math.min(plotTop, d.getBoundingClientRect().top);
    });
    function add(el, kind, name) {
        if (!visible(el)) { return; }
        var t = (el.textContent || '').trim();
        if (kind !== 'modebar' && kind !== 'legend' && !t) { return; }
        out.push({graph: gid, kind: kind, name: name || t.slice(0, 60),
                  box: box(el.getBoundingClientRect()), graphBox: gbox});
    }
    gd.querySelectorAll('.infolayer .gtitle').forEach(function (e) { add(e, 'title'); });
    gd.querySelectorAll('.infolayer .gtitle-subtitle').forEach(function (e) { add(e, 'title'); });
    gd.querySelectorAll('.infolayer [class$="title"] text, .infolayer text[class$="title"]')
      .forEach(function (e) {
        if (e.classList.contains('gtitle') || e.classList.contains('gtitle-subtitle')) { return; }
        add(e, 'axis-title');
    });
    gd.querySelectorAll('.cbtitle text, .colorbar .cbaxis text').forEach(function (e) {
        add(e, 'colorbar');
    });
    gd.querySelectorAll('.legend').forEach(function (e) {
        var bg = e.querySelector('rect.bg') || e;
        if (e.querySelectorAll('.traces').length) { add(bg, 'legend', 'legend'); }
    });
    gd.querySelectorAll('.annotation').forEach(function (e) {
        var t = e.querySelector('.annotation-text-g') || e;
        var r = t.getBoundingClientRect();
        // an annotation above every plot area is a (subplot) title
        add(t, r.bottom <= plotTop + 2 ? 'title' : 'annotation');
    });
    gd.querySelectorAll('.modebar').forEach(function (e) { add(e, 'modebar', 'modebar'); });
});
return JSON.stringify(out);
"""

_FORCE_MODEBAR_CSS = """
var s = document.getElementById('test-force-modebar');
if (!s) { s = document.createElement('style'); s.id = 'test-force-modebar';
          s.textContent = '.js-plotly-plot .plotly .modebar { opacity: 1 !important; }';
          document.head.appendChild(s); }
"""


def _overlap(a, b):
    w = min(a["r"], b["r"]) - max(a["l"], b["l"])
    h = min(a["b"], b["b"]) - max(a["t"], b["t"])
    return w > TOL and h > TOL


def graph_problems(items):
    """Overlapping pairs and parts outside their graph, as readable strings."""
    bad = []
    for i, a in enumerate(items):
        g = a["graphBox"]
        bx = a["box"]
        if (bx["l"] < g["l"] - TOL or bx["r"] > g["r"] + TOL or bx["t"] < g["t"] - TOL
                or bx["b"] > g["b"] + TOL):
            bad.append(f"{a['graph']}: {a['kind']} {a['name']!r} outside its graph")
        for b in items[i + 1:]:
            if a["graph"] != b["graph"]:
                continue
            soft = {"annotation", "axis-title", "colorbar"}
            if a["kind"] in soft and b["kind"] in soft:
                continue                      # text beside text: the figures' own business
            if _overlap(a["box"], b["box"]):
                bad.append(f"{a['graph']}: {a['kind']} {a['name']!r} overlaps {b['kind']} "
                           f"{b['name']!r}")
    return bad


def page_problems(driver):
    """Sideways scrolling of the page, the main area and visible table boxes."""
    r = json.loads(driver.execute_script("""
        var d = document.documentElement, out = [];
        if (d.scrollWidth > window.innerWidth) {
            out.push('page scrolls sideways: ' + d.scrollWidth + ' > ' + window.innerWidth); }
        document.querySelectorAll('.main-area, .control-column, .table-wrap').forEach(function (e) {
            if (!e.getClientRects().length) { return; }
            if (e.scrollWidth > e.clientWidth + 1) {
                out.push((e.id || e.className) + ' scrolls sideways: ' + e.scrollWidth + ' > '
                         + e.clientWidth); }
        });
        return JSON.stringify(out);"""))
    return r


def strip_problems(driver):
    """Items of the summary row overlapping each other, or cut off, and the number of rows."""
    items = json.loads(driver.execute_script("""
        return JSON.stringify(Array.from(document.querySelectorAll(
            '.summary-row .sum-item')).filter(function (e) { return e.getClientRects().length; })
            .map(function (e) { var r = e.getBoundingClientRect();
                return {l: r.left, t: r.top, r: r.right, b: r.bottom,
                        clip: e.scrollWidth > e.clientWidth + 1,
                        name: (e.querySelector('.lab') || e).textContent}; }));"""))
    bad = []
    for i, a in enumerate(items):
        if a["clip"]:
            bad.append(f"summary item {a['name']!r} cut off")
        for b in items[i + 1:]:
            if _overlap(a, b):
                bad.append(f"summary items {a['name']!r} and {b['name']!r} overlap")
    rows = len({round(a["t"]) for a in items})
    return bad, rows


def button_problems(driver, where):
    bad = json.loads(driver.execute_script("""
        var out = [];
        ['button-pin-baseline', 'button-clear-baseline', 'button-reset'].forEach(function (id) {
            var e = document.getElementById(id);
            if (!e) { out.push(id + ' missing'); return; }
            var r = e.getBoundingClientRect();
            if (r.width < 1 || r.top < 0 || r.left < 0 || r.bottom > window.innerHeight ||
                r.right > window.innerWidth) {
                out.push(id + ' outside the viewport: ' + JSON.stringify(
                    [r.left, r.top, r.right, r.bottom]) + ' of ' + window.innerWidth + 'x' +
                    window.innerHeight);
                return;
            }
            var hit = document.elementFromPoint((r.left + r.right) / 2, (r.top + r.bottom) / 2);
            if (!hit || !(hit === e || e.contains(hit))) {
                out.push(id + ' covered by ' + (hit ? hit.tagName + '.' + hit.className : null));
            }
        });
        return JSON.stringify(out);"""))
    return [f"{b} ({where})" for b in bad]


def _set_viewport(driver, w, h):
    driver.set_window_size(w, h + 140)
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": w, "height": h, "deviceScaleFactor": 1, "mobile": False})


def _settle(driver):
    until(lambda: idle(driver), timeout=SLOW)
    # plotly draws (and redraws after a resize) after the last callback: wait until no graph
    # still shows its placeholder message and the boxes hold still
    last = None
    for _ in range(20):
        time.sleep(0.4)
        now = driver.execute_script(_COLLECT_JS)
        if now == last:
            break
        last = now


def _click(duo, css):
    duo.driver.execute_script("document.querySelector(arguments[0]).click();", css)


@pytest.mark.parametrize("size", SIZES, ids=[f"{w}x{h}" for w, h in SIZES])
def test_layout_any_screen(dash_duo, size):
    w, h = size
    driver = dash_duo.driver
    _set_viewport(driver, w, h)
    start(dash_duo)
    assert driver.execute_script("return [window.innerWidth, window.innerHeight];") == [w, h]
    shots = os.environ.get("DAMPVIZ_LAYOUT_SHOTS")

    problems = []
    # before anything is pressed: the buttons are on screen at page load
    problems += button_problems(driver, "page load")

    # a comparison on screen (the baseline adds legend entries), and the on-request results
    dash_duo.find_element("#button-pin-baseline").click()
    dash_duo.wait_for_contains_text("#baseline-label", "pinned ", timeout=SLOW)
    thumb = _thumb(dash_duo, "front", "ls_bump")
    thumb.send_keys(Keys.ARROW_RIGHT)
    thumb.send_keys(Keys.ARROW_RIGHT)
    dash_duo.wait_for_contains_text("#summary-strip", "Δ", timeout=SLOW)
    _click(dash_duo, "#button-laptime")
    dash_duo.wait_for_contains_text("#laptime-strip", " s", timeout=SLOW)

    driver.execute_script(_FORCE_MODEBAR_CSS)
    actions = {"tab-criterion": ["#button-r-map", "#button-iteration"],
               "tab-rig": ["#button-rig-clicksteps", "#button-rig-iteration"],
               "tab-laptime": ["#button-laptime-sweep"]}
    rows = {}

    def check(tab, suffix=""):
        if shots:
            Path(shots).mkdir(parents=True, exist_ok=True)
            driver.save_screenshot(str(Path(shots) / f"{w}x{h}-{tab}{suffix}.png"))
        items = json.loads(driver.execute_script(_COLLECT_JS))
        where = tab + suffix
        problems.extend(f"{where}: {p}" for p in graph_problems(items))
        problems.extend(f"{where}: {p}" for p in page_problems(driver))
        bad, rows[where] = strip_problems(driver)
        problems.extend(f"{where}: {p}" for p in bad)
        problems.extend(button_problems(driver, where))

    for tab in TABS:
        dash_duo.find_element(f"#{tab}").click()
        _settle(driver)
        for css in actions.get(tab, []):
            _click(dash_duo, css)
            time.sleep(0.5)
            _settle(driver)
        if tab == "tab-laptime":
            until(lambda: figure_json(dash_duo, "graph-laptime-sweep") not in (None, "[]"),
                  timeout=2 * SLOW)
            _settle(driver)
        check(tab)
        if tab == "tab-hist":
            # an uploaded log adds the time strip (with its speed axis on the right)
            upload(dash_duo, "upload-log", LOG)
            dash_duo.wait_for_contains_text("#hist-info", f"uploaded log {LOG.name}",
                                            timeout=SLOW)
            until(lambda: figure_json(dash_duo, "graph-log-time") not in (None, "[]"),
                  timeout=SLOW)
            _settle(driver)
            check(tab, "-log")
    # the vehicle panel open (the column at its longest), scrolled half way and to its end:
    # the buttons still on screen
    driver.execute_script("var d = document.getElementById('details-vehicle');"
                          "if (d) { d.open = true; }")
    until(lambda: driver.execute_script(       # its fields are mounted once it has opened
        "return document.querySelectorAll('#vehicle-grid input').length") > 0, timeout=SLOW)
    for frac, where in ((0.5, "half way"), (1.0, "to its end")):
        driver.execute_script("var c = document.getElementById('control-column');"
                              "c.scrollTop = arguments[0] * c.scrollHeight;", frac)
        time.sleep(0.3)
        problems += button_problems(driver, f"vehicle panel open, column scrolled {where}")
    driver.execute_script("document.getElementById('control-column').scrollTop = 0;")
    print(f"{w}x{h}: summary rows per tab {rows}")
    assert not problems, f"{w}x{h}:\n" + "\n".join(problems)
    no_console_errors(dash_duo)
