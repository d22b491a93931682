"""Sampled settings tracks: the ``*_SETTINGS`` snapshots inside ``*LIGHT_ANIMATION`` /
``*CAMERA_ANIMATION`` and the linear curves that replay them (plugin API).

The exporter writes a full settings snapshot at the start of each validity interval
(docs/format-notes.md ASE §8): a sampled track, not keys, so each snapshot becomes one
linear key (docs/format-notes.md MA §3.5). Core, not a plugin's helper: the ``camera`` and
``light`` plugins both read such tracks, and so may a third-party one.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sceneconv.core.blocks import Block
from sceneconv.core.context import ConvertContext
from sceneconv.core.model import Node
from sceneconv.core.writer import MaWriter

#: Maya tangent code for linear keys (docs/format-notes.md MA §3.5).
_LINEAR = 2


def in_animation(ctx: ConvertContext) -> bool:
    """Whether the block being handled is inside a ``*LIGHT_ANIMATION`` /
    ``*CAMERA_ANIMATION`` block (its keyword path says so)."""
    return "_ANIMATION/" in ctx.keyword_path


def store_settings(node: Node, prefix: str, settings: object, block: Block,
                   ctx: ConvertContext) -> None:
    """Keep one parsed ``*_SETTINGS`` snapshot: inside ``*_ANIMATION`` it is one more key,
    otherwise the static settings (first wins)."""
    if in_animation(ctx):
        node.extras.setdefault(f"{prefix}.keys", []).append(settings)
    elif f"{prefix}.settings" in node.extras:
        ctx.problem(f"second {block.keyword} of {node.name!r} ignored", block,
                    code="lightcam.duplicate-settings")
    else:
        node.extras[f"{prefix}.settings"] = settings


def varies(values: Sequence[float] | np.ndarray, tol: float = 1e-9) -> bool:
    """Whether a sampled channel changes (more than ``tol``): only then is it a curve."""
    arr = np.asarray(values, dtype=np.float64)
    return bool(arr.size > 1 and (np.abs(arr - arr[0]) > tol).any())


def emit_linear_curve(writer: MaWriter, curve_type: str, name: str, frames: np.ndarray,
                      values: np.ndarray, dst: str) -> None:
    """``animCurveT?`` with linear tangents, keys (frame, value), connected to ``dst``."""
    curve = writer.create_node(curve_type, name)
    curve.set(".tan", _LINEAR)
    curve.set(".wgt", False)
    curve.set_array(".ktv", np.c_[frames, values])
    writer.connect(f"{name}.o", dst)
