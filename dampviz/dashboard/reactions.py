"""The browser's reactions to a change, composed into ONE clientside callback.

Every callback the Dash renderer runs costs the page a dozen store updates, each of which walks
every mounted component (~5 ms apiece on this page), whatever the callback itself does. A slider
move used to run ten small clientside callbacks one after another (the slider into the session,
a gate per view, persistence, undo history, stale notes): ~400 ms of main-thread work before and
after the two requests. So the parts register their clientside *reactions* here
(:meth:`Reactions.react`), and :meth:`Reactions.build` composes them into one callback:

* its inputs and states are the union of the reactions' (each once), its outputs their
  concatenation (an output belongs to one reaction), but for the outputs nothing listens to
  (an Input of no callback and of no reaction: a stale note, a flag, a gate only read as a
  State): those are written with ``dash_clientside.set_props``, and only when their value
  changes (:func:`_side_outputs`), since the renderer makes a store update for every declared
  output's component on every call, written or not; a call that changes no declared output
  prevents the update;
* a reaction runs when one of its own inputs triggered the call (or on the page's first call,
  if it asks for one) and otherwise answers ``no_update`` for all its outputs;
* a text, class name, flag or number written again unchanged is not written (every output's
  current value is a State of the composed callback), nor is an unheard output equal in value
  (a style): each write costs a store update;
* a reaction runs after every reaction that writes what it reads (registration order
  otherwise), and a value one reaction writes reaches the later ones that read it, as a trigger
  (the slider's new session wakes the view gates and persistence; a gate wakes its view's stale
  note), all within the same call;
* while a reaction runs, ``dash_clientside.callback_context`` is its own: ``triggered``,
  ``triggered_id``, ``inputs_list`` and ``states_list`` list only its inputs and states, so a
  reaction is written exactly like a clientside callback of its own.

No reaction may send a request: what needs the server is a server callback on the outputs.
The composing function is ``composed`` in ``assets/dampviz.js``; it reads the spec built here
from the client store.

The reactions are collected by one :class:`Reactions` per app (made by
:func:`dampviz.dashboard.framework.install`, which hands it to every part and view) and composed
once, after all have registered: a reaction registered after that is an error, never silently
dropped.
"""

from __future__ import annotations

import json

from dash import ClientsideFunction, Input, Output, State
from dash.dependencies import _Wildcard

from . import ids

#: the namespace of the dashboard's clientside functions (assets/dampviz.js, assets/session.js)
NAMESPACE = "dampviz"


def clientside(name) -> ClientsideFunction:
    """The clientside function ``name`` of ``assets/dampviz.js`` (or ``session.js``)."""
    return ClientsideFunction(NAMESPACE, name)


def client_state() -> State:
    """The client store (:meth:`Reactions.client_data`): the last State of a standalone
    clientside callback whose function reads constants (``K(arguments)`` in dampviz.js)."""
    return State(ids.STORE_CLIENT, "data")


def _key(dep):
    """(id, property) of a dependency, the id as canonical JSON when it is a pattern."""
    cid = dep.component_id
    if isinstance(cid, dict):
        cid = json.dumps({k: (str(v) if isinstance(v, _Wildcard) else v) for k, v in cid.items()},
                         sort_keys=True)
    return cid, dep.component_property


def _desc(dep):
    """What the composed JS matches a triggered prop_id against."""
    cid = dep.component_id
    if isinstance(cid, dict):
        return {"pattern": {k: ("*" if isinstance(v, _Wildcard) else v) for k, v in cid.items()},
                "prop": dep.component_property}
    return {"id": cid, "prop": dep.component_property}


def _ordered(reg):
    """The reactions in an order where a writer runs before every reaction that reads what it
    writes (registration order otherwise, and within a cycle)."""
    writes = [{_key(o) for o in r["outputs"]} for r in reg]
    reads = [{_key(d) for d in r["inputs"] + r["states"]} for r in reg]
    before = [{j for j in range(len(reg)) if j != i and writes[j] & reads[i]} for i in range(len(reg))]
    done, out = set(), []
    while len(out) < len(reg):
        ready = [i for i in range(len(reg)) if i not in done and before[i] <= done]
        i = ready[0] if ready else min(set(range(len(reg))) - done)    # a cycle: first in line
        done.add(i)
        out.append(reg[i])
    return out


class Reactions:
    """The browser's reactions of one app, composed into one clientside callback by
    :meth:`build` (once, after every part has registered; :meth:`react` after that raises),
    and the constants the clientside functions read (:meth:`const`), which reach the browser in
    the client store (:meth:`client_data`)."""

    def __init__(self):
        self._reg = []
        self._consts = {}
        self._spec = None
        self._side = set()
        self.built = False

    def const(self, name, value):
        """A constant the clientside functions read (``this.<name>`` in a reaction,
        ``K(arguments).<name>`` in a standalone callback): plain JSON; the same name given
        twice must have the same value."""
        if self.built:
            raise RuntimeError(f"reactions: const({name!r}) after build()")
        value = json.loads(json.dumps(value))
        if name in self._consts and self._consts[name] != value:
            raise ValueError(f"reactions: constant {name!r} given two values")
        self._consts[name] = value

    def client_data(self) -> dict:
        """The client store's data: {"consts": ..., "reactions": the composed callback's spec}."""
        if not self.built:
            raise RuntimeError("reactions: client_data() before build()")
        return {"consts": dict(self._consts), "reactions": self._spec}

    def __iter__(self):
        return iter(self._reg)

    def __len__(self):
        return len(self._reg)

    def react(self, js, outputs, inputs, states=(), initial=True):
        """Register a clientside reaction (composed by :meth:`build`).

        Parameters
        ----------
        js : ClientsideFunction
            A function of ``assets/*.js`` (:func:`clientside`) taking the values of ``inputs`` then
            ``states`` (and the constants as ``this``) and returning the list of output values
            (a single value when there is one output).
        outputs, inputs, states : sequences of dash Output / Input / State
        initial : bool
            Run on the page's first call of the composed callback (a clientside callback
            without ``prevent_initial_call``).
        """
        if self.built:
            raise RuntimeError("reactions: react() after build(): the composed callback is "
                               "already made, so this reaction would never run; register it "
                               "in the part's or view's registration")
        if not isinstance(js, ClientsideFunction):
            raise TypeError("reactions: a reaction is a ClientsideFunction of assets/*.js, "
                            f"got {type(js).__name__}")
        outputs = [outputs] if isinstance(outputs, Output) else list(outputs)
        inputs = [inputs] if isinstance(inputs, Input) else list(inputs)
        if not outputs or not inputs:
            raise ValueError("reactions: a reaction needs at least one output and one input")
        self._reg.append({"js": js, "outputs": outputs, "inputs": inputs,
                          "states": list(states), "initial": bool(initial)})

    def build(self, app):
        """Compose the registered reactions into one clientside callback of ``app``."""
        if self.built:
            raise RuntimeError("reactions: build() called twice")
        self.built = True
        self._spec = _build(app, self._reg)
        self._side = {f"{o[0]}.{o[1]}" for r in self._spec for o in r["side"] if o}

    def side_outputs(self) -> set:
        """"id.property" of the outputs the composed function writes with
        ``dash_clientside.set_props`` (:func:`_side_outputs`), after :meth:`build`."""
        if not self.built:
            raise RuntimeError("reactions: side_outputs() before build()")
        return set(self._side)


def _side_outputs(app, reg):
    """The (id, property) of the reactions' outputs nothing listens to: a plain id that is an
    Input of no callback of ``app`` and of no reaction (a note's text, a class name, a flag, a
    gate only the answer callback reads as a State). The composed function writes these with
    ``dash_clientside.set_props``, and only when they change, instead of declaring them as
    outputs: the renderer makes a store update for every declared output's component on every
    call, written or not (``handleClientside``), and each walks every mounted component.
    An output another callback also writes (``allow_duplicate``: the histogram band's poll
    flag, switched off by a reaction and on by the answer with most moves) stays declared: a
    value written on most calls costs one store update declared, three with set_props."""
    heard = {_key(i) for r in reg for i in r["inputs"]}
    for cb in getattr(app, "_callback_list", []):   # a pattern Input hears no plain id
        heard.update((d["id"], d["property"]) for d in cb.get("inputs", [])
                     if not d["id"].startswith("{"))
    return {_key(o) for r in reg for o in r["outputs"]
            if not isinstance(o.component_id, dict) and not getattr(o, "allow_duplicate", False)
            and _key(o) not in heard}


def _written_only_here(app, reg):
    """The (id, property) of plain ids that only the reactions write: an output of a reaction
    and of no callback of ``app`` (the server sets none of them with ``dash.set_props``
    either: ``tests/dashboard/test_reactions.py`` checks the dashboard's source). The composed
    callback lists these as States, not Inputs: a value the composed call writes reaches the
    reactions that read it within that call (as a trigger), so a call of the composed
    callback by its own output could only be dropped, which the renderer does after the
    bookkeeping of requesting it (a slider move wrote two such values, the last move and the
    open gate, beside the session). The session and the baselines, which server callbacks
    also write, stay Inputs: the session's round is the one left per move."""
    mine = {_key(o) for r in reg for o in r["outputs"] if not isinstance(o.component_id, dict)}
    return mine - written_by_callbacks(app)


def written_by_callbacks(app, skip=()) -> set:
    """(id, property) of every output of ``app``'s callbacks (an ``allow_duplicate`` output
    under its plain property), but of those whose output strings are in ``skip``; a pattern
    output's id as its JSON string."""
    from dash._utils import split_callback_id
    out = set()
    for cb in getattr(app, "_callback_list", []):
        if cb.get("output", "") in skip:
            continue
        got = split_callback_id(cb.get("output", ""))
        for o in got if isinstance(got, list) else [got]:
            out.add((o["id"], o["property"].split("@")[0]))
    return out


def _build(app, registered):
    """Compose ``registered`` reactions into one clientside callback (:class:`Reactions`);
    returns the spec the composed function reads (from the client store)."""
    reg = _ordered(registered)
    if not reg:
        return []
    args, known = [], set()                  # every dependency once, inputs first
    for kind in ("inputs", "states"):
        for r in reg:
            for d in r[kind]:
                if _key(d) not in known:
                    known.add(_key(d))
                    args.append(d)
    # every output's current value (a State), so that a text, class or flag written again
    # unchanged is not written: each write is a store update and a re-render in the renderer
    for r in reg:
        for o in r["outputs"]:
            if not isinstance(o.component_id, dict) and _key(o) not in known:
                known.add(_key(o))
                args.append(State(o.component_id, o.component_property))
    # an argument that is an input of any reaction is an Input of the composed callback, but
    # for one only the reactions write (:func:`_written_only_here`): a State
    is_input = {k for r in reg for k in map(_key, r["inputs"])} - _written_only_here(app, reg)
    ins = [Input(d.component_id, d.component_property) for d in args if _key(d) in is_input]
    sts = [State(d.component_id, d.component_property) for d in args if _key(d) not in is_input]
    order = [d for d in args if _key(d) in is_input] + \
            [d for d in args if _key(d) not in is_input]
    pos = {_key(d): i for i, d in enumerate(order)}
    side = _side_outputs(app, reg)
    if all(_key(o) in side for r in reg for o in r["outputs"]):
        side = set()                         # a callback declares at least one output
    outputs, spec, seen = [], [], set()
    for r in reg:
        own = r["inputs"] + r["states"]
        feeds, outkeys, sides = [], [], []
        for o in r["outputs"]:
            k = _key(o)
            if k in seen:
                raise ValueError(f"reactions: output {k} written by two reactions")
            seen.add(k)
            if k in side:
                sides.append([o.component_id, o.component_property])
            else:
                outputs.append(o)
                sides.append(None)
            pattern = isinstance(o.component_id, dict)
            feeds.append(-1 if pattern or k not in pos else pos[k])
            outkeys.append(f"{k[0]}.{k[1]}")
        spec.append({"ns": r["js"].namespace, "fn": r["js"].function_name,
                     "args": [pos[_key(d)] for d in own], "nin": len(r["inputs"]),
                     "ins": list(range(len(r["inputs"]))),
                     "desc": [_desc(d) for d in own], "nout": len(r["outputs"]),
                     "feeds": feeds, "outkeys": outkeys, "side": sides,
                     "initial": r["initial"]})
    initial = any(r["initial"] for r in reg)
    dup = any(getattr(o, "allow_duplicate", False) for o in outputs)
    # "initial_duplicate": Dash's word for a first call of a callback that shares an output;
    # the client store (the spec and the constants) is the last argument
    app.clientside_callback(clientside("composed"), outputs, ins, [*sts, client_state()],
                            prevent_initial_call=(True if not initial else (
                                "initial_duplicate" if dup else False)))
    return spec
