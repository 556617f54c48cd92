"""Layout of the dashboard: the left control column, the summary strip and the view tabs.

Pure builders of Dash components; no callbacks here. Which views are live depends on which parts
of the numeric core are installed (:func:`dampviz.dashboard.state.core_status`); a view whose core
is missing says so instead of showing anything made up.
"""

from __future__ import annotations

from dash import dcc, html

from . import ids
from . import state
from .figures import empty_figure

_GRAPH_CONFIG = {"displaylogo": False, "responsive": True,
                 "toImageButtonOptions": {"format": "png", "scale": 2}}


def _graph(graph_id, height="100%", message="computing…"):
    return dcc.Graph(id=graph_id, figure=empty_figure(message), config=_GRAPH_CONFIG,
                     className="graph", style={"height": height})


def labelled_slider(slider_id, readout_id, label, lo, hi, value, unit="clicks", axle="front",
                    disabled=False):
    """A click slider with its unit in the label and a live readout line below it."""
    span = max(hi - lo, 1)
    step = 1 if span <= 12 else (2 if span <= 24 else 5)
    marks = {i: str(i) for i in range(lo, hi + 1, step)}
    marks[hi] = str(hi)
    return html.Div(className=f"slider-row {axle}", children=[
        html.Div(className="slider-label", children=[html.Span(f"{label} [{unit}]"),
                                                      html.Span(className="slider-hint",
                                                                children="0 = hardest")]),
        dcc.Slider(id=slider_id, min=lo, max=hi, step=1, value=value, marks=marks,
                   allow_direct_input=False, updatemode="mouseup", disabled=disabled,
                   className="click-slider"),
        html.Div(id=readout_id, className="slider-readout", children="…"),
    ])


def _select(label, select_id, options, value, upload_id=None, upload_label="upload"):
    row = [html.Label(label, className="sel-label"),
           dcc.Dropdown(id=select_id, options=options, value=value, clearable=False,
                        className="sel-dropdown")]
    if upload_id is not None:
        row.append(dcc.Upload(id=upload_id, children=html.Span(upload_label),
                              className="upload-mini", max_size=state.max_upload_bytes(),
                              style_reject={"borderColor": "#b3261e", "color": "#b3261e"},
                              multiple=False))
    return html.Div(className="sel-row", children=row)


def _axle_panel(axle, st):
    rows = []
    for adj in ids.ADJUSTERS:
        lo, hi = st["ranges"][axle][adj]
        corner = ids.AXLE_CORNERS[axle][0]
        rows.append(labelled_slider(ids.click_axle(axle, adj), ids.readout_axle(axle, adj),
                                    ids.ADJUSTER_LABELS[adj], lo, hi,
                                    st["clicks"][corner][adj], axle=axle))
    return html.Div(className=f"axle-card {axle}", children=[
        html.Div(className="axle-title", children=f"{axle.capitalize()} axle (L = R)"),
        *rows])


def _corner_panel(st):
    cards = []
    for corner in ids.CORNERS:
        axle = ids.CORNER_AXLE[corner]
        rows = [labelled_slider(ids.click_corner(corner, adj), ids.readout_corner(corner, adj),
                                ids.ADJUSTER_LABELS[adj], *st["ranges"][axle][adj],
                                st["clicks"][corner][adj], axle=axle)
                for adj in ids.ADJUSTERS]
        cards.append(html.Div(className=f"axle-card corner {axle}", children=[
            html.Div(className="axle-title", children=corner), *rows]))
    return html.Div(id=ids.PANEL_CORNERS, className="corner-grid", style={"display": "none"},
                    children=cards)


def _direct_panel(st):
    rows = [html.Div(className="direct-head", children=[
        html.Span(""), html.Span("front"), html.Span("rear")])]
    labels = {"c_ls_bump": "LS bump [N·s/m]", "c_hs_bump": "HS bump [N·s/m]",
              "c_ls_rebound": "LS rebound [N·s/m]", "c_hs_rebound": "HS rebound [N·s/m]",
              "v_knee_bump": "bump knee [mm/s]", "v_knee_rebound": "rebound knee [mm/s]"}
    for p in state.DAMPER_PARAMS:
        cells = [html.Span(labels[p], className="direct-label")]
        for axle in ids.AXLES:
            val = st["direct"][axle][p]
            shown = val * 1000.0 if p.startswith("v_") else val
            cells.append(dcc.Input(id=ids.direct_input(axle, p), type="number",
                                   value=round(shown, 3), debounce=True, min=0,
                                   className=f"num-input {axle}"))
        rows.append(html.Div(className="direct-row", children=cells))
    return html.Div(id=ids.PANEL_DIRECT, style={"display": "none"}, className="direct-panel",
                    children=[
                        dcc.RadioItems(id=ids.RADIO_DIRECT_AT, value=st["direct"]["at"],
                                       inline=True, className="radio",
                                       options=[{"label": "values at the damper", "value": "damper"},
                                                {"label": "values at the wheel", "value": "wheel"}]),
                        *rows,
                        html.Div(className="hint", children="Equal LS and HS coefficients give a "
                                 "linear damper (the thesis' linear studies).")])


def _vehicle_panel(st):
    rows = []
    for name, label, unit, scale in state.VEHICLE_PANEL_FIELDS:
        rows.append(html.Div(className="veh-row", children=[
            html.Span(f"{label} [{unit}]", className="veh-label"),
            dcc.Input(id=ids.vehicle_input(name), type="number", debounce=True,
                      value=state.vehicle_display_value(st["vehicle"], name),
                      className="num-input")]))
    return html.Details(id=ids.DETAILS_VEHICLE, className="vehicle-panel", children=[
        html.Summary("Vehicle: springs, bars, tyres, masses, MR, heights"),
        html.Div(className="veh-grid", children=rows),
        html.Div(className="hint", children="Values apply on Enter or when the field loses focus. "
                 "Rates are at the wheel.")])


def control_column(st, options):
    status = state.core_status()
    clicks_ok = status["dampers"]
    return html.Div(id="control-column", className="control-column", children=[
        html.Div(className="brand", children=[html.Span("dampviz", className="brand-name"),
                                              html.Span("V8 Supercar damper tuning",
                                                        className="brand-sub")]),
        _select("Vehicle", ids.SELECT_VEHICLE, options["vehicles"], st["vehicle_key"],
                ids.UPLOAD_VEHICLE, "upload JSON"),
        html.Div(id=ids.VEHICLE_NOTE, className="vehicle-note"),
        _select("Damper front", ids.SELECT_MODEL_FRONT, options["models"],
                st["models"]["front"], ids.UPLOAD_MODEL_FRONT, "upload CSV"),
        _select("Damper rear", ids.SELECT_MODEL_REAR, options["models"],
                st["models"]["rear"], ids.UPLOAD_MODEL_REAR, "upload CSV"),
        html.Div(className="sel-row", children=[
            html.Label("Road PSD", className="sel-label"),
            dcc.Dropdown(id=ids.SELECT_ROAD, options=state.ROAD_OPTIONS, value=st["road"],
                         clearable=False, className="sel-dropdown"),
            dcc.Input(id=ids.INPUT_ROAD_SPEED, type="number", value=st["road_speed_kmh"],
                      min=1, max=400, debounce=True, className="num-input small"),
            html.Span("km/h", className="unit",
                      title="car speed: converts the ISO 8608 spatial PSDs to time; the Tamboli "
                            "roads are already temporal, and both wheels see the same input "
                            "as in the thesis")]),
        html.Div(className="sel-row", children=[
            html.Label("R method", className="sel-label"),
            dcc.RadioItems(id=ids.RADIO_R_METHOD, value=st["r_method"], inline=True,
                           className="radio",
                           options=[{"label": "thesis", "value": "thesis"},
                                    {"label": "spectral", "value": "spectral"}])]),
        html.Div(className="sel-row", children=[
            html.Label("g [m/s²]", className="sel-label"),
            dcc.RadioItems(id=ids.RADIO_G, value=st["g"], inline=True, className="radio",
                           options=[{"label": "9.81", "value": 9.81},
                                    {"label": "9.18 (App. B script, Table 4-2)",
                                     "value": 9.18}])]),
        html.Div(className="sel-row", children=[
            html.Label("Eq. linear", className="sel-label"),
            dcc.RadioItems(id=ids.RADIO_EQ_SOURCE, value=st["eq_source"], inline=True,
                           className="radio",
                           options=[{"label": "Gaussian at", "value": "gaussian"},
                                    {"label": "self-consistent on the road", "value":
                                     "self-consistent"}])]),
        html.Div(className="sel-row", children=[
            html.Label("", className="sel-label"),
            dcc.Input(id=ids.INPUT_V_RMS, type="number", value=st["v_rms_mm_s"], min=1,
                      max=1000, debounce=True, className="num-input small"),
            html.Span("mm/s RMS at the damper (Gaussian source)", className="unit")]),
        html.Hr(),
        html.Div(className="mode-row", children=[
            dcc.RadioItems(id=ids.RADIO_MODE, value=st["mode"], inline=True, className="radio",
                           options=[{"label": "clicks", "value": "clicks",
                                     "disabled": not clicks_ok},
                                    {"label": "direct N·s/m", "value": "direct"}]),
            dcc.Checklist(id=ids.CHECK_PER_CORNER, value=[], inline=True, className="radio",
                          options=[{"label": "per corner", "value": "on",
                                    "disabled": not clicks_ok}])]),
        html.Div(id=ids.PANEL_CLICKS, children=(
            [_axle_panel("front", st), _axle_panel("rear", st), _corner_panel(st)]
            if clicks_ok else
            [html.Div(className="core-missing", children="Click sliders need the damper core "
                      "(dampviz.DamperModel, issue 3), which is not installed yet.")])),
        _direct_panel(st),
        html.Div(className="button-row", children=[
            html.Button("Pin as baseline", id=ids.BUTTON_PIN, className="btn"),
            html.Button("Clear baseline", id=ids.BUTTON_CLEAR_PIN, className="btn"),
            html.Button("Reset", id=ids.BUTTON_RESET, className="btn",
                        title="return to the damper models' default clicks")]),
        html.Div(id=ids.BASELINE_LABEL, className="baseline-label", children="no baseline pinned"),
        _vehicle_panel(st),
    ])


def _missing(text):
    return html.Div(className="core-missing", children=text)


def _tab_frf():
    return dcc.Tab(label="FRF", value=ids.TAB_FRF, id=ids.TAB_FRF, className="tab", children=[
        html.Div(className="view-controls", children=[
            dcc.Checklist(id=ids.FRF_DOFS, inline=True, className="radio",
                          value=["front_unsprung", "rear_unsprung", "heave", "pitch"],
                          options=[{"label": v, "value": k} for k, v in state.FRF_DOF_LABELS.items()]),
            dcc.RadioItems(id=ids.FRF_XSCALE, value="log", inline=True, className="radio",
                           options=[{"label": "log f", "value": "log"},
                                    {"label": "linear f", "value": "linear"}])]),
        html.Div(id=ids.FRF_INFO, className="info-line"),
        _graph(ids.GRAPH_FRF, "calc(100vh - 230px)")])


def _tab_criterion():
    return dcc.Tab(label="Evaluation criterion R", value=ids.TAB_CRITERION, id=ids.TAB_CRITERION, className="tab",
                   children=[
        html.Div(className="two-col", children=[
            html.Div(className="col", children=[
                html.Div(id=ids.CRIT_INFO, className="info-line"),
                _graph(ids.GRAPH_CRITERION, "calc(100vh - 230px)")]),
            html.Div(className="col", children=[
                html.Div(className="view-controls", children=[
                    html.Button("Compute R map 71 × 71", id=ids.CRIT_MAP_BUTTON, className="btn"),
                    html.Button("Run section 4.3 iteration", id=ids.CRIT_ITER_BUTTON,
                                className="btn")]),
                dcc.Loading(type="dot", children=[
                    # the map's axes are both damping at the wheel over similar ranges: it
                    # gets most of the column (room left for the iteration table) and equal scales
                    _graph(ids.GRAPH_RMAP, "max(420px, calc(100vh - 420px))",
                           "press “Compute R map” (71 × 71 grid)")]),
                dcc.Loading(type="dot", children=[
                    html.Div(id=ids.TABLE_ITERATION, className="table-wrap",
                             children="press “Run section 4.3 iteration”")]),
            ])])])


# the rig graphs sit below three tables: most of them stays on a 1080-pixel screen
_RIG_GRAPH_HEIGHT = "max(420px, calc(100vh - 560px))"


def _tab_rig():
    return dcc.Tab(label="Seven-post rig", value=ids.TAB_RIG, id=ids.TAB_RIG, className="tab", children=[
        html.Div(className="view-controls", children=[
            html.Span("mode", className="unit"),
            dcc.RadioItems(id=ids.RIG_MODE, value="heave", inline=True, className="radio",
                           options=[{"label": m, "value": m}
                                    for m in ("heave", "pitch", "roll", "warp")]),
            html.Button("CPL per click (time domain)", id=ids.RIG_CLICKSTEPS_BUTTON,
                        className="btn", title="time-domain CPL one click harder and one click "
                        "softer for each of the 8 adjusters of the clicked setup (≈ 1 s)"),
            html.Button("Run section 5.2 iteration", id=ids.RIG_ITER_BUTTON, className="btn",
                        title="the thesis' iterative CPL procedure (Table 5-1 shape) on "
                        "dampviz's rig")]),
        dcc.Loading(type="dot", children=[html.Div(id=ids.RIG_TIME_OUT, className="table-wrap")]),
        html.Div(className="two-col rig-tables", children=[
            html.Div(className="col", children=[dcc.Loading(type="dot", delay_show=250, children=[
                html.Div(id=ids.RIG_CLICKSTEPS_OUT, className="table-wrap")])]),
            html.Div(className="col", children=[dcc.Loading(type="dot", delay_show=250, children=[
                html.Div(id=ids.RIG_ITER_OUT, className="table-wrap")])]),
        ]),
        html.Div(className="two-col", children=[
            html.Div(className="col", children=[_graph(ids.GRAPH_RIG, _RIG_GRAPH_HEIGHT)]),
            html.Div(className="col", children=[_graph(ids.GRAPH_RIG_SWEEP, _RIG_GRAPH_HEIGHT)]),
        ])])


def _tab_curves():
    return dcc.Tab(label="Damper curves", value=ids.TAB_CURVES, id=ids.TAB_CURVES, className="tab", children=[
        html.Div(className="view-controls", children=[
            dcc.RadioItems(id=ids.CURVES_AT, value="damper", inline=True, className="radio",
                           options=[{"label": "at the damper", "value": "damper"},
                                    {"label": "at the wheel", "value": "wheel"}]),
            dcc.RadioItems(id=ids.CURVES_UNITS, value="si", inline=True, className="radio",
                           options=[{"label": "N, mm/s", "value": "si"},
                                    {"label": "lbf, in/s", "value": "imperial"}])]),
        _graph(ids.GRAPH_DAMPER_CURVES, "calc(100vh - 210px)")])


ZONE_OPTIONS = [
    {"label": "roll velocity (section 6.1)", "value": "roll"},
    {"label": "from the log's a_lat", "value": "a_lat"},
    {"label": "damper knee", "value": "knee"},
    {"label": "value:", "value": "value"},
]


def _tab_hist():
    zone = state.default_zone_mm_s()
    return dcc.Tab(label="Histograms", value=ids.TAB_HIST, id=ids.TAB_HIST, className="tab", children=[
        html.Div(className="view-controls", children=[
            html.Span("source", className="unit"),
            dcc.RadioItems(id=ids.HIST_SOURCE, value="lap", inline=True, className="radio",
                           options=[{"label": "simulated lap (live)", "value": "lap"},
                                    {"label": "uploaded log", "value": "log"}]),
            dcc.Upload(id=ids.UPLOAD_LOG, className="upload-mini wide",
                       max_size=state.max_upload_bytes(), multiple=False,
                       children=html.Span(f"upload log (B.5 / MoTeC CSV / CSV, ≤ "
                                          f"{state.max_upload_bytes() // 2 ** 20} MB)")),
            html.Span("lap / segment", className="unit"),
            dcc.Dropdown(id=ids.HIST_PICK, options=[{"label": "whole log / lap", "value": "all"}],
                         value="all", clearable=False, className="sel-dropdown narrow"),
            html.Span("rear targets LS bump / LS rebound", className="unit"),
            dcc.Input(id=ids.INPUT_REAR_TARGET_BUMP, type="number", min=0, max=100,
                      debounce=True, placeholder="none", className="num-input small"),
            dcc.Input(id=ids.INPUT_REAR_TARGET_REBOUND, type="number", min=0, max=100,
                      debounce=True, placeholder="none", className="num-input small"),
            html.Span("% (empty: no published rule)", className="unit")]),
        html.Div(className="view-controls", children=[
            html.Span("v_zone (low/high-speed boundary)", className="unit"),
            dcc.RadioItems(id=ids.HIST_ZONE, value="roll", inline=True, className="radio",
                           options=ZONE_OPTIONS),
            html.Span("front", className="unit"),
            dcc.Input(id=ids.HIST_ZONE_FRONT, type="number", value=zone["front"], min=0.1,
                      max=1000, step=0.1, debounce=True, className="num-input small front"),
            html.Span("rear", className="unit"),
            dcc.Input(id=ids.HIST_ZONE_REAR, type="number", value=zone["rear"], min=0.1,
                      max=1000, step=0.1, debounce=True, className="num-input small rear"),
            html.Span("mm/s at the damper (used with “value”)", className="unit")]),
        html.Div(id=ids.HIST_INFO, className="info-line"),
        html.Div(id=ids.HIST_VERDICT, className="verdict-row"),
        html.Div(className="view-controls", children=[
            html.Button("Suggest front clicks by re-simulation", id=ids.HIST_RESIM_BUTTON,
                        className="btn"),
            dcc.Loading(type="dot", children=html.Div(id=ids.HIST_RESIM, className="info-line",
                        children="re-simulates the lap one click harder per front adjuster "
                                 "(≈ 1 s) and takes the suggested direction from how the "
                                 "shares actually move"))]),
        dcc.Loading(type="dot", delay_show=400, children=[
            _graph(ids.GRAPH_HISTOGRAM, "calc(100vh - 330px)")])])


def _tab_sheet():
    return dcc.Tab(label="Setup sheet", value=ids.TAB_SHEET, id=ids.TAB_SHEET, className="tab", children=[
        html.Div(className="view-controls", children=[
            html.Button("Export CSV", id=ids.BUTTON_EXPORT_CSV, className="btn primary"),
            dcc.Download(id=ids.DOWNLOAD_SETUP),
            dcc.Upload(id=ids.UPLOAD_SETUP, className="upload-mini wide",
                       max_size=state.max_upload_bytes(), multiple=False,
                       children=html.Span("Import CSV (restores every slider)")),
            dcc.Input(id=ids.SHEET_NOTES, type="text", placeholder="notes for the sheet",
                      debounce=True, className="text-input")]),
        html.Div(id=ids.TABLE_SETUP, className="table-wrap")])


def main_area():
    return html.Div(className="main-area", children=[
        html.Div(id=ids.ALERT_ERROR, className="alert-error", role="alert",
                 title="click to dismiss"),
        # the upload cap for assets/upload_limit.js, which reports files the browser refuses
        html.Div(id=ids.UPLOAD_LIMIT, style={"display": "none"},
                 **{"data-max-bytes": str(state.max_upload_bytes())}),
        html.Div(id=ids.SUMMARY_STRIP, className="summary-strip", children="…"),
        dcc.Tabs(id=ids.TABS, value=ids.TAB_FRF, className="tabs", children=[
            _tab_frf(), _tab_criterion(), _tab_rig(), _tab_curves(), _tab_hist(), _tab_sheet()]),
        html.Div(id=ids.STATUS_CORE, className="status-core", children=state.core_status_text()),
    ])


def build_layout():
    """The whole page. Called per page load (a function layout), so the stores start fresh for
    every browser session and the file lists are current."""
    options = state.file_options()
    st = state.default_state()
    stores = [dcc.Store(id=i, storage_type="memory") for i in (
        ids.STORE_BASELINE, ids.STORE_METRICS, ids.STORE_BASELINE_METRICS, ids.STORE_LAP,
        ids.STORE_BASELINE_LAP, ids.STORE_LOG_KEY, ids.STORE_RMAP, ids.STORE_ITERATION,
        ids.STORE_RIG_TIME, ids.STORE_CLICKSTEPS, ids.STORE_RIG_ITERATION)]
    stores.append(dcc.Store(id=ids.STORE_ZONE_AUTO, storage_type="memory",
                            data=state.default_zone_mm_s(state.vehicle_of(st))))
    stores.append(dcc.Store(id=ids.STORE_SETUP, storage_type="memory", data=st))
    stores.append(dcc.Store(id=ids.STORE_MODELS, storage_type="memory", data={}))
    stores.append(dcc.Store(id=ids.STORE_PENDING, storage_type="memory"))
    return html.Div(className="app-root", children=[
        *stores, control_column(st, options), main_area()])
