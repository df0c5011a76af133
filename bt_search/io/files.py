"""Writing files safely: atomic replacement, append-only JSON lines that tolerate a torn end,
and folder locks.

Every output a run leaves is written through here, so a kill at any moment leaves either
the old file or the new one, never half of one; after a replace or a new file the folder is
fsynced too, so that a power cut cannot lose the new name.
"""

from __future__ import annotations

import errno
import fcntl
import json
import logging
import os
import tempfile
from typing import IO, Any

from bt_search.errors import UserInputError

log = logging.getLogger(__name__)


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_read_umask()  # what open() would give a new file


def sync_folder(folder: str) -> None:
    """fsync a folder, making the names created or replaced in it durable."""
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def atomic_write_bytes(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temp file in the same folder, fsync, replace,
    fsync the folder. The file gets the usual mode of a new file (not mkstemp's 0600)."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix="-" + os.path.basename(path))
    try:
        with os.fdopen(fd, "wb") as f:
            os.fchmod(f.fileno(), _FILE_MODE)
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    sync_folder(folder)


def atomic_write_text(path: str, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str, data: Any) -> None:
    atomic_write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def json_line(record: Any) -> str:
    return json.dumps(record, sort_keys=True, separators=(",", ":")) + "\n"


def read_jsonl(path: str) -> tuple[list[dict[str, Any]], int]:
    """The complete records of a JSON-lines file and the byte length they span. A torn or
    unreadable last line (a kill mid-write) is not a record; anything after it is ignored."""
    records: list[dict[str, Any]] = []
    good = 0
    if not os.path.exists(path):
        return records, 0
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    while pos < len(data):
        end = data.find(b"\n", pos)
        if end < 0:
            break  # torn last line
        try:
            rec = json.loads(data[pos:end])
        except ValueError:
            break
        if not isinstance(rec, dict):
            break
        records.append(rec)
        pos = good = end + 1
    return records, good


class JsonlWriter:
    """Appends records to a JSON-lines file, flushing each line; :meth:`sync` (and
    :meth:`close`, and every ``sync_every`` records) makes them durable."""

    def __init__(self, path: str, truncate_at: int | None = None, sync_every: int = 500):
        existed = os.path.exists(path)
        if truncate_at is not None and existed:
            with open(path, "r+b") as f:
                f.truncate(truncate_at)
                f.flush()
                os.fsync(f.fileno())
        self._f: IO[str] = open(path, "a", encoding="utf-8")
        if not existed:
            sync_folder(os.path.dirname(os.path.abspath(path)))
        self._n = 0
        self._sync_every = sync_every

    def write(self, record: Any) -> None:
        self._f.write(json_line(record))
        self._f.flush()
        self._n += 1
        if self._n % self._sync_every == 0:
            os.fsync(self._f.fileno())

    def sync(self) -> None:
        if not self._f.closed:
            self._f.flush()
            os.fsync(self._f.fileno())

    def close(self) -> None:
        if not self._f.closed:
            self._f.flush()
            os.fsync(self._f.fileno())
            self._f.close()


def read_versioned_json(path: str, version: int, what: str) -> dict[str, Any]:
    """A JSON object written by this project (``{"version": N, ...}``), or a one-line
    :class:`~bt_search.errors.UserInputError` naming the file."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise UserInputError(f"{path}: unreadable: {e}") from None
    if not isinstance(data, dict) or data.get("version") != version:
        raise UserInputError(f"{path}: not {what} of this version")
    return data


class FolderBusyError(UserInputError):
    """Another process holds the folder's lock."""


_HELD: dict[str, list[int]] = {}  # real path of a lock file -> [fd, holders in this process]


class FolderLock:
    """An exclusive lock on the file ``name`` in ``folder``, refused at once (with
    :class:`FolderBusyError` naming the holder's pid) while another process holds it.

    Held until :meth:`release`, until this object is dropped, or until the process ends
    (the kernel drops the lock of a killed process, so no lock outlives its run). Holders
    in one process share the lock. It is a POSIX record lock (``fcntl.lockf``) rather than
    ``flock``: forked workers do not inherit it, so a killed run's workers cannot keep it.
    Where the file system has no locks, a warning is logged and the lock is not taken.
    """

    def __init__(self, folder: str, name: str, what: str):
        self.path = os.path.join(folder, name)
        self._key: str | None = None
        key = os.path.realpath(self.path)
        held = _HELD.get(key)
        if held is not None:
            held[1] += 1
            self._key = key
            return
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                os.close(fd)
                log.warning("%s: cannot lock (%s); going on without a lock", self.path,
                            e.strerror)
                return
            holder = os.read(fd, 32).decode("ascii", "replace").strip()
            os.close(fd)
            pid = f" (pid {holder})" if holder.isdigit() else ""
            raise FolderBusyError(f"{folder}: {what}{pid} is using this folder; wait for it "
                                  "to end, or choose another folder") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        _HELD[key] = [fd, 1]
        self._key = key

    def release(self) -> None:
        key, self._key = self._key, None
        held = _HELD.get(key) if key is not None else None
        if held is None:
            return
        held[1] -= 1
        if held[1] == 0:
            del _HELD[key]  # type: ignore[arg-type]
            os.close(held[0])  # closing it drops the lock

    def __del__(self) -> None:
        self.release()
