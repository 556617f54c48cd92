"""Work a request starts once its answer has been sent (the prefetch of the next click).

A background thread started while Dash still encodes and sends a move's answer competes with it
for the interpreter; started when the server closes the response, it waits for nothing the
engineer waits for. The app registers :func:`start_after_answer` as Flask's ``after_request``
and ``teardown_request`` hooks (:func:`dampviz.dashboard.create_app`). No dash import here.
"""

from __future__ import annotations

import flask

__all__ = ["AFTER_ANSWER_KEY", "after_answer", "start_after_answer"]

#: the request's work to start once its answer is sent (:func:`after_answer`)
AFTER_ANSWER_KEY = "dampviz_after_answer"


def after_answer(fn):
    """Call ``fn()`` once the answer of the request in flight has been sent, so background work
    does not slow the answer's encoding and sending (the app registers the hooks,
    :func:`start_after_answer`); outside a request, at once."""
    if flask.has_request_context():
        flask.g.setdefault(AFTER_ANSWER_KEY, []).append(fn)
    else:
        fn()


def start_after_answer(response=None):
    """Run the request's :func:`after_answer` work: with ``response``, when the server closes
    it (the answer sent); without, at once (a request that ended in an error)."""
    fns = flask.g.pop(AFTER_ANSWER_KEY, None) if flask.has_request_context() else None
    if not fns:
        return response

    def go():
        for fn in fns:
            fn()
    if response is None:
        go()
    else:
        response.call_on_close(go)
    return response
