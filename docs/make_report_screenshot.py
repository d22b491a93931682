"""Regenerate docs/report.png, the README's picture of the HTML report.

    python3 docs/make_report_screenshot.py

It converts a copy of the test corpus (where tests/support/corpus.py finds it; a clone without
it gets a clear message) with
``sceneconv convert COPY --out-dir OUT --report`` into a temporary folder and takes a
screenshot of ``OUT/report.html`` in the system's headless Chromium (Playwright, as
tests/test_report_browser.py does; ``.ci/run`` installs both). The page's own header (the
temporary folder, the time) is shown as it was.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PICTURE = ROOT / "docs" / "report.png"
sys.path.insert(0, str(ROOT / "tests"))


def main() -> int:
    from sceneconv.cli import main as sceneconv
    from support.browser import CORPUS, page, wait_until

    if not CORPUS.is_dir():
        print(f"no corpus at {CORPUS}", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        lib, out = Path(tmp) / "corpus", Path(tmp) / "out"
        shutil.copytree(CORPUS, lib)
        if sceneconv(["convert", str(lib), "--out-dir", str(out), "--report", "-j", "2",
                      "-q"]) != 0:
            return 1
        with page(width=1400, height=980) as (pg, errors):
            pg.goto((out / "report.html").as_uri())
            pg.wait_for_selector("#files tbody tr.file-row")
            wait_until(pg, "Array.from(document.querySelectorAll('#files tbody img'))"
                           ".slice(0, 6).every(i => i.complete && i.naturalWidth > 0)")
            pg.screenshot(path=str(PICTURE))
            if errors:
                print("\n".join(errors), file=sys.stderr)
                return 1
    print(f"wrote {PICTURE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
