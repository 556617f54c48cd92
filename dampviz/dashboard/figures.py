"""Figure builders: pure functions from the core's result objects to ``plotly.graph_objects.Figure``.

Colours are consistent everywhere: front in blue, rear in orange, body modes in green/purple; the
pinned baseline is the same hue, dashed. Every axis carries its unit; every trace hovers its value.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go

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
# header of an "x unified" hover box on a frequency axis (the raw x had no unit: "2.392902")
HZ_HOVER_TITLE = dict(text="f = %{x:.3g} Hz")
N_PER_LBF = 4.4482216152605
MM_PER_IN = 25.4

_FONT = dict(family="Inter, 'Segoe UI', Roboto, Helvetica, Arial, sans-serif", size=12,
             color="#1d2733")
_AXIS = dict(showline=True, linecolor="#9aa5b1", mirror=True, gridcolor="#e8ecf0",
             zeroline=False, ticks="outside", tickcolor="#9aa5b1", ticklen=3)


def _figure():
    """An empty figure that skips plotly.py's property validation (5x faster to build; the
    builders below only use valid properties, and the tests render every figure)."""
    return go.Figure(_validate=False)


def _axis(**kw):
    return {**_AXIS, **kw}


def _base_layout(fig, title=None, legend=None, subtitle=None, **kw):
    lay = dict(template="plotly_white", font=_FONT, margin=dict(l=64, r=20, t=62, b=48),
               legend=legend or dict(orientation="h", yanchor="bottom", y=1.005, xanchor="left",
                                     x=0, font=dict(size=11), bgcolor="rgba(255,255,255,0.7)"),
               hovermode="x unified", uirevision="keep")
    if title:
        lay["title"] = dict(text=title, x=0.0, xref="paper", y=0.995, yanchor="top",
                            font=dict(size=13))
        if subtitle:
            lay["title"]["subtitle"] = dict(text=subtitle, font=dict(size=11, color=GREY))
    lay.update(kw)
    fig.update_layout(**lay)
    return fig


_LEGEND_INSIDE = dict(orientation="v", yanchor="top", y=0.99, xanchor="right", x=0.99,
                      font=dict(size=11), bgcolor="rgba(255,255,255,0.8)",
                      bordercolor="#d5dbe2", borderwidth=1)


def empty_figure(message="computing…"):
    """A blank figure carrying a message (used while computing or when a core is missing)."""
    fig = _figure()
    fig.update_layout(template="plotly_white", margin=dict(l=10, r=10, t=10, b=10),
                      xaxis=dict(visible=False), yaxis=dict(visible=False),
                      annotations=[dict(text=message, x=0.5, y=0.5, xref="paper", yref="paper",
                                        showarrow=False, font=dict(size=14, color=GREY))])
    return fig


# ------------------------------------------------------------------------------------------------
# FRF
# ------------------------------------------------------------------------------------------------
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


def frf_series(half, quarter):
    """{dof: complex ndarray} from a HalfCarFRF and {axle: QuarterCarFRF}."""
    out = {"front_unsprung": half.front_unsprung, "rear_unsprung": half.rear_unsprung,
           "heave": half.heave, "pitch": half.pitch}
    for axle, q in quarter.items():
        out[f"qc_{axle}_sprung"] = q.sprung
        out[f"qc_{axle}_unsprung"] = q.unsprung
    return out


def frf_figure(f_hz, current, baseline=None, dofs=None, xscale="log", modes=None,
               subtitle=""):
    """Bode plot: |H| over phase, current solid and baseline dashed, modal frequencies marked.

    Parameters
    ----------
    f_hz : ndarray
        Frequency grid [Hz].
    current, baseline : dict
        {dof: complex FRF} as :func:`frf_series` (baseline optional).
    modes : Modes, optional
        Half-car modes of the current setup (damped frequencies are marked).
    """
    dofs = [d for d in (dofs or list(_DOF_STYLE)) if d in current]
    fig = _figure()
    traces = []
    for label_suffix, series, dash_override, opacity in (
            ("", current, None, 1.0), (" · baseline", baseline, BASE_DASH, 0.75)):
        if not series:
            continue
        for d in dofs:
            name, colour, dash, unit = _DOF_STYLE[d]
            h = series[d]
            dash = dash_override or dash
            group = d + label_suffix
            traces.append(dict(
                type="scatter", x=f_hz, y=np.abs(h), name=name + label_suffix, legendgroup=group,
                opacity=opacity, xaxis="x", yaxis="y",
                line=dict(color=colour, dash=dash, width=2 if not label_suffix else 1.6),
                hovertemplate=f"%{{y:.3g}} {unit}<extra>{name}{label_suffix}</extra>"))
            traces.append(dict(
                type="scatter", x=f_hz, y=np.degrees(np.unwrap(np.angle(h))),
                name=name + label_suffix, legendgroup=group, showlegend=False, opacity=opacity,
                xaxis="x2", yaxis="y2", line=dict(color=colour, dash=dash, width=1.4),
                hovertemplate=f"%{{y:.1f}}°<extra>{name}{label_suffix}</extra>"))
    notes = []
    if modes is not None and dofs:
        top = max(float(np.max(np.abs(current[d]))) for d in dofs) * 1.05
        xs, ys = [], []
        shown = sorted((float(fd), name) for name, fd, od in
                       zip(modes.names, modes.damped_hz, modes.overdamped)
                       if not od and np.isfinite(fd) and fd > 0)
        prev_x, row = None, 0
        for fd, name in shown:
            xs += [fd, fd, None]
            ys += [0.0, top, None]
            # annotation x on a log axis is log10 of the value (plotly convention)
            ax = float(np.log10(fd)) if xscale == "log" else fd
            # a label that would run into the previous one goes one line lower
            near = prev_x is not None and ax - prev_x < (0.15 if xscale == "log" else 2.5)
            row = row + 1 if near else 0
            prev_x = ax
            notes.append(dict(x=ax, y=1.0, xref="x", yref="y domain", text=f"{name} {fd:.2f} Hz",
                              showarrow=False, xanchor="left", yanchor="top", xshift=3,
                              yshift=-13 * row, font=dict(size=10, color=GREY)))
        over = [n for n, od in zip(modes.names, modes.overdamped) if od]
        traces.append(dict(type="scatter", x=xs, y=ys, mode="lines",
                           line=dict(color=GREY, dash="dot", width=1), xaxis="x", yaxis="y",
                           name="damped modal frequencies" + (
                               f" (overdamped: {', '.join(over)})" if over else ""),
                           hoverinfo="skip"))
    fig.add_traces(traces)
    ticks = dict(tickvals=[0.3, 0.5, 1, 2, 3, 5, 10, 20, 30]) if xscale == "log" else {}
    _base_layout(fig, "Frequency response to road displacement" + (f" — {subtitle}" if subtitle
                                                                    else ""),
                 xaxis=_axis(type=xscale, anchor="y", domain=[0, 1], showticklabels=False,
                             unifiedhovertitle=HZ_HOVER_TITLE, **ticks),
                 yaxis=_axis(title=dict(text="|H| [m/m]; pitch [rad/m]"), domain=[0.38, 1.0],
                             rangemode="tozero", anchor="x"),
                 xaxis2=_axis(type=xscale, anchor="y2", domain=[0, 1], matches="x",
                              title=dict(text="frequency [Hz]"),
                              unifiedhovertitle=HZ_HOVER_TITLE, **ticks),
                 yaxis2=_axis(title=dict(text="phase [deg]"), domain=[0.0, 0.33], dtick=90,
                              anchor="x2"), annotations=notes,
                 margin=dict(l=64, r=20, t=88 if baseline else 62, b=48))
    return fig


# ------------------------------------------------------------------------------------------------
# evaluation criterion
# ------------------------------------------------------------------------------------------------
def criterion_figure(front_sweep, rear_sweep, c_now, base=None, method_label=""):
    """R against damping at the wheel for the front and rear tyres.

    ``front_sweep`` sweeps the front with the rear held at its current value (a CriterionSweep
    with swept="front"), ``rear_sweep`` the other way round. ``c_now`` = {"front": c, "rear": c}
    at the wheel marks the current equivalent coefficients; optima are marked with stars.
    ``base`` = (front_sweep, rear_sweep, c_base) of the pinned baseline.
    """
    fig = _figure()
    for label, fs, rs, cn, dash, opac in (
            ("", front_sweep, rear_sweep, c_now, "solid", 1.0),
            (" · baseline", *(base or (None, None, None)), BASE_DASH, 0.75)):
        if fs is None:
            continue
        for axle, sw, colour in (("front", fs, FRONT), ("rear", rs, REAR)):
            r = sw.front if axle == "front" else sw.rear
            c_opt = sw.c_opt_front if axle == "front" else sw.c_opt_rear
            r_min = sw.r_min_front if axle == "front" else sw.r_min_rear
            other = "rear" if axle == "front" else "front"
            fig.add_trace(dict(type="scatter", 
                x=sw.c_grid, y=r, mode="lines", opacity=opac,
                name=f"{axle} tyre R (c_{other} held {sw.held_c_wheel:.0f}){label}",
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
                marker=dict(symbol="circle-open" if label else "circle", size=11, color=colour,
                            line=dict(width=2, color=colour)),
                hovertemplate=f"{axle} current{label}: c_eq = %{{x:.0f}} N·s/m at the wheel, "
                              "R = %{y:.4g}<extra></extra>"))
    # the method/road/g as a subtitle: on the title line it ran under the mode bar
    _base_layout(fig, "R per tyre", subtitle=method_label, hovermode="closest",
                 legend=_LEGEND_INSIDE,
                 xaxis=_axis(title=dict(text="damping at the wheel of the swept axle [N·s/m]")),
                 yaxis=_axis(title=dict(text=_r_axis_title(front_sweep.method))))
    return fig


def _r_axis_title(method):
    """What R is, per method: the thesis' band sum (Appendix B load) or the exact sigma_F."""
    if method == "thesis":
        return "R = k_t·√Σ(Z1 − |H_u|·Z1)² / W_App.B [-]"
    return "R = σ_F / static corner load [-]"


def rmap_figure(cmap, c_now, which="total"):
    """Contour map of R over (c_front, c_rear) at the wheel with the current point and optima."""
    z = {"front": cmap.front, "rear": cmap.rear, "total": cmap.front + cmap.rear}[which]
    fig = _figure()
    fig.add_trace(dict(type="contour", 
        x=cmap.c_front_grid, y=cmap.c_rear_grid, z=z, colorscale="Viridis", ncontours=24,
        colorbar=dict(title=dict(text=f"R {which} [-]", side="right"), thickness=12),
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
    _base_layout(fig, f"R map {n_f} × {n_r}, sum of front and rear tyres — method {cmap.method}",
                 hovermode="closest",
                 legend=dict(orientation="h", y=-0.1, yanchor="top", x=0, font=dict(size=11)),
                 margin=dict(l=64, r=20, t=40, b=48),
                 xaxis=_axis(title=dict(text="front damping at the wheel [N·s/m]"),
                             constrain="domain"),
                 # one N·s/m is as long on both axes: the map is not squashed
                 yaxis=_axis(title=dict(text="rear damping at the wheel [N·s/m]"),
                             scaleanchor="x", scaleratio=1, constrain="domain"))
    return fig


# ------------------------------------------------------------------------------------------------
# seven-post rig
# ------------------------------------------------------------------------------------------------
def rig_figure(rig, base=None, mode="heave"):
    """CPL amplitude against frequency, per tyre (linear method)."""
    fig = _figure()
    for label, r, dash, opac in (("", rig, "solid", 1.0), (" · baseline", base, BASE_DASH, 0.75)):
        if r is None:
            continue
        for axle, amp, colour in (("front", r.amplitude_front_n, FRONT),
                                  ("rear", r.amplitude_rear_n, REAR)):
            amp = np.asarray(amp)
            if amp.ndim == 2:          # (tyre pair, f): one trace per tyre
                amp = amp[0]
            fig.add_trace(dict(type="scatter", x=r.f_hz, y=amp, mode="lines", opacity=opac,
                                     name=f"{axle} tyres{label}",
                                     line=dict(color=colour, dash=dash, width=2),
                                     hovertemplate="%{y:.0f} N<extra>" + axle + label +
                                                   "</extra>"))
    _base_layout(fig, f"Contact patch load amplitude per tyre, {mode} sweep (linear method)",
                 legend=_LEGEND_INSIDE, xaxis=_axis(title=dict(text="frequency [Hz]"),
                                                    unifiedhovertitle=HZ_HOVER_TITLE),
                 yaxis=_axis(title=dict(text="CPL amplitude [N]"), rangemode="tozero"))
    return fig


def rig_sweep_figure(c_grid, cpl_front_n, cpl_rear_n, c_now, base_c=None, mode="heave"):
    """Linear CPL_rms against damping at the wheel (equal front and rear), current marked."""
    fig = _figure()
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
        for cval, sym, lab in ((c_now, "circle", "current"), (base_c, "circle-open", "baseline")):
            if cval is None:
                continue
            c = float(cval[axle])
            fig.add_trace(dict(type="scatter", x=[c], y=[float(np.interp(c, c_grid, y))], mode="markers",
                                     name=f"{axle} {lab}",
                                     marker=dict(symbol=sym, size=11, color=colour,
                                                 line=dict(width=2, color=colour)),
                                     hovertemplate=f"{axle} {lab}: c_eq %{{x:.0f}} N·s/m, "
                                                   "%{y:.0f} N<extra></extra>"))
    _base_layout(fig, f"CPL_rms against damping, {mode} (other axle held, linear)",
                 hovermode="closest", legend=_LEGEND_INSIDE,
                 xaxis=_axis(title=dict(text="damping at the wheel of the swept axle [N·s/m]")),
                 yaxis=_axis(title=dict(text="CPL_rms [N]")))
    return fig


# ------------------------------------------------------------------------------------------------
# damper curves
# ------------------------------------------------------------------------------------------------
def damper_curves_figure(curves, baseline=None, dyno=None, bands=None, at="damper", units="si"):
    """Force against velocity, bump (+) and rebound (−), knees marked.

    Parameters
    ----------
    curves, baseline : dict
        {label: {"v": v [m/s], "f": F [N], "knees": [(v, F), ...], "colour": str}}.
    dyno : dict, optional
        {label: (v [m/s], F [N], colour)} measured points.
    bands : dict, optional
        {label: nowlan_band(...) output, colour} shaded.
    """
    vs = 1000.0 if units == "si" else 1.0 / 0.0254
    fs = 1.0 if units == "si" else 1.0 / N_PER_LBF
    vu, fu = ("mm/s", "N") if units == "si" else ("in/s", "lbf")
    fig = _figure()
    for label, (band, colour) in (bands or {}).items():
        for side in ("bump", "rebound"):
            v, lo, hi = band[side]
            fig.add_trace(dict(type="scatter", x=np.concatenate([v, v[::-1]]) * vs,
                                     y=np.concatenate([lo, hi[::-1]]) * fs, fill="toself",
                                     fillcolor=colour, line=dict(width=0), hoverinfo="skip",
                                     opacity=0.13, name=f"Nowlan ζ band {label} (Table 7-2)",
                                     legendgroup=f"band{label}", showlegend=side == "bump"))
    for suffix, group, dash, opac in (("", curves, "solid", 1.0),
                                      (" · baseline", baseline, BASE_DASH, 0.8)):
        for label, c in (group or {}).items():
            fig.add_trace(dict(type="scatter", x=c["v"] * vs, y=c["f"] * fs, mode="lines",
                                     name=label + suffix, opacity=opac,
                                     line=dict(color=c["colour"], dash=dash, width=2),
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
    _base_layout(fig, f"Damper force against velocity {where} (bump +, rebound −)",
                 hovermode="closest", legend=dict(_LEGEND_INSIDE, x=0.01, xanchor="left"),
                 xaxis=_axis(title=dict(text=f"velocity {where} [{vu}]"), zeroline=True,
                             zerolinecolor="#9aa5b1"),
                 yaxis=_axis(title=dict(text=f"force {where} [{fu}]"), zeroline=True,
                             zerolinecolor="#9aa5b1"))
    return fig


# ------------------------------------------------------------------------------------------------
# histograms
# ------------------------------------------------------------------------------------------------
def histogram_figure(hist, base=None, zones=None, title="", fit=True):
    """Damper-velocity histograms of the four corners, zone shading and shares.

    Parameters
    ----------
    hist, base : dict
        {corner: {"centres_m_s": [...], "percent": [...], "shares": {ls_bump: %, ...},
        "fit_percent": [...] or None}} (JSON-ready summaries of the core's CornerHistograms).
    zones : dict
        {corner: (v_zone_rebound, v_zone_bump)} at the damper [m/s].
    """
    fig = _figure()
    traces, shapes, annotations, axes = [], [], [], {}
    dom_x = ([0.0, 0.475], [0.525, 1.0])
    dom_y = ([0.56, 1.0], [0.0, 0.44])
    for n, corner in enumerate(("FL", "FR", "RL", "RR")):
        row, col = n // 2, n % 2
        sfx = "" if n == 0 else str(n + 1)
        xa, ya = "x" + sfx, "y" + sfx
        axes["xaxis" + sfx] = _axis(domain=dom_x[col], anchor=ya, matches="x" if n else None,
                                    title=dict(text="damper velocity at the damper [mm/s] "
                                                    "(end bins hold everything beyond)")
                                    if row == 1 else None)
        axes["yaxis" + sfx] = _axis(domain=dom_y[row], anchor=xa, rangemode="tozero",
                                    title=dict(text="time [%]") if col == 0 else None)
        h = hist.get(corner)
        annotations.append(dict(text=_hist_title(corner, h), x=sum(dom_x[col]) / 2,
                                y=dom_y[row][1], xref="paper", yref="paper", xanchor="center",
                                yanchor="bottom", showarrow=False, font=dict(size=11)))
        if h is None:
            continue
        colour = FRONT if corner[0] == "F" else REAR
        x = np.asarray(h["centres_m_s"]) * 1000.0
        width = float(x[1] - x[0]) if x.size > 1 else 4.0
        vz = (zones or {}).get(corner)
        if vz:
            lo, hi = -vz[0] * 1000.0, vz[1] * 1000.0
            for x0, x1, shade in ((lo, 0.0, "rgba(0,0,0,0.06)"), (0.0, hi, "rgba(0,0,0,0.11)")):
                shapes.append(dict(type="rect", xref=xa, yref=ya + " domain", x0=x0, x1=x1,
                                   y0=0, y1=1, fillcolor=shade, line=dict(width=0),
                                   layer="below"))
            for xv in (lo, hi):
                shapes.append(dict(type="line", xref=xa, yref=ya + " domain", x0=xv, x1=xv,
                                   y0=0, y1=1, line=dict(color=GREY, width=1, dash="dot")))
        traces.append(dict(type="bar", x=x, y=h["percent"], width=width * 0.95,
                           marker=dict(color=colour, line=dict(width=0)), name=corner,
                           legendgroup=corner, xaxis=xa, yaxis=ya, showlegend=False,
                           hovertemplate="%{x:.0f} mm/s: %{y:.2f} % of time<extra>" + corner +
                                         "</extra>"))
        if base and base.get(corner):
            b = base[corner]
            traces.append(dict(type="scatter", x=np.asarray(b["centres_m_s"]) * 1000.0,
                               y=b["percent"], mode="lines", xaxis=xa, yaxis=ya,
                               line=dict(color=BASE_DARK[corner[0]], dash=BASE_DASH, width=1.4,
                                         shape="hvh"),
                               name=("front" if corner[0] == "F" else "rear") + " baseline",
                               legendgroup="base" + corner[0], showlegend=corner in ("FL", "RL"),
                               hovertemplate="baseline %{x:.0f} mm/s: %{y:.2f} %"
                                             "<extra></extra>"))
        if fit and h.get("fit_percent"):
            ft = h.get("fit") or {}
            traces.append(dict(type="scatter", x=x, y=h["fit_percent"], mode="lines",
                               name="normal fit", legendgroup="fit", showlegend=n == 0,
                               xaxis=xa, yaxis=ya, line=dict(color="#111", width=1.2),
                               hovertemplate="normal fit (mean %.1f, sd %.1f mm/s) "
                                             % (round(ft.get("mean_m_s", 0) * 1000, 1) + 0.0,
                                                ft.get("std_m_s", 0) * 1000)
                                             + "%{x:.0f} mm/s: %{y:.2f} %<extra></extra>"))
    fig.add_traces(traces)
    _base_layout(fig, title, hovermode="closest", bargap=0, shapes=shapes,
                 annotations=annotations, margin=dict(l=56, r=16, t=70, b=48),
                 legend=dict(orientation="h", yanchor="bottom", y=1.04, x=1.0, xanchor="right",
                             font=dict(size=11)), **axes)
    return fig


def _hist_title(corner, h):
    if not h:
        return corner
    s = h["shares"]
    return (f"{corner}: LS bump {s['ls_bump']:.1f} % · LS reb {s['ls_rebound']:.1f} % · "
            f"HS bump {s['hs_bump']:.1f} % · HS reb {s['hs_rebound']:.1f} %")
