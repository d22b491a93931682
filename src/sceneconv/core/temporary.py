"""A new private file beside the output: what ``tempfile.mkstemp`` does, without it.

``tempfile`` imports ``shutil`` (and with it bz2, lzma, fnmatch) and ``random``: a few
milliseconds of every conversion's start (docs/benchmarks.md, start-up), for one file
name. :func:`make_temporary` makes the file the same way: created exclusively (never an
existing file or a symbolic link's target), readable and writable by its owner only,
named ``prefix`` + random letters + ``suffix``, retried on the rare clash.
"""

from __future__ import annotations

import os
from pathlib import Path

_FLAGS = (os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
          | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0))
_ATTEMPTS = 100


def make_temporary(folder: str | Path, prefix: str, suffix: str) -> tuple[int, str]:
    """``(fd, path)`` of a new file in ``folder``, mode 0600, open for reading and writing."""
    for _ in range(_ATTEMPTS):
        path = os.path.join(folder, f"{prefix}{os.urandom(6).hex()}{suffix}")
        try:
            return os.open(path, _FLAGS, 0o600), path
        except FileExistsError:
            continue
    raise FileExistsError(f"no unused temporary file name in {folder} after {_ATTEMPTS} tries")
