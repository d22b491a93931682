"""The docs name every hook and argument, every CLI option, and show the tested example."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

from sceneconv.cli import _build_parser
from sceneconv.core import hookspecs

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _hookspecs():
    return [(name, fn) for name, fn in vars(hookspecs).items()
            if name.startswith("sceneconv_") and callable(fn)]


def test_every_hook_and_argument_is_documented():
    text = (DOCS / "hooks.md").read_text()
    specs = _hookspecs()
    assert len(specs) >= 6
    for name, fn in specs:
        args = list(inspect.signature(fn).parameters)
        assert f"## `{name}({', '.join(args)})`" in text, name
        for arg in args:
            assert re.search(rf"^- `{arg}` —", text, re.M), f"{name}: argument {arg}"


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
