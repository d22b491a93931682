"""Fake installed distributions for plugin-host tests: a ``*.dist-info`` folder with
``METADATA`` and ``entry_points.txt`` next to the plugin's module, on ``sys.path``.

Test support only. ``importlib.metadata`` finds such a folder exactly as it finds a
pip-installed package, so sceneconv loads the plugin through its real entry-point code.
"""

from __future__ import annotations

import sys
from pathlib import Path


def install_fake_dist(root: Path, dist_name: str, version: str, entry_points: dict[str, str],
                      modules: dict[str, str], monkeypatch) -> Path:
    """Write ``modules`` (name -> source) and a dist-info for ``dist_name`` under ``root``,
    register ``entry_points`` (plugin name -> module) in the ``sceneconv`` group, and put
    ``root`` first on ``sys.path`` (undone by ``monkeypatch``)."""
    root.mkdir(parents=True, exist_ok=True)
    for name, source in modules.items():
        (root / f"{name}.py").write_text(source, encoding="utf-8")
    info = root / f"{dist_name.replace('-', '_')}-{version}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {dist_name}\nVersion: {version}\n", encoding="utf-8")
    lines = ["[sceneconv]"] + [f"{k} = {v}" for k, v in entry_points.items()]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(root))
    for name in modules:  # a fresh import per test
        monkeypatch.delitem(sys.modules, name, raising=False)
    return root
