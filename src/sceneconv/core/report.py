"""What one conversion did: problems repaired or skipped, keywords nobody handled, counts,
the textures it named and where they were found."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol


class Located(Protocol):
    """Anything with a place in the input: a :class:`~sceneconv.core.blocks.Block`, a
    :class:`~sceneconv.core.model.Node`, a :class:`Position`."""

    @property
    def line(self) -> int: ...

    @property
    def col(self) -> int: ...


class Position(NamedTuple):
    """A ``line:col`` in the input (1-based; line 0 = the file as a whole)."""

    line: int
    col: int


#: The one way to report a problem: ``problem(message, at)``. ``at`` locates it (a Block,
#: a Node, a Position) or is None for a problem of the whole file.
#: :meth:`~sceneconv.core.context.ConvertContext.problem` is one; the pure parses of
#: :mod:`sceneconv.core.numeric` and the reader take one.
ProblemSink = Callable[[str, "Located | None"], None]


class CodedText(str):
    """A problem message that carries its stable code (``code``), for the core's pure
    parses: they report through a two-argument :data:`ProblemSink`, so the code travels
    with the text (a sink that only wants the text gets a ``str``)."""

    code: str


def coded(message: str, code: str) -> str:
    """``message`` carrying the problem code ``code`` (see :class:`CodedText`)."""
    text = CodedText(message)
    text.code = code
    return text


def code_of(message: str) -> str | None:
    """The code :func:`coded` attached to ``message``, if any."""
    return getattr(message, "code", None)


@dataclass(slots=True)
class Problem:
    """One warning or error, with where in the input it is."""

    message: str
    path: str
    line: int = 0
    col: int = 0
    severity: str = "warning"  # "warning": repaired or skipped; "error": the file failed
    #: The stable code of this kind of problem (docs/problems.md), e.g. "uv.w-dropped".
    code: str = ""
    #: Its code is one ``--ignore`` names: kept in ``--json`` (``"ignored": true``), not
    #: shown in the log, and never failing ``--strict``.
    ignored: bool = False
    #: How many times it was reported in one list or object (the same code and message
    #: while one block was handled); line and col are those of the first.
    count: int = 1

    def location(self) -> str:
        return f"{self.path}:{self.line}:{self.col or 1}" if self.line else self.path

    def __str__(self) -> str:
        again = f" ({self.count} times, the first here)" if self.count > 1 else ""
        return f"{self.location()}: {self.message}{again}"

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"severity": self.severity, "code": self.code,
                               "message": str(self.message), "path": self.path,
                               "line": self.line, "col": self.col}
        if self.count > 1:  # (only then, as "ignored")
            out["count"] = self.count
        if self.ignored:  # (only then: every document of a run without --ignore is as before)
            out["ignored"] = True
        return out


@dataclass(slots=True)
class Unhandled:
    """A keyword path no plugin handled: how often, and where first."""

    path: str  # keyword path, e.g. "GEOMOBJECT/MESH/MESH_CVERTLIST"
    count: int
    first_line: int


@dataclass(slots=True)
class Unconvertible:
    """A keyword path a plugin read but Maya cannot hold: how often, where first, why.

    Not a problem (nothing was repaired and ``--strict`` does not fail on it): what the
    user loses in Maya, with the reason, apart from what no plugin read."""

    path: str  # keyword path, e.g. "MATERIAL_LIST/MATERIAL/MATERIAL_SOFTEN"
    count: int
    first_line: int
    code: str  # stable, documented in docs/problems.md (e.g. "material.soften")
    reason: str  # why Maya cannot hold it (the first one given for the path)


@dataclass(slots=True)
class TextureRecord:
    """One texture path of the input as it was resolved (one record per distinct path
    per file): what the file said, where it is, how it was found, what the .ma names."""

    path: str  # as the input wrote it (``F:\\Maps\\T_Base1.bmp``)
    line: int  # where the input names it first (its ``*BITMAP`` row)
    col: int
    #: The file found, absolute, with forward slashes; None when not found.
    found: str | None
    #: How it was found, a snake_case word of the plugin's (the material plugin's:
    #: ``exact_name``, ``case``, ``other_extension``, ``texture_root``, ``as_written``,
    #: ``not_found``; docs/plugins/materials-uv.md). Summaries group by it.
    rule: str
    #: In a Maya project (``--maya-project``): the path the .ma names, relative to the
    #: project (``sourceimages/T_Base1.bmp``); None otherwise, or when not copied.
    project_path: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"path": self.path, "line": self.line, "col": self.col, "found": self.found,
                "rule": self.rule, "project_path": self.project_path}


@dataclass(slots=True)
class ConversionReport:
    """What one conversion did: output, problems, unhandled keywords, counts, time."""

    input: str
    output: str | None = None
    ok: bool = False
    problems: list[Problem] = field(default_factory=list)
    unhandled: dict[str, Unhandled] = field(default_factory=dict)
    #: Keyword paths a plugin read that have no Maya equivalent (``ctx.unconvertible``).
    unconvertible: dict[str, Unconvertible] = field(default_factory=dict)
    stats: dict[str, int] = field(default_factory=dict)
    plugins: list[str] = field(default_factory=list)
    #: Every texture path the input names, as it was resolved (:meth:`note_texture`).
    textures: list[TextureRecord] = field(default_factory=list)
    error: Problem | None = None
    seconds: float = 0.0

    def count(self, key: str, n: int = 1) -> None:
        self.stats[key] = self.stats.get(key, 0) + n

    def note_unhandled(self, path: str, line: int) -> None:
        entry = self.unhandled.get(path)
        if entry is None:
            self.unhandled[path] = Unhandled(path, 1, line)
        else:
            entry.count += 1

    def note_unconvertible(self, path: str, line: int, code: str, reason: str) -> None:
        entry = self.unconvertible.get(path)
        if entry is None:
            self.unconvertible[path] = Unconvertible(path, 1, line, code, reason)
        else:
            entry.count += 1

    def note_texture(self, record: TextureRecord) -> bool:
        """Add ``record`` unless a record of its path is there already (one per distinct
        path: a texture named by ten materials is one record, at its first place);
        whether it was added."""
        if any(t.path == record.path for t in self.textures):
            return False
        self.textures.append(record)
        return True

    def unhandled_roots(self) -> list[Unhandled]:
        """Unhandled paths whose parent path was handled: the summary a person reads."""
        return [u for p, u in self.unhandled.items() if p.rpartition("/")[0] not in self.unhandled]

    def to_dict(self) -> dict[str, Any]:
        return {
            "input": self.input,
            "output": self.output,
            "ok": self.ok,
            "seconds": round(self.seconds, 4),
            "error": self.error.to_dict() if self.error else None,
            "problems": [p.to_dict() for p in self.problems],
            "unhandled": [
                {"path": u.path, "count": u.count, "first": f"{self.input}:{u.first_line}"}
                for u in self.unhandled.values()
            ],
            "unconvertible": [
                {"path": u.path, "count": u.count, "first": f"{self.input}:{u.first_line}",
                 "code": u.code, "reason": u.reason}
                for u in self.unconvertible.values()
            ],
            "stats": dict(sorted(self.stats.items())),
            "plugins": self.plugins,
            "textures": [t.to_dict() for t in self.textures],
        }
