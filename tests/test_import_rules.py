"""Import rules of ``src/sceneconv``, read with ``ast`` rather than by running anything, so a
rule holds for every path a run may take: every ``import`` statement counts, those inside
functions included.

1. A built-in plugin imports no sceneconv module but ``sceneconv.plugin`` and the modules of
   its own package (``plugins/animation/*`` may import each other): what a third-party
   plugin has, the built-ins have, and no plugin leans on another's helpers.
2. The import graph of ``sceneconv`` has no circle. Imports under ``if TYPE_CHECKING:`` are
   left out here (and only here): they never run, and a type-only back reference is the
   usual way to break a runtime circle. A package's ``__init__`` that Python runs before a
   submodule is not an edge either; only what a module's own statements import.
3. Nothing in ``sceneconv.core`` imports ``sceneconv.preview``, ``sceneconv.maya``,
   ``sceneconv.batch`` or the CLI modules (``sceneconv.cli*``): the core is what they build on.
   Type-only imports count: a core signature naming a CLI type depends on the CLI too.

``importlib.import_module`` calls (the entry points, ``sceneconv``'s lazy attributes) are not
statements and are not read.

A violation fails, naming the file, the line and the import.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import sceneconv

SRC = Path(sceneconv.__file__).resolve().parent  # src/sceneconv

#: What rule 3 keeps out of the core (a name, and every module under it).
NOT_FOR_CORE = ("sceneconv.preview", "sceneconv.maya", "sceneconv.batch")


@dataclass(frozen=True)
class Import:
    """One imported name: ``importer`` (a module) imports ``target`` (the module it names)."""

    importer: str
    target: str
    file: Path
    line: int
    type_only: bool  # under ``if TYPE_CHECKING:``

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.importer} imports {self.target}"


def modules(root: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package) for every module under ``root`` (a package)."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts.pop()
        found[".".join(parts)] = (path, is_package)
    return found


def _type_only(tree: ast.Module) -> set[int]:
    """ids of the nodes inside ``if TYPE_CHECKING:`` blocks (``typing.TYPE_CHECKING`` too)."""
    ids: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and (
                (isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
                or (isinstance(node.test, ast.Attribute) and node.test.attr == "TYPE_CHECKING")):
            ids.update(id(inner) for stmt in node.body for inner in ast.walk(stmt))
    return ids


def imports(root: Path = SRC) -> list[Import]:
    """Every import of a sceneconv module by a module under ``root``, in file order.

    ``from a.b import c`` names the module ``a.b.c`` when there is one, else ``a.b``;
    relative imports are resolved against the importing module's package.
    """
    known = modules(root)
    found = []
    for name, (path, is_package) in known.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        type_only = _type_only(tree)
        package = name if is_package else name.rpartition(".")[0]
        shown = path.relative_to(root.parent.parent) if root.parent.name == "src" else path
        for node in ast.walk(tree):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                targets = [f"{module}.{alias.name}" if f"{module}.{alias.name}" in known
                           else module for alias in node.names]
            for target in dict.fromkeys(targets):  # one entry per module a statement names
                if target.split(".")[0] == root.name:
                    found.append(Import(name, target, shown, node.lineno,
                                        id(node) in type_only))
    return sorted(found, key=lambda i: (str(i.file), i.line, i.target))


def _under(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def plugin_violations(found: Iterable[Import], api: str = "sceneconv.plugin",
                      plugins: str = "sceneconv.plugins") -> list[Import]:
    """Rule 1: imports by a built-in plugin of anything but ``api`` and its own package."""
    bad = []
    depth = plugins.count(".") + 2  # sceneconv.plugins.<plugin>
    for imp in found:
        if not _under(imp.importer, plugins):
            continue
        parts = imp.importer.split(".")
        own = ".".join(parts[:depth]) if len(parts) >= depth else None
        if imp.target != api and not (own and _under(imp.target, own)):
            bad.append(imp)
    return bad


def circles(found: Iterable[Import]) -> list[tuple[frozenset[str], list[Import]]]:
    """Rule 2: each set of modules that import each other in a circle (runtime imports
    only), with the imports of one shortest circle through them."""
    edges: dict[str, dict[str, Import]] = defaultdict(dict)
    for imp in found:
        if not imp.type_only:
            edges[imp.importer].setdefault(imp.target, imp)
    out = []
    for component in _strongly_connected(edges):
        start = min(component)
        if len(component) == 1 and start not in edges[start]:
            continue
        out.append((frozenset(component), _cycle_through(start, component, edges)))
    return out


def _strongly_connected(edges: dict[str, dict[str, Import]]) -> list[set[str]]:
    """Tarjan's algorithm, iterative (no recursion limit to hit)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(sorted(edges[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, successors = work[-1]
            for nxt in successors:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(edges.get(nxt, {})))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = set()
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.add(member)
                        if member == node:
                            break
                    found.append(component)
    return found


def _cycle_through(start: str, component: set[str],
                   edges: dict[str, dict[str, Import]]) -> list[Import]:
    """A shortest circle from ``start`` back to itself inside ``component`` (breadth first)."""
    came: dict[str, Import] = {}
    queue = [start]
    for node in queue:
        for nxt, imp in sorted(edges[node].items()):
            if nxt not in component:
                continue
            if nxt == start:
                path = [imp]
                while path[0].importer != start:
                    path.insert(0, came[path[0].importer])
                return path
            if nxt not in came:
                came[nxt] = imp
                queue.append(nxt)
    raise AssertionError(f"no circle through {start}")  # a component always has one


def core_violations(found: Iterable[Import], core: str = "sceneconv.core",
                    cli: str = "sceneconv.cli",
                    kept_out: tuple[str, ...] = NOT_FOR_CORE) -> list[Import]:
    """Rule 3: imports by the core of the layers built on it."""
    return [imp for imp in found if _under(imp.importer, core) and (
        imp.target.startswith(cli) or any(_under(imp.target, name) for name in kept_out))]


def _listing(items: Iterable[object]) -> str:
    return "\n  " + "\n  ".join(str(i) for i in items)


# -- the rules on sceneconv itself ----------------------------------------------------------

def test_the_reader_sees_function_level_and_relative_imports():
    """The rules below are only as good as what :func:`imports` finds."""
    found = {(i.importer, i.target) for i in imports()}
    assert ("sceneconv.batch.steps", "sceneconv.maya.check") in found  # inside a function
    assert ("sceneconv.plugins.animation",
            "sceneconv.plugins.animation.controllers") in found  # ``from . import``
    assert ("sceneconv.plugins.light", "sceneconv.plugin") in found


def test_built_in_plugins_import_only_the_plugin_api_and_their_own_package():
    bad = plugin_violations(imports())
    assert not bad, ("a built-in plugin may import only sceneconv.plugin and modules of its"
                     f" own package:{_listing(bad)}")


def test_the_import_graph_has_no_circle():
    found = circles(imports())
    assert not found, "import circles:" + "".join(
        f"\n{', '.join(sorted(members))} import each other, e.g.{_listing(circle)}"
        for members, circle in found)


def test_the_core_imports_no_preview_maya_batch_or_cli():
    bad = core_violations(imports())
    assert not bad, f"sceneconv.core imports a layer built on it:{_listing(bad)}"


# -- the rules catch what they are for: a planted package -----------------------------------

def _plant(tmp_path: Path, files: dict[str, str]) -> list[Import]:
    root = tmp_path / "src" / "sceneconv"
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return imports(root)


def test_each_rule_names_the_file_line_and_import(tmp_path):
    found = _plant(tmp_path, {
        "__init__.py": "",
        "plugin.py": "",
        "cli.py": "from sceneconv.core import convert\n",
        "preview/__init__.py": "",
        "core/__init__.py": "",
        "core/convert.py": ("from typing import TYPE_CHECKING\n"
                            "if TYPE_CHECKING:\n    from sceneconv.cli import Args\n"
                            "def run():\n    from sceneconv import preview\n"),
        "plugins/__init__.py": "",
        "plugins/light.py": "from sceneconv.plugin import hookimpl\nimport sceneconv.core.convert\n",
        "plugins/animation/__init__.py": "from . import curves\nfrom ..light import x\n",
        "plugins/animation/curves.py": "from sceneconv.plugin import Block\n",
        "a.py": "def f():\n    import sceneconv.b\n",
        "b.py": "from sceneconv import a\n",
    })
    assert [str(i) for i in plugin_violations(found)] == [
        "src/sceneconv/plugins/animation/__init__.py:2: sceneconv.plugins.animation imports"
        " sceneconv.plugins.light",
        "src/sceneconv/plugins/light.py:2: sceneconv.plugins.light imports sceneconv.core.convert",
    ]
    assert [[str(i) for i in c] for _, c in circles(found)] == [
        ["src/sceneconv/a.py:2: sceneconv.a imports sceneconv.b",
         "src/sceneconv/b.py:1: sceneconv.b imports sceneconv.a"],
    ]  # core.convert -> cli is type-only: no circle with cli -> core.convert
    assert [str(i) for i in core_violations(found)] == [
        "src/sceneconv/core/convert.py:3: sceneconv.core.convert imports sceneconv.cli",
        "src/sceneconv/core/convert.py:5: sceneconv.core.convert imports sceneconv.preview",
    ]
