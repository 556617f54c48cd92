"""gunicorn settings that ``gunicorn app:server`` reads from this folder by itself.

Command-line flags (``-w 4``, ``-b 0.0.0.0:8050``) still win. What this file adds:

* the workers' shared memo tier (:mod:`dampviz.dashboard.memo`): when gunicorn starts, a private
  folder is made for this server and named in ``DAMPVIZ_SHARED_MEMO`` before the workers are
  forked, so a result one worker computed (a lap's histograms, the rig's time-domain table) is
  found by the others; the folder is removed when gunicorn stops. A folder set by the caller is
  kept and used as it is.
* the bind address stays gunicorn's default, 127.0.0.1:8000 (loopback only).
"""

import os
import shutil
import tempfile

_MADE = {"dir": None}


def on_starting(server):
    """In the master, before the first worker is forked."""
    if os.environ.get("DAMPVIZ_SHARED_MEMO"):
        return
    folder = tempfile.mkdtemp(prefix="dampviz-memo-")       # mode 0700: this user only
    os.environ["DAMPVIZ_SHARED_MEMO"] = folder
    _MADE["dir"] = folder


def on_exit(server):
    """In the master, when gunicorn stops."""
    if _MADE["dir"]:
        shutil.rmtree(_MADE["dir"], ignore_errors=True)
        _MADE["dir"] = None
