"""The report of the session on screen (issue 26 item 7): what :mod:`report` prints, gathered
from the views themselves.

:func:`report_content` calls every view's own ``compute`` (through
:meth:`framework.Gate.of`, as the browser's gate would carry the session, its baselines, the
options and the units) with the view's default choices (the histogram with the choices on
screen), and keeps each figure that has data: the FRF, R, the rig, the damper curves, the
histograms (their verdicts as caption) and the lap time where it was computed. The setup table
with its baselines (:func:`dampviz.tidy_setup_table`) and the strip's metrics go above them.
:func:`report_download` renders it (:func:`report.build_report`: SVG plots in one headless
browser) as one self-contained HTML file; the Print button prints the same page from a hidden
frame, so "Print" and "Save as PDF" give the A4 report.
"""

from __future__ import annotations

import datetime as _dt
import re

import dampviz as dv
from dampviz.units import display, format_display

from . import helptext, logdata, proposal, report, services
from . import session as sess
from .framework import Gate

__all__ = ["view_defaults", "report_content", "report_filename", "report_download"]

#: view name -> (its heading in the report, the help key)
_TITLES = {"frf": "Frequency response (FRF)", "criterion": "Evaluation criterion R",
           "rig": "Seven-post rig", "curves": "Damper curves", "hist": "Damper velocity histograms",
           "laptime": "Lap time"}
_HEIGHT = {"hist": 620, "frf": 560, "curves": 480}


def _walk(node, out):
    if node is None or isinstance(node, (str, int, float)):
        return
    if isinstance(node, (list, tuple)):
        for n in node:
            _walk(n, out)
        return
    cid = getattr(node, "id", None)
    if isinstance(cid, str):
        out[cid] = node
    _walk(getattr(node, "children", None), out)


def view_defaults(view):
    """The values the view's own controls start with ([values of ``inputs``], [values of
    ``gate_inputs``]), read from its layout (None for what the layout does not hold)."""
    comps = {}
    _walk(view.layout(), comps)

    def value(dep):
        c = comps.get(dep.component_id) if isinstance(dep.component_id, str) else None
        return getattr(c, dep.component_property, None) if c is not None else None
    return [value(i) for i in view.inputs], [value(i) for i in view.gate_inputs]


def _has_data(fig):
    d = fig.to_plotly_json() if hasattr(fig, "to_plotly_json") else fig
    return isinstance(d, dict) and any(
        len(t.get("x", ()) if t.get("x") is not None else ()) or
        len(t.get("z", ()) if t.get("z") is not None else ()) for t in d.get("data") or [])


def _title_of(fig):
    d = fig.to_plotly_json() if hasattr(fig, "to_plotly_json") else fig
    t = ((d.get("layout") or {}).get("title") or {})
    text = t.get("text", "") if isinstance(t, dict) else str(t)
    return re.sub(r"<[^>]+>", " ", text or "").strip()


def _verdict_caption(s, o, hist_values):
    from .histchoices import hist_view
    cur = logdata.histograms(s, o, hist_view(*hist_values))
    if "corners" not in cur:
        return cur.get("message", "")
    return "20 % rule (section 6.3): " + "; ".join(
        f"{c} {st}" + (f" ({t})" if st != "no rule" else "")
        for c, st, t in proposal.verdict_lines(s, o))


def _metrics(s, o, units):
    m = services.metrics(s, o)
    fs, fu = display("force", units)
    cs, cu = display("damping", units)
    dc = 0 if units == "si" else 1
    out = [("R method", m.r["method"])]
    out += [(f"R {a}", f"{m.r[a]:.4f}") for a in dv.AXLES]
    out += [(f"CPL {a} (linear, heave)", f"{m.cpl[a] * fs:.0f} {fu}")      # N or lbf to 1
            for a in dv.AXLES]
    out.append(("c_eq at wheel", f"F {m.c_eq['front'] * cs:.{dc}f} · R {m.c_eq['rear'] * cs:.{dc}f}"
                                 f" {cu}"))
    dr = services.damping_ratios(s, o)
    fl = dr.corner("FL")
    out.append(("ζ front LSB/HSB/LSR/HSR", "/".join(f"{fl.zeta[a]:.2f}" for a in dv.ADJUSTERS)))
    out.append(("body modes ζ", ", ".join(
        f"{b.motion} {'overdamped' if b.overdamped else ''} {b.zeta:.2f}".replace("  ", " ")
        for b in dr.body)))
    return tuple(out), m


def report_content(views, s, o, pins=None, units="si", notes="", hist_values=None, now=None):
    """The :class:`report.ReportContent` of session ``s`` under options ``o``, with the pinned
    baselines ``pins`` ({slot: {"session", "label"} | None}) and the histogram choices on screen
    (``hist_values``: the histogram view's gate values, its defaults when None)."""
    setup = services.setup_of(s)
    pins = pins if isinstance(pins, dict) else {}
    baselines = [(k, pins[k]["session"], pins[k].get("label", "")) for k in sess.SLOTS
                 if isinstance(pins.get(k), dict) and isinstance(pins[k].get("session"), dict)]
    gate_kw = dict(baselines=baselines, units=units)
    figures, left_out = [], []
    metrics, m = _metrics(s, o, units)
    for v in views:
        if v.name not in _TITLES:
            continue
        inputs, gate_vals = view_defaults(v)
        if v.name == "hist" and hist_values is not None:
            gate_vals = list(hist_values)
        gate = Gate.of(s, o, view=gate_vals, **gate_kw)
        res = v.compute(gate, *inputs)
        res = (res,) if len(v.outputs) == 1 else tuple(res)
        got = 0
        for out, value in zip(v.outputs, res):
            if out.component_property != "figure" or not _has_data(value):
                continue
            got += 1
            title = _title_of(value) or _TITLES[v.name]
            caption = ""
            if v.name == "hist":
                caption = _verdict_caption(s, o, gate_vals)
            elif v.name in ("frf", "criterion", "rig"):
                caption = f"equivalent linear source: {services.eq_text(m, units)}"
            # the image carries its own title: the view's name heads its first figure only
            figures.append(report.ReportFigure(
                key=f"{v.name}:{out.component_id}", title=f"{_TITLES[v.name]} — {title}",
                figure=value, caption=caption, height_px=_HEIGHT.get(v.name, 420),
                heading=_TITLES[v.name] if got == 1 else ""))
        if not got:
            left_out.append(f"{_TITLES[v.name]}: not computed for this setup (its button on the "
                            f"{helptext.view_help('histograms' if v.name == 'hist' else v.name).title}"
                            f" tab)")
    dampers = tuple((a, setup.model(a).name) for a in dv.AXLES) if setup.mode == "clicks" \
        else (("mode", f"direct coefficients (at the {s.get('direct_at', 'damper')})"),)
    tidy = dv.tidy_setup_table(setup, {k: services.setup_of(b) for k, b, _l in baselines} or None,
                               units)
    road = m.road_label
    speed = (o or {}).get("road_speed_kmh")
    if " at " in road and isinstance(speed, (int, float)):      # the speed at its resolution
        road = road.split(" at ")[0] + " at " + format_display(speed / 3.6, "speed", units)
    return report.ReportContent(
        vehicle=setup.vehicle.name, dampers=dampers, road=road, setup=tidy, metrics=metrics,
        figures=tuple(figures[:report.MAX_FIGURES]), units=units,
        created_utc=now or _dt.datetime.now(_dt.timezone.utc), notes=notes or "",
        left_out=tuple(left_out))


def report_filename(content):
    """The report file's name: vehicle and time."""
    slug = re.sub(r"[^A-Za-z0-9]+", "_", content.vehicle).strip("_") or "vehicle"
    return f"dampviz_report_{slug}_{content.created_utc:%Y-%m-%d_%H%M}.html"


def report_download(views, s, o, pins=None, units="si", notes="", hist_values=None):
    """(dcc.Download data, the HTML) of the report (self-contained HTML, A4 when printed)."""
    content = report_content(views, s, o, pins, units, notes, hist_values)
    text = report.build_report(content)
    return dict(content=text, filename=report_filename(content), type="text/html"), text
