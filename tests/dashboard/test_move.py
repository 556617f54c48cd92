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


def test_the_move_goes_to_the_open_tab(app, client):
    s = sess.default_session()
    was = s["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    r = client.post("/_dash-update-component", json=_move_body(app, was - 1, tab=ids.TAB_RIG))
    assert r.status_code == 200
    ans = r.get_json()["response"]
    assert "graph-rig" in ans and "graph-frf" not in ans and ids.SUMMARY_STRIP in ans


def test_a_slider_the_server_set_is_no_move(app, client, monkeypatch):
    """A restore, an undo or per corner turning off writes the sliders from the session: no
    move is made of it. The open gate is answered as it stands (nothing before it is written):
    the router's kick follows with the new gate, and a request the renderer built after the
    composed reaction had already written the move (its session then shows the move) still
    draws the move, from the gate the reaction wrote."""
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


def test_neither_callback_of_a_move_waits_for_the_other(app):
    """The renderer holds a callback back while one of its inputs (other than its own outputs)
    may be written by a pending callback, directly or down the chain. A slider move requests
    the composed reaction and the answer callback; if either waited for the other the request
    would leave one renderer cycle later (the cost this callback exists to save)."""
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

    slider = (FRONT_LS, "value")
    requested = [c for c in cbs if any(match(slider, i) for i in c["ins"])]
    assert len(requested) == 2                     # the composed reaction, the answer callback
    # every pending callback's subsequent outputs count, the candidate's own among them
    touched = [o for d in requested for o in downstream(d)]
    for c in requested:
        waits = [i for i in c["ins"] if not any(match(i, o) for o in c["outs"])
                 and any(match(i, o) for o in touched)]
        assert waits == []
    # the check can fail: were the kick written by the composed reaction without
    # allow_duplicate and declared "@<hash>" by the answer callback (its first version), the
    # answer callback would wait for the reaction, one renderer cycle later
    def kick(o):
        return o[0] == ids.KICK
    reaction, answer = sorted(requested, key=lambda c: any(kick(i) for i in c["ins"]))
    reaction = {"ins": reaction["ins"], "outs": [(o[0], o[1].split("@")[0]) if kick(o) else o
                                                for o in reaction["outs"]]}
    answer = {"ins": answer["ins"], "outs": [(o[0], o[1] + "@dup") if kick(o) else o
                                            for o in answer["outs"]]}
    cbs[:] = [reaction, answer, *[c for c in cbs if c not in requested]]
    touched = [o for d in (reaction, answer) for o in downstream(d)]
    waits = [i for i in answer["ins"] if not any(match(i, o) for o in answer["outs"])
             and any(match(i, o) for o in touched)]
    assert waits and all(kick(i) for i in waits)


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
