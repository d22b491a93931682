"""``*GEOMOBJECT/*MESH_ANIMATION`` (Max's "Animated Mesh" export) -> deformation in Maya.

Facts this relies on (docs/format-notes.md ASE §7, MA §3.8):
* ``*MESH_ANIMATION { *MESH { *TIMEVALUE t ... } ... }`` is a sibling of the static
  ``*MESH``: one complete mesh per sampled frame, vertices in **world** space at that time.
* The static ``*MESH`` stays the base: its UVs, normals, colours and materials apply.

Constant topology (every frame has the base's vertex and face counts): a ``blendShape`` on
the base mesh with one target per frame, stored as per-vertex deltas (``pointArray``) in the
node's local space, exactly as Maya stores baked targets. Target ``i``'s weight is a linear
"tent" curve: 1 at its frame's time, 0 at the neighbouring frames' times, so at every frame
the mesh is that frame exactly and between two frames it moves linearly from one to the
other. Frames equal to the base need no target. The deformer plumbing is Maya's: the base
data in an intermediate shape ``<shape>Orig`` (written by the geometry plugin, told so through
``node.extras["geometry.orig_shape"]``), ``groupParts``/``groupId`` tagging every vertex,
the blendShape's output into the visible shape, which carries the shading.

Changing topology (a frame's counts differ): one mesh per frame under a group
``<name>_frames`` below the object, each switched on by stepped visibility keys
(``node.extras["animation.visibility"]``, written by the animation plugin) so exactly one
is visible at any time; the base shape is hidden.

Memory: each frame is parsed, turned into its deltas, formatted into the blendShape node and
let go before the next (the geometry plugin writes the base in its usual batches).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sceneconv.plugin import (AseSyntaxError, Block, ConvertContext, HandlerRegistry, MaWriter,
                              Mesh, Node, Position, Scene, by_index, declared_count,
                              finite_or_zero, hookimpl, mel, parse_faces, parse_rows, smallmat)

#: What a frame's *MESH holds that this plugin reads; the rest (UVs, normals...) is the
#: base's and is listed in the unhandled report.
_READ = ("TIMEVALUE", "MESH_NUMVERTEX", "MESH_NUMFACES", "MESH_VERTEX_LIST", "MESH_FACE_LIST")
_FULL = 6000  # inputTargetItem index of a target at weight 1 (5000 + 1000 * w)
_EPS = 1e-9  # deltas at or below this (world units) are "the base"


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    # Each frame's vertices: one text, one parse, like the base mesh's.
    register.bulk_list("MESH_VERTEX_LIST")
    register("GEOMOBJECT/MESH_ANIMATION", _mesh_animation, consumes=("MESH",))
    # After the geometry plugin's own end-of-object handler (order 0), which names the shape.
    register("GEOMOBJECT", _object_done, done=True, after="geometry")


class _Frames:
    """One object's animation as read: frame times in ticks, which frames carry a target."""

    def __init__(self, block: Block) -> None:
        self.at = Position(block.line, block.col)  # not the block: its text must go
        self.ticks: list[float] = []
        self.targets: list[int] = []  # target index of each frame, -1: equal to the base
        self.changing = False
        self.blend: str = ""  # the blendShape's name (constant topology)


@dataclass
class MeshAnimationState:
    """What this plugin keeps on a node (``node.state(MeshAnimationState)``). It stays on
    the node when the skeleton plugin moves a bone's mesh to a child (no
    ``follows_mesh``), as the animation's frames are placed by this node's NODE_TM."""

    frames: _Frames | None = None  # the object's *MESH_ANIMATION as read
    group: Node | None = None  # changing topology: the <name>_frames group
    nodes: list[Node] = field(default_factory=list)  # ... and its frame nodes, in file order
    #: constant topology: (blendShape target index, its weight's (ticks, value) keys)
    weights: list[tuple[int, np.ndarray]] = field(default_factory=list)


def _frame_mesh(frame: Block, ctx: ConvertContext, known: str | None = None
                ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray] | None:
    """A frame's world points, and its faces, smoothing masks and material ids (placed by
    the faces' own indices), or None if it has no vertex or face list. Faces None: the face
    list is the text ``known`` (an earlier frame's, whose faces were the base's), so it is
    not parsed again: the face list is most of a frame's text, and the same in each."""
    vlist, flist = frame.child("MESH_VERTEX_LIST"), frame.child("MESH_FACE_LIST")
    if vlist is None or flist is None:
        ctx.problem("*MESH_ANIMATION frame without a vertex or face list; skipped", frame,
                    code="meshanim.empty-frame")
        return None
    rows = ctx.parse(vlist, parse_rows, "MESH_VERTEX", 4)
    nv = declared_count(frame, "MESH_NUMVERTEX", ctx)
    points, _ = by_index(rows, nv, "vertex", vlist, ctx.problem)
    points = finite_or_zero(points, "vertices", vlist, ctx.problem)
    if known is not None and flist.raw == known:
        empty = np.empty(0, dtype=np.int64)
        return points, None, empty.astype(np.uint64), empty
    table = ctx.parse(flist, parse_faces)
    ft = np.column_stack([table.index, table.abc, table.mtlid]).astype(np.float64)
    nf = declared_count(frame, "MESH_NUMFACES", ctx)
    placed, present = by_index(ft, nf, "face", flist, ctx.problem)
    placed = np.clip(placed, -1, 2.0**53).astype(np.int64)  # (no float -> int overflow)
    placed[~present] = -1  # a missing face row: no face
    smoothing = np.zeros(len(placed), dtype=np.uint64)
    ok = (table.index >= 0) & (table.index < len(placed))
    smoothing[table.index[ok]] = table.smoothing[ok]
    return points, placed[:, :3], smoothing, placed[:, 3]


def _frame_time(frame: Block, seen: set[float], ctx: ConvertContext) -> float | None:
    """A frame's ``*TIMEVALUE`` (ticks), or None (reported) when it has none of its own."""
    child = frame.child("TIMEVALUE")
    try:
        ticks = child.number() if child is not None else None
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; frame skipped", child, code="meshanim.bad-time")
        return None
    if ticks is None or not abs(ticks) <= 1e15 or ticks in seen:
        ctx.problem("*MESH_ANIMATION frame without a usable *TIMEVALUE; skipped"
                    if ticks is None or not abs(ticks) <= 1e15
                    else f"second frame at *TIMEVALUE {ticks:g}; skipped", frame,
                        code="meshanim.bad-time")
        return None
    return ticks


def _row_counts(frame: Block) -> tuple[int, int] | None:
    """A frame's vertex and face rows, counted in the text (their row keywords) without
    parsing it: whether the topology changes decides how every frame is written."""
    vlist, flist = frame.child("MESH_VERTEX_LIST"), frame.child("MESH_FACE_LIST")
    if vlist is None or flist is None:
        return None
    return ((vlist.raw or "").count("*"), (flist.raw or "").upper().count("*MESH_FACE"))


def _mesh_animation(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    base = node.mesh
    if base is None:
        ctx.problem(f"*MESH_ANIMATION of {node.name!r} comes before (or without) its *MESH;"
                    " not converted", block, code="meshanim.no-base")
        return
    own = node.state(MeshAnimationState)
    if own.frames is not None:
        ctx.problem(f"second *MESH_ANIMATION in {node.name!r} ignored", block,
                    code="meshanim.duplicate")
        return
    state = own.frames = _Frames(block)
    frames = block.all("MESH")
    topology = (len(base.points), base.num_faces)
    state.changing = any(_row_counts(f) not in (topology, None) for f in frames)
    seen: set[float] = set()
    known: str | None = None  # face-list text known to hold the base's faces
    for frame in frames:
        for child in frame.children or ():
            if child.keyword not in _READ:
                ctx.unhandled(child, "MESH")
        ticks = _frame_time(frame, seen, ctx)
        if ticks is None:
            continue
        found = _frame_mesh(frame, ctx, known)
        if found is None:
            continue
        points, faces, smoothing, mtlid = found
        if state.changing:
            assert faces is not None
            _add_frame_node(node, (points, faces, smoothing, mtlid), ticks, frame, ctx)
        else:
            if points.shape != base.points.shape:
                ctx.problem(f"frame {ticks:g} of {node.name!r} has {len(points)} vertices, the"
                            f" base {len(base.points)}; skipped", frame,
                                code="meshanim.vertex-count")
                continue
            if faces is not None and (faces.shape != base.faces.shape or not np.array_equal(
                    faces[base.face_valid], base.faces[base.face_valid])):  # (faces kept)
                ctx.problem(f"frame {ticks:g} of {node.name!r} connects its vertices"
                            " differently from the base; its vertex positions are used", frame,
                                code="meshanim.topology")
            elif faces is not None:
                known = frame.child("MESH_FACE_LIST").raw  # type: ignore[union-attr]
            state.targets.append(_add_target(node, state, points, ctx))
        seen.add(ticks)
        state.ticks.append(ticks)
    ctx.report.count("mesh_animation_frames", len(state.ticks))


def _add_target(node: Node, state: _Frames, points: np.ndarray, ctx: ConvertContext) -> int:
    """Write one frame's deltas into the blendShape now; its index, or -1 if it is the base."""
    base = node.mesh
    assert base is not None
    delta = smallmat.mul(points - base.points, _to_local(node, ctx)[:3, :3])
    moving = np.flatnonzero((np.abs(points - base.points) > _EPS).any(axis=1))
    if not len(moving):
        return -1
    index = sum(1 for t in state.targets if t >= 0)
    if ctx.writer is None:  # only read: nothing is written
        return index
    if not state.blend:
        state.blend = ctx.names.claim(f"{node.maya_name}_blendShape")
        ctx.writer.create_node("blendShape", state.blend)
    item = ctx.writer.node(state.blend)
    rows = np.ones((len(moving), 4))
    rows[:, :3] = delta[moving]
    plug = f".it[0].itg[{index}].iti[{_FULL}]"
    item.set_data(f"{plug}.ipt", "pointArray",
                  f"{len(moving)}\n\t\t{mel.table(rows)}")
    item.set_component_list(f"{plug}.ict", _vertex_ranges(moving))
    return index


def _to_local(node: Node, ctx: ConvertContext) -> np.ndarray:
    """Max world -> the node's Maya local space (the geometry plugin's map for points)."""
    return smallmat.mul(smallmat.inv_affine(node.world), ctx.axes.frame_inv(node.native_axes))


def _vertex_ranges(indices: np.ndarray) -> list[str]:
    """Sorted vertex indices -> ``vtx[a:b]`` components."""
    breaks = np.flatnonzero(np.diff(indices) != 1)
    starts = np.r_[indices[0], indices[breaks + 1]].tolist()
    ends = np.r_[indices[breaks], indices[-1]].tolist()
    return [f"vtx[{a}]" if a == b else f"vtx[{a}:{b}]" for a, b in zip(starts, ends)]


def _add_frame_node(node: Node, arrays: tuple[np.ndarray, ...], ticks: float, frame: Block,
                    ctx: ConvertContext) -> None:
    """A changing-topology frame: a mesh node of its own under the object's frame group
    (written by the hierarchy and geometry plugins like any mesh)."""
    own = node.state(MeshAnimationState)
    group = own.group
    if group is None:
        group = own.group = _child(node, f"{node.name}_frames", "GROUP", node, ctx)
    made = own.nodes
    child = _child(node, f"{node.name}_frame{len(made)}", "GEOMOBJECT", group, ctx)
    made.append(child)
    points, faces, smoothing, mtlid = arrays
    in_range = ((faces >= 0) & (faces < len(points))).all(axis=1)
    valid = in_range & (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (
        faces[:, 0] != faces[:, 2])
    if not valid.all():
        ctx.problem(f"{int((~valid).sum())} face(s) of frame {ticks:g} of {node.name!r} are"
                    " degenerate or use a vertex out of range; dropped", frame,
                        code="meshanim.bad-faces")
    child.mesh = Mesh(points=points, faces=np.where(valid[:, None], faces, 0), face_valid=valid,
                      smoothing=smoothing, material_ids=mtlid)
    child.shape_type = "mesh"


def _child(node: Node, name: str, kind: str, parent: Node, ctx: ConvertContext) -> Node:
    child = Node(name=name, kind=kind, line=node.line, path=node.path, world=node.world,
                 has_tm=node.has_tm)
    child.parent_name = parent.name
    child.extras["hierarchy.group"] = parent  # linked to this very node, not by name
    ctx.scene.add_node(child)
    child.maya_name = ctx.names.claim(name)
    return child


def _object_done(block: Block, ctx: ConvertContext) -> None:
    """The object is complete (the geometry plugin named its shape): set up the deformer
    or the frame switching, now that every frame time is known."""
    node = ctx.optional_node
    if node is None:
        return
    own = node.state(MeshAnimationState)
    state = own.frames
    if state is None or not state.ticks:
        return
    if node.extras.get("animation.tracks"):
        ctx.problem(f"{node.name!r} has a *TM_ANIMATION and a *MESH_ANIMATION: the frames are"
                    " placed by the static NODE_TM, so the node's own motion comes on top",
                    state.at, code="meshanim.with-tm-animation")
    order = np.argsort(state.ticks, kind="stable")
    ticks = np.asarray(state.ticks)[order]
    if state.changing:
        for k, child in enumerate(own.nodes):
            if "material.ref" in node.extras:
                child.extras["material.ref"] = node.extras["material.ref"]
            child.extras["animation.visibility"] = _neighbour_keys(ticks, int(np.flatnonzero(
                order == k)[0]))
        return
    if not state.blend:
        return  # every frame equals the base, or only read
    targets = np.asarray(state.targets)[order]
    own.weights = [
        (int(targets[k]), _neighbour_keys(ticks, k)) for k in range(len(ticks)) if targets[k] >= 0]
    _plumb(node, state.blend, ctx)


def _neighbour_keys(ticks: np.ndarray, k: int) -> np.ndarray:
    """(ticks, value) keys: 1 at frame k, 0 at its neighbours' times. Linear, they are
    target k's weight (a tent); stepped, frame k's visibility (on until the next frame).
    Before the first key and after the last the value is held."""
    keys = [(ticks[k], 1.0)]
    if k > 0:
        keys.insert(0, (ticks[k - 1], 0.0))
    if k + 1 < len(ticks):
        keys.append((ticks[k + 1], 0.0))
    return np.array(keys)


def _plumb(node: Node, blend: str, ctx: ConvertContext) -> None:
    """Maya's deformer chain: <shape>Orig.w -> groupParts -> blendShape -> <shape>.i."""
    writer = ctx.writer
    assert writer is not None
    orig = ctx.names.claim(node.shape_name + "Orig")
    node.extras["geometry.orig_shape"] = orig
    group_id = writer.create_node("groupId", ctx.names.claim(f"{blend}GroupId"))
    group_id.set(".ihi", 0)
    parts = writer.create_node("groupParts", ctx.names.claim(f"{blend}GroupParts"))
    parts.set(".ihi", 0)
    parts.set_component_list(".ic", ["vtx[*]"])
    writer.connect(f"{orig}.w", f"{parts.name}.ig")
    writer.connect(f"{group_id.name}.id", f"{parts.name}.gi")
    writer.connect(f"{parts.name}.og", f"{blend}.ip[0].ig")
    writer.connect(f"{group_id.name}.id", f"{blend}.ip[0].gi")
    writer.connect(f"{blend}.og[0]", f"{node.shape_name}.i")


@hookimpl(trylast=True)
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    for node in scene.nodes:
        if node.kind != "GEOMOBJECT":
            continue  # (no state made on the other nodes)
        own = node.state(MeshAnimationState)
        if own.group is not None and node.shape_name:
            writer.node(node.shape_name).set(".v", False)  # the frames take its place
        for index, keys in own.weights:
            state = own.frames
            assert state is not None  # (weights come from its frames)
            curve = writer.create_node("animCurveTU", ctx.names.claim(f"{state.blend}_w{index}"))
            curve.set(".tan", 2)  # linear
            curve.set(".wgt", False)
            curve.set_array(".ktv", np.column_stack([keys[:, 0] / float(
                scene.info.ticks_per_frame or 160), keys[:, 1]]))
            writer.connect(f"{curve.name}.o", f"{state.blend}.w[{index}]")
            ctx.report.count("animation_curves")
