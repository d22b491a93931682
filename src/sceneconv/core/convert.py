"""One file through the whole pipeline: read -> dispatch -> resolve -> emit -> write.

The read path is one line: :func:`~sceneconv.core.source.open_ase` (bytes to text) ->
:func:`~sceneconv.core.reader.read_blocks` (text to blocks) -> optionally
:class:`~sceneconv.core.readahead.ReadAhead` (the same, in a helper process) ->
:func:`~sceneconv.core.dispatch.dispatch` (blocks to handlers).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from sceneconv.core import forking, tuning
from sceneconv.core.blocks import Block
from sceneconv.core.context import ConvertContext, Options
from sceneconv.core.dispatch import dispatch
from sceneconv.core.errors import CheckError, InputError, PluginError, SceneconvError
from sceneconv.core.manager import SceneconvPluginManager, make_plugin_manager
from sceneconv.core.reader import ReadPosition, read_blocks
from sceneconv.core.report import ConversionReport, Problem
from sceneconv.core.writer import MaWriter, write_atomic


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
                   parallel=opts.pop("parallel", None), encoding=opts.pop("encoding", None),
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


def _worth_reading_ahead(path: str | Path) -> bool:
    """Whether ``path`` is big enough for reading it ahead in a child to pay."""
    try:
        return os.path.getsize(path) >= tuning.READ_AHEAD_MIN_BYTES
    except OSError:
        return False  # the reader reports it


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
    report = ConversionReport(input=where, plugins=sorted(pm.infos))
    ctx = ConvertContext(where, opts, report)
    ctx.writer = writer(ctx) if writer is not None else None
    registry = pm.handler_registry()
    # The reader (or the read-ahead child, through ReadAhead) keeps meter.position up to
    # date; without a callback there is no meter and the reader does no such bookkeeping.
    meter = _Meter(path, progress) if progress is not None else None
    position = meter.position if meter is not None else None
    blocks: Iterable[Block]
    # (The file's size first: a small file's conversion never asks forking.available(),
    # whose answer costs an import of threading.)
    if opts.parallel is not False and (opts.parallel or _worth_reading_ahead(path)) and (
            forking.available()):
        from sceneconv.core import readahead  # (a small file's conversion needs none of it)

        blocks = ctx._ahead = readahead.ReadAhead(path, ctx.problem, registry.grammar,
                                                  registry.parses, position)
    else:
        blocks = read_blocks(path, ctx.problem, registry.grammar, position, opts.encoding)
    try:
        for block in blocks:
            dispatch(block, registry, ctx)
            if meter is not None:
                meter.update()
        if meter is not None:
            meter.finish()
        call_hook(pm, "sceneconv_scene_built", where, scene=ctx.scene, ctx=ctx)
    except InputError as exc:
        raise exc if exc.path else exc.with_path(where) from None
    finally:
        blocks.close()  # type: ignore[attr-defined]  # stops a read-ahead child at once
        ctx._ahead = None
    return ctx


def emit(ctx: ConvertContext, pm: SceneconvPluginManager, name: str) -> MaWriter:
    """Run every plugin's ``sceneconv_emit`` into the context's writer (a new one when the
    file was only read); returns it."""
    writer = ctx.writer or new_writer(ctx, name)
    call_hook(pm, "sceneconv_emit", ctx.path, scene=ctx.scene, writer=writer, ctx=ctx)
    return writer


def new_writer(ctx: ConvertContext, name: str, spill_dir: str | Path | None = None) -> MaWriter:
    """The writer of one file: NaN/inf reported through ``ctx.problem`` (and written as 0),
    two cores when the options allow, finished blocks spilled into ``spill_dir``."""
    return MaWriter(name, problem=ctx.problem, parallel=ctx.options.parallel is not False,
                    spill_dir=spill_dir)


def convert_file(
    src: str | Path,
    dst: str | Path,
    pm: SceneconvPluginManager | None = None,
    options: Options | dict[str, Any] | None = None,
    *,
    progress: ProgressCallback | None = None,
) -> ConversionReport:
    """Convert ``src`` (.ase) to ``dst`` (.ma).

    Raises :class:`~sceneconv.core.errors.InputError` (with ``path:line:col``) for bad
    input and :class:`~sceneconv.core.errors.PluginError` (naming the plugin) when a
    plugin crashes. On any error ``dst`` is left as it was. Returns the report
    (problems, unhandled keywords).

    ``progress(bytes_read, total_bytes)``, if given, is called as the input is read:
    first with 0, then about every 1 % of the file, last with the file's size (the
    output is written after that); the same with or without the read-ahead process.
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
        write_atomic(dst, writer.write, verify=_verifier(dst) if ctx.options.check else None)
        if ctx.options.preview:
            from sceneconv.preview import write_preview

            write_preview(dst, Path(dst).with_suffix(".png"))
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


def _verifier(dst: str | Path) -> Callable[[Path], None]:
    """``write_atomic``'s check of the finished temporary file (``convert --check``):
    raises :class:`~sceneconv.core.errors.CheckError` at the first problem of
    ``sceneconv check --strict``, located in ``dst``."""

    def verify(tmp: Path) -> None:
        from sceneconv.maya.check import check_file

        errors = check_file(tmp, strict=True).errors
        if errors:
            first = errors[0]
            more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
            raise CheckError(f"the output fails sceneconv check: {first.message}{more}",
                             str(dst), first.line)

    return verify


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
