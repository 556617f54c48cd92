"""Unit tests of issue 12's dashboard part: honest defaults (ISO 8608 class A, the car's own
motion as the equivalent-linear source), the thesis preset, the speed field, every mode on the
FRF, inputs far from typical, and the source named in every frequency-domain view."""

import copy
import json
from pathlib import Path

import numpy as np
import pytest

import dampviz as dv
from dampviz.dashboard import cache, controls, services, summary
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import frf, rig
from dampviz.frf import state_matrix

from conftest import hist_summary, callback_request, layout_values, open_panels

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def s():
    return sess.default_session()


@pytest.fixture()
def o():
    return copy.deepcopy(sess.DEFAULT_OPTIONS)


def _texts(node):
    if isinstance(node, str):
        yield node
    elif getattr(node, "_type", None) == "Static":      # a static part drawn as its HTML
        yield from _html_texts(node.html)
    elif isinstance(node, (list, tuple)):
        for n in node:
            yield from _texts(n)
    elif hasattr(node, "children"):
        yield from _texts(node.children)


def _html_texts(markup):
    import html.parser

    class _Text(html.parser.HTMLParser):
        def __init__(self):
            super().__init__()
            self.parts = []

        def handle_data(self, data):
            self.parts.append(data)
    p = _Text()
    p.feed(markup)
    return p.parts


# ---- defaults and options ------------------------------------------------------------------------
def test_defaults_are_a_track_road_and_the_cars_own_motion():
    d = sess.DEFAULT_OPTIONS
    assert (d["road"], d["road_speed_kmh"], d["eq_source"]) == ("iso8608-A", 150.0, "motion")
    assert d["g"] == 9.81 and d["r_method"] == "spectral"
    opts = sess.options_of(d)
    assert opts.speed_applies and opts.eq_log == {"source": "lap", "log_key": None, "pick": "all"}
    assert opts.road_psd().label == dv.road_psd("iso8608", road_class="A",
                                                speed_m_s=150.0 / 3.6).label


def test_thesis_preset_sets_road_g_and_method_only(o):
    p = sess.thesis_preset(o)
    assert {k: p[k] for k in ("road", "g", "r_method")} == {
        "road": "thesis-script", "g": 9.18, "r_method": "thesis"}
    assert {k: v for k, v in p.items() if k not in ("road", "g", "r_method")} == \
        {k: v for k, v in o.items() if k not in ("road", "g", "r_method")}
    assert not sess.options_of(p).speed_applies


@pytest.mark.parametrize("change,message", [
    (dict(eq_source="guess"), "equivalent linear source must be one of motion, gaussian"),
    (dict(v_rms_rear_mm_s=0.0), r"rear RMS damper velocity \[mm/s at the damper\] must be >= 1"),
    (dict(v_rms_front_mm_s="fast"), "front RMS damper velocity .* must be a number"),
    (dict(eq_log={"source": "tea", "log_key": None, "pick": "all"}),
     "eq_log source must be 'lap' or 'log'"),
    (dict(eq_log={"source": "log", "log_key": 5, "pick": "all"}), "eq_log log_key must be"),
    (dict(eq_log={"source": "lap", "log_key": None}), r"options eq_log: missing field\(s\)"),
    (dict(eq_log={"source": "lap", "log_key": None, "pick": "all", "c": 1}),
     r"options eq_log: unknown field\(s\) \['c'\]"),
])
def test_bad_eq_options_are_refused(o, change, message):
    with pytest.raises(ValueError, match=message):
        sess.options_of(dict(o, **change))


def test_speed_note_only_for_temporal_roads():
    for road in ("thesis-script", "highway", "city"):
        assert "speed not used" in controls.road_speed_note(road)
    for c in "ABCDEFGH":
        assert controls.road_speed_note(f"iso8608-{c}") == ""


def test_layout_opens_on_iso_a_motion_with_the_preset_and_the_note(app):
    comps = layout_values(app.layout())
    assert comps["select-road"].value == "iso8608-A"
    assert comps["radio-eq-source"].value == "motion"
    assert {o["value"] for o in comps["radio-eq-source"].options} == set(sess.EQ_SOURCES)
    assert comps["input-road-speed"].disabled is False
    assert comps["input-v-rms"].disabled is True and comps["input-v-rms-rear"].disabled is True
    assert comps["button-thesis-preset"].children == "Thesis (Appendix B)"
    assert comps["summary-note"].children == summary.SIGNALS_NOTE
    assert "summary-strip" in comps
    # the thesis' pitch inertia is flagged in the vehicle panel, and kept
    assert "far from typical" in comps["vehicle-atypical-flag"].children
    note = " ".join(_texts(comps["vehicle-atypical"]))
    assert "pitch inertia (half car): 250 kg·m²" in note and "0.63 m" in note
    field = json.dumps({"field": "i_pitch_half_kg_m2", "type": "vehicle-field"},
                       separators=(",", ":"))
    assert field not in comps and comps["vehicle-grid"].children == []   # folded: not mounted
    assert layout_values(open_panels(app.layout()))[field].value == 250.0


def test_atypical_note_follows_the_vehicle():
    car = dv.Vehicle.v8_supercar()
    flag, note = controls.atypical_children(car)
    assert flag == " · 1 input far from typical"
    lo, hi = car.atypical_inputs()[0].typical
    assert f"typical {lo:.0f}–{hi:.0f} kg·m²" in " ".join(_texts(note))
    assert controls.atypical_children(car.replace(i_pitch_half_kg_m2=1200.0)) == ("", "")


def test_a_pitch_inertia_edit_updates_the_note(app, s):
    client = app.server.test_client()
    field = json.dumps({"field": "i_pitch_half_kg_m2", "type": "vehicle-field"},
                       separators=(",", ":"))
    body = callback_request(app, "..store-setup.data", layout=open_panels(app.layout()),
                            values={(field, "value"): 1200.0}, changed=[f"{field}.value"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200, r.get_data(as_text=True)[:300]
    resp = r.get_json()["response"]
    assert resp["vehicle-atypical"]["children"] == ""
    assert resp["vehicle-atypical-flag"]["children"] == ""
    assert resp["store-setup"]["data"]["clicks"]["vehicle"]["i_pitch_half_kg_m2"] == 1200.0


# ---- the "motion" source -----------------------------------------------------------------------
def test_motion_source_is_the_cores_on_the_histograms_own_lap(s, o, monkeypatch):
    """The lap is simulated once for the histograms and the views (no second simulation), and the
    coefficients are dv.motion_equivalent_linear of that lap's velocities."""
    s2 = sess.with_setups(s, clicks=services.setup_of(s).with_clicks("front", "hs_bump", 3))
    calls = []
    real = dv.simulate_lap
    monkeypatch.setattr(dv, "simulate_lap", lambda *a, **k: calls.append(1) or real(*a, **k))
    hist = hist_summary(s2, o)
    m = services.metrics(s2, o)
    services.frf(m, "log")
    assert len(calls) == 1
    setup = services.setup_of(s2)
    me = dv.motion_equivalent_linear(setup, real(setup))
    for axle in dv.AXLES:
        assert m.c_eq[axle] == pytest.approx(me.c_wheel_ns_m(axle), rel=1e-12)
        assert m.v_rms_m_s[axle] == pytest.approx(me.v_rms_damper_m_s(axle), rel=1e-12)
    # the histogram's RMS and the source's come from the same velocities
    fl = me.corner("FL").v_rms_damper_m_s
    assert hist["corners"]["FL"]["rms_m_s"] == pytest.approx(fl, rel=0.05)
    assert "the simulated lap" in m.eq_label and "mm/s at the damper" in m.eq_label


def test_motion_source_gives_each_axle_its_own_coefficient(s, o):
    """Issue 12 item 3: the rear's own (faster) motion gives it a lower equivalent coefficient
    than a Gaussian at 50 mm/s for both axles."""
    mot = services.metrics(s, o)
    gau = services.metrics(s, dict(o, eq_source="gaussian"))
    assert mot.v_rms_m_s["rear"] > 2.0 * mot.v_rms_m_s["front"]
    assert mot.c_eq["rear"] < 0.9 * gau.c_eq["rear"]


def test_motion_source_reads_the_uploaded_log_and_its_lap(s, o):
    sample = ROOT / "data" / "logs" / "simulated_lap_motec.csv"
    key = cache.put_bytes("upload", sample.read_bytes(), sample.name)
    lg = services.load_log(key)
    setup = services.setup_of(s)
    for pick, kw in (("all", {}), ("lap:Lap 1", {"lap": "Lap 1"})):
        m = services.metrics(s, dict(o, eq_log={"source": "log", "log_key": key, "pick": pick}))
        me = dv.motion_equivalent_linear(setup, lg, **kw)
        assert m.c_eq["rear"] == pytest.approx(me.c_wheel_ns_m("rear"), rel=1e-12)
        assert f"uploaded log {cache.get_bytes(key)[1]}" in m.eq_label
    assert "lap Lap 1" in m.eq_label
    # no log yet: the simulated lap, and the text says so
    m = services.metrics(s, dict(o, eq_log={"source": "log", "log_key": None, "pick": "all"}))
    assert m.c_eq == services.metrics(s, o).c_eq and "no log uploaded yet" in m.eq_label


def test_gaussian_source_takes_a_typed_rms_per_axle(s, o):
    m = services.metrics(s, dict(o, eq_source="gaussian", v_rms_front_mm_s=30.0,
                                 v_rms_rear_mm_s=110.0))
    setup = services.setup_of(s)
    for axle, corner, v in (("front", "FR", 0.03), ("rear", "RR", 0.11)):
        d = setup.corner(corner).damper_at_damper
        want = dv.c_wheel_from_damper(d.equivalent_linear(v_rms_m_s=v).c_ns_m, setup.vehicle.mr(axle))
        assert m.c_eq[axle] == pytest.approx(want, rel=1e-12)
        assert m.v_rms_m_s[axle] == pytest.approx(v, rel=1e-12)
    assert "30 / 110 mm/s RMS at the damper" in m.eq_label
    assert services.eq_short(m) == "c_eq Gaussian 30 / 110 mm/s RMS"


# ---- modes on the FRF ------------------------------------------------------------------------------
def _eig_modes(car, c_f, c_r):
    """Damped frequencies [Hz] and zeta of the complex eigenvalue pairs of the half car's state
    matrix, straight from numpy (the independent reference)."""
    m, c, k = dv.frf.half_car_matrices(car, c_f, c_r)
    lam = np.linalg.eigvals(state_matrix(m, c, k))
    up = lam[lam.imag > 1e-9 * np.abs(lam)]
    return np.sort(up.imag / (2 * np.pi))


@pytest.mark.parametrize("c_f", [1000.0, 4250.0, 8175.0, 15000.0])
@pytest.mark.parametrize("c_r", [1000.0, 3000.0, 6000.0])
def test_every_complex_mode_is_marked(c_f, c_r):
    car = dv.Vehicle.v8_supercar()
    modes = dv.half_car_modes(car, c_f, c_r)
    marks = frf.mode_marks(modes, "log")
    np.testing.assert_allclose([fd for fd, *_ in marks], _eig_modes(car, c_f, c_r), rtol=1e-9)


def test_mixed_mode_is_named_and_labels_do_not_overlap():
    """At the old defaults' 8175/3133 the 7.67 Hz pitch / rear wheel hop mode is marked by name;
    in each row of labels, each label ends before the next one starts."""
    car = dv.Vehicle.v8_supercar()
    modes = dv.half_car_modes(car, 8175.0, 3133.0)
    f = np.geomspace(0.3, 30.0, 120)
    half = dv.half_car_frf(car, 8175.0, 3133.0, f)
    series = {"heave": half.heave, "pitch": half.pitch}
    for xscale in ("log", "linear"):
        fig = frf.frf_figure(f, series, None, ["heave", "pitch"], xscale, modes)
        texts = [a["text"] for a in fig["layout"]["annotations"]]
        assert "pitch / rear wheel hop, 7.67 Hz" in texts, texts
        marks = frf.mode_marks(modes, xscale, (0.3, 30.0))
        assert len(texts) == len(marks) == int(np.sum(~modes.overdamped))
        span = np.log10(100.0) if xscale == "log" else 29.7
        per_px = span / frf._PLOT_PX
        rows = {}
        for fd, label, row, _ in marks:
            x0 = np.log10(fd) if xscale == "log" else fd
            rows.setdefault(row, []).append((x0, x0 + len(label) * frf._CHAR_PX * per_px))
        for spans in rows.values():
            for (a0, a1), (b0, b1) in zip(spans, spans[1:]):
                assert a1 < b0
    hover = next(t for t in fig["data"] if t.get("name") == "mode")["hovertext"]
    assert any("pitch" in h and "%" in h and "zeta" in h for h in hover)


def test_close_modes_stack_labels_in_rows():
    car = dv.Vehicle.v8_supercar().replace(k_wheel_front_n_m=70000.0)
    marks = frf.mode_marks(dv.half_car_modes(car, 8175.0, 3133.0), "log")
    assert max(r for _, _, r, _ in marks) >= 1


# ---- the source named in every frequency-domain view ------------------------------------------
def _gate(s, o):
    return {"setup": s, "baseline": None, "options": o}


@pytest.mark.parametrize("output,prop", [("graph-frf", "frf-info"),
                                         ("graph-criterion", "criterion-info"),
                                         ("graph-rig", None)])
def test_views_name_the_source(app, s, o, output, prop):
    view = output.split("-")[1]
    client = app.server.test_client()
    body = callback_request(app, f"..{output}.figure", values={
        (f"gate-{view}", "data"): _gate(s, o)}, changed=[f"gate-{view}.data"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200, r.get_data(as_text=True)[:300]
    resp = r.get_json()["response"]
    title = resp[output]["figure"]["layout"]["title"]
    assert "own motion" in json.dumps(title), title
    if prop:
        info = resp[prop]["children"]
        assert "damper velocities of the simulated lap" in info
        m = services.metrics(s, o)
        assert f"front {m.c_eq['front']:.0f}" in info


def test_rig_figures_carry_the_source_subtitle():
    car = dv.Vehicle.v8_supercar()
    res = dv.seven_post_cpl(car, c_front_wheel=4250.0, c_rear_wheel=3000.0)
    fig = rig.rig_figure(res, None, "heave", "c_eq from the car's own motion")
    assert fig["layout"]["title"]["subtitle"]["text"] == "c_eq from the car's own motion"


def test_summary_note_says_which_signal_to_trust():
    note = summary.SIGNALS_NOTE
    assert "ch. 7" in note and "histogram" in note and "R and CPL" in note
