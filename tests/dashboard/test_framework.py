"""The dashboard's framework (dampviz/dashboard/framework.py): a View per tab, installed with
the parts and the reactions in one call that refuses what would fail silently."""

from __future__ import annotations

import dash
import pytest
from dash import ClientsideFunction, Input, Output, dcc, html

import dampviz.dashboard as dashboard
from dampviz.dashboard import framework, ids, memo
from dampviz.dashboard.framework import View
from dampviz.dashboard.views.strip import STRIP

from conftest import callback_request, strip_request


def _toy_layout():
    return dcc.Tab(label="Toy", value="tab-toy", id="tab-toy", className="tab",
                   children=[html.Div(id="toy-out")])


def _toy_compute(gate, scale):
    return f"{gate.units}: {len(gate.baselines)} pins, scale {scale}"


#: a whole view, as a module in views/ would declare it
TOY = View("toy", "tab-toy", _toy_layout, outputs=[Output("toy-out", "children")],
           inputs=[Input("toy-scale", "value")], compute=_toy_compute)


class _Part:
    """A part with a callback (and nothing else)."""

    def __init__(self, fn):
        self.register = fn


def test_a_view_is_one_declaration_and_one_line_in_the_list(monkeypatch):
    """Adding TOY to VIEWS is all it takes: its tab, its gate, its one server callback with the
    strip joined, its answer memo and its place in the gates' router."""
    monkeypatch.setattr(dashboard, "VIEWS", dashboard.VIEWS + (TOY,))
    app = dashboard.create_app(warm=False)
    assert app.dampviz.views[-1] is TOY and TOY.gate == "gate-toy"
    layout = app.layout()
    found = {c.id for _p, c in layout._traverse_with_paths() if isinstance(getattr(c, "id", None), str)}
    assert {"tab-toy", "gate-toy", "toy-out"} <= found
    # the one answer callback (every view's) answers the toy, with the strip joined, on the
    # toy's kick and its own Input, its gate and sent store among the States
    answer = [c for c in app._callback_list if not c.get("clientside_function")
              and any(i["id"] == ids.KICK for i in c["inputs"])]
    assert len(answer) == 1
    cb = answer[0]
    # its text outputs answered, not declared: the relay writes them after the paint
    assert {"toy-out.children", f"{ids.SUMMARY_STRIP}.children"} <= app.dampviz.relayed
    assert "toy-out" not in cb["output"] and ids.SUMMARY_STRIP not in cb["output"]
    assert {ids.KICK, "toy-scale"} <= {i["id"] for i in cb["inputs"]}
    assert cb["inputs"][0]["id"].startswith('{"adjuster"')        # the click sliders
    assert {"gate-toy", ids.SENT} <= {s["id"] for s in cb["state"]}
    assert not any(c is not cb and not c.get("clientside_function")
                   and "toy-out" in c["output"] for c in app._callback_list)
    router = next(r for r in app.dampviz.reactions
                  if any(o.component_id == "gate-toy" for o in r["outputs"]))
    assert router["js"].function_name == "router"
    assert app.dampviz.reactions.client_data()["consts"]["gates"][-1] == ["tab-toy", 0, "toy"]
    assert found >= {ids.STORE_CLIENT}            # the constants the browser's functions read
    # ... and the layout Dash validates the callbacks against (the renderer refuses a callback
    # whose State is missing there)
    checked = {c.id for _p, c in app.validation_layout._traverse_with_paths()
               if isinstance(getattr(c, "id", None), str)}
    assert ids.STORE_CLIENT in checked
    assert memo.registry()["answer:toy"] is TOY.answers
    # a request on its gate answers the view and the strip
    values, _ = strip_request(app)
    g = values[(ids.gate("optimise"), "data")]
    body = callback_request(app, "..toy-out.children", layout=layout,
                            values={("gate-toy", "data"): g, ("toy-scale", "value"): 3},
                            changed=["gate-toy.data"])
    r = app.server.test_client().post("/_dash-update-component", json=body)
    ans = r.get_json()["response"]
    assert ans["toy-out"]["children"] == "si: 0 pins, scale 3"
    assert "R front" in ans[ids.SUMMARY_STRIP]["children"]


def test_a_late_reaction_is_an_error():
    app = dashboard.create_app(warm=False)
    with pytest.raises(RuntimeError, match="after build"):
        app.dampviz.reactions.react(ClientsideFunction("dampviz", "hide"),
                                    [Output("x", "children")], [Input("y", "value")])


def test_a_gate_no_view_owns_is_an_error_at_start():
    def register(app, reactions):
        app.callback(Output("x", "children"), Input("gate-ghost", "data"))(lambda g: g)
    with pytest.raises(ValueError, match="gate-ghost is read by .* no view owns that gate"):
        framework.install(dash.Dash(__name__), [_Part(register)], [TOY], STRIP)

    def react(app, reactions):
        reactions.react(ClientsideFunction("dampviz", "hide"), [Output("y", "children")],
                        [Input("gate-nobody", "data")])
    with pytest.raises(ValueError, match="gate-nobody is read by a reaction"):
        framework.install(dash.Dash(__name__), [_Part(react)], [TOY], STRIP)


def test_views_must_be_views_with_their_own_name_and_tab():
    with pytest.raises(TypeError, match="every view must be a View"):
        framework.install(dash.Dash(__name__), [], [TOY, dashboard.views.frf], STRIP)
    twin = View("toy_twin", "tab-toy", _toy_layout, outputs=[Output("toy-out2", "children")],
                compute=_toy_compute)
    with pytest.raises(ValueError, match=r"two views with the tab \['tab-toy'\]"):
        framework.install(dash.Dash(__name__), [], [TOY, twin], STRIP)
    with pytest.raises(ValueError, match="memo 'answer:toy' is registered twice"):
        View("toy", "tab-other", _toy_layout, compute=_toy_compute)
    with pytest.raises(TypeError, match="inputs must be dash Inputs, then States"):
        View("toy_bad", "tab-bad", _toy_layout, compute=_toy_compute,
             inputs=[dash.State("a", "value"), Input("b", "value")])


def test_compute_must_answer_every_output():
    view = View("toy_short", "tab-short", _toy_layout,
                outputs=[Output("a", "children"), Output("b", "children")],
                compute=lambda gate: ("only one",))
    g = {"setup": {}, "baseline": None, "options": {}}
    with pytest.raises(ValueError, match="compute gave 1 values for 2 outputs"):
        view.answer(framework.Join(), [g], [[]])


def test_live_outputs_are_read_on_every_answer_and_never_memoised():
    """A view's ``live`` outputs (what other work fills in later, e.g. the road-seed band) sit
    after its own outputs, are read afresh on a memo hit, and never enter the answer memo."""
    held = {"n": 0}

    def live(gate, scale):
        held["n"] += 1
        return (f"live {held['n']}",)
    view = View("toy_live", "tab-live", _toy_layout, outputs=[Output("a", "children")],
                inputs=[Input("toy-scale", "value")], compute=lambda gate, scale: f"x{scale}",
                live_outputs=[Output("b", "children")], live=live)
    g = {"setup": {}, "baseline": None, "options": {}}
    join = framework.Join()
    first = view.with_live(view.answer(join, [g, 2], [[]]), [g, 2])
    again = view.with_live(view.answer(join, [g, 2], [[]]), [g, 2])      # the memo's answer
    assert first == ("x2", "live 1") and again == ("x2", "live 2")
    assert view.answer(join, [g, 2], [[]]) == ("x2",)
    with pytest.raises(TypeError, match="live_outputs and live go together"):
        View("toy_half", "tab-half", _toy_layout, compute=lambda gate: (),
             live_outputs=[Output("c", "children")])


def test_every_tab_is_a_view_with_its_own_gate():
    app = dashboard.create_app(warm=False)
    names = [v.name for v in app.dampviz.views]
    assert names == ["frf", "criterion", "rig", "curves", "hist", "spectrum", "laptime", "optimise",
                     "sheet", "zeta", "help"]          # issue 26: damping ratios, help
    kicked = [c for c in app._callback_list if not c.get("clientside_function")
              and any(i["id"] == ids.KICK for i in c["inputs"])]
    assert len(kicked) == 1                         # the answer callback, on the one kick
    for n in names:                                 # it reads each view's own gate (a State)
        assert [s["id"] for s in kicked[0]["state"]].count(ids.gate(n)) == 1
    assert all(f"answer:{n}" in memo.registry() for n in names)


def test_a_views_compute_runs_outside_a_callback():
    """A report or a test calls a view's compute with a Gate made from plain stores."""
    from dampviz.dashboard import session as sess
    from dampviz.dashboard.views import frf
    s, o = sess.default_session(), dict(sess.DEFAULT_OPTIONS)
    gate = framework.Gate.of(s, o, baselines=[("B", s, "same")], units="imperial")
    assert gate.baseline is s and gate.baselines[0][0] == "B" and gate.units == "imperial"
    fig, info = frf.VIEW.compute(gate, ["heave"], "log")
    assert "lbf·s/in" in info and any(t["name"].endswith("baseline B") for t in fig["data"])


def test_a_reaction_is_a_function_of_the_assets_not_a_string():
    with pytest.raises(TypeError, match="ClientsideFunction of assets"):
        framework.Reactions().react("function (a) { return a; }", [Output("x", "children")],
                                    [Input("y", "value")])


def test_no_javascript_in_python_strings():
    """Every clientside function is in assets/*.js, called through a ClientsideFunction: no
    callback of the app is a JS string, and no module of the package holds one."""
    import re
    from pathlib import Path
    app = dashboard.create_app(warm=False)
    inline = [cb["output"][:60] for cb in app._callback_list
              if cb.get("clientside_function") and not cb["clientside_function"].get("namespace")]
    assert inline == []
    names = {cb["clientside_function"]["function_name"] for cb in app._callback_list
             if cb.get("clientside_function")}
    assets = Path(dashboard.__file__).resolve().parents[2] / "assets"
    js = "".join(p.read_text() for p in assets.glob("*.js"))
    missing = sorted(n for n in names if not re.search(rf"\b(D\.)?{n}\s*[:=]\s*function", js))
    assert missing == []
    root = Path(dashboard.__file__).resolve().parents[1]
    found = [f"{p.relative_to(root)}:{i}" for p in root.rglob("*.py")
             for i, line in enumerate(p.read_text().splitlines(), 1)
             if re.search(r"function\s*\([^)]*\)\s*\{", line)]
    assert found == []


def test_an_output_the_browser_already_shows_is_not_sent_again(app, client):
    """An answer carries the digests of its outputs in the sent store (one for the page, every
    view's and the strip's); asked again with that store as the browser then holds it, the
    unchanged outputs are answered no_update (not sent, not re-rendered), and a changed one is
    sent with its new digest. Outputs that other callbacks also write (the R map, the band
    line) are always sent."""
    import json
    from conftest import strip_request

    values, _ = strip_request(app)
    g = dict(values[("gate-optimise", "data")])

    def ask(gate, sent, view="rig", out="graph-rig.figure"):
        body = callback_request(app, out, values={(ids.gate(view), "data"): gate,
                                                  (ids.SENT, "data"): sent},
                                changed=[f"{ids.gate(view)}.data"])
        r = client.post("/_dash-update-component", json=body)
        assert r.status_code == 200
        return json.loads(r.data)["response"]

    first = ask(g, {})
    assert {"graph-rig", "graph-rig-sweep", ids.SUMMARY_STRIP, ids.SENT} <= set(first)
    sent = first[ids.SENT]["data"]
    assert {"graph-rig.figure", "graph-rig-sweep.figure",
            f"{ids.RIG_TIME_OUT}.children", ids.SUMMARY_STRIP + ".children"} <= set(sent)
    again = ask(g, sent)
    assert not {"graph-rig", "graph-rig-sweep", ids.SUMMARY_STRIP, ids.SENT} & set(again)
    assert ids.SUMMARY_STRIP in ask(g, {k: v for k, v in sent.items()
                                        if not k.startswith(ids.SUMMARY_STRIP)})
    # the strip's digest serves every view's answer (the strip is the same component)
    body = callback_request(app, "graph-histogram.figure", changed=[f"{ids.gate('hist')}.data"],
                            values={(ids.gate("hist"), "data"): dict(
                                g, view=_hist_view_values(app)),
                                    (ids.SENT, "data"): sent})
    hist_answer = json.loads(client.post("/_dash-update-component", json=body).data)["response"]
    assert "graph-histogram" in hist_answer and ids.SUMMARY_STRIP not in hist_answer
    # another setup: the figure and the info change, and their digests with them
    from dashboard_fixtures import with_clicks
    was = g["setup"]["clicks"]["corners"]["FL"]["clicks"]["ls_bump"]
    s2 = with_clicks(g["setup"], "front", "ls_bump", was + 1)
    moved = ask({**g, "setup": s2}, sent)
    assert "graph-rig" in moved and moved[ids.SENT]["data"] != sent
    # a browser that shows something else (a reload: an empty store) gets everything
    assert "graph-rig" in ask(g, None)
    # a view whose outputs all change with every move keeps no digests (the store's write
    # would cost): its answer sends its figure and leaves the store as it is
    frf = next(v for v in app.dampviz.views if v.name == "frf")
    frf_answer = ask(g, sent, "frf", "graph-frf.figure")
    assert frf.skippable == [] and "graph-frf" in frf_answer and ids.SENT not in frf_answer
    # what other callbacks write too is never skipped
    hist = next(v for v in app.dampviz.views if v.name == "hist")
    keys = hist.output_keys()
    assert "hist-band.children" not in [keys[i] for i in hist.skippable]
    assert "graph-histogram.figure" in [keys[i] for i in hist.skippable]


def _hist_view_values(app):
    """The histogram view's gate choices as the layout holds them."""
    from conftest import layout_values
    from dampviz.dashboard.histchoices import view_inputs
    comps = layout_values(app.layout())
    return [getattr(comps.get(i.component_id), i.component_property, None) for i in view_inputs()]


def test_after_paint_moves_what_is_not_a_figure_into_the_relay():
    from dash import ALL, no_update

    outs = [Output("g", "figure"), Output("t", "children"),
            Output({"type": "r", "k": ALL}, "children", allow_duplicate=True),
            Output(ids.SENT, "data"), Output(ids.RELAY_MOVE, "pending")]
    listed = [{"id": "g", "property": "figure"}, {"id": "t", "property": "children"},
              [{"id": {"type": "r", "k": "a"}, "property": "children@9f"},
               {"id": {"type": "r", "k": "b"}, "property": "children@9f"}],
              {"id": ids.SENT, "property": "data"}, {"id": ids.RELAY_MOVE, "property": "pending"}]
    move = {"session": {"mode": "clicks"}, "move": None}
    got = framework.after_paint([{"data": []}, "text", ["A", no_update], {"d": 1}, dict(move)],
                                outs, listed, (0, 1, 2), 4)
    assert got[0] == {"data": []} and got[3] == {"d": 1}        # the figure and sent: at once
    assert got[1] is no_update and got[2] == [no_update, no_update]
    assert got[4] == {**move, "later": [["t", "children", "text"],
                                        [{"type": "r", "k": "a"}, "children", "A"]]}
    # no move: the relay carries the text alone
    got = framework.after_paint([{"data": []}, "text", [no_update, no_update], {}, no_update],
                                outs, listed, (0, 1, 2), 4)
    assert got[4] == {"later": [["t", "children", "text"]]}
    # an answer that redraws no figure (its graph unchanged) is sent as it is
    same = [no_update, "text", ["A", no_update], {"d": 1}, no_update]
    assert framework.after_paint(list(same), outs, listed, (0, 1, 2), 4) == same


def test_the_answer_callback_declares_no_pattern_output_and_lists_them_by_state():
    """The slider readouts (pattern outputs) are written by the relay, not declared: the
    renderer re-adds a superseded request of a callback whose pattern outputs match another
    number of components than it declares, so its older answer could land after a newer one.
    A State on each pattern lists the components it matches."""
    app = dashboard.create_app(warm=False)
    cb = next(c for c in app._callback_list if "graph-frf.figure" in c["output"])
    assert "{" not in cb["output"] and "click-readout" not in cb["output"]
    listed = [s["id"] for s in cb["state"] if s["id"].startswith("{")]
    assert any('"click-readout"' in i and '"axle"' in i for i in listed)
    assert any('"click-readout"' in i and '"corner"' in i for i in listed)


def test_after_paint_always_moves_the_undeclared_outputs_and_says_now_without_a_figure():
    from dash import ALL, no_update

    outs = [Output("g", "figure"), Output("t", "children"),
            Output({"type": "r", "k": ALL}, "children"), Output(ids.RELAY_MOVE, "pending")]
    listed = [{"id": "g", "property": "figure"}, {"id": "t", "property": "children"},
              [{"id": {"type": "r", "k": "a"}, "property": "children"}],
              {"id": ids.RELAY_MOVE, "property": "pending"}]
    got = framework.after_paint([no_update, "text", ["A"], no_update], outs, listed,
                                (0, 1, 2), 3, always={2})
    assert got[1] == "text"                      # no figure redrawn: declared text at once
    assert got[3] == {"later": [[{"type": "r", "k": "a"}, "children", "A"]], "now": True}
    got = framework.after_paint([{"data": []}, "text", ["A"], no_update], outs, listed,
                                (0, 1, 2), 3, always={2})
    assert got[3] == {"later": [["t", "children", "text"],
                                [{"type": "r", "k": "a"}, "children", "A"]]}
