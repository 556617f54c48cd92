"""The next click's prefetch (dampviz/dashboard/prefetch.py): the next setup the way the last move
went, the whole answer ready and equal to a fresh one, forged hints starting nothing; before the
first move, one click either way on every axle slider."""

import numpy as np
import pytest

import dampviz as dv
from dampviz.dashboard import services
from dampviz.dashboard import session as sess

from conftest import callback_request, strip_request
from dashboard_fixtures import app, client, s, gate  # noqa: F401 (fixtures)


def _post_frf(app, client, gate):
    """Post the FRF view's request with ``gate``; its response (a prefetch starts once it is
    closed, as when the server has sent it)."""
    body = callback_request(app, "graph-frf.figure", values={("gate-frf", "data"): gate},
                            changed=["gate-frf.data"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    r.close()                               # the answer sent (a prefetch starts then)
    return r.get_json()["response"]


@pytest.mark.parametrize("hint", [None, [], {"target": "front"}, {"target": "front",
                         "adjuster": "ls_bump", "step": 2}, {"target": "front", "adjuster":
                         "ls_bump", "step": True}, {"target": "nose", "adjuster": "ls_bump",
                         "step": 1}, {"target": "front", "adjuster": "knee", "step": 1},
                         {"target": "front", "adjuster": "ls_bump", "step": 1, "x": 0},
                         {"target": "front", "adjuster": "ls_bump", "step": 1, "back": True},
                         {"target": "front", "adjuster": "ls_bump", "step": 1, "back": False}])
def test_a_forged_hint_starts_nothing(app, hint):
    """A malformed hint, and a move back ("back": true, two clicks compared: both answered
    already), prefetch nothing; nor does an answer without a hint while the ring is off."""
    from dampviz.dashboard import prefetch
    from dampviz.dashboard.views.strip import STRIP
    s = sess.default_session()
    assert services.next_setup(s, hint) is None
    values, _ = strip_request(app)
    g = dict(values[("gate-optimise", "data")], setup=s)
    g["strip"] = g["strip"][:-2] + [hint, g["strip"][-1]]
    view = next(v for v in app.dampviz.views if v.name == "frf")
    assert prefetch.next_args(STRIP, [g, ["heave"], "log"]) is None
    assert prefetch.after_answer(view, STRIP, [g, ["heave"], "log"], []) is False


def test_prefetch_puts_the_next_lap_in_the_memo(app, client):
    """After a move's answer on the FRF tab, the next click's lap is simulated (the strip's
    shares need it) and is the lap a move there would simulate."""
    from dampviz.dashboard import memo, prefetch
    s = sess.default_session()
    hint = {"target": "rear", "adjuster": "hs_bump", "step": 1}
    nxt = services.next_setup(s, hint)
    assert prefetch.wait(120.0)             # an earlier test's prefetch would refuse this one's
    memo.clear_all()
    values, _ = strip_request(app)
    assert prefetch.wait(120.0)
    g = dict(values[("gate-optimise", "data")])
    g["strip"] = g["strip"][:-2] + [hint, g["strip"][-1]]
    body = callback_request(app, "graph-frf.figure", values={("gate-frf", "data"): g},
                            changed=["gate-frf.data"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    r.close()                               # the answer sent: the prefetch starts now
    assert prefetch.wait(120.0) and services._lap_of.has(nxt)
    np.testing.assert_array_equal(services.lap_velocity(nxt)[0].position_m.to_numpy(),
                                  dv.simulate_lap(nxt).position_m.to_numpy())


def test_a_views_answer_prefetches_that_view_for_the_next_click(app, client):
    """After answering a move on the rig tab, the prefetch computes the rig's time-domain
    table for one more click the same way too (not only the lap): that move finds it."""
    from dampviz.dashboard import memo, prefetch
    s = sess.default_session()
    hint = {"target": "front", "adjuster": "ls_rebound", "step": 1}
    nxt = services.next_setup(s, hint)
    assert prefetch.wait(120.0)
    memo.clear_all()
    values, _ = strip_request(app)
    assert prefetch.wait(120.0)
    g = dict(values[("gate-optimise", "data")])
    g["strip"] = g["strip"][:-2] + [hint, g["strip"][-1]]
    body = callback_request(app, "graph-rig.figure", values={("gate-rig", "data"): g},
                            changed=["gate-rig.data"])
    r = client.post("/_dash-update-component", json=body)
    assert r.status_code == 200
    assert not services.rig_time.has(nxt, "heave")
    r.close()                               # the answer sent: the prefetch starts now
    assert prefetch.wait(120.0) and services.rig_time.has(nxt, "heave")
    assert services.rig_time(nxt, "heave")[0].cpl_front_n == pytest.approx(
        dv.seven_post_cpl(nxt.vehicle, setup=nxt, mode="heave", method="time").cpl_front_n,
        rel=1e-12)


def test_the_next_clicks_whole_answer_is_ready_and_equals_a_fresh_one(app, client, monkeypatch):
    """The prefetch keeps the open view's whole answer for one more click the same way: the
    move that asks for it runs no view code; the answer is the one computed afresh (all
    memos cleared), and a move back is answered from the memo too."""
    from dampviz.dashboard import memo, prefetch
    s = sess.default_session()
    hint = {"target": "rear", "adjuster": "hs_rebound", "step": -1}
    nxt = services.next_setup(s, hint)
    assert prefetch.wait(120.0)             # an earlier test's prefetch would refuse this one's
    memo.clear_all()
    answers = memo.registry()["answer:frf"]
    values, _ = strip_request(app)
    assert prefetch.wait(120.0)
    g = dict(values[("gate-optimise", "data")])
    g["strip"] = g["strip"][:-2] + [hint, g["strip"][-1]]

    def post(gate):
        return _post_frf(app, client, gate)
    first = post(g)
    assert prefetch.wait(120.0)             # the prefetch this answer started, done
    assert len(answers) == 2
    calls = []
    real_frf = services.frf
    monkeypatch.setattr(services, "frf", lambda *a, **k: calls.append(a) or real_frf(*a, **k))
    # what the browser sends next (its own hint left out here: no prefetch races the counts)
    g_next = dict(g, setup=sess.with_setups(s, clicks=nxt),
                  strip=g["strip"][:-2] + [None, g["strip"][-1]])
    ready = post(g_next)
    assert calls == []                                   # answered from the prefetched memo
    assert "graph-frf" in ready and "summary-strip" in ready
    back = dict(g, strip=g_next["strip"])
    assert post(back) == first and calls == []           # the move back: from the memo too
    memo.clear_all()
    assert post(g_next) == ready and len(calls) == 1     # computed afresh: the same answer


def test_the_prefetched_session_is_the_one_the_browser_sends():
    """The browser's slider reaction edits the click in a copy of the session; the prefetch
    builds it through the core: both must have the same fingerprint, or the memo would miss."""
    import copy
    s = sess.default_session()
    browser = copy.deepcopy(s)
    for k in ("FL", "FR"):
        browser["clicks"]["corners"][k]["clicks"]["ls_bump"] += 1
    nxt = services.next_setup(s, {"target": "front", "adjuster": "ls_bump", "step": 1})
    assert sess.fingerprint(sess.with_setups(s, clicks=nxt)) == sess.fingerprint(browser)


def test_a_forked_child_does_not_wait_for_a_thread_it_does_not_have():
    """A Dash background job forks the server: a memo computation in flight in another thread
    at that moment must not leave the child waiting forever for it."""
    import os
    import threading as th

    from dampviz.dashboard.memo import Memo
    memo = Memo("t", 2 ** 20)
    started, release = th.Event(), th.Event()

    def slow():
        started.set()
        release.wait(30)
        return "parent"
    t = th.Thread(target=memo.get, args=("k", slow))
    t.start()
    started.wait(10)
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:                                            # the child: compute it itself
        try:
            os.write(w, memo.get("k", lambda: "child").encode())
        finally:
            os._exit(0)
    os.close(w)
    import select
    ready, _, _ = select.select([r], [], [], 20.0)
    got = os.read(r, 100).decode() if ready else "child hung"
    if not ready:
        os.kill(pid, 9)
    os.waitpid(pid, 0)
    release.set()
    t.join(30)
    assert got == "child" and memo.get("k", lambda: "again") == "parent"


def test_the_neighbours_are_one_click_either_way_on_every_axle_slider(app):
    """Before the first move (no hint) the ring is one click either way on each of the 8 axle
    sliders, both corners of the axle moved, nothing else changed; none once a move was made."""
    from dampviz.dashboard import prefetch
    from dampviz.dashboard.views.strip import STRIP
    s = sess.default_session()
    values, _ = strip_request(app)
    g = dict(values[("gate-optimise", "data")], setup=s)
    assert STRIP.hint(g) is None
    ring = prefetch.neighbour_args(STRIP, [g, ["heave"], "log"])
    base = services.setup_of(s)
    seen = set()
    for args in ring:
        new = services.setup_of(args[0]["setup"])
        diff = {(c, a): new.corner(c).clicks[a] - base.corner(c).clicks[a]
                for c in dv.CORNERS for a in dv.ADJUSTERS
                if new.corner(c).clicks[a] != base.corner(c).clicks[a]}
        (c1, a1), (c2, a2) = sorted(diff)
        assert a1 == a2 and {c1, c2} in ({"FL", "FR"}, {"RL", "RR"})
        step = diff[(c1, a1)]
        assert step in (1, -1) and diff[(c2, a2)] == step
        seen.add(("front" if c1[0] == "F" else "rear", a1, step))
        assert args[1:] == [["heave"], "log"]
    ends = {(h["target"], h["adjuster"], h["step"]) for h in prefetch.NEIGHBOUR_HINTS
            if services.next_setup(s, h) is None}           # a slider at the end of its range
    assert seen == {(h["target"], h["adjuster"], h["step"])
                    for h in prefetch.NEIGHBOUR_HINTS} - ends
    assert len(ring) == 16 - len(ends)
    g_moved = dict(g, strip=g["strip"][:-2] + [{"target": "front", "adjuster": "ls_bump",
                                                "step": 1}, g["strip"][-1]])
    assert prefetch.neighbour_args(STRIP, [g_moved, ["heave"], "log"]) == []


def test_before_the_first_move_the_neighbours_answers_are_ready(app, client, monkeypatch):
    """An answer without a hint prefetches the open view's answers one click either way (here
    two of the ring): the first click on that slider runs no view code and gets the answer
    computed afresh; with DAMPVIZ_PREFETCH_NEIGHBOURS=0 nothing is prefetched."""
    from dampviz.dashboard import memo, prefetch
    s = sess.default_session()
    two = ({"target": "front", "adjuster": "ls_bump", "step": 1},
           {"target": "front", "adjuster": "ls_bump", "step": -1})
    monkeypatch.setattr(prefetch, "NEIGHBOUR_HINTS", two)
    assert prefetch.wait(120.0)
    memo.clear_all()
    values, _ = strip_request(app)
    assert prefetch.wait(120.0)
    g = dict(values[("gate-optimise", "data")])
    assert g["strip"][-2] is None                        # no move made yet: no hint
    answers = memo.registry()["answer:frf"]

    def post(gate):
        return _post_frf(app, client, gate)
    monkeypatch.setenv("DAMPVIZ_PREFETCH_NEIGHBOURS", "0")
    post(g)
    assert prefetch.wait(120.0) and len(answers) == 1    # switched off: nothing more
    memo.clear_all()
    monkeypatch.setenv("DAMPVIZ_PREFETCH_NEIGHBOURS", "1")
    post(g)
    assert prefetch.wait(120.0) and len(answers) == 3    # the answer and its two neighbours
    calls = []
    real_frf = services.frf
    monkeypatch.setattr(services, "frf", lambda *a, **k: calls.append(a) or real_frf(*a, **k))
    up = services.next_setup(s, two[0])
    g_up = dict(g, setup=sess.with_setups(s, clicks=up),
                strip=g["strip"][:-2] + [two[0], g["strip"][-1]])
    monkeypatch.setenv("DAMPVIZ_PREFETCH_NEIGHBOURS", "0")
    monkeypatch.setattr(prefetch, "next_args", lambda join, args: None)   # no further guess
    ready = post(g_up)
    assert calls == [] and "graph-frf" in ready          # the first click: from the memo
    memo.clear_all()
    assert post(g_up) == ready and len(calls) == 1       # computed afresh: the same answer


def test_a_request_stops_the_ring_before_its_next_answer():
    """request_started() drops what the prefetch still has to do (the answer it computes now
    finishes): the engineer's request never waits behind a ring of guesses."""
    from dampviz.dashboard import prefetch
    assert prefetch.wait(120.0)
    with prefetch._LOCK:
        prefetch._STATE["queue"] = [("view", "join", [], [], "key")] * 3
    prefetch.request_started()
    assert prefetch._STATE["queue"] == [] and not prefetch.busy()
