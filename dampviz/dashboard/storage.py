"""What the server keeps on disk: private folders and signed entries (nothing read back runs code).

Every disk store of the dashboard (the upload cache, the background jobs' store, the gunicorn
workers' shared memo tier) is a :mod:`diskcache` folder opened by :func:`open_cache`:

* **signed entries.** :class:`SignedDisk` writes every value as
  ``DVZ1 | kind | HMAC-SHA256 | payload`` and reads back only what carries a valid tag under the
  server's key: bytes stay bytes (an upload is never unpickled), other values are pickled but
  unpickled only after their tag is checked. An entry diskcache itself would unpickle (a planted
  pickle, a pickled key, an entry of an older version, one signed with another key) is refused
  and reads as missing: the result is computed again or the upload asked for again.
* **private entries** (the shared memo tier, whose answers carry the names a client gave its
  uploads): :class:`PrivateDisk` encrypts every value with AES-256-GCM (the ``cryptography``
  package) under a key derived from the server's, so the folder holds neither a readable name
  nor a value that could be changed unnoticed (the GCM tag is the signature).
* **the key never touches the cache folder.** It comes from the environment variable
  :data:`SECRET_ENV` (set it to the same value on every host that shares a cache folder, or to
  keep the cache across restarts); otherwise it is made once per server: ``gunicorn.conf.py``
  makes it in the master before the workers fork, ``python app.py`` when the app is created,
  and it is put into this process's environment so the workers and the forked background jobs
  share it. Dash's own signing secret (background-job handles, page tokens) is derived from the
  same key (:func:`dash_secret`), so it is no longer stored in the jobs' store.
* **private folders.** Every folder the server makes is mode 0700 and every file 0600
  (:func:`private_dir`); an existing folder of the server's own with looser modes is tightened.
  A folder named by :data:`CACHE_ENV` or :data:`SHARED_ENV` that is not owned by the server's
  user, or that group or others may write, is refused at start (:func:`check_start`) with a
  message naming the folder and the fix: a folder others can write is a folder others can plant
  entries in.
* **per-server folders** (the shared memo tier) are named ``dampviz-memo-<pid>-<random>`` and
  hold a lock while their server lives; :func:`sweep_stale` removes those whose server died
  without cleaning up (a SIGKILL of the gunicorn master).

No dash import here.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import hmac
import io
import logging
import os
import pickle
import re
import secrets
import shutil
import stat
import tempfile
import time
from pathlib import Path

import diskcache
from diskcache.core import MODE_BINARY, MODE_RAW, UNKNOWN

from dampviz.errors import DampvizError

__all__ = ["SECRET_ENV", "CACHE_ENV", "SHARED_ENV", "MIN_KEY_CHARS", "StartupError",
           "RefusedEntry", "SignedDisk", "PrivateDisk", "server_key", "dash_secret", "private_dir",
           "open_cache", "check_start", "check_folder", "make_server_dir", "sweep_stale",
           "DB_NAME"]

log = logging.getLogger("dampviz.dashboard")

#: the environment variable holding the key that signs every disk entry
SECRET_ENV = "DAMPVIZ_SECRET_KEY"
#: the upload cache's folder (see :mod:`cache`)
CACHE_ENV = "DAMPVIZ_CACHE_DIR"
#: the gunicorn workers' shared memo folder (see :mod:`memo`)
SHARED_ENV = "DAMPVIZ_SHARED_MEMO"
#: shortest key accepted from :data:`SECRET_ENV` [characters]
MIN_KEY_CHARS = 32
#: diskcache's database file in each folder
DB_NAME = diskcache.core.DBNAME
_MAGIC = b"DVZ1"
_KIND_BYTES, _KIND_PICKLE, _KIND_SECRET = b"B", b"P", b"E"
_NONCE = 12                                     # AES-GCM's nonce [bytes]
_TAG = hashlib.sha256().digest_size
_HEAD = len(_MAGIC) + 1 + _TAG
_LOCK_NAME = ".server.lock"
_STALE_UNLOCKED_S = 3600.0          # a per-server folder without its lock file, older than this
_TIGHTENED: set = set()
#: the only value files a signed store reads (diskcache's own names: ``ab/cd/<28 hex>.val``)
_VALUE_FILE = re.compile(r"^[0-9a-f]{2}[/\\][0-9a-f]{2}[/\\][0-9a-f]{28}\.val$")


class StartupError(DampvizError):
    """The server cannot start safely (a folder or key of the environment is unsafe)."""


class RefusedEntry(OSError):
    """A disk entry that is not signed by this server's key (diskcache reads it as missing)."""


# ------------------------------------------------------------------------------------------------
# the key
# ------------------------------------------------------------------------------------------------
def server_key() -> bytes:
    """The key that signs disk entries: :data:`SECRET_ENV`, or one made now for this server (and
    put into the environment, so forked workers and jobs share it). Never written to disk.

    Raises
    ------
    StartupError
        If :data:`SECRET_ENV` is set but shorter than :data:`MIN_KEY_CHARS`.
    """
    text = os.environ.get(SECRET_ENV)
    if not text:
        text = secrets.token_hex(32)
        os.environ[SECRET_ENV] = text
    elif len(text) < MIN_KEY_CHARS:
        raise StartupError(f"{SECRET_ENV} is {len(text)} characters long; it must be at least "
                           f"{MIN_KEY_CHARS} (make one with: python -c \"import secrets; "
                           f"print(secrets.token_hex(32))\")")
    return hashlib.sha256(b"dampviz-entries\x00" + text.encode("utf-8")).digest()


def dash_secret() -> bytes:
    """Dash's signing secret (background-job handles, page tokens), derived from the server key:
    every worker agrees on it and it is never stored in the jobs' store."""
    return hmac.new(server_key(), b"dash-signing", hashlib.sha256).hexdigest().encode()


def _private_key(key: bytes) -> bytes:
    """The AES-256 key of private entries, derived from the signing key ``key``."""
    return hmac.new(key, b"dampviz-private-entries", hashlib.sha256).digest()


# ------------------------------------------------------------------------------------------------
# signed entries
# ------------------------------------------------------------------------------------------------
def _tag(key: bytes, kind: bytes, payload) -> bytes:
    mac = hmac.new(key, _MAGIC + kind, hashlib.sha256)
    mac.update(payload)
    return mac.digest()


def seal(value, key: bytes | None = None, private: bool = False) -> bytes:
    """The signed blob of ``value``: bytes as they are, anything else pickled; ``private``:
    encrypted and authenticated instead (AES-256-GCM, ``DVZ1 | E | nonce | ciphertext+tag``)."""
    key = server_key() if key is None else key
    if type(value) is bytes:
        kind, payload = _KIND_BYTES, value
    else:
        kind, payload = _KIND_PICKLE, pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    if private:
        from cryptography.hazmat.primitives.ciphers.aead import AESGCM

        nonce = secrets.token_bytes(_NONCE)
        return _MAGIC + _KIND_SECRET + nonce + AESGCM(_private_key(key)).encrypt(
            nonce, kind + payload, _MAGIC + _KIND_SECRET)
    return _MAGIC + kind + _tag(key, kind, payload) + payload


def _open_private(view, key):
    from cryptography.exceptions import InvalidTag
    from cryptography.hazmat.primitives.ciphers.aead import AESGCM

    head = len(_MAGIC) + 1
    if len(view) < head + _NONCE + 16 + 1:
        raise RefusedEntry("a malformed private entry")
    try:
        plain = AESGCM(_private_key(key)).decrypt(bytes(view[head:head + _NONCE]),
                                                  bytes(view[head + _NONCE:]),
                                                  _MAGIC + _KIND_SECRET)
    except InvalidTag:
        raise RefusedEntry("a private disk entry failed its check") from None
    kind, payload = plain[:1], plain[1:]
    if kind == _KIND_BYTES:
        return payload
    if kind == _KIND_PICKLE:
        return pickle.loads(payload)
    raise RefusedEntry("a malformed private entry")


def unseal(blob, key: bytes | None = None, private: bool = False):
    """The value of a signed blob; :class:`RefusedEntry` if it is not one signed with ``key``
    (nothing is unpickled before the tag is checked). ``private``: only an encrypted blob of
    :func:`seal` ``(private=True)`` is read, and a signed one only otherwise."""
    key = server_key() if key is None else key
    if not isinstance(blob, (bytes, bytearray, memoryview)) or len(blob) < _HEAD \
            or bytes(blob[:len(_MAGIC)]) != _MAGIC:
        raise RefusedEntry("not a signed dampviz entry")
    view = memoryview(blob)
    kind = bytes(view[len(_MAGIC):len(_MAGIC) + 1])
    if private or kind == _KIND_SECRET:
        if not (private and kind == _KIND_SECRET):
            raise RefusedEntry("a signed entry where a private one belongs, or the reverse")
        return _open_private(view, key)
    tag = bytes(view[len(_MAGIC) + 1:_HEAD])
    payload = view[_HEAD:]
    if kind not in (_KIND_BYTES, _KIND_PICKLE) or \
            not hmac.compare_digest(tag, _tag(key, kind, payload)):
        raise RefusedEntry("a disk entry failed its signature check")
    return bytes(payload) if kind == _KIND_BYTES else pickle.loads(payload)


class SignedDisk(diskcache.Disk):
    """A :class:`diskcache.Disk` that signs every value and refuses every entry it did not sign.

    Keys are stored as they are (text, bytes or integers: diskcache pickles other keys, and
    this disk refuses to read a pickled key); values go through :func:`seal` and come back
    through :func:`unseal`; files are written 0600 in folders 0700. A refused entry raises
    :class:`RefusedEntry`, an :class:`OSError`, which :meth:`diskcache.Cache.get` answers as a
    miss.
    """

    #: encrypt values (:class:`PrivateDisk`)
    private = False

    def __init__(self, directory, **kwargs):
        super().__init__(directory, **kwargs)
        self._key = server_key()

    def put(self, key):
        if type(key) not in (str, bytes, int):
            raise TypeError(f"a signed store's keys are text, bytes or integers, got "
                            f"{type(key).__name__}")
        return super().put(key)

    def get(self, key, raw):
        if not raw:
            raise RefusedEntry("a pickled key in a signed store")
        return super().get(key, raw)

    def store(self, value, read, key=UNKNOWN):
        if read:
            raise TypeError("a signed store takes values, not files")
        return super().store(seal(value, self._key, self.private), False, key)

    def fetch(self, mode, filename, value, read):
        if read or mode not in (MODE_RAW, MODE_BINARY) or (
                mode == MODE_BINARY and not (isinstance(filename, str)
                                             and _VALUE_FILE.match(filename))):
            raise RefusedEntry("an entry a signed store did not write")
        try:
            blob = super().fetch(mode, filename, value, False)
        except OSError:
            raise                               # removed meanwhile: diskcache reads a miss
        except Exception:  # noqa: BLE001 - a malformed row
            raise RefusedEntry("a malformed entry") from None
        return unseal(blob, self._key, self.private)

    def filename(self, key=UNKNOWN, value=UNKNOWN):
        filename, full_path = super().filename(key, value)
        folder = self._directory
        for part in Path(filename).parts[:-1]:                # the two levels, 0700
            folder = os.path.join(folder, part)
            try:
                os.mkdir(folder, 0o700)
            except FileExistsError:
                pass
        return filename, full_path

    def _write(self, full_path, iterator, mode, encoding=None):
        fd = os.open(full_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as writer:
            if isinstance(iterator, io.BytesIO):       # one write (iterating it yields lines)
                return writer.write(iterator.getbuffer())
            size = 0
            for chunk in iterator:
                size += len(chunk)
                writer.write(chunk)
        return size


class PrivateDisk(SignedDisk):
    """A :class:`SignedDisk` whose values are encrypted too (AES-256-GCM, a fresh nonce per
    entry, the tag checked before anything is unpickled): what the folder holds is unreadable
    without the server's key (the shared memo tier: its answers carry upload names)."""

    private = True


# ------------------------------------------------------------------------------------------------
# private folders
# ------------------------------------------------------------------------------------------------
def _owner(uid) -> str:
    try:
        import pwd

        return f"{pwd.getpwuid(uid).pw_name} (uid {uid})"
    except (ImportError, KeyError):
        return f"uid {uid}"


def check_folder(path, env: str | None = None) -> None:
    """Refuse a folder the server must not use: not a folder, not owned by the server's user,
    or writable by group or others (``env``, the variable that named it, is quoted in the
    message with the fix). A folder that does not exist yet passes (it is made 0700).

    Raises
    ------
    StartupError
        Naming the folder, what is wrong and how to fix it.
    """
    path = Path(path)
    named = f"{env}={path}" if env else str(path)
    try:
        st = os.stat(path) if env else os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as err:
        raise StartupError(f"the cache folder {named} cannot be read ({err.strerror}): set "
                           f"{env or CACHE_ENV} to a folder of the server's user") from None
    if stat.S_ISLNK(st.st_mode):
        raise StartupError(f"the cache folder {named} is a symbolic link in a shared temporary "
                           f"folder: remove it, or set {CACHE_ENV} to a folder of the server's "
                           f"user")
    if not stat.S_ISDIR(st.st_mode):
        raise StartupError(f"the cache folder {named} is not a folder: remove it or set "
                           f"{env or CACHE_ENV} to another path")
    me = os.geteuid()
    if st.st_uid != me:
        raise StartupError(f"the cache folder {named} is owned by {_owner(st.st_uid)}, not by "
                           f"the server's user {_owner(me)}: another user could plant or read "
                           f"its entries. Fix: use a folder of the server's user (mkdir -m 700 "
                           f"<folder>; export {env or CACHE_ENV}=<folder>), or remove {path}")
    if env and st.st_mode & 0o022:
        raise StartupError(f"the cache folder {named} is writable by group or others (mode "
                           f"{stat.S_IMODE(st.st_mode):04o}): another user could plant "
                           f"entries. Fix: chmod 700 {path}")


def _tighten(path: Path) -> None:
    """Mode 0700 on ``path`` and every folder below it, 0600 on every file (the server's own)."""
    me = os.geteuid()
    for root, dirs, names in os.walk(path):
        for d in dirs:
            _chmod_own(os.path.join(root, d), 0o700, me)
        for n in names:
            _chmod_own(os.path.join(root, n), 0o600, me)
    _chmod_own(str(path), 0o700, me)


def _chmod_own(p: str, mode: int, me: int) -> None:
    try:
        st = os.lstat(p)
        if st.st_uid == me and not stat.S_ISLNK(st.st_mode) and stat.S_IMODE(st.st_mode) & ~mode:
            os.chmod(p, stat.S_IMODE(st.st_mode) & mode)
    except OSError:
        pass


def private_dir(path, env: str | None = None) -> Path:
    """The folder ``path``, made 0700 if missing, checked (:func:`check_folder`) and, once per
    process, tightened: folders 0700, files 0600 (what an older version left readable).

    Parameters
    ----------
    path : str or Path
        The folder.
    env : str, optional
        The environment variable that named it (None: a default folder of the server).
    """
    path = Path(path)
    check_folder(path, env)
    try:
        os.makedirs(path.parent, exist_ok=True)
        os.mkdir(path, 0o700)
    except FileExistsError:
        pass
    check_folder(path, env)                     # made meanwhile by someone else: check it again
    real = str(path.resolve())
    if real not in _TIGHTENED:
        _tighten(path)
        _TIGHTENED.add(real)
    return path


#: SQLite's write-ahead log of a store is checkpointed every 256 pages (1 MB) and cut back to
#: 1 MB after it: diskcache's size limit counts the database and the value files, not the log,
#: which otherwise stays at its largest (4 MB and more per store)
_SQLITE_BOUNDS = {"sqlite_wal_autocheckpoint": 256, "sqlite_journal_size_limit": 2 ** 20}


def open_cache(path, env: str | None = None, private: bool = False,
               **settings) -> diskcache.Cache:
    """A :class:`diskcache.Cache` of signed entries (:class:`SignedDisk`; ``private``: encrypted
    ones, :class:`PrivateDisk`) in the private folder ``path`` (:func:`private_dir`); its
    database is made 0600 before SQLite opens it, so its journal files are 0600 too, and its
    write-ahead log is bounded (:data:`_SQLITE_BOUNDS`). ``settings`` go to
    :class:`diskcache.Cache`."""
    folder = private_dir(path, env)
    db = folder / DB_NAME
    try:
        os.close(os.open(db, os.O_WRONLY | os.O_CREAT, 0o600))
    except OSError:
        pass
    for name in (DB_NAME, DB_NAME + "-wal", DB_NAME + "-shm"):
        _chmod_own(str(folder / name), 0o600, os.geteuid())
    settings = {**_SQLITE_BOUNDS, **settings}
    return diskcache.Cache(str(folder), disk=PrivateDisk if private else SignedDisk,
                           **settings)


# ------------------------------------------------------------------------------------------------
# start-up
def cache_dir() -> Path:
    """Directory of the disk cache: ``$DAMPVIZ_CACHE_DIR`` or ``<tmp>/dampviz-cache-<uid>`` (one
    per user, so two users' servers on one host never meet)."""
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else \
        Path(tempfile.gettempdir()) / f"dampviz-cache-{os.geteuid()}"


# ------------------------------------------------------------------------------------------------
def check_start() -> None:
    """What the server checks before it serves (``python app.py``, each gunicorn worker, and
    the gunicorn master): the key of :data:`SECRET_ENV` if set, and the folders named by
    :data:`CACHE_ENV` and :data:`SHARED_ENV`, or the default cache folder.

    Raises
    ------
    StartupError
        With the folder's path and the fix.
    """
    server_key()
    env = CACHE_ENV if os.environ.get(CACHE_ENV) else None
    check_folder(cache_dir(), env)
    shared = os.environ.get(SHARED_ENV)
    if shared:
        check_folder(shared, SHARED_ENV)


def make_server_dir(prefix: str, parent=None):
    """A new private folder ``<parent>/<prefix><pid>-<random>`` for this server, and the open
    lock file that marks it alive (keep it open while the server runs; forked workers inherit
    it). Returns ``(path, fd)``."""
    parent = Path(parent or tempfile.gettempdir())
    path = Path(tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-", dir=parent))   # 0700
    fd = os.open(path / _LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o600)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    return path, fd


def sweep_stale(prefix: str, parent=None) -> list:
    """Remove the per-server folders ``<parent>/<prefix>*`` of this user whose server is gone:
    their lock is free (the server died without removing them), or, with no lock file, they are
    older than an hour. Returns the removed paths."""
    parent = Path(parent or tempfile.gettempdir())
    removed, me, now = [], os.geteuid(), time.time()
    try:
        candidates = [p for p in parent.iterdir() if p.name.startswith(prefix)]
    except OSError:
        return removed
    for p in candidates:
        try:
            st = os.lstat(p)
        except OSError:
            continue
        if st.st_uid != me or not stat.S_ISDIR(st.st_mode):
            continue
        lock = p / _LOCK_NAME
        try:
            fd = os.open(lock, os.O_RDWR)
        except FileNotFoundError:
            if now - st.st_mtime < _STALE_UNLOCKED_S:
                continue                                # being made, or an older version's
        except OSError:
            continue
        else:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as err:
                if err.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                    continue                            # its server is alive
                raise
            finally:
                os.close(fd)
        shutil.rmtree(p, ignore_errors=True)
        removed.append(p)
    if removed:
        log.info("removed %d stale memo folder(s) of servers that are gone", len(removed))
    return removed
