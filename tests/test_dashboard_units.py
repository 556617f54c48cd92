"""The units switch (issue 14 item 6) in the dashboard's builders: figures, tables, fields and
exports in SI or imperial, values scaled by the exact factors (no app, no browser)."""

import json

import numpy as np
import plotly.graph_objects as go
import pytest
from dash import no_update

import dampviz as dv
from dampviz.units import KMH_PER_MPH, MM_PER_IN, N_PER_LBF, round_display
from dampviz.dashboard import controls, ids, logdata, persistence
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import curves, histograms
from conftest import component_texts as _texts

from clientside import call, client_of, need_node

COMPACT = 6e-4


def _hist():
    centres = np.arange(-0.290, 0.2901, 0.004)
    pct = np.exp(-0.5 * (centres / 0.03) ** 2)
    pct = 100.0 * pct / pct.sum()
    h = {"centres_m_s": centres.tolist(), "percent": pct.tolist(), "fit_percent": pct.tolist(),
         "fit": {"mean_m_s": 0.0, "std_m_s": 0.03}, "labels": ["< -0.288"] + ["x"] * 144
         + [">= 0.288"],
         "shares": {"ls_bump": 20.0, "ls_rebound": 20.0, "hs_bump": 30.0, "hs_rebound": 30.0}}
    return {k: h for k in dv.CORNERS}, centres


def test_histogram_figure_in_imperial_is_the_si_one_over_25_4():
    hist, centres = _hist()
    zones = {k: (0.0152, 0.0152) if k[0] == "F" else (0.0241, 0.0241) for k in dv.CORNERS}
    si = go.Figure(histograms.histogram_figure(hist, hist, zones, "t"))
    imp = go.Figure(histograms.histogram_figure(hist, hist, zones, "t", units="imperial"))
    assert "[mm/s]" in si.layout.xaxis3.title.text
    assert "[in/s]" in imp.layout.xaxis3.title.text and "mm/s" not in imp.layout.xaxis3.title.text
    for a, b in zip(si.data, imp.data):
        np.testing.assert_allclose(np.asarray(b.x, float), np.asarray(a.x, float) / MM_PER_IN)
        assert "mm/s" not in (b.hovertemplate or "")
    assert "in/s" in imp.data[0].hovertemplate
    rects = [s for s in imp.layout.shapes if s.type == "rect" and s.xref == "x4"]
    edges = [x for r in sorted(rects, key=lambda r: r.x0) for x in (r.x0, r.x1)]
    assert edges == pytest.approx([-24.1 / MM_PER_IN, 24.1 / MM_PER_IN, 0.0, 24.1 / MM_PER_IN])
    rr = [t for t in imp.data if t.name == "RR"][0]
    assert rr.customdata[1] == f"{rr.x[1]:.2f}"            # in/s, two decimals
    ends = [t for t in imp.data if t.name.startswith("overflow bins") and t.xaxis == "x4"][0]
    assert [ends.customdata[0], ends.customdata[-1]] == ["overflow bin &lt; -0.0113",
                                                         "overflow bin >= 0.0113"]


def test_histogram_table_info_and_zone_text_in_imperial():
    cur = {"table": [{"corner": "FL", "ls_bump_pct": 20, "hs_bump_pct": 30, "ls_rebound_pct": 20,
                      "hs_rebound_pct": 30, "bump_rebound_ratio": 1.0, "rms_mm_s": 50.8,
                      "skewness": 0.1, "included_s": 60.0}]}
    texts = str(histograms.table_children(cur, "imperial"))
    assert "RMS [in/s]" in texts and "'2.000'" in texts and "mm/s" not in texts
    assert "RMS [mm/s]" in str(histograms.table_children(cur))
    zones = {k: [0.0254, 0.0254] for k in dv.CORNERS}
    assert histograms.zone_text(zones, "imperial") == "front 1.000, rear 1.000 in/s"
    assert "1.000, rear 1.000 in/s" in histograms.hist_info_text({"source": "lap",
                                                                  "zones": zones}, "imperial")


def test_hist_view_reads_the_fields_in_the_units_they_show():
    si = histograms.hist_view("lap", None, "all", "value", 25.4, 50.8, "forward", None, None,
                              4.0, 4.0, 290.0, 290.0, None, "si")
    shown = [histograms.field_shown(v, "imperial") for v in (25.4, 50.8, 4.0, 4.0, 290.0, 290.0)]
    assert shown[:2] == [1.0, 2.0]
    imp = histograms.hist_view("lap", None, "all", "value", shown[0], shown[1], "forward", None,
                               None, *shown[2:], None, "imperial")
    assert imp["zone"]["front"] == pytest.approx(0.0254, rel=1e-12)
    assert imp["zone"]["rear"] == pytest.approx(si["zone"]["rear"], rel=1e-9)
    for axle in ("front", "rear"):
        assert imp["bins"][axle] == pytest.approx(si["bins"][axle], rel=1e-9)
        assert imp["range"][axle] == pytest.approx(si["range"][axle], rel=1e-9)
    assert histograms.field_mm_s("fast", "imperial") == "fast"       # named by the checks
    with pytest.raises(dv.DampvizError, match="units"):
        histograms.field_mm_s(1.0, "furlongs")


def test_zone_fields_follow_the_vehicle_in_imperial():
    from dampviz.dashboard import services
    car = services.setup_of(sess.default_session()).vehicle
    moved = car.replace(mr_front=0.8, mr_rear=0.9)
    was, new = services.default_zone_mm_s(car), services.default_zone_mm_s(moved)
    f, r = controls.zone_fields(car, moved, histograms.field_shown(was["front"], "imperial"),
                                1.3, "imperial")
    assert f == pytest.approx(new["front"] / MM_PER_IN, rel=1e-9) and r is no_update


def test_restored_zone_values_come_in_the_units_the_fields_show():
    view = {ids.HIST_ZONE_FRONT: 1.0, ids.HIST_ZONE_REAR: 2.0, ids.RADIO_UNITS: "imperial"}
    out, memo = persistence.zone_view_values(view, "si")
    assert out[ids.HIST_ZONE_FRONT] == pytest.approx(25.4) and out[ids.RADIO_UNITS] == "imperial"
    assert memo[ids.HIST_ZONE_FRONT]["si"] == pytest.approx(25.4)
    assert persistence.zone_view_values(view, "imperial")[0] == view
    old = {ids.HIST_ZONE_FRONT: 25.4, ids.HIST_ZONE_REAR: None}          # saved before units
    assert persistence.zone_view_values(old, "imperial")[0][ids.HIST_ZONE_FRONT] == 1.0
    assert persistence.zone_view_values(old, "si")[0] == old
    # rounded to the field's resolution, the exact value kept behind it
    out, memo = persistence.zone_view_values({ids.HIST_ZONE_FRONT: 15.3}, "imperial")
    assert out[ids.HIST_ZONE_FRONT] == 0.6 and memo[ids.HIST_ZONE_FRONT]["si"] == 15.3


def test_histogram_csv_in_imperial_has_rms_in_in_s():
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    view = histograms.hist_view("lap", None, "all", "roll", None, None)
    si = logdata.csv_text(s, o, view).splitlines()
    imp = logdata.csv_text(s, o, view, units="imperial").splitlines()
    assert "rms_mm_s" in si[0] and "rms_in_s" in imp[0] and "mm_s" not in imp[0]
    k = si[0].split(",").index("rms_mm_s")
    for a, b in zip(si[1:], imp[1:]):
        assert float(b.split(",")[k]) == pytest.approx(float(a.split(",")[k]) / MM_PER_IN,
                                                       abs=1e-3)


def test_curve_knees_and_hover_in_imperial():
    v = np.linspace(-0.3, 0.3, 7)
    c = {"front": {"v": v, "f": 2000.0 * v, "knees": [(0.1, 200.0)], "colour": "#000"}}
    fig = go.Figure(curves.damper_curves_figure(c, units="imperial"))
    np.testing.assert_allclose(fig.data[1].x, [0.1 / 0.0254])
    np.testing.assert_allclose(fig.data[1].y, [200.0 / N_PER_LBF])
    assert "lbf" in fig.data[0].hovertemplate and "in/s" in fig.data[0].hovertemplate


def test_sheet_export_in_imperial_reimports_as_the_si_one():
    from dampviz.dashboard.views import sheet
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    args = (s, o, None, "lap", None, "all", "value", 1.0, 1.0, "n1")
    setup, kw_si = sheet.sheet_contents(*args[:7], 25.4, 25.4, "n1")
    _, kw_imp = sheet.sheet_contents(*args, field_units="imperial", units="imperial")
    si, imp = setup.to_csv(None, **kw_si), setup.to_csv(None, **kw_imp)
    assert "result_CPL_linear_heave_n" in si and "result_CPL_linear_heave_lbf" in imp
    assert "c_ls_bump_damper_lbf_s_in" in imp.splitlines()[1]
    assert "1.000 in/s at the damper" in imp and "25.4 mm/s at the damper" in si
    a, b = dv.read_setup_sheet_text(si), dv.read_setup_sheet_text(imp)
    assert a.setup == b.setup == setup
    cpl_n = a.results_by_scope["axle"]["CPL_linear_heave_n"]["front"]
    cpl_lbf = b.results_by_scope["axle"]["CPL_linear_heave_lbf"]["front"]
    assert cpl_lbf == pytest.approx(cpl_n / N_PER_LBF, rel=1e-5)
    assert setup.to_xlsx(None, **kw_imp)[:2] == b"PK"


def test_setup_table_in_imperial():
    from dampviz.dashboard import services
    from dampviz.dashboard.views import sheet
    setup = services.setup_of(sess.default_session())
    text = str(sheet.setup_table(setup, "imperial"))
    assert "[lbf·s/in]" in text and "[in/s]" in text and "[lbf/in]" in text
    assert "N·s/m" not in text and "mm/s" not in text


def test_summary_strip_and_readouts_in_imperial():
    from dampviz.dashboard import services, summary
    from dampviz.units import NS_M_PER_LBF_S_IN
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    m = services.metrics(s, o)
    text = " ".join(_texts(summary.summary_children(m, m, None, None, "imperial")))
    assert f"{m.cpl['front'] / N_PER_LBF:.0f} lbf" in text and " N" not in text.replace(
        "N·", "")
    assert f"F {m.c_eq['front'] / NS_M_PER_LBF_S_IN:.1f} · " in text and "lbf·s/in" in text
    setup = services.setup_of(s)
    r = setup.readout("FL")["ls_bump"]
    got = summary.readouts(setup, [{"axle": "front", "adjuster": "ls_bump"}], "imperial")
    assert got == [r.text("imperial")]
    assert f"→ {r.c_damper_ns_m / NS_M_PER_LBF_S_IN:.1f} lbf·s/in at the damper · " in got[0]


# ---- figures converted after they are built (figunits) -------------------------------------------
def test_figunits_relabels_whole_words_and_scales_exactly():
    from dampviz.dashboard import figunits
    from dampviz.units import NS_M_PER_LBF_S_IN
    assert figunits.relabel("c = %{x:.0f} N·s/m, F %{y:.0f} N, Nowlan", {"damping", "force"},
                            "imperial") == "c = %{x:.0f} lbf·s/in, F %{y:.0f} lbf, Nowlan"
    assert figunits.num(3000.0, "damping", "imperial") == f"{3000 / NS_M_PER_LBF_S_IN:.1f}"
    assert figunits.num(3000.0, "damping", "si") == "3000"
    fig = {"data": [{"x": [1000.0, 2000.0], "y": [10.0], "hovertemplate": "%{x:.0f} N·s/m"},
                    {"x": [1.0], "xaxis": "x2", "y": [1.0]}],
           "layout": {"xaxis": {"title": {"text": "damping [N·s/m]"}, "range": [0, 1000]},
                      "shapes": [{"xref": "x", "x0": 1000.0, "x1": 2000.0}]}}
    assert figunits.in_units(fig, "si") is fig and fig["data"][0]["x"] == [1000.0, 2000.0]
    figunits.in_units(fig, "imperial", x="damping")
    np.testing.assert_allclose(fig["data"][0]["x"], np.array([1000.0, 2000.0]) / NS_M_PER_LBF_S_IN)
    assert fig["data"][1]["x"] == [1.0] and fig["data"][0]["y"] == [10.0]
    assert fig["data"][0]["hovertemplate"] == "%{x:.1f} lbf·s/in"
    assert fig["layout"]["xaxis"]["title"]["text"] == "damping [lbf·s/in]"
    assert fig["layout"]["shapes"][0]["x1"] == pytest.approx(2000.0 / NS_M_PER_LBF_S_IN)


def test_rig_criterion_and_frf_in_imperial():
    from dampviz.dashboard.figunits import in_units
    from dampviz.dashboard.views import criterion, frf, rig
    from dampviz.units import NS_M_PER_LBF_S_IN
    car = dv.Vehicle.v8_supercar()
    res = dv.seven_post_cpl(car, c_front_wheel=4250.0, c_rear_wheel=3000.0, mode="heave",
                            method="linear")
    fig = go.Figure(in_units(rig.rig_figure(res, None, "heave"), "imperial", y="force"))
    amp = np.asarray(res.amplitude_front_n)
    np.testing.assert_allclose(fig.data[0].y, (amp[0] if amp.ndim == 2 else amp) / N_PER_LBF,
                               rtol=COMPACT)
    assert fig.layout.yaxis.title.text == "CPL amplitude [lbf]"
    grid = np.arange(500.0, 8001.0, 100.0)
    y = 1000.0 + (grid - 3000.0) ** 2 / 1e4
    sw = go.Figure(in_units(rig.rig_sweep_figure(grid, y, y + 5.0, {"front": 3050.0,
                                                                    "rear": 2000.0}),
                            "imperial", x="damping", y="force"))
    mins = {t.name: (t.x[0], t.y[0]) for t in sw.data if t.name.endswith("minimum")}
    assert mins["front minimum"] == pytest.approx((3000.0 / NS_M_PER_LBF_S_IN, 1000.0 / N_PER_LBF))
    assert "[lbf·s/in]" in sw.layout.xaxis.title.text and "[lbf]" in sw.layout.yaxis.title.text
    assert "lbf·s/in" in sw.data[0].hovertemplate and " N" not in sw.data[0].hovertemplate
    fs = dv.criterion_sweep(car, grid, swept="front", held_c_wheel=3000.0)
    rs = dv.criterion_sweep(car, grid, swept="rear", held_c_wheel=4000.0)
    cf = go.Figure(in_units(criterion.criterion_figure(fs, rs, {"front": 4000.0, "rear": 3000.0}),
                            "imperial", x="damping"))
    opt = [t for t in cf.data if t.name == "front optimum"][0]
    assert opt.x[0] == pytest.approx(fs.c_opt_front / NS_M_PER_LBF_S_IN)
    assert opt.y[0] == pytest.approx(fs.r_min_front, rel=1e-12)        # R is dimensionless
    assert "[lbf·s/in]" in cf.layout.xaxis.title.text and "[-]" in cf.layout.yaxis.title.text
    f = np.geomspace(0.3, 30, 50)
    half = dv.half_car_frf(car, 4250.0, 3000.0, f)
    cur = {"pitch": half.pitch, "front_unsprung": half.front_unsprung}
    si = go.Figure(frf.frf_figure(f, cur, None, ["pitch", "front_unsprung"]))
    imp = go.Figure(frf.frf_in_units(frf.frf_figure(f, cur, None, ["pitch", "front_unsprung"]),
                                     "imperial"))
    for a, b in zip(si.data, imp.data):
        want = np.asarray(a.y, float) * (0.0254 * 180 / np.pi  # rad/m -> deg/in
                                         if a.name.startswith("pitch") and a.yaxis == "y"
                                         else 1.0)
        np.testing.assert_allclose(np.asarray(b.y, float), want)
    assert "deg/in" in imp.layout.yaxis.title.text and "dimensionless" in imp.layout.yaxis.title.text


# ---- the left column's fields (panelunits) through the controls' callback ------------------------
def _post(app, client, output, values, changed):
    from conftest import callback_request, open_panels
    body = callback_request(app, output, layout=open_panels(app.layout()), values=values,
                            changed=changed)
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200, r.get_data(as_text=True)[:300]
    return r.get_json()


def _pid(**kw):
    import json as _json
    return _json.dumps(kw, sort_keys=True, separators=(",", ":"))


def test_typed_imperial_fields_reach_the_session_in_si(app, client):
    from dampviz.units import NS_M_PER_LBF_S_IN, N_M_PER_LBF_IN
    s = sess.default_session()
    field = _pid(field="k_wheel_front_n_m", type="vehicle-field")
    ans = _post(app, client, "store-setup.data",
                {("store-setup", "data"): s, (field, "value"): 600.0,
                 ("radio-units", "value"): "imperial",
                 ("store-panel-field-units", "data"): "imperial"}, [field + ".value"])
    car = sess.setup_of(ans["response"]["store-setup"]["data"]).vehicle
    assert car.k_wheel_front_n_m == pytest.approx(600.0 * N_M_PER_LBF_IN, rel=1e-12)
    d = sess.set_mode(s, "direct")
    field = _pid(axle="front", param="c_ls_bump", type="direct-coef")
    ans = _post(app, client, "store-setup.data",
                {("store-setup", "data"): d, (field, "value"): 20.0,
                 ("radio-units", "value"): "imperial",
                 ("store-panel-field-units", "data"): "imperial"}, [field + ".value"])
    new = ans["response"]["store-setup"]["data"]
    c = sess.setups_of(new)["direct"].corner("FL")
    got = (c.damper_at_wheel if d["direct_at"] == "wheel" else c.damper_at_damper).c_ls_bump
    assert got == pytest.approx(20.0 * NS_M_PER_LBF_S_IN, rel=1e-9)


def test_a_restore_writes_the_fields_in_the_switchs_units(app, client):
    import time as _time
    from dampviz.units import N_M_PER_LBF_IN
    s = sess.set_mode(sess.default_session(), "direct")
    ans = _post(app, client, "store-setup.data",
                {("store-setup", "data"): sess.default_session(),
                 ("store-pending", "data"): {"session": s, "nonce": _time.time()},
                 ("radio-units", "value"): "imperial",
                 ("store-panel-field-units", "data"): "si"}, ["store-pending.data"])
    resp = ans["response"]
    assert resp["store-panel-field-units"]["data"] == "imperial"
    shown = sess.direct_display(s)
    direct = resp[_pid(axle="front", param="v_knee_bump", type="direct-coef")]["value"]
    # issue 26: written rounded to the unit's resolution (in/s 0.01, lbf/in 1)
    assert direct == round_display(shown["front"]["v_knee_bump"] / 1e3, "velocity", "imperial")
    k = resp[_pid(field="k_wheel_front_n_m", type="vehicle-field")]["value"]
    car = sess.setup_of(s).vehicle
    assert k == round(car.k_wheel_front_n_m / N_M_PER_LBF_IN)


def test_panel_labels_and_factors():
    from dampviz.dashboard import panelunits
    assert panelunits.direct_label("c_ls_bump", "imperial") == "LS bump [lbf·s/in]"
    assert panelunits.direct_label("v_knee_bump") == "bump knee [mm/s]"
    assert panelunits.vehicle_label("m_total_kg", "imperial") == "total mass [lb]"
    assert panelunits.vehicle_label("h_cog_m", "imperial") == "CoG height [in]"
    assert panelunits.vehicle_label("mr_front", "imperial") == "motion ratio front [-]"
    i = {"type": ids.VEH, "field": "m_total_kg"}
    assert panelunits.from_field(i, 100.0, "imperial") == pytest.approx(45.359237)
    assert panelunits.to_fields([i], [45.359237], "imperial") == [100.0]


def test_a_flip_rewrites_the_fields_and_keeps_the_session(app, client):
    from dampviz.units import KG_PER_LB
    s = sess.default_session()
    ans = _post(app, client, "store-setup.data",
                {("store-setup", "data"): s, ("radio-units", "value"): "imperial",
                 ("store-panel-field-units", "data"): "si"}, ["radio-units.value"])
    resp = ans["response"]
    assert "store-setup" not in resp                      # nothing downstream wakes
    assert resp["store-panel-field-units"]["data"] == "imperial"
    m = resp[_pid(field="m_total_kg", type="vehicle-field")]["value"]
    assert m == round(sess.setup_of(s).vehicle.m_total_kg / KG_PER_LB)     # lb to 1
    # a restore sets the switch and the pending session at once: the session is applied
    import time as _time
    d = sess.set_mode(s, "direct")
    ans = _post(app, client, "store-setup.data",
                {("store-setup", "data"): s, ("radio-units", "value"): "imperial",
                 ("store-pending", "data"): {"session": d, "nonce": _time.time()},
                 ("store-panel-field-units", "data"): "si"},
                ["radio-units.value", "store-pending.data"])
    assert ans["response"]["store-setup"]["data"]["mode"] == "direct"


def test_r_map_in_imperial_and_its_patch_in_the_maps_units():
    from dampviz.dashboard.figunits import in_units
    from dampviz.dashboard.views import criterion
    from dampviz.units import NS_M_PER_LBF_S_IN
    c = np.linspace(1000.0, 8000.0, 5)
    cmap = dv.CriterionMap(c_front_grid=c, c_rear_grid=c, front=np.ones((5, 5)),
                           rear=np.ones((5, 5)), method="thesis", method_label="thesis")
    fig = go.Figure(in_units(criterion.rmap_figure(cmap, {"front": 4000.0, "rear": 3000.0}),
                             "imperial", x="damping", y="damping"))
    np.testing.assert_allclose(fig.data[0].x, c / NS_M_PER_LBF_S_IN)
    np.testing.assert_allclose(fig.data[0].y, c / NS_M_PER_LBF_S_IN)
    np.testing.assert_allclose(fig.data[0].z, 2.0 * np.ones((5, 5)))   # R (total) is dimensionless
    assert "[lbf·s/in]" in fig.layout.xaxis.title.text and "[lbf·s/in]" in fig.layout.yaxis.title.text
    assert fig.layout.yaxis.scaleanchor == "x"
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    p = criterion.rmap_patch({"setup": s, "options": o, "units": "imperial"}, s, o)
    from dampviz.dashboard import services
    m = services.metrics(s, o)
    got = p.to_plotly_json()["operations"]
    xs = [op["params"]["value"] for op in got if op["location"][-1] == "x"]
    assert xs == [[pytest.approx(m.c_eq["front"] / NS_M_PER_LBF_S_IN)]]

    def notes(patch):
        ops = patch.to_plotly_json()["operations"]
        return [a["text"] for op in ops if op["location"] == ["layout", "annotations"]
                for a in op["params"]["value"]]
    # after a flip of the switch the map keeps its own units, and says so
    assert notes(criterion.rmap_patch({"setup": s, "options": o, "units": "imperial"}, s, o,
                                      "imperial")) == []
    assert notes(criterion.rmap_patch({"setup": s, "options": o, "units": "imperial"}, s, o,
                                      "si")) == [
        "map drawn in lbf·s/in: recompute to draw it in N·s/m"]


def test_vehicle_note_in_imperial():
    from dampviz.units import KG_PER_LB
    s = sess.default_session()
    car = sess.setup_of(s).vehicle
    edited = sess.set_vehicle_field(s, "m_total_kg", car.m_total_kg + 10.0)
    note = controls.vehicle_note(edited, "imperial")
    a, b = car.m_total_kg / KG_PER_LB, (car.m_total_kg + 10.0) / KG_PER_LB
    # issue 26: lb to 1
    assert note == f"edited in the vehicle panel: total mass {round(a)} → {round(b)} lb"
    assert controls.vehicle_note(edited).endswith(" kg")


def test_log_time_strip_in_imperial_says_its_units():
    st = {"corners": {c: {"t": [0.0, 1.0], "y": [25.4, -50.8]} for c in dv.CORNERS},
          "speed": {"t": [0.0, 1.0], "y": [100.0, 120.0]}, "span_s": [0.0, 1.0]}
    si = go.Figure(histograms.time_strip_figure(st))
    imp = go.Figure(histograms.time_strip_figure(st, units="imperial"))
    assert si.layout.meta["units"] == "si" and imp.layout.meta["units"] == "imperial"
    np.testing.assert_allclose(imp.data[0].y, [1.0, -2.0], rtol=1e-12)
    assert list(si.data[0].y) == [25.4, -50.8]
    np.testing.assert_allclose(imp.data[-1].y, [100.0 / KMH_PER_MPH, 120.0 / KMH_PER_MPH],
                               rtol=1e-12)                        # the speed in mph
    assert list(si.data[-1].y) == [100.0, 120.0]
    assert "[in]" in imp.layout.yaxis.title.text and "in<extra>" in imp.data[0].hovertemplate
    assert imp.layout.yaxis2.title.text == "speed [mph]" and "mph<" in imp.data[-1].hovertemplate
    assert si.layout.yaxis2.title.text == "speed [km/h]"


@pytest.fixture(scope="module")
def client_data():
    """The client store's data of the app (the constants assets/dampviz.js reads)."""
    from dampviz.dashboard import create_app
    return client_of(create_app(warm=False))


@need_node
def test_the_browser_flip_of_the_time_strip_equals_the_servers_imperial_strip(client_data):
    st = {"corners": {c: {"t": [0.0, 1.0], "y": [25.4, -50.8]} for c in dv.CORNERS},
          "speed": {"t": [0.0, 1.0], "y": [100.0, 120.0]}, "span_s": [0.0, 1.0]}
    si = json.loads(go.Figure(histograms.time_strip_figure(st)).to_json())
    imp = go.Figure(histograms.time_strip_figure(st, units="imperial"))
    flip = go.Figure(call("stripUnits", ["imperial", si], client=client_data)[0])
    for a, b in zip(flip.data, imp.data):
        np.testing.assert_allclose(a.y, b.y, rtol=1e-12)
        assert a.hovertemplate == b.hovertemplate
    assert flip.layout.yaxis.title.text == imp.layout.yaxis.title.text
    assert flip.layout.yaxis2.title.text == "speed [mph]"
    back = go.Figure(call("stripUnits", ["si", json.loads(flip.to_json())],
                          client=client_data)[0])
    np.testing.assert_allclose(back.data[-1].y, [100.0, 120.0], rtol=1e-12)
    assert back.layout.yaxis2.title.text == "speed [km/h]"


@need_node
def test_a_units_flip_does_not_mark_the_click_suggestion_stale(client_data):
    """The stale note compares the histogram choices in SI: the same zones, bins and speed
    shown in in/s and mph are no change; another value is."""
    from dampviz.units import KMH_PER_MPH as K
    watched = [i.component_id for i in histograms._STALE_WATCHED]
    si = {ids.HIST_ZONE_FRONT: 25.0, ids.HIST_ZONE_REAR: 50.8, ids.INPUT_TRIM_MIN_SPEED: 150.0,
          ids.INPUT_HIST_BIN_FRONT: 5.0}
    imp = {ids.HIST_ZONE_FRONT: histograms.field_shown(25.0, "imperial"),
           ids.HIST_ZONE_REAR: 2.0, ids.INPUT_TRIM_MIN_SPEED: histograms.field_shown(
               150.0, "imperial", K), ids.INPUT_HIST_BIN_FRONT: histograms.field_shown(
               5.0, "imperial")}
    # one Node process keeps the remembered choices between the calls
    calls = [[si.get(c, "lap" if c == ids.HIST_SOURCE else None) for c in watched] + ["si"],
             [imp.get(c, "lap" if c == ids.HIST_SOURCE else None) for c in watched] +
             ["imperial"],
             [dict(imp, **{ids.HIST_ZONE_REAR: 2.5}).get(
                 c, "lap" if c == ids.HIST_SOURCE else None) for c in watched] + ["imperial"]]
    first, flipped, changed = call("histChoicesStale", *calls, client=client_data)
    assert first == "NU" and flipped == "NU"         # the first call only remembers
    assert changed.startswith("the histogram choices changed")


def test_nearest_click_notes_in_imperial():
    from dampviz.dashboard import nearest
    from dampviz.units import NS_M_PER_LBF_S_IN
    s = sess.default_session()
    _, note, warning = nearest.nearest_clicks_session(s, {"front": 50000.0, "rear": 3000.0}, "t",
                                                 "imperial")
    assert f"front {50000.0 / NS_M_PER_LBF_S_IN:.1f} lbf·s/in → clicks" in note
    assert "N·s/m" not in note + warning and "lbf·s/in at the wheel" in warning
    assert "front 50000 N·s/m → clicks" in nearest.nearest_clicks_session(
        s, {"front": 50000.0, "rear": 3000.0}, "t")[1]


def test_iteration_and_click_step_tables_in_imperial():
    from dampviz.dashboard.views import criterion, rig
    from dampviz.units import NS_M_PER_LBF_S_IN
    car = dv.Vehicle.v8_supercar()
    it = dv.cpl_iteration(car, mode="heave")
    text = str(rig.iteration_table(it, "heave", 12.0, "imperial"))
    r = it.table.iloc[0]
    assert f"'{r['c_front_opt_wheel_ns_m'] / NS_M_PER_LBF_S_IN:.1f}'" in text
    assert f"'{r['cpl_front_n'] / N_PER_LBF:.1f}'" in text and "[lbf·s/in]" in text
    assert "'129.6'" in text                  # Table 5-1's CPL, unit not stated: as printed
    data = {"mode": "heave", "ms": 1.0, "rows": [
        {"target": "front", "adjuster": "ls_bump", "current": 5, "harder": [44.482216152605, 0.0],
         "softer": None}]}
    steps = str(rig.click_steps_table(data, "imperial"))
    assert "ΔCPL front [lbf] harder" in steps and "'+10.0'" in steps
    import pandas as pd
    t = pd.DataFrame([{"analysis": "a", "c_front_opt_ns_m": 1751.2683524647638,
                       "c_rear_opt_ns_m": float("nan"), "r_front_min": 1.0, "r_rear_min": 2.0}])
    ct = str(criterion.iteration_table(t, "m", "imperial"))
    assert "'10.0'" in ct and "[lbf·s/in]" in ct and "'—'" in ct


def test_the_speed_fields_in_mph():
    """The road speed and the log's "exclude below" field show mph in imperial; what is
    computed stays km/h (the options JS and hist_view convert back; a restore writes mph)."""
    from dampviz.units import KMH_PER_MPH
    mph = histograms.field_shown(150.0, "imperial", KMH_PER_MPH)
    assert mph == pytest.approx(93.20567884, rel=1e-9)
    assert histograms.field_mm_s(mph, "imperial", KMH_PER_MPH) == pytest.approx(150.0, rel=1e-9)
    v = histograms.hist_view("log", "upload:x", "all", "roll", 0.6, 0.9, "forward", None,
                             mph, 0.2, 0.2, 11.0, 11.0, None, "imperial")
    assert v["min_speed_kmh"] == pytest.approx(150.0, rel=1e-9)
    assert histograms.hist_view("log", "upload:x", "all", "roll", 15.2, 24.1, "forward", None,
                                30.0, 4, 4, 290, 290, None, "si")["min_speed_kmh"] == 30.0
    i = list(histograms.FIELDS).index(ids.INPUT_ROAD_SPEED)
    assert histograms.FIELD_PER[i] == KMH_PER_MPH

@need_node
def test_the_browser_gathers_the_options_in_si(client_data):
    """The options function (assets/dampviz.js) takes the speed field in mph and the RMS fields
    in in/s back to km/h and mm/s when the fields show imperial units."""
    mph = histograms.field_shown(150.0, "imperial", KMH_PER_MPH)
    args = ["iso-c", mph, "thesis", 9.81, 1.0, 2.0, "gaussian", "lap", None, "all", None, None,
            {}, "imperial", {}]
    (imp,) = call("options", args, client=client_data)
    assert imp["road_speed_kmh"] == pytest.approx(150.0, rel=1e-8)
    assert imp["v_rms_front_mm_s"] == pytest.approx(25.4) and imp["v_rms_rear_mm_s"] == 50.8
    (si,) = call("options", args[:-2] + ["si", {}], client=client_data)
    assert si["road_speed_kmh"] == pytest.approx(mph, rel=1e-8) and si["v_rms_front_mm_s"] == 1.0
    assert si["eq_log"] == {"source": "lap", "log_key": None, "pick": "all"}
    # one rear target of two: wait for the second
    (half,) = call("options", args[:10] + [30, None] + args[12:], client=client_data)
    assert half == "NU"
    # a field still showing the rounded number a flip wrote stands for the exact value
    memo = {ids.INPUT_ROAD_SPEED: {"si": 150.0, "shown": 93.0, "units": "imperial"}}
    (kept,) = call("options", args[:1] + [93.0] + args[2:-1] + [memo], client=client_data)
    assert kept["road_speed_kmh"] == 150.0


def test_a_restore_writes_the_road_speed_in_the_fields_units(app, client):
    state = {"format": "dampviz-session", "version": 1, "session": sess.default_session(),
             "options": dict(sess.DEFAULT_OPTIONS, road_speed_kmh=120.0)}
    ans = _post(app, client, "session-note.children",
                {("store-restore", "data"): state, ("store-hist-field-units", "data"): "imperial"},
                ["store-restore.data"])
    shown = ans["sideUpdate"]["input-road-speed"]["value"]
    assert shown == 75.0                          # rounded to 1 mph (issue 26) ...
    memo = ans["sideUpdate"]["store-field-si"]["data"]["input-road-speed"]
    assert memo == {"si": 120.0, "shown": 75.0, "units": "imperial"}   # ... 120 km/h behind it


def test_the_road_in_titles_follows_the_switch():
    o = sess.options_of(dict(sess.DEFAULT_OPTIONS, road="iso8608-B", road_speed_kmh=150.0))
    assert o.road_title() == "ISO 8608 class B at 150 km/h"
    assert o.road_title("imperial") == "ISO 8608 class B at 93.21 mph"
    assert "93.21 mph" in o.method_title("imperial") and "km/h" not in o.method_title("imperial")
    t = sess.options_of(sess.thesis_preset(sess.DEFAULT_OPTIONS))      # a temporal road: no speed
    assert t.road_title("imperial") == t.road_title()
