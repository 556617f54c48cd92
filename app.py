"""dampviz dashboard: ``python app.py [--host H] [--port P] [--debug]``; ``gunicorn app:server -w 4``."""

from __future__ import annotations

import argparse
import logging

import dash
from dash.exceptions import DashException
from flask import jsonify
from werkzeug.exceptions import HTTPException

from dampviz.dashboard import cache, callbacks, layout


def create_app() -> dash.Dash:
    """Build the Dash app: layout (a function, so every page load starts a fresh session),
    callbacks, the app-wide callback error handler, the upload cap and a JSON error handler
    that answers malformed requests with 400 instead of a 500 page."""
    app = dash.Dash(__name__, title="dampviz", update_title=None,
                    suppress_callback_exceptions=False, on_error=callbacks.handle_error)
    app.layout = layout.build_layout
    callbacks.register(app)
    server = app.server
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
        return jsonify(error=f"bad request: {type(err).__name__}: {err}"), 400

    return app


app = create_app()
server = app.server


def parse_args(argv=None):
    """Command line: ``--host`` (default 127.0.0.1), ``--port`` (8050), ``--debug`` (off)."""
    parser = argparse.ArgumentParser(description="Serve the dampviz dashboard.")
    parser.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8050, help="port (default 8050)")
    parser.add_argument("--debug", action="store_true", help="Dash debug mode (dev tools, reload)")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    logging.basicConfig(level=logging.INFO)
    app.run(host=args.host, port=args.port, debug=args.debug)


if __name__ == "__main__":
    main()
