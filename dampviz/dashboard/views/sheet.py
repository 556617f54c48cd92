"""Setup sheet tab: the per-corner table of the setup, CSV and Excel export with the views'
results and the pinned baseline, a printable A4 landscape sheet (assets/print.css), and the CSV
import (its upload callback is in :mod:`dampviz.dashboard.uploads`).
"""

from __future__ import annotations

import datetime as _dt
import re

from dash import Input, Output, State, ctx, dcc, html, no_update

import dampviz as dv
from dampviz.errors import DampvizError
from dampviz.units import display

from .. import htmltext, ids, jobs, logdata, report, services
from ..style import upload_box
from ..session import DAMPER_PARAMS, SLOTS
from ..framework import View
from ..reactions import clientside
from . import session_state
from ..histchoices import hist_view, view_states, zone_text

NAME = "sheet"
TAB = ids.TAB_SHEET


def layout():
    return dcc.Tab(label="Setup sheet", value=TAB, id=TAB, className="tab", children=[
        html.Div(className="view-controls", children=[
            html.Button("Export CSV", id=ids.BUTTON_EXPORT_CSV, className="btn primary",
                        title="setup sheet CSV (UTF-8 with BOM, format 2) with the views' results "
                              "and the pinned baseline"),
            dcc.Download(id=ids.DOWNLOAD_SETUP),
            html.Button("Export tidy CSV", id=ids.BUTTON_EXPORT_TIDY, className="btn",
                        title="one long table for pandas or a pivot table: slot (current, A, B, "
                              "C), corner, axle, adjuster, clicks (from closed), coefficient at "
                              "the damper and at the wheel, unit, ζ; pd.read_csv reads it as "
                              "is (docs/dashboard.md)"),
            dcc.Download(id=ids.DOWNLOAD_TIDY),
            html.Button("Export Excel", id=ids.BUTTON_EXPORT_XLSX, className="btn primary",
                        title="the same sheet as a formatted .xlsx workbook"),
            dcc.Download(id=ids.DOWNLOAD_XLSX),
            html.Button("Print", id=ids.BUTTON_PRINT, className="btn",
                        title="print the report (A4: date, vehicle, dampers, road, the setup "
                              "with its baselines, the strip's metrics and every view's plot; "
                              "“Save as PDF” in the print dialog makes the PDF)"),
            html.Button("Report", id=ids.BUTTON_REPORT, className="btn",
                        title="download the same report as one self-contained HTML file "
                              "(opens offline, prints on A4)"),
            dcc.Download(id=ids.DOWNLOAD_REPORT),
            html.Span(id=ids.REPORT_STATUS, className="info-line"),
            html.Span(id=ids.REPORT_PROGRESS, className="info-line"),
            html.Iframe(id=ids.REPORT_FRAME, className="report-frame", title="report",
                        **{"aria-hidden": "true"}),
            upload_box(ids.UPLOAD_SETUP, "Import CSV (restores every slider)", "upload-mini wide"),
            dcc.Input(id=ids.SHEET_NOTES, type="text", placeholder="notes for the sheet",
                      debounce=True, className="text-input")]),
        htmltext.block(ids.TABLE_SETUP, className="table-wrap")])


def update_table(gate):
    """The setup table of the gate's session (:data:`VIEW`'s compute)."""
    return htmltext.page(setup_table(services.setup_of(gate.session), gate.units))


def register(app, reactions):
    """The exports and the print button."""
    export_state = (*session_state(), State(ids.STORE_BASELINES, "data"),
                    State(ids.HIST_SOURCE, "value"), State(ids.STORE_LOG_KEY, "data"),
                    State(ids.HIST_PICK, "value"), State(ids.HIST_ZONE, "value"),
                    State(ids.HIST_ZONE_FRONT, "value"), State(ids.HIST_ZONE_REAR, "value"),
                    State(ids.SHEET_NOTES, "value"), State(ids.STORE_HIST_FIELD_UNITS, "data"),
                    State(ids.RADIO_UNITS, "value"))

    @app.callback(Output(ids.DOWNLOAD_SETUP, "data"), Input(ids.BUTTON_EXPORT_CSV, "n_clicks"),
                  *export_state, prevent_initial_call=True)
    def export_csv(_n, s, o, baseline, *rest):
        *rest, fu, units = rest
        setup, kw = sheet_contents(s, o, baseline, *rest, field_units=fu, units=units or "si")
        return dcc.send_string(setup.to_csv(None, **kw), sheet_filename(setup))

    @app.callback(Output(ids.DOWNLOAD_TIDY, "data"), Input(ids.BUTTON_EXPORT_TIDY, "n_clicks"),
                  State(ids.STORE_SETUP, "data"), State(ids.STORE_BASELINES, "data"),
                  State(ids.RADIO_UNITS, "value"), prevent_initial_call=True)
    def export_tidy(_n, s, pins, units):
        return tidy_download(s, pins, units or "si")

    @app.callback(Output(ids.DOWNLOAD_XLSX, "data"), Input(ids.BUTTON_EXPORT_XLSX, "n_clicks"),
                  *export_state, prevent_initial_call=True)
    def export_xlsx(_n, s, o, baseline, *rest):
        *rest, fu, units = rest
        setup, kw = sheet_contents(s, o, baseline, *rest, field_units=fu, units=units or "si")
        data = setup.to_xlsx(None, **kw)
        return dcc.send_bytes(data, sheet_filename(setup, "xlsx"))

    @app.callback(Output(ids.REPORT_STATUS, "children", allow_duplicate=True),
                  Input(ids.BUTTON_REPORT, "n_clicks"), Input(ids.BUTTON_PRINT, "n_clicks"),
                  prevent_initial_call=True)
    def before_report(_a, _b):
        """Compile (once per server process, before the job's fork) the serial R kernel."""
        from .optimise import fork_safe_kernels
        fork_safe_kernels()
        return "starting the report…"

    @app.callback(
        Output(ids.DOWNLOAD_REPORT, "data"), Output(ids.REPORT_FRAME, "srcDoc"),
        Output(ids.REPORT_STATUS, "children"),
        Input(ids.BUTTON_REPORT, "n_clicks"), Input(ids.BUTTON_PRINT, "n_clicks"),
        State(ids.STORE_SETUP, "data"), State(ids.STORE_OPTIONS, "data"),
        State(ids.STORE_BASELINES, "data"), State(ids.RADIO_UNITS, "value"),
        State(ids.SHEET_NOTES, "value"), *view_states(),
        background=True, manager=jobs.manager(), prevent_initial_call=True,
        progress=[Output(ids.REPORT_PROGRESS, "children")], progress_default=[""],
        running=[(Output(ids.BUTTON_REPORT, "disabled"), True, False),
                 (Output(ids.BUTTON_PRINT, "disabled"), True, False)])
    @jobs.job("the report", status=ids.REPORT_STATUS)
    def make_report(set_progress, n_report, n_print, s, o, pins, units, notes, *hist):
        # the job runs in a forked process: R's parallel kernel cannot start again there
        # (GNU OpenMP); the optimiser's serial twin does the same arithmetic
        from .optimise import _use_fork_safe_kernels
        _use_fork_safe_kernels()
        return report_job(set_progress, app.dampviz.views, ctx.triggered_id, s, o, pins,
                          units, notes, hist)

    # the report's page, once in the hidden frame, goes to the browser's print dialog (A4)
    app.clientside_callback(clientside("printFrame"),
        Output(ids.REPORT_FRAME, "title"), Input(ids.REPORT_FRAME, "srcDoc"),
        prevent_initial_call=True)


def render_spawned(figures):
    """:func:`report.render_figures` in a fresh interpreter (``spawn``): the job's own process
    is a fork of a threaded server, where the exporter's browser and event loop can hang on a
    lock some other thread held at the fork."""
    import concurrent.futures as cf
    import multiprocessing as mp
    figs = tuple(report.ReportFigure(f.key, f.title, report._static_layout(f.figure), f.caption,
                                     f.height_px) for f in figures)
    with cf.ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as pool:
        return pool.submit(report.render_figures, figs).result(
            timeout=60 + report.FIGURE_TIMEOUT_S * len(figs))


def report_job(set_progress, views, trigger, s, o, pins, units, notes, hist):
    """The report's background job: (download or no_update, the frame's page or no_update,
    status). Errors go to the banner and the status; nothing else changes."""
    from .. import messages, reportview
    try:
        set_progress(["gathering the views…"])
        content = reportview.report_content(views, s, o, pins, units or "si", notes or "",
                                            list(hist))
        set_progress([f"rendering {len(content.figures)} plots (one headless browser)…"])
        text = report.report_html(content, render_spawned(content.figures))
        name = reportview.report_filename(content)
        n = len(content.figures)
        if trigger == ids.BUTTON_PRINT:
            return no_update, text, f"report ready ({n} plots): the print dialog opens"
        return (dict(content=text, filename=name, type="text/html"), no_update,
                f"report downloaded: {name} ({n} plots)")
    except Exception as err:  # noqa: BLE001 - every error goes to the banner, nothing changes
        messages.handle_error(err)
        return no_update, no_update, "the report was not made: see the message above"


def sheet_contents(s, o, baseline, *rest, field_units=None, units="si"):
    """(Setup, keyword arguments of Setup.to_csv / to_xlsx) of an export: the views' results,
    the notes and the pinned baselines (``baseline``: the slots {"A"|"B"|"C": {"session",
    "label"} | None}, or one session, exported as baseline "A"), in SI or imperial ``units``
    (the typed v_zone fields show ``field_units``)."""
    *choices, notes = rest
    setup = services.setup_of(s)
    m = services.metrics(s, o)
    hist = logdata.histograms(s, o, hist_view(*choices, field_units=field_units))
    baselines = pinned_setups(baseline)
    return setup, dict(results=sheet_results(m, o, hist, units), notes=notes or "",
                       baselines=baselines, units=units)


def tidy_download(s, pins, units="si"):
    """dcc.Download data of the tidy CSV (:func:`dampviz.write_setup_tidy_csv`): the session's
    setup and its pinned baselines, coefficients in ``units``."""
    setup = services.setup_of(s)
    text = dv.write_setup_tidy_csv(setup, baselines=pinned_setups(pins), units=units)
    return dict(content=text, filename=sheet_filename(setup).replace("setup_", "setup_tidy_", 1),
                type="text/csv")


def pinned_setups(pins):
    """{slot: Setup} of the pinned baselines (None when none is pinned): ``pins`` are the
    baseline slots, or a bare session (slot A); every session is validated by the core."""
    if pins is None:
        return None
    if isinstance(pins, dict) and "mode" in pins:            # one session
        pins = {"A": {"session": pins}}
    if not isinstance(pins, dict) or set(pins) - set(SLOTS):
        raise DampvizError(f"setup sheet: baselines must be slots {list(SLOTS)}")
    out = {}
    for slot in SLOTS:
        p = pins.get(slot)
        if p is None:
            continue
        if not isinstance(p, dict) or not isinstance(p.get("session"), dict):
            raise DampvizError(f"setup sheet: baseline {slot} must be {{session, label}}")
        out[slot] = services.setup_of(p["session"])
    return out or None


def setup_table(setup, units="si"):
    """The per-corner table: clicks, coefficients at the damper and the wheel, knees, MR,
    wheel rate and damping ratios (the core's CornerSetup numbers), in SI or imperial."""
    cs, cu = display("damping", units)
    vs, vu = display("velocity", units)
    ks, ku = display("spring_rate", units)
    imp = units == "imperial"
    head = ["corner", "clicks LSB/HSB/LSR/HSR", f"c LSB/HSB/LSR/HSR at damper [{cu}]",
            f"c LSB/HSB/LSR/HSR at wheel [{cu}]", f"knees bump/reb at damper [{vu}]", "MR [-]",
            f"wheel rate [{ku}]", "ζ LSB/HSB/LSR/HSR [-]"]

    def coef(d):
        return " / ".join(f"{getattr(d, p) * cs:.{1 if imp else 0}f}" for p in DAMPER_PARAMS[:4])
    rows = []
    for k in dv.CORNERS:
        c = setup.corner(k)
        d, w = c.damper_at_damper, c.damper_at_wheel
        clicks = " / ".join(str(c.clicks[a]) for a in dv.ADJUSTERS) if c.clicks else "direct"
        zr = c.damping_ratios or {}
        zeta = " / ".join(f"{float(zr[a]):.2f}" for a in dv.ADJUSTERS if a in zr) or "—"
        rows.append(html.Tr([html.Td(k), html.Td(clicks), html.Td(coef(d)), html.Td(coef(w)),
                             html.Td(f"{d.v_knee_bump * vs:.{2 if imp else 0}f} / "
                                     f"{d.v_knee_rebound * vs:.{2 if imp else 0}f}"),
                             html.Td(f"{c.mr:.3f}"), html.Td(f"{c.k_wheel_n_m * ks:.1f}"),
                             html.Td(zeta)]))

    def model_name(axle):
        m = setup.model(axle)
        return "direct" if m is None else m.name
    return html.Div([
        html.Div(className="table-title", children=f"Setup sheet — {setup.vehicle.name}; models "
                 f"front {model_name('front')}, rear {model_name('rear')}"),
        html.Table(className="data-table", children=[html.Thead(html.Tr([html.Th(h) for h in head])),
                                                     html.Tbody(rows)])])


def sheet_filename(setup, ext="csv"):
    slug = re.sub(r"[^A-Za-z0-9]+", "_", setup.vehicle.name).strip("_") or "vehicle"
    return f"setup_{slug}_{_dt.datetime.now():%Y-%m-%d_%H%M}.{ext}"


def setup_csv_text(setup, m, options, hist, notes, baselines=None):
    """The setup sheet CSV text, with the views' results in labelled columns (see
    :func:`sheet_results`) and the pinned baselines ({"A": Setup} or None)."""
    return setup.to_csv(None, results=sheet_results(m, options, hist), notes=notes,
                        baselines=baselines)


def sheet_results(m, options, hist, units="si"):
    """Result columns of the sheet: R and linear CPL (a :class:`services.Metrics`; CPL in N or
    lbf after ``units``, named in the label), the histogram shares (a histogram summary or
    None)."""
    o = options
    fs, fu = display("force", units)
    results = {f"R_{o['r_method']}_g{o['g']:g}": {"front": m.r["front"], "rear": m.r["rear"]},
               "R_road": m.road_label,
               f"CPL_linear_heave_{fu.lower()}": {"front": m.cpl["front"] * fs,
                                                  "rear": m.cpl["rear"] * fs},
               "CPL_linear_heave_pct": {"front": m.cpl["front_pct"], "rear": m.cpl["rear_pct"]}}
    if hist and "corners" in hist:
        for zone in dv.ADJUSTERS:
            results[f"hist_{zone}_pct"] = {k: c["shares"][zone] for k, c in hist["corners"].items()}
        results["hist_source"] = hist["source"]
        results["hist_selection"] = hist.get("selection") or "whole log"
        if hist.get("zones"):
            results["hist_v_zone"] = f"{zone_text(hist['zones'], units)} at the damper " \
                                     f"({hist.get('zone_source', '')})"
    return results


#: the setup-sheet tab
VIEW = View(NAME, TAB, layout, outputs=[Output(ids.TABLE_SETUP, "children")],
            compute=update_table, callbacks=register)
