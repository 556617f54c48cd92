"""Damping ratios at a glance: each corner's ζ per zone (eq. 1.3) beside Nowlan's ranges (Table 7-2)
at the front, and the body modes' ζ of the full car at the equivalent linear coefficients.

Pure builders of the table and of the summary strip's entry, from the core's
:class:`dampviz.DampingRatios` (:func:`dampviz.damping_ratios`).
"""

from __future__ import annotations

from dash import Output, dcc, html

import dampviz as dv

from .. import helpbox, htmltext, ids, services
from ..summary import ZETA_MARK as _MARK
from ..framework import View

NAME, TAB = "zeta", ids.TAB_ZETA

_ZONE = {"ls_bump": "LS bump", "hs_bump": "HS bump", "ls_rebound": "LS rebound",
         "hs_rebound": "HS rebound"}
_SHORT = {"ls_bump": "LSB", "hs_bump": "HSB", "ls_rebound": "LSR", "hs_rebound": "HSR"}
def _range_text(lo_hi):
    return f"{lo_hi[0]:g}–{lo_hi[1]:g}"


def corner_table(dr, units="si"):
    """The corner table: a row per corner, ζ per zone (eq. 1.3), Nowlan's range under the front
    rows' numbers and a mark where a front zone is outside it."""
    cs, cu = dv.units.display("damping", units)
    d = 0 if units == "si" else 1
    head = [html.Th("corner")] + [html.Th(f"ζ {_ZONE[a]}") for a in dv.ADJUSTERS]
    rows = []
    for cz in dr.corners:
        cells = [html.Td(cz.corner, className=cz.axle)]
        for a in dv.ADJUSTERS:
            v = cz.verdict(a)
            mark, cls, words = _MARK[v]
            title = (f"{cz.corner} {_ZONE[a]}: ζ = {cz.zeta[a]:.3f} "
                     f"({cz.c_wheel_ns_m[a] * cs:.{d}f} {cu} at the wheel / critical "
                     f"{cz.c_critical_wheel_ns_m * cs:.{d}f} {cu}); {words}")
            kids = [html.Span(f"{cz.zeta[a]:.2f}{mark}", className="zeta-val")]
            if cz.ranges is not None:
                kids.append(html.Span(f" ({_range_text(cz.ranges[a])})", className="zeta-range"))
            cells.append(html.Td(kids, className=cls, title=title,
                                 **{"data-verdict": v or "none"}))
        rows.append(html.Tr(cells))
    return html.Table(className="data-table zeta-corners", children=[
        html.Thead(html.Tr(head)), html.Tbody(rows)])


def body_table(dr):
    """The body modes' table: heave, pitch, roll with damped frequency and ζ; an overdamped
    mode is named once ("overdamped, no oscillation") with its ζ and no frequency."""
    head = [html.Th(h) for h in ("mode", "frequency [Hz]", "ζ [-]", "note")]
    rows = []
    for b in dr.body:
        notes = []
        if b.mode_name != b.motion:
            notes.append(f"mixed mode: {b.mode_name}")
        if b.others:
            notes.append("also " + "; ".join(
                f"overdamped, ζ {z:.2f}" if od else f"{fd:.2f} Hz, ζ {z:.2f}"
                for z, od, fd in b.others))
        rows.append(html.Tr([
            html.Td(b.motion),
            html.Td("overdamped, no oscillation" if b.overdamped else f"{b.damped_hz:.2f}"),
            html.Td(f"{b.zeta:.2f}"), html.Td("; ".join(notes))],
            **{"data-mode": b.motion, "data-overdamped": "true" if b.overdamped else "false"}))
    return html.Table(className="data-table zeta-body", children=[
        html.Thead(html.Tr(head)), html.Tbody(rows)])


def zeta_panel(dr, units="si"):
    """The whole damping-ratio block: the corner table, its legend, the body modes and the
    equivalent linear coefficients they were computed with."""
    cs, cu = dv.units.display("damping", units)
    d = 0 if units == "si" else 1
    c = dr.c_eq_wheel_ns_m
    out = dr.outside_ranges()
    verdict = ("every front zone inside Nowlan's range" if not out else
               f"{len(out)} front zone{'s' if len(out) > 1 else ''} outside Nowlan's range: "
               + ", ".join(f"{k} {_SHORT[a]} {v}" for k, a, v, _z, _r in out))
    return html.Div(className="zeta-panel", children=[
        html.Div("Corner damping ratios (eq. 1.3 with the corner's sprung mass; Nowlan's ranges, "
                 "Table 7-2, beside the front; none is published for the rear)",
                 className="table-title"),
        corner_table(dr, units),
        html.Div(verdict, className="zeta-verdict"),
        html.Div("Body modes of the full car (eigenvalues at the equivalent linear coefficients)",
                 className="table-title"),
        body_table(dr),
        html.Div(className="zeta-source", children=(
            f"c_eq at the wheel: front {c['FL'] * cs:.{d}f}, rear {c['RL'] * cs:.{d}f} {cu}"
            + (f" — {dr.eq_label}" if dr.eq_label else "")))])


def layout():
    return dcc.Tab(label="Damping ratios ζ", value=TAB, id=TAB, className="tab", children=[
        helpbox.title_row("zeta", "Damping ratios ζ per corner and body mode [-]"),
        htmltext.block(ids.ZETA_PANEL, className="table-wrap zeta-wrap")])


def update_zeta(gate):
    """The damping-ratio tables of the gate's session (:data:`VIEW`'s compute)."""
    dr = services.damping_ratios(gate.session, gate.options)
    return htmltext.page(zeta_panel(dr, gate.units))


#: the damping-ratio tab
VIEW = View(NAME, TAB, layout, outputs=[Output(ids.ZETA_PANEL, "children")],
            compute=update_zeta)
