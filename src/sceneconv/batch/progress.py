"""Rich progress bars on a terminal: for a batch, files done / total, the file being
converted next and the time left; for the file being converted, its bytes read, the
speed and the time left. Only when stderr is a terminal and neither ``-q`` nor
``--json`` was given (a log, a pipe or a JSON consumer gets no bar).

The bytes bar comes from ``convert_file(..., progress=)``, which this process sees only
for the files it converts itself: with ``-j N`` (N > 1) or ``--scheduler`` there is the
files bar alone. The files bar needs more than one file to convert; a single file under
:data:`ONE_FILE_MIN_BYTES` gets no bar at all.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sceneconv.batch.run import Item


def wanted(args: Any) -> bool:
    stream = sys.stderr
    try:
        return bool(stream.isatty()) and not args.quiet and not args.json
    except (AttributeError, ValueError):
        return False


#: A single input smaller than this is converted in a fraction of a second: its bar would
#: only flash, and rich's live display costs more start-up than converting it (importing
#: rich.progress and rich.live, a refresh thread), so :meth:`Bar.start` draws none.
ONE_FILE_MIN_BYTES = 1 << 20


def _size(item: Item) -> int:
    try:
        return os.path.getsize(item.src)
    except OSError:  # (the conversion reports it)
        return 0


class Bar:
    """The bars of a batch, in one live display at the bottom of the terminal; each
    finished file's lines print above it (through :attr:`console`). Until :meth:`start`
    knows the files, and for one small file, there is no display (``live`` is None) and
    every method does nothing."""

    def __init__(self, console: Any) -> None:
        self.console = console
        self.live: Any = None
        self.progress: Any = None  # (the files bar and the bytes bar: made by start)
        self.bytes: Any = None
        self.task: Any = None
        self.file_task: Any = None
        self.current: Item | None = None  # the file the bytes bar is about
        self.todo: list[Item] = []

    def start(self, todo: list[Item]) -> None:
        self.todo = todo
        if not todo or (len(todo) == 1 and _size(todo[0]) < ONE_FILE_MIN_BYTES):
            return
        self._make()
        if len(todo) > 1:
            self.task = self.progress.add_task(self._name(0), total=len(todo))
        self.live.start()

    def _make(self) -> None:
        from rich.console import Group
        from rich.live import Live
        from rich.progress import (BarColumn, DownloadColumn, MofNCompleteColumn, Progress,
                                   TextColumn, TimeElapsedColumn, TimeRemainingColumn,
                                   TransferSpeedColumn)

        console = self.console
        self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                 MofNCompleteColumn(), TextColumn("files"),
                                 TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=console)
        self.bytes = Progress(TextColumn("{task.description}"), BarColumn(), DownloadColumn(),
                              TransferSpeedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                              console=console)
        # The two Progress objects are drawn by this Live, never started themselves.
        self.live = Live(Group(self.progress, self.bytes), console=console, transient=True,
                         refresh_per_second=10)

    def _name(self, i: int) -> str:
        from rich.markup import escape

        return escape(self.todo[i].src.name) if i < len(self.todo) else "done"

    def advance(self) -> None:
        """A file is finished (call it before printing the file's lines)."""
        if self.live is None:
            return
        if self.file_task is not None:  # until the next file's first bytes
            self.bytes.update(self.file_task, visible=False)
            self.current = None
        if self.task is None:
            return
        done = sum(1 for t in self.todo if t.status not in ("planned",))
        self.progress.update(self.task, completed=done, description=self._name(done))

    def on_bytes(self, item: Item, read: int, total: int) -> None:
        """``convert_file``'s progress for ``item``: a new file resets the bytes bar; once
        everything is read the output is being written, and the bar says so."""
        if self.live is None:
            return
        from rich.markup import escape

        name = escape(item.src.name)
        if 0 < total <= read:
            name = f"{name} (writing)"
        if item is not self.current:
            self.current = item
            if self.file_task is None:
                self.file_task = self.bytes.add_task(name, total=total, completed=read)
            else:
                self.bytes.reset(self.file_task, total=total, completed=read, description=name,
                                 visible=True)
        else:
            self.bytes.update(self.file_task, completed=read, description=name)

    def stop(self) -> None:
        if self.live is not None and self.live.is_started:
            self.live.stop()
