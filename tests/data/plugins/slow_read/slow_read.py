"""Test plugin: sleeps SCENECONV_TEST_SLOW_READ seconds (default 0.02) after each top-level
*GEOMOBJECT and *HELPEROBJECT has been dispatched, so that reading one file lasts long enough for its bytes
progress bar to be seen moving. An ``after`` handler: it handles nothing (the unhandled
report is unchanged) and changes no output byte."""

import os
import time

from sceneconv.plugin import hookimpl


def _pause(block, ctx):
    time.sleep(float(os.environ.get("SCENECONV_TEST_SLOW_READ", "0.02")))


@hookimpl
def sceneconv_register_handlers(register):
    for keyword in ("GEOMOBJECT", "HELPEROBJECT"):
        register(keyword, _pause, done=True)
