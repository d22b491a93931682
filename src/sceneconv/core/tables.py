"""Numeric tables in a .ma (``setAttr -s N ".attr[0:N-1]" ...``): held as arrays and
formatted late, the small ones together.

A scene of thousands of small objects has thousands of small tables (each mesh's points,
each curve's keys); formatting each alone costs more than the formatting itself, so
tables of one kind and width are stacked into one array, formatted in one call and cut
back into their rows. Each row's text depends only on its own values: the text is the
same either way.
"""

from __future__ import annotations

import numpy as np

from sceneconv.core import mel

#: Tables of at most this many numbers are formatted together, stacked by kind and width
#: (bigger ones are formatted alone: stacking them would only copy them).
BATCH_FORMAT_MAX_VALUES = 4096


class Table:
    """A ``set_array`` line whose numbers are formatted late: a scene's small tables are
    then formatted together (:func:`format_together`), and a block spilled or written
    formats its tables just before its text is needed."""

    __slots__ = ("head", "values", "integer", "text")

    def __init__(self, head: str, values: np.ndarray, integer: bool) -> None:
        self.head = head
        self.values = values
        self.integer = integer
        self.text: str | None = None

    def __str__(self) -> str:
        if self.text is None:
            self.text = mel.table(self.values, integer=self.integer)
        return f"{self.head}{self.text};"



def format_together(tables: list[Table]) -> None:
    """Format the small tables (animation keys, small meshes) together: those of one kind
    and width are stacked into one array, formatted in one call and cut back into their
    rows (one call per table cost more than the formatting itself in a scene of
    thousands of objects). Each row's text depends only on its own values: the same text.
    Float tables whose first values are few-decimal numbers (normals, UVs) are stacked
    apart from the others (points): one point among them would make the whole stack lose
    the look-up table that formats such numbers several times faster
    (:func:`mel.looks_decimal`)."""
    groups: dict[tuple[bool, int, bool], list[Table]] = {}
    for t in tables:
        n = len(t.values)
        if t.text is None and n and t.values.size <= BATCH_FORMAT_MAX_VALUES:
            decimal = not t.integer and mel.looks_decimal(t.values)
            groups.setdefault((t.integer, t.values.size // n, decimal), []).append(t)
    for (integer, width, _), group in groups.items():
        if len(group) < 2:
            continue
        rows = mel.table(np.concatenate([t.values.reshape(len(t.values), width) for t in group]),
                         integer=integer).split("\n\t\t")
        at = 0
        for t in group:
            n = len(t.values)
            t.text = "\n\t\t".join(rows[at:at + n])
            at += n



def column_texts(table: np.ndarray, integer: bool) -> tuple[list[np.ndarray | None], list]:
    """The values of an (N, width) table, row by row, for one ``%`` call: a float column
    of small whole numbers (animation keys' frames) as their looked-up texts (``str(k)``,
    what ``%.10g`` writes for them), the others as numbers. Per column, the texts or
    None (a column formatted by ``%``)."""
    if integer:
        return [None] * table.shape[1], table.astype(np.int64).ravel().tolist()
    flat = table.astype(np.float64) + 0.0  # -0.0 -> 0.0
    texts: list[np.ndarray | None] = []
    for c in range(flat.shape[1]):
        col = flat[:, c]
        found = None
        if len(col) >= 64 and (col == np.rint(col)).all() and np.abs(col).max() < 1 << 15:
            found = mel.integer_cells(col.astype(np.int64))
        texts.append(None if found is None else found.texts[found.index])
    if all(t is None for t in texts):
        return texts, flat.ravel().tolist()
    out = np.empty(flat.shape, dtype=object)
    for c, t in enumerate(texts):
        out[:, c] = flat[:, c].tolist() if t is None else t
    return texts, out.ravel().tolist()

