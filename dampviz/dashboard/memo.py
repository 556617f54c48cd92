"""A bounded, thread-safe LRU of computed results (the dashboard's per-process memo).

One per kind of result (:mod:`services`, :mod:`logfiles`, :mod:`logdata`); one per gunicorn
worker. No dash import here.
"""

from __future__ import annotations

import threading
from collections import OrderedDict


class Memo:
    """A bounded, thread-safe LRU of computed results, keyed by a string.

    Concurrent requests for the same key compute it once: the others wait for the first.
    """

    def __init__(self, maxsize=64):
        self.maxsize = maxsize
        self._data = OrderedDict()
        self._lock = threading.Lock()
        self._inflight = {}

    def get(self, key, compute):
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key]
            ev = self._inflight.get(key)
            owner = ev is None
            if owner:
                ev = self._inflight[key] = threading.Event()
        if not owner:
            ev.wait()
            with self._lock:
                if key in self._data:
                    return self._data[key]
            return self.get(key, compute)             # the first one failed: try ourselves
        try:
            value = compute()
            with self._lock:
                self._data[key] = value
                while len(self._data) > self.maxsize:
                    self._data.popitem(last=False)
            return value
        finally:
            with self._lock:
                self._inflight.pop(key, None)
            ev.set()

    def clear(self):
        with self._lock:
            self._data.clear()
