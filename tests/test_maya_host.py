"""Running inside Maya's Python and on Windows: the entry points never end the host's
process, ``-j`` starts its workers with ``mayapy`` (never Maya itself), and a batch's wait
for its workers can be interrupted (Ctrl-C, Ctrl-Break)."""

from __future__ import annotations

import sys
import types
from concurrent.futures import Future, ThreadPoolExecutor
from concurrent.futures import TimeoutError as FuturesTimeout
from pathlib import Path

import pytest

from sceneconv.batch import runner
from sceneconv.core.errors import UsageError


def _touch(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("")
    return path


@pytest.mark.parametrize("layout", [("bin/maya.exe", "bin/mayapy.exe"),  # Windows
                                    ("bin/maya", "bin/mayapy"),  # Linux
                                    ("Maya.app/Contents/MacOS/Maya",  # macOS
                                     "Maya.app/Contents/bin/mayapy")])
def test_workers_started_from_maya_s_gui_run_mayapy(tmp_path: Path, layout) -> None:
    gui, mayapy = (tmp_path / p for p in layout)
    _touch(gui)
    _touch(mayapy)
    assert runner.worker_python(str(gui)) == str(mayapy)


def test_a_python_runs_its_own_workers(tmp_path: Path) -> None:
    assert runner.worker_python(sys.executable) is None
    assert runner.worker_python(str(_touch(tmp_path / "bin" / "mayapy"))) is None


def test_maya_without_mayapy_beside_it_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="no mayapy"):
        runner.worker_python(str(_touch(tmp_path / "bin" / "maya.exe")))


def test_waiting_for_a_worker_polls_so_signals_are_seen(monkeypatch) -> None:
    calls: list[float | None] = []

    class Slow(Future):
        def result(self, timeout=None):  # type: ignore[override]
            calls.append(timeout)
            if len(calls) < 3:
                raise FuturesTimeout()
            return "done"

    assert runner.wait_result(Slow()) == "done"
    assert calls == [runner.RESULT_POLL_SECONDS] * 3  # never an endless wait
    with ThreadPoolExecutor(1) as pool:  # a real future
        assert runner.wait_result(pool.submit(lambda: 7)) == 7


def test_ctrl_break_stops_a_batch_where_windows_has_it() -> None:
    import signal

    assert signal.SIGINT in runner.STOP_SIGNALS and signal.SIGTERM in runner.STOP_SIGNALS
    assert (getattr(signal, "SIGBREAK", None) in runner.STOP_SIGNALS) == hasattr(signal, "SIGBREAK")


def test_the_console_script_returns_inside_maya(monkeypatch, capsys) -> None:
    """``sceneconv.cli.run`` ends a console process with ``os._exit``; called from Maya's
    script editor it must return instead (if it did not, this test process would end)."""
    from sceneconv import __version__, cli

    monkeypatch.setitem(sys.modules, "maya", types.ModuleType("maya"))
    monkeypatch.setattr(sys, "argv", ["sceneconv", "--version"])
    assert cli.run() is None
    assert __version__ in capsys.readouterr().out
