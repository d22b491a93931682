"""Bulk numeric lists -> numpy arrays, fast path first, exact positions on failure.

Fast paths: the whole body of a list goes through one C-level parse, as integers when
it is 3ds Max's ``%.4f`` layout (:func:`_fixed_point`), else as floats. Only when that
fails or the row count does not add up does the slow path walk the body line by line, so
a bad row costs its ``path:line:col`` and is skipped (reported), never a silent shift of
every later row. Face lists, with their labels, are read by :mod:`sceneconv.core.facelist`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import TypeVar

import numpy as np

from sceneconv.core.blocks import Block, not_a_number
from sceneconv.core.report import Position, ProblemSink, coded

#: Lists shorter than this take the plain float parse: the fixed-point path's checks cost
#: more than they save on a few rows.
FIXED_POINT_MIN_CHARS = 6144
#: Lists are parsed in pieces of whole lines of about this many characters: this bounds
#: the working memory of the fixed-point and face-list parses. 256 Ki, not more: the face
#: list's tokens (18 objects a row) then stay in the processor's caches, and a huge mesh's
#: face list parses twice as fast as in pieces of 1 Mi (the other lists, the same speed).
LIST_PIECE_CHARS = 1 << 18


def body_lines(block: Block) -> list[tuple[int, int, str]]:
    """(line, col offset, text) of every non-empty line in a bulk body."""
    out = []
    for i, text in enumerate((block.raw or "").split("\n")):
        if text.strip():
            out.append((block.raw_line + i, 0, text))
    return out


def rows(block: Block, keyword: str, width: int, problem: ProblemSink) -> np.ndarray:
    """Rows ``*KEYWORD c0 c1 ... c{width-1}`` of a bulk list -> float64 array (N, width).

    Column 0 is normally the row's own index. Rows that cannot be read are reported
    through ``problem`` and skipped.
    """
    body = block.raw or ""
    marker = "*" + keyword
    n = body.count(marker)
    if n == body.count("*"):
        text = body.replace(marker, " ")
        table = _fixed_point(text, n, width, 1)
        if table is not None:
            return table
        try:
            flat = np.fromstring(text, sep=" ")  # noqa: NPY201
        except ValueError:
            flat = None
        if flat is not None and flat.size == n * width:
            return flat.reshape(n, width)
    return _rows_slow(block, (keyword,), width, problem)[1]


def tagged_rows(
    block: Block, keywords: tuple[str, ...], width: int, problem: ProblemSink
) -> tuple[np.ndarray, np.ndarray]:
    """Like :func:`rows` for lists that mix several row keywords (``MESH_NORMALS``).

    Returns (kind, values): ``kind[i]`` is the index in ``keywords`` of row i.
    """
    body = block.raw or ""
    # No keyword may be the prefix of another (MESH_VERTEX / MESH_VERTEXNORMAL would be
    # read wrongly), and then no two can overlap.
    if len(set(keywords)) == len(keywords) and not any(
            k != o and o.startswith(k) for k in keywords for o in keywords):
        found = _tagged_pieces(body, keywords, width)
        if found is not None:
            return found
    return _rows_slow(block, keywords, width, problem)


def _tagged_pieces(body: str, keywords: tuple[str, ...],
                   width: int) -> tuple[np.ndarray, np.ndarray] | None:
    """The fast path of :func:`tagged_rows`, in pieces of whole lines: the body with its
    keywords replaced then exists a piece at a time, not twice whole beside the body (a
    huge mesh's normals are half its file). None: the slow path must read it."""
    if len(body) <= LIST_PIECE_CHARS:
        return _tagged_piece(body, keywords, width)
    # A long body's pieces one at a time, each piece's rows written into arrays made for
    # all of them (at most one row a line): neither a list of the pieces (a second body)
    # nor the pieces' tables beside their concatenation (the result twice) exist at once.
    # The result is a view of the first n rows.
    most = body.count("\n") + 1
    kinds = np.empty(most, dtype=np.int8)
    values = np.empty((most, width))
    n = 0
    for piece in line_pieces(body):
        found = _tagged_piece(piece, keywords, width)
        if found is None:
            return None
        kinds[n:n + len(found[0])] = found[0]
        values[n:n + len(found[0])] = found[1]
        n += len(found[0])
    return kinds[:n], values[:n]


def _tagged_piece(text: str, keywords: tuple[str, ...],
                  width: int) -> tuple[np.ndarray, np.ndarray] | None:
    """:func:`_tagged_pieces` of one piece of whole lines."""
    # One C-level pass: each keyword becomes its own number, so the rows read as
    # ``kind c0 c1 ...``; each replacement's change of length counts its rows.
    counts = []
    for i, k in enumerate(keywords):
        marker, tag = "*" + k, f" {i} "
        replaced = text.replace(marker, tag)
        counts.append((len(text) - len(replaced)) // (len(marker) - len(tag))
                      if len(marker) != len(tag) else text.count(marker))
        text = replaced
    if "*" in text:  # (a star that belongs to no keyword: the slow path says where)
        return None
    return _tagged_table(text, sum(counts), width + 1, counts)


def _tagged_table(text: str, n: int, width: int,
                  counts: list[int]) -> tuple[np.ndarray, np.ndarray] | None:
    """Rows ``kind c0 c1 ...`` -> (kind, values), if there are ``n`` of them and each kind
    appears as often as ``counts`` says."""
    table = _fixed_point(text, n, width, 2)
    if table is not None:
        # Integers below 2**53 by construction: only their range and counts to check.
        kind = table[:, 0].astype(np.intp)
        if kind.min() >= 0 and kind.max() < len(counts) and np.bincount(
                kind, minlength=len(counts)).tolist() == counts:
            return kind.astype(np.int8), table[:, 1:]
        return None  # (the float parse would read the very same numbers)
    try:
        flat = np.fromstring(text, sep=" ")  # noqa: NPY201
    except ValueError:
        return None
    if flat.size != n * width:
        return None
    table = flat.reshape(n, width)
    kind = table[:, 0]
    if ((kind >= 0) & (kind < len(counts)) & (kind == np.floor(kind))).all() and all(
            int((kind == i).sum()) == c for i, c in enumerate(counts)):
        return kind.astype(np.int8), table[:, 1:]
    return None


#: Row values below this magnitude (as integers, once the point is removed) convert to
#: float64 exactly, so ``k / 10**4`` is the correctly rounded value of the decimal text.
_EXACT_INT = 2**53
_DECIMALS = 4
_SPACE = 32  # bytes up to this are whitespace to numpy's ``sep=" "`` (or make it fail)


def _fixed_point(text: str, n: int, width: int, lead: int) -> np.ndarray | None:
    """``text`` (rows of ``width`` numbers, keywords already blanked) as an (n, width) float
    array, when it is what 3ds Max writes: the first ``lead`` numbers of a row integers,
    the others ``%.4f``. Else None, and the caller parses the general way.

    Why: numpy parses integers about 4x faster than floats, and normals, vertices and
    UVs are most of a file. With the points removed, each value ``d.dddd`` reads as the
    integer ``k``, and ``k / 10**4`` is exactly the double the decimal text names (both
    are the correctly rounded value of the same number). That holds only if every value
    has exactly four decimals and no integer column has a point, so the tokens are
    checked first; and ``-0.0000`` gets its sign back.

    A long list goes in pieces of whole lines (the checks need several bytes of work
    space per character; a piece that does not hold whole rows fails them).
    """
    if len(text) < FIXED_POINT_MIN_CHARS and "." in text:
        return None  # (a short list: numpy's per-call costs outweigh the faster parse)
    pieces = []
    for piece in line_pieces(text):
        table = _fixed_point_piece(piece, width, lead)
        if table is None:
            return None
        pieces.append(table)
    if not pieces:
        return None
    out = pieces[0] if len(pieces) == 1 else np.concatenate(pieces)
    return out if len(out) == n else None


def _fixed_point_piece(text: str, width: int, lead: int) -> np.ndarray | None:
    """:func:`_fixed_point` of whole rows, however many there are."""
    try:
        data = text.encode("ascii")
    except UnicodeEncodeError:
        return None
    dotless = data.replace(b".", b"")
    points = len(data) - len(dotless)
    if data[-1] > _SPACE:
        data += b" "
    b = np.frombuffer(data, dtype=np.uint8)
    if points == 0:  # integers only (MESH_TFACE): nothing to place
        out = _integers(dotless, width)
        if out is not None and b"-0" in data:
            _keep_negative_zeros(out, b, _token_edges(b <= _SPACE)[0])
        return out
    space = b <= _SPACE
    # The last character of every token. Each value token must end in ".dddd": its point
    # four places before its end. As many points as value tokens, all of them placed so,
    # means one point in each value token and none in the integer columns.
    starts, ends = _token_edges(space)
    rows = len(ends) // width
    if len(ends) != rows * width or points != rows * (width - lead):
        return None
    if not (ends.reshape(rows, width)[:, lead:].ravel() - _DECIMALS
            == np.flatnonzero(b == 46)).all():  # 46: '.'
        return None
    out = _integers(dotless, width)
    if out is None or len(out) != rows:
        return None
    out[:, lead:] /= 10.0**_DECIMALS
    if b"-0" in data or b"-." in data:
        _keep_negative_zeros(out, b, starts)
    return out


def _token_edges(space: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(first, last) character of every token, for text that ends in whitespace: the
    changes between space and not space alternate between the two."""
    change = np.flatnonzero(space[1:] != space[:-1])
    if space[0]:
        return change[0::2] + 1, change[1::2]
    return np.concatenate([[0], change[1::2] + 1]), change[0::2]


def _keep_negative_zeros(out: np.ndarray, b: np.ndarray, starts: np.ndarray) -> None:
    """Give ``-0.0000`` (read as the integer 0) its sign back: the float parse keeps it,
    and a sign can matter downstream (``atan2(-0.0, -1)`` is -pi). One token per value."""
    flat = out.reshape(-1)
    if len(starts) != len(flat):  # (cannot happen: each token parsed as one number)
        return
    zero = np.flatnonzero(flat == 0)
    flat[zero[b[starts[zero]] == 45]] = -0.0  # 45: '-'


def _integers(data: bytes, width: int) -> np.ndarray | None:
    """Whitespace-separated integers -> (rows, width) float64, or None unless they fill
    whole rows and each converts exactly."""
    try:
        ints = np.fromstring(data, dtype=np.int64, sep=" ")  # noqa: NPY201
    except ValueError:
        return None
    if not ints.size or ints.size % width or not (
            -_EXACT_INT < ints.min() and ints.max() < _EXACT_INT):
        return None
    return ints.reshape(-1, width).astype(np.float64)


T = TypeVar("T", str, bytes)


def line_pieces(text: T, size: int | None = None) -> Iterator[T]:
    """``text`` in consecutive pieces of about ``size`` characters (:data:`LIST_PIECE_CHARS`),
    each ending at a line end (or the end of the text): a list's rows are never cut."""
    size = LIST_PIECE_CHARS if size is None else size
    newline = "\n" if isinstance(text, str) else b"\n"
    start = 0
    while start < len(text):
        stop = text.find(newline, start + size) + 1 or len(text)  # type: ignore[arg-type]
        yield text[start:stop]
        start = stop


def _rows_slow(
    block: Block, keywords: tuple[str, ...], width: int, problem: ProblemSink
) -> tuple[np.ndarray, np.ndarray]:
    kinds: list[int] = []
    values: list[list[float]] = []
    upper = [k.upper() for k in keywords]
    for line, _, text in body_lines(block):
        parts = text.split()
        col = text.find(parts[0]) + 1
        head = parts[0].lstrip("*").upper()
        if not parts[0].startswith("*") or head not in upper:
            problem(coded(f"unexpected {parts[0][:40]!r} in *{block.keyword}; row skipped",
                          "list.row-unexpected"),
                    Position(line, col))
            continue
        nums: list[float] = []
        bad = None
        for tok in parts[1 : 1 + width]:
            try:
                nums.append(float(tok.rstrip(":")))
            except ValueError:
                bad = tok
                break
        if bad is not None or len(nums) < width:
            what = not_a_number(bad) if bad is not None else (
                f"needs {width} numbers, found {len(nums)}")
            problem(coded(f"*{head}: {what}; row skipped",
                          "list.row-unreadable"), Position(line, col))
            continue
        kinds.append(upper.index(head))
        values.append(nums)
    arr = np.array(values, dtype=np.float64).reshape(len(values), width)
    return np.array(kinds, dtype=np.int8), arr


def by_index(
    table: np.ndarray, declared: int | None, what: str, block: Block, problem: ProblemSink
) -> tuple[np.ndarray, np.ndarray]:
    """Place rows by their leading index (authoritative), checked against the count.

    Returns (values (N, width-1), present (N,) bool), ``N`` = largest valid index + 1.
    A count that disagrees with the rows is reported, never obeyed: rows beyond a too
    small count are kept (dropping them would lose data), and a too large or absurd
    count allocates nothing, since memory follows the file's content, not its claims.
    """
    n = len(table)
    idx_f = table[:, 0] if n else np.zeros(0)
    # Fast path, the normal case: rows numbered 0..n-1 in order, as many as declared.
    if n and (declared is None or declared == n) and idx_f[0] == 0 and idx_f[-1] == n - 1 \
            and (idx_f == counting(n, np.float64)).all():
        return table[:, 1:].copy(), np.ones(n, dtype=bool)
    ok = np.isfinite(idx_f) & (idx_f == np.floor(idx_f)) & (idx_f >= 0)
    # The output is sized by the largest index, so one absurd index (1e12) under a count
    # that claims as much would allocate terabytes. A real list numbers its rows 0..N-1;
    # gaps are tolerated up to about the rows present, never more.
    ok &= idx_f < max_index_for(len(table))
    if not ok.all():
        bad = int((~ok).sum())
        problem(coded(f"{bad} {what} row(s) with an invalid or out-of-range index skipped",
                      "list.index-out-of-range"), block)
    idx = idx_f[ok].astype(np.int64)
    vals = table[ok, 1:]
    size = int(idx.max()) + 1 if len(idx) else 0
    if declared is not None and len(table) != declared:
        problem(coded(f"*{block.keyword}: the count says {declared} {what} row(s) but there are"
                f" {len(table)}; the rows present are used", "list.count-mismatch"), block)
    out = np.zeros((size, vals.shape[1]), dtype=np.float64)
    present = np.zeros(size, dtype=bool)
    # Rows are nearly always 0..n-1 in order; only otherwise pay for a sort.
    in_order = bool(len(idx) == size and (idx == np.arange(size)).all())
    if not in_order and len(distinct(idx)) != len(idx):
        problem(coded(f"duplicate {what} indices in *{block.keyword}; the last row wins",
                      "list.duplicate-index"), block)
    out[idx] = vals
    present[idx] = True
    if size and not present.all():
        problem(coded(f"{int((~present).sum())} {what} index(es) missing in *{block.keyword}",
                      "list.index-missing"), block)
    return out, present


def distinct(values: np.ndarray) -> np.ndarray:
    """The sorted distinct values of ``values`` (flattened), as ``np.unique(values)`` gives
    them for arrays without NaN.

    Why not ``np.unique``: numpy 2.4's ``np.unique`` without ``return_index``/``_inverse``/
    ``_counts`` imports ``numpy.ma`` on its first call (15-40 ms), which every small
    animated or multi-material conversion would pay at start-up.
    """
    flat = np.sort(np.asarray(values).ravel())
    if len(flat) < 2:
        return flat
    keep = np.empty(len(flat), dtype=bool)
    keep[0] = True
    np.not_equal(flat[1:], flat[:-1], out=keep[1:])
    return flat[keep]


def median(values: np.ndarray) -> float:
    """``np.median(values)`` (flattened) for arrays without NaN, computed as it computes it:
    the middle value, or the mean of the two middle ones (NaN for no values).

    Why not ``np.median``: its NaN check imports ``numpy.ma`` on its first call (13 ms on
    this project's benchmark host), which every conversion whose normals are checked
    against the object's offset would pay (:func:`distinct` says the same of np.unique)."""
    flat = np.sort(np.asarray(values, dtype=np.float64).ravel())
    n = len(flat)
    if not n:
        return math.nan
    mid = n // 2
    return float(flat[mid]) if n % 2 else float((flat[mid - 1] + flat[mid]) / 2.0)


_COUNTING: dict[type, np.ndarray] = {}


def counting(n: int, dtype: type = np.int64) -> np.ndarray:
    """0, 1, ... n-1 (int64, or ``dtype``): a view of one shared array per dtype (grown
    when needed), to compare a list's row indices against without allocating an
    ``arange`` per list. Read only."""
    have = _COUNTING.get(dtype)
    if have is None or n > len(have):
        have = _COUNTING[dtype] = np.arange(max(n, 2 * len(have) if have is not None
                                                 else 1 << 12), dtype=dtype)
    return have[:n]


def max_index_for(rows_present: int) -> int:
    """Exclusive bound on the row index a list of ``rows_present`` rows may use, so memory
    follows the file's content, not what its counts and indices claim."""
    return 2 * rows_present + 1024


#: Magnitudes beyond this are treated like infinity: no scene is 1e30 units across, and
#: transforming such a value (``1e308 * scale``) overflows into inf, which a .ma cannot hold.
ABSURD = 1e30


def finite_or_zero(values: np.ndarray, what: str, block: Block, problem: ProblemSink) -> np.ndarray:
    """Replace NaN/inf (q3map2 writes ``nan`` UVs; ``1e999`` overflows) and absurd
    magnitudes (> :data:`ABSURD`) by 0, reporting it."""
    if not values.size or np.abs(values).max() <= ABSURD:
        # The usual case in two numpy calls (NaN propagates through max and fails the test).
        return values
    bad = ~(np.abs(values) <= ABSURD)  # NaN fails the comparison (and raises no warning)
    if bad.any():
        rows_bad = int(bad.any(axis=-1).sum()) if values.ndim > 1 else int(bad.sum())
        problem(coded(f"{rows_bad} {what} with NaN, infinite or absurdly large values set to 0"
                f" in *{block.keyword}", "list.non-finite"), block)
        values = np.where(bad, 0.0, values)
    return values


