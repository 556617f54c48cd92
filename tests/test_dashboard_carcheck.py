"""Issue 22's dashboard parts without a browser: the spectrum view's compute, the histogram tab's
travel and lap parts, "New vehicle" and its download, the bump-stop fields of the vehicle panel.

Every number is checked against an independent path: the core called directly on the same data
(``dv.travel_spectrum``, ``dv.predicted_travel_spectrum``, ``dv.half_car_modes``), a closed
form (a sine's peaks and its bump-stop contacts) or numpy.
"""

import json
import math
import re

import numpy as np
import pandas as pd
import plotly.graph_objects as go
import pytest

import dampviz as dv
from dampviz.dashboard import cache, controls, create_app, ids, newvehicle, services
from dampviz.dashboard import session as sess
from dampviz.dashboard.framework import Gate
from dampviz.dashboard import histchoices
from dampviz.dashboard.views import histlaps, histograms, histtravel, spectrum

F_BODY, F_WHEEL = 2.5, 12.0
A_BODY, A_WHEEL = 0.006, 0.0008


@pytest.fixture(scope="module")
def app():
    return create_app(warm=False)            # installs the views (the memos are registered)


def _upload(log, tmp_path, name="log.csv"):
    """The log written to ``name`` (B.5 for .txt: it keeps lap names and completeness; MoTeC
    CSV otherwise) and uploaded: its cache key."""
    path = tmp_path / name
    (dv.write_log_b5 if name.endswith(".txt") else dv.write_log_motec_csv)(log, path)
    return cache.put_bytes("upload", path.read_bytes(), name)


def _sines(duration_s=120.0, fs=500.0, laps=None):
    t = np.arange(0.0, duration_s, 1.0 / fs)
    x = A_BODY * np.sin(2 * np.pi * F_BODY * t) + A_WHEEL * np.sin(2 * np.pi * F_WHEEL * t + 1)
    return dv.DamperLog(t, {c: x for c in dv.CORNERS}, laps=laps, source="two sines")


def _spectrum_gate(s=None, log_key=None, trim=None, units="si"):
    s = s or sess.default_session()
    return Gate.of(s, dict(sess.DEFAULT_OPTIONS), units=units,
                   view=[log_key, "sines.csv" if log_key else None, trim])


def _trace(fig, name):
    return next(t for t in fig["data"] if t["name"] == name)


# --- the spectrum view --------------------------------------------------------------------------
def test_spectrum_of_the_simulated_lap_is_the_cores_on_the_same_lap(app):
    s = sess.default_session()
    fig, info, peaks = spectrum.update_spectrum(_spectrum_gate(s), "lap", "travel",
                                                ["half", "quarter"], 4.0)
    go.Figure(fig)
    lap = services.simulated_lap(s)
    ref = dv.travel_spectrum(lap, window_s=4.0)
    m = (ref.f_hz > 0) & (ref.f_hz <= spectrum.F_MAX_HZ)
    for c in dv.CORNERS:
        tr = _trace(fig, f"{c} log")
        assert tr["x"] == pytest.approx(ref.f_hz[m], rel=1e-4)
        assert tr["y"] == pytest.approx(ref.travel_psd_m2_hz[c][m] * 1e6, rel=1e-3)   # mm²/Hz
    # the prediction at the setup's equivalent linear damping on the options' road
    met = services.metrics(s, dict(sess.DEFAULT_OPTIONS))
    road = sess.options_of(dict(sess.DEFAULT_OPTIONS)).road_psd()
    half = dv.predicted_travel_spectrum(met.vehicle, met.c_eq["front"], met.c_eq["rear"], road,
                                        spectrum.F_MODEL_HZ)
    tr = _trace(fig, "half car front on the road")
    want = half.travel_psd_m2_hz["front"] * 1e6
    got = np.array([np.nan if v is None else v for v in tr["y"]], float)
    ok = want > 0
    assert np.allclose(got[ok], want[ok], rtol=1e-3)
    # every oscillating half-car mode marked at its damped frequency
    modes = dv.half_car_modes(met.vehicle, met.c_eq["front"], met.c_eq["rear"])
    marks = {t["name"] for t in fig["data"] if t["name"].startswith("half car: ")}
    for i in range(len(modes.names)):
        if not modes.overdamped[i] and modes.damped_hz[i] <= spectrum.F_MAX_HZ:
            assert any(f"{modes.damped_hz[i]:.2f} Hz" in n for n in marks), modes.names[i]
    assert "ISO 8608 class A at 150 km/h" in fig["layout"]["title"]["text"]
    assert "simulated lap" in fig["layout"]["title"]["text"]
    assert f"c_eq front {met.c_eq['front']:.0f}" in info
    assert "<table" in peaks and "FL" in peaks


def test_spectrum_of_an_uploaded_two_sine_log_finds_both_peaks(app, tmp_path):
    key = _upload(_sines(), tmp_path, "sines.csv")
    fig, info, peaks = spectrum.update_spectrum(_spectrum_gate(log_key=key), "log", "velocity",
                                                ["quarter"], 4.0)
    go.Figure(fig)
    fl = _trace(fig, "FL log")
    f = np.array(fl["x"])
    y = np.array(fl["y"], float)
    df = f[1] - f[0]
    # velocity power of each sine (amplitude a·2πf, times the central difference's gain)
    for a, f0 in ((A_BODY, F_BODY), (A_WHEEL, F_WHEEL)):
        w = 2 * np.pi * f0
        gain = math.sin(w / 500.0) / (w / 500.0)
        band = np.abs(f - f0) <= 1.0
        assert (y[band].sum() * df) * 1e-6 == pytest.approx((a * w * gain) ** 2 / 2, rel=0.02)
        assert abs(f[band][np.argmax(y[band])] - f0) <= df / 2
    assert "(mm/s)²/Hz" in fig["layout"]["yaxis"]["title"]["text"]
    assert "half car front on the road" not in {t["name"] for t in fig["data"]}
    assert "uploaded log sines.csv" in fig["layout"]["title"]["text"]
    # the peaks table: the body sine in the body band, the wheel sine in the wheel band
    assert f"<td>{F_BODY:.2f}</td>" in peaks and f"<td>{F_WHEEL:.2f}</td>" in peaks
    # the histogram tab's trim: the first half only -> about half the segments
    fig2, _i, _p = spectrum.update_spectrum(_spectrum_gate(log_key=key,
                                                           trim={"t_range": [0, 60],
                                                                 "exclude": None}),
                                            "log", "travel", ["half"], 4.0)
    assert "29 segments" in fig2["layout"]["title"]["subtitle"]["text"]
    assert "59 segments" in fig["layout"]["title"]["subtitle"]["text"]


def test_spectrum_without_a_log_and_with_bad_input(app):
    fig, info, peaks = spectrum.update_spectrum(_spectrum_gate(), "log", "travel", ["half"], 4.0)
    assert "no log uploaded yet" in info and peaks == ""
    with pytest.raises(dv.DampvizError, match="spectrum window"):
        spectrum.update_spectrum(_spectrum_gate(), "lap", "travel", ["half"], 0.01)
    with pytest.raises(dv.DampvizError, match="quantity"):
        spectrum.update_spectrum(_spectrum_gate(), "lap", "psd", ["half"], 4.0)
    with pytest.raises(dv.DampvizError, match="source"):
        spectrum.update_spectrum(_spectrum_gate(), "elsewhere", "travel", ["half"], 4.0)


def test_a_band_without_a_local_maximum_has_no_peak():
    f = np.linspace(0.0, 30.0, 121)
    falling = 1.0 / (1.0 + f)
    assert spectrum._local_peak(f, falling, 1.0, 4.0) is None
    bump = falling + np.exp(-((f - 2.5) / 0.3) ** 2)
    assert spectrum._local_peak(f, bump, 1.0, 4.0) == pytest.approx(2.5)


# --- the histogram tab: travel ------------------------------------------------------------------
def _hist_gate(s, log_key=None, source="log", name="log.csv", units="si"):
    vals = {i.component_id: None for i in histchoices.view_inputs()}
    vals.update({ids.HIST_SOURCE: source, ids.STORE_LOG_KEY: log_key, ids.HIST_PICK: "all",
                 ids.HIST_ZONE: "roll", ids.RADIO_VELOCITY_METHOD: "forward"})
    vals[ids.STORE_LOG_NAME] = name if log_key else None
    view = [vals[i.component_id] for i in histchoices.view_inputs()]
    return Gate.of(s, dict(sess.DEFAULT_OPTIONS), units=units, view=view)


def _with_gaps(front_m, rear_m=None):
    s = sess.default_session()
    car = services.setup_of(s).vehicle.replace(bump_stop_gap_damper_front_m=front_m,
                                               bump_stop_gap_damper_rear_m=rear_m)
    return sess.set_vehicle(s, car)


def test_travel_contacts_of_a_sine_match_the_closed_form(app, tmp_path):
    t = np.arange(0.0, 10.0, 0.001)
    x = 0.030 * np.sin(2 * np.pi * 1.0 * t)                  # 30 mm, 1 Hz
    key = _upload(dv.DamperLog(t, {c: x for c in dv.CORNERS}, source="sine"), tmp_path)
    s = _with_gaps(0.015)                                    # front 15 mm, rear none
    g = _hist_gate(s, key)
    view = histchoices.hist_view(*g.view(len(histchoices.view_inputs())))
    fig, info, table = histtravel.update(g, view, "logged", 1.0)
    go.Figure(fig)
    # above 15 mm for a third of each cycle: 10 contacts, 3.33 s, 33.33 % (arcsin(1/2) = π/6)
    fl_row = table.split("<b>FL</b>")[1].split("</tr>")[0]
    cells = re.findall(r"<td>([^<]*)</td>", fl_row)
    assert cells[3] == "15.0 mm" and cells[4] == "10"
    assert float(cells[5].split()[0]) == pytest.approx(10 / 3, abs=0.01)      # s
    assert float(cells[6].split()[0]) == pytest.approx(100 / 3, abs=0.02)     # %
    assert table.count("not set") == 2                       # the rear corners
    gaps = [sh for sh in fig["layout"]["shapes"] if sh["line"]["color"] == histtravel.GAP_COLOUR]
    assert [sh["x0"] for sh in gaps] == [pytest.approx(15.0)]
    # the shares equal numpy's histogram of the same travel (1 mm bins, whole log)
    fl = _trace(fig, "FL")
    centres = np.array(fl["x"])
    assert np.diff(centres) == pytest.approx(1.0)
    x_read = dv.read_log(tmp_path / "log.csv").position_m["FL"].to_numpy()    # as uploaded
    counts, _e = np.histogram(x_read * 1e3, bins=np.append(centres - 0.5, centres[-1] + 0.5))
    assert np.array(fl["y"]) == pytest.approx(100.0 * counts / counts.sum(), abs=0.02)
    # imperial: inches on the axis, the gap in inches
    imp, _i, tab_in = histtravel.update(g, view, "logged", 1.0, "imperial")
    assert "[in]" in imp["layout"]["xaxis"]["title"]["text"]
    assert f"{15 / 25.4:.3f} in" in tab_in


def test_travel_part_rides_on_the_histogram_view_and_keeps_it_on_error(app, tmp_path):
    t = np.arange(0.0, 10.0, 0.002)
    x = 0.01 * np.sin(2 * np.pi * 1.7 * t)                   # never still: no stationary stretch
    key = _upload(dv.DamperLog(t, {c: x for c in dv.CORNERS}, source="moving"), tmp_path)
    g = _hist_gate(sess.default_session(), key)
    at = {o.component_id: k for k, o in enumerate(histograms.VIEW.outputs)}
    info, travel = at[ids.HIST_INFO], at[ids.TRAVEL_INFO]
    out = histograms.VIEW.compute(g, "stationary", 1.0, None)
    assert len(out) == len(histograms.VIEW.outputs)
    assert "uploaded log log.csv" in out[info]
    travel_info = out[travel]
    assert travel_info.startswith("⚠") and "still" in travel_info
    # without a gap: the info line says where to type one
    out = histograms.VIEW.compute(g, "logged", 1.0, None)
    assert "no bump-stop gap set" in out[travel]
    # the simulated lap: travel from the lap itself
    lap_out = histograms.VIEW.compute(_hist_gate(sess.default_session(), source="lap"),
                                      "logged", 2.0, None)
    assert "simulated lap" in lap_out[travel]
    bad = histograms.VIEW.compute(g, "logged", 500.0, None)      # named in the part's line
    assert bad[travel].startswith("⚠ travel bin width [mm] must be <= 20")
    assert bad[info] == out[info] and bad[0]["data"][0]["name"] == out[0]["data"][0]["name"]


# --- the histogram tab: laps --------------------------------------------------------------------
def _laps_log():
    fs = 500.0
    durations = [30.0, 28.0, 29.0, 10.0]
    t = np.arange(0.0, sum(durations), 1.0 / fs)
    rng = np.random.default_rng(7)
    amp = np.ones_like(t)
    starts = np.cumsum([0.0] + durations[:-1])
    for k, a in enumerate(starts):
        amp[t >= a] = 1.0 + 0.3 * k                        # each lap a little rougher
    x = amp * (0.004 * np.sin(2 * np.pi * 1.8 * t) + 0.0006 * rng.standard_normal(t.size))
    laps = pd.DataFrame({"name": ["Lap 1", "Lap 2", "Lap 3", "In lap"], "t_start_s": starts,
                         "t_end_s": starts + np.array(durations),
                         "complete": [True, True, True, False]})
    return dv.DamperLog(t, {c: x for c in dv.CORNERS}, laps=laps, source="laps")


def test_lap_table_and_overlay_through_the_view(app, tmp_path):
    log = _laps_log()
    key = _upload(log, tmp_path, "laps.txt")
    g = _hist_gate(sess.default_session(), key, name="laps.txt")
    view = histchoices.hist_view(*g.view(len(histchoices.view_inputs())))
    table, fig, options, info = histlaps.update(g, view, None)
    go.Figure(fig)
    assert [o["value"] for o in options] == ["Lap 1", "Lap 2", "Lap 3", "In lap"]
    assert options[1]["label"].startswith("★ Lap 2")
    assert "fastest complete lap Lap 2 0:28.000" in info
    assert "★ Lap 2" in table and table.count("<tr") == 5
    # the shares of each lap equal the core's lap table of the log as read back
    ref = dv.lap_table(dv.read_log(tmp_path / "laps.txt"), method="forward",
                       zone_m_s="roll", car=dv.Vehicle())
    for r in ref.rows:
        fl = r.shares["FL"]
        assert f"{fl['ls_bump_pct']:.1f} / {fl['ls_rebound_pct']:.1f}" in table
    # default overlay: the fastest and the complete laps beside it
    legend = [t["name"] for t in fig["data"] if t.get("showlegend")]
    assert legend == ["Lap 1 (0:30.000)", "★ Lap 2 (0:28.000, fastest)", "Lap 3 (0:29.000)"]
    # a pick: only those laps; a pick of another log's laps falls back to the default
    _t, fig2, _o, _i = histlaps.update(g, view, ["In lap"])
    assert [t["name"] for t in fig2["data"] if t.get("showlegend")] == ["In lap (0:10.000)"]
    _t, fig3, _o, _i = histlaps.update(g, view, ["Lap 99"])
    assert len([t for t in fig3["data"] if t.get("showlegend")]) == 3


def test_lap_part_without_laps_and_without_a_log(app, tmp_path):
    t = np.arange(0.0, 10.0, 0.002)
    key = _upload(dv.DamperLog(t, {c: 0.01 * np.sin(t) for c in dv.CORNERS}), tmp_path)
    g = _hist_gate(sess.default_session(), key)
    view = histchoices.hist_view(*g.view(len(histchoices.view_inputs())))
    table, fig, options, info = histlaps.update(g, view, None)
    assert table == "" and options == [] and "has no laps" in info
    g0 = _hist_gate(sess.default_session(), None)
    view0 = histchoices.hist_view(*g0.view(len(histchoices.view_inputs())))
    assert "no log uploaded yet" in histlaps.update(g0, view0, None)[3]
    # the simulated lap is one lap: one row, marked fastest
    gl = _hist_gate(sess.default_session(), source="lap")
    viewl = histchoices.hist_view(*gl.view(len(histchoices.view_inputs())))
    table, fig, options, info = histlaps.update(gl, viewl, None)
    assert len(options) == 1 and options[0]["label"].startswith("★")


# --- a car of your own --------------------------------------------------------------------------
@pytest.mark.parametrize("key", sorted(dv.presets.VEHICLE_PRESETS))
def test_new_vehicle_is_the_preset_under_its_name(key):
    car = newvehicle.new_vehicle(key, "  Team car 7 ")
    assert car.name == "Team car 7"
    assert car.replace(name=dv.vehicle_preset(key).name) == dv.vehicle_preset(key)
    assert newvehicle.new_vehicle(key).name == f"My {dv.presets.VEHICLE_PRESETS[key][0]}"


def test_new_vehicle_refuses_bad_names_and_presets():
    with pytest.raises(dv.DampvizError, match="unknown vehicle preset"):
        newvehicle.new_vehicle("lemans_hypercar")
    with pytest.raises(dv.DampvizError, match="at most 80"):
        newvehicle.new_vehicle("gt3", "x" * 81)
    with pytest.raises(dv.DampvizError, match="control characters"):
        newvehicle.new_vehicle("gt3", "a\nb")
    with pytest.raises(dv.DampvizError, match="must be text"):
        newvehicle.new_vehicle("gt3", 12)
    assert newvehicle.file_name(dv.Vehicle().replace(name="../../etc/passwd")) == \
        "etc_passwd.json"
    assert newvehicle.file_name(dv.Vehicle().replace(name="FS 2026: Mk II")) == \
        "FS_2026_Mk_II.json"


def test_download_is_the_vehicle_in_use_with_its_edits():
    s = sess.set_vehicle(sess.default_session(), newvehicle.new_vehicle("formula_student", "FS"))
    s = controls._vehicle_field(s, {"field": "bump_stop_gap_damper_rear_m"}, 22.5)   # mm
    s = controls._vehicle_field(s, {"field": "k_wheel_front_n_m"}, 30.0)             # N/mm
    d = newvehicle.download(s)
    assert d["filename"] == "FS.json" and d["type"] == "application/json"
    back = dv.Vehicle.from_json_text(d["content"], source="FS.json")
    assert back == services.setup_of(s).vehicle
    assert back.bump_stop_gap_damper_rear_m == pytest.approx(0.0225)
    assert back.k_wheel_front_n_m == pytest.approx(30000.0)
    assert back.m_total_kg == dv.vehicle_preset("formula_student").m_total_kg
    json.loads(d["content"])


def test_an_emptied_bump_stop_field_is_none_and_a_negative_gap_is_refused():
    s = controls._vehicle_field(sess.default_session(),
                                {"field": "bump_stop_gap_damper_front_m"}, 18.0)
    assert services.setup_of(s).vehicle.bump_stop_gap_damper_front_m == pytest.approx(0.018)
    s = controls._vehicle_field(s, {"field": "bump_stop_gap_damper_front_m"}, None)
    assert services.setup_of(s).vehicle.bump_stop_gap_damper_front_m is None
    with pytest.raises(dv.DampvizError):
        controls._vehicle_field(s, {"field": "bump_stop_gap_damper_front_m"}, -3.0)
    with pytest.raises(dv.DampvizError):                     # other fields stay required
        controls._vehicle_field(s, {"field": "m_total_kg"}, None)
    assert "none → 18" in controls.vehicle_note(
        controls._vehicle_field(s, {"field": "bump_stop_gap_damper_front_m"}, 18.0))
