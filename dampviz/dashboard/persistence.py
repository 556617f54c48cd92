"""Sessions that survive a reload, session files, undo/redo, the theme and the per-corner cards.

What the browser does by itself (assets/session.js, clientside callbacks: no request per move):

* every change of the setup, options, baselines, notes, log references (the log shown and the
  one kept for comparison) or view options is written
  into ``store-persist`` (``dcc.Store(storage_type="session")``: per tab, so two tabs are two
  sessions);
* every change of the setup is a step of the undo history (200 steps; ``button-undo``,
  ``button-redo``, Ctrl+Z / Ctrl+Shift+Z outside text fields);
* "New session" empties the tab's storage and reloads the page; the theme (``toggle-theme``)
  is remembered in ``localStorage``.

What the server does, once per page load (only when the tab has a saved state) and once per
session file: :func:`restore` validates the saved state through the core
(:func:`session.restore_plan`), says which uploads the server no longer has and asks for them,
and sets the controls. A session file is read and checked in full, then waits for the one
confirmation step of :mod:`proposal` (:func:`propose_file`; issue 26): the slots pinned now
stay, the file's baselines fill the empty ones, and the engineer chooses the slot (or none)
that keeps the setup on screen (:func:`apply_file`). An undo or redo of click changes is applied in the browser (no request);
one that changes anything else (mode, model, vehicle, direct values) sends one request: the
controls that follow from it are set by :mod:`controls`' server callback, as after an import.
"""

from __future__ import annotations

import datetime as _dt
import functools
import json
import time

from dash import ALL, ClientsideFunction, Input, Output, State, dcc, html, set_props
from dash.exceptions import PreventUpdate

from dampviz.logs import display_name
from dampviz.units import KMH_PER_MPH, MM_PER_IN

from . import background, cache, fieldsi, files, ids, messages, proposal, services
from . import session as sess
from .style import upload_box
from .histchoices import field_mm_s

#: view options kept with the session: control id -> property "value"
VIEW_CONTROLS = (ids.TABS, ids.FRF_DOFS, ids.FRF_XSCALE, ids.RIG_MODE, ids.CURVES_AT,
                 ids.HIST_SOURCE, ids.HIST_PICK, ids.HIST_ZONE,
                 ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR, ids.RADIO_BASELINE_REF, ids.RADIO_UNITS,
                 ids.HIST_COMPARE)
#: analysis options -> the control that shows them (the options store follows the controls)
#: (keys the options do not hold are skipped: the histogram choices the options copy travel
#: with the view options)
OPTION_CONTROLS = {"road": ids.SELECT_ROAD, "road_speed_kmh": ids.INPUT_ROAD_SPEED,
                   "r_method": ids.RADIO_R_METHOD, "g": ids.RADIO_G,
                   "v_rms_mm_s": ids.INPUT_V_RMS, "v_rms_front_mm_s": ids.INPUT_V_RMS,
                   "v_rms_rear_mm_s": getattr(ids, "INPUT_V_RMS_REAR", None),
                   "eq_source": ids.RADIO_EQ_SOURCE}
UNDO_STEPS = 200


def stores():
    """The stores of this module (in the page once)."""
    return [dcc.Store(id=ids.STORE_PERSIST, storage_type="session"),
            dcc.Store(id=ids.STORE_RESTORE), dcc.Store(id=ids.STORE_RESTORED),
            dcc.Store(id=ids.STORE_BOOT, data=1),
            dcc.Store(id=ids.STORE_THEME, storage_type="local")]


def bar():
    """The session bar at the top of the left column."""
    def btn(label, bid, title, **kw):
        return html.Button(label, id=bid, className="btn small", title=title, **kw)
    return html.Div(className="session-bar", children=[
        html.Div(className="session-row", children=[
            btn("New session", ids.BUTTON_NEW_SESSION,
                "start again from the defaults (this tab only; the theme is kept)"),
            btn("Save session", ids.BUTTON_SAVE_SESSION,
                "download the session as a JSON file: setup, baseline, options, notes, view "
                "options and the uploaded files"),
            upload_box(ids.UPLOAD_SESSION, "Open session", "upload-mini"),
            dcc.Download(id=ids.DOWNLOAD_SESSION)]),
        html.Div(className="session-row", children=[
            btn("↶ Undo", ids.BUTTON_UNDO, "undo the last setup change (Ctrl+Z)", disabled=True,
                **{"aria-keyshortcuts": "Control+Z"}),
            btn("↷ Redo", ids.BUTTON_REDO, "redo (Ctrl+Shift+Z)", disabled=True,
                **{"aria-keyshortcuts": "Control+Shift+Z"}),
            btn("Dark theme", ids.TOGGLE_THEME, "switch between the light and the dark theme "
                "(remembered in this browser)", **{"aria-pressed": "false"})]),
        html.Div(className="session-row", children=[
            html.Span("units", className="unit",
                      title="SI (mm/s, N, N·s/m, N/mm) or imperial (in/s, lbf, lbf·s/in, lbf/in) "
                            "on every readout, axis, input field and export"),
            dcc.RadioItems(id=ids.RADIO_UNITS, value="si", inline=True, className="radio",
                           options=[{"label": "SI", "value": "si"},
                                    {"label": "imperial", "value": "imperial"}])]),
        html.Div(id=ids.SESSION_NOTE, className="session-note", role="status")])


# ------------------------------------------------------------------------------------------------
# the server side of a restore
# ------------------------------------------------------------------------------------------------
def zone_view_values(view, field_units="si", memo=None):
    """(the saved view options with the typed v_zone values in the units the page's fields
    show now (``field_units``), the field store with their exact mm/s): the values are saved in
    the units of the saved ``radio-units`` (SI when it is absent); each is written rounded to
    its unit's resolution and its exact value kept in ``memo`` (:func:`fieldsi.write`), so the
    units switch, set with them, converts each field from its exact value."""
    saved = view.get(ids.RADIO_UNITS) or "si"
    out, memo = dict(view), dict(memo) if isinstance(memo, dict) else {}
    for cid in (ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR):
        if cid in out:
            out[cid], memo = fieldsi.write(cid, field_mm_s(out[cid], saved), field_units,
                                           memo, MM_PER_IN)
    return out, memo


def apply_plan(plan, source, field_units="si", field_si=None):
    """Set the controls and stores of a restore plan (:func:`session.restore_plan`) with
    ``set_props``; returns the session note. ``field_units``: the units the histogram's
    velocity fields show now; ``field_si``: the field store (``store-field-si``): every
    velocity or speed field the restore sets shows its value rounded to the unit's resolution
    and keeps the exact value behind it there (:func:`fieldsi.write`), as a units flip does."""
    memo = dict(field_si) if isinstance(field_si, dict) else {}
    uploaded = plan["uploaded"]
    opts = files.options(uploaded)
    set_props(ids.STORE_MODELS, {"data": uploaded})
    set_props(ids.SELECT_VEHICLE, {"options": opts["vehicles"]})
    set_props(ids.SELECT_MODEL_FRONT, {"options": opts["models"]})
    set_props(ids.SELECT_MODEL_REAR, {"options": opts["models"]})
    set_props(ids.STORE_SETUP, {"data": plan["session"]})
    set_props(ids.STORE_PENDING, {"data": {"session": plan["session"], "nonce": time.time()}})
    set_props(ids.STORE_BASELINES, {"data": plan["baselines"]})
    o = plan["options"]
    for key, cid in OPTION_CONTROLS.items():
        if cid is None or key not in o:
            continue
        if key.startswith("v_rms") or key == "road_speed_kmh":   # in the fields' units, rounded
            shown, memo = fieldsi.write(cid, o[key], field_units, memo,
                                        KMH_PER_MPH if key == "road_speed_kmh" else MM_PER_IN)
            set_props(cid, {"value": shown})
        else:
            set_props(cid, {"value": o[key]})
    rt = o["rear_targets"] or (None, None)
    set_props(ids.INPUT_REAR_TARGET_BUMP, {"value": rt[0]})
    set_props(ids.INPUT_REAR_TARGET_REBOUND, {"value": rt[1]})
    set_props(ids.SHEET_NOTES, {"value": plan["notes"]})
    view, memo = zone_view_values(plan["view"], field_units, memo)
    set_props(ids.STORE_FIELD_SI, {"data": memo})
    log, kept = plan["log"], plan.get("log_compare")
    set_props(ids.STORE_LOG_KEY, {"data": None if log is None else log["key"]})
    set_props(ids.STORE_LOG_COMPARE, {"data": None if kept is None else {
        "key": kept["key"], "name": kept["filename"]}})
    set_props(ids.HIST_KEPT_NOTE, {"children": "no log kept" if kept is None else
                                   f"kept: {kept['filename']}"})
    if log is None and view.get(ids.HIST_SOURCE) == "log":
        view[ids.HIST_SOURCE], view[ids.HIST_PICK] = "lap", "all"
    if kept is None and view.get(ids.HIST_COMPARE) == "kept":
        view[ids.HIST_COMPARE] = "none"
    for cid, value in view.items():
        set_props(cid, {"value": value})
    what = "session file" if source == "file" else "this tab's session"
    if plan["missing"]:
        return f"Restored {what}, except: " + "; ".join(plan["missing"]) + "."
    return f"Restored {what}." if source == "file" else ""


def _checked(state, source, filename=None):
    """(checked state, restore plan) of a saved state (from the tab's storage, or a session
    file's bytes). Bad input raises DampvizError; the uploads a refused file brought into the
    cache are removed again."""
    added = []                                      # uploads new to the cache: removed again
    try:                                            # if the session is refused
        if source == "file":
            state = sess.read_session_file(state, filename, VIEW_CONTROLS, added=added)
        else:
            state = sess.check_state(state, VIEW_CONTROLS, what="this tab's saved session")
        plan = sess.restore_plan(state, sess.default_session())
    except BaseException:
        for key in added:
            cache.discard(key)
        raise
    if plan["log"] is not None:
        # parsed once the answer is sent (a 35 MB log takes a second or two): the restore
        # answers in the time of its checks, and the histogram view names a bad log
        background.after_answer(functools.partial(_warm_log, plan["log"]["key"]))
    return state, plan


def restore(state, source, filename=None, field_units="si", field_si=None):
    """Validate and apply a saved state (from the tab's storage, or a session file's bytes)
    at once; returns the session note. Bad input raises DampvizError (nothing is changed).
    The dashboard applies a session *file* only after its confirmation step
    (:func:`propose_file`, :func:`apply_file`); the tab's own state comes back at once."""
    return apply_plan(_checked(state, source, filename)[1], source, field_units, field_si)


def propose_file(raw, filename):
    """``store-pending`` data of a session file waiting for the engineer's "Apply" in the
    confirmation dialog (issue 26: baselines are the engineer's): the file is read and checked
    in full first (bad input raises DampvizError naming the file, nothing is changed), its
    uploads go into the server cache, and the checked state rides with the proposal
    (``"restore"``) so that :func:`apply_file` applies exactly what was shown."""
    state, plan = _checked(raw, "file", filename)
    name = display_name(filename, "session.json")
    out = proposal.proposed(plan["session"], f"session file {name}")
    out["restore"] = {"format": sess.STATE_FORMAT, "version": sess.STATE_VERSION, **state}
    out["missing"], out["options"] = plan["missing"], plan["options"]
    return out


def apply_file(pending, slot, old, pins, models, field_units="si", field_si=None):
    """Apply a confirmed session-file proposal (:func:`propose_file`): the file's setup,
    options, notes, logs and view options; the slots as :func:`proposal.file_pins` says, then
    the setup on screen (``old``) kept in ``slot`` when one was chosen. The uploads listed now stay
    listed beside the file's (the pins kept may use them). Returns the session note."""
    name = pending["confirm"]
    state = sess.check_state(pending["restore"], VIEW_CONTROLS, what=name)
    plan = sess.restore_plan(state, sess.default_session())
    baselines = proposal.file_pins(pins, plan["baselines"])[0]
    if slot in sess.SLOTS:
        baselines = proposal.pin_old(baselines, slot, old, name)
    try:
        mine = sess.uploaded_of(models, "the uploads listed now")
    except ValueError:
        mine = {"vehicles": {}, "models": {}}
    uploaded = sess.keep_recent({kind: {**mine.get(kind, {}), **plan["uploaded"][kind]}
                                 for kind in ("vehicles", "models")})
    note = apply_plan(dict(plan, baselines=baselines, uploaded=uploaded), "file", field_units,
                      field_si)
    set_props(ids.SESSION_NOTE, {"children": note})
    set_props(ids.STORE_RESTORED, {"data": {"ok": True, "source": "file", "t": time.time()}})
    return note


def _warm_log(key):
    try:
        services.load_log(key)
    except Exception:  # noqa: BLE001 - the histogram view reads it again and names the error
        pass


def session_download(state, now=None):
    """dcc.Download data of a session file."""
    now = now or _dt.datetime.now(_dt.timezone.utc)
    doc = sess.session_file(state, VIEW_CONTROLS, now.strftime("%Y-%m-%dT%H:%M:%SZ"))
    return dict(content=json.dumps(doc, indent=1, ensure_ascii=False),
                filename=f"dampviz_session_{now:%Y-%m-%d_%H%M}.json", type="application/json")


def register(app, reactions):
    ns = "dampviz"
    app.clientside_callback(ClientsideFunction(ns, "boot"), Output(ids.STORE_RESTORE, "data"),
                            Input(ids.STORE_BOOT, "data"))
    # one callback saves the tab's state and records the undo history (one per slider move)
    reactions.const("UNITS_ID", ids.RADIO_UNITS)    # the saved view's units (exactFields)
    reactions.react(
        ClientsideFunction(ns, "persistRecord"),
        [Output(ids.STORE_PERSIST, "data"), Output(ids.BUTTON_UNDO, "disabled"),
         Output(ids.BUTTON_REDO, "disabled")],
        [Input(ids.STORE_SETUP, "data"), Input(ids.STORE_OPTIONS, "data"),
         Input(ids.STORE_BASELINE, "data"), Input(ids.STORE_BASELINES, "data"),
         Input(ids.STORE_LOG_KEY, "data"), Input(ids.UPLOAD_LOG, "filename"),
         Input(ids.STORE_MODELS, "data"), Input(ids.SHEET_NOTES, "value"),
         Input(ids.STORE_RESTORED, "data"), Input(ids.STORE_LOG_COMPARE, "data"),
         *[Input(c, "value") for c in VIEW_CONTROLS]],
        # the field store: a typed v_zone that shows a rounded number is saved at its exact
        # value (the persist function reads it before the last state, the record it replaces)
        [State(ids.STORE_FIELD_SI, "data"), State(ids.STORE_PERSIST, "data")])
    axle_sliders = {"type": ids.CLICK, "axle": ALL, "adjuster": ALL}
    corner_sliders = {"type": ids.CLICK, "corner": ALL, "adjuster": ALL}
    app.clientside_callback(
        ClientsideFunction(ns, "step"), Output(ids.STORE_PENDING, "data", allow_duplicate=True),
        Output(ids.BUTTON_UNDO, "disabled", allow_duplicate=True),
        Output(ids.BUTTON_REDO, "disabled", allow_duplicate=True),
        Output(ids.STORE_SETUP, "data", allow_duplicate=True),
        Output(axle_sliders, "value", allow_duplicate=True),
        Output(corner_sliders, "value", allow_duplicate=True),
        Output(ids.STORE_BASELINES, "data", allow_duplicate=True),
        Input(ids.BUTTON_UNDO, "n_clicks"), Input(ids.BUTTON_REDO, "n_clicks"),
        State(axle_sliders, "value"), State(corner_sliders, "value"),
        prevent_initial_call=True)
    app.clientside_callback(ClientsideFunction(ns, "newSession"),
                            Output(ids.STORE_RESTORE, "data", allow_duplicate=True),
                            Input(ids.BUTTON_NEW_SESSION, "n_clicks"), prevent_initial_call=True)
    app.clientside_callback(ClientsideFunction(ns, "toggleTheme"), Output(ids.STORE_THEME, "data"),
                            Input(ids.TOGGLE_THEME, "n_clicks"), State(ids.STORE_THEME, "data"),
                            prevent_initial_call=True)
    app.clientside_callback(ClientsideFunction(ns, "applyTheme"),
                            Output(ids.TOGGLE_THEME, "children"),
                            Output(ids.TOGGLE_THEME, "aria-pressed"),
                            Input(ids.STORE_THEME, "data"))
    app.clientside_callback(ClientsideFunction(ns, "axleCards"), Output(ids.PANEL_AXLES, "style"),
                            Input(ids.CHECK_PER_CORNER, "value"))

    @app.callback(Output(ids.SESSION_NOTE, "children"), Output(ids.STORE_RESTORED, "data"),
                  Input(ids.STORE_RESTORE, "data"), Input(ids.UPLOAD_SESSION, "contents"),
                  State(ids.UPLOAD_SESSION, "filename"),
                  State(ids.STORE_HIST_FIELD_UNITS, "data"), State(ids.STORE_FIELD_SI, "data"),
                  prevent_initial_call=True)
    def restore_session(saved, contents, filename, field_units=None, field_si=None):
        from dash import ctx
        source = "file" if ctx.triggered_id == ids.UPLOAD_SESSION else "tab"
        if (saved if source == "tab" else contents) is None:
            raise PreventUpdate
        if source == "file":                     # emptied: the same file opens again after
            set_props(ids.UPLOAD_SESSION, {"contents": None})   # a Cancel (or a refusal)
        try:
            if source == "file":                 # waits for the confirmation dialog
                pending = propose_file(cache.decode_upload(contents, filename), filename)
                set_props(ids.STORE_PENDING, {"data": pending})
                messages.ok()
                return (f"Read {pending['confirm']}: apply it in the dialog.",
                        {"ok": True, "source": source, "waiting": True, "t": time.time()})
            else:
                note = restore(saved, "tab", field_units=field_units or "si", field_si=field_si)
        except ValueError as err:                    # named in the banner; the state is kept
            messages.handle_error(err)
            return "", {"ok": False, "source": source, "t": time.time()}
        messages.ok()
        return note, {"ok": True, "source": source, "t": time.time()}

    @app.callback(Output(ids.DOWNLOAD_SESSION, "data"),
                  Input(ids.BUTTON_SAVE_SESSION, "n_clicks"), State(ids.STORE_PERSIST, "data"),
                  prevent_initial_call=True)
    def save_session(_n, state):
        if not state:
            raise PreventUpdate
        out = session_download(state)
        messages.ok()
        return out

    # the confirmation dialog's Apply of a session file (proposal.confirm passes those on): the
    # whole saved state, the old setup kept in the slot chosen; an error keeps the dialog open
    @app.callback(Output(ids.PROPOSAL_PANEL, "style", allow_duplicate=True),
                  Input(ids.BUTTON_PROPOSAL_APPLY, "n_clicks"),
                  State(ids.STORE_PENDING, "data"), State(ids.RADIO_PROPOSAL_SLOT, "value"),
                  State(ids.STORE_SETUP, "data"), State(ids.STORE_BASELINES, "data"),
                  State(ids.STORE_MODELS, "data"), State(ids.STORE_HIST_FIELD_UNITS, "data"),
                  State(ids.STORE_FIELD_SI, "data"), prevent_initial_call=True)
    def confirm_file(_n, pending, slot, s, pins, models=None, field_units=None, field_si=None):
        if not proposal.is_waiting(pending) or not pending.get("restore"):
            raise PreventUpdate
        proposal.check_confirmed(pending, slot)
        apply_file(pending, slot, s, pins, models, field_units or "si", field_si)
        messages.ok()
        return proposal.HIDDEN
