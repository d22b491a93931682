"""``*CAMERAOBJECT`` -> Maya camera shape (focal length, aperture, clip planes, aim target).

Facts this relies on (docs/format-notes.md ASE §8, MA §3.3):
* The camera looks down local -Z with +Y up in both programs, so the node keeps Max's
  local axes (``native_axes``); the transform absorbs the Z-up -> Y-up change.
* ``CAMERA_FOV`` is the horizontal field of view in radians. Maya's horizontal angle of
  view is ``2 atan(hfa * 25.4 / 2 / fl)`` (hfa in inches, fl in mm), so with the 36 x 24 mm
  aperture written here (``cap = 1.417323 0.944882``, Max's default 36 mm aperture width)
  and ``filmFit`` horizontal, ``fl = (36 / 2) / tan(fov / 2)`` keeps Max's horizontal FOV for
  any render aspect. Animated FOV becomes an animated focal length, each key converted.
* ``CAMERA_HITHER/YON`` are the clip planes, written only when Max's manual clipping is on;
  ``CAMERA_NEAR/FAR`` are environment (fog) ranges, not clip planes: not converted, so they
  stay in the unhandled-keyword report. ``CAMERA_TDIST`` -> centerOfInterest.
* ``CAMERA_ANIMATION`` holds full ``CAMERA_SETTINGS`` snapshots (a sampled track): one
  linear key per snapshot, at ``TIMEVALUE / ticks-per-frame``.
* A Target camera aims at its ``<name>.Target`` node through an aimConstraint
  (:func:`sceneconv.plugin.emit_aim`) that drives its rotate channels, recorded in
  ``CameraState.aim_constraint`` -- unless the camera has its own Max rotation
  track, which the animation plugin then bakes (Max's look-at result, roll included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from sceneconv.plugin import (Block, ConvertContext, HandlerRegistry, MaWriter, Node, Scene,
                              Snapshots, aim_drives_rotation, emit_aim, emit_linear_curve,
                              hookimpl, in_animation, varies)

#: Film aperture written on every camera: 36 x 24 mm (Maya's default 35mm full aperture,
#: and Max's default aperture width of 36 mm), in inches.
APERTURE_MM = (36.0, 24.0)
APERTURE_IN = (APERTURE_MM[0] / 25.4, APERTURE_MM[1] / 25.4)
#: Max clamps a camera's FOV to (0, 175] degrees; outside (0, 180) no lens exists.
_FOV_LIMITS = (math.radians(0.01), math.radians(179.99))

SETTINGS_KEYWORDS = ("TIMEVALUE", "CAMERA_FOV", "CAMERA_TDIST", "CAMERA_HITHER", "CAMERA_YON")


@dataclass(frozen=True, slots=True)
class CameraSettings:
    """One CAMERA_SETTINGS snapshot (Max units: radians, scene units, ticks)."""

    ticks: float = 0.0
    fov: float = math.pi / 4  # Max's default 45 degrees
    tdist: float | None = None
    hither: float | None = None
    yon: float | None = None


@dataclass(slots=True)
class CameraState:
    """What this plugin keeps on a camera's node (``node.state(CameraState)``)."""

    kind: str = ""  # "Target" or "Free", as converted
    snapshots: Snapshots[CameraSettings] = field(default_factory=Snapshots)
    aim_constraint: str | None = None  # the aimConstraint written, if any


def focal_length(fov: float) -> float:
    """Horizontal FOV (radians) -> Maya focal length (mm) for :data:`APERTURE_MM`."""
    return APERTURE_MM[0] / 2.0 / math.tan(fov / 2.0)


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    register("CAMERAOBJECT", _camera, consumes=("CAMERA_TYPE",), after="hierarchy")
    register("CAMERAOBJECT/CAMERA_SETTINGS", _settings, consumes=SETTINGS_KEYWORDS)
    register("CAMERAOBJECT/CAMERA_ANIMATION", _animation)
    register("CAMERAOBJECT/CAMERA_ANIMATION/CAMERA_SETTINGS", _settings,
             consumes=SETTINGS_KEYWORDS)


def _camera(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    node.native_axes = True
    node.shape_type = "camera"
    kind = (block.get_text("CAMERA_TYPE", "") or "").strip()
    if kind not in ("Target", "Free"):
        guess = "Target" if node.target is not None else "Free"
        ctx.problem(f"camera {node.name!r} has CAMERA_TYPE {kind!r} (expected Target or"
                       f" Free); converted as a {guess} camera", block, code="camera.unknown-type")
        kind = guess
    elif kind == "Target" and node.target is None:
        ctx.problem(f"Target camera {node.name!r} has no '{node.name}.Target' NODE_TM;"
                       " converted as a Free camera", block, code="camera.no-target")
        kind = "Free"
    elif kind == "Free" and node.target is not None:
        kind = "Target"  # the target transform is there: aim at it as Max did
    state = node.state(CameraState)
    state.kind = kind
    if node.target is not None:
        node.target.shape_type = "locator"  # Maya's camera aim is a locator users can grab
    state.snapshots.keys = []
    ctx.report.count("cameras")


def _animation(block: Block, ctx: ConvertContext) -> None:
    """The snapshots inside are handled one by one (their path says they are keys)."""


def _settings(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    s = CameraSettings(ticks=block.get_number("TIMEVALUE", 0.0) or 0.0)
    fov = block.get_number("CAMERA_FOV")
    if fov is not None:
        if not (math.isfinite(fov) and _FOV_LIMITS[0] <= fov <= _FOV_LIMITS[1]):
            clamped = min(max(fov if math.isfinite(fov) else math.pi / 4, _FOV_LIMITS[0]),
                          _FOV_LIMITS[1])
            ctx.problem(f"CAMERA_FOV {fov} of {node.name!r} is not an angle in (0, 180)"
                           f" degrees; using {math.degrees(clamped):.4g} degrees", block,
                           code="camera.bad-fov")
            fov = clamped
        s = replace(s, fov=fov)
    elif not in_animation(ctx):
        ctx.problem(f"camera {node.name!r} has no CAMERA_FOV; using 45 degrees", block,
                    code="camera.no-fov")
    for key, kw in (("tdist", "CAMERA_TDIST"), ("hither", "CAMERA_HITHER"), ("yon", "CAMERA_YON")):
        v = block.get_number(kw)
        if v is not None and math.isfinite(v) and v >= 0:
            s = replace(s, **{key: v})
        elif v is not None:
            ctx.problem(f"*{kw} {v} of {node.name!r} ignored (not a distance)", block,
                        code="camera.bad-distance")
    if s.hither is not None and s.yon is not None and s.yon <= s.hither:
        ctx.problem(f"camera {node.name!r}: CAMERA_YON is not beyond CAMERA_HITHER;"
                       " clip planes ignored", block, code="camera.bad-clip-planes")
        s = replace(s, hither=None, yon=None)
    node.state(CameraState).snapshots.add(s, block, ctx)


@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    for node in scene.nodes:
        if node.shape_type == "camera":
            node.shape_name = ctx.names.claim(node.maya_name + "Shape")
            snapshots = node.state(CameraState).snapshots
            if snapshots.static is None:
                snapshots.static = snapshots.keys[0] if snapshots.keys else CameraSettings()
                if not snapshots.keys:
                    ctx.problem(f"camera {node.name!r} has no CAMERA_SETTINGS; using a 45 degree"
                                " field of view", node, code="camera.no-settings")


@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    for node in scene.nodes:
        if node.shape_type == "camera":
            _emit_camera(node, writer, ctx)


def _emit_camera(node: Node, writer: MaWriter, ctx: ConvertContext) -> None:
    state = node.state(CameraState)
    s = state.snapshots.static
    assert s is not None  # set in sceneconv_scene_built
    shape = writer.create_node("camera", node.shape_name, node.maya_name)
    shape.set(".v", keyable=False)
    shape.set(".cap", *APERTURE_IN, type="double2")
    shape.set(".ff", 1)
    shape.set(".fl", focal_length(s.fov))
    if s.hither is not None:
        shape.set(".ncp", max(s.hither, 1e-3))
    if s.yon is not None:
        shape.set(".fcp", s.yon)
    if s.tdist is not None and s.tdist > 0:
        shape.set(".coi", s.tdist)
    shape.set_string(".imn", node.maya_name)
    shape.set_string(".den", node.maya_name + "_depth")
    shape.set_string(".man", node.maya_name + "_mask")
    shape.set_string(".hc", "viewSet -p %camera")
    _emit_keys(node, writer, ctx)
    # Decided at emit time: the animation plugin's scene_built runs after this plugin's.
    if node.target is not None and aim_drives_rotation(node):
        constraint = ctx.names.claim(node.maya_name + "_aimConstraint1")
        state.aim_constraint = constraint
        emit_aim(node, constraint, writer, ctx)
    ctx.report.count("cameras_written")


def _emit_keys(node: Node, writer: MaWriter, ctx: ConvertContext) -> None:
    keys = sorted(node.state(CameraState).snapshots.keys, key=lambda k: k.ticks)
    # One key per frame time: a later snapshot at the same tick replaces the earlier one.
    by_tick = {k.ticks: k for k in keys}
    keys = list(by_tick.values())
    if len(keys) < 2:
        return
    frames = np.array([ctx.frame(k.ticks) for k in keys])
    channels: list[tuple[str, str, str, np.ndarray]] = [
        ("animCurveTU", "focalLength", ".fl", np.array([focal_length(k.fov) for k in keys])),
    ]
    if all(k.tdist is not None for k in keys):
        channels.append(("animCurveTL", "centerOfInterest", ".coi",
                         np.array([k.tdist for k in keys], dtype=np.float64)))
    if all(k.hither is not None and k.yon is not None for k in keys):
        channels.append(("animCurveTL", "nearClipPlane", ".ncp",
                         np.array([max(k.hither or 0.0, 1e-3) for k in keys])))
        channels.append(("animCurveTL", "farClipPlane", ".fcp",
                         np.array([k.yon for k in keys], dtype=np.float64)))
    for curve_type, long_name, attr, values in channels:
        if varies(values):
            name = ctx.names.claim(f"{node.shape_name}_{long_name}")
            emit_linear_curve(writer, curve_type, name, frames, values, f"{node.shape_name}{attr}")
            ctx.report.count("camera_curves")
