"""The parsed form of ASE text: a tree of :class:`Block` (keyword, arguments, children).

Bulk lists (vertices, faces, UVs...: the keywords plugins declare with
:meth:`~sceneconv.core.dispatch.HandlerRegistry.bulk_list`) are *not* expanded into child
blocks: their body stays one string (``raw``) that :mod:`sceneconv.core.numeric` hands to
numpy.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator

from sceneconv.core.errors import AseSyntaxError

_ARG = re.compile(r'"([^"\n]*)"?|(\S+)')

#: How Microsoft's C runtime (3ds Max's, before Visual Studio 2015) prints NaN and
#: infinity with printf's %f: ``-1.#IND`` (the "indefinite" NaN of a 0/0), ``1.#QNAN``,
#: ``1.#SNAN``, ``1.#INF``, ``-1.#INF``, with the digits of the precision after some
#: (``-1.#IND00``). No float parser reads them, so they arrive here as unreadable words.
_MSVC_NON_FINITE = re.compile(r"[-+]?1\.#(IND|QNAN|SNAN|INF)0*", re.IGNORECASE)


def not_a_number(word: str) -> str:
    """"'WORD' is not a number", saying what a C-runtime spelling of NaN or infinity
    stands for: a user seeing ``-1.#IND`` is told the exporter wrote a NaN there."""
    m = _MSVC_NON_FINITE.fullmatch(word)
    if m is None:
        return f"{word[:40]!r} is not a number"
    what = "infinity" if m.group(1).upper() == "INF" else "NaN"
    if what == "infinity" and word.startswith("-"):
        what = "minus infinity"
    return f"{word!r} is {what} (as 3ds Max's C runtime prints it), not a usable number"


class Block:
    """One ``*KEYWORD args [{ ... }]`` statement.

    ``children`` is ``None`` for a statement without braces and a list otherwise;
    ``raw`` holds the unparsed body of a bulk list (its first line is ``raw_line``).
    ``line``/``col`` locate the keyword, ``path`` is the input file's path.

    Reading a block: ``child(kw)`` (the first child with that keyword, or None),
    ``iter(kw)`` / ``all(kw)`` (every one), and for the block's own arguments ``words()``,
    ``text()``, ``numbers(n)``, ``number()``, ``integer()``; the ``get_*(kw)`` forms read a
    child's arguments and return a default when the child is absent. Unreadable values
    raise :class:`~sceneconv.core.errors.AseSyntaxError` located at the block.
    """

    __slots__ = ("keyword", "args", "children", "raw", "raw_line", "line", "col", "path")

    def __init__(
        self,
        keyword: str,
        args: str,
        line: int,
        col: int,
        path: str,
        children: list[Block] | None = None,
        raw: str | None = None,
        raw_line: int = 0,
    ) -> None:
        self.keyword = keyword
        self.args = args
        self.line = line
        self.col = col
        self.path = path
        self.children = children
        self.raw = raw
        self.raw_line = raw_line

    def __repr__(self) -> str:
        n = len(self.children) if self.children is not None else "-"
        return f"Block({self.keyword!r}, {self.args!r}, line={self.line}, children={n})"

    # -- errors ---------------------------------------------------------------------------
    def error(self, message: str) -> AseSyntaxError:
        """An error located at this block, to raise: ``raise block.error("...")``."""
        return AseSyntaxError(message, self.path, self.line, self.col)

    # -- children -------------------------------------------------------------------------
    def iter(self, keyword: str) -> Iterator[Block]:
        """The children with this keyword, in file order."""
        for child in self.children or ():
            if child.keyword == keyword:
                yield child

    def child(self, keyword: str) -> Block | None:
        """The first child with this keyword, or None."""
        for child in self.children or ():
            if child.keyword == keyword:
                return child
        return None

    def all(self, keyword: str) -> list[Block]:
        """The children with this keyword, as a list."""
        return list(self.iter(keyword))

    # -- this block's own arguments -------------------------------------------------------
    def words(self) -> list[str]:
        """Arguments as tokens; a quoted string is one token without its quotes."""
        if '"' not in self.args:  # (the usual case: the regex's tokens are the split's)
            return self.args.split()
        # (findall gives "" for the group that did not match: a bare word fills w)
        return [w or q for q, w in _ARG.findall(self.args)]

    def text(self) -> str:
        """The string argument: the first quoted string, else the bare arguments."""
        args = self.args.strip()
        if args.startswith('"'):
            end = args.find('"', 1)
            return args[1:end] if end > 0 else args[1:]
        return args

    def numbers(self, count: int | None = None) -> list[float]:
        """The first ``count`` arguments (all without ``count``) as floats. A decimal comma
        (``1,5``) is read as a point; too few numbers or a word raise AseSyntaxError."""
        args = self.args
        if '"' not in args and "," not in args:  # the usual case, without the regex
            parts = args.split()
            if count is None or len(parts) >= count:
                try:
                    return [float(w) for w in parts[:count]]
                except ValueError:
                    pass  # the general path below names the bad word
        words = self.words()
        if count is not None and len(words) < count:
            raise self.error(f"*{self.keyword} needs {count} numbers, found {len(words)}")
        out = []
        for w in words[: count if count is not None else len(words)]:
            try:
                out.append(float(w.replace(",", ".")) if w.count(",") == 1 else float(w))
            except ValueError:
                raise self.error(f"*{self.keyword}: {not_a_number(w)}") from None
        return out

    def number(self) -> float:
        """The first argument as a float."""
        return self.numbers(1)[0]

    def integer(self) -> int:
        """The first argument as an integer (``3`` or ``3.0``; ``3.5`` raises)."""
        value = self.number()
        if not math.isfinite(value) or value != int(value):
            raise self.error(f"*{self.keyword}: expected an integer, found {self.args.strip()!r}")
        return int(value)

    # -- a child's arguments (the common case: ``block.get_int("SCENE_FRAMESPEED")``) ----
    def get_text(self, keyword: str, default: str | None = None) -> str | None:
        c = self.child(keyword)
        return c.text() if c is not None else default

    def get_number(self, keyword: str, default: float | None = None) -> float | None:
        c = self.child(keyword)
        return c.number() if c is not None else default

    def get_int(self, keyword: str, default: int | None = None) -> int | None:
        c = self.child(keyword)
        return c.integer() if c is not None else default

    def get_numbers(self, keyword: str, count: int) -> list[float] | None:
        """``child(keyword).numbers(count)``, or None when there is no such child."""
        c = self.child(keyword)
        return c.numbers(count) if c is not None else None
