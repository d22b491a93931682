"""The --json documents of real runs validate against the JSON Schema shipped in the package."""

from __future__ import annotations

import json
import re
import shutil
from importlib import resources
from pathlib import Path

import pytest

from sceneconv.cli import main

jsonschema = pytest.importorskip("jsonschema")

DATA = Path(__file__).parent / "data"


def _validator():
    schema = json.loads((resources.files("sceneconv.batch") / "convert.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _run(capsys, *argv) -> dict:
    main(["convert", *argv, "--json"])
    return json.loads(capsys.readouterr().out)


def test_converted_unchanged_failed_and_error_documents_validate(tmp_path, capsys):
    src = tmp_path / "in"
    src.mkdir()
    for f in ("golden/group.ase", "materials/channel_gap.ase", "golden/hierarchy_mirror.ase"):
        shutil.copy(DATA / f, src)
    (src / "broken.ase").write_text("not a scene\n")
    out = tmp_path / "out"
    validator = _validator()
    docs = [_run(capsys, str(src), "--out-dir", str(out)),  # converted + failed
            _run(capsys, str(src), "--out-dir", str(out)),  # unchanged + failed
            _run(capsys, str(src), "--out-dir", str(out), "--dry-run", "--force"),
            _run(capsys, str(src), "--out-dir", str(out), "--strict", "--force"),
            _run(capsys, str(src), "--out-dir", str(out), "--force",  # "ignored": true
                 "--ignore", "uv.duplicate-channel"),
            _run(capsys, str(tmp_path / "nothing")),        # error document
            _run(capsys, str(src), "-j", "0"),
            # textures found and not, copied into a Maya project ("textures", "project")
            _run(capsys, str(DATA / "materials" / "face_materials.ase"), "--out-dir",
                 str(tmp_path / "project"), "--maya-project", "--texture-path",
                 str(DATA / "materials")),
            _run(capsys, str(src), "--out-dir", str(tmp_path / "project"), "--maya-project",
                 "--dry-run")]
    for doc in docs:
        errors = sorted(validator.iter_errors(doc), key=str)
        assert not errors, [e.message for e in errors]
    statuses = [sorted({f["status"] for f in d.get("files", [])}) for d in docs]
    assert statuses[:4] == [["converted", "failed"], ["failed", "unchanged"], ["planned"],
                            ["converted", "failed"]]
    assert docs[0]["files"][0]["error"]["code"] == "input.not-ase"
    assert any(p.get("ignored") for f in docs[4]["files"] for p in f["problems"])
    assert all(f["output_hash"] for f in docs[1]["files"] if f["status"] == "unchanged")
    textures = docs[7]["files"][0]["textures"]
    assert len(textures) == 6 and {t["rule"] for t in textures} == {"not_found"}
    assert docs[7]["project"]["workspace_status"] == "written"
    assert docs[8]["project"]["workspace_status"] == "kept" and docs[8]["dry_run"]


def test_the_schema_rejects_a_document_that_breaks_it(tmp_path, capsys):
    doc = _run(capsys, str(DATA / "golden" / "group.ase"), "-o", str(tmp_path / "o.ma"))
    assert _validator().is_valid(doc)
    doc["files"][0]["status"] = "done"
    assert not _validator().is_valid(doc)
    doc["files"][0]["status"] = "converted"
    doc["files"][0]["textures"] = [{"path": "a.bmp", "line": 1, "col": 1, "found": None,
                                    "rule": "Not Found", "project_path": None}]
    assert not _validator().is_valid(doc)


def test_every_statistic_is_a_snake_case_key(tmp_path, capsys):
    """JSON keys a pipeline reads (``stats.animated_nodes``) have no spaces: every
    ``report.count(KEY)`` in the source, and the statistics of a real run."""
    import ast

    src = Path(__file__).resolve().parents[1] / "src" / "sceneconv"
    keys = set()
    for f in src.rglob("*.py"):
        for n in ast.walk(ast.parse(f.read_text())):
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute) \
                    and n.func.attr == "count" and n.args \
                    and isinstance(n.args[0], ast.Constant) and isinstance(n.args[0].value, str) \
                    and "report" in ast.unparse(n.func.value):
                keys.add(n.args[0].value)
    assert "animated_nodes" in keys and "nodes" not in keys  # (nodes: set by read_scene)
    assert not [k for k in keys if not re.fullmatch(r"[a-z][a-z0-9_]*", k)]
    sample = src / "samples" / "sample_scene.ase"
    stats = _run(capsys, str(sample), "-o", str(tmp_path / "s.ma"))["files"][0]["stats"]
    assert stats["animated_nodes"] == 2
    assert all(re.fullmatch(r"[a-z][a-z0-9_]*", k) for k in stats)
