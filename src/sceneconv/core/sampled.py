"""Sampled settings tracks: the ``*_SETTINGS`` snapshots inside ``*LIGHT_ANIMATION`` /
``*CAMERA_ANIMATION`` and the linear curves that replay them (plugin API).

The exporter writes a full settings snapshot at the start of each validity interval
(docs/format-notes.md ASE §8): a sampled track, not keys, so each snapshot becomes one
linear key (docs/format-notes.md MA §3.5). Core, not a plugin's helper: the ``camera`` and
``light`` plugins both read such tracks, and so may a third-party one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Generic, TypeVar

import numpy as np

from sceneconv.core.blocks import Block
from sceneconv.core.context import ConvertContext
from sceneconv.core.writer import MaWriter

#: Maya tangent code for linear keys (docs/format-notes.md MA §3.5).
_LINEAR = 2

_Settings = TypeVar("_Settings")


def in_animation(ctx: ConvertContext) -> bool:
    """Whether the block being handled is inside a ``*LIGHT_ANIMATION`` /
    ``*CAMERA_ANIMATION`` block (its keyword path says so)."""
    return "_ANIMATION/" in ctx.keyword_path


@dataclass(slots=True)
class Snapshots(Generic[_Settings]):
    """One node's parsed ``*_SETTINGS`` snapshots: the static one and the keys (a light's
    or camera's state holds one; ``static`` is None until a static snapshot is read)."""

    static: _Settings | None = None
    keys: list[_Settings] = field(default_factory=list)

    def add(self, settings: _Settings, block: Block, ctx: ConvertContext) -> None:
        """Keep ``settings``, parsed from ``block``: inside ``*_ANIMATION`` one more key,
        otherwise the static settings (the first wins; a second is reported)."""
        if in_animation(ctx):
            self.keys.append(settings)
        elif self.static is not None:
            ctx.problem(f"second {block.keyword} of {ctx.node.name!r} ignored", block,
                        code="lightcam.duplicate-settings")
        else:
            self.static = settings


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
