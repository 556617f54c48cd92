"""The left column: selectors, click sliders and their readouts, direct-mode inputs, the baseline
buttons and the vehicle panel, and the callbacks that change the session.

A slider move is assembled into the session in the browser (a clientside callback: no request);
the server validates it once, when a view or the summary reads it. Every other control goes
through one server callback that applies a core ``Setup`` operation (:mod:`session`) chosen from
a table by the control that changed, and sets the controls that follow from it.
"""

from __future__ import annotations

from dash import ALL, Input, Output, State, ctx, dcc, html, no_update, set_props
from dash.exceptions import PreventUpdate

import dampviz as dv
from dampviz.errors import DampvizError
from dampviz.units import KMH_PER_MPH, MM_PER_IN

from . import newvehicle
from . import files, ids, messages, panelunits, persistence, proposal, services
from .reactions import client_state, clientside
from .panelunits import VEHICLE_PANEL_FIELDS, VEHICLE_PANEL_NULLABLE, VEHICLE_PANEL_SCALE
from . import session as sess
from .session import SLOTS
from .style import SLOT_DASH_NAMES, upload_box
from .histchoices import zone_fields

AXLE_SLIDERS = ids.AXLE_SLIDERS
CORNER_SLIDERS = ids.CORNER_SLIDERS
DIRECT_INPUTS = {"type": ids.DIRECT, "axle": ALL, "param": ALL}
VEHICLE_INPUTS = {"type": ids.VEH, "field": ALL}



def vehicle_edits(s) -> list:
    """The vehicle-panel fields whose value differs from the selected vehicle file:
    ``[(label, file value, current value, unit)]`` in display units ([] if the file is gone)."""
    try:
        ref = files.load_vehicle(s["vehicle_key"]).to_dict()
    except (DampvizError, KeyError, OSError):
        return []
    out = []
    for name, label, unit, _ in VEHICLE_PANEL_FIELDS:
        a, b = vehicle_display_value(ref, name), vehicle_display_value(s["clicks"]["vehicle"], name)
        if a != b:
            out.append((label, a, b, unit))
    return out


def vehicle_display_value(vdict: dict, field: str):
    v = vdict.get(field)
    if v is None:
        return None
    return round(float(v) * VEHICLE_PANEL_SCALE[field], 6)



def marks(lo, hi):
    span = max(hi - lo, 1)
    step = 1 if span <= 12 else (2 if span <= 24 else 5)
    marks = {str(i): str(i) for i in range(lo, hi + 1, step)}
    marks[str(hi)] = str(hi)
    return marks


def vehicle_note(s, units="si"):
    """Line under the vehicle selector naming what the vehicle panel changed from the file
    ("" when nothing), so the selector's file name is never taken for the vehicle in use; in
    the fields' units (``units``)."""
    edits = vehicle_edits(s)
    if not edits:
        return ""
    if units == "imperial":
        field = {lab: f for f, lab, _u, _s in VEHICLE_PANEL_FIELDS}
        edits = [(lab, *panelunits.to_fields([{"type": ids.VEH, "field": field[lab]}] * 2,
                                             [a, b], units),
                  panelunits.vehicle_label(field[lab], units).rsplit("[", 1)[1].rstrip("]"))
                 for lab, a, b, _u in edits]
    return "edited in the vehicle panel: " + "; ".join(
        f"{label} {a:g} → {b:g}{'' if unit == '-' else ' ' + unit}"
        if a is not None and b is not None else
        f"{label} {'none' if a is None else f'{a:g}'} → {'none' if b is None else f'{b:g}'}"
        f"{'' if unit == '-' else ' ' + unit}" for label, a, b, unit in edits)



EQ_SOURCE_OPTIONS = [
    {"label": "car's own motion", "value": "motion"},
    {"label": "Gaussian, RMS per axle", "value": "gaussian"},
    {"label": "self-consistent on the road", "value": "self-consistent"}]
SPEED_NOTE = ("speed not used: this road is given as a temporal PSD (Tamboli), already per "
              "second; the speed enters only the ISO 8608 roads")


def road_speed_note(road):
    """Why the speed field is disabled ("" where the speed applies)."""
    return SPEED_NOTE if road in sess.SPEED_FREE_ROADS else ""


def atypical_children(car):
    """(flag on the vehicle panel's summary line, note inside the panel) of the inputs far from
    typical for the class (``Vehicle.atypical_inputs``); the values themselves are kept."""
    items = car.atypical_inputs()
    if not items:
        return "", ""
    labels = {f: (lab, unit, scale) for f, lab, unit, scale in VEHICLE_PANEL_FIELDS}
    lines = []
    for a in items:
        lab, unit, scale = labels.get(a.field, (a.field, a.unit, 1.0))
        lo, hi = a.typical
        lines.append(html.Li(
            f"{lab}: {a.value * scale:g} {unit} (typical {lo * scale:.0f}–{hi * scale:.0f} "
            f"{unit}). {a.note}" if lo is not None and hi is not None else f"{lab}: {a.note}"))
    n = len(items)
    return (f" · {n} input{'s' if n > 1 else ''} far from typical",
            [html.Div("Far from typical for the class (kept as given; the thesis' values are "
                      "the defaults):", className="atypical-head"), html.Ul(lines)])


def labelled_slider(slider_id, readout_id, label, lo, hi, value, unit="clicks", axle="front",
                    disabled=False):
    """A click slider with its unit in the label and a live readout line below it."""
    who = slider_id.get("corner") if isinstance(slider_id, dict) else None
    thumb = f"{who or axle.capitalize()} {label}, clicks from closed"   # read by assets/a11y.js
    return html.Div(className=f"slider-row {axle}", **{"data-thumb-label": thumb}, children=[
        html.Div(className="slider-label", children=[html.Span(f"{label} [{unit}]"),
                                                      html.Span(className="slider-hint",
                                                                children="0 = hardest")]),
        dcc.Slider(id=slider_id, min=lo, max=hi, step=1, value=value, marks=marks(lo, hi),
                   allow_direct_input=False, updatemode="mouseup", disabled=disabled,
                   className="click-slider"),
        html.Div(id=readout_id, className="slider-readout", children="…"),
    ])


def _select(label, select_id, options, value, upload_id=None, upload_label="upload"):
    row = [html.Label(label, className="sel-label"),
           dcc.Dropdown(id=select_id, options=options, value=value, clearable=False,
                        className="sel-dropdown")]
    if upload_id is not None:
        row.append(upload_box(upload_id, upload_label))
    return html.Div(className="sel-row", children=row)


def _axle_panel(axle, clicks, ranges):
    rows = []
    for adj in dv.ADJUSTERS:
        lo, hi = ranges[axle][adj]
        corner = dv.AXLE_CORNERS[axle][0]
        rows.append(labelled_slider(ids.click_axle(axle, adj), ids.readout_axle(axle, adj),
                                    dv.ADJUSTER_LABELS[adj], lo, hi, clicks[corner][adj],
                                    axle=axle))
    return html.Div(className=f"axle-card {axle}", children=[
        html.Div(className="axle-title", children=f"{axle.capitalize()} axle (L = R)"),
        *rows])


def corner_cards(clicks, ranges):
    """The four corner cards (4 click sliders each) of the per-corner mode."""
    cards = []
    for corner in dv.CORNERS:
        axle = dv.AXLE_OF[corner]
        rows = [labelled_slider(ids.click_corner(corner, adj), ids.readout_corner(corner, adj),
                                dv.ADJUSTER_LABELS[adj], *ranges[axle][adj],
                                clicks[corner][adj], axle=axle)
                for adj in dv.ADJUSTERS]
        cards.append(html.Div(className=f"axle-card corner {axle}", children=[
            html.Div(className="axle-title", children=corner), *rows]))
    return cards


def _corner_panel(clicks, ranges, per_corner):
    """The per-corner grid. Its cards exist only while per-corner mode is on: ~100 components
    that the Dash renderer would otherwise walk, hidden, on every store update of a move."""
    return html.Div(id=ids.PANEL_CORNERS, className="corner-grid",
                    style=panel_styles("clicks", per_corner)[2],
                    children=corner_cards(clicks, ranges) if per_corner else [])


def direct_rows(s, units="si"):
    """The direct-mode rows of session ``s`` (a head, then one row per damper parameter: its
    label and a front and a rear field), written in ``units``. They exist only in direct mode:
    ~30 components that the Dash renderer would otherwise walk, hidden, on every store update
    of a slider move."""
    rows = [html.Div(className="direct-head", children=[
        html.Span(""), html.Span("front"), html.Span("rear")])]
    shown = sess.direct_display(s)
    for p in sess.DAMPER_PARAMS:
        cells = [html.Span(panelunits.direct_label(p, units), className="direct-label",
                           id={"type": panelunits.DIRECT_LABEL, "param": p})]
        for axle in dv.AXLES:
            field = ids.direct_input(axle, p)
            cells.append(dcc.Input(id=field, type="number", debounce=True, min=0,
                                   value=panelunits.to_fields([field], [shown[axle][p]],
                                                              units)[0],
                                   className=f"num-input {axle}"))
        rows.append(html.Div(className="direct-row", children=cells))
    return rows


def _direct_panel(s):
    return html.Div(id=ids.PANEL_DIRECT, style=panel_styles(s["mode"], False)[0],
                    className="direct-panel", children=[
                        dcc.RadioItems(id=ids.RADIO_DIRECT_AT, value=s["direct_at"],
                                       inline=True, className="radio",
                                       options=[{"label": "values at the damper", "value": "damper"},
                                                {"label": "values at the wheel", "value": "wheel"}]),
                        html.Div(id=ids.DIRECT_ROWS, children=direct_rows(s)
                                 if s["mode"] == "direct" else []),
                        html.Div(className="hint", children="Equal LS and HS coefficients give a "
                                 "linear damper (the thesis' linear studies).")])


def vehicle_rows(vehicle, units="si"):
    """The vehicle panel's rows (label with its unit, field) of vehicle dict ``vehicle``,
    written in ``units``. They exist only while the panel is open (:func:`vehicle_grid`): ~60
    components the renderer would otherwise walk, folded away, on every store update."""
    rows = []
    for name, label, _unit, _scale in VEHICLE_PANEL_FIELDS:
        field = ids.vehicle_input(name)
        rows.append(html.Div(className="veh-row", children=[
            html.Span(panelunits.vehicle_label(name, units), className="veh-label",
                      id={"type": panelunits.VEH_LABEL, "field": name}),
            dcc.Input(id=field, type="number", debounce=True,
                      value=panelunits.to_fields(
                          [field], [vehicle_display_value(vehicle, name)], units)[0],
                      className="num-input")]))
    return rows


def vehicle_grid(is_open, s, units, shown=None, vehicle_changed=False):
    """The vehicle panel's fields: the session's vehicle in the fields' units while the panel
    is open (``is_open``, written by assets/lazygraph.js on the panel's toggle), none while it
    is folded.

    ``vehicle_changed``: called because the session's vehicle changed (the controls' callback
    writes the panel's "far from typical" flag then), with ``shown`` {field: value} what the
    fields show. A grid that shows that vehicle is left alone (no_update: an edit does not
    rebuild the fields under the engineer's cursor); one that does not (filled from the
    session of before a restore that was still on its way) is written again."""
    if not is_open:
        return no_update if vehicle_changed else []
    sess.setups_of(s)
    vehicle, units = s["clicks"]["vehicle"], units or "si"
    if vehicle_changed and shown and _shows(shown, vehicle, units):
        return no_update
    return vehicle_rows(vehicle, units)


def _shows(shown, vehicle, units):
    """Whether the fields' values ``shown`` {field: value} are vehicle ``vehicle`` in
    ``units``."""
    fields = [f for f, *_ in VEHICLE_PANEL_FIELDS]
    if set(shown) != set(fields):
        return False
    wanted = panelunits.to_fields([ids.vehicle_input(f) for f in fields],
                                  [vehicle_display_value(vehicle, f) for f in fields], units)
    for value, want in zip((shown[f] for f in fields), wanted):
        if (value is None) != (want is None):
            return False
        if want is not None and (not isinstance(value, (int, float)) or isinstance(value, bool)
                                 or abs(value - want) > 1e-9 * max(1.0, abs(want))):
            return False
    return True


def _vehicle_panel(vehicle):
    flag, note = atypical_children(dv.Vehicle.from_dict(vehicle))
    return html.Details(id=ids.DETAILS_VEHICLE, className="vehicle-panel",
                        **{"data-open-store": ids.STORE_VEHICLE_OPEN}, children=[
        html.Summary(["Vehicle: springs, bars, tyres, masses, MR, heights, inertia",
                      html.Span(id=ids.VEHICLE_ATYPICAL_FLAG, className="atypical-flag",
                                children=flag)]),
        html.Div(id=ids.VEHICLE_ATYPICAL, className="atypical-note", children=note),
        html.Div(id=ids.VEHICLE_GRID, className="veh-grid", children=[]),
        html.Div(className="hint", children="Values apply on Enter or when the field loses focus. "
                 "Rates are at the wheel; an empty bump-stop gap is none."),
        *newvehicle.layout()])


def layout(s, opts):
    """The left column of a fresh session ``s`` with options ``opts``."""
    options = files.options()
    clicks, ranges = sess.clicks_of(s), sess.ranges_of(s)
    return html.Div(id="control-column", className="control-column", children=[
        html.Div(className="brand", children=[html.Span("dampviz", className="brand-name"),
                                              html.Span("V8 Supercar damper tuning",
                                                        className="brand-sub")]),
        persistence.bar(),
        _select("Vehicle", ids.SELECT_VEHICLE, options["vehicles"], s["vehicle_key"],
                ids.UPLOAD_VEHICLE, "upload JSON"),
        html.Div(id=ids.VEHICLE_NOTE, className="vehicle-note"),
        _select("Damper front", ids.SELECT_MODEL_FRONT, options["models"],
                s["model_keys"]["front"], ids.UPLOAD_MODEL_FRONT, "upload CSV"),
        _select("Damper rear", ids.SELECT_MODEL_REAR, options["models"],
                s["model_keys"]["rear"], ids.UPLOAD_MODEL_REAR, "upload CSV"),
        html.Div(className="sel-row", children=[
            html.Label("Road PSD", className="sel-label"),
            dcc.Dropdown(id=ids.SELECT_ROAD, options=sess.ROAD_OPTIONS, value=opts["road"],
                         clearable=False, className="sel-dropdown"),
            dcc.Input(id=ids.INPUT_ROAD_SPEED, type="number", value=opts["road_speed_kmh"],
                      min=1, max=400, debounce=True, className="num-input small",
                      disabled=opts["road"] in sess.SPEED_FREE_ROADS),
            html.Span("km/h", className="unit", id=ids.ROAD_SPEED_UNIT,
                      title="car speed: converts the ISO 8608 spatial PSDs to time; the Tamboli "
                            "roads are already temporal, and both wheels see the same input "
                            "as in the thesis")]),
        html.Div(id=ids.ROAD_SPEED_NOTE, className="hint road-speed-note",
                 children=road_speed_note(opts["road"])),
        html.Div(className="sel-row", children=[
            html.Label("", className="sel-label"),
            html.Button("Thesis (Appendix B)", id=ids.BUTTON_THESIS_PRESET, className="btn",
                        title="the Appendix B.3/B.4 script's road, g = 9.18 and the thesis R "
                              "method in one click: the section 4.3 iteration then gives "
                              "Table 4-2")]),
        html.Div(className="sel-row", children=[
            html.Label("R method", className="sel-label"),
            dcc.RadioItems(id=ids.RADIO_R_METHOD, value=opts["r_method"], inline=True,
                           className="radio",
                           options=[{"label": "thesis", "value": "thesis"},
                                    {"label": "spectral", "value": "spectral"}])]),
        html.Div(className="sel-row", children=[
            html.Label("g [m/s²]", className="sel-label"),
            dcc.RadioItems(id=ids.RADIO_G, value=opts["g"], inline=True, className="radio",
                           options=[{"label": "9.81", "value": 9.81},
                                    {"label": "9.18 (App. B script, Table 4-2)",
                                     "value": 9.18}])]),
        html.Div(className="sel-row", children=[
            html.Label("Eq. linear", className="sel-label"),
            dcc.RadioItems(id=ids.RADIO_EQ_SOURCE, value=opts["eq_source"], inline=True,
                           className="radio", options=EQ_SOURCE_OPTIONS)]),
        html.Div(className="sel-row", children=[
            html.Label("", className="sel-label"),
            dcc.Input(id=ids.INPUT_V_RMS, type="number", value=opts["v_rms_front_mm_s"], min=1,
                      max=1000, debounce=True, className="num-input small front rms",
                      disabled=opts["eq_source"] != "gaussian"),
            dcc.Input(id=ids.INPUT_V_RMS_REAR, type="number", value=opts["v_rms_rear_mm_s"],
                      min=1, max=1000, debounce=True, className="num-input small rear rms",
                      disabled=opts["eq_source"] != "gaussian"),
            html.Span("mm/s RMS, F / R", className="unit", id=ids.V_RMS_UNIT,
                      title="RMS damper velocity at the damper, front / rear, of the Gaussian "
                            "source (used only when “Gaussian, RMS per axle” is chosen)")]),
        html.Hr(),
        html.Div(className="mode-row", children=[
            dcc.RadioItems(id=ids.RADIO_MODE, value=s["mode"], inline=True, className="radio",
                           options=[{"label": "clicks", "value": "clicks"},
                                    {"label": "direct N·s/m", "value": "direct"}]),
            dcc.Checklist(id=ids.CHECK_PER_CORNER, value=["on"] if s["per_corner"] else [],
                          inline=True, className="radio",
                          options=[{"label": "per corner", "value": "on"}])]),
        html.Div(id=ids.PANEL_CLICKS, style=panel_styles(s["mode"], s["per_corner"])[1], children=[
            html.Div(id=ids.PANEL_AXLES, children=[_axle_panel("front", clicks, ranges),
                                                   _axle_panel("rear", clicks, ranges)]),
            _corner_panel(clicks, ranges, s["per_corner"])]),
        _direct_panel(s),
        html.Div(className="button-row", children=[
            html.Button("Pin as baseline", id=ids.BUTTON_PIN, className="btn",
                        title="pin the setup on screen as the reference baseline (the slot "
                              "chosen under “compare with”); the other slots are kept"),
            html.Button("Clear baselines", id=ids.BUTTON_CLEAR_PIN, className="btn",
                        title="clear all three baseline slots"),
            html.Button("Reset", id=ids.BUTTON_RESET, className="btn",
                        title="return to the damper models' default clicks"),
            _pin_row()]),
        html.Div(id=ids.BASELINE_LABEL, className="baseline-label", children="no baseline pinned"),
        _vehicle_panel(s["clicks"]["vehicle"]),
        dcc.Store(id=ids.STORE_PANEL_FIELD_UNITS, data="si"),
        dcc.Store(id=ids.STORE_VEHICLE_OPEN, data=False),
    ])



def _pin_row():
    """Baseline slots A, B, C: pin the setup on screen into one, clear one, and choose the one
    the summary strip compares against. Every view draws every pinned slot (its dash style
    named in the legend)."""
    slots = []
    for slot in SLOTS:
        slots.append(html.Span(className="pin-slot", children=[
            html.Button(f"pin {slot}", id=ids.pin_slot(slot), className="btn small",
                        title=f"pin the setup on screen as baseline {slot} (drawn "
                              f"{SLOT_DASH_NAMES[slot]} on every view)"),
            html.Button("×", id=ids.unpin_slot(slot), className="btn small unpin",
                        title=f"clear baseline {slot}", **{"aria-label": f"clear baseline {slot}"})]))
    return html.Div(className="pin-row", children=[
        *slots,
        html.Span("compare with", className="unit",
                  title="the baseline the summary strip's changes are measured against"),
        dcc.RadioItems(id=ids.RADIO_BASELINE_REF, value="A", inline=True, className="radio",
                       options=[{"label": s, "value": s} for s in SLOTS])])


def panel_styles(mode, per_corner):
    """Styles of the direct panel, the click panel and the per-corner grid."""
    direct = mode == "direct"
    return ({"display": "block" if direct else "none"}, {"display": "none" if direct else "block"},
            {"display": "grid" if per_corner else "none"})


# ------------------------------------------------------------------------------------------------
# callbacks
# ------------------------------------------------------------------------------------------------
def register(app, reactions):
    """The slider, option and baseline reactions and callbacks (their functions are in
    assets/dampviz.js; the constants they read are given here), and the session's server
    callback."""
    reactions.const("AXLE_OF", dict(dv.AXLE_OF))
    reactions.const("ADJUSTERS", list(dv.ADJUSTERS))
    reactions.const("SLOTS", list(SLOTS))
    reactions.const("SLOT_DASH_NAMES", dict(SLOT_DASH_NAMES))
    reactions.const("MM_PER_IN", MM_PER_IN)
    reactions.const("KMH_PER_MPH", KMH_PER_MPH)
    reactions.const("THESIS_PRESET", {k: sess.THESIS_PRESET[k] for k in ("road", "g", "r_method")})
    reactions.const("SPEED_FREE_ROADS", sorted(sess.SPEED_FREE_ROADS))
    reactions.const("SPEED_NOTE", SPEED_NOTE)
    reactions.const("OPTION_FIELDS", {"vf": ids.INPUT_V_RMS, "vr": ids.INPUT_V_RMS_REAR,
                                      "sp": ids.INPUT_ROAD_SPEED})
    reactions.const("PIN_IDS", {k: getattr(ids, k) for k in ("BUTTON_PIN", "BUTTON_CLEAR_PIN",
                                                             "UNPIN_SLOT")})
    panelunits.register(app, reactions)
    # first of the browser's reactions (reactions.py): a slider move is answered by the answer
    # callback (framework.py), the slider's only callback, which moves the session on the
    # server (session.sliders_move) and writes it into the relay; the relay hands it on once
    # the page has painted, and this reaction puts it and the move into their stores, from
    # where they reach the view gates, persistence and the stale notes in the same clientside
    # call. (The axle sliders are hidden while per corner is on and shown again from the
    # session as it turns off; the corner sliders exist only while it is on.)
    # A relayed session that the shown sliders contradict comes from an answer that landed
    # after a newer one (the renderer applies a superseded request of the answer callback when
    # its pattern outputs make it prune and re-add the callback): it is not written, and with
    # no answer in flight the open view is kicked, whose answer takes the sliders' clicks.
    reactions.const("KICK_ID", ids.KICK)
    reactions.react(
        clientside("moved"), [Output(ids.STORE_SETUP, "data", allow_duplicate=True),
                              Output(ids.STORE_LAST_MOVE, "data")],
        [Input(ids.RELAY_MOVE, "data")],
        [State(AXLE_SLIDERS, "value"), State(CORNER_SLIDERS, "value"),
         State(ids.TABS, "value")], initial=False)
    # the option controls, gathered into the options store (validated on the server when read)
    app.clientside_callback(
        clientside("options"), Output(ids.STORE_OPTIONS, "data"),
        Input(ids.SELECT_ROAD, "value"), Input(ids.INPUT_ROAD_SPEED, "value"),
        Input(ids.RADIO_R_METHOD, "value"), Input(ids.RADIO_G, "value"),
        Input(ids.INPUT_V_RMS, "value"), Input(ids.INPUT_V_RMS_REAR, "value"),
        Input(ids.RADIO_EQ_SOURCE, "value"), Input(ids.HIST_SOURCE, "value"),
        Input(ids.STORE_LOG_KEY, "data"), Input(ids.HIST_PICK, "value"),
        Input(ids.INPUT_REAR_TARGET_BUMP, "value"), Input(ids.INPUT_REAR_TARGET_REBOUND, "value"),
        State(ids.STORE_OPTIONS, "data"), State(ids.STORE_HIST_FIELD_UNITS, "data"),
        State(ids.STORE_FIELD_SI, "data"), client_state(), prevent_initial_call=True)
    # the thesis preset: three controls in one click (the options store then follows once)
    app.clientside_callback(
        clientside("thesisPreset"), Output(ids.SELECT_ROAD, "value", allow_duplicate=True),
        Output(ids.RADIO_G, "value", allow_duplicate=True),
        Output(ids.RADIO_R_METHOD, "value", allow_duplicate=True),
        Input(ids.BUTTON_THESIS_PRESET, "n_clicks"), client_state(), prevent_initial_call=True)
    # display only: the speed field off (with the reason) for temporal roads, the typed RMS
    # fields off unless the Gaussian source is chosen
    app.clientside_callback(
        clientside("roadSpeed"), Output(ids.INPUT_ROAD_SPEED, "disabled"),
        Output(ids.ROAD_SPEED_NOTE, "children"), Input(ids.SELECT_ROAD, "value"),
        client_state(), prevent_initial_call=True)
    app.clientside_callback(
        clientside("rmsFields"), Output(ids.INPUT_V_RMS, "disabled"),
        Output(ids.INPUT_V_RMS_REAR, "disabled"), Input(ids.RADIO_EQ_SOURCE, "value"),
        prevent_initial_call=True)
    # the baseline slots (reactions: the pins, the reference and the label reach the view
    # gates in the same clientside call). "Pin as baseline" fills the reference slot; "pin B"
    # fills B.
    reactions.react(
        clientside("pins"), [Output(ids.STORE_BASELINES, "data")],
        [Input(ids.BUTTON_PIN, "n_clicks"), Input(ids.BUTTON_CLEAR_PIN, "n_clicks"),
         Input({"type": ids.PIN_SLOT, "slot": ALL}, "n_clicks"),
         Input({"type": ids.UNPIN_SLOT, "slot": ALL}, "n_clicks")],
        [State(ids.STORE_SETUP, "data"), State(ids.STORE_BASELINES, "data"),
         State(ids.RADIO_BASELINE_REF, "value")], initial=False)
    # the reference baseline (the strip's and the exports' "baseline") and every slot's label
    reactions.react(
        clientside("pinsShow"), [Output(ids.STORE_BASELINE, "data"),
                                 Output(ids.BASELINE_LABEL, "children")],
        [Input(ids.STORE_BASELINES, "data"), Input(ids.RADIO_BASELINE_REF, "value")],
        initial=False)

    @app.callback(output=CONTROL_OUTPUTS, inputs=CONTROL_INPUTS, prevent_initial_call=True)
    def update_session(**kw):
        return change_session(kw)

    @app.callback(Output(ids.VEHICLE_GRID, "children"), Input(ids.STORE_VEHICLE_OPEN, "data"),
                  Input(ids.VEHICLE_ATYPICAL_FLAG, "children"), State(ids.STORE_SETUP, "data"),
                  State(ids.STORE_PANEL_FIELD_UNITS, "data"), State(VEHICLE_INPUTS, "value"),
                  State(VEHICLE_INPUTS, "id"), prevent_initial_call=True)
    def fill_vehicle_grid(is_open, _flag, s, units, values, field_ids):
        shown = {i.get("field"): v for i, v in zip(field_ids or [], values or [])
                 if isinstance(i, dict)}
        return vehicle_grid(is_open, s, units, shown,
                            vehicle_changed=ctx.triggered_id == ids.VEHICLE_ATYPICAL_FLAG)


CONTROL_INPUTS = dict(
    direct=Input(DIRECT_INPUTS, "value"), vehicle_fields=Input(VEHICLE_INPUTS, "value"),
    mode=Input(ids.RADIO_MODE, "value"), per_corner=Input(ids.CHECK_PER_CORNER, "value"),
    direct_at=Input(ids.RADIO_DIRECT_AT, "value"), reset=Input(ids.BUTTON_RESET, "n_clicks"),
    model_front=Input(ids.SELECT_MODEL_FRONT, "value"),
    model_rear=Input(ids.SELECT_MODEL_REAR, "value"), vehicle=Input(ids.SELECT_VEHICLE, "value"),
    pending=Input(ids.STORE_PENDING, "data"), s=State(ids.STORE_SETUP, "data"),
    zone_front=State(ids.HIST_ZONE_FRONT, "value"), zone_rear=State(ids.HIST_ZONE_REAR, "value"),
    field_units=State(ids.STORE_HIST_FIELD_UNITS, "data"),
    units=Input(ids.RADIO_UNITS, "value"), panel_units=State(ids.STORE_PANEL_FIELD_UNITS, "data"),
    field_si=State(ids.STORE_FIELD_SI, "data"))
CONTROL_OUTPUTS = dict(
    session=Output(ids.STORE_SETUP, "data", allow_duplicate=True),
    axle_value=Output(AXLE_SLIDERS, "value", allow_duplicate=True),
    axle_min=Output(AXLE_SLIDERS, "min"), axle_max=Output(AXLE_SLIDERS, "max"),
    axle_marks=Output(AXLE_SLIDERS, "marks"),
    corner_value=Output(CORNER_SLIDERS, "value", allow_duplicate=True),
    corner_min=Output(CORNER_SLIDERS, "min"), corner_max=Output(CORNER_SLIDERS, "max"),
    corner_marks=Output(CORNER_SLIDERS, "marks"),
    direct=Output(DIRECT_INPUTS, "value"), vehicle_fields=Output(VEHICLE_INPUTS, "value"),
    mode=Output(ids.RADIO_MODE, "value"), per_corner=Output(ids.CHECK_PER_CORNER, "value"),
    model_front=Output(ids.SELECT_MODEL_FRONT, "value"),
    model_rear=Output(ids.SELECT_MODEL_REAR, "value"), vehicle=Output(ids.SELECT_VEHICLE, "value"),
    direct_at=Output(ids.RADIO_DIRECT_AT, "value"),
    panel_direct=Output(ids.PANEL_DIRECT, "style"), panel_clicks=Output(ids.PANEL_CLICKS, "style"),
    panel_corners=Output(ids.PANEL_CORNERS, "style"),
    corner_cards=Output(ids.PANEL_CORNERS, "children"),
    direct_rows=Output(ids.DIRECT_ROWS, "children"),
    vehicle_note=Output(ids.VEHICLE_NOTE, "children"),
    atypical_flag=Output(ids.VEHICLE_ATYPICAL_FLAG, "children"),
    atypical=Output(ids.VEHICLE_ATYPICAL, "children"),
    zone_front=Output(ids.HIST_ZONE_FRONT, "value"), zone_rear=Output(ids.HIST_ZONE_REAR, "value"),
    panel_units=Output(ids.STORE_PANEL_FIELD_UNITS, "data", allow_duplicate=True))
EVERYTHING = frozenset(("sliders", "direct", "vehicle", "selectors"))


def _same(value, current):
    if value == current:
        raise PreventUpdate                          # the control shows what the session holds
    return value


def _vehicle_field(s, trig, shown):
    field = trig.get("field")
    if field not in VEHICLE_PANEL_SCALE:
        raise DampvizError(f"unknown vehicle panel field {field!r}")
    if shown is None and field in VEHICLE_PANEL_NULLABLE:      # emptied: not known
        return sess.set_vehicle(s, services.setup_of(s).vehicle.replace(**{field: None}))
    return sess.set_vehicle_field(s, field, sess.number(shown, field) / VEHICLE_PANEL_SCALE[field])


def _pending(s, pending):
    if not isinstance(pending, dict) or "session" not in pending or proposal.is_waiting(pending):
        raise PreventUpdate                          # a proposal waits for its "Apply"
    sess.setups_of(pending["session"])               # it came back from the browser: check it
    return pending["session"]


# control -> (session, trigger id, value) -> (new session, what the other controls must show)
HANDLERS = {
    ids.DIRECT: lambda s, t, v: (sess.set_direct_value(s, t.get("axle"), t.get("param"), v),
                                 set()),
    ids.VEH: lambda s, t, v: (_vehicle_field(s, t, v), set()),
    ids.RADIO_MODE: lambda s, t, v: (sess.set_mode(s, _same(v, s["mode"])), set()),
    # per corner off: the axle sliders (hidden while it was on) show the session again
    ids.CHECK_PER_CORNER: lambda s, t, v: (sess.set_per_corner(s, "on" in (v or [])),
                                           set() if "on" in (v or []) else {"axle_sliders"}),
    ids.RADIO_DIRECT_AT: lambda s, t, v: (sess.set_direct_at(s, _same(v, s["direct_at"])),
                                          {"direct"}),
    ids.BUTTON_RESET: lambda s, t, v: (sess.reset(s), {"sliders", "direct"}),
    ids.SELECT_MODEL_FRONT: lambda s, t, v: (
        sess.set_model(s, "front", _same(v, s["model_keys"]["front"])), {"sliders"}),
    ids.SELECT_MODEL_REAR: lambda s, t, v: (
        sess.set_model(s, "rear", _same(v, s["model_keys"]["rear"])), {"sliders"}),
    ids.SELECT_VEHICLE: lambda s, t, v: (
        sess.set_vehicle(s, files.load_vehicle(_same(v, s["vehicle_key"])), v), {"vehicle"}),
    ids.STORE_PENDING: lambda s, t, v: (_pending(s, v), EVERYTHING),
    # the units switch: the session is unchanged, its fields are written in the new units
    ids.RADIO_UNITS: lambda s, t, v: (s, {"direct", "vehicle"}),
}


def _trigger():
    """(id, value) of what triggered: the units switch only when nothing else did (a restore
    sets it together with the pending session)."""
    trig, value = ctx.triggered_id, ctx.triggered[0]["value"]
    if trig == ids.RADIO_UNITS and len(ctx.triggered) > 1:
        for t, (prop, cid) in zip(ctx.triggered, ctx.triggered_prop_ids.items()):
            if cid != ids.RADIO_UNITS:
                return cid, t["value"]
    return trig, value


def change_session(kw):
    """The one server callback of the left column (``kw``: :data:`CONTROL_INPUTS` by name)."""
    trig, value = _trigger()
    handler = HANDLERS.get(trig.get("type") if isinstance(trig, dict) else trig)
    if handler is None:
        raise PreventUpdate
    s = kw["s"]
    sess.setups_of(s)
    # a typed direct / vehicle value comes in the units the fields show (panelunits)
    new, sync = handler(s, trig, panelunits.from_field(trig, value, kw.get("panel_units")))
    out = {k: [no_update] * len(g) if isinstance(g, list) else no_update
           for k, g in ctx.outputs_grouping.items()}
    out["session"] = new if new is not s else no_update      # a units flip keeps the session
    _sync_controls(out, new, s, sync)
    if "direct" in sync or "vehicle" in sync:        # written in the switch's units
        units = kw.get("units") or "si"
        if units != (kw.get("panel_units") or "si"):  # every field moves to the new units
            out["vehicle_fields"] = [vehicle_display_value(new["clicks"]["vehicle"], i["field"])
                                     for i in _ids("vehicle_fields")]
        for name in ("direct", "vehicle_fields"):
            if isinstance(out[name], list):
                out[name] = panelunits.to_fields(_ids(name), out[name], units)
        out["panel_units"] = units
    out["panel_direct"], out["panel_clicks"], out["panel_corners"] = panel_styles(
        new["mode"], new["per_corner"])
    if new["mode"] != s["mode"]:                     # the rows exist in direct mode only
        shown = out["panel_units"] if isinstance(out["panel_units"], str) else \
            kw.get("panel_units") or "si"
        out["direct_rows"] = direct_rows(new, shown) if new["mode"] == "direct" else []
    if new["per_corner"] != s["per_corner"] or sync == EVERYTHING:
        out["corner_cards"] = (corner_cards(sess.clicks_of(new), sess.ranges_of(new))
                               if new["per_corner"] else [])
    out["vehicle_note"] = vehicle_note(new, kw.get("units") or "si")
    if new["clicks"]["vehicle"] != s["clicks"]["vehicle"]:
        out["atypical_flag"], out["atypical"] = atypical_children(services.setup_of(new).vehicle)
    if new["clicks"]["vehicle"] != s["clicks"]["vehicle"]:
        memo = dict(kw.get("field_si") or {}) if isinstance(kw.get("field_si"), dict) else {}
        before = dict(memo)                         # written rounded, the exact mm/s kept
        out["zone_front"], out["zone_rear"] = zone_fields(
            services.setup_of(s).vehicle, services.setup_of(new).vehicle, kw["zone_front"],
            kw["zone_rear"], kw.get("field_units"), memo=memo)
        if memo != before:
            set_props(ids.STORE_FIELD_SI, {"data": memo})
    messages.ok()
    return out


def _ids(name):
    return [o["id"] for o in ctx.outputs_grouping[name]]


def _sync_controls(out, new, old, sync):
    """Fill ``out`` with what the controls must show of session ``new`` (``sync`` names the
    groups to rewrite; selectors are set where they differ from ``old``)."""
    if "axle_sliders" in sync:
        clicks = sess.clicks_of(new)
        out["axle_value"] = [clicks[dv.AXLE_CORNERS[i["axle"]][0]][i["adjuster"]]
                             for i in _ids("axle_value")]
    if "sliders" in sync:
        clicks, ranges = sess.clicks_of(new), sess.ranges_of(new)
        for group in ("axle", "corner"):
            slider_ids = _ids(f"{group}_value")
            corner = [i["corner"] if "corner" in i else dv.AXLE_CORNERS[i["axle"]][0]
                      for i in slider_ids]
            rng = [ranges[dv.AXLE_OF[k]][i["adjuster"]] for k, i in zip(corner, slider_ids)]
            out[f"{group}_value"] = [clicks[k][i["adjuster"]] for k, i in zip(corner, slider_ids)]
            out[f"{group}_min"] = [r[0] for r in rng]
            out[f"{group}_max"] = [r[1] for r in rng]
            out[f"{group}_marks"] = [marks(*r) for r in rng]
    if "direct" in sync or "vehicle" in sync:
        shown = sess.direct_display(new)
        out["direct"] = [shown[i["axle"]][i["param"]] for i in _ids("direct")]
    if "vehicle" in sync:
        out["vehicle_fields"] = [vehicle_display_value(new["clicks"]["vehicle"], i["field"])
                                 for i in _ids("vehicle_fields")]
    full = sync == EVERYTHING
    for name, key in (("mode", "mode"), ("direct_at", "direct_at"),
                      ("vehicle", "vehicle_key")):
        if full or new[key] != old[key]:
            out[name] = new[key]
    for axle in dv.AXLES:
        if full or new["model_keys"][axle] != old["model_keys"][axle]:
            out[f"model_{axle}"] = new["model_keys"][axle]
    if full:
        out["per_corner"] = ["on"] if new["per_corner"] else []
