"""The kernels loaded in the background (dampviz/dashboard/warmup.py): the server answers while
they load, every view says "preparing" meanwhile (and keeps nothing), the page polls only while
preparing, and the views draw once the kernels are ready."""

from __future__ import annotations

import threading

import pytest
from dash.exceptions import PreventUpdate

from dampviz.dashboard import create_app, ids, memo, warmup

from conftest import callback_request, layout_values, strip_request


@pytest.fixture()
def fresh(monkeypatch):
    """warmup's state as in a process that has not warmed up yet."""
    monkeypatch.setattr(warmup, "_READY", threading.Event())
    monkeypatch.setattr(warmup, "_STATE", {"thread": None, "error": None})


def test_the_warm_up_runs_in_the_background_and_says_so(fresh):
    go, said = threading.Event(), []
    warmup.start(lambda: go.wait(30), say=said.append)
    assert not warmup.ready()                       # start returned while the warm-up waits
    assert "in the background" in said[0] and "preparing" in said[0]
    go.set()
    assert warmup.wait(30) and warmup.ready()
    warmup._STATE["thread"].join(30)
    assert said[-1].startswith("numeric kernels ready in ")
    warmup.start(lambda: said.append("again"), say=said.append)
    assert "again" not in said                      # once per process


def test_a_failed_warm_up_is_reported_and_the_views_compute(fresh):
    said = []

    def broken():
        raise RuntimeError("no compiler")
    warmup.start(broken, say=said.append)
    assert warmup.wait(30)
    warmup._STATE["thread"].join(30)
    assert "failed (RuntimeError: no compiler)" in said[-1]


def test_views_say_preparing_until_the_kernels_are_ready(fresh):
    app = create_app(warm=False)                    # marks them ready: take that back
    warmup._READY.clear()
    client = app.server.test_client()
    values, _ = strip_request(app)
    g = values[(ids.gate("optimise"), "data")]
    memo.clear_all()
    answers = memo.registry()["answer:frf"]

    def post():
        body = callback_request(app, "graph-frf.figure", values={("gate-frf", "data"): g},
                                changed=["gate-frf.data"])
        r = client.post("/_dash-update-component", json=body)
        assert r.status_code == 200
        return r.get_json()["response"]
    early = post()
    note = early["graph-frf"]["figure"]["layout"]["annotations"][0]["text"]
    assert note == warmup.PREPARING and note.startswith("preparing")
    assert early[ids.SUMMARY_STRIP]["children"] == warmup.PREPARING
    assert len(answers) == 0                        # nothing kept of a "preparing" answer
    # a page loaded now polls for the flag; the poll answers nothing yet
    comps = layout_values(app.layout())
    assert comps[ids.STORE_KERNELS].data is False and comps[ids.KERNELS_POLL].disabled is False
    poll = next(cb for cb in app._callback_list if cb["output"].startswith(
        f"..{ids.STORE_KERNELS}.data"))
    fn = app.callback_map[poll["output"]]["callback"]
    with pytest.raises(PreventUpdate):
        fn.__wrapped__(1)
    warmup.mark_ready()
    assert fn.__wrapped__(2) == (True, True)         # flag set, poll stopped
    late = post()
    assert late["graph-frf"]["figure"]["data"] and len(answers) == 1
    comps = layout_values(app.layout())
    assert comps[ids.STORE_KERNELS].data is True and comps[ids.KERNELS_POLL].disabled is True
    # the flag is an input of the gates' router: its change draws the open view
    router = next(r for r in app.dampviz.reactions if r["js"].function_name == "router")
    assert (ids.STORE_KERNELS, "data") in [(i.component_id, i.component_property)
                                           for i in router["inputs"]]


def test_a_forked_child_never_waits_for_a_warm_up_it_does_not_have(fresh):
    import os
    go = threading.Event()
    warmup.start(lambda: go.wait(30), say=lambda _m: None)
    assert not warmup.ready()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:                                    # the child: no warm-up thread here
        os.write(w, b"1" if warmup.ready() else b"0")
        os._exit(0)
    os.waitpid(pid, 0)
    assert os.read(r, 1) == b"1"
    go.set()
    assert warmup.wait(30)


def test_the_kernel_buttons_follow_the_flag_in_the_browser():
    app = create_app(warm=False)
    cb = next(c for c in app._callback_list
              if (c.get("clientside_function") or {}).get("function_name") == "whilePreparing")
    outs = [o.split("@")[0] for o in cb["output"].strip(".").split("...")]
    assert [o.rsplit(".", 1) for o in outs] == [[b, "disabled"] for b in warmup.KERNEL_BUTTONS]
    assert [i["id"] for i in cb["inputs"]] == [ids.STORE_KERNELS]
    assert cb["prevent_initial_call"] is False or cb["prevent_initial_call"] == "initial_duplicate"
    # every button named is on the page
    comps = layout_values(app.layout())
    assert all(b in comps for b in warmup.KERNEL_BUTTONS)


def test_the_rig_click_steps_refuse_while_preparing(fresh):
    from dampviz.errors import DampvizError
    with pytest.raises(DampvizError, match="CPL per click: preparing"):
        warmup.refuse("CPL per click")
    warmup.mark_ready()
    warmup.refuse("CPL per click")                  # ready: nothing raised

