"""Unit tests of the dashboard's log mapping, trimming, velocity and histogram controls
(issue 10): dampviz.dashboard.logdata, views/logmap.py and the histogram view's builders, called
directly (no browser)."""

import warnings

import numpy as np
import plotly.graph_objects as go
import pytest
from conftest import component_nodes

import dampviz as dv
from dampviz.dashboard import cache, files, logdata
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import histograms as hv
from dampviz.dashboard.views import logmap

from test_browser_logmap import logger_csv

CAR = files.load_vehicle(files.DEFAULT_VEHICLE_KEY)


def _upload(text):
    return cache.put_bytes("upload", text.encode("utf-8"))


def _mapping(**over):
    m = {"time": {"column": "zeit", "unit": "s"},
         **{c: {"column": f"pot{k}", "unit": "mm", "kind": "position", "sign": 1}
            for c, k in zip(dv.CORNERS, "abcd")}}
    m.update(over)
    return m


def _view(key, **over):
    args = dict(source="log", log_key=key, pick="all", zone_kind="roll", zone_front=15.2,
                zone_rear=24.1, method="forward", trim=None, min_speed_kmh=None, bin_front=4,
                bin_rear=4, range_front=290, range_rear=290, log_name="my logger.csv")
    args.update(over)
    return hv.hist_view(*args.values())


@pytest.fixture(scope="module")
def logged():
    text = logger_csv(1)
    base = _upload(text)
    key = logmap.apply_mapping(base, dv.LogMapping.from_dict(_mapping()))
    return text, base, key


def test_unsure_upload_opens_the_panel_and_a_remembered_mapping_loads_without_it(logged):
    text, base, _ = logged
    key, ask, ins, shown = logmap.on_upload(base, "a.csv", {})
    assert ask and key is None and ins["needs_review"]
    assert shown["mapping"]["FL"]["column"] == "pota"
    remembered = {ins["header_key"]: _mapping(FL={"column": "pota", "unit": "mm",
                                                  "kind": "position", "sign": -1})}
    key, ask, _, _ = logmap.on_upload(base, "a.csv", remembered)
    assert not ask
    base2, m = logdata.split_key(key)
    assert base2 == base and m.signs["FL"] == -1
    lg = logdata.read(key)
    ref = dv.read_log_text(text, "x.csv", mapping=_mapping())
    np.testing.assert_allclose(lg.position_m["FL"], -ref.position_m["FL"], rtol=0, atol=1e-15)


def test_a_sure_file_loads_without_the_panel():
    key, ask, _, _ = logmap.on_upload(_upload(
        (files.ROOT / "data" / "logs" / "simulated_lap_motec.csv").read_text()), "m.csv", {})
    assert not ask and key.startswith("upload:")


def test_shares_equal_the_core_with_the_same_mapping(logged):
    text, _, key = logged
    s = sess.default_session()
    cur = logdata.histograms(s, dict(sess.DEFAULT_OPTIONS), _view(key))
    ref = dv.damper_histogram(dv.read_log_text(text, "x.csv", mapping=_mapping()), car=CAR)
    for c in dv.CORNERS:
        assert cur["corners"][c]["shares"]["ls_bump"] == pytest.approx(ref[c].ls_bump_pct,
                                                                        abs=1e-9)
    assert cur["source"] == "uploaded log my logger.csv"
    assert cur["included_text"] == "75.0 s of 75.0 s"
    assert [r["corner"] for r in cur["table"]] == list(dv.CORNERS)
    assert cur["zone_text"] == ref["FL"].zone_source + ", for " + CAR.name


def test_trim_range_speed_and_accepted_proposal(logged):
    text, _, key = logged
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    log = dv.read_log_text(text, "x.csv", mapping=_mapping())
    prop = logdata.proposal(key)
    assert prop["text"].startswith("exclude ") and prop["exclude_s"]
    ex = [tuple(w) for w in prop["exclude_s"]]
    cur = logdata.histograms(s, o, _view(key, trim={"t_range": None, "exclude": prop["exclude_s"]}))
    ref = dv.damper_histogram(log, car=CAR, exclude_s=ex)
    assert cur["included_text"] == ref.included_text
    assert cur["corners"]["FR"]["shares"]["hs_rebound"] == pytest.approx(ref["FR"].hs_rebound_pct)
    cur = logdata.histograms(s, o, _view(key, trim={"t_range": [40.0, 60.0], "exclude": None}))
    assert cur["included_s"] == pytest.approx(20.0, abs=0.02)
    # no speed channel: the km/h limit is not applied, and the view says so
    cur = logdata.histograms(s, o, _view(key, min_speed_kmh=30))
    assert cur["included_text"] == "75.0 s of 75.0 s"
    assert any("no vehicle speed" in w for w in cur["warnings"])


@pytest.mark.parametrize("rate_hz", [50.0, 77.0, 100.0])
def test_savgol_on_slow_logs_widens_and_never_errors(rate_hz):
    t = np.arange(int(20 * rate_hz)) / rate_hz
    cols = ["t"] + [f"c{k}" for k in range(4)]
    lines = [",".join(cols)]
    for ti in t:
        lines.append(",".join([f"{ti:.6f}"] + [f"{10 * np.sin(2 * np.pi * 1.5 * ti + k):.6f}"
                                                for k in range(4)]))
    base = _upload("\n".join(lines) + "\n")
    m = {"time": {"column": "t", "unit": "s"},
         **{c: {"column": f"c{k}", "unit": "mm"} for k, c in enumerate(dv.CORNERS)}}
    key = logmap.apply_mapping(base, dv.LogMapping.from_dict(m))
    cur = logdata.histograms(sess.default_session(), dict(sess.DEFAULT_OPTIONS),
                             _view(key, method="savgol"))
    assert any("savgol window widened" in w for w in cur["warnings"])
    # 10 mm amplitude at 1.5 Hz: RMS velocity 2*pi*1.5*10/sqrt(2) = 66.6 mm/s at the damper,
    # times the gain of the 5-point quadratic Savitzky-Golay derivative (weights -2..2 / 10 dt)
    wd = 2 * np.pi * 1.5 / rate_hz
    gain = (2 * np.sin(wd) + 4 * np.sin(2 * wd)) / (10 * wd)
    assert cur["corners"]["FL"]["rms_m_s"] * 1e3 == pytest.approx(
        2 * np.pi * 1.5 * 10 / np.sqrt(2) * gain, rel=0.005)


def test_logged_velocity_magnitudes_warn_and_fall_back():
    t = np.arange(1500) / 100.0
    lines = ["t,pa,pb,pc,pd," + ",".join(f"damper_vel_{c.lower()} [mm/s]" for c in dv.CORNERS)]
    for ti in t:
        x = [10 * np.sin(2 * np.pi * ti + k) for k in range(4)]
        v = [2 * np.pi * 10 * np.cos(2 * np.pi * ti + k) for k in range(4)]
        v[0] = abs(v[0])                                 # FL logs magnitudes only
        lines.append(",".join(f"{z:.6f}" for z in [ti, *x, *v]))
    base = _upload("\n".join(lines) + "\n")
    m = {"time": {"column": "t", "unit": "s"},
         **{c: {"column": f"p{k}", "unit": "mm"} for k, c in zip("abcd", dv.CORNERS)},
         **{f"vel_{c}": {"column": f"damper_vel_{c.lower()} [mm/s]"} for c in dv.CORNERS}}
    key = logmap.apply_mapping(base, dv.LogMapping.from_dict(m))
    cur = logdata.histograms(sess.default_session(), dict(sess.DEFAULT_OPTIONS),
                             _view(key, method="logged"))
    warned = [w for w in cur["warnings"] if "never negative" in w]
    assert warned and all("FL" in w and "FR" not in w and "my logger.csv" in w for w in warned)
    assert any("central difference" in w for w in warned)
    # FL falls back to the derivative of position: bump and rebound shares balance again
    fl = cur["corners"]["FL"]["shares"]
    assert fl["hs_bump"] == pytest.approx(fl["hs_rebound"], abs=1.0)
    assert cur["corners"]["FR"]["rms_m_s"] * 1e3 == pytest.approx(2 * np.pi * 10 / np.sqrt(2),
                                                                   rel=0.002)


@pytest.mark.parametrize("change, msg", [
    ({"time": "quer"}, "time and .*|time"),                      # a flat column as time
    ({"FR": "pota"}, "FL and FR both use column 'pota'"),
    ({"RL": None}, "no column selected for RL"),
    ({"time": None}, "no column selected for time"),
])
def test_bad_mappings_name_role_and_column(logged, change, msg):
    _, base, _ = logged
    cols = {r: (v or {}).get("column") for r, v in _mapping().items()}
    units = {r: (v or {}).get("unit") for r, v in _mapping().items()}
    cols.update(change)
    with pytest.raises(ValueError, match=msg):
        logmap.apply_mapping(base, logmap.mapping_from_controls(cols, units, {}, {}))


def test_bad_mapping_time_that_never_increases_keeps_nothing(logged):
    _, base, _ = logged
    cols = {r: v["column"] for r, v in _mapping().items()}
    units = {r: v.get("unit") for r, v in _mapping().items()}
    cols["time"], cols["FL"] = "pota", "zeit"
    with pytest.raises(ValueError, match="pota"):
        logmap.apply_mapping(base, logmap.mapping_from_controls(cols, units, {}, {}))
    with pytest.raises(ValueError, match="upload a log first"):
        logmap.mapping_from_controls({}, {}, {}, {})
    with pytest.raises(ValueError, match="unit of FL"):
        logmap.mapping_from_controls({r: v["column"] for r, v in _mapping().items()},
                                     {"time": "s"}, {}, {})


def test_text_column_as_time_is_named(logged):
    text = "when,pa,pb,pc,pd\n" + "".join(f"x{i},{i},{i % 3},{i % 5},{i % 7}\n"
                                          for i in range(50))
    base = _upload(text)
    cols = {"time": "when", "FL": "pa", "FR": "pb", "RL": "pc", "RR": "pd"}
    units = {"time": "s", **{c: "mm" for c in dv.CORNERS}}
    with pytest.raises(ValueError, match="when"):
        logmap.apply_mapping(base, logmap.mapping_from_controls(cols, units, {}, {}))


def test_panel_controls_use_the_exact_ids_and_option_strings(logged):
    _, base, _ = logged
    ins = logdata.inspect(base)
    body = logmap.body(ins, None)
    found = {}
    for c in component_nodes(body):
        cid = getattr(c, "id", None)
        if isinstance(cid, dict):
            found[(cid["type"], cid["role"])] = [o["value"] for o in c.options]
    for r in dv.MAPPING_ROLES:
        assert found[("log-map", r)] == [c for c in ins["columns"] if ins["numeric"][c]]
    assert found[("log-map-unit", "time")] == ["s", "ms", "min"]
    assert found[("log-map-unit", "FL")] == ["mm", "m", "in"]
    assert found[("log-map-unit", "a_lat")] == ["g", "m/s2"]
    assert found[("log-map-unit", "speed")] == ["km/h", "m/s", "mph"]
    assert found[("log-map-kind", "RR")] == ["position", "velocity"]
    assert found[("log-map-sign", "RL")] == ["1", "-1"]
    assert logmap.unit_options("FL", "velocity") == [{"label": u, "value": u}
                                                     for u in ("mm/s", "m/s", "in/s")]


def test_bins_must_fit_and_are_per_axle(logged):
    _, _, key = logged
    with pytest.raises(ValueError, match="rear histogram bins.*try a range of 288 or 292"):
        logdata.bins_arg(4, 8, 290, 290)
    b, r = logdata.bins_arg(2, 8, 150, 400)
    assert b == {"front": 0.002, "rear": 0.008} and r == {"front": 0.15, "rear": 0.4}
    cur = logdata.histograms(sess.default_session(), dict(sess.DEFAULT_OPTIONS),
                             _view(key, bin_front=2, bin_rear=8, range_front=150,
                                   range_rear=400))
    assert len(cur["corners"]["FL"]["centres_m_s"]) == 151
    assert len(cur["corners"]["RR"]["centres_m_s"]) == 101
    assert cur["corners"]["FL"]["labels"][0] == "< -149"
    assert cur["corners"]["RR"]["labels"][-1] == ">= 396"


def test_figures_label_overflow_bins_and_bump_positive(logged):
    _, _, key = logged
    cur = logdata.histograms(sess.default_session(), dict(sess.DEFAULT_OPTIONS),
                             _view(key, range_rear=60, bin_rear=4))
    fig = go.Figure(hv.histogram_figure(cur["corners"], None, cur["zones"], "t"))
    named = [t for t in fig.data if t.name == hv.OVERFLOW_NAME]
    assert sum(bool(t.showlegend) for t in named) == 1        # one legend entry, no points
    over = {t.xaxis: t for t in named if not t.showlegend}
    assert all(t.fill in (None, "none") for t in over.values())   # outlined, not filled
    # the rear overflow bins hold what lies beyond ±58 mm/s, labelled as such: each a
    # rectangle at the bin's height, its label at the middle of its top
    rr, ends = cur["corners"]["RR"], over["x4"]
    assert min(rr["overflow_pct"]) > 0.05
    assert [ends.y[2], ends.y[7]] == pytest.approx(rr["overflow_pct"], abs=1e-4)
    # the end bins' own labels on the x axis at their centres ("<" as "&lt;": Plotly drops a
    # label with a bare "<"), the customary minus sign as on the axis' other numbers
    ax = fig.layout.xaxis4
    assert ax.tickmode == "array" and ends.text is None
    assert [ax.ticktext[0], ax.ticktext[-1]] == ["&lt; \u221258", ">= 58"]
    assert [ax.tickvals[0], ax.tickvals[-1]] == pytest.approx([ends.x[2], ends.x[7]])
    assert ends.customdata[2] == "overflow bin &lt; -58"
    assert "bump +" in fig.layout.xaxis3.title.text
    strip = go.Figure(hv.time_strip_figure(logdata.strip(key)))
    assert [t.name for t in strip.data] == list(dv.CORNERS)
    assert strip.layout.xaxis.title.text == "time [s]"
    assert len(strip.data[0].x) <= logdata.STRIP_POINTS + 2


def test_csv_export_is_the_table(logged):
    _, _, key = logged
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    text = logdata.csv_text(s, o, _view(key))
    lines = text.splitlines()
    assert lines[0] == ",".join(dv.HISTOGRAM_TABLE_COLUMNS)
    assert [ln.split(",")[0] for ln in lines[1:]] == list(dv.CORNERS)
    cur = logdata.histograms(s, o, _view(key))
    assert float(lines[1].split(",")[1]) == pytest.approx(cur["table"][0]["ls_bump_pct"],
                                                          abs=5e-4)


def test_zone_options_name_the_vehicle_and_the_motec_preset():
    opts = hv.zone_options(False, "V8 Supercar")
    assert opts[0]["label"] == "roll velocity (section 6.1) of V8 Supercar"
    assert opts[1]["disabled"]
    assert logdata.MOTEC_ZONE_MM_S == 25.0


def test_mapped_key_round_trip_and_forged_keys(logged):
    _, base, key = logged
    b, m = logdata.split_key(key)
    assert b == base and logdata.mapped_key(base, m) == key
    with pytest.raises(ValueError, match="log key must be"):
        logdata.split_key("file:/etc/passwd")
    with pytest.raises(ValueError, match="channel mapping"):
        logdata.split_key(base + logdata.MAP_SEP + '{"time": "zeit"}')


def test_a_trimmed_range_gives_the_core_histogram_exactly(logged):
    """The view passes only the rows that meet the range (speed); nothing else may change."""
    text, _, key = logged
    log = dv.read_log_text(text, "x.csv", mapping=_mapping())
    cur = logdata.histograms(sess.default_session(), dict(sess.DEFAULT_OPTIONS),
                             _view(key, trim={"t_range": [33.3, 51.7], "exclude": None}))
    ref = dv.damper_histogram(log, car=CAR, t_range_s=(33.3, 51.7))
    assert cur["included_text"] == ref.included_text
    for c in dv.CORNERS:
        np.testing.assert_allclose(cur["corners"][c]["percent"], np.round(ref[c].percent, 4),
                                   rtol=0, atol=1e-12)
        assert cur["corners"][c]["skewness"] == pytest.approx(ref[c].skewness, rel=1e-12)


def test_a_mapped_log_survives_a_session_file(logged):
    """A saved session names the mapped log by its key; the file carries the upload's content
    and the restore reads it with the same mapping."""
    text, base, key = logged
    state = {"format": sess.STATE_FORMAT, "version": sess.STATE_VERSION,
             "session": sess.default_session(), "options": dict(sess.DEFAULT_OPTIONS),
             "baseline": None, "log": {"key": key, "filename": "my logger.csv"}}
    doc = sess.session_file(state, (), "2026-01-01T00:00:00Z")
    assert not doc["uploads"][key].get("missing")
    plan = sess.restore_plan(sess.check_state(doc, ()), sess.default_session())
    assert plan["log"]["key"] == key and not plan["missing"]
    sess.put_uploads(doc["uploads"])                    # content matches the key's upload
    assert logdata.read(plan["log"]["key"]).n_samples == len(text.splitlines()) - 1
