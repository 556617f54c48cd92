"""The summary strip on every view's answer: :func:`view_callback` registers a view's server
callback with the strip and the slider readouts appended, so a slider move is one request and
one answer (the strip, the readouts and the view painted together; with two answers the
second waited in the browser while Plotly drew the first).

The numbers come from the gate (:mod:`views`), which carries what the strip reads beside the
session: the histogram choices (its LS shares are the histogram view's), the last slider move
(the lap prefetch's hint) and the "compare with" choice. The strip's builders are in
:mod:`dampviz.dashboard.summary`.
"""

from __future__ import annotations

import functools
import hashlib

from dash import Output, State, callback_context, no_update

from .. import htmltext, ids, logdata, services
from .. import session as sess
from ..memo import Memo
from ..summary import (AXLE_READOUTS, CORNER_READOUTS, readouts, reference_slot,
                       summary_children)
from . import gate_baselines, gate_strip, gate_units, read_gate, register_strip
from .histchoices import hist_view, view_inputs

#: what the strip reads beside the gate's session: the histogram choices (its LS shares are
#: the histogram view's), then, as states, the last slider move (the lap prefetch's hint) and
#: the "compare with" choice (the Δ's reference)
_N_CHOICES = len(view_inputs())


def strip_outputs():
    """The outputs every view's callback adds for the strip (:func:`view_callback`): the strip
    and the readout line under every slider."""
    return [Output(ids.SUMMARY_STRIP, "children", allow_duplicate=True),
            Output(AXLE_READOUTS, "children", allow_duplicate=True),
            Output(CORNER_READOUTS, "children", allow_duplicate=True)]


def view_callback(app, *deps, **kwargs):
    """``app.callback`` for a view that answers the summary strip and the slider readouts too,
    so a slider move is one request and one answer (the strip and the view painted together).

    ``deps`` are the view's own Outputs, then its Inputs and States, one of them its gate
    (:func:`views.gate_input`); the decorated function returns the view's outputs as for
    ``app.callback`` and the strip's values are appended from the gate. The strip's outputs are
    shared by every view (``allow_duplicate``), so the callback must not run at page load
    (``prevent_initial_call``; the gate's first write runs it)."""
    outs = [d for d in deps if isinstance(d, Output)]
    others = [d for d in deps if not isinstance(d, Output)]
    args = [d for d in others if not isinstance(d, State)] + \
        [d for d in others if isinstance(d, State)]
    gate_at = [i for i, d in enumerate(args) if str(d.component_id).startswith(ids.GATE_PREFIX)]
    if len(gate_at) != 1:
        raise ValueError("view_callback: the view must take exactly one gate")
    kwargs.setdefault("prevent_initial_call", True)

    def deco(fn):
        # this view's answers, by all they depend on; under gunicorn also in the workers' shared
        # tier (a few tens of kB each), so the next click prefetched by one worker is ready
        # in the other
        answers = Memo(ANSWERS_KEPT, shared=f"answer:{fn.__module__}.{fn.__name__}")
        services.MEMOS = services.MEMOS + (answers,)

        def answer(values, out_ids):
            """The view's outputs and the strip's, for ``values`` (memoised)."""
            def compute():
                res = fn(*values)
                res = (res,) if len(outs) == 1 else tuple(res)
                return (*res, *strip_values(values[gate_at[0]], *out_ids[-2:]))
            return answers.get(answer_key(values, gate_at[0], out_ids), compute)

        @functools.wraps(fn)
        def run(*values):
            out_ids = [[x["id"] for x in o] if isinstance(o, list) else o["id"]
                       for o in callback_context.outputs_list]
            out_ids.append(sorted(t["prop_id"] for t in callback_context.triggered or []))
            out_ids = out_ids[-1:] + out_ids[:-1]           # the trigger first, the ids after
            g = values[gate_at[0]]
            res = answer(values, out_ids)

            def view_of(s2):
                """This view's answer for the next click's session (the prefetch's guess),
                kept with the answers: the move that asks for it finds it ready."""
                again = list(values)
                again[gate_at[0]] = dict(g, setup=s2)
                answer(again, out_ids)
            prefetch(g, view_of)
            return res
        app.callback(*outs, *strip_outputs(), *others, **kwargs)(run)
        return fn
    return deco


#: answers kept per view and process (measured 2-65 kB each: figures and small tables)
ANSWERS_KEPT = 8


def answer_key(values, gate_at, out_ids):
    """What a view's answer depends on: its input values with the gate's last slider move left
    out (only the prefetch reads it), the output ids (the readouts under the sliders) and the
    trigger. A view is a pure function of these (the server keeps no user state), so an answer
    given once is given again from the memo: a move back, an undo, a restored session."""
    g = values[gate_at]
    if isinstance(g, dict) and isinstance(g.get("strip"), list) and \
            len(g["strip"]) == _N_CHOICES + 2:
        strip = list(g["strip"])
        strip[_N_CHOICES] = None
        values = list(values)
        values[gate_at] = dict(g, strip=strip)
    text = sess.fingerprint(list(values), out_ids)
    return hashlib.sha256(text.encode()).hexdigest()


def strip_deps():
    """(inputs, states) whose values every gate carries for the strip, in its "strip" list's
    order: the histogram choices, then the last slider move and the "compare with" choice."""
    return view_inputs(), [State(ids.STORE_LAST_MOVE, "data"),
                           State(ids.RADIO_BASELINE_REF, "value")]


def strip_list(value_of):
    """A gate's "strip" list as the browser builds it, from ``value_of(component_id, prop)``
    (tests and benchmarks that post a view's request by hand)."""
    inputs, states = strip_deps()
    return [value_of(d.component_id, d.component_property) for d in (*inputs, *states)]


def register(app):
    register_strip(app, *strip_deps())


def strip_values(g, axle_ids, corner_ids):
    """(strip, axle readouts, corner readouts) for a gate's data: the current session's R, CPL
    and front LS shares with their change from the reference baseline, and the readout line
    under each slider of ``axle_ids`` and ``corner_ids`` (the pattern ids of the callback's last
    two outputs, :func:`strip_outputs`)."""
    s, b, o = read_gate(g)
    if "strip" not in g:                    # a gate of an older page: the strip stays as it is
        return no_update, [no_update] * len(axle_ids), [no_update] * len(corner_ids)
    units = gate_units(g)
    *choices, _last_move, ref = gate_strip(g, _N_CHOICES + 2)
    view = hist_view(*choices)
    m = services.metrics(s, o)
    bm = services.metrics(b, o) if b else None
    cur = logdata.histograms(s, o, view)
    base = logdata.histograms(b, o, view) if b and view["source"] == "lap" else None
    setup = services.setup_of(s)
    ref = reference_slot([p[0] for p in gate_baselines(g)], ref) if b else None
    return (htmltext.page(summary_children(m, bm, cur, base, units, ref)),
            readouts(setup, axle_ids, units), readouts(setup, corner_ids, units))


def prefetch(g, view_of=None):
    """The engineer often clicks on the same way: start the next click's lap, strip numbers and
    (``view_of(session)``) open view in the background (:func:`services.prefetch_next`), from
    the gate's last slider move. A gate without the strip's values starts nothing."""
    if not isinstance(g, dict) or "strip" not in g:
        return
    s, _b, o = read_gate(g)
    *choices, last_move, _ref = gate_strip(g, _N_CHOICES + 2)
    view = hist_view(*choices)

    def then(s2):
        logdata.histograms(s2, o, view)
        if view_of is not None:
            view_of(s2)
    services.prefetch_next(s, o, last_move, then=then)
