"""Optimiser tab: ``dv.optimise_clicks`` as a background job, its top candidates and
"Apply"; and the "nearest clicks" helper behind the R and rig views' "Set nearest clicks to this
optimum" buttons.

How a run goes (nothing here fires on a slider move; the sliders stay live while it runs):

1. **"Optimise"** (a plain, fast callback) reads the session and options stores and the panel's
   weights, locks, rear targets and budget, and validates them through the core
   (:class:`dampviz.ClickObjective`, the session's ``Setup``). Bad input (every adjuster locked,
   all weights zero, a negative weight, a rear target outside 0–100 %) is refused in
   ``alert-error`` before any work starts; good input becomes a request
   (:data:`ids.STORE_OPT_REQUEST`: plain inputs and a job id).
2. The request starts the Dash **background callback** (``jobs.manager()``, diskcache) that runs
   ``dv.optimise_clicks`` with a progress callback: after every candidate the progress bar shows
   the candidates of the budget, the laps simulated and the best objective so far.
3. **"Cancel"** writes the job's cancel flag into the job cache; the progress callback reads it
   and returns True, so the core stops cleanly after the current candidate and returns the best
   found so far (``cancelled=True``), which is shown and can be applied. (Dash's own ``cancel=``
   would kill the job's process and lose that best-so-far.)
4. **"Apply"** pins the session on screen as the baseline and moves the sliders to the optimum
   (through ``store-pending``, which :mod:`controls` applies like an imported setup).

The table builders are pure functions of the core's :class:`dampviz.OptimiseResult` table.
"""

from __future__ import annotations

import math
import time
import types
import uuid

import numpy as np
import pandas as pd
from dash import Input, Output, State, dcc, html, no_update

import dampviz as dv
from dampviz.errors import DampvizError

from .. import ids, jobs, messages, proposal, services
from .. import session as sess
from ..framework import View
from ..reactions import clientside
from . import gate_input

NAME = "optimise"
TAB = ids.TAB_OPTIMISE
RIG_MODES = ("heave", "pitch", "roll", "warp")
#: rows of the candidates table (the start is added below them when it is not among them)
TOP_N = 10
#: default budget of click vectors (the core's default)
DEFAULT_BUDGET = 400
MAX_BUDGET = 2000
#: how long a cancel flag stays in the job cache [s]
CANCEL_EXPIRE_S = 3600

WEIGHT_FIELDS = (
    # (id, ClickObjective field, label, default, tooltip)
    (ids.INPUT_OPT_W_CPL, "cpl_weight", "CPL weight", 1.0,
     "weight of the seven-post rig term: mean over the four tyres of CPL_rms / static load "
     "(time domain, clicked non-linear dampers, the rig mode below), relative to the start "
     "setup's [-]. 1: a 10 % lower rig CPL is worth 0.1 of objective."),
    (ids.INPUT_OPT_W_R, "r_weight", "R weight", 1.0,
     "weight of the road term: mean over the axles of the evaluation criterion R "
     "(eqs. 4.1-4.7, the R method and road of the left column), relative to the start's [-]. "
     "1: counts as much as the rig's CPL."),
    (ids.INPUT_OPT_W_LAP, "lap_time_weight", "lap time weight", 0.0,
     "weight of the grip-aware lap time relative to the start's [-]. Lap time changes little "
     "in relative terms: 20 makes 1 % of lap time (about 0.7 s) worth 0.2, as much as 20 % of "
     "CPL. Each candidate then costs a grip lap (0.1-0.3 s of CPU) more."),
)
ABOUT = ("Searches the integer clicks (per axle, or per corner when the per-corner sliders are "
         "on) for the lowest weighted sum of the terms, each relative to the setup on the "
         "sliders (so the start's objective is the sum of the weights), under the section 6.3 "
         "rule on the re-simulated lap: every front corner 20 ± 2.5 % LS bump and LS rebound, "
         "their difference ≤ 3 points, |skewness| ≤ 0.3 (and the rear targets, when typed). A "
         "feasible setup always beats an infeasible one, so the result is never worse than the "
         "start. R uses the left column's road and R method, with each corner's "
         "self-consistent equivalent linear damping at the wheel.")


# ------------------------------------------------------------------------------------------------
# layout
# ------------------------------------------------------------------------------------------------
def _number(cid, value, lo=0.0, step=0.1, title="", cls="num-input small"):
    # no callback reads these fields on a change (only the button's request does)
    return html.Span(title=title, children=dcc.Input(id=cid, type="number", value=value, min=lo,
                                                     step=step, className=cls))


def _lock_row(axle, cid):
    return html.Div(className=f"opt-lock-row {axle}", children=[
        html.Span(f"{axle} locked", className=f"unit axle-{axle}",
                  title=f"ticked {axle} adjusters stay at the clicks on the sliders"),
        dcc.Checklist(id=cid, value=[], inline=True, className="radio",
                      options=[{"label": dv.ADJUSTER_LABELS[a], "value": a}
                               for a in dv.ADJUSTERS])])


def layout():
    weights = []
    for cid, _field, label, default, tip in WEIGHT_FIELDS:
        weights += [html.Span(label, className="unit", title=tip),
                    _number(cid, default, title=tip), html.Span("[-]", className="unit")]
    rear_tip = ("section 6.3 has no rear rule; type both targets to constrain the rear corners "
                "too (each ± 2.5 points, difference ≤ 3, |skewness| ≤ 0.3); empty: no rear rule")
    return dcc.Tab(label="Optimiser", value=TAB, id=TAB, className="tab", children=[
        dcc.Store(id=ids.STORE_OPT_REQUEST), dcc.Store(id=ids.STORE_OPT_RESULT),
        html.Div(className="hint-box", children=ABOUT),
        html.Div(className="view-controls", children=weights + [
            html.Span("rig mode", className="unit",
                      title="post pattern of the seven-post rig term (section 5.2: heave)"),
            dcc.RadioItems(id=ids.RADIO_OPT_RIG_MODE, value="heave", inline=True,
                           className="radio", options=[{"label": m, "value": m}
                                                       for m in RIG_MODES])]),
        html.Div(className="view-controls", children=[
            html.Span("rear targets: LS bump", className="unit", title=rear_tip),
            _number(ids.INPUT_OPT_REAR_BUMP, None, step=0.5, title=rear_tip),
            html.Span("% · LS rebound", className="unit", title=rear_tip),
            _number(ids.INPUT_OPT_REAR_REBOUND, None, step=0.5, title=rear_tip),
            html.Span("% of the lap (empty: no rear rule)", className="unit"),
            html.Span("budget", className="unit",
                      title="the search stops after this many click vectors (candidates); it "
                            "usually ends well before, at a local optimum of the click lattice"),
            _number(ids.INPUT_OPT_BUDGET, DEFAULT_BUDGET, lo=1, step=1,
                    title="most click vectors to evaluate [-]"),
            html.Span("candidates", className="unit")]),
        _lock_row("front", ids.CHECK_OPT_LOCK_FRONT),
        _lock_row("rear", ids.CHECK_OPT_LOCK_REAR),
        html.Div(className="view-controls", children=[
            html.Button("Optimise", id=ids.BUTTON_OPTIMISE, className="btn primary",
                        title="search the clicks from the setup on the sliders (background job; "
                              "the sliders stay live)"),
            html.Button("Cancel", id=ids.BUTTON_CANCEL_OPTIMISE, className="btn", disabled=True,
                        title="stop after the current candidate and keep the best so far"),
            html.Span(id=ids.OPT_RUNNING, style={"display": "none"}, children=[
                html.Progress(id=ids.PROGRESS_OPTIMISE, value="0", max=str(DEFAULT_BUDGET),
                              className="progress"),
                html.Span(id=ids.OPT_PROGRESS_LABEL, className="unit")]),
            html.Button("Apply", id=ids.BUTTON_APPLY_OPTIMUM, className="btn", disabled=True,
                        title="pin the setup on screen as the baseline and move the sliders to "
                              "the optimum's clicks"),
            html.Span(id=ids.OPT_APPLY_NOTE, className="info-line")]),
        html.Div(id=ids.OPT_STATUS, className="info-line",
                 children="press “Optimise” to search the clicks from the setup on the sliders"),
        html.Div(id=ids.OPT_STALE),
        html.Div(id=ids.TABLE_OPTIMISE, className="table-wrap")])


# ------------------------------------------------------------------------------------------------
# the request: validated before any work starts
# ------------------------------------------------------------------------------------------------
def _weight(value, label):
    if value is None or value == "":
        raise DampvizError(f"optimiser: the {label} is empty; type a number >= 0 [-]")
    return sess.number(value, f"optimiser: the {label}", 0.0, None)


def _locks(values, axle):
    if values is None:
        return []
    if not isinstance(values, list) or any(v not in dv.ADJUSTERS for v in values):
        raise DampvizError(f"optimiser: {axle} locks must be adjusters of {list(dv.ADJUSTERS)}, "
                           f"got {values!r}")
    return [a for a in dv.ADJUSTERS if a in values]


def rear_targets_of(bump, rebound):
    """[LS bump %, LS rebound %] of the rear rule, or None when both fields are empty."""
    empty = [v is None or v == "" for v in (bump, rebound)]
    if all(empty):
        return None
    if any(empty):
        raise DampvizError("optimiser: type both rear targets (LS bump and LS rebound [% of the "
                           "lap]) or leave both empty for no rear rule")
    return [sess.number(bump, "optimiser: the rear LS bump target [% of the lap]", 0.0, 100.0),
            sess.number(rebound, "optimiser: the rear LS rebound target [% of the lap]", 0.0,
                        100.0)]


def objective_of(req) -> dv.ClickObjective:
    """The core's objective of a request (validated by :class:`dampviz.ClickObjective`)."""
    opts = sess.options_of(req["options"])
    rt = req["rear_targets"]
    rear = None if rt is None else {"ls_bump_pct": rt[0], "ls_rebound_pct": rt[1],
                                    "source": f"optimiser rear targets ({rt[0]:g} % LS bump, "
                                              f"{rt[1]:g} % LS rebound)"}
    w = req["weights"]
    return dv.ClickObjective(cpl_weight=w["cpl_weight"], r_weight=w["r_weight"],
                             lap_time_weight=w["lap_time_weight"], rig_mode=req["rig_mode"],
                             r_method=opts.r_method, road=opts.road_psd(), rear_targets=rear)


def optimise_request(s, o, w_cpl, w_r, w_lap, rig_mode, rear_bump, rear_rebound, lock_front,
                     lock_rear, budget, job=None) -> dict:
    """The job request of the panel's values: plain JSON, every value checked (raises
    DampvizError with the reason, before any work starts)."""
    setup = services.setup_of(s)                          # the session, validated by the core
    if s["mode"] != "clicks" or setup.mode != "clicks":
        raise DampvizError("optimiser: the damper mode is direct (typed coefficients, no "
                           "clicks); switch the left column to clicks to optimise the clicks")
    if rig_mode not in RIG_MODES:
        raise DampvizError(f"optimiser: rig mode must be one of {list(RIG_MODES)}, got "
                           f"{rig_mode!r}")
    weights = {f: _weight(v, label) for (_i, f, label, _d, _t), v in
               zip(WEIGHT_FIELDS, (w_cpl, w_r, w_lap))}
    locked = {"front": _locks(lock_front, "front"), "rear": _locks(lock_rear, "rear")}
    if all(len(v) == len(dv.ADJUSTERS) for v in locked.values()):
        raise DampvizError("optimiser: every adjuster is locked (front and rear); untick at "
                           "least one lock to give the search something to move")
    if budget is None or budget == "":
        raise DampvizError("optimiser: the budget is empty; type the most candidates to "
                           f"evaluate (1 to {MAX_BUDGET})")
    n = sess.number(budget, "optimiser: the budget [candidates]", 1, MAX_BUDGET, integer=True)
    req = {"session": s, "options": o, "weights": weights, "rig_mode": rig_mode,
           "rear_targets": rear_targets_of(rear_bump, rear_rebound), "locked": locked,
           "per_corner": bool(s["per_corner"]) or not setup.linked, "max_candidates": n,
           "job": job or uuid.uuid4().hex}
    objective_of(req)                                     # the core's checks of the objective
    return req


def _locked_list(req):
    return [f"{axle}.{a}" for axle in dv.AXLES for a in req["locked"][axle]]


# ------------------------------------------------------------------------------------------------
# the job
# ------------------------------------------------------------------------------------------------
def _cancel_key(job):
    return f"optimise-cancel:{job}"


def request_cancel(job):
    """Set the cancel flag of job ``job`` in the job cache (read by the job's progress)."""
    if not isinstance(job, str) or not job.isalnum() or len(job) > 64:
        raise DampvizError(f"optimiser: unknown job {job!r}")
    jobs.manager().handle.set(_cancel_key(job), True, expire=CANCEL_EXPIRE_S)


def _cancelled(job):
    return bool(jobs.manager().handle.get(_cancel_key(job), False))


def progress_label(state) -> str:
    """The text beside the progress bar: candidates, laps and the best objective so far."""
    feas = "feasible" if state.best_feasible else "not yet feasible"
    return (f"{state.candidates} of ≤ {state.max_candidates} candidates · {state.evaluations} "
            f"laps · best objective {state.best_objective:.4f} ({feas}) · "
            f"{state.elapsed_s:.1f} s")


def run_optimisation(req, set_progress=None, cancelled=None):
    """``dv.optimise_clicks`` of a request (re-validated: it came back from the browser) with
    progress; ``cancelled()`` True stops it after the current candidate."""
    req = optimise_request(req["session"], req["options"], *[req["weights"][f] for _i, f, *_ in
                                                                WEIGHT_FIELDS],
                           req["rig_mode"], *(req["rear_targets"] or (None, None)),
                           req["locked"]["front"], req["locked"]["rear"], req["max_candidates"],
                           job=req["job"])
    setup = services.setup_of(req["session"])

    def progress(_evaluations, _best, state):
        if set_progress is not None:
            set_progress([str(state.candidates), str(state.max_candidates),
                          progress_label(state)])
        return bool(cancelled and cancelled())
    return dv.optimise_clicks(setup, objective_of(req), per_corner=req["per_corner"],
                              locked=_locked_list(req), progress=progress,
                              max_candidates=req["max_candidates"])


def result_store(res, req) -> dict:
    """What the browser keeps of a result: the optimum's clicks and what they were found for."""
    s = req["session"]
    return {"clicks": {c: {a: int(k) for a, k in res.best.clicks[c].items()} for c in dv.CORNERS},
            "start": sess.clicks_of(s), "vehicle": s["clicks"]["vehicle"],
            "model_keys": s["model_keys"], "objective": float(res.objective),
            "feasible": bool(res.feasible), "cancelled": bool(res.cancelled)}


def status_text(res) -> str:
    change = 100.0 * (res.objective / res.start_objective - 1.0) if res.start_objective else 0.0
    what = "cancelled: best so far" if res.cancelled else "optimum"
    return (f"{what}: objective {res.objective:.4f} from {res.start_objective:.4f} at the start "
            f"({change:+.1f} %), {'feasible' if res.feasible else 'NOT feasible'} · "
            f"{res.candidates} candidates, {res.evaluations} laps, {res.elapsed_s:.1f} s. "
            f"{res.message}")


# ------------------------------------------------------------------------------------------------
# the table
# ------------------------------------------------------------------------------------------------
def click_columns(table):
    """Targets of the table's click columns: ("front", "rear") or the four corners."""
    return [t for t in ("front", "rear", *dv.CORNERS) if f"{t}_ls_bump" in table.columns]


def top_candidates(table, n=TOP_N):
    """Row labels of the best ``n`` candidates: feasible first, then by objective; candidates
    whose lap was not simulated (feasibility unknown) after the simulated ones."""
    feas = table["feasible"]
    rank = np.where(feas.isna(), 1, np.where(feas.fillna(False).astype(bool), 0, 2))
    order = sorted(table.index, key=lambda i: (rank[table.index.get_loc(i)],
                                               float(table.at[i, "objective"]), i))
    return order[:n]


def _fmt(v, spec):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:{spec}}"


def best_of(table) -> int:
    """Row label of the candidate the core ranked best (``status == "best"``; the numbers alone,
    feasible first, then the lowest objective), else the start."""
    hit = table.index[table["status"].astype(str) == "best"] if "status" in table else []
    return int(hit[0]) if len(hit) else 0


_ADJ_WORDS = {"ls_bump": "LS bump", "hs_bump": "HS bump", "ls_rebound": "LS rebound",
              "hs_rebound": "HS rebound"}


def stop_note(at_stop) -> str:
    """One line naming every adjuster of the best at the end of its range, or ''."""
    items = [f"{t} {_ADJ_WORDS.get(a, a)} ({where})" for t, adj in (at_stop or {}).items()
             for a, where in adj.items()]
    if not items:
        return ""
    return ("At a click stop (the optimum may lie beyond the damper's range; marked [n] in the "
            "best row): " + ", ".join(items) + ".")


def _click_cell(r, t, stops):
    parts = []
    for a in dv.ADJUSTERS:
        k = str(int(r[f"{t}_{a}"]))
        parts.append(f"[{k}]" if a in stops else k)
    title = ("at a click stop: " + ", ".join(f"{_ADJ_WORDS[a]} {w}" for a, w in stops.items())
             if stops else None)
    return html.Td("/".join(parts), className=f"axle-{dv.AXLE_OF.get(t, t)}", title=title)


def candidates_table(table, best_row=None, n=TOP_N, at_stop=None):
    """The top candidates of an optimiser table (clicks per target LS bump/HS bump/LS rebound/
    HS rebound, objective, its parts, feasible, status); the best and the start marked.

    ``best_row`` defaults to the core's "best" (:func:`best_of`: by the printed numbers, no
    tolerance); the search's tolerance (``table.attrs["tol"]``) is stated in the objective's
    header; ``at_stop`` (``OptimiseResult.at_stop``) marks the best's adjusters at a click stop."""
    best_row = best_of(table) if best_row is None else best_row
    targets = click_columns(table)
    rows = top_candidates(table, n)
    if 0 not in rows:
        rows = rows + [0]
    tol = table.attrs.get("tol")
    tol_txt = (f" · search tol {tol:.4f}" if isinstance(tol, (int, float)) and math.isfinite(tol)
               else "")
    parts = [p for p in ("cpl", "r", "lap_time") if table[f"part_{p}"].notna().any()]
    head = html.Tr([html.Th("#", title="candidate (0 = the start)")] +
                   [html.Th(f"{t} clicks", className=f"axle-{dv.AXLE_OF.get(t, t)}",
                            title="LS bump / HS bump / LS rebound / HS rebound, clicks from "
                                  "fully closed (0 = hardest); [n] = at a click stop") for t in targets] +
                   [html.Th(f"objective [-]{tol_txt}",
                            title="sum of the parts; the start's is the sum of the weights. "
                                  "“best” is, feasible candidates first, the lowest objective "
                                  "as printed, with no tolerance; the search tolerance only "
                                  "decides which moves the search takes (a move must gain more "
                                  "than it)")] +
                   [html.Th(f"{p.replace('_', ' ')} part [-]",
                            title="weight × term / the start's term") for p in parts] +
                   [html.Th("feasible", title="every constrained corner passes the section 6.3 "
                                              "rule on its re-simulated lap"),
                    html.Th("status")])
    body = []
    for i in rows:
        r = table.loc[i]
        feas = r["feasible"]
        feas_txt = "not simulated" if pd.isna(feas) else ("yes" if bool(feas) else "no")
        cells = [html.Td(str(i))]
        stops = (at_stop or {}) if i == best_row else {}
        cells += [_click_cell(r, t, stops.get(t, {})) for t in targets]
        cells.append(html.Td(_fmt(float(r["objective"]), ".4f"),
                             className="best" if i == best_row else ""))
        cells += [html.Td(_fmt(float(r[f"part_{p}"]), ".4f")) for p in parts]
        cells.append(html.Td(feas_txt, className={"yes": "good", "no": "bad"}.get(feas_txt, "")))
        label = "best" if i == best_row else str(r["status"])
        cells.append(html.Td(label, className="best-dir" if i == best_row else ""))
        body.append(html.Tr(cells))
    note = stop_note(at_stop)
    return html.Div([
        html.Div(className="table-title", children=(
            f"Top {min(n, len(table))} of {len(table)} candidates (feasible first, then by "
            f"objective; the start, candidate 0, always listed)")),
        html.Table(className="data-table optimise",
                   children=[html.Thead(head), html.Tbody(body)]),
        *([html.Div(note, className="info-line opt-stops")] if note else [])])


# ------------------------------------------------------------------------------------------------
# applying a proposed setup: the optimum, or the nearest clicks to a linear optimum
# ------------------------------------------------------------------------------------------------
def pending(session) -> dict:
    """``store-pending`` data: :mod:`controls` applies it and moves every slider."""
    return {"session": session, "nonce": time.time()}


def session_with_clicks(s, clicks) -> dict:
    """The session ``s`` with its click setup at ``clicks`` (corner -> adjuster -> click), in
    click mode; the core checks every click against its model's range."""
    setup = sess.setups_of(s)["clicks"]
    if not isinstance(clicks, dict) or set(clicks) != set(dv.CORNERS):
        raise DampvizError(f"optimum clicks must name the four corners, got {clicks!r}")
    for corner in dv.CORNERS:
        c = clicks[corner]
        if not isinstance(c, dict) or set(c) != set(dv.ADJUSTERS):
            raise DampvizError(f"optimum clicks of {corner} must name the four adjusters, got "
                               f"{c!r}")
        for a in dv.ADJUSTERS:
            setup = setup.with_clicks(corner, a, sess.number(c[a], f"{corner} {a} click",
                                                             integer=True))
    per_corner = bool(s["per_corner"]) or not setup.linked
    return sess.with_setups(s, clicks=setup, mode="clicks", per_corner=per_corner)


def apply_optimum(s, result):
    """(new session, baseline, baseline label) of "Apply": the session on screen becomes the
    baseline; the optimum's clicks go on the sliders. Refused when the optimum was found for
    another vehicle or other damper models."""
    if not isinstance(result, dict) or "clicks" not in result:
        raise DampvizError("optimiser: nothing to apply yet; press “Optimise” first")
    sess.setups_of(s)
    if result.get("vehicle") != s["clicks"]["vehicle"] or \
            result.get("model_keys") != s["model_keys"]:
        raise DampvizError("optimiser: this optimum was found for another vehicle or other damper "
                           "models than the ones selected now; press “Optimise” again")
    new = session_with_clicks(s, result["clicks"])
    label = f"baseline pinned {time.strftime('%H:%M:%S')} ({sess.label_of(s)})"
    return new, s, label


def pin_reference(pins, ref, session, label):
    """The baseline slots with ``session`` pinned in the reference slot ``ref`` (A when
    ``ref`` is not a slot); the other slots are kept."""
    pins = dict(pins) if isinstance(pins, dict) else {}
    out = {k: pins.get(k) for k in sess.SLOTS}
    out[ref if ref in sess.SLOTS else sess.SLOTS[0]] = {"session": session, "label": label}
    return out


# ------------------------------------------------------------------------------------------------
# callbacks
# ------------------------------------------------------------------------------------------------
_LABEL_RUNNING = "starting the job…"


def update_strip(_gate):
    """Nothing of this tab's own follows a slider move (the optimiser runs on its button): its
    answer is the summary strip's alone (:data:`VIEW`'s compute)."""
    return ()


def register(app, reactions):
    """The optimiser's buttons, its background job and the stale note."""
    @app.callback(Output(ids.STORE_OPT_REQUEST, "data"), Output(ids.OPT_STATUS, "children"),
                  Input(ids.BUTTON_OPTIMISE, "n_clicks"), State(ids.STORE_SETUP, "data"),
                  State(ids.STORE_OPTIONS, "data"), State(ids.INPUT_OPT_W_CPL, "value"),
                  State(ids.INPUT_OPT_W_R, "value"), State(ids.INPUT_OPT_W_LAP, "value"),
                  State(ids.RADIO_OPT_RIG_MODE, "value"),
                  State(ids.INPUT_OPT_REAR_BUMP, "value"),
                  State(ids.INPUT_OPT_REAR_REBOUND, "value"),
                  State(ids.CHECK_OPT_LOCK_FRONT, "value"),
                  State(ids.CHECK_OPT_LOCK_REAR, "value"), State(ids.INPUT_OPT_BUDGET, "value"),
                  prevent_initial_call=True)
    def press_optimise(_n, s, o, w_cpl, w_r, w_lap, mode, rb, rr, lf, lr, budget):
        req = optimise_request(s, o, w_cpl, w_r, w_lap, mode, rb, rr, lf, lr, budget)
        fork_safe_kernels()
        messages.ok()
        return req, "optimising…"

    @app.callback(
        Output(ids.TABLE_OPTIMISE, "children"), Output(ids.STORE_OPT_RESULT, "data"),
        Output(ids.OPT_STATUS, "children", allow_duplicate=True),
        Output(ids.BUTTON_APPLY_OPTIMUM, "disabled"),
        Input(ids.STORE_OPT_REQUEST, "data"), background=True, manager=jobs.manager(),
        prevent_initial_call=True,
        progress=[Output(ids.PROGRESS_OPTIMISE, "value"), Output(ids.PROGRESS_OPTIMISE, "max"),
                  Output(ids.OPT_PROGRESS_LABEL, "children")],
        progress_default=["0", str(DEFAULT_BUDGET), _LABEL_RUNNING],
        running=[(Output(ids.BUTTON_OPTIMISE, "disabled"), True, False),
                 (Output(ids.BUTTON_CANCEL_OPTIMISE, "disabled"), False, True),
                 (Output(ids.OPT_RUNNING, "style"), {"display": "inline-flex"},
                  {"display": "none"})])
    @jobs.job("the optimisation", status=ids.OPT_STATUS)
    def optimise_job(set_progress, req):
        return optimise_job_outputs(req, set_progress)

    @app.callback(Output(ids.OPT_STATUS, "children", allow_duplicate=True),
                  Input(ids.BUTTON_CANCEL_OPTIMISE, "n_clicks"),
                  State(ids.STORE_OPT_REQUEST, "data"), prevent_initial_call=True)
    def press_cancel(_n, req):
        if not isinstance(req, dict):
            raise DampvizError("optimiser: no optimisation is running")
        request_cancel(req.get("job"))
        return "cancelling: the search stops after the current candidate and keeps the best so far"

    @app.callback(Output(ids.STORE_PENDING, "data", allow_duplicate=True),
                  Output(ids.STORE_BASELINES, "data", allow_duplicate=True),
                  Output(ids.OPT_APPLY_NOTE, "children"),
                  Input(ids.BUTTON_APPLY_OPTIMUM, "n_clicks"), State(ids.STORE_SETUP, "data"),
                  State(ids.STORE_OPT_RESULT, "data"), State(ids.STORE_BASELINES, "data"),
                  State(ids.RADIO_BASELINE_REF, "value"), prevent_initial_call=True)
    def press_apply(_n, s, result, pins, ref):
        new, _base, _label = apply_optimum(s, result)
        messages.ok()          # the confirmation step (proposal.py) asks where to keep the old
        return (proposal.proposed(new, "the optimum"), no_update,
                f"proposed: the optimum ({sess.label_of(new)}); confirm it in the dialog")

    reactions.const("ADJUSTERS", list(dv.ADJUSTERS))
    reactions.const("CORNERS", list(dv.CORNERS))
    reactions.react(clientside("optimiseStale"), [Output(ids.OPT_STALE, "children"),
                                     Output(ids.OPT_STALE, "className")],
                    [gate_input(NAME), Input(ids.STORE_OPT_RESULT, "data")], initial=False)


_SERIAL = {}


def fork_safe_kernels():
    """Compile (once per server process) a serial twin of the R kernel, for the forked job.

    Dash starts a background job by forking the server process. The R kernel
    (``dampviz.criterion._half_car_r_sums``, numba ``parallel=True``) runs on GNU OpenMP here,
    which cannot start again in a forked child ("fork() called from a process already using GNU
    OpenMP"): the job's process would die at its first R. The optimiser evaluates R of one
    damping pair at a time, where the parallel loop has nothing to share, so the job uses the
    same kernel compiled without ``parallel`` (identical arithmetic). It is compiled here, in
    the server process, before the fork (on the first "Optimise" of a server process: loaded
    from numba's cache, or compiled once per source version), so every job inherits it."""
    if "r_sums" not in _SERIAL:
        import numba

        from dampviz import criterion

        src = criterion._half_car_r_sums.py_func
        # the same code under its own name, so numba's on-disk cache keeps it apart from the
        # parallel kernel (compiled once per source version, then loaded in ~0.1 s)
        twin = types.FunctionType(src.__code__, src.__globals__, "_half_car_r_sums_serial",
                                  src.__defaults__, src.__closure__)
        twin.__qualname__ = "_half_car_r_sums_serial"
        kernel = numba.njit(cache=True, fastmath=False, parallel=False)(twin)
        f = np.ones(2)
        kernel(f, f, f, np.ones(2, dtype=complex), f, f, np.ones(12), True)
        _SERIAL["r_sums"] = kernel
    return _SERIAL


def _use_fork_safe_kernels():
    """In the job's (forked) process only: the serial R kernel in place of the parallel one
    (compiled here if this server process did not do it before the fork, e.g. another gunicorn
    worker took the "Optimise" request: then it loads from numba's cache)."""
    from dampviz import criterion

    criterion._half_car_r_sums = fork_safe_kernels()["r_sums"]


def optimise_job_outputs(req, set_progress=None, forked=True):
    """The background job: (table, result store, status, Apply disabled). Errors go to the
    banner (a background job's exception would reach the browser as a traceback) and the
    previous table stays."""
    try:
        if forked:
            _use_fork_safe_kernels()
        res = run_optimisation(req, set_progress, cancelled=lambda: _cancelled(req["job"]))
        return (candidates_table(res.table, at_stop=res.at_stop),
                result_store(res, req), status_text(res), False)
    except Exception as err:  # noqa: BLE001 - every error goes to the banner, nothing changes
        messages.handle_error(err)
        return no_update, no_update, "the optimisation did not run: see the message above", \
            no_update


#: the optimiser tab (its answer per move is the summary strip's: the gate wakes the stale note)
VIEW = View(NAME, TAB, layout, outputs=(), compute=update_strip, callbacks=register)
