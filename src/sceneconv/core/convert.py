"""One file through the whole pipeline: read -> dispatch -> resolve -> emit -> write."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from sceneconv.core import forking, readahead
from sceneconv.core.context import ConvertContext, Options
from sceneconv.core.dispatch import dispatch
from sceneconv.core.errors import InputError, PluginError, SceneconvError
from sceneconv.core.manager import SceneconvPluginManager, make_plugin_manager
from sceneconv.core.reader import read_blocks
from sceneconv.core.report import ConversionReport, Problem
from sceneconv.core.writer import MaWriter, write_atomic


def _options(options: Options | dict[str, Any] | None) -> Options:
    if options is None:
        return Options()
    if isinstance(options, Options):
        return options
    opts = dict(options)
    return Options(up_axis=opts.pop("up_axis", "y"), strict=bool(opts.pop("strict", False)),
                   parallel=opts.pop("parallel", None), plugin=opts)


def read_scene(
    path: str | Path,
    pm: SceneconvPluginManager | None = None,
    options: Options | dict[str, Any] | None = None,
) -> ConvertContext:
    """Read and resolve ``path`` without writing anything; returns the filled context."""
    pm = pm or make_plugin_manager()
    opts = _options(options)
    report = ConversionReport(input=str(path), plugins=sorted(pm.infos))
    ctx = ConvertContext(str(path), opts, report)
    registry = pm.handler_registry()
    pm.hook.sceneconv_begin(ctx=ctx)
    if opts.parallel is not False and forking.available() and (
            opts.parallel or readahead.worth_it(path)):
        blocks = readahead.read_blocks_ahead(path, ctx.sink, registry.prefetches)
    else:
        blocks = read_blocks(path, ctx.sink)
    try:
        for block in blocks:
            dispatch(block, registry, ctx)
        pm.hook.sceneconv_scene_built(scene=ctx.scene, ctx=ctx)
    except InputError as exc:
        raise exc if exc.path else exc.with_path(str(path)) from None
    finally:
        blocks.close()  # stops a read-ahead child at once when a handler failed
    return ctx


def render(ctx: ConvertContext, pm: SceneconvPluginManager, name: str) -> str:
    writer = MaWriter(name, on_problem=ctx.problem,  # NaN/inf: reported, written as 0
                      parallel=ctx.options.parallel is not False)
    pm.hook.sceneconv_emit(scene=ctx.scene, writer=writer, ctx=ctx)
    return writer.render()


def convert_file(
    src: str | Path,
    dst: str | Path,
    pm: SceneconvPluginManager | None = None,
    options: Options | dict[str, Any] | None = None,
) -> ConversionReport:
    """Convert ``src`` (.ase) to ``dst`` (.ma).

    Raises :class:`~sceneconv.core.errors.InputError` (with ``path:line:col``) for bad
    input and :class:`~sceneconv.core.errors.PluginError` when a plugin crashes. On any
    error ``dst`` is left as it was. Returns the report (problems, unhandled keywords).
    """
    pm = pm or make_plugin_manager()
    started = time.perf_counter()
    try:
        ctx = read_scene(src, pm, options)
        text = render(ctx, pm, Path(dst).name)
    except SceneconvError:
        raise
    except RecursionError as exc:  # pragma: no cover - the reader and dispatch are iterative
        raise PluginError(f"{src}: a plugin recursed too deeply") from exc
    except Exception as exc:
        raise PluginError(f"{src}: internal error in a plugin: {type(exc).__name__}: {exc}") from exc
    write_atomic(dst, text)
    report = ctx.report
    report.output = str(dst)
    report.ok = True
    pm.hook.sceneconv_finish(report=report, ctx=ctx)
    report.seconds = time.perf_counter() - started
    return report


def failure_report(src: str | Path, exc: Exception) -> ConversionReport:
    """The report of a file that failed, for batch summaries and ``--json``."""
    report = ConversionReport(input=str(src))
    if isinstance(exc, InputError):
        report.error = Problem(exc.message, exc.path or str(src), exc.line, exc.col, "error")
    else:
        report.error = Problem(str(exc), str(src), severity="error")
    return report
