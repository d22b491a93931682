"""The command line: verbs, inputs (files, folders, globs), exit codes, --json on stdout."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.maya import parse_file

GOLDEN = Path(__file__).parent / "data" / "golden"
GOOD = GOLDEN / "group.ase"


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """in/a.ase, in/sub/B.ASE, in/sub/c.Ase, in/notes.txt."""
    root = tmp_path / "in"
    (root / "sub").mkdir(parents=True)
    shutil.copy(GOOD, root / "a.ase")
    shutil.copy(GOLDEN / "hierarchy_mirror.ase", root / "sub" / "B.ASE")
    shutil.copy(GOLDEN / "exporter_variants.ase", root / "sub" / "c.Ase")
    (root / "notes.txt").write_text("not a scene")
    return root


def test_convert_one_file(tmp_path, capsys):
    out = tmp_path / "o.ma"
    assert main(["convert", str(GOOD), "-o", str(out)]) == 0
    assert parse_file(out).node("CrateA").type == "transform"
    captured = capsys.readouterr()
    assert captured.out == "" and "wrote" in captured.err


def test_default_output_is_next_to_the_input(tree):
    assert main(["convert", str(tree / "a.ase"), "-q"]) == 0
    assert (tree / "a.ma").exists()


def test_folder_input_is_recursive_and_case_insensitive(tree, tmp_path):
    out = tmp_path / "out"
    assert main(["convert", str(tree), "--out-dir", str(out), "-q"]) == 0
    written = sorted(str(p.relative_to(out)) for p in out.rglob("*.ma"))
    assert written == ["a.ma", "sub/B.ma", "sub/c.ma"]  # notes.txt ignored, tree mirrored


def test_glob_input(tree, tmp_path):
    out = tmp_path / "out"
    assert main(["convert", str(tree / "sub" / "*"), "--out-dir", str(out), "-q"]) == 0
    assert sorted(p.name for p in out.glob("*.ma")) == ["B.ma", "c.ma"]  # (and .sceneconv/)


def test_json_is_one_document_on_stdout(tree, tmp_path, capsys):
    code = main(["convert", str(tree), "--out-dir", str(tmp_path / "out"), "--json"])
    assert code == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)  # the whole of stdout is one JSON document
    assert doc["schema"] == 2 and doc["command"] == "convert" and doc["ok"] is True
    assert doc["exit_code"] == 0
    assert [Path(f["input"]).name for f in doc["files"]] == ["a.ase", "B.ASE", "c.Ase"]
    assert all(f["ok"] and f["output"].endswith(".ma") for f in doc["files"])
    assert "wrote" in captured.err  # progress goes to stderr


def test_bad_input_in_a_batch_exits_1_and_the_rest_converts(tree, tmp_path, capsys):
    (tree / "swatch.ase").write_bytes(b"ASEF\x00\x01\x00\x00")
    out = tmp_path / "out"
    assert main(["convert", str(tree), "--out-dir", str(out), "--json"]) == 1
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["ok"] is False and doc["exit_code"] == 1
    by_name = {Path(f["input"]).name: f for f in doc["files"]}
    assert by_name["swatch.ase"]["ok"] is False
    assert by_name["swatch.ase"]["error"]["line"] == 1
    assert all(by_name[n]["ok"] for n in ("a.ase", "B.ASE", "c.Ase"))
    assert (out / "a.ma").exists() and not (out / "swatch.ma").exists()
    assert "swatch.ase:1:1:" in captured.err  # path:line:col


def test_skip_existing(tree, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.ma").write_text("keep me")
    assert main(["convert", str(tree / "a.ase"), "--out-dir", str(out), "--skip-existing",
                 "-q"]) == 0
    assert (out / "a.ma").read_text() == "keep me"


def test_up_axis_z_keeps_max_axes(tmp_path):
    out = tmp_path / "z.ma"
    assert main(["convert", str(GOLDEN / "hierarchy_mirror.ase"), "-o", str(out),
                 "--up-axis", "z", "-q"]) == 0
    text = out.read_text()
    assert 'upAxis -ax \\"z\\";' in text or 'upAxis -ax "z"' in text
    assert parse_file(out).node("Hull").get("t") == (5, 0, 0)


def test_strict_turns_repairs_into_failures(tmp_path):
    src = tmp_path / "dangling.ase"
    src.write_text('*3DSMAX_ASCIIEXPORT 200\n*HELPEROBJECT {\n\t*NODE_NAME "a"\n'
                   '\t*NODE_PARENT "missing"\n}\n')
    assert main(["convert", str(src), "-o", str(tmp_path / "a.ma"), "-q"]) == 0
    assert main(["convert", str(src), "-o", str(tmp_path / "b.ma"), "-q", "--strict"]) == 1
    assert not (tmp_path / "b.ma").exists()


@pytest.mark.parametrize("argv", [
    [],                                       # no verb
    ["frobnicate"],                           # unknown verb
    ["convert"],                              # no input
    ["convert", "no/such/file.ase"],          # missing input
    ["convert", "no/such/*.ase"],             # glob matching nothing
    ["convert", str(GOOD), str(GOLDEN / "group.ase"), str(GOLDEN / "hierarchy_mirror.ase"),
     "-o", "x.ma"],                           # -o with several inputs
    ["convert", str(GOOD), "--up-axis", "x"],  # bad choice
    ["convert", str(GOOD), "--disable", "nosuch"],
    ["convert", str(GOOD), "-p", "no_such_sceneconv_plugin_module"],  # -p: no such module
    ["convert", str(GOOD), "--plugins-dir", "no/such/folder"],        # --plugins-dir: no folder
    ["convert", str(GOOD), "--disable"],                              # flag without its value
])
def test_usage_errors_exit_2(argv, capsys):
    assert main(argv) == 2
    assert capsys.readouterr().out == ""


def test_folder_without_ase_files_is_a_usage_error(tmp_path, capsys):
    (tmp_path / "readme.txt").write_text("x")
    assert main(["convert", str(tmp_path)]) == 2
    assert "no .ase files" in capsys.readouterr().err


def test_help_and_version_exit_0(capsys):
    assert main(["--help"]) == 0
    assert main(["--version"]) == 0
    assert "sceneconv" in capsys.readouterr().out


def test_info_json(capsys):
    assert main(["info", str(GOLDEN / "hierarchy_mirror.ase"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["command"] == "info" and doc["schema"] == 2
    nodes = {n["name"]: n for n in doc["nodes"]}
    assert nodes["Fin"]["parent"] == "Hull" and nodes["Fin"]["shape"] == "mesh"
    assert (nodes["Fin"]["vertices"], nodes["Fin"]["faces"]) == (4, 2)
    assert nodes["Hull"]["shape"] == "locator"
    assert doc["scene"]["frame_speed"] == 25 and doc["scene"]["ticks_per_frame"] == 192
    handled = {(h["path"], h["plugin"]) for h in doc["handled"]}
    assert ("GEOMOBJECT/MESH", "geometry") in handled
    assert all({"path", "count", "first"} <= set(u) for u in doc["unhandled"])


def test_info_text(capsys):
    assert main(["info", str(GOLDEN / "hierarchy_mirror.ase")]) == 0
    out = capsys.readouterr().out
    assert "Fin" in out and "Hull" in out and "GEOMOBJECT/MESH" in out and "geometry" in out


def test_info_on_a_bad_file_exits_1(tmp_path, capsys):
    bad = tmp_path / "bad.ase"
    bad.write_text("hello")
    assert main(["info", str(bad)]) == 1
    assert "bad.ase:1:1" in capsys.readouterr().err


def test_plugins_json_and_text(capsys):
    assert main(["plugins", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    by_name = {p["name"]: p for p in doc["plugins"]}
    for name in ("scene", "hierarchy", "geometry"):
        assert by_name[name]["source"] == "built-in" and by_name[name]["enabled"]
    assert "GEOMOBJECT/MESH" in by_name["geometry"]["claims"]
    assert main(["plugins"]) == 0
    text = capsys.readouterr().out
    assert "geometry" in text and "built-in" in text and "enabled" in text


def test_plugins_shows_disabled(capsys):
    assert main(["plugins", "--json", "--disable", "geometry"]) == 0
    doc = json.loads(capsys.readouterr().out)
    geo = next(p for p in doc["plugins"] if p["name"] == "geometry")
    assert geo["enabled"] is False and geo["reason"] == "disabled"


def test_module_entry_point():
    import subprocess
    import sys
    proc = subprocess.run([sys.executable, "-m", "sceneconv", "--version"], capture_output=True,
                          text=True)
    assert proc.returncode == 0 and "sceneconv" in proc.stdout


def test_parallel_jobs_give_the_same_files_reports_and_exit_code(tree, tmp_path, capsys):
    (tree / "swatch.ase").write_bytes(b"ASEF\x00\x01\x00\x00")
    docs = {}
    for jobs in ("1", "2"):
        out = tmp_path / f"out{jobs}"
        assert main(["convert", str(tree), "--out-dir", str(out), "--json", "-j", jobs]) == 1
        doc = json.loads(capsys.readouterr().out)
        docs[jobs] = [(Path(f["input"]).name, f["ok"], f["error"], f["stats"]) for f in doc["files"]]
    assert docs["1"] == docs["2"]
    for ma in (tmp_path / "out1").rglob("*.ma"):
        twin = tmp_path / "out2" / ma.relative_to(tmp_path / "out1")
        assert ma.read_text() == twin.read_text()


def test_info_and_convert_count_the_same_nodes_targets_included(tmp_path, capsys):
    """The sample's 7 objects are 9 nodes (a target camera's and a target spot's aim
    points are nodes of their own, locators in the .ma): the info table's title, its JSON
    stats and convert's line all say 9."""
    sample = Path(__file__).parents[1] / "src" / "sceneconv" / "samples" / "sample_scene.ase"
    assert main(["info", str(sample)]) == 0
    assert f"{sample}: 9 nodes" in capsys.readouterr().out
    assert main(["info", str(sample), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["nodes"]) == doc["stats"]["nodes"] == 9
    out = tmp_path / "s.ma"
    assert main(["convert", str(sample), "-o", str(out)]) == 0
    assert "(9 nodes," in capsys.readouterr().err
    transforms = {n.name for n in parse_file(out).nodes.values() if n.type == "transform"}
    # (and the scene's ambient colour, which no object of the file is)
    assert transforms == {n["maya_name"] for n in doc["nodes"]} | {"sceneAmbientLight"}
