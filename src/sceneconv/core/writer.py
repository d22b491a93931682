"""The ordered Maya ASCII writer: what plugins emit, rendered in Maya's section order.

Plugins never produce text themselves: they call :class:`MaWriter` methods with names,
attribute paths and values. The writer validates names and paths, quotes strings
(:mod:`sceneconv.core.mel`), and renders the sections in the order Maya requires:
header, requires, currentUnit, fileInfo, nodes (every DAG parent before its children),
default-node ``select -ne`` blocks, script nodes, connections, footer. Rendering is
deterministic: the same calls give byte-identical files. A node's own lines are
:class:`~sceneconv.core.nodeblock.NodeBlock`'s; the atomic write of the file is
:func:`~sceneconv.core.atomic.write_atomic`.
"""

from __future__ import annotations

import functools
import io
import re
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

from sceneconv.core import mel
from sceneconv.core.nodeblock import NodeBlock
from sceneconv.core.report import ProblemSink
from sceneconv.core.tables import format_together

MAYA_VERSION = "2018"
#: The writer formats and writes the output about this many numbers at a time: this
#: bounds the text held at once.
WRITE_CHUNK_VALUES = 4_000_000
#: A block of at least this many numbers is written a line at a time, its tables formatted
#: as written (``NodeBlock.write_to``); smaller ones are joined and written together (one
#: write per block would cost more than the formatting in a scene of thousands of objects).
STREAM_BLOCK_VALUES = 250_000


def _write_joined(out: TextIO, blocks: Sequence[NodeBlock]) -> None:
    """``out.write`` of the blocks' text, each big block streamed."""
    small: list[str] = []
    for b in blocks:
        if sum(t.values.size for t in b.tables()) < STREAM_BLOCK_VALUES:
            small.append(b.render() + "\n")
            continue
        out.write("".join(small))
        small = []
        b.write_to(out)
    out.write("".join(small))


@functools.lru_cache(maxsize=256)
def _check_type(node_type: str) -> str:
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", node_type):
        raise ValueError(f"illegal node type {node_type!r}")
    return node_type


class MaWriter:
    """Collects MA fragments from plugins and renders them in Maya's section order."""

    def __init__(self, name: str, application: str = "sceneconv",
                 problem: ProblemSink | None = None,
                 spill_dir: str | Path | None = None) -> None:
        """``problem``: report (and write 0 for) a NaN or infinite attribute value, the
        last line of defence against a plugin passing one through; without it they raise.
        ``spill_dir``: where :meth:`spill` keeps finished blocks (an anonymous temporary
        file, gone with the process however it ends); None: they stay in memory."""
        self._problem = problem
        self._spill_dir = spill_dir
        self._spill: TextIO | None = None
        self._spilled: dict[str, str] = {}  # name -> node type, of blocks written already
        self._late: dict[str, NodeBlock] = {}  # attributes set on spilled nodes later
        self.name = re.sub(r"[^A-Za-z0-9_.\-]", "_", name)
        self._requires: dict[str, str] = {"maya": MAYA_VERSION}
        self._units: dict[str, str] = {"l": "centimeter", "a": "degree", "t": "film"}
        self._file_info: dict[str, str] = {"application": application}
        self._dag: dict[str, NodeBlock] = {}
        self._dg: dict[str, NodeBlock] = {}
        self._defaults: dict[str, NodeBlock] = {}
        self._scripts: list[NodeBlock] = []
        self._connections: list[str] = []
        self._connected: set[tuple[str, str]] = set()
        self._relationships: list[str] = []

    # -- file-level statements -------------------------------------------------------
    def requires(self, plugin: str, version: str) -> None:
        """``requires "plugin" "version";`` (once per plugin)."""
        if not re.fullmatch(r"[A-Za-z0-9_.\-]+", plugin + version):
            raise ValueError(f"illegal requires {plugin!r} {version!r}")
        self._requires.setdefault(plugin, version)

    def units(self, linear: str | None = None, angle: str | None = None,
              time: str | None = None) -> None:
        """``currentUnit``: linear, angle and time units (Maya's names)."""
        for key, value in (("l", linear), ("a", angle), ("t", time)):
            if value is not None:
                if not re.fullmatch(r"[A-Za-z0-9]+", value):
                    raise ValueError(f"illegal unit {value!r}")
                self._units[key] = value

    def file_info(self, key: str, value: str) -> None:
        """``fileInfo "key" "value";`` (both quoted)."""
        self._file_info[key] = value

    # -- nodes -----------------------------------------------------------------------
    def create_node(self, node_type: str, name: str, parent: str | None = None,
                    dag: bool | None = None, shared: bool = False) -> NodeBlock:
        """``createNode type -n name [-p parent]``. DAG nodes (with a parent, or ``dag=True``)
        are written parents first; others in call order after them."""
        _check_type(node_type)
        mel.check_name(name)
        if name in self._dag or name in self._dg:
            raise ValueError(f"node {name!r} created twice")
        head = f'createNode {node_type}{" -s" if shared else ""} -n "{name}"'
        if parent is not None:
            head += f' -p "{mel.check_name(parent)}"'
        block = NodeBlock(head + ";", name, node_type, parent)
        block._problem = self._problem
        is_dag = dag if dag is not None else parent is not None
        (self._dag if is_dag else self._dg)[name] = block
        return block

    def create_each(self, node_types: Sequence[str], names: Sequence[str]) -> list[NodeBlock]:
        """``create_node(node_types[i], names[i])`` for every i: many dependency nodes
        (animation curves) in one call, in order."""
        if len(node_types) != len(names):
            raise ValueError("create_each needs one node type per name")
        return [self.create_node(t, n) for t, n in zip(node_types, names)]

    def node(self, name: str) -> NodeBlock:
        """The block of a node created earlier (to add attributes from another plugin)."""
        block = self._dag.get(name) or self._dg.get(name)
        if block is None:
            if name not in self._spilled:
                raise KeyError(name)
            # Written already: more attributes go in a ``select -ne`` block after it.
            block = self._late.get(name)
            if block is None:
                block = self._late[name] = NodeBlock(f'select -ne "{name}";', name,
                                                     self._spilled[name], None)
                block._problem = self._problem
        return block

    def has_node(self, name: str) -> bool:
        """Whether a node of that name was created (spilled ones included)."""
        return name in self._dag or name in self._dg or name in self._spilled

    def spill(self, blocks: Sequence[NodeBlock]) -> None:
        """Write finished DAG leaf blocks (mesh shapes: nothing is parented under them) out
        of memory now; they land in the .ma after the other DAG nodes, whose parents they
        name. Their tables are formatted and the block, with its arrays, is let go. Attributes set on such a node later (``node(name)``) go in
        a ``select -ne "name";`` block right after the spilled ones. Without a
        ``spill_dir`` this does nothing: the blocks are written with the others."""
        if self._spill_dir is None or not blocks:
            return
        if self._spill is None:
            self._spill = tempfile.TemporaryFile(  # noqa: SIM115 - kept until write()
                "w+", encoding="utf-8", newline="\n", dir=self._spill_dir)
        for b in blocks:
            if self._dag.get(b.name) is not b:
                raise ValueError(f"only DAG blocks of this writer can be spilled ({b.name!r})")
        format_together([t for b in blocks for t in b.tables()])
        _write_joined(self._spill, blocks)
        for b in blocks:
            del self._dag[b.name]
            self._spilled[b.name] = b.type
            b.lines = []

    def select_default(self, default_node: str) -> NodeBlock:
        """``select -ne :node;`` to set attributes on a node every scene has."""
        if not default_node.startswith(":"):
            default_node = ":" + default_node
        mel.check_name(default_node)
        if default_node not in self._defaults:
            self._defaults[default_node] = NodeBlock(f"select -ne {default_node};", default_node,
                                                     "", None)
            self._defaults[default_node]._problem = self._problem
        return self._defaults[default_node]

    def script_node(self, name: str, before: str, script_type: int) -> None:
        """A script node. Only sceneconv's own fixed bodies go here (never input text)."""
        block = NodeBlock(f'createNode script -n "{mel.check_name(name)}";', name, "script", None)
        block.set_string(".b", before)
        block.set(".st", script_type)
        self._scripts.append(block)

    def connect(self, src: str, dst: str, next_available: bool = False) -> None:
        """``connectAttr "src" "dst" [-na];`` (once per pair; plugs checked)."""
        key = (src, dst)
        if key in self._connected:
            return
        self._connected.add(key)
        na = " -na" if next_available else ""
        self._connections.append(
            f'connectAttr "{mel.check_plug(src)}" "{mel.check_plug(dst)}"{na};')

    def connect_each(self, sources: Sequence[str], destinations: Sequence[str]) -> None:
        """``connect(sources[i], destinations[i])`` for every i, in order."""
        if len(sources) != len(destinations):
            raise ValueError("connect_each needs one destination per source")
        for src, dst in zip(sources, destinations):
            self.connect(src, dst)

    def relationship(self, kind: str, node: str, *plugs: str) -> None:
        """``relationship "link" "node" "plug"...;`` (light linking)."""
        if kind not in ("link", "shadowLink", "ignore", "shadowIgnore"):
            raise ValueError(f"unknown relationship {kind!r}")
        args = " ".join(f'"{mel.check_plug(p)}"' for p in plugs)
        self._relationships.append(f'relationship "{kind}" "{mel.check_name(node)}" {args};')

    # -- output ----------------------------------------------------------------------
    def _dag_order(self) -> list[NodeBlock]:
        children: dict[str | None, list[NodeBlock]] = {}
        for block in self._dag.values():
            parent = block.parent if block.parent in self._dag else None
            if block.parent is not None and block.parent not in self._dag:
                if block.parent in self._spilled:
                    raise ValueError(f"node {block.name!r} is parented under the spilled"
                                     f" node {block.parent!r}")
                raise ValueError(f"node {block.name!r} has unknown parent {block.parent!r}")
            children.setdefault(parent, []).append(block)
        out: list[NodeBlock] = []
        stack = list(reversed(children.get(None, [])))
        while stack:
            block = stack.pop()
            out.append(block)
            stack.extend(reversed(children.get(block.name, [])))
        if len(out) != len(self._dag):
            raise ValueError("cycle in the DAG parenting")
        return out

    def write(self, out: TextIO) -> None:
        """Write the whole .ma text to ``out``, in Maya's section order.

        Blocks are formatted and written a chunk at a time and let go once written, so
        the text of the whole file never exists at once (only about
        :data:`WRITE_CHUNK_VALUES` numbers of it). A writer writes once."""
        ma = self.name if self.name.lower().endswith(".ma") else self.name + ".ma"
        head = [f"//Maya ASCII {MAYA_VERSION} scene", f"//Name: {ma}", "//Codeset: UTF-8"]
        head += [f"requires {mel.quote(k)} {mel.quote(v)};" if k != "maya"
                 else f"requires maya {mel.quote(v)};" for k, v in self._requires.items()]
        u = self._units
        head.append(f"currentUnit -l {u['l']} -a {u['a']} -t {u['t']};")
        head += [f"fileInfo {mel.quote(k)} {mel.quote(v)};" for k, v in self._file_info.items()]
        out.write("\n".join(head) + "\n")
        dag = self._dag_order()
        blocks: list[NodeBlock | None] = [*dag, *self._late.values(), *self._dg.values(),
                                          *self._defaults.values(), *self._scripts]
        self._dag, self._dg, self._defaults, self._scripts = {}, {}, {}, []
        self._late = {}
        self._write_blocks(out, blocks, 0, len(dag))
        if self._spill is not None:
            # The spilled shapes: after every DAG node still in memory (their parents).
            self._spill.seek(0)
            shutil.copyfileobj(self._spill, out, 1 << 20)
            self._spill.close()
            self._spill = None
        self._write_blocks(out, blocks, len(dag), len(blocks))
        for line in (*self._connections, *self._relationships, f"// End of {ma}"):
            out.write(line + "\n")

    def _write_blocks(self, out: TextIO, blocks: list[NodeBlock | None], start: int,
                      stop_at: int) -> None:
        """Write ``blocks[start:stop_at]`` a chunk of about :data:`WRITE_CHUNK_VALUES`
        numbers at a time, letting each block go once written."""
        while start < stop_at:
            stop, size = start, 0
            while stop < stop_at and (stop == start or size < WRITE_CHUNK_VALUES):
                size += sum(t.values.size for t in blocks[stop].tables())  # type: ignore[union-attr]
                stop += 1
            chunk: list[NodeBlock] = blocks[start:stop]  # type: ignore[assignment]
            format_together([t for b in chunk for t in b.tables()])
            _write_joined(out, chunk)
            blocks[start:stop] = [None] * (stop - start)  # let go
            start = stop

    def render(self) -> str:
        """The whole .ma text, in Maya's section order (:meth:`write` to a string)."""
        buffer = io.StringIO()
        self.write(buffer)
        return buffer.getvalue()

