"""The histogram tab's laps part: the lap table of one log (lap time, per-corner LS/HS shares, RMS,
verdict per lap, the fastest lap marked) and the chosen laps' damper-velocity histograms
overlaid. Pure builders: a JSON-ready summary in, table children or a figure dict out (the
histogram view includes them).
"""

from __future__ import annotations

from dash import Input, Output, dcc, html

from dampviz.errors import DampvizError
from dampviz.units import display

from .. import carcheck, htmltext, ids
from ..style import (CORNER_COLOURS, GREY, axis, base_layout, compact, empty_figure, graph,
                     new_figure)

#: colours of the overlaid laps, in lap order (the fastest lap is drawn black and thicker); not
#: the front blue or rear orange, which mean an axle everywhere else
LAP_COLOURS = ("#2e7d32", "#7b1fa2", "#00838f", "#ad1457", "#6d4c41", "#9e9d24", "#5c6bc0",
               "#f9a825", "#546e7a", "#c2185b")
FASTEST_COLOUR = "#111111"
FASTEST_MARK = "★"
_PANELS = {"FL": ("x", "y", [0.0, 0.47], [0.56, 1.0]), "FR": ("x2", "y2", [0.53, 1.0], [0.56, 1.0]),
           "RL": ("x3", "y3", [0.0, 0.47], [0.0, 0.44]), "RR": ("x4", "y4", [0.53, 1.0], [0.0, 0.44])}
_VERDICT_CLASS = {"pass": "pass", "fail": "fail", "incomplete": "warn", "no rule": "muted",
                  "no data": "muted"}


def lap_table_summary(tab):
    """JSON-ready summary of a :class:`dampviz.LapTable`: rows and each lap's histograms."""
    rows, hists = [], {}
    for r in tab.rows:
        rows.append({"name": r.name, "time": r.lap_time_text, "lap_time_s": r.lap_time_s,
                     "t_start_s": r.t_start_s, "t_end_s": r.t_end_s, "complete": r.complete,
                     "fastest": r.fastest, "verdict": r.verdict, "included_s": r.included_s,
                     "note": r.note,
                     "corners": {c: {**{k: r.shares[c][k] for k in r.shares[c]},
                                     "rms_m_s": r.rms_m_s[c], "verdict": r.verdicts[c]}
                                 for c in r.shares}})
    for name, h in tab.histograms.items():
        hists[name] = {c: {"centres_m_s": compact(h[c].centres_m_s, 6),
                           "percent": compact(h[c].percent)} for c in h}
    return {"rows": rows, "histograms": hists, "fastest": tab.fastest,
            "corners": list(tab.corners), "method": tab.method, "source": tab.source}


def default_laps(s, n=3):
    """The laps first shown overlaid: the fastest and the complete laps next to it in time
    (up to ``n``), else the first laps with data."""
    with_data = [r["name"] for r in s["rows"] if r["name"] in s["histograms"]]
    if s["fastest"] in with_data:
        i = with_data.index(s["fastest"])
        complete = [r["name"] for r in s["rows"] if r["complete"] and r["name"] in with_data]
        near = sorted(complete, key=lambda nm: abs(with_data.index(nm) - i))
        return near[:n]
    return with_data[:n]


def table_rows(s, units="si"):
    """Header and rows of the lap table as text: lap (★ fastest), time, complete, then per
    corner "LS b / r %", "HS b / r %", "RMS", and the lap's verdict."""
    vs, vu = display("velocity", units)
    dec = 0 if units == "si" else 2
    head = ["lap", "time", "complete"]
    for c in s["corners"]:
        head += [f"{c} LS bump / reb [%]", f"{c} HS bump / reb [%]", f"{c} RMS [{vu}]"]
    head.append("verdict")
    out = []
    for r in s["rows"]:
        name = f"{FASTEST_MARK} {r['name']}" if r["fastest"] else r["name"]
        row = [name, r["time"], "yes" if r["complete"] else "no"]
        for c in s["corners"]:
            d = r["corners"].get(c)
            if d is None:
                row += ["–", "–", "–"]
                continue
            row += [f"{d['ls_bump_pct']:.1f} / {d['ls_rebound_pct']:.1f}",
                    f"{d['hs_bump_pct']:.1f} / {d['hs_rebound_pct']:.1f}",
                    f"{d['rms_m_s'] * vs:.{dec}f}"]
        row.append(r["verdict"])
        out.append(row)
    return head, out


def verdict_class(verdict):
    """CSS class of a verdict cell ("pass", "fail", "warn", "muted")."""
    return _VERDICT_CLASS.get(verdict, "muted")


def lap_overlay_figure(s, laps, units="si"):
    """The chosen laps' damper-velocity histograms overlaid, one panel per corner, a step line
    per lap; the fastest lap black, thicker and starred.

    Parameters
    ----------
    s : dict
        :func:`lap_table_summary`.
    laps : sequence of str
        Lap names to draw (laps without data are skipped).
    units : {"si", "imperial"}
    """
    vs, vu = display("velocity", units)
    xd = 0 if units == "si" else 2
    fig = new_figure()
    traces = []
    times = {r["name"]: r["time"] for r in s["rows"]}
    order = [r["name"] for r in s["rows"]]
    chosen = [nm for nm in order if nm in laps and nm in s["histograms"]]
    for k, nm in enumerate(chosen):
        fastest = nm == s["fastest"]
        colour = FASTEST_COLOUR if fastest else LAP_COLOURS[k % len(LAP_COLOURS)]
        label = f"{FASTEST_MARK} {nm} ({times[nm]}, fastest)" if fastest else \
            f"{nm} ({times[nm]})"
        for j, c in enumerate(s["corners"]):
            xa, ya, _xd, _yd = _PANELS[c]
            h = s["histograms"][nm][c]
            traces.append(dict(type="scatter", x=[v * vs for v in h["centres_m_s"]],
                               y=h["percent"], mode="lines", xaxis=xa, yaxis=ya,
                               line=dict(shape="hvh", color=colour, width=2.6 if fastest else 1.4),
                               name=label, legendgroup=nm, showlegend=j == 0,
                               hovertemplate=(f"%{{x:.{xd}f}} {vu}: %{{y:.2f}} %"
                                              f"<extra>{c} {nm}</extra>")))
    fig.add_traces(traces)
    lay, notes = {}, []
    for c, (xa, ya, xdom, ydom) in _PANELS.items():
        if c not in s["corners"]:
            continue
        lay["xaxis" + xa[1:]] = axis(domain=xdom, anchor=ya,
                                     title=dict(text=f"damper velocity [{vu}], bump +")
                                     if c in ("RL", "RR") else None)
        lay["yaxis" + ya[1:]] = axis(domain=ydom, anchor=xa, rangemode="tozero",
                                     title=dict(text=f"<b>{c}</b> time [%]",
                                                font=dict(color=CORNER_COLOURS[c])))
    if not chosen:
        notes.append(dict(text="choose laps to overlay", x=0.5, y=0.5, xref="paper",
                          yref="paper", showarrow=False, font=dict(size=14, color=GREY)))
    base_layout(fig, "Damper-velocity histograms per lap",
                subtitle=f"{s['source']} · {s['method']} difference · {FASTEST_MARK} fastest "
                         f"complete lap", annotations=notes, hovermode="x unified",
                margin=dict(l=64, t=56, b=48), **lay)
    return fig


def layout():
    """The laps part of the histogram tab (a list of components)."""
    return [html.Details(id=ids.LAPS_PART, className="hist-extra", open=True,
                         **{"data-seen-store": ids.STORE_HIST_SEEN, "data-seen-key": "laps"},
                         children=[
        html.Summary("Laps within the log: lap table and per-lap histograms (source, velocity, "
                     "v_zone, bins and trim exclusions as above)"),
        html.Div(id=ids.LAPS_INFO, className="info-line"),
        htmltext.block(ids.TABLE_LAPS, className="hist-corners laps-table"),
        html.Div(className="view-controls", children=[
            html.Span("overlay laps", className="unit"),
            dcc.Dropdown(id=ids.LAPS_PICK, options=[], value=[], multi=True,
                         placeholder=f"the fastest ({FASTEST_MARK}) and the laps beside it",
                         className="sel-dropdown wide")]),
        graph(ids.GRAPH_LAPS, "520px", lazy=True)])]


OUTPUTS = (Output(ids.TABLE_LAPS, "children"), Output(ids.GRAPH_LAPS, "figure"),
           Output(ids.LAPS_PICK, "options"), Output(ids.LAPS_INFO, "children"))
INPUTS = (Input(ids.LAPS_PICK, "value"),)


def lap_table_html(s, units="si"):
    """The lap table (html): the fastest lap's row marked, each verdict cell classed."""
    head, rows = table_rows(s, units)
    body = []
    for r, row in zip(s["rows"], rows):
        cells = [html.Td(html.B(v) if k == 0 else v) for k, v in enumerate(row[:-1])]
        cells.append(html.Td(row[-1], className=f"verdict-cell {verdict_class(r['verdict'])}",
                             title=r["note"] or None))
        body.append(html.Tr(cells, className="fastest" if r["fastest"] else None))
    return html.Table(className="data-table lap-table", children=[
        html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(body)])


def chosen_laps(s, picked):
    """The laps to overlay: the picked ones this log has, else :func:`default_laps`."""
    have = set(s["histograms"])
    picked = [p for p in (picked or []) if isinstance(p, str) and p in have]
    return picked or default_laps(s)


def update(gate, view, picked, units="si"):
    """(table, figure, picker options, info) of the laps part for the histogram tab's choices
    ``view`` (:func:`histchoices.hist_view`) and the picked laps."""
    try:
        got = carcheck.laps(gate.session, gate.options, view)
    except DampvizError as err:             # this part only: the histograms above stay
        return "", empty_figure(str(err)), [], f"⚠ {err}"
    if got is None:
        msg = "no log uploaded yet: the lap table shows the uploaded log's laps"
        return "", empty_figure(msg), [], msg
    tab, label, warn = got
    if tab is None:
        msg = " · ".join(warn)
        return "", empty_figure(msg), [], msg
    s = lap_table_summary(tab)
    s["source"] = label
    laps = chosen_laps(s, picked)
    options = [{"label": (f"{FASTEST_MARK} " if r["fastest"] else "") + f"{r['name']} "
                         f"({r['time']})", "value": r["name"],
                "disabled": r["name"] not in s["histograms"]} for r in s["rows"]]
    n = len(s["rows"])
    fast = next((r for r in s["rows"] if r["fastest"]), None)
    parts = [label, f"{n} lap{'s' if n != 1 else ''}",
             f"fastest complete lap {fast['name']} {fast['time']}" if fast else
             "no complete lap: no fastest lap", f"velocity: {s['method']}"]
    parts += [f"⚠ {w}" for w in warn]
    return (htmltext.page(lap_table_html(s, units)), lap_overlay_figure(s, laps, units),
            options, " · ".join(parts))
