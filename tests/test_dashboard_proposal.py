"""Issue 26 item 1 without a browser: a proposal waits for its "Apply", the controls leave it
alone, the verdict is the histogram view's, and only the chosen slot takes the old setup."""

import json

import pytest
from dash.exceptions import PreventUpdate

from dampviz.dashboard import controls, logdata, proposal
from dampviz.dashboard import session as sess
from dampviz.dashboard.views import optimise as op
from dampviz.dashboard.histchoices import hist_view


@pytest.fixture()
def s():
    return sess.default_session()


@pytest.fixture()
def o():
    return json.loads(json.dumps(sess.DEFAULT_OPTIONS))


def _harder(s, n=3):
    c = sess.clicks_of(s)
    return op.session_with_clicks(s, {k: dict(v, ls_bump=v["ls_bump"] + n) for k, v in c.items()})


def test_a_proposal_waits_until_confirmed(s):
    p = proposal.proposed(_harder(s), "the optimum")
    assert proposal.is_waiting(p)
    with pytest.raises(PreventUpdate):
        controls._pending(s, p)                      # the controls do not apply it
    done = dict(p, confirmed=True)
    assert not proposal.is_waiting(done)
    assert controls._pending(s, done) == p["session"]
    assert not proposal.is_waiting({"session": s, "nonce": 1})   # an undo step: applied at once


def test_only_the_chosen_slot_keeps_the_old_setup(s):
    a = {"session": _harder(s, 1), "label": "baseline pinned 10:00:00 (A)"}
    pins = {"A": a, "B": None, "C": None}
    assert proposal.pin_old(pins, "none", s, "the optimum") == pins
    got = proposal.pin_old(pins, "B", s, "the optimum")
    assert got["A"] == a and got["C"] is None
    assert got["B"]["session"] == s
    assert "before the optimum" in got["B"]["label"] and sess.label_of(s) in got["B"]["label"]
    assert proposal.pin_old(pins, "A", s, "x")["A"]["session"] == s     # asked: A replaced


def test_the_verdict_is_the_histogram_views_on_the_simulated_lap(s, o):
    new = _harder(s)
    lines = dict((c, (st, t)) for c, st, t in proposal.verdict_lines(new, o))
    cur = logdata.histograms(new, o, hist_view("lap", None, "all", "roll", None, None))
    for corner in ("FL", "FR"):
        assert lines[corner][0] == cur["corners"][corner]["verdict"]["status"]
        share = cur["corners"][corner]["shares"]["ls_bump"]
        assert f"{share:.1f}" in lines[corner][1]
    assert lines["RL"][0] == "no rule" and lines["RR"][0] == "no rule"


def test_the_optimiser_apply_proposes_and_pins_nothing(s):
    res = {"clicks": sess.clicks_of(_harder(s)), "vehicle": s["clicks"]["vehicle"],
           "model_keys": s["model_keys"]}
    new, _base, _label = op.apply_optimum(s, res)
    p = proposal.proposed(new, "the optimum")
    assert p["session"] == new and p["confirm"] == "the optimum"
    assert sess.clicks_of(new)["FL"]["ls_bump"] == sess.clicks_of(s)["FL"]["ls_bump"] + 3


# --- a session file waits for the same confirmation step (issue 26) ------------------------------
def _post(app, client, cb_input, values, changed):
    """Post every server callback that has ``cb_input`` as an input, as the browser would (the
    dialog's Apply has two: proposal's and, for a session file, persistence's); the answers
    merged (a callback that passes answers 204, nothing)."""
    from conftest import callback_request
    cbs = [c for c in app._callback_list if not c.get("clientside_function")
           and any(i["id"] == cb_input for i in c["inputs"])]
    assert cbs
    out = {"response": {}, "sideUpdate": {}}
    for cb in cbs:
        body = callback_request(app, cb["output"], values=values, changed=changed)
        r = client.post("/_dash-update-component", json=body)
        assert r.status_code in (200, 204), r.get_data(as_text=True)[:300]
        assert "Traceback" not in r.get_data(as_text=True)
        if r.status_code == 200:
            got = r.get_json()
            out["response"].update(got.get("response") or {})
            out["sideUpdate"].update(got.get("sideUpdate") or {})
    return out


def _session_file(session, pins=None, notes="from the file"):
    import base64
    from dampviz.dashboard import persistence
    st = {"format": sess.STATE_FORMAT, "version": sess.STATE_VERSION, "session": session,
          "options": dict(sess.DEFAULT_OPTIONS, road_speed_kmh=150.0), "baseline": None,
          "baseline_label": None, "baselines": pins or {"A": None, "B": None, "C": None},
          "notes": notes, "log": None, "uploaded": {"vehicles": {}, "models": {}}, "view": {}}
    doc = sess.session_file(st, persistence.VIEW_CONTROLS, "2026-12-23T10:00:00Z")
    return "data:application/json;base64," + base64.b64encode(json.dumps(doc).encode()).decode()


def _open(app, client, url, name="day1.json"):
    from dampviz.dashboard import ids
    return _post(app, client, ids.UPLOAD_SESSION,
                 {(ids.UPLOAD_SESSION, "contents"): url, (ids.UPLOAD_SESSION, "filename"): name},
                 [f"{ids.UPLOAD_SESSION}.contents"])


def _confirm(app, client, pending, slot, s, pins):
    from dampviz.dashboard import ids
    return _post(app, client, ids.BUTTON_PROPOSAL_APPLY,
                 {(ids.BUTTON_PROPOSAL_APPLY, "n_clicks"): 1, (ids.STORE_PENDING, "data"): pending,
                  (ids.RADIO_PROPOSAL_SLOT, "value"): slot, (ids.STORE_SETUP, "data"): s,
                  (ids.STORE_BASELINES, "data"): pins},
                 [f"{ids.BUTTON_PROPOSAL_APPLY}.n_clicks"])


def test_a_session_file_waits_for_the_confirmation_step(app, client, s):
    """Opening a session file sets nothing but a waiting proposal (the dialog shows it); its
    Apply sets the file's setup and notes, keeps a pinned A with "none", keeps the old setup in
    the slot asked for, and the file's own baselines fill only the empty slots."""
    from dampviz.dashboard import ids
    mine = {"session": _harder(s, 1), "label": "baseline pinned 10:00:00 (A)"}
    pins = {"A": mine, "B": None, "C": None}
    new = _harder(s, 4)
    theirs = {"A": {"session": _harder(s, 2), "label": "file A"},
              "B": {"session": _harder(s, 3), "label": "file B"}, "C": None}
    ans = _open(app, client, _session_file(new, theirs))
    side = ans.get("sideUpdate") or {}
    assert set(side) <= {ids.STORE_PENDING, ids.ALERT_ERROR, ids.UPLOAD_SESSION}, sorted(side)
    assert side[ids.UPLOAD_SESSION]["contents"] is None      # emptied: the same file again
    pending = side[ids.STORE_PENDING]["data"]
    assert proposal.is_waiting(pending) and pending["confirm"] == "session file day1.json"
    assert pending["session"] == new
    assert ans["response"][ids.STORE_RESTORED]["data"]["ok"] is True
    assert "apply it in the dialog" in ans["response"][ids.SESSION_NOTE]["children"]
    # the dialog: the proposed setup, its verdict on the file's options, what the slots get
    text, rows = proposal.dialog_children(pending, s, dict(sess.DEFAULT_OPTIONS), pins)
    flat = json.dumps([t.to_plotly_json() if hasattr(t, "to_plotly_json") else t
                       for t in text], default=lambda o: o.to_plotly_json())
    assert "Apply session file day1.json?" in flat and sess.label_of(new) in flat
    assert "baseline B fills the empty slot" in flat and "baseline A not used" in flat, flat
    assert "FL:" in json.dumps(rows, default=lambda o: o.to_plotly_json())
    # Apply, slot none: A stays mine, B comes from the file, C stays empty
    ans = _confirm(app, client, pending, "none", s, pins)
    side = ans["sideUpdate"]
    got = side[ids.STORE_BASELINES]["data"]
    assert got["A"] == mine and got["B"]["session"] == theirs["B"]["session"] and got["C"] is None
    assert side[ids.STORE_SETUP]["data"] == new
    assert side[ids.SHEET_NOTES]["value"] == "from the file"
    assert side[ids.INPUT_ROAD_SPEED]["value"] == 150.0
    assert "Restored session file" in side[ids.SESSION_NOTE]["children"]
    assert ans["response"][ids.PROPOSAL_PANEL]["style"] == proposal.HIDDEN
    # Apply, slot C: the setup on screen is kept in C
    got = _confirm(app, client, pending, "C", s, pins)["sideUpdate"][ids.STORE_BASELINES]["data"]
    assert got["A"] == mine and got["C"]["session"] == s
    assert "before session file day1.json" in got["C"]["label"]


def test_a_malformed_session_file_names_itself_and_proposes_nothing(app, client):
    import base64
    from dampviz.dashboard import ids
    url = "data:application/json;base64," + base64.b64encode(b'{"format": "x"}').decode()
    ans = _open(app, client, url, "broken.json")
    side = ans.get("sideUpdate") or {}
    assert ids.STORE_PENDING not in side
    assert "broken.json: not a dampviz session" in json.dumps(side[ids.ALERT_ERROR])
    assert ans["response"][ids.STORE_RESTORED]["data"]["ok"] is False


def test_file_pins_keep_every_pinned_slot():
    a, b, c = ({"session": {"k": i}, "label": str(i)} for i in range(3))
    out, taken, left = proposal.file_pins({"A": a, "B": None, "C": None},
                                             {"A": b, "B": None, "C": c})
    assert out == {"A": a, "B": None, "C": c} and taken == ["C"] and left == ["A"]
    assert proposal.file_pins(None, None) == ({"A": None, "B": None, "C": None}, [], [])
    assert "no baselines" in proposal.file_pins_text({}, {})


def test_a_forged_session_proposal_is_checked_again_on_apply(app, client, s):
    """The checked state rides through the browser: Apply checks it again (a forged one is
    named in alert-error and nothing is set, never a 500)."""
    from dampviz.dashboard import ids
    for bad in ("not a state", {"format": "dampviz-session", "version": 1, "session": "x"},
                {"format": "dampviz-session", "version": 1, "session": s, "notes": "n" * 10**6}):
        pending = dict(proposal.proposed(s, "session file forged.json"), restore=bad)
        ans = _confirm(app, client, pending, "none", s, {"A": None, "B": None, "C": None})
        side = ans.get("sideUpdate") or {}
        assert ids.STORE_SETUP not in side and ids.STORE_BASELINES not in side, sorted(side)
        assert json.dumps(side.get(ids.ALERT_ERROR, "")).count("forged.json") or \
            side.get(ids.ALERT_ERROR), side
