"""Streaming ASE reader: text stream -> top-level :class:`Block` trees, one at a time.

Two stages, both linear in the input:

1. :func:`_segments` pulls text in chunks and cuts it where the brace depth returns to
   zero, so only one top-level block (plus a chunk) is ever held in memory.
2. :func:`parse_segment` turns one segment into blocks with a single compiled regex per
   statement and an explicit stack (no recursion: 100 000 nested braces cannot overflow
   anything; they hit :data:`MAX_DEPTH` and a clear error instead).

What the reader knows of the ASE vocabulary comes from the plugins, as a
:class:`Grammar`: which keywords are bulk lists (their body is kept as one string) and
which are objects (top level only, or inside a container such as ``*GROUP``).

Recoverable damage (a missing closing brace, a stray token) goes to ``problem``;
only what cannot be repaired raises :class:`~sceneconv.core.errors.AseSyntaxError`.

A :class:`ReadPosition` passed in is kept up to date with the bytes read (for a progress
bar); without one the reader does no such bookkeeping.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from sceneconv.core.blocks import Block
from sceneconv.core.errors import AseSyntaxError, NotAseError
from sceneconv.core.report import Located, Position, ProblemSink, coded
from sceneconv.core.source import HEADER, open_ase

MAX_DEPTH = 200
#: Characters pulled from the decoded stream at a time: big enough that the per-read
#: costs vanish, small enough that a top-level block plus one chunk is all that is held.
READ_CHUNK_CHARS = 1 << 22


@dataclass(frozen=True, slots=True)
class Grammar:
    """The keywords the reader treats specially, as the plugins declared them
    (:class:`~sceneconv.core.dispatch.HandlerRegistry`).

    ``bulk``: lists whose body holds only rows (no braces): kept unparsed in
    ``Block.raw`` for the numeric parses. ``objects``: blocks that live at top level or
    directly inside a ``containers`` block; meeting one deeper means the enclosing block
    lost its closing brace (MATERIAL_LIST, Blender exporters), which is repaired there.
    """

    bulk: frozenset[str] = frozenset()
    objects: frozenset[str] = frozenset()
    containers: frozenset[str] = frozenset()


# One statement, leading whitespace included, so each costs one regex call: a keyword
# with its same-line arguments (and the "{" that opens its block, if any), a brace, or
# stray text (reported and skipped).
_STATEMENT = re.compile(
    r"""
    \s*  # Unicode whitespace, like the \s the junk alternative stops at (\x1c, \xa0, \u2028):
          # with ASCII-only here such a character matched no alternative at all.
    (?:
      \*(?P<kw>[A-Za-z0-9_]+)
        (?P<args>(?:[ \t]*(?:"[^"\n]*"?|[^\s"{}*]+))*)
        (?P<brace>[ \t\r\n\f\v]*\{)?
    | (?P<open>\{)
    | (?P<close>\})
    | (?P<junk>"[^"\n]*"?|[^\s"{}*]+|\*)
    | (?P<end>\Z)
    )
    """,
    re.VERBOSE,
)


def _ignore(message: str, at: Located | None) -> None:
    pass


class ReadPosition:
    """How far a reader has got in its file: ``bytes``, the bytes of the file read to cut
    the blocks yielded so far (the file's size once the reader is exhausted)."""

    __slots__ = ("bytes",)

    def __init__(self) -> None:
        self.bytes = 0


def read_blocks(path: str | Path, problem: ProblemSink = _ignore,
                grammar: Grammar = Grammar(),
                position: ReadPosition | None = None,
                encoding: str | None = None) -> Iterator[Block]:
    """Yield the top-level blocks of the ASE file at ``path``, in file order (``encoding``:
    see :func:`~sceneconv.core.source.open_ase`)."""
    with open_ase(path, encoding, problem) as stream:
        yield from read_stream(stream, str(path), problem, grammar, position)


def read_stream(stream: TextIO, path: str, problem: ProblemSink = _ignore,
                grammar: Grammar = Grammar(),
                position: ReadPosition | None = None) -> Iterator[Block]:
    """Yield the top-level blocks of an open text stream (:func:`~sceneconv.core.source.open_ase`);
    ``position`` follows the bytes read from its byte buffer (a stream without one, such
    as a ``StringIO``, leaves it at 0)."""
    first = True
    for held, line in _segments(stream, position):
        # The segment's text is dropped as soon as it is parsed (nothing else refers to
        # it: the blocks' lists are copies), not kept while its blocks are handled: one
        # huge GEOMOBJECT's whole text less at the peak (72 MB for big_mesh).
        blocks = parse_segment(held.pop(), line, path, problem, grammar)
        for block in blocks:
            if first:
                first = False
                if block.keyword != HEADER[1:]:
                    raise NotAseError(
                        f"not a 3ds Max ASCII export: the file must start with {HEADER}",
                        path, block.line, block.col,
                    )
            yield block
    if first:
        raise NotAseError(f"not a 3ds Max ASCII export: no {HEADER} header", path, 1, 1)


def _specials(data: str, start: int, stop: int) -> Iterator[tuple[int, str]]:
    """Positions of braces outside quoted strings, in order, found with ``str.find``.

    Bulk data has no braces or quotes, so this visits only a handful of characters per
    block instead of every character (a regex scan here cost more than all the rest).
    A string runs to the next quote or the end of its line (ASE strings have no escapes).
    The next position of each character is kept in a local (-1: none left).
    """
    find = data.find
    o = find("{", start, stop)
    c = find("}", start, stop)
    q = find('"', start, stop)
    while o >= 0 or c >= 0:
        if q >= 0 and (o < 0 or q < o) and (c < 0 or q < c):
            close = find('"', q + 1, stop)
            eol = find("\n", q + 1, stop)
            end = min(p for p in (close, eol, stop) if p >= 0)
            after = end + 1
            if 0 <= o < after:
                o = find("{", after, stop)
            if 0 <= c < after:
                c = find("}", after, stop)
            q = find('"', after, stop)
            continue
        if o >= 0 and (c < 0 or o < c):
            yield o, "{"
            o = find("{", o + 1, stop)
        else:
            yield c, "}"
            c = find("}", c + 1, stop)


def _segments(stream: TextIO,
              position: ReadPosition | None = None) -> Iterator[tuple[list[str], int]]:
    """Cut the stream after each ``}`` that closes a top-level block: ([text], first line).

    The text comes in a one-item list that the caller empties: a generator suspended at
    ``yield`` keeps its locals alive, so a plain ``text`` here would hold every segment
    until the next one is cut.

    With ``position``: the byte buffer's offset is taken before and after each read (one
    ``tell`` a chunk, no more), and a segment's end is placed between the two in
    proportion to the chunk's characters it ends at, so that a progress bar moves block
    by block rather than a whole chunk (4 Mi characters) at a time."""
    tell = getattr(getattr(stream, "buffer", None), "tell", None) if position is not None else None
    before = after = tell() if tell else 0
    pieces: list[str] = []
    depth = 0
    line = 1
    carry = ""
    while True:
        chunk = stream.read(READ_CHUNK_CHARS)
        if tell:
            before, after = after, tell()
        eof = not chunk
        got = len(chunk)
        data = carry + chunk
        del chunk  # (data holds its text)
        # Scan only up to the last newline: a quoted string cannot then straddle two reads.
        cut = len(data) if eof else data.rfind("\n") + 1
        carry = data[cut:]
        start = 0
        # The segments this chunk ends, yielded once the chunk itself is let go: a huge
        # block's pieces, freed by its join, would otherwise stay below the chunk in the
        # allocator's heap while the block is parsed (~30 MB more at big_mesh's peak).
        done: list[tuple[list[str], int, int | None]] = []
        for pos, ch in _specials(data, 0, cut):
            if ch == "{":
                depth += 1
            else:
                depth -= 1
                if depth <= 0:
                    depth = 0
                    pieces.append(data[start : pos + 1])
                    held = ["".join(pieces)]
                    pieces = []
                    at = None
                    if tell:  # (the carry from the last read counts as read already)
                        ahead = max(pos + 1 - (len(data) - got), 0)
                        at = before + (after - before) * ahead // got if got else after
                    done.append((held, line, at))
                    line += held[0].count("\n")
                    start = pos + 1
        pieces.append(data[start:cut])
        del data
        for held, first, at in done:
            if at is not None:
                position.bytes = at  # type: ignore[union-attr]
            yield held, first
        if eof:
            break
    if tell:
        position.bytes = after  # type: ignore[union-attr]  # everything, at the end
    text = "".join(pieces)
    if text.strip():
        yield [text], line


def parse_segment(text: str, first_line: int, path: str, problem: ProblemSink,
                  grammar: Grammar = Grammar()) -> list[Block]:
    """Parse one piece of ASE text into its top-level blocks."""
    bulk, objects, containers = grammar.bulk, grammar.objects, grammar.containers
    top: list[Block] = []
    stack: list[Block] = []  # open blocks, innermost last
    siblings = top
    pos = 0
    end = len(text)
    line = first_line
    line_start = 0  # offset of the first character of the current line
    counted = 0  # newlines are counted up to here

    def locate(offset: int) -> tuple[int, int]:
        nonlocal line, line_start, counted
        n = text.count("\n", counted, offset)
        if n:
            line += n
            line_start = text.rfind("\n", counted, offset) + 1
        counted = offset
        return line, offset - line_start + 1

    def close_all_to(depth: int, why: str) -> None:
        nonlocal siblings
        while len(stack) > depth:
            blk = stack.pop()
            problem(coded(f"*{blk.keyword} opened at line {blk.line} is missing its closing brace"
                    f" ({why}); closed it", "syntax.unclosed-block"), blk)
        siblings = stack[-1].children if stack else top  # type: ignore[assignment]

    match = _STATEMENT.match
    next_close = -1  # offset of the first '}' at or after the last bulk list's body
    while True:
        m = match(text, pos)
        if m is None:  # cannot happen (every character is space, junk or a brace); never crash
            raise AseSyntaxError("unreadable text", path, *locate(pos))
        # (Groups by number: 1 kw, 2 args, 3 brace. A name costs a look-up per call, and
        # this runs for every statement of the file.)
        star = m.start(1) - 1
        if star >= 0:
            kw = m.group(1)
            if not kw.isupper():  # (nearly always upper case already: no copy then)
                kw = kw.upper()
            # locate(star), inlined: this runs for every statement of the file.
            n = text.count("\n", counted, star)
            if n:
                line += n
                line_start = text.rfind("\n", counted, star) + 1
            counted = star
            ln, col = line, star - line_start + 1
            if kw in objects and stack:
                # Objects live at top level or directly inside a container (*GROUP).
                depth = len(stack)
                while depth and stack[depth - 1].keyword not in containers:
                    depth -= 1
                if depth < len(stack):
                    close_all_to(depth, f"*{kw} at line {ln} starts a new object")
            block = Block(kw, m.group(2), ln, col, path)
            siblings.append(block)
            pos = m.end()
            if m.start(3) >= 0:
                if kw in bulk:
                    # The first '}' after pos, remembered: when lists keep losing their
                    # braces (100 000 "*MESH_VERTEX_LIST {"), every one would otherwise
                    # search the same far '}' again: quadratic time.
                    if next_close < pos:
                        found = text.find("}", pos)
                        next_close = found if found >= 0 else end
                    close = next_close
                    nested = text.find("{", pos, close)
                    resume = None
                    block.raw_line = locate(pos)[0]
                    if nested >= 0:
                        # Rows never hold braces: a '{' before the list's '}' opens the
                        # next block (*MESH_FACE_LIST {), so this list lost its closing
                        # brace. Close it where that block's statement starts, keeping
                        # the rows read so far, and parse on from there.
                        star = text.rfind("*", pos, nested)
                        close = resume = star if star >= 0 else nested
                        ln2 = locate(close)[0]
                        problem(coded(f"*{kw} opened at line {ln} is missing its closing brace"
                                f" (a block opens at line {ln2}); closed it",
                                "syntax.unclosed-block"), block)
                    elif close >= end:
                        problem(coded(f"*{kw} opened at line {ln} is missing its closing brace"
                                " (end of file); closed it", "syntax.unclosed-block"), block)
                        close = end
                    block.raw = text[pos:close]
                    block.children = []
                    pos = resume if resume is not None else min(close + 1, end)
                    continue
                if len(stack) >= MAX_DEPTH:
                    raise AseSyntaxError(
                        f"blocks nested deeper than {MAX_DEPTH} levels", path, *locate(pos - 1)
                    )
                block.children = []
                stack.append(block)
                siblings = block.children
            continue
        kind = m.lastgroup
        if kind == "end":
            break
        pos = m.start(kind)
        if kind == "open":
            ln, col = locate(pos)
            problem(coded("'{' without a keyword before it; kept its contents",
                          "syntax.brace-without-keyword"), Position(ln, col))
            if len(stack) >= MAX_DEPTH:
                raise AseSyntaxError(f"blocks nested deeper than {MAX_DEPTH} levels", path, ln, col)
            block = Block("", "", ln, col, path, children=[])
            siblings.append(block)
            stack.append(block)
            siblings = block.children  # type: ignore[assignment]
            pos = m.end()
        elif kind == "close":
            if stack:
                stack.pop()
                siblings = stack[-1].children if stack else top  # type: ignore[assignment]
            else:
                problem(coded("unmatched '}' ignored",
                              "syntax.unmatched-brace"), Position(*locate(pos)))
            pos = m.end()
        else:
            ln, col = locate(pos)
            token = m.group(kind)
            shown = token if len(token) <= 40 else token[:37] + "..."
            problem(coded(f"unexpected text {shown!r} ignored",
                          "syntax.unexpected-text"), Position(ln, col))
            pos = m.end()
    if stack:
        close_all_to(0, "end of file")
    return top
