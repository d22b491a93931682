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

import importlib
from typing import TYPE_CHECKING, Any

from sceneconv.core.errors import InputError, SceneconvError, UsageError

__version__ = "0.1.0"

__all__ = ["__version__", "hookimpl", "convert", "read_scene", "make_plugin_manager",
           "InputError", "SceneconvError", "UsageError"]

# The names below are imported on first use (PEP 562): they bring pluggy, numpy and the
# core, and importing the package - which ``python -m sceneconv`` and every
# ``sceneconv.*`` import do - should not, so that ``sceneconv --version`` loads none of them.
_LAZY = {
    "hookimpl": ("sceneconv.core.hookspecs", "hookimpl"),
    "convert": ("sceneconv.core.convert", "convert_file"),
    "read_scene": ("sceneconv.core.convert", "read_scene"),
    "make_plugin_manager": ("sceneconv.core.manager", "make_plugin_manager"),
}

if TYPE_CHECKING:
    from sceneconv.core.convert import convert_file as convert
    from sceneconv.core.convert import read_scene
    from sceneconv.core.hookspecs import hookimpl
    from sceneconv.core.manager import make_plugin_manager


def __getattr__(name: str) -> Any:
    try:
        module_name, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module_name), attr)
    globals()[name] = value  # later look-ups do not come here again
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
