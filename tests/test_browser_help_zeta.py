"""Browser tests of issue 26 items 4 and 5: the damping-ratio tab and strip entry (ζ per
corner and zone with Nowlan's ranges at the front, the body modes' ζ, an overdamped mode named
once), the "?" beside every view's title and the Help tab's glossary. Headless Chromium."""

import pytest
from dash.testing.wait import until

import dampviz as dv
from dampviz.dashboard import session as sess
from dampviz.dashboard import services
from test_dashboard_browser import (SLOW, no_console_errors, open_tab, start,  # noqa: F401
                                    text_of, warm_numba_kernels)
from test_browser_session import _move

pytestmark = pytest.mark.browser

TABS = ("tab-frf", "tab-criterion", "tab-rig", "tab-curves", "tab-hist", "tab-spectrum",
        "tab-laptime", "tab-optimise", "tab-sheet", "tab-zeta")


def _cells(duo, css):
    return duo.driver.execute_script(
        "return Array.from(document.querySelectorAll(arguments[0])).map(function (r) {"
        " return Array.from(r.querySelectorAll('td')).map(function (c) {"
        "  return [c.textContent, c.getAttribute('data-verdict')]; }); });", css)


def test_zeta_tab_and_strip(dash_duo):
    start(dash_duo)
    dash_duo.wait_for_contains_text("#summary-strip", "ζ front", timeout=SLOW)
    open_tab(dash_duo, "tab-zeta")
    dash_duo.wait_for_contains_text("#zeta-panel-body", "Body modes", timeout=SLOW)
    rows = _cells(dash_duo, "#zeta-panel-body table.zeta-corners tbody tr")
    assert [r[0][0] for r in rows] == list(dv.CORNERS)
    # the numbers are the core's (eq. 1.3) for the session on screen
    o = dict(sess.DEFAULT_OPTIONS)
    dr = services.damping_ratios(sess.default_session(), o)
    for r, cz in zip(rows, dr.corners):
        for (text, verdict), a in zip(r[1:], dv.ADJUSTERS):
            assert text.startswith(f"{cz.zeta[a]:.2f}"), (cz.corner, a, text)
            if cz.axle == "front":        # Nowlan's range beside the front corners only
                lo, hi = dv.NOWLAN_ZETA_RANGES[a]
                assert f"({lo:g}–{hi:g})" in text and verdict == cz.verdict(a)
            else:
                assert "(" not in text and verdict == "none"
    body = _cells(dash_duo, "#zeta-panel-body table.zeta-body tbody tr")
    assert [b[0][0] for b in body] == ["heave", "pitch", "roll"]
    panel = text_of(dash_duo, "#zeta-panel-body")
    for b in dr.body:                     # "overdamped" once per mode that is, never twice
        row = next(x for x in body if x[0][0] == b.motion)
        assert row[2][0] == f"{b.zeta:.2f}"
        assert ("overdamped" in row[1][0]) == b.overdamped
    assert panel.count("overdamped, no oscillation") == sum(b.overdamped for b in dr.body)
    # the strip follows a click
    strip0 = text_of(dash_duo, "#summary-strip")
    _move(dash_duo, "front", "ls_bump")
    until(lambda: text_of(dash_duo, "#summary-strip") != strip0, timeout=SLOW)
    dash_duo.wait_for_contains_text("#zeta-panel-body", "Body modes", timeout=SLOW)
    assert not text_of(dash_duo, "#alert-error")
    no_console_errors(dash_duo)


def test_help_question_marks_and_glossary(dash_duo):
    start(dash_duo)
    keys = {"tab-hist": "histograms", "tab-frf": "frf", "tab-criterion": "criterion",
            "tab-rig": "rig", "tab-curves": "curves", "tab-laptime": "laptime",
            "tab-optimise": "optimise", "tab-sheet": "sheet", "tab-zeta": "zeta",
            "tab-spectrum": "spectrum"}
    from dampviz.dashboard import helptext
    for tab in TABS:
        open_tab(dash_duo, tab)
        key = keys[tab]
        qid = '{"type":"help-q","view":"%s"}' % key
        q = dash_duo.driver.find_element("xpath", f"//*[@id='{qid}']")
        assert q.is_displayed(), tab
        pop = q.find_element("css selector", ".help-pop")
        assert not pop.is_displayed()
        q.find_element("css selector", "summary").click()
        until(lambda: pop.is_displayed(), timeout=5)
        h = helptext.view_help(key)
        assert h.thesis in pop.text.replace("\n", " ") and h.reading[0][:40] in pop.text
        q.find_element("css selector", "summary").click()             # closes again
        until(lambda: not pop.is_displayed(), timeout=5)
    open_tab(dash_duo, "tab-help")
    gl = text_of(dash_duo, "#help-glossary")
    for term in ("R (evaluation criterion)", "CPL (contact patch load)", "v_zone",
                 "20 % rule", "equivalent linear source", "clicks from closed",
                 "PSD (power spectral density)"):
        assert term in gl, term
    assert not text_of(dash_duo, "#alert-error")
    no_console_errors(dash_duo)
