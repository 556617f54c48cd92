"""The gates that keep hidden views quiet: what a gate carries, how it is read, and the one
clientside reaction that writes them.

The answer callback (every view's one server callback) reads a view's gate store (a State)
instead of the session stores, and runs on the kick store (:func:`kick_input`, naming the view
it kicks): both are written in the browser, by one clientside reaction (:func:`router_reaction`),
only for the open tab's view, so a change sends no request for a hidden view, and opening a tab
sends one (:mod:`dampviz.dashboard.framework` makes a gate for every view, and the one kick).
A slider move writes the open gate but no kick: the answer callback, an Input of which the
slider is, answers it from the same stores.
"""

from __future__ import annotations

from dash import Input, Output, State, dcc
from dash.exceptions import PreventUpdate

from dampviz.errors import DampvizError

from . import ids
from .reactions import clientside
from .session import SLOTS

#: what a gate may hold
GATE_KEYS = frozenset(("setup", "baseline", "baselines", "units", "options", "view",
                       "strip"))


def gate_store(name):
    """The view's gate store (in the layout once per view)."""
    return dcc.Store(id=ids.gate(name), storage_type="memory")


def kick_store():
    """The kick store (in the layout once): {"view": the view's name, "n": a count}, the
    answer callback's trigger for the view it names. One store for every view: each store a
    reaction declares is a store update on every call of the composed callback."""
    return dcc.Store(id=ids.KICK, storage_type="memory")


def router_reaction(reactions, gates, strip_inputs=(), strip_states=()):
    """Register the one clientside reaction that writes every gate (``router`` in
    assets/dampviz.js): the open tab's gate gets the session, baselines, options, units, what
    the summary strip reads ("strip") and its own choices ("view"); the others get no_update.
    The kick store (:func:`kick_input`, the answer callback's trigger) gets the open view's name
    and a new count too, unless the change is a slider move (the relay's reaction wrote the
    last move in the same call): the answer callback has answered that
    (:mod:`dampviz.dashboard.framework`). One callback per change instead of one per view keeps
    the renderer's work per change small; the kernels' flag (:mod:`warmup`) rewrites the open tab's gate when it turns true, so a view that
    answered "preparing" draws. ``gates`` = [(view name, tab id, the view's gate_inputs)], in
    tab order; the strip's values (``strip_inputs`` then ``strip_states``) ride in every gate as
    its "strip" list."""
    gates = [(n, tab, list(vi)) for n, tab, vi in gates]
    reactions.const("gates", [[tab, len(vi), n] for n, tab, vi in gates])
    reactions.const("SLOTS", list(SLOTS))
    reactions.const("MOVE_PROP", f"{ids.STORE_LAST_MOVE}.data")
    reactions.react(
        clientside("router"), [*[Output(ids.gate(n), "data") for n, _t, _v in gates],
                               Output(ids.KICK, "data", allow_duplicate=True)],
        [Input(ids.STORE_SETUP, "data"), Input(ids.STORE_BASELINE, "data"),
         Input(ids.STORE_BASELINES, "data"), Input(ids.STORE_OPTIONS, "data"),
         Input(ids.RADIO_UNITS, "value"), Input(ids.TABS, "value"),
         Input(ids.STORE_KERNELS, "data"), Input(ids.STORE_LAST_MOVE, "data"),
         *[i for _n, _t, vi in gates for i in vi], *strip_inputs], list(strip_states))


def gate_input(name):
    return Input(ids.gate(name), "data")


def kick_input():
    """The answer callback's Input for a view's gate written by anything but a slider move:
    the kick store, naming the view (its gate is a State of the callback)."""
    return Input(ids.KICK, "data")


def read_gate(g):
    """(session, baseline session or None, options) of a gate's data. A gate never written
    (the view's tab not opened yet, its own control set by a session restore) stops the
    callback: the view draws when its tab opens."""
    if g is None:
        raise PreventUpdate
    keys = set(g) if isinstance(g, dict) else set()
    if not {"setup", "baseline", "options"} <= keys <= GATE_KEYS:
        raise DampvizError(f"view input must hold setup, baseline and options (and optionally "
                           f"baselines, units, view), got "
                           f"{sorted(g) if isinstance(g, dict) else type(g).__name__}")
    return g["setup"], g["baseline"], g["options"]


def gate_baselines(g):
    """The pinned baselines carried in a gate: [(slot, session, label)] in slot order A, B, C
    (the sessions are validated by the core where they are used). A gate without pins (an
    older page) gives its single baseline as slot A."""
    pins = g.get("baselines")
    if pins is None:
        b = g.get("baseline")
        return [("A", b, "")] if b else []
    if not isinstance(pins, list) or len(pins) > len(SLOTS):
        raise DampvizError(f"view input: baselines must be a list of at most {len(SLOTS)} pins")
    out = []
    for p in pins:
        if not (isinstance(p, dict) and p.get("slot") in SLOTS and isinstance(p.get("session"),
                                                                               dict)):
            raise DampvizError("view input: each baseline must be {slot: A|B|C, session, label}")
        if any(p["slot"] == o[0] for o in out):
            raise DampvizError(f"view input: baseline {p['slot']} given twice")
        out.append((p["slot"], p["session"], str(p.get("label") or "")[:200]))
    return sorted(out)


def gate_units(g):
    """The units switch carried in a gate: "si" (default) or "imperial"."""
    u = g.get("units", "si")
    if u not in ("si", "imperial"):
        raise DampvizError(f"view input: units must be 'si' or 'imperial', got {u!r}")
    return u


def gate_view(g, n):
    """The view's own choices carried in its gate (``n`` values)."""
    v = g.get("view")
    if not isinstance(v, list) or len(v) != n:
        raise DampvizError(f"view input must carry {n} view choices, got {v!r}")
    return v


def gate_strip(g, n):
    """The summary strip's values carried in a gate (``n`` values; the strip's
    :meth:`~dampviz.dashboard.framework.Join.deps`)."""
    v = g.get("strip")
    if not isinstance(v, list) or len(v) != n:
        raise DampvizError(f"view input must carry {n} summary values, got "
                           f"{type(v).__name__ if not isinstance(v, list) else len(v)}")
    return v


def session_state():
    """States of a button callback that works on the current session and options."""
    return State(ids.STORE_SETUP, "data"), State(ids.STORE_OPTIONS, "data")
