"""Parses that may run ahead of the event loop, in the read-ahead process.

A *prefetchable* parse is a pure function ``parse(block, *args, problem)`` of one block's
text: the same block and arguments always give the same result and the same reported
problems, and it reads nothing else (no context, no model). Because of that it can run
early, in the read-ahead process (:mod:`sceneconv.core.readahead`), and its result ride
along with the block: the handler makes the very same call, and gets the stored result
and the stored problems replayed to its own ``problem`` callback, in the same order and
with the same effect (``--strict`` raises on the first one) as if it had parsed itself.

A plugin asks for this in ``sceneconv_register_handlers``::

    register.prefetch("MESH_VERTEX_LIST", numeric.rows, "MESH_VERTEX", 4)

and its handler later calls ``numeric.rows(block, "MESH_VERTEX", 4, ctx.sink)`` as
usual. A stored result is handed out once (it is the caller's to modify); a second call,
or a call with other arguments, parses again. Nothing changes when the read-ahead
process is not used: the call simply parses.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, Protocol, TypeVar

from sceneconv.core.blocks import Block, MemoEntry

F = TypeVar("F", bound=Callable[..., Any])


class _Pending:
    """Stored in place of a result the read-ahead child may still be computing."""

    __slots__ = ("ordinal",)

    def __init__(self, ordinal: int) -> None:
        self.ordinal = ordinal

    def __reduce__(self) -> tuple[type[_Pending], tuple[int]]:
        return (_Pending, (self.ordinal,))


class Session(Protocol):
    def take(self, ordinal: int) -> MemoEntry | None: ...


#: The read-ahead in progress in this process, if any (set by :mod:`readahead`).
_session: Session | None = None


def set_session(session: Session | None) -> Session | None:
    global _session
    previous, _session = _session, session
    return previous


def prefetchable(fn: F) -> F:
    """Mark ``fn(block, *args, problem)`` as a pure parse whose result may be computed ahead.

    ``args`` must be hashable (strings, numbers, tuples of them): they are part of the key.
    """
    key = f"{fn.__module__}.{fn.__qualname__}"

    @functools.wraps(fn)
    def wrapper(block: Block, *args: Any) -> Any:
        memo = block.memo
        if memo:
            entry = memo.pop((key, args[:-1]), None)
            if type(entry) is _Pending:
                entry = _session.take(entry.ordinal) if _session is not None else None
            if entry is not None:
                result, problems = entry  # type: ignore[misc]
                problem = args[-1]
                for message, line, col in problems:
                    problem(message, line, col)
                return result
        return fn(block, *args)

    wrapper.prefetch_key = key  # type: ignore[attr-defined]
    return wrapper  # type: ignore[return-value]


def evaluate(block: Block, parse: Callable[..., Any], args: tuple[Any, ...]) -> MemoEntry | None:
    """``parse(block, *args, problem)`` now: (result, the problems it reported), or None
    if it raised (the handler's own call then raises it again, in its place, exactly as
    without read-ahead)."""
    problems: list[tuple[str, int, int]] = []

    def collect(message: str, line: int, col: int) -> None:
        problems.append((message, line, col))

    try:
        result = parse.__wrapped__(block, *args, collect)  # type: ignore[attr-defined]
    except Exception:  # noqa: BLE001 - see the docstring
        return None
    return (result, problems)


def compute(block: Block, parse: Callable[..., Any], args: tuple[Any, ...]) -> None:
    """Run the parse now and store its result on ``block`` for the handler's call."""
    entry = evaluate(block, parse, args)
    if entry is not None:
        _store(block, parse, args, entry)


def mark_pending(block: Block, parse: Callable[..., Any], args: tuple[Any, ...],
                 ordinal: int) -> None:
    """Note on ``block`` that the parse's result will follow separately, as ``ordinal``."""
    _store(block, parse, args, _Pending(ordinal))


def _store(block: Block, parse: Callable[..., Any], args: tuple[Any, ...], entry: Any) -> None:
    if block.memo is None:
        block.memo = {}
    block.memo[(parse.prefetch_key, args)] = entry  # type: ignore[attr-defined]


def is_prefetchable(parse: Callable[..., Any]) -> bool:
    return hasattr(parse, "prefetch_key") and hasattr(parse, "__wrapped__")
