"""Bytes -> text: encoding detection, legacy code pages, the ASE header check, universal
newlines.

The file is never read whole: :func:`open_ase` returns a text stream that the reader
pulls in chunks, so memory stays bounded by the largest top-level block.

Which codec decodes a file: its byte-order mark if it has one (UTF-8, UTF-16), else the
``encoding`` asked for (``--encoding cp949``), else UTF-8. Without an ``encoding``, bytes
that are not UTF-8 are decoded as cp1252 (3ds Max's Western default: old exporters write
the Windows ANSI code page), one character a byte, and the file gets one ``input.not-utf8``
problem that names ``--encoding``. Bytes the asked-for codec cannot decode become U+FFFD,
one a byte, with one ``input.undecodable`` problem. Decoding never fails, and every
undecodable byte stays one character, so the reader's line:col positions stay right.
"""

from __future__ import annotations

import codecs
import contextvars
import io
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from sceneconv.core.errors import NotAseError
from sceneconv.core.report import Located, Position, ProblemSink, coded

HEADER = "*3DSMAX_ASCIIEXPORT"
#: What bytes that are not UTF-8 are taken for when no encoding is given.
FALLBACK = "cp1252"

# cp1252 as Windows decodes it: Python's codec leaves 0x81, 0x8D, 0x8F, 0x90 and 0x9D
# undefined, MultiByteToWideChar maps them to the C1 controls of the same value. Every
# byte then has exactly one character, so decoding never fails and positions stay right.
_CP1252 = "".join(bytes([b]).decode("cp1252", "ignore") or chr(b) for b in range(256))

_ERRORS = "sceneconv-ase"


@dataclass(slots=True)
class _Decoding:
    """How one open file decodes, and the first byte its codec could not."""

    codec: str
    #: Undecodable bytes are cp1252 (True: UTF-8 by default, or cp1252 asked for) or U+FFFD.
    as_cp1252: bool
    #: The problem code when an undecodable byte is met, None: none (cp1252's five).
    code: str | None
    saw_bad: bytes = b""


# The decoding of the file whose stream is being read in this thread (or task): the codec
# error handler is one global function, the stream sets this around each read.
_current: contextvars.ContextVar[_Decoding | None] = contextvars.ContextVar(
    "sceneconv_decoding", default=None)


def _undecodable(err: UnicodeError) -> tuple[str, int]:
    if not isinstance(err, UnicodeDecodeError):
        raise err
    bad = err.object[err.start : err.end]
    state = _current.get()
    if state is not None and not state.saw_bad:
        state.saw_bad = bytes(bad)
    if state is None or state.as_cp1252:
        return "".join(_CP1252[b] for b in bad), err.end
    return "\ufffd" * len(bad), err.end


codecs.register_error(_ERRORS, _undecodable)


def check_encoding(name: str) -> str:
    """``name`` as Python's codecs know it (``"CP949"`` -> ``"cp949"``); LookupError for a
    name that is no codec, or no text codec."""
    info = codecs.lookup(name)
    if not getattr(info, "_is_text_encoding", True):
        raise LookupError(f"{name!r} is not a text encoding")
    return info.name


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


def _decoding(head: bytes, encoding: str | None) -> _Decoding:
    detected = detect_encoding(head)
    if detected != "utf-8" or encoding is None:  # (a byte-order mark says it all)
        utf8 = detected.startswith("utf-8")
        return _Decoding(detected, as_cp1252=utf8,
                         code="input.not-utf8" if utf8 else "input.undecodable")
    codec = check_encoding(encoding)
    if codec == FALLBACK:
        return _Decoding(codec, as_cp1252=True, code=None)
    return _Decoding(codec, as_cp1252=False, code="input.undecodable")


def check_header(head: bytes, path: str, encoding: str | None = None) -> None:
    """Refuse files that share the extension but are something else, with a clear reason."""
    if not head.strip():
        raise NotAseError("empty file: not a 3ds Max ASCII export", path, 1, 1)
    if head.startswith(b"ASEF"):
        raise NotAseError(
            "this is an Adobe Swatch Exchange file (ASEF), not a 3ds Max ASCII export", path, 1, 1
        )
    if head.startswith(b"\x89PNG"):
        raise NotAseError("this is a PNG image, not a 3ds Max ASCII export", path, 1, 1)
    codec = _decoding(head, encoding).codec
    text = head.decode(codec, errors="replace").lstrip("\ufeff \t\r\n")
    if not text.upper().startswith(HEADER):
        if b"\0" in head and not codec.startswith("utf-16"):
            raise NotAseError("binary file, not a 3ds Max ASCII export", path, 1, 1)
        raise NotAseError(
            f"not a 3ds Max ASCII export: the file must start with {HEADER}", path, 1, 1
        )


def locate_undecodable(path: str | Path, codec: str) -> Position:
    """Where the first byte ``codec`` cannot decode is, as the reader counts (universal
    newlines, characters): Position(0, 0) when that cannot be said (UTF-16, whose
    newline bytes may be half of another character) or none is found. Read again from the
    start, only for a file that has such a byte."""
    if codec.startswith("utf-16"):
        return Position(0, 0)
    line = 1
    with open(path, "rb") as f:
        carry = b""
        while True:
            chunk = f.read(1 << 20)
            data = carry + chunk
            # Cut after a newline: 0x0A is never part of another character in UTF-8 or
            # the double-byte code pages (cp932, cp936, cp949, cp950), whose second bytes
            # are 0x40 and above.
            cut = len(data) if not chunk else data.rfind(b"\n") + 1
            piece, carry = data[:cut], data[cut:]
            try:
                piece.decode(codec)
            except UnicodeDecodeError as exc:
                before = piece[: exc.start]
                line += before.count(b"\n") + before.count(b"\r") - before.count(b"\r\n")
                start = max(before.rfind(b"\n"), before.rfind(b"\r")) + 1
                # (utf-8-sig drops a leading mark, as the reader's stream does)
                col = len(before[start:].decode(codec, errors=_ERRORS)) + 1
                return Position(line, col)
            line += piece.count(b"\n") + piece.count(b"\r") - piece.count(b"\r\n")
            if not chunk:
                return Position(0, 0)


class AseText(io.TextIOWrapper):
    """The text of one ASE file: a TextIOWrapper whose reads decode as :func:`open_ase`
    chose, and report the first undecodable byte once, through ``problem``."""

    def __init__(self, raw: BinaryIO, decoding: _Decoding, path: str,
                 problem: ProblemSink | None) -> None:
        super().__init__(raw, encoding=decoding.codec, errors=_ERRORS,  # type: ignore[arg-type]
                         newline=None)
        self._decoding = decoding
        self._path = path
        self._problem = problem
        self._reported = False

    def read(self, size: int | None = -1) -> str:
        token = _current.set(self._decoding)
        try:
            text = super().read(size)
        finally:
            _current.reset(token)
        self._report()
        return text

    def readline(self, size: int | None = -1) -> str:  # type: ignore[override]
        token = _current.set(self._decoding)
        try:
            text = super().readline(size if size is not None else -1)
        finally:
            _current.reset(token)
        self._report()
        return text

    def __next__(self) -> str:
        line = self.readline()
        if not line:
            raise StopIteration
        return line

    def _report(self) -> None:
        d = self._decoding
        if self._reported or not d.saw_bad or d.code is None:
            return
        self._reported = True  # (once a file, before the sink may raise for --strict)
        if self._problem is None:
            return
        shown = " ".join(f"0x{b:02X}" for b in d.saw_bad[:4])
        at: Located = locate_undecodable(self._path, d.codec)
        if d.code == "input.not-utf8":
            self._problem(coded(
                f"bytes that are not UTF-8 (first: {shown}); the file is read as {FALLBACK}, "
                "3ds Max's Western default: if it was exported in another code page, give "
                "--encoding NAME (cp949 Korean, cp932 Japanese, cp936 Chinese, cp1251 "
                "Cyrillic, ...)", "input.not-utf8"), at)
        else:
            self._problem(coded(
                f"bytes that are not {d.codec} (first: {shown}); each became U+FFFD: check "
                "--encoding", "input.undecodable"), at)


def open_ase(path: str | Path, encoding: str | None = None,
             problem: ProblemSink | None = None) -> AseText:
    """Open ``path`` as text after checking it is an ASE file. CRLF and CR become LF.

    ``encoding``: the code page of a file without byte-order mark (None: UTF-8, bytes that
    are not UTF-8 read as cp1252). ``problem`` hears, once, of the first undecodable byte
    (``input.not-utf8``, ``input.undecodable``), located at its line:col. LookupError for
    an ``encoding`` that is no text codec (see :func:`check_encoding`)."""
    raw: BinaryIO = open(path, "rb")  # noqa: SIM115 - handed to the TextIOWrapper
    try:
        head = raw.read(4096)
        check_header(head, str(path), encoding)
        raw.seek(0)
        return AseText(raw, _decoding(head, encoding), str(path), problem)
    except BaseException:
        raw.close()
        raise
