"""The aim constraint of a Max target camera or light (plugin API: :func:`emit_aim`).

Maya's side, as its Constrain > Aim writes it: an ``aimConstraint`` parented under the
aimed transform, target = the ``<name>.Target`` transform, aim vector local ``-Z``, up
vector local ``+Y``, world up = Max's world ``+Z`` after the axis change (Max's look-at
controller keeps the camera's up towards world Z). Max's roll at the static frame goes
into the constraint's ``offset`` (a rotation in the constrained node's local space,
applied before the aim), so the evaluated constraint reproduces the NODE_TM orientation
exactly, and it keeps aiming when the target moves (:func:`aim_drives_rotation` says when
baked curves drive it instead). The aimed node's own ``.r`` (written by the hierarchy
plugin from the NODE_TM) stays the baked value for readers that do not evaluate
constraints.

Core, not a plugin's helper: the ``camera`` and ``light`` plugins both aim, and a
third-party light or camera plugin must be able to aim exactly as they do.
"""

from __future__ import annotations

import numpy as np

from sceneconv.core import smallmat
from sceneconv.core.context import ConvertContext
from sceneconv.core.model import Node
from sceneconv.core.transform import euler_xyz
from sceneconv.core.writer import MaWriter


def _unit_rows(m: np.ndarray) -> np.ndarray | None:
    rows = np.array(m[:3, :3], dtype=np.float64)
    norms = smallmat.norm(rows, keepdims=True)
    if (norms < 1e-12).any():
        return None
    return rows / norms


def aim_offset(node: Node, ctx: ConvertContext) -> tuple[float, float, float]:
    """The constraint offset (degrees, xyz) that makes the aim result equal the NODE_TM.

    With rows ``A`` = what the constraint computes (local -Z at the target, +Y towards the
    world up) and ``W`` = the node's Maya world rotation, ``W = O @ A`` (row vectors: the
    offset ``O`` acts in local space first), so ``O = W @ A^T``.
    """
    assert node.target is not None
    world = ctx.axes.world(node.world, True)
    target = ctx.axes.world(node.target.world, node.target.native_axes)
    w = _unit_rows(world)
    aim = target[3, :3] - world[3, :3]
    length = float(smallmat.norm(aim))
    if w is None or length < 1e-9:
        return (0.0, 0.0, 0.0)
    z = -aim / length
    up = world_up(ctx)
    x = np.cross(up, z)
    x_length = float(smallmat.norm(x))
    if x_length < 1e-6:  # looking straight along the world up: Max's roll is arbitrary
        return (0.0, 0.0, 0.0)
    x /= x_length
    y = np.cross(z, x)
    a = np.array([x, y, z])
    # Orthonormalise W first (NODE_TM rows are rounded to 4 decimals).
    w = smallmat.nearest_orthogonal(w)
    o = smallmat.mul(w, a.T)
    angles = euler_xyz(o)
    angles = np.where(np.abs(angles) < 1e-9, 0.0, angles)
    return (float(angles[0]), float(angles[1]), float(angles[2]))


def world_up(ctx: ConvertContext) -> np.ndarray:
    """Max's world +Z in Maya world coordinates."""
    return ctx.axes.points(np.array([[0.0, 0.0, 1.0]]))[0]


def aim_drives_rotation(node: Node) -> bool:
    """Whether the aim constraint may drive the node's rotate channels.

    When another plugin already drives a rotate channel (the animation plugin's curves
    for a Max rotation track, which is Max's look-at result with roll, exact on every
    source frame), a Maya plug takes only one input: no constraint is written then, and
    the baked curves keep the node aimed.
    """
    return not (node.driven & {"r", "rx", "ry", "rz"})


def emit_aim(node: Node, constraint: str, writer: MaWriter, ctx: ConvertContext) -> None:
    """Aim ``node`` (a camera or light transform) at ``node.target`` with an aimConstraint."""
    assert node.target is not None
    me, tgt = node.maya_name, node.target.maya_name
    c = writer.create_node("aimConstraint", constraint, me)
    weight = f"{tgt}W0"
    # The target weight is a user attribute Maya adds to every constraint
    # (docs/format-notes.md Attributes §1).
    c.add_attr(weight, "w0", "double", minimum=0, default=1, keyable=True)
    c.set(".a", 0, 0, -1, type="double3")
    c.set(".u", 0, 1, 0, type="double3")
    c.set(".wut", 3)
    c.set(".wu", *world_up(ctx), type="double3")
    offset = aim_offset(node, ctx)
    if any(offset):
        c.set(".o", *offset, type="double3")
    writer.connect(f"{tgt}.t", f"{constraint}.tg[0].tt")
    writer.connect(f"{tgt}.rp", f"{constraint}.tg[0].trp")
    writer.connect(f"{tgt}.rpt", f"{constraint}.tg[0].trt")
    writer.connect(f"{tgt}.pm", f"{constraint}.tg[0].tpm")
    writer.connect(f"{constraint}.w0", f"{constraint}.tg[0].tw")
    writer.connect(f"{me}.pim", f"{constraint}.cpim")
    writer.connect(f"{me}.rp", f"{constraint}.crp")
    writer.connect(f"{me}.rpt", f"{constraint}.crt")
    writer.connect(f"{me}.ro", f"{constraint}.cro")
    for axis in "xyz":
        writer.connect(f"{constraint}.cr{axis}", f"{me}.r{axis}")
