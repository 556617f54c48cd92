"""Seven-post rig views of the dashboard: CPL per click (time domain) and the section 5.2 iteration.

Pure builders: the core's results (``dv.cpl_click_steps``, ``dv.cpl_iteration``,
``dv.thesis_table_5_1``) to JSON-ready dicts (kept in ``dcc.Store``) and from those to tables.
No user state here; the callbacks stay thin.
"""

from __future__ import annotations

import json
import math
import time

from dash import html

import dampviz as dv
from dampviz.errors import DampvizError

from . import ids, state

RIG_MODES = ("heave", "pitch", "roll", "warp")


def _check_mode(mode):
    if mode not in RIG_MODES:
        raise DampvizError(f"rig mode must be heave, pitch, roll or warp, got {mode!r}")
    return mode


# ------------------------------------------------------------------------------------------------
# CPL per click
# ------------------------------------------------------------------------------------------------
def click_steps_key(st, mode) -> str:
    """What a CPL-per-click result depends on: vehicle, damper models, clicks and rig mode (a
    JSON string, compared to mark a stored table stale when the sliders move)."""
    return json.dumps({"vehicle": st["vehicle"], "models": st["models"], "clicks": st["clicks"],
                       "mode": st["mode"], "rig_mode": mode}, sort_keys=True)


def click_step_targets(st):
    """(target, adjuster) pairs to step: per axle where left and right share the click, per
    corner where they differ (an axle step would move both corners to the same click)."""
    out = []
    for axle in ids.AXLES:
        left, right = ids.AXLE_CORNERS[axle]
        for adj in ids.ADJUSTERS:
            if st["clicks"][left][adj] == st["clicks"][right][adj]:
                out.append((axle, adj))
            else:
                out += [(left, adj), (right, adj)]
    return out


def _finite_or_none(x):
    return None if x is None or not math.isfinite(float(x)) else float(x)


def compute_click_steps(st, mode="heave") -> dict:
    """Time-domain CPL one click harder and one click softer of every adjuster of the state.

    Calls ``dv.cpl_click_steps`` with the current click and its in-range neighbours only.
    Returns {"key", "mode", "ms", "rows": [{"target", "adjuster", "current", "harder":
    [dF, dR] or None, "softer": [dF, dR] or None}]} with ΔCPL_rms of the front and rear axles [N].
    """
    state.check_state(st)
    _check_mode(mode)
    if st["mode"] != "clicks":
        raise DampvizError("CPL per click needs click mode: direct mode has no clicks to step")
    setup = state.build_setup(st)
    t0 = time.perf_counter()
    rows = []
    for target, adj in click_step_targets(st):
        corner = ids.AXLE_CORNERS[target][0] if target in ids.AXLES else target
        lo, hi = st["ranges"][ids.CORNER_AXLE[corner]][adj]
        cur = int(st["clicks"][corner][adj])
        clicks = [c for c in (cur - 1, cur, cur + 1) if lo <= c <= hi]
        res = dv.cpl_click_steps(setup, target, adj, clicks=clicks, mode=mode)
        row = {"target": target, "adjuster": adj, "current": cur}
        for direction in ("harder", "softer"):
            eff = res.effect(direction)
            row[direction] = None if eff is None or _finite_or_none(eff[0]) is None else [
                float(eff[0]), float(eff[1])]
        rows.append(row)
    return {"key": click_steps_key(st, mode), "mode": mode, "rows": rows,
            "ms": 1000.0 * (time.perf_counter() - t0)}


def _own(row):
    """Index of the adjuster's own axle in a [ΔCPL front, ΔCPL rear] pair."""
    return 0 if row["target"] in ("front", "FL", "FR") else 1


def better_direction(row):
    """"harder", "softer" or None (neither lowers the CPL of the adjuster's own axle)."""
    own = _own(row)
    best, best_d = None, 0.0
    for direction in ("harder", "softer"):
        d = row.get(direction)
        if d is not None and d[own] < best_d:
            best, best_d = direction, d[own]
    return best


def _signed0(v):
    return f"{round(float(v), 1) + 0.0:+.1f}"


def click_steps_children(data, st, mode):
    """The CPL-per-click table of a stored result, marked stale when the setup or rig mode moved
    since it was computed; an explanation in direct mode."""
    if st is not None and st.get("mode") == "direct":
        return html.Div(className="hint-box", children=(
            "CPL per click: direct mode has no clicks (the coefficients are typed). Switch to "
            "clicks to see which way one click helps."))
    if not data:
        return html.Div(className="hint-box", children=(
            "Press “CPL per click (time domain)”: simulates the sweep one click harder and one "
            "click softer for each of the 8 adjusters (≈ 1 s)."))
    stale = st is None or click_steps_key(st, mode) != data.get("key")
    head = html.Tr([html.Th("adjuster"), html.Th("click now"),
                    html.Th("ΔCPL front [N] harder"), html.Th("ΔCPL rear [N] harder"),
                    html.Th("ΔCPL front [N] softer"), html.Th("ΔCPL rear [N] softer"),
                    html.Th("better")])
    body = []
    for row in data["rows"]:
        best = better_direction(row)
        axle = "front" if row["target"] in ("front", "FL", "FR") else "rear"
        name = row["target"] if row["target"] not in ids.AXLES else axle
        cells = [html.Td(f"{name} {ids.ADJUSTER_LABELS[row['adjuster']]}",
                         className=f"axle-{axle}"),
                 html.Td(str(row["current"]))]
        for direction in ("harder", "softer"):
            d = row.get(direction)
            for i in (0, 1):
                if d is None:
                    cells.append(html.Td("end of range", className="muted"))
                    continue
                cls = "good" if d[i] < 0 else ("bad" if d[i] > 0 else "")
                if direction == best and i == _own(row):
                    cls += " best"
                cells.append(html.Td(_signed0(d[i]), className=cls.strip()))
        cells.append(html.Td(f"1 click {best}" if best else "keep", className="best-dir"))
        body.append(html.Tr(cells))
    title = (f"CPL per click (time domain, {data['mode']} sweep): change of the axle CPL_rms "
             f"one click harder (click − 1) and softer (click + 1) · {data['ms']:.0f} ms. "
             f"Highlighted: the direction that lowers the adjuster's own axle's CPL.")
    children = [html.Div(className="table-title", children=title)]
    if stale:
        children.append(html.Div(className="stale-note", children=(
            "stale: the setup or rig mode changed since this was computed; press the button "
            "again")))
    children.append(html.Table(className="data-table clicksteps" + (" stale" if stale else ""),
                               children=[html.Thead(head), html.Tbody(body)]))
    return html.Div(children)


# ------------------------------------------------------------------------------------------------
# section 5.2 iteration next to Table 5-1
# ------------------------------------------------------------------------------------------------
def iteration_key(vehicle, mode) -> str:
    return json.dumps({"vehicle": vehicle, "rig_mode": mode}, sort_keys=True)


def compute_cpl_iteration(vehicle, mode="heave") -> dict:
    """``dv.cpl_iteration`` of a vehicle dict, JSON-ready: {"key", "mode", "ms", "note",
    "rows": [{analysis, c_front_opt_wheel_ns_m, c_rear_opt_wheel_ns_m, cpl_front_n, cpl_rear_n,
    cpl_front_pct, cpl_rear_pct}]}."""
    _check_mode(mode)
    car = dv.Vehicle.from_dict(vehicle, "vehicle")
    t0 = time.perf_counter()
    it = dv.cpl_iteration(car, mode=mode)
    rows = [{k: (v if isinstance(v, str) else float(v)) for k, v in r.items()}
            for r in it.table.to_dict("records")]
    return {"key": iteration_key(vehicle, mode), "mode": mode, "rows": rows, "note": it.note,
            "ms": 1000.0 * (time.perf_counter() - t0)}


def iteration_children(data, vehicle=None, mode=None):
    """dampviz's section 5.2 table next to the thesis' Table 5-1 (one table, the two column groups
    side by side, row by row), with ``dv.TABLE_5_1_NOTE``; marked stale when the vehicle or the
    rig mode changed since it was computed."""
    if not data:
        return html.Div(className="hint-box", children=(
            "Press “Run section 5.2 iteration”: the thesis' iterative CPL procedure on dampviz's "
            "rig (linear, ≈ 0.3 s), shown next to Table 5-1. " + dv.TABLE_5_1_NOTE))
    thesis = dv.thesis_table_5_1().to_dict("records")
    group = html.Tr([html.Th(""), html.Th(f"dampviz, {data['mode']} sweep (linear)", colSpan=4,
                                          className="grp"),
                     html.Th("thesis Table 5-1 (commercial rig)", colSpan=4, className="grp")])
    head = html.Tr([html.Th("analysis")] + [html.Th(h) for h in (
        "c front opt [N·s/m]", "c rear opt [N·s/m]", "CPL front [N]", "CPL rear [N]",
        "c front opt [N·s/m]", "c rear opt [N·s/m]", "CPL front", "CPL rear")])
    body = []
    for k, r in enumerate(data["rows"]):
        t = thesis[k] if k < len(thesis) else None
        cells = [html.Td(r["analysis"]), html.Td(f"{r['c_front_opt_wheel_ns_m']:.0f}"),
                 html.Td(f"{r['c_rear_opt_wheel_ns_m']:.0f}"),
                 html.Td(f"{r['cpl_front_n']:.1f}", title=f"{r['cpl_front_pct']:.1f} % of static"),
                 html.Td(f"{r['cpl_rear_n']:.1f}", title=f"{r['cpl_rear_pct']:.1f} % of static")]
        if t is not None and t["analysis"] == r["analysis"]:
            cells += [html.Td(f"{t['c_front_opt_wheel_ns_m']:.0f}", className="thesis"),
                      html.Td(f"{t['c_rear_opt_wheel_ns_m']:.0f}", className="thesis"),
                      html.Td(f"{t['cpl_front']:.1f}", className="thesis"),
                      html.Td(f"{t['cpl_rear']:.1f}", className="thesis")]
        else:
            cells += [html.Td("—", className="thesis muted") for _ in range(4)]
        body.append(html.Tr(cells))
    stale = vehicle is not None and iteration_key(vehicle, mode) != data.get("key")
    children = [html.Div(className="table-title", children=(
        f"Section 5.2 iteration (Table 5-1 shape): optimum damping at the wheel and minimum "
        f"CPL_rms · {data['ms']:.0f} ms"))]
    if stale:
        children.append(html.Div(className="stale-note", children=(
            "stale: the vehicle or rig mode changed since this was computed; press the button "
            "again")))
    children += [html.Table(className="data-table iteration" + (" stale" if stale else ""),
                            children=[html.Thead([group, head]), html.Tbody(body)]),
                 html.Div(className="note-5-1", children=data.get("note") or dv.TABLE_5_1_NOTE)]
    return html.Div(className="iteration-5-2", children=children)
