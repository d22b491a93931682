"""The conversion context: the scene-wide facts plugins share for one file.

Plugins never import each other; what one plugin learns that another needs (a node's
Maya name, a material's shading engine, the time unit) travels through here or through
the :class:`~sceneconv.core.model.Scene`.
"""

from __future__ import annotations

from collections import ChainMap
from dataclasses import dataclass, field
from typing import Any

from sceneconv.core.axes import Axes
from sceneconv.core.blocks import Block
from sceneconv.core.errors import StrictModeError
from sceneconv.core.mel import NameRegistry
from sceneconv.core.model import Scene
from sceneconv.core.report import ConversionReport, Problem


@dataclass(slots=True)
class Options:
    """Conversion options. ``plugin`` holds plugin-defined options by their dest name."""

    up_axis: str = "y"
    strict: bool = False
    #: Use a second core for one file (read-ahead, output formatting): None = when it
    #: pays (Linux, more than one core, a big file); False = one process.
    parallel: bool | None = None
    plugin: dict[str, Any] = field(default_factory=dict)

    def get(self, name: str, default: Any = None) -> Any:
        return self.plugin.get(name, default)


class ConvertContext:
    def __init__(self, path: str, options: Options, report: ConversionReport) -> None:
        self.path = path
        self.options = options
        self.report = report
        self.scene = Scene()
        self.axes = Axes(options.up_axis)  # type: ignore[arg-type]
        self.names = NameRegistry()
        #: Lexical scope of the block being dispatched: a handler of a block with children
        #: may set e.g. ``ctx.scope["node"]``; handlers of its descendants see it.
        self.scope: ChainMap[str, Any] = ChainMap()
        #: Per-file scratch space for plugins, by plugin name.
        self.state: dict[str, Any] = {}

    # -- problems ----------------------------------------------------------------------
    def problem(self, message: str, line: int = 0, col: int = 0) -> None:
        """Report something repaired or skipped. With ``--strict`` it becomes an error."""
        if self.options.strict:
            # A file-wide problem has no line of its own: it is located at the header (1:1)
            # so that every error carries path:line:col.
            raise StrictModeError(message, self.path, line or 1, col or 1)
        self.report.problems.append(Problem(message, self.path, line, col))

    def problem_at(self, block: Block, message: str) -> None:
        self.problem(message, block.line, block.col)

    def sink(self, message: str, line: int, col: int) -> None:
        """``(message, line, col)`` callback form of :meth:`problem` for the reader/numeric."""
        self.problem(message, line, col)

    # -- time ------------------------------------------------------------------------
    def frame(self, ticks: float) -> float:
        """ASE ticks (absolute) -> frames in the Maya time unit."""
        return ticks / float(self.scene.info.ticks_per_frame or 160)
