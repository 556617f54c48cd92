"""Evaluation criterion tab: R of each tyre against damping (eq. 4.5), the R map and the section
4.3 iteration (Table 4-2 shape).

The sweeps hold one axle at its current equivalent linear damping and sweep the other, coarse then
fine (:func:`dampviz.criterion_sweep` with ``refine_step``). The R map and the iteration are
computed on a button press; the map's current point then follows the sliders by a partial update.
"""

from __future__ import annotations

import numpy as np
from dash import Input, Output, Patch, State, dcc, html, no_update

import dampviz as dv

from .. import ids, nearest, services
from .. import session as sess
from ..figunits import factor, in_units, num, relabel
from ..style import (FRONT, LEGEND_INSIDE, REAR, axis, base_layout, baseline_series, compact,
                     graph, new_figure, slot_legend, slot_of)
from ..framework import View
from . import session_state

NAME = "criterion"
TAB = ids.TAB_CRITERION
RMAP_CURRENT_TRACE = 4          # contour, three optima, then the current point
NEAREST_TIP = ("proposes every adjuster of each axle at the click whose coefficient at the "
               "wheel is nearest the R map's joint optimum (front and rear solved together: "
               "the minimum of the sum of both tyres' R; a linear damper, one coefficient for "
               "LS and HS, bump and rebound); the confirmation shows the histogram verdict of "
               "those clicks before they are applied")


def layout():
    return dcc.Tab(label="Evaluation criterion R", value=TAB, id=TAB, className="tab", children=[
        html.Div(className="two-col", children=[
            html.Div(className="col", children=[
                html.Div(id=ids.CRIT_INFO, className="info-line"),
                graph(ids.GRAPH_CRITERION, "calc(100vh - 230px)")]),
            html.Div(className="col", children=[
                html.Div(className="view-controls", children=[
                    html.Button("Compute R map 71 × 71", id=ids.CRIT_MAP_BUTTON, className="btn"),
                    html.Button("Run section 4.3 iteration", id=ids.CRIT_ITER_BUTTON,
                                className="btn"),
                    html.Button("Set nearest clicks to this optimum", id=ids.CRIT_NEAREST_BUTTON,
                                className="btn", title=NEAREST_TIP),
                    html.Span(id=ids.CRIT_NEAREST_NOTE, className="info-line")]),
                dcc.Loading(type="dot", children=[
                    # both axes are damping at the wheel over similar ranges: the map gets most
                    # of the column (room left for the iteration table) and equal scales
                    graph(ids.GRAPH_RMAP, "max(420px, calc(100vh - 420px))",
                          "press “Compute R map” (71 × 71 grid)")]),
                dcc.Loading(type="dot", children=[
                    html.Div(id=ids.TABLE_ITERATION, className="table-wrap",
                             children="press “Run section 4.3 iteration”")]),
            ])])])


def update_criterion(gate, rmap_for):
    """The R sweeps, the info line and the R map's current point (:data:`VIEW`'s compute)."""
    s, o = gate.session, gate.options
    m = services.metrics(s, o)
    opts = sess.options_of(o)
    fs, rs = services.r_sweeps(m, o)
    base = {}
    for slot, b, _label in gate.baselines:
        bm = services.metrics(b, o)
        base[slot] = (*services.r_sweeps(bm, o), bm.c_eq)
    units = gate.units
    road = opts.road_psd().label if not opts.road.startswith("iso8608-") else \
        f"{opts.road_title(units)} ({opts.road_speed_kmh / 3.6:.1f} m/s)"
    info = (f"R method: {m.r_method_label}. Road: {road}. Current points use the equivalent "
            f"linear coefficients at the wheel (front {num(m.c_eq['front'], 'damping', units)}"
            f", rear {num(m.c_eq['rear'], 'damping', units)} "
            f"{relabel('N·s/m', {'damping'}, units)}; source: "
            f"{services.eq_text(m, units)}); stars are the optima of each sweep. R is "
            f"dimensionless.")
    fig = in_units(criterion_figure(fs, rs, m.c_eq, base,
                                    f"{opts.method_title(units)} · "
                                    f"{services.eq_short(m, units)}"),
                   units, x="damping")
    return fig, info, rmap_patch(rmap_for, s, o, units) if rmap_for else no_update


def register(app, reactions):
    """The R map, the section 4.3 iteration and the nearest-clicks buttons."""
    @app.callback(Output(ids.STORE_RMAP, "data"),
                  Output(ids.GRAPH_RMAP, "figure", allow_duplicate=True),
                  Input(ids.CRIT_MAP_BUTTON, "n_clicks"), *session_state(),
                  State(ids.RADIO_UNITS, "value"), prevent_initial_call=True)
    def compute_rmap(_n, s, o, units="si"):
        # the map is drawn in the units of the switch when it is computed (its titles say so)
        # the figure sits in a dcc.Loading, which shows progress while this runs
        m = services.metrics(s, o)
        opts = sess.options_of(o)
        cmap = dv.criterion_map(m.vehicle, c_front_grid=rmap_grid(m.c_eq["front"]),
                                c_rear_grid=rmap_grid(m.c_eq["rear"]), road=opts.road_psd(),
                                method=opts.r_method, g=opts.g)
        units = units or "si"
        return ({"setup": s, "options": o, "units": units},
                in_units(rmap_figure(cmap, m.c_eq), units, x="damping", y="damping"))

    @app.callback(Output(ids.STORE_PENDING, "data", allow_duplicate=True),
                  Output(ids.CRIT_NEAREST_NOTE, "children"),
                  Input(ids.CRIT_NEAREST_BUTTON, "n_clicks"), *session_state(),
                  State(ids.RADIO_UNITS, "value"), prevent_initial_call=True)
    def set_nearest_clicks(_n, s, o, units="si"):
        return nearest_joint_outputs(s, o, units)

    @app.callback(Output(ids.TABLE_ITERATION, "children"), Input(ids.CRIT_ITER_BUTTON, "n_clicks"),
                  *session_state(), State(ids.RADIO_UNITS, "value"), prevent_initial_call=True)
    def run_iteration(_n, s, o, units="si"):
        m = services.metrics(s, o)
        opts = sess.options_of(o)
        table = dv.optimise_linear_damping(m.vehicle, road=opts.road_psd(), method=opts.r_method,
                                           g=opts.g)
        return iteration_table(table, opts.method_title(units or "si"), units or "si")


def r_joint_optimum(s, o) -> dict:
    """The R map's joint optimum {"front", "rear": c [N·s/m at the wheel], "r_sum": R_front +
    R_rear [-]}: both axles solved together (the map's "sum optimum"), not each with the other
    held. A 24 × 24 log grid over 300 … 30 000 N·s/m, then Nelder-Mead on log c from its best
    point (the map's own 71 × 71 grid would cost 0.8 s and resolve 100 N·s/m)."""
    from scipy.optimize import minimize

    m = services.metrics(s, o)
    opts = sess.options_of(o)
    kw = dict(road=opts.road_psd(), method=opts.r_method, g=opts.g)
    grid = np.geomspace(300.0, 30000.0, 24)
    cmap = dv.criterion_map(m.vehicle, c_front_grid=grid, c_rear_grid=grid, **kw)
    i, j = np.unravel_index(int(np.argmin(cmap.total)), cmap.total.shape)

    def total(x):
        cf, cr = np.exp(np.clip(x, np.log(100.0), np.log(1e5)))
        r = dv.evaluation_criterion(m.vehicle, float(cf), float(cr), **kw)
        return float(r.front) + float(r.rear)
    res = minimize(total, np.log([grid[j], grid[i]]), method="Nelder-Mead",
                   options=dict(xatol=1e-4, fatol=1e-9, maxiter=400))
    cf, cr = np.exp(res.x)
    return {"front": float(cf), "rear": float(cr), "r_sum": float(res.fun)}


def nearest_joint_outputs(s, o, units="si"):
    """(store-pending proposal, note) of the R view's "Set nearest clicks": the nearest clicks
    to the joint optimum (:func:`r_joint_optimum`), proposed through the one confirmation
    dialog (:mod:`dampviz.dashboard.proposal`, which shows their histogram verdict before
    anything is applied)."""
    opt = r_joint_optimum(s, o)
    pend, note = nearest.nearest_outputs(s, opt, "nearest clicks to the R optimum", units)
    return pend, (note + f"; both axles solved together: the R map's joint optimum (R front + "
                  f"rear {opt['r_sum']:.4f}), not each axle with the other held")


def r_optimum(s, o):
    """{axle: c [N·s/m at the wheel]}: each axle's R optimum of the sweeps the view shows (the
    other axle held at its current equivalent linear damping)."""
    fs, rs = services.r_sweeps(services.metrics(s, o), o)
    return {"front": float(fs.c_opt_front), "rear": float(rs.c_opt_rear)}


def rmap_patch(rmap_for, s, o, units=None):
    """Partial update of the shown R map: the current point, and a note when the map was made
    for another vehicle/road/method, the point left it, or it is drawn in other units than the
    switch's ``units`` (``rmap_for`` = what it was made for; the map is not recomputed on a
    slider move or a flip of the switch: it takes ≈ 0.8 s)."""
    m = services.metrics(s, o)
    made = services.metrics(rmap_for["setup"], rmap_for["options"])
    notes = []
    ro, o_now = sess.options_of(rmap_for["options"]), sess.options_of(o)
    if made.vehicle != m.vehicle or (ro.road, ro.road_speed_kmh, ro.r_method, ro.g) != (
            o_now.road, o_now.road_speed_kmh, o_now.r_method, o_now.g):
        notes.append("map computed for another vehicle/road/method: recompute")
    gf, gr = rmap_grid(made.c_eq["front"]), rmap_grid(made.c_eq["rear"])
    if not (gf[0] <= m.c_eq["front"] <= gf[-1] and gr[0] <= m.c_eq["rear"] <= gr[-1]):
        notes.append("current point outside the map: recompute to include it")
    made_in = rmap_for.get("units") or "si"
    if units is not None and units != made_in:
        notes.append(f"map drawn in {relabel('N·s/m', {'damping'}, made_in)}: recompute to "
                     f"draw it in {relabel('N·s/m', {'damping'}, units)}")
    p = Patch()
    f = factor("damping", made_in)[0]    # the map's own units
    p["data"][RMAP_CURRENT_TRACE]["x"] = [m.c_eq["front"] * f]
    p["data"][RMAP_CURRENT_TRACE]["y"] = [m.c_eq["rear"] * f]
    p["layout"]["annotations"] = [rmap_note("; ".join(notes))] if notes else []
    return p


def rmap_note(text):
    return dict(text=text, x=0.5, y=1.0, xref="paper", yref="paper", showarrow=False,
                bgcolor="#fff3cd", font=dict(color="#7a4d00"))


def iteration_table(table, method_title, units="si"):
    """The section 4.3 iteration table; damping in N·s/m or lbf·s/in (``units``), R [-]."""
    cs, cu = factor("damping", units)[0], relabel("N·s/m", {"damping"}, units)
    cf = ".0f" if units == "si" else ".1f"
    cols = [("analysis", "analysis", None), ("c_front_opt_ns_m", f"c front opt [{cu}]", cf),
            ("c_rear_opt_ns_m", f"c rear opt [{cu}]", cf), ("r_front_min", "R front min",
                                                            ".4f"),
            ("r_rear_min", "R rear min", ".4f")]
    head = html.Tr([html.Th(t) for _, t, _ in cols])
    rows = []
    for _, r in table.iterrows():
        cells = []
        for c, _, fmt in cols:
            v = r[c]
            if c.endswith("_ns_m") and isinstance(v, (int, float, np.floating)):
                v = v * cs
            cells.append(html.Td("—" if fmt and (v is None or (isinstance(v, float) and
                                                                np.isnan(v)))
                                 else (f"{v:{fmt}}" if fmt else str(v))))
        rows.append(html.Tr(cells))
    return html.Div([
        html.Div(className="table-title", children=f"Section 4.3 iteration (Table 4-2 shape) — "
                 f"{method_title}; c at the wheel"),
        html.Table(className="data-table", children=[html.Thead(head), html.Tbody(rows)])])


def rmap_grid(c_now, n=71):
    """71 values of damping at the wheel [N·s/m] for one axis of the R map: the thesis' 1000 to
    8000, stretched to 10 % beyond the current coefficient (rounded up to 1000) when it is
    higher, so the current point is always on the map."""
    top = max(8000.0, float(np.ceil(1.1 * float(c_now) / 1000.0) * 1000.0))
    return np.linspace(1000.0, top, n)

def criterion_figure(front_sweep, rear_sweep, c_now, base=None, method_label=""):
    """R against damping at the wheel for the front and rear tyres.

    ``front_sweep`` sweeps the front with the rear held at its current value (a CriterionSweep
    with swept="front"), ``rear_sweep`` the other way round. ``c_now`` = {"front": c, "rear": c}
    at the wheel marks the current equivalent coefficients; optima are marked with stars.
    ``base`` = {slot "A"|"B"|"C": (front_sweep, rear_sweep, c_base)} of the pinned baselines,
    each drawn in its slot's dash style (a bare tuple is baseline A).
    """
    fig = new_figure()
    if isinstance(base, tuple):
        base = {"A": base}
    pins = baseline_series(base)
    fig.add_traces(slot_legend(slot_of(p[0]) for p in pins))
    for label, (fs, rs, cn), dash, opac in (
            ("", (front_sweep, rear_sweep, c_now), "solid", 1.0), *pins):
        slot = slot_of(label)
        for axle, sw, colour in (("front", fs, FRONT), ("rear", rs, REAR)):
            r = sw.front if axle == "front" else sw.rear
            c_opt = sw.c_opt_front if axle == "front" else sw.c_opt_rear
            r_min = sw.r_min_front if axle == "front" else sw.r_min_rear
            other = "rear" if axle == "front" else "front"
            fig.add_trace(dict(type="scatter", 
                x=sw.c_grid, y=compact(r), mode="lines", opacity=opac,
                name=f"{axle} tyre R (c_{other} held {sw.held_c_wheel:.0f}){label}",
                showlegend=not slot, **({"legendgroup": f"baseline {slot}"} if slot else {}),
                line=dict(color=colour, dash=dash, width=2),
                hovertemplate="c = %{x:.0f} N·s/m<br>R = %{y:.4g}<extra>" + axle + label +
                              "</extra>"))
            fig.add_trace(dict(type="scatter", 
                x=[c_opt], y=[r_min], mode="markers", opacity=opac, showlegend=not label,
                name=f"{axle} optimum", legendgroup=f"opt{axle}",
                marker=dict(symbol="star", size=13, color=colour, line=dict(color="white", width=1)),
                hovertemplate=f"{axle} optimum{label}: c = %{{x:.0f}} N·s/m, R = %{{y:.4g}}"
                              "<extra></extra>"))
            c = float(cn[axle])
            r_c = float(np.interp(c, sw.c_grid, r))
            inside = sw.c_grid[0] <= c <= sw.c_grid[-1]
            fig.add_trace(dict(type="scatter", 
                x=[c] if inside else [], y=[r_c] if inside else [], mode="markers", opacity=opac,
                name=f"{axle} current{label}",
                showlegend=not slot, **({"legendgroup": f"baseline {slot}"} if slot else {}),
                marker=dict(symbol="circle-open" if label else "circle", size=11, color=colour,
                            line=dict(width=2, color=colour)),
                hovertemplate=f"{axle} current{label}: c_eq = %{{x:.0f}} N·s/m at the wheel, "
                              "R = %{y:.4g}<extra></extra>"))
    # the method/road/g as a subtitle: on the title line it ran under the mode bar
    base_layout(fig, "R per tyre", subtitle=method_label, hovermode="closest",
                 legend=LEGEND_INSIDE, narrow=True,
                 xaxis=axis(title=dict(text="damping at the wheel of the swept axle [N·s/m]")),
                 yaxis=axis(title=dict(text=_r_axis_title(front_sweep.method))))
    return fig


def _r_axis_title(method):
    """What R is, per method: the thesis' band sum (Appendix B load) or the exact sigma_F."""
    if method == "thesis":
        return "R = k_t·√Σ(Z1 − |H_u|·Z1)² / W_App.B [-]"
    return "R = σ_F / static corner load [-]"


def rmap_figure(cmap, c_now, which="total"):
    """Contour map of R over (c_front, c_rear) at the wheel with the current point and optima."""
    z = {"front": cmap.front, "rear": cmap.rear, "total": cmap.front + cmap.rear}[which]
    fig = new_figure()
    fig.add_trace(dict(type="contour", 
        x=cmap.c_front_grid, y=cmap.c_rear_grid, z=z, colorscale="Viridis", ncontours=24,
        colorbar=dict(title=dict(text=f"R {which} [-]", side="right"), thickness=12,
                      len=0.8, y=0, yanchor="bottom"),   # its top clear of the mode bar
        hovertemplate="c_front = %{x:.0f} N·s/m<br>c_rear = %{y:.0f} N·s/m<br>R = %{z:.4g}"
                      "<extra></extra>", name=f"R {which}"))
    for label, arr, colour in (("front-tyre optimum", cmap.front, FRONT),
                               ("rear-tyre optimum", cmap.rear, REAR),
                               ("sum optimum", cmap.front + cmap.rear, "white")):
        i, j = np.unravel_index(np.argmin(arr), arr.shape)
        fig.add_trace(dict(type="scatter", x=[cmap.c_front_grid[j]], y=[cmap.c_rear_grid[i]],
                                 mode="markers", name=label,
                                 marker=dict(symbol="star", size=14, color=colour,
                                             line=dict(color="black", width=1)),
                                 hovertemplate=label + ": c_front %{x:.0f}, c_rear %{y:.0f} "
                                               "N·s/m<extra></extra>"))
    fig.add_trace(dict(type="scatter", x=[c_now["front"]], y=[c_now["rear"]], mode="markers",
                             name="current setup",
                             marker=dict(symbol="x", size=13, color="#ff1744",
                                         line=dict(color="white", width=1)),
                             hovertemplate="current: c_front %{x:.0f}, c_rear %{y:.0f} N·s/m"
                                           "<extra></extra>"))
    n_f, n_r = len(cmap.c_front_grid), len(cmap.c_rear_grid)
    base_layout(fig, f"R map {n_f} × {n_r}, sum of front and rear tyres — method {cmap.method}",
                 hovermode="closest", narrow=True, margin=dict(l=64, b=48),
                 xaxis=axis(title=dict(text="front damping at the wheel [N·s/m]"),
                             constrain="domain"),
                 # one N·s/m is as long on both axes: the map is not squashed
                 yaxis=axis(title=dict(text="rear damping at the wheel [N·s/m]"),
                             scaleanchor="x", scaleratio=1, constrain="domain"))
    return fig



#: the evaluation-criterion tab
VIEW = View(NAME, TAB, layout, outputs=[Output(ids.GRAPH_CRITERION, "figure"),
                                        Output(ids.CRIT_INFO, "children"),
                                        Output(ids.GRAPH_RMAP, "figure", allow_duplicate=True)],
            inputs=[State(ids.STORE_RMAP, "data")], compute=update_criterion,
            callbacks=register)
