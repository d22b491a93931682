"""The HTML report in a real headless browser (Chromium through Playwright): a copy of the
corpus converted with --report (one of its textures in a --texture-path folder), plus a
file that fails and one named ``<script>alert(1)</script>.ase``; the page loads without
console errors, has a row per file, filters by status, problem code and folder, sorts,
pages, its images load, and a file's details list its textures found and missing."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from sceneconv.cli import main
from support.browser import CORPUS, chromium, page, wait_until

pytest.importorskip("PIL")
pytest.importorskip("playwright", reason="the browser tests need Playwright (pip install -e '.[test]')")
if not CORPUS.is_dir():
    pytest.skip(f"no corpus at {CORPUS} (../shared/corpus beside the checkout)",
                allow_module_level=True)
if chromium() is None:
    pytest.skip("no Chromium on PATH (.ci/run installs Debian's chromium)",
                allow_module_level=True)
if sys.platform == "win32":
    pytest.skip("the test's file names (<, >) are not allowed on Windows", allow_module_level=True)

EVIL = "<script>alert(1)</script>.ase"  # (a folder "<script>alert(1)<", a file "script>.ase")
TEXTURE = "t_base1.bmp"
TURRET = "kgca/object/Turret.ma"


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> tuple[Path, int]:
    """OUT/report.html of the corpus (a copy) with a broken file and the evil name; and
    the number of files."""
    root = tmp_path_factory.mktemp("report")
    lib = root / "lib"
    shutil.copytree(CORPUS, lib)
    (lib / "broken").mkdir()
    (lib / "broken" / "not_ase.ase").write_text("this is not an ASE file\n")
    evil = lib / EVIL
    evil.parent.mkdir()
    shutil.copy(Path(__file__).parent / "data" / "golden" / "group.ase", evil)
    files = sum(1 for p in lib.rglob("*") if p.suffix.lower() == ".ase")
    # Turret.ASE's F:\Turret\Turret\Maps\T_Base1.bmp, found in another case
    textures = root / "textures"
    textures.mkdir()
    (textures / TEXTURE).write_bytes(b"BM")
    out = root / "out"
    main(["convert", str(lib), "--out-dir", str(out), "--report", "-j", "2", "-q",
          "--texture-path", str(textures)])
    assert (out / "report.html").is_file()
    return out / "report.html", files


def _keys(pg) -> list[str]:
    return pg.eval_on_selector_all("#files tbody tr.file-row", "rs => rs.map(r => r.dataset.key)")


def _column(pg, index: int) -> list[str]:
    return pg.eval_on_selector_all(
        "#files tbody tr.file-row", f"rs => rs.map(r => r.children[{index}].textContent)")


def _choose(pg, select: str, value: str) -> None:
    pg.select_option(select, value)


def test_the_report_in_a_browser(report):
    html, files = report
    with page() as (pg, errors):
        dialogs: list[str] = []
        pg.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))
        pg.goto(html.as_uri())
        pg.wait_for_selector("#files tbody tr.file-row")
        keys = _keys(pg)
        assert len(keys) == files == len(set(keys))
        assert pg.text_content("#shown") == f"{files} of {files} files"

        # The evil name is a row whose text is the name; nothing ran, nothing was injected.
        evil_key = EVIL.replace(".ase", ".ma")
        assert evil_key in keys
        row = pg.locator(f'#files tr.file-row[data-key="{evil_key}"]')
        assert row.locator(".name").text_content() == "script>.ma"
        assert row.locator(".folder").text_content() == "<script>alert(1)</"
        assert dialogs == []
        assert pg.evaluate("document.scripts.length") == 2

        # Status: the broken file alone is failed; every other row is converted.
        _choose(pg, "#f-status", "failed")
        assert _keys(pg) == ["broken/not_ase.ma"]
        _choose(pg, "#f-status", "converted")
        assert len(_keys(pg)) == files - 1
        _choose(pg, "#f-status", "")

        # Problem code: the rows with a missing texture are those whose count says so.
        _choose(pg, "#f-code", "material.texture-not-found")
        with_textures = _keys(pg)
        assert 0 < len(with_textures) < files
        heads = pg.eval_on_selector_all("#files thead th", "hs => hs.map(h => h.textContent)")
        textures = heads.index("missing textures")
        assert all(int(n) > 0 for n in _column(pg, textures))
        _choose(pg, "#f-code", "-")
        assert all(int(n) == 0 for n in _column(pg, heads.index("problems")))
        _choose(pg, "#f-code", "")

        # Folder: a folder's files and its subfolders' files, and no other.
        _choose(pg, "#f-folder", "assimp")
        shown = _keys(pg)
        assert shown and all(k.startswith("assimp/") for k in shown)
        assert len(shown) == sum(1 for k in keys if k.startswith("assimp/"))
        _choose(pg, "#f-folder", "")

        # Sorting: by faces, largest first, then the other way.
        faces = heads.index("faces")
        pg.click('#files th[data-sort="stat:faces"] button')
        values = [int(n) for n in _column(pg, faces)]
        assert values == sorted(values, reverse=True) and values[0] > values[-1]
        assert pg.get_attribute('#files th[data-sort="stat:faces"]', "aria-sort") == "descending"
        pg.click('#files th[data-sort="stat:faces"] button')
        assert [int(n) for n in _column(pg, faces)] == sorted(values)
        pg.click('#files th[data-sort="key"] button')
        assert _keys(pg) == sorted(keys)

        # Paging: 50 rows a page.
        pg.select_option("#f-size", "50")
        assert len(_keys(pg)) == min(50, files)

        # Every thumbnail loads (they load lazily: each is scrolled into view), the failed
        # file has none; a thumbnail opens the large preview.
        pg.select_option("#f-size", "1000")
        images = pg.locator("#files tbody img")
        assert images.count() == files - 1
        for i in range(images.count()):
            images.nth(i).scroll_into_view_if_needed()
        wait_until(pg, "Array.from(document.querySelectorAll('#files tbody img'))"
                       ".every(i => i.complete)")
        widths = pg.eval_on_selector_all("#files tbody img", "is => is.map(i => i.naturalWidth)")
        assert all(w > 0 for w in widths), widths
        images.first.click()
        wait_until(pg, "document.querySelector('#lightbox img').complete")
        assert pg.evaluate("document.querySelector('#lightbox img').naturalWidth") == 512
        assert pg.locator("#lightbox").get_attribute("hidden") is None
        pg.keyboard.press("Escape")

        # A row's details show its problems by code and its missing textures.
        _choose(pg, "#f-code", "material.texture-not-found")
        pg.locator("#files tr.file-row .toggle").first.click()
        assert "material.texture-not-found" in pg.text_content("#files tr.details")
        assert pg.locator("#files tr.details tr.texture-missing").count() > 0

        # ... and every texture the file names: the one found, how, and where.
        _choose(pg, "#f-code", "")
        pg.fill("#f-text", "Turret")
        pg.locator(f'#files tr.file-row[data-key="{TURRET}"] .toggle').click()
        found = pg.locator(f'#files tr.details[data-key="{TURRET}"] tr.texture-found')
        assert found.count() == 1
        assert found.locator(".t-path").text_content() == r"F:\Turret\Turret\Maps\T_Base1.bmp"
        assert found.locator(".t-rule").text_content() == "case"
        assert found.locator(".t-found").text_content().endswith("/textures/" + TEXTURE)
        missing = pg.locator(f'#files tr.details[data-key="{TURRET}"] tr.texture-missing')
        assert missing.count() == 11
        assert set(missing.locator(".t-rule").all_text_contents()) == {"not found"}
        assert errors == []
