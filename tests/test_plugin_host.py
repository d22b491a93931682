"""The plugin host: third-party plugins through real entry points, --disable/--enable,
usage errors, and the report of keyword paths no plugin handled.

Third-party plugins are installed as fake distributions (a ``*.dist-info`` folder on
``sys.path``, see support/fake_dist.py), so they go through ``importlib.metadata`` exactly
like a pip-installed package. The example plugin of docs/writing-plugins.md is one of them.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

import sceneconv
from sceneconv.cli import main
from sceneconv.core.errors import UsageError
from sceneconv.core.manager import ESSENTIAL, available_plugin_names, make_plugin_manager
from support.fake_dist import install_fake_dist
from sceneconv.maya import parse_file

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "sceneconv-shadows"
GOLDEN = Path(__file__).parent / "data" / "golden"
SPINE = ("scene", "hierarchy", "geometry")

OPT_IN_SOURCE = '''
"""An opt-in plugin: only registered when --enable-d."""
import sceneconv

SCENECONV_OPT_IN = True


@sceneconv.hookimpl
def sceneconv_register_handlers(register):
    register("GEOMOBJECT/PROP_MOTIONBLUR", lambda block, ctx: None)
'''


@pytest.fixture
def shadows(tmp_path, monkeypatch):
    """The documented example plugin, installed as distribution 'sceneconv-shadows' 1.0.0."""
    return install_fake_dist(
        tmp_path / "site", "sceneconv-shadows", "1.0.0", {"shadows": "sceneconv_shadows"},
        {"sceneconv_shadows": (EXAMPLE / "sceneconv_shadows.py").read_text()}, monkeypatch)


@pytest.fixture
def opt_in(tmp_path, monkeypatch):
    return install_fake_dist(tmp_path / "site2", "sceneconv-blur", "0.3", {"blur": "sceneconv_blur"},
                             {"sceneconv_blur": OPT_IN_SOURCE}, monkeypatch)


def _spine_and(*extra: str):
    keep = set(SPINE) | set(extra)
    return make_plugin_manager(disable=[n for n in available_plugin_names() if n not in keep])


# -- built-ins are entry points too ---------------------------------------------------------
def test_builtins_load_from_the_entry_point_group():
    pm = make_plugin_manager()
    for name in SPINE:
        assert pm.infos[name].source == "built-in"
        assert pm.infos[name].enabled
    assert set(SPINE) <= set(available_plugin_names())


# -- a third-party plugin through a real entry point ------------------------------------
def test_third_party_plugin_loads_and_runs(shadows, tmp_path):
    pm = _spine_and("shadows")
    info = pm.infos["shadows"]
    assert (info.source, info.version, info.enabled) == ("sceneconv-shadows", "1.0.0", True)
    src = GOLDEN / "hierarchy_mirror.ase"  # Fin: PROP_CASTSHADOW 1, PROP_RECVSHADOW 1
    report = sceneconv.convert(src, tmp_path / "out.ma", pm)
    assert "GEOMOBJECT/PROP_CASTSHADOW" not in report.unhandled
    assert "GEOMOBJECT/PROP_RECVSHADOW" not in report.unhandled
    ma = parse_file(tmp_path / "out.ma")
    shapes = [n for n in ma.nodes_of_type("mesh") if n.parent == ma.node("Fin").key]
    assert len(shapes) == 1, shapes
    fin = shapes[0]
    assert fin.get("mcsh") == 1 and fin.get("mrsh") == 1  # on the mesh shape, as Max wrote them
    declared = str(fin.added_attrs)  # declared with addAttr before use
    assert "maxCastShadow" in declared and "maxReceiveShadow" in declared
    assert sorted(pm.infos["shadows"].claims) == ["GEOMOBJECT/PROP_CASTSHADOW",
                                                   "GEOMOBJECT/PROP_MOTIONBLUR",
                                                   "GEOMOBJECT/PROP_RECVSHADOW"]


def test_third_party_plugin_in_plugins_listing(shadows, capsys):
    assert main(["plugins", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    entry = next(p for p in doc["plugins"] if p["name"] == "shadows")
    assert entry["source"] == "sceneconv-shadows" and entry["version"] == "1.0.0"
    assert entry["enabled"] and "GEOMOBJECT/PROP_CASTSHADOW" in entry["claims"]


def test_disable_blocks_before_import(shadows, tmp_path, capsys):
    out = tmp_path / "out.ma"
    code = main(["convert", str(GOLDEN / "hierarchy_mirror.ase"), "-o", str(out), "--json",
                 "--disable", "shadows"])
    assert code == 0
    assert "sceneconv_shadows" not in sys.modules  # never imported
    doc = json.loads(capsys.readouterr().out)
    unhandled = {u["path"] for u in doc["files"][0]["unhandled"]}
    if "GEOMOBJECT/PROP_CASTSHADOW" in unhandled:  # unless a built-in claims it too
        assert parse_file(out).node("Fin").get("mcsh") is None
    assert "mcsh" not in out.read_text()


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_json_lists_only_the_plugins_that_ran(shadows, opt_in, tmp_path, capsys, jobs):
    """files[].plugins: not a --disable-d plugin, nor an opt-in one left off (in this
    process and in -j worker processes alike)."""
    two = [str(GOLDEN / "hierarchy_mirror.ase"), str(GOLDEN / "group.ase")]
    code = main(["convert", *two, "--out-dir", str(tmp_path / "out"), "--json", "-j", jobs,
                 "--disable", "shadows,light"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    for entry in doc["files"]:
        assert set(SPINE) <= set(entry["plugins"])
        assert not {"shadows", "light", "blur"} & set(entry["plugins"]), entry["plugins"]
        assert entry["plugins"] == sorted(entry["plugins"])


def test_disabled_plugin_is_listed_as_disabled(shadows):
    pm = make_plugin_manager(disable=["shadows"])
    assert pm.infos["shadows"].enabled is False
    assert pm.infos["shadows"].reason == "disabled"


# -- opt-in plugins ----------------------------------------------------------------------
def test_opt_in_plugin_is_off_by_default(opt_in):
    pm = make_plugin_manager()
    info = pm.infos["blur"]
    assert info.enabled is False and info.opt_in and "enable" in info.reason
    assert pm.get_plugin("blur") is None


def test_enable_turns_on_an_opt_in_plugin(opt_in, tmp_path, capsys):
    pm = make_plugin_manager(enable=["blur"])
    assert pm.infos["blur"].enabled and pm.get_plugin("blur") is not None
    code = main(["convert", str(GOLDEN / "hierarchy_mirror.ase"), "-o", str(tmp_path / "o.ma"),
                 "--json", "--enable", "blur"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert "GEOMOBJECT/PROP_MOTIONBLUR" not in {u["path"] for u in doc["files"][0]["unhandled"]}
    assert "blur" in doc["files"][0]["plugins"]


# -- usage errors ------------------------------------------------------------------------
def test_unknown_plugin_name_is_a_usage_error(capsys):
    with pytest.raises(UsageError, match="unknown plugin 'nosuch'"):
        make_plugin_manager(disable=["nosuch"])
    assert main(["plugins", "--disable", "nosuch"]) == 2
    err = capsys.readouterr().err
    assert "unknown plugin 'nosuch'" in err and "geometry" in err  # lists the known names
    assert main(["plugins", "--enable", "nosuch"]) == 2


@pytest.mark.parametrize("name", ESSENTIAL)
def test_essential_plugin_cannot_be_disabled(name, capsys):
    with pytest.raises(UsageError, match="essential"):
        make_plugin_manager(disable=[name])
    assert main(["plugins", "--disable", name]) == 2
    assert "essential" in capsys.readouterr().err


def test_enable_and_disable_the_same_plugin(opt_in):
    with pytest.raises(UsageError, match="both enabled and disabled"):
        make_plugin_manager(disable=["blur"], enable=["blur"])


def test_comma_separated_names(capsys):
    assert main(["plugins", "--json", "--disable", "geometry,scene"]) == 2  # scene is essential
    capsys.readouterr()
    assert main(["plugins", "--json", "--disable", "geometry", "--disable", "hierarchy"]) == 2


# -- what no plugin handled --------------------------------------------------------------
def test_unhandled_report_content():
    """Known file, spine plugins only: exact paths, counts and first lines."""
    src = GOLDEN / "hierarchy_mirror.ase"
    ctx = sceneconv.read_scene(src, _spine_and())
    u = ctx.report.unhandled
    got = {p: (e.count, e.first_line) for p, e in u.items()}
    assert got == {
        "GEOMOBJECT/MESH/MESH_NUMTVERTEX": (1, 43),
        "GEOMOBJECT/MESH/MESH_NUMCVERTEX": (1, 44),
        "GEOMOBJECT/PROP_MOTIONBLUR": (1, 46),
        "GEOMOBJECT/PROP_CASTSHADOW": (1, 47),
        "GEOMOBJECT/PROP_RECVSHADOW": (1, 48),
        "GEOMOBJECT/WIREFRAME_COLOR": (1, 49),
    }


def test_unhandled_counts_repeats_and_summarises_subtrees(tmp_path):
    """A block nobody claims is reported with its whole subtree in full; the summary a
    person reads lists only the subtree's root."""
    src = tmp_path / "m.ase"
    src.write_text(
        "*3DSMAX_ASCIIEXPORT 200\n"          # 1
        "*MATERIAL_LIST {\n"                  # 2
        "\t*MATERIAL_COUNT 2\n"               # 3
        "\t*MATERIAL 0 {\n\t\t*MATERIAL_NAME \"a\"\n\t}\n"   # 4-6
        "\t*MATERIAL 1 {\n\t\t*MATERIAL_NAME \"b\"\n\t}\n"   # 7-9
        "}\n", encoding="ascii")
    ctx = sceneconv.read_scene(src, _spine_and())
    u = ctx.report.unhandled
    assert (u["MATERIAL_LIST"].count, u["MATERIAL_LIST"].first_line) == (1, 2)
    assert (u["MATERIAL_LIST/MATERIAL"].count, u["MATERIAL_LIST/MATERIAL"].first_line) == (2, 4)
    assert (u["MATERIAL_LIST/MATERIAL/MATERIAL_NAME"].count,
            u["MATERIAL_LIST/MATERIAL/MATERIAL_NAME"].first_line) == (2, 5)
    assert [r.path for r in ctx.report.unhandled_roots()] == ["MATERIAL_LIST"]


def test_unhandled_summary_on_stderr(tmp_path, capsys):
    src = GOLDEN / "hierarchy_mirror.ase"
    args = ["convert", str(src), "-o", str(tmp_path / "o.ma")]
    args += [x for n in available_plugin_names() if n not in SPINE for x in ("--disable", n)]
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "6 keyword path(s) no plugin handled" in err
    assert f"GEOMOBJECT/WIREFRAME_COLOR  x1  (first {src}:49)" in err


def test_claims_are_listed_per_plugin():
    pm = _spine_and()
    claims = dict(pm.handler_registry().claims())
    assert claims["GEOMOBJECT/MESH"] == "geometry"
    assert claims["GEOMOBJECT/MESH/MESH_VERTEX_LIST"] == "geometry"  # consumed child
    assert claims["GEOMOBJECT"] == "hierarchy"
    assert claims["SCENE"] == "scene"
