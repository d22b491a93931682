"""sceneconv-shadows: keep 3ds Max's per-object shadow flags as attributes on the Maya transform."""

from sceneconv.plugin import hookimpl

# ASE keyword (a 0/1 line inside *GEOMOBJECT) -> user attribute (long name, short name)
FLAGS = {"PROP_CASTSHADOW": ("maxCastShadow", "mcsh"), "PROP_RECVSHADOW": ("maxReceiveShadow", "mrsh")}


@hookimpl
def sceneconv_register_handlers(register):
    for keyword in FLAGS:
        register(f"GEOMOBJECT/{keyword}", read_flag)


def read_flag(block, ctx):
    # ctx.node: the object this block belongs to (made by the hierarchy plugin)
    ctx.node.extras[f"shadows.{block.keyword}"] = block.integer() == 1


@hookimpl
def sceneconv_emit(scene, writer, ctx):
    for node in scene.nodes:
        for keyword, (long_name, short_name) in FLAGS.items():
            if f"shadows.{keyword}" in node.extras:
                transform = writer.node(node.maya_name)  # written by the hierarchy plugin
                transform.add_attr(long_name, short_name, "bool")
                transform.set(f".{short_name}", node.extras[f"shadows.{keyword}"])
