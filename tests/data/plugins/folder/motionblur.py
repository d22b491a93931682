"""Test plugin for ``--plugins-dir``: claims GEOMOBJECT/PROP_MOTIONBLUR (no built-in does),
records the line of each, and writes them as a fileInfo entry plus one transform."""

import sceneconv


@sceneconv.hookimpl
def sceneconv_register_handlers(register):
    register("GEOMOBJECT/PROP_MOTIONBLUR", seen)


def seen(block, ctx):
    ctx.state.setdefault("motionblur", []).append(block.line)


@sceneconv.hookimpl
def sceneconv_emit(scene, writer, ctx):
    lines = ctx.state.get("motionblur", [])
    writer.file_info("motionblurLines", ",".join(str(n) for n in lines))
    writer.create_node("transform", "pluginsDirMotionBlur")
