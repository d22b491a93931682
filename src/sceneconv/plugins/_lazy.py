"""A plugin's helper module imported when a scene first needs it, not when the plugin loads.

The entry points load every built-in plugin at every start, so what a plugin imports at
its top is paid by every conversion, even of a file that has nothing for it (a static
box pays for the animation maths, a mesh for the spline fitter). A plugin names such a
helper ``am = lazy("sceneconv.plugins.animation_math", __name__, "am")`` (with the real
import under ``TYPE_CHECKING`` for the type checker): the first attribute looked up on
``am`` imports the helper and puts the module itself in the plugin's namespace in place
of the stand-in, so later look-ups cost what a plain import's do.
"""

from __future__ import annotations

import importlib
import sys
from types import ModuleType


class _Later:
    """Stands for module ``target`` in module ``importer``'s global ``alias`` until used."""

    __slots__ = ("_target", "_importer", "_alias")

    def __init__(self, target: str, importer: str, alias: str) -> None:
        self._target, self._importer, self._alias = target, importer, alias

    def __getattr__(self, attr: str) -> object:
        module = importlib.import_module(self._target)
        setattr(sys.modules[self._importer], self._alias, module)
        return getattr(module, attr)

    def __repr__(self) -> str:
        return f"<{self._target}, imported on first use by {self._importer}>"


def lazy(target: str, importer: str, alias: str) -> ModuleType:
    """A stand-in for module ``target`` bound to ``importer``'s global ``alias``."""
    return _Later(target, importer, alias)  # type: ignore[return-value]
