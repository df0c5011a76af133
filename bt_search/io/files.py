"""Writing files safely: atomic replacement, append-only JSON lines that tolerate a torn end.

Every output a run leaves is written through here, so a kill at any moment leaves either
the old file or the new one, never half of one.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterable, Iterator
from typing import IO, Any


def atomic_write_bytes(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temp file in the same folder, fsync, replace."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix="-" + os.path.basename(path))
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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
    """Appends records to a JSON-lines file, flushing each line (fsync every ``sync_every``)."""

    def __init__(self, path: str, truncate_at: int | None = None, sync_every: int = 500):
        if truncate_at is not None and os.path.exists(path):
            with open(path, "r+b") as f:
                f.truncate(truncate_at)
        self._f: IO[str] = open(path, "a", encoding="utf-8")
        self._n = 0
        self._sync_every = sync_every

    def write(self, record: Any) -> None:
        self._f.write(json_line(record))
        self._f.flush()
        self._n += 1
        if self._n % self._sync_every == 0:
            os.fsync(self._f.fileno())

    def write_all(self, records: Iterable[Any]) -> None:
        for r in records:
            self.write(r)

    def close(self) -> None:
        if not self._f.closed:
            self._f.flush()
            os.fsync(self._f.fileno())
            self._f.close()


def read_versioned_json(path: str, version: int, what: str) -> dict[str, Any]:
    """A JSON object written by this project (``{"version": N, ...}``), or a one-line
    :class:`~bt_search.errors.UserInputError` naming the file."""
    from bt_search.errors import UserInputError

    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise UserInputError(f"{path}: unreadable: {e}") from None
    if not isinstance(data, dict) or data.get("version") != version:
        raise UserInputError(f"{path}: not {what} of this version")
    return data


def iter_jsonl(path: str) -> Iterator[dict[str, Any]]:
    yield from read_jsonl(path)[0]
