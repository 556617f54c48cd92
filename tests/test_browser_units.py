"""Browser test of the units switch (issue 14 item 6) in headless Debian Chromium: one switch
(``radio-units``) rules the curves and the histograms (axis titles, the histogram's velocity
fields), a flip sends no request for a hidden view, and the units and the theme are remembered
over a reload."""

import json

import pytest
from dash.testing.wait import until

from dampviz.units import round_display

from test_browser_laptime import _text
from test_browser_session import _value
from test_dashboard_browser import (SLOW, _requests_of, idle, no_console_errors, open_tab,
                                    open_vehicle_panel, slider_value, start,
                                    warm_numba_kernels)  # noqa: F401 (module fixture)

pytestmark = pytest.mark.browser


def _layout(duo, graph_id):
    return duo.driver.execute_script(
        "var g = document.getElementById(arguments[0]);"
        "var p = g && g.querySelector('.js-plotly-plot');"
        "return p && p.layout ? JSON.stringify(p.layout) : null;", graph_id)


def _axis_titles(duo, graph_id):
    lay = json.loads(_layout(duo, graph_id) or "{}")
    return {k: ((v or {}).get("title") or {}).get("text") for k, v in lay.items()
            if k.startswith(("xaxis", "yaxis")) and isinstance(v, dict)}


def _shown(value_si, quantity):
    """What an imperial field shows: rounded to the unit's resolution (issue 26)."""
    return float(round_display(value_si, quantity, "imperial"))


def _field(duo, cid):
    return duo.driver.execute_script("return document.getElementById(arguments[0]).value;", cid)


MASS = '{"field":"m_total_kg","type":"vehicle-field"}'
MASS_LABEL = '{"field":"m_total_kg","type":"vehicle-label"}'


def test_units_switch(dash_duo):
    start(dash_duo)
    drv = dash_duo.driver
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    open_vehicle_panel(dash_duo)
    bin_si = float(_field(dash_duo, "input-hist-bin-front"))
    zone_si = float(_field(dash_duo, "input-hist-zone-front"))
    mass_kg = float(_field(dash_duo, MASS))
    rms_si = float(_field(dash_duo, "input-v-rms"))
    speed_kmh = float(_field(dash_duo, "input-road-speed"))
    assert _text(dash_duo, MASS_LABEL) == "total mass [kg]"
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    until(lambda: "[mm/s]" in str(_axis_titles(dash_duo, "graph-damper-curves")), timeout=SLOW)
    assert not drv.find_elements("css selector", "#radio-curves-units")     # one switch

    sent = _requests_of(dash_duo, lambda: drv.find_element(
        "css selector", "#radio-units input[value='imperial']").click())
    # the open view, the summary strip and the left column's fields: no hidden view wakes
    assert any("graph-damper-curves." in o for o in sent), sent
    assert not [o for o in sent if "graph-histogram." in o or "graph-frf." in o], sent
    assert len(sent) <= 3, sent
    until(lambda: "[in/s]" in str(_axis_titles(dash_duo, "graph-damper-curves")), timeout=SLOW)
    titles = _axis_titles(dash_duo, "graph-damper-curves")
    assert "[in/s]" in titles["xaxis"] and "[lbf]" in titles["yaxis"], titles
    # the left column's fields too: the vehicle mass in lb, its label with it
    until(lambda: _text(dash_duo, MASS_LABEL) == "total mass [lb]", timeout=10)
    assert float(_field(dash_duo, MASS)) == pytest.approx(_shown(mass_kg, "mass"), abs=1e-9)
    assert "lbf·s/in" in dash_duo.find_element("#summary-strip").text
    assert float(_field(dash_duo, "input-v-rms")) == pytest.approx(_shown(rms_si / 1e3, "velocity"), abs=1e-9)
    assert _text(dash_duo, "v-rms-unit") == "in/s RMS, F / R"
    # the road speed in mph; the options (what R is computed for) stay the same km/h
    assert float(_field(dash_duo, "input-road-speed")) == pytest.approx(_shown(speed_kmh / 3.6, "speed"), abs=1e-9)
    assert _text(dash_duo, "road-speed-unit") == "mph"

    open_tab(dash_duo, "tab-hist", "graph-histogram")
    until(lambda: "[in/s]" in str(_axis_titles(dash_duo, "graph-histogram")), timeout=SLOW)
    assert float(_field(dash_duo, "input-hist-bin-front")) == pytest.approx(_shown(bin_si / 1e3, "velocity"), abs=1e-9)
    assert float(_field(dash_duo, "input-hist-zone-front")) == pytest.approx(_shown(zone_si / 1e3, "velocity"), abs=1e-9)
    assert "in/s" in dash_duo.find_element("#hist-bins-unit").text
    assert _text(dash_duo, "trim-speed-unit") == "mph"
    assert "RMS [in/s]" in dash_duo.find_element("#table-hist-corners").text
    dash_duo.find_element("#toggle-theme").click()
    until(lambda: idle(drv), timeout=SLOW)
    until(lambda: ((json.loads(drv.execute_script(
        "return window.sessionStorage.getItem('store-persist');") or "{}").get("view") or {})
        .get("radio-units")) == "imperial", timeout=10)
    saved = json.loads(drv.execute_script("return window.sessionStorage.getItem('store-persist');"))
    assert saved["options"]["v_rms_front_mm_s"] == rms_si          # the session stays SI
    assert saved["options"]["road_speed_kmh"] == speed_kmh

    drv.refresh()
    dash_duo.wait_for_contains_text("#summary-strip", "R front", timeout=SLOW)
    until(lambda: slider_value(dash_duo, "front", "ls_bump") is not None, timeout=SLOW)
    until(lambda: _value(dash_duo, "radio-units") == "imperial", timeout=SLOW)
    until(lambda: drv.execute_script(
        "return document.documentElement.getAttribute('data-theme');") == "dark", timeout=10)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    until(lambda: "[in/s]" in str(_axis_titles(dash_duo, "graph-histogram")), timeout=SLOW)
    # the fields show in/s once, not converted twice (the bins from the page, the zone saved)
    until(lambda: float(_field(dash_duo, "input-hist-bin-front")) == pytest.approx(
        _shown(bin_si / 1e3, "velocity"), abs=1e-9), timeout=10)
    assert float(_field(dash_duo, "input-hist-zone-front")) == pytest.approx(_shown(zone_si / 1e3, "velocity"), abs=1e-9)
    open_vehicle_panel(dash_duo)                    # folded again after the reload
    until(lambda: float(_field(dash_duo, MASS)) == pytest.approx(_shown(mass_kg, "mass"), abs=1e-9), timeout=SLOW)
    assert _text(dash_duo, MASS_LABEL) == "total mass [lb]"
    assert float(_field(dash_duo, "input-v-rms")) == pytest.approx(_shown(rms_si / 1e3, "velocity"), abs=1e-9)
    assert float(_field(dash_duo, "input-road-speed")) == pytest.approx(_shown(speed_kmh / 3.6, "speed"), abs=1e-9)
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    until(lambda: "[lbf]" in str(_axis_titles(dash_duo, "graph-damper-curves")), timeout=SLOW)
    dash_duo.find_element("#toggle-theme").click()
    no_console_errors(dash_duo)
