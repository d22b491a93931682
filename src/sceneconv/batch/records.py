"""The report record of each output of an ``--out-dir`` folder: what its last conversion
said (status, time, problems, unhandled keywords, statistics), kept so that the HTML
report (:mod:`sceneconv.htmlreport`) can be rebuilt without converting anything.

Each output ``OUT/sub/a.ma`` has its record in ``OUT/.sceneconv/reports/sub/a.json``,
beside the manifest. One file per output rather than a shared journal: a record is
replaced whole (a temporary file, then ``os.replace``), so processes sharing the folder
(the shards of a farm job) need no lock, and a killed run leaves each record either
the previous one or the new one.

A record is written for every file a batch converts, and for every file it fails to convert
once the folder has records (or with ``--report``: a batch all of whose files fail leaves a
new folder empty, as the manifest does). A file the
batch leaves alone (unchanged, skipped, cancelled) keeps its record.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from sceneconv.batch.manifest import DIRNAME
from sceneconv.core.atomic import remove_stale_temporaries, write_atomic

RECORD_VERSION = 1
#: The folder of the records, under ``OUT/.sceneconv``.
RECORDS_DIRNAME = "reports"


def output_key(root: Path, output: Path) -> str:
    """An output's name in its folder: its path relative to ``root``, with ``/``
    (the manifest's key too)."""
    return Path(os.path.relpath(output, root)).as_posix()


def with_suffix(key: str, suffix: str) -> str:
    """``sub/a.ma`` -> ``sub/a`` + ``suffix`` (the names of a record and of pictures)."""
    stem, dot, ext = key.rpartition(".")
    return (stem if dot and "/" not in ext else key) + suffix


class RecordStore:
    """The records of the output folder ``root``."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.dir = root / DIRNAME / RECORDS_DIRNAME

    def path(self, key: str) -> Path:
        return self.dir / with_suffix(key, ".json")

    def write(self, output: Path, doc: dict[str, Any]) -> dict[str, Any]:
        """Replace the record of ``output`` with ``doc`` (a file's ``--json`` entry) and
        what the report needs besides: the key, the source's absolute path (the page links
        to it from wherever it is opened), when, and the output's size and time (so a
        rebuild can tell an edited ``.ma`` without hashing it)."""
        key = output_key(self.root, output)
        rec: dict[str, Any] = {**doc, "record": RECORD_VERSION, "key": key,
                               "input_abs": os.path.abspath(doc["input"]),
                               "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        try:
            st = output.stat()
            rec["output_size"], rec["output_mtime_ns"] = st.st_size, st.st_mtime_ns
        except FileNotFoundError:  # (a failed file without an earlier output)
            rec["output_size"] = rec["output_mtime_ns"] = None
        # (dumps, not dump: json.dump streams through the pure-Python encoder; the same
        # text) Through write_atomic: a temporary file named after this process, which
        # the next batch removes if this one was killed meanwhile (sweep).
        write_atomic(self.path(key), json.dumps(rec, sort_keys=True))
        return rec

    def sweep(self) -> None:
        """Remove what writers killed mid-record left in the records' folders (a batch
        does this as it starts: a folder it writes no record into would keep them)."""
        if not self.dir.is_dir():
            return
        for folder, _, _ in os.walk(self.dir):
            remove_stale_temporaries(Path(folder))

    def read_all(self) -> Iterator[dict[str, Any]]:
        """Every readable record, in no particular order (a torn or foreign file is left
        out: that output's row is made from the manifest alone)."""
        if not self.dir.is_dir():
            return
        for folder, _, names in os.walk(self.dir):
            for name in names:
                if not name.endswith(".json") or name.startswith("."):
                    continue
                try:
                    with open(os.path.join(folder, name), encoding="utf-8") as f:
                        rec = json.load(f)
                except (OSError, ValueError):
                    continue
                if isinstance(rec, dict) and rec.get("record") == RECORD_VERSION:
                    yield rec
