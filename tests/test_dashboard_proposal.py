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
