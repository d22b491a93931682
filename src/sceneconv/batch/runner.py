"""Converting the files of a batch: in this process or in worker processes, in input
order, stopping cleanly on SIGINT/SIGTERM (and Ctrl-Break on Windows).

A signal raises :class:`Stopped` in the main process. With one process the file in
flight is abandoned (its temporary file is removed: ``write_atomic``); with worker
processes, which ignore both signals, the files in flight are finished and reported,
and the ones not started are cancelled.
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from sceneconv.batch.steps import Steps
from sceneconv.core.convert import convert_file, failure_report
from sceneconv.core.errors import InputError, PluginError, UsageError
from sceneconv.core.manager import SceneconvPluginManager, make_plugin_manager

if TYPE_CHECKING:
    import multiprocessing.context
    from concurrent.futures import Future

    from sceneconv.core.context import Options
    from sceneconv.core.report import ConversionReport

T = TypeVar("T")

#: (report, outcome, message): outcome "ok", "input", "plugin" or "os".
Result = tuple["ConversionReport", str, str]


class Stopped(BaseException):
    """SIGINT or SIGTERM arrived (a BaseException, as KeyboardInterrupt: no ``except
    Exception`` on the way swallows it)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class _Signals:
    """What the handler of :func:`stop_on_signals` must know: whether a recording is under
    way (``depth``), and a signal that came during one (``pending``)."""

    depth = 0
    pending: int | None = None


#: The signals that stop a batch: Ctrl-C, a kill, and on Windows Ctrl-Break.
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGBREAK")
                     if hasattr(signal, name))
#: How long the main process waits on a worker's result before it looks at signals again.
#: Why: on Windows before Python 3.14 a wait without a timeout cannot be interrupted, so a
#: Ctrl-C would only be seen once the file in flight finished.
RESULT_POLL_SECONDS = 0.2


def wait_result(fut: Future[T]) -> T:
    """``fut.result()``, waiting in short steps so that a signal handler runs meanwhile."""
    from concurrent.futures import TimeoutError as FuturesTimeout

    while True:
        try:
            return fut.result(timeout=RESULT_POLL_SECONDS)
        except FuturesTimeout:
            continue


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """SIGINT and SIGTERM raise :class:`Stopped` (once: a second signal acts as if no
    handler were installed, so a second Ctrl-C ends the process at once); inside
    :func:`signals_deferred` they raise it when that block ends."""

    def handler(signum: int, frame: Any) -> None:
        for s in STOP_SIGNALS:
            signal.signal(s, signal.SIG_DFL)
        if _Signals.depth:
            _Signals.pending = signum
            return
        raise Stopped(signum)

    old = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        _Signals.pending = None


@contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold a SIGINT/SIGTERM back while the block runs (recording a finished file: its
    status and its manifest line must both happen, or neither); one that came meanwhile
    raises :class:`Stopped` as the block ends. A flag, not ``pthread_sigmask``: with worker
    processes the executor's thread may be the one the signal is delivered to."""
    _Signals.depth += 1
    try:
        yield
    finally:
        _Signals.depth -= 1
    if not _Signals.depth and _Signals.pending is not None:
        signum, _Signals.pending = _Signals.pending, None
        raise Stopped(signum)


def _debug() -> bool:
    return bool(os.environ.get("SCENECONV_DEBUG"))


_WORKER_PM: SceneconvPluginManager | None = None


def worker_python(executable: str = sys.executable) -> str | None:
    """The Python a worker process must run when this process is not one: inside Maya's
    GUI ``sys.executable`` is Maya itself (``maya.exe``, ``Maya.app/Contents/MacOS/Maya``),
    and starting workers with it would open Maya again; its ``mayapy`` beside it is the
    Python to use. None: ``sys.executable`` is a Python."""
    exe = Path(executable)
    if not exe.stem.lower().startswith("maya") or exe.stem.lower().startswith("mayapy"):
        return None
    for folder in (exe.parent, exe.parent.parent / "bin"):  # (macOS keeps mayapy in bin/)
        for name in ("mayapy.exe", "mayapy"):
            if (folder / name).is_file():
                return str(folder / name)
    raise UsageError(f"-j: this Python is {executable}, which is not a Python; no mayapy"
                     " found beside it to run the worker processes (use -j 1)")


def worker_context() -> multiprocessing.context.BaseContext:
    """The multiprocessing context the worker pool starts its processes with: the
    platform's default, run by :func:`worker_python` inside Maya."""
    import multiprocessing

    context = multiprocessing.get_context()
    python = worker_python()
    if python is not None:
        context = multiprocessing.get_context("spawn")
        context.set_executable(python)
    return context


def init_worker(plugin_kwargs: dict[str, list[str]]) -> None:
    """A worker process: its own plugin manager (one cannot be pickled), built from the
    same names; the main process alone answers SIGINT/SIGTERM."""
    for s in STOP_SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    global _WORKER_PM
    _WORKER_PM = make_plugin_manager(**plugin_kwargs)


def convert_one(src: Path, dst: Path, options: Options, steps: Steps = Steps(),
                pm: SceneconvPluginManager | None = None,
                progress: Callable[[int, int], None] | None = None) -> Result:
    """Convert one file; returns (report, outcome, message). Module level so that worker
    processes can run it. ``progress``: ``convert_file``'s (bytes read, total)."""
    pm = pm or _WORKER_PM
    try:
        report = convert_file(src, dst, pm, options, progress=progress,
                              verify=steps.verify(), then=steps.then())
    except InputError as exc:
        return failure_report(src, exc), "input", str(exc)
    except PluginError as exc:
        # A traceback cannot cross from a worker process: with SCENECONV_DEBUG it travels
        # as text in the message.
        message = str(exc)
        if _debug():
            import traceback  # (only then: its imports cost every run ~3 ms)

            message += "\n" + "".join(traceback.format_exception(exc)).rstrip()
        return failure_report(src, exc), "plugin", message
    except OSError as exc:
        return failure_report(src, exc), "os", f"{src}: cannot write {dst}: {exc.strerror or exc}"
    return report, "ok", ""


def run_local(pairs: list[tuple[Path, Path]], options: Options, steps: Steps,
              pm: SceneconvPluginManager, jobs: int, plugin_kwargs: dict[str, list[str]],
              done: Callable[[int, Result], None],
              on_bytes: Callable[[int, int, int], None] | None = None) -> None:
    """Convert ``pairs``, calling ``done(index, result)`` in input order. Raises
    :class:`Stopped` after the files in flight are reported. ``on_bytes(index, bytes
    read, total)`` follows the reading of each file, with one process only (a callback
    cannot reach into worker processes)."""
    if jobs <= 1:
        for i, (src, dst) in enumerate(pairs):
            progress = None if on_bytes is None else partial(on_bytes, i)
            done(i, convert_one(src, dst, options, steps, pm, progress))
        return
    # (the worker pool's modules, about 10 ms of imports, only for a run that has workers)
    from concurrent.futures import ProcessPoolExecutor

    pool = ProcessPoolExecutor(max_workers=jobs, initializer=init_worker,
                               initargs=(plugin_kwargs,), mp_context=worker_context())
    futures: list[Future[Result]] = []
    reported = 0
    try:
        futures = [pool.submit(convert_one, s, d, options, steps) for s, d in pairs]
        for fut in futures:
            result = wait_result(fut)
            with signals_deferred():  # a signal in between would report this file twice
                done(reported, result)
                reported += 1
    except Stopped:
        for fut in futures:
            fut.cancel()
        pool.shutdown(wait=True)
        for i in range(reported, len(futures)):  # those in flight finished: report them
            fut = futures[i]
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                done(i, fut.result())
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
