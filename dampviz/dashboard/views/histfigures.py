"""The histogram tab's figures: the four corners' damper-velocity histograms (with the pinned
baselines and a compared source drawn over them) and the log's time strip. Pure builders: JSON-ready
summaries in, plain figure dicts out.
"""

from __future__ import annotations

import numpy as np

import dampviz as dv
from dampviz.units import KMH_PER_MPH, MM_PER_IN, display

from ..style import (BASE_DARK, FRONT, GREY, REAR, SLOT_DASH, TITLE_CHARS, axis, base_layout,
                     new_figure, wrap)
from .histcompare import COMPARE_COLOUR

#: the legend entry of the end bins (drawn outlined in each corner's bars)
OVERFLOW_NAME = "overflow bins (everything beyond)"


def _overflow_legend():
    """The end bins' one legend entry: a grey line of no points (each corner's end bins are
    drawn in the corner's colour, front or rear), in the corners' legend group, so that a click
    on it shows or hides all four."""
    return dict(type="scatter", x=[None], y=[None], mode="lines", name=OVERFLOW_NAME,
                legendgroup="overflow", showlegend=True, hoverinfo="skip",
                line=dict(color=GREY, width=1.5))


def time_strip_figure(st, revision="log", units="si"):
    """The log's time strip: damper positions [mm or in at the damper, bump +] per corner and
    the vehicle speed [km/h or mph] on a second axis; zooming in x selects the time the
    histograms use.
    The units it shows are in ``layout.meta.units`` (a flip of the switch rescales it in the
    browser, ``stripUnits`` in assets/dampviz.js)."""
    from ..style import CORNER_COLOURS
    ls = 1.0 if units == "si" else 1.0 / MM_PER_IN          # shown per mm
    lu, ld = ("mm", 1) if units == "si" else ("in", 3)
    fig = new_figure()
    traces = []
    for c in dv.CORNERS:
        d = st["corners"][c]
        y = d["y"] if units == "si" else [v * ls if v is not None else v for v in d["y"]]
        traces.append(dict(type="scattergl", x=d["t"], y=y, mode="lines", name=c,
                           line=dict(color=CORNER_COLOURS[c], width=1),
                           hovertemplate=f"%{{x:.2f}} s: %{{y:.{ld}f}} {lu}<extra>" + c +
                                         "</extra>"))
    su = "km/h" if units == "si" else "mph"
    if st.get("speed"):
        sy = st["speed"]["y"] if units == "si" else [
            v / KMH_PER_MPH if v is not None else v for v in st["speed"]["y"]]
        traces.append(dict(type="scattergl", x=st["speed"]["t"], y=sy,
                           mode="lines", name="speed", yaxis="y2",
                           line=dict(color=GREY, width=1, dash="dot"),
                           hovertemplate=f"%{{x:.2f}} s: %{{y:.0f}} {su}<extra>speed</extra>"))
    fig.add_traces(traces)
    extra = {"yaxis2": axis(overlaying="y", side="right", title=dict(text=f"speed [{su}]"),
                            fixedrange=True, showgrid=False)} if st.get("speed") else {}
    base_layout(fig, None, dragmode="zoom", uirevision=revision, hovermode="x",
                margin=dict(l=64, r=96 if st.get("speed") else 40, t=8, b=32),
                legend=dict(orientation="h", x=0, y=1.0, yanchor="bottom", font=dict(size=10)),
                xaxis=axis(title=dict(text="time [s]"), range=st["span_s"]),
                yaxis=axis(title=dict(text=f"position [{lu}]<br>bump +"), fixedrange=True),
                meta={"units": units}, **extra)
    return fig


def histogram_figure(hist, base=None, zones=None, title="", fit=True, compare=None,
                     units="si"):
    """Damper-velocity histograms of the four corners, zone shading and shares.

    Parameters
    ----------
    hist : dict
        {corner: {"centres_m_s": [...], "percent": [...], "shares": {ls_bump: %, ...},
        "fit_percent": [...] or None}} (JSON-ready summaries of the core's CornerHistograms).
    base : dict, optional
        {slot "A"|"B"|"C": such a dict} of the pinned baselines, each a step line in its
        slot's dash style (a bare corner dict is baseline A).
    zones : dict
        {corner: (v_zone_rebound, v_zone_bump)} at the damper [m/s].
    compare : (str, dict), optional
        (legend name, corner dict) of a second source, drawn as a solid magenta step line.
    units : {"si", "imperial"}
        Velocities shown in mm/s or in/s.
    """
    vs, vu = display("velocity", units)
    xd = 0 if units == "si" else 2          # decimals of a hovered velocity
    if base and not set(base) <= set(SLOT_DASH):
        base = {"A": base}
    overlays = [(f"baseline {k}", base[k], SLOT_DASH[k], None) for k in sorted(base or {})]
    if compare is not None:
        overlays.append((f"compare: {compare[0]}", compare[1], "solid", COMPARE_COLOUR))
    fig = new_figure()
    traces, shapes, annotations, axes = [], [], [], {}
    dom_x = ([0.0, 0.475], [0.525, 1.0])
    dom_y = ([0.56, 1.0], [0.0, 0.44])
    legend_at = None                         # where the end bins' legend entry goes
    for n, corner in enumerate(("FL", "FR", "RL", "RR")):
        row, col = n // 2, n % 2
        sfx = "" if n == 0 else str(n + 1)
        xa, ya = "x" + sfx, "y" + sfx
        axes["xaxis" + sfx] = axis(domain=dom_x[col], anchor=ya,
                                    matches=(None, "x", None, "x3")[n],
                                    title=dict(text=f"damper velocity at the damper [{vu}] · "
                                                    "bump +<br>outlined end bins hold "
                                                    "everything beyond") if row == 1 else None)
        axes["yaxis" + sfx] = axis(domain=dom_y[row], anchor=xa, rangemode="tozero",
                                    title=dict(text="time [%]") if col == 0 else None)
        h = hist.get(corner)
        annotations.append(dict(text=_hist_title(corner, h), x=sum(dom_x[col]) / 2,
                                y=dom_y[row][1], xref="paper", yref="paper", xanchor="center",
                                yanchor="bottom", showarrow=False, font=dict(size=11)))
        if h is None:
            continue
        colour = FRONT if corner[0] == "F" else REAR
        x = np.asarray(h["centres_m_s"]) * vs
        width = float(x[1] - x[0]) if x.size > 1 else 4.0
        vz = (zones or {}).get(corner)
        if vz:
            # the low-speed zone in two shapes (each shape costs every repaint): the whole zone
            # shaded and framed dotted, the bump side shaded once more (darker)
            lo, hi = -vz[0] * vs, vz[1] * vs
            shapes.append(dict(type="rect", xref=xa, yref=ya + " domain", x0=lo, x1=hi, y0=0,
                               y1=1, fillcolor="rgba(0,0,0,0.06)", layer="below",
                               line=dict(color=GREY, width=1, dash="dot")))
            shapes.append(dict(type="rect", xref=xa, yref=ya + " domain", x0=0.0, x1=hi, y0=0,
                               y1=1, fillcolor="rgba(0,0,0,0.05)", line=dict(width=0),
                               layer="below"))
        pct = list(h["percent"])
        ends = len(pct) > 2                  # the first and last bins gather what lies beyond
        if ends:
            tv, tt = end_ticks(x, width, h, units)
            axes["xaxis" + sfx].update(tickmode="array", tickvals=tv, ticktext=tt)
        traces.append(_step_trace(x, pct, width, colour, corner, xa, ya, xd, vu, ends))
        if ends:
            ov = _overflow_trace(x, pct, width, colour, h, corner, xa, ya, units)
            if ov is not None:
                if legend_at is None:
                    legend_at = len(traces)
                traces.append(ov)
        for name, series, dash, line_colour in overlays:
            b = series.get(corner)
            if not b:
                continue
            axle = "front" if corner[0] == "F" else "rear"
            traces.append(dict(type="scatter", x=np.asarray(b["centres_m_s"]) * vs,
                               y=b["percent"], mode="lines", xaxis=xa, yaxis=ya,
                               line=dict(color=line_colour or BASE_DARK[corner[0]], dash=dash,
                                         width=1.4, shape="hvh"),
                               name=f"{axle} {name}" if line_colour is None else name,
                               legendgroup=name + (axle if line_colour is None else ""),
                               showlegend=corner in (("FL", "RL") if line_colour is None
                                                     else ("FL",)),
                               hovertemplate=f"{name} %{{x:.{xd}f}} {vu}: %{{y:.2f}} %"
                                             "<extra>" + corner + "</extra>"))
        if fit and h.get("fit_percent"):
            ft = h.get("fit") or {}
            traces.append(dict(type="scatter", x=x, y=h["fit_percent"], mode="lines",
                               name="normal fit", legendgroup="fit", showlegend=n == 0,
                               xaxis=xa, yaxis=ya, line=dict(color="#111", width=1.2),
                               hovertemplate="normal fit (mean %.*f, sd %.*f %s) "
                                             % (xd + 1, round(ft.get("mean_m_s", 0) * vs, xd + 1)
                                                + 0.0, xd + 1, ft.get("std_m_s", 0) * vs, vu)
                                             + f"%{{x:.{xd}f}} {vu}: %{{y:.2f}} %<extra></extra>"))
    if legend_at is not None:               # first among the legend's entries, as the bins
        traces.insert(legend_at, _overflow_legend())
    fig.add_traces(traces)
    # the title and its subtitle lines (a long title wraps) above the top row's subplot titles
    title_lines = 1 + wrap(title, TITLE_CHARS["wide"][0]).count("<br>") if title else 0
    # hover by x: anywhere over a bin shows it (and the lines drawn over it)
    base_layout(fig, title, hovermode="x", shapes=shapes,
                 annotations=annotations, margin=dict(l=56, t=36 + 18 * title_lines, b=48),
                 **axes)
    return fig



def _step_trace(x, pct, width, colour, corner, xa, ya, xd, vu, ends):
    """A corner's bins as one filled step outline (bins side by side, each as wide as its bin):
    one SVG path, where bars drew a group per bin (~150 a corner: the figure's repaint and the
    page's layout). Without the end bins when ``ends`` (:func:`_overflow_trace` draws them).
    Each point hovers its bin: the bin centres, and the outline's two outer edges (hovered as
    the first and last bin drawn)."""
    lo, hi = (1, len(pct) - 1) if ends else (0, len(pct))
    xs = [float(v) for v in x[lo:hi]]
    ys = [float(v) for v in pct[lo:hi]]
    if not xs:
        xs, ys = [float(x[0])], [0.0]
    labels = [f"{v:.{xd}f}" for v in xs]
    half = 0.5 * width
    return dict(type="scatter", x=[xs[0] - half, *xs, xs[-1] + half], y=[ys[0], *ys, ys[-1]],
                customdata=[labels[0], *labels, labels[-1]], mode="lines",
                line=dict(color=colour, width=1, shape="hvh"), fill="tozeroy",
                fillcolor=colour, name=corner, legendgroup=corner, xaxis=xa, yaxis=ya,
                showlegend=False,
                hovertemplate=f"%{{customdata}} {vu}: %{{y:.2f}} % of time<extra>{corner}"
                              "</extra>")


def _overflow_trace(x, pct, width, colour, h, corner, xa, ya, units):
    """The end bins, which gather everything beyond the range: drawn outlined (no fill), as
    one line trace of the corner (a rectangle per bin that holds time), labelled ("< -288" /
    ">= 288" in the shown velocity unit) above the bin where it holds more than 0.05 % and
    hovered as an overflow bin. None where both are empty. No legend entry of its own: the
    four corners' end bins share one (:func:`_overflow_legend`, in their legend group)."""
    vu = display("velocity", units)[1]
    labels = _end_labels(x, h, units)
    half = 0.5 * width
    xs, ys, custom = [], [], []
    for k in (0, len(pct) - 1):
        y = float(pct[k])
        if not y > 0:
            continue
        c = float(x[k])
        xs += [c - half, c - half, c, c + half, c + half]
        ys += [0.0, y, y, y, 0.0]
        custom += [f"overflow bin {labels[k]}"] * 5
    if not xs:
        return None
    # the two rectangles joined along y = 0 (under the bins' own outline there); labelled on
    # the x axis (:func:`end_ticks`), not by text points: plotly.js measures every text it
    # draws, and the end bins' labels as text made the figure's repaint ~10 ms slower
    return dict(type="scatter", x=xs, y=ys, customdata=custom,
                mode="lines", line=dict(color=colour, width=1.5),
                name=OVERFLOW_NAME, legendgroup="overflow", showlegend=False,
                xaxis=xa, yaxis=ya,
                hovertemplate=f"%{{customdata}} {vu}: %{{y:.2f}} % of time<extra>{corner}"
                              "</extra>")


def _end_labels(x, h, units="si"):
    """The bins' labels, "<" as its entity (Plotly reads text as HTML-like markup: "<" and a
    letter is a tag): "&lt; -288" and ">= 288" for the end bins in the shown unit."""
    labels = _labels(h, units) or [f"{v:g}" for v in x]
    return [lab.replace("<", "&lt;") for lab in labels]


def end_ticks(x, width, h, units="si"):
    """(tickvals, ticktext) of a corner's x axis with end bins: round velocities inside the
    range (a step of 1, 2, 2.5 or 5 × 10^k, about six of them) and, at the end bins' centres,
    their labels ("&lt; -288", ">= 288"), so the axis says where "everything beyond" starts.

    Parameters
    ----------
    x : array
        The bin centres in the shown unit [mm/s or in/s], the end bins first and last.
    width : float
        The bin width [same unit].
    h : dict
        The corner's histogram summary (its "labels").
    units : {"si", "imperial"}
    """
    lo, hi = float(x[0]), float(x[-1])
    raw = (hi - lo) / 6.0
    mag = 10.0 ** np.floor(np.log10(raw)) if raw > 0 else 1.0
    step = next(m * mag for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * mag >= raw)
    keep = 0.75 * step + 0.5 * width          # room for an end bin's label beside a number
    vals = [float(v) for v in np.arange(np.ceil(lo / step), np.floor(hi / step) + 1) * step
            if v - lo >= keep and hi - v >= keep]
    text = [f"{v:g}".replace("-", "\u2212") for v in vals]
    ends = [lab.replace("-", "\u2212") for lab in _end_labels(x, h, units)]
    return [lo, *vals, hi], [ends[0], *text, ends[-1]]


def _labels(h, units="si"):
    """The bins' labels (centres, "< x" / ">= x" for the overflow bins) in mm/s or in/s."""
    labels = h.get("labels")
    if not labels or units == "si":
        return labels
    vs = display("velocity", units)[0] / 1000.0          # per mm/s

    def one(lab):
        head, _, num = lab.rpartition(" ")
        try:
            return f"{head} {float(num) * vs:.3g}".strip()
        except ValueError:
            return lab
    return [one(lab) for lab in labels]


def _hist_title(corner, h):
    if not h:
        return corner
    s = h["shares"]
    return (f"{corner}: LS bump {s['ls_bump']:.1f} % · LS reb {s['ls_rebound']:.1f} % · "
            f"HS bump {s['hs_bump']:.1f} % · HS reb {s['hs_rebound']:.1f} %")
