"""ctx.unconvertible: a keyword a plugin read but Maya cannot hold is its own category in the
report, the --json document (validated against the shipped schema) and the summary, with
its code and reason, apart from what no plugin read."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from types import SimpleNamespace

import pytest

from sceneconv.cli import main
from sceneconv.core.convert import convert_file
from sceneconv.core.manager import make_plugin_manager
from sceneconv.plugin import hookimpl

CUSTOM = Path(__file__).parent / "data" / "api" / "custom_list.ase"


def _probe() -> SimpleNamespace:
    @hookimpl
    def sceneconv_register_handlers(register):  # type: ignore[no-untyped-def]
        register("SCENE", _scene, consumes=("SCENE_FILENAME",))

    def _scene(block, ctx):  # type: ignore[no-untyped-def]
        child = block.child("SCENE_FILENAME")
        ctx.unconvertible(child, "Maya keeps no source file name", code="probe.file-name")
        ctx.unconvertible(child, "a second report counts, the first reason stays",
                          code="probe.file-name", within="DEEPER")

    return SimpleNamespace(sceneconv_register_handlers=sceneconv_register_handlers)


def test_unconvertible_is_reported_apart_from_unhandled_with_code_and_reason(tmp_path):
    pm = make_plugin_manager(plugins=[("probe", _probe())])
    report = convert_file(CUSTOM, tmp_path / "out.ma", pm)
    assert report.ok
    line = next(i for i, t in enumerate(CUSTOM.read_text().splitlines(), 1)
                if "*SCENE_FILENAME" in t)
    lost = report.unconvertible
    assert set(lost) == {"SCENE/SCENE_FILENAME", "SCENE/DEEPER/SCENE_FILENAME"}
    entry = lost["SCENE/SCENE_FILENAME"]
    assert (entry.count, entry.first_line, entry.code) == (1, line, "probe.file-name")
    assert entry.reason == "Maya keeps no source file name"
    assert not any(p.endswith("SCENE_FILENAME") for p in report.unhandled)  # read: not unhandled
    assert not report.problems  # not a problem either
    doc = report.to_dict()["unconvertible"]
    assert doc[0] == {"path": "SCENE/SCENE_FILENAME", "count": 1, "first": f"{CUSTOM}:{line}",
                      "code": "probe.file-name", "reason": "Maya keeps no source file name"}


def test_strict_does_not_fail_on_unconvertible(tmp_path):
    pm = make_plugin_manager(plugins=[("probe", _probe())])
    report = convert_file(CUSTOM, tmp_path / "out.ma", pm, options={"strict": True})
    assert report.ok and report.unconvertible


def test_the_json_document_and_the_summary_carry_them(tmp_path, capsys, monkeypatch):
    jsonschema = pytest.importorskip("jsonschema")
    # A real file with a keyword the built-ins read but Maya cannot hold.
    src = Path(__file__).parent / "data" / "keywords" / "material_keywords.ase"
    assert main(["convert", str(src), "-o", str(tmp_path / "a.ma"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    schema = json.loads((resources.files("sceneconv.batch") / "convert.schema.json").read_text())
    jsonschema.Draft202012Validator(schema).validate(doc)
    codes = {u["code"] for u in doc["files"][0]["unconvertible"]}
    assert "material.soften" in codes
    assert {u["code"] for u in doc["unconvertible"]} == codes
    assert main(["convert", str(src), "-o", str(tmp_path / "b.ma")]) == 0
    err = capsys.readouterr().err
    assert "read but not held by Maya" in err and "material.soften" in err
