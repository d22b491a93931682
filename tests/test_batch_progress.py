"""The batch progress bar: on a terminal (a real pseudo-terminal here), never with -q or
--json, and never when stderr is not a terminal; the summary table after a batch; the
bytes bar of the file being converted (one input, or a batch in one process)."""

from __future__ import annotations

import json
import os
import re
import select
import subprocess
import sys
from pathlib import Path

from support.corpus import corpus
from support.posix import import_or_skip

pty = import_or_skip("pty")  # (a real pseudo-terminal: POSIX only)

GOLDEN = Path(__file__).parent / "data" / "golden"
SLOW = Path(__file__).parent / "data" / "plugins" / "slow"


def _on_a_terminal(tmp_path: Path, *extra: str) -> tuple[int, str, str]:
    """Run a 3-file batch with stderr on a pseudo-terminal: (exit code, terminal text, stdout)."""
    return _terminal(["convert", str(GOLDEN), "--out-dir", str(tmp_path / "out"), "--force",
                      "--plugins-dir", str(SLOW), *extra], SCENECONV_TEST_SLOW="0.2")


def _terminal(argv: list[str], **env: str) -> tuple[int, str, str]:
    """Run ``sceneconv ARGV`` with stderr on a pseudo-terminal: (exit code, terminal text,
    stdout)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "sceneconv", *argv], stderr=slave,
                            stdout=subprocess.PIPE, env={**os.environ, "COLUMNS": "100", **env})
    os.close(slave)
    seen = b""
    while True:
        ready, _, _ = select.select([master], [], [], 30)
        if not ready:
            break
        try:
            chunk = os.read(master, 65536)
        except OSError:  # the other side closed
            break
        if not chunk:
            break
        seen += chunk
    stdout = proc.stdout.read().decode()  # type: ignore[union-attr]
    proc.wait(timeout=60)
    os.close(master)
    return proc.returncode, seen.decode(errors="replace"), stdout


def test_a_terminal_shows_files_done_of_total(tmp_path):
    code, screen, _ = _on_a_terminal(tmp_path)
    assert code == 0
    assert "0/3" in screen and "2/3" in screen and "files" in screen and "ETA" in screen
    assert "hierarchy_mirror.ase" in screen  # the file being converted
    assert "wrote" in screen and "converted" in screen  # lines above it, the table after


def test_no_bar_with_quiet_or_json(tmp_path):
    code, screen, _ = _on_a_terminal(tmp_path, "-q")
    assert code == 0 and "files" not in screen and "wrote" not in screen
    code, screen, stdout = _on_a_terminal(tmp_path, "--json")
    assert code == 0 and "0/3" not in screen
    assert json.loads(stdout)["summary"]["converted"] == 3


def test_no_bar_when_stderr_is_not_a_terminal_and_a_summary_table(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "sceneconv", "convert", str(GOLDEN),
                           "--out-dir", str(tmp_path / "out")], capture_output=True, text=True)
    assert proc.returncode == 0
    assert "0/3" not in proc.stderr and "\x1b[" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert sum(line.startswith("wrote ") for line in lines) == 3
    header = next(i for i, line in enumerate(lines) if "converted" in line and "unchanged" in line)
    assert "3" in lines[header + 2] and "slowest:" in proc.stderr


# -- the bytes bar of the file being converted ------------------------------------------

SLOW_READ = Path(__file__).parent / "data" / "plugins" / "slow_read"
#: 2.3 MB, 70 top-level objects: slow_read pauses after each, so the bar is seen moving.
BIG = "kgca/fbx/newMan.ASE"
OTHER = "gfootball/stadiums/goals.ase"


#: What a live display sends first (it hides the cursor); the messages alone never do.
LIVE = "\x1b[?25l"


def _plain(screen: str) -> str:
    return re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", screen)


def _bytes_shown(screen: str) -> set[str]:
    """The byte counts the bar showed for the 2.3 MB file ("1.7" of "1.7/2.3 MB")."""
    return set(re.findall(r"(\d+\.\d)/2\.3 MB", _plain(screen)))


def _one_big_file(tmp_path: Path, *extra: str) -> tuple[int, str, str]:
    return _terminal(["convert", str(corpus(BIG)), "-o", str(tmp_path / "out.ma"),
                      "--plugins-dir", str(SLOW_READ), *extra], SCENECONV_TEST_SLOW_READ="0.02")


def test_one_file_on_a_terminal_shows_its_bytes_read(tmp_path):
    code, screen, _ = _one_big_file(tmp_path)
    assert code == 0
    shown = _bytes_shown(screen)
    assert "2.3" in shown and len(shown) >= 4, shown  # it moved, and it got to the end
    assert "newMan.ASE" in screen and "/s" in screen  # the file, the speed
    assert "files" not in screen  # one file: no files bar
    assert LIVE in screen and "wrote" in screen


def test_no_bytes_bar_with_quiet_json_or_a_pipe(tmp_path):
    code, screen, _ = _one_big_file(tmp_path, "-q")
    assert code == 0 and not _bytes_shown(screen) and LIVE not in screen
    code, screen, stdout = _one_big_file(tmp_path, "--json")
    assert code == 0 and not _bytes_shown(screen) and LIVE not in screen
    assert json.loads(stdout)["summary"]["converted"] == 1
    proc = subprocess.run([sys.executable, "-m", "sceneconv", "convert", str(corpus(BIG)),
                           "-o", str(tmp_path / "out.ma"), "--plugins-dir", str(SLOW_READ)],
                          capture_output=True, text=True,
                          env={**os.environ, "SCENECONV_TEST_SLOW_READ": "0.01"})
    assert proc.returncode == 0 and proc.stderr.startswith("wrote ")
    assert not _bytes_shown(proc.stderr) and "\x1b[" not in proc.stderr


def _two_files(tmp_path: Path, jobs: str) -> tuple[int, str, str]:
    return _terminal(["convert", str(corpus(BIG)), str(corpus(OTHER)), "-j", jobs,
                      "--out-dir", str(tmp_path / "out"), "--plugins-dir", str(SLOW_READ)],
                     SCENECONV_TEST_SLOW_READ="0.02")


def test_a_batch_in_one_process_shows_both_bars(tmp_path):
    code, screen, _ = _two_files(tmp_path, "1")
    assert code == 0
    assert "0/2" in _plain(screen) and "files" in screen
    assert len(_bytes_shown(screen)) >= 4


def test_a_batch_on_several_processes_shows_the_files_bar_alone(tmp_path):
    code, screen, _ = _two_files(tmp_path, "2")
    assert code == 0
    assert "0/2" in _plain(screen) and "files" in screen
    assert not _bytes_shown(screen)
