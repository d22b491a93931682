"""Bulk numeric lists: the fixed-point fast path reads exactly what the float parse reads.

``numeric._fixed_point`` parses 3ds Max's ``%.4f`` lists as integers (4x faster). It is
only allowed to answer when its answer equals numpy's float parse of the same text;
otherwise it must decline (None) so the general parse runs.
"""

from __future__ import annotations

import random

import numpy as np
import pytest

from sceneconv.core import facelist, numeric
from sceneconv.core.blocks import Block

BIG = numeric.FIXED_POINT_MIN_CHARS  # the fast path only runs on lists this long


def _float_parse(text: str, n: int, width: int) -> np.ndarray | None:
    flat = np.fromstring(text, sep=" ")  # noqa: NPY201
    return flat.reshape(n, width) if flat.size == n * width else None


def _identical(a: np.ndarray, b: np.ndarray) -> bool:
    """Same values, NaN where NaN, and the same sign on every zero."""
    return (a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
            and np.array_equal(np.signbit(a), np.signbit(b)))


def _rows_text(rows: list[list[str]], keyword: str = "*MESH_VERTEX") -> str:
    lines = [f"\t\t\t{keyword} " + "\t".join(r) for r in rows]
    return "\n" + "\n".join(lines) + "\n\t\t"


def _exporter_rows(rng: random.Random, n: int) -> list[list[str]]:
    return [[f"{i:4d}"] + [f"{rng.uniform(-500, 500):.4f}" for _ in range(3)] for i in range(n)]


def test_exporter_rows_read_the_same_as_the_float_parse():
    rng = random.Random(1)
    rows = _exporter_rows(rng, 400)
    rows[3][1] = "-0.0000"
    rows[5][3] = "-.0000"
    rows[6][1] = "0.0000"
    rows[4][2] = "123456789.1234"
    text = _rows_text(rows).replace("*MESH_VERTEX", " ")
    fast = numeric._fixed_point(text, 400, 4, 1)
    assert fast is not None  # the point of the fast path: it does take exporter output
    assert _identical(fast, _float_parse(text, 400, 4))
    assert fast[4, 2] == 123456789.1234
    assert np.signbit(fast[3, 1]) and np.signbit(fast[5, 3]) and not np.signbit(fast[6, 1])


@pytest.mark.parametrize("damage", [
    "three decimals", "five decimals", "point in the index", "point in index and not in x",
    "exponent", "nan", "missing value", "extra value", "extra integer", "two points",
    "integer value",
])
def test_anything_but_four_decimals_in_the_value_columns_is_declined(damage):
    rng = random.Random(2)
    rows = _exporter_rows(rng, 400)
    r = rows[200]
    if damage == "three decimals":
        r[2] = "1.500"
    elif damage == "five decimals":
        r[2] = "1.50000"
    elif damage == "point in the index":
        r[0] = "200.0000"
    elif damage == "point in index and not in x":  # same number of points in all
        r[0], r[1] = "0.0000", "5"
    elif damage == "exponent":
        r[3] = "1.0000e5"
    elif damage == "nan":
        r[3] = "nan"
    elif damage == "missing value":
        del r[3]
    elif damage == "extra value":
        r.append("7.0000")
    elif damage == "extra integer":
        r.append("7")
    elif damage == "two points":
        r[1] = "1.2.3456"
    elif damage == "integer value":
        r[1] = "12345"
    text = _rows_text(rows).replace("*MESH_VERTEX", " ")
    assert numeric._fixed_point(text, 400, 4, 1) is None


def test_integer_lists_keep_a_negative_zero():
    text = _rows_text([[str(i), "-0" if i == 2 else "0", "3", "-00"] for i in range(30)],
                      "*MESH_TFACE").replace("*MESH_TFACE", " ")
    fast = numeric._fixed_point(text, 30, 4, 1)
    assert fast is not None and _identical(fast, _float_parse(text, 30, 4))
    assert np.signbit(fast[2, 1]) and np.signbit(fast[0, 3]) and not np.signbit(fast[0, 1])


def test_integer_lists_take_the_integer_parse_at_any_length():
    text = _rows_text([[str(i), str(i), str(i + 1), str(i + 2)] for i in range(5)],
                      "*MESH_TFACE").replace("*MESH_TFACE", " ")
    fast = numeric._fixed_point(text, 5, 4, 1)
    assert fast is not None and fast.dtype == np.float64
    assert fast[4].tolist() == [4.0, 4.0, 5.0, 6.0]
    huge = text.replace(" 4\t4\t5\t6", " 4\t4\t5\t99999999999999999999")
    assert numeric._fixed_point(huge, 5, 4, 1) is None  # beyond 2**53: the float parse


def test_random_token_soup_is_read_exactly_or_declined():
    """Random rows built from valid and invalid tokens: whenever the fast path answers,
    its answer is the float parse's, value for value."""
    rng = random.Random(3)
    pieces = ["0", "7", "-3", "12.5000", "-0.0000", "3.1416", ".5000", "-.2500", "1.5",
              "2.00000", "1e3", "1.0000e1", "9007199254740993.0000", "12345678.9012"]
    answered = 0
    for trial in range(300):
        n = rng.randint(300, 500)
        rows = _exporter_rows(rng, n)
        for _ in range(rng.choice([0, 0, 1, 3])):
            rows[rng.randrange(n)][rng.randrange(4)] = rng.choice(pieces)
        text = _rows_text(rows).replace("*MESH_VERTEX", " ")
        assert len(text) >= BIG
        fast = numeric._fixed_point(text, n, 4, 1)
        if fast is None:
            continue
        answered += 1
        slow = _float_parse(text, n, 4)
        assert slow is not None, trial
        assert _identical(fast, slow), trial
    assert answered > 100  # the fast path really ran


def _normals_lines(rng: random.Random, faces: int) -> list[str]:
    """A MESH_NORMALS body's lines as the exporter writes them: per face its normal, then
    its three corners' normals."""
    lines = []
    for f in range(faces):
        lines.append(f"\t\t\t*MESH_FACENORMAL {f}\t" + "\t".join(
            f"{rng.uniform(-1, 1):.4f}" for _ in range(3)))
        for c in range(3):
            lines.append(f"\t\t\t\t*MESH_VERTEXNORMAL {3 * f + c}\t" + "\t".join(
                f"{rng.uniform(-1, 1):.4f}" for _ in range(3)))
    return lines


def test_normals_lists_use_the_fast_path_and_keep_their_kinds():
    rng = random.Random(4)
    lines = _normals_lines(rng, 300)
    body = "\n" + "\n".join(lines) + "\n\t\t"
    block = Block("MESH_NORMALS", "", 1, 1, "x.ase", children=[], raw=body, raw_line=2)
    kind, values = numeric.tagged_rows(block, ("MESH_FACENORMAL", "MESH_VERTEXNORMAL"), 4,
                                       lambda *a: pytest.fail(f"problem {a}"))
    assert kind.tolist() == [0, 1, 1, 1] * 300
    assert values[5].tolist() == [float(x) for x in lines[5].split()[1:]]
    assert values[-1, 0] == 899.0


# -- face lists ------------------------------------------------------------------------
def _face_row(i: int, a: int, b: int, c: int, smoothing: str = "1", mtl: str = "0") -> str:
    return (f"\t\t\t*MESH_FACE {i:4d}:    A: {a:4d} B: {b:4d} C: {c:4d} AB:    1 BC:    1"
            f" CA:    0\t *MESH_SMOOTHING {smoothing} \t*MESH_MTLID {mtl}")


def _face_block(rows: list[str]) -> Block:
    return Block("MESH_FACE_LIST", "", 10, 3, "x.ase", children=[],
                 raw="\n" + "\n".join(rows) + "\n\t\t", raw_line=10)


def _both_readings(block: Block):
    fast_problems: list = []
    table = facelist.faces(block, lambda *p: fast_problems.append(p))
    slow_problems = []
    body = block.raw
    general = facelist._regex_faces(block, body, body.count("*MESH_FACE"),
                                    lambda *p: slow_problems.append(p))
    return table, fast_problems, general, slow_problems


def _same(t1, t2) -> bool:
    return all(getattr(t1, k).dtype == getattr(t2, k).dtype
               and np.array_equal(getattr(t1, k), getattr(t2, k))
               for k in ("index", "abc", "smoothing", "mtlid"))


def test_exporter_face_lists_take_the_fast_path_and_read_every_column():
    rows = [_face_row(i, i, i + 1, i + 2, smoothing=str(i % 70), mtl=str(i % 3))
            for i in range(100)]
    block = _face_block(rows)
    assert facelist._exporter_faces(block.raw, 100) is not None
    table, problems, general, _ = _both_readings(block)
    assert problems == [] and _same(table, general)
    assert table.abc[7].tolist() == [7, 8, 9]
    assert table.mtlid[8] == 2
    assert table.smoothing[3] == 1 << 2  # group 3
    assert table.smoothing[0] == 0 and table.smoothing[65] == 0  # group 0, group 65: none


@pytest.mark.parametrize("variant", [
    "two groups", "no group", "no AB", "negative index", "plus sign", "lower case",
    "extra token", "no colon", "two colons", "huge group", "junk after mtlid", "wrong label",
    "one token more here, one fewer in the next row",
])
def test_face_rows_the_fast_path_cannot_vouch_for_read_as_the_regexes_read_them(variant):
    rows = [_face_row(i, i, i + 1, i + 2) for i in range(50)]
    r = _face_row(20, 5, 6, 7)
    r = {
        "two groups": r.replace("SMOOTHING 1", "SMOOTHING 1,3"),
        "no group": r.replace("SMOOTHING 1", "SMOOTHING"),
        "no AB": r.replace(" AB:    1 BC:    1 CA:    0", ""),
        "negative index": r.replace("A:    5", "A:   -5"),
        "plus sign": r.replace("A:    5", "A:   +5"),
        "lower case": r.replace("*MESH_FACE", "*mesh_face"),
        "extra token": r.replace("B:    6", "B:    6 9"),
        "no colon": r.replace("  20:", "  20"),
        "two colons": r.replace("  20:", "  20::"),
        "huge group": r.replace("SMOOTHING 1", "SMOOTHING 99999999999999999999999"),
        "junk after mtlid": r + " 4",
        "wrong label": r.replace("B:", "D:"),
        "one token more here, one fewer in the next row": r.replace("B:    6", "B:    6 9"),
    }[variant]
    rows[20] = r
    if variant.startswith("one token more"):  # the row count of tokens still adds up
        rows[21] = rows[21].replace("SMOOTHING 1", "SMOOTHING")
    table, problems, general, slow_problems = _both_readings(_face_block(rows))
    assert _same(table, general) and problems == slow_problems


def test_long_lists_are_read_in_pieces_of_whole_rows(monkeypatch):
    monkeypatch.setattr(numeric, "LIST_PIECE_CHARS", 1000)  # about 30 rows a piece
    rng = random.Random(5)
    rows = _exporter_rows(rng, 400)
    text = _rows_text(rows).replace("*MESH_VERTEX", " ")
    fast = numeric._fixed_point(text, 400, 4, 1)
    assert fast is not None and _identical(fast, _float_parse(text, 400, 4))
    assert numeric._fixed_point(text, 401, 4, 1) is None  # the row count is still checked
    # A row broken over two lines: whichever piece holds the break fails its checks.
    broken = text.replace("\t" + rows[200][2], "\n\t" + rows[200][2], 1)
    assert numeric._fixed_point(broken, 400, 4, 1) is None or _identical(
        numeric._fixed_point(broken, 400, 4, 1), _float_parse(broken, 400, 4))


def test_long_face_lists_are_read_in_pieces_of_whole_rows(monkeypatch):
    monkeypatch.setattr(numeric, "LIST_PIECE_CHARS", 700)  # about 6 rows a piece
    rows = [_face_row(i, i, i + 1, i + 2, smoothing=str(i % 9)) for i in range(200)]
    block = _face_block(rows)
    assert facelist._exporter_faces(block.raw, 200) is not None
    table, problems, general, _ = _both_readings(block)
    assert problems == [] and _same(table, general)
    assert facelist._exporter_faces(block.raw, 199) is None  # the row count is still checked


def test_random_normals_soup_reads_as_the_float_parse_reads_it(monkeypatch):
    """Whole ``tagged_rows`` calls on damaged normals lists: the same kinds, values and
    problems with the fixed-point path as without it."""
    rng = random.Random(6)
    pieces = ["0", "-1", "2.5", "-0.0000", "1.00000", ".5000", "nan", "*MESH_FACENORMAL",
              "*MESH_VERTEXNORMAL", "7.0000 8", ""]
    kinds = ("MESH_FACENORMAL", "MESH_VERTEXNORMAL")
    fast_answers = 0
    real_fixed_point = numeric._fixed_point

    def counted(*args):  # type: ignore[no-untyped-def]
        nonlocal fast_answers
        out = real_fixed_point(*args)
        fast_answers += out is not None
        return out

    for trial in range(150):
        lines = []
        for f in range(rng.randint(60, 120)):
            for kw in ["*MESH_FACENORMAL"] + ["\t*MESH_VERTEXNORMAL"] * 3:
                row = [str(f), *(f"{rng.uniform(-1, 1):.4f}" for _ in range(3))]
                if rng.random() < 0.004:
                    row[rng.randrange(4)] = rng.choice(pieces)
                lines.append(f"\t\t\t{kw} " + "\t".join(row))
        block = Block("MESH_NORMALS", "", 1, 1, "x.ase", children=[],
                      raw="\n" + "\n".join(lines) + "\n\t\t", raw_line=2)
        problems = []
        monkeypatch.setattr(numeric, "FIXED_POINT_MIN_CHARS", 0)
        monkeypatch.setattr(numeric, "_fixed_point", counted)
        kind, values = numeric.tagged_rows(block, kinds, 4, lambda *p: problems.append(p))
        monkeypatch.setattr(numeric, "_fixed_point", lambda *a: None)
        ref_problems = []
        ref_kind, ref_values = numeric.tagged_rows(block, kinds, 4,
                                                   lambda *p: ref_problems.append(p))
        monkeypatch.undo()
        assert problems == ref_problems, trial
        assert np.array_equal(kind, ref_kind), trial
        assert _identical(values, ref_values), trial
    assert 30 < fast_answers < 150  # both the fast path and the fallback really ran


def test_long_normals_lists_read_in_pieces_give_what_one_piece_gives(monkeypatch):
    """``tagged_rows`` replaces its keywords a piece of whole lines at a time (the replaced
    text of a huge mesh's normals never exists whole beside the body): the same kinds and
    values as in one piece, and a damaged row in a later piece still gets its position."""
    rng = random.Random(8)
    lines = _normals_lines(rng, 400)
    kinds = ("MESH_FACENORMAL", "MESH_VERTEXNORMAL")

    def read(body: str) -> tuple:
        problems: list = []
        block = Block("MESH_NORMALS", "", 1, 1, "x.ase", children=[], raw=body, raw_line=2)
        kind, values = numeric.tagged_rows(block, kinds, 4, lambda *p: problems.append(p))
        return kind, values, problems

    body = "\n" + "\n".join(lines) + "\n\t\t"
    whole = read(body)
    monkeypatch.setattr(numeric, "LIST_PIECE_CHARS", 2000)  # about 40 rows a piece
    assert len(list(numeric.line_pieces(body))) > 20
    pieced = read(body)
    assert pieced[2] == whole[2] == []
    assert pieced[0].dtype == whole[0].dtype and np.array_equal(pieced[0], whole[0])
    assert _identical(pieced[1], whole[1])
    damaged = lines.copy()
    damaged[1500] = damaged[1500].rsplit("\t", 1)[0] + "\tbad"
    kind, values, problems = read("\n" + "\n".join(damaged) + "\n\t\t")
    assert len(problems) == 1 and problems[0][1].line == 2 + 1 + 1500
    assert len(kind) == 1599 and _identical(values[:1500], whole[1][:1500])
