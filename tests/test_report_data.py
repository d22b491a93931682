"""The HTML report's data without a browser: the records a batch keeps, the rows and
totals made from them, the escaping of every text from the inputs, and the incremental
rebuild (rows kept, pictures redrawn only when their .ma changed)."""

from __future__ import annotations

import json
import os
import re
import shutil
from html import unescape
from html.parser import HTMLParser
from pathlib import Path

import pytest

from sceneconv.batch.records import RecordStore
from sceneconv.cli import main
from sceneconv.htmlreport.build import build
from sceneconv.htmlreport.page import json_for_script, render
from sceneconv.htmlreport.rows import TEXTURE_MISSING, make_row, page_data, totals
from support.batch import SOURCES, make_library

pytest.importorskip("PIL")

NOT_ASE = "this is not an ASE file\n"


def _page_rows(html: str) -> list[dict]:
    m = re.search(r'<script type="application/json" id="report-data">(.*?)</script>', html, re.S)
    assert m, "no data element"
    return json.loads(m.group(1))["rows"]


class _Tags(HTMLParser):
    """Every start tag of a page, with its attributes."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


def _record(key: str, **doc) -> dict:
    base = {"status": "converted", "input": f"/src/{key}", "seconds": 0.5, "problems": [],
            "unhandled": [], "stats": {}, "error": None, "record": 1, "key": key}
    return {**base, **doc}


def _problem(code: str, message: str = "m", line: int = 3) -> dict:
    return {"severity": "warning", "code": code, "message": message, "path": "a.ase",
            "line": line, "col": 1}


def test_totals_add_up_the_rows(tmp_path):
    rows = [
        make_row(tmp_path, "a/x.ma", _record("a/x.ma", stats={"nodes": 3, "faces": 12},
                 problems=[_problem(TEXTURE_MISSING), _problem(TEXTURE_MISSING),
                           _problem("uv.w-dropped")],
                 unhandled=[{"path": "SCENE/S", "count": 2, "first": "x.ase:4"},
                            {"path": "SCENE/S/T", "count": 2, "first": "x.ase:5"}]),
                 None, False),
        make_row(tmp_path, "a/b/y.ma", _record("a/b/y.ma", stats={"nodes": 4, "joints": 2},
                 seconds=1.25, problems=[_problem("uv.w-dropped")],
                 unhandled=[{"path": "SCENE/S", "count": 1, "first": "y.ase:9"}]), None, False),
        make_row(tmp_path, "z.ma", _record("z.ma", status="failed", seconds=0.25,
                 error=_problem("input.not-ase", "not an ASE file", 1)), None, False),
    ]
    data = page_data(rows)
    t = data.totals
    assert t["files"] == 3
    # (no .ma exists under tmp_path: the converted ones count as missing)
    assert t["status"] == {"missing": 2, "failed": 1}
    assert t["stats"] == {"nodes": 7, "faces": 12, "joints": 2}
    assert t["codes"] == {TEXTURE_MISSING: {"problems": 2, "files": 1},
                          "uv.w-dropped": {"problems": 2, "files": 2}}
    assert (t["textures"], t["texture_files"]) == (2, 1)
    # only the root of an unhandled subtree counts, as on the command line
    assert t["unhandled"] == {"SCENE/S": {"count": 3, "files": 2}}
    assert t["seconds"] == 2.0
    assert data.folders == ["a", "a/b"]
    assert data.codes == [TEXTURE_MISSING, "uv.w-dropped"]
    assert data.columns == ["nodes", "faces", "joints"]  # (those some file has)
    assert [r["key"] for r in data.rows] == ["a/b/y.ma", "a/x.ma", "z.ma"]
    failed = data.rows[2]
    assert failed["error"] == "a.ase:1: not an ASE file" and failed["ma"] is None


def test_a_file_s_messages_are_capped_but_counted(tmp_path):
    rec = _record("x.ma", problems=[_problem("mesh.bad-face", f"face {i}") for i in range(500)])
    row = make_row(tmp_path, "x.ma", rec, None, False)
    assert row["problem_count"] == 500
    assert row["problems"][0]["count"] == 500 and len(row["problems"][0]["messages"]) == 20


def test_links_are_relative_and_percent_encoded(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "javascript:a b#.ma").write_text("x")
    rec = _record("d/javascript:a b#.ma", input_abs=str(tmp_path.parent / "src" / "a.ase"))
    row = make_row(tmp_path, "d/javascript:a b#.ma", rec, None, True)
    assert row["ma"] == "d/javascript%3Aa%20b%23.ma"  # never a javascript: URL
    assert row["thumb"] == ".sceneconv/thumbs/d/javascript%3Aa%20b%23.png"
    assert row["src"] == "../src/a.ase"


def test_json_in_the_page_cannot_end_its_script_element():
    text = json_for_script({"name": "</script><script>alert(1)</script>", "m": "a & b"})
    assert "<" not in text and ">" not in text and "&" not in text
    assert json.loads(text) == {"name": "</script><script>alert(1)</script>", "m": "a & b"}


def test_texts_from_the_inputs_cannot_inject_markup(tmp_path):
    """A row named <script>alert(1)</script>.ase, messages and keyword paths with </td>:
    the page has exactly its own elements, and the texts come back unchanged from its data."""
    evil = "<script>alert(1)</script>.ase"
    message = 'texture file not found: x</td><td><img src=x onerror="alert(2)">'
    rows = [make_row(tmp_path, evil.replace(".ase", ".ma"), _record(
        evil.replace(".ase", ".ma"), input=evil,
        problems=[_problem(TEXTURE_MISSING, message), _problem("a.b</td>", message)],
        unhandled=[{"path": "GEOMOBJECT/</td><b>X", "count": 1, "first": evil + ":3"}]),
        None, False)]
    html = render(page_data(rows), "<out & folder>")
    assert "<script>alert(1)" not in html and "</td><td><img" not in html
    assert "<b>X" not in html and "<out & folder>" not in html
    assert "&lt;out &amp; folder&gt;" in html  # the title and header: escaped
    assert "GEOMOBJECT/&lt;/td&gt;&lt;b&gt;X" in html  # the totals' unhandled path
    parser = _Tags()
    parser.feed(html)
    names = [t for t, _ in parser.tags]
    assert names.count("script") == 2 and "img" in names and names.count("img") == 1
    assert not any(k.startswith("on") for _, attrs in parser.tags for k in attrs)
    row = _page_rows(html)[0]
    assert row["input"] == evil and row["key"] == "<script>alert(1)</script>.ma"
    assert (row["folder"], row["name"]) == ("<script>alert(1)<", "script>.ma")
    assert row["textures"] == [f"a.ase:3: {message}"]
    assert row["unhandled"][0]["path"] == "GEOMOBJECT/</td><b>X"


def test_the_page_allows_only_its_own_script(tmp_path):
    html = render(page_data([]), str(tmp_path))
    csp = unescape(re.search(r'http-equiv="Content-Security-Policy" content="([^"]+)"',
                             html).group(1))
    assert "default-src 'none'" in csp and "'unsafe-inline'" not in csp.split("script-src")[1]
    import base64
    import hashlib
    script = re.findall(r"<script>(.*?)</script>", html, re.S)[-1]
    digest = base64.b64encode(hashlib.sha256(script.encode()).digest()).decode()
    assert f"'sha256-{digest}'" in csp
    assert "http://" not in html and "https://" not in html  # offline: nothing fetched


# -- through the command line: records, rows, pictures ---------------------------------------

@pytest.fixture
def library(tmp_path: Path) -> Path:
    lib = make_library(tmp_path / "lib", SOURCES[:2])  # 4 files in d0/, d1/
    (lib / "d1" / "broken.ase").write_text(NOT_ASE)
    return lib


def _convert(*argv: str) -> int:
    return main(["convert", *argv, "-q"])


def test_a_batch_keeps_a_record_of_every_file_it_converted_or_failed(library, tmp_path):
    out = tmp_path / "out"
    assert _convert(str(library), "--out-dir", str(out)) == 1
    recs = {r["key"]: r for r in RecordStore(out).read_all()}
    assert sorted(recs) == ["d0/f0.ma", "d0/f2.ma", "d1/broken.ma", "d1/f1.ma", "d1/f3.ma"]
    assert recs["d1/broken.ma"]["status"] == "failed" and recs["d1/broken.ma"]["error"]
    assert recs["d0/f0.ma"]["stats"]["nodes"] > 0
    assert recs["d0/f0.ma"]["output_size"] == (out / "d0" / "f0.ma").stat().st_size
    assert Path(recs["d0/f0.ma"]["input_abs"]).is_absolute()


def test_a_batch_that_only_fails_leaves_a_new_folder_empty_unless_reported(tmp_path):
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "bad.ase").write_text(NOT_ASE)
    out = tmp_path / "out"
    assert _convert(str(tmp_path / "in"), "--out-dir", str(out)) == 1
    assert not out.exists() or not list(out.iterdir())
    assert _convert(str(tmp_path / "in"), "--out-dir", str(out), "--report") == 1
    assert [r["status"] for r in RecordStore(out).read_all()] == ["failed"]
    assert _page_rows((out / "report.html").read_text())[0]["key"] == "bad.ma"


def test_sceneconv_report_rebuilds_each_file_s_textures_from_the_records(tmp_path):
    """A Maya project's records keep every texture a file names (as written, where found,
    by which rule, its copy); ``sceneconv report OUT`` rebuilds the page's list of them
    without converting anything."""
    from support.textures import image

    tex = tmp_path / "tex"
    bricks = image(tex / "BRICKS.TGA")
    out = tmp_path / "out"
    src = Path(__file__).parent / "data" / "materials" / "face_materials.ase"
    assert _convert(str(src), "--out-dir", str(out), "--maya-project", "--texture-path",
                    str(tex)) == 0
    (rec,) = RecordStore(out).read_all()
    assert rec["key"] == "scenes/face_materials.ma" and len(rec["textures"]) == 6
    assert main(["report", str(out), "-q"]) == 0
    (row,) = _page_rows((out / "report.html").read_text())
    found = [t for t in row["texture_list"] if t["found"] is not None]
    assert found == [{"path": r"C:\Textures\Walls\bricks.tga", "rule": "case",
                      "found": bricks.as_posix(), "project_path": "sourceimages/BRICKS.TGA"}]
    assert len(row["texture_list"]) == 6 and row["texture_count"] == 5
    assert totals([row])["textures_found"] == 1


def test_report_needs_out_dir(library, tmp_path, capsys):
    assert main(["convert", str(library / "d0" / "f0.ase"), "--report"]) == 2
    assert "--report needs --out-dir" in capsys.readouterr().err
    assert not (library / "d0" / "f0.ma").exists()  # a usage error converts nothing


def test_report_of_a_folder_without_records_is_a_usage_error(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "no conversion records" in capsys.readouterr().err


def test_a_rerun_keeps_rows_and_redraws_only_changed_outputs(library, tmp_path, capsys):
    out = tmp_path / "out"
    _convert(str(library), "--out-dir", str(out), "--report")
    html = (out / "report.html").read_text()
    rows = {r["key"]: r for r in _page_rows(html)}
    assert sorted(rows) == ["d0/f0.ma", "d0/f2.ma", "d1/broken.ma", "d1/f1.ma", "d1/f3.ma"]
    assert rows["d1/broken.ma"]["status"] == "failed" and rows["d1/broken.ma"]["thumb"] is None
    for key in ("d0/f0.ma", "d1/f3.ma"):
        assert (out / rows[key]["thumb"]).is_file() and (out / rows[key]["preview"]).is_file()
    first_stats = rows["d0/f0.ma"]["stats"]

    # Nothing changed: the rows stay (from the records), nothing is drawn.
    assert build(out).drawn == 0
    # One input changed: that one is converted again and its row updated; the others keep
    # their rows. Its .ma is the same bytes (a keyword no plugin reads): not redrawn.
    with open(library / "d0" / "f2.ase", "a") as f:
        f.write("\n*SCENE_UNKNOWN_WORD 1\n")
    capsys.readouterr()
    main(["convert", str(library), "--out-dir", str(out), "--report"])
    err = capsys.readouterr().err
    assert "wrote " + str(out / "d0" / "f2.ma") in err
    assert re.search(r"report\.html  \(5 files, 0 picture\(s\) drawn", err)
    rows2 = {r["key"]: r for r in _page_rows((out / "report.html").read_text())}
    assert sorted(rows2) == sorted(rows) and rows2["d0/f0.ma"]["stats"] == first_stats
    assert any(u["path"] == "SCENE_UNKNOWN_WORD" for u in rows2["d0/f2.ma"]["unhandled"])
    assert not any(u["path"] == "SCENE_UNKNOWN_WORD" for u in rows2["d0/f0.ma"]["unhandled"])
    # Other settings: other outputs, each redrawn (the failed file has none).
    main(["convert", str(library), "--out-dir", str(out), "--report", "--up-axis", "z", "-j", "2"])
    assert re.search(r"report\.html  \(5 files, 4 picture\(s\) drawn", capsys.readouterr().err)
    # --force writes the same bytes again (new times): hashed, found the same, not redrawn.
    _convert(str(library), "--out-dir", str(out), "--force", "--up-axis", "z")
    assert build(out).drawn == 0
    # A .ma edited by hand is redrawn; a removed one is "missing", without a picture.
    ma = out / "d1" / "f1.ma"
    ma.write_text(ma.read_text() + "\n")
    (out / "d0" / "f0.ma").unlink()
    assert build(out).drawn == 1
    rows3 = {r["key"]: r for r in _page_rows((out / "report.html").read_text())}
    assert rows3["d0/f0.ma"]["status"] == "missing" and rows3["d0/f0.ma"]["thumb"] is None


def test_a_manifest_without_records_still_gives_rows(library, tmp_path):
    """A folder converted by a sceneconv that kept no records: rows without counts."""
    out = tmp_path / "out"
    _convert(str(library / "d0"), "--out-dir", str(out))
    shutil.rmtree(out / ".sceneconv" / "reports")
    built = build(out, jobs=2)
    assert (built.files, built.drawn) == (2, 2)
    rows = _page_rows((out / "report.html").read_text())
    assert [r["recorded"] for r in rows] == [False, False] and rows[0]["stats"] == {}
    assert rows[0]["thumb"] and rows[0]["status"] == "converted"


def test_a_ma_the_preview_cannot_read_is_marked_and_not_retried(library, tmp_path):
    out = tmp_path / "out"
    _convert(str(library / "d0"), "--out-dir", str(out))
    (out / "f0.ma").write_text("this is no Maya file {\n")
    built = build(out)
    assert (built.drawn, built.not_drawn) == (2, 1)
    rows = {r["key"]: r for r in _page_rows((out / "report.html").read_text())}
    assert rows["f0.ma"]["thumb"] is None and rows["f0.ma"]["picture_error"]
    assert rows["f2.ma"]["thumb"]
    assert build(out).drawn == 0  # (until it changes)


def test_the_page_is_readable_by_others(library, tmp_path):
    out = tmp_path / "out"
    _convert(str(library / "d0"), "--out-dir", str(out), "--report")
    umask = os.umask(0)
    os.umask(umask)
    assert (out / "report.html").stat().st_mode & 0o777 == 0o666 & ~umask
