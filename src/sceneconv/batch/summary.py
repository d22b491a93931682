"""What a batch tells its user: a line per file as it finishes, then (for more than one
file) a summary table and the keywords no plugin handled, aggregated; or the ``--json``
document (schema in ``sceneconv/batch/convert.schema.json``)."""

from __future__ import annotations

import signal
from typing import TYPE_CHECKING, Any

from sceneconv import __version__

if TYPE_CHECKING:
    from sceneconv.batch.run import Batch, Item

#: The version of the ``--json`` documents (``"schema"``); see docs/cli.md.
SCHEMA = 2
_WARNINGS_SHOWN = 20


def _escape(text: str) -> str:
    from sceneconv.cli import escape

    return escape(text)


def print_item(item: Item, err: Any, quiet: bool, batch: bool, debug_hint: str) -> None:
    """One file's lines on stderr: what was written and its warnings, or its error. For
    one file alone, also its unhandled keywords (a batch aggregates them at the end)."""
    e = _escape
    if item.status == "failed":
        if item.outcome == "plugin":
            err.print(f"[red]plugin error[/red] {e(item.message)}{debug_hint}",
                      highlight=False, soft_wrap=True)
        else:
            label = "[red]error[/red] " if item.outcome == "input" else "error "
            err.print(label + e(item.message), highlight=False, soft_wrap=True)
        return
    if quiet:
        return
    if item.status == "unchanged" and batch:
        return  # (counted in the summary table: a re-run of thousands prints no wall)
    if item.status in ("unchanged", "skipped"):
        why = "output up to date" if item.status == "unchanged" else item.reason
        err.print(f"{item.status} {e(str(item.dst))}  ({e(why or '')})", highlight=False,
                  soft_wrap=True)
        return
    report = item.report
    if report is None:
        return
    s = report.stats
    err.print(f"[green]wrote[/green] {e(str(report.output))}  ({s.get('nodes', 0)} nodes, "
              f"{s.get('meshes', 0)} meshes, {s.get('faces', 0)} faces, {report.seconds:.2f} s)",
              highlight=False, soft_wrap=True)
    for p in report.problems[:_WARNINGS_SHOWN]:
        err.print(f"  [yellow]warning[/yellow] {e(str(p))} ({p.code})", highlight=False,
                  soft_wrap=True)
    if len(report.problems) > _WARNINGS_SHOWN:
        err.print(f"  ... and {len(report.problems) - _WARNINGS_SHOWN} more warnings (see --json)")
    roots = report.unhandled_roots()
    if roots and not batch:
        err.print(f"  {len(report.unhandled)} keyword path(s) no plugin handled:")
        for u in roots:
            err.print(e(f"    {u.path}  x{u.count}  (first {report.input}:{u.first_line})"),
                      highlight=False, soft_wrap=True)
    lost = list(report.unconvertible.values())
    if lost and not batch:
        err.print(f"  {len(lost)} keyword path(s) read but not held by Maya:")
        for c in lost:
            err.print(e(f"    {c.path}  x{c.count}  ({c.code}: {c.reason})"), highlight=False,
                      soft_wrap=True)


def counts(batch: Batch) -> dict[str, int]:
    out = {k: 0 for k in ("converted", "unchanged", "skipped", "failed", "cancelled",
                          "planned")}
    for item in batch.items:
        out[item.status] += 1
    out["problems"] = sum(len(i.report.problems) for i in batch.items if i.report)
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


def print_summary(batch: Batch, err: Any) -> None:
    """The table after a batch of more than one file, then the unhandled keywords."""
    from rich.table import Table

    c = counts(batch)
    table = Table(title=f"sceneconv: {len(batch.items)} files in {batch.seconds:.1f} s")
    for col in ("converted", "unchanged", "skipped", "failed", "cancelled", "problems"):
        table.add_column(col, justify="right")
    table.add_row(*(str(c[k]) for k in ("converted", "unchanged", "skipped", "failed",
                                         "cancelled", "problems")))
    err.print(table)
    slow = sorted((i for i in batch.items if i.report and i.status == "converted"),
                  key=lambda i: -i.report.seconds)[:3]  # type: ignore[union-attr]
    if slow:
        err.print("slowest: " + ", ".join(f"{_escape(str(i.src))} ({i.report.seconds:.2f} s)"
                                          for i in slow if i.report),
                  highlight=False, soft_wrap=True)
    agg = unhandled(batch)
    if agg:
        err.print(f"{len(agg)} keyword path(s) no plugin handled:")
        for u in agg:
            err.print(_escape(f"  {u['path']}  x{u['count']} in {u['files']} file(s)  "
                              f"(first {u['first']})"), highlight=False, soft_wrap=True)
    lost = unconvertible(batch)
    if lost:
        err.print(f"{len(lost)} keyword path(s) read but not held by Maya:")
        for c in lost:
            err.print(_escape(f"  {c['path']}  x{c['count']} in {c['files']} file(s)  "
                              f"({c['code']}: {c['reason']})"), highlight=False, soft_wrap=True)
    if batch.stopped:
        err.print(f"stopped by {signal.Signals(batch.stopped).name}: "
                  f"{c['cancelled']} file(s) not converted")


def print_plan(batch: Batch, out: Any) -> None:
    """``--dry-run``: what would be converted and why, on stdout."""
    for item in batch.items:
        if item.status == "planned":
            out.print(_escape(f"convert {item.src} -> {item.dst}  ({item.reason})"),
                      highlight=False, soft_wrap=True)
        else:
            out.print(_escape(f"{item.status} {item.dst}"), highlight=False, soft_wrap=True)


def document(batch: Batch, code: int) -> dict[str, Any]:
    """The ``--json`` document of a batch."""
    return {"schema": SCHEMA, "format": SCHEMA, "sceneconv": __version__,
            "command": "convert", "ok": code == 0, "exit_code": code,
            "dry_run": batch.dry_run,
            "stopped": signal.Signals(batch.stopped).name if batch.stopped else None,
            "summary": {**counts(batch), "seconds": round(batch.seconds, 4)},
            "files": [i.to_dict() for i in batch.items], "unhandled": unhandled(batch),
            "unconvertible": unconvertible(batch)}


def error_document(command: str | None, code: int, message: str) -> dict[str, Any]:
    """The ``--json`` document of a run that stopped before doing anything (a usage
    error, a plugin that failed to load): stdout still holds one JSON document."""
    return {"schema": SCHEMA, "format": SCHEMA, "sceneconv": __version__,
            "command": command, "ok": False, "exit_code": code,
            "error": {"kind": {2: "usage", 3: "internal"}.get(code, "error"),
                      "message": message}}
