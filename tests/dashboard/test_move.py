"""The answer callback (dampviz/dashboard/framework.py): a click slider's move answered in the
same renderer cycle as the key press, for the open tab's view, exactly as the same callback
answers that view's kick with the gate the router then writes; a slider the server set is no
move; a bad request is a message, never a 500."""

from __future__ import annotations

import json

import pytest

import dampviz as dv
from dampviz.dashboard import ids, memo
from dampviz.dashboard import session as sess
from dampviz.dashboard.framework import _gate_of
from dampviz.dashboard.views.strip import strip_deps

from conftest import callback_request, layout_values
from dashboard_fixtures import app, client  # noqa: F401 (fixtures)

FRONT_LS = {"type": ids.CLICK, "axle": "front", "adjuster": "ls_bump"}
FRONT_LS_STR = json.dumps(FRONT_LS, sort_keys=True, separators=(",", ":"))
#: the kick the router writes for the FRF view
KICK_FRF = {"view": "frf", "n": 1}


def _move_body(app, value, tab=ids.TAB_FRF, last=None, s=None, gate=None):
    values = {(FRONT_LS_STR, "value"): value, (ids.TABS, "value"): tab,
              (ids.STORE_LAST_MOVE, "data"): last}
    if s is not None:
        values[(ids.STORE_SETUP, "data")] = s
    if gate is not None:
        values[(ids.gate("frf"), "data")] = gate
    return callback_request(app, "graph-frf.figure", values=values,
                            changed=[f"{FRONT_LS_STR}.value"])


def _router_gate(app, s, move, view=None):
    """The gate the router writes after the move (the layout's stores, the move in "strip")."""
    comps = layout_values(app.layout())

    def val(cid, prop):
        return getattr(comps.get(cid), prop, None)
    inputs, states = strip_deps()
    strip = [move if d.component_id == ids.STORE_LAST_MOVE else val(d.component_id,
                                                                      d.component_property)
             for d in (*inputs, *states)]
    return _gate_of(s, val(ids.STORE_BASELINE, "data"), val(ids.STORE_BASELINES, "data"),
                    val(ids.STORE_OPTIONS, "data"), val(ids.RADIO_UNITS, "value"), strip, view)


def test_a_move_is_answered_as_the_views_callback_answers_the_routers_gate(app, client,
                                                                          monkeypatch):
    monkeypatch.setenv("DAMPVIZ_PREFETCH", "0")     # only the answers asked for are memoised
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    r = client.post("/_dash-update-component", json=_move_body(app, was + 1))
    assert r.status_code == 200, r.get_data(as_text=True)[:300]
    moved = r.get_json()["response"]
    assert {"graph-frf", "frf-info", ids.SUMMARY_STRIP, ids.SENT} <= set(moved)
    assert not {"graph-rig", "graph-histogram", "graph-criterion"} & set(moved)   # one view
    new, move = sess.slider_move(s, FRONT_LS, was + 1, None)
    assert move == {"target": "front", "adjuster": "ls_bump", "step": 1}
    assert new["clicks"]["corners"]["FR"]["clicks"]["ls_bump"] == was + 1
    # the same answer, computed afresh by the FRF view's own callback for the router's gate
    answers = memo.registry()["answer:frf"]
    answers.clear()
    g = _router_gate(app, new, move)
    body = callback_request(app, "graph-frf.figure", values={(ids.gate("frf"), "data"): g,
                                                                   (ids.KICK, "data"): KICK_FRF},
                            changed=[f"{ids.KICK}.data"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    viewed = r.get_json()["response"]
    assert viewed["graph-frf"]["figure"] == moved["graph-frf"]["figure"]
    assert viewed["frf-info"] == moved["frf-info"]
    assert viewed[ids.SUMMARY_STRIP] == moved[ids.SUMMARY_STRIP]
    # ... under one memo key: the move's answer is the one the view's callback then finds
    assert len(answers) == 1
    client.post("/_dash-update-component", json=_move_body(app, was + 1)).close()
    assert len(answers) == 1


def test_a_move_hands_its_session_to_the_relay(app, client, monkeypatch):
    """The browser's stores learn a move from the answer: the relay's ``pending`` holds the
    moved session and the move (the relay hands them on after the repaint)."""
    monkeypatch.setenv("DAMPVIZ_PREFETCH", "0")
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    r = client.post("/_dash-update-component", json=_move_body(app, was + 1))
    relayed = r.get_json()["response"][ids.RELAY_MOVE]["pending"]
    assert (relayed["session"], relayed["move"]) == sess.slider_move(s, FRONT_LS, was + 1)


def test_a_kick_that_superseded_a_move_answers_and_relays_the_sliders_clicks(app, client,
                                                                            monkeypatch):
    """A tab opened (or a control changed) while a move's request was in flight: the kick's
    request supersedes it, so that move never reached the session. The sliders still show
    it; the kick's answer draws it and hands the session with it to the relay."""
    monkeypatch.setenv("DAMPVIZ_PREFETCH", "0")
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    moved, _ = sess.slider_move(s, FRONT_LS, was + 1)

    def kick(session, slider):
        body = callback_request(app, "graph-frf.figure", values={
            (ids.gate("frf"), "data"): _router_gate(app, session, None),
            (ids.STORE_SETUP, "data"): session, (FRONT_LS_STR, "value"): slider,
            (ids.KICK, "data"): KICK_FRF}, changed=[f"{ids.KICK}.data"])
        return client.post("/_dash-update-component", json=body).get_json()["response"]
    lost = kick(s, was + 1)                     # the session without the move, the slider with
    assert lost[ids.RELAY_MOVE]["pending"]["session"] == moved
    drawn = kick(moved, was + 1)                # the session with it: nothing to hand on
    assert "session" not in drawn.get(ids.RELAY_MOVE, {}).get("pending", {})
    assert lost["graph-frf"]["figure"] == drawn["graph-frf"]["figure"]
    plain = kick(s, was)                        # and the check can fail: without the move
    assert plain["graph-frf"]["figure"] != drawn["graph-frf"]["figure"]


def test_the_move_goes_to_the_open_tab(app, client):
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    r = client.post("/_dash-update-component", json=_move_body(app, was - 1, tab=ids.TAB_RIG))
    assert r.status_code == 200
    ans = r.get_json()["response"]
    assert "graph-rig" in ans and "graph-frf" not in ans and ids.SUMMARY_STRIP in ans


def test_a_slider_the_server_set_is_no_move(app, client, monkeypatch):
    """A restore, an undo or per corner turning off writes the sliders from the session: no
    move is made of it, and the relay gets nothing. The open gate is answered as it stands
    (nothing before it is written): the router's kick follows with the new gate."""
    monkeypatch.setenv("DAMPVIZ_PREFETCH", "0")
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    r = client.post("/_dash-update-component", json=_move_body(app, was))
    assert r.status_code == 204                     # no gate yet: nothing to draw
    # the axle slider shows its first corner: corners that differ are not levelled
    s2 = json.loads(json.dumps(s))
    s2["clicks"]["corners"]["FR"]["clicks"]["ls_bump"] = was + 2
    r = client.post("/_dash-update-component", json=_move_body(app, was, s=s2))
    assert r.status_code == 204
    g = _router_gate(app, s2, None)
    answers = memo.registry()["answer:frf"]
    answers.clear()
    r = client.post("/_dash-update-component", json=_move_body(app, was, s=s2, gate=g))
    assert r.status_code == 200
    as_set = r.get_json()["response"]
    assert "session" not in as_set.get(ids.RELAY_MOVE, {}).get("pending", {})
    # ... the very answer of the router's kick with that gate, under the same memo key
    body = callback_request(app, "graph-frf.figure", values={(ids.gate("frf"), "data"): g,
                                                                   (ids.KICK, "data"): KICK_FRF},
                            changed=[f"{ids.KICK}.data"])
    kicked = client.post("/_dash-update-component", json=body).get_json()["response"]
    assert kicked["graph-frf"]["figure"] == as_set["graph-frf"]["figure"]
    assert kicked["frf-info"] == as_set["frf-info"]
    assert len(answers) == 1
    # ... and it drew the gate's corners as they are (FR two clicks above FL), not levelled
    body = callback_request(app, "graph-frf.figure", values={
        (ids.gate("frf"), "data"): _router_gate(app, s, None), (ids.KICK, "data"): KICK_FRF},
        changed=[f"{ids.KICK}.data"])
    level = client.post("/_dash-update-component", json=body).get_json()["response"]
    assert level["graph-frf"]["figure"] != as_set["graph-frf"]["figure"]


@pytest.mark.parametrize("value", ["5", 2.5, True, None, [3], 10 ** 9])
def test_a_bad_slider_value_is_a_message(app, client, value):
    r = client.post("/_dash-update-component", json=_move_body(app, value))
    assert r.status_code in (200, 204), r.status_code
    text = r.get_data(as_text=True)
    assert "Traceback" not in text
    if r.status_code == 200:                       # the banner says why, nothing is drawn
        body = r.get_json()
        assert "graph-frf" not in body.get("response", {})
        assert ids.ALERT_ERROR in json.dumps(body.get("sideUpdate", {}))


def test_slider_move_refuses_what_is_not_a_click_slider():
    s = sess.default_session()
    for bad in (None, "click", {"type": ids.CLICK, "axle": "middle", "adjuster": "ls_bump"},
                {"type": ids.CLICK, "corner": "FL", "adjuster": "knee"}):
        with pytest.raises(dv.DampvizError, match="slider move"):
            sess.slider_move(s, bad, 3)
    with pytest.raises(dv.DampvizError, match="whole number of clicks"):
        sess.slider_move(s, FRONT_LS, True)
    with pytest.raises(dv.DampvizError, match="no clicks"):
        sess.slider_move({"clicks": {}}, FRONT_LS, 3)


def _clicks(s, corner, adj="ls_bump"):
    return s["clicks"]["corners"][corner]["clicks"][adj]


def test_an_axle_slider_moves_both_corners_and_records_the_move():
    s = sess.default_session()
    was = _clicks(s, "FL")
    new, move = sess.slider_move(s, FRONT_LS, was + 1, None)
    for c in dv.CORNERS:
        assert _clicks(new, c) == (was + 1 if c in ("FL", "FR") else _clicks(s, c))
    assert move == {"target": "front", "adjuster": "ls_bump", "step": 1}
    assert _clicks(s, "FL") == was                  # the session given is not changed
    # the same slider one click back: a comparison of two clicks, marked so ("back": no
    # prefetch of one more click that way); the same way again, or another slider: a walk
    assert sess.slider_move(s, FRONT_LS, was - 1, move)[1] == {
        "target": "front", "adjuster": "ls_bump", "step": -1, "back": True}
    assert sess.slider_move(s, FRONT_LS, was + 1, move)[1] == move
    other = {"target": "front", "adjuster": "hs_bump", "step": 1}
    assert sess.slider_move(s, FRONT_LS, was - 1, other)[1] == {
        "target": "front", "adjuster": "ls_bump", "step": -1}


def test_a_slider_the_server_sets_to_the_session_is_no_move():
    """Per corner off: the axle slider is set to its first corner's click while the corners
    differ; that is no move. A corner slider moves its own corner."""
    s = sess.default_session()
    fl = _clicks(s, "FL")
    s["clicks"]["corners"]["FR"]["clicks"]["ls_bump"] = fl + 2
    assert sess.slider_move(s, FRONT_LS, fl, None) == (None, None)
    fr = {"type": ids.CLICK, "corner": "FR", "adjuster": "ls_bump"}
    new, move = sess.slider_move(s, fr, fl, None)
    assert move == {"target": "FR", "adjuster": "ls_bump", "step": -1}
    assert _clicks(new, "FR") == _clicks(new, "FL") == fl


def _shown(s, kind):
    """Every slider of ``kind`` with the value it shows for session ``s``."""
    if kind == "axle":
        return [({"type": ids.CLICK, "axle": ax, "adjuster": a},
                 _clicks(s, "FL" if ax == "front" else "RL", a))
                for ax in ("front", "rear") for a in dv.ADJUSTERS]
    return [({"type": ids.CLICK, "corner": c, "adjuster": a}, _clicks(s, c, a))
            for c in dv.CORNERS for a in dv.ADJUSTERS]


def test_a_move_carries_the_moves_whose_requests_were_superseded():
    """The renderer drops a callback's request in flight when the callback is requested again,
    so a move whose answer never came is in the next request's slider values only: the
    answer applies it too, and records the move of the slider that triggered."""
    s = sess.default_session()
    rear_hs = {"type": ids.CLICK, "axle": "rear", "adjuster": "hs_rebound"}
    def key(sid):
        return json.dumps(sid, sort_keys=True, separators=(",", ":"))
    shown = {key(k): v for k, v in _shown(s, "axle")}
    shown[key(rear_hs)] += 2                                  # moved, its answer superseded
    front = _clicks(s, "FL") + 1
    shown[FRONT_LS_STR] = front                               # the move that triggered
    sliders = [(json.loads(k), v) for k, v in shown.items()]
    new, move = sess.sliders_move(s, FRONT_LS, front, sliders, None)
    assert move == {"target": "front", "adjuster": "ls_bump", "step": 1}
    assert _clicks(new, "FL") == _clicks(new, "FR") == front
    assert _clicks(new, "RL", "hs_rebound") == _clicks(new, "RR", "hs_rebound") == \
        _clicks(s, "RL", "hs_rebound") + 2
    changed = {(c, a) for c in dv.CORNERS for a in dv.ADJUSTERS
               if _clicks(new, c, a) != _clicks(s, c, a)}
    assert changed == {("FL", "ls_bump"), ("FR", "ls_bump"), ("RL", "hs_rebound"),
                       ("RR", "hs_rebound")}
    # the same request with every other slider as the session shows it: slider_move's answer
    plain = [(k, front if k == FRONT_LS else v) for k, v in _shown(s, "axle")]
    assert sess.sliders_move(s, FRONT_LS, front, plain, None) == \
        sess.slider_move(s, FRONT_LS, front, None)


def test_a_move_applies_only_sliders_of_its_own_kind():
    """Per corner on, the hidden axle sliders keep what they showed: a corner move must not
    set an axle's corners back to them. Per corner off, an axle slider that shows its first
    corner (the corners differ) is no move, so the other corner keeps its click."""
    s = sess.default_session()
    fl = _clicks(s, "FL")
    s["clicks"]["corners"]["FR"]["clicks"]["ls_bump"] = fl + 3
    s["per_corner"] = True
    stale_axles = [(k, v - 1) for k, v in _shown(s, "axle")]  # hidden, not what s shows
    corners = _shown(s, "corner")
    fl_id = {"type": ids.CLICK, "corner": "FL", "adjuster": "ls_bump"}
    corners = [(k, fl + 1 if k == fl_id else v) for k, v in corners]
    new, move = sess.sliders_move(s, fl_id, fl + 1, stale_axles + corners, None)
    assert move["target"] == "FL"
    changed = {(c, a) for c in dv.CORNERS for a in dv.ADJUSTERS
               if _clicks(new, c, a) != _clicks(s, c, a)}
    assert changed == {("FL", "ls_bump")}
    # per corner off: a rear move leaves the front's differing corners as they are
    s["per_corner"] = False
    rear = {"type": ids.CLICK, "axle": "rear", "adjuster": "ls_bump"}
    axles = [(k, _clicks(s, "RL") + 1 if k == rear else v) for k, v in _shown(s, "axle")]
    new, _ = sess.sliders_move(s, rear, _clicks(s, "RL") + 1, axles, None)
    assert _clicks(new, "FL") == fl and _clicks(new, "FR") == fl + 3
    # no move on the triggering slider: no move at all
    assert sess.sliders_move(s, FRONT_LS, fl, axles, None) == (None, None)
    # the sliders hidden in direct mode hold no clicks of the session's
    assert sess.sync_sliders(s, axles) is not None
    assert sess.sync_sliders(dict(s, mode="direct"), axles) is None


def test_a_move_requests_the_answer_alone_and_the_reactions_follow_through_the_relay(app):
    """A slider move requests one callback, the answer, which waits for nothing: the renderer
    holds a callback back while one of its inputs (other than its own outputs) may be written
    by a pending callback, directly or down the chain. The move's session reaches the
    browser's stores through the relay's ``pending`` (read by no callback) and, once the page
    has painted, its ``data``: the composed reaction then runs, after the repaint instead of
    in the key press's cycle (the cost the relay exists to save)."""
    from dash._utils import split_callback_id

    # "id.property" as the renderer compares them: an allow_duplicate output keeps its
    # "@<hash>", so it neither leads the walk on to the callbacks that read it nor exempts a
    # callback's own input
    def deps(spec):
        return [(json.loads(d["id"]) if d["id"].startswith("{") else d["id"], d["property"])
                for d in spec]

    cbs = []
    for c in app._callback_list:
        got = split_callback_id(c["output"])
        got = got if isinstance(got, list) else [got]
        cbs.append({"ins": deps(c["inputs"]), "outs": deps(
            [{"id": o["id"], "property": o["property"]} for o in got])})

    def match(x, y):
        (a, p), (b, q) = x, y
        if p != q:
            return False
        if isinstance(a, dict) and isinstance(b, dict):
            return set(a) == set(b) and all(isinstance(a[k], list) or isinstance(b[k], list)
                                            or a[k] == b[k] for k in a)
        return a == b

    def downstream(cb):
        touched, todo, seen = [], [cb], set()
        while todo:
            c = todo.pop()
            for o in c["outs"]:
                if any(match(o, t) for t in touched):
                    continue
                touched.append(o)
                for d in cbs:
                    if id(d) not in seen and any(match(o, i) for i in d["ins"]):
                        seen.add(id(d))
                        todo.append(d)
        return touched

    def requested_by(prop):
        return [c for c in cbs if any(match(prop, i) for i in c["ins"])]

    (answer,) = requested_by((FRONT_LS, "value"))            # one callback: the answer
    assert (ids.RELAY_MOVE, "pending") in [(o[0], o[1].split("@")[0]) for o in answer["outs"]]
    touched = downstream(answer)
    assert [i for i in answer["ins"] if not any(match(i, o) for o in answer["outs"])
            and any(match(i, o) for o in touched)] == []
    assert requested_by((ids.RELAY_MOVE, "pending")) == []   # nothing runs before the paint
    (reaction,) = requested_by((ids.RELAY_MOVE, "data"))     # the composed reaction, after it
    assert any(o[0] == ids.STORE_SETUP for o in reaction["outs"])
    # the check can fail: a reaction that read the relay's pending would run in the answer's
    # cycle, between the response and the repaint
    cbs.append({"ins": [(ids.RELAY_MOVE, "pending")], "outs": [(ids.STORE_SETUP, "data")]})
    assert len(requested_by((ids.RELAY_MOVE, "pending"))) == 1


def test_no_callback_writes_a_views_own_input(app):
    """The answer callback answers every view, so a request of it supersedes its request still
    in flight, whatever view either is for. A view's own Input is a trigger of it: were one
    written by a callback while its tab is hidden (a restore, a background job), that request
    could drop the open view's answer in flight. Today only the engineer changes them, on
    their own tab; a callback writing one must go through the view's gate (``gate_inputs``)."""
    from dash import Input
    from dash._utils import split_callback_id

    own = {(json.dumps(d.component_id, sort_keys=True) if isinstance(d.component_id, dict)
            else d.component_id, d.component_property)
           for v in app.dampviz.views for d in v.inputs if isinstance(d, Input)}
    assert (ids.FRF_DOFS, "value") in own                  # the check sees the views' Inputs
    written = set()
    for c in app._callback_list:
        got = split_callback_id(c["output"])
        for o in (got if isinstance(got, list) else [got]):
            written.add((o["id"], o["property"].split("@")[0]))
    assert (ids.STORE_SETUP, "data") in written            # ... and what callbacks write
    assert own & written == set()


def test_shown_sliders_reads_both_patterns_lists():
    axle = {"type": ids.CLICK, "axle": "front", "adjuster": "ls_bump"}
    corner = {"type": ids.CLICK, "corner": "RL", "adjuster": "hs_bump"}
    groups = ([{"id": axle, "property": "value", "value": 4}],
              [{"id": corner, "property": "value", "value": 7}])
    assert sess.shown_sliders(*groups) == [(axle, 4), (corner, 7)]
    assert sess.shown_sliders([], []) == []                     # per corner off: no corners


def test_a_move_sends_the_graph_and_hands_the_text_around_it_to_the_relay(app):
    """On a tab with a graph the answer carries the figure (and the sent store) itself; the text
    outputs (the strip, the slider's readout, the tab's tables) ride in the relay's
    ``pending.later``, written in the browser once the graph has painted. Read raw here, not
    through the tests' relaying client."""
    from flask.testing import FlaskClient

    from conftest import relay_later

    raw = FlaskClient(app.server, app.server.response_class)
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    r = raw.post("/_dash-update-component", json=_move_body(app, was - 1, tab=ids.TAB_RIG))
    assert r.status_code == 200
    body = r.get_json()
    ans = body["response"]
    assert {"graph-rig", ids.SENT, ids.RELAY_MOVE} <= set(ans)
    assert all(set(props) == {"figure"} for cid, props in ans.items()
               if cid not in (ids.SENT, ids.RELAY_MOVE))             # the graphs alone
    pending = ans[ids.RELAY_MOVE]["pending"]
    assert pending["session"]["clicks"]["corners"]["FL"]["clicks"]["ls_bump"] == was - 1
    later = {json.dumps(cid, sort_keys=True) if isinstance(cid, dict) else cid: (prop, v)
             for cid, prop, v in pending["later"]}
    assert later[ids.SUMMARY_STRIP][0] == "children" and "R front" in later[ids.SUMMARY_STRIP][1]
    readout = json.dumps(ids.readout_axle("front", "ls_bump"), sort_keys=True)
    assert later[readout] == ("children", later[readout][1])
    assert f"{was - 1} click" in later[readout][1]
    assert all("@" not in prop for prop, _v in later.values())    # set_props takes the name
    # the sent store counts them as shown: the next request must carry what this one sent
    assert {ids.SUMMARY_STRIP + ".children"} <= set(ans[ids.SENT]["data"])
    # merged as the relay merges them, they are what the answer would have sent at once
    merged = relay_later(body)["response"]
    assert "R front" in merged[ids.SUMMARY_STRIP]["children"]


def test_an_output_another_callback_writes_is_sent_at_once_not_relayed(app):
    """The band line and its poll's switch are written by the band's poll too: queued in the
    relay, an answer's older value could be written after the poll's newer one. They travel in
    the answer itself; the histogram tab's other text rides in the relay."""
    from flask.testing import FlaskClient

    raw = FlaskClient(app.server, app.server.response_class)
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    r = raw.post("/_dash-update-component", json=_move_body(app, was - 1, tab=ids.TAB_HIST))
    assert r.status_code == 200
    ans = r.get_json()["response"]
    later = {cid for cid, _p, _v in ans[ids.RELAY_MOVE]["pending"]["later"]
             if isinstance(cid, str)}
    assert "graph-histogram" in ans and ids.HIST_VERDICT in later
    assert {ids.HIST_BAND, ids.HIST_BAND_POLL} <= set(ans)
    assert not {ids.HIST_BAND, ids.HIST_BAND_POLL} & later


def test_a_hidden_views_own_input_answers_the_open_view(app, client, monkeypatch):
    """The histogram tab's "seen" store changes as its parts leave the page with the tab, in a
    request of its own just after the newly opened tab's kick. Being the one callback, that
    request supersedes the open view's answer in flight, so it answers the open view; with no
    gate on the open tab yet it answers the histogram view, as before."""
    monkeypatch.setenv("DAMPVIZ_PREFETCH", "0")
    s = sess.default_session()

    def seen(gate):
        values = {(ids.TABS, "value"): ids.TAB_FRF, (ids.STORE_SETUP, "data"): s,
                  (ids.gate("frf"), "data"): gate}
        body = callback_request(app, "graph-frf.figure", values=values,
                                changed=[f"{ids.STORE_HIST_SEEN}.data"])
        r = client.post("/_dash-update-component", json=body)
        return r.status_code, (r.get_json() or {}).get("response", {}) if r.status_code == 200 \
            else {}
    code, ans = seen(_router_gate(app, s, None))
    assert code == 200 and "graph-frf" in ans and "graph-histogram" not in ans
    code, ans = seen(None)
    assert "graph-frf" not in ans
