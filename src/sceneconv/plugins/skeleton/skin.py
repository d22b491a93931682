"""Skin weights -> Maya skinCluster (the skeleton plugin; rules in docs/plugins/skeleton.md).

Two exporter extensions carry weights (format-notes ASE §7; 3ds Max's own exporter has
none):

* ``*MESH_WEIGHTS { *MESH_NUMVERTEX n *MESH_NUMBONE k *MESH_BONE_LIST { *MESH_BONE_NAME
  i "name" ... } *MESH_BONE_VERTEX_LIST { *MESH_BONE_VERTEX v x y z (boneIndex weight)* } }``
  inside ``*MESH``; a bone index of -1 is an unused slot;
* the older top-level ``*MESH_SOFTSKINVERTS { meshName nverts (nweights ("bone" weight)*)* }``
  (no keywords inside: one token after another), bones added as they appear.

Bad weights are repaired and reported at their ``path:line:col``: a bone name that names
no node, a bone index outside the list, a negative or NaN weight (dropped), a vertex index
outside the mesh (dropped), a vertex with no usable weight (bound to the nearest
influence), counts that disagree with the rows (the rows win). Weights are normalised per
vertex; influences keep the bone-list order.

The Maya side is the classic plumbing every Maya version loads (MA §3.7; the skinned files
of the Maya corpus): the geometry plugin writes the rest geometry into the intermediate
shape ``<shape>Orig`` (``node.extras["geometry.orig_shape"]``), which feeds groupParts ->
tweak -> groupParts -> skinCluster -> the visible shape.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from sceneconv.plugin import Block, ConvertContext, MaWriter, Node, Position, Scene, smallmat

from .picking import make_joint, picking
from .state import BoneState

_SOFT_TOKEN = re.compile(r'"([^"\n]*)"|(\S+)')


@dataclass
class SkinSource:
    """Weights as read: flat (vertex, bone slot, weight) entries with their positions."""

    mesh_name: str
    at: Position
    bones: list[str]
    bone_at: list[Position]
    vertex: np.ndarray  # (E,) int64
    slot: np.ndarray  # (E,) int64, index into bones
    weight: np.ndarray  # (E,) float64
    where: Sequence[Position]  # per entry
    declared_vertices: int | None = None
    node: Node | None = None


@dataclass
class Skin:
    """A resolved skin: a mesh node, its influences (joints) and per-vertex weights."""

    node: Node
    joints: list[Node]
    weights: np.ndarray  # (vertices, influences), rows sum to 1
    names: dict[str, str] = field(default_factory=dict)


@dataclass
class SkinState:
    """The skeleton plugin's state of one file: skin weights as read, then the rig."""

    sources: list[SkinSource] = field(default_factory=list)
    rig: Rig | None = None  # the joints' bind pose, once the file is read


class Rig:
    """The joints of a file with their bind pose (Maya world matrices at the static frame)."""

    def __init__(self, joints: list[Node], world: dict[int, np.ndarray], radius: list[float],
                 compensate: list[bool]) -> None:
        self.joints = joints
        self.world = world  # id(node) -> Maya world matrix at bind, joints and ancestors
        self.radius = radius
        self.compensate = compensate
        self.skins: list[Skin] = []
        self.rigid: list[Node] = []  # meshes whose skin was unusable, rest shape written


def _sources(ctx: ConvertContext) -> list[SkinSource]:
    return ctx.scene.state(SkinState).sources


def _want_bones(names: list[str], ctx: ConvertContext) -> None:
    state = picking(ctx)
    for name in names:
        node = state.seen.get(name)
        if node is None:
            state.wanted.add(name)
        elif node.kind in ("GEOMOBJECT", "HELPEROBJECT"):
            make_joint(node, "skin", ctx)


def mesh_weights(block: Block, ctx: ConvertContext) -> None:
    """A ``*MESH_WEIGHTS`` block (the skeleton plugin's handler hands it over)."""
    node = ctx.node
    bones: list[str] = []
    bone_at: list[Position] = []
    blist = block.child("MESH_BONE_LIST")
    slots: dict[int, int] = {}
    for row in (blist.iter("MESH_BONE_NAME") if blist is not None else ()):
        words = row.words()
        try:
            index = int(words[0]) if words else -1
        except ValueError:
            index = -1
        name = _quoted(row.args)
        if index < 0 or name is None:
            ctx.problem("*MESH_BONE_NAME needs an index and a quoted name; skipped", row,
                        code="skin.bad-bone-name")
            continue
        if index in slots:
            ctx.problem(f"bone index {index} named twice; the later name is used", row,
                        code="skin.bone-named-twice")
            bones[slots[index]] = name
            continue
        slots[index] = len(bones)
        bones.append(name)
        bone_at.append(Position(row.line, row.col))
    declared = block.get_int("MESH_NUMBONE")
    if declared is not None and declared != len(slots):
        ctx.problem(f"*MESH_NUMBONE {declared} but {len(slots)} bone names; the names are used",
                    block.child("MESH_NUMBONE") or block, code="skin.bone-count")
    vlist = block.child("MESH_BONE_VERTEX_LIST")
    vertex, slot, weight, where = [], [], [], []
    fast = _fixed_rows(vlist.raw or "", slots) if vlist is not None else None
    if fast is not None:
        vertex, slot, weight = fast[:3]
        lines = [i for i, t in enumerate(vlist.raw.split("\n"))  # type: ignore[union-attr]
                 if t.strip()]
        rows = np.repeat(np.arange(len(fast[3])), fast[3])
        where = (_RowPositions(vlist.raw_line, lines, rows)  # type: ignore[union-attr,assignment]
                 if len(lines) == len(fast[3]) else [Position(vlist.raw_line, 1)] * len(vertex))  # type: ignore[union-attr]
    elif vlist is not None and vlist.raw is not None:
        for i, text in enumerate(vlist.raw.split("\n")):
            words = text.split()
            if not words:
                continue
            at = Position(vlist.raw_line + i, len(text) - len(text.lstrip()) + 1)
            if words[0] != "*MESH_BONE_VERTEX" or len(words) < 5 or len(words) % 2 == 0:
                ctx.problem("a *MESH_BONE_VERTEX row is 'v x y z' then (bone weight) pairs;"
                            " row skipped", at, code="skin.bad-row")
                continue
            try:
                v = int(words[1])
                pairs = [(int(float(words[k])), float(words[k + 1]))
                         for k in range(5, len(words), 2)]
            except ValueError:
                ctx.problem("unreadable *MESH_BONE_VERTEX row; skipped", at, code="skin.bad-row")
                continue
            for b, w in pairs:
                if b == -1:
                    continue  # an unused slot
                if b not in slots:
                    ctx.problem(f"bone index {b} is not in *MESH_BONE_LIST; weight dropped", at,
                                code="skin.bone-index")
                    continue
                vertex.append(v)
                slot.append(slots[b])
                weight.append(w)
                where.append(at)
    source = SkinSource(node.name, Position(block.line, block.col), bones, bone_at,
                        np.asarray(vertex, dtype=np.int64), np.asarray(slot, dtype=np.int64),
                        np.asarray(weight, dtype=np.float64), where,
                        block.get_int("MESH_NUMVERTEX"), node)
    _add(source, ctx)


class _RowPositions(Sequence[Position]):
    """The position of each weight entry of a block read in whole-array steps, made
    only for the entry a problem names (a 50 000-vertex skin has ~100 000 entries)."""

    def __init__(self, first_line: int, lines: list[int], rows: np.ndarray) -> None:
        self.first_line, self.lines, self.rows = first_line, lines, rows

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, i):  # type: ignore[no-untyped-def,override]
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        return Position(self.first_line + self.lines[int(self.rows[i])], 1)


def _fixed_rows(raw: str, slots: dict[int, int]):  # type: ignore[no-untyped-def]
    """The usual case in whole-array steps: every row has the same number of pairs, all
    numbers finite, every bone index -1 or in the list, weights not negative. Returns
    (vertex, slot, weight, entries per row) arrays, or None for the row-by-row path (which locates every
    problem)."""
    words = raw.split()
    marker = "*MESH_BONE_VERTEX"
    n = words.count(marker)
    if not n or len(words) % n or words[::len(words) // n].count(marker) != n:
        return None
    width = len(words) // n
    if width < 5 or width % 2 == 0:
        return None
    try:
        table = np.array(words, dtype=object).reshape(n, width)[:, 1:].astype(np.float64)
    except ValueError:
        return None
    if not np.isfinite(table).all():
        return None
    bones = table[:, 4::2]
    weights = table[:, 5::2]
    lookup = np.full(max(slots, default=0) + 2, -2, dtype=np.int64)
    for b, k in slots.items():
        lookup[b] = k
    index = bones.astype(np.int64)
    if (index != bones).any() or (index < -1).any() or (index >= len(lookup) - 1).any():
        return None
    slot = np.where(index == -1, -1, lookup[np.where(index == -1, 0, index)])
    if (slot == -2).any() or (weights < 0).any():
        return None
    used = index != -1
    per_row = used.sum(axis=1)
    vertex = np.repeat(table[:, 0].astype(np.int64), per_row)
    return vertex, slot[used], weights[used], per_row


def _quoted(args: str) -> str | None:
    m = re.search(r'"([^"]*)"', args)
    return m.group(1) if m else None


def soft_skin(block: Block, ctx: ConvertContext) -> None:
    """The top-level ``*MESH_SOFTSKINVERTS`` block (handed over by the skeleton plugin)."""
    raw = block.raw or ""
    tokens: list[tuple[str, Position]] = []
    for i, text in enumerate(raw.split("\n")):
        for m in _SOFT_TOKEN.finditer(text):
            word = m.group(1) if m.group(1) is not None else m.group(2)
            tokens.append((word, Position(block.raw_line + i, m.start() + 1)))
    if len(tokens) < 2:
        ctx.problem("*MESH_SOFTSKINVERTS needs a mesh name and a vertex count; ignored", block,
                    code="skin.soft-header")
        return
    (mesh_name, _), (count_text, count_at) = tokens[0], tokens[1]
    try:
        count = int(count_text)
    except ValueError:
        ctx.problem(f"*MESH_SOFTSKINVERTS vertex count {count_text!r} is not a number;"
                    " ignored", count_at, code="skin.soft-count")
        return
    bones: list[str] = []
    bone_at: list[Position] = []
    index: dict[str, int] = {}
    vertex, slot, weight, where = [], [], [], []
    k, v = 2, 0
    while k < len(tokens):
        text, at = tokens[k]
        try:
            n = int(text)
        except ValueError:
            ctx.problem(f"expected the weight count of vertex {v}, found {text!r}; the rest"
                        " of the block is ignored", at, code="skin.soft-truncated")
            break
        pairs = tokens[k + 1:k + 1 + 2 * n]
        if n < 0 or len(pairs) < 2 * n:
            ctx.problem(f"vertex {v} announces {n} weights but the block ends; ignored", at,
                        code="skin.soft-truncated")
            break
        for (name, name_at), (wtext, w_at) in zip(pairs[::2], pairs[1::2]):
            try:
                w = float(wtext)
            except ValueError:
                ctx.problem(f"weight {wtext!r} of vertex {v} is not a number; dropped", w_at,
                            code="skin.bad-weights")
                continue
            if name not in index:
                index[name] = len(bones)
                bones.append(name)
                bone_at.append(name_at)
            vertex.append(v)
            slot.append(index[name])
            weight.append(w)
            where.append(w_at)
        k += 1 + 2 * n
        v += 1
    if v != count:
        ctx.problem(f"*MESH_SOFTSKINVERTS of {mesh_name!r} announces {count} vertices but"
                    f" lists {v}; the rows are used", count_at, code="skin.soft-count")
    source = SkinSource(mesh_name, Position(block.line, block.col), bones, bone_at,
                        np.array(vertex, dtype=np.int64), np.array(slot, dtype=np.int64),
                        np.array(weight, dtype=np.float64), where, None, None)
    _add(source, ctx)


def _add(source: SkinSource, ctx: ConvertContext) -> None:
    _sources(ctx).append(source)
    _want_bones(source.bones, ctx)
    node = source.node
    if node is None:
        node = picking(ctx).seen.get(source.mesh_name)
        source.node = node
    if node is not None and node.mesh is not None and source.bones:
        if ctx.writer is not None and node.shape_name and ctx.writer.has_node(node.shape_name):
            ctx.problem(f"the mesh {node.name!r} was written before its skin weights were read;"
                        " it stays rigid", source.at, code="skin.mesh-written")
            source.node = None
            return
        node.extras["geometry.orig_shape"] = ctx.names.claim(
            (node.shape_name or node.maya_name + "Shape") + "Orig")


# -- after the read -------------------------------------------------------------------------
def resolve(scene: Scene, rig, ctx: ConvertContext) -> None:  # type: ignore[no-untyped-def]
    by_name: dict[str, Node] = {}
    for node in scene.nodes:
        by_name.setdefault(node.name, node)
    skinned: set[int] = set()
    for source in _sources(ctx):
        node = source.node
        if node is not None and node.mesh is None:  # a bone's own mesh, moved to its child
            node = next((c for c in node.children
                         if c.state(BoneState).bone_mesh is node), node)
        if node is not None and id(node) in skinned:
            ctx.problem(f"a second set of skin weights for {node.name!r}; ignored", source.at,
                        code="skin.duplicate")
            continue
        if node is None or node.mesh is None:
            if node is None and source.mesh_name not in by_name:
                ctx.problem(f"skin weights for {source.mesh_name!r}, which names no mesh;"
                            " ignored", source.at, code="skin.no-mesh")
            elif node is not None and node.mesh is None:
                ctx.problem(f"skin weights for {source.mesh_name!r}, which has no mesh;"
                            " ignored", source.at, code="skin.no-mesh")
            continue
        made = _resolve_one(source, node, by_name, rig, ctx)
        skinned.add(id(node))
        if made is not None:
            rig.skins.append(made)
            ctx.report.count("skinned_meshes")
        elif "geometry.orig_shape" not in node.extras:
            continue
        elif ctx.writer is not None and ctx.writer.has_node(node.extras["geometry.orig_shape"]):
            rig.rigid.append(node)  # the rest shape is out already: fed straight through
        else:
            node.extras.pop("geometry.orig_shape")
    claim_names(rig, ctx)


def _resolve_one(source: SkinSource, node: Node, by_name: dict[str, Node], rig,
                 ctx: ConvertContext) -> Skin | None:  # type: ignore[no-untyped-def]
    joints: list[Node] = []
    column = np.full(len(source.bones), -1, dtype=np.int64)
    for i, (name, at) in enumerate(zip(source.bones, source.bone_at)):
        bone = by_name.get(name)
        if bone is None or bone.dag_type != "joint":
            why = "names no node" if bone is None else "is not a bone object"
            ctx.problem(f"skin bone {name!r} of {node.name!r} {why}; its weights are dropped",
                        at, code="skin.unknown-bone")
            continue
        if bone in joints:
            column[i] = joints.index(bone)
            continue
        column[i] = len(joints)
        joints.append(bone)
    if not joints:
        ctx.problem(f"no skin bone of {node.name!r} names a bone; the mesh stays rigid",
                    source.at, code="skin.no-bone")
        return None
    nverts = len(node.mesh.points)
    if source.declared_vertices is not None and source.declared_vertices != nverts:
        ctx.problem(f"skin of {node.name!r} declares {source.declared_vertices} vertices, the"
                    f" mesh has {nverts}; the mesh's count is used", source.at,
                        code="skin.vertex-count")
    v, col, w = source.vertex, column[source.slot] if len(source.slot) else source.slot, \
        source.weight
    bad = ~np.isfinite(w) | (w < 0)
    _report_rows(bad, source, "negative or NaN weight(s) dropped", node, ctx)
    out = (v < 0) | (v >= nverts)
    _report_rows(out & ~bad, source, f"weight(s) for vertex indices outside 0..{nverts - 1}"
                 " dropped", node, ctx)
    keep = ~bad & ~out & (col >= 0) & (w > 0)
    v, col, w = v[keep], col[keep], w[keep]
    # one weight per (vertex, influence): a repeated pair adds up
    table = np.zeros((nverts, len(joints)))
    np.add.at(table, (v, col), w)
    total = table.sum(axis=1)
    empty = np.flatnonzero(total <= 0)
    if len(empty):
        ctx.problem(f"{len(empty)} vertex(es) of {node.name!r} have no usable skin weight"
                    " (none given, or they sum to 0); bound to the nearest bone", source.at,
                        code="skin.no-weight")
        pts = ctx.axes.points(node.mesh.points[empty])
        heads = np.array([rig.world[id(j)][3, :3] for j in joints])
        nearest = np.argmin(((pts[:, None, :] - heads[None]) ** 2).sum(axis=2), axis=1)
        table[empty, nearest] = 1.0
        total = table.sum(axis=1)
    off = np.abs(total - 1) > 1e-3
    if off.any():
        ctx.report.count("skin_weights_normalised", int(off.sum()))
    table /= total[:, None]
    return Skin(node, joints, table)


def _report_rows(mask: np.ndarray, source: SkinSource, what: str, node: Node,
                 ctx: ConvertContext) -> None:
    if mask.any():
        first = int(np.flatnonzero(mask)[0])
        ctx.problem(f"{int(mask.sum())} {what} in the skin of {node.name!r}",
                    source.where[first], code="skin.bad-weights")


# -- writing --------------------------------------------------------------------------------
def claim_names(rig, ctx: ConvertContext) -> None:  # type: ignore[no-untyped-def]
    for i, s in enumerate(rig.skins, 1):  # Maya's names for the i-th bind
        base = ctx.names.claim(f"skinCluster{i}")
        s.names = {"sc": base, "set": ctx.names.claim(base + "Set"),
                   "gid": ctx.names.claim(base + "GroupId"),
                   "gp": ctx.names.claim(base + "GroupParts"),
                   "tweak": ctx.names.claim(f"tweak{i}"), "tset": ctx.names.claim(f"tweakSet{i}"),
                   "tgid": ctx.names.claim(f"{base}TweakGroupId"),
                   "tgp": ctx.names.claim(f"{base}TweakGroupParts")}


def _weight_list(table: np.ndarray) -> list[float]:
    """Maya's compact ``.wl[0:N-1].w`` values: per vertex its count, then (influence,
    weight) pairs, influences ascending (built with whole-array steps)."""
    nz = table > 0
    counts = nz.sum(axis=1)
    rows, cols = np.nonzero(nz)  # row-major: each vertex's influences in order
    width = 1 + 2 * counts
    starts = np.concatenate([[0], np.cumsum(width)[:-1]])
    out = np.empty(int(width.sum()))
    out[starts] = counts
    rank = np.arange(len(rows)) - np.repeat(np.cumsum(counts) - counts, counts)
    at = starts[rows] + 1 + 2 * rank
    out[at] = cols
    out[at + 1] = table[rows, cols]
    return out.tolist()


def _shading_groups(node: Node) -> int:
    """How many ``iog[0].og[k]`` the geometry plugin uses for per-face shading."""
    mesh = node.mesh
    groups = mesh.face_groups
    if not groups or (len(groups) == 1 and groups[0].faces is None):
        return 0
    keep = np.flatnonzero(mesh.face_valid)
    new_index = np.full(mesh.num_faces, -1, dtype=np.int64)
    new_index[keep] = np.arange(len(keep))
    used = 0
    for group in groups:
        faces = new_index[group.faces] if group.faces is not None else keep
        used += bool((faces >= 0).any())
    return used


def emit(rig, pose: str, writer: MaWriter, ctx: ConvertContext) -> None:  # type: ignore[no-untyped-def]
    liw: set[int] = set()
    for s in rig.skins:
        _emit_skin(s, rig, pose, liw, writer, ctx)
    for node in rig.rigid:
        writer.connect(f"{node.extras['geometry.orig_shape']}.o", f"{node.shape_name}.i")


def _emit_skin(s: Skin, rig, pose: str, liw: set[int], writer: MaWriter,
               ctx: ConvertContext) -> None:  # type: ignore[no-untyped-def]
    n = s.names
    shape = s.node.shape_name
    orig = s.node.extras["geometry.orig_shape"]
    k = _shading_groups(s.node)
    nv, nj = s.weights.shape
    sc = writer.create_node("skinCluster", n["sc"])
    sc.set(".wl", size=nv)
    if nv:
        sc.set(f".wl[0:{nv - 1}].w", *_weight_list(s.weights))
    sc.set(".pm", size=nj)
    for j, joint in enumerate(s.joints):
        sc.set(f".pm[{j}]", *smallmat.inv_affine(rig.world[id(joint)]).ravel(), type="matrix")
    gm = ctx.axes.world(s.node.world, s.node.native_axes)
    sc.set(".gm", *gm.ravel(), type="matrix")
    sc.set(".ma", size=nj)
    sc.set(f".dpf[0:{nj - 1}]", *([4] * nj), size=nj)
    sc.set(".mmi", True)
    sc.set(".mi", int((s.weights > 0).sum(axis=1).max(initial=1)))
    sc.set(".bm", 1)
    sc.set(".ucm", True)
    writer.create_node("tweak", n["tweak"])
    writer.create_node("objectSet", n["set"]).set(".ihi", 0).set(".vo", True)
    writer.create_node("groupId", n["gid"]).set(".ihi", 0)
    writer.create_node("groupParts", n["gp"]).set(".ihi", 0).set_component_list(
        ".ic", ["vtx[*]"])
    writer.create_node("objectSet", n["tset"]).set(".ihi", 0).set(".vo", True)
    writer.create_node("groupId", n["tgid"]).set(".ihi", 0)
    writer.create_node("groupParts", n["tgp"]).set(".ihi", 0).set_component_list(
        ".ic", ["vtx[*]"])
    c = writer.connect
    c(f"{n['gid']}.id", f"{shape}.iog.og[{k}].gid")
    c(f"{n['set']}.mwc", f"{shape}.iog.og[{k}].gco")
    c(f"{n['tgid']}.id", f"{shape}.iog.og[{k + 1}].gid")
    c(f"{n['tset']}.mwc", f"{shape}.iog.og[{k + 1}].gco")
    c(f"{n['sc']}.og[0]", f"{shape}.i")
    c(f"{n['tweak']}.vl[0].vt[0]", f"{shape}.twl")
    c(f"{n['gp']}.og", f"{n['sc']}.ip[0].ig")
    c(f"{n['gid']}.id", f"{n['sc']}.ip[0].gi")
    c(f"{pose}.msg", f"{n['sc']}.bp")
    for j, joint in enumerate(s.joints):
        if id(joint) not in liw:
            liw.add(id(joint))
            writer.node(joint.maya_name).add_attr("lockInfluenceWeights", "liw", "bool",
                                                  minimum=0, maximum=1)
        c(f"{joint.maya_name}.wm", f"{n['sc']}.ma[{j}]")
        c(f"{joint.maya_name}.liw", f"{n['sc']}.lw[{j}]")
        c(f"{joint.maya_name}.obcc", f"{n['sc']}.ifcl[{j}]")
    c(f"{n['tgp']}.og", f"{n['tweak']}.ip[0].ig")
    c(f"{n['tgid']}.id", f"{n['tweak']}.ip[0].gi")
    c(f"{n['gid']}.msg", f"{n['set']}.gn", next_available=True)
    c(f"{shape}.iog.og[{k}]", f"{n['set']}.dsm", next_available=True)
    c(f"{n['sc']}.msg", f"{n['set']}.ub[0]")
    c(f"{n['tweak']}.og[0]", f"{n['gp']}.ig")
    c(f"{n['gid']}.id", f"{n['gp']}.gi")
    c(f"{n['tgid']}.msg", f"{n['tset']}.gn", next_available=True)
    c(f"{shape}.iog.og[{k + 1}]", f"{n['tset']}.dsm", next_available=True)
    c(f"{n['tweak']}.msg", f"{n['tset']}.ub[0]")
    c(f"{orig}.w", f"{n['tgp']}.ig")
    c(f"{n['tgid']}.id", f"{n['tgp']}.gi")
    ctx.report.count("skin_clusters")
