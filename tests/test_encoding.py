"""Legacy code pages: ``--encoding NAME`` for the ASE text; without it, bytes that are not
UTF-8 read as cp1252 (Max's Western default) with one ``input.not-utf8`` problem a file."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.core.convert import convert_file
from sceneconv.core.context import Options
from sceneconv.core.source import open_ase

DATA = Path(__file__).parent / "data" / "encoding"
CP949 = DATA / "cp949_texture.ase"  # *BITMAP "C:\텍스처\나무.tga", node 상자, in cp949
CP1252 = DATA / "cp1252_names.ase"  # node Box’Œ€, *BITMAP "C:\maps\’Œ€.tga", 0x81 on line 2
UTF8 = Path(__file__).parent / "data" / "invalid" / "control_and_non_ascii_names.ase"


def _convert(src: Path, out: Path, capsys, *extra: str) -> tuple[int, dict, str]:
    code = main(["convert", str(src), "-o", str(out), "--json", *extra])
    doc = json.loads(capsys.readouterr().out)["files"][0]
    return code, doc, out.read_text(encoding="utf-8") if out.exists() else ""


def _codes(doc: dict) -> list[str]:
    return [p["code"] for p in doc["problems"]]


def test_encoding_cp949_gives_the_korean_texture_path_and_name(tmp_path, capsys):
    code, doc, ma = _convert(CP949, tmp_path / "k.ma", capsys, "--encoding", "cp949")
    assert code == 0
    assert 'setAttr ".ftn" -type "string" "C:/텍스처/나무.tga";' in ma
    assert 'setAttr ".aseName" -type "string" "상자";' in ma
    assert "input.not-utf8" not in _codes(doc) and "input.undecodable" not in _codes(doc)


def test_by_default_bytes_that_are_not_utf8_are_cp1252_with_one_problem(tmp_path, capsys):
    code, doc, ma = _convert(CP1252, tmp_path / "w.ma", capsys)
    assert code == 0
    assert 'setAttr ".aseName" -type "string" "Box’Œ€";' in ma
    assert 'setAttr ".ftn" -type "string" "C:/maps/’Œ€.tga";' in ma
    assert _codes(doc).count("input.not-utf8") == 1  # once a file, though 8 bytes are not
    problem = next(p for p in doc["problems"] if p["code"] == "input.not-utf8")
    assert "--encoding" in problem["message"] and "cp1252" in problem["message"]
    # located at the first such byte, as the reader counts lines and columns
    line = CP1252.read_bytes().split(b"\n")[1]
    assert (problem["line"], problem["col"]) == (2, line.index(b"\x81") + 1)


def test_a_cp949_file_read_by_default_is_flagged_once_and_names_the_option(tmp_path, capsys):
    code, doc, ma = _convert(CP949, tmp_path / "k.ma", capsys)
    assert code == 0 and _codes(doc).count("input.not-utf8") == 1
    problem = next(p for p in doc["problems"] if p["code"] == "input.not-utf8")
    assert (problem["line"], problem["col"]) == (19, 16)  # *BITMAP "C:\ then 텍
    assert "텍스처" not in ma  # (cp1252 mojibake: the option is the fix)


def test_utf8_input_has_no_encoding_problem(tmp_path, capsys):
    code, doc, _ = _convert(UTF8, tmp_path / "u.ma", capsys)
    assert code == 0 and not {"input.not-utf8", "input.undecodable"} & set(_codes(doc))


def test_strict_fails_on_the_guess_and_ignore_or_the_option_lets_it_through(tmp_path, capsys):
    code, doc, _ = _convert(CP1252, tmp_path / "a.ma", capsys, "--strict",
                            "--ignore", "material.texture-not-found")
    assert code == 1 and doc["error"]["code"] == "input.not-utf8"
    code, doc, _ = _convert(CP1252, tmp_path / "b.ma", capsys, "--strict", "--ignore",
                            "material.texture-not-found,input.not-utf8")
    assert code == 0
    code, doc, _ = _convert(CP1252, tmp_path / "c.ma", capsys, "--strict", "--ignore",
                            "material.texture-not-found", "--encoding", "cp1252")
    assert code == 0 and _codes(doc) == ["material.texture-not-found"]


def test_the_wrong_code_page_gives_replacement_characters_and_one_problem(tmp_path, capsys):
    code, doc, ma = _convert(CP1252, tmp_path / "w.ma", capsys, "--encoding", "cp949")
    assert code == 0 and _codes(doc).count("input.undecodable") == 1
    assert "\ufffd" in ma


@pytest.mark.parametrize("encoding", [None, "cp1252"])
def test_the_five_bytes_cp1252_leaves_undefined_decode_one_character_each(tmp_path, encoding):
    undefined = bytes([0x81, 0x8D, 0x8F, 0x90, 0x9D])
    src = tmp_path / "u.ase"
    src.write_bytes(b"*3DSMAX_ASCIIEXPORT\t200\r\n*COMMENT \"" + undefined + b"\x80\"\r\n")
    problems: list = []
    with open_ase(src, encoding, lambda m, at: problems.append((m.code, at))) as f:
        text = f.read()
    assert text == '*3DSMAX_ASCIIEXPORT\t200\n*COMMENT "\x81\x8d\x8f\x90\x9d€"\n'
    if encoding is None:
        assert problems == [("input.not-utf8", (2, 11))]
    else:
        assert problems == []  # (Windows defines them: no problem when cp1252 is asked for)


def test_an_unknown_encoding_is_a_usage_error(tmp_path, capsys):
    assert main(["convert", str(CP949), "-o", str(tmp_path / "x.ma"), "--encoding",
                 "klingon"]) == 2
    assert "unknown encoding 'klingon'" in capsys.readouterr().err


def test_the_api_takes_the_encoding_through_options(tmp_path):
    report = convert_file(CP949, tmp_path / "k.ma", options=Options(encoding="cp949"))
    assert "C:/텍스처/나무.tga" in (tmp_path / "k.ma").read_text(encoding="utf-8")
    assert "input.not-utf8" not in [p.code for p in report.problems]


def test_a_changed_encoding_reconverts_in_an_out_dir(tmp_path, capsys):
    lib = tmp_path / "lib"
    lib.mkdir()
    shutil.copy(CP949, lib / "k.ase")
    out = tmp_path / "out"
    assert main(["convert", str(lib), "--out-dir", str(out), "-q"]) == 0
    assert main(["convert", str(lib), "--out-dir", str(out), "--encoding", "cp949",
                 "--json"]) == 0
    f = json.loads(capsys.readouterr().out)["files"][0]
    assert f["status"] == "converted" and "encoding" in f["reason"]
    assert "C:/텍스처/나무.tga" in (out / "k.ma").read_text(encoding="utf-8")
