"""What the command line prints, as a user sees it: plain lines off a terminal, styled ones
on a terminal, the quoted input never read as markup, tables at full width when nobody's
screen limits them, and no crash on a console that cannot encode a file's name."""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.console import Console

GOLDEN = Path(__file__).parent / "data" / "golden"
GROUP = GOLDEN / "group.ase"  # nodes CrateA, CrateB
AWKWARD = ["[red]not markup[/red]", "C:\\models\\crate.ase", "ends in a backslash\\",
           "[bold]x", "[link=http://x]y", "list[0]", "emoji :smile:", "tab\there"]


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture
def no_forced_colour(monkeypatch):
    for name in ("FORCE_COLOR", "TTY_COMPATIBLE", "TTY_INTERACTIVE", "NO_COLOR", "COLUMNS"):
        monkeypatch.delenv(name, raising=False)


@pytest.mark.parametrize("text", AWKWARD)
def test_off_a_terminal_a_line_is_its_text(no_forced_colour, monkeypatch, text):
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    Console(stderr=True).line(("error", "red"), f" {text}")
    assert stream.getvalue() == f"error {text}\n"


@pytest.mark.parametrize("text", AWKWARD)
def test_on_a_terminal_a_line_is_styled_and_its_text_kept(no_forced_colour, monkeypatch, text):
    stream = _Terminal()
    monkeypatch.setattr(sys, "stderr", stream)
    Console(stderr=True).line(("error", "red"), f" {text}")
    got = stream.getvalue()
    assert "\x1b[31merror\x1b[0m" in got  # (red)
    assert text.replace("\t", " " * 7) in got or text in got


def test_forced_colour_styles_a_pipe(monkeypatch):
    monkeypatch.setenv("FORCE_COLOR", "1")
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    Console(stderr=True).line(("wrote", "green"), " out.ma")
    assert "\x1b[32mwrote\x1b[0m out.ma" in stream.getvalue()


def test_messages_quote_names_as_they_are(no_forced_colour, tmp_path, capsys):
    src = tmp_path / "[red]odd[bold] C\\crate.ase"
    shutil.copy(GROUP, src)
    out = tmp_path / "[b]out.ma"
    assert main(["convert", str(src), "-o", str(out)]) == 0
    assert capsys.readouterr().err.startswith(f"wrote {out}  (")
    assert main(["convert", str(tmp_path / "[missing].ase")]) == 2
    assert f"{tmp_path / '[missing].ase'}" in capsys.readouterr().err


def _long_named(tmp_path: Path, name: str) -> Path:
    src = tmp_path / "long.ase"
    src.write_text(GROUP.read_text().replace('"CrateA"', f'"{name}"'))
    return src


def test_tables_are_not_cut_at_80_columns_off_a_terminal(no_forced_colour, tmp_path, capsys):
    name = "Crate_" + "x" * 120 + "[tail]"
    assert main(["info", str(_long_named(tmp_path, name))]) == 0
    out = capsys.readouterr().out
    assert name in out  # whole, on one line
    assert max(len(line) for line in out.splitlines()) > 120
    assert main(["plugins"]) == 0
    plugins = capsys.readouterr().out
    assert "GEOMOBJECT/MESH/MESH_VERTEX_LIST" in plugins and "…" not in plugins


def _run_cli(env: dict[str, str], *argv: str) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([sys.executable, "-m", "sceneconv", *argv], capture_output=True,
                          env={**os.environ, **env}, timeout=120)


@pytest.mark.parametrize("force_colour", ["", "1"])
def test_a_cp1252_console_prints_a_korean_file_name(tmp_path, force_colour):
    src = tmp_path / "상자.ase"
    shutil.copy(GROUP, src)
    env = {"PYTHONIOENCODING": "cp1252", "FORCE_COLOR": force_colour}
    proc = _run_cli(env, "convert", str(src))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "상자.ma").is_file()
    assert b"\\uc0c1\\uc790.ma" in proc.stderr
    proc = _run_cli(env, "info", str(src))  # (a table, through rich)
    assert proc.returncode == 0, proc.stderr
    proc = _run_cli(env, "convert", str(src), "--json", "-o", str(tmp_path / "b.ma"))
    assert proc.returncode == 0
    assert json.loads(proc.stdout)["files"][0]["input"] == str(src)


def test_a_closed_pipe_ends_quietly(tmp_path):
    """``sceneconv plugins | head -1``: no traceback when the reader goes away."""
    proc = subprocess.run(f"'{sys.executable}' -m sceneconv convert '{GROUP}' "
                          f"'{GOLDEN / 'hierarchy_mirror.ase'}' --out-dir '{tmp_path}' "
                          "--dry-run | head -c 1", shell=True, capture_output=True, timeout=120)
    assert b"Traceback" not in proc.stderr
