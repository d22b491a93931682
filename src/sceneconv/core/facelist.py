"""``*MESH_FACE_LIST`` -> :class:`FaceTable`: the exporter's layout fast, any other exactly.

Three readers, fastest first, each used only when it reads the body completely:

1. :func:`_exporter_faces`: the 3ds Max exporter's row layout, checked for the whole
   body at once, then every number in one integer parse (no per-row Python work);
2. a regex per row (``findall``), exact spacing first, then a tolerant one (no colon
   after the index, no AB/BC/CA, empty or missing smoothing and material id, several
   smoothing groups);
3. line by line, so that an unreadable row costs its ``path:line:col`` and is skipped.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from sceneconv.core.blocks import Block
from sceneconv.core.numeric import body_lines, line_pieces
from sceneconv.core.report import Position, ProblemSink, coded


@dataclass(slots=True)
class FaceTable:
    """``*MESH_FACE_LIST`` as arrays, rows in file order (index not yet applied)."""

    index: np.ndarray  # (F,) int64
    abc: np.ndarray  # (F, 3) int64 vertex indices
    smoothing: np.ndarray  # (F,) uint64 bit mask, bit g-1 for group g; 0 = none
    mtlid: np.ndarray  # (F,) int64, 0 where missing


# One face row. Tolerates: no colon after the index, no AB/BC/CA, empty or missing
# MESH_SMOOTHING, missing MESH_MTLID. Text between the known parts is skipped ([^*\n]*).
_FACE_PATTERN = (
    r"\*MESH_FACE[ \t]+(-?\d+)[ \t]*:?[ \t]*A:[ \t]*(-?\d+)[ \t]+B:[ \t]*(-?\d+)[ \t]+C:[ \t]*(-?\d+)"
    r"[^*\n]*(?:\*MESH_SMOOTHING[ \t]*([\d,]*))?[^*\n]*(?:\*MESH_MTLID[ \t]+(-?\d+))?[^*\n]*"
)


class _Pattern:
    """A regex compiled on first use: the regexes read only the face lists that
    :func:`_exporter_faces` does not, and compiling them costs ~1.5 ms of every start."""

    __slots__ = ("_args", "_compiled")

    def __init__(self, pattern: str, flags: int = 0) -> None:
        self._args = (pattern, flags)
        self._compiled: re.Pattern[str] | None = None

    def __getattr__(self, name: str):  # findall, match, pattern, ...
        if self._compiled is None:
            self._compiled = re.compile(*self._args)
        return getattr(self._compiled, name)


_FACE = _Pattern(_FACE_PATTERN)
# The 3ds Max exporter's exact spacing (EXP ``export.cpp``): a literal pattern that the
# regex engine runs ~30% faster; any other layout falls back to the tolerant one.
_FACE_EXPORTER = _Pattern(
    r"\*MESH_FACE +(\d+): +A: +(\d+) B: +(\d+) C: +(\d+) AB: +\d+ BC: +\d+ CA: +\d+\t "
    r"\*MESH_SMOOTHING ([\d,]*) ?\t\*MESH_MTLID (\d+)")
_FACE_ANY_CASE = _Pattern(_FACE_PATTERN + r"$", re.IGNORECASE)


def smoothing_mask(text: str) -> int:
    """``"1,3"`` -> 0b101. Groups are 1-based; empty and ``0`` mean "no group"."""
    mask = 0
    for part in re.split(r"[,\s]+", text.strip()):
        if part.isdigit():
            g = int(part)
            if 1 <= g <= 64:
                mask |= 1 << (g - 1)
    return mask


def _int_column(col: tuple[str, ...], default: str = "0") -> np.ndarray:
    # Joining and one C-level parse beats numpy's str -> int casting by ~10x.
    if "" in col:
        col = tuple(c or default for c in col)
    return np.fromstring(" ".join(col), dtype=np.int64, sep=" ")  # noqa: NPY201


# The exporter's face row, split at whitespace: 18 tokens, the labels at fixed places.
_ROW_TOKENS = 18
_LABEL_AT = ((0, b"*MESH_FACE"), (2, b"A:"), (4, b"B:"), (6, b"C:"), (8, b"AB:"), (10, b"BC:"),
             (12, b"CA:"), (14, b"*MESH_SMOOTHING"), (16, b"*MESH_MTLID"))
# index ("0:"), A, B, C, smoothing group, material id (AB/BC/CA are not read, as below).
_NUMBER_AT = (1, 3, 5, 7, 15, 17)


def _exporter_faces(body: str, n: int) -> FaceTable | None:
    """The face list in the 3ds Max exporter's layout (one smoothing group per face), all
    numbers in one integer parse; None for any other layout (the regexes read it).

    Every label must be in its place in every row, so each number is the one its slot
    names: a missing or extra token anywhere shifts the labels after it. A long list
    goes in pieces of whole lines, which bounds the memory its tokens take (about 60
    bytes of objects per token).
    """
    try:
        data = body.encode("ascii")
    except UnicodeEncodeError:
        return None
    if b"+" in data:  # (the regexes take no "+5")
        return None
    pieces = []
    for text in line_pieces(data):
        piece = _exporter_piece(text)
        if piece is None:
            return None
        pieces.append(piece)
    if not pieces:
        return None
    cols = pieces[0] if len(pieces) == 1 else np.concatenate(pieces, axis=1)
    if cols.shape[1] != n:
        return None
    # smoothing_mask of one group number: 0 (none) and anything beyond 1..64 give 0.
    smoothing = _GROUP_BIT.take(np.minimum(np.maximum(cols[4], 0), 65))
    return FaceTable(cols[0], cols[1:4].T.copy(), smoothing, cols[5])


def _exporter_piece(data: bytes) -> np.ndarray | None:
    """Whole exporter rows -> (6, rows) int64: index, A, B, C, smoothing group, material."""
    tokens = data.split()
    n = len(tokens) // _ROW_TOKENS
    if len(tokens) != _ROW_TOKENS * n or not n:
        return None
    for at, label in _LABEL_AT:
        if tokens[at::_ROW_TOKENS].count(label) != n:
            return None
    index = b" ".join(tokens[1::_ROW_TOKENS]) + b" "
    if index.count(b":") != n or index.count(b": ") != n:  # "0:": one colon, at the end
        return None
    columns = [index.replace(b":", b"")]
    columns.extend(b" ".join(tokens[at::_ROW_TOKENS]) for at in _NUMBER_AT[1:])
    del tokens
    try:  # (a smoothing list "1,2" does not parse: the regexes read it)
        ints = np.fromstring(b" ".join(columns), dtype=np.int64, sep=" ")  # noqa: NPY201
    except ValueError:
        return None
    return ints.reshape(6, n) if ints.size == 6 * n else None


_GROUP_BIT = np.array([0] + [1 << (g - 1) for g in range(1, 65)] + [0], dtype=np.uint64)


def faces(block: Block, problem: ProblemSink) -> FaceTable:
    body = block.raw or ""
    expected = body.count("*MESH_FACE")
    if expected:
        table = _exporter_faces(body, expected)
        if table is not None:
            return table
    return _regex_faces(block, body, expected, problem)


def _regex_faces(block: Block, body: str, expected: int, problem: ProblemSink) -> FaceTable:
    # Every "*" must belong to a face row's own keywords, else (lower case, stray text)
    # the slow path looks at each line.
    stars_ok = body.count("*") == (expected + body.count("*MESH_SMOOTHING")
                                   + body.count("*MESH_MTLID"))
    found = _FACE_EXPORTER.findall(body) if stars_ok else []
    if len(found) != expected:
        found = _FACE.findall(body) if stars_ok else []
    if len(found) != expected or not stars_ok:
        found = _faces_slow(block, problem)
    _report_missing(block, body, len(found), problem)
    if not found:
        empty = np.zeros(0, dtype=np.int64)
        return FaceTable(empty, np.zeros((0, 3), np.int64), empty.astype(np.uint64), empty)
    index, a, b, c, smooth, mtl = zip(*found)
    masks = {text: smoothing_mask(text) for text in set(smooth)}
    smoothing = np.fromiter(map(masks.__getitem__, smooth), dtype=np.uint64, count=len(smooth))
    # The five integer columns in one C-level parse.
    ints = _int_column(index + a + b + c + mtl).reshape(5, len(found))
    return FaceTable(ints[0].copy(), ints[1:4].T.copy(), smoothing, ints[4].copy())


def _report_missing(block: Block, body: str, n: int, problem: ProblemSink) -> None:
    """One warning per list for rows without ``*MESH_SMOOTHING`` (read as no group) or
    ``*MESH_MTLID`` (read as 0), at the first such row. (AB/BC/CA are optional in practice
    and not read, docs/format-notes.md ASE §7.)"""
    upper = body.upper()
    for keyword, meaning in (("*MESH_SMOOTHING", "no smoothing group"),
                             ("*MESH_MTLID", "material id 0")):
        missing = n - upper.count(keyword)
        if missing <= 0:
            continue
        first = next(((line, len(text.rstrip()) + 1) for line, _, text in body_lines(block)
                      if "*MESH_FACE" in text.upper() and keyword not in text.upper()),
                     (block.line, block.col))
        message = f"{missing} *MESH_FACE row(s) without {keyword}; read as {meaning}"
        if keyword == "*MESH_SMOOTHING":
            problem(coded(message, "mesh.face-no-smoothing"), Position(*first))
        else:
            problem(coded(message, "mesh.face-no-mtlid"), Position(*first))


# Known fields, then anything else starting with "*" (another writer's own fields).
_FACE_EXTRA = _Pattern(_FACE_PATTERN + r"(\*.*)$", re.IGNORECASE)
_TAIL_SMOOTHING = _Pattern(r"\*MESH_SMOOTHING[ \t]*([\d,]*)", re.IGNORECASE)
_TAIL_MTLID = _Pattern(r"\*MESH_MTLID[ \t]+(-?\d+)", re.IGNORECASE)


def _faces_slow(block: Block, problem: ProblemSink) -> list[tuple[str, ...]]:
    out = []
    extra: list[tuple[int, int, str]] = []  # rows with fields of their own
    for line, _, text in body_lines(block):
        row = text.strip()
        m = _FACE_ANY_CASE.match(row)
        if m is None:
            m = _FACE_EXTRA.match(row)
            if m is not None:
                found = _with_extra(m, line, text, extra)
                out.append(found)
                continue
            col = len(text) - len(text.lstrip()) + 1
            problem(coded(f"unreadable *MESH_FACE row {row[:60]!r}; face skipped",
                          "mesh.face-unreadable"),
                    Position(line, col))
            continue
        out.append(m.groups(default=""))
    if extra:
        line, col, what = extra[0]
        problem(coded(f"{len(extra)} *MESH_FACE row(s) with fields of another writer (first: "
                      f"{what[:40]!r}); ignored, the face is kept", "mesh.face-extra-fields"),
                Position(line, col))
    return out


def _with_extra(m: re.Match[str], line: int, text: str,
                extra: list[tuple[int, int, str]]) -> tuple[str, ...]:
    """A face row with unknown ``*`` fields: its known fields (smoothing and material id
    found after the unknown ones too); the unknown part is noted in ``extra``."""
    groups = list(m.groups(default=""))
    tail = groups.pop()
    rest = tail
    for at, pattern in ((4, _TAIL_SMOOTHING), (5, _TAIL_MTLID)):
        found = pattern.search(rest)
        if found is not None and not groups[at]:
            groups[at] = found.group(1)
            rest = rest[:found.start()] + rest[found.end():]
    col = text.find(tail) + 1 if tail in text else 1
    extra.append((line, col, rest.strip()))
    return tuple(groups)
