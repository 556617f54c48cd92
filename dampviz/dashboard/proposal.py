"""The one confirmation step of an Apply (issue 26): baselines are the engineer's.

Whatever proposes a whole new setup on the engineer's behalf (the optimiser's "Apply", a
setup-sheet import, a session file, a "Set nearest clicks" button) writes ``store-pending``
with a ``confirm`` text (:func:`proposed`) instead of applying it (a session file's proposal
also carries its checked state, ``"restore"``: :mod:`persistence`'s own callback on the same
Apply button applies it, :func:`persistence.apply_file`). :mod:`controls` leaves such
a proposal alone; this part shows it in a dialog with the proposed setup's histogram verdict
(the simulated lap, section 6.3) and asks which baseline slot keeps the setup on screen (A, B,
C or none; default none). "Apply" writes the proposal back confirmed (the controls then set
it) and, when a slot was chosen, pins the old setup there; "Cancel" drops it. Nothing else
touches a slot: only the engineer's own pin, unpin or clear (undoable like a slider move,
``assets/session.js``) and this choice.
"""

from __future__ import annotations

import time

from dash import Input, Output, State, html, dcc, no_update
from dash.exceptions import PreventUpdate

import dampviz as dv

from . import ids, logdata, messages
from . import session as sess
from .reactions import clientside

__all__ = ["proposed", "is_waiting", "verdict_lines", "pin_old", "layout", "register"]

HIDDEN, SHOWN = {"display": "none"}, {"display": "flex"}
_NONE = "none"


def proposed(session, what) -> dict:
    """``store-pending`` data of a proposal waiting for the engineer's "Apply": ``what`` says
    what it is ("the optimum", "sheet setup.csv", ...)."""
    return {"session": session, "confirm": str(what), "nonce": time.time()}


def is_waiting(pending) -> bool:
    """True for a proposal not confirmed yet (:mod:`controls` must not apply it)."""
    return isinstance(pending, dict) and bool(pending.get("confirm")) and \
        not pending.get("confirmed")


def _lap_view():
    """The histogram choices of the verdict: the simulated lap, the roll-velocity v_zone,
    the view's default bins."""
    from .histchoices import hist_view
    return hist_view("lap", None, "all", "roll", None, None)


def verdict_lines(session, options) -> list:
    """[(corner, status, text)] of the proposed session's histogram verdict on the simulated
    lap (section 6.3); the rear corners say there is no published rule."""
    cur = logdata.histograms(session, options, _lap_view())
    if "corners" not in cur:
        return [("", "no rule", cur.get("message", "no histogram"))]
    out = []
    for corner in dv.CORNERS:
        v = cur["corners"][corner].get("verdict")
        if v is None or v["status"] == "no rule":
            out.append((corner, "no rule", "no published rule (section 6.3)"))
            continue
        checks = " · ".join(f"{c['name'].replace('_pct', '')} {float(c['value']):.1f}"
                            f"{' %' if c['unit'] == '%' else ''} {c['status']}"
                            for c in v["checks"])
        out.append((corner, v["status"], checks + (f" → {v['direction']}" if v["direction"]
                                                   else "")))
    return out


def check_confirmed(pending, slot):
    """Check an "Apply" of the dialog: the proposed session (it came back from the browser) and
    the slot chosen for the old setup (none, A, B or C)."""
    sess.setups_of(pending["session"])
    if slot not in (_NONE, *sess.SLOTS):
        raise dv.DampvizError(f"baseline slot must be none, A, B or C, got {slot!r}")


def pin_old(pins, slot, old, what):
    """The baseline slots with the old session ``old`` kept in ``slot`` (the others as they
    were); ``slot`` "none" changes nothing."""
    out = {k: (pins or {}).get(k) for k in sess.SLOTS}
    if slot in sess.SLOTS:
        out[slot] = {"session": old, "label": f"kept {time.strftime('%H:%M:%S')} before "
                                              f"{what} ({sess.label_of(old)})"}
    return out


def file_pins(pins, from_file):
    """The baseline slots after a session file: every slot pinned now stays as it is (the
    engineer's); the file's baselines fill the empty slots only. Returns (slots, taken: the
    file's slots used, left: the file's slots not used because the slot is pinned)."""
    out, taken, left = {}, [], []
    for k in sess.SLOTS:
        mine, theirs = (pins or {}).get(k), (from_file or {}).get(k)
        if mine and mine.get("session"):
            out[k] = mine
            if theirs:
                left.append(k)
        else:
            out[k] = theirs
            if theirs:
                taken.append(k)
    return out, taken, left


def file_pins_text(pins, from_file) -> str:
    """One sentence of what a session file does to the baseline slots (the dialog's)."""
    _out, taken, left = file_pins(pins, from_file)
    if not taken and not left:
        return "The file has no baselines; the slots stay as they are."
    parts = []
    if taken:
        parts.append("its baseline" + ("s " if len(taken) > 1 else " ") + ", ".join(taken)
                     + " fill" + ("" if len(taken) > 1 else "s") + " the empty slot"
                     + ("s" if len(taken) > 1 else ""))
    if left:
        parts.append("its baseline" + ("s " if len(left) > 1 else " ") + ", ".join(left)
                     + " not used (pinned here: yours stay)")
    return "From the file: " + "; ".join(parts) + "."


def layout():
    """The dialog (hidden until a proposal arrives)."""
    return html.Div(id=ids.PROPOSAL_PANEL, className="proposal-backdrop no-print", style=HIDDEN,
                    role="dialog", **{"aria-modal": "true", "aria-labelledby": ids.PROPOSAL_TEXT},
                    children=html.Div(className="proposal-box", children=[
                        html.Div(id=ids.PROPOSAL_TEXT, className="proposal-text"),
                        html.Div(id=ids.PROPOSAL_VERDICT, className="proposal-verdict"),
                        html.Div(className="proposal-slot", children=[
                            html.Span("keep the setup on screen as baseline",
                                      className="unit"),
                            dcc.RadioItems(id=ids.RADIO_PROPOSAL_SLOT, value=_NONE,
                                           inline=True, className="radio",
                                           options=[{"label": "none", "value": _NONE}] +
                                           [{"label": k, "value": k} for k in sess.SLOTS])]),
                        html.Div(className="button-row", children=[
                            html.Button("Apply", id=ids.BUTTON_PROPOSAL_APPLY,
                                        className="btn primary"),
                            html.Button("Cancel", id=ids.BUTTON_PROPOSAL_CANCEL,
                                        className="btn")])]))


def _slot_text(pins, k):
    p = (pins or {}).get(k)
    return f"{k}: {p['label']}" if p and p.get("session") else f"{k}: empty"


def dialog_children(pending, s, options, pins):
    """(text children, verdict children) of the dialog for a waiting proposal."""
    new = pending["session"]
    sess.setups_of(new)                            # it came back from the browser: check it
    text = [html.B(f"Apply {pending['confirm']}?"), html.Br(),
            html.Span(f"now: {sess.label_of(s)} → proposed: {sess.label_of(new)}"), html.Br(),
            html.Span("Baselines stay as they are unless you choose a slot below ("
                      + "; ".join(_slot_text(pins, k) for k in sess.SLOTS) + ").",
                      className="muted")]
    if pending.get("restore"):                      # a session file: what else comes with it
        restore = pending["restore"]
        text += [html.Br(), html.Span(
            "The file also brings its road, options, notes, logs and view choices. "
            + file_pins_text(pins, restore.get("baselines")), className="muted")]
        for line in pending.get("missing") or ():
            text += [html.Br(), html.Span(str(line)[:300], className="muted")]
        options = pending.get("options") if isinstance(pending.get("options"), dict) \
            else options                            # the verdict on the file's options
    rows = [html.Div("Histogram verdict of the proposed setup (simulated lap, section 6.3):",
                     className="unit")]
    for corner, status, line in verdict_lines(new, options):
        rows.append(html.Div(className=f"verdict {status.replace(' ', '-')}", children=[
            html.B(f"{corner}: {status.upper()} " if corner else ""), html.Span(line)]))
    return text, rows


def register(app, reactions):
    @app.callback(Output(ids.PROPOSAL_PANEL, "style"), Output(ids.PROPOSAL_TEXT, "children"),
                  Output(ids.PROPOSAL_VERDICT, "children"),
                  Output(ids.RADIO_PROPOSAL_SLOT, "value"),
                  Input(ids.STORE_PENDING, "data"), State(ids.STORE_SETUP, "data"),
                  State(ids.STORE_OPTIONS, "data"), State(ids.STORE_BASELINES, "data"),
                  prevent_initial_call=True)
    def show_proposal(pending, s, options, pins):
        if not is_waiting(pending):
            return HIDDEN, no_update, no_update, no_update
        text, rows = dialog_children(pending, s, options, pins)
        return SHOWN, text, rows, _NONE

    @app.callback(Output(ids.STORE_PENDING, "data", allow_duplicate=True),
                  Output(ids.STORE_BASELINES, "data", allow_duplicate=True),
                  Output(ids.PROPOSAL_PANEL, "style", allow_duplicate=True),
                  Input(ids.BUTTON_PROPOSAL_APPLY, "n_clicks"),
                  State(ids.STORE_PENDING, "data"), State(ids.RADIO_PROPOSAL_SLOT, "value"),
                  State(ids.STORE_SETUP, "data"), State(ids.STORE_BASELINES, "data"),
                  prevent_initial_call=True)
    def confirm(_n, pending, slot, s, pins):
        if not is_waiting(pending):
            raise PreventUpdate
        check_confirmed(pending, slot)
        if pending.get("restore"):      # a session file: persistence.confirm_file applies it
            raise PreventUpdate
        messages.ok()
        done = dict(pending, confirmed=True, nonce=time.time())
        return (done, pin_old(pins, slot, s, pending["confirm"]) if slot != _NONE
                else no_update, HIDDEN)

    app.clientside_callback(
        clientside("hide"),
        Output(ids.PROPOSAL_PANEL, "style", allow_duplicate=True),
        Input(ids.BUTTON_PROPOSAL_CANCEL, "n_clicks"), prevent_initial_call=True)
