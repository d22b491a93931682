"""manager._scan_entry_points finds what importlib.metadata.entry_points finds.

The scan reads the installed distributions without importing importlib.metadata (a
start-up cost); these tests hold its answer - entry points, their order, which
distribution wins a name, each one's source and version - against importlib.metadata's
for the real environment and for fake distributions of the awkward kinds, and check that
what it does not handle sends the search to importlib.metadata.
"""

from __future__ import annotations

import importlib.machinery
import importlib.metadata as md
import sys
import warnings
import zipfile
from pathlib import Path

import pytest

from sceneconv.core import manager


def _reference() -> list[tuple]:
    """importlib.metadata's answer, as the manager used to compute it."""
    seen: dict[str, md.EntryPoint] = {}
    for ep in md.entry_points(group=manager.GROUP):
        seen.setdefault(ep.name, ep)
    out = []
    for ep in sorted(seen.values(), key=lambda e: e.name):
        name = ep.dist.metadata["Name"] or "unknown"
        out.append((ep.name, ep.value, ep.group, str(ep.dist._path),
                    ("built-in" if name == "sceneconv" else name), ep.dist.version or ""))
    return out


def _scanned() -> list[tuple]:
    cache: dict = {}
    return [(ep.name, ep.value, ep.group, str(getattr(ep, "path", None) or ep.dist._path),
             *manager._source(ep, cache)) for ep in manager._entry_points()]


def _dist(root: Path, folder: str, metadata: str | None, entry_points: str | None,
          metadata_file: str = "METADATA") -> Path:
    info = root / folder
    info.mkdir(parents=True)
    if metadata is not None:
        (info / metadata_file).write_text(metadata, encoding="utf-8")
    if entry_points is not None:
        (info / "entry_points.txt").write_text(entry_points, encoding="utf-8")
    return info


def test_the_installed_entry_points():
    manager._scan_entry_points()  # (no fallback needed here)
    assert _scanned() == _reference()
    assert {"scene", "hierarchy", "geometry"} <= {row[0] for row in _scanned()}


def test_fake_distributions_of_every_kind(tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    _dist(a, "sc_one-1.0.dist-info", "Metadata-Version: 2.1\nName: sc-one\nVersion: 1.0\n",
          "[console_scripts]\nx = y:z\n\n[sceneconv]\n# a comment\n  one   =  sc_one_mod  \n"
          "two=sc_one_mod:attr.sub [extra]\n")
    # the same distribution name, spelled otherwise, later on the path: hidden
    _dist(b, "SC.One-2.0.dist-info", "Name: SC.One\nVersion: 2.0\n", "[sceneconv]\none = other\n")
    # a later distribution naming a plugin again: the first one found wins
    _dist(b, "sc_three-0.1.dist-info", "Name: sc-three\nVersion: 0.1\n",
          "[sceneconv]\ntwo = late\nthree = sc_three\n")
    # continuation lines (a long License), headers in another case, a body
    _dist(b, "sc_four-4.dist-info",
          "Metadata-Version: 2.1\nLicense: line one\n        line two\n  \nNAME: Sc-Four\n"
          "version: 4\nName: ignored\n\nName: body\n", "[sceneconv]\nfour = m4\n")
    # an .egg-info folder with PKG-INFO; an empty Name
    _dist(b, "sc_five-5.egg-info", "Name: \nVersion: 5\n", "[sceneconv]\nfive = m5\n",
          metadata_file="PKG-INFO")
    # no Name at all (importlib.metadata warns: the scan asks it), CRLF line ends
    _dist(b, "sc_six-6.dist-info", "Version: 6\r\n", "[sceneconv]\r\nsix = m6\r\n")
    # entry points of other groups only; none at all; a group name as a value only
    _dist(b, "other-1.dist-info", "Name: other\nVersion: 1\n", "[other]\nsceneconv = x\n")
    _dist(b, "bare-1.dist-info", "Name: bare\nVersion: 1\n", None)
    (b / "file-1.egg-info").write_text("Name: file\nVersion: 1\n")
    (b / "not_a_dist").mkdir()
    monkeypatch.syspath_prepend(str(b))
    monkeypatch.syspath_prepend(str(a))
    with warnings.catch_warnings():  # (a missing Name: some versions warn)
        warnings.simplefilter("ignore", DeprecationWarning)
        reference = _reference()
        assert _scanned() == reference
    names = [row[0] for row in reference]
    assert [n for n in names if n in ("one", "two", "three", "four", "five", "six")] == [
        "five", "four", "one", "six", "three", "two"]


def test_loading_an_entry_point(tmp_path, monkeypatch):
    (tmp_path / "sc_load_mod.py").write_text("class A:\n    class B:\n        value = 42\n")
    _dist(tmp_path, "sc_load-1.dist-info", "Name: sc-load\nVersion: 1\n",
          "[sceneconv]\nmod = sc_load_mod\nattr = sc_load_mod:A.B\nextra = sc_load_mod [x]\n"
          "bad = not a value\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "sc_load_mod", raising=False)
    eps = {ep.name: ep for ep in manager._scan_entry_points()}
    ref = {ep.name: ep for ep in md.entry_points(group=manager.GROUP)}
    for name in ("mod", "attr", "extra"):
        assert eps[name].load() is ref[name].load()
    assert eps["attr"].load().value == 42
    with pytest.raises(AttributeError):
        ref["bad"].load()
    with pytest.raises(AttributeError):
        eps["bad"].load()


def test_a_zip_on_the_path_goes_to_importlib_metadata(tmp_path, monkeypatch):
    archive = tmp_path / "plugins.zip"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("sc_zip-1.dist-info/METADATA", "Name: sc-zip\nVersion: 1\n")
        z.writestr("sc_zip-1.dist-info/entry_points.txt", "[sceneconv]\nzipped = sc_zip\n")
    monkeypatch.syspath_prepend(str(archive))
    with pytest.raises(manager._Unusual):
        manager._scan_entry_points()
    assert "zipped" in [row[0] for row in _scanned()]
    assert _scanned() == _reference()


def test_another_distribution_finder_goes_to_importlib_metadata(monkeypatch):
    class Finder:
        @staticmethod
        def find_distributions(context=None):
            return iter(())

        @staticmethod
        def find_spec(*args, **kwargs):
            return None

    monkeypatch.setattr(sys, "meta_path", [*sys.meta_path, Finder])
    with pytest.raises(manager._Unusual):
        manager._scan_entry_points()
    assert _scanned() == _reference()
    assert importlib.machinery.PathFinder in sys.meta_path


def test_a_name_the_folder_does_not_give_goes_to_importlib_metadata(tmp_path, monkeypatch):
    _dist(tmp_path, "Upper-1.DIST-INFO", "Name: upper\nVersion: 1\n", "[sceneconv]\nup = m\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(manager._Unusual):
        manager._scan_entry_points()
    assert _scanned() == _reference()
