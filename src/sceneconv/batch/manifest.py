"""The manifest of an output folder: what each output was made from, so that a re-run
converts only what changed.

``OUT/.sceneconv/manifest.jsonl`` is an append-only journal, one JSON record per line,
one line per converted file, the last record of an output winning. A line is appended
with one ``write`` on a file opened ``O_APPEND``, so a process killed at any moment leaves
at worst a torn last line, which reading skips (that file is converted again). At the
start of a run the journal is compacted (the newest record of each output, written to a
temporary file, flushed, then ``os.replace``): never a half-written manifest.

Several processes may work on one folder at once (two users, two farm jobs): every read,
append and compaction holds an exclusive lock on ``OUT/.sceneconv/lock`` for as long as it
takes (never for the whole batch, so shards of one batch run side by side). The lock is
:mod:`filelock`'s (as tox and virtualenv use): ``flock`` on Linux and macOS, ``msvcrt``
locking on Windows, both released by the OS when a process dies.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

MANIFEST_VERSION = 1
DIRNAME = ".sceneconv"


def _file_lock(path: Path) -> contextlib.AbstractContextManager[Any]:
    """An exclusive, inter-process lock on ``path`` (imported when first needed: a run
    without ``--out-dir`` never loads filelock)."""
    with warnings.catch_warnings():
        # Where the OS offers neither fcntl nor msvcrt, filelock warns at import that it
        # falls back to a lock file's existence; that is still a lock, and a library does
        # not print.
        warnings.simplefilter("ignore")
        import filelock

    return filelock.FileLock(str(path))


def file_hash(path: Path) -> str:
    """``sha256:HEX`` of the file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return "sha256:" + h.hexdigest()


def settings_hash(settings: dict[str, Any]) -> str:
    text = json.dumps(settings, sort_keys=True, separators=(",", ":"), default=str)
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


@dataclass(slots=True)
class Decision:
    """Whether one (input, output) pair needs converting, and why (None: it does not)."""

    reason: str | None
    input_hash: str


class Manifest:
    """The journal of one output folder. ``root`` is the output folder."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.dir = root / DIRNAME
        self.path = self.dir / "manifest.jsonl"
        self.records: dict[str, dict[str, Any]] = {}

    def key(self, output: Path) -> str:
        """An output's name in the manifest: its path relative to the folder."""
        return Path(os.path.relpath(output, self.root)).as_posix()

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold the folder's lock (waiting for it as long as another process holds it)."""
        self.dir.mkdir(parents=True, exist_ok=True)
        with _file_lock(self.dir / "lock"):
            yield

    def load(self, compact: bool = True) -> None:
        """Read the journal (under the lock); with ``compact``, rewrite it atomically with
        the newest record of each output (and remove what a killed compaction left).
        Without, nothing is written (``--dry-run``)."""
        if not self.dir.is_dir():  # (made by the first record: an output folder where
            self.records = {}      # nothing was converted gets no .sceneconv)
            return
        with self.locked():
            self.records = self._read()
            if compact:
                for stale in self.dir.glob(".manifest.*.tmp"):  # (the lock is ours)
                    stale.unlink(missing_ok=True)
                self._compact()

    def _read(self) -> dict[str, dict[str, Any]]:
        records: dict[str, dict[str, Any]] = {}
        try:
            with open(self.path, encoding="utf-8") as f:
                for line in f:
                    try:
                        rec = json.loads(line)
                    except ValueError:  # a line torn by a killed process: ignored
                        continue
                    if isinstance(rec, dict) and rec.get("manifest") == MANIFEST_VERSION:
                        records[str(rec.get("output"))] = rec
        except FileNotFoundError:
            pass
        return records

    def _compact(self) -> None:
        fd, tmp = tempfile.mkstemp(dir=self.dir, prefix=".manifest.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                for rec in self.records.values():
                    f.write(json.dumps(rec, sort_keys=True) + "\n")
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise

    def decide(self, src: Path, dst: Path, settings_digest: str,
               settings: dict[str, Any]) -> Decision:
        """Why ``src`` must be converted to ``dst``, or that it need not be."""
        rec = self.records.get(self.key(dst))
        st = src.stat()
        if rec and rec.get("input_size") == st.st_size and rec.get("input_mtime_ns") == st.st_mtime_ns:
            input_hash = str(rec.get("input_hash"))  # unchanged size and time: same bytes
        else:
            input_hash = file_hash(src)
        if rec is None:
            return Decision("new", input_hash)
        if rec.get("input_hash") != input_hash:
            return Decision("input changed", input_hash)
        if rec.get("settings_hash") != settings_digest:
            old = rec.get("settings") or {}
            changed = sorted(k for k in set(old) | set(settings) if old.get(k) != settings.get(k))
            return Decision("settings changed (" + ", ".join(changed) + ")", input_hash)
        try:
            ost = dst.stat()
        except FileNotFoundError:
            return Decision("output missing", input_hash)
        if not (rec.get("output_size") == ost.st_size
                and rec.get("output_mtime_ns") == ost.st_mtime_ns) \
                and file_hash(dst) != rec.get("output_hash"):
            return Decision("output edited", input_hash)
        for rel in rec.get("project_files") or ():
            if not (self.root / rel).is_file():  # (a texture copy the .ma names, deleted)
                return Decision(f"project file missing ({rel})", input_hash)
        return Decision(None, input_hash)

    def record(self, src: Path, dst: Path, input_hash: str, settings_digest: str,
               settings: dict[str, Any], project_files: list[str] | None = None,
               output_hash: str | None = None) -> dict[str, Any]:
        """Append the record of a conversion just finished; returns it. ``project_files``:
        the files beside it the output names, relative to the folder (a Maya project's
        texture copies): one of them missing converts the input again. ``output_hash``:
        the output's, if known (else it is read and hashed here)."""
        ist, ost = src.stat(), dst.stat()
        rec = {"manifest": MANIFEST_VERSION, "output": self.key(dst), "input": str(src),
               "input_hash": input_hash, "input_size": ist.st_size,
               "input_mtime_ns": ist.st_mtime_ns,
               "output_hash": output_hash or file_hash(dst),
               "output_size": ost.st_size, "output_mtime_ns": ost.st_mtime_ns,
               "settings_hash": settings_digest, "settings": settings}
        if project_files:  # (only then: a record without is as before)
            rec["project_files"] = list(project_files)
        line = (json.dumps(rec, sort_keys=True) + "\n").encode()
        with self.locked():
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
            try:
                # (not forced to disk: a record lost to a power cut only means that file
                # is converted again; a torn line is skipped when read)
                os.write(fd, line)
            finally:
                os.close(fd)
        self.records[rec["output"]] = rec
        return rec
