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
from typing import Any, TypeVar

from sceneconv.core.blocks import Block

F = TypeVar("F", bound=Callable[..., Any])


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
            if entry is not None:
                result, problems = entry
                problem = args[-1]
                for message, line, col in problems:
                    problem(message, line, col)
                return result
        return fn(block, *args)

    wrapper.prefetch_key = key  # type: ignore[attr-defined]
    return wrapper  # type: ignore[return-value]


def compute(block: Block, parse: Callable[..., Any], args: tuple[Any, ...]) -> None:
    """Run ``parse(block, *args, problem)`` now and store its result on ``block``.

    A parse that raises stores nothing: the handler's own call raises it again, in its
    place, exactly as without read-ahead.
    """
    problems: list[tuple[str, int, int]] = []

    def collect(message: str, line: int, col: int) -> None:
        problems.append((message, line, col))

    try:
        result = parse.__wrapped__(block, *args, collect)  # type: ignore[attr-defined]
    except Exception:  # noqa: BLE001 - see the docstring
        return
    if block.memo is None:
        block.memo = {}
    block.memo[(parse.prefetch_key, args)] = (result, problems)  # type: ignore[attr-defined]


def is_prefetchable(parse: Callable[..., Any]) -> bool:
    return hasattr(parse, "prefetch_key") and hasattr(parse, "__wrapped__")
