"""A bounded, thread-safe LRU of computed results (the dashboard's per-process memo).

One per kind of result (:mod:`services`, :mod:`logfiles`, :mod:`logdata`); one per gunicorn
worker. No dash import here.
"""

from __future__ import annotations

import os
import threading
import weakref
from collections import OrderedDict

_ALL = weakref.WeakSet()


def _after_fork_in_child():
    """A forked process (a Dash background job) has only the thread that forked: a lock or a
    computation in flight that another thread held is never released there. Start afresh."""
    for memo in list(_ALL):
        memo._lock = threading.Lock()
        memo._inflight = {}


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


class Memo:
    """A bounded, thread-safe LRU of computed results, keyed by a string.

    Concurrent requests for the same key compute it once: the others wait for the first.
    In a forked child the locks and the computations in flight start afresh (the results
    already held are kept).
    """

    def __init__(self, maxsize=64):
        self.maxsize = maxsize
        self._data = OrderedDict()
        self._lock = threading.Lock()
        self._inflight = {}
        _ALL.add(self)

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

    def has(self, key) -> bool:
        """True if ``key`` is held (computed, not only in flight)."""
        with self._lock:
            return key in self._data

    def clear(self):
        with self._lock:
            self._data.clear()
