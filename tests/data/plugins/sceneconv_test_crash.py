"""Test plugin that imports but crashes while writing: an internal error of the conversion."""

import sceneconv


@sceneconv.hookimpl
def sceneconv_emit(scene, writer, ctx):
    raise RuntimeError("sceneconv_test_crash crashed on purpose")
