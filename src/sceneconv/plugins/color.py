"""Vertex colours: ``MESH_CVERTLIST``/``MESH_CFACELIST`` -> one colour set per mesh.

Facts this relies on (docs/format-notes.md ASE §7):
* ``*MESH_VERTCOL i r g b`` are 0..1 floats without alpha (Max map channel 0); EXP writes
  them only with the "Vertex Colors" option.
* ``*MESH_CFACE i a b c`` indexes colour vertices per corner in the corner order of
  ``*MESH_FACE i`` (the geometry plugin applies the mirrored-node swap to all corners).

The set is RGB (Maya ``rprt`` 3) named ``colorSet1`` (Maya's own first name), per
face-vertex through ``mc`` lines, and made current and displayed (``ccls``, ``dcol``) by the
geometry plugin, so the colours show in the viewport as soon as the file opens.
"""

from __future__ import annotations

import numpy as np

from sceneconv.plugin import (hookimpl, HandlerRegistry, Block, ConvertContext, parse_rows,
                             by_index, finite_or_zero, ColorSet)

SET_NAME = "colorSet1"


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    # After the geometry plugin's handler (order 0) has created node.mesh.
    register.bulk_list("MESH_CVERTLIST")
    register.bulk_list("MESH_CFACELIST")
    register("GEOMOBJECT/MESH", _mesh_colors, consumes=(
        "MESH_NUMCVERTEX", "MESH_CVERTLIST", "MESH_NUMCVFACES", "MESH_CFACELIST"),
        after=("geometry", "uv"))


def _mesh_colors(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    mesh = node.mesh
    cvl = block.child("MESH_CVERTLIST")
    cfl = block.child("MESH_CFACELIST")
    if mesh is None or not mesh.num_faces or (cvl is None and cfl is None):
        return  # "*MESH_NUMCVERTEX 0" alone: no colours, nothing lost
    if cvl is None or cfl is None:
        ctx.problem(f"vertex colours of {node.name!r} have a colour "
                       "vertex list or a colour face list but not both; skipped", cvl or cfl or block,
                       code="color.incomplete")
        return
    rows = ctx.parse(cvl, parse_rows, "MESH_VERTCOL", 4)
    colors, present = by_index(rows, block.get_int("MESH_NUMCVERTEX"), "colour vertex",
                                       cvl, ctx.problem)
    colors = finite_or_zero(colors, "colour vertices", cvl, ctx.problem)
    if colors.size and (colors.min() < 0 or colors.max() > 1):
        ctx.problem(f"vertex colours of {node.name!r} outside 0..1 clamped", cvl,
                    code="color.clamped")
        colors = np.clip(colors, 0.0, 1.0)
    frows = ctx.parse(cfl, parse_rows, "MESH_CFACE", 4)
    placed, fpresent = by_index(frows, block.get_int("MESH_NUMCVFACES"), "colour face",
                                        cfl, ctx.problem)
    nf = mesh.num_faces
    if len(placed) > nf:
        if fpresent[nf:].any():
            ctx.problem(f"{int(fpresent[nf:].sum())} colour face(s) of {node.name!r}"
                           " have no matching *MESH_FACE; ignored", cfl, code="color.extra-faces")
        placed, fpresent = placed[:nf], fpresent[:nf]
    idx = placed.astype(np.int64)
    ok = (idx >= 0) & (idx < len(colors))
    ok[ok] &= present[idx[ok]]
    bad = fpresent & ~ok.all(axis=1)
    if bad.any():
        ctx.problem(f"{int(bad.sum())} colour face(s) of {node.name!r} use a missing or"
                       " out-of-range colour vertex; those corners have no colour", cfl,
                       code="color.bad-index")
    faces = np.full((nf, 3), -1, dtype=np.int64)
    good = fpresent[:, None] & ok
    faces[: len(idx)][good] = idx[good]
    mesh.color_sets = [ColorSet(SET_NAME, colors, faces)]
    ctx.report.count("color_sets")
