"""Test plugin with the mistake of the issue: ``block.get_numbers()`` without its arguments."""

from sceneconv.plugin import hookimpl


@hookimpl
def sceneconv_register_handlers(register):
    register("GEOMOBJECT/PROP_MOTIONBLUR", lambda block, ctx: block.get_numbers())
