"""What the skeleton plugin keeps between its handlers and hooks, typed: per node
(``node.state(BoneState)``) and per file (``scene.state(SkinState)``, and
:class:`~.picking.Picking` for the joint rules).

Nothing here is read by another plugin; what is (``skeleton.source_world`` for the
animation plugin, ``geometry.orig_shape`` for the geometry plugin) stays in
``node.extras`` (docs/hooks.md, "Shared extras").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sceneconv.plugin import Node

    from . import Rig
    from .ik import Joint
    from .skin import SkinSource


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
class SkinState:
    """The skeleton plugin's state of one file: skin weights as read, then the rig."""

    sources: list[SkinSource] = field(default_factory=list)
    rig: Rig | None = None  # the joints' bind pose, once the file is read
