"""Building the plugin manager: entry points, ``-p``, ``--plugins-dir``, ``--disable``,
``--enable``.

Installed plugins, built-in or not, come from the ``sceneconv`` entry-point group
(``importlib.metadata``). A plugin can also be loaded without packaging it: by module name
(``-p MODULE``, named after the module's dotted name) or from a folder (``--plugins-dir
DIR``: every ``*.py`` file directly in it whose name does not start with ``_``, named after
the file's stem). Blocked plugins are never imported. A plugin module that sets
``SCENECONV_OPT_IN = True`` is imported but only registered when ``--enable``-d. Unknown
names, missing modules or folders, name clashes and a plugin file loaded twice (installed
and given again with ``-p`` or ``--plugins-dir``) are usage errors: pluggy would silently
ignore, replace or run twice what they name.
"""

from __future__ import annotations

import importlib
import importlib.metadata as md
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from importlib.util import module_from_spec, spec_from_file_location
from pathlib import Path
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
    """One plugin as ``sceneconv plugins`` lists it."""

    name: str
    source: str  # "built-in", the distribution's name, "-p" or "--plugins-dir DIR"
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
    """The group's entry points, one per name - the first distribution found on the path
    wins, as Python's own import would - sorted by name."""
    seen: dict[str, md.EntryPoint] = {}
    for ep in md.entry_points(group=GROUP):
        seen.setdefault(ep.name, ep)
    return sorted(seen.values(), key=lambda e: e.name)


def _sources(eps: Iterable[md.EntryPoint]) -> dict[str, tuple[str, str]]:
    """(source, version) of each entry point's distribution, by entry-point name: the
    distribution's metadata Name ("built-in" for sceneconv itself) and Version. Each
    distribution's metadata is read once (the built-ins are a dozen entry points of one)."""
    by_dist: dict[int, tuple[str, str]] = {}
    found: dict[str, tuple[str, str]] = {}
    for ep in eps:
        dist = ep.dist
        if dist is None:
            found[ep.name] = ("unknown", "")
            continue
        if id(dist) not in by_dist:  # (eps holds each dist: its id stays its own)
            meta = dist.metadata
            name = meta["Name"] or "unknown"
            by_dist[id(dist)] = ("built-in" if name == "sceneconv" else name,
                                 meta["Version"] or "")
        found[ep.name] = by_dist[id(dist)]
    return found


def available_plugin_names() -> list[str]:
    return [ep.name for ep in _entry_points()]


NOT_INSTALLED = (
    "sceneconv's built-in plugins are not registered (the 'sceneconv' entry-point group has "
    "no {missing}), so nothing would be converted: sceneconv is running from a source checkout "
    "that was never installed. Install it: 'python3 -m pip install -e .' from the checkout, "
    "or 'pip install sceneconv'")


@dataclass(slots=True)
class _LocalPlugin:
    """A plugin loaded without packaging: ``-p MODULE`` or a file of ``--plugins-dir DIR``."""

    name: str
    source: str  # "-p" or "--plugins-dir DIR"
    module: str = ""  # the dotted module name (-p)
    path: Path | None = None  # the file (--plugins-dir)

    def describe(self) -> str:
        return f"-p {self.module}" if self.path is None else f"{self.path} ({self.source})"


def _local_plugins(modules: Sequence[str], plugins_dirs: Sequence[str | Path]) -> list[_LocalPlugin]:
    """What ``-p`` and ``--plugins-dir`` name, without importing anything."""
    found: list[_LocalPlugin] = []
    for module in modules:
        if not re.fullmatch(r"[^\W\d]\w*(\.[^\W\d]\w*)*", module):
            raise UsageError(f"-p {module}: not a dotted module name (for a file use "
                             "--plugins-dir with its folder)")
        if all(p.module != module for p in found):
            found.append(_LocalPlugin(module, "-p", module=module))
    seen_dirs: set[Path] = set()
    for folder in plugins_dirs:
        d = Path(folder)
        if not d.is_dir():
            what = "not a folder" if d.exists() else "no such folder"
            raise UsageError(f"--plugins-dir {folder}: {what}")
        if d.resolve() in seen_dirs:
            continue
        seen_dirs.add(d.resolve())
        for f in sorted(d.glob("*.py")):
            if f.is_file() and not f.name.startswith("_"):
                found.append(_LocalPlugin(f.stem, f"--plugins-dir {folder}", path=f))
    return found


def _import_local(plugin: _LocalPlugin) -> ModuleType:
    if plugin.path is None:
        try:
            return importlib.import_module(plugin.module)
        except ModuleNotFoundError as exc:
            missing = exc.name or ""
            if plugin.module == missing or plugin.module.startswith(missing + "."):
                raise UsageError(f"-p {plugin.module}: no module named {missing!r} on the "
                                 "Python path (set PYTHONPATH, or use --plugins-dir)") from exc
            raise PluginError(f"plugin {plugin.name!r} (-p {plugin.module}) failed to import: "
                              f"{type(exc).__name__}: {exc}") from exc
        except (Exception, SystemExit) as exc:
            raise PluginError(f"plugin {plugin.name!r} (-p {plugin.module}) failed to import: "
                              f"{type(exc).__name__}: {exc}") from exc
    # A module name unique per folder: two folders' plugin.py never replace each other.
    import hashlib  # (only --plugins-dir needs it: it loads OpenSSL, ~4 ms a run)

    folder = str(plugin.path.resolve().parent)
    digest = hashlib.sha1(folder.encode()).hexdigest()[:12]
    stem = re.sub(r"\W", "_", plugin.path.stem)
    modname = f"_sceneconv_plugins_dir_{digest}_{stem}"
    spec = spec_from_file_location(modname, plugin.path)
    if spec is None or spec.loader is None:
        raise PluginError(f"plugin {plugin.name!r}: cannot load {plugin.path}")
    module = module_from_spec(spec)
    sys.modules[modname] = module
    try:
        spec.loader.exec_module(module)
    except (Exception, SystemExit) as exc:
        sys.modules.pop(modname, None)
        raise PluginError(f"plugin {plugin.name!r} ({plugin.source}) failed to load "
                          f"{plugin.path}: {type(exc).__name__}: {exc}") from exc
    return module


def _file_of(plugin: Any) -> Path | None:
    """A plugin module's file. (Only modules: one file may well define several plugin
    objects - classes, instances - each its own plugin.)"""
    where = getattr(plugin, "__file__", None) if isinstance(plugin, ModuleType) else None
    return Path(where).resolve() if where else None


class _Loaded:
    """The plugin modules registered so far, by file: the same file given twice (installed, and
    again with ``-p`` or ``--plugins-dir``) would run every hook twice - every line of
    the output written twice - so the second time is a usage error naming both."""

    def __init__(self, pm: SceneconvPluginManager) -> None:
        self.pm = pm
        self.files: dict[Path, str] = {}

    def check(self, what: str, file: Path | None) -> None:
        if file is not None and file in self.files:
            raise UsageError(f"{what} is {file}, the file of {self.files[file]}, already "
                             "loaded: a plugin is loaded once, so give it one way only")

    def register(self, plugin: Any, name: str, source: str, version: str,
                 what: str) -> None:
        file = _file_of(plugin)
        self.check(what, file)
        other = self.pm.get_name(plugin)
        if other is not None:  # (the same module object, even one without a file)
            raise UsageError(f"{what} is the same module as plugin {other!r}, already loaded")
        try:
            self.pm.add_plugin(plugin, name, source, version)
        except pluggy.PluginValidationError as exc:
            raise PluginError(f"plugin {name!r} ({source}): {exc}") from exc
        if file is not None:
            self.files[file] = what


def make_plugin_manager(
    disable: Iterable[str] = (),
    enable: Iterable[str] = (),
    plugins: Sequence[tuple[str, ModuleType | object]] = (),
    autoload: bool = True,
    modules: Sequence[str] = (),
    plugins_dirs: Sequence[str | Path] = (),
) -> SceneconvPluginManager:
    """Build the manager for one run.

    :param disable: plugin names to block before anything is imported.
    :param enable: opt-in plugin names to turn on.
    :param plugins: extra ``(name, plugin object)`` pairs (tests, embedding applications).
    :param autoload: load the entry-point group (turn off for fully controlled tests). With
        it on, the group must hold the built-in essential plugins, else sceneconv is not
        installed and :class:`UsageError` says how to install it.
    :param modules: dotted module names to import and register (``-p``), each named after
        its dotted name.
    :param plugins_dirs: folders whose ``*.py`` files (not starting with ``_``) are loaded
        and registered (``--plugins-dir``), each named after its file's stem.
    :raises UsageError: an unknown, clashing or essential name, a missing module or folder.
    :raises PluginError: a plugin that fails to import or has a bad hook.
    """
    disable, enable = list(disable), list(enable)
    eps = _entry_points() if autoload else []
    if autoload:
        missing = [n for n in ESSENTIAL if n not in {ep.name for ep in eps}]
        if missing:
            raise UsageError(NOT_INSTALLED.format(missing=" or ".join(map(repr, missing))))
    local = _local_plugins(modules, plugins_dirs)
    sources = _sources(eps)
    owners: dict[str, str] = {}
    for ep in eps:
        owners[ep.name] = f"the installed plugin {ep.name!r} ({sources[ep.name][0]})"
    for name, _ in plugins:
        owners.setdefault(name, f"the in-process plugin {name!r}")
    for lp in local:
        if lp.name in owners:
            raise UsageError(f"plugin name {lp.name!r} of {lp.describe()} clashes with "
                             f"{owners[lp.name]}; rename one of them")
        owners[lp.name] = lp.describe()
    known = set(owners)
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
    loaded = _Loaded(pm)
    for name in disable:
        pm.set_blocked(name)
    for ep in eps:
        source, version = sources[ep.name]
        if ep.name in disable:
            pm.infos[ep.name] = PluginInfo(ep.name, source, version, enabled=False,
                                           reason="disabled")
            continue
        try:
            module = ep.load()
        except Exception as exc:  # a broken third-party plugin must not look like our bug
            raise PluginError(f"plugin {ep.name!r} ({source}) failed to load: {exc}") from exc
        if getattr(module, "SCENECONV_OPT_IN", False) and ep.name not in enable:
            pm.infos[ep.name] = PluginInfo(ep.name, source, version, enabled=False,
                                           opt_in=True, reason="opt-in (use --enable)")
            continue
        loaded.register(module, ep.name, source, version, owners[ep.name])
    for lp in local:
        if lp.name in disable:  # never imported
            pm.infos[lp.name] = PluginInfo(lp.name, lp.source, "", enabled=False,
                                           reason="disabled")
            continue
        what = f"plugin {lp.name!r} ({lp.source})"
        if lp.path is not None:  # (before running the file a second time)
            loaded.check(what, lp.path.resolve())
        module = _import_local(lp)
        version = str(getattr(module, "__version__", "") or "")
        if getattr(module, "SCENECONV_OPT_IN", False) and lp.name not in enable:
            pm.infos[lp.name] = PluginInfo(lp.name, lp.source, version, enabled=False,
                                           opt_in=True, reason="opt-in (use --enable)")
            continue
        loaded.register(module, lp.name, lp.source, version, what)
    for name, plugin in plugins:
        if name in disable:
            continue
        pm.add_plugin(plugin, name, "in-process", "")
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(str(exc)) from exc
    return pm
