"""Number text: the looked-up and joined fast paths write what ``%`` formatting writes.

``mel.table`` formats 4-decimal values and small integers by looking their text up and
joining it (``mel.joined_cells``); the geometry plugin formats polyFaces the same way.
Every shortcut must give byte for byte the text of formatting each value.
"""

from __future__ import annotations

import numpy as np
import pytest

from sceneconv.core import mel
from sceneconv.plugins import geometry

SEP = "\n\t\t"


def _plain(values: np.ndarray, integer: bool) -> str:
    arr = np.asarray(values)
    width = arr.shape[1] if arr.ndim > 1 else 1
    cell = "%d" if integer else "%.10g"
    flat = arr.astype(np.int64 if integer else np.float64).ravel()
    if not integer:
        flat = flat + 0.0
    row = " ".join([cell] * width)
    return ((row + SEP) * len(arr) % tuple(flat.tolist()))[: -len(SEP)]


@pytest.mark.parametrize("case", [
    "unit decimals", "negative zero", "wide decimals", "not decimal", "mixed",
    "small ints", "negative ints", "ints beyond the table", "one column",
])
def test_table_text_equals_formatting_each_value(case: str) -> None:
    rng = np.random.default_rng(7)
    integer = "ints" in case
    values = {
        "unit decimals": np.round(rng.uniform(-1, 1, (500, 3)), 4),
        "negative zero": np.where(rng.random((500, 3)) < 0.3, -0.0,
                                  np.round(rng.uniform(-1, 1, (500, 3)), 4)),
        "wide decimals": np.round(rng.uniform(-3, 7, (500, 2)), 4),
        "not decimal": rng.uniform(-100, 100, (500, 3)),
        "mixed": np.r_[np.round(rng.uniform(-1, 1, (250, 3)), 4), rng.normal(size=(250, 3))],
        "small ints": rng.integers(0, 5000, (500, 3)),
        "negative ints": rng.integers(-30000, 30000, (500, 4)),
        "ints beyond the table": rng.integers(-10**9, 10**9, (500, 3)),
        "one column": np.round(rng.uniform(-1, 1, (500, 1)), 4),
    }[case]
    assert mel.table(values, integer=integer) == _plain(values, integer)


def test_the_shortcuts_are_taken_where_they_apply() -> None:
    rng = np.random.default_rng(8)
    assert mel._decimal_cells(np.round(rng.uniform(-1, 1, 300), 4)) is not None
    assert mel._decimal_cells(rng.uniform(-1, 1, 300)) is None
    assert mel.integer_cells(rng.integers(-100, 100, 300)) is not None
    assert mel.integer_cells(np.array([0] * 299 + [10**6])) is None


def test_poly_faces_text_is_the_same_with_and_without_lookups(monkeypatch) -> None:
    rng = np.random.default_rng(9)
    signed = rng.integers(-900, 900, (200, 3))
    uv = [(0, rng.integers(0, 300, (200, 3))), (1, rng.integers(0, 300, (200, 3)))]
    colors = [(0, rng.integers(0, 50, (200, 3)))]
    fast = geometry._poly_faces(signed, uv, colors)
    monkeypatch.setattr(mel, "integer_cells", lambda flat: None)
    assert geometry._poly_faces(signed, uv, colors) == fast
    assert fast.startswith("\n\t\tf 3 ") and "\n\t\tmu 1 3 " in fast and "\n\t\tmc 0 3 " in fast
    assert not fast.endswith((" ", "\t", "\n"))
    assert geometry._poly_faces(signed, [], []) == (
        "\n\t\t" + "f 3 %d %d %d\n\t\t" * 200 % tuple(signed.ravel().tolist())).rstrip()


def test_poly_faces_formatted_in_pieces_give_the_text_of_one_piece(monkeypatch) -> None:
    """The ``%`` path (edge numbers past the look-up table) formats a piece of faces at a
    time: the same text for every piece size, an exact multiple and an empty mesh too."""
    rng = np.random.default_rng(11)
    signed = rng.integers(-90_000, 90_000, (100, 3))
    uv = [(0, rng.integers(0, 70_000, (100, 3)))]
    whole = geometry._poly_faces(signed, uv, [])
    assert whole == "".join(f"\n\t\tf 3 {a} {b} {c}\n\t\tmu 0 3 {d} {e} {f}" for (a, b, c), (
        d, e, f) in zip(signed.tolist(), uv[0][1].tolist()))
    for piece in (1, 7, 50, 99, 100):
        monkeypatch.setattr(geometry, "POLY_FACES_PIECE", piece)
        assert geometry._poly_faces(signed, uv, []) == whole, piece
    assert geometry._poly_faces(signed[:0], [(0, uv[0][1][:0])], []) == ""


def test_many_uv_sets_do_not_grow_the_kept_tables_without_bound() -> None:
    rng = np.random.default_rng(10)
    signed = rng.integers(-900, 900, (100, 3))
    uv = [(s, rng.integers(0, 300, (100, 3))) for s in range(40)]
    fast = geometry._poly_faces(signed, uv, [])
    assert len(mel._SUFFIXED) <= mel._SUFFIXED_MAX
    template = "f 3 %d %d %d" + "".join(f"\n\t\tmu {s} 3 %d %d %d" for s in range(40))
    flat = np.concatenate([signed] + [a for _, a in uv], axis=1).ravel().tolist()
    assert fast == ("\n\t\t" + (template + "\n\t\t") * 100 % tuple(flat)).rstrip()
