"""Batch options and inputs a new user gets wrong: each is a usage error before anything
is converted (never a silently lost output), and --json always prints one document."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from sceneconv.cli import main
from support import posix

GOLDEN = Path(__file__).parent / "data" / "golden"
GOOD = GOLDEN / "group.ase"
OTHER = GOLDEN / "hierarchy_mirror.ase"


def _json(capsys) -> tuple[dict, str]:
    captured = capsys.readouterr()
    return json.loads(captured.out), captured.err


def test_the_same_name_in_two_folders_is_a_collision_and_nothing_is_written(tmp_path, capsys):
    for d, src in (("c1", GOOD), ("c2", OTHER)):
        (tmp_path / d).mkdir()
        shutil.copy(src, tmp_path / d / "a.ase")
    out = tmp_path / "out"
    code = main(["convert", str(tmp_path / "c1"), str(tmp_path / "c2"), "--out-dir", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert "outputs collide" in err and str(out / "a.ma") in err
    assert str(tmp_path / "c1" / "a.ase") in err and str(tmp_path / "c2" / "a.ase") in err
    assert not list(out.rglob("*.ma"))


def test_two_cases_of_one_name_in_one_folder_collide(tmp_path, capsys):
    shutil.copy(GOOD, tmp_path / "a.ase")
    shutil.copy(OTHER, tmp_path / "a.ASE")
    assert main(["convert", str(tmp_path)]) == 2
    assert "outputs collide" in capsys.readouterr().err
    assert not (tmp_path / "a.ma").exists()


def test_a_glob_matches_ase_in_any_case_and_keeps_the_folders(tmp_path, capsys):
    root = tmp_path / "assets"
    for rel, src in (("x/a.ase", GOOD), ("y/a.ASE", OTHER), ("y/b.Ase", GOOD)):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(src, root / rel)
    out = tmp_path / "out"
    assert main(["convert", str(root / "**" / "*.ase"), "--out-dir", str(out), "-q"]) == 0
    # a flattened glob would have made x/a.ase and y/a.ASE collide on out/a.ma
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*.ma")) == [
        "x/a.ma", "y/a.ma", "y/b.ma"]
    assert (out / "y" / "a.ma").read_text() != (out / "x" / "a.ma").read_text()


@pytest.mark.parametrize("extra, words", [
    (["-o", "x.ma", "--out-dir", "o"], "contradict"),
    (["-j", "0"], "must be 1 or more"),
    (["-j", "-3"], "must be 1 or more"),
])
def test_contradictory_or_invalid_options_are_usage_errors(extra, words, tmp_path, capsys,
                                                           monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["convert", str(GOOD), *extra]) == 2
    assert words in capsys.readouterr().err
    assert not list(tmp_path.rglob("*.ma"))


def test_an_out_dir_that_is_a_file_is_one_usage_error(tmp_path, capsys):
    blocker = tmp_path / "out"
    blocker.write_text("a file")
    code = main(["convert", str(GOOD), str(OTHER), "--out-dir", str(blocker)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("error") == 1 and "not a folder" in err


@pytest.mark.parametrize("what", ["missing", "folder"])
def test_info_on_a_missing_file_or_a_folder_is_a_usage_error(what, tmp_path, capsys):
    target = tmp_path / "missing.ase" if what == "missing" else tmp_path
    assert main(["info", str(target)]) == 2
    err = capsys.readouterr().err
    assert "internal error" not in err and str(target) in err
    assert main(["info", str(target), "--json"]) == 2
    doc, _ = _json(capsys)
    assert doc["ok"] is False and doc["exit_code"] == 2 and doc["command"] == "info"
    assert doc["error"]["kind"] == "usage" and str(target) in doc["error"]["message"]


@pytest.mark.parametrize("argv", [
    ["convert", "nothing-here.ase", "--json"],
    ["convert", "--json"],                      # argparse: INPUT missing
    ["convert", str(GOOD), "--json", "-j", "x"],  # argparse: bad value
    ["convert", str(GOOD), "--json", "--enable", "no_such_plugin"],
])
def test_json_prints_one_error_document_on_usage_errors(argv, capsys):
    assert main(argv) == 2
    doc, err = _json(capsys)
    assert doc["schema"] == 2 and doc["ok"] is False and doc["exit_code"] == 2
    assert doc["error"]["message"] and doc["error"]["message"] in err


def test_skip_existing_reports_what_it_skipped(tmp_path, capsys):
    out = tmp_path / "o.ma"
    out.write_text("kept")
    assert main(["convert", str(GOOD), "-o", str(out), "--skip-existing", "--json"]) == 0
    doc, err = _json(capsys)
    assert [f["status"] for f in doc["files"]] == ["skipped"]
    assert doc["summary"]["skipped"] == 1 and f"skipped {out}" in err
    assert out.read_text() == "kept"


def test_dev_null_is_described_as_what_it_is(capsys):
    assert main(["convert", os.devnull]) == 2
    assert "character device" in capsys.readouterr().err


@posix.mkfifo
def test_a_fifo_is_described_as_what_it_is(tmp_path, capsys):
    fifo = tmp_path / "pipe.ase"
    os.mkfifo(fifo)
    assert main(["convert", str(fifo)]) == 2
    assert "FIFO" in capsys.readouterr().err
    assert main(["info", str(fifo)]) == 2
    assert "FIFO" in capsys.readouterr().err


def test_shard_takes_every_nth_input(tmp_path, capsys):
    for i in range(5):
        shutil.copy(GOOD, tmp_path / f"f{i}.ase")
    out = tmp_path / "out"
    assert main(["convert", str(tmp_path / "f*.ase"), "--out-dir", str(out), "--shard", "2/2",
                 "--json"]) == 0
    doc, _ = _json(capsys)
    assert [Path(f["input"]).name for f in doc["files"]] == ["f1.ase", "f3.ase"]
    assert main(["convert", str(GOOD), "--shard", "3/2"]) == 2


@pytest.mark.parametrize("first, second", [
    ("d1/Foo.ase", "d2/foo.ASE"),          # case: one file on Windows and macOS
    ("d1/Caf\u00e9.ase", "d2/Cafe\u0301.ase"),  # NFC and NFD: one file on macOS
    ("d1/\u00c9t\u00e9.ase", "d2/e\u0301T\u00c9.ase"),  # both at once
])
def test_outputs_one_file_on_windows_or_macos_collide_on_every_os(first, second, tmp_path,
                                                                  capsys):
    srcs = [tmp_path / "in" / first, tmp_path / "in" / second]
    for src, data in zip(srcs, (GOOD, OTHER)):
        src.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(data, src)
    out = tmp_path / "out"
    code = main(["convert", str(srcs[0]), str(srcs[1]), "--out-dir", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "outputs collide" in err
    assert str(srcs[0]) in err and str(srcs[1]) in err  # both inputs named
    assert not out.exists() or not list(out.rglob("*.ma"))


def test_names_that_differ_otherwise_do_not_collide(tmp_path, capsys):
    srcs = [tmp_path / "d1" / "Foo.ase", tmp_path / "d2" / "Foo2.ase"]
    for src in srcs:
        src.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(GOOD, src)
    out = tmp_path / "out"
    assert main(["convert", str(srcs[0]), str(srcs[1]), "--out-dir", str(out), "-q"]) == 0
    assert sorted(p.name for p in out.glob("*.ma")) == ["Foo.ma", "Foo2.ma"]


def test_a_read_only_output_fails_that_input_clearly_and_is_kept(tmp_path, capsys) -> None:
    import stat

    from sceneconv.cli import main

    src = Path(__file__).parent / "data" / "golden" / "group.ase"
    out = tmp_path / "group.ma"
    out.write_text("checked in")
    out.chmod(0o444)
    assert main(["convert", str(src), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "read-only" in err and "--replace-read-only" in err
    assert out.read_text() == "checked in"
    assert main(["convert", str(src), "-o", str(out), "--replace-read-only", "-q"]) == 0
    assert out.read_text().startswith("//Maya ASCII")
    assert stat.S_IMODE(out.stat().st_mode) == 0o444
    assert sorted(p.name for p in tmp_path.iterdir()) == ["group.ma"]
