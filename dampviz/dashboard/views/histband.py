"""The histogram view's road-seed band: the front corners' zone shares, skewness and section 6.3
verdict over the road seeds (:func:`dampviz.lap_realisations`), computed in the background after
the move's answer and shown when ready.

A move's answer carries the single lap (seed 0) as before, so the per-move budget does not
change. Once that answer has been sent (:func:`dampviz.dashboard.background.after_answer`) one
background thread per process computes the band of the same setup on :data:`dampviz.
DEFAULT_SEEDS` (the seed-0 lap is the memoised one; about 1 s of CPU for the other two) into the
``hist-band`` memo. With the band a verdict is PASS/FAIL only where the band is clear of the
limit, else "marginal".

What the band costs the browser: **one deferred request per settled setup, none per move.** The
view's answer itself carries the band line (:func:`update`: the band when the memo holds it,
else "computing…") and switches the poll (:data:`ids.HIST_BAND_POLL`) on only when the band is
not held yet. A setup change in the browser switches the poll off at once (``bandPollOff`` in
assets/dampviz.js: nothing is sent), and ``dcc.Interval`` starts a fresh timer whenever it is
switched on, so its first tick comes :data:`POLL_MS` after the move's answer, well after the
repaint, and never during a burst of moves (each move stops the timer, each answer restarts
it). The tick asks the memo only (:func:`poll`, a few ms, never computes): the band when held
(the poll off), else nothing new and one more tick :data:`POLL_MS` later (a worker that does not
hold the band, under gunicorn, starts it then). A move back to a setup whose band is held shows
it with the answer and sends nothing more. Dash 4.5's streaming (generator) callbacks could push
the band without a tick, but over Flask they need a shared-storage downlink that the browser
polls every 100 ms while a stream runs, and the view's one callback would stay open for the
band's second: not used.
"""

from __future__ import annotations

import threading

from dash import Input, Output, State, callback_context, dcc, html, no_update

import dampviz as dv

from .. import htmltext, ids, memo, services
from .. import session as sess
from ..background import after_answer
from ..reactions import clientside

__all__ = ["panel", "schedule", "band_children", "register", "update", "poll", "ready",
           "OUTPUTS", "POLL_MS"]

#: the poll's period [ms]: its first tick comes this long after the answer that switched it on
POLL_MS = 2000
#: the view's outputs the band adds to the histogram view's answer (:func:`update`)
OUTPUTS = (Output(ids.HIST_BAND, "children"), Output(ids.HIST_BAND_POLL, "disabled"))
CORNERS = ("FL", "FR")
_BANDS = memo.register("hist-band", max_bytes=8 * services.MB)
_BUSY = {"key": None}
_LOCK = threading.Lock()


def _key(setup):
    return ("hist-band", services._live(setup), tuple(dv.DEFAULT_SEEDS))


def _compute(setup):
    r = dv.lap_realisations(setup, seeds=dv.DEFAULT_SEEDS, mode="full", corners=CORNERS)
    return band_summary(r)


def band_summary(r) -> dict:
    """Plain numbers of a :class:`dampviz.LapRealisations`: per corner the LS shares' and the
    skewness' bands (mean, half-width) and the band verdict."""
    out = {"seeds": list(r.seeds), "confidence": float(r.histograms.confidence), "corners": {}}
    for c in CORNERS:
        b = r.histograms.corners[c]
        out["corners"][c] = {m: [float(b[m].mean), float(b[m].half_width)]
                             for m in ("ls_bump_pct", "ls_rebound_pct", "skewness")}
        out["corners"][c]["status"] = r.verdicts[c].status
    if r.lap_time is not None:
        out["lap_time_s"] = [float(r.lap_time.mean), float(r.lap_time.half_width)]
    return out


def ready(s):
    """The band summary of the session's setup if computed, else None (never computes)."""
    setup = services.setup_of(s)
    key = _key(setup)
    return _BANDS.get(key, lambda: None) if _BANDS.has(key) else None


def schedule(s) -> bool:
    """Start the band of the session's setup once the current answer is sent (one at a time per
    process); True if started. Never raises: it is an extra."""
    try:
        setup = services.setup_of(s)
    except Exception:  # noqa: BLE001
        return False
    key = _key(setup)
    if _BANDS.has(key):
        return False

    def run():
        try:
            _BANDS.get(key, lambda: _compute(setup))
        except Exception as err:  # noqa: BLE001 - the poll shows why and stops
            failed = {"error": str(err) or type(err).__name__}
            _BANDS.get(key, lambda: failed)
        finally:
            with _LOCK:
                _BUSY["key"] = None

    def start():
        with _LOCK:
            if _BUSY["key"] is not None:
                return
            _BUSY["key"] = key
        threading.Thread(target=run, name="dampviz-hist-band", daemon=True).start()
    after_answer(start)
    return True


def band_children(summary):
    """The band line: per front corner the LS shares and skewness as mean ± half-width and
    the band verdict (pass/marginal/fail)."""
    if summary and "error" in summary:
        return html.Span(f"road-seed band not available: {summary['error']}", className="warn")
    if not summary:
        return html.Span(f"road-seed band (seeds {', '.join(map(str, dv.DEFAULT_SEEDS))}): "
                         "computing in the background…", className="unit")
    conf = 100.0 * summary["confidence"]
    parts = []
    for c in CORNERS:
        d = summary["corners"][c]
        st = d["status"]
        parts.append(html.Span(
            [html.B(f"{c} {st.upper()}", className={"pass": "good", "fail": "bad"}.get(
                st, "warn")),
             f" LS bump {d['ls_bump_pct'][0]:.1f} ± {d['ls_bump_pct'][1]:.1f} %, LS rebound "
             f"{d['ls_rebound_pct'][0]:.1f} ± {d['ls_rebound_pct'][1]:.1f} %, skewness "
             f"{d['skewness'][0]:+.2f} ± {d['skewness'][1]:.2f}; "]))
    lt = summary.get("lap_time_s")
    tail = (f"lap time {lt[0]:.3f} ± {1e3 * lt[1]:.1f} ms. " if lt else "")
    return html.Span([html.Span(f"Over road seeds {', '.join(map(str, summary['seeds']))} "
                                f"({conf:.0f} % band of the mean): ", className="unit"),
                      *parts, tail,
                      html.Span("PASS/FAIL only where the band clears the limit, else "
                                "marginal.", className="unit")])


def line(summary):
    """The band line's HTML text (the ``children`` of its :func:`htmltext.block`)."""
    return htmltext.page(band_children(summary))


def panel():
    """The band line and its poll (off until an answer without the band switches it on)."""
    return html.Div(className="info-line hist-band", children=[
        # one HTML string, not components: a line of new components per move made the
        # renderer reset each one's state after it mounted, one store update apiece
        htmltext.block(ids.HIST_BAND, band_children(None)),
        dcc.Interval(id=ids.HIST_BAND_POLL, interval=POLL_MS, disabled=True, n_intervals=0,
                     max_intervals=-1)])


def update(s, source="lap"):
    """(band line, poll disabled) of the view's answer for session ``s``: the band when the memo
    holds it (the poll off), else "computing…" and the poll on (its first tick
    :data:`POLL_MS` after this answer); an uploaded log has no road seeds: no line, no poll."""
    if source != "lap":
        return "", True
    try:
        summary = ready(s)
    except Exception:  # noqa: BLE001 - an extra: the view's own answer says what is wrong
        return "", True
    if summary is None:
        schedule(s)                             # the road-seed band, after this answer
    return line(summary), summary is not None


def poll(n, g, sliders=()):
    """(band line, poll disabled) of a tick: the band when the memo holds it (the poll off),
    else nothing new (the poll stays on; the band started here if this process is not
    computing it). Never computes in the request. The band is the one of the clicks the
    sliders show (``sliders``: [(id, value)]): a tick sent after a key press and before the
    move's answer reached the gate is for the moved setup, not the one before."""
    s = g.get("setup") if isinstance(g, dict) else None
    if not isinstance(s, dict):
        return no_update, True
    s = sess.sync_sliders(s, sliders) or s
    try:
        summary = ready(s)
    except Exception:  # noqa: BLE001
        return no_update, True
    if summary is not None:
        return line(summary), True
    schedule(s)
    return no_update, False


def register(app, reactions, gate):
    """The poll's stop (a reaction on the view's gate, an Input: the browser switches the poll
    off when the histogram view's setup changes, nothing is sent; ``bandPollOff`` in
    assets/dampviz.js; the view's answer switches it on again; a slider move's gate, written
    after its answer, leaves the poll on or off as that answer set it and restarts its timer,
    by a period one millisecond longer or shorter, the one change that makes ``dcc.Interval``
    start afresh) and the poll."""
    reactions.const("BAND_POLL_MS", POLL_MS)
    reactions.react(clientside("bandPollOff"),
                    [Output(ids.HIST_BAND_POLL, "disabled", allow_duplicate=True),
                     Output(ids.HIST_BAND_POLL, "interval")],
                    [gate, Input(ids.STORE_LAST_MOVE, "data")],
                    [State(ids.HIST_BAND_POLL, "interval")], initial=False)

    @app.callback(Output(ids.HIST_BAND, "children", allow_duplicate=True),
                  Output(ids.HIST_BAND_POLL, "disabled", allow_duplicate=True),
                  Input(ids.HIST_BAND_POLL, "n_intervals"),
                  State(gate.component_id, "data"), State(ids.AXLE_SLIDERS, "value"),
                  State(ids.CORNER_SLIDERS, "value"), prevent_initial_call=True)
    def poll_band(n, g, _axles, _corners):
        return poll(n, g, sess.shown_sliders(*callback_context.states_list[1:3]))
