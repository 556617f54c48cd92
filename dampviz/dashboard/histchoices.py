"""The histogram view's own choices (source, log, zones, bins, …) and how they are read.

Apart from the view module because the summary strip, the setup sheet and the session restore
read the same choices (:func:`hist_view`), and they must not import the whole view.
"""

from __future__ import annotations

import numpy as np
from dash import Input, State, no_update

import dampviz as dv
from dampviz.units import KMH_PER_MPH, MM_PER_IN, display

from . import fieldsi, ids, logdata, services


def view_inputs():
    """The histogram view's own choices (source, log, lap/segment, v_zone, velocity method,
    trim, bins, the log's name, the units the velocity fields show), also read by the summary
    strip: ``hist_view(*values)`` turns them into :func:`logdata.histograms`'s dict."""
    return (Input(ids.HIST_SOURCE, "value"), Input(ids.STORE_LOG_KEY, "data"),
            Input(ids.HIST_PICK, "value"), Input(ids.HIST_ZONE, "value"),
            Input(ids.HIST_ZONE_FRONT, "value"), Input(ids.HIST_ZONE_REAR, "value"),
            Input(ids.RADIO_VELOCITY_METHOD, "value"), Input(ids.STORE_TRIM, "data"),
            Input(ids.INPUT_TRIM_MIN_SPEED, "value"),
            Input(ids.INPUT_HIST_BIN_FRONT, "value"), Input(ids.INPUT_HIST_BIN_REAR, "value"),
            Input(ids.INPUT_HIST_RANGE_FRONT, "value"), Input(ids.INPUT_HIST_RANGE_REAR, "value"),
            Input(ids.STORE_LOG_NAME, "data"), Input(ids.STORE_HIST_FIELD_UNITS, "data"),
            Input(ids.HIST_COMPARE, "value"), Input(ids.STORE_LOG_COMPARE, "data"),
            Input(ids.STORE_FIELD_SI, "data"))


def view_states():
    """:func:`view_inputs` as States (the CSV export reads the same choices)."""
    return tuple(State(i.component_id, i.component_property) for i in view_inputs())


def hist_view(source, log_key, pick, zone_kind, zone_front, zone_rear, method="forward",
              trim=None, min_speed_kmh=None, bin_front=None, bin_rear=None, range_front=None,
              range_rear=None, log_name=None, field_units=None, compare="none", kept=None,
              field_si=None):
    # the velocity fields show mm/s or in/s at the damper (``field_units``): mm/s from here on,
    # the exact value behind a field that shows a rounded one (``field_si``, fieldsi.py)
    field_mm_s(None, field_units)                    # checks the units' name
    zone_front, zone_rear, bin_front, bin_rear, range_front, range_rear = (
        fieldsi.field_si(i, v, field_units, field_si, MM_PER_IN) for i, v in (
            (ids.HIST_ZONE_FRONT, zone_front), (ids.HIST_ZONE_REAR, zone_rear),
            (ids.INPUT_HIST_BIN_FRONT, bin_front), (ids.INPUT_HIST_BIN_REAR, bin_rear),
            (ids.INPUT_HIST_RANGE_FRONT, range_front), (ids.INPUT_HIST_RANGE_REAR, range_rear)))
    bins, rng = logdata.bins_arg(bin_front, bin_rear, range_front, range_rear)
    return {"source": source, "log_key": log_key, "pick": pick, "compare": compare or "none",
            "kept": kept,
            "zone": services.zone_arg(zone_kind, zone_front, zone_rear),
            "method": method or "forward", "trim": trim if source == "log" else None,
            "min_speed_kmh": fieldsi.field_si(ids.INPUT_TRIM_MIN_SPEED, min_speed_kmh,
                                              field_units, field_si, KMH_PER_MPH)
            if source == "log" else None,
            "bins": bins, "range": rng, "name": log_name, "log_name": log_name}


def field_mm_s(value, field_units=None, per=MM_PER_IN):
    """A typed field's value [mm/s, or in/s when ``field_units`` is "imperial"] in mm/s
    (anything not a number is passed on, for the checks to name). ``per``: the SI display unit
    per imperial one (default mm per in; :data:`KMH_PER_MPH` for the speed fields, km/h)."""
    if field_units not in (None, "si", "imperial"):
        raise dv.DampvizError(f"histogram fields' units must be 'si' or 'imperial', got "
                              f"{field_units!r}")
    if field_units != "imperial" or isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return value * per


def field_shown(value_mm_s, field_units=None, per=MM_PER_IN):
    """A velocity [mm/s] as a field shows it (mm/s, or in/s when ``field_units`` is
    "imperial"), to 10 significant digits as the browser converts it; ``per`` as
    :func:`field_mm_s`."""
    if (field_units != "imperial" or isinstance(value_mm_s, bool)
            or not isinstance(value_mm_s, (int, float))):
        return value_mm_s
    return float(f"{value_mm_s / per:.10g}")


def zone_fields(old_car, car, front, rear, field_units=None, memo=None):
    """New values of the typed v_zone fields [mm/s at the damper, in/s when ``field_units`` is
    "imperial"] when the vehicle changes.

    A field still showing the old vehicle's section 6.1 roll velocity (or empty) takes the new
    vehicle's; a field the user typed something else into keeps it. Returns (front, rear),
    ``no_update`` where a field keeps its value. With ``memo`` (the field store's data, a
    dict, updated in place) a new value is written rounded to the unit's resolution and its
    exact mm/s kept in ``memo`` (:func:`fieldsi.write`), as the units flip writes it."""
    was, new = services.default_zone_mm_s(old_car), services.default_zone_mm_s(car)
    exact = dict(new)
    if field_units == "imperial":                # compared and written as the fields show them
        was = {a: field_shown(v, "imperial") for a, v in was.items()}
        new = {a: field_shown(v, "imperial") for a, v in new.items()}

    def follow(value, axle):
        untouched = value is None or (isinstance(value, (int, float)) and
                                      abs(float(value) - was[axle]) < 0.05)
        if not (untouched and new[axle] != value):
            return no_update
        if memo is None:
            return new[axle]
        cid = ids.HIST_ZONE_FRONT if axle == "front" else ids.HIST_ZONE_REAR
        shown, got = fieldsi.write(cid, exact[axle], field_units, memo, MM_PER_IN)
        memo.clear()
        memo.update(got)
        return shown if shown != value else no_update
    return follow(front, "front"), follow(rear, "rear")


def zone_text(zones, units="si"):
    """v_zone per axle, or per corner where left and right differ; "bump / rebound" where they
    differ. ``zones``: {corner: [v_rebound, v_bump]} [m/s at the damper]; shown in mm/s or in/s
    (``units``)."""
    vs, vu = display("velocity", units)
    fmt = ".1f" if units == "si" else ".3f"

    def one(v):
        if abs(v[0] - v[1]) < 5e-5:
            return f"{v[1] * vs:{fmt}}"
        return f"bump {v[1] * vs:{fmt}} / rebound {v[0] * vs:{fmt}}"
    parts = []
    for axle, (left, right) in (("front", ("FL", "FR")), ("rear", ("RL", "RR"))):
        zl, zr = zones.get(left), zones.get(right)
        if zl is None or zr is None:
            continue
        if np.allclose(zl, zr, rtol=0, atol=5e-5):
            parts.append(f"{axle} {one(zl)}")
        else:
            parts.append(f"{left} {one(zl)}, {right} {one(zr)}")
    return ", ".join(parts) + f" {vu}"
