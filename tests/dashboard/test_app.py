"""The app as a whole (dampviz/dashboard/__init__.py): callbacks fed requests by hand (Flask test
client, no browser), forged stores and malformed requests answered with a message and never a
500, the layout's ids, safe defaults."""

import json
import time

import pytest

from dampviz.dashboard import controls, ids, services
from dampviz.dashboard import session as sess

from conftest import callback_request, strip_request
from dashboard_fixtures import app, client, s, o, gate, hist_gate, _post  # noqa: F401 (fixtures)


def test_an_out_of_range_click_answers_with_an_error_message(app, client, s, o):
    bad = json.loads(json.dumps(s))
    bad["clicks"]["corners"]["FL"]["clicks"]["ls_bump"] = 999
    bad["clicks"]["corners"]["FR"]["clicks"]["ls_bump"] = 999
    ans = _post(app, client, "summary-strip.children", {("store-setup", "data"): bad},
                ["store-setup.data"])
    assert "click 999 for ls_bump is outside its range 0..30" in \
        ans["sideUpdate"]["alert-error"]["children"]
    assert ans["response"] == {}                       # nothing changes: previous state kept


@pytest.mark.parametrize("forged,message", [
    ({"c_eq": {"front": 1.0e6, "rear": 1.0e6}}, r"session: unknown field(s) ['c_eq']"),
    ({"r": {"front": 0.0}}, r"session: unknown field(s) ['r']"),
])
def test_forged_store_gets_a_message_and_costs_no_work(app, client, s, o, forged, message):
    """The forged store of issue 9 (a derived c_eq of 1e6 made the R curves take 1.8 s): now it
    is refused before any computation, by the summary and by a view alike."""
    for output, values in (("summary-strip.children", {("store-setup", "data"): dict(s, **forged)}),
                           ("graph-criterion.figure",
                            {("gate-criterion", "data"): gate(dict(s, **forged), o)})):
        t0 = time.perf_counter()
        ans = _post(app, client, output, values, [f"{next(iter(values))[0]}.data"])
        assert time.perf_counter() - t0 < 1.0
        assert message in ans["sideUpdate"]["alert-error"]["children"]
        assert ans["response"] == {}
    ans = _post(app, client, "graph-frf.figure",
                {("gate-frf", "data"): dict(gate(s, o), metrics={"c_eq": 1e6})},
                ["gate-frf.data"])
    assert "view input must hold setup, baseline and options" in \
        ans["sideUpdate"]["alert-error"]["children"]


def test_a_valid_gate_gives_the_cores_figure(app, client, s, o):
    ans = _post(app, client, "graph-criterion.figure", {("gate-criterion", "data"): gate(s, o)},
                ["gate-criterion.data"])
    fig = ans["response"]["graph-criterion"]["figure"]
    m = services.metrics(s, o)
    fs, _ = services.r_sweeps(m, o)
    opt = next(t for t in fig["data"] if t["name"] == "front optimum")
    assert opt["x"] == [fs.c_opt_front]
    assert "R method" in ans["response"]["criterion-info"]["children"]


@pytest.mark.parametrize("payload", [
    "{not json", json.dumps({"output": "store-setup.data"}), json.dumps([1, 2, 3]),
    json.dumps({"output": "nope.children", "outputs": {"id": "nope", "property": "children"},
                "inputs": [], "changedPropIds": []})])
def test_malformed_callback_requests_never_500(client, payload):
    r = client.post("/_dash-update-component", data=payload, content_type="application/json")
    assert r.status_code != 500
    assert 400 <= r.status_code < 500
    assert "Traceback" not in r.get_data(as_text=True)


@pytest.mark.parametrize("output,values,message", [
    ("summary-strip.children", {("store-setup", "data"): {"mode": "clicks"}}, "session: "),
    ("graph-frf.figure", {("radio-frf-xscale", "value"): "sideways"}, "frequency scale must be"),
    ("graph-damper-curves.figure", {"units": "furlongs"}, "units must be 'si' or 'imperial'"),
    ("graph-histogram.figure", {"radio_hist_source": "tea"}, "histogram source must be"),
    ("graph-histogram.figure", {"radio_hist_zone": "banana"}, "v_zone must be one of"),
    ("graph-histogram.figure", {"radio_hist_zone": "value", "input_hist_zone_rear": "fast"},
     "v_zone rear [mm/s at the damper] must be a number"),
    ("graph-rig.figure", {("radio-rig-mode", "value"): "bounce"}, "rig mode must be"),
    ("summary-strip.children", {("store-options", "data"): dict(sess.DEFAULT_OPTIONS, g=1.0)},
     "g must be 9.81 or 9.18"),
])
def test_bad_values_answer_with_alert_error(app, client, s, o, output, values, message):
    if output.startswith("graph-histogram"):
        values = {("gate-hist", "data"): hist_gate(s, o, **values)}
    if output.startswith("graph-damper-curves"):     # the units switch travels in the gate
        values = {("gate-curves", "data"): dict(gate(s, o), **values)}
    if output == "summary-strip.children":
        values, _ = strip_request(app, {("store-options", "data"): o, **values})
    changed = [f"{k[0]}.{k[1]}" for k in values]
    if output.startswith("graph-rig"):      # the rig's own control: on the page with its tab
        values = {**values, (ids.TABS, "value"): ids.TAB_RIG}
    gates = {(f"gate-{v}", "data"): gate(s, o) for v in ("frf", "curves", "rig")}
    body = callback_request(app, output, values={**gates, ("store-options", "data"): o, **values},
                            changed=changed)
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    assert message in r.get_json()["sideUpdate"]["alert-error"]["children"]


def test_debug_is_off_and_binds_localhost_by_default():
    import app as appmod

    args = appmod.parse_args([])
    assert (args.host, args.port, args.debug) == ("127.0.0.1", 8050, False)
    assert appmod.parse_args(["--debug", "--port", "9000"]).debug is True
    assert appmod.server is appmod.app.server


def test_layout_has_every_id_automation_relies_on(app):
    from conftest import layout_values

    comps = layout_values(app.layout())
    for cid in ("graph-frf", "graph-criterion", "graph-rig", "graph-damper-curves",
                "graph-histogram", "summary-strip", "hist-info", "button-export-csv",
                "download-setup", "upload-setup", "upload-log", "upload-vehicle",
                "input-sheet-notes", "select-road", "radio-eq-source", "radio-hist-zone",
                "input-hist-zone-front", "input-hist-zone-rear", "alert-error", "tab-frf",
                "tab-criterion", "tab-rig", "tab-curves", "tab-hist", "tab-sheet"):
        assert cid in comps, cid
    assert {"iso8608-A", "thesis-script"} <= {x["value"] for x in comps["select-road"].options}
    assert "value" in {x["value"] for x in comps["radio-hist-zone"].options}
    for axle in ("front", "rear"):
        for adj in ("ls_bump", "hs_bump", "ls_rebound", "hs_rebound"):
            assert json.dumps({"adjuster": adj, "axle": axle, "type": "click"},
                              separators=(",", ":")) in comps
    # the corner sliders keep their ids; they are mounted while per-corner mode is on (the
    # renderer walks every mounted component on each store update of a slider move)
    s = sess.default_session()
    on = layout_values(controls.layout(sess.set_per_corner(s, True), dict(sess.DEFAULT_OPTIONS)))
    for corner in ("FL", "FR", "RL", "RR"):
        cid = json.dumps({"adjuster": "ls_bump", "corner": corner, "type": "click"},
                         separators=(",", ":"))
        assert cid in on and cid not in comps
    graph = comps["graph-r-map"]
    assert graph.style["height"] == "max(420px, calc(100vh - 420px))"
