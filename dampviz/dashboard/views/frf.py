"""FRF tab: Bode plot of the half-car and quarter-car responses to road displacement.

The linear models use the equivalent linear damping at the wheel of the current setup
(:func:`services.metrics`, its source named in the info line and the title); the pinned baselines
is drawn dashed. Every oscillating mode of the half car (each complex eigenvalue pair) is marked
at its damped frequency, mixed modes named as mixed ("pitch / rear wheel hop, 7.67 Hz"), the
labels stacked so that none overlaps another; overdamped modes are listed in the legend.
"""

from __future__ import annotations

import math

import numpy as np
from dash import Input, Output, dcc, html

from dampviz.units import M_PER_IN

from .. import ids, services
from ..figunits import num, relabel
from ..style import (FRONT, GREY, HEAVE, HZ_HOVER_TITLE, PITCH, REAR, axis,
                     base_layout, baseline_series, compact, graph, new_figure, slot_legend,
                     slot_of)
from ..framework import View

NAME = "frf"
TAB = ids.TAB_FRF
DOF_LABELS = {
    "front_unsprung": "front unsprung",
    "rear_unsprung": "rear unsprung",
    "heave": "heave",
    "pitch": "pitch",
    "qc_front_sprung": "¼-car front sprung",
    "qc_front_unsprung": "¼-car front unsprung",
    "qc_rear_sprung": "¼-car rear sprung",
    "qc_rear_unsprung": "¼-car rear unsprung",
}
DEFAULT_DOFS = ["front_unsprung", "rear_unsprung", "heave", "pitch"]


def layout():
    return dcc.Tab(label="FRF", value=TAB, id=TAB, className="tab", children=[
        html.Div(className="view-controls", children=[
            dcc.Checklist(id=ids.FRF_DOFS, inline=True, className="radio", value=DEFAULT_DOFS,
                          options=[{"label": v, "value": k} for k, v in DOF_LABELS.items()]),
            dcc.RadioItems(id=ids.FRF_XSCALE, value="log", inline=True, className="radio",
                           options=[{"label": "log f", "value": "log"},
                                    {"label": "linear f", "value": "linear"}])]),
        html.Div(id=ids.FRF_INFO, className="info-line"),
        graph(ids.GRAPH_FRF, "calc(100vh - 230px)")])


def update_frf(gate, dofs, xscale):
    """The Bode plot and the info line of the gate's session (:data:`VIEW`'s compute)."""
    m = services.metrics(gate.session, gate.options)
    f, cur, modes = services.frf(m, xscale)
    bases = {slot: services.frf(services.metrics(b, gate.options), xscale)[1]
             for slot, b, _label in gate.baselines}
    dofs = [d for d in (dofs or []) if d in DOF_LABELS]
    units = gate.units
    fig = frf_figure(f, cur, bases, dofs, xscale, modes,
                     subtitle=f"c_eq front {num(m.c_eq['front'], 'damping', units)} · rear "
                              f"{num(m.c_eq['rear'], 'damping', units)} "
                              f"{relabel('N·s/m', {'damping'}, units)} at the wheel — "
                              f"{services.eq_short(m, units)}")
    return frf_in_units(fig, units), eq_info_text(m, units)


def eq_info_text(m, units="si"):
    """Where the linear models' damping comes from (a :class:`services.Metrics`): the source
    named in full (its ``eq_label``) and the coefficients at the wheel (N·s/m or lbf·s/in)."""
    cf, cr = num(m.c_eq["front"], "damping", units), num(m.c_eq["rear"], "damping", units)
    cu = relabel("N·s/m", {"damping"}, units)
    if m.mode == "clicks":
        return (f"Linear models use the equivalent linear coefficient of the clicked dampers, "
                f"source: {services.eq_text(m, units)}: front {cf} {cu}, rear {cr} {cu} at the "
                f"wheel (mean of left and right).")
    return (f"Direct mode: front {cf} {cu}, rear {cr} {cu} at the wheel (equivalent "
            f"linear, source: {services.eq_text(m, units)}).")


def frf_in_units(fig, units="si"):
    """The FRF figure in ``units``: |H| [m/m] is dimensionless and stays; the pitch gain
    [rad/m] becomes deg/in (× 0.0254 × 180/π) in imperial, on its trace, its hover and the axis
    title (rad/in would put it 40 times below the |H| curves on the same axis: a flat line)."""
    if units != "imperial":
        return fig
    per = M_PER_IN * 180.0 / math.pi
    for tr in fig["data"]:
        if "rad/m" in str(tr.get("hovertemplate", "")) and tr.get("yaxis", "y") == "y":
            tr["y"] = [v * per if v is not None else v for v in tr["y"]]
            tr["hovertemplate"] = tr["hovertemplate"].replace("rad/m", "deg/in")
    ax = fig["layout"].get("yaxis") or {}
    if isinstance(ax.get("title"), dict):
        ax["title"] = dict(ax["title"], text=ax["title"]["text"].replace(
            "|H| [m/m]; pitch [rad/m]", "|H| [m/m, dimensionless]; pitch [deg/in]"))
    return fig


#: estimated label width: characters of 10 px text [px] and plot width [px] (a 1920 px screen
#: less the control column); used only to stack labels so that none runs into another
_CHAR_PX, _PLOT_PX = 5.6, 1300.0


def mode_marks(modes, xscale="log", f_range=(0.3, 30.0)):
    """Where each oscillating mode is marked: [(f_hz, label, row, hover)], ascending in f.

    Every complex eigenvalue pair of the half car is a mark (``Modes.overdamped`` False); the
    label is the mode's name from its energy shares with its damped frequency, e.g. "pitch / rear
    wheel hop, 7.67 Hz". Labels are stacked in rows: a label goes into the first row whose last
    label ends (estimated width) before it starts, so no two labels overlap.

    Parameters
    ----------
    modes : Modes
        ``dv.half_car_modes`` result.
    xscale : {"log", "linear"}
        Frequency axis scale.
    f_range : (float, float)
        Shown frequency range [Hz].
    """
    lo, hi = f_range
    span = np.log10(hi / lo) if xscale == "log" else hi - lo
    per_px = span / _PLOT_PX
    shown = sorted(
        (float(fd), i) for i, (fd, od) in enumerate(zip(modes.damped_hz, modes.overdamped))
        if not od and np.isfinite(fd) and fd > 0)
    ends, out = [], []
    for fd, i in shown:
        label = f"{modes.names[i]}, {fd:.2f} Hz"
        x0 = float(np.log10(fd)) if xscale == "log" else fd
        x1 = x0 + (len(label) * _CHAR_PX + 8.0) * per_px
        row = next((r for r, end in enumerate(ends) if end < x0), len(ends))
        if row == len(ends):
            ends.append(x1)
        else:
            ends[row] = x1
        shares = ", ".join(f"{d} {100 * modes.energy_shares[i, j]:.0f} %"
                           for j, d in enumerate(modes.dof_names)
                           if modes.energy_shares[i, j] >= 0.005)
        hover = (f"{modes.label(i)}<br>kinetic energy: {shares}"
                 if modes.energy_shares is not None else modes.label(i))
        out.append((fd, label, row, hover))
    return out


def overdamped_note(modes):
    """The legend's words for the modes that do not oscillate, each named once with its ζ:
    " · overdamped (no oscillation): pitch mode ζ 1.13; front wheel hop / heave mode ζ 2.47"
    ("" when every mode oscillates). They have no frequency, so they have no mark."""
    over = [f"{modes.names[i]} mode ζ {modes.damping_ratio[i]:.2f}"
            for i, od in enumerate(modes.overdamped) if od]
    return f" · overdamped (no oscillation): {'; '.join(over)}" if over else ""


_DOF_STYLE = {
    "front_unsprung": ("front unsprung (half car)", FRONT, "solid", "m/m"),
    "rear_unsprung": ("rear unsprung (half car)", REAR, "solid", "m/m"),
    "heave": ("heave (half car)", HEAVE, "solid", "m/m"),
    "pitch": ("pitch (half car)", PITCH, "solid", "rad/m"),
    "qc_front_sprung": ("¼-car front sprung", FRONT, "dot", "m/m"),
    "qc_front_unsprung": ("¼-car front unsprung", FRONT, "dashdot", "m/m"),
    "qc_rear_sprung": ("¼-car rear sprung", REAR, "dot", "m/m"),
    "qc_rear_unsprung": ("¼-car rear unsprung", REAR, "dashdot", "m/m"),
}


def frf_figure(f_hz, current, baseline=None, dofs=None, xscale="log", modes=None,
               subtitle=""):
    """Bode plot: |H| over phase, current solid and baselines A/B/C in their dash styles, modal
    frequencies marked.

    Parameters
    ----------
    f_hz : ndarray
        Frequency grid [Hz].
    current : dict
        {dof: complex FRF} as :func:`services.frf` gives.
    baseline : dict, optional
        The pinned baselines: {slot "A"|"B"|"C": {dof: complex FRF}}, each drawn in its slot's
        dash style (a bare {dof: FRF} is baseline A).
    modes : Modes, optional
        Half-car modes of the current setup (damped frequencies are marked).
    """
    dofs = [d for d in (dofs or list(_DOF_STYLE)) if d in current]
    fx = compact(f_hz)
    fig = new_figure()
    traces = []
    pins = baseline_series(baseline)
    traces += slot_legend(slot_of(p[0]) for p in pins if p[1])
    for label_suffix, series, dash_override, opacity in (("", current, None, 1.0), *pins):
        if not series:
            continue
        slot = slot_of(label_suffix)
        for d in dofs:
            name, colour, dash, unit = _DOF_STYLE[d]
            h = series[d]
            dash = dash_override or dash
            group = f"baseline {slot}" if slot else d
            traces.append(dict(
                type="scatter", x=fx, y=compact(np.abs(h)), name=name + label_suffix, legendgroup=group,
                opacity=opacity, xaxis="x", yaxis="y", showlegend=not slot,
                line=dict(color=colour, dash=dash, width=2 if not label_suffix else 1.6),
                hovertemplate=f"%{{y:.3g}} {unit}<extra>{name}{label_suffix}</extra>"))
            traces.append(dict(
                type="scatter", x=fx, y=compact(np.degrees(np.unwrap(np.angle(h)))),
                name=name + label_suffix, legendgroup=group, showlegend=False, opacity=opacity,
                xaxis="x2", yaxis="y2", line=dict(color=colour, dash=dash, width=1.4),
                hovertemplate=f"%{{y:.1f}}°<extra>{name}{label_suffix}</extra>"))
    notes = []
    if modes is not None and dofs:
        top = max(float(np.max(np.abs(current[d]))) for d in dofs) * 1.05
        xs, ys = [], []
        f_lo, f_hi = float(np.min(f_hz)), float(np.max(f_hz))
        marks = mode_marks(modes, xscale, (f_lo, f_hi))
        for fd, label, row, _hover in marks:
            xs += [fd, fd, None]
            ys += [0.0, top, None]
            # annotation x on a log axis is log10 of the value (plotly convention)
            ax = float(np.log10(fd)) if xscale == "log" else fd
            notes.append(dict(x=ax, y=1.0, xref="x", yref="y domain", text=label,
                              showarrow=False, xanchor="left", yanchor="top", xshift=3,
                              yshift=-13 * row, font=dict(size=10, color=GREY),
                              bgcolor="rgba(255,255,255,0.75)"))
        traces.append(dict(type="scatter", x=xs, y=ys, mode="lines",
                           line=dict(color=GREY, dash="dot", width=1), xaxis="x", yaxis="y",
                           name="damped modal frequencies" + overdamped_note(modes),
                           hoverinfo="skip"))
        # one hover point per mode at the top of its line: name, ζ and energy shares
        traces.append(dict(type="scatter", x=[m[0] for m in marks], y=[top] * len(marks),
                           mode="markers", marker=dict(color=GREY, size=6, symbol="triangle-down"),
                           xaxis="x", yaxis="y", name="mode", showlegend=False,
                           hovertext=[m[3] for m in marks], hoverinfo="text"))
    fig.add_traces(traces)
    ticks = dict(tickvals=[0.3, 0.5, 1, 2, 3, 5, 10, 20, 30]) if xscale == "log" else {}
    base_layout(fig, "Frequency response to road displacement" + (f" — {subtitle}" if subtitle
                                                                    else ""),
                 xaxis=axis(type=xscale, anchor="y", domain=[0, 1], showticklabels=False,
                             unifiedhovertitle=HZ_HOVER_TITLE, **ticks),
                 yaxis=axis(title=dict(text="|H| [m/m]; pitch [rad/m]"), domain=[0.38, 1.0],
                             rangemode="tozero", anchor="x"),
                 xaxis2=axis(type=xscale, anchor="y2", domain=[0, 1], matches="x",
                              title=dict(text="frequency [Hz]"),
                              unifiedhovertitle=HZ_HOVER_TITLE, **ticks),
                 yaxis2=axis(title=dict(text="phase [deg]"), domain=[0.0, 0.33], dtick=90,
                              anchor="x2"), annotations=notes,
                 margin=dict(l=64, b=48))
    return fig



#: the FRF tab
VIEW = View(NAME, TAB, layout, outputs=[Output(ids.GRAPH_FRF, "figure"),
                                        Output(ids.FRF_INFO, "children")],
            inputs=[Input(ids.FRF_DOFS, "value"), Input(ids.FRF_XSCALE, "value")],
            compute=update_frf, skip_unchanged=False)     # the figure and info move together
