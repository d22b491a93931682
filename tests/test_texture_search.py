"""``--texture-path``: every texture the corpus names is found in search folders, whatever
the old absolute path, the case or the image extension (docs/plugins/materials-uv.md)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.plugins.material import search
from support.corpus import CORPUS, convert
from support.textures import corpus_names, image, texture_library, textured_corpus

DATA = Path(__file__).parent / "data" / "materials"


def ftns(ma) -> dict[str, str]:
    return {n.name: n.get("ftn") for n in ma.nodes_of_type("file")}


def test_every_corpus_texture_is_found_in_two_search_folders(tmp_path):
    files = textured_corpus()
    if not files:
        pytest.skip(f"ASE corpus not found: {CORPUS} (expected ../shared/corpus next to the project)")
    folders = [tmp_path / "tex_a", tmp_path / "tex_b"]
    expected = texture_library(corpus_names(files), folders)  # lower name -> (path, rule)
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
            key = "textures_found_" + rule
            want_stats[key] = want_stats.get(key, 0) + 1
        assert stats == want_stats, p
        # and listed, one record per BITMAP path: as written, where found, by which rule
        assert len(report.textures) == len(rules) == len({t.path for t in report.textures}), p
        for t in report.textures:
            assert (t.found, t.rule) == expected[search.file_name(t.path).lower()], (p, t)
            assert t.project_path is None and t.line > 0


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
