"""IK blocks -> Maya joint degrees of freedom, rotation limits and custom attributes.

What the 3ds Max exporter writes (its ``ExportIKJoints``/``DumpJointParams``, quoted in
docs/plugins/skeleton.md), inside the object block:

* ``*IK_TERMINATOR``, ``*IK_POS_PINNED``, ``*IK_ROT_PINNED``: flags, no arguments;
* per positional and per rotational controller with non-default joint parameters,
  ``*IK_JOINT { *IK_TYPE Position|Rotation *IK_DOF n *IK_XACTIVE 0|1 ... *IK_ZACTIVE
  *IK_XLIMITED ... *IK_XEASE ... *IK_LIMITEXACT 0|1 *IK_JOINTINFO i min max damping ... }``
  with one ``IK_JOINTINFO`` row per degree of freedom ``i``.

Maya side: a rotational joint's active axes become ``jointTypeX/Y/Z`` (an inactive axis
cannot rotate in IK), a limited axis becomes ``minRotLimit``/``maxRotLimit`` with their
enables (Max keeps rotation limits in radians; Maya's are degrees). Max's X/Y/Z are the
node's local axes, which the axis change turns into Maya's (Y -> -Z with the default
``--up-axis y``: the limits are negated and swapped there). Damping has no Maya
counterpart that means the same (``stiffness`` is a solver weight in another range), so
it is kept as custom attributes ``maxIkDampingX/Y/Z`` and counted in the report; so are a
positional joint's parameters (``maxIkPos...``): Maya joints have no translation DOF. The
three flags become boolean custom attributes ``maxIkTerminator``, ``maxIkPosPinned``,
``maxIkRotPinned``. No ikHandle is invented.
"""

from __future__ import annotations

import math

import numpy as np

from sceneconv.plugin import AseSyntaxError, Block, ConvertContext, Node, NodeBlock

from .state import BoneState, Joint

_AXES = "XYZ"
#: The IK flags (no arguments) -> the boolean custom attribute each becomes (long, short).
IK_FLAGS = {"IK_TERMINATOR": ("maxIkTerminator", "mikt"),
            "IK_POS_PINNED": ("maxIkPosPinned", "mikp"),
            "IK_ROT_PINNED": ("maxIkRotPinned", "mikr")}


def _bit(block: Block, keyword: str, ctx: ConvertContext) -> bool | None:
    child = block.child(keyword)
    if child is None:
        return None
    try:
        value = child.integer()
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; *{keyword} ignored", child, code="skeleton.ik-bad-flag")
        return None
    if value not in (0, 1):
        ctx.problem(f"*{keyword} {value} is not 0 or 1; read as {int(value != 0)}", child,
                    code="skeleton.ik-flag-value")
    return value != 0


def read_joint(block: Block, ctx: ConvertContext) -> None:
    """An ``*IK_JOINT`` block (the skeleton plugin's handler hands it over)."""
    kind = (block.get_text("IK_TYPE") or "").strip()
    if kind not in ("Position", "Rotation"):
        ctx.problem(f"*IK_TYPE {kind!r} is not Position or Rotation; the *IK_JOINT is ignored",
                    block.child("IK_TYPE") or block, code="skeleton.ik-bad-type")
        return
    joint = Joint(kind)
    for i, axis in enumerate(_AXES):
        active = _bit(block, f"IK_{axis}ACTIVE", ctx)
        limited = _bit(block, f"IK_{axis}LIMITED", ctx)
        joint.active[i] = True if active is None else active
        joint.limited[i] = bool(limited)
    dof = block.get_int("IK_DOF")
    rows = list(block.iter("IK_JOINTINFO"))
    if dof is not None and dof != len(rows):
        ctx.problem(f"*IK_DOF {dof} but {len(rows)} *IK_JOINTINFO rows; the rows are used",
                    block.child("IK_DOF") or block, code="skeleton.ik-dof-count")
    for row in rows:
        try:
            i, low, high, damping = row.numbers(4)
        except AseSyntaxError as exc:
            ctx.problem(f"{exc.message}; *IK_JOINTINFO skipped", row,
                        code="skeleton.ik-bad-jointinfo")
            continue
        if not (i == int(i) and 0 <= i < 3) or not all(map(math.isfinite, (low, high, damping))):
            ctx.problem("*IK_JOINTINFO axis must be 0, 1 or 2 and its values finite; skipped",
                        row, code="skeleton.ik-bad-jointinfo")
            continue
        k = int(i)
        joint.low[k], joint.high[k] = min(low, high), max(low, high)
        if low > high:
            ctx.problem(f"*IK_JOINTINFO {k}: min {low} above max {high}; swapped", row,
                        code="skeleton.ik-limits-swapped")
        joint.damping[k] = damping
    ctx.node.state(BoneState).ik.append(joint)


def resolve(joints: list[Node], ctx: ConvertContext) -> None:
    for node in joints:
        state = node.state(BoneState)
        if state.ik or state.ik_flags:
            ctx.report.count("joints_with_ik_data")


def _maya_axes(axes_change: np.ndarray) -> list[tuple[int, float]]:
    """For Max local axis i: the Maya local axis it becomes and the sign."""
    out = []
    for i in range(3):
        v = axes_change[i, :3]
        j = int(np.argmax(np.abs(v)))
        out.append((j, float(np.sign(v[j]))))
    return out


def emit(node: Node, block: NodeBlock, axes_change: np.ndarray) -> None:
    state = node.state(BoneState)
    for flag in sorted(state.ik_flags):
        long, short = IK_FLAGS[flag]
        block.add_attr(long, short, "bool")
        block.set(f".{short}", True)
    mapping = _maya_axes(axes_change)
    for joint in state.ik:
        if joint.kind == "Rotation":
            _rotation(joint, block, mapping)
        prefix = "maxIkDamping" if joint.kind == "Rotation" else "maxIkPosDamping"
        short = "mikd" if joint.kind == "Rotation" else "mikpd"
        if any(joint.damping):
            for i, axis in enumerate(_AXES):
                block.add_attr(f"{prefix}{axis}", f"{short}{axis.lower()}", "double")
                block.set(f".{short}{axis.lower()}", joint.damping[i])
        if joint.kind == "Position":
            for i, axis in enumerate(_AXES):
                block.add_attr(f"maxIkPosActive{axis}", f"mikpa{axis.lower()}", "bool")
                block.set(f".mikpa{axis.lower()}", joint.active[i])
                if joint.limited[i]:
                    block.add_attr(f"maxIkPosMin{axis}", f"mikpn{axis.lower()}", "double")
                    block.set(f".mikpn{axis.lower()}", joint.low[i])
                    block.add_attr(f"maxIkPosMax{axis}", f"mikpx{axis.lower()}", "double")
                    block.set(f".mikpx{axis.lower()}", joint.high[i])


def _rotation(joint: Joint, block: NodeBlock, mapping: list[tuple[int, float]]) -> None:
    for i in range(3):
        j, sign = mapping[i]
        axis = "xyz"[j]
        if not joint.active[i]:
            block.set(f".jt{axis}", False)
        if joint.limited[i]:
            low, high = math.degrees(joint.low[i]), math.degrees(joint.high[i])
            if sign < 0:
                low, high = -high, -low
            block.set(f".mr{axis}l", low)
            block.set(f".xr{axis}l", high)
            block.set(f".mr{axis}e", True)
            block.set(f".xr{axis}e", True)
