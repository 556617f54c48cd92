"""The look shared by every view: colours, the figure scaffold, and the graph component.

Colours are the same everywhere: front blue, rear orange, body modes green/purple; the pinned
baseline is the same hue, dashed. Every axis carries its unit; every trace hovers its value.
"""

from __future__ import annotations

import numpy as np
import plotly.io as pio
from dash import dcc, html

from . import cache

FRONT = "#1565c0"
REAR = "#e65100"
HEAVE = "#2e7d32"
PITCH = "#7b1fa2"
GREY = "#607080"
CORNER_COLOURS = {"FL": FRONT, "FR": "#42a5f5", "RL": REAR, "RR": "#ffa040"}
AXLE_COLOURS = {"front": FRONT, "rear": REAR}
# baseline over histogram bars of the same hue: a darker shade of it, dashed
BASE_DARK = {"F": "#0a2f5c", "R": "#7a2b00"}
BASE_DASH = "dash"
#: line dash of each baseline slot (the current setup is solid) and its name in labels
SLOT_DASH = {"A": "dash", "B": "dot", "C": "dashdot"}
SLOT_DASH_NAMES = {"A": "dashed", "B": "dotted", "C": "dash-dot"}
#: marker of a baseline slot's point (the current setup's is a filled circle)
SLOT_MARKER = {"A": "circle-open", "B": "square-open", "C": "diamond-open"}
#: opacity of a baseline's lines (the current setup's are opaque)
BASE_OPACITY = 0.75


def slot_legend(slots, xaxis="x", yaxis="y"):
    """One legend entry per pinned baseline slot (a grey line in the slot's dash style): the
    slot's traces go into its legend group with no entry of their own, so three baselines add
    three entries, not three per curve, and a click on the entry hides the whole baseline."""
    return [dict(type="scatter", x=[None], y=[None], mode="lines", xaxis=xaxis, yaxis=yaxis,
                 name=f"baseline {slot}", legendgroup=f"baseline {slot}", hoverinfo="skip",
                 line=dict(color=GREY, dash=SLOT_DASH[slot], width=1.6))
            for slot in sorted(slots)]


def slot_of(suffix):
    """The slot letter of a :func:`baseline_series` legend suffix (None for the current)."""
    return suffix.rsplit(" ", 1)[-1] if suffix else None


def baseline_series(baselines):
    """(legend suffix, series, dash, opacity) of each pinned baseline, in slot order: ``baselines``
    is {slot: series} (a bare series, not keyed by slot, is baseline A; None or {} is none)."""
    if not baselines:
        return []
    if not set(baselines) <= set(SLOT_DASH):
        baselines = {"A": baselines}
    return [(f" · baseline {slot}", baselines[slot], SLOT_DASH[slot], BASE_OPACITY)
            for slot in sorted(baselines) if baselines[slot]]
# header of an "x unified" hover box on a frequency axis (the raw x had no unit: "2.392902")
HZ_HOVER_TITLE = dict(text="f = %{x:.3g} Hz")
N_PER_LBF = 4.4482216152605
MM_PER_IN = 25.4

FONT = dict(family="Inter, 'Segoe UI', Roboto, Helvetica, Arial, sans-serif", size=12,
             color="#1d2733")
#: ``ticklabeloverflow="allow"``: plotly's default hides a tick label that pokes past the
#: graph's edge, and to know which it measures every label of every axis on every repaint
#: (a forced layout each); the margins keep the labels inside anyway
AXIS = dict(showline=True, linecolor="#9aa5b1", mirror=True, gridcolor="#e8ecf0",
             zeroline=False, ticks="outside", tickcolor="#9aa5b1", ticklen=3,
             ticklabeloverflow="allow")


def _template():
    """plotly's "plotly_white" template as plain JSON, with the trace defaults of the types used
    here only (a figure sent as a dict must carry its template: plotly.js knows no names)."""
    t = pio.templates["plotly_white"].to_plotly_json()
    # no polar, ternary, 3-D or map subplots here: their defaults would only travel and be
    # merged on every repaint
    lay = {k: v for k, v in t["layout"].items() if k not in ("polar", "ternary", "scene", "geo",
                                                               "mapbox")}
    return {"layout": lay, "data": {k: t["data"][k] for k in ("scatter", "bar", "contour")}}


TEMPLATE = _template()


class Figure(dict):
    """A plotly figure as a plain dict ({"data": [...], "layout": {...}}), built without
    plotly.py's figure objects (ten times faster than ``go.Figure`` for these sizes; the tests
    check every builder's output by loading it into ``go.Figure``, which validates it)."""

    def __init__(self):
        super().__init__(data=[], layout={})

    def add_trace(self, trace):
        self["data"].append(trace)
        return self

    def add_traces(self, traces):
        self["data"].extend(traces)
        return self

    def update_layout(self, **kw):
        if kw.get("template") == "plotly_white":
            kw["template"] = TEMPLATE
        self["layout"].update(kw)
        return self


def new_figure():
    """An empty :class:`Figure`."""
    return Figure()


def axis(**kw):
    return {**AXIS, **kw}


#: the mode bar stands upright in the top right corner of the graph, in the right margin
#: (MODEBAR_MARGIN wide), so it never lies over a title, a legend or a plot; four buttons
#: (PNG, zoom, pan, reset axes) keep it short
MODEBAR = dict(orientation="v", bgcolor="rgba(255,255,255,0.85)")
MODEBAR_MARGIN = 40
MODEBAR_REMOVE = ["lasso2d", "select2d", "zoomIn2d", "zoomOut2d", "autoScale2d",
                  "toggleSpikelines", "hoverClosestCartesian", "hoverCompareCartesian"]
#: the legend: one or more rows at the bottom of the graph (the graph's container), below the
#: x axis title; plotly reserves that room, so the plot shrinks instead of the legend covering
#: the title, the axes or the curves
LEGEND_BELOW = dict(orientation="h", xref="paper", x=0, xanchor="left", yref="container", y=0,
                    yanchor="bottom", font=dict(size=11), bgcolor="rgba(255,255,255,0)",
                    tracegroupgap=4)
# the name the views import (legends used to sit inside the plot area, over the curves)
LEGEND_INSIDE = LEGEND_BELOW
#: characters per title line and subtitle line: a graph in a column of two at 1366 px is about
#: 460 px wide, one across the main area at least 900 px
TITLE_CHARS = {"narrow": (66, 80), "wide": (130, 160)}


def wrap(text, width):
    """``text`` broken into lines of at most ``width`` characters at spaces (plotly's ``<br>``):
    a title never runs under the mode bar or out of the graph."""
    if not text or len(text) <= width or "<br>" in text:
        return text
    lines, line = [], ""
    for word in text.split(" "):
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    lines.append(line)
    return "<br>".join(lines)


def split_title(title, width):
    """(first line, rest) of a title at most ``width`` characters on its first line: broken at
    its last " — ", ": " or " (" that fits, else at a space; rest "" when it fits."""
    if len(title) <= width:
        return title, ""
    for sep, keep in ((" — ", ""), (": ", ""), (" (", "(")):
        i = title.rfind(sep, 0, width + 1)
        if i > width // 3 and title.count("(", 0, i) == title.count(")", 0, i):
            return title[:i], keep + title[i + len(sep):]
    head, _, rest = wrap(title, width).partition("<br>")
    return head, rest.replace("<br>", " ")


def base_layout(fig, title=None, legend=None, subtitle=None, narrow=False, **kw):
    """The shared scaffold: title (and subtitle) in the top left, the plot below them (the top
    margin grows to fit them), the legend below the plot, the mode bar upright in the right
    margin. ``narrow``: the graph sits in a column of two (titles wrap sooner)."""
    margin = dict(l=64, r=MODEBAR_MARGIN, t=24, b=48)
    margin.update(kw.pop("margin", None) or {})
    margin["r"] = max(margin["r"], MODEBAR_MARGIN)
    lay = dict(template="plotly_white", font=FONT, margin=margin,
               legend=legend or LEGEND_BELOW, modebar=MODEBAR,
               hovermode="x unified", uirevision="keep")
    if title:
        t_chars, s_chars = TITLE_CHARS["narrow" if narrow else "wide"]
        # plotly sets a title of several lines above its anchor: the title keeps one line,
        # and what does not fit goes first into the subtitle, which wraps
        head, rest = split_title(title, t_chars)
        subtitle = " · ".join(p for p in (rest, subtitle) if p).replace("<br>", " ")
        lay["title"] = dict(text=head, x=0, xref="container", xanchor="left",
                            y=1, yref="container", yanchor="top", automargin=True,
                            pad=dict(l=10, t=6, b=6), font=dict(size=13))
        if subtitle:
            lay["title"]["subtitle"] = dict(text=wrap(subtitle, s_chars),
                                            font=dict(size=11, color=GREY))
    lay.update(kw)
    fig.update_layout(**lay)
    return fig


def empty_figure(message="computing…"):
    """A blank figure carrying a message (used while computing or when a core is missing)."""
    fig = new_figure()
    fig.update_layout(template="plotly_white", margin=dict(l=10, r=MODEBAR_MARGIN, t=10, b=10),
                      modebar=MODEBAR,
                      xaxis=dict(visible=False), yaxis=dict(visible=False),
                      annotations=[dict(text=message, x=0.5, y=0.5, xref="paper", yref="paper",
                                        showarrow=False, font=dict(size=14, color=GREY))])
    return fig



GRAPH_CONFIG = {"displaylogo": False, "responsive": True, "modeBarButtonsToRemove": MODEBAR_REMOVE,
                "toImageButtonOptions": {"format": "png", "scale": 2}}


def graph(graph_id, height="100%", message="computing…", lazy=False, second=False):
    """A dcc.Graph of a view, with the common config and a placeholder message. ``lazy``: a
    graph usually below the fold, drawn only when it comes near the viewport (the newest figure
    it was given; ``assets/lazygraph.js``), so a slider move does not wait on it. ``second``: a
    graph beside the one the view is about, drawn one animation frame after it (the newest
    figure it was given), so the main graph paints first."""
    cls = "graph" + (" lazy-graph" if lazy else "") + (" second-graph" if second else "")
    return dcc.Graph(id=graph_id, figure=empty_figure(message), config=GRAPH_CONFIG,
                     className=cls, style={"height": height})


def upload_box(upload_id, label, class_name="upload-mini"):
    """A small upload field capped at the server's upload limit (the layout's widget; the
    uploads' callbacks are in :mod:`uploads`)."""
    return dcc.Upload(id=upload_id, children=html.Span(label), className=class_name,
                      max_size=cache.MAX_UPLOAD_BYTES, multiple=False,
                      style_reject={"borderColor": "#b3261e", "color": "#b3261e"})


def compact(values, digits=4):
    """``values`` rounded to ``digits`` significant digits, as a list (a smaller JSON payload:
    a figure needs no more than the screen shows)."""
    a = np.asarray(values, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        mag = np.where(np.isfinite(a) & (a != 0), np.floor(np.log10(np.abs(a))), 0.0)
        scale = 10.0 ** (digits - 1 - mag)
        out = np.where(np.isfinite(a), np.round(a * scale) / scale, a)
    return out.tolist()
