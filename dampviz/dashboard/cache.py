"""Server-side cache of uploads (logs, damper models, vehicles, setup sheets) keyed by content hash.

The browser holds only the key (the SHA-256 of the uploaded bytes). The cache lives on disk
(:mod:`diskcache`), so every gunicorn worker on one host shares it; for several hosts point
``DAMPVIZ_CACHE_DIR`` at shared storage or swap this module for a Redis-backed store. Parsed,
immutable objects (a damper model, a reduced log) are also memoised per process by key: the key is a
content hash, so a memo can never go stale, and no user state is held in it.
"""

from __future__ import annotations

import base64
import binascii
import functools
import hashlib
import os
import pickle
import tempfile
from pathlib import Path

import diskcache

from dampviz.errors import DampvizError

__all__ = ["MAX_UPLOAD_BYTES", "decode_upload", "put_bytes", "get_bytes", "get_object",
           "put_object", "cache_dir", "materialise"]

#: default upload cap [bytes]; override with the environment variable DAMPVIZ_MAX_UPLOAD_MB
MAX_UPLOAD_BYTES = int(float(os.environ.get("DAMPVIZ_MAX_UPLOAD_MB", "50")) * 1024 * 1024)
_CACHE_LIMIT_BYTES = int(float(os.environ.get("DAMPVIZ_CACHE_LIMIT_MB", "2048")) * 1024 * 1024)


def cache_dir() -> Path:
    """Directory of the disk cache: ``$DAMPVIZ_CACHE_DIR`` or ``<tmp>/dampviz-cache``."""
    return Path(os.environ.get("DAMPVIZ_CACHE_DIR",
                               os.path.join(tempfile.gettempdir(), "dampviz-cache")))


@functools.lru_cache(maxsize=4)
def _cache(path: str) -> diskcache.Cache:
    return diskcache.Cache(path, size_limit=_CACHE_LIMIT_BYTES, eviction_policy="least-recently-used")


def _store() -> diskcache.Cache:
    return _cache(str(cache_dir()))


def decode_upload(contents: str, filename: str, max_bytes: int = MAX_UPLOAD_BYTES) -> bytes:
    """Decode a ``dcc.Upload`` data URL (``data:<mime>;base64,<data>``) into bytes.

    Raises
    ------
    DampvizError
        If the contents are not a base64 data URL, are empty, or exceed ``max_bytes``.
    """
    name = filename or "upload"
    if not isinstance(contents, str) or "," not in contents:
        raise DampvizError(f"{name}: upload is not a base64 data URL")
    header, data = contents.split(",", 1)
    if not header.startswith("data:") or ";base64" not in header:
        raise DampvizError(f"{name}: upload is not a base64 data URL (header {header[:40]!r})")
    # base64 is 4/3 of the payload: refuse before decoding
    if len(data) * 3 // 4 > max_bytes + 3:
        raise DampvizError(f"{name}: file is larger than the upload limit of "
                           f"{max_bytes / 1024 / 1024:.0f} MB")
    try:
        raw = base64.b64decode(data, validate=True)
    except (binascii.Error, ValueError) as err:
        raise DampvizError(f"{name}: upload is not valid base64 ({err})") from None
    if len(raw) > max_bytes:
        raise DampvizError(f"{name}: file is larger than the upload limit of "
                           f"{max_bytes / 1024 / 1024:.0f} MB")
    if not raw:
        raise DampvizError(f"{name}: file is empty")
    return raw


def put_bytes(kind: str, raw: bytes, filename: str) -> str:
    """Store uploaded bytes; return the key ``<kind>:<sha256>`` that the browser keeps."""
    digest = hashlib.sha256(raw).hexdigest()
    key = f"{kind}:{digest}"
    store = _store()
    if key not in store:
        store.set(key, {"bytes": raw, "filename": filename})
    return key


def get_bytes(key: str) -> tuple[bytes, str]:
    """Return ``(bytes, filename)`` of an upload key. Raises DampvizError if it is unknown
    (expired from the cache, or a key sent by hand)."""
    if not isinstance(key, str) or ":" not in key:
        raise DampvizError(f"upload key must be '<kind>:<sha256>', got {key!r}")
    item = _store().get(key)
    if item is None:
        raise DampvizError(f"upload {key[:24]}… is no longer in the server cache: upload the "
                           f"file again")
    return item["bytes"], item["filename"]


def put_object(key: str, obj) -> None:
    """Cache a parsed/reduced object (pickled) under ``key``."""
    _store().set("obj:" + key, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def get_object(key: str):
    """Return the cached object for ``key`` or None."""
    data = _store().get("obj:" + key)
    return None if data is None else pickle.loads(data)


def materialise(key: str) -> Path:
    """Write an upload to a file named like the original (the core's readers take paths and
    put the file name in their messages) and return its path. Content-addressed, so reused."""
    raw, filename = get_bytes(key)
    safe = "".join(ch for ch in Path(filename or "upload").name if ch.isalnum() or ch in "._- ")
    folder = cache_dir() / "files" / key.split(":", 1)[1][:32]
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / (safe or "upload")
    if not path.exists() or path.stat().st_size != len(raw):
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_bytes(raw)
        tmp.replace(path)
    return path
