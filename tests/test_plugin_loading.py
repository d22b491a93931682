"""Loading plugins without packaging them (``-p MODULE``, ``--plugins-dir DIR``), the refusal
to run from a source checkout that was never installed, and ``SCENECONV_DEBUG`` tracebacks.

The fixture plugins are in tests/data/plugins: ``sceneconv_test_*.py`` are loaded with ``-p``
(the folder is put on ``sys.path`` and ``PYTHONPATH``), ``folder/`` with ``--plugins-dir``.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.core import manager
from sceneconv.core.errors import PluginError, UsageError
from sceneconv.core.manager import make_plugin_manager
from support.fake_dist import install_fake_dist
from sceneconv.maya import parse_file

DATA = Path(__file__).parent / "data"
PLUGINS = DATA / "plugins"
FOLDER = PLUGINS / "folder"
GOLDEN = DATA / "golden"
MIRROR = GOLDEN / "hierarchy_mirror.ase"  # *PROP_MOTIONBLUR on line 46
#: The built-in that claims PROP_MOTIONBLUR, off where a test needs the keyword unclaimed.
NO_PROPS = ("--disable", "objectprops")
FIXTURE_MODULES = ("sceneconv_test_fileinfo", "sceneconv_test_broken", "sceneconv_test_crash")


@pytest.fixture
def on_path(monkeypatch):
    """tests/data/plugins importable here and in worker processes; fresh imports per test."""
    monkeypatch.syspath_prepend(str(PLUGINS))
    monkeypatch.setenv("PYTHONPATH", str(PLUGINS))
    for name in FIXTURE_MODULES:
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.delenv("SCENECONV_DEBUG", raising=False)
    return PLUGINS


def _unhandled(doc: dict) -> set[str]:
    return {u["path"] for u in doc["files"][0]["unhandled"]}


# -- -p MODULE --------------------------------------------------------------------------
def test_p_module_is_registered_and_writes_its_file_info(on_path, tmp_path, capsys):
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "-q",
                 "-p", "sceneconv_test_fileinfo"]) == 0
    assert parse_file(out).file_info["sceneconvTestStamp"] == "stamped"
    pm = make_plugin_manager(modules=["sceneconv_test_fileinfo"])
    assert pm.get_plugin("sceneconv_test_fileinfo") is sys.modules["sceneconv_test_fileinfo"]


def test_long_option_plugin_and_comma_separated_modules(on_path, tmp_path):
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "-q",
                 "--plugin", "sceneconv_test_fileinfo,sceneconv_test_fileinfo"]) == 0  # de-duplicated
    assert parse_file(out).file_info["sceneconvTestStamp"] == "stamped"


def test_p_plugin_options_are_in_convert_help_and_work(on_path, tmp_path, capsys):
    assert main(["convert", "--help", "-p", "sceneconv_test_fileinfo"]) == 0
    text = capsys.readouterr().out
    assert "plugin sceneconv_test_fileinfo" in text and "--test-stamp" in text
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "-q", "-p", "sceneconv_test_fileinfo",
                 "--test-stamp", "from the command line"]) == 0
    assert parse_file(out).file_info["sceneconvTestStamp"] == "from the command line"


def test_p_plugin_option_is_unknown_without_p(on_path, tmp_path, capsys):
    assert main(["convert", str(MIRROR), "-o", str(tmp_path / "o.ma"), "--test-stamp", "x"]) == 2


def test_disable_blocks_a_p_plugin_before_import(on_path, tmp_path, capsys):
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "-q", "-p", "sceneconv_test_fileinfo",
                 "--disable", "sceneconv_test_fileinfo"]) == 0
    assert "sceneconv_test_fileinfo" not in sys.modules
    assert "sceneconvTestStamp" not in parse_file(out).file_info
    assert main(["plugins", "--json", "-p", "sceneconv_test_fileinfo",
                 "--disable", "sceneconv_test_fileinfo"]) == 0
    entry = next(p for p in json.loads(capsys.readouterr().out)["plugins"]
                 if p["name"] == "sceneconv_test_fileinfo")
    assert entry["enabled"] is False and entry["reason"] == "disabled" and entry["source"] == "-p"


def test_broken_p_module_is_a_plugin_error_exit_3(on_path, tmp_path, capsys):
    with pytest.raises(PluginError, match="sceneconv_test_broken.*RuntimeError.*refuses to load"):
        make_plugin_manager(modules=["sceneconv_test_broken"])
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "-p", "sceneconv_test_broken"]) == 3
    err = capsys.readouterr().err
    assert "plugin error" in err and "-p sceneconv_test_broken" in err and "refuses to load" in err
    assert not out.exists()


@pytest.mark.parametrize("module", ["no_such_sceneconv_plugin", "no_such_pkg.plugin",
                                    "folder/motionblur.py", ".relative"])
def test_missing_or_malformed_p_module_is_a_usage_error(on_path, module, capsys):
    with pytest.raises(UsageError, match="-p "):
        make_plugin_manager(modules=[module])
    assert main(["plugins", "-p", module]) == 2
    assert "-p " in capsys.readouterr().err


def test_p_name_clashing_with_an_installed_plugin_is_a_usage_error(on_path, tmp_path,
                                                                   monkeypatch, capsys):
    install_fake_dist(tmp_path / "site", "sceneconv-stamp", "2.0",
                      {"sceneconv_test_fileinfo": "sceneconv_stamp_impl"},
                      {"sceneconv_stamp_impl": ""}, monkeypatch)
    with pytest.raises(UsageError, match="clashes"):
        make_plugin_manager(modules=["sceneconv_test_fileinfo"])
    assert main(["plugins", "-p", "sceneconv_test_fileinfo"]) == 2
    err = capsys.readouterr().err
    assert "-p sceneconv_test_fileinfo" in err
    assert "installed plugin 'sceneconv_test_fileinfo' (sceneconv-stamp)" in err


def test_p_of_an_installed_plugin_module_is_a_usage_error(capsys):
    assert main(["plugins", "-p", "sceneconv.plugins.light"]) == 2
    err = capsys.readouterr().err
    assert "plugin 'sceneconv.plugins.light' (-p)" in err
    assert "the file of the installed plugin 'light' (built-in)" in err


def test_jobs_2_workers_load_p_plugins(on_path, tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    shutil.copy(MIRROR, src / "a.ase")
    shutil.copy(GOLDEN / "group.ase", src / "b.ase")
    out = tmp_path / "out"
    assert main(["convert", str(src), "--out-dir", str(out), "-q", "-j", "2",
                 "-p", "sceneconv_test_fileinfo", "--test-stamp", "in a worker",
                 "--plugins-dir", str(FOLDER)]) == 0
    for name in ("a.ma", "b.ma"):
        ma = parse_file(out / name)
        assert ma.file_info["sceneconvTestStamp"] == "in a worker"
        assert ma.node("pluginsDirMotionBlur").type == "transform"
    assert parse_file(out / "a.ma").file_info["motionblurLines"] == "46"


# -- --plugins-dir DIR ------------------------------------------------------------------
def test_plugins_dir_file_claims_a_keyword_and_writes_a_node(tmp_path, capsys):
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "--json", *NO_PROPS]) == 0
    assert "GEOMOBJECT/PROP_MOTIONBLUR" in _unhandled(json.loads(capsys.readouterr().out))
    assert main(["convert", str(MIRROR), "-o", str(out), "--json", *NO_PROPS,
                 "--plugins-dir", str(FOLDER)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "GEOMOBJECT/PROP_MOTIONBLUR" not in _unhandled(doc)
    assert "motionblur" in doc["files"][0]["plugins"]
    ma = parse_file(out)
    assert ma.file_info["motionblurLines"] == "46"  # the handler saw the block's line
    assert ma.node("pluginsDirMotionBlur").type == "transform"


def test_plugins_dir_skips_underscore_and_non_py_files():
    pm = make_plugin_manager(plugins_dirs=[FOLDER])
    local = sorted(n for n, i in pm.infos.items() if i.source.startswith("--plugins-dir"))
    assert local == ["motionblur"]  # not _helper.py (it would raise), not notes.txt


def test_plugins_dir_modules_are_unique_per_folder(tmp_path):
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    (tmp_path / "one" / "same.py").write_text("WHERE = 'one'\n")
    (tmp_path / "two" / "same.py").write_text("WHERE = 'two'\n")
    first = make_plugin_manager(plugins_dirs=[tmp_path / "one"]).get_plugin("same")
    second = make_plugin_manager(plugins_dirs=[tmp_path / "two"]).get_plugin("same")
    assert (first.WHERE, second.WHERE) == ("one", "two")
    assert first.__name__ != second.__name__ and sys.modules[first.__name__] is first


def test_plugins_and_info_list_local_plugins_with_their_source(on_path, capsys):
    assert main(["plugins", "--json", "-p", "sceneconv_test_fileinfo",
                 "--plugins-dir", str(FOLDER)]) == 0
    by_name = {p["name"]: p for p in json.loads(capsys.readouterr().out)["plugins"]}
    assert by_name["sceneconv_test_fileinfo"]["source"] == "-p"
    assert by_name["motionblur"]["source"] == f"--plugins-dir {FOLDER}"
    assert by_name["motionblur"]["enabled"]
    assert by_name["motionblur"]["claims"] == ["GEOMOBJECT/PROP_MOTIONBLUR"]
    assert by_name["geometry"]["source"] == "built-in"
    assert main(["plugins", "--plugins-dir", str(FOLDER)]) == 0
    assert "--plugins-dir" in capsys.readouterr().out
    assert main(["info", str(MIRROR), "--json", "--plugins-dir", str(FOLDER)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"path": "GEOMOBJECT/PROP_MOTIONBLUR", "plugin": "motionblur"} in doc["handled"]


def test_disable_blocks_a_plugins_dir_plugin(tmp_path, capsys):
    out = tmp_path / "o.ma"
    assert main(["convert", str(MIRROR), "-o", str(out), "--json",
                 "--plugins-dir", str(FOLDER), "--disable", "motionblur", *NO_PROPS]) == 0
    assert "GEOMOBJECT/PROP_MOTIONBLUR" in _unhandled(json.loads(capsys.readouterr().out))
    assert "motionblurLines" not in parse_file(out).file_info


@pytest.mark.parametrize("make", [lambda t: t / "missing", lambda t: t / "file.py"])
def test_missing_plugins_dir_is_a_usage_error(tmp_path, make, capsys):
    (tmp_path / "file.py").write_text("")
    target = make(tmp_path)
    with pytest.raises(UsageError, match="--plugins-dir"):
        make_plugin_manager(plugins_dirs=[target])
    assert main(["convert", str(MIRROR), "-o", str(tmp_path / "o.ma"),
                 "--plugins-dir", str(target)]) == 2
    assert f"--plugins-dir {target}" in capsys.readouterr().err
    assert not (tmp_path / "o.ma").exists()


def test_broken_plugins_dir_file_is_a_plugin_error_naming_the_file(tmp_path, capsys):
    (tmp_path / "bad.py").write_text("import sceneconv\ndef broken(:\n")
    with pytest.raises(PluginError, match=r"bad\.py.*SyntaxError"):
        make_plugin_manager(plugins_dirs=[tmp_path])
    assert main(["plugins", "--plugins-dir", str(tmp_path)]) == 3
    assert str(tmp_path / "bad.py") in capsys.readouterr().err


def test_plugins_dir_name_clashing_with_a_built_in_is_a_usage_error(capsys):
    with pytest.raises(UsageError, match="clashes with the installed plugin 'geometry'"):
        make_plugin_manager(plugins_dirs=[PLUGINS / "clash"])  # geometry.py raises if imported
    assert main(["plugins", "--plugins-dir", str(PLUGINS / "clash")]) == 2
    err = capsys.readouterr().err
    assert str(PLUGINS / "clash" / "geometry.py") in err and "(built-in)" in err


def test_same_file_name_in_two_plugins_dirs_is_a_usage_error(capsys):
    assert main(["plugins", "--plugins-dir", str(FOLDER),
                 "--plugins-dir", str(PLUGINS / "folder2")]) == 2
    err = capsys.readouterr().err
    assert str(FOLDER / "motionblur.py") in err and str(PLUGINS / "folder2" / "motionblur.py") in err


def test_bad_hook_signature_is_a_plugin_error(tmp_path, capsys):
    (tmp_path / "wrongargs.py").write_text(
        "import sceneconv\n\n@sceneconv.hookimpl\ndef sceneconv_emit(scene, nosuchargument):\n"
        "    pass\n")
    assert main(["plugins", "--plugins-dir", str(tmp_path)]) == 3
    assert "wrongargs" in capsys.readouterr().err


# -- a source checkout that was never installed -----------------------------------------
def test_uninstalled_checkout_refuses_to_convert(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(manager, "_entry_points", lambda: [])  # no dist-info: no entry points
    out = tmp_path / "out.ma"
    assert main(["convert", str(MIRROR), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "built-in plugins are not registered" in err
    assert "python3 -m pip install -e ." in err and "pip install sceneconv" in err
    assert not out.exists() and "wrote" not in err
    assert main(["plugins"]) == 2
    with pytest.raises(UsageError, match="not registered"):
        make_plugin_manager()


def test_uninstalled_checkout_still_answers_version(monkeypatch, capsys):
    monkeypatch.setattr(manager, "_entry_points", lambda: [])
    assert main(["--version"]) == 0
    assert "sceneconv" in capsys.readouterr().out


def test_without_autoload_no_entry_points_are_needed(monkeypatch):
    monkeypatch.setattr(manager, "_entry_points", lambda: [])
    pm = make_plugin_manager(autoload=False, plugins=[("mine", object())])
    assert list(pm.infos) == ["mine"]


# -- SCENECONV_DEBUG --------------------------------------------------------------------
@pytest.mark.parametrize("debug", [False, True])
def test_debug_traceback_for_a_plugin_that_fails_to_load(on_path, monkeypatch, capsys, debug):
    if debug:
        monkeypatch.setenv("SCENECONV_DEBUG", "1")
    assert main(["plugins", "-p", "sceneconv_test_broken"]) == 3
    err = capsys.readouterr().err
    assert "refuses to load" in err
    assert ("Traceback" in err) is debug
    assert ("SCENECONV_DEBUG=1" in err) is not debug


@pytest.mark.parametrize("jobs", ["1", "2"])
@pytest.mark.parametrize("debug", [False, True])
def test_debug_traceback_for_a_plugin_that_crashes_converting(on_path, tmp_path, monkeypatch,
                                                              capsys, debug, jobs):
    if debug:
        monkeypatch.setenv("SCENECONV_DEBUG", "1")
    src = tmp_path / "in"
    src.mkdir()
    shutil.copy(MIRROR, src / "a.ase")
    shutil.copy(GOLDEN / "group.ase", src / "b.ase")
    out = tmp_path / "out"
    assert main(["convert", str(src), "--out-dir", str(out), "-j", jobs,
                 "-p", "sceneconv_test_crash"]) == 3
    err = capsys.readouterr().err
    assert "crashed on purpose" in err
    assert ("Traceback" in err) is debug
    assert not out.exists() or not list(out.iterdir())


@pytest.mark.parametrize("debug", [False, True])
def test_debug_traceback_for_an_internal_error(monkeypatch, capsys, debug):
    monkeypatch.delenv("SCENECONV_DEBUG", raising=False)
    if debug:
        monkeypatch.setenv("SCENECONV_DEBUG", "1")

    def boom(*args, **kwargs):
        raise RuntimeError("an internal bug")

    monkeypatch.setattr("sceneconv.cli._plugins", boom)
    assert main(["plugins"]) == 3  # an exit code even with the traceback, never a raise
    err = capsys.readouterr().err
    assert "internal error: RuntimeError: an internal bug" in err
    assert ("Traceback" in err) is debug
