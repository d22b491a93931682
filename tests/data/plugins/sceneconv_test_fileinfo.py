"""Test plugin for ``-p sceneconv_test_fileinfo``: one option, one fileInfo entry."""

import sceneconv


@sceneconv.hookimpl
def sceneconv_add_options(group):
    group.add_argument("--test-stamp", default="stamped",
                       help="value of the sceneconvTestStamp fileInfo entry")


@sceneconv.hookimpl
def sceneconv_emit(scene, writer, ctx):
    writer.file_info("sceneconvTestStamp", ctx.options.get("test_stamp", "stamped"))
