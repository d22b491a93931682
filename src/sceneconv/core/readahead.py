"""Read-ahead: the reader and the prefetchable parses run in a forked child.

The event loop is single-threaded Python, so on a multi-core machine the parent spends
its time dispatching while a child (:mod:`sceneconv.core.forking`) decodes the file,
cuts and parses the blocks, and runs the parses plugins asked for
(:meth:`HandlerRegistry.prefetch`), one top-level block ahead or more. The parent
receives, in file order, exactly what :func:`~sceneconv.core.reader.read_blocks` would
have given it: the reader's problems, each where it arose, and the blocks.

Nothing depends on the child succeeding. If it stops early for any reason (a syntax
error, a file it cannot decode, a crash, a kill), the parent reads the file itself from
the start, skipping the problems and blocks it already has, and meets the same error
at the same place with the same message. Input errors are therefore raised by the
parent's own reader, never relayed.
"""

from __future__ import annotations

import mmap
import os
import struct
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from sceneconv.core import forking, prefetch
from sceneconv.core.blocks import Block
from sceneconv.core.reader import ProblemSink, read_blocks, read_stream
from sceneconv.core.source import open_ase

_COUNT = struct.Struct("<q")

#: Blocks the parent must have in hand before the child spends time parsing ahead.
MIN_LEAD = 2

#: Below this size the fork and the pickling cost more than they save.
MIN_BYTES = 1 << 21

Prefetches = dict[str, list[tuple[Callable[..., Any], tuple[Any, ...]]]]


def worth_it(path: str | Path) -> bool:
    """Whether reading ``path`` ahead in a child is expected to be faster."""
    if not forking.available():
        return False
    try:
        return os.path.getsize(path) >= MIN_BYTES
    except OSError:
        return False  # the reader reports it


def read_blocks_ahead(path: str | Path, on_problem: ProblemSink,
                      prefetches: Prefetches) -> Iterator[Block]:
    """Like :func:`~sceneconv.core.reader.read_blocks`, with the work done in a child."""
    problems = 0
    blocks = 0
    # How many blocks the parent has taken, shared with the child so it can tell how far
    # ahead it is (anonymous mmap: shared across fork).
    taken = mmap.mmap(-1, _COUNT.size)
    child = forking.Child(lambda send: _read_and_send(str(path), prefetches, taken, send))
    try:
        for batch in child.messages():
            for item in batch:
                if type(item) is tuple:
                    problems += 1
                    on_problem(*item)
                else:
                    blocks += 1
                    _COUNT.pack_into(taken, 0, blocks)
                    yield item
        return
    except forking.ChildGone:
        pass
    finally:
        child.close()
    yield from _resume(path, on_problem, problems, blocks)


def _resume(path: str | Path, on_problem: ProblemSink, problems: int,
            blocks: int) -> Iterator[Block]:
    """The same stream read in this process, without its first problems and blocks."""
    seen = 0

    def after_skipped(message: str, line: int, col: int) -> None:
        nonlocal seen
        seen += 1
        if seen > problems:
            on_problem(message, line, col)

    for i, block in enumerate(read_blocks(path, after_skipped)):
        if i >= blocks:
            yield block


def _read_and_send(path: str, prefetches: Prefetches, taken: mmap.mmap,
                   send: Callable[[Any], None]) -> None:
    """The child's work: each top-level block, preceded by the problems met reading it.

    The prefetch parses are skipped for a block when the parent is about to wait for it
    (fewer than :data:`MIN_LEAD` blocks in hand): the parent then parses it itself, in
    parallel with the child reading on, instead of both idling in turn.
    """
    batch: list[Any] = []
    sent = 0

    def collect(message: str, line: int, col: int) -> None:
        batch.append((message, line, col))

    with open_ase(path) as stream:
        for block in read_stream(stream, path, collect):
            if prefetches and sent - _COUNT.unpack_from(taken, 0)[0] >= MIN_LEAD:
                _prefetch_tree(block, prefetches)
            batch.append(block)
            send(batch)
            sent += 1
            batch = []
    if batch:  # problems after the last block (e.g. an unmatched '}' at the end)
        send(batch)


def _prefetch_tree(root: Block, prefetches: Prefetches) -> None:
    stack = [root]
    while stack:
        block = stack.pop()
        for parse, args in prefetches.get(block.keyword, ()):
            prefetch.compute(block, parse, args)
        if block.children:
            stack.extend(block.children)
