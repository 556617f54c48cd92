"""Damper curves tab: force against velocity at the damper or at the wheel (eqs. 1.5, 1.6), knees
marked, dyno points of the click map, Nowlan's damping-ratio bands (Table 7-2) shaded.
"""

from __future__ import annotations

import numpy as np
from dash import Input, Output, dcc, html

import dampviz as dv
from dampviz.errors import DampvizError
from dampviz.units import display

from .. import ids, services
from ..style import (AXLE_COLOURS, CORNER_COLOURS, LEGEND_INSIDE, SLOT_DASH, axis,
                     base_layout, baseline_series, compact, graph, new_figure, slot_legend,
                     slot_of)
from ..framework import View

NAME = "curves"
TAB = ids.TAB_CURVES
V_MAX_M_S = 0.3


def layout():
    return dcc.Tab(label="Damper curves", value=TAB, id=TAB, className="tab", children=[
        html.Div(className="view-controls", children=[
            dcc.RadioItems(id=ids.CURVES_AT, value="damper", inline=True, className="radio",
                           options=[{"label": "at the damper", "value": "damper"},
                                    {"label": "at the wheel", "value": "wheel"}])]),
        graph(ids.GRAPH_DAMPER_CURVES, "calc(100vh - 210px)")])


def update_curves(gate, at):
    """The damper-curves figure of the gate's session (:data:`VIEW`'s compute)."""
    units = gate.units           # the session bar's units switch (radio-units)
    if at not in ("damper", "wheel"):
        raise DampvizError(f"curves: place must be damper|wheel, got {at!r}")
    setup = services.setup_of(gate.session)
    base = {slot: services.setup_of(bs) for slot, bs, _label in gate.baselines}
    return curves_figure(setup, base, at, units, per_corner=gate.session["per_corner"])


def curve_series(setup, at, per_corner=False):
    """({label: {"v", "f", "knees", "colour"}}, {label: (v, F, colour)} dyno points) of a setup:
    one curve per axle when left and right are equal, else one per corner."""
    corners = dv.CORNERS if per_corner or not setup.linked else ("FL", "RL")
    curves, dyno = {}, {}
    for k in corners:
        c = setup.corner(k)
        axle = dv.AXLE_OF[k]
        pts = c.model.dyno_points_at(c.clicks) if c.clicks is not None else None
        dc = dv.damper_curves(c.damper_at_damper, c.mr, v_max_m_s=V_MAX_M_S, dyno_points=pts)
        label = k if len(corners) == 4 else f"{axle} (L = R)"
        colour = CORNER_COLOURS[k] if len(corners) == 4 else AXLE_COLOURS[axle]
        if at == "damper":
            v, f, kv, kf = dc.v_damper_m_s, dc.force_damper_n, dc.knees_damper_m_s, dc.knees_damper_n
            dv_, df_ = dc.dyno_v_damper_m_s, dc.dyno_f_damper_n
        else:
            v, f, kv, kf = dc.v_wheel_m_s, dc.force_wheel_n, dc.knees_wheel_m_s, dc.knees_wheel_n
            dv_, df_ = dc.dyno_v_wheel_m_s, dc.dyno_f_wheel_n
        curves[label] = {"v": v, "f": f, "knees": list(zip(kv, kf)), "colour": colour}
        if len(dv_):
            dyno[label] = (dv_, df_, colour)
    return curves, dyno


def nowlan_band_series(setup, at):
    """Nowlan's Table 7-2 bands per axle with the axle's knees ({label: (band, colour)})."""
    bands = {}
    for axle, corner in (("front", "FL"), ("rear", "RL")):
        d = setup.corner(corner).damper_at_damper
        b = dv.nowlan_bands(setup.vehicle, axle=axle, v_knee_bump_m_s=d.v_knee_bump,
                            v_knee_rebound_m_s=d.v_knee_rebound, v_max_m_s=V_MAX_M_S)
        if at == "damper":
            v, lo, hi = b.v_damper_m_s, b.force_lo_damper_n, b.force_hi_damper_n
        else:
            v, lo, hi = b.v_wheel_m_s, b.force_lo_wheel_n, b.force_hi_wheel_n
        pos, neg = v >= 0, v <= 0
        label = axle if axle == "front" else "rear (front ranges applied, assumption)"
        bands[label] = ({"bump": (v[pos], lo[pos], hi[pos]), "rebound": (v[neg], lo[neg], hi[neg])},
                        AXLE_COLOURS[axle])
    return bands


def curves_figure(setup, base, at, units, per_corner=False):
    """The damper-curves figure of a setup and of the pinned baselines ``base`` = {slot: Setup}
    (a bare Setup is baseline A), each in its slot's dash style."""
    curves, dyno = curve_series(setup, at, per_corner)
    if base is not None and not isinstance(base, dict):
        base = {"A": base}
    bcurves = {slot: curve_series(b, at, per_corner)[0] for slot, b in (base or {}).items()}
    return damper_curves_figure(curves, bcurves, dyno, nowlan_band_series(setup, at), at, units)


def corners_of(x, y, rtol=1e-9):
    """The vertices of the polyline (x, y) where it turns: the points inside a straight piece
    dropped (Nowlan's bands are straight between the knees: 600 points drawn as 6, the same
    shape). ``rtol``: a turn smaller than this share of the segments' lengths is straight."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3:
        return x, y
    dx, dy = np.diff(x), np.diff(y)
    cross = dx[:-1] * dy[1:] - dy[:-1] * dx[1:]
    size = np.hypot(dx[:-1], dy[:-1]) * np.hypot(dx[1:], dy[1:])
    dot = dx[:-1] * dx[1:] + dy[:-1] * dy[1:]
    straight = (np.abs(cross) <= rtol * size) & (dot > 0)
    keep = np.concatenate([[True], ~straight, [True]])
    return x[keep], y[keep]


def damper_curves_figure(curves, baseline=None, dyno=None, bands=None, at="damper", units="si"):
    """Force against velocity, bump (+) and rebound (−), knees marked.

    Parameters
    ----------
    curves : dict
        {label: {"v": v [m/s], "f": F [N], "knees": [(v, F), ...], "colour": str}}.
    baseline : dict, optional
        {slot "A"|"B"|"C": curves of that baseline} (a bare curves dict is baseline A).
    dyno : dict, optional
        {label: (v [m/s], F [N], colour)} measured points.
    bands : dict, optional
        {label: nowlan_band(...) output, colour} shaded.
    """
    vs, vu = display("velocity", units)
    fs, fu = display("force", units)
    fig = new_figure()
    for label, (band, colour) in (bands or {}).items():
        for side in ("bump", "rebound"):
            v, lo, hi = band[side]
            bx, by = corners_of(np.concatenate([v, v[::-1]]) * vs,
                                np.concatenate([lo, hi[::-1]]) * fs)
            fig.add_trace(dict(type="scatter", x=bx, y=by, mode="lines", fill="toself",
                                     fillcolor=colour, line=dict(width=0), hoverinfo="skip",
                                     opacity=0.13, name=f"Nowlan ζ band {label} (Table 7-2)",
                                     legendgroup=f"band{label}", showlegend=side == "bump"))
    if baseline and not set(baseline) <= set(SLOT_DASH):
        baseline = {"A": baseline}
    pins = baseline_series(baseline)
    fig.add_traces(slot_legend(slot_of(p[0]) for p in pins))
    for suffix, group, dash, opac in (("", curves, None, 1.0), *pins):
        slot = slot_of(suffix)
        for label, c in (group or {}).items():
            fig.add_trace(dict(type="scatter", x=compact(np.asarray(c["v"]) * vs), y=compact(np.asarray(c["f"]) * fs), mode="lines",
                                     name=label + suffix, opacity=opac, showlegend=not slot,
                                     **({"legendgroup": f"baseline {slot}"} if slot else {}),
                                     line=dict(color=c["colour"], dash=dash or "solid", width=2),
                                     hovertemplate=f"v = %{{x:.1f}} {vu}<br>F = %{{y:.0f}} {fu}"
                                                   f"<extra>{label}{suffix}</extra>"))
            if not suffix and c.get("knees"):
                kv, kf = zip(*c["knees"])
                fig.add_trace(dict(type="scatter", x=np.array(kv) * vs, y=np.array(kf) * fs,
                                         mode="markers", name=f"{label} knees",
                                         marker=dict(symbol="diamond", size=9, color=c["colour"],
                                                     line=dict(color="white", width=1)),
                                         hovertemplate=f"knee: %{{x:.1f}} {vu}, %{{y:.0f}} {fu}"
                                                       "<extra></extra>"))
    for label, (v, f, colour) in (dyno or {}).items():
        fig.add_trace(dict(type="scatter", x=np.asarray(v) * vs, y=np.asarray(f) * fs, mode="markers",
                                 name=f"{label} dyno points",
                                 marker=dict(symbol="x", size=7, color=colour),
                                 hovertemplate=f"dyno: %{{x:.1f}} {vu}, %{{y:.0f}} {fu}"
                                               "<extra></extra>"))
    where = "at the damper" if at == "damper" else "at the wheel"
    base_layout(fig, f"Damper force against velocity {where} (bump +, rebound −)",
                 hovermode="closest", legend=dict(LEGEND_INSIDE, x=0.01, xanchor="left"),
                 xaxis=axis(title=dict(text=f"velocity {where} [{vu}]"), zeroline=True,
                             zerolinecolor="#9aa5b1"),
                 yaxis=axis(title=dict(text=f"force {where} [{fu}]"), zeroline=True,
                             zerolinecolor="#9aa5b1"))
    return fig



#: the damper-curves tab
VIEW = View(NAME, TAB, layout, outputs=[Output(ids.GRAPH_DAMPER_CURVES, "figure")],
            inputs=[Input(ids.CURVES_AT, "value")], compute=update_curves,
            skip_unchanged=False)                # its one figure changes with every move
