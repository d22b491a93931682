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
import multiprocessing
import os
import struct
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from sceneconv.core import forking, prefetch
from sceneconv.core.blocks import Block, MemoEntry
from sceneconv.core.reader import ProblemSink, read_blocks, read_stream
from sceneconv.core.source import open_ase

_COUNT = struct.Struct("<q")

#: Who is running a pending parse (one byte per ordinal, modulo the ring's size).
_FREE, _PARENT, _CHILD = 0, 1, 2
_CLAIM_SLOTS = 1 << 16

#: Blocks the parent must have in hand before the child spends time parsing ahead.
MIN_LEAD = 8

#: A block with this much list text is worth sharing out when the parent waits for it.
SPLIT_CHARS = 1 << 20

#: Below this size the fork and the pickling cost more than they save.
MIN_BYTES = 1 << 21

Prefetches = dict[str, list[tuple[Callable[..., Any], tuple[Any, ...]]]]


def worth_it(path: str | Path) -> bool:
    """Whether ``path`` is big enough for reading it ahead in a child to pay."""
    try:
        return os.path.getsize(path) >= MIN_BYTES
    except OSError:
        return False  # the reader reports it


class _Session:
    """The parent's side of one read-ahead: the child's stream, and the claims on the
    parses the child sent a block ahead of (see :func:`_read_and_send`)."""

    def __init__(self, child: forking.Child, claims: mmap.mmap, lock: Any) -> None:
        self.child = child
        self.stream = child.messages()
        self.claims = claims
        self.lock = lock
        self.inbox: deque[list[Any]] = deque()  # batches read while waiting for a parse
        self.results: dict[int, MemoEntry] = {}
        self.alive = True

    def next_batch(self) -> list[Any] | None:
        if self.inbox:
            return self.inbox.popleft()
        while self.alive:
            msg = self._read()
            if type(msg) is list:
                return msg
        return None

    def _read(self) -> Any:
        try:
            msg = next(self.stream)
        except (StopIteration, forking.ChildGone):
            self.alive = False
            return None
        if type(msg) is tuple:  # (ordinal, entry): a parse finished after its block
            self.results[msg[0]] = msg[1]
        return msg

    def take(self, ordinal: int) -> MemoEntry | None:
        """The child's result for parse ``ordinal``, waiting if the child is on it; None
        when the caller must parse itself (the child had not started it, or is gone)."""
        slot = ordinal % len(self.claims)
        with forking.Claim(self.lock, self.child.alive) as claim:
            if not claim.held:
                return None  # the child is gone
            state = self.claims[slot]
            if state == _FREE:
                self.claims[slot] = _PARENT
                return None
        while ordinal not in self.results and self.alive:
            msg = self._read()
            if type(msg) is list:
                self.inbox.append(msg)
        return self.results.pop(ordinal, None)


def read_blocks_ahead(path: str | Path, on_problem: ProblemSink,
                      prefetches: Prefetches) -> Iterator[Block]:
    """Like :func:`~sceneconv.core.reader.read_blocks`, with the work done in a child."""
    problems = 0
    blocks = 0
    # Shared with the child (anonymous mmaps survive fork): how many blocks the parent
    # has taken, so the child can tell how far ahead it is; and who parses what.
    taken = mmap.mmap(-1, _COUNT.size)
    claims = mmap.mmap(-1, _CLAIM_SLOTS)
    lock = multiprocessing.get_context("fork").Lock()
    child = forking.Child(
        lambda send: _read_and_send(str(path), prefetches, taken, claims, lock, send))
    session = _Session(child, claims, lock)
    previous = prefetch.set_session(session)
    try:
        while True:
            batch = session.next_batch()
            if batch is None:
                break
            for item in batch:
                if type(item) is tuple:
                    problems += 1
                    on_problem(*item)
                else:
                    blocks += 1
                    _COUNT.pack_into(taken, 0, blocks)
                    session.results.clear()  # what the last block did not ask for
                    yield item
        finished = child.finished
    finally:
        prefetch.set_session(previous)
        child.close()
    if not finished:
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


def _read_and_send(path: str, prefetches: Prefetches, taken: mmap.mmap, claims: mmap.mmap,
                   lock: Any, send: Callable[[Any], None]) -> None:
    """The child's work: each top-level block, preceded by the problems met reading it.

    When the parent has blocks in hand (:data:`MIN_LEAD`), the child runs the block's
    prefetch parses before sending it. When the parent is waiting, a small block goes
    as it is (the parent parses it while the child reads on); a big one
    (:data:`SPLIT_CHARS`) goes first with its parses marked pending, then the child
    takes them from the last one backwards while the parent's handlers take them from
    the first one, each claiming a parse before starting it, until they meet: one huge
    mesh is parsed on two cores too.
    """
    batch: list[Any] = []
    sent = 0
    ordinal = 0
    parent = os.getppid()

    def parent_alive() -> bool:
        return os.getppid() == parent

    def collect(message: str, line: int, col: int) -> None:
        batch.append((message, line, col))

    with open_ase(path) as stream:
        for block in read_stream(stream, path, collect):
            calls = _calls(block, prefetches) if prefetches else []
            ahead = sent - _COUNT.unpack_from(taken, 0)[0] >= MIN_LEAD
            late: list[tuple[int, Block, Callable[..., Any], tuple[Any, ...]]] = []
            if ahead:
                for blk, parse, args in calls:
                    prefetch.compute(blk, parse, args)
            elif len(calls) <= _CLAIM_SLOTS // 2 and sum(
                    len(blk.raw or "") for blk, _, _ in calls) >= SPLIT_CHARS:
                for blk, parse, args in calls:
                    claims[ordinal % len(claims)] = _FREE
                    prefetch.mark_pending(blk, parse, args, ordinal)
                    late.append((ordinal, blk, parse, args))
                    ordinal += 1
            batch.append(block)
            send(batch)
            sent += 1
            batch = []
            for k, blk, parse, args in reversed(late):
                slot = k % len(claims)
                with forking.Claim(lock, parent_alive) as claim:
                    if not claim.held:
                        return  # the parent is gone
                    if claims[slot] != _FREE:
                        continue  # the parent has it
                    claims[slot] = _CHILD
                send((k, prefetch.evaluate(blk, parse, args)))
    if batch:  # problems after the last block (e.g. an unmatched '}' at the end)
        send(batch)


def _calls(root: Block, prefetches: Prefetches) -> list[tuple[Block, Callable[..., Any],
                                                              tuple[Any, ...]]]:
    """The prefetch parses of a block tree, in file order."""
    out = []
    stack = [root]
    while stack:
        block = stack.pop()
        for parse, args in prefetches.get(block.keyword, ()):
            out.append((block, parse, args))
        if block.children:
            stack.extend(reversed(block.children))
    return out
