"""Building the plugin manager: entry points, ``-p``, ``--plugins-dir``, ``--disable``,
``--enable``.

Installed plugins, built-in or not, come from the ``sceneconv`` entry-point group. A plugin
can also be loaded without packaging it: by module name (``-p MODULE``, named after the
module's dotted name) or from a folder (``--plugins-dir DIR``: every ``*.py`` file directly
in it whose name does not start with ``_``, named after the file's stem). Blocked plugins
are never imported. A plugin module that sets ``SCENECONV_OPT_IN = True`` is imported but
only registered when ``--enable``-d. Unknown names, missing modules or folders and name
clashes are usage errors (pluggy would silently ignore or replace them).

The entry points are found by :func:`_scan_entry_points`, which reads what
``importlib.metadata`` reads, the same way, without importing it (about 15 ms with the
``email`` package it needs) and without parsing every installed distribution's
``entry_points.txt``; anything it does not handle exactly as ``importlib.metadata``
does sends the whole search there.
"""

from __future__ import annotations

import importlib
import os
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import FunctionType, ModuleType
from typing import TYPE_CHECKING, Any

import pluggy

from sceneconv.core import hookspecs
from sceneconv.core.dispatch import HandlerRegistry
from sceneconv.core.errors import PluginError, UsageError

if TYPE_CHECKING:
    import importlib.metadata as md

GROUP = "sceneconv"
#: Plugins the others build on; they cannot be disabled.
ESSENTIAL = ("scene", "hierarchy")
#: The attribute ``hookimpl`` marks a function with (SceneconvPluginManager.parse_hookimpl_opts).
_IMPL = GROUP + "_impl"
_ABSENT = object()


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

    def parse_hookimpl_opts(self, plugin: Any, name: str) -> Any:
        """pluggy's answer, with a shortcut for what is certainly no hook implementation.

        ``register`` asks this of every name in the plugin's ``dir()``: a plugin module's
        imports and helpers, hundreds of names for the built-ins, each looked up through
        ``inspect.getattr_static`` (about 5 ms of a small file's conversion). A module's
        own value pluggy cannot take is skipped here: one whose type binds nothing (no
        ``__get__``: a module, a class, a number, a builtin - every pluggy version sees
        no routine there, or none that can carry a marker), and a plain function without
        the ``sceneconv_impl`` marker (a function's attributes live in its ``__dict__``).
        Anything else, and every plugin that is not a plain module, goes to pluggy.
        """
        if type(plugin) is ModuleType:
            value = plugin.__dict__.get(name, _ABSENT)
            if value is not _ABSENT and (
                    not hasattr(type(value), "__get__")
                    or (type(value) is FunctionType and _IMPL not in value.__dict__)):
                return None
        return super().parse_hookimpl_opts(plugin, name)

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


class _Unusual(Exception):
    """Something :func:`_scan_entry_points` does not read exactly as importlib.metadata
    does: the search goes there instead."""


def _read_text(path: str, filename: str) -> str | None:
    """``PathDistribution(path).read_text(filename)``: the file's text, or None when
    there is no such file."""
    try:
        with open(os.path.join(path, filename) if filename else path, encoding="utf-8") as f:
            return f.read()
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError):
        return None
    except (OSError, ValueError) as exc:  # (importlib.metadata raises these: let it)
        raise _Unusual from exc


def _normalize(name: str) -> str:
    """``importlib.metadata.Prepared.normalize``: PEP 503, with underscores."""
    return re.sub(r"[-_.]+", "-", name).lower().replace("-", "_")


# importlib.metadata.EntryPoint.pattern
_EP_VALUE = re.compile(r"(?P<module>[\w.]+)\s*(:\s*(?P<attr>[\w.]+)\s*)?((?P<extras>\[.*\])\s*)?$")
# email's header line (compat32 feedparser headerRE), less the "From " and continuation cases
_HEADER = re.compile(r"[\041-\071\073-\176]*:")


class _EntryPoint:
    """An entry point of the group, as :func:`_scan_entry_points` finds it: what sceneconv
    uses of an ``importlib.metadata.EntryPoint`` (``name``, ``value``, ``group``,
    ``load()``, ``dist``), and its distribution's folder."""

    __slots__ = ("name", "value", "group", "path")

    def __init__(self, name: str, value: str, group: str, path: str) -> None:
        self.name, self.value, self.group, self.path = name, value, group, path

    def __repr__(self) -> str:
        return f"EntryPoint(name={self.name!r}, value={self.value!r}, group={self.group!r})"

    def load(self) -> Any:
        """``EntryPoint.load()``: import the module, follow the attribute path."""
        match = _EP_VALUE.match(self.value)
        if match is None:  # whatever importlib.metadata makes of it
            import importlib.metadata as md

            return md.EntryPoint(self.name, self.value, self.group).load()
        module = importlib.import_module(match.group("module"))
        for attr in filter(None, (match.group("attr") or "").split(".")):
            module = getattr(module, attr)
        return module

    @property
    def dist(self) -> md.Distribution:
        import importlib.metadata as md

        return md.PathDistribution(Path(self.path))

    def source(self) -> tuple[str, str]:
        """(metadata Name, Version) of the distribution, as ``dist.metadata`` reads them."""
        text = (_read_text(self.path, "METADATA") or _read_text(self.path, "PKG-INFO")
                or _read_text(self.path, ""))
        if not text:
            raise _Unusual
        found: dict[str, str] = {}
        last = ""
        for line in text.split("\n"):
            if not line:
                break  # the end of the headers
            if "\r" in line:
                raise _Unusual  # (email ends lines there too)
            if line[0] in " \t":  # a header's continuation
                if last in ("name", "version"):
                    raise _Unusual
                continue
            if line.startswith("From ") or not _HEADER.match(line):
                raise _Unusual  # (email reads these otherwise)
            key, value = line.split(":", 1)
            if not key:
                raise _Unusual  # (email skips the line, a defect)
            last = key.lower()
            found.setdefault(last, value.lstrip(" \t"))
        if "name" not in found or "version" not in found:
            raise _Unusual  # (importlib.metadata warns)
        return found["name"] or "unknown", found["version"]


def _scan_entry_points() -> list[_EntryPoint]:
    """``importlib.metadata.entry_points(group=GROUP)``, found the way it finds them.

    The distributions are the ``*.dist-info`` and ``*.egg-info`` entries of each folder
    on ``sys.path``, in order, grouped by normalized name within a folder; a name seen
    before hides a later distribution of that name. Only the ``entry_points.txt`` that
    mention the group are parsed. :class:`_Unusual` for what this does not handle: a
    finder of distributions other than the standard one, a zip file or an ``.egg``
    folder on the path, a name the folder's name does not give.
    """
    import importlib.machinery

    for finder in sys.meta_path:
        if (getattr(finder, "find_distributions", None) is not None
                and finder is not importlib.machinery.PathFinder):
            raise _Unusual
    seen: set[str] = set()
    found: list[_EntryPoint] = []
    for root in sys.path:
        if not isinstance(root, str) or os.path.basename(root).lower().endswith(".egg"):
            raise _Unusual
        try:
            children = os.listdir(root or ".")
        except OSError as exc:
            if os.path.exists(root):  # (a zip file: importlib.metadata reads it)
                raise _Unusual from exc
            continue
        infos: dict[str, list[str]] = {}
        for child in children:
            low = child.lower()
            if low.endswith((".dist-info", ".egg-info")):
                infos.setdefault(_normalize(low.rpartition(".")[0].partition("-")[0]),
                                 []).append(child)
        for group in infos.values():
            for child in group:
                stem, ext = os.path.splitext(child)
                key = _normalize(stem.partition("-")[0])
                if ext not in (".dist-info", ".egg-info") or not key:
                    raise _Unusual  # (the name would come from the metadata)
                if key in seen:
                    continue
                seen.add(key)
                path = os.path.join(root, child)
                text = _read_text(path, "entry_points.txt")
                if text and GROUP in text:  # (a section [sceneconv] holds the name)
                    found.extend(_group_of(text, path))
    return found


def _group_of(text: str, path: str) -> list[_EntryPoint]:
    """The group's entry points in an ``entry_points.txt`` (importlib.metadata's
    ``Sectioned`` parse: stripped lines, ``#`` comments, ``[section]``, ``name = value``)."""
    section = None
    found = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("[") and line.endswith("]"):
            section = line.strip("[]")
            continue
        if section is None:
            continue
        if "=" not in line:
            raise _Unusual  # (importlib.metadata raises)
        name, value = (part.strip() for part in line.split("=", 1))
        if section == GROUP:
            found.append(_EntryPoint(name, value, section, path))
    return found


def _entry_points() -> list[Any]:
    """The group's entry points (``importlib.metadata.EntryPoint`` or the same found by
    :func:`_scan_entry_points`), one per name - the first found wins - sorted by name."""
    try:
        eps: Iterable[Any] = _scan_entry_points()
    except _Unusual:
        import importlib.metadata as md

        eps = md.entry_points(group=GROUP)
    seen: dict[str, Any] = {}
    for ep in eps:
        seen.setdefault(ep.name, ep)  # first distribution wins on a name clash
    return sorted(seen.values(), key=lambda e: e.name)


def _source(ep: Any, _cache: dict[Any, tuple[Any, tuple[str, str]]] | None = None
            ) -> tuple[str, str]:
    """(source, version) of the distribution ``ep`` comes from. ``_cache`` (one call's,
    keyed by the distribution) reads each distribution's metadata once, not once per
    entry point: the built-ins are ten entry points of one distribution."""
    if isinstance(ep, _EntryPoint):
        key: Any = ep.path
        if _cache is not None and key in _cache:
            return _cache[key][1]
        try:
            name, version = ep.source()
        except _Unusual:
            name, version = _dist_source(ep.dist)
    else:
        dist = getattr(ep, "dist", None)
        if dist is None:
            return "unknown", ""
        key = id(dist)
        if _cache is not None and key in _cache:
            return _cache[key][1]
        name, version = _dist_source(dist)
    found = ("built-in" if name == "sceneconv" else name), version or ""
    if _cache is not None:
        _cache[key] = (ep, found)  # (ep keeps its distribution, so its id, alive)
    return found


def _dist_source(dist: Any) -> tuple[str, str]:
    """(metadata Name or "unknown", version) of an importlib.metadata distribution."""
    import importlib.metadata as md

    meta = dist.metadata
    name = meta["Name"] or "unknown"
    # (Distribution.version is metadata['Version']; the metadata is parsed once here.)
    version = meta["Version"] if type(dist).version is md.Distribution.version else dist.version
    return name, version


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
    import hashlib  # (only --plugins-dir needs these)
    from importlib.util import module_from_spec, spec_from_file_location

    # A module name unique per folder: two folders' plugin.py never replace each other.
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


def _register(pm: SceneconvPluginManager, plugin: Any, name: str, source: str,
              version: str) -> None:
    other = pm.get_name(plugin)
    if other is not None:
        raise UsageError(f"plugin {name!r} ({source}) is the same module as plugin {other!r}, "
                         "already loaded")
    try:
        pm.add_plugin(plugin, name, source, version)
    except pluggy.PluginValidationError as exc:
        raise PluginError(f"plugin {name!r} ({source}): {exc}") from exc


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
    dists: dict[Any, tuple[Any, tuple[str, str]]] = {}
    owners: dict[str, str] = {}
    for ep in eps:
        owners[ep.name] = f"the installed plugin {ep.name!r} ({_source(ep, dists)[0]})"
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
    for name in disable:
        pm.set_blocked(name)
    for ep in eps:
        source, version = _source(ep, dists)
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
        _register(pm, module, ep.name, source, version)
    for lp in local:
        if lp.name in disable:  # never imported
            pm.infos[lp.name] = PluginInfo(lp.name, lp.source, "", enabled=False,
                                           reason="disabled")
            continue
        module = _import_local(lp)
        version = str(getattr(module, "__version__", "") or "")
        if getattr(module, "SCENECONV_OPT_IN", False) and lp.name not in enable:
            pm.infos[lp.name] = PluginInfo(lp.name, lp.source, version, enabled=False,
                                           opt_in=True, reason="opt-in (use --enable)")
            continue
        _register(pm, module, lp.name, lp.source, version)
    for name, plugin in plugins:
        if name in disable:
            continue
        pm.add_plugin(plugin, name, "in-process", "")
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(str(exc)) from exc
    return pm
