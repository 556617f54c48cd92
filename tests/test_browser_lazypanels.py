"""The left column's folded parts in a real browser: the vehicle panel's fields exist only while
the panel is open, the direct-mode rows only in direct mode (dampviz/dashboard/controls.py), and
both show the session as it is when they appear, in the units of the switch."""

from __future__ import annotations

import pytest
from dash.testing.wait import until
from selenium.webdriver.common.keys import Keys

import dampviz as dv
from dampviz.dashboard import session as sess

from test_dashboard_browser import (SLOW, _radio, _sid, idle, no_console_errors,  # noqa: F401
                                    start, text_of, warm_numba_kernels)

pytestmark = pytest.mark.browser

RATE = _sid({"type": "vehicle-field", "field": "k_wheel_front_n_m"})
MASS = _sid({"type": "vehicle-field", "field": "m_total_kg"})
MASS_LABEL = _sid({"type": "vehicle-label", "field": "m_total_kg"})
LS_BUMP = _sid({"type": "direct-coef", "axle": "front", "param": "c_ls_bump"})

_COUNT = "return document.querySelectorAll(arguments[0]).length"
_VALUE = "var e = document.getElementById(arguments[0]); return e ? e.value : null"
_TEXT = "var e = document.getElementById(arguments[0]); return e ? e.textContent : null"


def _count(duo, css):
    return duo.driver.execute_script(_COUNT, css)


def _value(duo, cid):
    return duo.driver.execute_script(_VALUE, cid)


def _toggle(duo):
    duo.find_element("#details-vehicle > summary").click()


def test_folded_parts_are_mounted_when_shown_with_the_session_in_the_switchs_units(dash_duo):
    start(dash_duo)
    car = dv.Vehicle.v8_supercar()
    n_fields = len(dv.dashboard.panelunits.VEHICLE_PANEL_FIELDS)
    assert _count(dash_duo, "#vehicle-grid input") == 0         # folded: not there at all
    assert _count(dash_duo, "#direct-rows input") == 0          # clicks mode: no direct rows
    _toggle(dash_duo)                                           # a real click opens it
    until(lambda: _count(dash_duo, "#vehicle-grid input") == n_fields, timeout=SLOW)
    assert float(_value(dash_duo, MASS)) == pytest.approx(car.m_total_kg, abs=1e-9)
    assert float(_value(dash_duo, RATE)) == pytest.approx(car.k_wheel_front_n_m / 1000, abs=1e-9)
    # an edit goes to the session, and the fields show it again after a fold
    rate = dash_duo.find_element(f"[id='{RATE}']")
    rate.send_keys(Keys.CONTROL, "a")
    rate.send_keys("70", Keys.TAB)
    dash_duo.wait_for_contains_text("#vehicle-note", "wheel rate front 55 → 70 N/mm",
                                    timeout=SLOW)
    _toggle(dash_duo)
    until(lambda: _count(dash_duo, "#vehicle-grid input") == 0, timeout=SLOW)
    # imperial while folded: the fields come back in lb and lbf/in, labelled so
    dash_duo.driver.find_element("css selector", "#radio-units input[value='imperial']").click()
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    _toggle(dash_duo)
    until(lambda: _count(dash_duo, "#vehicle-grid input") == n_fields, timeout=SLOW)
    until(lambda: dash_duo.driver.execute_script(_TEXT, MASS_LABEL) == "total mass [lb]",
          timeout=SLOW)
    assert float(_value(dash_duo, MASS)) == round(car.m_total_kg / 0.45359237)
    assert float(_value(dash_duo, RATE)) == round(70000.0 * 0.0254 / 4.4482216152605)
    # direct mode: the rows appear with the session's coefficients (N·s/m in SI)
    dash_duo.driver.find_element("css selector", "#radio-units input[value='si']").click()
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    _radio(dash_duo, "radio-mode", "direct N·s/m")
    until(lambda: _count(dash_duo, "#direct-rows input") == 2 * len(sess.DAMPER_PARAMS),
          timeout=SLOW)
    assert float(_value(dash_duo, LS_BUMP)) > 0
    _radio(dash_duo, "radio-mode", "clicks")
    until(lambda: _count(dash_duo, "#direct-rows input") == 0, timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)
