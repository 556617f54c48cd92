"""Callbacks of the dashboard: thin glue from inputs to the numeric core to figures.

Heavy work is chained through ``dcc.Store``s so that quick views never wait for slow ones:

    controls ──► store-setup ──► store-metrics (R, CPL, c_eq) ──► FRF, R, rig, summary
                              ├─► damper curves, readouts, setup table           (fast)
                              ├─► store-lap (simulated lap + histogram)          (≤ 250 ms)
                              └─► time-domain CPL                                (button-free, chained)

Every callback raises :class:`dampviz.errors.DampvizError` on bad input; the app-wide
:func:`handle_error` turns any exception into a message in ``alert-error`` and keeps every output
unchanged (``no_update``), so a value sent by hand to ``/_dash-update-component`` never gives a
500 or a traceback.
"""

from __future__ import annotations

import copy
import datetime as _dt
import functools
import json
import logging
import re
import time
from pathlib import Path

import numpy as np
from dash import ALL, Input, Output, State, ctx, dcc, html, no_update, set_props
from dash.exceptions import PreventUpdate

import dampviz as dv
from dampviz.errors import DampvizError

from . import cache, figures, ids, rigviews, state

log = logging.getLogger("dampviz.dashboard")

AXLE_SLIDERS = {"type": ids.CLICK, "axle": ALL, "adjuster": ALL}
CORNER_SLIDERS = {"type": ids.CLICK, "corner": ALL, "adjuster": ALL}
AXLE_READOUTS = {"type": ids.READOUT, "axle": ALL, "adjuster": ALL}
CORNER_READOUTS = {"type": ids.READOUT, "corner": ALL, "adjuster": ALL}
DIRECT_INPUTS = {"type": ids.DIRECT, "axle": ALL, "param": ALL}
VEHICLE_INPUTS = {"type": ids.VEH, "field": ALL}
STORE_PENDING = ids.STORE_PENDING       # intent written by uploads, applied by the state callback

F_LOG = np.geomspace(0.3, 30.0, 500)
F_LIN = np.linspace(0.05, 25.0, 500)


# ------------------------------------------------------------------------------------------------
# errors
# ------------------------------------------------------------------------------------------------
def error_message(err: Exception) -> str:
    """One line for the user: the core's message for bad input, a short note otherwise."""
    if isinstance(err, ValueError):
        return str(err)
    return f"internal error ({type(err).__name__}): {err}"


def handle_error(err: Exception):
    """App-wide ``on_error``: show the message in ``alert-error``, keep all outputs."""
    if isinstance(err, (ValueError, KeyError, TypeError, IndexError)):
        log.warning("callback rejected input: %s", err)
    else:
        log.exception("callback failed")
    try:
        set_props(ids.ALERT_ERROR, {"children": error_message(err)})
    except Exception:  # noqa: BLE001 - no callback context (called outside a request)
        log.debug("set_props unavailable")
    return None                                     # -> no_update for every output


def _ok():
    """Clear a stale error message after a successful user action."""
    set_props(ids.ALERT_ERROR, {"children": ""})


def _need(part):
    if not state.core_status()[part]:
        raise DampvizError(state.core_missing_text(part))


def _id_key(i):
    return tuple(sorted(i.items())) if isinstance(i, dict) else i


# ------------------------------------------------------------------------------------------------
# derived numbers (JSON-safe) of one state
# ------------------------------------------------------------------------------------------------
def compute_metrics(st, rig_mode="heave") -> dict:
    """Fast derived numbers of a state: equivalent linear c at the wheel, R, linear CPL."""
    state.check_state(st)
    car = state.vehicle_of(st)
    road = state.road_of(st)
    eq = state.equivalent_linear(st, car)
    out = {"vehicle": st["vehicle"], "road": st["road"], "road_speed_kmh": st["road_speed_kmh"],
           "road_label": road.label, "r_method": st["r_method"], "g": float(st.get("g", 9.81)),
           "c_eq": {"front": eq["front"], "rear": eq["rear"]}, "eq_info": eq["info"],
           "mode": st["mode"], "cpl": None}
    r = dv.evaluation_criterion(car, eq["front"], eq["rear"], road=road, method=st["r_method"],
                                g=out["g"])
    out["r"] = {"front": float(r.front), "rear": float(r.rear), "method": r.method,
                "method_label": r.method_label}
    if state.core_status()["rig"]:
        rig = dv.seven_post_cpl(car, c_front_wheel=eq["front"], c_rear_wheel=eq["rear"],
                                mode="heave", method="linear")
        out["cpl"] = {"front": float(rig.cpl_front_n), "rear": float(rig.cpl_rear_n),
                      "front_pct": float(rig.cpl_front_pct), "rear_pct": float(rig.cpl_rear_pct)}
    return out


def histogram_summary(hist, source, extra=None) -> dict:
    """JSON-ready summary of a ``dv.damper_histogram`` HistogramSet (corner -> CornerHistogram)."""
    out = {"source": source, "selection": getattr(hist, "selection", ""), "corners": {},
           "zones": {}}
    for corner in ids.CORNERS:
        h = hist[corner]
        shares = {"ls_bump": float(h.ls_bump_pct), "ls_rebound": float(h.ls_rebound_pct),
                  "hs_bump": float(h.hs_bump_pct), "hs_rebound": float(h.hs_rebound_pct)}
        out["corners"][corner] = {
            "centres_m_s": np.round(np.asarray(h.centres_m_s, float), 6).tolist(),
            "percent": np.round(np.asarray(h.percent, float), 5).tolist(),
            "fit_percent": np.round(np.asarray(h.normal.percent, float), 5).tolist(),
            "fit": {"mean_m_s": float(h.normal.mean_m_s), "std_m_s": float(h.normal.std_m_s)},
            "shares": shares, "skewness": float(h.skewness), "rms_m_s": float(h.rms_m_s),
            "beyond_pct": float(h.beyond_low_pct + h.beyond_high_pct),
            "verdict": verdict_dict(h.verdict)}
        out["zones"][corner] = [float(h.v_zone_rebound_m_s), float(h.v_zone_bump_m_s)]
        out["zone_source"] = h.zone_source
    out.update(extra or {})
    return out


def verdict_dict(v):
    """JSON-ready CornerVerdict (status, direction, checks)."""
    if v is None:
        return None
    return {"status": v.status, "direction": v.direction, "note": v.note,
            "checks": [{"name": c.name, "value": float(c.value), "lo": float(c.lo),
                        "hi": float(c.hi), "status": c.status, "unit": c.unit}
                       for c in v.checks],
            "suggestions": [{"text": sg.text, "resim": bool(sg.from_resimulation)}
                            for sg in v.suggestions]}


def _pick_kwargs(pick):
    """damper_histogram selection from the lap/segment picker value."""
    if pick in (None, "all"):
        return {}
    if not isinstance(pick, str) or ":" not in pick:
        raise DampvizError(f"lap/segment choice must be 'all', 'lap:<name>' or 'segment:<name>', "
                           f"got {pick!r}")
    kind, name = pick.split(":", 1)
    if kind == "lap":
        return {"lap": name}
    if kind == "segment":
        return {"segment": name}
    raise DampvizError(f"unknown lap/segment choice {pick!r}")


def _pick_options(lg):
    opts = [{"label": "whole log / lap", "value": "all"}]
    if lg.laps is not None:
        opts += [{"label": f"lap: {n}", "value": f"lap:{n}"} for n in lg.laps["name"]]
    if lg.segments is not None:
        seg = lg.segments
        if "kind" in seg.columns:
            opts += [{"label": f"all {k}s", "value": f"segment:{k}"}
                     for k in sorted(set(seg["kind"]))]
        opts += [{"label": f"segment: {n}", "value": f"segment:{n}"} for n in seg["name"]]
    return opts


def _checked_pick(pick, options):
    """The picker value if the data has it, else "all" (a lap of one source picked, then the
    source switched)."""
    return pick if pick in {o["value"] for o in options} else "all"


def _zone_kwargs(lg, zone, car, dampers):
    """damper_histogram zone arguments, and a warning when the log has no a_lat for "a_lat"."""
    if zone == "a_lat" and lg.channel("a_lat_g") is None:
        return {"zone_m_s": "roll", "car": car}, [
            f"{lg.source or 'this log'} has no a_lat_g channel: v_zone from the roll velocity "
            f"of section 6.1 instead"]
    return {"zone_m_s": zone, "car": car, "dampers": dampers}, []


def compute_lap(st, pick="all", zone="roll") -> dict:
    """Simulate the built-in lap with the state's setup and summarise its histograms.

    ``pick``: "all", "lap:<name>" or "segment:<name>"; ``zone``: a ``zone_m_s`` of
    :func:`dampviz.damper_histogram` (see :func:`state.zone_arg`)."""
    _need("dampers")
    _need("lap")
    _need("logs")
    setup = state.build_setup(st)
    t0 = time.perf_counter()
    lap = dv.simulate_lap(setup)
    options = _pick_options(lap)
    pick = _checked_pick(pick, options)
    zkw, warn = _zone_kwargs(lap, zone, setup.vehicle, setup)
    hist = dv.damper_histogram(lap, targets=state.histogram_targets(st), **zkw,
                               **_pick_kwargs(pick))
    return histogram_summary(hist, lap.source or "simulated lap", {
        "lap_time_s": None if lap.lap_time_s is None else float(lap.lap_time_s),
        "compute_ms": 1000.0 * (time.perf_counter() - t0), "pick": pick,
        "pick_options": options, "has_a_lat": lap.channel("a_lat_g") is not None,
        "warnings": warn})


# the channels the histogram views use besides the damper positions
LOG_CHANNELS_KEPT = ("a_lat_g", "a_long_g", "speed_m_s",
                     *(f"vel_{c}_m_s" for c in ("FL", "FR", "RL", "RR")))


def reduce_log(log):
    """The part of a parsed log the dashboard uses: time, the four damper positions, laps and
    segments, and the channels in :data:`LOG_CHANNELS_KEPT` (a logger export can carry a hundred
    others). This is what the disk cache keeps."""
    ch = log.channels
    if ch is None:
        return log
    keep = [c for c in ch.columns if c in LOG_CHANNELS_KEPT]
    return log.replace(channels=ch[keep] if keep else None)


def load_log(key):
    """The reduced parsed log of an upload key (parsed once, then served from the disk cache)."""
    obj = cache.get_object(key)
    if obj is None:
        raw, name = cache.get_bytes(key)
        obj = reduce_log(dv.read_log_bytes(raw, name, max_bytes=cache.MAX_UPLOAD_BYTES))
        cache.put_object(key, obj)
    return obj


def log_summary(key, pick="all", st=None, zone="roll") -> dict:
    """Histograms of an uploaded log. The roll and a_lat zones use the current vehicle, the knee
    zone the current setup's dampers (the log does not say which dampers it ran)."""
    _need("logs")
    lg = load_log(key)
    name = cache.get_bytes(key)[1]
    targets = state.histogram_targets(st) if st else "default"
    car = state.vehicle_of(st) if st else None
    dampers = state.corner_dampers(st, car) if st and zone == "knee" else None
    options = _pick_options(lg)
    pick = _checked_pick(pick, options)
    zkw, warn = _zone_kwargs(lg, zone, car, dampers)
    hist = dv.damper_histogram(lg, targets=targets, **zkw, **_pick_kwargs(pick))
    return histogram_summary(hist, f"uploaded log {name}", {
        "pick": pick, "pick_options": options, "has_a_lat": lg.channel("a_lat_g") is not None,
        "lap_time_s": None if lg.lap_time_s is None else float(lg.lap_time_s),
        "warnings": warn + [str(w) for w in getattr(lg, "warnings", ())]})


# ------------------------------------------------------------------------------------------------
# registration
# ------------------------------------------------------------------------------------------------
def register(app):
    """Attach every callback to ``app``."""
    status = state.core_status()
    clicks_ok = status["dampers"]

    # ---- the state callback: every control in, the store and every control out --------------
    slider_outputs = [Output(AXLE_SLIDERS, p) for p in ("value", "min", "max", "marks")] + \
                     [Output(CORNER_SLIDERS, p) for p in ("value", "min", "max", "marks")] \
        if clicks_ok else []
    slider_inputs = [Input(AXLE_SLIDERS, "value"), Input(CORNER_SLIDERS, "value")] \
        if clicks_ok else []

    @app.callback(
        Output(ids.STORE_SETUP, "data"),
        *slider_outputs,
        Output(DIRECT_INPUTS, "value"),
        Output(VEHICLE_INPUTS, "value"),
        Output(ids.RADIO_MODE, "value"),
        Output(ids.CHECK_PER_CORNER, "value"),
        Output(ids.SELECT_MODEL_FRONT, "value"),
        Output(ids.SELECT_MODEL_REAR, "value"),
        Output(ids.SELECT_VEHICLE, "value"),
        Output(ids.RADIO_DIRECT_AT, "value"),
        *slider_inputs,
        Input(DIRECT_INPUTS, "value"),
        Input(VEHICLE_INPUTS, "value"),
        Input(ids.RADIO_MODE, "value"),
        Input(ids.CHECK_PER_CORNER, "value"),
        Input(ids.RADIO_DIRECT_AT, "value"),
        Input(ids.SELECT_ROAD, "value"),
        Input(ids.INPUT_ROAD_SPEED, "value"),
        Input(ids.RADIO_R_METHOD, "value"),
        Input(ids.RADIO_G, "value"),
        Input(ids.INPUT_V_RMS, "value"),
        Input(ids.RADIO_EQ_SOURCE, "value"),
        Input(ids.INPUT_REAR_TARGET_BUMP, "value"),
        Input(ids.INPUT_REAR_TARGET_REBOUND, "value"),
        Input(ids.BUTTON_RESET, "n_clicks"),
        Input(ids.SELECT_MODEL_FRONT, "value"),
        Input(ids.SELECT_MODEL_REAR, "value"),
        Input(ids.SELECT_VEHICLE, "value"),
        Input(STORE_PENDING, "data"),
        State(ids.STORE_SETUP, "data"),
        prevent_initial_call=True,
    )
    def update_state(*args):
        st = state.check_state(copy.deepcopy(args[-1]))
        trig = ctx.triggered_id
        props = {p["prop_id"] for p in ctx.triggered}
        inputs = {(_id_key(x["id"]), x["property"]): x.get("value")
                  for group in ctx.inputs_list for x in (group if isinstance(group, list)
                                                         else [group])}

        def value_of(cid, prop="value"):
            return inputs.get((_id_key(cid), prop))

        sync_sliders = sync_direct = sync_vehicle = False
        new = st
        if isinstance(trig, dict) and trig.get("type") == ids.CLICK:
            target = trig.get("axle") or trig.get("corner")
            if target not in ids.AXLES + ids.CORNERS or trig.get("adjuster") not in ids.ADJUSTERS:
                raise DampvizError(f"unknown click slider {dict(trig)}")
            new = state.with_clicks(st, target, trig["adjuster"], value_of(trig))
            sync_sliders = True                       # keep axle and corner sliders in step
        elif isinstance(trig, dict) and trig.get("type") == ids.DIRECT:
            axle, p = trig.get("axle"), trig.get("param")
            if axle not in ids.AXLES or p not in state.DAMPER_PARAMS:
                raise DampvizError(f"unknown direct-mode input {dict(trig)}")
            v = state._num(value_of(trig), f"direct {axle} {p}", 1e-6, 1e7)
            new = copy.deepcopy(st)
            new["direct"][axle][p] = v / 1000.0 if p.startswith("v_") else v
            state.check_state(new)
        elif isinstance(trig, dict) and trig.get("type") == ids.VEH:
            new = state.with_vehicle_field(st, trig.get("field"), value_of(trig))
        elif trig == ids.RADIO_MODE:
            mode = value_of(ids.RADIO_MODE)
            if mode == "clicks" and not clicks_ok:
                raise DampvizError(state.core_missing_text("dampers"))
            new = dict(st, mode=mode)
        elif trig == ids.CHECK_PER_CORNER:
            new = dict(st, per_corner="on" in (value_of(ids.CHECK_PER_CORNER) or []))
        elif trig == ids.RADIO_DIRECT_AT:
            new = _convert_direct(st, value_of(ids.RADIO_DIRECT_AT))
            sync_direct = True
        elif trig == ids.SELECT_ROAD:
            new = dict(st, road=value_of(ids.SELECT_ROAD))
        elif trig == ids.INPUT_ROAD_SPEED:
            new = dict(st, road_speed_kmh=state._num(value_of(ids.INPUT_ROAD_SPEED),
                                                     "road speed [km/h]", 1, 400))
        elif trig == ids.RADIO_R_METHOD:
            new = dict(st, r_method=value_of(ids.RADIO_R_METHOD))
        elif trig == ids.RADIO_G:
            new = dict(st, g=value_of(ids.RADIO_G))
        elif trig == ids.INPUT_V_RMS:
            new = dict(st, v_rms_mm_s=state._num(value_of(ids.INPUT_V_RMS),
                                                 "RMS damper velocity [mm/s]", 1, 1000))
        elif trig == ids.RADIO_EQ_SOURCE:
            new = dict(st, eq_source=value_of(ids.RADIO_EQ_SOURCE))
        elif trig in (ids.INPUT_REAR_TARGET_BUMP, ids.INPUT_REAR_TARGET_REBOUND):
            b = value_of(ids.INPUT_REAR_TARGET_BUMP)
            r = value_of(ids.INPUT_REAR_TARGET_REBOUND)
            if b is None and r is None:
                new = dict(st, rear_targets=None)
            elif b is None or r is None:
                raise PreventUpdate                  # wait for the second value
            else:
                new = dict(st, rear_targets=[state._num(b, "rear LS bump target [%]", 0, 100),
                                             state._num(r, "rear LS rebound target [%]", 0,
                                                        100)])
        elif trig == ids.BUTTON_RESET:
            new = state.reset_clicks(st) if clicks_ok else dict(
                st, direct=state.default_direct(state.vehicle_of(st)))
            sync_sliders = sync_direct = True
        elif trig in (ids.SELECT_MODEL_FRONT, ids.SELECT_MODEL_REAR):
            axle = "front" if trig == ids.SELECT_MODEL_FRONT else "rear"
            key = value_of(trig)
            if key == st["models"][axle]:
                raise PreventUpdate
            new = state.with_model(st, axle, key)
            sync_sliders = True
        elif trig == ids.SELECT_VEHICLE:
            key = value_of(ids.SELECT_VEHICLE)
            if key == st.get("vehicle_key"):
                raise PreventUpdate
            car = state.load_vehicle(key)
            new = dict(copy.deepcopy(st), vehicle=car.to_dict(), vehicle_key=key)
            sync_vehicle = True
        elif trig == STORE_PENDING:
            pending = value_of(STORE_PENDING, "data")
            if not pending or "state" not in pending:
                raise PreventUpdate
            new = pending["state"]
            sync_sliders = sync_direct = sync_vehicle = True
        else:
            raise PreventUpdate
        state.check_state(new)
        if new.get("mode") == "clicks" or sync_sliders:
            state.vehicle_of(new)
        log.debug("state change by %s", props)
        return _state_outputs(new, st, sync_sliders, sync_direct, sync_vehicle, clicks_ok)

    # ---- readouts and panel visibility -------------------------------------------------------
    readout_outputs = [Output(AXLE_READOUTS, "children"), Output(CORNER_READOUTS, "children")] \
        if clicks_ok else []

    @app.callback(
        *readout_outputs,
        Output(ids.PANEL_DIRECT, "style"),
        Output(ids.PANEL_CLICKS, "style"),
        *( [Output(ids.PANEL_CORNERS, "style")] if clicks_ok else []),
        Output(ids.VEHICLE_NOTE, "children"),
        Input(ids.STORE_SETUP, "data"),
    )
    def update_readouts(st):
        state.check_state(st)
        car = state.vehicle_of(st)
        direct = st["mode"] == "direct"
        out = []
        if clicks_ok:
            axle_txt = [state.readout_text(st, car, ids.AXLE_CORNERS[o["id"]["axle"]][0],
                                           o["id"]["adjuster"]) for o in ctx.outputs_list[0]]
            corner_txt = [state.readout_text(st, car, o["id"]["corner"], o["id"]["adjuster"])
                          for o in ctx.outputs_list[1]]
            out += [axle_txt, corner_txt]
        out += [{"display": "block" if direct else "none"},
                {"display": "none" if direct else "block"}]
        if clicks_ok:
            out.append({"display": "grid" if st["per_corner"] else "none"})
        out.append(vehicle_note(st))
        return tuple(out)

    # ---- fast metrics -------------------------------------------------------------------------
    @app.callback(Output(ids.STORE_METRICS, "data"), Input(ids.STORE_SETUP, "data"))
    def update_metrics(st):
        return compute_metrics(st)

    @app.callback(Output(ids.STORE_BASELINE, "data"), Output(ids.BASELINE_LABEL, "children"),
                  Input(ids.BUTTON_PIN, "n_clicks"), Input(ids.BUTTON_CLEAR_PIN, "n_clicks"),
                  State(ids.STORE_SETUP, "data"), prevent_initial_call=True)
    def pin_baseline(_pin, _clear, st):
        if ctx.triggered_id == ids.BUTTON_CLEAR_PIN:
            return None, "no baseline pinned"
        state.check_state(st)
        return copy.deepcopy(st), f"baseline pinned {_dt.datetime.now():%H:%M:%S} " \
                                  f"({_setup_label(st)})"

    @app.callback(Output(ids.STORE_BASELINE_METRICS, "data"), Input(ids.STORE_BASELINE, "data"))
    def update_baseline_metrics(base):
        return None if not base else compute_metrics(base)

    # ---- summary strip ----------------------------------------------------------------------
    @app.callback(Output(ids.SUMMARY_STRIP, "children"),
                  Input(ids.STORE_METRICS, "data"), Input(ids.STORE_BASELINE_METRICS, "data"),
                  Input(ids.STORE_LAP, "data"), Input(ids.STORE_BASELINE_LAP, "data"))
    def update_summary(m, bm, lap, blap):
        return summary_children(m, bm, lap, blap)

    # ---- FRF ----------------------------------------------------------------------------------
    @app.callback(Output(ids.GRAPH_FRF, "figure"), Output(ids.FRF_INFO, "children"),
                  Input(ids.STORE_METRICS, "data"), Input(ids.STORE_BASELINE_METRICS, "data"),
                  Input(ids.FRF_DOFS, "value"), Input(ids.FRF_XSCALE, "value"),
                  Input(ids.TABS, "value"))
    def update_frf(m, bm, dofs, xscale, tab):
        if not m or tab != ids.TAB_FRF:
            raise PreventUpdate                      # hidden views wait until they are shown
        if xscale not in ("log", "linear"):
            raise DampvizError(f"frequency scale must be 'log' or 'linear', got {xscale!r}")
        dofs = [d for d in (dofs or []) if d in state.FRF_DOF_LABELS]
        f = F_LOG if xscale == "log" else F_LIN
        cur, modes = frf_of(m, f)
        base = frf_of(bm, f)[0] if bm else None
        fig = figures.frf_figure(f, cur, base, dofs, xscale, modes,
                                 subtitle=f"c_eq front {m['c_eq']['front']:.0f} · rear "
                                          f"{m['c_eq']['rear']:.0f} N·s/m at the wheel")
        return fig, eq_info_text(m)

    # ---- evaluation criterion --------------------------------------------------------------
    @app.callback(Output(ids.GRAPH_CRITERION, "figure"), Output(ids.CRIT_INFO, "children"),
                  Input(ids.STORE_METRICS, "data"), Input(ids.STORE_BASELINE_METRICS, "data"),
                  Input(ids.TABS, "value"))
    def update_criterion(m, bm, tab):
        if not m or tab != ids.TAB_CRITERION:
            raise PreventUpdate
        fs, rs = sweeps_of(m)
        base = (*sweeps_of(bm), bm["c_eq"]) if bm else None
        road = m["road_label"] if not m["road"].startswith("iso8608-") else \
            f"{road_title(m)} ({float(m['road_speed_kmh']) / 3.6:.1f} m/s)"
        info = (f"R method: {m['r']['method_label']}. Road: {road}. Current points "
                f"use the equivalent linear coefficients at the wheel (front "
                f"{m['c_eq']['front']:.0f}, rear {m['c_eq']['rear']:.0f} N·s/m); stars are the "
                f"optima of each sweep.")
        return figures.criterion_figure(fs, rs, m["c_eq"], base, _method_title(m)), info

    @app.callback(Output(ids.STORE_RMAP, "data"),
                  Output(ids.GRAPH_RMAP, "figure", allow_duplicate=True),
                  Input(ids.CRIT_MAP_BUTTON, "n_clicks"),
                  State(ids.STORE_METRICS, "data"), prevent_initial_call=True)
    def compute_rmap(_n, m):
        # the figure output sits in a dcc.Loading, which shows progress while this runs
        car = dv.Vehicle.from_dict(m["vehicle"], "vehicle")
        cmap = dv.criterion_map(car, c_front_grid=rmap_grid(m["c_eq"]["front"]),
                                c_rear_grid=rmap_grid(m["c_eq"]["rear"]),
                                road=_road_of_metrics(m), method=m["r_method"], g=m["g"])
        rm = {"signature": _signature(m), "c_front": cmap.c_front_grid.tolist(),
              "c_rear": cmap.c_rear_grid.tolist(), "front": np.round(cmap.front, 6).tolist(),
              "rear": np.round(cmap.rear, 6).tolist(), "method": cmap.method,
              "method_label": cmap.method_label}
        return rm, rmap_figure_of(rm, m)

    @app.callback(Output(ids.GRAPH_RMAP, "figure"), Input(ids.STORE_RMAP, "data"),
                  Input(ids.STORE_METRICS, "data"), Input(ids.TABS, "value"))
    def update_rmap(rm, m, tab):
        if tab != ids.TAB_CRITERION:
            raise PreventUpdate
        return rmap_figure_of(rm, m)

    @app.callback(Output(ids.TABLE_ITERATION, "children"), Input(ids.CRIT_ITER_BUTTON, "n_clicks"),
                  State(ids.STORE_METRICS, "data"), prevent_initial_call=True)
    def run_iteration(_n, m):
        car = dv.Vehicle.from_dict(m["vehicle"], "vehicle")
        table = dv.optimise_linear_damping(car, road=_road_of_metrics(m), method=m["r_method"],
                                           g=m["g"])
        return iteration_table(table, m)

    # ---- rig ---------------------------------------------------------------------------------
    @app.callback(Output(ids.GRAPH_RIG, "figure"), Output(ids.GRAPH_RIG_SWEEP, "figure"),
                  Input(ids.STORE_METRICS, "data"), Input(ids.STORE_BASELINE_METRICS, "data"),
                  Input(ids.RIG_MODE, "value"), Input(ids.TABS, "value"))
    def update_rig(m, bm, mode, tab):
        if not m or tab != ids.TAB_RIG:
            raise PreventUpdate
        if not state.core_status()["rig"]:
            msg = state.core_missing_text("rig")
            return figures.empty_figure(msg), figures.empty_figure(msg)
        if mode not in ("heave", "pitch", "roll", "warp"):
            raise DampvizError(f"rig mode must be heave, pitch, roll or warp, got {mode!r}")
        car = dv.Vehicle.from_dict(m["vehicle"], "vehicle")
        rig = dv.seven_post_cpl(car, c_front_wheel=m["c_eq"]["front"],
                                c_rear_wheel=m["c_eq"]["rear"], mode=mode, method="linear")
        brig = None
        if bm:
            bcar = dv.Vehicle.from_dict(bm["vehicle"], "vehicle")
            brig = dv.seven_post_cpl(bcar, c_front_wheel=bm["c_eq"]["front"],
                                     c_rear_wheel=bm["c_eq"]["rear"], mode=mode, method="linear")
        top = float(np.ceil(max(8000.0, 1.25 * max(m["c_eq"]["front"], m["c_eq"]["rear"]))
                            / 1000.0) * 1000.0)
        vj = json.dumps(m["vehicle"], sort_keys=True)
        grid, front = _cpl_sweep_cached(vj, mode, "front", float(m["c_eq"]["rear"]), top)
        _, rear = _cpl_sweep_cached(vj, mode, "rear", float(m["c_eq"]["front"]), top)
        return (figures.rig_figure(rig, brig, mode),
                figures.rig_sweep_figure(grid, front, rear, m["c_eq"],
                                         bm["c_eq"] if bm else None, mode))

    @app.callback(Output(ids.RIG_TIME_OUT, "children"), Input(ids.STORE_SETUP, "data"),
                  Input(ids.RIG_MODE, "value"), Input(ids.TABS, "value"))
    def update_rig_time(st, mode, tab):
        if tab != ids.TAB_RIG:
            raise PreventUpdate
        if not (state.core_status()["rig"] and clicks_ok):
            return html.Div(className="core-missing", children=state.core_missing_text(
                "rig" if not state.core_status()["rig"] else "dampers"))
        state.check_state(st)
        setup = state.build_setup(st)
        t0 = time.perf_counter()
        rig = dv.seven_post_cpl(setup.vehicle, setup=setup, mode=mode, method="time")
        return rig_time_table(rig, mode, 1000.0 * (time.perf_counter() - t0))

    # CPL per click: the button computes (under dcc.Loading), a store keeps the result keyed to
    # the setup, and the view marks it stale when the sliders or the rig mode move
    @app.callback(Output(ids.STORE_CLICKSTEPS, "data"),
                  Output(ids.RIG_CLICKSTEPS_OUT, "children", allow_duplicate=True),
                  Input(ids.RIG_CLICKSTEPS_BUTTON, "n_clicks"),
                  State(ids.STORE_SETUP, "data"), State(ids.RIG_MODE, "value"),
                  prevent_initial_call=True)
    def run_click_steps(_n, st, mode):
        _need("rig")
        _need("dampers")
        data = rigviews.compute_click_steps(st, mode)
        _ok()
        return data, rigviews.click_steps_children(data, st, mode)

    @app.callback(Output(ids.RIG_CLICKSTEPS_OUT, "children"),
                  Output(ids.RIG_CLICKSTEPS_BUTTON, "disabled"),
                  Input(ids.STORE_CLICKSTEPS, "data"), Input(ids.STORE_SETUP, "data"),
                  Input(ids.RIG_MODE, "value"))
    def show_click_steps(data, st, mode):
        state.check_state(st)
        direct = st["mode"] == "direct" or not clicks_ok
        return rigviews.click_steps_children(data, st, mode), direct

    @app.callback(Output(ids.STORE_RIG_ITERATION, "data"),
                  Output(ids.RIG_ITER_OUT, "children", allow_duplicate=True),
                  Input(ids.RIG_ITER_BUTTON, "n_clicks"),
                  State(ids.STORE_SETUP, "data"), State(ids.RIG_MODE, "value"),
                  prevent_initial_call=True)
    def run_rig_iteration(_n, st, mode):
        _need("rig")
        state.check_state(st)
        data = rigviews.compute_cpl_iteration(st["vehicle"], mode)
        _ok()
        return data, rigviews.iteration_children(data, st["vehicle"], mode)

    @app.callback(Output(ids.RIG_ITER_OUT, "children"),
                  Input(ids.STORE_RIG_ITERATION, "data"), Input(ids.STORE_SETUP, "data"),
                  Input(ids.RIG_MODE, "value"))
    def show_rig_iteration(data, st, mode):
        state.check_state(st)
        return rigviews.iteration_children(data, st["vehicle"], mode)

    # ---- damper curves -----------------------------------------------------------------------
    @app.callback(Output(ids.GRAPH_DAMPER_CURVES, "figure"),
                  Input(ids.STORE_SETUP, "data"), Input(ids.STORE_BASELINE, "data"),
                  Input(ids.CURVES_AT, "value"), Input(ids.CURVES_UNITS, "value"),
                  Input(ids.TABS, "value"))
    def update_curves(st, base, at, units, tab):
        if tab != ids.TAB_CURVES:
            raise PreventUpdate
        if not clicks_ok:
            return figures.empty_figure(state.core_missing_text("dampers"))
        if at not in ("damper", "wheel") or units not in ("si", "imperial"):
            raise DampvizError(f"curves: place must be damper|wheel and units si|imperial, "
                               f"got {at!r}, {units!r}")
        return curves_figure(st, base, at, units)

    # ---- histograms ----------------------------------------------------------------------------
    hist_zone_inputs = (Input(ids.HIST_ZONE, "value"), Input(ids.HIST_ZONE_FRONT, "value"),
                        Input(ids.HIST_ZONE_REAR, "value"))

    @app.callback(Output(ids.STORE_LAP, "data"), Input(ids.STORE_SETUP, "data"),
                  Input(ids.HIST_SOURCE, "value"), Input(ids.STORE_LOG_KEY, "data"),
                  Input(ids.HIST_PICK, "value"), *hist_zone_inputs)
    def update_lap(st, source, log_key, pick, zone_kind, zone_front, zone_rear):
        zone = state.zone_arg(zone_kind, zone_front, zone_rear)
        if ctx.triggered_id in (ids.HIST_ZONE, ids.HIST_ZONE_FRONT, ids.HIST_ZONE_REAR):
            _ok()                                    # a valid v_zone clears an earlier complaint
        if source == "log":
            if not log_key:
                return {"source": "none", "message": "no log uploaded yet: use “upload log”"}
            return log_summary(log_key, pick, st, zone)   # clicks don't change a log; targets may
        if source != "lap":
            raise DampvizError(f"histogram source must be 'lap' or 'log', got {source!r}")
        missing = [p for p in ("dampers", "lap", "logs") if not state.core_status()[p]]
        if missing:
            return {"source": "none", "message": state.core_missing_text(missing[0])}
        state.check_state(st)
        if st["mode"] != "clicks" and not st["direct"]:
            raise PreventUpdate
        return compute_lap(st, pick, zone)

    @app.callback(Output(ids.HIST_ZONE_FRONT, "value"), Output(ids.HIST_ZONE_REAR, "value"),
                  Output(ids.STORE_ZONE_AUTO, "data"), Input(ids.STORE_SETUP, "data"),
                  State(ids.HIST_ZONE_FRONT, "value"), State(ids.HIST_ZONE_REAR, "value"),
                  State(ids.STORE_ZONE_AUTO, "data"))
    def follow_vehicle_zone(st, front, rear, auto):
        """The typed v_zone fields follow the vehicle's section 6.1 roll velocities, unless the
        user typed a value there."""
        return zone_fields(st, front, rear, auto)

    @app.callback(Output(ids.STORE_BASELINE_LAP, "data"), Input(ids.STORE_BASELINE, "data"),
                  Input(ids.HIST_SOURCE, "value"), Input(ids.HIST_PICK, "value"),
                  *hist_zone_inputs)
    def update_baseline_lap(base, source, pick, zone_kind, zone_front, zone_rear):
        """The baseline's simulated lap with the same selection and v_zone as the current view.
        An uploaded log does not change with the setup: no baseline overlay then."""
        if not base or source != "lap" or not all(
                state.core_status()[p] for p in ("dampers", "lap", "logs")):
            return None
        state.check_state(base)
        return compute_lap(base, pick, state.zone_arg(zone_kind, zone_front, zone_rear))

    @app.callback(Output(ids.HIST_PICK, "value", allow_duplicate=True),
                  Input(ids.HIST_SOURCE, "value"), State(ids.HIST_PICK, "value"),
                  prevent_initial_call=True)
    def reset_pick(_source, pick):
        """Laps and segments belong to one source: switching it goes back to the whole log."""
        return no_update if pick == "all" else "all"

    @app.callback(Output(ids.GRAPH_HISTOGRAM, "figure"), Output(ids.HIST_VERDICT, "children"),
                  Output(ids.HIST_INFO, "children"), Output(ids.HIST_PICK, "options"),
                  Output(ids.HIST_ZONE, "options"),
                  Input(ids.STORE_LAP, "data"), Input(ids.STORE_BASELINE_LAP, "data"),
                  Input(ids.TABS, "value"))
    def update_histogram(lap, blap, tab):
        if not lap or tab != ids.TAB_HIST:
            raise PreventUpdate
        if "corners" not in lap:
            return (figures.empty_figure(lap.get("message", "no histogram")), [],
                    lap.get("message", ""), no_update, no_update)
        base = blap["corners"] if blap and "corners" in blap else None
        sel = lap.get("selection") or ""
        fig = figures.histogram_figure(lap["corners"], base, lap.get("zones"),
                                       title=f"Damper velocity histograms — {lap['source']}"
                                             f"{', ' + sel if sel else ''}")
        return (fig, verdict_children(lap), hist_info_text(lap), lap.get("pick_options", no_update),
                zone_options(lap.get("has_a_lat", True)))

    @app.callback(Output(ids.HIST_RESIM, "children"), Input(ids.HIST_RESIM_BUTTON, "n_clicks"),
                  Input(ids.STORE_SETUP, "data"), State(ids.STORE_LAP, "data"),
                  State(ids.HIST_ZONE, "value"), State(ids.HIST_ZONE_FRONT, "value"),
                  State(ids.HIST_ZONE_REAR, "value"), prevent_initial_call=True)
    def resimulate_clicks(_n, st, lap, zone_kind, zone_front, zone_rear):
        if ctx.triggered_id == ids.STORE_SETUP:
            return "setup changed: press the button to re-simulate the click sensitivities"
        _need("lap")
        state.check_state(st)
        if st["mode"] != "clicks":
            raise DampvizError("click sensitivities need click mode (a damper model per axle)")
        pick = (lap or {}).get("pick", "all") if (lap or {}).get("source", "").startswith(
            "simulated lap") else "all"
        return resim_children(state.build_setup(st), pick,
                              state.zone_arg(zone_kind, zone_front, zone_rear))

    # ---- setup sheet ---------------------------------------------------------------------------
    @app.callback(Output(ids.TABLE_SETUP, "children"), Input(ids.STORE_SETUP, "data"),
                  Input(ids.TABS, "value"))
    def update_table(st, tab):
        if tab != ids.TAB_SHEET:
            raise PreventUpdate
        if not clicks_ok:
            return html.Div(className="core-missing", children=state.core_missing_text("dampers"))
        state.check_state(st)
        return setup_table(state.build_setup(st), st)

    @app.callback(Output(ids.DOWNLOAD_SETUP, "data"), Input(ids.BUTTON_EXPORT_CSV, "n_clicks"),
                  State(ids.STORE_SETUP, "data"), State(ids.STORE_METRICS, "data"),
                  State(ids.STORE_LAP, "data"), State(ids.SHEET_NOTES, "value"),
                  prevent_initial_call=True)
    def export_csv(_n, st, m, lap, notes):
        _need("dampers")
        state.check_state(st)
        setup = state.build_setup(st)
        text = setup_csv_text(setup, m, lap, notes or "")
        return dcc.send_string(text, sheet_filename(setup))

    @app.callback(Output(STORE_PENDING, "data", allow_duplicate=True),
                  Output(ids.STORE_MODELS, "data", allow_duplicate=True),
                  Output(ids.SELECT_VEHICLE, "options", allow_duplicate=True),
                  Input(ids.UPLOAD_SETUP, "contents"), State(ids.UPLOAD_SETUP, "filename"),
                  State(ids.STORE_SETUP, "data"), State(ids.STORE_MODELS, "data"),
                  prevent_initial_call=True)
    def import_csv(contents, filename, st, uploaded):
        _need("dampers")
        if contents is None:
            raise PreventUpdate
        uploaded = copy.deepcopy(uploaded or {})
        uploaded.setdefault("vehicles", {})
        uploaded.setdefault("models", {})
        raw = cache.decode_upload(contents, filename)
        available = _available_models(uploaded)
        setup = dv.Setup.from_csv_text(raw, source=filename or "setup.csv",
                                       models=list(available.values()))
        keys = {}
        for axle, corner in (("front", "FL"), ("rear", "RL")):
            model = _setup_model(setup, axle)
            keys[axle] = next((k for k, mm in available.items() if mm == model), None) \
                if model is not None else None
            if model is not None and keys[axle] is None:
                raise DampvizError(f"{filename}: damper model {model.name!r} is not available; "
                                   f"upload it first")
        new = state.state_from_setup(setup, state.check_state(st), keys)
        # the vehicle selector names the sheet's vehicle: a shipped or uploaded file holding the
        # same vehicle, else a new entry "<name> (from sheet <file>)"
        new["vehicle_key"] = vehicle_key_for(setup.vehicle, uploaded, filename or "setup.csv")
        state.check_state(new)
        _ok()
        return ({"state": new, "nonce": time.time()}, uploaded,
                state.file_options(uploaded)["vehicles"])

    # ---- uploads of vehicles and damper models -------------------------------------------------
    @app.callback(Output(ids.STORE_MODELS, "data"), Output(ids.SELECT_VEHICLE, "options"),
                  Output(ids.SELECT_MODEL_FRONT, "options"), Output(ids.SELECT_MODEL_REAR, "options"),
                  Output(STORE_PENDING, "data", allow_duplicate=True),
                  Input(ids.UPLOAD_VEHICLE, "contents"), Input(ids.UPLOAD_MODEL_FRONT, "contents"),
                  Input(ids.UPLOAD_MODEL_REAR, "contents"),
                  State(ids.UPLOAD_VEHICLE, "filename"), State(ids.UPLOAD_MODEL_FRONT, "filename"),
                  State(ids.UPLOAD_MODEL_REAR, "filename"), State(ids.STORE_MODELS, "data"),
                  State(ids.STORE_SETUP, "data"), prevent_initial_call=True)
    def upload_file(cv, cf, cr, nv, nf, nr, uploaded, st):
        trig = ctx.triggered_id
        uploaded = copy.deepcopy(uploaded or {})
        uploaded.setdefault("vehicles", {})
        uploaded.setdefault("models", {})
        st = state.check_state(st)
        if trig == ids.UPLOAD_VEHICLE:
            raw = cache.decode_upload(cv, nv)
            car = dv.Vehicle.from_json_text(raw.decode("utf-8", errors="replace"), nv or "vehicle")
            key = cache.put_bytes("vehicle", raw, nv or "vehicle.json")
            uploaded["vehicles"][key] = Path(nv or "vehicle").stem
            new = dict(copy.deepcopy(st), vehicle=car.to_dict(), vehicle_key=key)
        else:
            _need("dampers")
            axle = "front" if trig == ids.UPLOAD_MODEL_FRONT else "rear"
            contents, name = (cf, nf) if axle == "front" else (cr, nr)
            raw = cache.decode_upload(contents, name)
            model = dv.DamperModel.from_csv_text(raw, source=name or "model.csv")   # validates
            key = cache.put_bytes("model", raw, name or "model.csv")
            uploaded["models"][key] = f"{model.name} ({Path(name or 'model').stem})"
            new = state.with_model(st, axle, key)
        opts = state.file_options(uploaded)
        _ok()
        return (uploaded, opts["vehicles"], opts["models"], opts["models"],
                {"state": new, "nonce": time.time()})

    @app.callback(Output(ids.STORE_LOG_KEY, "data"), Output(ids.HIST_SOURCE, "value"),
                  Output(ids.HIST_PICK, "value"),
                  Input(ids.UPLOAD_LOG, "contents"), State(ids.UPLOAD_LOG, "filename"),
                  prevent_initial_call=True)
    def upload_log(contents, filename):
        _need("logs")
        raw = cache.decode_upload(contents, filename)
        key = cache.put_bytes("upload", raw, filename or "log.csv")
        load_log(key)                                # parse now: errors show before anything moves
        _ok()
        return key, "log", "all"

    # ---- error banner --------------------------------------------------------------------------
    @app.callback(Output(ids.ALERT_ERROR, "children"), Input(ids.ALERT_ERROR, "n_clicks"),
                  prevent_initial_call=True)
    def dismiss_error(_n):
        return ""


# ------------------------------------------------------------------------------------------------
# helpers used by the callbacks (pure)
# ------------------------------------------------------------------------------------------------
def _convert_direct(st, at):
    if at not in ("damper", "wheel"):
        raise DampvizError(f"direct values must be 'at the damper' or 'at the wheel', got {at!r}")
    if at == st["direct"]["at"]:
        raise PreventUpdate
    car = state.vehicle_of(st)
    new = copy.deepcopy(st)
    for axle in ids.AXLES:
        mr = car.mr(axle)
        for p in state.DAMPER_PARAMS:
            v = new["direct"][axle][p]
            if p.startswith("c_"):
                new["direct"][axle][p] = v * mr * mr if at == "wheel" else v / (mr * mr)
            else:
                new["direct"][axle][p] = v / mr if at == "wheel" else v * mr
    new["direct"]["at"] = at
    return new


def _marks(lo, hi):
    span = max(hi - lo, 1)
    step = 1 if span <= 12 else (2 if span <= 24 else 5)
    marks = {str(i): str(i) for i in range(lo, hi + 1, step)}
    marks[str(hi)] = str(hi)
    return marks


def _state_outputs(new, old, sync_sliders, sync_direct, sync_vehicle, clicks_ok):
    out = [new]
    if clicks_ok:
        axle_ids = [o["id"] for o in ctx.outputs_list[1]]
        corner_ids = [o["id"] for o in ctx.outputs_list[5]]
        if sync_sliders:
            def rng(i):
                axle = i.get("axle") or ids.CORNER_AXLE[i["corner"]]
                return new["ranges"][axle][i["adjuster"]]

            def val(i):
                corner = ids.AXLE_CORNERS[i["axle"]][0] if "axle" in i else i["corner"]
                return new["clicks"][corner][i["adjuster"]]
            for group in (axle_ids, corner_ids):
                out += [[val(i) for i in group], [rng(i)[0] for i in group],
                        [rng(i)[1] for i in group], [_marks(*rng(i)) for i in group]]
        else:
            for group in (axle_ids, corner_ids):
                out += [[no_update] * len(group)] * 4
    n_direct = len(ctx.outputs_list[9 if clicks_ok else 1])
    n_veh = len(ctx.outputs_list[10 if clicks_ok else 2])
    if sync_direct:
        d_ids = [o["id"] for o in ctx.outputs_list[9 if clicks_ok else 1]]
        out.append([round(new["direct"][i["axle"]][i["param"]] *
                          (1000.0 if i["param"].startswith("v_") else 1.0), 3) for i in d_ids])
    else:
        out.append([no_update] * n_direct)
    if sync_vehicle:
        v_ids = [o["id"] for o in ctx.outputs_list[10 if clicks_ok else 2]]
        out.append([state.vehicle_display_value(new["vehicle"], i["field"]) for i in v_ids])
    else:
        out.append([no_update] * n_veh)
    full = sync_sliders and sync_direct and sync_vehicle
    out.append(new["mode"] if full or new["mode"] != old["mode"] else no_update)
    out.append((["on"] if new["per_corner"] else []) if full else no_update)
    out.append(new["models"]["front"] if new["models"]["front"] != old["models"]["front"]
               else no_update)
    out.append(new["models"]["rear"] if new["models"]["rear"] != old["models"]["rear"]
               else no_update)
    out.append(new.get("vehicle_key") if new.get("vehicle_key") != old.get("vehicle_key")
               else no_update)
    out.append(new["direct"]["at"] if new["direct"]["at"] != old["direct"]["at"] else no_update)
    return tuple(out)


def _setup_label(st):
    if st["mode"] == "direct":
        return "direct mode"
    c = st["clicks"]
    return "front " + "/".join(str(c["FL"][a]) for a in ids.ADJUSTERS) + \
        ", rear " + "/".join(str(c["RL"][a]) for a in ids.ADJUSTERS)


def _road_of_metrics(m):
    return state.road_of({"road": m["road"], "road_speed_kmh": m["road_speed_kmh"]})


def _signature(m):
    return [m["vehicle"], m["road"], m["road_speed_kmh"], m["r_method"], m["g"]]


def rmap_grid(c_now, n=71):
    """71 values of damping at the wheel [N·s/m] for one axis of the R map: the thesis' 1000 to
    8000, stretched to 10 % beyond the current coefficient (rounded up to 1000) when it is
    higher, so the current point is always on the map."""
    top = max(8000.0, float(np.ceil(1.1 * float(c_now) / 1000.0) * 1000.0))
    return np.linspace(1000.0, top, n)


def rmap_figure_of(rm, m):
    """The R map figure of a stored map and the current metrics."""
    if not rm or not m:
        return figures.empty_figure("press “Compute R map 71 × 71”")
    cmap = dv.CriterionMap(c_front_grid=np.asarray(rm["c_front"]),
                           c_rear_grid=np.asarray(rm["c_rear"]), front=np.asarray(rm["front"]),
                           rear=np.asarray(rm["rear"]), method=rm["method"],
                           method_label=rm["method_label"])
    fig = figures.rmap_figure(cmap, m["c_eq"])
    notes = []
    if rm["signature"] != _signature(m):
        notes.append("map computed for another vehicle/road/method: recompute")
    if not (cmap.c_front_grid[0] <= m["c_eq"]["front"] <= cmap.c_front_grid[-1] and
            cmap.c_rear_grid[0] <= m["c_eq"]["rear"] <= cmap.c_rear_grid[-1]):
        notes.append("current point outside the map: recompute to include it")
    if notes:
        fig.add_annotation(text="; ".join(notes), x=0.5, y=1.0, xref="paper", yref="paper",
                           showarrow=False, bgcolor="#fff3cd", font=dict(color="#7a4d00"))
    return fig


def road_title(m):
    """Short road name for titles; ISO roads with the speed in km/h as typed (the core's label
    gives m/s to 4 decimals, "at 41.6667 m/s")."""
    if str(m.get("road", "")).startswith("iso8608-"):
        return f"ISO 8608 class {m['road'][-1]} at {float(m['road_speed_kmh']):g} km/h"
    return m["road_label"].split(":")[0]


def _method_title(m):
    return (f"method “{m['r_method']}”, road {road_title(m)}, "
            f"g = {m['g']:g} m/s²")


@functools.lru_cache(maxsize=32)
def _frf_cached(vehicle_json, c_f, c_r, xscale_key):
    car = dv.Vehicle.from_dict(json.loads(vehicle_json), "vehicle")
    f = F_LOG if xscale_key == "log" else F_LIN
    half = dv.half_car_frf(car, c_f, c_r, f)
    quarter = {"front": dv.quarter_car_frf(car, c_f, f, axle="front"),
               "rear": dv.quarter_car_frf(car, c_r, f, axle="rear")}
    modes = dv.half_car_modes(car, c_f, c_r)
    return figures.frf_series(half, quarter), modes


def frf_of(m, f):
    """({dof: complex FRF}, Modes) of the metrics' vehicle and equivalent coefficients."""
    key = "log" if f is F_LOG else "linear"
    return _frf_cached(json.dumps(m["vehicle"], sort_keys=True), float(m["c_eq"]["front"]),
                       float(m["c_eq"]["rear"]), key)


@functools.lru_cache(maxsize=64)
def _sweep_cached(vehicle_json, road, speed_kmh, method, g, swept, held, top):
    """One R sweep for the plot: every 100 N·s/m, refined every 10 N·s/m within ±100 of the
    coarse optimum (R is smooth in c, so the curve is exact at its points and the optimum is
    found to 10 N·s/m at a third of the cost of a uniform 20 N·s/m grid). Pure function of its
    arguments, memoised so that moving a front slider only recomputes the rear-tyre sweep."""
    import dataclasses

    car = dv.Vehicle.from_dict(json.loads(vehicle_json), "vehicle")
    kw = dict(road=_road_of_metrics({"road": road, "road_speed_kmh": speed_kmh}), method=method,
              swept=swept, held_c_wheel=held, g=g)
    coarse = dv.criterion_sweep(car, np.arange(500.0, top + 1.0, 100.0), **kw)
    c0 = coarse.c_opt_front if swept == "front" else coarse.c_opt_rear
    fine_grid = np.arange(max(c0 - 100.0, 100.0), c0 + 101.0, 10.0)
    fine = dv.criterion_sweep(car, fine_grid, **kw)
    c = np.concatenate([coarse.c_grid, fine.c_grid])
    c, idx = np.unique(c, return_index=True)
    front = np.concatenate([coarse.front, fine.front])[idx]
    rear = np.concatenate([coarse.rear, fine.rear])[idx]
    i_f, i_r = int(np.argmin(front)), int(np.argmin(rear))
    return dataclasses.replace(coarse, c_grid=c, front=front, rear=rear,
                               c_opt_front=float(c[i_f]), c_opt_rear=float(c[i_r]),
                               r_min_front=float(front[i_f]), r_min_rear=float(rear[i_r]))


@functools.lru_cache(maxsize=64)
def _cpl_sweep_cached(vehicle_json, mode, swept, held, top):
    """Linear CPL_rms of the swept axle over damping at the wheel, the other axle held [N]."""
    car = dv.Vehicle.from_dict(json.loads(vehicle_json), "vehicle")
    grid = np.arange(500.0, top + 1.0, 100.0)
    other = np.full_like(grid, held)
    if swept == "front":
        r = dv.seven_post_cpl(car, c_front_wheel=grid, c_rear_wheel=other, mode=mode,
                              method="linear")
        return grid, np.asarray(r.cpl_front_n)
    r = dv.seven_post_cpl(car, c_front_wheel=other, c_rear_wheel=grid, mode=mode, method="linear")
    return grid, np.asarray(r.cpl_rear_n)


def sweeps_of(m):
    """(front sweep with the rear held, rear sweep with the front held)."""
    top = float(np.ceil(max(8000.0, 1.25 * max(m["c_eq"]["front"], m["c_eq"]["rear"])) / 1000.0)
                * 1000.0)
    key = (json.dumps(m["vehicle"], sort_keys=True), m["road"], float(m["road_speed_kmh"]),
           m["r_method"], float(m["g"]))
    fs = _sweep_cached(*key, "front", float(m["c_eq"]["rear"]), top)
    rs = _sweep_cached(*key, "rear", float(m["c_eq"]["front"]), top)
    return fs, rs


def eq_info_text(m):
    info = m.get("eq_info") or {}
    src = info.get("source", "?")
    v = info.get("v_rms_m_s")
    vtxt = f" at {v * 1000:.1f} mm/s RMS at the damper" if v else ""
    return (f"Linear models use the equivalent linear coefficient of the clicked dampers "
            f"(source: {src}{vtxt}): front {m['c_eq']['front']:.0f} N·s/m, rear "
            f"{m['c_eq']['rear']:.0f} N·s/m at the wheel (mean of left and right).") \
        if m.get("mode") == "clicks" else (
            f"Direct mode: front {m['c_eq']['front']:.0f} N·s/m, rear {m['c_eq']['rear']:.0f} "
            f"N·s/m at the wheel (equivalent linear, source: {src}{vtxt}).")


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


def summary_children(m, bm, lap, blap):
    """Children of the always-visible summary strip."""
    if not m:
        return "…"
    items = []

    def item(label, cur, base, fmt, unit="", colour="", better_low=True, target=None,
             delta_unit=None):
        items.append(html.Div(className=f"sum-item {colour}", children=[
            html.Span(label, className="lab"), *_delta(cur, base, fmt, unit, better_low,
                                                       target, delta_unit)]))

    items.append(html.Div(className="sum-item", children=[
        html.Span("R method", className="lab"), html.Span(m["r_method"], className="val")]))
    item("R front", m["r"]["front"], bm["r"]["front"] if bm else None, ".4f", "", "front")
    item("R rear", m["r"]["rear"], bm["r"]["rear"] if bm else None, ".4f", "", "rear")
    if m.get("cpl"):
        item("CPL front (linear, heave)", m["cpl"]["front"],
             bm["cpl"]["front"] if bm and bm.get("cpl") else None, ".0f", " N", "front")
        item("CPL rear (linear, heave)", m["cpl"]["rear"],
             bm["cpl"]["rear"] if bm and bm.get("cpl") else None, ".0f", " N", "rear")
    else:
        items.append(html.Div(className="sum-item missing", children=[
            html.Span("CPL", className="lab"), html.Span("rig core not installed",
                                                         className="val")]))
    if lap and "corners" in lap:
        # an uploaded log does not move with the sliders: say that its shares are the log's
        src = " (log)" if str(lap.get("source", "")).startswith("uploaded log") else ""
        for corner in ("FL", "FR"):
            s = lap["corners"][corner]["shares"]
            bs = blap["corners"][corner]["shares"] if blap and "corners" in blap else None
            item(f"{corner} LS bump{src}", s["ls_bump"], bs["ls_bump"] if bs else None, ".1f", " %",
                 "front", target=20.0, delta_unit=" % pts")
            item(f"{corner} LS reb{src}", s["ls_rebound"], bs["ls_rebound"] if bs else None, ".1f",
                 " %", "front", target=20.0, delta_unit=" % pts")
    else:
        items.append(html.Div(className="sum-item missing", children=[
            html.Span("front LS shares", className="lab"),
            html.Span((lap or {}).get("message", "computing…"), className="val small")]))
    items.append(html.Div(className="sum-item", children=[
        html.Span("c_eq at wheel", className="lab"),
        html.Span(f"F {m['c_eq']['front']:.0f} · R {m['c_eq']['rear']:.0f} N·s/m",
                  className="val")]))
    return items


def iteration_table(table, m):
    cols = [("analysis", "analysis", None), ("c_front_opt_ns_m", "c front opt [N·s/m]", ".0f"),
            ("c_rear_opt_ns_m", "c rear opt [N·s/m]", ".0f"), ("r_front_min", "R front min", ".4f"),
            ("r_rear_min", "R rear min", ".4f")]
    head = html.Tr([html.Th(t) for _, t, _ in cols])
    rows = []
    for _, r in table.iterrows():
        cells = []
        for c, _, fmt in cols:
            v = r[c]
            cells.append(html.Td("—" if fmt and (v is None or (isinstance(v, float) and
                                                                np.isnan(v)))
                                 else (f"{v:{fmt}}" if fmt else str(v))))
        rows.append(html.Tr(cells))
    return html.Div([
        html.Div(className="table-title", children=f"Section 4.3 iteration (Table 4-2 shape) — "
                 f"{_method_title(m)}; c at the wheel"),
        html.Table(className="data-table", children=[html.Thead(head), html.Tbody(rows)])])


# column -> (header, display = SI * scale, format): one fixed precision per column
_RIG_COLUMNS = {"static_load_n": ("static load [N]", 1.0, ".0f"),
                "cpl_rms_n": ("CPL_rms [N]", 1.0, ".1f"),
                "cpl_pct": ("CPL [% of static]", 1.0, ".1f"),
                "min_load_n": ("minimum load [N]", 1.0, ".0f"),
                "airborne_pct": ("lift-off [% of time]", 1.0, ".1f"),
                "jacking_m": ("jacking, mean damper shift [mm]", 1000.0, ".2f")}


def rig_time_table(rig, mode, ms):
    pt = rig.per_tyre
    cols = list(pt.columns)
    spec = {c: _RIG_COLUMNS.get(c, (c, 1.0, ".3g")) for c in cols}
    head = html.Tr([html.Th("tyre")] + [html.Th(spec[c][0]) for c in cols])
    rows = []
    for idx, r in pt.iterrows():
        cells = [html.Td(str(idx))]
        for c in cols:
            v = r[c]
            if isinstance(v, (float, np.floating, int, np.integer)) and not isinstance(v, bool):
                v = round(float(v) * spec[c][1], 6) + 0.0          # no "-0.00"
                cells.append(html.Td(f"{v:{spec[c][2]}}"))
            else:
                cells.append(html.Td(str(v)))
        rows.append(html.Tr(cells))
    return html.Div([
        html.Div(className="table-title", children=(
            f"Time-domain CPL of the clicked non-linear dampers, {mode} sweep — CPL_rms front "
            f"{rig.cpl_front_n:.0f} N ({rig.cpl_front_pct:.1f} %), rear {rig.cpl_rear_n:.0f} N "
            f"({rig.cpl_rear_pct:.1f} %) · {ms:.0f} ms. dampviz's rig is not the thesis' "
            f"commercial one: its optima need not equal Table 5-1.")),
        html.Table(className="data-table", children=[html.Thead(head), html.Tbody(rows)])])


def _curve_dict(st, at):
    car = state.vehicle_of(st)
    dampers = state.corner_dampers(st, car)
    curves, dyno = {}, {}
    corners = ids.CORNERS if st["per_corner"] or st["mode"] == "clicks" and (
        st["clicks"]["FL"] != st["clicks"]["FR"] or st["clicks"]["RL"] != st["clicks"]["RR"]) \
        else ("FL", "RL")
    for k in corners:
        axle = ids.CORNER_AXLE[k]
        mr = car.mr(axle)
        dyno_pts = None
        if st["mode"] == "clicks":
            dyno_pts = state.load_model(st["models"][axle]).dyno_points_at(st["clicks"][k])
        c = dv.damper_curves(dampers[k], mr, v_max_m_s=0.3, dyno_points=dyno_pts) \
            if hasattr(dv, "damper_curves") else _curves_mod().damper_curves(
                dampers[k], mr, v_max_m_s=0.3, dyno_points=dyno_pts)
        label = k if len(corners) == 4 else f"{axle} (L = R)"
        colour = figures.CORNER_COLOURS[k] if len(corners) == 4 else figures.AXLE_COLOURS[axle]
        if at == "damper":
            v, f, kv, kf = c.v_damper_m_s, c.force_damper_n, c.knees_damper_m_s, c.knees_damper_n
            dv_, df_ = c.dyno_v_damper_m_s, c.dyno_f_damper_n
        else:
            v, f, kv, kf = c.v_wheel_m_s, c.force_wheel_n, c.knees_wheel_m_s, c.knees_wheel_n
            dv_, df_ = c.dyno_v_wheel_m_s, c.dyno_f_wheel_n
        curves[label] = {"v": v, "f": f, "knees": list(zip(kv, kf)), "colour": colour}
        if len(dv_):
            dyno[label] = (dv_, df_, colour)
    return car, curves, dyno


def _curves_mod():
    import dampviz.damper as dmod
    return dmod


def curves_figure(st, base, at, units):
    state.check_state(st)
    car, curves, dyno = _curve_dict(st, at)
    bcurves = None
    if base:
        state.check_state(base)
        bcurves = _curve_dict(base, at)[1]
    nb = getattr(dv, "nowlan_bands", None) or _curves_mod().nowlan_bands
    bands = {}
    for axle, corner in (("front", "FL"), ("rear", "RL")):
        d = state.corner_dampers(st, car)[corner]
        b = nb(car, axle=axle, v_knee_bump_m_s=d.v_knee_bump, v_knee_rebound_m_s=d.v_knee_rebound,
               v_max_m_s=0.3)
        if at == "damper":
            v, lo, hi = b.v_damper_m_s, b.force_lo_damper_n, b.force_hi_damper_n
        else:
            v, lo, hi = b.v_wheel_m_s, b.force_lo_wheel_n, b.force_hi_wheel_n
        pos, neg = v >= 0, v <= 0
        label = axle if axle == "front" else "rear (front ranges applied, assumption)"
        bands[label] = ({"bump": (v[pos], lo[pos], hi[pos]), "rebound": (v[neg], lo[neg], hi[neg])},
                        figures.AXLE_COLOURS[axle])
    return figures.damper_curves_figure(curves, bcurves, dyno, bands, at, units)


def _f1(v):
    """One decimal without a negative zero ("-0.0")."""
    return f"{round(float(v), 1) + 0.0:.1f}"


def _signed(v, digits):
    """Signed fixed-point text without a negative zero ("-0.00" -> "+0.00")."""
    return f"{round(float(v), digits) + 0.0:+.{digits}f}"


def verdict_children(lap):
    out = []
    for corner in ids.CORNERS:
        v = lap["corners"][corner].get("verdict")
        axle = "front" if corner[0] == "F" else "rear"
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


def vehicle_note(st):
    """Line under the vehicle selector naming what the vehicle panel changed from the file
    ("" when nothing), so the selector's file name is never taken for the vehicle in use."""
    edits = state.vehicle_edits(st)
    if not edits:
        return ""
    return "edited in the vehicle panel: " + "; ".join(
        f"{label} {a:g} → {b:g}{'' if unit == '-' else ' ' + unit}"
        if a is not None and b is not None else
        f"{label} {a} → {b}" for label, a, b, unit in edits)


def zone_options(has_a_lat=True):
    """v_zone selector options; "from the log's a_lat" is disabled when the data has no a_lat."""
    from .layout import ZONE_OPTIONS

    return [dict(o, disabled=True, label=o["label"] + " (no a_lat in this log)")
            if o["value"] == "a_lat" and not has_a_lat else o for o in ZONE_OPTIONS]


def resim_children(setup, pick="all", zone="roll"):
    """Front click sensitivities by re-simulation (same lap/segment and v_zone as the view) and
    the verdict that uses them."""
    t0 = time.perf_counter()
    kw = {**_pick_kwargs(pick), "car": setup.vehicle, "dampers": setup}
    sens = dv.click_sensitivities(setup, target="front", zone_m_s=zone, **kw)
    sv = {adj: s.for_verdict() for adj, s in sens.items()}
    hist = dv.damper_histogram(dv.simulate_lap(setup), zone_m_s=zone, sensitivity=sv, **kw)
    rows = []
    for adj in ids.ADJUSTERS:
        d = sv[adj]
        rows.append(html.Tr([html.Td(ids.ADJUSTER_LABELS[adj]),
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


def zone_fields(st, front, rear, auto):
    """New values of the typed v_zone fields [mm/s at the damper] for the state's vehicle.

    ``auto`` holds the section 6.1 roll velocities last written into the fields
    (``dv.roll_damper_velocity`` of the vehicle then). A field still showing that value (or
    empty) takes the current vehicle's roll velocity; a field the user typed something else into
    keeps it. Returns (front, rear, new auto), ``no_update`` where a field keeps its value;
    raises PreventUpdate when the vehicle's roll velocities did not change."""
    state.check_state(st)
    new = state.default_zone_mm_s(state.vehicle_of(st))
    auto = auto if isinstance(auto, dict) else {}
    if all(auto.get(a) == new[a] for a in ids.AXLES):
        raise PreventUpdate                          # slider moves: nothing to follow

    def follow(value, axle):
        was = auto.get(axle)
        untouched = value is None or (isinstance(value, (int, float)) and was is not None and
                                      abs(float(value) - float(was)) < 0.05)
        return new[axle] if untouched else no_update
    return follow(front, "front"), follow(rear, "rear"), new


def zone_text(zones):
    """v_zone per axle, or per corner where left and right differ; "bump / rebound" where they
    differ. ``zones``: {corner: [v_rebound, v_bump]} [m/s at the damper]."""
    def one(v):
        if abs(v[0] - v[1]) < 5e-5:
            return f"{v[1] * 1000:.1f}"
        return f"bump {v[1] * 1000:.1f} / rebound {v[0] * 1000:.1f}"
    parts = []
    for axle, (left, right) in (("front", ("FL", "FR")), ("rear", ("RL", "RR"))):
        zl, zr = zones.get(left), zones.get(right)
        if zl is None or zr is None:
            continue
        if np.allclose(zl, zr, rtol=0, atol=5e-5):
            parts.append(f"{axle} {one(zl)}")
        else:
            parts.append(f"{left} {one(zl)}, {right} {one(zr)}")
    return ", ".join(parts) + " mm/s"


def hist_info_text(lap):
    parts = [lap["source"]]
    if lap.get("selection"):
        parts.append(lap["selection"])
    if lap.get("lap_time_s"):
        parts.append(f"lap time {lap['lap_time_s']:.2f} s")
    if lap.get("zones"):
        parts.append(f"v_zone at the damper {zone_text(lap['zones'])} "
                     f"({lap.get('zone_source', '')})")
    if lap.get("compute_ms"):
        parts.append(f"lap + histogram {lap['compute_ms']:.0f} ms")
    for w in lap.get("warnings", []):
        parts.append(f"⚠ {w}")
    return " · ".join(parts)


def setup_table(setup, st):
    rows = []
    head = ["corner", "clicks LSB/HSB/LSR/HSR", "c LSB/HSB/LSR/HSR at damper [N·s/m]",
            "c LSB/HSB/LSR/HSR at wheel [N·s/m]", "knees bump/reb at damper [mm/s]", "MR [-]",
            "wheel rate [N/mm]", "ζ LSB/HSB/LSR/HSR [-]"]
    for k in ids.CORNERS:
        c = setup.corner(k)
        d, w = c.damper_at_damper, c.damper_at_wheel
        coef = lambda x: " / ".join(f"{getattr(x, p):.0f}" for p in state.DAMPER_PARAMS[:4])  # noqa: E731
        clicks = " / ".join(str(c.clicks[a]) for a in ids.ADJUSTERS) if c.clicks else "direct"
        zr = c.damping_ratios or {}
        zeta = " / ".join(f"{float(zr[a]):.2f}" for a in ids.ADJUSTERS if a in zr) or "—"
        rows.append(html.Tr([html.Td(k), html.Td(clicks), html.Td(coef(d)), html.Td(coef(w)),
                             html.Td(f"{d.v_knee_bump * 1000:.0f} / {d.v_knee_rebound * 1000:.0f}"),
                             html.Td(f"{c.mr:.3f}"), html.Td(f"{c.k_wheel_n_m / 1000:.1f}"),
                             html.Td(zeta)]))
    car = setup.vehicle
    return html.Div([
        html.Div(className="table-title", children=f"Setup sheet — {car.name}; models front "
                 f"{_model_name(setup, 'front')}, rear {_model_name(setup, 'rear')}"),
        html.Table(className="data-table", children=[html.Thead(html.Tr([html.Th(h) for h in head])),
                                                     html.Tbody(rows)])])


def _setup_model(setup, axle):
    for attr in (f"{axle}_model", f"model_{axle}"):
        if hasattr(setup, attr):
            return getattr(setup, attr)
    models = getattr(setup, "models", None)
    if isinstance(models, dict):
        return models.get(axle)
    return None


def _model_name(setup, axle):
    m = _setup_model(setup, axle)
    return "direct" if m is None else m.name


def _available_models(uploaded):
    out = {}
    for p in state.model_files():
        out[f"file:{p.name}"] = state.load_model(f"file:{p.name}")
    for key in (uploaded or {}).get("models", {}):
        try:
            out[key] = state.load_model(key)
        except DampvizError:
            continue                                 # expired from the cache: not offered
    return out


def vehicle_key_for(car, uploaded, sheet_name):
    """Selector key of a vehicle that came with a setup sheet (``uploaded`` is updated in place).

    A shipped ``data/vehicles`` file or an earlier upload that holds the same vehicle is reused;
    otherwise the vehicle goes into the upload cache as JSON and is offered as
    "<vehicle name> (from sheet <file>)".
    """
    for p in state.vehicle_files():
        key = f"file:{p.name}"
        if state.load_vehicle(key) == car:
            return key
    for key in uploaded.get("vehicles", {}):
        try:
            if state.load_vehicle(key) == car:
                return key
        except DampvizError:
            continue                                 # expired from the cache
    raw = json.dumps(car.to_dict(), indent=1).encode("utf-8")
    slug = re.sub(r"[^A-Za-z0-9]+", "_", car.name).strip("_") or "vehicle"
    key = cache.put_bytes("vehicle", raw, f"{slug}.json")
    uploaded.setdefault("vehicles", {})[key] = f"{car.name} (from sheet {Path(sheet_name).name})"
    return key


def sheet_filename(setup):
    slug = re.sub(r"[^A-Za-z0-9]+", "_", setup.vehicle.name).strip("_") or "vehicle"
    return f"setup_{slug}_{_dt.datetime.now():%Y-%m-%d_%H%M}.csv"


def setup_csv_text(setup, m, lap, notes):
    """The setup sheet CSV text, with the analysis results of the views in labelled columns."""
    results = {}
    if m:
        results[f"R_{m['r_method']}_g{m['g']:g}"] = {"front": m["r"]["front"],
                                                      "rear": m["r"]["rear"]}
        results["R_road"] = m["road_label"]
        if m.get("cpl"):
            results["CPL_linear_heave_n"] = {"front": m["cpl"]["front"], "rear": m["cpl"]["rear"]}
            results["CPL_linear_heave_pct"] = {"front": m["cpl"]["front_pct"],
                                               "rear": m["cpl"]["rear_pct"]}
    if lap and "corners" in lap:
        for zone in ("ls_bump", "hs_bump", "ls_rebound", "hs_rebound"):
            results[f"hist_{zone}_pct"] = {k: c["shares"][zone] for k, c in lap["corners"].items()}
        results["hist_source"] = lap["source"]
        results["hist_selection"] = lap.get("selection") or "whole log"
        if lap.get("zones"):
            results["hist_v_zone"] = f"{zone_text(lap['zones'])} at the damper " \
                                     f"({lap.get('zone_source', '')})"
    return setup.to_csv(None, results=results or None, notes=notes)
