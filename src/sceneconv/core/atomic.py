"""Writing a file so that a failure never leaves it half-written or clobbered.

:func:`write_atomic` writes beside the target into a temporary file of its own (made by
:func:`tempfile.mkstemp`: created exclusively, never an existing file or a link's
target) and moves it over the target in one :func:`os.replace`: a process that fails or is
killed leaves the target as it was. The file is not forced to disk (``fsync``) before the
move: that wait is most of a small file's conversion on a common disk, and what it
protects against, a power cut losing the newest data, a batch repairs by itself (an
``--out-dir`` run records each output's size and hash, and converts again an output that
no longer matches).
The temporary file's name is short whatever the target's (``.sceneconv-PID-XXXXXXXX.tmp``,
so that a long output name does not pass the OS's name limit) and carries the writer's
process id: one left behind by a process that was killed is removed by the next process
that writes into the folder (:func:`remove_stale_temporaries`). :func:`copy_atomic` copies
a file the same way (a texture into a Maya project).
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TextIO

#: A process that writes many files into one folder looks for killed runs' temporary
#: files there at its first write and then at most this often: the look reads the whole
#: folder, so at every write a batch of N files into one folder would read N² entries.
STALE_SCAN_SECONDS = 60.0
#: Where a process cannot be asked whether it runs (Windows: ``os.kill(pid, 0)`` sends
#: CTRL_C_EVENT there), a temporary file untouched for this long is taken as left
#: behind; Windows refuses to remove one its writer still holds open anyway.
STALE_AGE_SECONDS = 600.0

#: ``.sceneconv-<pid>-<random>.tmp``, and the ``.<output name>.<pid>.<random>.tmp`` of
#: earlier versions: write_atomic's temporary files.
_TEMPORARY = re.compile(r"\.(?:sceneconv-(\d+)-|.+\.(\d+)\.)[A-Za-z0-9_]{6,}\.tmp")
#: Folder -> when this process last removed stale temporaries there (time.monotonic()).
_SCANNED: dict[str, float] = {}


class ReadOnlyTarget(PermissionError):
    """The target exists and is read-only: left as it was (Perforce keeps files that are
    not checked out read-only; Windows refuses to replace them, POSIX would not)."""



def plain_mode(target: Path) -> int:
    """The permission bits a plain ``open(target, "w")`` leaves: the existing file's, else
    0666 minus the umask. mkstemp makes its file private (0600), so a file written through
    one (an output, a preview) gets these before it is renamed into place: colleagues who
    can read the folder can read it."""
    try:
        return target.stat().st_mode & 0o777
    except FileNotFoundError:
        umask = os.umask(0)  # (the only way to read it: set it, and set it back at once)
        os.umask(umask)
        return 0o666 & ~umask

def write_atomic(path: str | Path, text: str | Callable[[TextIO], None],
                 verify: Callable[[Path], None] | None = None,
                 replace_read_only: bool = False) -> None:
    """Write ``text`` (a string, or a function writing to a text stream, e.g.
    :meth:`~sceneconv.core.writer.MaWriter.write`) to ``path``, UTF-8 with ``\\n`` line
    ends, so that a failure never leaves a partial or clobbered file and no temporary
    file behind.

    ``verify``, when given, is called with the finished temporary file before it replaces
    the target; if it raises, the target is left as it was (``convert --check``).

    A read-only target raises :class:`ReadOnlyTarget` before anything is written, on every
    OS alike, unless ``replace_read_only``: then it is replaced (keeping its mode).
    """
    target = Path(path)
    try:
        read_only = not (target.stat().st_mode & stat.S_IWUSR)
    except FileNotFoundError:
        read_only = False
    if read_only and not replace_read_only:
        raise ReadOnlyTarget(errno.EACCES, "the file is read-only (checked in? give"
                             " --replace-read-only to replace it)", str(target))
    with _beside(target) as (fd, tmp):
        mode = plain_mode(target)
        os.chmod(tmp, mode | stat.S_IWUSR)  # (read-only only once in place: see below)
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            if isinstance(text, str):
                f.write(text)
            else:
                text(f)
        if verify is not None:
            verify(Path(tmp))
        if read_only:  # (Windows refuses to replace a read-only file)
            os.chmod(target, mode | stat.S_IWUSR)
        os.replace(tmp, target)
        if not mode & stat.S_IWUSR:  # a read-only file replaced stays read-only
            os.chmod(target, mode)


def copy_atomic(src: str | Path, path: str | Path) -> None:
    """Copy the bytes of ``src`` to ``path`` as :func:`write_atomic` writes: through a
    temporary file beside it, moved over it whole, so that a reader (another worker
    process placing the same file, Maya) never sees a partial file. The copy gets a
    plain file's mode (:func:`plain_mode`), not ``src``'s."""
    target = Path(path)
    with _beside(target) as (fd, tmp):
        os.chmod(tmp, plain_mode(target))
        with os.fdopen(fd, "wb") as out, open(src, "rb") as f:
            shutil.copyfileobj(f, out, 1 << 20)
        os.replace(tmp, target)


@contextlib.contextmanager
def _beside(target: Path) -> Iterator[tuple[int, str]]:
    """A new temporary file for ``target`` (:func:`_temporary`): its descriptor and path,
    removed again if the block fails (whatever the failure: a kill aside, nothing is left)."""
    fd, tmp = _temporary(target)
    try:
        yield fd, tmp
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _temporary(target: Path) -> tuple[int, str]:
    """A new temporary file for ``target`` (its folder made if need be, and cleared of
    killed runs' temporaries): its descriptor and path."""
    target.parent.mkdir(parents=True, exist_ok=True)
    _clean_folder(target.parent)
    return tempfile.mkstemp(suffix=".tmp", prefix=f".sceneconv-{os.getpid()}-",
                            dir=target.parent)


def _clean_folder(folder: Path) -> None:
    """:func:`remove_stale_temporaries` for a write into ``folder``: at this process's
    first write there, and again once :data:`STALE_SCAN_SECONDS` have passed."""
    key = os.path.abspath(folder)
    now = time.monotonic()
    last = _SCANNED.get(key)
    if last is not None and now - last < STALE_SCAN_SECONDS:
        return
    _SCANNED[key] = now
    remove_stale_temporaries(folder)


def remove_stale_temporaries(folder: Path) -> list[Path]:
    """Remove the temporary files of writes whose process no longer runs; returns them."""
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMPORARY.fullmatch(entry.name)
        if m is None or _writer_may_run(int(m.group(1) or m.group(2)), entry):
            continue
        try:
            os.unlink(entry.path)
            removed.append(Path(entry.path))
        except OSError:  # gone meanwhile, held open by its writer, or not ours to remove
            pass
    return removed


def _writer_may_run(pid: int, entry: os.DirEntry[str]) -> bool:
    """Whether the process that made this temporary file may still be writing it."""
    if pid == os.getpid():
        return True
    if os.name == "nt":
        try:
            return time.time() - entry.stat().st_mtime < STALE_AGE_SECONDS
        except OSError:
            return True
    try:
        os.kill(pid, 0)  # signal 0: only asks whether the process exists
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # another user's process, or nothing we can tell: keep its file
    return True
