"""The report's pictures: for each output ``OUT/sub/a.ma`` a thumbnail
``OUT/.sceneconv/thumbs/sub/a.png`` and a large preview ``OUT/.sceneconv/previews/sub/a.png``,
drawn by :mod:`sceneconv.preview` and kept as files (a page of thousands of rows loads
only the thumbnails it shows).

A picture is drawn again only when its ``.ma`` changed: ``OUT/.sceneconv/thumbs/index.json``
holds, per output, the SHA-256 of the ``.ma`` it was drawn from and that file's size and
time (an unchanged size and time means the same bytes, as in the manifest; other ones are
hashed, so a ``.ma`` converted again to the same bytes is not redrawn). A ``.ma`` that
cannot be drawn is remembered too, with its error, and tried again only once it changes.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sceneconv.batch.manifest import DIRNAME, file_hash
from sceneconv.batch.records import with_suffix
from sceneconv.batch.runner import worker_context
from sceneconv.core.atomic import write_atomic

#: Side of a thumbnail and of a large preview, in pixels.
THUMB_SIZE = 128
PREVIEW_SIZE = 512
INDEX_VERSION = 1


def thumb_path(root: Path, key: str) -> Path:
    return root / DIRNAME / "thumbs" / with_suffix(key, ".png")


def preview_path(root: Path, key: str) -> Path:
    return root / DIRNAME / "previews" / with_suffix(key, ".png")


@dataclass(slots=True)
class Drawn:
    """What is known of one output's pictures: the ``.ma`` they show (hash, size,
    time) and the error when it could not be drawn."""

    of: str
    size: int
    mtime_ns: int
    error: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"of": self.of, "size": self.size, "mtime_ns": self.mtime_ns,
                "error": self.error}


class Index:
    """``OUT/.sceneconv/thumbs/index.json``: what each picture was drawn from. Written whole
    (a temporary file, then ``os.replace``); an unreadable index only means redrawing."""

    def __init__(self, root: Path) -> None:
        self.path = root / DIRNAME / "thumbs" / "index.json"
        self.files: dict[str, Drawn] = {}

    def load(self) -> None:
        try:
            doc = json.loads(self.path.read_text(encoding="utf-8"))
            entries = doc["files"] if doc.get("index") == INDEX_VERSION else {}
            self.files = {k: Drawn(str(v["of"]), int(v["size"]), int(v["mtime_ns"]),
                                   v.get("error")) for k, v in entries.items()}
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            self.files = {}

    def save(self) -> None:
        doc = {"index": INDEX_VERSION,
               "files": {k: d.to_dict() for k, d in sorted(self.files.items())}}
        write_atomic(self.path, json.dumps(doc))


@dataclass(slots=True)
class Wanted:
    """An output whose pictures must be drawn, and the state of its ``.ma`` now."""

    key: str
    ma: Path
    drawn: Drawn


def stale(root: Path, outputs: dict[str, dict[str, Any]], index: Index) -> list[Wanted]:
    """The outputs (key -> report record) whose pictures are missing or older than their
    ``.ma``; outputs without a ``.ma`` are dropped from the index."""
    wanted = []
    for key in list(index.files):
        if key not in outputs:
            del index.files[key]
    for key, rec in sorted(outputs.items()):
        ma = root / key
        try:
            st = ma.stat()
        except FileNotFoundError:
            index.files.pop(key, None)
            continue
        old = index.files.get(key)
        pictures = thumb_path(root, key).is_file() and preview_path(root, key).is_file()
        if old is not None and (old.size, old.mtime_ns) == (st.st_size, st.st_mtime_ns) \
                and (pictures or old.error):
            continue
        if rec.get("output_size") == st.st_size and rec.get("output_mtime_ns") == st.st_mtime_ns \
                and rec.get("output_hash"):
            digest = str(rec["output_hash"])  # (the record's: same size and time)
        else:
            digest = file_hash(ma)
        now = Drawn(digest, st.st_size, st.st_mtime_ns)
        if old is not None and old.of == digest and (pictures or old.error):
            now.error = old.error
            index.files[key] = now  # the same bytes, touched: nothing to draw
            continue
        wanted.append(Wanted(key, ma, now))
    return wanted


def draw(ma: Path, preview: Path, thumb: Path) -> str | None:
    """Draw ``ma`` into the PNGs ``preview`` and ``thumb`` (the preview scaled down);
    the error message when it cannot be drawn. Module level: worker processes run it."""
    from sceneconv.core.errors import InputError
    from sceneconv.preview import Look, load, picture
    from sceneconv.preview.image import pillow, save_png, to_uint8

    try:
        (image,) = picture([load(ma)], Look(size=PREVIEW_SIZE))
    except InputError as exc:
        return str(exc)
    except (ValueError, MemoryError, OSError) as exc:  # a .ma the preview cannot take
        return f"{type(exc).__name__}: {exc}"
    save_png(image, preview)
    Image, _, _ = pillow()
    small = Image.fromarray(to_uint8(image)).resize((THUMB_SIZE, THUMB_SIZE), Image.LANCZOS)
    save_png(small, thumb)
    return None


def draw_all(root: Path, wanted: list[Wanted], index: Index, jobs: int = 1,
             on_drawn: Callable[[Wanted], None] | None = None) -> None:
    """Draw every ``wanted`` output (``jobs`` at a time in worker processes), recording
    each in ``index`` as it is done (so an interrupted run keeps what it drew: the caller
    saves the index in any case)."""
    def done(w: Wanted, error: str | None) -> None:
        w.drawn.error = error
        if error is not None:
            for stale_picture in (thumb_path(root, w.key), preview_path(root, w.key)):
                stale_picture.unlink(missing_ok=True)  # (never a picture of an older .ma)
        index.files[w.key] = w.drawn
        if on_drawn is not None:
            on_drawn(w)

    if jobs <= 1 or len(wanted) <= 1:
        for w in wanted:
            done(w, draw(w.ma, preview_path(root, w.key), thumb_path(root, w.key)))
        return
    # (the batch's own context: inside Maya the workers must run mayapy)
    with ProcessPoolExecutor(max_workers=jobs, mp_context=worker_context()) as pool:
        futures = [(w, pool.submit(draw, w.ma, preview_path(root, w.key),
                                   thumb_path(root, w.key))) for w in wanted]
        try:
            for w, fut in futures:
                done(w, fut.result())
        except BaseException:
            for _, fut in futures:
                fut.cancel()
            raise
