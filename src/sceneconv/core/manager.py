"""Building the plugin manager: entry points, ``--disable``, ``--enable``.

Every plugin, built-in or not, comes from the ``sceneconv`` entry-point group. Blocked
plugins are never imported. A plugin module that sets ``SCENECONV_OPT_IN = True`` is
imported but only registered when ``--enable``-d. Unknown names are a usage error
(pluggy would silently ignore them).
"""

from __future__ import annotations

import importlib.metadata as md
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import pluggy

from sceneconv.core import hookspecs
from sceneconv.core.dispatch import HandlerRegistry
from sceneconv.core.errors import PluginError, UsageError

GROUP = "sceneconv"
#: Plugins the others build on; they cannot be disabled.
ESSENTIAL = ("scene", "hierarchy")


@dataclass(slots=True)
class PluginInfo:
    name: str
    source: str  # "built-in" or the distribution's name
    version: str
    enabled: bool
    opt_in: bool = False
    reason: str = ""  # why it is disabled
    claims: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "source": self.source, "version": self.version,
                "enabled": self.enabled, "opt_in": self.opt_in, "reason": self.reason,
                "claims": self.claims}


class SceneconvPluginManager(pluggy.PluginManager):
    """A pluggy manager with sceneconv's hooks and a record of every plugin it saw."""

    def __init__(self) -> None:
        super().__init__(GROUP)
        self.add_hookspecs(hookspecs)
        self.infos: dict[str, PluginInfo] = {}
        self._registry: HandlerRegistry | None = None

    def add_plugin(self, plugin: Any, name: str, source: str = "built-in",
                   version: str = "") -> None:
        self.register(plugin, name=name)
        self.infos[name] = PluginInfo(name, source, version, enabled=True,
                                      opt_in=bool(getattr(plugin, "SCENECONV_OPT_IN", False)))
        self._registry = None

    def handler_registry(self) -> HandlerRegistry:
        """Ask every plugin for its claims (once) and return the registry."""
        if self._registry is None:
            registry = HandlerRegistry()
            for impl in reversed(self.hook.sceneconv_register_handlers.get_hookimpls()):
                registry.current_plugin = impl.plugin_name
                impl.function(register=registry)
            self._registry = registry
            for plugin, paths in registry.claims_by_plugin().items():
                if plugin in self.infos:
                    self.infos[plugin].claims = paths
        return self._registry


def _entry_points() -> list[md.EntryPoint]:
    eps = md.entry_points(group=GROUP)
    seen: dict[str, md.EntryPoint] = {}
    for ep in eps:
        seen.setdefault(ep.name, ep)  # first distribution wins on a name clash
    return sorted(seen.values(), key=lambda e: e.name)


def _source(ep: md.EntryPoint) -> tuple[str, str]:
    dist = getattr(ep, "dist", None)
    if dist is None:
        return "unknown", ""
    name = dist.metadata["Name"] or "unknown"
    return ("built-in" if name == "sceneconv" else name), dist.version or ""


def available_plugin_names() -> list[str]:
    return [ep.name for ep in _entry_points()]


def make_plugin_manager(
    disable: Iterable[str] = (),
    enable: Iterable[str] = (),
    plugins: Sequence[tuple[str, ModuleType | object]] = (),
    autoload: bool = True,
) -> SceneconvPluginManager:
    """Build the manager for one run.

    :param disable: plugin names to block before anything is imported.
    :param enable: opt-in plugin names to turn on.
    :param plugins: extra ``(name, plugin object)`` pairs (tests, embedding applications).
    :param autoload: load the entry-point group (turn off for fully controlled tests).
    """
    disable, enable = list(disable), list(enable)
    eps = _entry_points() if autoload else []
    known = {ep.name for ep in eps} | {name for name, _ in plugins}
    for name in (*disable, *enable):
        if name not in known:
            hint = ", ".join(sorted(known)) or "none"
            raise UsageError(f"unknown plugin {name!r} (known plugins: {hint})")
    for name in disable:
        if name in ESSENTIAL:
            raise UsageError(f"plugin {name!r} is essential and cannot be disabled")
        if name in enable:
            raise UsageError(f"plugin {name!r} is both enabled and disabled")

    pm = SceneconvPluginManager()
    for name in disable:
        pm.set_blocked(name)
    for ep in eps:
        source, version = _source(ep)
        if name_blocked := ep.name in disable:
            pm.infos[ep.name] = PluginInfo(ep.name, source, version, enabled=False,
                                           reason="disabled")
            continue
        del name_blocked
        try:
            module = ep.load()
        except Exception as exc:  # a broken third-party plugin must not look like our bug
            raise PluginError(f"plugin {ep.name!r} ({source}) failed to load: {exc}") from exc
        if getattr(module, "SCENECONV_OPT_IN", False) and ep.name not in enable:
            pm.infos[ep.name] = PluginInfo(ep.name, source, version, enabled=False,
                                           opt_in=True, reason="opt-in (use --enable)")
            continue
        pm.add_plugin(module, ep.name, source, version)
    for name, plugin in plugins:
        if name in disable:
            continue
        pm.add_plugin(plugin, name, "in-process", "")
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(str(exc)) from exc
    return pm
