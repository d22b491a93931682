"""What the skeleton plugin keeps about a node between its handlers and hooks, typed:
``node.state(BoneState)``, with the ``*IK_JOINT`` blocks read (:class:`Joint`). The file's
state is :class:`~.skin.SkinState` (weights as read, the rig) and :class:`~.picking.Picking`
(the joint rules), beside the code that fills them; this module imports none of the plugin's
others, so nothing here closes a circle.

Nothing here is read by another plugin; what is (``skeleton.source_world`` for the
animation plugin, ``geometry.orig_shape`` for the geometry plugin) stays in
``node.extras`` (docs/hooks.md, "Shared extras").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sceneconv.plugin import Node


@dataclass
class BoneState:
    """The skeleton plugin's state of one node.

    It stays with the joint when the joint's mesh moves to its ``<joint>_geo`` child
    (no ``follows_mesh``): every field describes the bone, not its mesh."""

    reason: str = ""  # why the node is a joint: "bone", "biped", "skin", "match"
    #: ``(INHERIT_POS, INHERIT_ROT, INHERIT_SCL)`` of the node's own NODE_TM, or None.
    inherit: tuple[tuple[int, ...], ...] | None = None
    shear: float = 0.0  # the shear dropped to make the joint representable
    ik_flags: set[str] = field(default_factory=set)  # IK_TERMINATOR, ... found
    ik: list[Joint] = field(default_factory=list)  # the *IK_JOINT blocks read
    #: On the ``<joint>_geo`` child holding a bone's own mesh: that joint.
    bone_mesh: Node | None = None


@dataclass
class Joint:
    """One ``*IK_JOINT`` block as read."""

    kind: str  # "Position" | "Rotation"
    active: list[bool] = field(default_factory=lambda: [True] * 3)
    limited: list[bool] = field(default_factory=lambda: [False] * 3)
    low: list[float] = field(default_factory=lambda: [0.0] * 3)
    high: list[float] = field(default_factory=lambda: [0.0] * 3)
    damping: list[float] = field(default_factory=lambda: [0.0] * 3)
