"""The conversion context: what plugins share for one file, and how they report.

Plugins never import each other; what one plugin learns that another needs (a node's
Maya name, a material's shading engine, the time unit) travels through here or through
the :class:`~sceneconv.core.model.Scene`.

While the event loop runs a handler, the context also says where it is:
:attr:`ConvertContext.keyword_path`, :attr:`ConvertContext.block`, the plugin running
(:attr:`ConvertContext.plugin`) and the enclosing object (:attr:`ConvertContext.node`).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar

from sceneconv.core.axes import Axes
from sceneconv.core.blocks import Block
from sceneconv.core.errors import HandlerError, StrictModeError
from sceneconv.core.mel import NameRegistry
from sceneconv.core.model import Node, Scene
from sceneconv.core.projectfiles import Placed, ProjectFiles
from sceneconv.core.report import ConversionReport, Located, Problem

if TYPE_CHECKING:
    from sceneconv.core.writer import MaWriter

T = TypeVar("T")


@dataclass(slots=True)
class Options:
    """Conversion options. ``plugin`` holds plugin-defined options by their dest name."""

    up_axis: str = "y"
    strict: bool = False
    plugin: dict[str, Any] = field(default_factory=dict)
    #: Problem codes that ``strict`` lets through (reported as warnings): ``--ignore``.
    ignore: frozenset[str] = frozenset()
    #: The code page of inputs without byte-order mark (``--encoding cp949``); None:
    #: UTF-8, bytes that are not UTF-8 read as cp1252 (:mod:`sceneconv.core.source`).
    encoding: str | None = None
    #: Replace an output file that is read-only (``--replace-read-only``); by default such
    #: a file (a Perforce file not checked out) is left alone and the write fails.
    replace_read_only: bool = False
    #: The project the outputs are part of (``--maya-project``): where
    #: :meth:`ConvertContext.project_file` copies the files a scene names; None: none.
    project: ProjectFiles | None = None

    def get(self, name: str, default: Any = None) -> Any:
        """A plugin option by its argparse ``dest`` name (``default`` when not given)."""
        return self.plugin.get(name, default)


def _caller_code(plugin: str) -> str:
    """The default code of a problem reported without one: ``PLUGIN.FUNCTION``, the
    running plugin (``core`` outside a handler) and the function calling ctx.problem
    (two frames up: this function's caller is :meth:`ConvertContext.problem`)."""
    return f"{plugin or 'core'}.{sys._getframe(2).f_code.co_name}"


class ConvertContext:
    """Everything a hook or handler of one file's conversion may use.

    :ivar path: the input file's path, as given.
    :ivar options: the :class:`Options` of this run.
    :ivar report: the :class:`~sceneconv.core.report.ConversionReport` being filled
        (``report.count(key, n)`` adds to the statistics).
    :ivar scene: the :class:`~sceneconv.core.model.Scene` handlers fill.
    :ivar axes: the :class:`~sceneconv.core.axes.Axes` conversion (Max Z-up to Maya).
    :ivar names: the :class:`~sceneconv.core.mel.NameRegistry` every Maya node name is
        claimed from (``names.claim(wanted)`` returns a unique, safe name).
    :ivar writer: the file's :class:`~sceneconv.core.writer.MaWriter` while it is read, or
        None when nothing will be written.
    """

    def __init__(self, path: str, options: Options, report: ConversionReport) -> None:
        self.path = path
        self.options = options
        self.report = report
        self.scene = Scene()
        self.axes = Axes(options.up_axis)  # type: ignore[arg-type]
        self.names = NameRegistry()
        #: The writer of this file's .ma while it is read (handlers may write finished
        #: objects out early: see ``register(..., done=True)``); None when the file is
        #: only read (``sceneconv info``, :func:`~sceneconv.core.convert.read_scene`).
        self.writer: MaWriter | None = None
        #: The keyword path of the block being handled (``"GEOMOBJECT/MESH"``; objects
        #: inside a ``*GROUP`` have their top-level path); "" outside the event loop.
        self.keyword_path = ""
        #: The block being handled; None outside the event loop.
        self.block: Block | None = None
        #: The plugin whose handler runs now; "" outside the event loop.
        self.plugin = ""
        # Lexical scope: [node, group] of each open block with children, innermost last.
        self._scopes: list[list[Any]] = [[None, None]]
        # The first report of each (code, message, handled block's line, col): see problem.
        self._repeats: dict[tuple[str, str, int, int], Problem] = {}

    # -- problems ----------------------------------------------------------------------
    def problem(self, message: str, at: Located | None = None, *, notice: bool = False,
                code: str | None = None) -> None:
        """Report something repaired or skipped, located at ``at`` (a Block, a Node, a
        :class:`~sceneconv.core.report.Position`; None: the whole file). With
        ``--strict`` it raises :class:`~sceneconv.core.errors.StrictModeError` instead,
        unless it is a ``notice``: a fact about this machine rather than the file (a
        texture not found here), which must not fail a strict run, or its code is one
        ``--ignore`` names.

        ``code`` is the stable name of this kind of problem (``"uv.w-dropped"``), for
        ``--ignore`` and for pipelines reading ``--json``. Left out, it is the one a core
        parse attached to ``message`` (:func:`~sceneconv.core.report.coded`), else
        ``PLUGIN.FUNCTION``: the running plugin and the function that called this."""
        if code is None:
            code = getattr(message, "code", None) or _caller_code(self.plugin)
        line, col = (at.line, at.col) if at is not None else (0, 0)
        ignored = code in self.options.ignore
        if self.options.strict and not notice and not ignored:
            # A file-wide problem has no line of its own: it is located at the header (1:1)
            # so that every error carries path:line:col.
            raise StrictModeError(str(message), self.path, line or 1, col or 1, code=code)
        # (a CodedText becomes a plain str: reports are pickled, by -j N, and compared)
        text = message if type(message) is str else str(message)
        # The same problem again in the block being handled (one list, one object: a UV
        # list with a NaN on each of its 158 rows) is counted on the first, not repeated.
        scope = self.block
        key = (code, text, scope.line, scope.col) if scope is not None else None
        first = self._repeats.get(key) if key is not None else None
        if first is not None:
            first.count += 1
            return
        problem = Problem(text, self.path, line, col, "warning", code, ignored=ignored)
        self.report.problems.append(problem)
        if key is not None:
            self._repeats[key] = problem

    def unhandled(self, child: Block, within: str = "") -> None:
        """Report ``child``, a block the current handler consumed, as not converted after
        all (it is listed with the keywords no plugin handled). ``within``: the keywords
        between the handler's block and ``child``'s parent, for a handler that walks
        deeper (``"MATERIAL/MAP_DIFFUSE"``)."""
        middle = f"/{within.strip('/')}" if within else ""
        self.report.note_unhandled(f"{self.keyword_path}{middle}/{child.keyword}", child.line)

    def unconvertible(self, child: Block, reason: str, *, code: str, within: str = "") -> None:
        """Report ``child``, the current handler's block or one it read, as having no Maya
        equivalent: it is listed apart from the unhandled keywords, under the same path
        rule as :meth:`unhandled`, with ``reason`` (what Maya lacks) and ``code`` (stable,
        documented in docs/problems.md). Unlike :meth:`problem` it never fails
        ``--strict``: nothing was repaired, the value is known and shown as lost.
        Outside the event loop (``sceneconv_scene_built``, where a decision may need the
        whole file) ``within`` is the full path of ``child``'s parent (``"SCENE"``)."""
        if child is self.block:  # the handler's own block (a claimed leaf keyword)
            path = self.keyword_path
        else:
            parts = (self.keyword_path, within.strip("/"), child.keyword)
            path = "/".join(p for p in parts if p)
        self.report.note_unconvertible(path, child.line, code, reason)

    # -- files beside the output ----------------------------------------------------
    def project_file(self, path: str, owner: str | None = None) -> Placed | None:
        """Copy ``path`` (a file the scene names, absolute: a texture found) into the
        project the output is part of (``--maya-project``) and return where it is (its
        :attr:`~sceneconv.core.projectfiles.Placed.path` is what the .ma should name);
        None when the run writes no project. ``owner`` is the file that, by the
        plugin's own rules, has the first claim on ``path``'s file name (the one its
        search gives for that name; None: none): the project's naming rule needs it so
        that one name never holds two contents, whatever order files are converted in
        (the rule: :mod:`sceneconv.batch.project`). Raises OSError when the file cannot
        be read or copied."""
        project = self.options.project
        if project is None:
            return None
        placed = project.place(path, owner)
        if placed.copied:
            self.report.count("project_files_copied")
        return placed

    # -- bulk lists --------------------------------------------------------------------
    def parse(self, block: Block, parse: Callable[..., T], *args: Any) -> T:
        """``parse(block, *args, ctx.problem)``: a bulk list's parse
        (``ctx.parse(block, parse_rows, "MESH_VERTEX", 4)``), its problems reported here."""
        return parse(block, *args, self.problem)

    # -- the enclosing object ----------------------------------------------------------
    @property
    def node(self) -> Node:
        """The object node the current block belongs to (set by the hierarchy plugin's
        handler of ``*GEOMOBJECT``, ``*LIGHTOBJECT``...). Raises
        :class:`~sceneconv.core.errors.HandlerError` naming the plugin, the keyword path
        and the block's ``path:line:col`` when no object encloses the block."""
        node = self._scopes[-1][0]
        if node is None:
            raise self._handler_error(
                "ctx.node used, but no object node encloses this block (object nodes are"
                " made by the hierarchy plugin's handlers of *GEOMOBJECT, *HELPEROBJECT ...;"
                " use ctx.optional_node where a block may stand outside an object)")
        return node

    @node.setter
    def node(self, node: Node) -> None:
        self._scopes[-1][0] = node

    @property
    def optional_node(self) -> Node | None:
        """Like :attr:`node`, None when no object encloses the block."""
        return self._scopes[-1][0]

    @property
    def group(self) -> Node | None:
        """The ``*GROUP`` node the current block is in, if any."""
        return self._scopes[-1][1]

    @group.setter
    def group(self, node: Node) -> None:
        self._scopes[-1][1] = node

    def _enter(self) -> None:
        """A block's children are about to be handled: they see what its handlers set."""
        self._scopes.append(list(self._scopes[-1]))

    def _leave(self) -> None:
        self._scopes.pop()

    def _handler_error(self, message: str) -> HandlerError:
        b = self.block
        return HandlerError(message, self.plugin or "?", self.keyword_path or "?", self.path,
                            b.line if b is not None else 0, b.col if b is not None else 0)

    # -- time ------------------------------------------------------------------------
    def frame(self, ticks: float) -> float:
        """ASE ticks (absolute) -> frames in the Maya time unit."""
        return ticks / float(self.scene.info.ticks_per_frame or 160)
