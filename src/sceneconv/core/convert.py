"""One file through the whole pipeline: read -> dispatch -> resolve -> emit -> write.

The read path is one line, the same on every OS, in this process:
:func:`~sceneconv.core.source.open_ase` (bytes to text) ->
:func:`~sceneconv.core.reader.read_blocks` (text to top-level blocks, one at a time) ->
:func:`~sceneconv.core.dispatch.dispatch` (each block to the handlers of its keyword
paths) -> ``sceneconv_scene_built`` -> ``sceneconv_emit`` (plugins to the
:class:`~sceneconv.core.writer.MaWriter`) -> :func:`~sceneconv.core.atomic.write_atomic`.
Parallelism is across files (``-j``, Dask), never inside one file's read.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from sceneconv.core.atomic import write_atomic
from sceneconv.core.context import ConvertContext, Options
from sceneconv.core.dispatch import dispatch, reader_grammar
from sceneconv.core.errors import InputError, PluginError, SceneconvError
from sceneconv.core.manager import SceneconvPluginManager, make_plugin_manager
from sceneconv.core.reader import ReadPosition, read_blocks
from sceneconv.core.report import ConversionReport, Problem, coded
from sceneconv.core.writer import MaWriter


#: ``progress(bytes_read, total_bytes)``: how far the reading of the input has got (see
#: :class:`_Meter` for when it is called). The library itself never prints: a caller
#: (the CLI's progress bar) draws it.
ProgressCallback = Callable[[int, int], None]


class _Meter:
    """Calls ``progress`` first with ``(0, total)``, then whenever at least 1 % more of the
    file has been read (after the block that got it there was dispatched), and last with
    the bytes read in all (the file's size): at most some 100 calls a file whatever its
    size, and nothing measurable per block."""

    __slots__ = ("progress", "position", "total", "step", "next")

    def __init__(self, path: str | Path, progress: ProgressCallback) -> None:
        try:
            self.total = os.stat(path).st_size
        except OSError:
            self.total = 0  # the reader says what is wrong with it
        self.progress = progress
        self.position = ReadPosition()
        self.step = max(self.total // 100, 1)
        self.next = self.step
        progress(0, self.total)

    def update(self) -> None:
        done = self.position.bytes
        if done >= self.next:
            self.next = done + self.step
            self.progress(done, self.total)

    def finish(self) -> None:
        done = self.position.bytes
        self.progress(done, max(done, self.total))  # (a file that grew while read)


def _options(options: Options | dict[str, Any] | None) -> Options:
    if options is None:
        return Options()
    if isinstance(options, Options):
        return options
    opts = dict(options)
    return Options(up_axis=opts.pop("up_axis", "y"), strict=bool(opts.pop("strict", False)),
                   encoding=opts.pop("encoding", None),
                   replace_read_only=bool(opts.pop("replace_read_only", False)),
                   ignore=frozenset(opts.pop("ignore", ())), plugin=opts)


def call_hook(pm: SceneconvPluginManager, name: str, path: str, **kwargs: Any) -> Any:
    """Call hook ``name``; a plugin that raises anything but a SceneconvError becomes a
    :class:`~sceneconv.core.errors.PluginError` that names it."""
    hook = getattr(pm.hook, name)
    try:
        return hook(**kwargs)
    except SceneconvError:
        raise
    except Exception as exc:
        plugin = _raised_in(exc, hook.get_hookimpls())
        raise PluginError(f"{path}: plugin {plugin!r} failed in {name}: "
                          f"{type(exc).__name__}: {exc}", plugin) from exc


def _raised_in(exc: BaseException, impls: Iterable[Any]) -> str:
    """The plugin whose hook implementation the traceback passes through (outermost)."""
    codes = {impl.function.__code__: impl.plugin_name for impl in impls}
    tb = exc.__traceback__
    while tb is not None:
        name = codes.get(tb.tb_frame.f_code)
        if name is not None:
            return name
        tb = tb.tb_next
    return "?"


def read_scene(
    path: str | Path,
    pm: SceneconvPluginManager | None = None,
    options: Options | dict[str, Any] | None = None,
    writer: Callable[[ConvertContext], MaWriter] | None = None,
    progress: ProgressCallback | None = None,
) -> ConvertContext:
    """Read and resolve ``path``; returns the filled context. With ``writer`` (making the
    .ma's writer for the context, as :func:`convert_file` does) plugins may write finished
    objects out as they go; without, nothing is written. ``progress(bytes_read,
    total_bytes)`` follows the reading (:data:`ProgressCallback`)."""
    pm = pm or make_plugin_manager()
    opts = _options(options)
    where = str(path)
    # (the plugins that run: not a --disable-d one, nor an opt-in one left off)
    report = ConversionReport(input=where, plugins=sorted(
        name for name, info in pm.infos.items() if info.enabled))
    ctx = ConvertContext(where, opts, report)
    ctx.writer = writer(ctx) if writer is not None else None
    registry = pm.handler_registry()
    # Without a callback there is no meter, and the reader does no bookkeeping for one.
    meter = _Meter(path, progress) if progress is not None else None
    blocks = read_blocks(path, ctx.problem, reader_grammar(registry),
                         meter.position if meter is not None else None, opts.encoding)
    try:
        for block in blocks:
            dispatch(block, registry, ctx)
            if meter is not None:
                meter.update()
        if meter is not None:
            meter.finish()
        call_hook(pm, "sceneconv_scene_built", where, scene=ctx.scene, ctx=ctx)
        if ctx.scene.nodes:
            # Every node of the scene, as `sceneconv info` lists them and the .ma holds
            # them: the file's objects and what plugins added (a camera's or light's
            # target, a bone's mesh), not only the objects (a count of objects said 7 for
            # a scene of 9 transforms).
            report.stats["nodes"] = len(ctx.scene.nodes)
    except InputError as exc:
        raise exc if exc.path else exc.with_path(where) from None
    finally:
        blocks.close()  # (closes the file at once when a handler raised)
    return ctx


def emit(ctx: ConvertContext, pm: SceneconvPluginManager, name: str) -> MaWriter:
    """Run every plugin's ``sceneconv_emit`` into the context's writer (a new one when the
    file was only read); returns it."""
    writer = ctx.writer or new_writer(ctx, name)
    call_hook(pm, "sceneconv_emit", ctx.path, scene=ctx.scene, writer=writer, ctx=ctx)
    write_pending_attrs(ctx, writer)
    return writer


def write_pending_attrs(ctx: ConvertContext, writer: MaWriter) -> None:
    """Write what plugins set with ``node.set_attr`` / ``node.set_shape_attr`` onto the
    transforms and shapes the plugins wrote; a node that was not written gets the
    problem ``output.no-such-node`` (the value is not dropped silently)."""
    for node in ctx.scene.nodes:
        for pending, name, what in ((node.attrs, node.maya_name, "transform"),
                                    (node.shape_attrs, node.shape_name, "shape")):
            if not pending:
                continue
            if not name or not writer.has_node(name):
                attrs = ", ".join(dict.fromkeys(p.attr for p in pending))
                ctx.problem(coded(f"{node.name}: {attrs} not written: the conversion wrote no"
                                  f" {what} for this node", "output.no-such-node"), node)
                continue
            block = writer.node(name)
            for p in pending:
                text = len(p.values) == 1 and isinstance(p.values[0], str)
                if p.declare:
                    short = p.attr.lstrip(".")
                    if text:
                        block.add_string_attr(p.declare, short)
                    else:
                        block.add_attr(p.declare, short, "double")
                if text:
                    block.set_string(p.attr, p.values[0])  # type: ignore[arg-type]
                else:
                    block.set(p.attr, *p.values, type=p.type)  # type: ignore[arg-type]


def new_writer(ctx: ConvertContext, name: str, spill_dir: str | Path | None = None) -> MaWriter:
    """The writer of one file: NaN/inf reported through ``ctx.problem`` (and written as 0),
    finished blocks spilled into ``spill_dir``."""
    return MaWriter(name, problem=ctx.problem, spill_dir=spill_dir)


def convert_file(
    src: str | Path,
    dst: str | Path,
    pm: SceneconvPluginManager | None = None,
    options: Options | dict[str, Any] | None = None,
    *,
    progress: ProgressCallback | None = None,
    verify: Callable[[Path, Path], None] | None = None,
    then: Callable[[Path], None] | None = None,
) -> ConversionReport:
    """Convert ``src`` (.ase) to ``dst`` (.ma).

    Raises :class:`~sceneconv.core.errors.InputError` (with ``path:line:col``) for bad
    input and :class:`~sceneconv.core.errors.PluginError` (naming the plugin) when a
    plugin crashes. On any error ``dst`` is left as it was. Returns the report
    (problems, unhandled keywords).

    ``progress(bytes_read, total_bytes)``, if given, is called as the input is read:
    first with 0, then about every 1 % of the file, last with the file's size (the
    output is written after that).

    The steps a command adds around the write (core knows neither Maya's checker nor the
    preview): ``verify(tmp, dst)`` is called with the finished temporary file before it
    replaces ``dst``, and raises (e.g. :class:`~sceneconv.core.errors.CheckError`) to
    leave ``dst`` as it was; ``then(dst)`` runs once ``dst`` is written.
    """
    pm = pm or make_plugin_manager()
    started = time.perf_counter()
    try:
        out_dir = Path(dst).parent
        out_dir.mkdir(parents=True, exist_ok=True)
        ctx = read_scene(src, pm, options,
                         writer=lambda c: new_writer(c, Path(dst).name, out_dir),
                         progress=progress)
        writer = emit(ctx, pm, Path(dst).name)
        ctx.scene.nodes = []  # what the writer holds is all that is left to write
        write_atomic(dst, writer.write,
                     verify=None if verify is None else lambda tmp: verify(tmp, Path(dst)),
                     replace_read_only=ctx.options.replace_read_only)
        if then is not None:
            then(Path(dst))
    except (SceneconvError, OSError):
        raise
    except RecursionError as exc:  # pragma: no cover - the reader and dispatch are iterative
        raise PluginError(f"{src}: a plugin recursed too deeply") from exc
    except Exception as exc:
        raise PluginError(f"{src}: internal error: {type(exc).__name__}: {exc}") from exc
    report = ctx.report
    report.output = str(dst)
    report.ok = True
    report.seconds = time.perf_counter() - started
    return report


def failure_report(src: str | Path, exc: Exception) -> ConversionReport:
    """The report of a file that failed, for batch summaries and ``--json``."""
    report = ConversionReport(input=str(src))
    if isinstance(exc, InputError):
        report.error = Problem(exc.message, exc.path or str(src), exc.line, exc.col, "error",
                               exc.code)
    else:
        code = "plugin.error" if isinstance(exc, PluginError) else "output.os-error"
        report.error = Problem(str(exc), str(src), severity="error", code=code)
    return report
