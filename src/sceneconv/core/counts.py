"""Declared row counts (``*MESH_NUMVERTEX 8``, ``*SHAPE_VERTEXCOUNT 5``): read, never obeyed.

A list's rows carry their own indices, which are authoritative (docs/format-notes.md ASE §7),
so a count only serves to report a disagreement: a missing, negative or unreadable count is
repaired (reported, then ignored), never fatal.
"""

from __future__ import annotations

from sceneconv.core.blocks import Block
from sceneconv.core.context import ConvertContext
from sceneconv.core.errors import InputError


def declared_count(block: Block, keyword: str, ctx: ConvertContext) -> int | None:
    """``block``'s ``*keyword n`` child as a usable count, or None (absent or reported)."""
    child = block.child(keyword)
    if child is None:
        return None
    try:
        n = child.integer()
    except InputError as exc:
        ctx.problem(f"{exc.message}; the rows present are used", child, code="count.unreadable")
        return None
    if n < 0:
        ctx.problem(f"*{keyword} {n} is negative; the rows present are used", child,
                    code="count.negative")
        return None
    return n
