"""sceneconv-shadows: 3ds Max's object properties kept as Max wrote them, as attributes on the
Maya mesh shape, for pipeline scripts (the built-in objectprops plugin sets Maya's own
castsShadows, receiveShadows and motionBlur from them)."""

from sceneconv.plugin import hookimpl

# ASE keyword (a number in *GEOMOBJECT) -> the mesh shape's new attribute (short, long name)
PROPS = {"PROP_CASTSHADOW": ("mcsh", "maxCastShadow"),
         "PROP_RECVSHADOW": ("mrsh", "maxReceiveShadow"),
         "PROP_MOTIONBLUR": ("mmb", "maxMotionBlur")}  # 0 none, 1 object, 2 image


@hookimpl
def sceneconv_register_handlers(register):
    for keyword in PROPS:
        register(f"GEOMOBJECT/{keyword}", read_prop)


def read_prop(block, ctx):
    short, long = PROPS[block.keyword]
    # ctx.node: the object this line belongs to (made by the hierarchy plugin). The core
    # writes the value onto the node's shape once a plugin has written that shape, wherever
    # it went (a Biped part's mesh moves to a child node); declare= adds the attribute first.
    ctx.node.set_shape_attr(f".{short}", block.integer(), declare=long)
