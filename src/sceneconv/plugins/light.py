"""``*LIGHTOBJECT`` -> Maya point / spot / directional (/ ambient) light, linked to the scene.

Facts this relies on (docs/format-notes.md ASE §9, MA §1.3 and §3.4):
* ``LIGHT_TYPE`` (EXP): ``Omni`` -> pointLight; ``Target`` (target spot) and ``Free`` (free
  spot) -> spotLight; ``Directional`` (free or target direct) -> directionalLight. A ``Free``
  light whose hotspot and falloff are both 0 is no spot at all (Max's Skylight exports that
  way, e.g. ``Sky01`` in anim2.ASE): it becomes an ambientLight, with a warning.
* Lights shine down local -Z in both programs: the node keeps Max's local axes.
* Colour 0..1 -> ``.cl``; ``LIGHT_INTENS`` (Max's multiplier) -> ``.in``.
* Spot cone. Max: ``LIGHT_HOTSPOT`` = full angle of the fully lit cone, ``LIGHT_FALLOFF`` =
  full angle where the light reaches zero (degrees). Maya: light is zero outside the half
  angle ``coneAngle/2`` (with a negative penumbra) and full inside ``coneAngle/2 + penumbra``.
  So ``coneAngle = falloff`` and ``penumbraAngle = -(falloff - hotspot) / 2``, dropoff 0:
  both cones match Max's, and the cone Maya draws is Max's falloff cone.
  For Directional lights hotspot/falloff are beam sizes in scene units, which Maya's
  directionalLight has no attribute for: they are reported unconvertible (unless the
  light overshoots, as Maya's always does).
* ``LIGHT_SHADOWS``: Off -> no shadows, Mapped -> depth-map shadows (``.dms``),
  Raytraced -> ray-traced shadows (``.urs``). ``LIGHT_USELIGHT 0`` (light switched off) ->
  hidden light shape (a hidden Maya light does not illuminate).
* ``LIGHT_ATTNSTART/END`` (Max far attenuation: full light up to start, none beyond end)
  has no Maya counterpart (Maya's decay has no range); the light keeps no decay, the range
  is kept on the shape as ``farAttenuationStart/End`` and a warning says so.
* Shadow and cone details (docs/plugins/light-camera.md, "Keywords Maya holds or cannot"):
  ``LIGHT_MAPSIZE`` (pixels) -> ``dmapResolution`` (Maya's default 512 = Max's);
  ``LIGHT_MAPBIAS`` with ``LIGHT_ABSMAPBIAS 1`` (scene units) -> ``dmapBias``; a relative
  bias, ``LIGHT_MAPRANGE`` (sample range), ``LIGHT_RAYBIAS`` and ``LIGHT_USEGLOBAL 1`` have
  no Maya counterpart and are reported unconvertible, each only when the light's
  shadow kind uses it. ``LIGHT_TDIST`` -> ``centerOfIllumination``. ``LIGHT_OVERSHOOT``:
  Maya's directional light always overshoots, its spot never does; ``LIGHT_ASPECT`` only
  shapes a rectangular spot. Only what differs from Maya's default is written.
* ``LIGHT_ANIMATION`` snapshots -> linear animation curves on ``.cr .cg .cb``, ``.in``,
  ``.ca`` and ``.pa``, keyed at ``TIMEVALUE / ticks-per-frame``.
* Registration, as Maya writes it: shape ``.ltd`` -> ``:lightList1.l``, transform ``.iog``
  -> ``:defaultLightSet.dsm``; the default light linker links ``:defaultLightSet`` to the
  default shading groups, so the light lights the scene when the file opens.
* A light with a ``.Target`` aims at it through an aimConstraint
  (:func:`sceneconv.plugin.emit_aim`), recorded in ``LightState.aim_constraint``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from sceneconv.plugin import (AseSyntaxError, Block, ConvertContext, HandlerRegistry, MaWriter,
                              Node, NodeBlock, Scene, Snapshots, aim_drives_rotation, emit_aim,
                              emit_linear_curve, hookimpl, in_animation, varies)

MAYA_TYPES = {"Omni": "pointLight", "Target": "spotLight", "Free": "spotLight",
              "Directional": "directionalLight"}
SHADOWS = ("Off", "Mapped", "Raytraced")
SETTINGS_KEYWORDS = ("TIMEVALUE", "LIGHT_COLOR", "LIGHT_INTENS", "LIGHT_HOTSPOT", "LIGHT_FALLOFF",
                     "LIGHT_ATTNSTART", "LIGHT_ATTNEND")
#: Read from the static snapshot only (Maya does not animate them here; inside
#: ``*LIGHT_ANIMATION`` they stay in the unhandled report).
STATIC_KEYWORDS = ("LIGHT_ASPECT", "LIGHT_TDIST", "LIGHT_MAPBIAS", "LIGHT_MAPRANGE",
                   "LIGHT_MAPSIZE", "LIGHT_RAYBIAS")
#: Flags of the LIGHTOBJECT block read by :func:`_emit_details`.
FLAG_KEYWORDS = ("LIGHT_USEGLOBAL", "LIGHT_ABSMAPBIAS", "LIGHT_OVERSHOOT")
#: Maya's dmapResolution default (= Max's shadow map size default).
MAP_SIZE = 512
#: Maya's centerOfIllumination default.
COI = 5.0
#: Maya's spotLight cone angle range (degrees).
_CONE = (0.006, 179.994)


@dataclass(frozen=True, slots=True)
class LightSettings:
    """One LIGHT_SETTINGS snapshot (Max values: colour 0..1, degrees, scene units, ticks)."""

    ticks: float = 0.0
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    hotspot: float | None = None
    falloff: float | None = None
    atten_start: float | None = None
    atten_end: float | None = None


@dataclass(slots=True)
class LightState:
    """What this plugin keeps on a light's node (``node.state(LightState)``)."""

    ase_type: str = ""  # LIGHT_TYPE as written
    shadows: str = "Off"  # one of SHADOWS
    on: bool = True  # LIGHT_USELIGHT
    rect: bool = False  # LIGHT_SPOTSHAPE Rect
    snapshots: Snapshots[LightSettings] = field(default_factory=Snapshots)
    maya_type: str = ""  # settled in sceneconv_scene_built
    aim_constraint: str | None = None  # the aimConstraint written, if any
    #: Blocks read for :func:`_emit_details`: the LIGHTOBJECT flags and the static
    #: snapshot's STATIC_KEYWORDS (and its hotspot/falloff), by keyword.
    details: dict[str, Block] = field(default_factory=dict)


def spot_cone(hotspot: float, falloff: float) -> tuple[float, float]:
    """Max hotspot/falloff (full angles, degrees) -> Maya (coneAngle, penumbraAngle)."""
    cone = min(max(falloff, _CONE[0]), _CONE[1])
    inner = min(max(hotspot, 0.0), cone)
    return cone, -(cone - inner) / 2.0


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    register("LIGHTOBJECT", _light, consumes=("LIGHT_TYPE", "LIGHT_SHADOWS", "LIGHT_USELIGHT",
                                              "LIGHT_SPOTSHAPE", *FLAG_KEYWORDS),
             after="hierarchy")
    register("LIGHTOBJECT/LIGHT_SETTINGS", _settings,
             consumes=SETTINGS_KEYWORDS + STATIC_KEYWORDS)
    register("LIGHTOBJECT/LIGHT_ANIMATION", _animation)
    register("LIGHTOBJECT/LIGHT_ANIMATION/LIGHT_SETTINGS", _settings, consumes=SETTINGS_KEYWORDS)


def _light(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    node.native_axes = True
    kind = (block.get_text("LIGHT_TYPE", "") or "").strip()
    state = node.state(LightState)
    state.ase_type = kind
    state.snapshots.keys = []
    shadows = (block.get_text("LIGHT_SHADOWS", "Off") or "Off").strip()
    if shadows not in SHADOWS:
        ctx.problem(f"light {node.name!r}: unknown LIGHT_SHADOWS {shadows!r}; shadows off", block,
                    code="light.unknown-shadows")
        shadows = "Off"
    state.shadows = shadows
    use = block.get_text("LIGHT_USELIGHT", "1")
    state.on = (use or "1").strip() != "0"
    shape = (block.get_text("LIGHT_SPOTSHAPE", "Circle") or "Circle").strip()
    state.rect = shape == "Rect"
    if shape == "Rect" and kind in ("Target", "Free"):
        ctx.problem(f"light {node.name!r}: Maya spot lights are round; the rectangular"
                       " spot becomes a circular one", block, code="light.rectangular-spot")
    for kw in FLAG_KEYWORDS:
        c = block.child(kw)
        if c is not None:
            state.details[kw] = c
    node.shape_type = "light"  # the Maya type is settled once the settings are read
    if node.target is not None:
        node.target.shape_type = "locator"
    ctx.report.count("lights")


def _animation(block: Block, ctx: ConvertContext) -> None:
    """The snapshots inside are handled one by one (their path says they are keys)."""


def _number(block: Block, kw: str, node: Node, ctx: ConvertContext,
            minimum: float | None = None) -> float | None:
    v = block.get_number(kw)
    if v is None:
        return None
    if not math.isfinite(v) or (minimum is not None and v < minimum):
        ctx.problem(f"*{kw} {v} of light {node.name!r} ignored", block, code="light.bad-value")
        return None
    return v


def _settings(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    s = LightSettings(ticks=block.get_number("TIMEVALUE", 0.0) or 0.0)
    color = block.get_numbers("LIGHT_COLOR", 3)
    if color is not None:
        if all(math.isfinite(c) for c in color):
            s = replace(s, color=(color[0], color[1], color[2]))
        else:
            ctx.problem(f"LIGHT_COLOR of {node.name!r} is not finite; using white", block,
                        code="light.non-finite-color")
    intensity = _number(block, "LIGHT_INTENS", node, ctx)
    if intensity is not None:
        s = replace(s, intensity=intensity)
    s = replace(s, hotspot=_number(block, "LIGHT_HOTSPOT", node, ctx, 0.0),
                falloff=_number(block, "LIGHT_FALLOFF", node, ctx, 0.0),
                atten_start=_number(block, "LIGHT_ATTNSTART", node, ctx, 0.0),
                atten_end=_number(block, "LIGHT_ATTNEND", node, ctx, 0.0))
    state = node.state(LightState)
    if not in_animation(ctx):
        for kw in (*STATIC_KEYWORDS, "LIGHT_HOTSPOT", "LIGHT_FALLOFF"):
            c = block.child(kw)
            if c is not None:
                state.details.setdefault(kw, c)  # (a second static snapshot is ignored)
    state.snapshots.add(s, block, ctx)


def _maya_type(node: Node, s: LightSettings, ctx: ConvertContext) -> str:
    kind = node.state(LightState).ase_type
    if kind == "Free" and not s.hotspot and not s.falloff:
        ctx.problem(f"light {node.name!r} is a 'Free' light with a zero cone (a Skylight or another"
                    " non-spot light exported as Free); converted to an ambientLight", node,
                    code="light.zero-cone")
        return "ambientLight"
    maya = MAYA_TYPES.get(kind)
    if maya is None:
        maya = "spotLight" if s.falloff else "pointLight"
        ctx.problem(f"light {node.name!r} has LIGHT_TYPE {kind!r} (expected Omni, Target, Free or"
                    f" Directional); converted to the closest Maya light, a {maya}", node,
                    code="light.unknown-type")
    return maya


@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    for node in scene.nodes:
        if node.shape_type != "light":
            continue
        state = node.state(LightState)
        snapshots = state.snapshots
        if snapshots.static is None:
            snapshots.static = snapshots.keys[0] if snapshots.keys else LightSettings()
            if not snapshots.keys:
                ctx.problem(f"light {node.name!r} has no LIGHT_SETTINGS; white, intensity 1", node,
                            code="light.no-settings")
        state.maya_type = _maya_type(node, snapshots.static, ctx)
        node.shape_name = ctx.names.claim(node.maya_name + "Shape")


@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    lights = [n for n in scene.nodes if n.shape_type == "light"]
    for node in lights:
        _emit_light(node, writer, ctx)
    if lights:
        # Maya's default links (every new scene has them; written as Maya writes them).
        for kind in ("link", "shadowLink"):
            for sg in (":initialShadingGroup", ":initialParticleSE"):
                writer.relationship(kind, ":lightLinker1", f"{sg}.message",
                                    ":defaultLightSet.message")


def _emit_light(node: Node, writer: MaWriter, ctx: ConvertContext) -> None:
    state = node.state(LightState)
    s = state.snapshots.static
    assert s is not None  # set in sceneconv_scene_built
    maya = state.maya_type
    shape = writer.create_node(maya, node.shape_name, node.maya_name)
    if state.on:
        shape.set(".v", keyable=False)
    else:
        shape.set(".v", False, keyable=False)  # switched off in Max (LIGHT_USELIGHT 0)
    shape.set(".cl", *s.color, type="float3")
    shape.set(".in", s.intensity)
    if maya == "spotLight":
        if s.hotspot is None or s.falloff is None:
            ctx.problem(f"spot light {node.name!r} has no LIGHT_HOTSPOT/LIGHT_FALLOFF; using"
                        " Max's defaults 43/45 degrees", node, code="light.no-cone")
        hot = s.hotspot if s.hotspot is not None else 43.0
        fall = s.falloff if s.falloff is not None else 45.0
        if hot > fall:
            ctx.problem(f"spot light {node.name!r}: hotspot {hot} is wider than falloff {fall};"
                        " the hotspot is narrowed to the falloff", node,
                        code="light.hotspot-wider")
        cone, penumbra = spot_cone(hot, fall)
        shape.set(".ca", cone)
        shape.set(".pa", penumbra)
        shape.set(".dro", 0)
    elif maya == "ambientLight":
        shape.set(".as", 0)  # light from every direction, like a sky dome
    shadows = state.shadows
    if maya != "ambientLight":
        if shadows == "Raytraced":
            shape.set(".urs", True)
        elif shadows == "Mapped":
            shape.set(".dms", True)
    if maya in ("pointLight", "spotLight") and s.atten_start is not None and s.atten_end is not None:
        shape.add_attr("farAttenuationStart", "fas", "double", default=s.atten_start)
        shape.add_attr("farAttenuationEnd", "fae", "double", default=s.atten_end)
        shape.set(".fas", s.atten_start)
        shape.set(".fae", s.atten_end)
        ctx.problem(f"light {node.name!r}: Max's far attenuation ({s.atten_start:g} to"
                    f" {s.atten_end:g}) has no Maya equivalent; the light has no decay, the range"
                    " is kept in farAttenuationStart/End", node, code="light.far-attenuation")
    _emit_details(node, maya, shape, ctx)
    _emit_keys(node, maya, writer, ctx)
    writer.connect(f"{node.shape_name}.ltd", ":lightList1.l", next_available=True)
    writer.connect(f"{node.maya_name}.iog", ":defaultLightSet.dsm", next_available=True)
    # Decided at emit time: the animation plugin's scene_built runs after this plugin's.
    if node.target is not None and aim_drives_rotation(node):
        constraint = ctx.names.claim(node.maya_name + "_aimConstraint1")
        state.aim_constraint = constraint
        emit_aim(node, constraint, writer, ctx)
    ctx.report.count("lights_written")


def _flag(state: LightState, kw: str) -> bool:
    b = state.details.get(kw)
    return b is not None and b.text().strip() not in ("", "0")


def _emit_details(node: Node, maya: str, shape: NodeBlock, ctx: ConvertContext) -> None:
    """The shadow-map, overshoot, aspect and target-distance keywords: what Maya holds is
    written (when not Maya's default), what it cannot is reported unconvertible, only
    where the light's kind and shadow mode give it an effect in Max."""
    state = node.state(LightState)
    d = state.details

    def lost(kw: str, reason: str, code: str) -> None:
        block = d.get(kw)
        if block is not None:
            where = "LIGHTOBJECT" if kw in FLAG_KEYWORDS else "LIGHTOBJECT/LIGHT_SETTINGS"
            ctx.unconvertible(block, reason, code=code, within=where)

    def number(kw: str) -> float | None:
        block = d.get(kw)
        if block is None:
            return None
        try:
            v = block.number()
        except AseSyntaxError as exc:
            ctx.problem(f"{exc.message}; ignored", block, code="light.bad-value")
            return None
        if not math.isfinite(v):
            ctx.problem(f"*{kw} {v} of light {node.name!r} ignored", block, code="light.bad-value")
            return None
        return v

    shadow_maps = maya != "ambientLight"  # nonExtendedLightShapeNode: dmap attributes
    size = number("LIGHT_MAPSIZE")
    if shadow_maps and size is not None and size >= 1 and round(size) != MAP_SIZE:
        shape.set(".dr", int(round(size)))
    if state.shadows == "Mapped":
        bias = number("LIGHT_MAPBIAS")
        if not shadow_maps:
            for kw in ("LIGHT_MAPSIZE", "LIGHT_MAPBIAS", "LIGHT_MAPRANGE"):
                lost(kw, "Maya's ambientLight (what a zero-cone Free light becomes) has no"
                     " depth-map shadows", "light.ambient-shadow-map")
        elif _flag(state, "LIGHT_ABSMAPBIAS"):
            if bias is not None and bias >= 0:
                shape.set(".db", bias)  # both a depth offset in scene units
        else:
            lost("LIGHT_MAPBIAS", "Max's relative map bias scales with the scene's extent;"
                 " Maya's dmapBias is an absolute depth offset", "light.relative-map-bias")
        if shadow_maps:
            lost("LIGHT_MAPRANGE", "Max's shadow-map sample range (edge softening by"
                 " averaging) has no documented counterpart in Maya's dmapFilterSize",
                 "light.map-range")
    if state.shadows == "Raytraced":
        lost("LIGHT_RAYBIAS", "Maya's ray-traced shadows take no bias per light",
             "light.ray-bias")
    if state.shadows != "Off" and _flag(state, "LIGHT_USEGLOBAL"):
        lost("LIGHT_USEGLOBAL", "the light uses Max's global shadow settings, which the"
             " file does not hold; the light's own values were converted",
             "light.global-shadow-settings")
    spot = maya == "spotLight"
    if spot and _flag(state, "LIGHT_OVERSHOOT"):
        lost("LIGHT_OVERSHOOT", "Max's overshoot lights beyond the cone; a Maya spot light"
             " lights only inside its cone", "light.overshoot")
    if maya == "directionalLight" and not _flag(state, "LIGHT_OVERSHOOT"):
        for kw in ("LIGHT_HOTSPOT", "LIGHT_FALLOFF"):
            lost(kw, "a Directional light's beam size (scene units, without overshoot): Maya's"
                 " directional light is unbounded", "light.directional-beam")
    if spot and state.rect:
        lost("LIGHT_ASPECT", "the aspect of a rectangular spot: Maya's spot light is round",
             "light.rectangular-aspect")
    tdist = number("LIGHT_TDIST")
    if tdist is not None and tdist > 0 and abs(tdist - COI) > 1e-9:
        shape.set(".col", tdist)  # centerOfIllumination, the light's target distance


def _emit_keys(node: Node, maya: str, writer: MaWriter, ctx: ConvertContext) -> None:
    snapshots = node.state(LightState).snapshots
    keys = sorted(snapshots.keys, key=lambda k: k.ticks)
    keys = list({k.ticks: k for k in keys}.values())
    if len(keys) < 2:
        return
    frames = np.array([ctx.frame(k.ticks) for k in keys])
    color = np.array([k.color for k in keys], dtype=np.float64)
    channels: list[tuple[str, str, str, np.ndarray]] = [
        ("animCurveTU", "colorR", ".cr", color[:, 0]),
        ("animCurveTU", "colorG", ".cg", color[:, 1]),
        ("animCurveTU", "colorB", ".cb", color[:, 2]),
        ("animCurveTU", "intensity", ".in", np.array([k.intensity for k in keys])),
    ]
    if maya == "spotLight":
        base = snapshots.static
        assert base is not None
        cones = np.array([spot_cone(k.hotspot if k.hotspot is not None else (base.hotspot or 43.0),
                                    k.falloff if k.falloff is not None else (base.falloff or 45.0))
                          for k in keys])
        channels += [("animCurveTA", "coneAngle", ".ca", cones[:, 0]),
                     ("animCurveTA", "penumbraAngle", ".pa", cones[:, 1])]
    for curve_type, long_name, attr, values in channels:
        if varies(values):
            name = ctx.names.claim(f"{node.shape_name}_{long_name}")
            emit_linear_curve(writer, curve_type, name, frames, values, f"{node.shape_name}{attr}")
            ctx.report.count("light_curves")
