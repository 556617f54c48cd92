"""The dashboard's clientside functions (assets/dampviz.js), run in Node.js with the app's own
client store (the constants Python gives them): each against what the server computes or what
the engineer must see."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

import dampviz as dv
from dampviz.dashboard import create_app, ids
from dampviz.dashboard import session as sess

from clientside import ASSETS, call, client_of, need_node, run

pytestmark = need_node


@pytest.fixture(scope="module")
def client():
    return client_of(create_app(warm=False))


def test_canon_is_key_order_free_and_one_helper(client):
    a = {"b": [1, {"y": None, "x": 2}], "a": "s"}
    b = {"a": "s", "b": [1, {"x": 2, "y": None}]}
    out = run(f"var c = window.dash_clientside.dampviz.canon, A = {json.dumps(a)}, "
              f"B = {json.dumps(b)}; out([c(A), c(B), c({{k: undefined}}), c({{k: null}})]);")
    assert out[0] == out[1] == '{"a":"s","b":[1,{"x":2,"y":null}]}'
    assert out[2] == out[3]                        # undefined and null are one identity
    assets = Path(__file__).resolve().parents[2] / "assets"
    defs = sum(p.read_text().count("function canon(x) {\n") for p in assets.glob("*.js"))
    assert defs == 1                               # session.js uses dampviz.js's


def test_the_router_fills_only_the_open_tabs_gate_and_kicks_it_unless_a_slider_moved(client):
    consts = client["consts"]
    spec = consts["gates"]
    n_view = sum(n for _t, n, _name in spec)
    s = sess.default_session()
    pins = {"A": {"session": s, "label": "pinned"}, "B": None, "C": None}
    move = {"target": "front", "adjuster": "ls_bump", "step": 1}
    args = [s, s, pins, {"road": "iso-c"}, "imperial", ids.TAB_RIG, True, move] + \
        [None] * n_view + ["x", move]
    tabs = [t for t, _n, _name in spec]
    other = {"triggered": [{"prop_id": f"{ids.STORE_SETUP}.data", "value": s}]}
    moved = {"triggered": [{"prop_id": f"{ids.STORE_LAST_MOVE}.data", "value": move},
                           {"prop_id": f"{ids.STORE_SETUP}.data", "value": s}]}
    (out,) = call("router", args, this=consts, ctx=other)
    (again,) = call("router", args, this=consts, ctx=other)   # a new process: counts restart
    (after_move,) = call("router", args, this=consts, ctx=moved)
    assert len(out) == len(tabs) + 1               # every gate, then the one kick
    gates, kick = out[:len(tabs)], out[-1]
    for tab, g in zip(tabs, gates):
        if tab != ids.TAB_RIG:
            assert g == "NU"
    g = gates[tabs.index(ids.TAB_RIG)]
    assert g["units"] == "imperial" and g["setup"] == s and g["strip"] == ["x", move]
    assert g["baselines"] == [{"slot": "A", "session": s, "label": "pinned"}]
    assert "view" not in g                         # the rig has no gate_inputs
    assert kick == {"view": "rig", "n": 1} and again == out   # the kick names the open view
    # a slider move: the gate is written (the stale notes read it), the view is not kicked
    # (the answer callback answers it)
    assert after_move[:len(tabs)] == gates and after_move[-1] == "NU"
    # the server's gate for the answer callback is the router's, key for key
    from dampviz.dashboard.framework import _gate_of
    assert _gate_of(s, s, pins, {"road": "iso-c"}, "imperial", ["x", move]) == g


def test_the_relayed_move_becomes_the_session_and_the_last_move(client):
    """The relay hands on the answer callback's session and move; the reaction writes them
    into the session and last-move stores as they are, and nothing for anything else."""
    s = sess.default_session()
    s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"] += 1
    move = {"target": "front", "adjuster": "ls_bump", "step": 1}
    ((new, last),) = call("moved", [{"session": s, "move": move}], this=client["consts"])
    assert new == s and last == move
    for junk in (None, {}, "x", {"move": move}):
        ((new, last),) = call("moved", [junk], this=client["consts"])
        assert new == last == "NU"


def _moved_in_page(client, m, axle_values, busy):
    """D.moved with the axle sliders showing ``axle_values`` ({(axle, adjuster): click}), on
    the FRF tab, an answer in flight or not; returns (its output, the kicks it set)."""
    sliders = [{"id": {"type": ids.CLICK, "axle": ax, "adjuster": a}, "property": "value",
                "value": axle_values[(ax, a)]} for ax in ("front", "rear") for a in dv.ADJUSTERS]
    ctx = {"triggered": [{"prop_id": f"{ids.RELAY_MOVE}.data"}], "inputs_list": [],
           "states_list": [sliders, [], {"id": ids.TABS, "property": "value",
                                         "value": ids.TAB_FRF}]}
    return run(f"""
        var kicks = [];
        window.dash_clientside.set_props = function (id, p) {{ kicks.push([id, p]); }};
        document.querySelector = function () {{ return {json.dumps(busy)} ? {{}} : null; }};
        window.dash_clientside.callback_context = {json.dumps(ctx)};
        var r = window.dash_clientside.dampviz.moved.apply({json.dumps(client["consts"])},
            [{json.dumps(m)}, null, null, {json.dumps(ids.TAB_FRF)}]);
        out([r, kicks]);""")


def test_a_relayed_session_the_sliders_contradict_is_dropped_and_the_view_kicked(client):
    """An answer that landed after a newer one (a superseded request the renderer still
    applied) relays an older session: the sliders show other clicks. It is not written; with
    no answer in flight the open view is kicked (its answer takes the sliders' clicks)."""
    s = sess.default_session()
    shown = {(ax, a): s["clicks"]["corners"]["FL" if ax == "front" else "RL"]["clicks"][a]
             for ax in ("front", "rear") for a in dv.ADJUSTERS}
    move = {"target": "front", "adjuster": "ls_bump", "step": 1}
    (new, last), kicks = _moved_in_page(client, {"session": s, "move": move}, shown, False)
    assert new == s and last == move and kicks == []          # the sliders agree: written
    ahead = dict(shown)
    ahead[("front", "ls_bump")] += 2                          # the sliders moved on since
    (new, last), kicks = _moved_in_page(client, {"session": s, "move": move}, ahead, False)
    assert new == last == "NU"
    assert kicks == [[ids.KICK, {"data": {"view": "frf", "n": "resync-1"}}]]
    # an answer in flight: it brings the newer session; nothing is kicked
    (new, last), kicks = _moved_in_page(client, {"session": s, "move": move}, ahead, True)
    assert new == last == "NU" and kicks == []
    # direct mode: the sliders hold no clicks of the session's
    direct = dict(s, mode="direct")
    (new, last), kicks = _moved_in_page(client, {"session": direct, "move": move}, ahead,
                                        False)
    assert new == direct and kicks == []


def test_pins_fill_the_reference_slot_and_the_label_names_it(client):
    consts = client["consts"]
    s = sess.default_session()
    pins = {k: None for k in sess.SLOTS}
    ctx = {"triggered_id": ids.BUTTON_PIN, "triggered": [{"prop_id": "b", "value": 1}]}
    (out,) = call("pins", [1, None, [], [], s, pins, "B"], ctx=ctx, this=consts)
    assert out["A"] is None and out["B"]["session"] == s
    assert out["B"]["label"].startswith("baseline pinned ") and "front " in out["B"]["label"]
    ((ref, label),) = call("pinsShow", [out, "A"], this=consts)
    assert ref == s and label.startswith("B (dotted, reference): baseline pinned")
    ((none, text),) = call("pinsShow", [{}, "A"], this=consts)
    assert none is None and text == "no baseline pinned"


def test_stale_notes_compare_what_was_computed_with_what_is_shown(client):
    consts = client["consts"]
    s = sess.default_session()
    live = {"mode": s["mode"], "setup": s[s["mode"]]}
    moved = copy.deepcopy(s)
    moved["clicks"]["corners"]["FL"]["clicks"]["ls_bump"] += 1
    fresh, stale = call("laptimeStale", [s, None, {"lap": live, "base": None}, None],
                        [moved, None, {"lap": live, "base": None}, {"lap": live}], this=consts)
    assert fresh == ["", "sum-item laptime", "", ""]
    assert stale[0].startswith("stale:") and stale[1] == "sum-item laptime stale"
    assert stale[3] == "stale-note"
    steps = {"clicks": s["clicks"], "rig_mode": "heave"}
    same, other = call("rigStale", [{"setup": s}, "heave", steps, None],
                       [{"setup": s}, "pitch", steps, None], this=consts)
    assert same[0] == "" and same[2] == {"display": "block"} and same[3] is False
    assert other[0].startswith("stale: the setup or rig mode changed")


def test_the_trim_store_follows_the_strip_and_the_buttons(client):
    ids_ = client["consts"]["TRIM_IDS"]

    def ctx(pid):
        return {"triggered": [{"prop_id": pid, "value": 1}]}
    zoom = {"xaxis.range[0]": 1.23456, "xaxis.range[1]": 9.87654}
    (t,) = call("trim", [zoom, None, None, None, None], client=client,
                ctx=ctx(ids.GRAPH_LOG_TIME + ".relayoutData"))
    assert t == {"t_range": [1.235, 9.877], "exclude": None}
    prop = {"exclude_s": [[0, 2]]}
    accept = ctx(ids_["BUTTON_TRIM_ACCEPT"] + ".n_clicks")
    (acc,) = call("trim", [None, 1, None, prop, dict(t, note="kept")], client=client, ctx=accept)
    assert acc == {"t_range": [1.235, 9.877], "exclude": [[0, 2]]}      # the note goes
    (back,) = call("trim", [None, 2, None, prop, acc], client=client, ctx=accept)
    assert back["exclude"] is None                 # a second click takes it back
    (clear,) = call("trim", [None, 2, 1, prop, dict(acc, base="k")], client=client,
                    ctx=ctx(ids_["BUTTON_TRIM_CLEAR"] + ".n_clicks"))
    assert clear == {"t_range": None, "exclude": None, "base": "k"}
    label, cls = call("acceptLabel", [acc, dict(prop, text="exclude 2.0 s?", excluded_s=2.0)])[0]
    assert label.startswith("\u2713 excluded 2.0 s") and cls == "btn accepted"


def test_the_fields_flip_units_rounded_and_back_exactly(client):
    from dampviz.dashboard import fieldsi
    from dampviz.dashboard.views import histograms
    si = [25.0, 50.8, 5.0, 5.0, 290, 290, 40.0, 50.0, 150.0, 30.0]
    n = len(histograms.FIELDS)
    (imp,) = call("fieldUnits", ["imperial", "si", *si, {}], client=client)
    res = fieldsi.resolutions(histograms.FIELD_PER)["imperial"]
    for v, w, per, r in zip(imp[:n], si, histograms.FIELD_PER, res):
        assert v == fieldsi.shown_rounded(w / per, r)            # as the server rounds it
    assert imp[n] == "imperial" and "in/s" in imp[n + 1] and "mph" in imp[n + 4]
    memo = imp[-1]
    assert memo[ids.INPUT_ROAD_SPEED] == {"si": 150.0, "shown": 93.0, "units": "imperial"}
    (back,) = call("fieldUnits", ["si", "imperial", *imp[:n], memo], client=client)
    assert back[:n] == pytest.approx(si, rel=1e-12)              # the exact values again
    (same,) = call("fieldUnits", ["si", "si", *si, {}], client=client)
    assert same[:n + 1] == ["NU"] * (n + 1)        # nothing to convert


def test_display_helpers(client):
    (u,) = call("mapUnits", ["velocity", "mm"], client=client)
    assert u == [[{"label": x, "value": x} for x in ("mm/s", "m/s", "in/s")], None]
    (p,) = call("thesisPreset", [1], client=client)
    assert p == [sess.THESIS_PRESET[k] for k in ("road", "g", "r_method")]
    (road,) = call("roadSpeed", [sorted(sess.SPEED_FREE_ROADS)[0]], client=client)
    assert road[0] is True and road[1].startswith("speed not used")
    ctx = {"outputs_list": [[{"id": {"param": "c_ls_bump"}}], [{"id": {"field": "m_total_kg"}}]]}
    (labels,) = call("panelLabels", ["imperial"], client=client, ctx=ctx)
    assert labels == [["LS bump [lbf·s/in]"], ["total mass [lb]"]]


def test_the_band_poll_stops_once_per_new_setup(client):
    s = sess.default_session()
    moved = copy.deepcopy(s)
    moved["clicks"]["corners"]["FL"]["clicks"]["ls_bump"] += 1
    # a setup change stops the poll (the view's answer starts it again); nothing is sent and
    # n_intervals, the poll's Input, is never written (writing it would send the poll at once)
    P = client["consts"]["BAND_POLL_MS"]
    first, again, other, none = call("bandPollOff", [{"setup": s}, None, P],
                                     [{"setup": s}, None, P], [{"setup": moved}, None, P],
                                     [None, None, P], this=client["consts"])
    assert first == [True, "NU"] and again == ["NU", "NU"] and other == [True, "NU"]
    assert none == ["NU", "NU"]
    # a slider move's gate (the last move written in the same call), after its answer: the
    # poll is left on or off as the answer set it, its timer restarted by a new period
    last = {"target": "front", "adjuster": "ls_bump", "step": 1}
    ctx = {"triggered": [{"prop_id": f"{ids.STORE_LAST_MOVE}.data", "value": last}]}
    again = copy.deepcopy(moved)
    again["clicks"]["corners"]["FL"]["clicks"]["ls_bump"] += 1
    back = copy.deepcopy(s)
    (one,) = call("bandPollOff", [{"setup": again}, last, P], ctx=ctx, this=client["consts"])
    assert one == ["NU", P + 1]
    (two,) = call("bandPollOff", [{"setup": back}, last, P + 1], ctx=ctx,
                  this=client["consts"])
    assert two == ["NU", P]


def test_kernel_buttons_are_off_while_preparing(client):
    from dampviz.dashboard import warmup
    ctx = {"outputs_list": [{"id": b, "property": "disabled"} for b in warmup.KERNEL_BUTTONS]}
    preparing, ready = call("whilePreparing", [False], [True], client=client, ctx=ctx)
    n = len(warmup.KERNEL_BUTTONS)
    assert n >= 5
    assert preparing == [True] * n and ready == [False] * n


def test_a_saved_view_keeps_the_exact_v_zone_behind_a_rounded_field(client):
    """In imperial the v_zone fields show 0.6 in/s for 15.2 mm/s (store-field-si keeps the exact
    value); the saved view (tab state, session file) keeps 15.2 mm/s exactly, in the saved
    units' in/s, unless the field was edited since; in SI the exact mm/s too."""
    from dampviz.dashboard import persistence
    view = list(persistence.VIEW_CONTROLS)
    fixed = [f"in{i}" for i in range(10)]
    ctx = {"triggered": [{"prop_id": "store-restored.data"}],
           "inputs_list": [{"id": i, "property": "value"} for i in fixed + view],
           "states_list": [], "outputs_list": []}
    s = sess.default_session()

    def saved(values, fsi):
        args = [s, {}, None, None, None, None, {}, "", {"ok": True}, None]
        args += [values.get(i) for i in view] + [fsi, None]
        (out,) = call("persist", args, client=None, ctx=ctx, this=client["consts"])
        return out["view"]
    zf, zr, units = ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR, ids.RADIO_UNITS
    fsi = {zf: {"si": 15.2, "shown": 0.6, "units": "imperial"},
           zr: {"si": 24.1, "shown": 0.95, "units": "imperial"}}
    got = saved({zf: 0.6, zr: 0.5, units: "imperial"}, fsi)       # the rear edited to 0.5
    assert got[zf] * 25.4 == pytest.approx(15.2, rel=1e-12) and got[zr] == 0.5
    got = saved({zf: 15.2, units: "si"}, {zf: {"si": 15.23, "shown": 15.2, "units": "si"}})
    assert got[zf] == 15.23
    got = saved({zf: 0.6, units: "si"}, fsi)                        # units differ: as shown
    assert got[zf] == 0.6
    # a restore of that view writes the field rounded and keeps the exact mm/s again
    back, memo = persistence.zone_view_values(saved({zf: 0.6, units: "imperial"}, fsi),
                                              "imperial", {})
    assert back[zf] == 0.6 and memo[zf]["si"] == pytest.approx(15.2, rel=1e-12)


#: a React, animation frames and timers the test steps by hand, then assets/relay.js loaded
RELAY_PAGE = """
var effects = [], frames = [], timers = [], written = [], handed = [];
window.React = {
    useRef: function (v) { window.__ref = window.__ref || {current: v}; return window.__ref; },
    useEffect: function (fn) { if (window.__undo) { window.__undo(); } window.__undo = fn(); }};
window.requestAnimationFrame = function (f) { frames.push(f); return frames.length; };
window.cancelAnimationFrame = function (k) { frames[k - 1] = null; };
window.setTimeout = function (f) { timers.push(f); return timers.length; };
window.clearTimeout = function (k) { timers[k - 1] = null; };
window.dash_clientside.set_props = function (id, p) { written.push([id, p]); };
vm.runInThisContext(fs.readFileSync(%s, 'utf8'));
function answer(pending) {                 // an answer writes the relay's pending prop
    window.dampviz.Relay({pending: pending, setProps: function (p) { handed.push(p.data); }});
}
function paint() {                         // the next frame, then its first timer
    var f = frames.splice(0); f.forEach(function (x) { if (x) { x(); } });
    var t = timers.splice(0); t.forEach(function (x) { if (x) { x(); } });
}
"""


def _relay(body):
    return run(RELAY_PAGE % json.dumps(str(ASSETS / "relay.js")) + body, files=())


def test_the_relay_writes_the_text_after_the_paint_and_keeps_every_answers():
    """Two answers before a paint: the first's text outputs are kept, the second's newer value
    of the same output replaces the older one (in its own place), and the session handed on is
    the newest one carrying a session; nothing is written before the paint."""
    s1, s2 = {"mode": "clicks", "n": 1}, {"mode": "clicks", "n": 2}
    got = _relay(f"""
        answer({{session: {json.dumps(s1)}, move: {{step: 1}},
                later: [["hist-verdict", "children", "v1"], ["hist-info", "children", "i1"]]}});
        var before = [written.length, handed.length, window.dampviz.relayIdle()];
        answer({{session: {json.dumps(s2)}, move: {{step: -1}},
                later: [["hist-verdict", "children", "v2"],
                        [{{"type": "click-readout", "axle": "front"}}, "children", "r2"]]}});
        answer({{later: [["summary-strip", "children", "s3"]]}});   // a kick's: no session
        paint();
        out([before, written, handed, window.dampviz.relayIdle()]);""")
    before, written, handed, idle = got
    assert before == [0, 0, False]
    assert written == [["hist-info", {"children": "i1"}], ["hist-verdict", {"children": "v2"}],
                       [{"type": "click-readout", "axle": "front"}, {"children": "r2"}],
                       ["summary-strip", {"children": "s3"}]]
    assert handed == [{"session": s2, "move": {"step": -1}}] and idle


def test_the_relay_with_text_alone_hands_on_no_session():
    got = _relay("""
        answer({later: [["hist-band", "children", "b"]]}); paint();
        answer(null); paint();
        out([written, handed, window.dampviz.relayIdle()]);""")
    assert got == [[["hist-band", {"children": "b"}]], [], True]


def test_the_relay_writes_at_once_when_no_graph_was_redrawn_and_skips_what_is_gone():
    """``now`` (an answer that redrew no graph): the text is written in the effect, before any
    paint; the session still waits for it. A component no longer on the page (a corner readout
    after per corner went off) is left, and the rest is still written."""
    got = _relay("""
        window.dash_component_api = {
            stringifyId: function (i) { return typeof i === "string" ? i : JSON.stringify(i); },
            getLayout: function (i) {
                if (i === "gone") { throw new TypeError("no path"); }
                return {props: {id: i}}; }};
        answer({session: {n: 1}, now: true,
                later: [["gone", "children", "x"], ["table-setup", "children", "t"]]});
        var before = [written.slice(), handed.length];
        paint();
        out([before, written, handed]);""")
    before, written, handed = got
    assert before == [[["table-setup", {"children": "t"}]], 0]
    assert written == [["table-setup", {"children": "t"}]] and handed == [{"session": {"n": 1}}]
