"""``*SCENE`` background and ambient colours -> the cameras' background, an ambient light;
the cameras' environment ranges, read and reported as having no Maya equivalent.

Facts this relies on (docs/plugins/environment.md; ase-format.md §3, §8):
* ``SCENE_BACKGROUND_STATIC r g b`` (0..1) is Max's render background. Maya keeps a
  background colour per camera (``camera.backgroundColor``, ``.col``, default black, the
  same as Max's default): every camera of the file gets it when it is not black. A file
  with a coloured background and no camera has nowhere to keep it (the default cameras
  persp/top/front/side are not written): reported as unconvertible.
* ``SCENE_AMBIENT_STATIC r g b`` is Max's global ambient light (default black), added to
  every material's ambient response. Maya's counterpart is an ambientLight with
  ``ambientShade 0`` (light from every direction, no shading), colour = the ambient,
  intensity 1: written only when the ambient is not black.
* ``CAMERA_NEAR`` / ``CAMERA_FAR`` are Max's *environment ranges* (where atmospheric
  effects such as fog start and end), not clip planes. The atmosphere itself is not
  exported and a Maya camera has no range for it: read, reported as unconvertible.
* Light registration as the light plugin writes it: shape ``.ltd`` -> ``:lightList1.l``,
  transform ``.iog`` -> ``:defaultLightSet.dsm``, and the default light links of the
  initial shading groups when no other light wrote them.
"""

from __future__ import annotations

from dataclasses import dataclass

from sceneconv.plugin import Block, ConvertContext, HandlerRegistry, MaWriter, Scene, hookimpl

BLACK = (0.0, 0.0, 0.0)


@dataclass(slots=True)
class Environment:
    """Per file: the blocks read, the names claimed."""

    background: Block | None = None
    ambient: Block | None = None
    light: str = ""  # the ambient light's transform, once claimed
    shape: str = ""


def _state(ctx: ConvertContext) -> Environment:
    return ctx.scene.state(Environment)


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    # The scene plugin reads both colours into scene.info without consuming them.
    register("SCENE/SCENE_BACKGROUND_STATIC", _background)
    register("SCENE/SCENE_AMBIENT_STATIC", _ambient)
    for keyword in ("CAMERA_NEAR", "CAMERA_FAR"):
        for settings in ("CAMERAOBJECT/CAMERA_SETTINGS",
                         "CAMERAOBJECT/CAMERA_ANIMATION/CAMERA_SETTINGS"):
            register(f"{settings}/{keyword}", _range)


def _background(block: Block, ctx: ConvertContext) -> None:
    _state(ctx).background = block


def _ambient(block: Block, ctx: ConvertContext) -> None:
    _state(ctx).ambient = block


def _range(block: Block, ctx: ConvertContext) -> None:
    ctx.unconvertible(block, "Max's environment range (where fog and other atmospheric"
                      " effects start and end, not a clip plane): the atmosphere is not"
                      " exported and a Maya camera has no such range",
                      code="environment.camera-range")


def _lit(rgb: tuple[float, float, float] | None) -> bool:
    return rgb is not None and any(abs(c) > 1e-6 for c in rgb)


@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    env = _state(ctx)
    background = scene.info.background
    if env.background is not None and _lit(background):
        assert background is not None
        cameras = [n for n in scene.nodes if n.kind == "CAMERAOBJECT"]
        for node in cameras:
            node.set_shape_attr(".col", *background, type="float3")
        if not cameras:
            ctx.unconvertible(env.background, "Maya keeps the background colour on each"
                              " camera, and the file has no camera (Maya's default cameras"
                              " are not written)", code="environment.background-no-camera",
                              within="SCENE")
    if env.ambient is not None and _lit(scene.info.ambient):
        env.light = ctx.names.claim("sceneAmbientLight")
        env.shape = ctx.names.claim("sceneAmbientLightShape")


@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    env = _state(ctx)
    ambient = scene.info.ambient
    if not env.light or ambient is None:
        return
    writer.create_node("transform", env.light, dag=True)
    shape = writer.create_node("ambientLight", env.shape, env.light)
    shape.set(".v", keyable=False)
    shape.set(".cl", *ambient, type="float3")
    shape.set(".as", 0)  # Max's ambient has no direction (Maya's default shade is 0.45)
    writer.connect(f"{env.shape}.ltd", ":lightList1.l", next_available=True)
    writer.connect(f"{env.light}.iog", ":defaultLightSet.dsm", next_available=True)
    if not any(n.shape_type == "light" for n in scene.nodes):
        # The light plugin writes Maya's default links when it wrote a light; else here.
        for kind in ("link", "shadowLink"):
            for sg in (":initialShadingGroup", ":initialParticleSE"):
                writer.relationship(kind, ":lightLinker1", f"{sg}.message",
                                    ":defaultLightSet.message")
    ctx.report.count("lights_written")
