"""Build ``OUT/report.html`` from an output folder's records: draw the pictures that are
missing or older than their ``.ma``, make the rows, write the page (atomically).

The rows are every output the folder has a report record of (:mod:`sceneconv.batch.records`),
and every output its manifest lists without one (converted before records were kept: a
row without counts). Nothing is converted, and nothing but the pictures, their index and
the page is written.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sceneconv.batch.manifest import Manifest
from sceneconv.batch.records import RecordStore
from sceneconv.core.errors import UsageError
from sceneconv.htmlreport import page, pictures
from sceneconv.htmlreport.rows import make_row, page_data

REPORT_NAME = "report.html"


@dataclass(slots=True)
class Built:
    """What a build did: the page, its rows, the pictures drawn (and of those, the ones
    that could not be drawn), and how long it took."""

    path: Path
    files: int
    drawn: int
    not_drawn: int
    seconds: float


def outputs(root: Path) -> dict[str, dict[str, Any]]:
    """Key -> report record of every output of ``root`` (the manifest's record where
    there is no report record)."""
    found: dict[str, dict[str, Any]] = {}
    manifest = Manifest(root)
    manifest.load(compact=False)
    for key, rec in manifest.records.items():
        found[key] = {"status": "converted", "input": rec.get("input"),
                      "output_hash": rec.get("output_hash"),
                      "output_size": rec.get("output_size"),
                      "output_mtime_ns": rec.get("output_mtime_ns")}
    for rec in RecordStore(root).read_all():
        found[str(rec["key"])] = rec
    return found


def write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (a page being rebuilt is never half there)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        # (mkstemp makes a file only its owner reads; a page is for anyone the folder is)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def build(root: Path, jobs: int = 1,
          on_drawn: Callable[[pictures.Wanted], None] | None = None) -> Built:
    """Rebuild ``root/report.html`` (``jobs``: worker processes drawing the pictures;
    ``on_drawn(wanted)`` after each picture). UsageError when ``root`` holds no record."""
    started = time.perf_counter()
    if not root.is_dir():
        raise UsageError(f"no such folder: {root}")
    found = outputs(root)
    if not found:
        raise UsageError(f"{root} has no conversion records (.sceneconv/manifest.jsonl or "
                         ".sceneconv/reports): convert into it with --out-dir first")
    index = pictures.Index(root)
    index.load()
    wanted = pictures.stale(root, found, index)
    try:
        pictures.draw_all(root, wanted, index, jobs, on_drawn)
    finally:
        index.save()  # (what was drawn before an interruption is not drawn again)
    rows = []
    for key, rec in found.items():
        drawn = index.files.get(key)
        error = drawn.error if drawn is not None else None
        has = drawn is not None and error is None
        rows.append(make_row(root, key, rec, error, has))
    target = root / REPORT_NAME
    write_text(target, page.render(page_data(rows), str(root)))
    return Built(target, len(rows), len(wanted), sum(1 for w in wanted if w.drawn.error),
                 time.perf_counter() - started)
