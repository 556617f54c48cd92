"""The summary strip and the slider readouts: the numbers that are always on screen.

Pure builders (the strip's children, the readout lines, the reference slot). They ride on the
open view's answer (:data:`dampviz.dashboard.views.strip.STRIP`): a slider move is one
request, and the strip, the readouts and the view are painted from one response. The strip
travels as HTML text (:mod:`htmltext`): no component is mounted per move.
"""

from __future__ import annotations

from dash import ALL, html

import dampviz as dv
from dampviz.units import display

from . import htmltext, ids
from .session import SLOTS

AXLE_READOUTS = {"type": ids.READOUT, "axle": ALL, "adjuster": ALL}
CORNER_READOUTS = {"type": ids.READOUT, "corner": ALL, "adjuster": ALL}


#: the line under the strip: why R / CPL and the histogram verdict can disagree (chapter 7)
SIGNALS_NOTE = (
    "Why these can disagree: R and CPL rate a linear car driven straight over bumps; the thesis "
    "(ch. 7) found they call for less damping (ζ ≈ 0.25–0.5) than a car cornering on its "
    "non-linear dampers, where body roll must be held, and it ranks the front histogram rule "
    "(section 6.3) above them. Use R and CPL to compare ride and grip over bumps between "
    "setups; set the front clicks by the histogram.")


def layout():
    return html.Div(className="summary-block", children=[
        htmltext.block(ids.SUMMARY_STRIP, html.Span("…"), className="summary-strip"),
        html.Div(id=ids.SUMMARY_NOTE, className="summary-note", children=SIGNALS_NOTE)])


def reference_slot(pinned, ref):
    """The slot the strip compares against: ``ref`` when it is one of the ``pinned`` slots,
    else the first of them (as the browser's baseline label does); None when nothing is
    pinned."""
    pinned = [k for k in SLOTS if k in pinned]
    if not pinned:
        return None
    return ref if ref in pinned else pinned[0]


def readouts(setup, slider_ids, units="si"):
    """The readout line under each click slider (the core's AdjusterReadout text, in N·s/m or
    lbf·s/in after ``units``); "" in direct mode, where the sliders are hidden."""
    if setup.mode != "clicks":
        return [""] * len(slider_ids)
    out = []
    for i in slider_ids:
        corner = i["corner"] if "corner" in i else dv.AXLE_CORNERS[i["axle"]][0]
        out.append(setup.readout(corner)[i["adjuster"]].text(units))
    return out


def _delta(cur, base, fmt, unit="", better_low=True, target=None, delta_unit=None):
    """Value and its change from the baseline; green when it improved (lower, or closer to
    ``target`` when one is given), red when it got worse. ``delta_unit`` (default ``unit``)
    names the change, e.g. " % pts" for a change of a share in %."""
    txt = [html.Span(f"{cur:{fmt}}{unit}", className="val")]
    if base is not None:
        d = cur - base
        if target is not None:
            better = abs(cur - target) < abs(base - target)
        else:
            better = (d < 0) == better_low
        shown = float(f"{d:{fmt}}")
        cls = "delta zero" if shown == 0 else ("delta good" if better else "delta bad")
        txt.append(html.Span(f" Δ {shown + 0.0:+{fmt}}"
                             f"{unit if delta_unit is None else delta_unit}", className=cls))
    return txt



def summary_children(m, bm, lap, blap, units="si", ref=None):
    """Children of the always-visible summary strip: R and linear CPL of the current setup
    (:class:`services.Metrics` ``m``) and the front LS shares of its histograms (``lap``), with
    their change from the reference baseline (``bm``, ``blap``; slot ``ref``, named first)
    where one is pinned; CPL in N or lbf, c_eq in N·s/m or lbf·s/in (``units``)."""
    fs, fu = display("force", units)
    cs, cu = display("damping", units)
    items = []
    if bm is not None:
        items.append(html.Div(className="sum-item ref", title=(
            "the changes (Δ) are measured against this baseline; choose another under "
            "“compare with”"), children=[html.Span("Δ against", className="lab"),
                                          html.Span(f"baseline {ref or 'A'}", className="val")]))

    def item(label, cur, base, fmt, unit="", colour="", target=None, delta_unit=None):
        items.append(html.Div(className=f"sum-item {colour}", children=[
            html.Span(label, className="lab"), *_delta(cur, base, fmt, unit, True, target,
                                                       delta_unit)]))

    items.append(html.Div(className="sum-item", children=[
        html.Span("R method", className="lab"), html.Span(m.r["method"], className="val")]))
    for axle in dv.AXLES:
        item(f"R {axle}", m.r[axle], bm.r[axle] if bm else None, ".4f", "", axle)
    for axle in dv.AXLES:
        item(f"CPL {axle} (linear, heave)", m.cpl[axle] * fs,
             bm.cpl[axle] * fs if bm else None, ".0f", f" {fu}", axle)   # N or lbf to 1
    if lap and "corners" in lap:
        # an uploaded log does not move with the sliders: say that its shares are the log's
        src = " (log)" if str(lap.get("source", "")).startswith("uploaded log") else ""
        for corner in ("FL", "FR"):
            s = lap["corners"][corner]["shares"]
            bs = blap["corners"][corner]["shares"] if blap and "corners" in blap else None
            item(f"{corner} LS bump{src}", s["ls_bump"], bs["ls_bump"] if bs else None, ".1f",
                 " %", "front", target=20.0, delta_unit=" % pts")
            item(f"{corner} LS reb{src}", s["ls_rebound"], bs["ls_rebound"] if bs else None,
                 ".1f", " %", "front", target=20.0, delta_unit=" % pts")
    else:
        items.append(html.Div(className="sum-item missing", children=[
            html.Span("front LS shares", className="lab"),
            html.Span((lap or {}).get("message", "computing…"), className="val small")]))
    items.append(html.Div(className="sum-item", children=[
        html.Span("c_eq at wheel", className="lab"),
        html.Span(f"F {m.c_eq['front'] * cs:.{0 if units == 'si' else 1}f} · "
                  f"R {m.c_eq['rear'] * cs:.{0 if units == 'si' else 1}f} {cu}",
                  className="val")]))
    return items


#: ζ verdict -> (mark after the number, CSS class, words for the title)
ZETA_MARK = {"in range": ("", "zeta-ok", "inside Nowlan's range"),
         "low": (" ↓", "zeta-low", "below Nowlan's range"),
         "high": (" ↑", "zeta-high", "above Nowlan's range"),
         None: ("", "zeta-none", "no published range for the rear")}


def zeta_item(dr):
    """The summary strip's damping-ratio entry (``dr``: :func:`dampviz.damping_ratios`' result): the front ζ per zone (marked where outside Nowlan's range)
    and the body modes, e.g. "ζ front 0.87/0.37/1.05↑/0.46↑ · heave 0.35, pitch od, roll
    0.46"; the title spells it out."""
    fl = dr.corner("FL")
    zones = "/".join(f"{fl.zeta[a]:.2f}{ZETA_MARK[fl.verdict(a)][0].strip()}" for a in dv.ADJUSTERS)
    body = ", ".join(f"{b.motion} {'od' if b.overdamped else f'{b.zeta:.2f}'}" for b in dr.body)
    title = ("front ζ LS bump / HS bump / LS rebound / HS rebound (eq. 1.3; ↑ above, ↓ below "
             "Nowlan's range); body modes' ζ, od = overdamped (no oscillation): "
             + "; ".join(b.text() for b in dr.body))
    return html.Div(className="sum-item front zeta-item", title=title, children=[
        html.Span("ζ front", className="lab"), html.Span(zones, className="val"),
        html.Span(f" · {body}", className="val small")])
