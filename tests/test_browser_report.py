"""Browser tests of issue 26 item 7, the printout: "Report" downloads a self-contained HTML
report (date, vehicle, dampers, road, the setup table with its baselines, the strip's metrics,
every view's plot as a static image with its title and units, no buttons), and "Print" prints
the same page from a hidden frame. The print view (print media, A4 width) is screenshot with
every plot present. Headless Chromium."""

import re

import pytest
from dash.testing.wait import until

from test_browser_baselines import _pin
from test_browser_session import _download, _move
from test_dashboard_browser import (SLOW, no_console_errors, open_tab, start,  # noqa: F401
                                    text_of, warm_numba_kernels)

pytestmark = pytest.mark.browser

REPORT_SLOW = 240          # one headless browser for the plots: ~15 s to start on a busy box
VIEWS = ("frf:graph-frf", "criterion:graph-criterion", "rig:graph-rig", "rig:graph-rig-sweep",
         "curves:graph-damper-curves", "hist:graph-histogram")

_IMAGES_JS = """
return Array.from(document.querySelectorAll('figure')).map(function (f) {
    var i = f.querySelector('img'), r = f.getBoundingClientRect();
    var h = f.querySelector('h3');
    return [f.getAttribute('data-view'), i ? i.getAttribute('alt') : '',
            !!(i && i.complete && i.naturalWidth > 100), r.width, r.height,
            h ? h.textContent : ''];
});
"""


def test_report_download_and_print_view(dash_duo, tmp_path):
    start(dash_duo)
    _pin(dash_duo, "A", 1)
    _move(dash_duo, "front", "ls_bump")
    open_tab(dash_duo, "tab-sheet")
    dash_duo.find_element("#button-report").click()
    dash_duo.wait_for_contains_text("#report-status", "report downloaded", timeout=REPORT_SLOW)
    path = _download(dash_duo, "dampviz_report_*.html")
    text = path.read_text(encoding="utf-8")
    assert "<script" not in text.lower() and "<button" not in text.lower()
    for key in VIEWS:
        assert f'data-view="{key}"' in text, key
    n_figs = text.count("<figure ")
    assert n_figs >= len(VIEWS)                  # every view's plot (the histogram tab has more)
    assert len(re.findall(r'<img src="data:image/svg\+xml;base64,', text)) == n_figs
    for word in ("date", "vehicle", "V8 Supercar", "dampers front", "road", "Setup and baselines",
                 "Summary", "R front", "CPL front", "ζ front"):
        assert word in text, word
    assert ">A<" in text or "baseline A" in text                 # the pinned baseline's rows
    assert "20 % rule (section 6.3)" in text                       # the histograms' verdicts
    assert "Lap time: not computed" in text                        # left out, and why
    # the print view: print media at A4 width (210 mm = 794 px), every plot drawn
    drv = dash_duo.driver
    drv.get(path.as_uri())
    drv.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
    drv.set_window_size(794, 1123)
    until(lambda: all(x[2] for x in drv.execute_script(_IMAGES_JS)), timeout=30)
    figs = drv.execute_script(_IMAGES_JS)
    keys = [f[0] for f in figs]
    assert set(VIEWS) <= set(keys) and len(keys) == n_figs, keys
    seen = set()
    for key, title, ok, w, h, heading in figs:
        assert ok and w > 300 and h > 200, (key, w, h)
        assert re.search(r"\[[^\]]+\]", title) or " — " in title, title
        view = key.split(":")[0]                   # the view's name heads its first figure only
        assert bool(heading) == (view not in seen) and (not heading or title.startswith(
            heading)), (key, heading, title)
        seen.add(view)
    height = drv.execute_script("return document.documentElement.scrollHeight;")
    drv.set_window_size(794, min(height + 140, 16000))
    drv.save_screenshot(str(tmp_path / "report_print.png"))
    drv.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})


def test_print_button_prints_the_report(dash_duo):
    start(dash_duo)
    open_tab(dash_duo, "tab-sheet")
    dash_duo.driver.execute_script("window.__printed = 0; window.addEventListener('load', function () {});")
    dash_duo.find_element("#button-print-sheet").click()
    dash_duo.wait_for_contains_text("#report-status", "report ready", timeout=REPORT_SLOW)
    n = dash_duo.driver.execute_script(
        "var f = document.getElementById('report-frame');"
        "return f && f.contentDocument ? f.contentDocument.querySelectorAll('figure img').length"
        " : -1;")
    assert n >= len(VIEWS), n
    assert not text_of(dash_duo, "#alert-error")
    no_console_errors(dash_duo)
