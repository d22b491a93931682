"""Ordered Maya ASCII writer and the atomic file write.

Plugins never produce text themselves: they call :class:`MaWriter` methods with names,
attribute paths and values. The writer validates names and paths, quotes strings
(:mod:`sceneconv.core.mel`), and renders the sections in the order Maya requires:
header, requires, currentUnit, fileInfo, nodes (every DAG parent before its children),
default-node ``select -ne`` blocks, script nodes, connections, footer. Rendering is
deterministic: the same calls give byte-identical files.
"""

from __future__ import annotations

import functools
import io
import math
import os
import re
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TextIO, TypeVar

import numpy as np

from sceneconv.core import forking, mel, tuning
from sceneconv.core.report import ProblemSink, coded
from sceneconv.core.temporary import make_temporary

MAYA_VERSION = "2018"
_DATA_BODY = re.compile(r"[0-9A-Za-z_ \t\n.+\-]*\Z")
Value = float | int | bool | str
T = TypeVar("T")


def _values(values: Iterable[Value]) -> str:
    out = []
    for v in values:
        if isinstance(v, bool):
            out.append(mel.boolean(v))
        elif isinstance(v, (int, float, np.integer, np.floating)):
            out.append(mel.number(float(v)))
        else:
            raise TypeError(f"use set_string for text values, got {v!r}")
    return " ".join(out)


#: The value types :func:`_plain_numbers` formats in one call (no bool: it is written yes/no).
_PLAIN = frozenset((float, int, np.float64))
#: Below this many values, Python's own min/max/sum check them faster than numpy.
_NUMPY_CHECK_MIN = 64


def _plain_numbers(values: Sequence[Value]) -> str | None:
    """``_values(values)``, formatted in one call, when every value is a float or an int,
    finite and below 1e10 in magnitude: there ``%.10g`` of ``v + 0.0`` is what
    :func:`mel.number` writes (integers plain, -0 as 0). None otherwise (booleans, text,
    NaN, big values): the caller formats value by value, as before."""
    if not set(map(type, values)) <= _PLAIN:
        return None
    if len(values) >= _NUMPY_CHECK_MIN:
        arr = np.array(values, dtype=np.float64)
        if not (np.isfinite(arr).all() and np.abs(arr).max() < 1e10):
            return None
        return mel.numbers(arr)
    # A NaN or infinity makes the sum non-finite; so may finite values, which then take
    # the slow path (the same text).
    try:
        if not (math.isfinite(sum(values)) and -1e10 < min(values) and max(values) < 1e10):
            return None
    except OverflowError:  # (an int too big for a float)
        return None
    return ("%.10g " * len(values) % tuple([v + 0.0 for v in values]))[:-1]


@functools.lru_cache(maxsize=256)  # "double3", "float3", ... on every node
def _typed(type_name: str) -> str:
    return f" -type {mel.quote(type_name)}"


def _constant_line(attr: str, values: tuple[int | bool, ...], type: str | None) -> str:
    """``setAttr "attr" [-type "t"] values;`` for integer and boolean values, cached. The
    values' types are part of the cache key: ``True == 1``, but one is written ``yes``."""
    return _constant_text(attr, tuple((v, v.__class__) for v in values), type)


@functools.lru_cache(maxsize=1024)
def _constant_text(attr: str, typed_values: tuple[tuple[int | bool, type], ...],
                   type: str | None) -> str:
    typed = _typed(type) if type else ""
    return f'\tsetAttr "{mel.check_attr(attr)}"{typed} {_values(v for v, _ in typed_values)};'


@functools.lru_cache(maxsize=4096)
def _one_constant(attr: str, value: int | bool, cls: type, type: str | None) -> str:
    """:func:`_constant_line` of one value, keyed without building tuples (the commonest
    ``set`` of all); ``cls`` keeps ``True`` and ``1`` apart."""
    return _constant_line(attr, (value,), type)


@functools.lru_cache(maxsize=256)
def _check_type(node_type: str) -> str:
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", node_type):
        raise ValueError(f"illegal node type {node_type!r}")
    return node_type


def _column_texts(table: np.ndarray, integer: bool) -> tuple[list[np.ndarray | None], list]:
    """The values of an (N, width) table, row by row, for one ``%`` call: a float column
    of small whole numbers (animation keys' frames) as their looked-up texts (``str(k)``,
    what ``%.10g`` writes for them), the others as numbers. Per column, the texts or
    None (a column formatted by ``%``)."""
    if integer:
        return [None] * table.shape[1], table.astype(np.int64).ravel().tolist()
    flat = table.astype(np.float64) + 0.0  # -0.0 -> 0.0
    texts: list[np.ndarray | None] = []
    for c in range(flat.shape[1]):
        col = flat[:, c]
        found = None
        if len(col) >= 64 and (col == np.rint(col)).all() and np.abs(col).max() < 1 << 15:
            found = mel.integer_cells(col.astype(np.int64))
        texts.append(None if found is None else found.texts[found.index])
    if all(t is None for t in texts):
        return texts, flat.ravel().tolist()
    out = np.empty(flat.shape, dtype=object)
    for c, t in enumerate(texts):
        out[:, c] = flat[:, c].tolist() if t is None else t
    return texts, out.ravel().tolist()


class NodeBlock:
    """The ``createNode`` (or ``select -ne``) statement of one node and its attribute lines.

    Made by :meth:`MaWriter.create_node` / :meth:`MaWriter.select_default`; its methods
    add ``setAttr`` / ``addAttr`` lines, checked and quoted, and return the block (so
    calls chain). ``name`` is the node's Maya name.
    """

    #: Where a non-finite value is reported before it is written as 0 (set by MaWriter);
    #: None: it raises, as a .ma cannot hold NaN or infinity.
    _problem: ProblemSink | None = None

    def __init__(self, head: str, name: str, node_type: str, parent: str | None) -> None:
        self.head = head
        self.name = name
        self.type = node_type
        self.parent = parent
        self.lines: list[str | _Table] = []

    def set(self, attr: str, *values: Value, type: str | None = None,
            size: int | None = None, keyable: bool | None = None) -> NodeBlock:
        """``setAttr [-k on|off] [-s N] "attr" [-type "t"] values;``"""
        if keyable is None and size is None and len(values) == 1:
            # The commonest call of all (one integer or boolean): one dict look-up.
            v = values[0]
            cls = v.__class__
            if cls is int or cls is bool:
                self.lines.append(_one_constant(attr, v, cls, type))
                return self
        if keyable is None and size is None and values and all(
                v.__class__ is int or v.__class__ is bool for v in values):
            # The same few constant lines (".tan" 2, ".wgt" no, ".v" ...) on thousands of
            # nodes: formatted once.
            self.lines.append(_constant_line(attr, values, type))
            return self
        flags = ""
        if keyable is not None:
            flags += f" -k {'on' if keyable else 'off'}"
        if size is not None:
            flags += f" -s {int(size)}"
        typed = _typed(type) if type else ""
        if not values:
            self.lines.append(f'\tsetAttr{flags} "{mel.check_attr(attr)}"{typed};')
            return self
        text = _plain_numbers(values)
        if text is not None:
            self.lines.append(f'\tsetAttr{flags} "{mel.check_attr(attr)}"{typed} {text};')
            return self
        try:
            text = _values(values)
        except mel.NonFiniteError:
            if self._problem is None:
                raise
            self._problem(coded(f"{self.name}{attr}: NaN or infinite value written as 0",
                                "output.non-finite"), None)
            text = _values(tuple(0.0 if isinstance(v, (float, np.floating)) and not math.isfinite(v)
                                 else v for v in values))
        self.lines.append(f'\tsetAttr{flags} "{mel.check_attr(attr)}"{typed} {text};')
        return self

    @staticmethod
    def set_each(blocks: Sequence[NodeBlock], attr: str, values: np.ndarray,
                 type: str | None = None) -> None:
        """``blocks[i].set(attr, *values[i], type=type)`` for every i, formatted in one call
        (the same text; thousands of transforms' ``.t``/``.r``/``.s`` in a big scene)."""
        arr = np.asarray(values, dtype=np.float64)
        if not np.isfinite(arr).all():  # the per-block path reports and repairs them
            for block, row in zip(blocks, arr.tolist()):
                block.set(attr, *row, type=type)
            return
        head = f'\tsetAttr "{mel.check_attr(attr)}"{_typed(type) if type else ""} '
        for block, text in zip(blocks, mel.number_rows(arr)):
            block.lines.append(f"{head}{text};")

    @staticmethod
    def set_array_each(blocks: Sequence[NodeBlock], attr: str, tables: Sequence[np.ndarray],
                       integer: bool = False) -> None:
        """``blocks[i].set_array(attr, tables[i], integer=integer)`` for every i, the small
        tables formatted together now, in one call per row width (thousands of animation
        curves' keys): the same text. Big tables, and every table when one holds NaN or
        infinity (reported as usual), take the ``set_array`` path."""
        base = mel.check_attr(attr)
        small: dict[int, list[tuple[NodeBlock, np.ndarray]]] = {}
        for block, table in zip(blocks, tables):
            arr = np.asarray(table)
            n = len(arr)
            if not n:
                continue
            if arr.size > tuning.BATCH_FORMAT_MAX_VALUES or arr.ndim != 2:
                block.set_array(attr, arr, integer=integer)
                continue
            small.setdefault(arr.shape[1], []).append((block, arr))
        cell = "%d" if integer else "%.10g"
        for width, group in small.items():
            stacked = np.concatenate([arr for _, arr in group])
            if not integer and not np.isfinite(stacked).all():
                for block, arr in group:
                    block.set_array(attr, arr, integer=integer)
                continue
            # One format string for every line of the group (each whole line's pattern
            # made once per key count), filled in one call and cut at the \x00s.
            cells, values = _column_texts(stacked, integer)
            row = " ".join(cell if c is None else "%s" for c in cells)
            patterns: dict[int, str] = {}
            for _, arr in group:
                n = len(arr)
                if n not in patterns:
                    patterns[n] = (f'\tsetAttr -s {n} "{base}[0:{n - 1}]"\n\t\t'
                                   + "\n\t\t".join([row] * n) + ";")
            text = "\x00".join([patterns[len(arr)] for _, arr in group]) % tuple(values)
            for (block, _), line in zip(group, text.split("\x00")):
                block.lines.append(line)

    def set_string(self, attr: str, text: str) -> NodeBlock:
        """``setAttr "attr" -type "string" "text";`` with ``text`` quoted for MEL."""
        self.lines.append(f'\tsetAttr "{mel.check_attr(attr)}" -type "string" {mel.quote(text)};')
        return self

    def set_array(self, attr: str, values: np.ndarray, type: str | None = None,
                  integer: bool = False, start: int = 0) -> NodeBlock:
        """A multi attribute from an (N, width) array: ``setAttr -s N ".attr[0:N-1]" ...``.

        One element per line, as Maya breaks long lines.
        """
        arr = np.asarray(values)
        n = arr.shape[0]
        if n == 0:
            return self
        if arr.dtype.kind == "f" and not np.isfinite(arr).all():
            if self._problem is None:  # raise here, not when the text is formatted
                raise mel.NonFiniteError()
            bad = int((~np.isfinite(arr)).sum())
            self._problem(coded(f"{self.name}{attr}: {bad} NaN or infinite value(s) written as 0",
                                "output.non-finite"), None)
            arr = np.where(np.isfinite(arr), arr, 0.0)
        typed = f' -type "{type}"' if type else ""
        base = mel.check_attr(attr)
        self.lines.append(_Table(f'\tsetAttr -s {n} "{base}[{start}:{start + n - 1}]"{typed}\n\t\t',
                                 arr, integer))
        return self

    def set_data(self, attr: str, type: str, body: str, size: int | None = None,
                 capacity: int | None = None) -> NodeBlock:
        """A typed data value whose syntax is numbers and bare words (``polyFaces``,
        ``dataPolyComponent``...). The body may contain no quotes or semicolons."""
        if not _DATA_BODY.match(body):
            raise ValueError(f"unsafe characters in {type} data for {attr}")
        flags = (f" -s {int(size)}" if size is not None else "") + (
            f" -ch {int(capacity)}" if capacity is not None else "")
        self.lines.append(f'\tsetAttr{flags} "{mel.check_attr(attr)}" -type "{type}" {body};')
        return self

    def set_component_list(self, attr: str, components: Sequence[str]) -> NodeBlock:
        """A ``componentList`` value: ``f[0:9]``-style component strings."""
        for c in components:
            if not re.fullmatch(r"[a-z]+\[\d+(:\d+)?\]|[a-z]+\[\*\]", c):
                raise ValueError(f"illegal component {c!r}")
        items = " ".join(f'"{c}"' for c in components)
        self.lines.append(
            f'\tsetAttr "{mel.check_attr(attr)}" -type "componentList" {len(components)} {items};')
        return self

    def add_string_attr(self, long_name: str, short_name: str) -> NodeBlock:
        """A user string attribute (``addAttr -ci true -sn .. -ln .. -dt "string"``)."""
        mel.check_attr(long_name)
        mel.check_attr(short_name)
        self.lines.append(f'\taddAttr -ci true -sn "{short_name}" -ln "{long_name}" -dt "string";')
        return self

    def add_attr(self, long_name: str, short_name: str, attr_type: str,
                 minimum: float | None = None, maximum: float | None = None,
                 default: float | None = None, keyable: bool = False) -> NodeBlock:
        """A user numeric attribute of type ``attr_type`` (``double``, ``bool``...)."""
        mel.check_attr(long_name)
        mel.check_attr(short_name)
        if not re.fullmatch(r"[A-Za-z0-9]+", attr_type):
            raise ValueError(f"illegal attribute type {attr_type!r}")
        extra = "".join(
            f" -{flag} {mel.number(v)}" for flag, v in (("dv", default), ("min", minimum),
                                                       ("max", maximum)) if v is not None)
        k = " -k true" if keyable else ""
        self.lines.append(
            f'\taddAttr -ci true{k} -sn "{short_name}" -ln "{long_name}"{extra} -at "{attr_type}";')
        return self

    def _report(self, message: str) -> None:
        """A problem met filling this block's lines in a helper process (where a detached
        copy collected it): reported now, as if met here."""
        if self._problem is None:
            raise mel.NonFiniteError(message)
        self._problem(message, None)

    def tables(self) -> list[_Table]:
        return [line for line in self.lines if type(line) is _Table]

    def render(self) -> str:
        return "\n".join([self.head, *map(str, self.lines)])


class _Table:
    """A ``set_array`` line whose numbers are formatted later, all together, so that the
    bulk of the formatting can be shared with a second process (:func:`_format_tables`)."""

    __slots__ = ("head", "values", "integer", "text")

    def __init__(self, head: str, values: np.ndarray, integer: bool) -> None:
        self.head = head
        self.values = values
        self.integer = integer
        self.text: str | None = None

    def __str__(self) -> str:
        if self.text is None:
            self.text = mel.table(self.values, integer=self.integer)
        return f"{self.head}{self.text};"


def _format_tables(tables: list[_Table], parallel: bool) -> None:
    """Format every table; with ``parallel``, a forked child formats about half the rows.

    The work is cut into row ranges (a single mesh's normals can be most of a file) that
    parent and child take from opposite ends (:func:`forking.map_shared`: the text is the
    same either way).
    """
    _format_small(tables)
    tables = [t for t in tables if t.text is None]
    if not parallel or sum(t.values.size for t in tables) < tuning.SHARED_FORMAT_MIN_VALUES:
        return  # (map_shared also formats alone where no helper can be forked)
    pieces: list[tuple[_Table, int, int]] = []
    for t in tables:
        n = len(t.values)
        step = max(1, tuning.SHARED_FORMAT_PIECE_VALUES // max(1, t.values.size // max(n, 1)))
        pieces += [(t, a, min(a + step, n)) for a in range(0, n, step)]
    texts: dict[int, list[str]] = {}

    def fmt(piece: tuple[_Table, int, int]) -> str:
        t, a, b = piece
        return mel.table(t.values[a:b], integer=t.integer)

    # Plain arrays, little else touched: the child's share can be closer to half.
    done = forking.map_shared(fmt, pieces)
    for (t, _, _), text in zip(pieces, done):
        texts.setdefault(id(t), []).append(text)
    for t in tables:
        t.text = "\n\t\t".join(texts[id(t)])


def _format_small(tables: list[_Table]) -> None:
    """Format the small tables (animation keys, small meshes) together: those of one kind
    and width are stacked into one array, formatted in one call and cut back into their
    rows (one call per table cost more than the formatting itself in a scene of
    thousands of objects). Each row's text depends only on its own values: the same text.
    Float tables whose first values are few-decimal numbers (normals, UVs) are stacked
    apart from the others (points): one point among them would make the whole stack lose
    the look-up table that formats such numbers several times faster
    (:func:`mel.looks_decimal`)."""
    groups: dict[tuple[bool, int, bool], list[_Table]] = {}
    for t in tables:
        n = len(t.values)
        if t.text is None and n and t.values.size <= tuning.BATCH_FORMAT_MAX_VALUES:
            decimal = not t.integer and mel.looks_decimal(t.values)
            groups.setdefault((t.integer, t.values.size // n, decimal), []).append(t)
    for (integer, width, _), group in groups.items():
        if len(group) < 2:
            continue
        rows = mel.table(np.concatenate([t.values.reshape(len(t.values), width) for t in group]),
                         integer=integer).split("\n\t\t")
        at = 0
        for t in group:
            n = len(t.values)
            t.text = "\n\t\t".join(rows[at:at + n])
            at += n


_FILL_CHUNKS = 64


class MaWriter:
    """Collects MA fragments from plugins and renders them in Maya's section order."""

    def __init__(self, name: str, application: str = "sceneconv",
                 problem: ProblemSink | None = None, parallel: bool = False,
                 spill_dir: str | Path | None = None) -> None:
        """``problem``: report (and write 0 for) a NaN or infinite attribute value, the
        last line of defence against a plugin passing one through; without it they raise.
        ``parallel``: big outputs may share their formatting with a forked process.
        ``spill_dir``: where :meth:`spill` keeps finished blocks (an anonymous temporary
        file, gone with the process however it ends); None: they stay in memory."""
        self._problem = problem
        self._spill_dir = spill_dir
        self._spill: TextIO | None = None
        self._spilled: dict[str, str] = {}  # name -> node type, of blocks written already
        self._late: dict[str, NodeBlock] = {}  # attributes set on spilled nodes later
        self.parallel = parallel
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
        name. Their tables are formatted (on two cores when it pays) and the block, with
        its arrays, is let go. Attributes set on such a node later (``node(name)``) go in
        a ``select -ne "name";`` block right after the spilled ones. Without a
        ``spill_dir`` this does nothing: the blocks are written with the others."""
        if self._spill_dir is None or not blocks:
            return
        if self._spill is None:
            import tempfile  # (only a big file spills: a small one's start imports none of it)

            self._spill = tempfile.TemporaryFile(  # noqa: SIM115 - kept until write()
                "w+", encoding="utf-8", newline="\n", dir=self._spill_dir)
        for b in blocks:
            if self._dag.get(b.name) is not b:
                raise ValueError(f"only DAG blocks of this writer can be spilled ({b.name!r})")
        _format_tables([t for b in blocks for t in b.tables()], self.parallel)
        self._spill.write("".join(b.render() + "\n" for b in blocks))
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

    def fill_each(self, blocks: Sequence[NodeBlock], fill: Callable[[NodeBlock, T], None],
                  items: Sequence[T], work: int = 0) -> None:
        """``fill(blocks[i], items[i])`` for every i: add each block's attribute lines.

        For the bulk of a big scene (thousands of mesh shapes): ``fill`` must be pure, its
        lines depending only on its arguments, touching only the block it is given (no
        other block, no writer or context call; NaN values it writes are reported as
        usual). Then, when ``work`` (the caller's estimate of the total cost; the geometry
        plugin passes the face count) reaches ``tuning.SHARED_FILL_MIN_WORK`` and the
        writer may use a second core, part of the blocks are filled in a helper process
        on detached copies whose lines and problems are brought back here. The text and
        the problems are the same either way.
        """
        if len(blocks) != len(items):
            raise ValueError("fill_each needs one item per block")
        if not (self.parallel and work >= tuning.SHARED_FILL_MIN_WORK and len(blocks) > 1
                and forking.available()):
            for block, item in zip(blocks, items):
                fill(block, item)
            return

        Filled = list[tuple[list[str | _Table], list[str]]]

        def detached(chunk: list[tuple[NodeBlock, T]]) -> Filled:
            out: Filled = []
            for block, item in chunk:
                problems: list[str] = []
                copy = NodeBlock(block.head, block.name, block.type, block.parent)
                copy._problem = lambda message, at=None, _p=problems: _p.append(message)
                fill(copy, item)
                out.append((copy.lines, problems))
            return out

        def formatted(filled: Filled) -> Filled:
            # Formatted on both sides, the chunk's small tables together (_format_small).
            _format_small([line for lines, _ in filled for line in lines
                           if type(line) is _Table])
            return [([str(line) for line in lines], problems) for lines, problems in filled]

        # Chunks of a few blocks, not single blocks: a scene of thousands of small meshes
        # then formats a chunk's tables in a few calls rather than one call per table.
        # Never fewer than _FILL_CHUNKS chunks, so the two cores still share few big ones.
        pairs = list(zip(blocks, items))
        step = max(1, min(tuning.FILL_CHUNK_BLOCKS, len(pairs) // _FILL_CHUNKS))
        chunks = [pairs[i:i + step] for i in range(0, len(pairs), step)]
        done = forking.map_shared(detached, chunks, finish=formatted)
        for block, (lines, problems) in zip(blocks, (r for chunk in done for r in chunk)):
            block.lines.extend(lines)
            for message in problems:
                block._report(message)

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
        ``tuning.WRITE_CHUNK_VALUES`` numbers of it). A writer writes once."""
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
            import shutil

            self._spill.seek(0)
            shutil.copyfileobj(self._spill, out, 1 << 20)
            self._spill.close()
            self._spill = None
        self._write_blocks(out, blocks, len(dag), len(blocks))
        for line in (*self._connections, *self._relationships, f"// End of {ma}"):
            out.write(line + "\n")

    def _write_blocks(self, out: TextIO, blocks: list[NodeBlock | None], start: int,
                      stop_at: int) -> None:
        """Write ``blocks[start:stop_at]`` a chunk of about ``tuning.WRITE_CHUNK_VALUES``
        numbers at a time, letting each block go once written."""
        while start < stop_at:
            stop, size = start, 0
            while stop < stop_at and (stop == start or size < tuning.WRITE_CHUNK_VALUES):
                size += sum(t.values.size for t in blocks[stop].tables())  # type: ignore[union-attr]
                stop += 1
            chunk: list[NodeBlock] = blocks[start:stop]  # type: ignore[assignment]
            _format_tables([t for b in chunk for t in b.tables()], self.parallel)
            out.write("".join(b.render() + "\n" for b in chunk))
            blocks[start:stop] = [None] * (stop - start)  # let go
            start = stop

    def render(self) -> str:
        """The whole .ma text, in Maya's section order (:meth:`write` to a string)."""
        buffer = io.StringIO()
        self.write(buffer)
        return buffer.getvalue()


def write_atomic(path: str | Path, text: str | Callable[[TextIO], None],
                 verify: Callable[[Path], None] | None = None) -> None:
    """Write ``text`` (a string, or a function writing to a text stream, e.g.
    :meth:`MaWriter.write`) to ``path`` so that a failure never leaves a partial or
    clobbered file.

    ``verify``, when given, is called with the finished temporary file before it replaces
    the target; if it raises, the target is left as it was (``convert --check``).

    The text goes to a temporary file in the same directory, is flushed to disk, and
    replaces the target in one ``os.replace``. The temporary file's name carries this
    process's id; one left behind by a process that was killed (SIGKILL leaves nothing
    else: the spill files are anonymous) is removed by the next run that writes into the
    folder (a process looks again at a folder it wrote into only after
    ``tuning.STALE_SCAN_SECONDS``: see :func:`_clean_folder`).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    _clean_folder(target.parent)
    fd, tmp = make_temporary(target.parent, f".{target.name}.{os.getpid()}.", ".tmp")
    try:
        # make_temporary makes the file private (0600); give it the mode a plain open() would
        # (the existing file's mode, else 0666 minus the umask).
        try:
            mode = target.stat().st_mode & 0o777
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            if isinstance(text, str):
                f.write(text)
            else:
                text(f)
            f.flush()
            os.fsync(f.fileno())
        if verify is not None:
            verify(Path(tmp))
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


#: ``.<output name>.<pid>.<random>.tmp``: write_atomic's temporary files.
_TEMPORARY = re.compile(r"\..+\.(\d+)\.[A-Za-z0-9_]{6,}\.tmp")


#: Folder -> when this process last removed stale temporaries there (time.monotonic()).
_SCANNED: dict[str, float] = {}


def _clean_folder(folder: Path) -> None:
    """:func:`remove_stale_temporaries` for a write into ``folder``: at its first write
    there, and again once ``tuning.STALE_SCAN_SECONDS`` have passed. Why not at every
    write: the scan reads the whole folder, so a batch writing N files into one folder
    would read it N times (N² entries: 5.7 ms a file at 5 000 files); a killed run's file
    is still removed by the next run, which is what the scan is for."""
    key = os.path.abspath(folder)
    now = time.monotonic()
    last = _SCANNED.get(key)
    if last is not None and now - last < tuning.STALE_SCAN_SECONDS:
        return
    _SCANNED[key] = now
    remove_stale_temporaries(folder)


def remove_stale_temporaries(folder: Path) -> list[Path]:
    """Remove the temporary files of writes whose process no longer runs; returns them."""
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMPORARY.fullmatch(entry.name)
        if m is None or _alive(int(m.group(1))):
            continue
        try:
            os.unlink(entry.path)
            removed.append(Path(entry.path))
        except OSError:  # gone meanwhile, or not ours to remove
            pass
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # another user's process, or nothing we can tell: keep its file
    return True
