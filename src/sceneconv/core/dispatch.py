"""The event loop: each parsed block goes to the handlers that claimed its keyword path.

A *path* is the chain of keywords from the top, ``GEOMOBJECT/MESH/MESH_TVERTLIST``.
``*GROUP`` is transparent: an object inside a group has the same path as at top level
(``GEOMOBJECT``), the group itself is the scope its handlers see. A claim is an exact
path or ``*/SUFFIX`` (any block whose path ends with ``/SUFFIX``; ``*/TM_ANIMATION``).
Every block that no handler claimed, and no parent handler consumed, is recorded in the
report: nothing is dropped silently.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from sceneconv.core.blocks import Block
from sceneconv.core.context import ConvertContext
from sceneconv.core.prefetch import is_prefetchable

HandlerFunc = Callable[[Block, ConvertContext], None]


@dataclass(frozen=True, slots=True)
class Handler:
    path: str
    func: HandlerFunc
    consumes: frozenset[str]
    plugin: str
    order: int
    seq: int


class HandlerRegistry:
    """What ``sceneconv_register_handlers`` fills: path -> handlers, in a fixed order."""

    def __init__(self) -> None:
        self._exact: dict[str, list[Handler]] = {}
        self._suffix: dict[str, list[Handler]] = {}
        self._cache: dict[str, tuple[Handler, ...]] = {}
        self._consumed: dict[str, frozenset[str]] = {}
        #: keyword -> [(parse, args)]: what the read-ahead process parses for handlers.
        self.prefetches: dict[str, list[tuple[Callable[..., Any], tuple[Any, ...]]]] = {}
        self._seq = 0
        self.current_plugin = "?"

    def __call__(self, path: str, func: HandlerFunc, consumes: Iterable[str] = (),
                 order: int = 0) -> None:
        """Claim ``path`` for ``func(block, ctx)``.

        ``consumes``: child keywords ``func`` reads itself; they are not dispatched and
        count as handled. ``order``: lower runs first among handlers of one path
        (e.g. the node-creating hierarchy handler uses -100).
        """
        path = path.strip("/").upper()
        handler = Handler(path, func, frozenset(k.upper() for k in consumes),
                          self.current_plugin, order, self._seq)
        self._seq += 1
        if path.startswith("*/"):
            self._suffix.setdefault(path[1:], []).append(handler)
        else:
            self._exact.setdefault(path, []).append(handler)
        self._cache.clear()
        self._consumed.clear()

    def prefetch(self, keyword: str, parse: Callable[..., Any], *args: Any) -> None:
        """Ask for ``parse(block, *args, problem)`` to be computed ahead for every
        ``*keyword`` block, wherever it sits, when a read-ahead process is used.

        ``parse`` must be :func:`~sceneconv.core.prefetch.prefetchable` (a pure function
        of the block, like :func:`~sceneconv.core.numeric.rows`); the handler then makes
        the same call and gets the result without waiting. Purely a speed-up: output and
        report are the same with or without it.
        """
        if not is_prefetchable(parse):
            raise TypeError(f"{parse!r} is not marked @prefetchable")
        hash(args)  # the arguments are part of the stored result's key
        entry = (parse, tuple(args))
        wanted = self.prefetches.setdefault(keyword.upper(), [])
        if entry not in wanted:
            wanted.append(entry)

    def lookup(self, path: str) -> tuple[Handler, ...]:
        found = self._cache.get(path)
        if found is None:
            hs = list(self._exact.get(path, ()))
            for suffix, more in self._suffix.items():
                if ("/" + path).endswith(suffix):
                    hs.extend(more)
            found = tuple(sorted(hs, key=lambda h: (h.order, h.seq)))
            self._cache[path] = found
        return found

    def consumed(self, path: str) -> frozenset[str]:
        """The child keywords the handlers of ``path`` read themselves (cached)."""
        found = self._consumed.get(path)
        if found is None:
            found = frozenset().union(*(h.consumes for h in self.lookup(path)))
            self._consumed[path] = found
        return found

    def claims(self) -> list[tuple[str, str]]:
        """(path, plugin) for every claimed path, consumed children included."""
        out = []
        for group in (*self._exact.values(), *self._suffix.values()):
            for h in group:
                out.append((h.path, h.plugin))
                out.extend((f"{h.path}/{c}", h.plugin) for c in sorted(h.consumes))
        return sorted(set(out))

    def claims_by_plugin(self) -> dict[str, list[str]]:
        out: dict[str, list[str]] = {}
        for path, plugin in self.claims():
            out.setdefault(plugin, []).append(path)
        return out


def dispatch(block: Block, registry: HandlerRegistry, ctx: ConvertContext, parent: str = "") -> None:
    """Dispatch one top-level block and, depth first, its children (iteratively)."""
    # (block, its parent path, scope depth to restore after its subtree)
    stack: list[tuple[Block, str] | None] = [(block, parent)]
    while stack:
        item = stack.pop()
        if item is None:  # end of a subtree: leave its scope
            ctx.scope = ctx.scope.parents
            continue
        blk, parent_path = item
        path = f"{parent_path}/{blk.keyword}" if parent_path else blk.keyword
        handlers = registry.lookup(path)
        has_children = bool(blk.children)
        if has_children:
            ctx.scope = ctx.scope.new_child()
        for handler in handlers:
            handler.func(blk, ctx)
        if not handlers:
            ctx.report.note_unhandled(path, blk.line)
        if has_children:
            consumed = registry.consumed(path)
            child_path = "" if blk.keyword == "GROUP" else path
            stack.append(None)
            for child in reversed(blk.children or ()):
                if child.keyword not in consumed:
                    stack.append((child, child_path))
