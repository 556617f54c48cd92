"""Issue 26 item 2 without a browser: fields round to the unit's resolution and the SI value
behind a field changes only when it is edited (dashboard/fieldsi.py, panelunits.to_fields)."""

import numpy as np
import pytest

from dampviz.dashboard import fieldsi, ids, panelunits
from dampviz.dashboard.histchoices import hist_view
from dampviz.units import KMH_PER_MPH, MM_PER_IN, round_display


@pytest.mark.parametrize("value_mm_s", [0.3, 1.0, 4.0, 25.0, 290.0, 1234.5])
def test_the_browsers_rounding_is_the_cores(value_mm_s):
    got = fieldsi.shown_rounded(value_mm_s / MM_PER_IN, 0.01)
    assert got == pytest.approx(round_display(value_mm_s / 1e3, "velocity", "imperial"),
                                abs=1e-12)


def test_speed_rounds_to_one_mph():
    assert fieldsi.shown_rounded(150 / KMH_PER_MPH, 1.0) == 93.0
    assert fieldsi.resolutions((MM_PER_IN, KMH_PER_MPH)) == {"si": [0.1, 1.0],
                                                            "imperial": [0.01, 1.0]}


def test_a_field_stands_for_its_exact_value_until_edited():
    memo = {ids.INPUT_ROAD_SPEED: {"si": 150.0, "shown": 93.0, "units": "imperial"}}
    f = ids.INPUT_ROAD_SPEED
    assert fieldsi.field_si(f, 93.0, "imperial", memo, KMH_PER_MPH) == 150.0
    assert fieldsi.field_si(f, 94, "imperial", memo, KMH_PER_MPH) == pytest.approx(
        94 * KMH_PER_MPH, rel=1e-12)                                  # edited: exact
    assert fieldsi.field_si(f, 93.0, "si", memo, KMH_PER_MPH) == 93.0  # other units: as typed
    assert fieldsi.field_si(f, None, "imperial", memo, KMH_PER_MPH) is None
    assert fieldsi.field_si(f, 93.0, "imperial", None, KMH_PER_MPH) == pytest.approx(
        93 * KMH_PER_MPH)


def test_the_histogram_reads_the_exact_values_behind_rounded_fields():
    memo = {ids.HIST_ZONE_FRONT: {"si": 25.0, "shown": 0.98, "units": "imperial"},
            ids.INPUT_HIST_BIN_FRONT: {"si": 4.0, "shown": 0.16, "units": "imperial"},
            ids.INPUT_HIST_BIN_REAR: {"si": 4.0, "shown": 0.16, "units": "imperial"}}
    v = hist_view("lap", None, "all", "value", 0.98, 0.98, bin_front=0.16, bin_rear=0.16,
                  field_units="imperial", field_si=memo)
    exact = hist_view("lap", None, "all", "value", 25.0, 0.98 * MM_PER_IN, bin_front=4.0,
                      bin_rear=4.0, field_units="si")
    assert v["zone"] == exact["zone"] and v["bins"] == exact["bins"]
    # without the memo the rounded 0.16 in/s would be 4.064 mm/s: refused with a message
    with pytest.raises(ValueError, match="whole number of half bins"):
        hist_view("lap", None, "all", "value", 0.98, 0.98, bin_front=0.16, bin_rear=0.16,
                  field_units="imperial")


def test_the_left_columns_imperial_fields_are_rounded():
    fields = [ids.direct_input("front", "c_ls_bump"), ids.vehicle_input("k_wheel_front_n_m"),
              ids.vehicle_input("m_total_kg"), ids.vehicle_input("h_cog_m"),
              ids.direct_input("front", "v_knee_bump"), ids.vehicle_input("mr_front")]
    got = panelunits.to_fields(fields, [4000.0, 70.0, 1400.0, 450.0, 50.0, 0.95], "imperial")
    want = [round(4000 * 0.0254 / 4.4482216152605, 1), round(70e3 * 0.0254 / 4.4482216152605),
            round(1400 / 0.45359237), round(450 / 25.4, 2), round(50 / 25.4, 2), 0.95]
    assert np.allclose(got, want, rtol=0, atol=1e-12), (got, want)
    assert panelunits.to_fields(fields, [4000.0], "si") == [4000.0]


# --- the server callbacks that read or write such fields (Suggest, a restore, a new vehicle) -----
def test_write_keeps_the_exact_value_behind_the_rounded_field():
    shown, memo = fieldsi.write(ids.INPUT_ROAD_SPEED, 150.0, "imperial", {}, KMH_PER_MPH)
    assert shown == 93.0 and memo[ids.INPUT_ROAD_SPEED] == {"si": 150.0, "shown": 93.0,
                                                            "units": "imperial"}
    assert fieldsi.field_si(ids.INPUT_ROAD_SPEED, shown, "imperial", memo, KMH_PER_MPH) == 150.0
    shown, memo = fieldsi.write(ids.HIST_ZONE_FRONT, 15.234, "si", memo, MM_PER_IN)
    assert shown == 15.2 and fieldsi.field_si(ids.HIST_ZONE_FRONT, 15.2, "si", memo,
                                              MM_PER_IN) == 15.234
    assert ids.INPUT_ROAD_SPEED in memo                      # the other entries stay
    assert fieldsi.write(ids.HIST_ZONE_FRONT, None, "si", memo, MM_PER_IN)[1].get(
        ids.HIST_ZONE_FRONT) is None                         # emptied: forgotten


def _post(app, client, cb_input, values, changed):
    from conftest import callback_request
    cb = next(c for c in app._callback_list if not c.get("clientside_function")
              and any(i["id"] == cb_input for i in c["inputs"]))
    body = callback_request(app, cb["output"], values=values, changed=changed)
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200, r.get_data(as_text=True)[:300]
    return r.get_json()


def test_suggest_reads_the_exact_zone_in_both_unit_systems(app, client, monkeypatch):
    """"Suggest front clicks" re-simulates with the SI value behind the v_zone fields: 15.3
    mm/s typed in SI, then shown as 0.6 in/s (15.24 mm/s) after a flip, is still 15.3 mm/s."""
    from dash import html
    from dampviz.dashboard.views import histograms
    seen = []
    monkeypatch.setattr(histograms, "resim_children",
                        lambda setup, pick, zone: seen.append(zone) or html.Div("ok"))

    def suggest(front, rear, units, memo):
        _post(app, client, ids.HIST_RESIM_BUTTON,
              {(ids.HIST_RESIM_BUTTON, "n_clicks"): 1, (ids.HIST_ZONE, "value"): "value",
               (ids.HIST_ZONE_FRONT, "value"): front, (ids.HIST_ZONE_REAR, "value"): rear,
               (ids.HIST_SOURCE, "value"): "lap",
               (ids.STORE_HIST_FIELD_UNITS, "data"): units, (ids.STORE_FIELD_SI, "data"): memo},
              [f"{ids.HIST_RESIM_BUTTON}.n_clicks"])
        return seen[-1]
    si = suggest(15.3, 24.1, "si", {})
    f, memo = fieldsi.write(ids.HIST_ZONE_FRONT, 15.3, "imperial", {}, MM_PER_IN)
    r, memo = fieldsi.write(ids.HIST_ZONE_REAR, 24.1, "imperial", memo, MM_PER_IN)
    assert (f, r) == (0.6, 0.95)                              # what the fields show
    assert suggest(f, r, "imperial", memo) == si              # the same SI zone
    # typed in imperial (the number differs from the one written): that number, exactly
    typed = suggest(0.61, r, "imperial", memo)
    assert typed != si and typed["front"] == pytest.approx(0.61 * MM_PER_IN / 1e3, rel=1e-12)
    assert si == {"front": pytest.approx(0.0153, rel=1e-12), "rear": pytest.approx(0.0241, rel=1e-12)}


def test_a_restore_writes_rounded_fields_with_their_exact_values(app, client):
    """A session restored into imperial fields: road speed 150 km/h shows 93 mph and the
    exact 150 km/h stays behind it; the RMS and v_zone fields likewise."""
    from dampviz.dashboard import persistence
    from dampviz.dashboard import session as sess
    st = {"format": sess.STATE_FORMAT, "version": sess.STATE_VERSION,
          "session": sess.default_session(),
          "options": dict(sess.DEFAULT_OPTIONS, v_rms_front_mm_s=47.3),
          "baseline": None, "baseline_label": None, "notes": "", "log": None,
          "uploaded": {"vehicles": {}, "models": {}},
          "view": {ids.HIST_ZONE_FRONT: 15.3, ids.HIST_ZONE_REAR: None, ids.RADIO_UNITS: "si"}}
    ans = _post(app, client, ids.STORE_RESTORE,
                {(ids.STORE_RESTORE, "data"): st, (ids.STORE_HIST_FIELD_UNITS, "data"): "imperial",
                 (ids.STORE_FIELD_SI, "data"): {ids.INPUT_HIST_BIN_FRONT: {
                     "si": 2.0, "shown": 0.08, "units": "imperial"}}},
                [f"{ids.STORE_RESTORE}.data"])
    side = ans["sideUpdate"]
    memo = side[ids.STORE_FIELD_SI]["data"]
    assert side[ids.INPUT_ROAD_SPEED]["value"] == 93.0 and memo[ids.INPUT_ROAD_SPEED]["si"] == 150
    assert side[ids.INPUT_V_RMS]["value"] == 1.86 and memo[ids.INPUT_V_RMS]["si"] == 47.3
    assert side[ids.HIST_ZONE_FRONT]["value"] == 0.6 and memo[ids.HIST_ZONE_FRONT]["si"] == 15.3
    assert side[ids.HIST_ZONE_REAR]["value"] is None
    assert memo[ids.INPUT_HIST_BIN_FRONT]["si"] == 2.0                # untouched entries stay
    for cid, per in ((ids.INPUT_ROAD_SPEED, KMH_PER_MPH), (ids.INPUT_V_RMS, MM_PER_IN),
                     (ids.HIST_ZONE_FRONT, MM_PER_IN)):
        assert fieldsi.field_si(cid, side[cid]["value"], "imperial", memo, per) == \
            memo[cid]["si"]
    assert persistence.VIEW_CONTROLS


def test_a_new_vehicle_writes_its_zone_rounded_with_the_exact_value():
    from dash import no_update
    from dampviz.dashboard import services
    from dampviz.dashboard import session as sess
    from dampviz.dashboard.histchoices import field_shown, zone_fields
    car = services.setup_of(sess.default_session()).vehicle
    moved = car.replace(mr_front=0.8, mr_rear=0.9)
    was, new = services.default_zone_mm_s(car), services.default_zone_mm_s(moved)
    memo = {}
    f, r = zone_fields(car, moved, fieldsi.shown_rounded(was["front"] / MM_PER_IN, 0.01), 1.3,
                       "imperial", memo=memo)
    assert f == fieldsi.shown_rounded(new["front"] / MM_PER_IN, 0.01) and r is no_update
    assert memo[ids.HIST_ZONE_FRONT] == {"si": new["front"], "shown": f, "units": "imperial"}
    assert field_shown(new["front"], "imperial") != f                # not the 10-digit value


def test_the_motec_button_writes_a_rounded_zone_with_its_exact_25_mm_s():
    """The MoTeC 25 mm/s button (assets/dampviz.js motecZone, in Node) in imperial: 0.98 in/s
    in both fields, the exact 25 mm/s behind them (so the histogram and Suggest use 25)."""
    from clientside import NODE, call, client_of
    if not NODE:
        pytest.skip("no node")
    from dampviz.dashboard import create_app
    client = client_of(create_app(warm=False))
    memo = {ids.INPUT_ROAD_SPEED: {"si": 150.0, "shown": 93.0, "units": "imperial"}}
    (imp,), (si,) = (call("motecZone", [1, u, memo], client=client) for u in ("imperial", "si"))
    assert imp[:3] == ["value", 0.98, 0.98] and si[:3] == ["value", 25.0, 25.0]
    for cid in (ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR):
        assert imp[3][cid] == {"si": 25.0, "shown": 0.98, "units": "imperial"}
        assert fieldsi.field_si(cid, 0.98, "imperial", imp[3], MM_PER_IN) == 25.0
    assert imp[3][ids.INPUT_ROAD_SPEED] == memo[ids.INPUT_ROAD_SPEED]       # the others stay
