"""Test plugin for ``--plugins-dir``: claims GEOMOBJECT/PROP_MOTIONBLUR, records the line
of each (in its own state of the file), and writes them as a fileInfo entry plus one
transform."""

from dataclasses import dataclass, field

import sceneconv


@dataclass
class Seen:
    lines: list = field(default_factory=list)


@sceneconv.hookimpl
def sceneconv_register_handlers(register):
    register("GEOMOBJECT/PROP_MOTIONBLUR", seen)


def seen(block, ctx):
    ctx.scene.state(Seen).lines.append(block.line)


@sceneconv.hookimpl
def sceneconv_emit(scene, writer, ctx):
    lines = scene.state(Seen).lines
    writer.file_info("motionblurLines", ",".join(str(n) for n in lines))
    writer.create_node("transform", "pluginsDirMotionBlur")
