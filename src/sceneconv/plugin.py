"""The plugin API: everything a sceneconv plugin needs, in one import.

Built-in plugins import only from here and their own package (tests/test_import_rules.py
checks it), and so should third-party ones; what is not named here is internal and may
change. ``docs/writing-plugins.md`` teaches it, ``docs/hooks.md`` lists the hooks and every
name below.

Hooks (:mod:`sceneconv.core.hookspecs`): ``sceneconv_add_options``,
``sceneconv_register_handlers``, ``sceneconv_scene_built``, ``sceneconv_emit``.
"""

from __future__ import annotations

from sceneconv.core import mel, smallmat, trig
from sceneconv.core.aim import aim_drives_rotation, emit_aim
from sceneconv.core.axes import Axes
from sceneconv.core.blocks import Block
from sceneconv.core.context import ConvertContext, Options
from sceneconv.core.counts import declared_count
from sceneconv.core.dispatch import HandlerRegistry
from sceneconv.core.errors import (AseSyntaxError, HandlerError, InputError, PluginError,
                                   SceneconvError)
from sceneconv.core.facelist import FaceTable
from sceneconv.core.facelist import faces as parse_faces
from sceneconv.core.hookspecs import hookimpl
from sceneconv.core.model import ColorSet, FaceGroup, Mesh, Node, Scene, SceneInfo, UVSet
from sceneconv.core.numeric import by_index, counting, distinct, finite_or_zero, median
from sceneconv.core.numeric import rows as parse_rows
from sceneconv.core.numeric import tagged_rows as parse_tagged_rows
from sceneconv.core.report import Located, Position, ProblemSink, TextureRecord
from sceneconv.core.sampled import Snapshots, emit_linear_curve, in_animation, varies
from sceneconv.core.transform import (TRS, compose, decompose, decompose_arrays,
                                      decompose_stack, euler_xyz, rotation_xyz)
from sceneconv.core.nodeblock import NodeBlock
from sceneconv.core.writer import MaWriter

__all__ = [
    # hooks and registration
    "hookimpl", "HandlerRegistry",
    # what handlers receive
    "Block", "ConvertContext", "Options", "Located", "Position", "ProblemSink",
    # what the report records of each texture a scene names (ctx.report.note_texture)
    "TextureRecord",
    # bulk-list parses: ctx.parse(block, parse_rows, "MESH_VERTEX", 4) and the like
    "parse_rows", "parse_tagged_rows", "parse_faces", "FaceTable", "by_index",
    "finite_or_zero", "distinct", "median", "counting", "declared_count",
    # the scene model
    "Scene", "SceneInfo", "Node", "Mesh", "UVSet", "ColorSet", "FaceGroup",
    # geometry helpers
    "Axes", "TRS", "compose", "decompose", "decompose_arrays", "decompose_stack",
    "euler_xyz", "rotation_xyz",
    # writing
    "MaWriter", "NodeBlock", "mel",
    # sin, cos, arcsin, arccos, arctan2, and small-matrix algebra (products, inverses, the
    # nearest rotation...), that give the same bits on every numpy version
    "trig", "smallmat",
    # what the camera and light plugins share: a target's aim constraint, sampled settings
    "emit_aim", "aim_drives_rotation", "in_animation", "Snapshots", "varies",
    "emit_linear_curve",
    # errors
    "SceneconvError", "InputError", "AseSyntaxError", "PluginError", "HandlerError",
]
