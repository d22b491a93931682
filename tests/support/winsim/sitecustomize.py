"""A Windows-like Python on Linux, for CI: put this folder on PYTHONPATH and every Python
started with it (the test run, the CLI subprocesses the tests start, spawned workers) lacks
what Windows lacks, so code that needs a POSIX-only API fails here as it would there.

Removed: ``fcntl``, ``termios``, ``pty``, ``tty``, ``resource`` (import fails);
``os.fork``, ``os.forkpty``, ``os.memfd_create``, ``os.mkfifo``, ``os.killpg``,
``os.register_at_fork``; every ``signal`` name Windows' ``signal`` has not (SIGKILL,
SIGHUP, SIGALRM, SIGUSR1, ``setitimer``, ``pthread_sigmask``...). multiprocessing has only
``spawn``, its default. ``Popen.kill()`` and ``Process.kill()`` still work, as they do on
Windows (TerminateProcess), though ``signal.SIGKILL`` is gone.

Not simulated: paths (drive letters, backslashes, case-insensitive names), ``sys.platform``
and ``os.name``, Windows' file-sharing rules (an open file cannot be renamed over), console
code pages. The real Windows CI is the judge of those.

``SCENECONV_WINSIM=1`` is set for the processes that run under it (tests may say why they
skip)."""

from __future__ import annotations

import os
import signal
import sys

os.environ["SCENECONV_WINSIM"] = "1"

for _name in ("fcntl", "termios", "pty", "tty", "resource"):
    sys.modules[_name] = None  # type: ignore[assignment]  # (import raises ImportError)

for _name in ("fork", "forkpty", "memfd_create", "mkfifo", "killpg", "register_at_fork"):
    if hasattr(os, _name):
        delattr(os, _name)

# What Windows' signal module has (CPython's signalmodule.c, MS_WINDOWS builds; SIGBREAK
# and CTRL_*_EVENT are Windows' own and Linux has no value for them).
_WINDOWS_SIGNAL = {
    "SIGABRT", "SIGFPE", "SIGILL", "SIGINT", "SIGSEGV", "SIGTERM", "SIG_DFL", "SIG_IGN",
    "NSIG", "signal", "getsignal", "default_int_handler", "raise_signal", "set_wakeup_fd",
    "strsignal", "valid_signals", "Signals", "Handlers", "Sigmasks",
}
for _name in [n for n in vars(signal) if not n.startswith("_") and n not in _WINDOWS_SIGNAL]:
    delattr(signal, _name)


def _terminate_process(self: object) -> None:
    # Windows' Popen.kill() is TerminateProcess: no signal name needed.
    if getattr(self, "returncode", None) is None:
        try:
            os.kill(self.pid, 9)  # type: ignore[attr-defined]
        except ProcessLookupError:
            pass


import subprocess  # noqa: E402  (after the removals: it reads nothing of them at import)

subprocess.Popen.kill = _terminate_process  # type: ignore[method-assign]

import multiprocessing  # noqa: E402
import multiprocessing.context as _mpc  # noqa: E402
import multiprocessing.popen_spawn_posix as _spawn  # noqa: E402

for _name in ("fork", "forkserver"):
    _mpc._concrete_contexts.pop(_name, None)  # type: ignore[attr-defined]
_mpc.DefaultContext.get_all_start_methods = lambda self: ["spawn"]  # type: ignore[method-assign]
multiprocessing.get_all_start_methods = lambda: ["spawn"]  # (bound at its import)
multiprocessing.set_start_method("spawn", force=True)
_spawn.Popen.kill = lambda self: self._send_signal(9)  # type: ignore[attr-defined]
