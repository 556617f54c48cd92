"""Browser tests of the dashboard in headless Debian Chromium (dash_duo + selenium).

Select one with ``-k``: load, keyboard, export, import, malformed, log, sessions, clicksteps,
gates.
Every test ends with ``assert not dash_duo.get_logs()`` (no SEVERE browser-console entries).
"""

import json
import time
from pathlib import Path

import pytest
from dash.testing.wait import until
from selenium.webdriver.common.keys import Keys

import dampviz as dv
from test_baseline_helpers import confirm_proposal

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
ADJ = ("ls_bump", "hs_bump", "ls_rebound", "hs_rebound")
SLOW = 90          # first lap simulation compiles numba kernels (cached on disk afterwards)


@pytest.fixture(scope="module", autouse=True)
def warm_numba_kernels():
    """Load (or, on a fresh clone, compile) the numba kernels once, in the test process, before
    the first browser test, so no kernel compiles inside a dash_duo request thread."""
    car = dv.Vehicle.v8_supercar()
    front = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv")
    rear = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv")
    setup = dv.Setup.from_clicks(car, front, rear, front={}, rear={})
    dv.evaluation_criterion(car, 4000.0, 3000.0)
    dv.seven_post_cpl(car, c_front_wheel=3000.0, c_rear_wheel=2300.0)
    dv.seven_post_cpl(car, setup=setup, method="time", duration_s=2.0)
    dv.simulate_lap(setup)
    dv.damper_velocity(dv.read_log(ROOT / "data" / "logs" / "simulated_lap_b5.txt"), method="savgol")


def _sid(d):
    return json.dumps(d, sort_keys=True, separators=(",", ":"))


def slider_id(axle, adj):
    return _sid({"type": "click", "axle": axle, "adjuster": adj})


def _thumb(duo, axle, adj):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]);"
        "return e ? e.querySelector('[role=\"slider\"]') : null;", slider_id(axle, adj))


def slider_value(duo, axle, adj):
    t = _thumb(duo, axle, adj)
    return None if t is None else int(float(t.get_attribute("aria-valuenow")))


def slider_values(duo):
    return {(a, j): slider_value(duo, a, j) for a in ("front", "rear") for j in ADJ}


def readout(duo, axle, adj):
    return duo.driver.execute_script(
        "var e = document.getElementById(arguments[0]); return e ? e.textContent : null;",
        _sid({"type": "click-readout", "axle": axle, "adjuster": adj}))


def figure_json(duo, graph_id, part="data"):
    """JSON of a rendered graph's data (or layout annotations) as plotly holds it."""
    return duo.driver.execute_script(
        "var g = document.getElementById(arguments[0]);"
        "if (!g) return null; var p = g.querySelector('.js-plotly-plot');"
        "if (!p || !p.data) return null;"
        "if (arguments[1] === 'annotations') return JSON.stringify("
        "  (p.layout.annotations || []).map(function (a) { return a.text; }));"
        "return JSON.stringify(p.data.map(function (t) { return [t.name, t.x, t.y]; }));",
        graph_id, part)


def text_of(duo, css):
    els = duo.driver.find_elements("css selector", css)
    return els[0].text if els else ""


def open_tab(duo, tab_id, graph_id=None):
    duo.find_element(f"#{tab_id}").click()
    if graph_id:
        until(lambda: figure_json(duo, graph_id) not in (None, "[]"), timeout=SLOW)


def open_vehicle_panel(duo):
    """Open the vehicle panel the way a click on its summary does; its fields exist only while
    it is open (filled by the server on the toggle): wait for them."""
    duo.driver.execute_script("document.getElementById('details-vehicle').open = true")
    until(lambda: duo.driver.execute_script(
        "return document.querySelectorAll('#vehicle-grid input').length") > 0, timeout=SLOW)


def start(duo):
    import app as appmod

    duo.start_server(appmod.create_app())
    duo.wait_for_contains_text("#summary-strip", "R front", timeout=SLOW)
    duo.wait_for_contains_text("#summary-strip", "FL LS bump", timeout=SLOW)
    until(lambda: slider_value(duo, "front", "ls_bump") is not None, timeout=SLOW)


def upload(duo, upload_id, path):
    inp = duo.driver.find_element("css selector", f"#{upload_id} input[type=file]")
    # chromedriver appends to a ``multiple`` input's files (a user's pick replaces them)
    duo.driver.execute_script("arguments[0].value = '';", inp)
    inp.send_keys(str(path))


def _models():
    return (dv.DamperModel.from_csv(ROOT / "data/dampers/example_front.csv"),
            dv.DamperModel.from_csv(ROOT / "data/dampers/example_rear.csv"))


def screen_setup(duo):
    """The Setup that the sliders on screen describe."""
    fm, rm = _models()
    vals = slider_values(duo)
    return dv.Setup.from_clicks(dv.Vehicle.v8_supercar(), fm, rm,
                                front={j: vals[("front", j)] for j in ADJ},
                                rear={j: vals[("rear", j)] for j in ADJ})


def idle(driver):
    """True when the Dash renderer has no callback in flight and the relay no slider move to
    hand on to the stores (htmltext.Relay)."""
    return driver.execute_script(
        "return !document.querySelector('[data-dash-is-loading=\"true\"]') && "
        "!document.querySelector('._dash-loading-callback') && "
        "!(window.dampviz && window.dampviz.relayIdle && !window.dampviz.relayIdle());")


def no_console_errors(duo):
    # let in-flight callbacks finish first: their errors would otherwise be missed, and the
    # server would be stopped under a pending request
    until(lambda: idle(duo.driver), timeout=SLOW)
    logs = duo.get_logs()
    assert not logs, logs


# ---------------------------------------------------------------------------------------------
def test_load(dash_duo):
    """The page loads, every view renders, and the console has no errors."""
    start(dash_duo)
    for tab, graph in (("tab-frf", "graph-frf"), ("tab-criterion", "graph-criterion"),
                       ("tab-rig", "graph-rig"), ("tab-curves", "graph-damper-curves"),
                       ("tab-hist", "graph-histogram")):
        open_tab(dash_duo, tab, graph)
    open_tab(dash_duo, "tab-sheet")
    dash_duo.wait_for_contains_text("#table-setup", "FL", timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def test_keyboard(dash_duo):
    """Front LS bump moved with the keyboard changes the summary strip, the damper-curve data and
    the histogram shares."""
    start(dash_duo)
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    curves0 = figure_json(dash_duo, "graph-damper-curves")
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    hist0 = figure_json(dash_duo, "graph-histogram", "annotations")
    summary0 = text_of(dash_duo, "#summary-strip")
    v0 = slider_value(dash_duo, "front", "ls_bump")

    _thumb(dash_duo, "front", "ls_bump").send_keys(Keys.ARROW_RIGHT)

    until(lambda: slider_value(dash_duo, "front", "ls_bump") == v0 + 1, timeout=10)
    until(lambda: readout(dash_duo, "front", "ls_bump").startswith(f"{v0 + 1} clicks"),
          timeout=SLOW)
    until(lambda: figure_json(dash_duo, "graph-histogram", "annotations") != hist0, timeout=SLOW)
    until(lambda: text_of(dash_duo, "#summary-strip") != summary0, timeout=SLOW)
    hist1 = json.loads(figure_json(dash_duo, "graph-histogram", "annotations"))
    assert any("FL: LS bump" in t for t in hist1)
    assert hist1 != json.loads(hist0)
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    until(lambda: figure_json(dash_duo, "graph-damper-curves") != curves0, timeout=SLOW)
    no_console_errors(dash_duo)


def test_export(dash_duo):
    """Export CSV, read the downloaded file with Setup.from_csv: it equals the setup on screen."""
    start(dash_duo)
    _thumb(dash_duo, "rear", "hs_bump").send_keys(Keys.ARROW_RIGHT)     # a non-default setup
    v = slider_value(dash_duo, "rear", "hs_bump")
    until(lambda: readout(dash_duo, "rear", "hs_bump").startswith(f"{v} clicks"), timeout=SLOW)
    open_tab(dash_duo, "tab-sheet")
    dash_duo.wait_for_contains_text("#table-setup", "FL", timeout=SLOW)
    dash_duo.find_element("#button-export-csv").click()
    folder = Path(dash_duo.download_path)
    until(lambda: [p for p in folder.glob("*.csv")], timeout=30)
    path = next(folder.glob("*.csv"))
    until(lambda: path.stat().st_size > 0 and not list(folder.glob("*.crdownload")), timeout=30)
    assert "V8_Supercar" in path.name and time.strftime("%Y-%m-%d") in path.name
    got = dv.Setup.from_csv(path)
    assert got == screen_setup(dash_duo)
    assert got.corner("RL").clicks["hs_bump"] == v
    no_console_errors(dash_duo)


def test_import(dash_duo, tmp_path):
    """Import a sheet: the sliders move to its clicks."""
    start(dash_duo)
    fm, rm = _models()
    front = {"ls_bump": 8, "hs_bump": 12, "ls_rebound": 9, "hs_rebound": 13}
    rear = {"ls_bump": 5, "hs_bump": 6, "ls_rebound": 7, "hs_rebound": 8}
    sheet = dv.Setup.from_clicks(dv.Vehicle.v8_supercar(), fm, rm, front=front, rear=rear)
    path = tmp_path / "imported_sheet.csv"
    sheet.to_csv(path, notes="browser test")
    open_tab(dash_duo, "tab-sheet")
    upload(dash_duo, "upload-setup", path)
    confirm_proposal(dash_duo)               # issue 26: the import waits for its "Apply"
    want = {**{("front", j): front[j] for j in ADJ}, **{("rear", j): rear[j] for j in ADJ}}
    until(lambda: slider_values(dash_duo) == want, timeout=SLOW)
    until(lambda: readout(dash_duo, "front", "ls_bump").startswith("8 clicks"), timeout=SLOW)
    assert screen_setup(dash_duo) == sheet
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def test_malformed(dash_duo, tmp_path):
    """A malformed sheet shows its message in alert-error; sliders and figures are unchanged."""
    start(dash_duo)
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    curves0 = figure_json(dash_duo, "graph-damper-curves")
    before = slider_values(dash_duo)
    bad = tmp_path / "broken_sheet.csv"
    bad.write_text("dampviz_setup_sheet,1\nvehicle,V8\nmode,clicks\n\ncorner,axle,ls_bump_click\n"
                   "FL,front,banana\n", encoding="utf-8")
    open_tab(dash_duo, "tab-sheet")
    table0 = text_of(dash_duo, "#table-setup")
    upload(dash_duo, "upload-setup", bad)
    dash_duo.wait_for_contains_text("#alert-error", "broken_sheet.csv", timeout=SLOW)
    assert slider_values(dash_duo) == before
    assert text_of(dash_duo, "#table-setup") == table0
    open_tab(dash_duo, "tab-curves", "graph-damper-curves")
    assert figure_json(dash_duo, "graph-damper-curves") == curves0
    no_console_errors(dash_duo)


SAMPLE_LOGS = sorted(p.name for p in (ROOT / "data" / "logs").glob("*") if p.is_file()
                     and p.suffix.lower() in (".csv", ".txt", ".dat", ".b5"))


@pytest.mark.parametrize("name", SAMPLE_LOGS or ["<none shipped>"])
def test_log(dash_duo, name):
    """Upload a shipped sample log (B.5 and MoTeC CSV): the histograms show it."""
    sample = ROOT / "data" / "logs" / name
    assert sample.is_file(), "no sample log shipped in data/logs (issue 5)"
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    upload(dash_duo, "upload-log", sample)
    dash_duo.wait_for_contains_text("#hist-info", f"uploaded log {sample.name}", timeout=SLOW)
    until(lambda: sample.name in (figure_json(dash_duo, "graph-histogram", "annotations") or "")
          or sample.name in dash_duo.driver.execute_script(
              "var p = document.querySelector('#graph-histogram .js-plotly-plot');"
              "return p && p.layout.title ? String(p.layout.title.text) : '';"), timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def test_sessions(dash_duo):
    """Two browser sessions keep separate setups (no user state on the server)."""
    from selenium import webdriver

    from conftest import chrome_options

    start(dash_duo)
    base = slider_values(dash_duo)
    other = webdriver.Chrome(options=chrome_options())
    try:
        other.get(dash_duo.server_url)
        _wait_js(other, "return document.getElementById(arguments[0]) !== null",
                 slider_id("front", "ls_bump"))
        # session A: two clicks softer on the front LS bump
        t = _thumb(dash_duo, "front", "ls_bump")
        t.send_keys(Keys.ARROW_RIGHT)
        t.send_keys(Keys.ARROW_RIGHT)
        v_a = base[("front", "ls_bump")] + 2
        until(lambda: readout(dash_duo, "front", "ls_bump").startswith(f"{v_a} clicks"),
              timeout=SLOW)
        # session B still shows the defaults; it changes its rear LS rebound instead
        b_val = _other_value(other, "front", "ls_bump")
        assert b_val == base[("front", "ls_bump")]
        thumb_b = other.execute_script(
            "return document.getElementById(arguments[0]).querySelector('[role=\"slider\"]');",
            slider_id("rear", "ls_rebound"))
        thumb_b.send_keys(Keys.ARROW_LEFT)
        v_b = base[("rear", "ls_rebound")] - 1
        _wait_js(other, "var e = document.getElementById(arguments[0]);"
                        "return e && e.textContent.indexOf(arguments[1]) === 0;",
                 _sid({"type": "click-readout", "axle": "rear", "adjuster": "ls_rebound"}),
                 f"{v_b} clicks")
        # A moves once more: its state must not pick up B's rear change
        _thumb(dash_duo, "front", "ls_bump").send_keys(Keys.ARROW_RIGHT)
        until(lambda: readout(dash_duo, "front", "ls_bump").startswith(f"{v_a + 1} clicks"),
              timeout=SLOW)
        assert slider_value(dash_duo, "rear", "ls_rebound") == base[("rear", "ls_rebound")]
        assert readout(dash_duo, "rear", "ls_rebound").startswith(
            f"{base[('rear', 'ls_rebound')]} clicks")
        assert _other_value(other, "front", "ls_bump") == base[("front", "ls_bump")]
        severe = [e for e in other.get_log("browser") if e.get("level") == "SEVERE"]
        assert not severe, severe
    finally:
        other.quit()
    no_console_errors(dash_duo)


def _wait_js(driver, script, *args, timeout=SLOW):
    until(lambda: driver.execute_script(script, *args), timeout=timeout)


def _other_value(driver, axle, adj):
    return int(float(driver.execute_script(
        "return document.getElementById(arguments[0]).querySelector('[role=\"slider\"]')"
        ".getAttribute('aria-valuenow');", slider_id(axle, adj))))


def test_oversized_upload(dash_duo, tmp_path, monkeypatch):
    """A file over the upload cap, which the browser refuses without any callback, gets a clear
    message in alert-error, and nothing changes (log, sliders, summary)."""
    from dampviz.dashboard import cache

    monkeypatch.setattr(cache, "MAX_UPLOAD_BYTES", 1024 * 1024)      # 1 MB cap for this test
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    dash_duo.wait_for_contains_text("#hist-info", "simulated lap", timeout=SLOW)
    info0, summary0, sliders0 = (text_of(dash_duo, "#hist-info"),
                                 text_of(dash_duo, "#summary-strip"), slider_values(dash_duo))
    big = tmp_path / "too_big_log.csv"
    big.write_bytes(b"0" * (2 * 1024 * 1024 + 10))
    upload(dash_duo, "upload-log", big)
    dash_duo.wait_for_contains_text("#alert-error", "too_big_log.csv: file is 2.0 MB, larger "
                                    "than the upload limit of 1.0 MB", timeout=10)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    assert text_of(dash_duo, "#hist-info") == info0
    assert text_of(dash_duo, "#summary-strip") == summary0
    # the same for a setup sheet: the sliders stay where they were
    sheet = tmp_path / "too_big_sheet.csv"
    sheet.write_bytes(b"x" * (3 * 1024 * 1024))
    open_tab(dash_duo, "tab-sheet")
    upload(dash_duo, "upload-setup", sheet)
    dash_duo.wait_for_contains_text("#alert-error", "too_big_sheet.csv: file is 3.0 MB",
                                    timeout=10)
    assert slider_values(dash_duo) == sliders0
    no_console_errors(dash_duo)


def test_import_vehicle_label(dash_duo, tmp_path):
    """A sheet of another vehicle: the vehicle selector shows that vehicle and the vehicle panel
    its values."""
    start(dash_duo)
    fm, rm = _models()
    car = dv.Vehicle.v8_supercar().replace(name="Stiff front car", k_wheel_front_n_m=70000.0)
    path = tmp_path / "stiff_sheet.csv"
    dv.Setup.from_clicks(car, fm, rm, front={"ls_bump": 8}, rear={}).to_csv(path)
    open_tab(dash_duo, "tab-sheet")
    upload(dash_duo, "upload-setup", path)
    confirm_proposal(dash_duo)
    dash_duo.wait_for_contains_text("#select-vehicle", "Stiff front car (from sheet "
                                    "stiff_sheet.csv)", timeout=SLOW)
    field = _sid({"type": "vehicle-field", "field": "k_wheel_front_n_m"})
    open_vehicle_panel(dash_duo)
    until(lambda: dash_duo.driver.execute_script(
        "return document.getElementById(arguments[0]).value;", field) == "70", timeout=SLOW)
    dash_duo.wait_for_contains_text("#table-setup", "Stiff front car", timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def _choose(duo, dropdown_id, label):
    duo.find_element(f"#{dropdown_id}").click()
    until(lambda: any(o.text.strip() == label for o in
                      duo.driver.find_elements("css selector", "[role=option]")), timeout=10)
    next(o for o in duo.driver.find_elements("css selector", "[role=option]")
         if o.text.strip() == label).click()


def _radio(duo, radio_id, label):
    next(lab for lab in duo.driver.find_elements("css selector", f"#{radio_id} label")
         if lab.text.strip() == label).click()


def test_hist_zone_and_segment(dash_duo):
    """The v_zone selector and the lap/segment picker change the histograms; the baseline is
    recomputed for the same segment; switching the source goes back to the whole log."""
    start(dash_duo)
    dash_duo.find_element("#button-pin-baseline").click()
    dash_duo.wait_for_contains_text("#baseline-label", "pinned", timeout=SLOW)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    dash_duo.wait_for_contains_text("#hist-info", "roll velocity, section 6.1", timeout=SLOW)
    hist0 = figure_json(dash_duo, "graph-histogram", "annotations")
    _radio(dash_duo, "radio-hist-zone", "damper knee")
    dash_duo.wait_for_contains_text("#hist-info", "front bump 100.0 / rebound 50.0, rear bump "
                                    "50.0 / rebound 100.0 mm/s (damper knee)", timeout=SLOW)
    until(lambda: figure_json(dash_duo, "graph-histogram", "annotations") != hist0, timeout=SLOW)
    _choose(dash_duo, "select-hist-segment", "segment: T1")
    dash_duo.wait_for_contains_text("#hist-info", "segment T1", timeout=SLOW)
    until(lambda: "segment T1" in dash_duo.driver.execute_script(
        "var p = document.querySelector('#graph-histogram .js-plotly-plot');"
        "return p && p.layout.title ? String(p.layout.title.text) : '';"), timeout=SLOW)
    # the baseline overlay is the baseline's T1 with the knee zone: equal to the current one
    # (same setup), so every front LS delta in the summary strip is zero
    until(lambda: text_of(dash_duo, "#summary-strip").count("Δ +0.0 % pts") == 4, timeout=SLOW)
    _radio(dash_duo, "radio-hist-zone", "value:")
    inp = dash_duo.find_element("#input-hist-zone-front")
    inp.send_keys(Keys.CONTROL, "a")
    inp.send_keys("30", Keys.ENTER)
    dash_duo.wait_for_contains_text("#hist-info", "front 30.0, rear 24.1 mm/s (given)",
                                    timeout=SLOW)
    upload(dash_duo, "upload-log", ROOT / "data" / "logs" / "simulated_lap_b5.txt")
    dash_duo.wait_for_contains_text("#hist-info", "uploaded log simulated_lap_b5.txt · whole log",
                                    timeout=SLOW)
    _choose(dash_duo, "select-hist-segment", "segment: T2")
    dash_duo.wait_for_contains_text("#hist-info", "simulated_lap_b5.txt · segment T2",
                                    timeout=SLOW)
    _radio(dash_duo, "radio-hist-source", "simulated lap (live)")
    dash_duo.wait_for_contains_text("#hist-info", "Synthetic Raceway", timeout=SLOW)
    dash_duo.wait_for_contains_text("#select-hist-segment", "whole log / lap", timeout=SLOW)
    assert text_of(dash_duo, "#alert-error") == ""
    no_console_errors(dash_duo)


def test_bad_uploads_keep_the_state(dash_duo, tmp_path):
    """A malformed vehicle JSON, a malformed damper CSV and a binary file as a log: each shows
    the core's message (file, line, field) in alert-error; sliders, selectors, summary and the
    histogram source stay as they were."""
    start(dash_duo)
    open_tab(dash_duo, "tab-hist", "graph-histogram")
    dash_duo.wait_for_contains_text("#hist-info", "simulated lap", timeout=SLOW)

    def snapshot():
        until(lambda: idle(dash_duo.driver), timeout=SLOW)
        return (slider_values(dash_duo), text_of(dash_duo, "#summary-strip"),
                text_of(dash_duo, "#select-vehicle"), text_of(dash_duo, "#select-model-front"),
                text_of(dash_duo, "#hist-info"))

    before = snapshot()
    car = tmp_path / "broken_car.json"
    car.write_text('{"name": "x", "m_half_kg": 700,\n "k_tyre_front_n_m": "stiff",\n',
                   encoding="utf-8")
    model = tmp_path / "broken_model.csv"
    text = (ROOT / "data/dampers/example_front.csv").read_text(encoding="utf-8").splitlines()
    row = next(i for i, line in enumerate(text) if line.startswith("5,"))
    text[row] = "5,21005.0,abc,21005.0,20749.0"
    model.write_text("\n".join(text) + "\n", encoding="utf-8")
    junk = tmp_path / "junk_log.csv"
    junk.write_bytes(bytes(range(256)) * 40)
    for upload_id, path, message in (
            ("upload-vehicle", car, "broken_car.json: line 3"),
            ("upload-model-front", model,
             f"broken_model.csv: line {row + 1}, column 'c_hs_bump_damper_ns_m': 'abc'"),
            ("upload-log", junk, "junk_log.csv: binary file")):
        upload(dash_duo, upload_id, path)
        dash_duo.wait_for_contains_text("#alert-error", message, timeout=SLOW)
        assert "Traceback" not in text_of(dash_duo, "#alert-error")
        assert snapshot() == before
    no_console_errors(dash_duo)


def test_clicksteps(dash_duo):
    """Rig tab: "CPL per click" shows the core's one-click-either-way CPL changes of all 8
    adjusters, goes stale when a slider moves (the slider stays live while it computes), is
    disabled in direct mode; "Run section 5.2 iteration" shows Table 5-1 and its note."""
    start(dash_duo)
    open_tab(dash_duo, "tab-rig", "graph-rig")
    until(lambda: "press" in text_of(dash_duo, "#rig-clicksteps").lower(), timeout=SLOW)
    v0 = slider_value(dash_duo, "front", "ls_bump")
    dash_duo.find_element("#button-rig-clicksteps").click()
    _thumb(dash_duo, "front", "ls_bump").send_keys(Keys.ARROW_RIGHT)    # while it computes
    until(lambda: readout(dash_duo, "front", "ls_bump").startswith(f"{v0 + 1} clicks"),
          timeout=SLOW)
    until(lambda: "ΔCPL front" in text_of(dash_duo, "#rig-clicksteps"), timeout=SLOW)
    until(lambda: "stale" in text_of(dash_duo, "#rig-clicksteps"), timeout=SLOW)
    # computed again for the setup on screen: fresh, and the numbers are the core's
    dash_duo.find_element("#button-rig-clicksteps").click()
    until(lambda: "ΔCPL front" in text_of(dash_duo, "#rig-clicksteps")
          and "stale" not in text_of(dash_duo, "#rig-clicksteps"), timeout=SLOW)
    until(lambda: idle(dash_duo.driver), timeout=SLOW)
    rows = dash_duo.driver.find_elements("css selector", "#rig-clicksteps tbody tr")
    assert len(rows) == 8
    first = [td.text for td in rows[0].find_elements("css selector", "td")]
    assert first[0] == "front LS bump" and int(first[1]) == v0 + 1
    res = dv.cpl_click_steps(screen_setup(dash_duo), "front", "ls_bump",
                             clicks=[v0, v0 + 1, v0 + 2])
    harder, softer = res.effect("harder"), res.effect("softer")
    assert [float(x) for x in first[2:6]] == pytest.approx(
        [harder[0], harder[1], softer[0], softer[1]], abs=0.051)
    assert dash_duo.driver.find_elements("css selector", "#rig-clicksteps td.best")
    # section 5.2 iteration next to Table 5-1, with the note
    dash_duo.find_element("#button-rig-iteration").click()
    until(lambda: "Table 5-1" in text_of(dash_duo, "#rig-iteration")
          and "dampviz, heave sweep" in text_of(dash_duo, "#rig-iteration"), timeout=SLOW)
    assert "not the commercial ChassisSim rig" in text_of(dash_duo, "#rig-iteration")
    # direct mode: the button is disabled and the view says why
    dash_duo.driver.execute_script(
        "Array.from(document.querySelectorAll('#radio-mode input')).find("
        "function (i) { return i.value === 'direct'; }).click();")
    until(lambda: "direct mode has no clicks" in text_of(dash_duo, "#rig-clicksteps"),
          timeout=SLOW)
    assert not dash_duo.find_element("#button-rig-clicksteps").is_enabled()
    no_console_errors(dash_duo)


_COUNT_JS = r"""
window.__cb = [];
if (!window.__fetchWrapped) {
    window.__fetchWrapped = true;
    var orig = window.fetch;
    window.fetch = function (url, opts) {
        var u = String(url && url.url ? url.url : url), p = orig.apply(this, arguments);
        if (u.indexOf('_dash-update-component') < 0) { return p; }
        var body = null, at = window.__cb.length;
        try { body = JSON.parse(opts.body); window.__cb.push(body.output); }
        catch (e) { window.__cb.push('?'); }
        // the answer callback (framework.py) declares every view's outputs and answers only the
        // open tab's: it is recorded as what it answered
        var first = body && body.inputs && body.inputs[0];
        if (first && first.length !== undefined) { first = first[0]; }
        if (first && typeof first.id === 'object' && first.id.type === 'click') {
            var list = window.__cb;
            p.then(function (r) { return r.clone().text(); }).then(function (t) {
                var ans = t ? (JSON.parse(t).response || {}) : {};
                list[at] = '..' + Object.keys(ans).map(function (id) {
                    return Object.keys(ans[id]).map(function (k) { return id + '.' + k; })
                        .join('...'); }).join('...') + '..';
            }).catch(function () {});
        }
        return p;
    };
}
"""
VIEW_OUTPUTS = {"tab-frf": ("graph-frf",), "tab-criterion": ("graph-criterion",),
                "tab-rig": ("graph-rig", "rig-time-result"),
                "tab-curves": ("graph-damper-curves",), "tab-hist": ("graph-histogram",),
                "tab-sheet": ("table-setup",)}


def _requests_of(duo, action):
    duo.driver.execute_script(_COUNT_JS)
    action()
    time.sleep(0.5)
    until(lambda: idle(duo.driver), timeout=SLOW)
    time.sleep(0.5)
    return duo.driver.execute_script("return window.__cb;")


def test_gates(dash_duo):
    """A slider move on one tab sends no request for another tab's view (and at most 3 in
    all); opening a tab sends its view's request."""
    start(dash_duo)
    for tab, graph in (("tab-rig", "graph-rig"), ("tab-hist", "graph-histogram"),
                       ("tab-frf", "graph-frf")):
        opened = _requests_of(dash_duo, lambda: open_tab(dash_duo, tab, graph))
        assert any(VIEW_OUTPUTS[tab][0] + "." in o for o in opened), opened
        for key in (Keys.ARROW_RIGHT, Keys.ARROW_LEFT):
            v0 = slider_value(dash_duo, "front", "ls_bump")
            sent = _requests_of(dash_duo, lambda: _thumb(dash_duo, "front", "ls_bump")
                                .send_keys(key))
            assert slider_value(dash_duo, "front", "ls_bump") != v0
            assert 1 <= len(sent) <= 3, sent
            assert any(VIEW_OUTPUTS[tab][0] + "." in o for o in sent), sent
            others = [o for o in sent for t, outs in VIEW_OUTPUTS.items() if t != tab
                      for x in outs if x + "." in o]
            assert not others, (tab, sent)
    no_console_errors(dash_duo)
