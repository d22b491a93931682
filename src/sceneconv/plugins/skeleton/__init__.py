"""Skeletons: Max bones and Biped trees -> Maya joints with a bind pose; skin weights ->
skinCluster; IK joint blocks -> joint limits. The rules and their sources are in
docs/plugins/skeleton.md.

- Which nodes become joints: :mod:`.picking` (decided while the file is read).
- A joint that has a mesh keeps it on a child transform ``<joint>_geo`` at the same world
  place (``--bone-meshes keep``, the default) or loses it (``drop``).
- Bind pose: the hierarchy plugin writes a joint's static rotation as ``jointOrient``
  (``rotate`` 0), the animation plugin writes ``rotate`` curves relative to it; this
  plugin writes ``radius``, ``segmentScaleCompensate``, ``bindPose`` (``.bps``), the
  parent's ``.s -> .is`` connection and one ``dagPose`` ``bindPose1``.
- Skin: :mod:`.skin`; IK: :mod:`.ik`.
"""

from __future__ import annotations

import argparse
import re

import numpy as np

from sceneconv.plugin import (Block, ConvertContext, HandlerRegistry, MaWriter, Node, Scene,
                              decompose_arrays, hookimpl, smallmat)

from . import ik, skin
from .ik import IK_FLAGS
from .picking import Picking, bone_mesh, inherit_flags, make_joint, picking, reason
from .skin import Rig, SkinState
from .state import BoneState


@hookimpl
def sceneconv_add_options(group: argparse._ArgumentGroup) -> None:
    group.add_argument("--skeleton-match", dest="skeleton_match", default=None,
                       metavar="REGEX", type=_regex,
                       help="also make joints of the nodes whose ASE name matches REGEX")
    group.add_argument("--bone-meshes", dest="bone_meshes", choices=("keep", "drop"),
                       default="keep",
                       help="a bone's own mesh: kept on a child transform (default) or dropped")
    group.add_argument("--joint-translate", dest="joint_translate", choices=("exact", "keys"),
                       default="exact",
                       help="joint translate curves: solved so that every joint is where the"
                       " source puts it at every key (default; keys every joint of a keyed"
                       " tree), or only the source's own position keys (a lighter rig, off by"
                       " the NODE_TMs' rounding, ~1e-5 of the scene)")


def _regex(text: str) -> str:
    """argparse check: a bad pattern is a usage error before any file is read."""
    try:
        re.compile(text)
    except re.error as exc:
        raise argparse.ArgumentTypeError(f"not a regular expression: {exc}") from None
    return text


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    # After the object's children (its mesh, material reference) and before the geometry
    # plugin names the mesh's shape (its after-handler has order 0).
    for keyword in ("GEOMOBJECT", "HELPEROBJECT"):
        register(keyword, _object_done, done=True, before="geometry")
    # Skin weights and IK blocks: these handlers hand a block to its reader, imported then.
    register.bulk_list("MESH_BONE_VERTEX_LIST")
    register.bulk_list("MESH_SOFTSKINVERTS")
    register("GEOMOBJECT/MESH/MESH_WEIGHTS", _mesh_weights,
             consumes=("MESH_NUMVERTEX", "MESH_NUMBONE", "MESH_BONE_LIST",
                       "MESH_BONE_VERTEX_LIST"))
    register("MESH_SOFTSKINVERTS", _soft_skin)
    for obj in ("GEOMOBJECT", "HELPEROBJECT"):
        for flag in IK_FLAGS:
            register(f"{obj}/{flag}", _ik_flag)
        register(f"{obj}/IK_JOINT", _ik_joint, consumes=(
            "IK_TYPE", "IK_DOF", "IK_XACTIVE", "IK_YACTIVE", "IK_ZACTIVE", "IK_XLIMITED",
            "IK_YLIMITED", "IK_ZLIMITED", "IK_XEASE", "IK_YEASE", "IK_ZEASE", "IK_LIMITEXACT",
            "IK_JOINTINFO"))


def _mesh_weights(block: Block, ctx: ConvertContext) -> None:
    skin.mesh_weights(block, ctx)


def _soft_skin(block: Block, ctx: ConvertContext) -> None:
    skin.soft_skin(block, ctx)


def _ik_flag(block: Block, ctx: ConvertContext) -> None:
    ctx.node.state(BoneState).ik_flags.add(block.keyword)


def _ik_joint(block: Block, ctx: ConvertContext) -> None:
    ik.read_joint(block, ctx)


def _object_done(block: Block, ctx: ConvertContext) -> None:
    node = ctx.optional_node
    if node is None:
        return
    state = picking(ctx)
    flags = inherit_flags(block, node.name)
    if flags is not None:
        node.state(BoneState).inherit = flags
    helper_class = block.get_text("HELPER_CLASS") if block.keyword == "HELPEROBJECT" else None
    state.seen.setdefault(node.name, node)
    why = reason(node, helper_class, flags, state)
    if why is not None:
        make_joint(node, why, ctx)


# -- after the read -----------------------------------------------------------------------
@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    state = scene.state(Picking)
    for node in state.deferred:
        written = ctx.writer is not None and ctx.writer.has_node(node.shape_name)
        if written:  # streamed out already, under the joint: it stays there
            ctx.problem(f"the mesh of joint {node.name!r} was written before it was known to"
                        " be a bone; it stays directly under the joint", node, notice=True,
                            code="skeleton.mesh-written")
        else:
            bone_mesh(node, ctx, linked=True)
    joints = [n for n in scene.nodes if n.dag_type == "joint"]
    if not joints:
        return
    rig = _bind_pose(joints, ctx)
    scene.state(SkinState).rig = rig
    skin.resolve(scene, rig, ctx)
    ik.resolve(joints, ctx)


def maya_world(node: Node, ctx: ConvertContext) -> np.ndarray:
    return ctx.axes.world(node.world, node.native_axes)


def _bind_pose(joints: list[Node], ctx: ConvertContext) -> Rig:
    world: dict[int, np.ndarray] = {}
    for j in joints:
        n: Node | None = j
        while n is not None and id(n) not in world:
            world[id(n)] = maya_world(n, ctx)
            n = n.parent
    # every joint's static local channels at once
    native = np.array([j.native_axes for j in joints])
    parent_native = np.array([-1 if j.parent is None else int(j.parent.native_axes)
                              for j in joints])
    local = ctx.axes.local_many(Node.local_max_many(joints), native,
                                parent_native)
    _, _, scale, shear = decompose_arrays(local)
    # the shear dropped as the joint was read, or still there (a joint found later)
    dropped = np.maximum(np.abs(shear).max(axis=1),
                         [j.state(BoneState).shear for j in joints])
    for j in np.flatnonzero(dropped > 1e-3).tolist():
        ctx.problem(f"joint {joints[j].name!r} is sheared at the static frame (non-uniform"
                    " scale under a rotated parent); a Maya joint has no shear, it is"
                    " dropped", joints[j], code="skeleton.shear-dropped")
    unit = {id(j): bool(np.abs(scale[k] - 1).max() <= 1e-6) for k, j in enumerate(joints)}
    radius = [_radius(j, world, ctx) for j in joints]
    compensate = [_compensates(j, unit, ctx) for j in joints]
    return Rig(joints, world, radius, compensate)


def _radius(j: Node, world: dict[int, np.ndarray], ctx: ConvertContext) -> float:
    """A tenth of the distance to the first child joint; without one, a tenth of the
    largest extent of the bone's box (helper box or mesh); else 1 (Maya's default)."""
    here = world[id(j)][3, :3]
    for child in j.children:
        if child.dag_type == "joint":
            d = float(smallmat.norm(world[id(child)][3, :3] - here))
            if d > 1e-6:
                return d / 10
    box = j.extras.get("hierarchy.bbox")
    mesh = next((c.mesh for c in j.children if c.state(BoneState).bone_mesh is j), j.mesh)
    if box is None and mesh is not None and mesh.points is not None and len(mesh.points):
        box = (mesh.points.min(axis=0), mesh.points.max(axis=0))
    if box is not None:
        extent = float(np.max(np.asarray(box[1]) - np.asarray(box[0])))
        if 1e-6 < extent < 1e30:
            return extent / 10
    return 1.0


def _compensates(j: Node, unit_scale: dict[int, bool], ctx: ConvertContext) -> bool:
    """``segmentScaleCompensate``: on when ``INHERIT_SCL`` is ``1 1 1`` (scale not
    inherited) and the parent joint's scale is 1 and never animated, so that the inverse
    scale Maya then applies is the identity and every world matrix stays the source's."""
    flags = j.state(BoneState).inherit
    if flags is None or flags[2] != (1, 1, 1):
        return False
    parent = j.parent
    if parent is None or parent.dag_type != "joint":
        return True
    if unit_scale[id(parent)] and "scale" not in parent.extras.get("animation.tracks", {}):
        return True
    ctx.report.count("joints_without_scale_compensation")
    return False


# -- writing ------------------------------------------------------------------------------
@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    rig = scene.state(SkinState).rig
    if rig is None:
        return
    for j, radius, compensate in zip(rig.joints, rig.radius, rig.compensate):
        block = writer.node(j.maya_name)
        if not compensate:
            block.set(".ssc", False)
        block.set(".bps", *rig.world[id(j)].ravel(), type="matrix")
        block.set(".radi", radius)
        if j.parent is not None and j.parent.dag_type == "joint":
            writer.connect(f"{j.parent.maya_name}.s", f"{j.maya_name}.is")
        ik.emit(j, block, ctx.axes.change)
    pose = _emit_dag_pose(rig, writer, ctx)
    skin.emit(rig, pose, writer, ctx)


def _emit_dag_pose(rig: Rig, writer: MaWriter, ctx: ConvertContext) -> str:
    """One bind pose for every joint, as Maya writes it (C:maya-usd
    UsdExportSkeletonWithIdentityBindPose.ma): members are the joints and their
    ancestors, parents first; ``.wm`` the world matrices at bind (a joint's connected from
    its ``.bps``), ``.xm`` the local matrices, ``.p`` the parent links, ``.g`` yes for the
    ancestors that are not joints."""
    members: list[Node] = []
    placed: set[int] = set()

    def add(node: Node) -> None:
        if id(node) in placed:
            return
        if node.parent is not None and id(node.parent) in rig.world:
            add(node.parent)
        placed.add(id(node))
        members.append(node)

    for j in rig.joints:
        add(j)
    index = {id(n): i for i, n in enumerate(members)}
    name = ctx.names.claim("bindPose1")
    pose = writer.create_node("dagPose", name)
    n = len(members)
    pose.set(".wm", size=n)
    for i, node in enumerate(members):
        if node.dag_type != "joint":
            pose.set(f".wm[{i}]", *rig.world[id(node)].ravel(), type="matrix")
    pose.set(".xm", size=n)
    for i, node in enumerate(members):
        world = rig.world[id(node)]
        parent = rig.world.get(id(node.parent)) if node.parent is not None else None
        local = world if parent is None else smallmat.mul(world, smallmat.inv_affine(parent))
        pose.set(f".xm[{i}]", *local.ravel(), type="matrix")
    pose.set(".m", size=n)
    pose.set(".p", size=n)
    pose.set(f".g[0:{n - 1}]", *[node.dag_type != "joint" for node in members], size=n)
    pose.set(".bp", True)
    for i, node in enumerate(members):
        writer.connect(f"{node.maya_name}.msg", f"{name}.m[{i}]")
    for i, node in enumerate(members):
        up = index.get(id(node.parent)) if node.parent is not None else None
        writer.connect(f"{name}.w" if up is None else f"{name}.m[{up}]", f"{name}.p[{i}]")
    for i, node in enumerate(members):
        if node.dag_type == "joint":
            writer.connect(f"{node.maya_name}.bps", f"{name}.wm[{i}]")
    ctx.report.count("bind_poses")
    return name
