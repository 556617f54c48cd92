"""The numba kernels loaded (or, on a first start, compiled) in the background, and what the
page shows meanwhile.

A fresh install has an empty numba cache: compiling the kernels takes about a minute. The
server answers at once instead: :func:`start` runs the warm-up (``services.warm``: the default
session's live numbers, which loads or compiles every kernel a view needs) in a thread and says
on the console what it is doing; until it is done every view answers "preparing" (its figures
carry the message, its texts say it; nothing is memoised), the page polls the server once a
second (:func:`register`, a ``dcc.Interval`` that exists only on a page loaded while preparing)
and, when the kernels are ready, the gates are written again so the open view draws. A page
loaded once the kernels are ready polls nothing.
"""

from __future__ import annotations

import os
import sys
import threading
import time

from dash import ClientsideFunction, Input, Output, dcc
from dash.exceptions import PreventUpdate

from dampviz.errors import DampvizError

from . import ids

__all__ = ["PREPARING", "KERNEL_BUTTONS", "ready", "refuse", "start", "mark_ready", "layout", "register"]

#: what a view shows while the kernels are prepared
PREPARING = ("preparing: the numeric kernels are being loaded (compiled on the first start "
             "after an install: about a minute); this view draws as soon as they are ready")

#: the buttons that start work on the kernels (a lap, the sweep, the optimiser, the report and
#: the print view): disabled while the kernels are prepared, so a press never starts a job that
#: compiles them a second time in a worker. The rig's "CPL per click" button has its own
#: enabled state (the rig view's reaction); its callback refuses while preparing (:func:`refuse`)
KERNEL_BUTTONS = (ids.BUTTON_LAPTIME, ids.LAPTIME_SWEEP_BUTTON, ids.BUTTON_OPTIMISE,
                  ids.BUTTON_REPORT, ids.BUTTON_PRINT)

_READY = threading.Event()
_STATE = {"thread": None, "error": None}


def _after_fork():
    """A forked child (gunicorn --preload, a background job) has no warm-up thread: it computes
    on demand instead of waiting for "preparing" to end."""
    global _READY
    _READY = threading.Event()
    _READY.set()
    _STATE["thread"] = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


def ready() -> bool:
    """True once the kernels are loaded (or no warm-up was asked for)."""
    return _READY.is_set()


def refuse(what):
    """Raise the "preparing" message for ``what`` (a button's work) while the kernels load: the
    banner shows it and nothing starts."""
    if not ready():
        raise DampvizError(f"{what}: {PREPARING}; press again then")


def mark_ready():
    """No warm-up (``create_app(warm=False)``): the kernels compile on first use."""
    _READY.set()


def wait(timeout_s=None) -> bool:
    """Wait until the kernels are ready (at most ``timeout_s`` [s]); True if they are."""
    return _READY.wait(timeout_s)


def _say(msg):
    print(f"dampviz: {msg}", file=sys.stderr, flush=True)


def start(warm, say=_say):
    """Run ``warm()`` in a background thread (once per process; a second call while it runs or
    after it is done does nothing), saying on the console what happens. A failed warm-up is
    reported and the views compute anyway (each then reports its own error)."""
    if _READY.is_set() or _STATE["thread"] is not None:
        return

    def run():
        t0 = time.perf_counter()
        try:
            warm()
            say(f"numeric kernels ready in {time.perf_counter() - t0:.1f} s")
        except Exception as err:  # noqa: BLE001 - the views report their own errors
            _STATE["error"] = err
            say(f"preparing the kernels failed ({type(err).__name__}: {err}); the views "
                f"compute on demand")
        finally:
            _READY.set()
    say("loading the numeric kernels in the background (compiled on a first start, about a "
        "minute; loaded from numba's cache in seconds after that); the views show "
        "\u201cpreparing\u201d until they are ready")
    t = threading.Thread(target=run, name="dampviz-warmup", daemon=True)
    _STATE["thread"] = t
    t.start()


def layout():
    """The page's kernel flag and, while preparing, the poll that flips it (per page load)."""
    now = ready()
    return [dcc.Store(id=ids.STORE_KERNELS, data=now),
            dcc.Interval(id=ids.KERNELS_POLL, interval=1000, disabled=now)]


def register(app, reactions):
    """The poll: the flag set (and the poll stopped) once the kernels are ready; the gates'
    router reads the flag, so the open view draws then."""
    @app.callback(Output(ids.STORE_KERNELS, "data"), Output(ids.KERNELS_POLL, "disabled"),
                  Input(ids.KERNELS_POLL, "n_intervals"), prevent_initial_call=True)
    def poll_kernels(_n):
        if not ready():
            raise PreventUpdate
        return True, True

    # in the browser (no request): at page load and when the flag flips; the buttons' own
    # "running" states write the same property while a job runs
    app.clientside_callback(
        ClientsideFunction("dampviz", "whilePreparing"),
        [Output(b, "disabled", allow_duplicate=True) for b in KERNEL_BUTTONS],
        Input(ids.STORE_KERNELS, "data"), prevent_initial_call="initial_duplicate")
