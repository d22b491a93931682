"""Bytes -> text: encoding detection, the ASE header check, universal newlines.

The file is never read whole: :func:`open_ase` returns a text stream that the reader
pulls in chunks, so memory stays bounded by the largest top-level block.
"""

from __future__ import annotations

import codecs
import io
from pathlib import Path
from typing import BinaryIO, TextIO

from sceneconv.core.errors import NotAseError

HEADER = "*3DSMAX_ASCIIEXPORT"


def _latin1_fallback(err: UnicodeError) -> tuple[str, int]:
    # Old exporters write the Windows ANSI code page, not UTF-8. A byte that is not valid
    # UTF-8 is decoded as Latin-1 instead of failing: every byte maps to one character,
    # so names survive (then get sanitised) and positions stay right.
    if not isinstance(err, UnicodeDecodeError):
        raise err
    return err.object[err.start : err.end].decode("latin-1"), err.end


codecs.register_error("sceneconv-latin1", _latin1_fallback)


def detect_encoding(head: bytes) -> str:
    """Pick the codec from the first bytes (BOM, or NUL bytes that betray UTF-16)."""
    if head.startswith(codecs.BOM_UTF8):
        return "utf-8-sig"
    if head.startswith(codecs.BOM_UTF16_LE):
        return "utf-16"
    if head.startswith(codecs.BOM_UTF16_BE):
        return "utf-16"
    if len(head) >= 4 and head[0] == ord("*") and head[1] == 0 and head[2] != 0 and head[3] == 0:
        return "utf-16-le"  # UTF-16 without BOM, little endian: "*\0" ...
    if len(head) >= 4 and head[0] == 0 and head[1] == ord("*") and head[2] == 0:
        return "utf-16-be"
    return "utf-8"


def check_header(head: bytes, path: str) -> None:
    """Refuse files that share the extension but are something else, with a clear reason."""
    if not head.strip():
        raise NotAseError("empty file: not a 3ds Max ASCII export", path, 1, 1)
    if head.startswith(b"ASEF"):
        raise NotAseError(
            "this is an Adobe Swatch Exchange file (ASEF), not a 3ds Max ASCII export", path, 1, 1
        )
    if head.startswith(b"\x89PNG"):
        raise NotAseError("this is a PNG image, not a 3ds Max ASCII export", path, 1, 1)
    encoding = detect_encoding(head)
    text = head.decode(encoding, errors="replace").lstrip("\ufeff \t\r\n")
    if not text.upper().startswith(HEADER):
        if b"\0" in head and not encoding.startswith("utf-16"):
            raise NotAseError("binary file, not a 3ds Max ASCII export", path, 1, 1)
        raise NotAseError(
            f"not a 3ds Max ASCII export: the file must start with {HEADER}", path, 1, 1
        )


def open_ase(path: str | Path) -> TextIO:
    """Open ``path`` as text after checking it is an ASE file. CRLF and CR become LF."""
    raw: BinaryIO = open(path, "rb")  # noqa: SIM115 - handed to the TextIOWrapper
    try:
        head = raw.read(4096)
        check_header(head, str(path))
        raw.seek(0)
        return io.TextIOWrapper(
            raw, encoding=detect_encoding(head), errors="sceneconv-latin1", newline=None
        )
    except BaseException:
        raw.close()
        raise

