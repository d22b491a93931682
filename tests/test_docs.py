"""The docs name every hook and argument, every CLI option, and show the tested example."""

from __future__ import annotations

import dataclasses
import inspect
import re
from pathlib import Path

import sceneconv.plugin as api
from sceneconv.cli import _build_parser
from sceneconv.core import hookspecs

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _hookspecs():
    return [(name, fn) for name, fn in vars(hookspecs).items()
            if name.startswith("sceneconv_") and callable(fn)]


def test_every_hook_and_argument_is_documented():
    text = (DOCS / "hooks.md").read_text()
    specs = _hookspecs()
    assert len(specs) == 4
    for name, fn in specs:
        args = list(inspect.signature(fn).parameters)
        assert f"## `{name}({', '.join(args)})`" in text, name
        for arg in args:
            assert re.search(rf"^- `{arg}` —", text, re.M), f"{name}: argument {arg}"


def _public(cls: type) -> list[str]:
    names = [n for n in dir(cls) if not n.startswith("_")]
    if dataclasses.is_dataclass(cls):
        names += [f.name for f in dataclasses.fields(cls)]
    else:  # instance attributes set in __init__
        src = inspect.getsource(cls.__init__)  # type: ignore[misc]
        names += re.findall(r"self\.([a-z][a-z_]*)\s*(?::[^=]*)?=", src)
    return sorted(set(n for n in names if not n.startswith("_")))


def test_every_public_name_of_the_plugin_api_is_documented():
    """Every name ``sceneconv.plugin`` exports, and every public method and attribute of
    the objects a plugin is handed, appears in docs/hooks.md."""
    text = (DOCS / "hooks.md").read_text()
    missing = [n for n in api.__all__ if f"`{n}" not in text]
    for cls in (api.Block, api.ConvertContext, api.HandlerRegistry, api.MaWriter,
                api.NodeBlock, api.Options, api.Node, api.Scene, api.Mesh):
        missing += [f"{cls.__name__}.{n}" for n in _public(cls)
                    if not re.search(rf"`(?:[a-z]+\.)?{n}\b", text)]
    assert not missing, missing


def test_no_built_in_plugin_imports_core_internals():
    """Built-in plugins import only ``sceneconv.plugin`` (and each other's private helper
    modules), exactly what a third-party plugin has."""
    import ast

    plugins = Path(api.__file__).parent / "plugins"
    offenders = []
    for path in sorted(plugins.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for name in names:
                if name.startswith("sceneconv") and not (
                        name == "sceneconv.plugin" or name.startswith("sceneconv.plugins")):
                    offenders.append(f"{path.name}: {name}")
    assert not offenders, offenders


def test_every_cli_option_is_documented():
    text = (DOCS / "cli.md").read_text()
    parser = _build_parser(None)
    sub = next(a for a in parser._actions if a.dest == "verb")
    for verb, p in sub.choices.items():
        assert f"`sceneconv {verb}" in text, verb
        for action in p._actions:
            for opt in action.option_strings:
                if opt not in ("-h", "--help"):
                    assert f"`{opt}" in text, f"{verb} {opt}"
    for code in (0, 1, 2, 3):
        assert re.search(rf"^\| {code} \|", text, re.M)


def test_writing_plugins_shows_the_tested_example_verbatim():
    page = (DOCS / "writing-plugins.md").read_text()
    example = DOCS / "examples" / "sceneconv-shadows"
    assert (example / "sceneconv_shadows.py").read_text() in page
    assert (example / "pyproject.toml").read_text() in page
    assert len((example / "sceneconv_shadows.py").read_text().splitlines()) <= 30
