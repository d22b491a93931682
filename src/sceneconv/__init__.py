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

__all__ = ["__version__", "hookimpl", "convert", "read_scene", "make_plugin_manager",
           "InputError", "SceneconvError", "UsageError"]

# The names below are imported on first use (PEP 562), so that importing the package -
# which ``python -m sceneconv`` and every ``sceneconv.*`` import do - costs nothing until
# one of them is needed: ``sceneconv --version`` never loads numpy, pluggy or the core.
_LAZY = {
    "hookimpl": ("sceneconv.core.hookspecs", "hookimpl"),
    "convert": ("sceneconv.core.convert", "convert_file"),
    "read_scene": ("sceneconv.core.convert", "read_scene"),
    "make_plugin_manager": ("sceneconv.core.manager", "make_plugin_manager"),
    "InputError": ("sceneconv.core.errors", "InputError"),
    "SceneconvError": ("sceneconv.core.errors", "SceneconvError"),
    "UsageError": ("sceneconv.core.errors", "UsageError"),
}

TYPE_CHECKING = False  # (typing.TYPE_CHECKING, without importing typing)
if TYPE_CHECKING:
    from typing import Any

    from sceneconv.core.convert import convert_file as convert
    from sceneconv.core.convert import read_scene
    from sceneconv.core.errors import InputError, SceneconvError, UsageError
    from sceneconv.core.hookspecs import hookimpl
    from sceneconv.core.manager import make_plugin_manager


def __getattr__(name: str) -> Any:
    try:
        module_name, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    import importlib

    value = getattr(importlib.import_module(module_name), attr)
    globals()[name] = value  # later look-ups do not come here again
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
