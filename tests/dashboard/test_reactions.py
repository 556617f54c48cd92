"""The browser's reactions composed into one clientside callback (dampviz/dashboard/reactions.py).

The composed JavaScript is run in Node.js (Debian's ``nodejs``, installed by scripts/test.sh)
with a mock ``dash_clientside``: which reaction runs on which trigger, how a value one reaction
writes reaches the next, and the callback context each reaction sees.
"""

from __future__ import annotations

import json

import dash
import pytest
from dash import ALL, ClientsideFunction, Input, Output, State

from dampviz.dashboard import create_app, ids, reactions

from clientside import need_node, run


#: every output of the toys, listened to by a server callback of the toy app (so declared)
TOY_HEARD = (("out", "children"), ("out-ctx", "children"), ("out2", "children"),
             ("p-id", "children"), ("p-n", "children"), ("p-vals", "children"),
             ("x", "children"), ("y", "children"), ("note", "children"))


def _composed(rx, heard=TOY_HEARD, written=(("s", "data"),)):
    """(function, outputs, inputs, states, kwargs) of the one clientside callback
    Reactions.build makes (the states end with the client store), in an app where a server
    callback listens to ``heard`` ((id, property) pairs): an output nobody listens to is
    written with set_props instead of being declared; and where another server callback
    also writes ``written`` (as the session store is, by a restore): a reaction's input that
    only reactions write is a State of the composed callback."""
    got = []
    app = dash.Dash(__name__)
    if heard:
        app.callback(Output("sink", "children"), [Input(i, p) for i, p in heard])(
            lambda *a: None)
    if written:
        app.callback([Output(i, p, allow_duplicate=True) for i, p in written],
                     Input("restore", "n_clicks"), prevent_initial_call=True)(
            lambda *a: [None] * len(written))
    app.clientside_callback = lambda js, *deps, **kw: got.append((js, *deps, kw))
    rx.build(app)
    assert len(got) == 1
    js, outputs, ins, sts, kw = got[0]
    assert (js.namespace, js.function_name) == ("dampviz", "composed")
    assert (sts[-1].component_id, sts[-1].component_property) == (ids.STORE_CLIENT, "data")
    rx.n_args = len(ins) + len(sts) - 1
    return js, outputs, ins, sts[:-1], kw


#: the toys' reactions, as an assets/*.js file would define them (namespace "test")
TOYS = """
window.dash_clientside.test = {
    A: function (a, s) { return {n: a, was: s ? s.n : null}; },
    B: function (s) {
        var c = window.dash_clientside.callback_context;
        return ['got ' + (s ? s.n : 'none'), c.triggered.map(function (t) {
            return t.prop_id; }).join(',')]; },
    C: function (c) { return 'c=' + c + (this.SUFFIX || ''); },
    D: function (vals) {
        var c = window.dash_clientside.callback_context;
        return [c.triggered_id.i, c.inputs_list[0].length, vals.join('+')]; },
    X: function (a) { return 'x' + a; },
    Y: function (b) { return 'y' + b; },
    note: function (g, steps) { return g + '/' + steps; },
    gate: function (s) { return 'g' + s; }
};
"""


def toy(name):
    return ClientsideFunction("test", name)


def _run(rx, args, triggered, inputs_list, states_list=(), extra=TOYS):
    """Call the composed function (assets/dampviz.js) in Node with a mock dash_clientside and
    ``rx``'s client store as the last argument (the arguments not given are None);
    no_update -> "NU"."""
    args = list(args) + [None] * (rx.n_args - len(args))
    body = f"""
    window.dash_clientside.callback_context = {{triggered: {json.dumps(triggered)},
        inputs_list: {json.dumps(list(inputs_list))}, states_list: {json.dumps(list(states_list))},
        inputs: {{}}, states: {{}}, outputs_list: []}};
    var side = [];
    window.dash_clientside.set_props = function (id, props) {{ side.push([id, props]); }};
    var res;
    try {{
        res = window.dash_clientside.dampviz.composed.apply(null,
            {json.dumps(args + [rx.client_data()])});
    }} catch (e) {{
        if (e !== window.dash_clientside.PreventUpdate) {{ throw e; }}
        res = "PreventUpdate";
    }}
    var ctxBack = window.dash_clientside.callback_context.triggered !== undefined;
    out({{out: res, ctxBack: ctxBack, side: side}});
    """
    return run(body, extra=extra)


def _toy():
    rx = reactions.Reactions()
    # A: the typed value into the store (no first call); B: the store into a text, and the
    # context B sees; C: another input, no first call, reading a constant; D: a pattern input
    rx.react(toy("A"), [Output("s", "data")], [Input("a", "value")], [State("s", "data")],
             initial=False)
    rx.react(toy("B"), [Output("out", "children"), Output("out-ctx", "children")],
             [Input("s", "data")])
    rx.react(toy("C"), [Output("out2", "children")], [Input("c", "value")], initial=False)
    rx.react(toy("D"), [Output("p-id", "children"), Output("p-n", "children"),
                        Output("p-vals", "children")],
             [Input({"type": "k", "i": ALL}, "value")], initial=False)
    rx.const("SUFFIX", "!")
    return rx


def test_one_callback_with_the_union_of_inputs():
    js, outputs, ins, sts, kw = _composed(_toy())
    assert [(o.component_id, o.component_property) for o in outputs] == [
        ("s", "data"), ("out", "children"), ("out-ctx", "children"), ("out2", "children"),
        ("p-id", "children"), ("p-n", "children"), ("p-vals", "children")]
    # s.data is an input of B, so an Input of the composed callback (not a State of A's)
    assert [(i.component_id, i.component_property) for i in ins][:3] == [
        ("a", "value"), ("s", "data"), ("c", "value")]
    # every other output's current value is a State (s.data is an Input already)
    assert [(x.component_id, x.component_property) for x in sts] == [
        (o.component_id, o.component_property) for o in outputs[1:]]
    assert kw["prevent_initial_call"] is False       # B asks for the page's first call


@need_node
def test_an_input_only_reactions_write_is_a_state_and_still_reaches_the_next_reaction():
    """s.data, which only A writes, is no Input of the composed callback (the renderer would
    only request the callback again on its own output, then drop the circular call), yet B,
    which reads it, still runs on A's new value within the call."""
    rx = _toy()
    _js, outputs, ins, sts, _kw = _composed(rx, written=())
    keys_in = [(i.component_id, i.component_property) for i in ins]
    keys_st = [(x.component_id, x.component_property) for x in sts]
    assert ("s", "data") not in keys_in and keys_st[0] == ("s", "data")
    assert keys_in[:2] == [("a", "value"), ("c", "value")]
    # the arguments: a, c, the pattern's values, then s and the other outputs' values
    lists = [TOY_LISTS[0], TOY_LISTS[2], TOY_LISTS[3], TOY_LISTS[1]]
    r = _run(rx, [5, 0, [3, 4], {"n": 1}], [{"prop_id": "a.value", "value": 5}], lists)
    assert r["out"] == [{"n": 5, "was": 1}, "got 5", "s.data", "NU", "NU", "NU", "NU"]


def test_the_composed_callback_hears_the_session_but_not_the_last_move_or_the_gates():
    """In the app: the session and the baselines, which server callbacks also write, are
    Inputs of the composed callback; the last move, the chosen baseline and the gates, which
    only reactions write, are not (nor does any server code set them with set_props)."""
    import pathlib
    import re
    app = create_app(warm=False)
    composed = [cb for cb in app._callback_list
                if (cb.get("clientside_function") or {}).get("function_name") == "composed"]
    heard = {f"{i['id']}.{i['property']}" for i in composed[0]["inputs"]}
    assert {ids.STORE_SETUP + ".data", ids.STORE_BASELINES + ".data"} <= heard
    only = {ids.STORE_LAST_MOVE, ids.STORE_BASELINE, ids.gate("hist"), ids.gate("rig"),
            ids.gate("optimise")}
    assert not {f"{i}.data" for i in only} & heard
    src = "\n".join(p.read_text() for p in pathlib.Path(reactions.__file__).parent.rglob("*.py"))
    targets = set(re.findall(r"set_props\(\s*([A-Za-z_.]+)", src))
    names = {n for n in dir(ids) if isinstance(getattr(ids, n), str)
             and getattr(ids, n) in only}
    assert names and not {f"ids.{n}" for n in names} & targets
    assert not any("gate" in t for t in targets)
    from dampviz.dashboard import persistence
    assert not only & set(persistence.OPTION_CONTROLS.values())


def test_an_output_belongs_to_one_reaction():
    rx = reactions.Reactions()
    rx.react(toy("X"), [Output("x", "children")], [Input("a", "value")])
    rx.react(toy("Y"), [Output("x", "children")], [Input("b", "value")])
    with pytest.raises(ValueError, match="two reactions"):
        rx.build(dash.Dash(__name__))


#: the toy's inputs as the renderer lists them (a=5, s={"n": 1}, c=0, the pattern's 3 and 4)
TOY_LISTS = [{"id": "a", "property": "value", "value": 5},
             {"id": "s", "property": "data", "value": {"n": 1}},
             {"id": "c", "property": "value", "value": 0},
             [{"id": {"type": "k", "i": 1}, "property": "value", "value": 3},
              {"id": {"type": "k", "i": 2}, "property": "value", "value": 4}]]


@need_node
def test_a_written_value_reaches_the_next_reaction():
    rx = _toy()
    _composed(rx)
    lists = TOY_LISTS
    r = _run(rx, [5, {"n": 1}, 0, [3, 4]], [{"prop_id": "a.value", "value": 5}], lists)
    # A ran (it saw the old store), B ran on A's new value and saw only its own trigger,
    # C and D did not run; the outer context is restored
    assert r["out"] == [{"n": 5, "was": 1}, "got 5", "s.data", "NU", "NU", "NU", "NU"]
    assert r["ctxBack"]


@need_node
def test_a_value_written_again_unchanged_is_not_written():
    rx = _toy()
    _composed(rx)
    # out.children shows "got 5" already, out-ctx "s.data": B's answer changes nothing
    states = ["got 5", "s.data", "c=0", None, None, None]
    r = _run(rx, [5, {"n": 1}, 0, [3, 4], *states], [{"prop_id": "a.value", "value": 5}],
             TOY_LISTS)
    assert r["out"] == [{"n": 5, "was": 1}, "NU", "NU", "NU", "NU", "NU", "NU"]
    # an object is always written (A's store), and a changed text is
    r = _run(rx, [5, {"n": 1}, 0, [3, 4], "got 4", "s.data", "c=0", None, None, None],
             [{"prop_id": "a.value", "value": 5}], TOY_LISTS)
    assert r["out"] == [{"n": 5, "was": 1}, "got 5", "NU", "NU", "NU", "NU", "NU"]


@need_node
def test_every_reaction_that_asks_runs_on_the_first_call():
    """A first-call reaction writing an output nobody reads does not stop the next one."""
    rx = reactions.Reactions()
    rx.react(toy("X"), [Output("x", "children")], [Input("a", "value")])
    rx.react(toy("Y"), [Output("y", "children")], [Input("b", "value")])
    _composed(rx)
    lists = [{"id": "a", "property": "value", "value": 1},
             {"id": "b", "property": "value", "value": 2}]
    assert _run(rx, [1, 2, None, None], [], lists)["out"] == ["x1", "y2"]


@need_node
def test_first_call_and_pattern_triggers():
    rx = _toy()
    _composed(rx)
    lists = TOY_LISTS
    first = _run(rx, [5, {"n": 1}, 0, [3, 4]], [], lists)
    assert first["out"] == ["NU", "got 1", "", "NU", "NU", "NU", "NU"]   # only B asks for it
    pid = json.dumps({"i": 2, "type": "k"}, separators=(",", ":")) + ".value"
    r = _run(rx, [5, {"n": 1}, 0, [3, 4]], [{"prop_id": pid, "value": 4}], lists)
    assert r["out"] == ["NU", "NU", "NU", "NU", 2, 2, "3+4"]
    # a reaction sees the constants as ``this``
    r = _run(rx, [5, {"n": 1}, 0, [3, 4]], [{"prop_id": "c.value", "value": 0}], lists)
    assert r["out"] == ["NU", "NU", "NU", "c=0!", "NU", "NU", "NU"]
    # another pattern's trigger does not wake D
    other = json.dumps({"i": 2, "type": "z"}, separators=(",", ":")) + ".value"
    r = _run(rx, [5, {"n": 1}, 0, [3, 4]], [{"prop_id": other, "value": 4}], lists)
    assert r["out"] == "PreventUpdate"          # nothing written: no store update at all


def _sided():
    """A: the typed value into the store (heard by B); B: the store into a text and a style
    nobody listens to (written with set_props)."""
    rx = reactions.Reactions()
    rx.react(toy("A"), [Output("s", "data")], [Input("a", "value")], [State("s", "data")],
             initial=False)
    rx.react(ClientsideFunction("test", "styled"),
             [Output("note", "children"), Output("note", "style"), Output("heard", "children")],
             [Input("s", "data")], initial=False)
    return rx


STYLED = TOYS + """
window.dash_clientside.test.styled = function (s) {
    return ['n=' + s.n, {display: s.n > 2 ? 'none' : 'block'}, 'h' + s.n]; };
"""


@need_node
def test_an_output_nobody_listens_to_is_set_only_when_it_changes():
    rx = _sided()
    _js, outputs, ins, sts, _kw = _composed(rx, heard=[("heard", "children")])
    # the note's text and style are not declared outputs (each declared output's component is
    # a store update on every call, written or not), but States: their values are compared
    assert [(o.component_id, o.component_property) for o in outputs] == [
        ("s", "data"), ("heard", "children")]
    assert rx.side_outputs() == {"note.children", "note.style"}
    keys = [(x.component_id, x.component_property) for x in [*ins, *sts]]
    lists = [{"id": "a", "property": "value", "value": 5}]

    def call(current):
        vals = {("a", "value"): 5, ("s", "data"): {"n": 1}, **current}
        return _run(rx, [vals.get(k) for k in keys], [{"prop_id": "a.value", "value": 5}],
                    lists, extra=STYLED)

    # everything new: the declared outputs returned, the note set in one call (both props)
    r = call({})
    assert r["out"] == [{"n": 5, "was": 1}, "h5"]
    assert r["side"] == [["note", {"children": "n=5", "style": {"display": "none"}}]]
    # the note shows this already (its style an object equal in value): not set again
    r = call({("note", "children"): "n=5", ("note", "style"): {"display": "none"},
             ("heard", "children"): "h5"})
    assert r["side"] == [] and r["out"] == [{"n": 5, "was": 1}, "NU"]
    # only the style differs: only the style is set
    r = call({("note", "children"): "n=5", ("note", "style"): {"display": "block"},
             ("heard", "children"): "h5"})
    assert r["side"] == [["note", {"style": {"display": "none"}}]]


def test_the_apps_side_outputs_are_heard_by_nothing_and_never_skipped():
    """The app's reactions' outputs written with set_props are Inputs of no callback and of
    no reaction, never pattern ids, and count as written elsewhere for the views (a view
    leaves an output unsent only when nothing else writes it)."""
    app = create_app(warm=False)
    side = app.dampviz.reactions.side_outputs()
    assert {f"{ids.RIG_CLICKSTEPS_TABLE}.style", f"{ids.gate('frf')}.data"} <= side
    heard = {f"{i['id']}.{i['property']}" for cb in app._callback_list for i in cb["inputs"]}
    heard |= {f"{i.component_id}.{i.component_property}" for r in app.dampviz.reactions
              for i in r["inputs"]}
    assert not side & heard
    composed = [cb for cb in app._callback_list
                if (cb.get("clientside_function") or {}).get("function_name") == "composed"]
    assert len(composed) == 1
    from dash._utils import split_callback_id
    declared = {f"{o['id']}.{o['property'].split('@')[0]}"
                for o in split_callback_id(composed[0]["output"])}
    assert (ids.STORE_SETUP + ".data") in declared and (ids.KICK + ".data") in declared
    assert not side & declared
    for v in app.dampviz.views:
        keys = v.output_keys()
        assert not any(keys[i] in side for i in v.skippable), v.name


def test_the_app_runs_one_clientside_callback_per_session_change():
    """Every clientside callback that reads the session is the composed one: a slider move runs
    one clientside callback (then the open view's server callback, which answers the strip)."""
    app = create_app(warm=False)
    readers = [cb for cb in app._callback_list
               if any(i["id"] == ids.STORE_SETUP and i["property"] == "data" for i in cb["inputs"])]
    client = [cb for cb in readers if cb.get("clientside_function")]
    server = [cb for cb in readers if not cb.get("clientside_function")]
    assert len(client) == 1, [cb["output"][:80] for cb in client]
    # the composed callback writes every view gate, the session and the persisted state
    composed = list(app.dampviz.reactions)
    outs = {(o.component_id if isinstance(o.component_id, str) else "pattern", o.component_property)
            for r in composed for o in r["outputs"]}
    for name in ("frf", "criterion", "rig", "curves", "hist", "spectrum", "laptime", "sheet",
                 "optimise"):
        assert (ids.gate(name), "data") in outs, name
    assert (ids.STORE_SETUP, "data") in outs and (ids.STORE_PERSIST, "data") in outs
    assert server == []              # the views (and with them the strip) read their gates
    # one answer per change: the one answer callback, on the sliders and the kick (which names
    # the view it kicks), answers every view and the strip with it
    kicked = [cb for cb in app._callback_list if not cb.get("clientside_function")
              and any(i["id"] == ids.KICK for i in cb["inputs"])]
    assert len(kicked) == 1
    cb = kicked[0]
    assert f"{ids.SUMMARY_STRIP}.children" in app.dampviz.relayed     # answered, relayed
    assert cb["inputs"][0]["id"].startswith('{"adjuster"')
    assert {str(s["id"]) for s in cb["state"] if str(s["id"]).startswith(ids.GATE_PREFIX)} == \
        {ids.gate(n) for n in ("frf", "criterion", "rig", "curves", "hist", "spectrum",
                               "laptime", "sheet", "optimise", "zeta", "help")}   # issue 26
    move = [c for c in app._callback_list if not c.get("clientside_function")
            and any(str(i["id"]).startswith('{"adjuster"') for i in c["inputs"])]
    assert move == [cb]


@need_node
def test_a_reader_runs_after_the_writer_whatever_the_registration_order():
    """The rig's stale note is registered before the view gates' writer; a call triggered by the
    slider and the note's own store at once must still compare with the NEW gate."""
    rx = reactions.Reactions()
    rx.react(toy("note"), [Output("note", "children")],
             [Input("gate", "data"), Input("steps", "data")])
    rx.react(toy("gate"), [Output("gate", "data")], [Input("s", "data")])
    _js, outputs, ins, *_ = _composed(rx)
    assert [o.component_id for o in outputs] == ["gate", "note"]
    keys = [(i.component_id, i.component_property) for i in ins]
    vals = {"s": 2, "gate": "g1", "steps": 7}
    lists = [{"id": k, "property": p, "value": vals[k]} for k, p in keys]
    r = _run(rx, [vals[k] for k, _ in keys],
             [{"prop_id": "s.data", "value": 2}, {"prop_id": "steps.data", "value": 7}], lists)
    assert r["out"] == ["g2", "g2/7"]


