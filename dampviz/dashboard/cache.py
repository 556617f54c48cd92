"""Server-side cache of uploads (logs, damper models, vehicles, setup sheets): content only.

The cache holds the bytes of an upload under the key ``<kind>:<sha256 of the bytes>`` and
nothing else: no file name, no uploader, no time. The browser keeps the key and, in its own
store, the name it uploaded the file under, so two sessions that upload the same bytes under
different names share one entry and each sees its own name.

Everything written to disk is bounded and cleaned:

* the store (:mod:`diskcache`, directory ``$DAMPVIZ_CACHE_DIR`` or ``<tmp>/dampviz-cache-<uid>``)
  holds at most ``DAMPVIZ_CACHE_LIMIT_MB`` (default 2048) and drops the least recently used
  entries beyond that; it is shared by every gunicorn worker on one host (for several hosts,
  point ``DAMPVIZ_CACHE_DIR`` at shared storage owned by the service user and give every host the
  same ``DAMPVIZ_SECRET_KEY``, or swap this module for a Redis-backed store);
* it is a private folder of signed entries (:mod:`storage`): 0700/0600, every entry carries an
  HMAC under the server's key and one that fails is refused (read as missing); uploads are
  stored as bytes and checked against their content hash when read, never unpickled;
* the ``files/`` folder beside it, where :func:`materialise` writes an upload for readers that
  take a path, holds at most :data:`FILES_LIMIT_BYTES` and :data:`FILES_LIMIT_COUNT` files; the
  oldest go first, and temporary files left by a killed process are removed after a minute.
  Its file names come from the key, never from the client, so a hostile name (``..``, 5000
  characters, NUL, a line break) cannot reach the file system.

Parsed, immutable objects (a damper model, a reduced log) are also stored by key, with the key
inside the signed entry (an entry moved to another key is refused): the key is a content hash,
so an entry can never go stale; they must carry no user's name either. A refused upload is
removed again (:func:`discard`), so nothing of it stays on disk.
"""

from __future__ import annotations

import base64
import binascii
import contextlib
import hashlib
import os
import re
import shutil
import tempfile
import threading
import time
from pathlib import Path

import diskcache

from dampviz.errors import DampvizError
from dampviz.logs import display_name

from . import storage

__all__ = ["MAX_UPLOAD_BYTES", "CACHE_LIMIT_BYTES", "FILES_LIMIT_BYTES", "FILES_LIMIT_COUNT",
           "KINDS", "decode_upload", "put_bytes", "get_content", "get_bytes", "has", "check_key",
           "get_object", "put_object", "discard", "provisional", "content_digest", "cache_dir", "root",
           "materialise", "clean_files", "anonymous_name", "display_name"]

#: default upload cap [bytes]; override with the environment variable DAMPVIZ_MAX_UPLOAD_MB
MAX_UPLOAD_BYTES = int(float(os.environ.get("DAMPVIZ_MAX_UPLOAD_MB", "50")) * 1024 * 1024)
#: size limit of the disk store [bytes]; DAMPVIZ_CACHE_LIMIT_MB (default 2048)
CACHE_LIMIT_BYTES = int(float(os.environ.get("DAMPVIZ_CACHE_LIMIT_MB", "2048")) * 1024 * 1024)
_CACHE_LIMIT_BYTES = CACHE_LIMIT_BYTES            # older name
#: the ``files/`` folder: at most this many bytes (a quarter of the store, >= one upload) ...
FILES_LIMIT_BYTES = max(CACHE_LIMIT_BYTES // 4, MAX_UPLOAD_BYTES)
#: ... and at most this many files
FILES_LIMIT_COUNT = 256
#: what an upload key may name
KINDS = ("upload", "model", "vehicle")
_KEY = re.compile(r"^(%s):([0-9a-f]{64})$" % "|".join(KINDS))
_KEY_PREFIX = re.compile(r"^(%s):([0-9a-f]{64})(?:$|[:#|])" % "|".join(KINDS))
_TMP_AGE_S = 60.0                                 # a temporary file older than this is stray
_SUFFIX = {"upload": ".csv", "model": ".csv", "vehicle": ".json"}


#: the cache folder's path (:func:`storage.cache_dir`)
cache_dir = storage.cache_dir


def root() -> Path:
    """The cache folder, made private (0700) if missing, checked and tightened
    (:func:`storage.private_dir`): what every store of the server under it starts from."""
    env = storage.CACHE_ENV if os.environ.get(storage.CACHE_ENV) else None
    return storage.private_dir(cache_dir(), env)


_STORES: dict = {}


def _store() -> diskcache.Cache:
    path = str(cache_dir())
    store = _STORES.get(path)
    if store is None:
        env = storage.CACHE_ENV if os.environ.get(storage.CACHE_ENV) else None
        # every value in a file of its own (none inline in the database), so removing an
        # entry removes its bytes (a refused upload leaves nothing of its content on disk)
        store = storage.open_cache(path, env, size_limit=CACHE_LIMIT_BYTES,
                                   eviction_policy="least-recently-used", disk_min_file_size=0)
        _STORES[path] = store
    return store


def check_key(key) -> tuple[str, str]:
    """``(kind, sha256)`` of an upload key; DampvizError for anything else (a key sent by hand)."""
    m = _KEY.match(key) if isinstance(key, str) and len(key) < 80 else None
    if m is None:
        shown = repr(key[:40] + "…" if len(key) > 40 else key) if isinstance(key, str) \
            else "a value that is not text"
        raise DampvizError(f"upload key must be '<kind>:<sha256>' (kind one of "
                           f"{', '.join(KINDS)}), got {shown}")
    return m.group(1), m.group(2)


def anonymous_name(key) -> str:
    """The neutral file name of an upload key, ``upload-<12 hex>.<ext>``: what the server calls
    an upload where the session's own name is not at hand (it names content, not a user). A key
    derived from an upload key (``upload:<sha256>:<more>``) gets the name of its upload."""
    m = _KEY_PREFIX.match(key) if isinstance(key, str) else None
    if m is None:                                   # a derived key (e.g. a log read with a mapping)
        check_key(key)
    return f"{m.group(1)}-{m.group(2)[:12]}{_SUFFIX[m.group(1)]}"


def decode_upload(contents, filename, max_bytes: int = MAX_UPLOAD_BYTES) -> bytes:
    """Decode a ``dcc.Upload`` data URL (``data:<mime>;base64,<data>``) into bytes.

    ``filename`` (from the client: any value) only names the file in messages, as
    :func:`display_name` shows it.

    Raises
    ------
    DampvizError
        If the contents are not a base64 data URL, are empty, or exceed ``max_bytes``.
    """
    name = display_name(filename, "upload")
    if not isinstance(contents, str) or "," not in contents:
        raise DampvizError(f"{name}: upload is not a base64 data URL (the file's contents as "
                           f"the upload field sends them)")
    header, data = contents.split(",", 1)
    if not header.startswith("data:") or ";base64" not in header[:200]:
        raise DampvizError(f"{name}: the upload is not a base64 data URL (it should start "
                           f"with 'data:<type>;base64,')")
    # base64 is 4/3 of the payload: refuse before decoding
    if len(data) * 3 // 4 > max_bytes + 3:
        raise DampvizError(f"{name}: file is larger than the upload limit of "
                           f"{max_bytes / 1024 / 1024:.0f} MB")
    try:
        raw = base64.b64decode(data, validate=True)
    except (binascii.Error, ValueError):
        raise DampvizError(f"{name}: the upload is not valid base64 (the data URL is "
                           f"damaged)") from None
    if len(raw) > max_bytes:
        raise DampvizError(f"{name}: file is larger than the upload limit of "
                           f"{max_bytes / 1024 / 1024:.0f} MB")
    if not raw:
        raise DampvizError(f"{name}: file is empty")
    return raw


def content_digest(raw) -> str:
    """The sha256 (hex) an upload's key names its bytes by."""
    return hashlib.sha256(bytes(raw)).hexdigest()


def put_bytes(kind: str, raw: bytes, filename=None) -> str:
    """Store uploaded bytes and return their key ``<kind>:<sha256>`` (what the browser keeps).

    Only the content is stored. ``filename`` is accepted for older callers and ignored: the
    name belongs to the session that uploaded the file (its browser store), never to the cache.
    """
    if kind not in KINDS:
        raise DampvizError(f"upload kind must be one of {', '.join(KINDS)}, got {kind!r}")
    if not isinstance(raw, (bytes, bytearray, memoryview)):
        raise DampvizError("an upload must be bytes")
    raw = bytes(raw)
    key = f"{kind}:{content_digest(raw)}"
    made = getattr(_PROVISIONAL, "made", None)
    if made is not None and key not in made and key not in _store():
        made.append(key)
    _store().set(key, raw)          # (again: an entry that fails its check is replaced)
    return key


_PROVISIONAL = threading.local()


@contextlib.contextmanager
def provisional():
    """A block whose new uploads stay only if it ends normally: every key :func:`put_bytes`
    adds inside it that the cache did not hold before is discarded again (:func:`discard`)
    when the block raises, so nothing of a refused upload (a vehicle that fails its session,
    a setup sheet whose import is refused after its vehicle was stored) stays on disk.
    Blocks nest (the outermost one decides)."""
    outer = getattr(_PROVISIONAL, "made", None)
    if outer is not None:
        yield
        return
    _PROVISIONAL.made = []
    try:
        yield
    except BaseException:
        for key in _PROVISIONAL.made:
            try:
                discard(key)
            except Exception:  # noqa: BLE001 - the refusal's message matters more
                pass
        raise
    finally:
        _PROVISIONAL.made = None


def has(key) -> bool:
    """True if the cache still holds the upload ``key`` (False for a malformed key)."""
    try:
        check_key(key)
    except DampvizError:
        return False
    return key in _store()


def get_content(key) -> bytes:
    """The bytes of an upload key. Raises DampvizError for a malformed key or one the cache no
    longer holds (dropped by the size limit, or a key sent by hand)."""
    _kind, digest = check_key(key)
    store = _store()
    item = store.get(key)
    if type(item) is not bytes or hashlib.sha256(item).hexdigest() != digest:
        if item is not None:                        # signed, but not the bytes of this key
            store.delete(key)
        raise DampvizError(f"upload {key[:20]}… is no longer in the server cache: upload the "
                           f"file again")
    return item


def get_bytes(key) -> tuple[bytes, str]:
    """``(bytes, neutral name)`` of an upload key, for older callers: the name is
    :func:`anonymous_name` (the cache keeps no client name). Prefer :func:`get_content` and the
    session's own name."""
    return get_content(key), anonymous_name(key)


def put_object(key: str, obj) -> None:
    """Cache a parsed/reduced object under ``key`` (a signed entry that holds the key too). It
    must hold no user's name."""
    _store().set("obj:" + str(key), ("obj", str(key), obj))


def get_object(key: str):
    """Return the cached object for ``key`` or None (also for an entry that is not signed by
    this server or was written for another key)."""
    item = _store().get("obj:" + str(key))
    if isinstance(item, tuple) and len(item) == 3 and item[:2] == ("obj", str(key)):
        return item[2]
    return None


def discard(key) -> None:
    """Remove the upload ``key``, the objects parsed from it and its file in ``files/`` (after
    the upload was refused: nothing of a refused file stays on disk). A malformed key is
    ignored."""
    try:
        _kind, digest = check_key(key)
    except DampvizError:
        return
    store = _store()
    store.delete(key)
    store.delete("obj:" + key)
    shutil.rmtree(_files_dir() / digest[:32], ignore_errors=True)


def _files_dir() -> Path:
    return cache_dir() / "files"


def clean_files(limit_bytes: int | None = None, limit_count: int | None = None,
                keep: Path | None = None) -> int:
    """Bound the ``files/`` folder: remove stray temporary files older than a minute, then the
    least recently written files until at most ``limit_bytes`` and ``limit_count`` remain
    (defaults :data:`FILES_LIMIT_BYTES`, :data:`FILES_LIMIT_COUNT`), and empty folders.
    ``keep`` is never removed. Returns how many files were removed."""
    limit_bytes = FILES_LIMIT_BYTES if limit_bytes is None else limit_bytes
    limit_count = FILES_LIMIT_COUNT if limit_count is None else limit_count
    root = _files_dir()
    if not root.is_dir():
        return 0
    now, removed, entries = time.time(), 0, []
    for p in root.rglob("*"):
        try:
            st = p.stat()
        except OSError:
            continue                                   # removed meanwhile by another worker
        if not p.is_file():
            continue
        if p.name.endswith(".tmp"):
            if now - st.st_mtime > _TMP_AGE_S:
                removed += _unlink(p)
            continue
        entries.append((st.st_mtime, st.st_size, p))
    entries.sort(key=lambda e: e[0])                   # oldest first
    total, count = sum(e[1] for e in entries), len(entries)
    for _mtime, size, p in entries:
        if total <= limit_bytes and count <= limit_count:
            break
        if keep is not None and p == keep:
            continue
        if _unlink(p):
            removed += 1
            total, count = total - size, count - 1
    for d in sorted((d for d in root.iterdir() if d.is_dir()), reverse=True):
        try:
            d.rmdir()                                  # only succeeds when empty
        except OSError:
            pass
    return removed


def _unlink(p: Path) -> int:
    try:
        p.unlink()
        return 1
    except OSError:
        return 0


def materialise(key) -> Path:
    """Write an upload to ``files/<sha256[:32]>/<kind>-<12 hex>.<ext>`` (for readers that take a
    path) and return the path. Content-addressed, so reused; the folder is kept within its
    bounds (:func:`clean_files`). The name is :func:`anonymous_name`, never a client's."""
    raw = get_content(key)
    _kind, digest = check_key(key)
    folder = _files_dir() / digest[:32]
    path = folder / anonymous_name(key)
    try:
        ok = path.stat().st_size == len(raw)
    except OSError:
        ok = False
    if not ok:
        storage.private_dir(_files_dir())
        folder.mkdir(mode=0o700, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".w", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(raw)
            os.replace(tmp, path)
        except BaseException:
            _unlink(Path(tmp))
            raise
        clean_files(keep=path)
    return path
