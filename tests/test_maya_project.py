"""``convert --out-dir OUT --maya-project``: OUT becomes a Maya project (workspace.mel,
scenes/, sourceimages/), every texture found is copied there once and named by its
project-relative path, and the report lists each texture: where the .ase said, where it
was found, by which rule (docs/cli.md "Maya projects", sceneconv/batch/project.py)."""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import pytest

from sceneconv.batch.project import SOURCEIMAGES, workspace_text
from sceneconv.cli import main
from sceneconv.maya import parse_file
from sceneconv.plugins.material import search
from support.corpus import CORPUS
from support.textures import (bitmaps, corpus_names, image, texture_library,
                              textured_corpus)

DATA = Path(__file__).parent / "data" / "materials"
FACE_MATERIALS = DATA / "face_materials.ase"  # six BITMAPs, bricks.tga first
RULE_LINE = re.compile(r'^workspace -fr "([^"]+)" "([^"]*)";$', re.M)


def _run(capsys, *argv: str) -> tuple[int, dict, str]:
    code = main(["convert", *argv, "--json"])
    out, err = capsys.readouterr()
    return code, json.loads(out), err


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _tree(root: Path) -> dict[str, str]:
    """Every file of a project but its records (they hold times) and report, by its
    relative path: its SHA-256."""
    return {p.relative_to(root).as_posix(): _sha(p) for p in sorted(root.rglob("*"))
            if p.is_file() and ".sceneconv" not in p.relative_to(root).parts}


def _ftns(ma: Path) -> list[str]:
    return [n.get("ftn") for n in parse_file(ma).nodes_of_type("file")]


def _ase_with(tmp: Path, name: str, *paths: str) -> Path:
    """face_materials.ase with its first BITMAPs replaced by ``paths``."""
    text = FACE_MATERIALS.read_text(encoding="latin-1")
    for old, new in zip(bitmaps(FACE_MATERIALS), paths):
        text = text.replace(f'"{old}"', f'"{new}"')
    target = tmp / name
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text, encoding="latin-1")
    return target


@pytest.fixture(scope="module")
def corpus_library(tmp_path_factory) -> tuple[Path, list[Path], dict[str, tuple[str, str]]]:
    """A copy of the corpus's textured files, and a tiny image for every texture they name
    in two search folders (mixed case, some under another extension)."""
    files = textured_corpus()
    if not files:
        pytest.skip(f"ASE corpus not found: {CORPUS} (expected ../shared/corpus next to the project)")
    root = tmp_path_factory.mktemp("library")
    folders = [root / "tex_a", root / "tex_b"]
    expected = texture_library(corpus_names(files), folders)
    return root, folders, expected


def _convert_corpus(capsys, root: Path, folders: list[Path], out: Path,
                    *more: str) -> tuple[int, dict, str]:
    return _run(capsys, str(CORPUS), "--texture-path", str(folders[0]), "--texture-path",
                str(folders[1]), "--out-dir", str(out), "--maya-project", "-q", *more)


def test_every_corpus_texture_is_found_copied_once_and_linked_in_a_maya_project(
        corpus_library, tmp_path, capsys):
    root, folders, expected = corpus_library
    out = tmp_path / "project"
    code, doc, _ = _convert_corpus(capsys, root, folders, out)
    assert code == 0, doc["summary"]
    textured = {p.relative_to(CORPUS).with_suffix(".ma").as_posix() for p in textured_corpus()}

    # The project: workspace.mel with Maya's rules, the .ma tree under scenes/.
    rules = dict(RULE_LINE.findall((out / "workspace.mel").read_text()))
    assert (out / "workspace.mel").read_text().startswith("//Maya 2018 Project Definition\n")
    assert rules["scene"] == "scenes" and rules["sourceImages"] == "sourceimages"
    assert rules["images"] == "images"
    assert doc["project"] == {"root": str(out), "workspace": str(out / "workspace.mel"),
                              "workspace_status": "written", "scenes": str(out / "scenes"),
                              "sourceimages": str(out / "sourceimages")}

    # Every texture found, by the rule its image was made for; recorded once per path.
    placed: dict[str, str] = {}  # project path -> the file found
    named = 0
    for f in doc["files"]:
        assert f["status"] == "converted" and f["output"].startswith(str(out / "scenes") + os.sep)
        key = Path(f["output"]).relative_to(out / "scenes").as_posix()
        records = f["textures"]
        if key not in textured:
            assert records == [], key
            continue
        src = Path(f["input"])
        assert len(records) == len({r["path"] for r in records})
        assert {r["path"] for r in records} <= set(bitmaps(src)), key
        for r in records:
            want, rule = expected[search.file_name(r["path"]).lower()]
            assert (r["found"], r["rule"]) == (want, rule), (key, r)
            assert r["project_path"].startswith(SOURCEIMAGES + "/"), r
            assert placed.setdefault(r["project_path"], r["found"]) == r["found"]
            assert r["line"] > 0 and r["col"] > 0
            named += 1
        # every file node names its copy, by the project-relative path, and it is there
        ftns = _ftns(Path(f["output"]))
        assert ftns and set(ftns) == {r["project_path"] for r in records}, key
        for ftn in ftns:
            assert (out / ftn).is_file(), ftn
    assert named == sum(doc["summary"]["textures"]["found"].values())
    assert doc["summary"]["textures"]["not_found"] == 0

    # Copied once: one file in sourceimages per texture found (a texture several files
    # name is one copy), each with the found file's bytes; every texture owns its name.
    copies = sorted(p.relative_to(out).as_posix()
                    for p in (out / SOURCEIMAGES).rglob("*") if p.is_file())
    assert copies == sorted(placed)
    # (one copy per file found and one file found per copy; a BITMAP of a material no
    # object uses is not written, nor copied)
    assert len(set(placed.values())) == len(placed) > 40
    for rel, found in placed.items():
        assert _sha(out / rel) == _sha(Path(found)), rel
        assert rel == f"{SOURCEIMAGES}/{Path(found).name}"
    assert doc["summary"]["textures"]["copied"] == len(placed)

    # A re-run: every input unchanged, nothing converted, nothing copied, nothing touched.
    before = {p: (p.stat().st_mtime_ns, p.stat().st_ino) for p in (out / SOURCEIMAGES).rglob("*")}
    tree = _tree(out)
    code, again, _ = _convert_corpus(capsys, root, folders, out)
    assert code == 0
    assert {f["status"] for f in again["files"]} == {"unchanged"}
    assert again["summary"]["textures"]["copied"] == 0
    assert again["project"]["workspace_status"] == "kept"
    assert {p: (p.stat().st_mtime_ns, p.stat().st_ino)
            for p in (out / SOURCEIMAGES).rglob("*")} == before
    assert _tree(out) == tree

    # A copy deleted: the files naming it (and only those) are converted again, the copy
    # made again, and the tree is as it was.
    gone = next(iter(placed))
    users = {f["output"] for f in doc["files"] if any(r["project_path"] == gone
                                                      for r in f["textures"])}
    (out / gone).unlink()
    code, repaired, _ = _convert_corpus(capsys, root, folders, out)
    assert code == 0
    redone = {f["output"]: f["reason"] for f in repaired["files"] if f["status"] == "converted"}
    assert set(redone) == users and set(redone.values()) == {f"project file missing ({gone})"}
    assert repaired["summary"]["textures"]["copied"] == 1
    assert _tree(out) == tree


def test_two_workers_make_the_tree_one_makes(corpus_library, tmp_path, capsys):
    root, folders, _ = corpus_library
    one, two = tmp_path / "one", tmp_path / "two"
    assert _convert_corpus(capsys, root, folders, one, "-j", "1")[0] == 0
    assert _convert_corpus(capsys, root, folders, two, "-j", "2")[0] == 0
    assert _tree(one) == _tree(two)
    assert any(k.startswith(SOURCEIMAGES + "/") for k in _tree(two))


def test_maya_project_without_out_dir_is_a_usage_error(tmp_path, capsys):
    for argv in ([str(FACE_MATERIALS), "--maya-project"],
                 [str(FACE_MATERIALS), "-o", str(tmp_path / "a.ma"), "--maya-project"]):
        assert main(["convert", *argv]) == 2
        err = capsys.readouterr().err
        assert "--maya-project needs --out-dir" in err and "Traceback" not in err
    assert not (tmp_path / "a.ma").exists()
    (tmp_path / "file").write_text("")
    assert main(["convert", str(FACE_MATERIALS), "--out-dir", str(tmp_path / "file"),
                 "--maya-project"]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


def test_same_name_different_content_gets_deterministic_distinct_names(tmp_path, capsys):
    """``wood.bmp`` twice in one search folder (two contents, in two cases), ``stone.tga``
    next to two .ase files (two contents, found as written): each name holds one content,
    and the names are the same whatever order the files are converted in."""
    lib, tex = tmp_path / "lib", tmp_path / "tex"
    first = image(tex / "x" / "wood.bmp", (10, 20, 30))  # the owner of "wood.bmp"
    second = image(tex / "y" / "Wood.bmp", (40, 50, 60))
    stones = [image(lib / d / "maps" / "stone.tga", rgb) for d, rgb in
              (("a", (1, 2, 3)), ("b", (4, 5, 6)))]
    a = _ase_with(lib, "a/a.ase", r"C:\art\wood.bmp", "maps/stone.tga")
    b = _ase_with(lib, "b/b.ase", r"D:\other\Wood.bmp", "maps/stone.tga")

    def convert(out: Path, *inputs: Path, jobs: str = "1") -> dict[str, dict[str, dict]]:
        """Input name -> its texture records by path."""
        code, doc, _ = _run(capsys, *map(str, inputs), "--out-dir", str(out), "--maya-project",
                            "--texture-path", str(tex), "-q", "-j", jobs)
        assert code == 0
        return {Path(f["input"]).name: {r["path"]: r for r in f["textures"]}
                for f in doc["files"] if f["status"] == "converted"}

    together = convert(tmp_path / "both", lib)
    got = {name: [records[r"C:\art\wood.bmp" if name == "a.ase" else r"D:\other\Wood.bmp"],
                  records["maps/stone.tga"]] for name, records in together.items()}
    assert {name: [(r["rule"], r["found"], r["project_path"]) for r in records]
            for name, records in got.items()} == {
        "a.ase": [("exact_name", first.as_posix(), f"{SOURCEIMAGES}/wood.bmp"),
                  ("as_written", stones[0].as_posix(),
                   f"{SOURCEIMAGES}/{_sha(stones[0])[:8]}/stone.tga")],
        "b.ase": [("exact_name", second.as_posix(),
                   f"{SOURCEIMAGES}/{_sha(second)[:8]}/Wood.bmp"),
                  ("as_written", stones[1].as_posix(),
                   f"{SOURCEIMAGES}/{_sha(stones[1])[:8]}/stone.tga")]}
    # One file after the other, in either order, or both at a time: the same names.
    for order in ((a, b), (b, a)):
        out = tmp_path / f"first_{order[0].stem}"
        for src in order:
            convert(out, src)
        assert _tree(out / SOURCEIMAGES) == _tree(tmp_path / "both" / SOURCEIMAGES)
    convert(tmp_path / "two", a, b, jobs="2")
    tree = _tree(tmp_path / "two" / SOURCEIMAGES)
    assert tree == _tree(tmp_path / "both" / SOURCEIMAGES)
    # each name one content, each content its own file
    assert sorted(tree.values()) == sorted(map(_sha, (first, second, *stones)))


def test_a_texture_that_cannot_be_copied_is_a_problem_not_a_traceback(tmp_path, capsys):
    tex = tmp_path / "tex"
    bricks = image(tex / "bricks.tga")
    out = tmp_path / "out"
    # (a folder where the copy must go: no copy can replace it, as root or not)
    (out / SOURCEIMAGES / "bricks.tga").mkdir(parents=True)
    code, doc, err = _run(capsys, str(FACE_MATERIALS), "--out-dir", str(out), "--maya-project",
                          "--texture-path", str(tex))
    assert code == 0 and "Traceback" not in err
    f = doc["files"][0]
    problem = next(p for p in f["problems"] if p["code"] == "material.texture-not-copied")
    assert bricks.as_posix() in problem["message"] and problem["line"] > 0
    assert "material.texture-not-copied" in err
    record = next(r for r in f["textures"] if r["found"] == bricks.as_posix())
    assert record["project_path"] is None and record["rule"] == "exact_name"
    assert bricks.as_posix() in _ftns(Path(f["output"]))  # the .ma names the file found
    # a notice, as a texture not found: --strict does not fail on it
    code, doc, _ = _run(capsys, str(FACE_MATERIALS), "--out-dir", str(out), "--maya-project",
                        "--texture-path", str(tex), "--strict", "--force")
    assert code == 0


def test_a_texture_the_copy_is_refused_is_a_problem_and_leaves_no_temporary(
        tmp_path, capsys, monkeypatch):
    """A permission refused while copying (simulated: the suite runs as root, which any
    mode lets through) is the same notice, with the OS's reason; nothing half-copied stays."""
    import sceneconv.core.atomic as atomic

    def refused(*_args, **_kwargs):
        raise PermissionError(13, "Permission denied")

    tex = tmp_path / "tex"
    image(tex / "bricks.tga")
    monkeypatch.setattr(atomic.shutil, "copyfileobj", refused)
    out = tmp_path / "out"
    code, doc, err = _run(capsys, str(FACE_MATERIALS), "--out-dir", str(out), "--maya-project",
                          "--texture-path", str(tex))
    assert code == 0 and "Traceback" not in err
    (problem,) = [p for p in doc["files"][0]["problems"]
                  if p["code"] == "material.texture-not-copied"]
    assert problem["message"].endswith("not copied into the project: Permission denied; "
                                       "the .ma names the file found")
    assert list((out / SOURCEIMAGES).iterdir()) == []


def test_dry_run_lists_what_a_maya_project_would_write_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["convert", str(FACE_MATERIALS), "--out-dir", str(out), "--maya-project",
                 "--dry-run"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"write {out / 'workspace.mel'}"
    assert lines[1] == f"copy the textures found into {out / SOURCEIMAGES}"
    assert lines[2].startswith(f"convert {FACE_MATERIALS} -> {out / 'scenes' / 'face_materials.ma'}")
    assert not out.exists()


def test_an_existing_workspace_mel_is_kept(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    mine = '//Maya 2024 Project Definition\n\nworkspace -fr "sourceImages" "textures";\n'
    (out / "workspace.mel").write_text(mine)
    code, doc, _ = _run(capsys, str(FACE_MATERIALS), "--out-dir", str(out), "--maya-project")
    assert code == 0 and doc["project"]["workspace_status"] == "kept"
    assert (out / "workspace.mel").read_text() == mine
    assert (out / "scenes" / "face_materials.ma").is_file()


def test_the_workspace_mel_strings_are_mel_quoted():
    for rule, folder in RULE_LINE.findall(workspace_text()):
        assert '"' not in rule + folder
    assert 'workspace -fr "timeEditor" "Time Editor";' in workspace_text()


def test_the_batch_summary_groups_the_textures_by_rule(tmp_path, capsys):
    tex = tmp_path / "tex"
    image(tex / "BRICKS.TGA")
    image(tex / "spec.png")
    image(tex / "glow.bmp")
    lib = tmp_path / "lib"
    for name in ("a.ase", "b.ase"):
        _ase_with(lib, name)
    out = tmp_path / "out"
    assert main(["convert", str(lib), "--out-dir", str(out), "--maya-project",
                 "--texture-path", str(tex)]) == 0
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("textures:")]
    assert lines == [f"textures: 6 found (2 case, 2 exact name, 2 other extension), 6 not "
                     f"found, in 2 file(s); 3 copied into {out / SOURCEIMAGES}"]


def test_previews_of_a_maya_project_go_to_its_images_folder(tmp_path, capsys):
    pytest.importorskip("PIL")
    lib = tmp_path / "lib"
    _ase_with(lib, "sub/a.ase")
    out = tmp_path / "out"
    assert main(["convert", str(lib), "--out-dir", str(out), "--maya-project", "--preview",
                 "-q"]) == 0
    assert (out / "images" / "sub" / "a.png").is_file()
    assert not (out / "scenes" / "sub" / "a.png").exists()


def test_a_texture_name_with_mel_syntax_is_written_quoted(tmp_path, capsys):
    name = "tex $x;`ls` 'z.tga"  # (a BITMAP string cannot hold a double quote)
    tex = tmp_path / "tex"
    image(tex / name)
    src = _ase_with(tmp_path / "lib", "a.ase", "C:\\maps\\" + name)
    out = tmp_path / "out"
    code, doc, _ = _run(capsys, str(src), "--out-dir", str(out), "--maya-project",
                        "--texture-path", str(tex))
    assert code == 0
    ma = out / "scenes" / "a.ma"
    assert f"{SOURCEIMAGES}/{name}" in _ftns(ma)
    assert (out / SOURCEIMAGES / name).is_file()
    assert main(["check", str(ma), "--strict", "-q"]) == 0
