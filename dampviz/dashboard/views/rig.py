"""Seven-post rig tab (section 5.2): contact patch load per tyre, CPL against damping, the
time-domain CPL of the clicked dampers, CPL per click and the section 5.2 iteration.

The linear views follow the sliders; the time-domain table is a second request of the open tab.
"CPL per click" and "Run section 5.2 iteration" compute on a button press; the browser keeps what
each table was computed for and marks it stale itself when the setup or rig mode moves.
"""

from __future__ import annotations

import math
import time

import numpy as np
from dash import Input, Output, State, dcc, html

import dampviz as dv
from dampviz.errors import DampvizError
from dampviz.units import display

from .. import htmltext, ids, nearest, services, warmup
from ..figunits import factor, in_units, num, relabel
from ..style import (FRONT, HZ_HOVER_TITLE, LEGEND_INSIDE, REAR, SLOT_MARKER, axis, base_layout,
                     baseline_series, compact, graph, new_figure, slot_legend, slot_of)
from ..framework import View
from ..reactions import clientside
from . import gate_input

NAME = "rig"
TAB = ids.TAB_RIG
RIG_MODES = ("heave", "pitch", "roll", "warp")
# the rig graphs sit below three tables: most of them stays on a 1080-pixel screen
_GRAPH_HEIGHT = "max(420px, calc(100vh - 560px))"
CLICKSTEPS_HINT = ("Press “CPL per click (time domain)”: simulates the sweep one click harder and "
                   "one click softer for each of the 8 adjusters (≈ 1 s).")
ITERATION_HINT = ("Press “Run section 5.2 iteration”: the thesis' iterative CPL procedure on "
                  "dampviz's rig (linear, ≈ 0.3 s), shown next to Table 5-1. ")
NEAREST_TIP = ("every adjuster of each axle to the click whose coefficient at the wheel is "
               "nearest that axle's linear CPL_rms minimum (the stars of the CPL sweep, in the "
               "chosen rig mode); pins nothing")


def check_mode(mode):
    if mode not in RIG_MODES:
        raise DampvizError(f"rig mode must be heave, pitch, roll or warp, got {mode!r}")
    return mode


def layout():
    return dcc.Tab(label="Seven-post rig", value=TAB, id=TAB, className="tab", children=[
        html.Div(className="view-controls", children=[
            html.Span("mode", className="unit"),
            dcc.RadioItems(id=ids.RIG_MODE, value="heave", inline=True, className="radio",
                           options=[{"label": m, "value": m} for m in RIG_MODES]),
            html.Button("CPL per click (time domain)", id=ids.RIG_CLICKSTEPS_BUTTON,
                        className="btn", title="time-domain CPL one click harder and one click "
                        "softer for each of the 8 adjusters of the clicked setup (≈ 1 s)"),
            html.Button("Run section 5.2 iteration", id=ids.RIG_ITER_BUTTON, className="btn",
                        title="the thesis' iterative CPL procedure (Table 5-1 shape) on "
                        "dampviz's rig"),
            html.Button("Set nearest clicks to this optimum", id=ids.RIG_NEAREST_BUTTON,
                        className="btn", title=NEAREST_TIP),
            html.Span(id=ids.RIG_NEAREST_NOTE, className="info-line")]),
        dcc.Loading(type="dot", children=[htmltext.block(ids.RIG_TIME_OUT, className="table-wrap")]),
        html.Div(className="two-col rig-tables", children=[
            html.Div(className="col", children=[html.Div(id=ids.RIG_CLICKSTEPS_OUT, children=[
                html.Div(id=ids.RIG_CLICKSTEPS_STATUS),
                dcc.Loading(type="dot", delay_show=250, children=[
                    html.Div(id=ids.RIG_CLICKSTEPS_TABLE, className="table-wrap", children=[
                        html.Div(className="hint-box", children=CLICKSTEPS_HINT)])])])]),
            html.Div(className="col", children=[html.Div(id=ids.RIG_ITER_OUT, children=[
                html.Div(id=ids.RIG_ITER_STATUS),
                dcc.Loading(type="dot", delay_show=250, children=[
                    html.Div(id=ids.RIG_ITER_TABLE, className="table-wrap", children=[
                        html.Div(className="hint-box",
                                 children=ITERATION_HINT + dv.TABLE_5_1_NOTE)])])])]),
        ]),
        html.Div(className="two-col", children=[
            html.Div(className="col", children=[graph(ids.GRAPH_RIG, _GRAPH_HEIGHT)]),
            # the sweep beside the CPL plot draws one frame after it (the CPL plot first)
            html.Div(className="col", children=[graph(ids.GRAPH_RIG_SWEEP, _GRAPH_HEIGHT,
                                                      second=True)]),
        ])])


def update_rig(gate, mode):
    """The one answer per move on this tab (:data:`VIEW`'s compute): the linear views and the
    time-domain table of the clicked dampers."""
    s, o = gate.session, gate.options
    check_mode(mode)
    m = services.metrics(s, o)
    bms = {slot: services.metrics(b, o) for slot, b, _label in gate.baselines}
    rig = services.rig_linear(m, mode)
    brig = {slot: services.rig_linear(bm, mode) for slot, bm in bms.items()}
    grid, front, rear = services.cpl_sweeps(m, mode)
    units = gate.units
    source = (f"front {num(m.c_eq['front'], 'damping', units)} · rear "
              f"{num(m.c_eq['rear'], 'damping', units)} {relabel('N·s/m', {'damping'}, units)}"
              f" at the wheel — {services.eq_short(m, units)}")
    timed, ms = services.rig_time(services.setup_of(s), mode)
    return (in_units(rig_figure(rig, brig, mode, source), units, y="force"),
            in_units(rig_sweep_figure(grid, front, rear, m.c_eq,
                                      {slot: bm.c_eq for slot, bm in bms.items()}, mode,
                                      source), units, x="damping", y="force"),
            htmltext.page(rig_time_table(timed, mode, ms, units)))


def register(app, reactions):
    """The buttons (CPL per click, the section 5.2 iteration, nearest clicks) and the tables'
    stale notes."""
    reactions.react(
        clientside("rigStale"), [Output(ids.RIG_CLICKSTEPS_STATUS, "children"),
                    Output(ids.RIG_CLICKSTEPS_STATUS, "className"),
                    Output(ids.RIG_CLICKSTEPS_TABLE, "style"),
                    Output(ids.RIG_CLICKSTEPS_BUTTON, "disabled"),
                    Output(ids.RIG_ITER_STATUS, "children"),
                    Output(ids.RIG_ITER_STATUS, "className")],
        [gate_input(NAME), Input(ids.RIG_MODE, "value"), Input(ids.STORE_CLICKSTEPS, "data"),
         Input(ids.STORE_RIG_ITERATION, "data")])

    @app.callback(Output(ids.STORE_CLICKSTEPS, "data"), Output(ids.RIG_CLICKSTEPS_TABLE, "children"),
                  Input(ids.RIG_CLICKSTEPS_BUTTON, "n_clicks"), State(ids.STORE_SETUP, "data"),
                  State(ids.RIG_MODE, "value"), State(ids.RADIO_UNITS, "value"),
                  prevent_initial_call=True)
    def run_click_steps(_n, s, mode, units="si"):
        warmup.refuse("CPL per click")
        setup = services.setup_of(s)
        data = compute_click_steps(setup, check_mode(mode))
        return {"clicks": s["clicks"], "rig_mode": mode}, click_steps_table(data, units or "si")

    @app.callback(Output(ids.STORE_PENDING, "data", allow_duplicate=True),
                  Output(ids.RIG_NEAREST_NOTE, "children"),
                  Input(ids.RIG_NEAREST_BUTTON, "n_clicks"), State(ids.STORE_SETUP, "data"),
                  State(ids.STORE_OPTIONS, "data"), State(ids.RIG_MODE, "value"),
                  State(ids.RADIO_UNITS, "value"), prevent_initial_call=True)
    def set_nearest_clicks(_n, s, o, mode, units="si"):
        return nearest.nearest_outputs(s, cpl_optimum(s, o, check_mode(mode)),
                                        f"nearest clicks to the {mode} CPL optimum", units)

    @app.callback(Output(ids.STORE_RIG_ITERATION, "data"), Output(ids.RIG_ITER_TABLE, "children"),
                  Input(ids.RIG_ITER_BUTTON, "n_clicks"), State(ids.STORE_SETUP, "data"),
                  State(ids.RIG_MODE, "value"), State(ids.RADIO_UNITS, "value"),
                  prevent_initial_call=True)
    def run_rig_iteration(_n, s, mode, units="si"):
        car = services.setup_of(s).vehicle
        t0 = time.perf_counter()
        it = dv.cpl_iteration(car, mode=check_mode(mode))
        ms = 1000.0 * (time.perf_counter() - t0)
        return ({"vehicle": s["clicks"]["vehicle"], "rig_mode": mode},
                iteration_table(it, mode, ms, units or "si"))


def cpl_optimum(s, o, mode):
    """{axle: c [N·s/m at the wheel]}: each axle's linear CPL_rms minimum of the sweep the view
    shows (the other axle held at its current equivalent linear damping)."""
    grid, front, rear = services.cpl_sweeps(services.metrics(s, o), mode)
    return {"front": float(grid[int(np.argmin(front))]), "rear": float(grid[int(np.argmin(rear))])}


# ------------------------------------------------------------------------------------------------
# CPL per click
# ------------------------------------------------------------------------------------------------
def click_step_targets(setup):
    """(target, adjuster) pairs to step: per axle where left and right share the click, per
    corner where they differ (an axle step would move both corners to the same click)."""
    out = []
    for axle in dv.AXLES:
        left, right = dv.AXLE_CORNERS[axle]
        for adj in dv.ADJUSTERS:
            if setup.corner(left).clicks[adj] == setup.corner(right).clicks[adj]:
                out.append((axle, adj))
            else:
                out += [(left, adj), (right, adj)]
    return out


def compute_click_steps(setup, mode="heave") -> dict:
    """Time-domain CPL one click harder and one click softer of every adjuster of the setup.

    Calls ``dv.cpl_click_steps`` with the current click and its in-range neighbours only.
    Returns {"mode", "ms", "rows": [{"target", "adjuster", "current", "harder": [dF, dR] or
    None, "softer": ...}]} with ΔCPL_rms of the front and rear axles [N].
    """
    if setup.mode != "clicks":
        raise DampvizError("CPL per click needs click mode: direct mode has no clicks to step")
    t0 = time.perf_counter()
    rows = []
    for target, adj in click_step_targets(setup):
        corner = dv.AXLE_CORNERS[target][0] if target in dv.AXLES else target
        lo, hi = setup.model(dv.AXLE_OF[corner]).ranges[adj]
        cur = int(setup.corner(corner).clicks[adj])
        clicks = [c for c in (cur - 1, cur, cur + 1) if lo <= c <= hi]
        res = dv.cpl_click_steps(setup, target, adj, clicks=clicks, mode=mode)
        row = {"target": target, "adjuster": adj, "current": cur}
        for direction in ("harder", "softer"):
            eff = res.effect(direction)
            row[direction] = None if eff is None or _finite_or_none(eff[0]) is None else [
                float(eff[0]), float(eff[1])]
        rows.append(row)
    return {"mode": mode, "rows": rows, "ms": 1000.0 * (time.perf_counter() - t0)}


def _finite_or_none(x):
    return None if x is None or not math.isfinite(float(x)) else float(x)


def _own(row):
    """Index of the adjuster's own axle in a [ΔCPL front, ΔCPL rear] pair."""
    return 0 if row["target"] in ("front", "FL", "FR") else 1


def better_direction(row):
    """"harder", "softer" or None (neither lowers the CPL of the adjuster's own axle)."""
    own = _own(row)
    best, best_d = None, 0.0
    for direction in ("harder", "softer"):
        d = row.get(direction)
        if d is not None and d[own] < best_d:
            best, best_d = direction, d[own]
    return best


def _signed0(v):
    return f"{round(float(v), 1) + 0.0:+.1f}"



def click_steps_table(data, units="si"):
    """The CPL-per-click table of a :func:`compute_click_steps` result (ΔCPL in N or lbf)."""
    fs, fu = factor("force", units)[0], relabel("N", {"force"}, units)
    head = html.Tr([html.Th("adjuster"), html.Th("click now"),
                    html.Th(f"ΔCPL front [{fu}] harder"), html.Th(f"ΔCPL rear [{fu}] harder"),
                    html.Th(f"ΔCPL front [{fu}] softer"), html.Th(f"ΔCPL rear [{fu}] softer"),
                    html.Th("better")])
    body = []
    for row in data["rows"]:
        best = better_direction(row)
        axle = "front" if row["target"] in ("front", "FL", "FR") else "rear"
        name = row["target"] if row["target"] not in dv.AXLES else axle
        cells = [html.Td(f"{name} {dv.ADJUSTER_LABELS[row['adjuster']]}",
                         className=f"axle-{axle}"),
                 html.Td(str(row["current"]))]
        for direction in ("harder", "softer"):
            d = row.get(direction)
            for i in (0, 1):
                if d is None:
                    cells.append(html.Td("end of range", className="muted"))
                    continue
                cls = "good" if d[i] < 0 else ("bad" if d[i] > 0 else "")
                if direction == best and i == _own(row):
                    cls += " best"
                cells.append(html.Td(_signed0(d[i] * fs), className=cls.strip()))
        cells.append(html.Td(f"1 click {best}" if best else "keep", className="best-dir"))
        body.append(html.Tr(cells))
    title = (f"CPL per click (time domain, {data['mode']} sweep): change of the axle CPL_rms "
             f"one click harder (click − 1) and softer (click + 1) · {data['ms']:.0f} ms. "
             f"Highlighted: the direction that lowers the adjuster's own axle's CPL.")
    return html.Div([html.Div(className="table-title", children=title),
                     html.Table(className="data-table clicksteps",
                                children=[html.Thead(head), html.Tbody(body)])])


# ------------------------------------------------------------------------------------------------
# section 5.2 iteration next to Table 5-1
# ------------------------------------------------------------------------------------------------
def iteration_table(it, mode, ms, units="si"):
    """dampviz's section 5.2 table (a ``dv.CplIteration``) next to the thesis' Table 5-1 (one
    table, the two column groups side by side, row by row), with the note; damping in N·s/m or
    lbf·s/in, CPL in N or lbf (``units``; the thesis' damping converted too, its CPL, whose unit
    Table 5-1 does not state, as printed)."""
    cs, fs = factor("damping", units)[0], factor("force", units)[0]
    cu, fu = relabel("N·s/m", {"damping"}, units), relabel("N", {"force"}, units)
    cd = 0 if units == "si" else 1
    rows = it.table.to_dict("records")
    thesis = dv.thesis_table_5_1().to_dict("records")
    group = html.Tr([html.Th(""), html.Th(f"dampviz, {mode} sweep (linear)", colSpan=4,
                                          className="grp"),
                     html.Th("thesis Table 5-1 (commercial rig)", colSpan=4, className="grp")])
    head = html.Tr([html.Th("analysis")] + [html.Th(h) for h in (
        f"c front opt [{cu}]", f"c rear opt [{cu}]", f"CPL front [{fu}]", f"CPL rear [{fu}]",
        f"c front opt [{cu}]", f"c rear opt [{cu}]", "CPL front", "CPL rear")])
    body = []
    for k, r in enumerate(rows):
        t = thesis[k] if k < len(thesis) else None
        cells = [html.Td(r["analysis"]), html.Td(f"{r['c_front_opt_wheel_ns_m'] * cs:.{cd}f}"),
                 html.Td(f"{r['c_rear_opt_wheel_ns_m'] * cs:.{cd}f}"),
                 html.Td(f"{r['cpl_front_n'] * fs:.1f}",
                         title=f"{r['cpl_front_pct']:.1f} % of static"),
                 html.Td(f"{r['cpl_rear_n'] * fs:.1f}",
                         title=f"{r['cpl_rear_pct']:.1f} % of static")]
        if t is not None and t["analysis"] == r["analysis"]:
            cells += [html.Td(f"{t['c_front_opt_wheel_ns_m'] * cs:.{cd}f}", className="thesis"),
                      html.Td(f"{t['c_rear_opt_wheel_ns_m'] * cs:.{cd}f}", className="thesis"),
                      html.Td(f"{t['cpl_front']:.1f}", className="thesis"),     # unit not
                      html.Td(f"{t['cpl_rear']:.1f}", className="thesis")]      # stated: as printed
        else:
            cells += [html.Td("—", className="thesis muted") for _ in range(4)]
        body.append(html.Tr(cells))
    return html.Div(className="iteration-5-2", children=[
        html.Div(className="table-title", children=(
            f"Section 5.2 iteration (Table 5-1 shape): optimum damping at the wheel and minimum "
            f"CPL_rms · {ms:.0f} ms")),
        html.Table(className="data-table iteration",
                   children=[html.Thead([group, head]), html.Tbody(body)]),
        html.Div(className="note-5-1", children=it.note or dv.TABLE_5_1_NOTE)])


# ------------------------------------------------------------------------------------------------
# time-domain table and figures
# ------------------------------------------------------------------------------------------------
# column -> (header, display = SI * scale, format): one fixed precision per column
_RIG_COLUMNS = {"static_load_n": ("static load [N]", 1.0, ".0f"),
                "cpl_rms_n": ("CPL_rms [N]", 1.0, ".1f"),
                "cpl_pct": ("CPL [% of static]", 1.0, ".1f"),
                "min_load_n": ("minimum load [N]", 1.0, ".0f"),
                "airborne_pct": ("lift-off [% of time]", 1.0, ".1f"),
                "jacking_m": ("jacking, mean damper shift [mm]", 1000.0, ".2f")}


def rig_time_table(rig, mode, ms, units="si"):
    pt = rig.per_tyre
    cols = list(pt.columns)
    spec = {c: _RIG_COLUMNS.get(c, (c, 1.0, ".3g")) for c in cols}
    if units == "imperial":            # loads in lbf, the jacking in in
        fs, ls = factor("force", units)[0], display("length", units)[0]
        spec = {c: (relabel(h.replace("[mm]", "[in]"), {"force"}, units),
                    s * fs if c.endswith("_n") else ls if c.endswith("_m") else s,
                    ".3f" if c.endswith("_m") else f)
                for c, (h, s, f) in spec.items()}
    cf, cr = num(rig.cpl_front_n, "force", units), num(rig.cpl_rear_n, "force", units)
    fu = relabel("N", {"force"}, units)
    head = html.Tr([html.Th("tyre")] + [html.Th(spec[c][0]) for c in cols])
    rows = []
    for idx, r in pt.iterrows():
        cells = [html.Td(str(idx))]
        for c in cols:
            v = r[c]
            if isinstance(v, (float, np.floating, int, np.integer)) and not isinstance(v, bool):
                v = round(float(v) * spec[c][1], 6) + 0.0          # no "-0.00"
                cells.append(html.Td(f"{v:{spec[c][2]}}"))
            else:
                cells.append(html.Td(str(v)))
        rows.append(html.Tr(cells))
    return html.Div([
        html.Div(className="table-title", children=(
            f"Time-domain CPL of the clicked non-linear dampers, {mode} sweep — CPL_rms front "
            f"{cf} {fu} ({rig.cpl_front_pct:.1f} %), rear {cr} {fu} "
            f"({rig.cpl_rear_pct:.1f} %) · {ms:.0f} ms. dampviz's rig is not the thesis' "
            f"commercial one: its optima need not equal Table 5-1.")),
        html.Table(className="data-table", children=[html.Thead(head), html.Tbody(rows)])])

def rig_figure(rig, base=None, mode="heave", source=""):
    """CPL amplitude against frequency, per tyre (linear method); ``source`` (subtitle) names
    the equivalent linear coefficients it uses; ``base`` = {slot: linear rig result} of the
    pinned baselines (a bare result is baseline A), each in its slot's dash style."""
    fig = new_figure()
    if base is not None and not isinstance(base, dict):
        base = {"A": base}
    pins = baseline_series(base)
    fig.add_traces(slot_legend(slot_of(p[0]) for p in pins))
    for label, r, dash, opac in (("", rig, "solid", 1.0), *pins):
        slot = slot_of(label)
        for axle, amp, colour in (("front", r.amplitude_front_n, FRONT),
                                  ("rear", r.amplitude_rear_n, REAR)):
            amp = np.asarray(amp)
            if amp.ndim == 2:          # (tyre pair, f): one trace per tyre
                amp = amp[0]
            fig.add_trace(dict(type="scatter", x=compact(r.f_hz), y=compact(amp), mode="lines", opacity=opac,
                                     name=f"{axle} tyres{label}", showlegend=not slot,
                                     legendgroup=f"baseline {slot}" if slot else axle,
                                     line=dict(color=colour, dash=dash, width=2),
                                     hovertemplate="%{y:.0f} N<extra>" + axle + label +
                                                   "</extra>"))
    base_layout(fig, f"Contact patch load amplitude per tyre, {mode} sweep (linear method)",
                 subtitle=source or None, legend=LEGEND_INSIDE, narrow=True, xaxis=axis(title=dict(text="frequency [Hz]"),
                                                    unifiedhovertitle=HZ_HOVER_TITLE),
                 yaxis=axis(title=dict(text="CPL amplitude [N]"), rangemode="tozero"))
    return fig


def rig_sweep_figure(c_grid, cpl_front_n, cpl_rear_n, c_now, base_c=None, mode="heave",
                     source=""):
    """Linear CPL_rms against damping at the wheel (the other axle held), current marked;
    ``base_c`` = {slot: {axle: c_eq}} marks the pinned baselines (a bare {axle: c_eq} is A);
    ``source`` (subtitle) names the equivalent linear coefficients of the current point."""
    fig = new_figure()
    for axle, y, colour in (("front", cpl_front_n, FRONT), ("rear", cpl_rear_n, REAR)):
        y = np.asarray(y)
        fig.add_trace(dict(type="scatter", x=c_grid, y=y, mode="lines", name=f"{axle} CPL_rms",
                                 line=dict(color=colour, width=2),
                                 hovertemplate="c = %{x:.0f} N·s/m<br>CPL_rms = %{y:.0f} N"
                                               "<extra>" + axle + "</extra>"))
        i = int(np.argmin(y))
        fig.add_trace(dict(type="scatter", x=[c_grid[i]], y=[y[i]], mode="markers",
                                 name=f"{axle} minimum",
                                 marker=dict(symbol="star", size=13, color=colour),
                                 hovertemplate=f"{axle} minimum: %{{x:.0f}} N·s/m, %{{y:.0f}} N"
                                               "<extra></extra>"))
        if base_c is not None and not set(base_c) <= set(SLOT_MARKER):
            base_c = {"A": base_c}
        for cval, sym, lab in ((c_now, "circle", "current"),
                               *((c, SLOT_MARKER[k], f"baseline {k}")
                                 for k, c in sorted((base_c or {}).items()))):
            c = float(cval[axle])
            fig.add_trace(dict(type="scatter", x=[c], y=[float(np.interp(c, c_grid, y))], mode="markers",
                                     name=f"{axle} {lab}",
                                     marker=dict(symbol=sym, size=11, color=colour,
                                                 line=dict(width=2, color=colour)),
                                     hovertemplate=f"{axle} {lab}: c_eq %{{x:.0f}} N·s/m, "
                                                   "%{y:.0f} N<extra></extra>"))
    base_layout(fig, f"CPL_rms against damping, {mode} (other axle held, linear)",
                 subtitle=source or None, hovermode="closest", legend=LEGEND_INSIDE, narrow=True,
                 xaxis=axis(title=dict(text="damping at the wheel of the swept axle [N·s/m]")),
                 yaxis=axis(title=dict(text="CPL_rms [N]")))
    return fig



#: the seven-post rig tab
VIEW = View(NAME, TAB, layout, outputs=[Output(ids.GRAPH_RIG, "figure"),
                                        Output(ids.GRAPH_RIG_SWEEP, "figure"),
                                        Output(ids.RIG_TIME_OUT, "children")],
            inputs=[Input(ids.RIG_MODE, "value")], compute=update_rig, callbacks=register)
