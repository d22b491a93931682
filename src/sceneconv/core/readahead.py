"""Read-ahead: the reader, and the parses plugins declared, run in a forked child.

The event loop is single-threaded Python, so on a multi-core machine the parent spends
its time dispatching while a child (:mod:`sceneconv.core.forking`) decodes the file,
cuts and parses the blocks, and runs the bulk-list parses the plugins declared
(:meth:`~sceneconv.core.dispatch.HandlerRegistry.bulk_list`), one top-level block ahead
or more. :class:`ReadAhead` yields, in file order, exactly what
:func:`~sceneconv.core.reader.read_blocks` would: the reader's problems, each where it
arose, and the blocks. A parse done ahead rides along with its block (``Block.memo``);
the handler's ``ctx.parse(block, parse, *args)`` takes it from there
(:meth:`ReadAhead.result`) instead of parsing, and its problems are replayed in the same
order, with the same effect (``--strict`` raises on the first), as if it had parsed.
A block holding a list text of ``tuning.SHARED_TEXT_MIN_CHARS`` or more is sent with its
long texts in shared memory (:mod:`sceneconv.core.sharedtext`) rather than pickled
through the pipe: the parent, waiting for one huge block, gets it sooner.

Nothing depends on the child succeeding. If it stops early for any reason (a syntax
error, a file it cannot decode, a crash, a kill), the parent reads the file itself from
the start, skipping the problems and blocks it already has, and meets the same error
at the same place with the same message. Input errors are therefore raised by the
parent's own reader, never relayed.
"""

from __future__ import annotations

import mmap
import struct
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from sceneconv.core import forking, sharedtext, tuning
from sceneconv.core.blocks import Block, MemoEntry
from sceneconv.core.reader import Grammar, ReadPosition, read_blocks, read_stream
from sceneconv.core.report import Located, Position, ProblemSink, code_of
from sceneconv.core.source import open_ase

_COUNT = struct.Struct("<q")

#: Who is running a pending parse (one byte per ordinal, modulo the ring's size).
_FREE, _PARENT, _CHILD = 0, 1, 2
_CLAIM_SLOTS = 1 << 16

Parse = Callable[..., Any]
#: keyword -> the (parse, args, scope) calls to make ahead for the blocks with that keyword;
#: scope ``"A/B/"``: only for those inside a block at keyword path ``A/B``; None: for all
#: (:meth:`~sceneconv.core.dispatch.HandlerRegistry.bulk_list`).
Parses = dict[str, list[tuple[Parse, tuple[Any, ...], "str | None"]]]


def parse_key(parse: Parse) -> str:
    """A parse's name in ``Block.memo`` (the same in parent and child)."""
    key = _KEYS.get(parse)
    if key is None:  # (looked up for every list of every mesh: built once per parse)
        key = _KEYS[parse] = f"{parse.__module__}.{parse.__qualname__}"
    return key


_KEYS: dict[Parse, str] = {}


class _Pending:
    """Stored in place of a result the child may still be computing (sent later)."""

    __slots__ = ("ordinal",)

    def __init__(self, ordinal: int) -> None:
        self.ordinal = ordinal

    def __reduce__(self) -> tuple[type[_Pending], tuple[int]]:
        return (_Pending, (self.ordinal,))


def _evaluate(block: Block, parse: Parse, args: tuple[Any, ...]) -> MemoEntry | None:
    """``parse(block, *args, problem)`` now: (result, the problems it reported), or None
    if it raised (the handler's own call then raises it again, in its place, exactly as
    without read-ahead)."""
    problems: list[tuple[str, object, str | None]] = []

    def collect(message: str, at: Located | None) -> None:
        # A Position, not the block itself: the block would be pickled along; the text and
        # its code apart (a plain str pickles several times faster than a CodedText).
        problems.append((str(message), None if at is None else Position(at.line, at.col),
                         code_of(message)))

    try:
        result = parse(block, *args, collect)
    except Exception:  # noqa: BLE001 - see the docstring
        return None
    return (result, problems)


def _store(block: Block, parse: Parse, args: tuple[Any, ...], entry: object) -> None:
    if block.memo is None:
        block.memo = {}
    block.memo[(parse_key(parse), args)] = entry  # type: ignore[assignment]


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


class ReadAhead:
    """Like :func:`~sceneconv.core.reader.read_blocks`, with the work done in a child.

    Iterate it for the blocks; :meth:`result` hands out the parses done ahead;
    :meth:`close` stops the child (at once, when a handler failed). ``problem`` is
    :meth:`~sceneconv.core.context.ConvertContext.problem`: the child's problems come
    back as (text, position, code) and are reported with ``code=``. ``position``, if
    given, is kept where :func:`~sceneconv.core.reader.read_blocks` would keep it: the
    child sends its reader's byte count before each block (a plain int in the batch)."""

    def __init__(self, path: str | Path, problem: Callable[..., None], grammar: Grammar,
                 parses: Parses, position: ReadPosition | None = None) -> None:
        self._path = path
        self._problem = problem
        self._grammar = grammar
        self._position = position
        # Shared with the child (anonymous mmaps survive fork): how many blocks the parent
        # has taken, so the child can tell how far ahead it is; and who parses what.
        self._taken = mmap.mmap(-1, _COUNT.size)
        claims = mmap.mmap(-1, _CLAIM_SLOTS)
        import multiprocessing  # (about 10 ms: only for a file read ahead)

        lock = multiprocessing.get_context("fork").Lock()
        taken = self._taken
        track = position is not None
        # A huge block's list texts go through shared memory rather than the pipe.
        self._ring = sharedtext.TextRing.create(lock)
        self._child = forking.Child(
            lambda send: _read_and_send(str(path), grammar, parses, taken, claims, lock, track,
                                        send), ring=self._ring)
        self._session = _Session(self._child, claims, lock)
        self._blocks = self._run()

    def __iter__(self) -> Iterator[Block]:
        return self._blocks

    def result(self, block: Block, parse: Parse, args: tuple[Any, ...]) -> MemoEntry | None:
        """The stored result of ``parse(block, *args, ...)`` (once: it is the caller's to
        modify), waiting for the child if it is on it; None: the caller parses itself."""
        memo = block.memo
        if not memo:
            return None
        entry = memo.pop((parse_key(parse), args), None)
        if type(entry) is _Pending:
            return self._session.take(entry.ordinal)
        return entry  # type: ignore[return-value]

    def close(self) -> None:
        self._blocks.close()
        self._child.close()
        if self._ring is not None:
            self._ring.close()
            self._ring = None

    def _run(self) -> Iterator[Block]:
        problems = 0
        blocks = 0
        session, child, position = self._session, self._child, self._position
        try:
            while True:
                batch = session.next_batch()
                if batch is None:
                    break
                for item in batch:
                    if type(item) is tuple:
                        problems += 1
                        self._problem(item[0], item[1], code=item[2])
                    elif type(item) is int:  # the child's bytes read (only when tracked)
                        position.bytes = item  # type: ignore[union-attr]
                    else:
                        blocks += 1
                        _COUNT.pack_into(self._taken, 0, blocks)
                        session.results.clear()  # what the last block did not ask for
                        yield item
            finished = child.finished
        finally:
            child.close()
        if not finished:
            yield from _resume(self._path, self._problem, self._grammar, problems, blocks,
                               position)


def _resume(path: str | Path, problem: ProblemSink, grammar: Grammar, problems: int,
            blocks: int, position: ReadPosition | None) -> Iterator[Block]:
    """The same stream read in this process, without its first problems and blocks
    (``position`` is behind while the blocks already yielded are read again, but it is
    past them again by the time the next block is yielded)."""
    seen = 0

    def after_skipped(message: str, at: Located | None) -> None:
        nonlocal seen
        seen += 1
        if seen > problems:
            problem(message, at)

    for i, block in enumerate(read_blocks(path, after_skipped, grammar, position)):
        if i >= blocks:
            yield block


def _read_and_send(path: str, grammar: Grammar, parses: Parses, taken: mmap.mmap,
                   claims: mmap.mmap, lock: Any, track: bool,
                   send: Callable[..., None]) -> None:
    """The child's work: each top-level block, preceded by the problems met reading it.

    When the parent has blocks in hand (``tuning.READ_AHEAD_MIN_LEAD``), the child runs
    the block's parses before sending it. When the parent is waiting, a small block goes
    as it is (the parent parses it while the child reads on); a big one
    (``tuning.READ_AHEAD_SPLIT_CHARS``) goes first with its parses marked pending, then
    the child takes them from the last one backwards while the parent's handlers take
    them from the first one, each claiming a parse before starting it, until they meet: one huge
    mesh is parsed on two cores too.

    ``track``: each block is preceded by the bytes read to cut it (an int), and the last
    batch ends with the bytes read in all, for the parent's ``ReadPosition``.
    """
    batch: list[Any] = []
    sent = 0
    ordinal = 0
    def collect(message: str, at: Located | None) -> None:
        # A Position, not the block itself: the block would be pickled twice. The text and
        # its code apart, as in _evaluate.
        batch.append((str(message), None if at is None else Position(at.line, at.col),
                      code_of(message)))

    here = ReadPosition() if track else None
    with open_ase(path) as stream:
        for block in read_stream(stream, path, collect, grammar, here):
            calls, largest = _scan(block, parses, grammar.containers)
            ahead = sent - _COUNT.unpack_from(taken, 0)[0] >= tuning.READ_AHEAD_MIN_LEAD
            late: list[tuple[int, Block, Callable[..., Any], tuple[Any, ...]]] = []
            if ahead:
                for blk, parse, args in calls:
                    entry = _evaluate(blk, parse, args)
                    if entry is not None:
                        _store(blk, parse, args, entry)
            elif len(calls) <= _CLAIM_SLOTS // 2 and sum(
                    len(blk.raw or "") for blk, _, _ in calls) >= tuning.READ_AHEAD_SPLIT_CHARS:
                for blk, parse, args in calls:
                    claims[ordinal % len(claims)] = _FREE
                    _store(blk, parse, args, _Pending(ordinal))
                    late.append((ordinal, blk, parse, args))
                    ordinal += 1
            if here is not None:
                batch.append(here.bytes)
            batch.append(block)
            send(batch, largest >= tuning.SHARED_TEXT_MIN_CHARS)
            sent += 1
            batch = []
            for k, blk, parse, args in reversed(late):
                slot = k % len(claims)
                with forking.Claim(lock, forking.parent_alive) as claim:
                    if not claim.held:
                        return  # the parent is gone
                    if claims[slot] != _FREE:
                        continue  # the parent has it
                    claims[slot] = _CHILD
                send((k, _evaluate(blk, parse, args)))
    if here is not None:
        batch.append(here.bytes)
    if batch:  # problems after the last block (e.g. an unmatched '}' at the end)
        send(batch)


def _scan(root: Block, parses: Parses, containers: frozenset[str] = frozenset()
          ) -> tuple[list[tuple[Block, Parse, tuple[Any, ...]]], int]:
    """The declared parses of a block tree, in file order, and the length of its longest
    list text (``raw``), in one walk. A block's path is the one it is dispatched under
    (:func:`~sceneconv.core.dispatch.dispatch`: the children of a ``containers`` block,
    ``*GROUP``, have top-level paths), for the scoped parses."""
    out = []
    largest = 0
    stack: list[tuple[Block, str]] = [(root, "")]
    while stack:
        block, parent = stack.pop()
        if block.raw is not None and len(block.raw) > largest:
            largest = len(block.raw)
        declared = parses.get(block.keyword)
        if declared or block.children:
            path = f"{parent}/{block.keyword}" if parent else block.keyword
        if declared:
            first = len(out)
            for parse, args, scope in declared:
                # (a call declared under two scopes that both hold the block: made once)
                if (scope is None or path.startswith(scope)) and not any(
                        p is parse and a == args for _, p, a in out[first:]):
                    out.append((block, parse, args))
        if block.children:
            inner = "" if block.keyword in containers else path
            stack.extend((child, inner) for child in reversed(block.children))
    return out, largest
