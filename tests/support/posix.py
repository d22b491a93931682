"""Skips for tests that need a POSIX-only API: they skip, with the reason, on Windows and
under the Windows-like simulation (tests/support/winsim), instead of failing."""

from __future__ import annotations

import os
import signal

import pytest

_WHY = "POSIX only: needs {} (not on Windows, nor under tests/support/winsim)"


def requires(what: str, available: bool) -> pytest.MarkDecorator:
    """Skip unless ``available``, saying that the test needs ``what``."""
    return pytest.mark.skipif(not available, reason=_WHY.format(what))


#: SIGKILL a process (a kill that runs no handler at all: Windows has no signal for it).
sigkill = requires("signal.SIGKILL", hasattr(signal, "SIGKILL"))
#: A named pipe made with os.mkfifo.
mkfifo = requires("os.mkfifo", hasattr(os, "mkfifo"))
#: SIGINT/SIGTERM delivered to a running process, whose handler runs (on Windows,
#: send_signal(SIGTERM) terminates it and SIGINT cannot be sent to a process).
signals = requires("SIGINT/SIGTERM delivered to another process",
                   hasattr(signal, "SIGKILL") and hasattr(os, "fork"))
#: SIGALRM timers (signal.setitimer).
itimer = requires("signal.setitimer (SIGALRM)", hasattr(signal, "setitimer"))
#: os.fork and memfd_create (the helper processes of one file's read).
fork = requires("os.fork", hasattr(os, "fork"))


def import_or_skip(name: str) -> object:
    """``import name`` at a test module's top, or skip the module saying why."""
    return pytest.importorskip(name, reason=_WHY.format(f"the {name} module"))
