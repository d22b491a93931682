"""sceneconv-shadows: 3ds Max's per-object shadow and motion-blur flags on the Maya mesh shape."""

from sceneconv.plugin import hookimpl

# ASE keyword (a 0/1 line inside *GEOMOBJECT) -> the mesh shape's attribute (Maya's short name)
FLAGS = {"PROP_CASTSHADOW": ".csh", "PROP_RECVSHADOW": ".rcsh", "PROP_MOTIONBLUR": ".mb"}


@hookimpl
def sceneconv_register_handlers(register):
    for keyword in FLAGS:
        register(f"GEOMOBJECT/{keyword}", read_flag)


def read_flag(block, ctx):
    # ctx.node: the object this line belongs to (made by the hierarchy plugin). The core
    # writes the value onto the node's shape once a plugin has written that shape, wherever
    # it went (a Biped part's mesh moves to a child node).
    ctx.node.set_shape_attr(FLAGS[block.keyword], block.integer() == 1)
