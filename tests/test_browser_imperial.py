"""Browser test of issue 26 item 2, imperial done right: every field rounds to its unit's
resolution (mph 1, in/s 0.01, lbf·s/in 0.1, lb 1, in 0.01), the SI value behind a field changes
only when that field is edited (switching units back and forth changes nothing), and the boxes
fit their numbers. Headless Chromium."""

import json
import time

import pytest
from dash.testing.wait import until
from selenium.webdriver.common.keys import Keys

from dampviz.units import KMH_PER_MPH
from test_dashboard_browser import (SLOW, idle, no_console_errors, open_tab,  # noqa: F401
                                    open_vehicle_panel, start, text_of, warm_numba_kernels)

pytestmark = pytest.mark.browser

VELOCITY_FIELDS = ("input-hist-zone-front", "input-hist-zone-rear", "input-hist-bin-front",
                   "input-hist-bin-rear", "input-hist-range-front", "input-hist-range-rear",
                   "input-v-rms", "input-v-rms-rear")
SPEED_FIELDS = ("input-road-speed", "input-trim-min-speed")
PANEL = ('{"field":"m_total_kg","type":"vehicle-field"}',
         '{"field":"k_wheel_front_n_m","type":"vehicle-field"}',
         '{"field":"h_cog_m","type":"vehicle-field"}')

_FIELDS_JS = """
return arguments[0].map(function (id) {
    var e = document.getElementById(id);
    return e ? [e.value, e.scrollWidth, e.clientWidth] : null;
});
"""


def _fields(duo, ids_):
    return dict(zip(ids_, duo.driver.execute_script(_FIELDS_JS, list(ids_))))


def _options(duo):
    saved = duo.driver.execute_script("return window.sessionStorage.getItem('store-persist');")
    return (json.loads(saved or "{}").get("options")) or {}


def _units(duo, which):
    duo.driver.find_element("css selector", f"#radio-units input[value='{which}']").click()
    until(lambda: idle(duo.driver), timeout=SLOW)


def _decimals(text):
    return len(text.split(".")[1]) if "." in text else 0


def test_imperial_fields_round_and_never_drift(dash_duo):
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    open_vehicle_panel(dash_duo)
    every = VELOCITY_FIELDS + SPEED_FIELDS + PANEL
    si = _fields(dash_duo, every)
    until(lambda: _options(dash_duo).get("road_speed_kmh") is not None, timeout=10)
    opts0 = _options(dash_duo)
    strip0 = text_of(dash_duo, "#summary-strip")
    _units(dash_duo, "imperial")
    until(lambda: _fields(dash_duo, ("input-road-speed",))["input-road-speed"][0]
          != si["input-road-speed"][0], timeout=10)
    imp = _fields(dash_duo, every)
    for f in VELOCITY_FIELDS:                       # in/s to 0.01 (two significant digits
        assert _decimals(imp[f][0]) <= 2, (f, imp[f])     # under 0.1 in/s)
    for f in SPEED_FIELDS:                          # mph to 1
        assert _decimals(imp[f][0]) == 0, (f, imp[f])
    assert imp["input-road-speed"][0] == str(round(float(si["input-road-speed"][0])
                                                   / KMH_PER_MPH))
    mass, rate, cog = (imp[f][0] for f in PANEL)
    until(lambda: _decimals(_fields(dash_duo, PANEL[:1])[PANEL[0]][0]) == 0, timeout=SLOW)
    imp = _fields(dash_duo, every)
    assert _decimals(imp[PANEL[0]][0]) == 0 and _decimals(imp[PANEL[1]][0]) == 0, imp
    assert _decimals(imp[PANEL[2]][0]) <= 2, imp
    for f, (value, scroll_w, client_w) in imp.items():   # the boxes fit their numbers
        assert scroll_w <= client_w + 1, (f, value, scroll_w, client_w)
    # the analysis did not move: the options are the SI values of before
    opts = _options(dash_duo)
    for k in ("road_speed_kmh", "v_rms_front_mm_s", "v_rms_rear_mm_s"):
        assert opts[k] == opts0[k], (k, opts[k], opts0[k])
    # and back: every field shows exactly what it showed
    _units(dash_duo, "si")
    values = lambda: {f: v[0] for f, v in _fields(dash_duo, every).items()}  # noqa: E731
    want = {f: v[0] for f, v in si.items()}
    until(lambda: values() == want, timeout=20)
    until(lambda: text_of(dash_duo, "#summary-strip") == strip0, timeout=SLOW)
    # an edit is an edit: 94 mph is 151.28 km/h
    _units(dash_duo, "imperial")
    speed = dash_duo.find_element("#input-road-speed")
    speed.send_keys(Keys.CONTROL, "a")
    speed.send_keys("94", Keys.TAB)
    until(lambda: _options(dash_duo).get("road_speed_kmh") == pytest.approx(
        94 * KMH_PER_MPH, rel=1e-8), timeout=SLOW)
    _units(dash_duo, "si")
    until(lambda: _fields(dash_duo, ("input-road-speed",))["input-road-speed"][0] == "151",
          timeout=10)
    assert _options(dash_duo)["road_speed_kmh"] == pytest.approx(94 * KMH_PER_MPH, rel=1e-8)
    assert not text_of(dash_duo, "#alert-error")
    no_console_errors(dash_duo)


def _type(duo, cid, text):
    e = duo.find_element(f"#{cid}")
    e.send_keys(Keys.CONTROL, "a")
    e.send_keys(text, Keys.TAB)


def _suggest(duo):
    """The re-simulated suggestion's table and verdicts (its timing left out)."""
    duo.driver.execute_script("var e = document.getElementById('hist-resim');"
                              "if (e) { e.textContent = ''; }")
    duo.find_element("#button-hist-resim").click()
    until(lambda: "Δ LS bump" in text_of(duo, "#hist-resim"), timeout=SLOW)
    text = text_of(duo, "#hist-resim")
    return text.split("ms)", 1)[1] if "ms)" in text else text


def test_suggest_is_the_same_in_both_unit_systems(dash_duo):
    """Typed v_zone 15.3 / 24.1 mm/s, "Suggest" in SI; flip to imperial (the fields show 0.6 /
    0.95 in/s, i.e. 15.24 / 24.13 mm/s if read as shown): "Suggest" gives the same answer (it
    re-simulates with the SI value behind the fields), and back in SI the fields read 15.3 /
    24.1 again."""
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    dash_duo.driver.find_element("css selector", "#radio-hist-zone input[value='value']").click()
    _type(dash_duo, "input-hist-zone-front", "15.3")
    _type(dash_duo, "input-hist-zone-rear", "24.1")
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    si = _suggest(dash_duo)
    _units(dash_duo, "imperial")
    zones = ("input-hist-zone-front", "input-hist-zone-rear")
    until(lambda: [v[0] for v in _fields(dash_duo, zones).values()] == ["0.6", "0.95"],
          timeout=10)
    assert _suggest(dash_duo) == si
    _units(dash_duo, "si")
    until(lambda: [v[0] for v in _fields(dash_duo, zones).values()] == ["15.3", "24.1"],
          timeout=10)
    _units(dash_duo, "imperial")
    _units(dash_duo, "si")
    assert [v[0] for v in _fields(dash_duo, zones).values()] == ["15.3", "24.1"]
    assert _suggest(dash_duo) == si
    # the MoTeC button in imperial: 0.98 in/s shown, 25 mm/s behind it (back in SI: 25)
    _units(dash_duo, "imperial")
    dash_duo.find_element("#button-zone-motec").click()
    until(lambda: [v[0] for v in _fields(dash_duo, zones).values()] == ["0.98", "0.98"],
          timeout=10)
    _units(dash_duo, "si")
    until(lambda: [v[0] for v in _fields(dash_duo, zones).values()] == ["25", "25"], timeout=10)
    assert not text_of(dash_duo, "#alert-error")
    no_console_errors(dash_duo)


def test_a_reload_in_imperial_keeps_the_exact_v_zone(dash_duo):
    """A typed v_zone of 15.1 mm/s shows 0.59 in/s in imperial; a reload (the tab's saved
    state) brings back the exact value, so SI shows 15.1 again, not 15.0 (0.59 in/s)."""
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    zones = ("input-hist-zone-front", "input-hist-zone-rear")
    # a typed v_zone ("value"): the fields are the analysis' input, not a readout of it
    dash_duo.driver.find_element("css selector", "#radio-hist-zone input[value='value']").click()
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    # 15.1 mm/s shows as 0.59 in/s, which is 14.99 mm/s: read back from the rounded number the
    # field would show 15.0 in SI
    box = dash_duo.driver.find_element("css selector", f"#{zones[0]}")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys("15.1", Keys.TAB)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    si = {k: v[0] for k, v in _fields(dash_duo, zones).items()}
    assert si == {zones[0]: "15.1", zones[1]: "24.1"}, si
    _units(dash_duo, "imperial")
    until(lambda: _fields(dash_duo, zones)[zones[0]][0] != si[zones[0]], timeout=10)
    shown = {k: v[0] for k, v in _fields(dash_duo, zones).items()}
    assert all(_decimals(v) <= 2 for v in shown.values()), shown
    time.sleep(1.5)                                 # the tab's state is saved when idle
    dash_duo.driver.refresh()
    dash_duo.wait_for_contains_text("#summary-strip", "R front", timeout=SLOW)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    until(lambda: {k: v[0] for k, v in _fields(dash_duo, zones).items()} == shown, timeout=20)
    assert dash_duo.driver.find_element(
        "css selector", "#radio-hist-zone input[value='value']").is_selected()
    _units(dash_duo, "si")
    until(lambda: {k: v[0] for k, v in _fields(dash_duo, zones).items()} == si, timeout=20)
