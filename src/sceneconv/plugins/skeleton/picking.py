"""Which Max nodes become Maya joints (the skeleton plugin's rules, docs/plugins/skeleton.md).

A node becomes a joint, as its object block is read, when it is

* a ``*HELPEROBJECT`` whose ``*HELPER_CLASS`` is ``"Bone"`` (3ds Max bones);
* a Character Studio Biped root (``Bip`` + digits: ``Bip01``, ``Bip001``) or a descendant
  of one whose name starts with the root's name and a space (``Bip01 Pelvis``, nubs
  included), helper or mesh alike;
* named in a skin-weight bone list (:mod:`.skin`);
* matched by ``--skeleton-match REGEX`` (``re.search`` on the ASE name).

The Biped footsteps node (``Bip01 Footsteps``, or a localised name such as ``Bip01
Schritte``: found by its ``INHERIT_POS/ROT/SCL 1 1 1``, format-notes ASE §6) is not a
bone: it stays what it was.

Everything is decided while the file is read, so by ``sceneconv_scene_built`` every
joint's ``node.dag_type`` is ``"joint"`` whatever order the plugins' hooks run in (the
hierarchy and animation plugins read it there).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from sceneconv.plugin import Block, ConvertContext, InputError, Node, smallmat

from .state import BoneState

BIPED_ROOT = re.compile(r"Bip\d+")
#: The shared ``node.extras`` that belong to a node's mesh and follow it to its child: the
#: material plugin's shading (``material.ref``, ``material.wire``...) and the geometry
#: plugin's ``geometry.orig_shape``.
_MESH_KEYS = ("material.", "geometry.")
_MAX_DEPTH = 10_000  # a parent chain longer than this is a cycle (the hierarchy plugin reports it)


@dataclass
class Picking:
    """Per-file state of the joint rules (``scene.state(Picking)``)."""

    seen: dict[str, Node] = field(default_factory=dict)  # first node of each ASE name
    roots: set[str] = field(default_factory=set)  # Biped roots read so far
    wanted: set[str] = field(default_factory=set)  # skin bones not read yet
    match: re.Pattern[str] | None = None
    deferred: list[Node] = field(default_factory=list)  # joints whose mesh moves later
    compiled: bool = False  # match is --skeleton-match's, compiled


def picking(ctx: ConvertContext) -> Picking:
    """The file's joint rules, ``--skeleton-match`` compiled on first use (so a bad
    pattern given through the library fails only a file that has objects, as before)."""
    state = ctx.scene.state(Picking)
    if not state.compiled:
        state.match, state.compiled = _compiled(ctx), True
    return state


def _compiled(ctx: ConvertContext) -> re.Pattern[str] | None:
    text = ctx.options.get("skeleton_match", None)
    if not text:
        return None
    try:
        return re.compile(text)
    except re.error as exc:
        raise InputError(f"--skeleton-match {text!r} is not a regular expression: {exc}",
                         ctx.path) from None


def inherit_flags(block: Block, name: str) -> tuple[tuple[int, ...], ...] | None:
    """``(INHERIT_POS, INHERIT_ROT, INHERIT_SCL)`` of the node's own ``*NODE_TM``, each
    three 0/1 flags (1: the axis is NOT inherited), or None when the file has none."""
    for tm in block.all("NODE_TM"):
        inner = tm.get_text("NODE_NAME", name) or name
        if inner.endswith(".Target") and inner != name:
            continue
        out = []
        for kw in ("INHERIT_POS", "INHERIT_ROT", "INHERIT_SCL"):
            child = tm.child(kw)
            if child is None:
                return None
            words = child.words()
            out.append(tuple(1 if w == "1" else 0 for w in words[:3]))
        return tuple(out)
    return None


def is_footsteps(node: Node, root: str, flags: tuple[tuple[int, ...], ...] | None) -> bool:
    return node.name == f"{root} Footsteps" or (
        flags is not None and all(f == (1, 1, 1) for f in flags))


def biped_root_of(node: Node, state: Picking) -> str | None:
    """The Biped root this node belongs to by the rules above, or None."""
    if BIPED_ROOT.fullmatch(node.name):
        return node.name
    for root in state.roots:
        if not node.name.startswith(root + " "):
            continue
        parent, depth = node.parent_name, 0
        while parent is not None and depth < _MAX_DEPTH:
            if parent == root:
                return root
            up = state.seen.get(parent)
            if up is None:  # a parent not read yet: the name decides
                return root
            parent, depth = up.parent_name, depth + 1
    return None


def reason(node: Node, helper_class: str | None, flags, state: Picking) -> str | None:
    """Why ``node`` is a joint ("bone", "biped", "skin", "match"), or None."""
    if helper_class is not None and helper_class.strip().lower() == "bone":
        return "bone"
    root = biped_root_of(node, state)
    if root is not None:
        if root == node.name:
            state.roots.add(root)
        elif is_footsteps(node, root, flags):
            return None
        return "biped"
    if node.name in state.wanted:
        return "skin"
    if state.match is not None and state.match.search(node.name):
        return "match"
    return None


# -- making a joint ------------------------------------------------------------------------
def make_joint(node: Node, why: str, ctx: ConvertContext) -> None:
    """Mark ``node`` a joint (once); its mesh moves to a child now, or after the read
    when the geometry plugin has already named its shape."""
    if node.dag_type == "joint":
        return
    node.dag_type = "joint"
    node.state(BoneState).reason = why
    ctx.report.count("joints")
    _representable(node, picking(ctx), ctx)
    if node.shape_type == "locator":
        node.shape_type = None  # a joint draws itself
    if node.mesh is not None:
        if node.shape_name:
            picking(ctx).deferred.append(node)
        else:
            bone_mesh(node, ctx)


def _representable(node: Node, state: Picking, ctx: ConvertContext) -> None:
    """Replace the joint's world matrix by the nearest one a Maya joint can hold under its
    parent as written: the parent-relative matrix (in Maya axes) without its shear (a
    joint has none), composed with the parent's world. The position is kept exactly and
    the error of one joint does not carry into the next; a non-joint child (a bone's own
    mesh) keeps its exact world, its transform absorbing the difference. Biped NODE_TMs
    have 4 decimals: their shear is that rounding (~1e-5).

    Maya's ``S @ SH @ R`` is an LQ split of the local 3x3: with rows ``r0, r1, r2``,
    Gram-Schmidt gives ``S @ R`` (the matrix without shear) as the rows ``r0``,
    ``r1`` minus its part along ``r0``, ``r2`` minus its parts along the first two; the
    shear is what was removed. Done on plain floats: this runs once per joint while the
    file is read (a bone's mesh may be written before the file ends, under the joint's
    final matrix), and a dozen numpy calls on 3x3 arrays cost far more than the
    arithmetic."""
    if not node.has_tm:
        return
    parent = state.seen.get(node.parent_name) if node.parent_name is not None else None
    if parent is node or (parent is None and node.parent_name is not None):
        return  # a parent not read yet, or not an object: left as it is
    axes = ctx.axes
    if parent is None:  # (Axes.local's right factor for a scene root is C: its inverse)
        rel, right_inv = node.world, axes.change_inv
    else:
        rel = smallmat.mul(node.world, smallmat.inv_affine(parent.world))
        right_inv = axes.frame(parent.native_axes)
    local = axes.local(rel, node.native_axes, None if parent is None else parent.native_axes)
    clean = _without_shear(local[:3, :3].tolist())
    if clean is None:
        return
    rows, dropped = clean
    if dropped <= 1e-12:
        return
    node.state(BoneState).shear = dropped
    node.extras["skeleton.source_world"] = node.world  # the animation plugin's target
    local[:3, :3] = rows
    local[:3, 3] = 0.0  # affine, whatever computed it
    local[3, 3] = 1.0
    world = smallmat.mul(axes.frame_inv(node.native_axes), local, right_inv)
    node.world = world if parent is None else smallmat.mul(world, parent.world)


def _without_shear(lin: list[list[float]]) -> tuple[list[list[float]], float] | None:
    """``S @ R`` of a row-vector 3x3 ``lin = S @ SH @ R`` (Maya's shear matrix
    ``[[1,0,0],[xy,1,0],[xz,yz,1]]``) and the largest shear magnitude; None for a
    singular matrix. (A mirror changes the signs of ``S`` and ``R``, not their product.)"""
    a, b, c = (tuple(r) for r in lin)
    u, n0 = _unit(a)
    b, d = _minus_along(b, u)
    v, n1 = _unit(b)
    c, e = _minus_along(c, u)
    c, f = _minus_along(c, v)
    _, n2 = _unit(c)
    if not (n0 > 1e-300 and n1 > 1e-300 and n2 > 1e-300):  # (NaN included)
        return None
    # shear xy = L10 / L11, xz = L20 / L22, yz = L21 / L22 (up to the mirror's sign)
    dropped = max(abs(d) / n1, abs(e) / n2, abs(f) / n2)
    return [list(a), list(b), list(c)], dropped


def _unit(r: tuple[float, ...]) -> tuple[tuple[float, ...], float]:
    """``r`` scaled to length 1 (left as it is when it has none), and its length."""
    n = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    if not n > 1e-300:
        return r, n
    return (r[0] / n, r[1] / n, r[2] / n), n


def _minus_along(r: tuple[float, ...], u: tuple[float, ...]) -> tuple[tuple[float, ...], float]:
    """``r`` without its part along the unit vector ``u``, and that part's length."""
    d = r[0] * u[0] + r[1] * u[1] + r[2] * u[2]
    return (r[0] - d * u[0], r[1] - d * u[1], r[2] - d * u[2]), d


def bone_mesh(node: Node, ctx: ConvertContext, linked: bool = False) -> None:
    """The joint's mesh goes to a child transform with the same world matrix (kept) or
    away (dropped)."""
    if ctx.options.get("bone_meshes", "keep") == "drop":
        node.mesh, node.shape_type, node.shape_name = None, None, ""
        node.shape_attrs = []  # (they went with the mesh)
        ctx.report.count("bone_meshes_dropped")
        return
    child = Node(name=f"{node.name}.Mesh", kind=node.kind, line=node.line, path=node.path,
                 world=node.world, has_tm=node.has_tm)
    child.mesh, child.shape_type, child.shape_name = node.mesh, node.shape_type, node.shape_name
    child.shape_attrs, node.shape_attrs = node.shape_attrs, []
    node.mesh, node.shape_type, node.shape_name = None, None, ""
    # What belongs to the mesh moves with it, each kind explicitly: the shared extras by
    # their keys (_MESH_KEYS); the plugins' typed states whose class says it follows the
    # mesh (Node.move_mesh_states; this plugin's own BoneState describes the bone and
    # stays). Nothing else is the mesh's.
    for key in [k for k in node.extras if k.startswith(_MESH_KEYS)]:
        child.extras[key] = node.extras.pop(key)
    node.move_mesh_states(child)
    child.parent = node  # linked here: the hierarchy plugin links only NODE_PARENT names
    if linked:  # after the hierarchy plugin's linking
        node.children.append(child)
    child.state(BoneState).bone_mesh = node
    ctx.scene.add_node(child)
    child.maya_name = ctx.names.claim(f"{node.maya_name}_geo")
    ctx.report.count("bone_meshes_kept")
