"""The summary strip and the slider readouts on every view's answer: :data:`STRIP`, the
:class:`~dampviz.dashboard.framework.Join` that :func:`~dampviz.dashboard.framework.install`
appends to every view's callback, so a slider move is one request and one answer (the strip, the
readouts and the view painted together; with two answers the second waited in the browser while
Plotly drew the first).

The numbers come from the gate, which carries what the strip reads beside the session
(:func:`strip_deps`): the histogram choices (its LS shares are the histogram view's), the last
slider move (the prefetch's hint, left out of the answers' keys) and the "compare with" choice.
The strip's builders are in :mod:`dampviz.dashboard.summary`.
"""

from __future__ import annotations

from dash import Output, State, no_update

from .. import htmltext, ids, logdata, services
from ..framework import Join
from ..summary import (AXLE_READOUTS, CORNER_READOUTS, readouts, reference_slot,
                       summary_children, zeta_item)
from . import gate_baselines, gate_strip, gate_units, read_gate
from ..histchoices import hist_view, view_inputs

#: what the strip reads beside the gate's session: the histogram choices (its LS shares are
#: the histogram view's), then, as states, the last slider move (the prefetch's hint) and
#: the "compare with" choice (the Δ's reference)
_N_CHOICES = len(view_inputs())


def strip_outputs():
    """The outputs every view's callback adds for the strip: the strip and the readout line
    under every slider (shared by every view: ``allow_duplicate``)."""
    return [Output(ids.SUMMARY_STRIP, "children", allow_duplicate=True),
            Output(AXLE_READOUTS, "children", allow_duplicate=True),
            Output(CORNER_READOUTS, "children", allow_duplicate=True)]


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
    zeta = zeta_item(services.damping_ratios(s, o))          # ζ at a glance
    return (htmltext.page([*summary_children(m, bm, cur, base, units, ref), zeta]),
            readouts(setup, axle_ids, units), readouts(setup, corner_ids, units))


def answer_gate(g):
    """What of a gate's data a view's answer depends on: all of it but the last slider move
    (only the prefetch reads it). The gate itself is not edited."""
    if isinstance(g, dict) and isinstance(g.get("strip"), list) and \
            len(g["strip"]) == _N_CHOICES + 2:
        strip = list(g["strip"])
        strip[_N_CHOICES] = None
        return dict(g, strip=strip)
    return g


def last_move(g):
    """The last slider move a gate carries (the prefetch's hint), or None."""
    if isinstance(g, dict) and isinstance(g.get("strip"), list) and \
            len(g["strip"]) == _N_CHOICES + 2:
        return g["strip"][_N_CHOICES]
    return None


class Strip(Join):
    """The summary strip and the slider readouts, joined to every view's answer."""

    def outputs(self):
        return strip_outputs()

    def deps(self):
        return strip_deps()

    def values(self, g, out_ids):
        axle_ids, corner_ids = out_ids[-2:]
        return strip_values(g, axle_ids, corner_ids)

    def key(self, g):
        return answer_gate(g)

    def hint(self, g):
        return last_move(g)

    def stable(self, output_id):
        # the strip and the axle sliders' readouts are in the layout for the page's life; the
        # corner readouts are re-made with the per-corner cards
        return output_id == ids.SUMMARY_STRIP or (isinstance(output_id, dict)
                                                   and "axle" in output_id)


#: the strip's join (:func:`dampviz.dashboard.framework.install`)
STRIP = Strip()
