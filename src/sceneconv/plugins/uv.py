"""Texture coordinates: ``MESH_TVERTLIST``/``MESH_TFACELIST``, ``MESH_MAPPINGCHANNEL``,
``MESH_FACEMAPLIST`` -> ``node.mesh.uv_sets`` (the geometry plugin writes them).

Facts this relies on (docs/format-notes.md ASE §7):
* ``*MESH_TVERT i u v w``: Max UVs are bottom-up like Maya's (no flip); ``w`` has no Maya
  counterpart and is dropped (Max fills it from 3D mapping gizmos; 2D textures ignore it).
* ``*MESH_TFACE i a b c`` has the corner order of ``*MESH_FACE i`` (the geometry plugin
  applies the mirrored-node B/C swap to every corner array at once). The leading index of
  every row is authoritative.
* The base list is map channel 1 (-> UV set ``map1``); ``*MESH_MAPPINGCHANNEL n`` holds
  channel ``n`` (2..98) with the same four children (-> set ``map<n>``). Channel numbers
  may have gaps (only channel 3) and are kept as names; a channel written twice is kept
  under a unique name, never overwriting the first (Assimp, the id readers do).
* Maya wants set 0 named ``map1``: a mesh with extra channels but no channel 1 gets an
  empty ``map1`` first.
* ``*MESH_FACEMAPLIST { *MESH_FACEMAP i { *MESH_FACEMAPVERT u v w x3 } }`` (face-mapped
  materials, EXP only) replaces the TVERT section: three UVs per face.

All lists go through :mod:`sceneconv.core.numeric` (one numpy call per list).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sceneconv.plugin import (hookimpl, HandlerRegistry, Block, ConvertContext, parse_rows,
                             by_index, finite_or_zero, Node, Mesh, UVSet, AseSyntaxError)

@dataclass
class _Complete:
    """This plugin's state of a file (``scene.state(_Complete)``): id() of the UV sets of
    the mesh being read that map every face (the usual case), so that :func:`_used` need
    not look at their faces again; emptied at the start and end of each mesh (per
    conversion, so concurrent conversions never share it)."""

    ids: set[int] = field(default_factory=set)

CHANNEL_KEYWORDS = ("MESH_NUMTVERTEX", "MESH_TVERTLIST", "MESH_NUMTVFACES", "MESH_TFACELIST")


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    # Runs after the geometry plugin's GEOMOBJECT/MESH handler (order 0), which creates
    # node.mesh; reading the children here makes their order in the file irrelevant.
    register.bulk_list("MESH_TVERTLIST")
    register.bulk_list("MESH_TFACELIST")
    register("GEOMOBJECT/MESH", _mesh_uvs,
             consumes=(*CHANNEL_KEYWORDS, "MESH_MAPPINGCHANNEL", "MESH_FACEMAPLIST"),
             after="geometry")


def _mesh_uvs(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    mesh = node.mesh
    if mesh is None or not mesh.num_faces:
        return
    complete = ctx.scene.state(_Complete).ids
    complete.clear()  # (left over if a handler raised midway: those ids may be reused)
    sets: list[tuple[int, UVSet]] = []  # (channel, set)
    origin: dict[str, Block] = {}  # set name -> where its face list is, for reports
    origin["map1"] = block.child("MESH_TFACELIST") or block
    base = _channel(block, mesh, "map1", node, ctx)
    if base is not None:
        sets.append((1, base))
    facemap = block.child("MESH_FACEMAPLIST")
    if facemap is not None:
        fm = _facemap(facemap, mesh, node, ctx)
        if fm is not None:
            if base is None:
                sets.append((1, fm))
            else:
                fm.name = "facemap"
                ctx.problem(f"{node.name!r} has both *MESH_TVERTLIST and "
                               "*MESH_FACEMAPLIST; the face map became UV set 'facemap'", facemap,
                               code="uv.facemap-and-tverts")
                sets.append((99, fm))
    names = {s.name for _, s in sets}
    for mc in block.iter("MESH_MAPPINGCHANNEL"):
        try:
            ch = mc.integer()
        except AseSyntaxError:
            ctx.problem(f"*MESH_MAPPINGCHANNEL {mc.args.strip()!r} is not a channel "
                           "number; skipped", mc, code="uv.bad-channel")
            continue
        name = f"map{ch}"
        k = 2
        while name in names:
            name = f"map{ch}_{k}"
            k += 1
        if name != f"map{ch}":
            ctx.problem(f"map channel {ch} of {node.name!r} appears twice; the second"
                           f" copy became UV set {name!r}", mc, code="uv.duplicate-channel")
        uv = _channel(mc, mesh, name, node, ctx)
        origin[name] = mc.child("MESH_TFACELIST") or mc
        if uv is not None:
            names.add(name)
            sets.append((ch, uv))
    sets = [(ch, uv) for ch, uv in sets
            if _used(uv, mesh, node, origin.get(uv.name, block), ctx, complete)]
    complete.clear()
    if not sets:
        return
    sets.sort(key=lambda cs: (cs[1].name != "map1", cs[0]))
    uv_sets = [s for _, s in sets]
    if uv_sets[0].name != "map1":
        uv_sets.insert(0, UVSet("map1", np.zeros((0, 2)),
                                np.full((mesh.num_faces, 3), -1, dtype=np.int64)))
    mesh.uv_sets = uv_sets
    ctx.report.count("uv_sets", len(uv_sets))


def _used(uv: UVSet, mesh: Mesh, node: Node, where: Block, ctx: ConvertContext,
          complete: set[int]) -> bool:
    """False (reported at ``where``, the set's face list) for a UV set that no face uses:
    it is not written, since some .ma readers reject a UV set without face mapping.
    ``complete``: id() of the sets known to map every face (:func:`_place_faces`)."""
    if id(uv) in complete and mesh.face_valid.any():
        return True  # (every face has its texture face: any valid face uses the set)
    faces = uv.faces[mesh.face_valid]
    if len(faces) and (faces >= 0).all(axis=1).any():
        return True
    ctx.problem(f"UV set {uv.name!r} of {node.name!r}: no face uses it; not written", where,
                code="uv.unused-set")
    return False


def _channel(block: Block, mesh: Mesh, name: str, node: Node, ctx: ConvertContext) -> UVSet | None:
    """One channel's TVERT/TFACE lists (children of ``block``) -> a UV set, or None."""
    tvl = block.child("MESH_TVERTLIST")
    tfl = block.child("MESH_TFACELIST")
    if tvl is None and tfl is None:
        return None
    if tvl is None or tfl is None:
        ctx.problem(f"UV set {name!r} of {node.name!r} has a "
                       "texture vertex list or a texture face list but not both; skipped", tvl or tfl or block,
                       code="uv.incomplete")
        return None
    rows = ctx.parse(tvl, parse_rows, "MESH_TVERT", 4)
    tv, tv_present = by_index(rows, block.get_int("MESH_NUMTVERTEX"), "texture vertex",
                                      tvl, ctx.problem)
    tv = finite_or_zero(tv, "texture vertices", tvl, ctx.problem)
    if tv.shape[1] > 2 and tv[:, 2].any():  # (finite by now: nonzero is != 0)
        ctx.problem(f"UV set {name!r} of {node.name!r}: the W coordinate of "
                       f"{int(np.count_nonzero(tv[:, 2]))} texture vertices dropped (Maya UVs are 2-D)", tvl,
                       code="uv.w-dropped")
    frows = ctx.parse(tfl, parse_rows, "MESH_TFACE", 4)
    return _place_faces(frows, tv[:, :2], tv_present, block.get_int("MESH_NUMTVFACES"),
                        mesh, name, node, tfl, ctx)


def _place_faces(frows: np.ndarray, uvs: np.ndarray, uv_present: np.ndarray,
                 declared: int | None, mesh: Mesh, name: str, node: Node, where: Block,
                 ctx: ConvertContext) -> UVSet:
    """TFACE rows (index, a, b, c) -> (F, 3) indices aligned with the mesh face list."""
    placed, present = by_index(frows, declared, "texture face", where, ctx.problem)
    nf = mesh.num_faces
    if len(placed) == nf and len(uvs) and present.all() and uv_present.all():
        # The usual case, in whole-array steps: one texture face per face, every index
        # an integer naming a texture vertex (NaN and inf fail the equality).
        idx = placed.astype(np.int64)
        if (idx == placed).all() and idx.min() >= 0 and idx.max() < len(uvs):
            uv = UVSet(name, uvs, idx)
            ctx.scene.state(_Complete).ids.add(id(uv))
            return uv
    faces = np.full((nf, 3), -1, dtype=np.int64)
    if len(placed) > nf:
        extra = int(present[nf:].sum())
        if extra:
            ctx.problem(f"{extra} texture face(s) of {node.name!r} have no matching"
                           " *MESH_FACE; ignored", where, code="uv.extra-faces")
        placed, present = placed[:nf], present[:nf]
    idx = np.where(np.isfinite(placed) & (placed == np.floor(placed)), placed, -1).astype(np.int64)
    ok = (idx >= 0) & (idx < len(uvs))
    ok[ok] &= uv_present[idx[ok]]
    bad_faces = present & ~ok.all(axis=1)
    if bad_faces.any():
        ctx.problem(f"{int(bad_faces.sum())} texture face(s) of {node.name!r} in UV"
                       f" set {name!r} use a missing or out-of-range texture vertex; those"
                       " faces have no UVs in that set", where, code="uv.bad-index")
    good = present & ok.all(axis=1)
    faces[: len(idx)][good] = idx[good]
    missing = mesh.face_valid & (faces < 0).any(axis=1)
    # (A set no face uses at all is reported, and dropped, by _used.)
    if missing.any() and not bad_faces.any() and not missing[mesh.face_valid].all():
        ctx.problem(f"{int(missing.sum())} face(s) of {node.name!r} have no texture"
                       f" face in UV set {name!r}", where, code="uv.faces-missing")
    return UVSet(name, uvs, faces)


def _facemap(block: Block, mesh: Mesh, node: Node, ctx: ConvertContext) -> UVSet | None:
    """``*MESH_FACEMAPLIST`` -> three own UVs per face (face index = the FACEMAP's index)."""
    index: list[int] = []
    coords: list[list[float]] = []
    for fm in block.iter("MESH_FACEMAP"):
        verts = fm.all("MESH_FACEMAPVERT")
        try:
            i = fm.integer()
            uvw = [v.numbers(2) for v in verts]
        except AseSyntaxError as exc:
            ctx.problem(f"unreadable *MESH_FACEMAP ({exc}); face skipped", fm,
                        code="uv.bad-facemap")
            continue
        if len(uvw) != 3:
            ctx.problem(f"*MESH_FACEMAP {i} has {len(uvw)} *MESH_FACEMAPVERT, not 3;"
                           " face skipped", fm, code="uv.bad-facemap")
            continue
        index.append(i)
        coords.extend(u[:2] for u in uvw)
    for child in block.children or ():
        if child.keyword != "MESH_FACEMAP":
            ctx.unhandled(child, "MESH_FACEMAPLIST")
    if not index:
        return None
    uvs = finite_or_zero(np.array(coords, dtype=np.float64).reshape(-1, 2),
                                 "face-map UVs", block, ctx.problem)
    n = len(index)
    rows = np.c_[np.array(index, dtype=np.float64), np.arange(3 * n).reshape(n, 3)]
    return _place_faces(rows, uvs, np.ones(len(uvs), dtype=bool), None, mesh, "map1", node,
                        block, ctx)
