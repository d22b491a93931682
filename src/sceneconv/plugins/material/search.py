"""``--texture-path``: find a texture by its file name in search folders.

The ASE's path is usually an old absolute one (``F:\\Turret\\Maps\\T_Base1.bmp``, a UNC
``\\\\base\\...``, an engine's ``//base/textures/...``): only its last component is used,
split on both ``/`` and ``\\``. Each folder is searched recursively and matched by that
name case-insensitively (Windows wrote it; the files may have been copied with another
case), failing that by the same stem with another image extension.

Each folder is indexed once per process (:func:`index`: a dict from the lower-cased file
name to its paths, sorted): files added to it later in the same process are not seen.
When several files match, the choice is deterministic: the folders in the order given, in
a folder a file whose name matches exactly (case included) before one whose case differs,
then the first path in sorted order.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

#: The image extensions tried, in this order, when the file name itself is not found.
IMAGE_EXTENSIONS = (".bmp", ".tga", ".png", ".dds", ".jpg", ".jpeg", ".tif", ".tiff")

#: How a texture was found: its name exactly, its name in another case, another extension
#: (the ``rule`` of its report record, a snake_case word as JSON values are).
EXACT, CASE, OTHER_EXTENSION = "exact_name", "case", "other_extension"

_INDEX: dict[str, dict[str, list[str]]] = {}


@dataclass(frozen=True, slots=True)
class Found:
    path: str  # absolute, forward slashes
    rule: str  # EXACT, CASE or OTHER_EXTENSION


def file_name(raw: str) -> str:
    """The last path component of a BITMAP path, split on both ``/`` and ``\\`` (so a
    drive, a UNC share or an engine prefix is dropped)."""
    return raw.replace("\\", "/").rstrip("/").rsplit("/", 1)[-1]


def absolute(folder: str) -> str:
    """A search folder made absolute (from the current folder): argparse's ``type``, so
    worker processes see the folders the command named."""
    return os.path.abspath(os.path.expanduser(folder))


def index(folder: str) -> dict[str, list[str]]:
    """Lower-cased file name -> the sorted absolute paths of that name under ``folder``
    (recursively; built once per process)."""
    folder = absolute(folder)
    got = _INDEX.get(folder)
    if got is None:
        got = {}
        for top, dirs, files in os.walk(folder):
            dirs.sort()
            for name in files:
                got.setdefault(name.lower(), []).append(os.path.join(top, name))
        for paths in got.values():
            paths.sort()
        _INDEX[folder] = got
    return got


def _pick(paths: list[str], name: str) -> str:
    exact = [p for p in paths if os.path.basename(p) == name]
    return (exact or paths)[0]


def find(raw: str, folders: list[str]) -> Found | None:
    """The file a BITMAP path names in ``folders``, or None."""
    name = file_name(raw)
    if not name:
        return None
    key = name.lower()
    for folder in folders:
        paths = index(folder).get(key)
        if paths:
            p = _pick(paths, name)
            return Found(_forward(p), EXACT if os.path.basename(p) == name else CASE)
    stem, ext = os.path.splitext(key)  # (no extension, an engine's material name: all)
    others = [e for e in IMAGE_EXTENSIONS if e != ext]
    for folder in folders:
        idx = index(folder)
        for e in others:
            paths = idx.get(stem + e)
            if paths:
                return Found(_forward(paths[0]), OTHER_EXTENSION)
    return None


def owner(name: str, folders: list[str]) -> str | None:
    """The file with the first claim on the file name ``name`` (any case) in ``folders``:
    in the first folder holding a file of that name, the first of them in sorted order;
    None when no folder holds one. Every file :func:`find` gives is the owner of its own
    name, but for a name that also lies elsewhere in another case (``x/wood.bmp`` and
    ``y/Wood.bmp``: ``Wood.bmp`` finds the second, the first owns the name): the rule a
    Maya project's names follow (sceneconv.batch.project)."""
    key = name.lower()
    for folder in folders:
        paths = index(folder).get(key)
        if paths:
            return _forward(paths[0])
    return None


def _forward(path: str) -> str:
    return path.replace("\\", "/")
