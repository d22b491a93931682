"""The command line's terminal output: message lines and tables, on stderr or stdout.

On a terminal (or with ``FORCE_COLOR`` set) lines are styled by rich; anywhere else - a
log, a pipe, a batch farm's output - they are plain text written as is, and rich is not
imported for them. Tables always go through rich; off a terminal nothing limits their
width, so they are never cut or wrapped at rich's default of 80 columns. A line's text is
never read as markup: what a message quotes from the input (a node name, a path with
brackets or backslashes) prints as it is.
"""

from __future__ import annotations

import io
import os
import sys
from typing import IO, TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rich.console import Console as RichConsole

#: A piece of a message line: text, or (text, rich style).
Piece = str | tuple[str, str]

#: The width rich lays out a table in when no terminal limits it.
_UNLIMITED = 100_000


def never_fail_on_encoding() -> None:
    """Make stdout and stderr write what their encoding cannot hold as backslash escapes
    (``\\uc0c1``) instead of raising: a cp1252 console printing ``상자.ase`` must not turn
    a finished conversion into a crash."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is None:  # (not a text file: None, or a test's stand-in)
            continue
        try:
            reconfigure(errors="backslashreplace")
        except (ValueError, io.UnsupportedOperation):  # closed, or detached
            pass


def _is_terminal(stream: IO[str] | None) -> bool:
    try:
        return stream is not None and bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


class Console:
    """Lines and tables for one stream (looked up at each use: tests swap ``sys.stderr``).

    ``rich_console``: print through this rich console (the progress bars' own, so that
    lines appear above the bars).
    """

    def __init__(self, stderr: bool = False, rich_console: RichConsole | None = None) -> None:
        self.stderr = stderr
        self._rich = rich_console

    @property
    def stream(self) -> IO[str]:
        return sys.stderr if self.stderr else sys.stdout

    def styled(self) -> bool:
        return (self._rich is not None or _is_terminal(self.stream)
                or bool(os.environ.get("FORCE_COLOR")))

    def rich(self) -> RichConsole:
        """The rich console, made on first use. (Imported here: rich is a measurable part
        of a small conversion's start-up, docs/benchmarks.md, and off a terminal only a
        table needs it.)"""
        if self._rich is None:
            from rich.console import Console as RichConsole

            self._rich = RichConsole(
                stderr=self.stderr, emoji=False, highlight=False,
                width=None if _is_terminal(self.stream) else _UNLIMITED)
        return self._rich

    def line(self, *pieces: Piece) -> None:
        """One message line, its pieces side by side."""
        if self.styled():
            from rich.text import Text

            self.rich().print(Text.assemble(*pieces), soft_wrap=True)
            return
        self._write("".join(p if isinstance(p, str) else p[0] for p in pieces) + "\n")

    def table(self, table: Any) -> None:
        """A rich table (or any rich renderable)."""
        self.rich().print(table)

    def _write(self, text: str) -> None:
        stream = self.stream
        try:
            stream.write(text)
            stream.flush()
        except BrokenPipeError:
            # The reader is gone (``sceneconv plugins | head -1``): as rich does, point the
            # stream at /dev/null, so that the flush at exit does not fail again, and stop.
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, stream.fileno())
            raise SystemExit(1) from None
