"""A bounded, thread-safe LRU of computed results (the dashboard's per-process memo).

One per kind of result (:mod:`services`, :mod:`logfiles`, :mod:`logdata`); one per gunicorn
worker. No dash import here.

**The workers' shared tier.** Under gunicorn each worker has its own memo, so a slider move that
lands on the other worker would compute again what the first one already has (the lap, the rig's
time-domain table: 150-300 ms). When the environment variable :data:`SHARED_ENV` names a folder
(``gunicorn.conf.py`` makes one per server when gunicorn starts, and removes it when it stops), the
memos created with a ``shared`` name also keep their results there, in a :mod:`diskcache` store
bounded to :data:`SHARED_LIMIT_BYTES`: a worker that misses in its own memo looks there before it
computes. Only small derived results are shared (a few kB each: metrics, sweeps, histogram
summaries, tables), never a lap's time histories. The folder is one server's, of one code version,
so an entry can never go stale. Any failure of the tier (a full disk, a removed folder) only costs
the computation.
"""

from __future__ import annotations

import os
import threading
import weakref
from collections import OrderedDict

_ALL = weakref.WeakSet()
#: the environment variable naming the workers' shared folder (unset: no shared tier)
SHARED_ENV = "DAMPVIZ_SHARED_MEMO"
#: size limit of the shared tier [bytes]
SHARED_LIMIT_BYTES = 256 * 1024 * 1024
_TIER = {"dir": None, "store": None}
_TIER_LOCK = threading.Lock()


def _after_fork_in_child():
    """A forked process (a Dash background job) has only the thread that forked: a lock or a
    computation in flight that another thread held is never released there. Start afresh."""
    global _TIER_LOCK
    for memo in list(_ALL):
        memo._lock = threading.Lock()
        memo._inflight = {}
    _TIER_LOCK = threading.Lock()
    _TIER.update(dir=None, store=None)         # a connection is never used across a fork


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


def shared_store():
    """The workers' shared :class:`diskcache.Cache` of this process, or None when
    :data:`SHARED_ENV` is unset or the folder cannot be opened."""
    folder = os.environ.get(SHARED_ENV) or None
    with _TIER_LOCK:
        if folder != _TIER["dir"]:
            if _TIER["store"] is not None:
                _TIER["store"].close()
            store = None
            if folder:
                try:
                    import diskcache

                    store = diskcache.Cache(folder, size_limit=SHARED_LIMIT_BYTES, timeout=1.0)
                except Exception:  # noqa: BLE001 - no tier is only slower
                    store = None
            _TIER.update(dir=folder, store=store)
        return _TIER["store"]


def claim(key, expire_s=120.0) -> bool:
    """True if this process may start the work named ``key`` (a prefetch): always without a
    shared tier; with one, only the first worker to ask within ``expire_s`` [s]."""
    store = shared_store()
    if store is None:
        return True
    try:
        return bool(store.add("claim:" + key, 1, expire=expire_s))
    except Exception:  # noqa: BLE001
        return True


class Memo:
    """A bounded, thread-safe LRU of computed results, keyed by a string.

    Concurrent requests for the same key compute it once: the others wait for the first.
    In a forked child the locks and the computations in flight start afresh (the results
    already held are kept).

    Parameters
    ----------
    maxsize : int
        Entries kept in this process.
    shared : str, optional
        The memo's name in the workers' shared tier (see the module's notes); None keeps its
        results in this process only (large ones: a lap's time histories, a parsed log).
    """

    def __init__(self, maxsize=64, shared=None):
        self.maxsize = maxsize
        self.shared = shared
        self._data = OrderedDict()
        self._lock = threading.Lock()
        self._inflight = {}
        _ALL.add(self)

    def _shared_get(self, key):
        store = shared_store() if self.shared else None
        if store is None:
            return None, False
        try:
            value = store.get(f"{self.shared}:{key}", default=_MISSING)
        except Exception:  # noqa: BLE001 - a broken entry is computed again
            return None, False
        return (None, False) if value is _MISSING else (value, True)

    def _shared_put(self, key, value):
        store = shared_store() if self.shared else None
        if store is not None:
            try:
                store.set(f"{self.shared}:{key}", value)
            except Exception:  # noqa: BLE001
                pass

    def _keep(self, key, value):
        with self._lock:
            self._data[key] = value
            while len(self._data) > self.maxsize:
                self._data.popitem(last=False)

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
            value, found = self._shared_get(key)
            if not found:
                value = compute()
                self._shared_put(key, value)
            self._keep(key, value)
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
        """Forget this process's entries (the shared tier keeps its own)."""
        with self._lock:
            self._data.clear()


_MISSING = object()
