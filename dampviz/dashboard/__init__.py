"""The dampviz Dash dashboard (the only part of dampviz that imports dash and plotly).

How the house is laid out:

* :mod:`ids` component ids only; :mod:`style` colours, figure scaffold, graph component;
* :mod:`session` what the browser holds (setups as ``Setup.to_dict``, options) and its one way
  into the core; :mod:`files` shipped and uploaded files; :mod:`cache` the upload disk cache;
* :mod:`services` memoised core calls (metrics, sweeps, FRFs, lap and log histograms);
* :mod:`memo` the one memo registry; :mod:`prefetch` the next click's answer in the background;
* :mod:`controls` the left column; :mod:`summary` the summary strip's and slider readouts'
  builders (joined to every view's answer: :mod:`views.strip`);
  :mod:`uploads` every upload; :mod:`messages` the error banner;
* :mod:`framework` the :class:`~framework.View` of a tab and :func:`~framework.install`;
  :mod:`gates` what a view's gate carries; :mod:`reactions` the browser's reactions, composed;
* :mod:`views` one module per tab (frf, criterion, rig, curves, histograms, laptime,
  optimise, sheet), each declaring its ``VIEW`` and its pure figure builders.

:func:`create_app` builds the app from them: the tabs are :data:`VIEWS`, in order.
"""

from __future__ import annotations

import logging

import dash
from dash import dcc, html
from dash.exceptions import DashException
from flask import jsonify
from werkzeug.exceptions import HTTPException

from . import (background, cache, controls, files, htmltext, ids, messages, persistence,
               prefetch, proposal, services, storage, summary, warmup)
from . import session as sess
from . import newvehicle, uploads
from .framework import install
from .gates import gate_store, kick_store
from .views import criterion, curves, frf, histograms, laptime, optimise, rig, sheet
from .views import help as help_view
from .views import spectrum
from .views import zeta as zeta_view
from . import helpbox, helptext
from .views.strip import STRIP

#: the tabs, in order: one View each (adding a tab is its module and its line here)
VIEWS = (frf.VIEW, criterion.VIEW, rig.VIEW, curves.VIEW, histograms.VIEW, spectrum.VIEW,
         laptime.VIEW, optimise.VIEW, sheet.VIEW, zeta_view.VIEW, help_view.VIEW)
#: the parts that are not tabs, each with ``register(app, reactions)``
PARTS = (messages, controls, uploads, persistence, proposal, newvehicle, warmup)


#: view name -> its key in helptext.VIEW_HELP where they differ
_HELP_KEY = {"hist": "histograms"}


def _with_help(view):
    """The view's tab with its "?" (helpbox.py) first, beside the title of its plot (a view
    that shows its own title row, or has no help, is left as it is)."""
    tab = view.layout()
    key = _HELP_KEY.get(view.name, view.name)
    if key in helptext.VIEW_HELP and key != "zeta":
        kids = tab.children if isinstance(tab.children, list) else [tab.children]
        tab.children = [helpbox.question(key), *kids]
    return tab


def build_layout():
    """The whole page. Called per page load (a function layout), so the stores start fresh for
    every browser session and the file lists are current."""
    s = sess.default_session()
    opts = dict(sess.DEFAULT_OPTIONS)
    stores = [dcc.Store(id=ids.STORE_SETUP, data=s), dcc.Store(id=ids.STORE_OPTIONS, data=opts),
              dcc.Store(id=ids.STORE_MODELS, data={}),
              dcc.Store(id=ids.STORE_BASELINES, data={k: None for k in sess.SLOTS})]
    stores += [dcc.Store(id=i) for i in (
        ids.STORE_BASELINE, ids.STORE_LAST_MOVE, ids.STORE_LOG_KEY, ids.STORE_LOG_NAME, ids.STORE_RMAP, ids.STORE_PENDING,
        ids.STORE_CLICKSTEPS, ids.STORE_RIG_ITERATION)]
    stores += [gate_store(v.name) for v in VIEWS] + [kick_store()]
    stores += [htmltext.Relay(id=ids.RELAY_MOVE)]
    stores += persistence.stores()
    stores += warmup.layout()
    stores += laptime.stores()
    main = html.Div(className="main-area", children=[
        messages.layout(),
        proposal.layout(),
        # the upload cap for assets/upload_limit.js, which reports files the browser refuses
        html.Div(id=ids.UPLOAD_LIMIT, style={"display": "none"},
                 **{"data-max-bytes": str(cache.MAX_UPLOAD_BYTES)}),
        # the strip and, beside it, the lap time that runs on request (views/laptime.py)
        html.Div(className="summary-row", children=[summary.layout(), laptime.strip_item()]),
        dcc.Tabs(id=ids.TABS, value=ids.TAB_FRF, className="tabs",
                 children=[_with_help(v) for v in VIEWS])])
    # the labels, units and help text around the controls: one component per static part
    return htmltext.collapse(html.Div(className="app-root",
                                      children=[*stores, controls.layout(s, opts), main]))


def create_app(name="dampviz", warm=True) -> dash.Dash:
    """The Dash app: layout (a function, so every page load starts a fresh session), every
    part's callbacks, the app-wide error handler, the upload cap and a JSON error handler that
    answers malformed requests with 400 instead of a 500 page. ``warm`` loads (or compiles) the
    numba kernels and fills the memos of the default session in the background
    (:mod:`warmup`: the views show "preparing" until then).

    Raises
    ------
    storage.StartupError
        If a cache folder of the environment is unsafe (another user's, or writable by others)
        or ``DAMPVIZ_SECRET_KEY`` is too short: the message names the folder and the fix.
    """
    storage.check_start()
    app = dash.Dash(name, title="dampviz", update_title=None, suppress_callback_exceptions=False,
                    on_error=messages.handle_error, assets_folder=str(files.ROOT / "assets"))
    app.layout = build_layout
    install(app, PARTS, VIEWS, STRIP)    # parts, views, gates, then the reactions composed
    if warm:
        warmup.start(services.warm)     # in the background: the server answers at once
    else:
        warmup.mark_ready()
    server = app.server
    # Dash signs background-job handles and page tokens with this (derived from the server's key,
    # never stored on disk; otherwise Dash keeps its secret in the jobs' store)
    server.secret_key = storage.dash_secret()
    # the prefetch of the next click starts once a move's answer is sent (prefetch.py)
    server.after_request(background.start_after_answer)
    server.before_request(prefetch.note_request)     # the ring of neighbours waits for quiet
    server.teardown_request(lambda _exc: background.start_after_answer())
    # base64 makes an upload 4/3 larger; leave room for the rest of the callback request
    server.config["MAX_CONTENT_LENGTH"] = cache.MAX_UPLOAD_BYTES * 4 // 3 + 1024 * 1024

    @server.errorhandler(Exception)
    def _json_error(err):                       # never a 500 page or a traceback to the client
        if isinstance(err, HTTPException):
            return jsonify(error=err.description), err.code
        log = logging.getLogger("dampviz.dashboard")
        if isinstance(err, (DashException, ValueError, KeyError, TypeError, IndexError)):
            log.warning("malformed request rejected: %s: %s", type(err).__name__, err)
        else:
            log.exception("request failed")
        return jsonify(error=messages.request_error(err)), 400     # no class name, no path

    return app
