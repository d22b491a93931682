"""What a batch tells its user: a line per file as it finishes, then (for more than one
file) a summary table, the textures by how they were found and the keywords no plugin
handled, aggregated; or the ``--json`` document (schema in
``sceneconv/batch/convert.schema.json``)."""

from __future__ import annotations

import signal
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from sceneconv.jsonout import header

if TYPE_CHECKING:
    from sceneconv.batch.run import Batch, Item
    from sceneconv.console import Console
    from sceneconv.core.report import ConversionReport

_WARNINGS_SHOWN = 20
_RED, _GREEN, _YELLOW = "red", "green", "yellow"


def print_item(item: Item, err: Console, quiet: bool, batch: bool, debug_hint: str) -> None:
    """One file's lines on stderr: what was written and its warnings, or its error. For
    one file alone, also its unhandled keywords (a batch aggregates them at the end)."""
    if item.status == "failed":
        if item.outcome == "plugin":
            err.line(("plugin error", _RED), f" {item.message}{debug_hint}")
        elif item.outcome == "input":
            err.line(("error", _RED), f" {item.message}")
        else:
            err.line(f"error {item.message}")
        return
    if quiet:
        return
    if item.status == "unchanged" and batch:
        return  # (counted in the summary table: a re-run of thousands prints no wall)
    if item.status in ("unchanged", "skipped"):
        why = "output up to date" if item.status == "unchanged" else item.reason
        err.line(f"{item.status} {item.dst}  ({why or ''})")
        return
    report = item.report
    if report is None:
        return
    s = report.stats
    err.line(("wrote", _GREEN), f" {report.output}  ({s.get('nodes', 0)} nodes, "
             f"{s.get('meshes', 0)} meshes, {s.get('faces', 0)} faces, {report.seconds:.2f} s)")
    # The codes --ignore names are what the user chose not to hear about again (they stay
    # in --json, marked "ignored").
    shown = [p for p in report.problems if not p.ignored]
    for p in shown[:_WARNINGS_SHOWN]:
        err.line("  ", ("warning", _YELLOW), f" {p} ({p.code})")
    if len(shown) > _WARNINGS_SHOWN:
        err.line(f"  ... and {len(shown) - _WARNINGS_SHOWN} more warnings (see --json)")
    if report.textures and not batch:
        in_project = any(t.project_path for t in report.textures)
        err.line("  " + texture_line(textures([report]), "the project" if in_project else None))
    roots = report.unhandled_roots()
    if roots and not batch:
        err.line(f"  {len(report.unhandled)} keyword path(s) no plugin handled:")
        for u in roots:
            err.line(f"    {u.path}  x{u.count}  (first {report.input}:{u.first_line})")
    lost = list(report.unconvertible.values())
    if lost and not batch:
        err.line(f"  {len(lost)} keyword path(s) read but not held by Maya:")
        for c in lost:
            err.line(f"    {c.path}  x{c.count}  ({c.code}: {c.reason})")


def counts(batch: Batch) -> dict[str, int]:
    out = {k: 0 for k in ("converted", "unchanged", "skipped", "failed", "cancelled",
                          "planned")}
    for item in batch.items:
        out[item.status] += 1
    # (every time a problem was reported: a repeated one counts as often as it repeats)
    out["problems"] = sum(p.count for i in batch.items if i.report for p in i.report.problems)
    return out


def unhandled(batch: Batch) -> list[dict[str, Any]]:
    """The unhandled keyword paths of the whole batch (roots only, as a person reads
    them): path, total count, files, first ``file:line``."""
    agg: dict[str, dict[str, Any]] = {}
    for item in batch.items:
        if item.report is None:
            continue
        for u in item.report.unhandled_roots():
            entry = agg.setdefault(u.path, {"path": u.path, "count": 0, "files": 0,
                                            "first": f"{item.report.input}:{u.first_line}"})
            entry["count"] += u.count
            entry["files"] += 1
    return sorted(agg.values(), key=lambda d: (-d["files"], d["path"]))


def unconvertible(batch: Batch) -> list[dict[str, Any]]:
    """The keyword paths of the whole batch that a plugin read but Maya cannot hold:
    path, total count, files, first ``file:line``, code and reason."""
    agg: dict[str, dict[str, Any]] = {}
    for item in batch.items:
        if item.report is None:
            continue
        for c in item.report.unconvertible.values():
            entry = agg.setdefault(c.path, {"path": c.path, "count": 0, "files": 0,
                                            "first": f"{item.report.input}:{c.first_line}",
                                            "code": c.code, "reason": c.reason})
            entry["count"] += c.count
            entry["files"] += 1
    return sorted(agg.values(), key=lambda d: (-d["files"], d["path"]))


def textures(reports: Iterable[ConversionReport]) -> dict[str, Any]:
    """The texture records of ``reports`` grouped: how many were found by each rule (the
    most common first), how many were not found, in how many files, and how many files
    were copied into the project (``--maya-project``). A record is one texture path of
    one file: a texture ten files name counts ten times."""
    found: dict[str, int] = {}
    not_found = files = copied = 0
    for report in reports:
        copied += report.stats.get("project_files_copied", 0)
        if not report.textures:
            continue
        files += 1
        for t in report.textures:
            if t.found is None:
                not_found += 1
            else:
                found[t.rule] = found.get(t.rule, 0) + 1
    return {"found": dict(sorted(found.items(), key=lambda kv: (-kv[1], kv[0]))),
            "not_found": not_found, "files": files, "copied": copied}


def texture_line(groups: dict[str, Any], project: str | None = None) -> str:
    """``textures: 52 found (19 exact name, 18 other extension, 15 case), 4 not found,
    in 23 file(s)``, and the copies into the project's ``project`` folder."""
    found = groups["found"]
    rules = ", ".join(f"{n} {rule.replace('_', ' ')}" for rule, n in found.items())
    line = (f"textures: {sum(found.values())} found" + (f" ({rules})" if rules else "")
            + f", {groups['not_found']} not found, in {groups['files']} file(s)")
    if project is not None:
        line += f"; {groups['copied']} copied into {project}"
    return line


def _reports(batch: Batch) -> list[ConversionReport]:
    return [i.report for i in batch.items if i.report is not None]


def print_summary(batch: Batch, err: Console) -> None:
    """The table after a batch of more than one file, then the unhandled keywords."""
    from rich.table import Table  # (rich: only for a batch's table, see sceneconv.console)

    c = counts(batch)
    table = Table(title=f"sceneconv: {len(batch.items)} files in {batch.seconds:.1f} s")
    for col in ("converted", "unchanged", "skipped", "failed", "cancelled", "problems"):
        table.add_column(col, justify="right")
    table.add_row(*(str(c[k]) for k in ("converted", "unchanged", "skipped", "failed",
                                         "cancelled", "problems")))
    err.table(table)
    slow = sorted((i for i in batch.items if i.report and i.status == "converted"),
                  key=lambda i: -i.report.seconds)[:3]  # type: ignore[union-attr]
    if slow:
        err.line("slowest: " + ", ".join(f"{i.src} ({i.report.seconds:.2f} s)"
                                         for i in slow if i.report))
    groups = textures(_reports(batch))
    if groups["files"] or batch.project is not None:
        where = None if batch.project is None else str(batch.project.sourceimages)
        err.line(texture_line(groups, where))
    agg = unhandled(batch)
    if agg:
        err.line(f"{len(agg)} keyword path(s) no plugin handled:")
        for u in agg:
            err.line(f"  {u['path']}  x{u['count']} in {u['files']} file(s)  (first {u['first']})")
    lost = unconvertible(batch)
    if lost:
        err.line(f"{len(lost)} keyword path(s) read but not held by Maya:")
        for c in lost:
            err.line(f"  {c['path']}  x{c['count']} in {c['files']} file(s)"
                     f"  ({c['code']}: {c['reason']})")
    if batch.stopped:
        err.line(f"stopped by {signal.Signals(batch.stopped).name}: "
                 f"{c['cancelled']} file(s) not converted")


def print_plan(batch: Batch, out: Console) -> None:
    """``--dry-run``: what would be converted and why, on stdout."""
    project = batch.project
    if project is not None:
        if batch.workspace == "kept":
            out.line(f"keep {project.workspace}  (it exists)")
        else:
            out.line(f"write {project.workspace}")
        out.line(f"copy the textures found into {project.sourceimages}")
    for item in batch.items:
        if item.status == "planned":
            out.line(f"convert {item.src} -> {item.dst}  ({item.reason})")
        else:
            out.line(f"{item.status} {item.dst}")


def document(batch: Batch, code: int) -> dict[str, Any]:
    """The ``--json`` document of a batch."""
    return {**header("convert"), "ok": code == 0, "exit_code": code,
            "dry_run": batch.dry_run,
            "stopped": signal.Signals(batch.stopped).name if batch.stopped else None,
            "summary": {**counts(batch), "seconds": round(batch.seconds, 4),
                        "textures": textures(_reports(batch))},
            "files": [i.to_dict() for i in batch.items], "unhandled": unhandled(batch),
            "unconvertible": unconvertible(batch), "project": project(batch)}


def project(batch: Batch) -> dict[str, Any] | None:
    """The ``--json`` document's ``project``: the Maya project's folders and what became
    of its workspace.mel; None without ``--maya-project``."""
    p = batch.project
    if p is None:
        return None
    return {"root": str(p.root), "workspace": str(p.workspace),
            "workspace_status": batch.workspace, "scenes": str(p.scenes),
            "sourceimages": str(p.sourceimages)}
