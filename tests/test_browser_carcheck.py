"""Issue 22's dashboard parts in headless Debian Chromium (dash_duo + selenium): the spectrum tab,
the histogram tab's travel and lap parts on an uploaded four-lap log, and "New vehicle" with its
JSON download.

Select one with ``-k``: spectrum_tab, travel_and_laps, new_vehicle.
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from dash.testing.wait import until
from selenium.webdriver.common.keys import Keys

import dampviz as dv
from dampviz.dashboard import services
from dampviz.dashboard import session as sess

from test_dashboard_browser import (SLOW, _choose, _radio, _sid, figure_json, no_console_errors,
                                    open_tab, open_vehicle_panel, start, text_of, upload)

pytestmark = pytest.mark.browser


def _names(duo, graph_id):
    data = figure_json(_seen(duo, graph_id), graph_id)
    return [t[0] for t in json.loads(data)] if data else []


def _look(duo, element_id):
    """Scroll the element into view (the histogram tab's travel and laps parts are computed
    only while on screen)."""
    duo.driver.execute_script(
        "var g = document.getElementById(arguments[0]);"
        "if (g) { g.scrollIntoView({block: 'start'}); }", element_id)
    return duo


def _seen(duo, graph_id):
    """The graph scrolled into view: the histogram tab's travel and lap graphs below the fold
    draw only when seen (assets/lazygraph.js)."""
    duo.driver.execute_script(
        "var g = document.getElementById(arguments[0]);"
        "if (g && g.classList.contains('lazy-graph')) { g.scrollIntoView({block: 'center'}); }",
        graph_id)
    return duo


def _layout_text(duo, graph_id, path):
    return duo.driver.execute_script(
        "var p = document.querySelector('#' + arguments[0] + ' .js-plotly-plot');"
        "if (!p || !p.layout) return ''; var v = p.layout;"
        "arguments[1].split('.').forEach(function (k) { v = v ? v[k] : undefined; });"
        "return v === undefined ? '' : String(v);", graph_id, path)


def _field(duo, name):
    return duo.driver.execute_script("return document.getElementById(arguments[0]);",
                                     _sid({"type": "vehicle-field", "field": name}))


def _type(el, value):
    el.send_keys(Keys.CONTROL, "a")
    el.send_keys(Keys.DELETE)
    el.send_keys(str(value))
    el.send_keys(Keys.TAB)


def four_laps(path):
    """The simulated lap four times at other paces and roughness, written as B.5 (laps kept)."""
    lap = services.simulated_lap(sess.default_session())
    t = np.asarray(lap.time_s, float)
    t = t - t[0]
    fs, ts, pos, starts, t0 = 500.0, [], {c: [] for c in dv.CORNERS}, [], 0.0
    for k, scale in enumerate((1.04, 1.0, 0.985, 1.01)):
        n = int(t[-1] * scale * fs)
        tt = np.arange(n) / fs
        for c in dv.CORNERS:
            pos[c].append(np.interp(tt / scale, t, lap.position_m[c].to_numpy(float))
                          * (1 + 0.06 * (k - 1)))
        ts.append(tt + t0)
        starts.append(t0)
        t0 += n / fs
    laps = pd.DataFrame({"name": [f"Lap {k + 1}" for k in range(4)], "t_start_s": starts,
                         "t_end_s": starts[1:] + [t0], "complete": [True] * 4})
    log = dv.DamperLog(np.concatenate(ts), {c: np.concatenate(v) for c, v in pos.items()},
                       laps=laps, source="four laps")
    dv.write_log_b5(log, path)
    return log


def test_spectrum_tab(dash_duo):
    """The spectrum tab draws the simulated lap's four corners with the models and the modes;
    velocity changes the units; the log source without a log says so."""
    start(dash_duo)
    open_tab(dash_duo, "tab-spectrum", "graph-spectrum")
    until(lambda: "FL log" in _names(dash_duo, "graph-spectrum"), timeout=SLOW)
    names = _names(dash_duo, "graph-spectrum")
    assert {"FL log", "FR log", "RL log", "RR log", "half car front on the road",
            "¼ car rear on the road"} <= set(names)
    assert any(n.startswith("half car: heave") for n in names)
    assert "mm²/Hz" in _layout_text(dash_duo, "graph-spectrum", "yaxis.title.text")
    assert "frequency [Hz]" in _layout_text(dash_duo, "graph-spectrum", "xaxis3.title.text")
    dash_duo.wait_for_contains_text("#spectrum-info", "c_eq front", timeout=SLOW)
    dash_duo.wait_for_contains_text("#table-spectrum-peaks", "body bounce", timeout=SLOW)
    _radio(dash_duo, "spectrum-quantity", "damper velocity")
    until(lambda: "(mm/s)²/Hz" in _layout_text(dash_duo, "graph-spectrum", "yaxis.title.text"),
          timeout=SLOW)
    _radio(dash_duo, "radio-units", "imperial")
    until(lambda: "(in/s)²/Hz" in _layout_text(dash_duo, "graph-spectrum", "yaxis.title.text"),
          timeout=SLOW)
    _radio(dash_duo, "spectrum-source", "uploaded log (histogram tab: mapping and trim)")
    dash_duo.wait_for_contains_text("#spectrum-info", "no log uploaded yet", timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def test_travel_and_laps(dash_duo, tmp_path):
    """An uploaded four-lap log: the lap table marks the fastest lap, the overlay shows it and
    its neighbours, a pick shows the picked laps; a typed bump-stop gap draws its line and
    counts the contacts the core counts; the spectrum tab then shows the log."""
    path = tmp_path / "four_laps.txt"
    log = four_laps(path)
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    upload(dash_duo, "upload-log", path)
    _look(dash_duo, "hist-laps-part")     # the parts below the fold are computed when seen
    dash_duo.wait_for_contains_text("#laps-info", "uploaded log four_laps.txt", timeout=SLOW)
    dash_duo.wait_for_contains_text("#laps-info", "fastest complete lap Lap 3", timeout=SLOW)
    dash_duo.wait_for_contains_text("#table-laps", "★ Lap 3", timeout=SLOW)
    until(lambda: [n for n in _names(dash_duo, "graph-laps") if "fastest" in n], timeout=SLOW)
    # the lap times as the log's laps give them (m:ss.sss); Lap 3 is the quickest by design
    times = {r.name: r.t_end_s - r.t_start_s for r in log.laps.itertuples()}
    shown = {n: f"{int(s // 60)}:{s % 60:06.3f}" for n, s in times.items()}
    assert min(times, key=times.get) == "Lap 3"
    legend = set(_names(dash_duo, "graph-laps"))
    assert legend == {f"Lap 2 ({shown['Lap 2']})", f"★ Lap 3 ({shown['Lap 3']}, fastest)",
                      f"Lap 4 ({shown['Lap 4']})"}
    _choose(dash_duo, "laps-pick", f"Lap 1 ({shown['Lap 1']})")
    until(lambda: set(_names(dash_duo, "graph-laps")) == {f"Lap 1 ({shown['Lap 1']})"},
          timeout=SLOW)
    # travel: no gap yet, then 20 mm front in the vehicle panel
    _look(dash_duo, "hist-travel-part")
    dash_duo.wait_for_contains_text("#travel-info", "no bump-stop gap set", timeout=SLOW)
    until(lambda: _names(dash_duo, "graph-travel") == list(dv.CORNERS), timeout=SLOW)
    open_vehicle_panel(dash_duo)            # its fields are mounted once it has opened
    _type(_field(dash_duo, "bump_stop_gap_damper_front_m"), 20)
    read = dv.read_log(path)
    want = dv.travel_histogram(read, bump_stop_gap_m={"front": 0.020, "rear": None})
    dash_duo.wait_for_contains_text("#table-travel", "20.0 mm", timeout=SLOW)
    text = text_of(dash_duo, "#table-travel")
    assert f"{want['FL'].contact_count}" in text and f"{want['FL'].contact_time_s:.2f} s" in text
    assert want["FL"].contact_count > 0 and want["RL"].contact_count is None
    until(lambda: "bump stop 20.0 mm" in (figure_json(_seen(dash_duo, "graph-travel"),
                                                      "graph-travel", "annotations") or ""),
          timeout=SLOW)
    # the spectrum tab on the same log (the page scrolled: the tab under the summary strip)
    dash_duo.driver.execute_script("document.getElementById('tab-spectrum').click()")
    until(lambda: figure_json(dash_duo, "graph-spectrum") not in (None, "[]"), timeout=SLOW)
    _radio(dash_duo, "spectrum-source", "uploaded log (histogram tab: mapping and trim)")
    until(lambda: "uploaded log four_laps.txt" in _layout_text(dash_duo, "graph-spectrum",
                                                              "title.text"), timeout=SLOW)
    n_seg = dv.travel_spectrum(read, window_s=4.0).n_segments["FL"]
    assert f"{n_seg} segments" in _layout_text(dash_duo, "graph-spectrum", "title.subtitle.text")
    assert log.laps is not None
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def test_new_vehicle(dash_duo):
    """New vehicle from the Formula Student preset under a typed name: the selector names it,
    the panel shows its values; an edit, then Download JSON: the file reads back to that
    vehicle with the edit."""
    start(dash_duo)
    open_vehicle_panel(dash_duo)            # its fields are mounted once it has opened
    _choose(dash_duo, "select-vehicle-preset", "Formula Student car")
    name = dash_duo.find_element("#input-new-vehicle-name")
    name.send_keys("FS 2026")
    name.send_keys(Keys.TAB)
    dash_duo.find_element("#button-new-vehicle").click()
    dash_duo.wait_for_contains_text("#select-vehicle", "FS 2026 (new, from Formula Student car)",
                                    timeout=SLOW)
    fs = dv.vehicle_preset("formula_student")
    until(lambda: _field(dash_duo, "m_total_kg").get_attribute("value") == f"{fs.m_total_kg:g}",
          timeout=SLOW)
    _type(_field(dash_duo, "bump_stop_gap_damper_rear_m"), 12.5)
    was = fs.bump_stop_gap_damper_rear_m
    dash_duo.wait_for_contains_text(
        "#vehicle-note", f"bump-stop gap rear, at the damper "
                         f"{'none' if was is None else f'{was * 1e3:g}'} → 12.5 mm", timeout=SLOW)
    dash_duo.find_element("#button-download-vehicle").click()
    folder = Path(dash_duo.download_path)
    until(lambda: list(folder.glob("FS_2026.json")) and not list(folder.glob("*.crdownload")),
          timeout=30)
    back = dv.Vehicle.from_json(folder / "FS_2026.json")
    assert back == fs.replace(name="FS 2026", bump_stop_gap_damper_rear_m=0.0125)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)
