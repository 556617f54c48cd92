"""The histogram tab's travel part: damper-travel histograms per corner with the bump-stop gap,
and each corner's contact count and time. Pure builders: a JSON-ready summary in, a figure dict
or table rows out (the histogram view includes them).
"""

from __future__ import annotations

import math

import dampviz as dv
from dampviz.units import MM_PER_IN

from dash import Input, Output, dcc, html

from .. import carcheck, htmltext, ids
from ..style import (AXLE_COLOURS, CORNER_COLOURS, GREY, axis, base_layout, compact,
                     empty_figure, graph, new_figure)

#: the bump-stop gap's line
GAP_COLOUR = "#b3261e"
_PANEL = {"front": ("x", "y", [0.0, 0.47]), "rear": ("x2", "y2", [0.53, 1.0])}
_DASH = {"FL": "solid", "FR": "dash", "RL": "solid", "RR": "dash"}


def travel_summary(tr):
    """JSON-ready summary of a :class:`dampviz.TravelHistogramSet` (mm at the damper)."""
    out = {"edges_mm": compact(tr.edges_m * 1e3, 6), "reference": tr.reference,
           "selection": tr.selection, "included": tr.included_text, "notes": list(tr.notes),
           "source": tr.source, "corners": {}}
    for c, h in tr.corners.items():
        out["corners"][c] = {
            "percent": compact(h.percent), "static_mm": h.static_m * 1e3,
            "min_mm": h.min_m * 1e3, "max_mm": h.max_m * 1e3, "p99_mm": h.p99_m * 1e3,
            "p01_mm": h.p01_m * 1e3,
            "gap_mm": None if h.bump_stop_gap_m is None else h.bump_stop_gap_m * 1e3,
            "contacts": h.contact_count, "contact_s": h.contact_time_s,
            "contact_pct": h.contact_pct,
            "beyond_mm": None if h.max_beyond_gap_m is None else h.max_beyond_gap_m * 1e3,
            "total_s": h.total_time_s, "text": h.contact_text}
    return out


def travel_figure(s, units="si"):
    """Travel histograms: front corners (blue) and rear corners (orange) in two panels, step
    lines of % of time per bin over travel from static [mm or in at the damper, bump +], the
    axle's bump-stop gap as a red line with its contact count."""
    f, lu, dec = (1.0, "mm", 1) if units == "si" else (1.0 / MM_PER_IN, "in", 3)
    edges = [e * f for e in s["edges_mm"]]
    centres = [0.5 * (a + b) for a, b in zip(edges[:-1], edges[1:])]
    fig = new_figure()
    traces, shapes, notes = [], [], []
    top = {a: 0.0 for a in dv.AXLES}
    for c, d in s["corners"].items():
        axle = dv.AXLE_OF[c]
        xa, ya, _dom = _PANEL[axle]
        top[axle] = max(top[axle], max(d["percent"]))
        traces.append(dict(type="scatter", x=centres, y=d["percent"], mode="lines",
                           line=dict(shape="hvh", color=CORNER_COLOURS[c], dash=_DASH[c],
                                     width=1.8),
                           name=c, xaxis=xa, yaxis=ya,
                           hovertemplate=(f"%{{x:.{dec}f}} {lu}: %{{y:.2f}} % of the time"
                                          f"<extra>{c}</extra>")))
    for axle, (xa, ya, dom) in _PANEL.items():
        gaps = {c: d["gap_mm"] for c, d in s["corners"].items() if dv.AXLE_OF[c] == axle}
        gap = next((g for g in gaps.values() if g is not None), None)
        y_hi = top[axle] * 1.12 or 1.0
        shapes.append(dict(type="line", x0=0, x1=0, y0=0, y1=1, xref=xa, yref=f"{ya} domain",
                           line=dict(color=GREY, width=1, dash="dot")))
        if gap is not None:
            gx = gap * f
            shapes.append(dict(type="line", x0=gx, x1=gx, y0=0, y1=1, xref=xa,
                               yref=f"{ya} domain", line=dict(color=GAP_COLOUR, width=1.6)))
            counts = ", ".join(f"{c} {d['contacts']}" for c, d in s["corners"].items()
                               if dv.AXLE_OF[c] == axle and d["contacts"] is not None)
            notes.append(dict(x=gx, y=1.0, xref=xa, yref=f"{ya} domain", xanchor="left",
                              yanchor="top", xshift=3, showarrow=False,
                              text=f"bump stop {gap * f:.{dec}f} {lu}<br>contacts: {counts}",
                              font=dict(size=10, color=GAP_COLOUR),
                              bgcolor="rgba(255,255,255,0.8)"))
    fig.add_traces(traces)
    lay = {}
    for axle, (xa, ya, dom) in _PANEL.items():
        lay["xaxis" + xa[1:]] = axis(domain=dom, anchor=ya,
                                     title=dict(text=f"<b>{axle}</b>: damper travel from "
                                                     f"static [{lu}], bump +",
                                                font=dict(color=AXLE_COLOURS[axle])))
        lay["yaxis" + ya[1:]] = axis(anchor=xa, rangemode="tozero",
                                     title=dict(text="time [%]") if axle == "front" else None)
    base_layout(fig, "Damper travel at the damper, with the bump-stop gaps",
                subtitle=f"{s['source']} · {s['selection']} ({s['included']}) · static = 0: "
                         f"{s['reference']}",
                shapes=shapes, annotations=notes, hovermode="x unified",
                margin=dict(l=64, t=56, b=48), **lay)
    return fig


def contact_rows(s, units="si"):
    """One row per corner for the contact table: (corner, static, range, p99, gap, contacts,
    time, share) as text, in mm or in."""
    f, lu, dec = (1.0, "mm", 1) if units == "si" else (1.0 / MM_PER_IN, "in", 3)
    rows = []
    for c, d in s["corners"].items():
        def x(v):
            return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) \
                else f"{v * f:.{dec}f}"
        gap = "not set" if d["gap_mm"] is None else f"{x(d['gap_mm'])} {lu}"
        if d["contacts"] is None:
            n = t = share = "–"
        else:
            n = str(d["contacts"])
            t = f"{d['contact_s']:.2f} s"
            share = f"{d['contact_pct']:.2f} %"
        rows.append((c, f"{x(d['static_mm'])} {lu}", f"{x(d['min_mm'])} … {x(d['max_mm'])} {lu}",
                     f"{x(d['p99_mm'])} {lu}", gap, n, t, share))
    return rows


CONTACT_HEADER = ("corner", "static (log)", "travel min … max", "99 % below", "bump-stop gap",
                  "contacts", "contact time", "of the time")


REFERENCE_OPTIONS = [{"label": "the log's zero", "value": "logged"},
                     {"label": "car standing still", "value": "stationary"},
                     {"label": "median (dynamic ride position)", "value": "median"}]
#: the default bin width [mm at the damper]
DEFAULT_BIN_MM = 1.0


def layout():
    """The travel part of the histogram tab (a list of components)."""
    return [html.Details(id=ids.TRAVEL_PART, className="hist-extra", open=True,
                         **{"data-seen-store": ids.STORE_HIST_SEEN, "data-seen-key": "travel"},
                         children=[
        html.Summary("Damper travel and bump-stop contact (the bump-stop gaps: vehicle panel)"),
        html.Div(className="view-controls", children=[
            html.Span("static position", className="unit"),
            dcc.RadioItems(id=ids.TRAVEL_REFERENCE, value="logged", inline=True,
                           className="radio", options=REFERENCE_OPTIONS),
            html.Span("bin width", className="unit"),
            dcc.Input(id=ids.TRAVEL_BIN, type="number", value=DEFAULT_BIN_MM, debounce=True,
                      min=carcheck.TRAVEL_BIN_RANGE_MM[0], max=carcheck.TRAVEL_BIN_RANGE_MM[1],
                      step=0.1, className="num-input small"),
            html.Span("mm at the damper", className="unit")]),
        html.Div(id=ids.TRAVEL_INFO, className="info-line"),
        graph(ids.GRAPH_TRAVEL, "380px", lazy=True),
        htmltext.block(ids.TABLE_TRAVEL, className="hist-corners")])]


OUTPUTS = (Output(ids.GRAPH_TRAVEL, "figure"), Output(ids.TRAVEL_INFO, "children"),
           Output(ids.TABLE_TRAVEL, "children"))
INPUTS = (Input(ids.TRAVEL_REFERENCE, "value"), Input(ids.TRAVEL_BIN, "value"))


def contact_table(s, units="si"):
    """The contact table (html), a row per corner in its axle's colour."""
    rows = [html.Tr(className=dv.AXLE_OF[r[0]], children=[html.Td(html.B(r[0]))] +
                    [html.Td(v) for v in r[1:]]) for r in contact_rows(s, units)]
    return html.Table(className="data-table travel-contacts", children=[
        html.Thead(html.Tr([html.Th(h) for h in CONTACT_HEADER])), html.Tbody(rows)])


def info_text(s, label, warnings=()):
    """The travel info line: data, selection, reference, notes."""
    parts = [label, s["selection"], f"{s['included']} included",
             f"static position: {s['reference']}"]
    gaps = [d["gap_mm"] for d in s["corners"].values()]
    if all(g is None for g in gaps):
        parts.append("no bump-stop gap set: type one per axle in the vehicle panel "
                     "(“bump-stop gap”) to count contacts")
    parts += [f"⚠ {w}" for w in [*s["notes"], *warnings]]
    return " · ".join(p for p in parts if p)


def update(gate, view, reference, bin_value, units="si"):
    """(figure, info, table) of the travel part for the histogram tab's choices ``view``
    (:func:`histchoices.hist_view`); ``bin_value`` [mm at the damper] (the field stays in mm
    in either units; the figure and table follow ``units``)."""
    try:
        got = carcheck.travel(gate.session, view, reference or "logged",
                              DEFAULT_BIN_MM if bin_value is None else bin_value)
    except dv.DampvizError as err:          # this part only: the histograms above stay
        return empty_figure(str(err)), f"⚠ {err}", ""
    if got is None:
        msg = "no log uploaded yet: the travel histograms show the uploaded log"
        return empty_figure(msg), msg, ""
    tr, label, warn = got
    s = travel_summary(tr)
    s["source"] = label
    return (travel_figure(s, units), info_text(s, label, warn),
            htmltext.page(contact_table(s, units)))
