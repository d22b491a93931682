"""A headless Chromium for the report's tests and its README picture: Playwright driving
the system's Chromium (Debian's ``chromium``, installed by ``.ci/run``; no browser of
Playwright's own is downloaded)."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: The corpus of real ASE files beside the checkout (``../shared/corpus/ase``).
CORPUS = Path(__file__).resolve().parents[3] / "shared" / "corpus" / "ase"


def chromium() -> str | None:
    """The system Chromium's executable, or None."""
    for name in (os.environ.get("SCENECONV_CHROMIUM", ""), "chromium", "chromium-browser"):
        found = shutil.which(name) if name else None
        if found:
            return found
    return None


@contextmanager
def page(width: int = 1400, height: int = 900) -> Iterator[tuple[Any, list[str]]]:
    """A page of a headless Chromium, and the list its console errors and uncaught
    exceptions are collected in."""
    from playwright.sync_api import sync_playwright

    errors: list[str] = []
    with sync_playwright() as p:
        # (--no-sandbox: CI runs as root, where Chromium's sandbox refuses to start)
        browser = p.chromium.launch(executable_path=chromium(), headless=True,
                                    args=["--no-sandbox"])
        try:
            pg = browser.new_page(viewport={"width": width, "height": height})
            pg.on("console", lambda m: errors.append(f"console {m.type}: {m.text}")
                  if m.type == "error" else None)
            pg.on("pageerror", lambda e: errors.append(f"page error: {e}"))
            yield pg, errors
        finally:
            browser.close()


def wait_until(pg: Any, expression: str, seconds: float = 20.0) -> None:
    """Poll ``expression`` in the page until it is true. (Not Playwright's
    ``wait_for_function``: its polling evaluates the text with ``eval``, which the report's
    Content-Security-Policy refuses; ``evaluate`` goes through the debugger protocol.)"""
    import time

    deadline = time.monotonic() + seconds
    while not pg.evaluate(expression):
        if time.monotonic() > deadline:
            raise AssertionError(f"still false after {seconds} s: {expression}")
        time.sleep(0.05)
