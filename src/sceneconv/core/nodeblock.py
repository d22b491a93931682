"""One node's statement in a .ma: ``createNode`` (or ``select -ne``) and its attribute
lines, each checked and quoted (:mod:`sceneconv.core.mel`) as it is added."""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Iterable, Sequence
from typing import TextIO

import numpy as np

from sceneconv.core import mel
from sceneconv.core.report import ProblemSink, coded
from sceneconv.core.tables import BATCH_FORMAT_MAX_VALUES, Table, column_texts

_DATA_BODY = re.compile(r"[0-9A-Za-z_ \t\n.+\-]*\Z")

#: ``write_to`` formats a table this many rows at a time: a formatting's working copies
#: (the values, their look-up indices, the list of their texts) are then those of a piece,
#: not of a huge mesh's 1.6 million normal values (~100 MB beside the mesh at its peak).
WRITE_PIECE_ROWS = 65536
Value = float | int | bool | str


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
        self.lines: list[str | Table] = []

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
            if arr.size > BATCH_FORMAT_MAX_VALUES or arr.ndim != 2:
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
            cells, values = column_texts(stacked, integer)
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
        self.lines.append(Table(f'\tsetAttr -s {n} "{base}[{start}:{start + n - 1}]"{typed}\n\t\t',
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


    def tables(self) -> list[Table]:
        return [line for line in self.lines if type(line) is Table]

    def render(self) -> str:
        return "\n".join([self.head, *map(str, self.lines)])

    def write_to(self, out: TextIO) -> None:
        """``out.write(self.render() + "\n")``, a line at a time, each table's numbers
        formatted as they are written (:data:`WRITE_PIECE_ROWS` rows at a time) and not
        kept: the text of a block of millions of numbers (one huge mesh) then never exists
        whole, nor twice. Each row's text depends only on its own values: the same text."""
        out.write(self.head)
        for line in self.lines:
            out.write("\n")
            if type(line) is Table:
                out.write(line.head)
                if line.text is not None:
                    out.write(line.text)
                else:
                    values = line.values
                    for start in range(0, len(values), WRITE_PIECE_ROWS):
                        if start:
                            out.write(mel.ROW_SEP)
                        out.write(mel.table(values[start:start + WRITE_PIECE_ROWS],
                                            integer=line.integer))
                out.write(";")
            else:
                out.write(str(line))
        out.write("\n")

