"""The data of the report page: one row per output of the folder, made from its report
record (:mod:`sceneconv.batch.records`), and the totals over all rows.

Everything here is plain data (strings, numbers, lists, dicts) that the page embeds as
JSON; nothing is HTML yet, so nothing needs escaping here (:mod:`~sceneconv.htmlreport.page`
does that, and the page's script only ever sets text, never markup).
"""

from __future__ import annotations

import os
import posixpath
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import quote

from sceneconv.batch.manifest import DIRNAME
from sceneconv.batch.records import with_suffix

#: The problem code of a texture file that is not on this machine (docs/problems.md): the
#: page counts these apart as missing textures.
TEXTURE_MISSING = "material.texture-not-found"
#: Statistics shown as columns, in this order, when any file has them; the others are in
#: each row's details (and in the totals).
COLUMN_STATS = ("nodes", "meshes", "faces", "joints", "animation_curves", "materials")
#: Messages kept per problem code and file: a file with 10 000 bad faces must not make a
#: page of megabytes; the count stays exact.
MESSAGES_KEPT = 20


def href(path: str) -> str:
    """A relative URL of the ``/``-separated ``path`` (every character that could end or
    change the URL is %-encoded: ``:`` too, so no name becomes a ``javascript:`` link)."""
    return quote(path, safe="/")


def source_href(root: Path, source: str) -> str:
    """A link from ``root/report.html`` to the source file: relative when it can be (the
    folders move together), else a ``file:`` URL (another drive on Windows)."""
    try:
        return href(Path(os.path.relpath(source, root)).as_posix())
    except ValueError:
        return Path(source).as_uri()


def unhandled_roots(unhandled: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The unhandled keyword paths whose parent path was handled (as the CLI lists them)."""
    paths = {u["path"] for u in unhandled}
    return [u for u in unhandled if u["path"].rpartition("/")[0] not in paths]


def _problems(problems: list[dict[str, Any]]) -> list[dict[str, Any]]:
    by_code: dict[str, dict[str, Any]] = {}
    for p in problems:
        code = p.get("code") or "(no code)"
        entry = by_code.setdefault(code, {"code": code, "severity": p.get("severity", ""),
                                          "count": 0, "messages": []})
        entry["count"] += p.get("count", 1)  # (a repeated problem is one entry)
        if len(entry["messages"]) < MESSAGES_KEPT:
            where = f"{p.get('path', '')}:{p['line']}" if p.get("line") else p.get("path", "")
            entry["messages"].append(f"{where}: {p.get('message', '')}")
    return sorted(by_code.values(), key=lambda e: (-e["count"], e["code"]))


def _textures(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """A file's texture records as the page lists them: found ones first (by rule, then
    path), then the ones not found."""
    out = [{"path": str(t.get("path", "")), "rule": str(t.get("rule", "")),
            "found": t.get("found"), "project_path": t.get("project_path")}
           for t in records if isinstance(t, dict)]
    return sorted(out, key=lambda t: (t["found"] is None, t["rule"], t["path"]))


def make_row(root: Path, key: str, rec: dict[str, Any], picture_error: str | None,
             has_pictures: bool) -> dict[str, Any]:
    """One output's row. ``rec`` is its report record (or the little the manifest knows);
    ``has_pictures``: its thumbnail and preview exist and show the ``.ma`` as it is."""
    folder, _, name = key.rpartition("/")
    exists = (root / key).is_file()
    status = rec.get("status", "converted")
    if status != "failed" and not exists:
        status = "missing"  # (converted once, the .ma since removed)
    problems = _problems(rec.get("problems") or [])
    textures = next((p for p in problems if p["code"] == TEXTURE_MISSING), None)
    error = rec.get("error")
    source = rec.get("input_abs") or rec.get("input") or ""
    pictures = exists and has_pictures
    return {
        "key": key, "name": name, "folder": folder, "status": status,
        "input": rec.get("input") or "", "src": source_href(root, source) if source else None,
        "ma": href(key) if exists else None,
        "thumb": href(f"{DIRNAME}/thumbs/{with_suffix(key, '.png')}") if pictures else None,
        "preview": href(f"{DIRNAME}/previews/{with_suffix(key, '.png')}") if pictures else None,
        "picture_error": picture_error if exists else None,
        "seconds": float(rec.get("seconds") or 0.0), "finished": rec.get("finished"),
        "stats": dict(rec.get("stats") or {}),
        "problems": problems, "problem_count": sum(p["count"] for p in problems),
        "codes": [p["code"] for p in problems],
        "textures": textures["messages"] if textures else [],
        "texture_count": textures["count"] if textures else 0,
        # (every texture path the file names, where it was found and how; a record of a
        # sceneconv that kept none has none: the missing ones are still counted above)
        "texture_list": _textures(rec.get("textures") or []),
        "unhandled": unhandled_roots(rec.get("unhandled") or []),
        "error": (f"{error.get('path', '')}:{error.get('line', 0)}: {error.get('message', '')}"
                  if isinstance(error, dict) else None),
        "recorded": "record" in rec,
    }


@dataclass(slots=True)
class PageData:
    """What the page shows: the rows, their totals and the choices of its filters."""

    rows: list[dict[str, Any]]
    totals: dict[str, Any] = field(default_factory=dict)
    folders: list[str] = field(default_factory=list)
    codes: list[str] = field(default_factory=list)
    columns: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"rows": self.rows, "totals": self.totals, "folders": self.folders,
                "codes": self.codes, "columns": self.columns}


def totals(rows: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Files by status, the sum of every statistic, problems by code (problems and files),
    missing textures, textures found, unhandled keyword paths (count and files),
    conversion time."""
    out: dict[str, Any] = {"files": 0, "status": {}, "stats": {}, "codes": {},
                           "textures": 0, "texture_files": 0, "textures_found": 0,
                           "unhandled": {}, "seconds": 0.0}
    for row in rows:
        out["files"] += 1
        out["status"][row["status"]] = out["status"].get(row["status"], 0) + 1
        out["seconds"] += row["seconds"]
        for k, v in row["stats"].items():
            out["stats"][k] = out["stats"].get(k, 0) + v
        for p in row["problems"]:
            entry = out["codes"].setdefault(p["code"], {"problems": 0, "files": 0})
            entry["problems"] += p["count"]
            entry["files"] += 1
        if row["texture_count"]:
            out["textures"] += row["texture_count"]
            out["texture_files"] += 1
        out["textures_found"] += sum(1 for t in row["texture_list"] if t["found"] is not None)
        for u in row["unhandled"]:
            entry = out["unhandled"].setdefault(u["path"], {"count": 0, "files": 0})
            entry["count"] += u["count"]
            entry["files"] += 1
    out["seconds"] = round(out["seconds"], 3)
    return out


def page_data(rows: list[dict[str, Any]]) -> PageData:
    """Rows sorted by key, with their totals, every folder (and its parents) and code."""
    rows = sorted(rows, key=lambda r: r["key"])
    folders: set[str] = set()
    for row in rows:
        folder = row["folder"]
        while folder:
            folders.add(folder)
            folder = posixpath.dirname(folder)
    sums = totals(rows)
    return PageData(rows=rows, totals=sums, folders=sorted(folders),
                    codes=sorted(sums["codes"]),
                    columns=[c for c in COLUMN_STATS if c in sums["stats"]])
