"""sceneconv: 3ds Max ASCII Scene Export (.ASE) -> Maya ASCII (.ma), through plugins.

Library use::

    import sceneconv
    report = sceneconv.convert("scene.ase", "scene.ma")
    print(report.unhandled_roots())

The library never prints or exits; errors are exceptions from
:mod:`sceneconv.core.errors` that carry ``path:line:col``. Plugins import what they need
from :mod:`sceneconv.plugin`.
"""

from __future__ import annotations

__version__ = "0.1.0"

from sceneconv.core.hookspecs import hookimpl  # noqa: E402

from sceneconv.core.convert import convert_file as convert  # noqa: E402
from sceneconv.core.convert import read_scene  # noqa: E402
from sceneconv.core.errors import InputError, SceneconvError, UsageError  # noqa: E402
from sceneconv.core.manager import make_plugin_manager  # noqa: E402

__all__ = ["__version__", "hookimpl", "convert", "read_scene", "make_plugin_manager",
           "InputError", "SceneconvError", "UsageError"]
