"""The CLI's console (cli._Console) prints exactly what a rich console prints.

When rich would style nothing (the stream is not a terminal), the CLI writes its lines
without importing rich; these tests hold that output against rich's own, byte for byte,
for the messages the CLI makes (its markup around escaped text of every kind) and for
text rich reads in its own ways (escapes, tags, control characters, tabs, wide
characters, lines longer than the console).
"""

from __future__ import annotations

import io
import random
import sys

import pytest
from rich.console import Console
from rich.markup import escape as rich_escape

from sceneconv import cli

RICH_ENV = ("FORCE_COLOR", "TTY_COMPATIBLE", "TTY_INTERACTIVE", "NO_COLOR", "COLUMNS",
            "LINES", "JUPYTER_COLUMNS", "JUPYTER_LINES")

TEXTS = [
    "", " ", "plain", "scene.ase", "/tmp/out dir/a b.ma", "trailing spaces   ", "  leading",
    "C:\\models\\crate.ase", "ends in a backslash\\", "two\\\\", "\\[red]", "a\\[b",
    "[red]not markup[/red]", "[/]", "[/red]", "[bold]x", "[@click]x[/]", "[link=http://x]y",
    "[#ff0000]hex", "a [ b ] c", "[", "]", "[]", "[1]", "[A]", "[a", "list[0]", "x[i]=y[j]",
    "tab\there", "\tlead", "bell\x07 bs\x08 vt\x0b ff\x0c cr\r end", "esc\x1b[31m red",
    "nul\x00 del\x7f", "line one\nline two", "\n", "ends\n", "\n\nblank lines\n\n",
    "\u00e9t\u00e9 na\u00efve", "\u6f22\u5b57\u30ab\u30ca", "emoji \U0001F600 :smile:",
    "zero\u200bwidth", "combining e\u0301", "nbsp\u00a0x", "line\u2028sep", "ctl\x85",
    "x" * 79, "x" * 80, "x" * 81, "word " * 30, "w" * 200 + " tail",
    "*NODE_NAME \"Box\\\"01\"", "'quoted' and \"double\"", "%s %d {0}",
]


@pytest.fixture
def plain_env(monkeypatch):
    for name in RICH_ENV:
        monkeypatch.delenv(name, raising=False)


def _messages(text: str) -> list[tuple[str, dict]]:
    """The CLI's message shapes around ``text`` (see cli._print_summary, _collect, main)."""
    e = cli.escape(text)
    return [
        (e, {"highlight": False, "soft_wrap": True}),
        (f"[green]wrote[/green] {e}  (2 nodes, 2 meshes, 2 faces, 0.01 s)",
         {"highlight": False, "soft_wrap": True}),
        (f"  [yellow]warning[/yellow] {e}", {"highlight": False, "soft_wrap": True}),
        (f"[red]plugin error[/red] {e} (set SCENECONV_DEBUG=1 for a traceback)",
         {"highlight": False, "soft_wrap": True}),
        ("[red]error[/red] " + e, {"highlight": False, "soft_wrap": True}),
        ("error " + e, {"highlight": False, "soft_wrap": True}),
        (f"  {len(text)} keyword path(s) no plugin handled:", {}),
        (f"  ... and {len(text)} more warnings (see --json)", {}),
        ("interrupted", {}),
        # raw text as markup, with every print mode
        (text, {}),
        (text, {"highlight": False}),
        (text, {"soft_wrap": True}),
        (text, {"highlight": False, "soft_wrap": True}),
    ]


def _printed(make, markup: str, kwargs: dict, monkeypatch, stderr: bool) -> tuple[str, str]:
    """(what was written, the exception raised or "") for one print."""
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr" if stderr else "stdout", stream)
    console = make()
    try:
        console.print(markup, **kwargs)
    except Exception as exc:  # noqa: BLE001 - both must raise alike (rich's MarkupError)
        return stream.getvalue(), f"{type(exc).__name__}: {exc}"
    return stream.getvalue(), ""


def _check(markup: str, kwargs: dict, monkeypatch, stderr: bool = True) -> cli._Console:
    expected = _printed(lambda: Console(stderr=stderr, emoji=False), markup, kwargs,
                        monkeypatch, stderr)
    made: list[cli._Console] = []

    def make() -> cli._Console:
        made.append(cli._Console(stderr=stderr))
        return made[-1]

    got = _printed(make, markup, kwargs, monkeypatch, stderr)
    assert got == expected, (markup, kwargs)
    return made[0]


def test_escape_is_rich_escape():
    for text in TEXTS:
        assert cli.escape(text) == rich_escape(text), text


@pytest.mark.parametrize("stderr", [True, False])
def test_the_cli_messages_print_as_rich_prints_them(plain_env, monkeypatch, stderr):
    for text in TEXTS:
        for markup, kwargs in _messages(text):
            _check(markup, kwargs, monkeypatch, stderr)


@pytest.mark.parametrize("columns", ["1", "20", "45", "80", "300", "x"])
def test_the_console_width_is_rich_s(plain_env, monkeypatch, columns):
    monkeypatch.setenv("COLUMNS", columns)
    for text in TEXTS:
        for markup, kwargs in _messages(text):
            _check(markup, kwargs, monkeypatch)


def test_random_text_prints_as_rich_prints_it(plain_env, monkeypatch):
    rng = random.Random(20240611)
    alphabet = list("abcXYZ019 _-./:*\"'") + ["[", "]", "\\", "/", "@", "#", "=", "\t", "\n",
                                             "\r", "\x07", "\x1b", "\u00e9", "\u6f22",
                                             "\U0001F600", "red", "green", "[red]",
                                             "[/red]", "[/]", "[/green]", "[yellow]"]
    for _ in range(1500):
        text = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 40)))
        for markup, kwargs in (_messages(text)[1], _messages(text)[6], (text, {}),
                               (text, {"highlight": False, "soft_wrap": True})):
            _check(markup, kwargs, monkeypatch)


def test_plain_lines_do_not_need_rich(plain_env, monkeypatch):
    """The lines a conversion prints go out without a rich console (the point of it)."""
    for markup, kwargs in _messages("/data/scene 01.ase")[:9]:
        assert _check(markup, kwargs, monkeypatch)._rich is None, markup


def test_a_terminal_or_forced_colour_goes_to_rich(plain_env, monkeypatch):
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.setattr(sys, "stderr", Tty())
    assert not cli._Console(stderr=True)._plain
    for name, value in (("FORCE_COLOR", "1"), ("FORCE_COLOR", ""), ("TTY_COMPATIBLE", "1"),
                        ("TTY_INTERACTIVE", "0")):
        monkeypatch.setattr(sys, "stderr", io.StringIO())
        monkeypatch.setenv(name, value)
        assert not cli._Console(stderr=True)._plain
        for markup, kwargs in _messages("scene.ase")[:3]:
            _check(markup, kwargs, monkeypatch)
        monkeypatch.delenv(name)


def test_tables_go_to_rich(plain_env, monkeypatch):
    from rich.table import Table

    def table() -> Table:
        t = Table(title="t")
        t.add_column("a")
        t.add_row("x")
        return t

    stream = io.StringIO()
    monkeypatch.setattr(sys, "stdout", stream)
    cli._Console().print(table())
    got = stream.getvalue()
    stream.seek(0)
    stream.truncate()
    Console(emoji=False).print(table())
    assert got == stream.getvalue() and got
