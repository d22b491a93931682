"""The Windows-like simulation CI runs the portable tests under (tests/support/winsim):
it really removes what Windows lacks, and a batch with --out-dir and -j works under it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

WINSIM = Path(__file__).parent / "support" / "winsim"
GOLDEN = Path(__file__).parent / "data" / "golden"

_PROBE = """
import multiprocessing, os, signal
try:
    import fcntl
    print("fcntl")
except ImportError:
    pass
for name in ("fork", "memfd_create", "mkfifo"):
    if hasattr(os, name):
        print("os." + name)
for name in ("SIGKILL", "SIGHUP", "SIGALRM", "SIGUSR1", "setitimer"):
    if hasattr(signal, name):
        print("signal." + name)
print(multiprocessing.get_start_method(), multiprocessing.get_all_start_methods())
"""


def _env() -> dict[str, str]:
    path = os.pathsep.join([str(WINSIM), *filter(None, [os.environ.get("PYTHONPATH")])])
    return {**os.environ, "PYTHONPATH": path}


def test_the_simulation_removes_what_windows_lacks():
    out = subprocess.run([sys.executable, "-c", _PROBE], env=_env(), capture_output=True,
                         text=True, check=True).stdout.split("\n")
    assert out[:-1] == ["spawn ['spawn']"], out


def test_a_parallel_out_dir_batch_and_its_rerun_work_under_it(tmp_path):
    cmd = [sys.executable, "-m", "sceneconv", "convert", str(GOLDEN), "--out-dir",
           str(tmp_path / "out"), "-j", "2", "-q"]
    first = subprocess.run(cmd, env=_env(), capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    again = subprocess.run([*cmd[:-1], "--json"], env=_env(), capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert '"status": "converted"' not in again.stdout  # (all unchanged: the manifest held)
    assert list((tmp_path / "out").glob("*.ma"))
