"""The event loop: each parsed block goes to the handlers that claimed its keyword path.

A *path* is the chain of keywords from the top, ``GEOMOBJECT/MESH/MESH_TVERTLIST``.
A *container* (``*GROUP``, declared by the hierarchy plugin) is transparent: an object
inside a group has the same path as at top level (``GEOMOBJECT``). A claim is an exact
path or ``*/SUFFIX`` (any block whose path ends with ``/SUFFIX``; ``*/TM_ANIMATION``).
Every block that no handler claimed, and no parent handler consumed, is recorded in the
report: nothing is dropped silently. A handler that raises anything but a
:class:`~sceneconv.core.errors.SceneconvError` stops the conversion with a
:class:`~sceneconv.core.errors.HandlerError` naming the plugin, the path and the block.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from sceneconv.core.blocks import Block
from sceneconv.core.context import ConvertContext
from sceneconv.core.errors import SceneconvError
from sceneconv.core.reader import Grammar

HandlerFunc = Callable[[Block, ConvertContext], None]


@dataclass(frozen=True, slots=True)
class Handler:
    """One registered handler of a keyword path."""

    path: str
    func: HandlerFunc
    consumes: frozenset[str]
    plugin: str
    order: int
    seq: int
    after: bool = False  # called once the block's whole subtree has been dispatched


#: (path, handlers, after handlers, consumed child keywords, the children's parent path)
_Step = tuple[str, tuple[Handler, ...], tuple[Handler, ...], frozenset[str], str]


class HandlerRegistry:
    """What ``sceneconv_register_handlers`` fills: which plugin handles which keyword
    path, and the vocabulary the reader needs (bulk lists, objects, containers)."""

    def __init__(self) -> None:
        self._exact: dict[str, list[Handler]] = {}
        self._suffix: dict[str, list[Handler]] = {}
        self._cache: dict[str, tuple[Handler, ...]] = {}
        self._consumed: dict[str, frozenset[str]] = {}
        self._after: dict[str, tuple[Handler, ...]] = {}
        #: (parent path, keyword) -> (path, handlers, after handlers, consumed keywords,
        #: the children's parent path): all the loop needs per block, in one lookup.
        self._steps: dict[tuple[str, str], _Step] = {}
        self._bulk: set[str] = set()
        self._objects: set[str] = set()
        self.containers: frozenset[str] = frozenset()
        self._seq = 0
        #: The plugin whose ``sceneconv_register_handlers`` is running (set by the host).
        self.current_plugin = "?"

    def __call__(self, path: str, func: HandlerFunc, consumes: Iterable[str] = (),
                 order: int = 0, after: bool = False) -> None:
        """Claim ``path`` for ``func(block, ctx)``.

        ``consumes``: child keywords ``func`` reads itself; they are not dispatched and
        count as handled. ``order``: lower runs first among handlers of one path
        (e.g. the node-creating hierarchy handler uses -100). ``after``: call ``func``
        once the block and everything in it have been dispatched (the object is complete:
        the geometry plugin writes a finished mesh out then); it does not count as
        handling the block.
        """
        path = path.strip("/").upper()
        handler = Handler(path, func, frozenset(k.upper() for k in consumes),
                          self.current_plugin, order, self._seq, after)
        self._seq += 1
        if path.startswith("*/"):
            self._suffix.setdefault(path[1:], []).append(handler)
        else:
            self._exact.setdefault(path, []).append(handler)
        self._cache.clear()
        self._consumed.clear()
        self._after.clear()
        self._steps.clear()

    def _after_of(self, path: str) -> tuple[Handler, ...]:
        """The ``after`` handlers of ``path`` (cached; call :meth:`lookup` first)."""
        return self._after[path]

    def bulk_list(self, keyword: str) -> None:
        """Declare ``*keyword`` a bulk list: its body (rows, no braces) is not split into
        blocks but kept as one string, ``block.raw``, for one numpy parse
        (``ctx.parse(block, parse_rows, ROW_KEYWORD, width)``). Why: a mesh's lists are
        most of a file, and one parse of the whole text is many times faster than a
        block per row. The keyword is a bulk list wherever it stands."""
        self._bulk.add(keyword.upper())

    def object(self, keyword: str, container: bool = False) -> None:
        """Declare ``*keyword`` an object block: it stands at top level, or directly in a
        container. The reader takes one found deeper as the sign that the block around it
        lost its closing brace, and closes that block there (reported). A ``container``
        (``*GROUP``) holds objects: its children are dispatched with top-level paths."""
        kw = keyword.upper()
        self._objects.add(kw)
        if container:
            self.containers = self.containers | {kw}
            self._steps.clear()

    def reader_grammar(self) -> Grammar:
        """What the reader needs to know of the declared keywords (for the core's read
        path; plugins declare them with :meth:`bulk_list` and :meth:`object`)."""
        return Grammar(frozenset(self._bulk), frozenset(self._objects), self.containers)

    def lookup(self, path: str) -> tuple[Handler, ...]:
        """The handlers of ``path`` that run on the block itself, in call order (cached);
        its ``after`` handlers: :meth:`_after_of`."""
        found = self._cache.get(path)
        if found is None:
            hs = list(self._exact.get(path, ()))
            for suffix, more in self._suffix.items():
                if ("/" + path).endswith(suffix):
                    hs.extend(more)
            ordered = sorted(hs, key=lambda h: (h.order, h.seq))
            found = tuple(h for h in ordered if not h.after)
            self._cache[path] = found
            self._after[path] = tuple(h for h in ordered if h.after)
        return found

    def _step(self, parent_path: str, keyword: str) -> _Step:
        """What :func:`dispatch` needs for a block ``keyword`` under ``parent_path`` (cached)."""
        path = f"{parent_path}/{keyword}" if parent_path else keyword
        handlers = self.lookup(path)
        step = (path, handlers, self._after_of(path), self.consumed(path),
                "" if keyword in self.containers else path)
        self._steps[(parent_path, keyword)] = step
        return step

    def consumed(self, path: str) -> frozenset[str]:
        """The child keywords the handlers of ``path`` read themselves (cached)."""
        found = self._consumed.get(path)
        if found is None:
            self.lookup(path)
            found = frozenset().union(*(h.consumes for h in (*self._cache[path],
                                                             *self._after[path])))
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


def dispatch(block: Block, registry: HandlerRegistry, ctx: ConvertContext) -> None:
    """Dispatch one top-level block and, depth first, its children (iteratively)."""
    steps = registry._steps
    # (block, its parent path); (block, path, after-handlers) marks the end of a subtree:
    # run those, then leave its scope.
    stack: list[tuple[Block, str] | tuple[Block, str, tuple[Handler, ...]]] = [(block, "")]
    try:
        while stack:
            item = stack.pop()
            if len(item) == 3:
                blk, path, after = item  # type: ignore[misc]
                if after:
                    _run(after, blk, path, ctx)
                ctx._leave()
                continue
            blk, parent_path = item  # type: ignore[misc]
            step = steps.get((parent_path, blk.keyword))
            if step is None:
                step = registry._step(parent_path, blk.keyword)
            path, handlers, after, consumed, child_path = step
            children = blk.children
            if children:
                ctx._enter()
            if handlers:
                _run(handlers, blk, path, ctx)
            else:  # an after handler alone does not handle the block
                ctx.report.note_unhandled(path, blk.line)
            if children:
                stack.append((blk, path, after))
                for child in reversed(children):
                    if child.keyword not in consumed:
                        stack.append((child, child_path))
            elif after:
                _run(after, blk, path, ctx)
    finally:
        ctx.keyword_path, ctx.block, ctx.plugin = "", None, ""
        del ctx._scopes[1:]


def _run(handlers: Iterable[Handler], blk: Block, path: str, ctx: ConvertContext) -> None:
    ctx.keyword_path = path
    ctx.block = blk
    for handler in handlers:
        ctx.plugin = handler.plugin
        try:
            handler.func(blk, ctx)
        except SceneconvError:
            raise
        except Exception as exc:
            raise ctx._handler_error(f"{type(exc).__name__}: {exc}") from exc
