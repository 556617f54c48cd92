"""The left column (dampviz/dashboard/controls.py): the vehicle note, the zone fields, reset and a
vehicle change through the controls' callback."""

import json

import dampviz as dv
from dampviz.dashboard import controls, services
from dampviz.dashboard import session as sess

from dashboard_fixtures import app, client, s, with_clicks, _models, _post  # noqa: F401 (fixtures)
from conftest import component_nodes


def test_vehicle_note_names_the_panel_edits(s):
    assert controls.vehicle_note(s) == ""
    edited = sess.set_vehicle_field(sess.set_vehicle_field(s, "k_wheel_front_n_m", 70000.0),
                                    "mr_front", 0.6)
    assert controls.vehicle_note(edited) == (
        "edited in the vehicle panel: wheel rate front 55 → 70 N/mm; motion ratio front "
        "0.63 → 0.6")
    assert controls.vehicle_edits(dict(edited, vehicle_key="vehicle:" + "0" * 64)) == []


def test_zone_fields_follow_the_vehicle_unless_typed(s):
    from dash import no_update

    car = services.setup_of(s).vehicle
    auto = services.default_zone_mm_s(car)
    roll = dv.roll_damper_velocity(car)
    assert auto == {"front": round(roll.damper_velocity_front_m_s * 1000, 1),
                    "rear": round(roll.damper_velocity_rear_m_s * 1000, 1)}
    moved = car.replace(mr_front=0.8, mr_rear=0.9)
    r2 = dv.roll_damper_velocity(moved)
    want = {"front": round(r2.damper_velocity_front_m_s * 1000, 1),
            "rear": round(r2.damper_velocity_rear_m_s * 1000, 1)}
    assert want != auto
    f, r = controls.zone_fields(car, moved, auto["front"], 33.0)      # rear typed by hand
    assert f == want["front"] and r is no_update
    assert controls.zone_fields(car, moved, None, auto["rear"]) == (want["front"], want["rear"])
    assert controls.zone_fields(car, car, auto["front"], auto["rear"]) == (no_update, no_update)


def test_reset_through_the_controls_callback(app, client, s):
    moved = with_clicks(s, "front", "ls_bump", 3)
    ans = _post(app, client, "store-setup.data", {("store-setup", "data"): moved,
                                                  ("button-reset", "n_clicks"): 1},
                ["button-reset.n_clicks"])
    resp = ans["response"]
    assert sess.setup_of(resp["store-setup"]["data"]) == services.setup_of(s)
    sid = json.dumps({"adjuster": "ls_bump", "axle": "front", "type": "click"},
                     separators=(",", ":"))
    fm, _ = _models()
    assert resp[sid]["value"] == fm.default_clicks["ls_bump"]     # the slider moves back too
    assert resp[sid]["max"] == fm.ranges["ls_bump"][1]


def test_a_vehicle_change_moves_the_zone_fields(app, client, s):
    field = json.dumps({"field": "mr_front", "type": "vehicle-field"}, separators=(",", ":"))
    ans = _post(app, client, "store-setup.data", {("store-setup", "data"): s,
                                                  (field, "value"): 0.7}, [field + ".value"])
    resp = ans["response"]
    car = sess.setup_of(resp["store-setup"]["data"]).vehicle
    assert car.mr_front == 0.7
    want = round(dv.roll_damper_velocity(car).damper_velocity_front_m_s * 1000, 1)
    assert resp["input-hist-zone-front"]["value"] == want
    assert "motion ratio front 0.63 → 0.7" in resp["vehicle-note"]["children"]


def _fields(tree):
    """{id string: value} of every dcc.Input in a component tree (objects or response JSON)."""
    found = {}
    for c in component_nodes(tree):
        d = c.to_plotly_json() if hasattr(c, "to_plotly_json") else c
        if d.get("type") == "Input" and isinstance(d["props"].get("id"), dict):
            found[json.dumps(d["props"]["id"], sort_keys=True)] = d["props"].get("value")
    return found


def _labels(tree):
    d = [c.to_plotly_json() if hasattr(c, "to_plotly_json") else c for c in tree]
    out = []
    for row in d:
        for cell in row["props"]["children"]:
            cell = cell.to_plotly_json() if hasattr(cell, "to_plotly_json") else cell
            if cell["type"] == "Span" and cell["props"].get("children"):
                out.append(cell["props"]["children"])
    return out


def test_the_vehicle_fields_exist_only_while_the_panel_is_open_in_the_fields_units(s):
    assert controls.vehicle_grid(False, s, "si") == []
    assert controls.vehicle_grid(None, s, "imperial") == []
    edited = sess.set_vehicle_field(s, "k_wheel_front_n_m", 70000.0)
    si = controls.vehicle_grid(True, edited, "si")
    assert len(si) == len(controls.VEHICLE_PANEL_FIELDS)
    key = json.dumps({"type": "vehicle-field", "field": "k_wheel_front_n_m"}, sort_keys=True)
    assert _fields(si)[key] == 70.0                                   # N/mm
    assert "wheel rate front [N/mm]" in _labels(si)
    imp = controls.vehicle_grid(True, edited, "imperial")
    assert _fields(imp)[key] == round(70000.0 * 0.0254 / 4.4482216152605)   # 400 lbf/in
    assert "wheel rate front [lbf/in]" in _labels(imp)
    mass = json.dumps({"type": "vehicle-field", "field": "m_total_kg"}, sort_keys=True)
    assert _fields(imp)[mass] == round(services.setup_of(s).vehicle.m_total_kg / 0.45359237)


def test_the_direct_rows_exist_in_direct_mode_only(app, client, s):
    ans = _post(app, client, "store-setup.data", {("store-setup", "data"): s,
                                                  ("radio-mode", "value"): "direct"},
                ["radio-mode.value"])
    resp = ans["response"]
    direct = resp["store-setup"]["data"]
    assert direct["mode"] == "direct"
    rows = resp["direct-rows"]["children"]
    assert len(rows) == 1 + len(sess.DAMPER_PARAMS)                  # the head, one per param
    shown = sess.direct_display(direct)
    got = _fields(rows)
    for axle in dv.AXLES:
        for p in sess.DAMPER_PARAMS:
            key = json.dumps({"type": "direct-coef", "axle": axle, "param": p}, sort_keys=True)
            assert got[key] == shown[axle][p]
    back = _post(app, client, "store-setup.data", {("store-setup", "data"): direct,
                                                   ("radio-mode", "value"): "clicks"},
                 ["radio-mode.value"])["response"]
    assert back["direct-rows"]["children"] == []
    assert back["store-setup"]["data"]["mode"] == "clicks"
    # a change that keeps the mode leaves the rows alone
    again = _post(app, client, "store-setup.data", {("store-setup", "data"): s,
                                                    ("button-reset", "n_clicks"): 1},
                  ["button-reset.n_clicks"])["response"]
    assert "direct-rows" not in again


def test_a_vehicle_change_rewrites_a_grid_that_shows_another_vehicle_only(s):
    from dash import no_update

    def shown(session, units="si"):
        return {json.loads(k)["field"]: v
                for k, v in _fields(controls.vehicle_rows(session["clicks"]["vehicle"],
                                                          units)).items()}
    new = sess.set_vehicle_field(s, "m_total_kg", 1500.0)
    # filled from the session of before (a restore still on its way): written again
    rows = controls.vehicle_grid(True, new, "si", shown(s), vehicle_changed=True)
    mass = json.dumps({"type": "vehicle-field", "field": "m_total_kg"}, sort_keys=True)
    assert _fields(rows)[mass] == 1500.0
    # already showing it (the engineer's own edit): left alone, the cursor stays
    assert controls.vehicle_grid(True, new, "si", shown(new), vehicle_changed=True) is no_update
    assert controls.vehicle_grid(True, new, "imperial", shown(new, "imperial"),
                                 vehicle_changed=True) is no_update
    # shown in the other units, or not filled yet: written
    assert isinstance(controls.vehicle_grid(True, new, "imperial", shown(new),
                                            vehicle_changed=True), list)
    assert isinstance(controls.vehicle_grid(True, new, "si", {}, vehicle_changed=True), list)
    # folded: a vehicle change leaves the empty grid alone, a fold empties it
    assert controls.vehicle_grid(False, new, "si", {}, vehicle_changed=True) is no_update
    assert controls.vehicle_grid(False, new, "si") == []
