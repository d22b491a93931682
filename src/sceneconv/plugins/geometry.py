"""``*GEOMOBJECT/*MESH`` -> Maya mesh shape (points, edges, polyFaces, UV/colour sets, normals).

Facts this relies on (docs/format-notes.md ASE §6-7):
* MESH_VERTEX is in world space; Maya wants the node's local space: ``v @ NODE_TM^-1``.
* File-order triangles face outward in world space. Under a mirrored NODE_TM
  (negative determinant) local winding flips, so corners B and C are swapped, together
  with every per-corner array (UVs, colours, normals).
* Edge hardness comes from smoothing groups: an edge is soft iff the faces sharing it
  have a group in common.

Other plugins fill ``node.mesh.uv_sets`` / ``color_sets`` / ``normals`` /
``face_groups``; this plugin writes all of it, so the per-corner bookkeeping lives once.
A plugin that deforms the mesh (skeleton's skinCluster, mesh_animation's blendShape) names
an intermediate shape in ``node.extras["geometry.orig_shape"]`` before the mesh is written:
the data then go to that shape (``.io yes``, the deformer's input) and the shading to
``node.shape_name``, the visible shape, which the deformer's output feeds.
"""

from __future__ import annotations

import numpy as np

from sceneconv.plugin import (Axes, Block, ConvertContext, HandlerRegistry, MaWriter,
                              Mesh, Node, NodeBlock, Scene, by_index, counting, finite_or_zero,
                              hookimpl, mel, parse_faces, parse_rows, smallmat)
from sceneconv.plugin import declared_count

#: Meshes are written in batches of about this many faces, each spilled out of memory
#: (``MaWriter.spill``) before the next is built, when a scene has more than one batch:
#: memory then holds one batch, not the scene's every mesh.
SPILL_BATCH_FACES = 100_000


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    register.bulk_list("MESH_VERTEX_LIST")
    register.bulk_list("MESH_FACE_LIST")
    register("GEOMOBJECT/MESH", _mesh, consumes=("TIMEVALUE", "MESH_NUMVERTEX", "MESH_NUMFACES",
                                                 "MESH_VERTEX_LIST", "MESH_FACE_LIST"))
    register("GEOMOBJECT", _object_done, done=True)


class _Stream:
    """Meshes read but not written yet, and whether any went out early: this plugin's
    state of a file (``scene.state(_Stream)``)."""

    def __init__(self) -> None:
        self.pending: list[Node] = []
        self.work = 0
        self.spilled: set[int] = set()  # id() of nodes whose shape is written already


def _object_done(block: Block, ctx: ConvertContext) -> None:
    """A ``*GEOMOBJECT`` is complete (its UVs, colours and normals read): name its shape,
    and when a full batch of earlier meshes waits, write that batch out now (the arrays
    go; only what the scene-wide fix-ups need stays)."""
    node = ctx.optional_node
    if node is None or node.mesh is None or node.shape_name:
        return
    node.shape_name = ctx.names.claim(node.maya_name + "Shape")
    if ctx.writer is None:
        return  # only read: everything stays for sceneconv_emit
    stream = ctx.scene.state(_Stream)
    if stream.work >= SPILL_BATCH_FACES:  # a batch is full and another mesh follows
        _emit_meshes(stream.pending, True, ctx.writer, ctx, shading=False)
        stream.spilled.update(id(n) for n in stream.pending)
        stream.pending, stream.work = [], 0
    stream.pending.append(node)
    stream.work += node.mesh.num_faces


def _mesh(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    if node.mesh is not None:
        ctx.problem(f"second *MESH in {node.name!r} ignored", block, code="mesh.duplicate")
        return
    nv = declared_count(block, "MESH_NUMVERTEX", ctx)
    nf = declared_count(block, "MESH_NUMFACES", ctx)
    vlist = block.child("MESH_VERTEX_LIST")
    flist = block.child("MESH_FACE_LIST")
    if vlist is None or flist is None:
        if (nv or 0) > 0 or (nf or 0) > 0:
            ctx.problem(f"*MESH of {node.name!r} has no vertex or face list; skipped", block,
                        code="mesh.empty")
        return
    rows = ctx.parse(vlist, parse_rows, "MESH_VERTEX", 4)
    points, present = by_index(rows, nv, "vertex", vlist, ctx.problem)
    points = finite_or_zero(points, "vertices", vlist, ctx.problem)

    table = ctx.parse(flist, parse_faces)
    n = len(table.index)
    if n and (nf is None or nf == n) and table.index[-1] == n - 1 and (
            table.index == counting(n)).all():
        # Faces numbered 0..n-1 in order, as many as declared (by_index's fast path,
        # without the round trip through floats). The same clip as below for the material
        # ids (vertex indices out of range are dropped below, whatever their size).
        # np.minimum/np.maximum: np.clip's argument checks cost more than the clip here.
        faces = table.abc
        mtlid = np.minimum(np.maximum(table.mtlid, -(2**53)), 2**53)
        face_present = np.ones(n, dtype=bool)
        every_face = True
        smoothing = table.smoothing
    else:
        ft = np.column_stack([table.index, table.abc, table.mtlid]).astype(np.float64)
        placed, face_present = by_index(ft, nf, "face", flist, ctx.problem)
        # Indices were parsed saturating at int64's limits; clip before the cast back so
        # no float -> int overflow happens (anything that large is out of range anyway).
        placed = np.clip(placed, -(2.0**53), 2.0**53)
        faces = placed[:, :3].astype(np.int64)
        mtlid = placed[:, 3].astype(np.int64)
        smoothing = np.zeros(len(placed), dtype=np.uint64)
        ok_rows = (table.index >= 0) & (table.index < len(placed))
        smoothing[table.index[ok_rows]] = table.smoothing[ok_rows]
        every_face = False

    nverts = len(points)
    # (Viewed as unsigned, a negative index is above any vertex count: one reduction.)
    if every_face and len(faces) and faces.dtype == np.int64 and int(
            faces.view(np.uint64).max()) < nverts and present.all():
        # The usual case in a few whole-array steps: every face present, every index in
        # range, every vertex present; only degenerate faces remain to be found (a
        # repeated vertex shows as two equal neighbours once a face's indices are sorted).
        ordered = np.sort(faces, axis=1)
        if not (ordered[:, 1:] == ordered[:, :-1]).any():
            _store(node, points, faces, face_present, smoothing, mtlid, ctx, all_valid=True)
            return
    in_range = ((faces >= 0) & (faces < nverts)).all(axis=1)
    valid = face_present & in_range
    if (face_present & ~in_range).any():
        ctx.problem(f"{int((face_present & ~in_range).sum())} face(s) of {node.name!r}"
                       " use a vertex index out of range; dropped", flist,
                       code="mesh.bad-vertex-index")
    safe = np.where(valid[:, None], faces, 0)
    valid &= present[safe].all(axis=1) if nverts else False
    degenerate = valid & ((safe[:, 0] == safe[:, 1]) | (safe[:, 1] == safe[:, 2])
                          | (safe[:, 0] == safe[:, 2]))
    if degenerate.any():
        ctx.problem(f"{int(degenerate.sum())} degenerate face(s) of {node.name!r}"
                       " (a repeated vertex) dropped", flist, code="mesh.degenerate-face")
        valid &= ~degenerate
    _store(node, points, safe, valid, smoothing, mtlid, ctx)


def _store(node: Node, points: np.ndarray, faces: np.ndarray, valid: np.ndarray,
           smoothing: np.ndarray, mtlid: np.ndarray, ctx: ConvertContext,
           all_valid: bool = False) -> None:
    node.mesh = Mesh(points=points, faces=faces, face_valid=valid, smoothing=smoothing,
                     material_ids=mtlid)
    node.shape_type = "mesh"
    ctx.report.count("meshes")
    ctx.report.count("vertices", len(points))
    ctx.report.count("faces", len(valid) if all_valid else int(valid.sum()))


@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    for node in scene.nodes:  # meshes outside a *GEOMOBJECT path (another plugin's)
        if node.mesh is not None and not node.shape_name:
            node.shape_name = ctx.names.claim(node.maya_name + "Shape")


# -- emitting --------------------------------------------------------------------------
def edge_table(tris: np.ndarray, nverts: int,
               smoothing: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Triangles (F, 3) -> unique undirected edges (E, 2), signed face edges (F, 3) and
    edge softness (E,).

    A face edge ``e >= 0`` runs edges[e][0] -> edges[e][1]; ``-(e+1)`` runs backwards,
    as polyFaces wants. An edge is soft (1) where every face using it shares a smoothing
    group and there are at least two. One int64 key per edge makes all of it a single
    1-D sort (what ``np.unique(..., return_inverse=True)`` does, without its per-call
    overhead, which dominates on the small meshes of a big scene).
    """
    return edge_tables([(tris, nverts, smoothing)])[0]


EdgeTable = tuple[np.ndarray, np.ndarray, np.ndarray]


def edge_tables(meshes: list[tuple[np.ndarray, int, np.ndarray]]) -> list[EdgeTable]:
    """:func:`edge_table` of many meshes ``(tris, nverts, smoothing)`` in one pass: the
    same arrays, for a fraction of the per-call cost that dominates small meshes.

    Each mesh's vertices are numbered after the previous meshes' (one key space), so the
    one stable sort orders the corners mesh by mesh, and within a mesh exactly as
    :func:`edge_table` does; each mesh's edges and edge numbers are then cut out and
    renumbered from 0."""
    if not meshes:
        return []
    nverts = np.array([m[1] for m in meshes], dtype=np.int64)
    nfaces = np.array([len(m[0]) for m in meshes], dtype=np.int64)
    vstart = np.zeros(len(meshes) + 1, dtype=np.int64)
    np.cumsum(nverts, out=vstart[1:])
    width = max(int(vstart[-1]), 1)
    face_mesh = np.repeat(np.arange(len(meshes)), nfaces)
    a = np.concatenate([m[0] for m in meshes]).astype(np.int64) + vstart[face_mesh][:, None]
    smoothing = np.concatenate([m[2] for m in meshes])
    b = a[:, _NEXT_CORNER]
    keys = (np.minimum(a, b) * width + np.maximum(a, b)).ravel()
    n = len(keys)
    order = keys.argsort(kind="stable")
    sorted_keys = keys[order]
    first = np.empty(n, dtype=bool)
    first[:1] = True
    np.not_equal(sorted_keys[1:], sorted_keys[:-1], out=first[1:])
    starts = np.flatnonzero(first)
    uniq = sorted_keys[starts]
    inverse = np.empty(n, dtype=np.int64)
    inverse[order] = np.cumsum(first) - 1
    inverse = inverse.reshape(a.shape)
    lo = uniq // width
    # The first edge of each mesh: its keys start at (its first vertex) * width.
    estart = np.searchsorted(uniq, vstart * width)
    local = inverse - estart[face_mesh][:, None]
    signed = np.where(a == lo[inverse], local, -local - 1)
    soft = np.zeros(len(uniq), dtype=np.int64)
    if n:
        common = np.bitwise_and.reduceat(np.repeat(smoothing, 3)[order], starts)
        counts = np.empty(len(starts), dtype=np.int64)
        counts[:-1] = starts[1:] - starts[:-1]
        counts[-1] = n - starts[-1]
        soft[(common != 0) & (counts >= 2)] = 1
    edges = np.empty((len(uniq), 2), dtype=np.int64)
    edges[:, 0] = lo
    edges[:, 1] = uniq - lo * width
    out: list[EdgeTable] = []
    fstart = np.zeros(len(meshes) + 1, dtype=np.int64)
    np.cumsum(nfaces, out=fstart[1:])
    for e0, e1, f0, f1, v0 in zip(estart[:-1].tolist(), estart[1:].tolist(),
                                  fstart[:-1].tolist(), fstart[1:].tolist(),
                                  vstart[:-1].tolist()):
        out.append((edges[e0:e1] - v0, signed[f0:f1], soft[e0:e1]))
    return out


#: Meshes of at most this many faces get their edge tables in one pass for the whole batch
#: (their per-call cost is most of the work); bigger ones in their own fill, one at a time,
#: so a batch of big meshes never holds all their edge arrays at once.
_BATCH_EDGE_FACES = 4096
_NEXT_CORNER = np.array([1, 2, 0])
_SWAPPED = np.array([0, 2, 1])  # corners A, C, B: the winding of a mirrored node


#: Faces formatted at once by the polyFaces text's ``%`` path (see :func:`_poly_faces`).
POLY_FACES_PIECE = 16384


def _poly_faces(signed: np.ndarray, uv_faces: list[tuple[int, np.ndarray]],
                color_faces: list[tuple[int, np.ndarray]]) -> str:
    """The polyFaces body: ``f 3 e0 e1 e2`` then ``mu``/``mc`` lines per face.

    A face gets an ``mu``/``mc`` line for a set only if all its corners have a value there.
    Faces are grouped by which sets they have (nearly always one group: all or none), and
    each group is formatted in one call; then the rows are put back in face order.
    """
    n = len(signed)
    sets = [(f"mu {s}", a) for s, a in uv_faces] + [(f"mc {s}", a) for s, a in color_faces]
    complete = [bool(a.min(initial=0) >= 0) for _, a in sets]
    has = None if all(complete) else np.stack(
        [(a >= 0).all(axis=1) for _, a in sets], axis=1)  # (F, sets)
    if has is None or has.all() or not has.any():  # one group: format everything in one call
        on = np.ones(len(sets), bool) if has is None else (
            has[0] if n else np.zeros(len(sets), bool))
        heads = [head for (head, _), o in zip(sets, on) if o]
        table = np.concatenate([signed] + [a for (_, a), o in zip(sets, on) if o], axis=1)
        cells = mel.integer_cells(table.ravel())
        if cells is not None:  # the same text, joined from looked-up numbers
            after = []
            for nxt in [*heads, "f"]:
                after += [" ", " ", f"\n\t\t{nxt} 3 "]
            return "\n\t\tf 3 " + mel.joined_cells(cells, table.shape[1], after)[
                : -len("\n\t\tf 3 ")]
        # A face's lines, formatted POLY_FACES_PIECE faces at a time: the numbers as
        # Python ints (36 bytes each) and the template then exist for a piece, not for
        # all of a huge mesh's faces at once (80 MB of a 180 000-face mesh's peak).
        template = "\n\t\tf 3 %d %d %d" + "".join(f"\n\t\t{head} 3 %d %d %d"
                                                  for head in heads)
        pieces = [table] if n <= POLY_FACES_PIECE else np.split(
            table, range(POLY_FACES_PIECE, n, POLY_FACES_PIECE))  # (np.split: ~4 us a mesh)
        return "".join(template * len(piece) % tuple(piece.ravel().tolist()) for piece in pieces)
    patterns, group = np.unique(has, axis=0, return_inverse=True)
    rows: list[str] = [""] * n
    for g, pattern in enumerate(patterns):
        members = np.flatnonzero(group.reshape(-1) == g)
        template = "f 3 %d %d %d" + "".join(
            f"\n\t\t{head} 3 %d %d %d" for (head, _), on in zip(sets, pattern) if on)
        cols = [signed[members]] + [a[members] for (_, a), on in zip(sets, pattern) if on]
        text = (template + "\x00") * len(members) % tuple(np.concatenate(cols, axis=1).ravel().tolist())
        for i, row in zip(members.tolist(), text.split("\x00")):
            rows[i] = row
    return "\n\t\t" + "\n\t\t".join(rows)


def _ranges(indices: np.ndarray) -> list[str]:
    """Sorted face indices -> ``f[a:b]`` component strings."""
    if not len(indices):
        return []
    idx = np.sort(indices)
    breaks = np.flatnonzero(np.diff(idx) != 1)
    starts = np.r_[idx[0], idx[breaks + 1]]
    ends = np.r_[idx[breaks], idx[-1]]
    return [f"f[{a}]" if a == b else f"f[{a}:{b}]" for a, b in zip(starts.tolist(), ends.tolist())]


@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    stream = scene.state(_Stream)
    nodes = [node for node in scene.nodes if node.mesh is not None]
    # Shapes written while the file was read get their shading now, in node order (the
    # writer keeps these attributes for after the shapes).
    for node in nodes:
        if id(node) in stream.spilled:
            mesh = node.mesh
            assert mesh is not None
            _emit_shading(node, mesh, np.flatnonzero(mesh.face_valid),
                          writer.node(node.shape_name), writer, ctx)
            if not mesh.double_sided:
                writer.node(node.shape_name).set(".ds", False)
    # The rest go out in batches of about SPILL_BATCH_FACES faces: each batch is written
    # (spilled) and its arrays let go before the next is built, so a scene of many big
    # meshes never holds all their text at once. A scene that fits one batch stays in
    # memory and keeps the writer's parents-first order.
    nodes = [node for node in nodes if id(node) not in stream.spilled]
    batch: list[Node] = []
    work = 0
    spilled = bool(stream.spilled)
    for i, node in enumerate(nodes):
        batch.append(node)
        work += node.mesh.num_faces  # type: ignore[union-attr]
        last = i == len(nodes) - 1
        if last or work >= SPILL_BATCH_FACES:
            spill = spilled or not last  # more meshes follow, or earlier ones went out
            _emit_meshes(batch, spill, writer, ctx)
            spilled |= spill
            batch, work = [], 0


def _emit_meshes(nodes: list[Node], spill: bool, writer: MaWriter, ctx: ConvertContext,
                 shading: bool = True) -> None:
    shapes = [_data_shape(node, writer) for node in nodes]
    # The edges of the whole batch in one pass (per-mesh calls cost more than the work on
    # small meshes); then a shape's attributes depend on nothing but its own node and
    # edges: filled for the whole batch, then the shading, in node order (or, for a batch written while the file is read, in
    # sceneconv_emit).
    placed = [_placement(node, ctx.axes) for node in nodes]
    small = [i for i, p in enumerate(placed) if len(p.tris) <= _BATCH_EDGE_FACES]
    edges: list[EdgeTable | None] = [None] * len(nodes)  # None: computed in the fill
    for i, table in zip(small, edge_tables([
            (placed[i].tris, len(nodes[i].mesh.points), placed[i].smoothing)  # type: ignore[union-attr]
            for i in small])):
        edges[i] = table
    for shape, node, place, edge in zip(shapes, nodes, placed, edges):
        _fill_shape(shape, node, place, edge, ctx.axes)
    for node, shape in zip(nodes, shapes) if shading else ():
        mesh = node.mesh
        assert mesh is not None
        visible = writer.node(node.shape_name) if shape.name != node.shape_name else shape
        _emit_shading(node, mesh, np.flatnonzero(mesh.face_valid), visible, writer, ctx)
        if not mesh.double_sided:
            visible.set(".ds", False)
    if spill:
        writer.spill(shapes)
        for node in nodes:
            node.mesh.release()  # type: ignore[union-attr]


def _data_shape(node: Node, writer: MaWriter) -> NodeBlock:
    """The shape that holds the mesh's data: its own shape, or, when a deformer plugin
    drives it (``node.extras["geometry.orig_shape"]``, the skeleton plugin's skinCluster),
    an intermediate ``...Orig`` shape after the visible one, which then holds no data:
    the deformer's output feeds it, as in Maya's own files (MA §3.7)."""
    orig = node.extras.get("geometry.orig_shape")
    if not orig:
        return writer.create_node("mesh", node.shape_name, node.maya_name)
    writer.create_node("mesh", node.shape_name, node.maya_name).set(".v", keyable=False)
    return writer.create_node("mesh", orig, node.maya_name).set(".io", True)


class _Placement:
    """How a mesh goes to its node's local space: the matrix, the kept triangles (corners
    in output order) and their smoothing groups; ``per_face`` does the same to any
    per-face array."""

    __slots__ = ("to_local", "valid", "every", "swap", "tris", "smoothing")

    def __init__(self, to_local: np.ndarray, valid: np.ndarray, swap: bool,
                 faces: np.ndarray, smoothing: np.ndarray) -> None:
        self.to_local = to_local
        self.valid = valid
        self.every = bool(valid.all())
        self.swap = swap
        self.tris = self.per_face(faces)
        self.smoothing = smoothing if self.every else smoothing[valid]

    def per_face(self, a: np.ndarray) -> np.ndarray:
        """Kept faces, corners in output order (an identity is skipped: no copy)."""
        a = a if self.every else a[self.valid]
        return a[:, _SWAPPED] if self.swap else a


def _placement(node: Node, axes: Axes) -> _Placement:
    mesh = node.mesh
    assert mesh is not None
    to_local = smallmat.mul(smallmat.inv_affine(node.world), axes.frame_inv(node.native_axes))
    swap = bool(smallmat.det3(to_local[:3, :3]) < 0)  # node.mirrored, from the inverse
    return _Placement(to_local, mesh.face_valid, swap, mesh.faces, mesh.smoothing)


def _fill_shape(shape: NodeBlock, node: Node, placed: _Placement,
                edge_info: EdgeTable | None, axes: Axes) -> None:
    """The mesh shape's attribute lines (points, edges, normals, UVs, colours, faces).
    From its arguments alone: the node, its mesh placed in local space (:func:`_placement`) and its :func:`edge_table` (None:
    computed here)."""
    mesh = node.mesh
    assert mesh is not None
    to_local, tris, per_face = placed.to_local, placed.tris, placed.per_face
    points = smallmat.points(mesh.points, to_local)
    edges, signed, soft = edge_info or edge_table(tris, len(points), placed.smoothing)

    shape.set(".v", keyable=False)
    uv_faces: list[tuple[int, np.ndarray]] = []
    for s, uv in enumerate(mesh.uv_sets):
        shape.set_string(f".uvst[{s}].uvsn", uv.name)
        shape.set_array(f".uvst[{s}].uvsp", uv.uvs, type="float2")
        uv_faces.append((s, per_face(uv.faces)))
    if mesh.uv_sets:
        shape.set_string(".cuvs", mesh.uv_sets[0].name)
    color_faces: list[tuple[int, np.ndarray]] = []
    for s, cs in enumerate(mesh.color_sets):
        shape.set_string(f".clst[{s}].clsn", cs.name)
        if cs.colors.shape[1] == 3:
            shape.set(f".clst[{s}].rprt", 3)
        shape.set_array(f".clst[{s}].clsp", cs.colors)
        color_faces.append((s, per_face(cs.faces)))
    if mesh.color_sets:
        shape.set_string(".ccls", mesh.color_sets[0].name)
        shape.set(".dcol", True)
    shape.set_array(".vt", points)
    ed = np.empty((len(edges), 3), dtype=np.int64)  # (np.column_stack costs more, per mesh)
    ed[:, :2] = edges
    ed[:, 2] = soft
    shape.set_array(".ed", ed, integer=True)
    if mesh.normals is not None:
        normals = axes.vectors_to_local(per_face(mesh.normals).reshape(-1, 3),
                                        node.native_axes)
        length = smallmat.norm(normals, keepdims=True)
        # NaN (no file normal for that corner) or zero length -> Maya's "no user normal".
        ok = np.isfinite(length) & (length > 1e-12)
        # Unit length to the file's precision: written as the file has them (exact file
        # values, and a few thousand distinct numbers that format fast); others scaled.
        unit = ok & (np.abs(length - 1.0) <= 1e-3)
        if not unit.all():  # (nearly always they all are: then they stay as they are)
            normals = np.where(unit, normals,
                               np.where(ok, normals / np.where(ok, length, 1), 1e20))
        shape.set_array(".n", normals, type="float3")
    if len(tris):
        shape.set_data(f".fc[0:{len(tris) - 1}]", "polyFaces",
                       _poly_faces(signed, uv_faces, color_faces), size=len(tris),
                       capacity=3 * len(tris))


def _emit_shading(node: Node, mesh: Mesh, keep: np.ndarray, shape: NodeBlock,
                  writer: MaWriter, ctx: ConvertContext) -> None:
    """Every mesh in exactly one shading group, or every face in exactly one."""
    groups = mesh.face_groups
    if not groups:
        writer.connect(f"{node.shape_name}.iog", ":initialShadingGroup.dsm", next_available=True)
        return
    if len(groups) == 1 and groups[0].faces is None:
        writer.connect(f"{node.shape_name}.iog", f"{groups[0].shading_engine}.dsm",
                       next_available=True)
        return
    # Per-face groups are indexed like the ASE face list; renumber to the kept faces.
    new_index = np.full(mesh.num_faces, -1, dtype=np.int64)
    new_index[keep] = np.arange(len(keep))
    k = 0
    for group in groups:
        faces = new_index[group.faces] if group.faces is not None else np.arange(len(keep))
        faces = faces[faces >= 0]
        if not len(faces):
            continue
        shape.set_component_list(f".iog[0].og[{k}].gcl", _ranges(faces))
        gid = writer.create_node("groupId", ctx.names.claim(f"{node.shape_name}_groupId{k}"))
        gid.set(".ihi", 0)
        writer.connect(f"{gid.name}.id", f"{node.shape_name}.iog.og[{k}].gid")
        writer.connect(f"{group.shading_engine}.mwc", f"{node.shape_name}.iog.og[{k}].gco")
        writer.connect(f"{gid.name}.msg", f"{group.shading_engine}.gn", next_available=True)
        writer.connect(f"{node.shape_name}.iog.og[{k}]", f"{group.shading_engine}.dsm",
                       next_available=True)
        k += 1
