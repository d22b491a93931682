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
    seq: int
    done: bool = False  # called once the block's whole subtree has been dispatched
    after: frozenset[str] = frozenset()  # plugins whose handlers of the path run first
    before: frozenset[str] = frozenset()  # plugins whose handlers of the path run later


def _names(plugins: str | Iterable[str]) -> frozenset[str]:
    return frozenset((plugins,) if isinstance(plugins, str) else plugins)


def _in_order(handlers: list[Handler]) -> list[Handler]:
    """``handlers`` in registration order, but each after the handlers of the plugins it
    names in ``after`` and before those it names in ``before`` (names of plugins that are
    not loaded are ignored). Raises ValueError on a contradiction."""
    waits: dict[int, set[int]] = {i: set() for i in range(len(handlers))}
    for i, h in enumerate(handlers):
        for j, other in enumerate(handlers):
            if other.plugin in h.after or h.plugin in other.before:
                waits[i].add(j)
    out: list[Handler] = []
    placed: set[int] = set()
    while len(out) < len(handlers):
        ready = [i for i in range(len(handlers)) if i not in placed and waits[i] <= placed]
        if not ready:
            stuck = sorted({handlers[i].plugin for i in range(len(handlers)) if i not in placed})
            raise ValueError(f"handlers of {handlers[0].path} wait for each other: {stuck}")
        placed.add(ready[0])
        out.append(handlers[ready[0]])
    return out


#: (path, handlers, done handlers, consumed child keywords, the children's parent path)
_Step = tuple[str, tuple[Handler, ...], tuple[Handler, ...], frozenset[str], str]


class HandlerRegistry:
    """What ``sceneconv_register_handlers`` fills: which plugin handles which keyword
    path, and the vocabulary the reader needs (bulk lists, objects, containers)."""

    def __init__(self) -> None:
        self._exact: dict[str, list[Handler]] = {}
        self._suffix: dict[str, list[Handler]] = {}
        self._cache: dict[str, tuple[Handler, ...]] = {}
        self._consumed: dict[str, frozenset[str]] = {}
        self._done: dict[str, tuple[Handler, ...]] = {}
        #: (parent path, keyword) -> (path, handlers, done handlers, consumed keywords,
        #: the children's parent path): all the loop needs per block, in one lookup.
        self._steps: dict[tuple[str, str], _Step] = {}
        self._bulk: set[str] = set()
        self._objects: set[str] = set()
        self.containers: frozenset[str] = frozenset()
        self._seq = 0
        #: The plugin whose ``sceneconv_register_handlers`` is running (set by the host).
        self.current_plugin = "?"

    def __call__(self, path: str, func: HandlerFunc, consumes: Iterable[str] = (), *,
                 after: str | Iterable[str] = (), before: str | Iterable[str] = (),
                 done: bool = False) -> None:
        """Claim ``path`` for ``func(block, ctx)``.

        ``consumes``: child keywords ``func`` reads itself; they are not dispatched and
        count as handled. ``after`` / ``before``: plugin names (one, or several) whose
        handlers of the same path must run before / after this one (``after="hierarchy"``:
        the object node exists); otherwise handlers of one path run in registration
        order. ``done``: call ``func`` once the block and everything in it have been
        dispatched (the object is complete: the geometry plugin writes a finished mesh
        out then); it does not count as handling the block.
        """
        path = path.strip("/").upper()
        handler = Handler(path, func, frozenset(k.upper() for k in consumes),
                          self.current_plugin, self._seq, done, _names(after), _names(before))
        self._seq += 1
        if path.startswith("*/"):
            self._suffix.setdefault(path[1:], []).append(handler)
        else:
            self._exact.setdefault(path, []).append(handler)
        self._cache.clear()
        self._consumed.clear()
        self._done.clear()
        self._steps.clear()

    def _done_of(self, path: str) -> tuple[Handler, ...]:
        """The ``done`` handlers of ``path`` (cached; call :meth:`lookup` first)."""
        return self._done[path]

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

    def lookup(self, path: str) -> tuple[Handler, ...]:
        """The handlers of ``path`` that run on the block itself, in call order (cached);
        its ``done`` handlers: :meth:`_done_of`."""
        found = self._cache.get(path)
        if found is None:
            hs = list(self._exact.get(path, ()))
            for suffix, more in self._suffix.items():
                if ("/" + path).endswith(suffix):
                    hs.extend(more)
            hs.sort(key=lambda h: h.seq)
            found = tuple(_in_order([h for h in hs if not h.done]))
            self._cache[path] = found
            self._done[path] = tuple(_in_order([h for h in hs if h.done]))
        return found

    def _step(self, parent_path: str, keyword: str) -> _Step:
        """What :func:`dispatch` needs for a block ``keyword`` under ``parent_path`` (cached)."""
        path = f"{parent_path}/{keyword}" if parent_path else keyword
        handlers = self.lookup(path)
        step = (path, handlers, self._done_of(path), self.consumed(path),
                "" if keyword in self.containers else path)
        self._steps[(parent_path, keyword)] = step
        return step

    def consumed(self, path: str) -> frozenset[str]:
        """The child keywords the handlers of ``path`` read themselves (cached)."""
        found = self._consumed.get(path)
        if found is None:
            self.lookup(path)
            found = frozenset().union(*(h.consumes for h in (*self._cache[path],
                                                             *self._done[path])))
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


def reader_grammar(registry: HandlerRegistry) -> Grammar:
    """What the reader needs to know of the keywords the plugins declared with
    :meth:`HandlerRegistry.bulk_list` and :meth:`HandlerRegistry.object` (the core's read
    path asks; plugins never need it)."""
    return Grammar(frozenset(registry._bulk), frozenset(registry._objects), registry.containers)


def dispatch(block: Block, registry: HandlerRegistry, ctx: ConvertContext) -> None:
    """Dispatch one top-level block and, depth first, its children (iteratively)."""
    steps = registry._steps
    # (block, its parent path); (block, path, done handlers) marks the end of a subtree:
    # run those, then leave its scope.
    stack: list[tuple[Block, str] | tuple[Block, str, tuple[Handler, ...]]] = [(block, "")]
    try:
        while stack:
            item = stack.pop()
            if len(item) == 3:
                blk, path, done = item  # type: ignore[misc]
                if done:
                    _run(done, blk, path, ctx)
                ctx._leave()
                continue
            blk, parent_path = item  # type: ignore[misc]
            step = steps.get((parent_path, blk.keyword))
            if step is None:
                step = registry._step(parent_path, blk.keyword)
            path, handlers, done, consumed, child_path = step
            children = blk.children
            if children:
                ctx._enter()
            if handlers:
                _run(handlers, blk, path, ctx)
            else:  # a done handler alone does not handle the block
                ctx.report.note_unhandled(path, blk.line)
            if children:
                stack.append((blk, path, done))
                for child in reversed(children):
                    if child.keyword not in consumed:
                        stack.append((child, child_path))
            elif done:
                _run(done, blk, path, ctx)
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
