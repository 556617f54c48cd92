"""Histograms tab (chapter 6): damper-velocity histograms of the simulated lap (live) or of an
uploaded log, the low/high-speed zones, the section 6.3 verdict and the re-simulated click
suggestion.
"""

from __future__ import annotations

import time

from dash import Input, Output, State, dcc, html, no_update

import dampviz as dv
from dampviz.units import KMH_PER_MPH, MM_PER_IN, display

from .. import fieldsi, htmltext, ids, logdata, services
from ..style import empty_figure, graph, upload_box
from ..framework import View
from ..reactions import client_state, clientside
from . import gate_input, histband, histcompare, histlaps, histtravel, logmap, session_state
from ..histchoices import (field_mm_s, field_shown, hist_view, view_inputs, zone_text,  # noqa: F401
                          view_states)
from .histfigures import OVERFLOW_NAME, histogram_figure, time_strip_figure  # noqa: F401

NAME = "hist"
TAB = ids.TAB_HIST
RESIM_HINT = ("re-simulates the lap one click harder per front adjuster (≈ 1 s) and takes the "
              "suggested direction from how the shares actually move")


ZONE_OPTIONS = [
    {"label": "roll velocity (section 6.1)", "value": "roll"},
    {"label": "from the log's a_lat", "value": "a_lat"},
    {"label": "damper knee", "value": "knee"},
    {"label": "value:", "value": "value"},
]
METHOD_OPTIONS = [
    {"label": "forward (B.5)", "value": "forward"}, {"label": "central", "value": "central"},
    {"label": "Savitzky–Golay", "value": "savgol"}, {"label": "logged channel", "value": "logged"}]
HIDDEN = {"display": "none"}


def _log_upload():
    """The log upload field: one file, or an .ld with its .ldx (picked or dropped together)."""
    box = upload_box(ids.UPLOAD_LOG, logmap.LOG_UPLOAD_LABEL, "upload-mini wide")
    box.multiple = True
    return box


def _num(cid, value, cls="num-input small", **kw):
    return dcc.Input(id=cid, type="number", value=value, debounce=True, className=cls, **kw)


def layout():
    zone = services.default_zone_mm_s()
    bins = logdata.DEFAULT_BINS_MM_S
    return dcc.Tab(label="Histograms", value=TAB, id=TAB, className="tab", children=[
        html.Div(className="view-controls", children=[
            html.Span("source", className="unit"),
            dcc.RadioItems(id=ids.HIST_SOURCE, value="lap", inline=True, className="radio",
                           options=[{"label": "simulated lap (live)", "value": "lap"},
                                    {"label": "uploaded log", "value": "log"}]),
            _log_upload(),
            html.Button("Channels…", id=ids.BUTTON_LOG_MAP, className="btn",
                        title="which column is time, each damper, a_lat, speed, lap; units, "
                              "position or velocity, sign"),
            html.Span("lap / segment", className="unit"),
            dcc.Dropdown(id=ids.HIST_PICK, options=[{"label": "whole log / lap", "value": "all"}],
                         value="all", clearable=False, className="sel-dropdown narrow"),
            html.Span("velocity", className="unit"),
            dcc.RadioItems(id=ids.RADIO_VELOCITY_METHOD, value="forward", inline=True,
                           className="radio", options=METHOD_OPTIONS)]),
        logmap.layout(),
        html.Div(id=ids.GRAPH_LOG_TIME + "-box", style=HIDDEN, className="log-time-box", children=[
            html.Div(className="view-controls", children=[
                html.Span("trim: drag across the strip to keep a time range (double-click: "
                          "whole log)", className="unit"),
                html.Span("exclude below", className="unit"),
                _num(ids.INPUT_TRIM_MIN_SPEED, None, min=0, max=500, step=1, disabled=True,
                     placeholder="km/h"),
                html.Span("km/h", className="unit", id=ids.TRIM_SPEED_UNIT),
                html.Button("", id=ids.BUTTON_TRIM_ACCEPT, className="btn", style=HIDDEN),
                html.Button("whole log", id=ids.BUTTON_TRIM_CLEAR, className="btn"),
                html.B(id=ids.TRIM_INFO, className="trim-info"),
                html.Span(id=ids.TRIM_NOTE, className="unit")]),
            graph(ids.GRAPH_LOG_TIME, "170px")]),
        html.Div(className="view-controls", children=[
            html.Span("v_zone (low/high-speed boundary)", className="unit"),
            dcc.RadioItems(id=ids.HIST_ZONE, value="roll", inline=True, className="radio",
                           options=ZONE_OPTIONS),
            html.Span("front", className="unit"),
            _num(ids.HIST_ZONE_FRONT, zone["front"], "num-input small front", min=0.1, max=1000,
                 step=0.1),
            html.Span("rear", className="unit"),
            _num(ids.HIST_ZONE_REAR, zone["rear"], "num-input small rear", min=0.1, max=1000,
                 step=0.1),
            html.Span("mm/s at the damper (used with “value”)", id=ids.HIST_ZONE_UNIT,
                      className="unit"),
            html.Button(f"MoTeC {logdata.MOTEC_ZONE_MM_S:g} mm/s", id=ids.BUTTON_ZONE_MOTEC,
                        className="btn", title="MoTeC i2's customary low/high-speed boundary "
                                               "as a typed value"),
            html.Span("rear targets LS bump / LS rebound", className="unit"),
            _num(ids.INPUT_REAR_TARGET_BUMP, None, min=0, max=100, placeholder="none"),
            _num(ids.INPUT_REAR_TARGET_REBOUND, None, min=0, max=100, placeholder="none"),
            html.Span("%", className="unit")]),
        html.Div(className="view-controls", children=[
            html.Span("bins [mm/s at the damper]: front width", id=ids.HIST_BINS_UNIT,
                      className="unit"),
            _num(ids.INPUT_HIST_BIN_FRONT, bins["front"][0], "num-input small front", min=0.1,
                 max=200, step=0.1),
            html.Span("range ±", className="unit"),
            _num(ids.INPUT_HIST_RANGE_FRONT, bins["front"][1], "num-input small front", min=1,
                 max=5000, step=1),
            html.Span("rear width", className="unit"),
            _num(ids.INPUT_HIST_BIN_REAR, bins["rear"][0], "num-input small rear", min=0.1,
                 max=200, step=0.1),
            html.Span("range ±", className="unit"),
            _num(ids.INPUT_HIST_RANGE_REAR, bins["rear"][1], "num-input small rear", min=1,
                 max=5000, step=1),
            html.Span("(2·range / width a whole number; the end bins gather everything beyond)",
                      className="unit"),
            html.Button("Export table CSV", id=ids.BUTTON_EXPORT_HIST_CSV, className="btn"),
            dcc.Download(id=ids.DOWNLOAD_HIST)]),
        histcompare.layout(),
        html.Div(id=ids.HIST_INFO, className="info-line"),
        htmltext.block(ids.HIST_VERDICT, className="verdict-row"),
        html.Button("use the flagged velocity anyway", id=ids.BUTTON_VEL_CONFIRM,
                    className="btn warn", style=HIDDEN,
                    title="the shares are shown; the verdicts wait until you confirm that the "
                          "velocity source flagged above is right"),
        histband.panel(),
        html.Div(className="view-controls", children=[
            html.Button("Suggest front clicks by re-simulation", id=ids.HIST_RESIM_BUTTON,
                        className="btn"),
            dcc.Loading(type="dot", children=html.Div(id=ids.HIST_RESIM, className="info-line",
                        children=RESIM_HINT))]),
        dcc.Loading(type="dot", delay_show=400, children=[
            graph(ids.GRAPH_HISTOGRAM, "calc(100vh - 330px)")]),
        htmltext.block(ids.TABLE_HIST_CORNERS, className="hist-corners"),
        htmltext.block(ids.TABLE_HIST_COMPARE, className="hist-corners"),
        *histtravel.layout(), *histlaps.layout(),
        *logmap.stores(), dcc.Store(id=ids.STORE_TRIM), dcc.Store(id=ids.STORE_TRIM_PROPOSAL),
        dcc.Store(id=ids.STORE_HIST_FIELD_UNITS, data="si"),
        dcc.Store(id=ids.STORE_FIELD_SI, data={}), dcc.Store(id=ids.STORE_HIST_SEEN)])


#: the velocity fields (v_zone, bins, ranges) in the units of the switch: a flip converts the
#: values they show (to 10 significant digits) and their labels; the store says which units they
#: show, so a second call with the same units changes nothing
FIELDS = (ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR, ids.INPUT_HIST_BIN_FRONT,
          ids.INPUT_HIST_BIN_REAR, ids.INPUT_HIST_RANGE_FRONT, ids.INPUT_HIST_RANGE_REAR,
          ids.INPUT_V_RMS, ids.INPUT_V_RMS_REAR, ids.INPUT_ROAD_SPEED, ids.INPUT_TRIM_MIN_SPEED)
FIELD_STEPS_SI = (0.1, 0.1, 0.1, 0.1, 1, 1, "any", "any", "any", 1)
#: each field's SI display unit per imperial one: mm per in (damper velocities), km/h per mph
#: (the road speed and the log's "exclude below" speed)
FIELD_PER = (MM_PER_IN,) * 8 + (KMH_PER_MPH, KMH_PER_MPH)
#: the unit labels the flip rewrites: (id, text with {u} for the unit)
FIELD_LABELS = ((ids.HIST_ZONE_UNIT, "{u} at the damper (used with \u201cvalue\u201d)"),
                (ids.HIST_BINS_UNIT, "bins [{u} at the damper]: front width"),
                (ids.V_RMS_UNIT, "{u} RMS, F / R"), (ids.ROAD_SPEED_UNIT, "{s}"),
                (ids.TRIM_SPEED_UNIT, "{s}"))
#: the choices the stale note watches (the log's name, the comparison and the fields' units
#: change nothing the suggestion was computed from)
_STALE_WATCHED = tuple(i for i in view_inputs() if i.component_id not in (
    ids.STORE_LOG_NAME, ids.HIST_COMPARE, ids.STORE_LOG_COMPARE, ids.STORE_HIST_FIELD_UNITS))
_STALE_VELOCITY = (ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR, ids.INPUT_HIST_BIN_FRONT,
                   ids.INPUT_HIST_BIN_REAR, ids.INPUT_HIST_RANGE_FRONT, ids.INPUT_HIST_RANGE_REAR)


def update_histogram(gate):
    """The histograms, verdicts, info line, pickers, table, trim line and compared table of
    the gate's session and choices (:data:`VIEW`'s compute)."""
    s, o = gate.session, gate.options
    units = gate.units
    view = hist_view(*gate.view(len(view_inputs())))
    cur = logdata.histograms(s, o, view)
    if "corners" not in cur:
        msg = cur.get("message", "no histogram")
        return empty_figure(msg), "", msg, no_update, no_update, "", "", "", HIDDEN
    # an uploaded log does not change with the setup: no baseline overlay then
    base = {}
    if view["source"] == "lap":
        for slot, b, _label in gate.baselines:
            bh = logdata.histograms(b, o, view)
            if "corners" in bh:
                base[slot] = bh["corners"]
    other, note = histcompare.compared(s, o, view, view["compare"], view["kept"])
    sel = cur.get("selection") or ""
    fig = histogram_figure(cur["corners"], base, cur.get("zones"),
                           title=f"Damper velocity histograms — "
                                 f"{cur['source']}{', ' + sel if sel else ''}"
                                 f" ({cur.get('included_text', '')})",
                           compare=(histcompare.compare_label(other), other["corners"])
                           if other else None, units=units)
    car = services.setup_of(s).vehicle
    info = hist_info_text(cur, units) + (f" · {note}" if note else "")
    return (fig, htmltext.page(verdict_children(cur)), info,
            cur.get("pick_options", no_update),
            zone_options(cur.get("has_a_lat", True), car.name),
            htmltext.page(html.Table(className="data-table hist-corners",
                                     children=table_children(cur, units))),
            f"{cur.get('included_text', '')} included",
            histcompare.compare_table(other, lambda h: table_children(h, units))
            if other else "", confirm_style(cur))


def confirm_style(cur):
    """The style of "use the flagged velocity anyway": shown while a verdict waits for it."""
    waiting = any((c.get("verdict") or {}).get("status") == logdata.WAITING
                  for c in cur.get("corners", {}).values())
    return {"display": "inline-block"} if waiting else HIDDEN


def update_extras(gate, reference, bin_mm, laps, seen=None):
    """The travel part's and the laps part's outputs (:mod:`histtravel`, :mod:`histlaps`).
    ``seen``: which of the parts is on screen ({"travel": bool, "laps": bool}, the browser's
    ``store-hist-seen``; None: both): a part off screen is not computed and keeps what it
    shows (no_update), and is answered when it scrolls into view (or its <details> opens)."""
    view = hist_view(*gate.view(len(view_inputs())))
    seen = seen if isinstance(seen, dict) else {}
    travel = (histtravel.update(gate, view, reference, bin_mm, gate.units)
              if seen.get("travel", True) is not False else (no_update,) * len(histtravel.OUTPUTS))
    lapped = (histlaps.update(gate, view, laps, gate.units)
              if seen.get("laps", True) is not False else (no_update,) * len(histlaps.OUTPUTS))
    return (*travel, *lapped)


def update_band(gate, *_extra):
    """The road-seed band's line and poll switch, read afresh on every answer (the view's
    ``live`` outputs: the band is filled in after the answer, :mod:`histband`)."""
    return histband.update(gate.session, hist_view(*gate.view(len(view_inputs())))["source"])


def register(app, reactions):
    """The channel panel, the comparison, the log's time strip and trim, the velocity fields'
    units, the CSV export, the re-simulated click suggestion and its stale notes."""
    logmap.register(app, reactions)
    histcompare.register(app)
    histband.register(app, reactions, gate_input(NAME))
    _register_log_strip(app, reactions)
    _register_field_units(app, reactions)

    @app.callback(Output(ids.DOWNLOAD_HIST, "data"), Input(ids.BUTTON_EXPORT_HIST_CSV, "n_clicks"),
                  *session_state(), *view_states(), State(ids.RADIO_UNITS, "value"),
                  prevent_initial_call=True)
    def export_csv(_n, s, o, *choices):
        *choices, units = choices
        view = hist_view(*choices)
        text = logdata.csv_text(s, o, view, units=units or "si")
        stem = "log" if view["source"] == "log" else "lap"
        return dict(content=text, filename=f"dampviz_histogram_{stem}.csv", type="text/csv")

    # laps and segments belong to one source: switching it goes back to the whole log
    app.clientside_callback(
        clientside("pickReset"), Output(ids.HIST_PICK, "value", allow_duplicate=True),
        Input(ids.HIST_SOURCE, "value"), State(ids.HIST_PICK, "value"),
        prevent_initial_call=True)
    # the gate carries the setup only while the tab is open: compared with the setup it carried
    # last, so opening the tab again does not call an unchanged setup "changed"
    reactions.react(clientside("histSetupStale"),
                    [Output(ids.HIST_RESIM, "children", allow_duplicate=True)],
                    [gate_input(NAME)], initial=False)
    # no stale advice: any change of what the histogram holds marks the suggestion stale (the
    # choices compared in SI, so the units switch, which rewrites the fields, changes nothing)
    watched = [i.component_id for i in _STALE_WATCHED]
    reactions.const("HIST_STALE", {"velocity": [watched.index(c) for c in _STALE_VELOCITY],
                                   "speed": watched.index(ids.INPUT_TRIM_MIN_SPEED)})
    app.clientside_callback(
        clientside("histChoicesStale"), Output(ids.HIST_RESIM, "children", allow_duplicate=True),
        *_STALE_WATCHED, State(ids.STORE_HIST_FIELD_UNITS, "data"), client_state(),
        prevent_initial_call="initial_duplicate")

    @app.callback(Output(ids.HIST_RESIM, "children"), Input(ids.HIST_RESIM_BUTTON, "n_clicks"),
                  *session_state(), State(ids.HIST_SOURCE, "value"), State(ids.HIST_PICK, "value"),
                  State(ids.HIST_ZONE, "value"), State(ids.HIST_ZONE_FRONT, "value"),
                  State(ids.HIST_ZONE_REAR, "value"), State(ids.STORE_HIST_FIELD_UNITS, "data"),
                  State(ids.STORE_FIELD_SI, "data"), prevent_initial_call=True)
    def resimulate_clicks(_n, s, _o, source, pick, zone_kind, zone_front, zone_rear, fu=None,
                          memo=None):
        # the exact SI value behind each field, not its rounded display (fieldsi.py)
        zone_front, zone_rear = (fieldsi.field_si(i, v, fu, memo, MM_PER_IN) for i, v in (
            (ids.HIST_ZONE_FRONT, zone_front), (ids.HIST_ZONE_REAR, zone_rear)))
        setup = services.setup_of(s)
        if setup.mode != "clicks":
            raise dv.DampvizError("click sensitivities need click mode (a damper model per axle)")
        if source == "log":
            raise dv.DampvizError("click sensitivities re-simulate the lap: switch the source to "
                                  "the simulated lap (a log does not change with the clicks)")
        return resim_children(setup, pick, services.zone_arg(zone_kind, zone_front, zone_rear))


def _register_log_strip(app, reactions):
    """The log's time strip, its trim store and the stationary-car proposal."""
    @app.callback(Output(ids.GRAPH_LOG_TIME, "figure"),
                  Output(ids.GRAPH_LOG_TIME + "-box", "style"),
                  Output(ids.INPUT_TRIM_MIN_SPEED, "disabled"),
                  Input(ids.STORE_LOG_KEY, "data"), Input(ids.HIST_SOURCE, "value"),
                  Input(ids.BUTTON_TRIM_CLEAR, "n_clicks"), State(ids.RADIO_UNITS, "value"),
                  prevent_initial_call=True)
    def update_strip(key, source, n_clear, units="si"):
        if source != "log" or not key:
            return no_update, HIDDEN, True
        st = logdata.strip(key)
        return (time_strip_figure(st, revision=f"{key[-16:]}-{n_clear or 0}",
                                  units=units or "si"),
                {"display": "block"}, not st["has_speed"])

    # the stationary-car proposal, after the strip and the histograms (never applied unasked)
    @app.callback(Output(ids.STORE_TRIM_PROPOSAL, "data"),
                  Output(ids.BUTTON_TRIM_ACCEPT, "style"),
                  Input(ids.STORE_LOG_KEY, "data"), Input(ids.HIST_SOURCE, "value"),
                  prevent_initial_call=True)
    def update_proposal(key, source):
        if source != "log" or not key:
            return None, HIDDEN
        prop = logdata.proposal(key)
        shown = {"display": "inline-block"} if prop["text"] else HIDDEN
        return prop, shown

    # the proposal's button: the question, or, once accepted, that it is
    app.clientside_callback(
        clientside("acceptLabel"), Output(ids.BUTTON_TRIM_ACCEPT, "children"),
        Output(ids.BUTTON_TRIM_ACCEPT, "className"),
        Input(ids.STORE_TRIM, "data"), Input(ids.STORE_TRIM_PROPOSAL, "data"),
        prevent_initial_call=True)

    # the trim store: the strip's x range, an accepted proposal, "whole log", a new log
    reactions.const("TRIM_IDS", {k: getattr(ids, k) for k in (
        "BUTTON_TRIM_CLEAR", "BUTTON_TRIM_ACCEPT")})
    app.clientside_callback(
        clientside("trim"), Output(ids.STORE_TRIM, "data"),
        Input(ids.GRAPH_LOG_TIME, "relayoutData"), Input(ids.BUTTON_TRIM_ACCEPT, "n_clicks"),
        Input(ids.BUTTON_TRIM_CLEAR, "n_clicks"),
        State(ids.STORE_TRIM_PROPOSAL, "data"), State(ids.STORE_TRIM, "data"), client_state(),
        prevent_initial_call=True)

    # a new log key: the trim stays where it still fits (the same upload mapped anew), and says
    # so; another upload starts untrimmed
    @app.callback(Output(ids.STORE_TRIM, "data", allow_duplicate=True),
                  Output(ids.TRIM_NOTE, "children"),
                  Input(ids.STORE_LOG_KEY, "data"), State(ids.STORE_TRIM, "data"),
                  prevent_initial_call=True)
    def carry_trim(key, trim):
        new = logdata.carry_trim(trim, key)
        return new, new.get("note", "")

    # a flagged velocity source: the verdicts wait for this button (shown by the view's answer)
    @app.callback(Output(ids.STORE_LOG_KEY, "data", allow_duplicate=True),
                  Input(ids.BUTTON_VEL_CONFIRM, "n_clicks"), State(ids.STORE_LOG_KEY, "data"),
                  prevent_initial_call=True)
    def confirm_velocity(_n, key):
        if not key:
            raise dv.DampvizError("no log to confirm: upload one first")
        return logdata.confirmed_key(key)
    # the accepted exclusions shaded on the strip (display only: no request)
    app.clientside_callback(
        clientside("trimShade"),
        Output(ids.GRAPH_LOG_TIME, "figure", allow_duplicate=True),
        Input(ids.STORE_TRIM, "data"), State(ids.GRAPH_LOG_TIME, "figure"),
        prevent_initial_call=True)


def _register_field_units(app, reactions):
    """The velocity fields' browser reactions: the MoTeC preset and the units switch's
    conversion (no request)."""
    # MoTeC's 25 mm/s as a typed value, one click (in the units the fields show)
    # (written rounded to the field's resolution, the exact 25 mm/s kept behind it, fieldsi.py)
    reactions.const("MOTEC_ZONE", {
        "imperial": fieldsi.write(ids.HIST_ZONE_FRONT, float(logdata.MOTEC_ZONE_MM_S),
                                  "imperial", {}, MM_PER_IN)[0],
        "si": float(logdata.MOTEC_ZONE_MM_S), "ids": [ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR]})
    app.clientside_callback(
        clientside("motecZone"), Output(ids.HIST_ZONE, "value", allow_duplicate=True),
        Output(ids.HIST_ZONE_FRONT, "value", allow_duplicate=True),
        Output(ids.HIST_ZONE_REAR, "value", allow_duplicate=True),
        Output(ids.STORE_FIELD_SI, "data", allow_duplicate=True),
        Input(ids.BUTTON_ZONE_MOTEC, "n_clicks"), State(ids.STORE_HIST_FIELD_UNITS, "data"),
        State(ids.STORE_FIELD_SI, "data"), client_state(), prevent_initial_call=True)
    # the units switch rescales the log's time strip: damper positions in mm or in, the speed
    # in km/h or mph (no request)
    app.clientside_callback(
        clientside("stripUnits"), Output(ids.GRAPH_LOG_TIME, "figure", allow_duplicate=True),
        Input(ids.RADIO_UNITS, "value"), State(ids.GRAPH_LOG_TIME, "figure"), client_state(),
        prevent_initial_call=True)
    # the units switch converts the velocity fields (no request)
    # written rounded to the unit's resolution; the exact SI value behind each field is kept
    # beside it (fieldsi.py), so a flip never changes what a field stands for
    reactions.const("HIST_FIELDS", {"per": list(FIELD_PER), "steps": list(FIELD_STEPS_SI),
                                    "labels": [text for _i, text in FIELD_LABELS],
                                    "res": fieldsi.resolutions(FIELD_PER),
                                    "ids": list(FIELDS)})
    app.clientside_callback(
        clientside("fieldUnits"), *[Output(f, "value", allow_duplicate=True) for f in FIELDS],
        Output(ids.STORE_HIST_FIELD_UNITS, "data"),
        *[Output(i, "children") for i, _text in FIELD_LABELS],
        *[Output(f, "step") for f in FIELDS], Output(ids.STORE_FIELD_SI, "data"),
        Input(ids.RADIO_UNITS, "value"), State(ids.STORE_HIST_FIELD_UNITS, "data"),
        *[State(f, "value") for f in FIELDS], State(ids.STORE_FIELD_SI, "data"),
        client_state(), prevent_initial_call=True)


TABLE_HEAD = ("corner", "LS bump [%]", "HS bump [%]", "LS rebound [%]", "HS rebound [%]",
              "bump / rebound [-]", "RMS [mm/s]", "skewness [-]", "time [s]")


def table_children(cur, units="si"):
    """The per-corner table: one row per corner, starting with its code (FL ... RR); the RMS in
    mm/s or in/s (``units``)."""
    vs, vu = display("velocity", units)
    head = tuple(f"RMS [{vu}]" if h == "RMS [mm/s]" else h for h in TABLE_HEAD)
    rows = []
    for r in cur.get("table", []):
        axle = "front" if r["corner"][0] == "F" else "rear"
        rows.append(html.Tr(className=axle, children=[html.Td(html.B(r["corner"]))] + [
            html.Td(f"{r[k]:.1f}") for k in ("ls_bump_pct", "hs_bump_pct", "ls_rebound_pct",
                                             "hs_rebound_pct")] + [
            html.Td(f"{r['bump_rebound_ratio']:.2f}"),
            html.Td(f"{r['rms_mm_s'] * vs / 1000.0:.{1 if units == 'si' else 3}f}"),
            html.Td(_signed(r["skewness"], 2)), html.Td(f"{r['included_s']:.1f}")]))
    return [html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(rows)]


def _f1(v):
    """One decimal without a negative zero ("-0.0")."""
    return f"{round(float(v), 1) + 0.0:.1f}"


def _signed(v, digits):
    """Signed fixed-point text without a negative zero ("-0.00" -> "+0.00")."""
    return f"{round(float(v), digits) + 0.0:+.{digits}f}"


def verdict_children(lap):
    out = []
    for corner in dv.CORNERS:
        v = lap["corners"][corner].get("verdict")
        axle = "front" if corner[0] == "F" else "rear"
        if v is not None and v["status"] == logdata.WAITING:
            out.append(html.Div(className=f"verdict {logdata.WAITING} {axle}", children=[
                html.B(f"{corner}: WAITING "), html.Span(v.get("note") or "")]))
            continue
        if v is None or v["status"] == "no rule":
            body = [html.Span("no published rule (section 6.3): shares shown without a verdict",
                              className="muted")]
            status = "no rule"
        else:
            status = v["status"]
            checks = " · ".join(f"{c['name'].replace('_pct', '')} {_f1(c['value'])}"
                                f"{' %' if c['unit'] == '%' else ''} {c['status']}"
                                for c in v["checks"])
            body = [html.Span(checks)]
            if v["direction"]:
                body += [html.Br(), html.Span("→ " + v["direction"], className="suggest")]
        out.append(html.Div(className=f"verdict {axle} {status.replace(' ', '-')}", children=[
            html.B(f"{corner}: {status.upper()} "), *body]))
    return out


def zone_options(has_a_lat=True, vehicle=None):
    """v_zone selector options; "from the log's a_lat" is disabled when the data has no a_lat;
    the roll velocity names the vehicle it is computed for (section 6.1 is the V8's)."""
    out = []
    for o in ZONE_OPTIONS:
        if o["value"] == "a_lat" and not has_a_lat:
            o = dict(o, disabled=True, label=o["label"] + " (no a_lat in this log)")
        elif o["value"] == "roll" and vehicle:
            o = dict(o, label=f"roll velocity (section 6.1) of {vehicle}")
        out.append(o)
    return out


def resim_children(setup, pick="all", zone="roll"):
    """Front click sensitivities by re-simulation (same lap/segment and v_zone as the view) and
    the verdict that uses them."""
    t0 = time.perf_counter()
    kw = {**services.pick_kwargs(pick), "car": setup.vehicle, "dampers": setup}
    sens = dv.click_sensitivities(setup, target="front", zone_m_s=zone, **kw)
    sv = {adj: s.for_verdict() for adj, s in sens.items()}
    hist = dv.damper_histogram(dv.simulate_lap(setup), zone_m_s=zone, sensitivity=sv, **kw)
    rows = []
    for adj in dv.ADJUSTERS:
        d = sv[adj]
        rows.append(html.Tr([html.Td(dv.ADJUSTER_LABELS[adj]),
                             html.Td(_signed(d['ls_bump_pct'], 2)),
                             html.Td(_signed(d['ls_rebound_pct'], 2)),
                             html.Td(_signed(d['skewness'], 3))]))
    verdicts = []
    for k in ("FL", "FR"):
        v = hist[k].verdict
        verdicts.append(html.Div(className=f"verdict front {v.status}", children=[
            html.B(f"{k}: {v.status.upper()} "),
            html.Span("→ " + v.direction if v.direction else "no change needed")]))
    ms = 1000.0 * (time.perf_counter() - t0)
    return html.Div([
        html.Div(className="table-title", children=(
            f"Front click sensitivities, one click harder, by re-simulation ({ms:.0f} ms)")),
        html.Table(className="data-table", children=[
            html.Thead(html.Tr([html.Th("adjuster"), html.Th("Δ LS bump [% pts]"),
                                html.Th("Δ LS rebound [% pts]"), html.Th("Δ skewness [-]")])),
            html.Tbody(rows)]),
        html.Div(className="verdict-row", children=verdicts)])


def hist_info_text(lap, units="si"):
    parts = [lap["source"]]
    if lap.get("selection"):
        parts.append(lap["selection"])
    if lap.get("included_text"):
        parts.append(f"{lap['included_text']} included")
    if lap.get("lap_time_s"):
        parts.append(f"lap time {lap['lap_time_s']:.2f} s")
    if lap.get("zones"):
        parts.append(f"v_zone at the damper {zone_text(lap['zones'], units)} "
                     f"({lap.get('zone_text') or lap.get('zone_source', '')})")
    if lap.get("method"):
        parts.append(f"velocity: {lap['method']}")
    if lap.get("compute_ms"):
        parts.append(f"histogram {lap['compute_ms']:.0f} ms")
    if lap.get("velocity_flags"):
        parts.append("⚠ velocity source flagged: " + ("used as confirmed"
                     if lap.get("velocity_confirmed") else "the verdicts wait until you confirm "
                     "it (button under the verdicts)"))
    for w in lap.get("warnings", []):
        parts.append(f"⚠ {w}")
    return " · ".join(parts)


#: the histograms tab (its choices travel in the gate: a vehicle change moves the typed v_zone
#: fields, and that must not wake the view while its tab is hidden)
VIEW = View(NAME, TAB, layout, outputs=[
    Output(ids.GRAPH_HISTOGRAM, "figure"), Output(ids.HIST_VERDICT, "children"),
    Output(ids.HIST_INFO, "children"), Output(ids.HIST_PICK, "options"),
    Output(ids.HIST_ZONE, "options"), Output(ids.TABLE_HIST_CORNERS, "children"),
    Output(ids.TRIM_INFO, "children"), Output(ids.TABLE_HIST_COMPARE, "children"),
    Output(ids.BUTTON_VEL_CONFIRM, "style"), *histtravel.OUTPUTS, *histlaps.OUTPUTS],
    live_outputs=histband.OUTPUTS, live=update_band,
    inputs=[*histtravel.INPUTS, *histlaps.INPUTS, Input(ids.STORE_HIST_SEEN, "data")],
    gate_inputs=view_inputs(),
    compute=lambda gate, *extra: (*update_histogram(gate), *update_extras(gate, *extra)),
    callbacks=register)
