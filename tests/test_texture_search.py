"""``--texture-path``: every texture the corpus names is found in search folders, whatever
the old absolute path, the case or the image extension (docs/plugins/materials-uv.md)."""

from __future__ import annotations

import json
import re
import struct
import zlib
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.plugins.material import search
from support.corpus import CORPUS, convert, corpus_files

DATA = Path(__file__).parent / "data" / "materials"
BITMAP = re.compile(r'\*BITMAP\s+"([^"]*)"')


def png() -> bytes:
    """A 1x1 grey PNG."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\x00\x80")) + chunk(b"IEND", b""))


def bmp() -> bytes:
    """A 1x1 24-bit BMP."""
    pixels = b"\x80\x80\x80\x00"
    return (b"BM" + struct.pack("<IHHI", 54 + len(pixels), 0, 0, 54)
            + struct.pack("<IiiHHIIiiII", 40, 1, 1, 1, 24, 0, len(pixels), 2835, 2835, 0, 0)
            + pixels)


def tga() -> bytes:
    """A 1x1 24-bit uncompressed TGA."""
    return struct.pack("<BBBHHBHHHHBB", 0, 0, 2, 0, 0, 0, 0, 0, 1, 1, 24, 0) + b"\x80\x80\x80"


IMAGE = {".png": png, ".bmp": bmp, ".tga": tga}


def image(path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(IMAGE.get(path.suffix.lower(), png)())


def ftns(ma) -> dict[str, str]:
    return {n.name: n.get("ftn") for n in ma.nodes_of_type("file")}


def textured_corpus() -> list[Path]:
    return [p for p in corpus_files() if BITMAP.search(p.read_text(encoding="latin-1"))]


def test_every_corpus_texture_is_found_in_two_search_folders(tmp_path):
    files = textured_corpus()
    if not files:
        pytest.skip(f"ASE corpus not found: {CORPUS} (expected ../shared/corpus next to the project)")
    names = sorted({search.file_name(raw).lower(): search.file_name(raw)
                    for p in files for raw in BITMAP.findall(p.read_text(encoding="latin-1"))
                    if search.file_name(raw)}.values())
    folders = [tmp_path / "tex_a", tmp_path / "tex_b"]
    expected: dict[str, tuple[str, str]] = {}  # lower name -> (found path, rule)
    for i, name in enumerate(names):
        stem, ext = Path(name).stem, Path(name).suffix
        kind = i % 3
        if kind == 0:  # the name itself, in a subfolder
            rel, rule = f"maps/{name}", search.EXACT
        elif kind == 1:  # another case
            rel, rule = name.swapcase(), search.CASE if name.swapcase() != name else search.EXACT
        else:  # another image extension (a converted .bmp saved as .tga, ...)
            other = ".tga" if ext.lower() != ".tga" else ".png"
            rel, rule = stem.upper() + other if "." in name else name + other, search.OTHER_EXTENSION
        target = folders[i % 2] / rel
        image(target)
        expected[name.lower()] = (target.as_posix(), rule)
    for p in files:
        before, _ = convert(p, tmp_path / "plain")
        after, report = convert(p, tmp_path / "searched", texture_paths=[str(f) for f in folders])
        raw_of = ftns(before)
        assert raw_of, p
        codes = [q.code for q in report.problems]
        assert "material.texture-not-found" not in codes, (p, [q.message for q in report.problems
                                                              if q.code == "material.texture-not-found"])
        rules = {}
        for node, path in ftns(after).items():
            want, rule = expected[search.file_name(raw_of[node]).lower()]
            assert path == want, (p, node, raw_of[node])
            rules[raw_of[node]] = rule
            code = {search.CASE: "material.texture-case",
                    search.OTHER_EXTENSION: "material.texture-other-extension"}.get(rule)
            if code is not None:  # listed, with where the file was found
                assert any(q.code == code and want in q.message for q in report.problems), (p, node)
        # counted once per BITMAP path, by rule
        stats = {k: v for k, v in report.stats.items() if k.startswith("textures_")}
        want_stats = {}
        for rule in rules.values():
            key = "textures_found_" + rule.replace(" ", "_")
            want_stats[key] = want_stats.get(key, 0) + 1
        assert stats == want_stats, p


def test_a_relative_texture_path_is_taken_from_the_current_folder(tmp_path, monkeypatch, capsys):
    src = DATA / "face_materials.ase"
    monkeypatch.chdir(tmp_path)
    image(tmp_path / "tex" / "deep" / "BRICKS.TGA")
    out = tmp_path / "a.ma"
    assert main(["convert", str(src), "-o", str(out), "--texture-path", "tex", "--json"]) == 0
    found = (tmp_path / "tex" / "deep" / "BRICKS.TGA").as_posix()
    assert f'"{found}"' in out.read_text()
    # --json lists the texture found (in another case) and the ones found nowhere
    doc = json.loads(capsys.readouterr().out)["files"][0]
    case = [p for p in doc["problems"] if p["code"] == "material.texture-case"]
    assert len(case) == 1 and found in case[0]["message"] and "bricks.tga" in case[0]["message"]
    missing = [p for p in doc["problems"] if p["code"] == "material.texture-not-found"]
    assert len(missing) == 5 and all("--texture-path" in p["message"] for p in missing)
    assert doc["stats"]["textures_found_case"] == 1 and doc["stats"]["textures_not_found"] == 5


def test_the_choice_among_several_matches_is_deterministic(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for rel in ("z/t_base1.bmp", "y/T_Base1.bmp", "x/T_BASE1.BMP"):
        image(a / rel)
    image(b / "T_Base1.bmp")
    found = search.find(r"F:\Turret\Turret\Maps\T_Base1.bmp", [str(a), str(b)])
    # the first folder wins; in it the exact name before another case
    assert found == search.Found((a / "y/T_Base1.bmp").as_posix(), search.EXACT)
    found = search.find("//base/textures/darkmod/t_base1", [str(b)])
    assert found == search.Found((b / "T_Base1.bmp").as_posix(), search.OTHER_EXTENSION)
    assert search.find(r"\\server\share\T_Base1.bmp", [str(b)]).rule == search.EXACT
    assert search.find("nothing.bmp", [str(a), str(b)]) is None
