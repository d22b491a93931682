"""sceneconv-arealights: 3ds Max lights as Maya area lights, aimed at their targets exactly as
the built-in light plugin aims (run with ``--disable light``)."""

from dataclasses import dataclass

from sceneconv.plugin import aim_drives_rotation, emit_aim, hookimpl


@dataclass
class AreaLight:
    """What this plugin keeps on a light's node: ``node.state(AreaLight)``."""

    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0


@hookimpl
def sceneconv_register_handlers(register):
    register("LIGHTOBJECT", light, after="hierarchy")  # the hierarchy plugin makes ctx.node
    register("LIGHTOBJECT/LIGHT_SETTINGS", settings, consumes=("LIGHT_COLOR", "LIGHT_INTENS"))


def light(block, ctx):
    ctx.node.native_axes = True  # lights shine down local -Z in Max and Maya alike
    ctx.node.shape_type = "areaLight"


def settings(block, ctx):
    state = ctx.node.state(AreaLight)
    state.color = tuple(block.get_numbers("LIGHT_COLOR", 3) or state.color)
    state.intensity = block.get_number("LIGHT_INTENS", state.intensity)


@hookimpl
def sceneconv_scene_built(scene, ctx):
    for node in scene.nodes:
        if node.shape_type == "areaLight":
            node.shape_name = ctx.names.claim(node.maya_name + "Shape")


@hookimpl
def sceneconv_emit(scene, writer, ctx):
    for node in scene.nodes:
        if node.shape_type != "areaLight":
            continue
        state = node.state(AreaLight)
        shape = writer.create_node("areaLight", node.shape_name, node.maya_name)
        shape.set(".cl", *state.color, type="float3").set(".in", state.intensity)
        writer.connect(f"{node.shape_name}.ltd", ":lightList1.l", next_available=True)
        writer.connect(f"{node.maya_name}.iog", ":defaultLightSet.dsm", next_available=True)
        if node.target is not None and aim_drives_rotation(node):  # a Max target light
            emit_aim(node, ctx.names.claim(node.maya_name + "_aimConstraint1"), writer, ctx)
