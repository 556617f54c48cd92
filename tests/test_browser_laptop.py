"""Browser test of issue 26 item 6, the laptop screen: at 1366x768 every tab with a main plot
shows that plot's top half without scrolling the page, no plot title is covered by its legend
or the mode bar, and the sliders sit in a column that scrolls on its own. Headless Chromium."""

import time

import pytest
from dash.testing.wait import until

from test_dashboard_browser import (SLOW, idle, no_console_errors, open_tab, start,  # noqa: F401
                                    warm_numba_kernels)

pytestmark = pytest.mark.browser

MAIN_PLOTS = {"tab-frf": "graph-frf", "tab-criterion": "graph-criterion",
              "tab-rig": "graph-rig", "tab-curves": "graph-damper-curves",
              "tab-hist": "graph-histogram", "tab-spectrum": "graph-spectrum"}

_GEOMETRY_JS = """
var g = document.getElementById(arguments[0]), main = document.querySelector('.main-area');
function box(e) { if (!e) { return null; } var r = e.getBoundingClientRect();
                  return [r.left, r.top, r.right, r.bottom]; }
return {graph: box(g), vh: window.innerHeight, vw: window.innerWidth,
        mainTop: main.scrollTop, docScroll: document.scrollingElement.scrollHeight,
        titles: Array.from(g.querySelectorAll('.gtitle')).map(box),
        legends: Array.from(g.querySelectorAll('.legend')).map(box),
        modebar: box(g.querySelector('.modebar'))};
"""


def _overlap(a, b):
    return a and b and a[0] < b[2] - 1 and b[0] < a[2] - 1 and a[1] < b[3] - 1 and b[1] < a[3] - 1


def _inner(drv):
    return drv.execute_script("return [window.innerWidth, window.innerHeight];")


def _set_inner_size(drv, w, h):
    """Make the page's viewport ``w`` x ``h`` [px]: the window's outer size includes chrome's
    frame, and a resize reaches the page a moment later (read until two reads agree)."""
    drv.set_window_size(w, h)
    for _ in range(5):
        seen = [None]

        def settled():
            now, seen[0] = _inner(drv), _inner(drv)
            return now == seen[0]
        until(settled, timeout=5)
        iw, ih = seen[0]
        if [iw, ih] == [w, h]:
            return
        outer = drv.get_window_size()
        drv.set_window_size(outer["width"] + w - iw, outer["height"] + h - ih)
        for _wait in range(40):                     # up to 2 s for the resize to arrive
            if _inner(drv) != [iw, ih]:
                break
            time.sleep(0.05)


def test_every_main_plot_at_1366x768(dash_duo):
    start(dash_duo)
    drv = dash_duo.driver
    _set_inner_size(drv, 1366, 768)
    assert _inner(drv) == [1366, 768]
    for tab, graph in MAIN_PLOTS.items():
        open_tab(dash_duo, tab, graph)
        until(lambda: idle(drv), timeout=SLOW)
        drv.execute_script("document.querySelector('.main-area').scrollTop = 0;")
        until(lambda: drv.execute_script(_GEOMETRY_JS, graph)["titles"], timeout=SLOW)
        geo = drv.execute_script(_GEOMETRY_JS, graph)
        left, top, right, bottom = geo["graph"]
        assert geo["mainTop"] == 0 and geo["docScroll"] <= 768, (tab, geo)   # no page scroll
        assert 0 <= top and top + (bottom - top) / 2 <= 768, (tab, geo["graph"])
        assert right <= 1366, (tab, geo["graph"])
        for t in geo["titles"]:
            assert t[3] <= 768, (tab, t)
            for lg in geo["legends"]:
                assert not _overlap(t, lg), (tab, "legend over title", t, lg)
            assert not _overlap(t, geo["modebar"]), (tab, "mode bar over title", t)
    # the sliders scroll in their own column; the page does not
    col = drv.execute_script(
        "var c = document.getElementById('control-column'); var s = getComputedStyle(c);"
        "return [c.scrollHeight, c.clientHeight, s.overflowY];")
    assert col[0] > col[1] and col[2] == "auto", col
    drv.execute_script("document.getElementById('control-column').scrollTop = 10000;")
    assert drv.execute_script("return document.getElementById('control-column').scrollTop;") > 0
    assert drv.execute_script("return document.scrollingElement.scrollTop;") == 0
    no_console_errors(dash_duo)
