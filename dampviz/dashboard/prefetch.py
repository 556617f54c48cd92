"""The next click's prefetch: after a view's answer is sent, compute in the background the
answers the engineer's next click is likely to ask for, so that click finds them ready.

* **After a slider move**: one more click the way the move went (an engineer often clicks on
  the same way). The browser sends the last slider move as a hint in the gate (the strip's
  :meth:`~dampviz.dashboard.framework.Join.hint`, never a result).
* **Before the first move** (an answer without a hint: the page's first paint, a tab's first
  answer): one click either way on every axle slider (:func:`neighbour_args`, 16 answers at
  most, front before rear, in the sliders' order), so the first click on any of them is as
  quick as the ones after it. Each costs one lap simulation (~0.3 s on one core); the whole
  ring ~5 s of one core, on an idle server only: any view request stops it
  (:func:`request_started`). ``DAMPVIZ_PREFETCH_NEIGHBOURS=0`` turns it off (the test suite
  does, so its requests leave no background work behind).

Each setup is built through the core (:func:`services.next_setup`), and the open view's whole
answer for it (the view, the strip and the readouts: the lap, metrics and histograms with them)
is computed by :meth:`View.answer <dampviz.dashboard.framework.View.answer>` into the view's
answer memo, read from the :mod:`memo` registry. One prefetch thread runs per process at most
(a new answer replaces what it still has to do) and, with the workers' shared tier, one per
answer per server (:func:`memo.claim`). It starts once the answer is sent
(:func:`background.after_answer`). A failed guess costs nothing: the real move computes and
reports for itself. No dash import.
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any, NamedTuple

from dampviz.errors import DampvizError

from . import memo, services
from . import session as sess
from .background import after_answer as _when_sent

__all__ = ["after_answer", "next_args", "neighbour_args", "request_started", "busy", "wait"]

#: the hints of the ring prefetched before the first move: one click either way on every
#: axle slider, in the sliders' order (front, then rear)
NEIGHBOUR_HINTS = tuple({"target": axle, "adjuster": adj, "step": step}
                        for axle in ("front", "rear")
                        for adj in ("ls_bump", "hs_bump", "ls_rebound", "hs_rebound")
                        for step in (1, -1))

#: the ring waits for the server to be this quiet [s] (no request at all) before each answer: a
#: page's first load sends a burst of requests that the ring would slow down
QUIET_S = 0.5

_STATE = {"busy": False, "queue": [], "last_request": 0.0, "gen": 0}
_RING = object()                      # the key of a queued job that stands for the whole ring


class _Job(NamedTuple):
    """One queued answer: the view's callback arguments and answer key (``_RING``: the ring,
    expanded in the thread); ``ring``: wait for a quiet server first."""
    view: Any
    join: Any
    args: list
    out_ids: list
    key: Any
    ring: bool
_LOCK = threading.Lock()
_IDLE = threading.Event()             # set while no prefetch runs in this process
_IDLE.set()


def _after_fork():
    global _LOCK, _IDLE
    _LOCK = threading.Lock()          # the prefetch thread does not exist in a forked child
    _IDLE = threading.Event()
    _IDLE.set()
    _STATE["busy"] = False
    _STATE["queue"] = []


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


def busy() -> bool:
    """True while a prefetch runs in this process."""
    return _STATE["busy"]


def wait(timeout_s=None) -> bool:
    """Wait until no prefetch runs in this process (at most ``timeout_s`` [s]; None: as long as
    it takes); True if none runs then. For tests and benchmarks that need the prefetch done
    (a prefetch starts once the move's answer is sent, so wait after the response is closed)."""
    return _IDLE.wait(timeout_s)


def _flag(name) -> bool:
    return os.environ.get(name, "1").strip().lower() not in ("0", "false", "no", "off")


def prefetch_on() -> bool:
    """Whether answers are prefetched at all (on unless ``DAMPVIZ_PREFETCH`` is ``0``,
    ``false``, ``no`` or ``off``: a server shared by many engineers may rather not guess)."""
    return _flag("DAMPVIZ_PREFETCH")


def neighbours_on() -> bool:
    """Whether an answer without a hint prefetches the ring of neighbours (on unless
    ``DAMPVIZ_PREFETCH_NEIGHBOURS`` is ``0``, ``false``, ``no`` or ``off``)."""
    return _flag("DAMPVIZ_PREFETCH_NEIGHBOURS")


def note_request():
    """Any request arrived (the app's ``before_request`` hook): the ring waits for quiet."""
    _STATE["last_request"] = time.monotonic()


def request_started():
    """A view request arrived: the prefetch does not start another answer before the next one
    is sent (the one it computes now finishes; the engineer's request comes first)."""
    with _LOCK:
        _STATE["queue"] = []
        _STATE["gen"] += 1


def _args_for(g, args, hint):
    try:
        nxt = services.next_setup(g["setup"], hint)
        if nxt is None:
            return None
        return [dict(g, setup=sess.with_setups(g["setup"], clicks=nxt)), *args[1:]]
    except (DampvizError, KeyError, TypeError, ValueError):
        return None


def next_args(join, args):
    """The view callback's arguments for one more click the way the gate's hint says (the gate
    with the next session), or None where there is none (no hint, direct mode, the end of the
    range, a malformed hint or session)."""
    g = args[0]
    if not isinstance(g, dict) or not isinstance(g.get("setup"), dict):
        return None
    return _args_for(g, args, join.hint(g))


def _before_first_move(join, args) -> bool:
    """The gate carries a session and no hint: no slider moved yet."""
    g = args[0]
    return isinstance(g, dict) and isinstance(g.get("setup"), dict) and join.hint(g) is None


def neighbour_args(join, args):
    """The view callback's arguments for one click either way on every axle slider
    (:data:`NEIGHBOUR_HINTS`' order; the ends of the ranges and direct mode left out): what is
    prefetched before the first move. Empty where the gate carries a hint (a move was made) or
    no session."""
    if not _before_first_move(join, args):
        return []
    g = args[0]
    out = []
    for hint in NEIGHBOUR_HINTS:
        a = _args_for(g, args, hint)
        if a is not None:
            out.append(a)
    return out


def after_answer(view, join, args, out_ids) -> bool:
    """Start the prefetch of ``view``'s answers for the likely next clicks (see the module):
    the next click the hint says, or the ring of neighbours before the first move; True if
    something was queued. Never raises: it is only a guess."""
    if not view.prefetch or not prefetch_on():
        return False
    nxt = next_args(join, args)
    if nxt is not None:
        key = view.answer_key(join, nxt, out_ids)
        if memo.registry()[f"answer:{view.name}"].has(key):
            return False
        jobs = [_Job(view, join, nxt, out_ids, key, False)]
    elif neighbours_on() and _before_first_move(join, args):
        jobs = [_Job(view, join, args, out_ids, _RING, True)]   # expanded in the thread
    else:
        return False

    def start():
        with _LOCK:
            _STATE["queue"] = jobs           # what the last answer says replaces the rest
            _STATE["gen"] += 1
            if _STATE["busy"]:
                return                       # the running thread takes the new queue
            _STATE["busy"] = True
            _IDLE.clear()
        threading.Thread(target=_drain, name="dampviz-prefetch", daemon=True).start()
    _when_sent(start)
    return True


def _drain():
    """The prefetch thread: compute the queued answers one by one until none is left (the ring's
    answers once the server has been quiet for :data:`QUIET_S`, each time)."""
    while True:
        with _LOCK:
            if not _STATE["queue"]:
                _STATE["busy"] = False
                _IDLE.set()
                return
            job, gen = _STATE["queue"][0], _STATE["gen"]
            wait_s = QUIET_S - (time.monotonic() - _STATE["last_request"]) if job.ring else 0.0
            if wait_s <= 0:
                _STATE["queue"].pop(0)
        if wait_s > 0:
            time.sleep(min(wait_s, 0.1))
            continue
        view, join, out_ids = job.view, job.join, job.out_ids
        try:
            answers = memo.registry()[f"answer:{view.name}"]
            if job.key is _RING:             # the ring's answers, in front of what is queued
                ring = [_Job(view, join, a, out_ids, k, True)
                        for a in neighbour_args(join, job.args)
                        for k in [view.answer_key(join, a, out_ids)] if not answers.has(k)]
                with _LOCK:
                    if _STATE["gen"] == gen:         # no newer answer or request meanwhile
                        _STATE["queue"][0:0] = ring
                continue
            if not answers.has(job.key) and memo.claim(("prefetch", view.name, job.key)):
                view.answer(join, job.args, out_ids)
        except Exception:  # noqa: BLE001 - a failed guess costs nothing; the real move raises
            pass
