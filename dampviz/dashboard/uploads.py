"""Every dcc.Upload of the dashboard and what its file becomes: a vehicle, a damper model, a setup
sheet or a log.

Uploads are decoded and parsed by the core on the server; its message (file, line, field) goes
to ``alert-error`` and nothing else changes. A parsed vehicle, model or sheet becomes a proposed
session in ``store-pending``, which :mod:`controls` applies; a log becomes a cache key.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from dash import Input, Output, State, ctx, no_update, set_props
from dash.exceptions import PreventUpdate

import dampviz as dv
from dampviz.errors import DampvizError

from . import cache, files, ids, logdata, messages, proposal, schema
from .views import logmap
from . import session as sess


def _uploaded(uploaded):
    """The session's uploaded files (``store-models``), checked (:func:`session.uploaded_of`:
    at most 64 of each kind) before anything reads them; a fresh copy."""
    return sess.uploaded_of(uploaded, "the session's uploaded files")


def _pending(session):
    return {"session": session, "nonce": time.time()}


def import_sheet(raw, filename, s, uploaded):
    """The session that shows an imported setup sheet (``uploaded`` is updated in place)."""
    available = files.available_models(uploaded)
    setup = dv.Setup.from_csv_text(raw, source=filename, models=list(available.values()))
    keys = {}
    for axle in dv.AXLES:
        model = setup.model(axle)
        keys[axle] = next((k for k, mm in available.items() if mm == model), None) \
            if model is not None else s["model_keys"][axle]
        if keys[axle] is None:
            raise DampvizError(f"{filename}: damper model {model.name!r} is not available; "
                               f"upload it first")
    # the vehicle selector names the sheet's vehicle: a shipped or uploaded file holding the
    # same vehicle, else a new entry "<name> (from sheet <file>)"
    vkey = files.vehicle_key_for(setup.vehicle, uploaded, filename)
    return sess.imported(s, setup, keys, vkey)


def register(app, reactions):
    @app.callback(Output(ids.STORE_PENDING, "data", allow_duplicate=True),
                  Output(ids.STORE_MODELS, "data", allow_duplicate=True),
                  Output(ids.SELECT_VEHICLE, "options", allow_duplicate=True),
                  Input(ids.UPLOAD_SETUP, "contents"), State(ids.UPLOAD_SETUP, "filename"),
                  State(ids.STORE_SETUP, "data"), State(ids.STORE_MODELS, "data"),
                  prevent_initial_call=True)
    def import_csv(contents, filename, s, uploaded):
        if contents is None:
            raise PreventUpdate
        set_props(ids.UPLOAD_SETUP, {"contents": None})   # the same sheet imports again after
        uploaded = _uploaded(uploaded)                     # a Cancel in the confirmation step
        sess.setups_of(s)
        raw = cache.decode_upload(contents, filename)
        with cache.provisional():         # a refused import leaves no vehicle on disk
            new = import_sheet(raw, filename or "setup.csv", s, uploaded)
            sess.setups_of(new)
        uploaded = sess.keep_recent(uploaded)
        messages.ok()
        return (proposal.proposed(new, f"sheet {cache.display_name(filename, 'setup.csv')}"),
                uploaded, files.options(uploaded)["vehicles"])

    @app.callback(Output(ids.STORE_MODELS, "data"), Output(ids.SELECT_VEHICLE, "options"),
                  Output(ids.SELECT_MODEL_FRONT, "options"), Output(ids.SELECT_MODEL_REAR, "options"),
                  Output(ids.STORE_PENDING, "data", allow_duplicate=True),
                  Input(ids.UPLOAD_VEHICLE, "contents"), Input(ids.UPLOAD_MODEL_FRONT, "contents"),
                  Input(ids.UPLOAD_MODEL_REAR, "contents"),
                  State(ids.UPLOAD_VEHICLE, "filename"), State(ids.UPLOAD_MODEL_FRONT, "filename"),
                  State(ids.UPLOAD_MODEL_REAR, "filename"), State(ids.STORE_MODELS, "data"),
                  State(ids.STORE_SETUP, "data"), prevent_initial_call=True)
    def upload_file(cv, cf, cr, nv, nf, nr, uploaded, s):
        uploaded = _uploaded(uploaded)
        sess.setups_of(s)
        with cache.provisional():         # a refused upload leaves nothing on disk
            return _upload_file(cv, cf, cr, nv, nf, nr, uploaded, s)

    def _upload_file(cv, cf, cr, nv, nf, nr, uploaded, s):
        if ctx.triggered_id == ids.UPLOAD_VEHICLE:
            raw = cache.decode_upload(cv, nv)
            car = dv.Vehicle.from_json_bytes(raw, cache.display_name(nv, "vehicle.json"))
            key = cache.put_bytes("vehicle", raw)
            uploaded["vehicles"][key] = Path(cache.display_name(nv, "vehicle")).stem[
                :schema.MAX_LABEL_CHARS]
            new = sess.set_vehicle(s, car, key)
        else:
            axle = "front" if ctx.triggered_id == ids.UPLOAD_MODEL_FRONT else "rear"
            contents, name = (cf, nf) if axle == "front" else (cr, nr)
            raw = cache.decode_upload(contents, name)
            model = dv.DamperModel.from_csv_text(raw, source=name or "model.csv")   # validates
            key = cache.put_bytes("model", raw)
            uploaded["models"][key] = (f"{model.name} "
                                       f"({Path(cache.display_name(name, 'model')).stem})"
                                       )[:schema.MAX_LABEL_CHARS]
            new = sess.set_model(s, axle, key)
        uploaded = sess.keep_recent(uploaded)
        opts = files.options(uploaded)
        messages.ok()
        return uploaded, opts["vehicles"], opts["models"], opts["models"], _pending(new)

    @app.callback(Output(ids.STORE_LOG_KEY, "data"), Output(ids.STORE_LOG_NAME, "data"),
                  Output(ids.HIST_SOURCE, "value"), Output(ids.HIST_PICK, "value"),
                  Output(ids.STORE_LOG_INSPECT, "data"), Output(ids.PANEL_LOG_MAP, "style"),
                  Output(ids.LOG_MAP_BODY, "children"), Output(ids.LOG_MAP_INFO, "children"),
                  Output(ids.LOG_MAP_FLAGS, "children"),
                  Input(ids.UPLOAD_LOG, "contents"), State(ids.UPLOAD_LOG, "filename"),
                  State(ids.STORE_LOG_MAPS, "data"),
                  running=[(Output(ids.UPLOAD_LOG, "children"), logmap.LOG_UPLOAD_BUSY,
                            logmap.LOG_UPLOAD_LABEL),
                           (Output(ids.UPLOAD_LOG, "disabled"), True, False)],
                  prevent_initial_call=True)
    def upload_log(contents, filename, maps):
        """A log upload (an .ld may come with its .ldx: both picked or dropped together): read
        at once when its channels are sure, or remembered for its header in this browser;
        otherwise the mapping panel opens, pre-filled, and the log in use stays until Apply.
        The name stays with the session (the cache holds content)."""
        base, name, new = log_upload_key(contents, filename)
        try:
            key, ask, ins, shown = logmap.on_upload(base, name, maps)
        except DampvizError as err:               # not a log at all: named, nothing changes
            for k in new:                         # and nothing of it stays on disk
                cache.discard(k)
            raise logdata.named_error(err, base, name) from None
        messages.ok()
        if not ask:
            return key, name, "log", "all", None, logmap.HIDDEN, no_update, no_update, ""
        why = logmap.why_text(ins)
        if shown.get("error"):
            why = ("The remembered or proposed channels do not read: " +
                   str(logdata.named_error(shown["error"], base, name)) + " " + why)
        pending = {"key": base, "header_key": ins["header_key"], "name": name,
                   "own_time": bool(ins.get("own_time"))}
        return (no_update, no_update, no_update, no_update, pending, logmap.SHOWN,
                logmap.body(ins, shown.get("mapping")), logmap.info_text(ins, name, why), "")


def _put_new(raw):
    """(key, whether the cache held it before) of stored upload bytes."""
    known = cache.has(f"upload:{cache.content_digest(raw)}")
    return cache.put_bytes("upload", raw), known


def log_upload_key(contents, filename):
    """(content key, name, the keys it added to the cache) of a log upload: one file, or an
    .ld and its .ldx (the key joins both; the name is the .ld's). ``contents`` /
    ``filename`` are the upload's (lists when the field takes several files); the added keys
    are what to discard when the log is refused."""
    if isinstance(contents, list):
        items = contents
        names = filename if isinstance(filename, list) and len(filename) == len(items) \
            else [None] * len(items)
    else:                                   # one file (the name, from the client, may be anything)
        items, names = [contents], [filename]
    if not items or len(items) > 2:
        raise DampvizError(f"upload one log at a time (an .ld may come with its .ldx), got "
                           f"{len(items)} files")
    shown = [cache.display_name(n, "log.csv") for n in names]
    if len(items) == 2:
        ext = [os.path.splitext(n.lower())[1] for n in shown]
        if sorted(ext) != [".ld", ".ldx"]:
            raise DampvizError(f"{shown[0]}, {shown[1]}: two files are an .ld and its .ldx; "
                               f"upload any other log on its own")
        k_ld, k_ldx = (0, 1) if ext[0] == ".ld" else (1, 0)
        raw = cache.decode_upload(items[k_ld], names[k_ld])
        ldx = cache.decode_upload(items[k_ldx], names[k_ldx])
        dv.read_ldx(ldx, shown[k_ldx])                  # a broken .ldx is named now
        (a, known_a), (b, known_b) = _put_new(raw), _put_new(ldx)
        return (logdata.with_ldx(a, b), shown[k_ld],
                [k for k, known in ((a, known_a), (b, known_b)) if not known])
    key, known = _put_new(cache.decode_upload(items[0], names[0]))
    return key, shown[0], [] if known else [key]
