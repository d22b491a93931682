"""Installed plugins come from the ``sceneconv`` entry-point group, read through
``importlib.metadata``: what ``sceneconv plugins`` shows for them (name, source, version),
which one wins a name, how an entry point is loaded, and a plugin given twice.

Third-party plugins are fake distributions on ``sys.path`` (support/fake_dist.py), found
as a pip-installed package is.
"""

from __future__ import annotations

import importlib.metadata as md
import json
import sys
import zipfile
from pathlib import Path

import pytest

from sceneconv.cli import main
from support.fake_dist import install_fake_dist

DATA = Path(__file__).parent / "data"
MIRROR = DATA / "golden" / "hierarchy_mirror.ase"  # *PROP_CASTSHADOW on line 47
SHADOWS = (Path(__file__).resolve().parents[1] / "docs" / "examples" / "sceneconv-shadows"
           / "sceneconv_shadows.py")
BUILT_IN = ("scene", "hierarchy", "geometry", "light", "camera", "animation", "material", "uv",
            "color", "normals", "shape", "mesh_animation", "skeleton")


def _listed(capsys, *argv: str) -> dict[str, dict]:
    """``sceneconv plugins --json ARGV``: each plugin's entry, by name."""
    assert main(["plugins", "--json", *argv]) == 0
    return {p["name"]: p for p in json.loads(capsys.readouterr().out)["plugins"]}


def test_the_built_ins_are_listed_as_built_in_with_sceneconv_s_version(capsys):
    listed = _listed(capsys)
    assert set(BUILT_IN) <= set(listed)
    for name in BUILT_IN:
        assert (listed[name]["source"], listed[name]["version"]) == (
            "built-in", md.version("sceneconv")), name
        assert listed[name]["enabled"]


def test_a_third_party_distribution_s_plugins_carry_its_name_and_version(tmp_path,
                                                                        monkeypatch, capsys):
    install_fake_dist(tmp_path / "site", "sc-extra", "1.4.2",
                      {"extra_one": "sc_extra_mod", "extra_two": "sc_extra_mod:Plugin"},
                      {"sc_extra_mod": "class Plugin:\n    pass\n"}, monkeypatch)
    listed = _listed(capsys)
    for name in ("extra_one", "extra_two"):
        assert (listed[name]["source"], listed[name]["version"]) == ("sc-extra", "1.4.2")
    table = capsys.readouterr
    assert main(["plugins"]) == 0
    out = table().out
    assert "extra_one" in out and "sc-extra" in out and "1.4.2" in out


def test_the_first_distribution_on_the_path_wins_a_plugin_name(tmp_path, monkeypatch, capsys):
    install_fake_dist(tmp_path / "late", "sc-late", "9", {"twice": "sc_late_mod"},
                      {"sc_late_mod": ""}, monkeypatch)
    install_fake_dist(tmp_path / "early", "sc-early", "1", {"twice": "sc_early_mod"},
                      {"sc_early_mod": ""}, monkeypatch)  # (prepended: first on the path)
    assert _listed(capsys)["twice"]["source"] == "sc-early"


def test_a_plugin_in_a_zip_on_the_path_is_found(tmp_path, monkeypatch, capsys):
    archive = tmp_path / "plugins.zip"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("sc_zip_mod.py", "")
        z.writestr("sc_zip-1.0.dist-info/METADATA", "Name: sc-zip\nVersion: 1.0\n")
        z.writestr("sc_zip-1.0.dist-info/entry_points.txt", "[sceneconv]\nzipped = sc_zip_mod\n")
    monkeypatch.syspath_prepend(str(archive))
    monkeypatch.delitem(sys.modules, "sc_zip_mod", raising=False)
    assert (_listed(capsys)["zipped"]["source"], _listed(capsys)["zipped"]["version"]) == (
        "sc-zip", "1.0")


def test_a_broken_entry_point_is_a_plugin_error_naming_it(tmp_path, monkeypatch, capsys):
    install_fake_dist(tmp_path / "site", "sc-broken", "1", {"broken": "sc_no_such_module"},
                      {}, monkeypatch)
    assert main(["plugins"]) == 3
    err = capsys.readouterr().err
    assert "plugin 'broken' (sc-broken) failed to load" in err


# -- the same plugin given twice ---------------------------------------------------------
@pytest.fixture
def shadows(tmp_path, monkeypatch):
    """The documented example plugin installed (entry point 'shadows'), its file in site/."""
    return install_fake_dist(tmp_path / "site", "sceneconv-shadows", "1.0.0",
                             {"shadows": "sceneconv_shadows"},
                             {"sceneconv_shadows": SHADOWS.read_text()}, monkeypatch)


def test_an_installed_plugin_given_again_with_plugins_dir_is_a_usage_error(shadows, tmp_path,
                                                                          capsys):
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "--plugins-dir", str(shadows)]) == 2
    err = capsys.readouterr().err
    assert f"plugin 'sceneconv_shadows' (--plugins-dir {shadows})" in err
    assert "the installed plugin 'shadows' (sceneconv-shadows)" in err
    assert str(shadows / "sceneconv_shadows.py") in err
    assert not out.exists()


def test_an_installed_plugin_given_again_with_p_is_a_usage_error(shadows, tmp_path, capsys):
    assert main(["convert", str(MIRROR), "-o", str(tmp_path / "o.ma"),
                 "-p", "sceneconv_shadows"]) == 2
    err = capsys.readouterr().err
    assert "plugin 'sceneconv_shadows' (-p)" in err
    assert "the installed plugin 'shadows' (sceneconv-shadows)" in err


def test_a_plugin_given_once_writes_its_attributes_once(shadows, tmp_path, capsys):
    out = tmp_path / "o.ma"
    flags = MIRROR.read_text().count("*PROP_CASTSHADOW")
    assert flags >= 1
    assert main(["convert", str(MIRROR), "-o", str(out), "-q"]) == 0
    assert out.read_text().count('setAttr ".mcsh"') == flags  # one line per object
    # disabled as installed, it may come from the folder instead: still once
    assert main(["convert", str(MIRROR), "-o", str(out), "-q", "--disable", "shadows",
                 "--plugins-dir", str(shadows)]) == 0
    assert out.read_text().count('setAttr ".mcsh"') == flags
