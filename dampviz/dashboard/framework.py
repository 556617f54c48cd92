"""How the dashboard is put together: a :class:`View` per tab and :func:`install`.

A **view** is one tab, declared in one object (:class:`View`): its layout, the outputs its one
server callback answers, its own controls, and ``compute``, a pure function from the tab's
:class:`Gate` and those controls' values to the outputs. Everything else is done here, the same
way for every view:

* **its gate**: a ``dcc.Store`` (``gate-<name>``) that the browser fills, in the one composed
  clientside callback (:mod:`reactions`), only while the view's tab is open, with the session,
  the baselines, the options, the units, the view's ``gate_inputs`` and what the joined summary
  strip reads. A slider move therefore sends no request for a hidden view, and opening a tab
  sends one;
* **its place in the answer callback** (:func:`_install_answer`), the ONE server callback of
  every view: it answers every view's outputs and the :class:`Join`'s (the summary strip and
  the slider readouts: pattern outputs, which it does not declare but hands to the relay,
  :func:`after_paint`), runs on the click sliders, on the kick store (``kick``, naming the open
  view, bumped in the browser with every gate write but a slider move's) and on every view's own
  ``inputs``, and routes by the trigger. A slider move goes to the open tab's view, with the
  gate the router writes for that move (:func:`_gate_of`, from the same stores, the session
  moved by :func:`~dampviz.dashboard.session.sliders_move`): it is the only callback the
  slider runs, so its request leaves in the key press's own renderer cycle. The answer also
  writes the moved session into the relay (``relay-move``,
  :class:`~dampviz.dashboard.htmltext.Relay`), which hands it on to the session and
  last-move stores once the page has painted: the composed reaction (the gates, the saved
  state, the undo history, the stale notes) then runs after the repaint, not between the
  answer and the draw. An answer that redraws a figure hands its other outputs (the text
  around the graph) to the relay too (:func:`after_paint`), which writes them after the
  graph has painted. A kick, or a view's own Input, goes
  to that view with its gate (with the sliders' clicks where the session lacks them: a move
  whose request a newer one superseded, :func:`~dampviz.dashboard.session.sync_sliders`).
  Being one callback, a newer request supersedes an older one still in flight (Dash's rule,
  per callback): a slow answer never lands after a fast one;
* **its answer memo** (``answer:<name>`` in the :mod:`memo` registry): a view is a pure function
  of what its request carries, so an answer given once (a move back, an undo) is given again
  without running any view code;
* **its prefetch**: after an answer is sent, :mod:`prefetch` computes the answer for one more
  click the way the last slider move went (``View.prefetch``);
* **the sent store** (``sent``, one for the page): the digests of the outputs the browser
  shows, every view's and the strip's, written by the answer callback and read back by it as
  a State. An output whose value is the one the
  browser already shows is answered ``no_update``: not sent, not re-rendered (a figure the move
  did not change costs no ``Plotly.react``). Only outputs no other callback writes are skipped
  (:func:`install` finds them); the answer memo keeps whole answers.

:func:`install` puts the parts (the left column, uploads, persistence ...), the views and the
reactions on the app in one call, in the only order that works: parts and views register their
callbacks and reactions, the gates' router is added, then the reactions are composed. A
reaction registered after that raises; so does a callback reading a gate that no view owns, a
second view of a name or tab, or anything in ``views`` that is not a :class:`View`.

``compute`` and everything it calls must be pure, thread-safe and free of per-user state: the
prefetch runs it in a background thread, and under gunicorn any worker may answer any move.

The recipe for a new view is in ``docs/developing.md``.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Sequence

import dampviz as dv

from dash import Input, Output, State, callback_context, dcc, html, no_update
from dash._callback import NoUpdate
from dash.exceptions import PreventUpdate

from . import ids, memo, prefetch, warmup
from . import session as sess
from .reactions import Reactions, written_by_callbacks
from .gates import (gate_baselines, gate_units, gate_view, kick_input, read_gate,
                    router_reaction)
from .session import SLOTS

__all__ = ["View", "Gate", "Join", "Page", "install", "ANSWER_BYTES"]

#: byte budget of a view's answer memo (answers measured 2-65 kB: figures and small tables)
ANSWER_BYTES = 2 * 2 ** 20


@dataclasses.dataclass(frozen=True)
class Gate:
    """What a view's gate carries, read once (:func:`dampviz.dashboard.views.read_gate`).

    Attributes
    ----------
    data : dict
        The gate store's data as the browser sent it.
    session, baseline, options : dict, dict or None, dict
        The current session, the reference baseline's session, the options.
    """

    data: dict
    session: dict
    baseline: dict | None
    options: dict

    @classmethod
    def read(cls, g):
        """The gate of ``g`` (a gate never written stops the callback: PreventUpdate)."""
        s, b, o = read_gate(g)
        return cls(g, s, b, o)

    @classmethod
    def of(cls, session, options, baselines=(), units="si", view=None):
        """A gate as the browser would fill it, for calling a view's ``compute`` outside a
        callback (a report, a test): ``baselines`` = [(slot, session, label)], the first one
        the reference baseline."""
        pins = [{"slot": k, "session": b, "label": lab} for k, b, lab in baselines]
        g = {"setup": session, "baseline": pins[0]["session"] if pins else None,
             "baselines": pins, "units": units, "options": options}
        if view is not None:
            g["view"] = list(view)
        return cls.read(g)

    @property
    def baselines(self):
        """[(slot, session, label)] of the pinned baselines (:func:`views.gate_baselines`)."""
        return gate_baselines(self.data)

    @property
    def units(self):
        """"si" or "imperial" (the session bar's switch)."""
        return gate_units(self.data)

    def view(self, n):
        """The view's own ``gate_inputs`` values (``n`` of them)."""
        return gate_view(self.data, n)


class Join:
    """A part whose outputs ride on every view's answer (the summary strip, :mod:`views.strip`).

    The documented hook between the views and the strip: :func:`install` appends
    :meth:`outputs` to every view's callback, puts the values of :meth:`deps` into every gate
    (its "strip" list), and appends :meth:`values` to every answer. This base class joins
    nothing.
    """

    def outputs(self) -> list:
        """Outputs appended to every view's callback (``allow_duplicate``); its text and
        pattern outputs are answered but not declared: the relay writes them
        (:func:`after_paint`)."""
        return []

    def deps(self) -> tuple:
        """(inputs, states) whose values every gate carries (its "strip" list, in order); a
        change of one of the inputs rewrites the open tab's gate."""
        return (), ()

    def values(self, g, out_ids) -> tuple:
        """The values of :meth:`outputs` for gate data ``g``; ``out_ids`` are those outputs'
        ids as the request names them (lists of ids for pattern outputs)."""
        return ()

    def key(self, g):
        """What of gate data ``g`` an answer depends on (default: all of it; the strip leaves
        out the last-move hint, which only the prefetch reads)."""
        return g

    def hint(self, g):
        """The last slider move carried in ``g`` ({"target", "adjuster", "step"}) or None."""
        return None

    def stable(self, output_id) -> bool:
        """True if the component ``output_id`` (an id of :meth:`outputs`, a dict for an item
        of a pattern output) lives as long as the page, so that an answer may leave it unsent
        when the browser already shows its value (the sent store, ``sent``).
        Components that callbacks re-create (a panel re-rendered) must answer False."""
        return False


@dataclasses.dataclass(frozen=True, eq=False)
class View:
    """One tab of the dashboard (see the module's notes).

    Parameters
    ----------
    name : str
        Short name: the gate is ``gate-<name>``, the answer memo ``answer:<name>``.
    tab : str
        The tab's id (:mod:`ids`), the ``value`` of its ``dcc.Tab``.
    layout : callable
        ``layout() -> dcc.Tab`` (called per page load).
    outputs : sequence of Output
        What the view's server callback answers (may be empty: the strip alone).
    compute : callable
        ``compute(gate, *values) -> value or tuple of values`` (one per output): ``gate`` a
        :class:`Gate`, ``values`` those of ``inputs``. Pure: no per-user state, no request
        context; raise DampvizError for bad input (the banner shows it).
    inputs : sequence of Input / State
        The view's own controls (Inputs first, then States): a change of an Input while the tab
        is open sends the callback.
    gate_inputs : sequence of Input
        The view's choices that other callbacks may change while its tab is hidden: they travel
        in the gate instead (``gate.view(n)``), so they never wake a hidden view.
    callbacks : callable, optional
        ``callbacks(app, reactions)``: the view's other callbacks (buttons, downloads) and its
        clientside reactions (``reactions.react(...)``).
    prefetch : bool
        Compute the answer for the next click in the background after each answer.
    answer_bytes : int
        Byte budget of the answer memo [bytes].
    report : callable, optional
        ``report(gate, *values) -> [(title, figure, caption)]``: what the view adds to a
        printed report (None: nothing). Pure, like ``compute``.
    live_outputs : sequence of Output
        Outputs answered after ``outputs`` by ``live``, never memoised: what other work fills in
        later (the histogram view's road-seed band), read afresh on every answer.
    live : callable, optional
        ``live(gate, *values) -> tuple`` (one per ``live_outputs``): cheap reads only (memos),
        pure like ``compute``.
    skip_unchanged : bool
        Leave unsent the outputs the browser already shows (the sent store, see the module's
        notes). False for a view whose every output changes with every move: the store's
        write would then be one renderer update more per move, for nothing.
    """

    name: str
    tab: str
    layout: Callable
    outputs: Sequence = ()
    compute: Callable | None = None
    inputs: Sequence = ()
    gate_inputs: Sequence = ()
    callbacks: Callable | None = None
    prefetch: bool = True
    answer_bytes: int = ANSWER_BYTES
    report: Callable | None = None
    live_outputs: Sequence = ()
    live: Callable | None = None
    skip_unchanged: bool = True
    answers: memo.Memo = dataclasses.field(init=False, repr=False)
    digests: memo.Memo = dataclasses.field(init=False, repr=False)
    #: indices (into outputs + live_outputs) of the outputs skipped when unchanged (install)
    skippable: list = dataclasses.field(init=False, repr=False, default_factory=list)

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise ValueError(f"view name must be an identifier, got {self.name!r}")
        if not callable(self.layout) or not callable(self.compute):
            raise TypeError(f"view {self.name!r}: layout and compute must be callables")
        for o in self.outputs:
            if not isinstance(o, Output):
                raise TypeError(f"view {self.name!r}: outputs must be dash Outputs, got {o!r}")
        kinds = [isinstance(i, State) for i in self.inputs]
        if any(not isinstance(i, (Input, State)) for i in self.inputs) or kinds != sorted(kinds):
            raise TypeError(f"view {self.name!r}: inputs must be dash Inputs, then States")
        if any(not isinstance(i, Input) for i in self.gate_inputs):
            raise TypeError(f"view {self.name!r}: gate_inputs must be dash Inputs")
        if bool(self.live_outputs) != callable(self.live):
            raise TypeError(f"view {self.name!r}: live_outputs and live go together")
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "live_outputs", tuple(self.live_outputs))
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "gate_inputs", tuple(self.gate_inputs))
        object.__setattr__(self, "answers", memo.register(
            f"answer:{self.name}", max_bytes=self.answer_bytes, shared=True))
        object.__setattr__(self, "digests", memo.register(
            f"sent:{self.name}", max_bytes=2 ** 18))

    @property
    def gate(self) -> str:
        """The id of the view's gate store."""
        return ids.gate(self.name)

    def output_keys(self):
        """"id.property" of each of :attr:`outputs` then :attr:`live_outputs`."""
        return [f"{o.component_id}.{o.component_property}"
                for o in (*self.outputs, *self.live_outputs)]

    def unsent(self, res, key, shown):
        """``res`` (an answer with its live values, :meth:`with_live`) with every
        :attr:`skippable` output whose digest is the one in ``shown`` (the sent store's data:
        what the browser shows, every view's) replaced by ``no_update``, and the sent store's
        new data (``no_update`` when it stays). ``key``: the answer's memo key (the digests of the
        view's own outputs are memoised under it)."""
        if not self.skippable:
            return (*res, no_update)
        shown = shown if isinstance(shown, dict) else {}
        names = self.output_keys()
        n = len(self.outputs)

        def own():
            return {i: _digest(res[i]) for i in self.skippable if i < n}
        digests = dict(self.digests.get(key, own))
        digests.update({i: _digest(res[i]) for i in self.skippable if i >= n})
        out, new = list(res), dict(shown)
        for i, d in digests.items():
            if d is None:                   # no_update: the browser keeps what it shows
                continue
            if shown.get(names[i]) == d:
                out[i] = no_update
            new[names[i]] = d
        return (*out, no_update if new == shown else new)

    def answer_key(self, join, args, out_ids):
        """What an answer depends on: the gate as :meth:`Join.key` leaves it, the view's input
        values, the output ids and the trigger (``out_ids``)."""
        return (join.key(args[0]), list(args[1:]), out_ids)

    def answer(self, join, args, out_ids):
        """The view's outputs and the join's for the callback's argument values ``args`` (the
        gate's data first), memoised in :attr:`answers`; a request larger than
        :data:`schema.REQUEST_BOUND` is refused before it is keyed."""
        from . import schema
        schema.bounded(args, f"the {self.name} view's request", schema.REQUEST_BOUND)
        g = args[0]
        n_join = len(join.outputs())

        def compute():
            res = self.compute(Gate.read(g), *args[1:])
            res = (res,) if len(self.outputs) == 1 else tuple(res or ())
            if len(res) != len(self.outputs):
                raise ValueError(f"view {self.name!r}: compute gave {len(res)} values for "
                                 f"{len(self.outputs)} outputs")
            return (*res, *join.values(g, out_ids[len(out_ids) - n_join:] if n_join else []))
        return self.answers.get(self.answer_key(join, args, out_ids), compute)

    def with_live(self, res, args):
        """The answer ``res`` (:meth:`answer`) with the :attr:`live_outputs`' values read now
        inserted after the view's own (the request's answer; the prefetch does not read them)."""
        if not self.live_outputs:
            return res
        live = tuple(self.live(Gate.read(args[0]), *args[1:]))
        if len(live) != len(self.live_outputs):
            raise ValueError(f"view {self.name!r}: live gave {len(live)} values for "
                             f"{len(self.live_outputs)} live outputs")
        n = len(self.outputs)
        return (*res[:n], *live, *res[n:])


@dataclasses.dataclass(frozen=True)
class Page:
    """What :func:`install` put on an app (``app.dampviz``): the views in tab order, the join
    and the composed reactions."""

    views: tuple
    join: Join
    reactions: Reactions
    #: "id.property" of the outputs the answer callback answers but does not declare (the
    #: text outputs and the slider readouts: the relay writes them, :func:`after_paint`)
    relayed: frozenset = frozenset()


def preparing(outputs, listed):
    """What a view's callback answers while the numba kernels load (:mod:`warmup`): its figures
    and texts say "preparing", every other output (and every pattern output) stays.
    ``listed``: the callback context's outputs_list (a list per pattern output)."""
    from .style import empty_figure
    out = []
    for o, got in zip(outputs, listed):
        if isinstance(o.component_id, dict):
            out.append([no_update] * len(got))
        elif o.component_property == "figure":
            out.append(empty_figure(warmup.PREPARING))
        elif o.component_property == "children":
            out.append(warmup.PREPARING)
        else:
            out.append(no_update)
    return out


def _join_unsent(join, values, out_ids, shown):
    """The join's ``values`` (one per :meth:`Join.outputs`; a list for a pattern output, its
    items' ids in ``out_ids``) with every :meth:`Join.stable` one whose digest is the one in
    ``shown`` (the sent store) replaced by ``no_update``, and the store's new data."""
    import json
    shown = shown if isinstance(shown, dict) else {}
    new, out = dict(shown), []
    for o, v, oid in zip(join.outputs(), values, out_ids):
        if isinstance(o.component_id, dict):
            items = []
            for item, one in zip(oid, v):
                key = json.dumps(item, sort_keys=True) + "." + o.component_property
                items.append(_skip_one(join.stable(item), key, one, shown, new))
            out.append(items)
        else:
            key = f"{o.component_id}.{o.component_property}"
            out.append(_skip_one(join.stable(o.component_id), key, v, shown, new))
    return out, (no_update if new == shown else new)


def _skip_one(stable, key, value, shown, new):
    """``value`` or ``no_update`` when the browser shows it (``shown[key]``); ``new`` gets its
    digest."""
    if not stable:
        return value
    d = _digest(value)
    if d is None:
        return value
    new[key] = d
    return no_update if shown.get(key) == d else value


def _digest(value):
    """A short digest of an output's value (None for ``no_update``)."""
    if isinstance(value, NoUpdate):
        return None
    return memo.digest(value)[:24]


def _respond(view, join, args, out_ids, shown):
    """(the view's own values, the join's, the sent store's new data) of the answer to ``args``
    (the gate's data, then the view's input values): memoised, the next click prefetched, what
    the browser shows (``shown``, the sent store) already left unsent. ``out_ids``: the
    triggers, then the view's output ids, then the join's."""
    n_own = len(view.outputs) + len(view.live_outputs)
    res = view.answer(join, args, out_ids)
    prefetch.after_answer(view, join, args, out_ids)
    *mine, sent = view.unsent(view.with_live(res, args)[:n_own],
                              view.answer_key(join, args, out_ids), shown)
    n_join = len(join.outputs())
    base = sent if isinstance(sent, dict) else shown
    theirs, sent_join = _join_unsent(join, res[len(view.outputs):],
                                     out_ids[len(out_ids) - n_join:] if n_join else [], base)
    return mine, theirs, (sent_join if isinstance(sent_join, dict) else sent)


def _dup(o):
    """Output ``o`` as one more writer's (``allow_duplicate``)."""
    return Output(o.component_id, o.component_property, allow_duplicate=True)


def _dep_key(d):
    """(id, property) of a dependency, a pattern id as sorted JSON: one output listed once."""
    cid = d.component_id
    return (json.dumps(cid, sort_keys=True, default=str) if isinstance(cid, dict) else cid,
            d.component_property)


def _listed_ids(entry):
    """An output's id (a list of ids for a pattern output) from the callback context's
    outputs_list entry."""
    return [x["id"] for x in entry] if isinstance(entry, list) else entry["id"]


def _gate_of(setup, baseline, pins, options, units, strip, view_values=None):
    """A gate's data as the router (assets/dampviz.js) makes it, from the stores' values."""
    pins = pins if isinstance(pins, dict) else {}
    baselines = [{"slot": k, "session": pins[k]["session"], "label": pins[k].get("label") or ""}
                 for k in SLOTS if isinstance(pins.get(k), dict) and pins[k].get("session")]
    g = {"setup": setup, "baseline": baseline, "baselines": baselines,
         "units": "imperial" if units == "imperial" else "si", "options": options,
         "strip": list(strip)}
    if view_values is not None:
        g["view"] = list(view_values)
    return g


def _triggers():
    """{prop_id: component id} of what triggered the running callback."""
    return dict(callback_context.triggered_prop_ids or {})


class _Deps:
    """The answer callback's dependencies, each listed once (Inputs first, then States), and
    where each one's value sits in the callback's arguments."""

    def __init__(self):
        self.inputs, self.states, self._at = [], [], {}

    def add(self, d, as_input):
        """List ``d`` (an Input where ``as_input``), unless it is listed already."""
        k = _dep_key(d)
        if k not in self._at:
            (self.inputs if as_input else self.states).append((k, d))
            self._at[k] = None

    def freeze(self):
        """The callback's Inputs then States; :meth:`pos` then gives argument positions."""
        deps = [Input(d.component_id, d.component_property) for _k, d in self.inputs] + \
               [State(d.component_id, d.component_property) for _k, d in self.states]
        for i, (k, _d) in enumerate([*self.inputs, *self.states]):
            self._at[k] = i
        return deps

    def pos(self, d):
        """The position of ``d``'s value in the callback's arguments (after :meth:`freeze`)."""
        return self._at[_dep_key(d)]


def _install_answer(app, views, join, keep_declared=frozenset(), loading=frozenset()):
    """The one server callback that answers every view (see the module's notes). Returns its
    output string, ``share(keys)``, which marks outputs other callbacks write too (those are
    sent at once, never handed to the relay), and the "id.property" of the outputs it answers
    but does not declare (:attr:`Page.relayed`). The text outputs the callback declares (the relay
    writes the others): those in ``keep_declared`` ("id.property", written by other callbacks
    too) and those of the ids in ``loading`` (inside a ``dcc.Loading``, which shows progress
    only for declared outputs)."""
    by_tab = {v.tab: i for i, v in enumerate(views)}
    j_in, j_st = join.deps()
    deps = _Deps()
    sliders = [Input(ids.AXLE_SLIDERS, "value"), Input(ids.CORNER_SLIDERS, "value")]
    kick = kick_input()
    for d in (*sliders, kick):
        deps.add(d, True)
    for v in views:
        for d in v.inputs:
            if isinstance(d, Input):
                deps.add(d, True)
    fixed = [State(ids.TABS, "value"), State(ids.STORE_SETUP, "data"),
             State(ids.STORE_LAST_MOVE, "data"), State(ids.STORE_BASELINE, "data"),
             State(ids.STORE_BASELINES, "data"), State(ids.STORE_OPTIONS, "data"),
             State(ids.RADIO_UNITS, "value")]
    strip_deps = [State(d.component_id, d.component_property) for d in (*j_in, *j_st)]
    for d in (*fixed, *strip_deps, State(ids.SENT, "data")):
        deps.add(d, False)
    for v in views:
        for d in (*v.gate_inputs, *v.inputs, State(v.gate, "data")):
            deps.add(d, False)
    # pattern outputs are not declared (_relayed_slots): a State on each lists the components
    # it matches (callback_context.states_list)
    listing = [State(o.component_id, o.component_property)
               for o in (*(o for v in views for o in (*v.outputs, *v.live_outputs)),
                         *join.outputs()) if isinstance(o.component_id, dict)]
    for d in listing:
        deps.add(d, False)
    callback_deps = deps.freeze()
    n_inputs = len(deps.inputs)
    at_listing = {_dep_key(d): deps.pos(d) - n_inputs for d in listing}
    at_fixed = [deps.pos(d) for d in fixed]
    at_strip = [deps.pos(d) for d in strip_deps]
    at_move = next((i for i, d in enumerate(strip_deps)
                    if _dep_key(d) == (ids.STORE_LAST_MOVE, "data")), None)
    at_sent = deps.pos(State(ids.SENT, "data"))

    outputs, slot = [], {}

    def out_slot(o):
        k = _dep_key(o)
        if k not in slot:
            slot[k] = len(outputs)
            outputs.append(_dup(o))
        return slot[k]
    # The kick is declared (never written), as a plain output, so that the composed reaction,
    # pending when a key is pressed (the relay's hand-on of the move before, a control's
    # change) and writing it, does not hold this callback back: the
    # renderer (getReadyCallbacks) does not wait on an input that is the callback's own output,
    # compared as "id.property" with any "@<hash>" of allow_duplicate kept, so the reaction
    # writes it with allow_duplicate and this callback without.
    slot[_dep_key(Output(ids.KICK, "data"))] = len(outputs)
    outputs.append(Output(ids.KICK, "data"))
    at_kick = deps.pos(kick)
    by_name = {v.name: i for i, v in enumerate(views)}
    plan = []
    for v in views:
        plan.append({
            "own": [out_slot(o) for o in (*v.outputs, *v.live_outputs)],
            "gate_inputs": [deps.pos(d) for d in v.gate_inputs],
            "inputs": [deps.pos(d) for d in v.inputs],
            "gate": deps.pos(State(v.gate, "data")),
            "gated": {f"{v.gate}.data"},      # its gate written (or kicked, see route)
            "mine": {f"{d.component_id}.{d.component_property}" for d in v.inputs
                     if isinstance(d, Input)}})
    join_slots = [out_slot(o) for o in join.outputs()]
    sent_slot = out_slot(Output(ids.SENT, "data"))
    relay_slot = out_slot(Output(ids.RELAY_MOVE, "pending"))
    fixed_ids = {slot[_dep_key(Output(ids.KICK, "data"))], sent_slot, relay_slot}
    relayed_only = _relayed_slots(outputs, fixed_ids, loading, keep_declared)
    declared = [i for i in range(len(outputs)) if i not in relayed_only]
    all_listed = _lister(outputs, relayed_only, at_listing)

    # outputs another callback writes too (the band's poll): sent at once, never queued in
    # the relay, which could write an older value after that callback's newer one
    shared = set()

    def finish(out, listed, slots):
        """The values of the declared outputs, the rest handed to the relay."""
        after_paint(out, outputs, listed, [i for i in slots if i not in shared], relay_slot,
                    relayed_only)
        return [out[i] for i in declared]

    def share(keys):
        """Mark the outputs ``keys`` ("id.property") as written by other callbacks too; returns
        those of them the answer does not declare (none may be)."""
        mine = {i for i, o in enumerate(outputs)
                if f"{o.component_id}.{o.component_property}" in keys}
        shared.update(mine)
        return sorted(f"{outputs[i].component_id}.{outputs[i].component_property}" for i in mine
                      if i in relayed_only)

    def gate_for(args, vi, session, move):
        """The gate the router writes for view ``vi`` once the session is ``session`` (and
        the last move ``move``, where it is one)."""
        p = plan[vi]
        strip = [args[i] for i in at_strip]
        if at_move is not None and move is not None:
            strip[at_move] = move
        baseline, pins, options, units = (args[i] for i in at_fixed[3:])
        own = [args[i] for i in p["gate_inputs"]]
        return _gate_of(session, baseline, pins, options, units, strip, own if own else None)

    def route(args, trig):
        """(view index, gate data, the triggers the answer is keyed by, what the relay hands
        on to the browser's stores or None) or None (no answer)."""
        tab = args[at_fixed[0]]
        open_i = by_tab.get(tab)
        s, last = args[at_fixed[1]], args[at_fixed[2]]
        shown = sess.shown_sliders(*callback_context.inputs_list[:2])
        moved = [t for t, cid in trig.items()
                 if isinstance(cid, dict) and cid.get("type") == ids.CLICK]
        if moved and open_i is not None:
            value = next(t["value"] for t in callback_context.triggered
                         if t["prop_id"] == moved[0])
            new, mv = sess.sliders_move(s, trig[moved[0]], value, shown, last)
            keyed = [f"{views[open_i].gate}.data"]
            if new is not None:                 # a move: the gate the router writes for it
                return (open_i, gate_for(args, open_i, new, mv), keyed,
                        {"session": new, "move": mv})
            # No move against the session this request carries: a slider a server callback
            # set with the session (a restore, an undo; the router's kick follows). The open
            # gate is answered as it stands: a newer request (the kick's) supersedes this one.
            return open_i, args[plan[open_i]["gate"]], keyed, None
        fired = set(trig)
        if f"{ids.KICK}.data" in fired:         # the kick names its view: as its gate's trigger
            fired.discard(f"{ids.KICK}.data")
            k = args[at_kick]
            if isinstance(k, dict) and k.get("view") in by_name:
                fired.add(f"{views[by_name[k['view']]].gate}.data")
        hit = [i for i, p in enumerate(plan) if p["gated"] & fired]
        own = not hit
        if own:
            hit = [i for i, p in enumerate(plan) if p["mine"] & fired]
        if not hit:
            return None
        vi = open_i if open_i in hit else hit[0]
        if own and vi != open_i and open_i is not None and \
                args[plan[open_i]["gate"]] is not None:
            # A hidden view's own control fired (the histogram tab's seen store, as its parts
            # leave the page with its tab). Being the one callback, this request supersedes the
            # open view's answer if that is still in flight, so it answers the open view, as
            # the open view's kick would.
            vi, fired = open_i, {f"{views[open_i].gate}.data"}
        p = plan[vi]
        keyed = sorted(t for t in fired if t in p["gated"] or t in p["mine"])
        # A move whose request this one superseded (a tab opened, a control changed while
        # it was in flight) never reached the session: the sliders the engineer sees still
        # hold it, so the answer and the relay take it from them.
        synced = sess.sync_sliders(s, shown)
        if synced is not None and args[p["gate"]] is not None:
            return vi, gate_for(args, vi, synced, None), keyed, {"session": synced,
                                                                 "move": last}
        return vi, args[p["gate"]], keyed, None

    def answer(*args):
        got = route(args, _triggers())
        if got is None:
            raise PreventUpdate
        vi, g, keyed, relayed = got
        if g is None:                           # the gate never written: nothing to draw yet
            raise PreventUpdate
        view, p = views[vi], plan[vi]
        prefetch.request_started()              # the engineer's request before any guess
        listed = all_listed()
        out = [no_update] * len(outputs)
        if relayed is not None:                 # the move's session, for the browser's stores
            out[relay_slot] = relayed
        if not warmup.ready():                  # the kernels still load: say so, keep nothing
            # the browser then shows "preparing": the next answer sends everything
            slots = (*p["own"], *join_slots)
            for i, v in zip(slots, preparing([outputs[i] for i in slots],
                                             [listed[i] for i in slots])):
                out[i] = v
            out[sent_slot] = {}                 # what the browser shows is not known now
            return finish(out, listed, slots)
        vargs = (g, *[args[i] for i in p["inputs"]])
        out_ids = [keyed, *[_listed_ids(listed[i]) for i in p["own"]],
                   *[_listed_ids(listed[i]) for i in join_slots]]
        mine, theirs, sent = _respond(view, join, vargs, out_ids, args[at_sent])
        for i, v in zip((*p["own"], *join_slots, sent_slot), (*mine, *theirs, sent)):
            out[i] = v
        return finish(out, listed, (*p["own"], *join_slots))
    app.callback(*[outputs[i] for i in declared], *callback_deps,
                 prevent_initial_call=True)(answer)
    relayed = frozenset(_dep_key(outputs[i])[0] + "." + outputs[i].component_property
                        for i in relayed_only)
    return app._callback_list[-1]["output"], share, relayed


def _relayed_slots(outputs, fixed, loading, keep_declared):
    """The outputs the answer callback answers but does not declare (the relay writes them):
    the pattern outputs (the slider readouts: a callback whose pattern outputs match another
    number of components than it declares is re-added by the renderer's pruning after a newer
    request superseded it, dash-renderer's requestedCallbacks observer, so its older answer
    could land after the newer one), and every text output but the ``fixed`` ones (the kick,
    the sent store, the relay), those of the ids in ``loading`` (a ``dcc.Loading`` shows
    progress only for a declared output) and those in ``keep_declared`` (written by another
    callback too). The
    renderer marks each declared output loading when the request leaves and loaded when its
    answer lands: each mark a store update over every mounted component and a render of each
    marked one."""
    return {i for i, o in enumerate(outputs) if isinstance(o.component_id, dict) or (
        i not in fixed and o.component_property != "figure" and o.component_id not in loading
        and f"{o.component_id}.{o.component_property}" not in keep_declared)}


def _lister(outputs, relayed_only, at_listing):
    """``all_listed()``: every output's outputs-list entry in the order of ``outputs``, in a
    callback (a list per pattern output, from its listing State at ``at_listing``; the id and
    property of an undeclared one)."""
    def all_listed():
        got, st = iter(callback_context.outputs_list), callback_context.states_list

        def entry(i):
            o = outputs[i]
            if i not in relayed_only:
                return next(got)
            if isinstance(o.component_id, dict):
                return [{"id": x["id"], "property": o.component_property}
                        for x in st[at_listing[_dep_key(o)]]]
            return {"id": o.component_id, "property": o.component_property}
        return [entry(i) for i in range(len(outputs))]
    return all_listed


def after_paint(out, outputs, listed, slots, relay_slot, always=()):
    """``out`` (an answer's values) with what the relay writes moved into its ``pending``: the
    outputs in ``always`` (the ones the callback does not declare, the slider readouts), and,
    when the answer redraws a figure, everything in ``slots`` but the figures: the graph is
    drawn first and the text around it follows.

    Each moved value that is sent (not ``no_update``) goes into the relay's ``pending`` as
    ``later``, a list of ``[id, property, value]``; its own slot becomes ``no_update``. The
    relay (``assets/relay.js``) writes them with ``dash_clientside.set_props``: once the page
    has painted, in the same timer as the session, or at once (``now``) when the answer redraws
    no figure. The renderer's work for the text outputs (each one's props, observers and paths,
    run over every mounted component) then follows the graph's ``Plotly.react`` instead of
    delaying it. The sent store (``sent``) is not moved: the next request must carry what this
    answer sent, and the relay's queue keeps every answer's ``later`` values until they are
    written (a newer value for the same output replaces an older one).

    Parameters
    ----------
    out : list
        The answer's values, one per output of ``outputs`` (changed in place and returned).
    outputs : list of Output
        The answer's outputs, declared or not.
    listed : list
        Per output a {"id", "property"} or, for a pattern output, a list of them (the callback
        context's outputs list).
    slots : sequence of int
        The outputs that move when a figure is redrawn.
    relay_slot : int
        The relay's ``pending`` output.
    always : collection of int
        The outputs that always move.
    """
    drawn = any(outputs[i].component_property == "figure" and not _unsent(out[i])
                for i in slots)
    moving = [i for i in slots if drawn and outputs[i].component_property != "figure"]
    moving += [i for i in sorted(always) if i not in moving]
    later = []
    for i in moving:
        where, value = listed[i], out[i]
        if _unsent(value):
            continue
        if isinstance(where, list):             # a pattern output: a value per component
            later += [[w["id"], _prop(w), v] for w, v in zip(where, value) if not _unsent(v)]
            out[i] = [no_update] * len(where)
        else:
            later.append([where["id"], _prop(where), value])
            out[i] = no_update
    if later:
        relayed = {} if _unsent(out[relay_slot]) else out[relay_slot]
        out[relay_slot] = {**relayed, "later": later, **({} if drawn else {"now": True})}
    return out


def _unsent(value):
    return isinstance(value, NoUpdate)


def _prop(where):
    """The property an outputs-list entry names, without an ``allow_duplicate`` "@<hash>"."""
    return where["property"].split("@", 1)[0]


def _in_loading(layout):
    """The ids of the components inside a ``dcc.Loading`` of ``layout`` (a component or a
    function that builds one)."""
    root = layout() if callable(layout) else layout
    if root is None:
        return set()
    out = set()
    nodes = [root, *(c for _, c in root._traverse_with_paths())]
    for node in nodes:
        if getattr(node, "_type", None) == "Loading":
            for _, c in node._traverse_with_paths():
                cid = getattr(c, "id", None)
                if isinstance(cid, str):
                    out.add(cid)
    return out


def _written_elsewhere(app, mine, side=()):
    """"id.property" of every output of the app's callbacks but those whose output strings are
    in ``mine`` (the answer callback, which answers every view), and of the reactions' ``side``
    outputs (written with set_props, :meth:`Reactions.side_outputs`)."""
    return {*side, *(f"{i}.{p}" for i, p in written_by_callbacks(app, skip=mine))}


def _mark_skippable(app, views, own, side=()):
    """Each view's outputs no other callback or reaction writes (:attr:`View.skippable`): only
    those may be left unsent when the browser already shows their value. ``own``: {view name:
    the output strings of the callbacks that answer for it}; ``side``: the reactions' outputs
    written with set_props."""
    for v in views:
        other = _written_elsewhere(app, own[v.name], side)
        v.skippable[:] = [i for i, k in enumerate(v.output_keys())
                          if v.skip_unchanged and k not in other and not k.startswith("{")]


def _gates_read(app, reactions):
    """{gate id: where it is read} over the app's callbacks and the reactions."""
    out = {}
    for cb in app._callback_list:
        for dep in (*cb.get("inputs", []), *cb.get("state", [])):
            if str(dep["id"]).startswith(ids.GATE_PREFIX):
                out.setdefault(dep["id"], cb["output"][:60])
    for r in reactions:
        for dep in (*r["inputs"], *r["states"]):
            if str(dep.component_id).startswith(ids.GATE_PREFIX):
                out.setdefault(dep.component_id, "a reaction writing "
                               + ", ".join(str(o.component_id) for o in r["outputs"]))
    return out


def _with_client_store(layout, data):
    """``layout`` (a component or a function of none giving one) with the client store
    (``store-client``: the constants and the composed reactions that ``assets/dampviz.js``
    reads) and the sent store as the first children of its root."""
    if layout is None:
        raise ValueError("install: set app.layout first (install adds the client store to it)")

    def with_store(root):
        stores = [dcc.Store(id=ids.STORE_CLIENT, data=data, storage_type="memory"),
                  dcc.Store(id=ids.SENT, data={}, storage_type="memory")]
        kids = getattr(root, "children", None)
        if isinstance(root, html.Div) and isinstance(kids, (list, tuple)):
            root.children = [*stores, *kids]
            return root
        return html.Div([*stores, root])
    if callable(layout):
        def page():
            return with_store(layout())
        page.__name__ = getattr(layout, "__name__", "page")
        page.__doc__ = layout.__doc__
        return page
    return with_store(layout)


def install(app, parts, views, join=None) -> Page:
    """Put ``parts`` (modules with ``register(app, reactions)``), ``views`` (:class:`View`, in
    tab order) and ``join`` (the strip) on ``app``, then compose the browser's reactions: the
    one order that works; the layout (set before) gains the client store those reactions and
    the clientside callbacks read their constants from. Returns the :class:`Page` (also
    ``app.dampviz``)."""
    join = join or Join()
    views = tuple(views)
    for v in views:
        if not isinstance(v, View):
            raise TypeError(f"install: every view must be a View, got {v!r}")
    for what in ("name", "tab"):
        seen = [getattr(v, what) for v in views]
        dup = sorted({x for x in seen if seen.count(x) > 1})
        if dup:
            raise ValueError(f"install: two views with the {what} {dup}")
    reactions = Reactions()
    for part in parts:
        part.register(app, reactions)
    for v in views:
        if v.callbacks is not None:
            v.callbacks(app, reactions)
    keep = _written_elsewhere(app, set())     # the reactions: checked once built, below
    answers, share, relayed = _install_answer(app, views, join, keep, _in_loading(app.layout))
    own = {v.name: {answers} for v in views}
    router_reaction(reactions, [(v.name, v.tab, v.gate_inputs) for v in views], *join.deps())
    owned = {v.gate for v in views}
    for gate, where in _gates_read(app, reactions).items():
        if gate not in owned:
            raise ValueError(f"install: {gate} is read by {where}, but no view owns that gate "
                             f"(a view must be a View in the views list)")
    reactions.build(app)
    _mark_skippable(app, views, own, reactions.side_outputs())
    undeclared = share(_written_elsewhere(app, {answers}, reactions.side_outputs()))
    if undeclared:
        raise ValueError(f"install: {undeclared} are written by the reactions too, so the "
                         "answer must declare them")
    # Dash validates the callbacks against the first layout function's value, kept from the
    # first assignment: forget it, so the layout with the client store is the one validated
    app.validation_layout = None
    app.layout = _with_client_store(app.layout, reactions.client_data())
    page = Page(views=views, join=join, reactions=reactions, relayed=relayed)
    app.dampviz = page
    return page
