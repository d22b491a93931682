"""Start-up: what ``sceneconv --version`` and a small conversion import.

A batch of small files pays the start-up per file, so the CLI imports what a run needs
when it needs it (see the sceneconv.cli docstring and benchmarks/startup.py). These tests
keep it so: each runs the CLI in a fresh interpreter and lists the modules it loaded.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

GOOD = Path(__file__).parent / "data" / "golden" / "group.ase"

_PROBE = """
import sys
start = set(sys.modules)  # what the interpreter's own start (site, .pth files) loaded
import sceneconv
from sceneconv.cli import main
before = sorted(sys.modules)
code = main(sys.argv[1:])
after = sorted(sys.modules)
import json
sys.stdout.flush()
print("\\n" + json.dumps({"code": code, "before": [m for m in before if m not in start],
                          "after": [m for m in after if m not in start]}))
"""


def _run(*argv: str) -> tuple[int, set[str], set[str], str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("FORCE_COLOR", "TTY_COMPATIBLE", "TTY_INTERACTIVE")}
    proc = subprocess.run([sys.executable, "-c", _PROBE, *argv], capture_output=True,
                          text=True, env=env, check=True)
    out, _, last = proc.stdout.rstrip("\n").rpartition("\n")
    doc = json.loads(last)
    return doc["code"], set(doc["before"]), set(doc["after"]), proc.stderr


def _loaded(modules: set[str], *names: str) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in names or m in names)


def test_importing_sceneconv_imports_no_core():
    _, before, _, _ = _run("--version")
    assert _loaded(before, "numpy", "pluggy", "rich", "sceneconv.core.convert",
                   "sceneconv.core.manager") == []


def test_version_loads_no_plugin_and_imports_nothing_heavy():
    code, _, after, _ = _run("--version")
    assert code == 0
    assert _loaded(after, "numpy", "pluggy", "rich", "email", "importlib.metadata",
                   "sceneconv.core.manager", "sceneconv.plugins") == []


def test_a_conversion_off_a_terminal_needs_no_rich(tmp_path):
    code, _, after, err = _run("convert", str(GOOD), "-o", str(tmp_path / "out.ma"))
    assert code == 0 and err.startswith("wrote ")
    assert "numpy" in after and "sceneconv.plugins.geometry" in after
    assert _loaded(after, "rich") == []


def test_the_lazy_package_attributes():
    import sceneconv
    from sceneconv.core import convert, errors, hookspecs, manager

    assert sceneconv.convert is convert.convert_file
    assert sceneconv.read_scene is convert.read_scene
    assert sceneconv.make_plugin_manager is manager.make_plugin_manager
    assert sceneconv.hookimpl is hookspecs.hookimpl
    assert (sceneconv.InputError, sceneconv.SceneconvError, sceneconv.UsageError) == (
        errors.InputError, errors.SceneconvError, errors.UsageError)
    assert set(sceneconv.__all__) <= set(dir(sceneconv))
    try:
        sceneconv.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("no AttributeError")


def test_the_collector_is_paused_for_the_start_up_only(tmp_path):
    """run() pauses the cyclic garbage collector while the CLI starts; it runs again,
    with the start-up's objects frozen, before the first file is read."""
    probe = """
import gc, sys
import sceneconv.cli as cli
real = cli._convert
def convert(*args):
    print(gc.isenabled(), gc.get_freeze_count() > 0, flush=True)
    return real(*args)
cli._convert = convert
sys.argv[1:] = ["convert", sys.argv[1], "-o", sys.argv[2], "-q"]
print(gc.isenabled(), flush=True)
cli.run()
"""
    out = tmp_path / "out.ma"
    proc = subprocess.run([sys.executable, "-c", probe, str(GOOD), str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["True", "True", "True"]
    assert out.exists()
    import gc

    assert gc.isenabled()  # (main() itself, as tests call it, leaves the collector alone)


# -- what one small conversion leaves unimported, and what the options that need it load ---

#: What converting one small file needs none of: the worker pool of -j (concurrent.futures,
#: multiprocessing), Dask, the .ma reader of --check, the renderer of --preview and rich
#: (nothing to style or draw).
NOT_FOR_A_SMALL_FILE = ("concurrent", "multiprocessing", "dask", "distributed", "sceneconv.maya",
                        "sceneconv.preview", "PIL", "rich")
#: Nor what only --out-dir, --json, --maya-project, --scheduler, a misspelt --ignore code or
#: SCENECONV_DEBUG use: the manifest's hashes and JSON (hashlib loads OpenSSL), the Maya
#: project, the farm, difflib's suggestions, tracebacks.
NOT_FOR_A_PLAIN_RUN = ("hashlib", "json", "difflib", "traceback", "sceneconv.batch.manifest",
                       "sceneconv.batch.records", "sceneconv.batch.project",
                       "sceneconv.batch.farm")


def test_a_small_conversion_imports_no_dask_helper_process_ma_reader_or_preview(tmp_path):
    code, _, after, err = _run("convert", str(GOOD), "-o", str(tmp_path / "out.ma"))
    assert code == 0 and err.startswith("wrote ")
    assert (tmp_path / "out.ma").read_text().startswith("//Maya ASCII")
    assert _loaded(after, *NOT_FOR_A_SMALL_FILE) == []
    assert _loaded(after, *NOT_FOR_A_PLAIN_RUN) == []


def test_the_options_that_need_them_import_them(tmp_path):
    """The same laziness seen from the other side: each of those modules is loaded when
    an option (or the input) needs it, so the test above can fail."""
    code, _, after, _ = _run("convert", str(GOOD), "-o", str(tmp_path / "c.ma"), "--check")
    assert code == 0 and "sceneconv.maya.check" in after
    code, _, after, _ = _run("info", str(GOOD))
    assert code == 0 and "rich.table" in after  # a table to draw
    code, _, after, _ = _run("convert", str(GOOD), "--out-dir", str(tmp_path / "lib"))
    assert code == 0 and {"hashlib", "json", "sceneconv.batch.manifest",
                          "sceneconv.batch.records"} <= after
    code, _, after, _ = _run("convert", str(GOOD), "--out-dir", str(tmp_path / "proj"),
                             "--maya-project")
    assert code == 0 and "sceneconv.batch.project" in after


def test_preview_imports_the_renderer(tmp_path):
    import importlib.util

    if importlib.util.find_spec("PIL") is None:
        import pytest

        pytest.skip("Pillow is not installed (sceneconv[preview])")
    code, _, after, _ = _run("convert", str(GOOD), "-o", str(tmp_path / "p.ma"), "--preview")
    assert code == 0 and (tmp_path / "p.png").stat().st_size > 0
    assert "sceneconv.preview" in after


def test_one_small_file_on_a_terminal_starts_no_live_display(tmp_path):
    """On a terminal the messages are styled (rich.console), but one small file draws no
    bar: rich.live and rich.progress stay unimported; a batch of two draws its bars."""
    import pty
    import select

    def on_a_terminal(*argv: str) -> set[str]:
        master, slave = pty.openpty()
        proc = subprocess.Popen([sys.executable, "-c", _PROBE, *argv], stderr=slave,
                                stdout=subprocess.PIPE, text=True,
                                env={**os.environ, "COLUMNS": "100"})
        os.close(slave)
        while select.select([master], [], [], 30)[0]:
            try:
                if not os.read(master, 65536):
                    break
            except OSError:  # the other side closed
                break
        out = proc.stdout.read()  # type: ignore[union-attr]
        assert proc.wait(timeout=60) == 0
        os.close(master)
        return set(json.loads(out.rstrip("\n").rpartition("\n")[2])["after"])

    after = on_a_terminal("convert", str(GOOD), "-o", str(tmp_path / "out.ma"))
    assert "rich.console" in after
    assert _loaded(after, "rich.live", "rich.progress") == []
    after = on_a_terminal("convert", str(GOOD), str(GOOD.with_name("hierarchy_mirror.ase")),
                          "--out-dir", str(tmp_path / "two"))
    assert {"rich.live", "rich.progress"} <= after


def test_animated_and_multi_material_files_do_not_import_numpy_ma(tmp_path):
    """numpy 2.4's np.unique imports numpy.ma on its first call (15-40 ms); the plugins use
    sceneconv.plugin.distinct, so neither animation nor sub-materials pay it."""
    import pytest

    probe = "import sys, numpy; print('numpy.ma' in sys.modules)"
    alone = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                           check=True).stdout.strip()
    if alone == "True":
        pytest.skip("this numpy imports numpy.ma on its own start (numpy 1.x)")
    data = Path(__file__).parent / "data"
    for src in (data / "animation" / "tcb.ase", data / "animation" / "linear.ase",
                data / "materials" / "face_materials.ase"):
        code, _, after, err = _run("convert", str(src), "-o", str(tmp_path / "out.ma"))
        assert code == 0, err
        assert "sceneconv.plugins.animation" in after
        assert "numpy.ma" not in after, src.name


def test_median_is_np_median_without_nan():
    import numpy as np

    from sceneconv.plugin import median

    rng = np.random.default_rng(8)
    for values in (rng.normal(size=41), rng.normal(size=40), rng.uniform(0, 180, (6, 7)),
                   np.array([3.0]), np.array([1.0, 2.0]), np.array([-0.0, 0.0]),
                   rng.integers(0, 5, 30).astype(float)):
        got = median(values)
        assert isinstance(got, float)
        assert got == float(np.median(values)) and np.signbit(got) == np.signbit(np.median(values))
    assert np.isnan(median(np.array([])))


def test_normals_checked_against_an_offset_do_not_import_numpy_ma(tmp_path):
    """np.median's NaN check imports numpy.ma on its first call (13 ms); the normals plugin's
    check of file normals against the object's offset uses sceneconv.plugin.median."""
    import pytest

    probe = "import sys, numpy; print('numpy.ma' in sys.modules)"
    alone = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                           check=True).stdout.strip()
    if alone == "True":
        pytest.skip("this numpy imports numpy.ma on its own start (numpy 1.x)")
    src = Path(__file__).parent / "data" / "normals" / "object_offset.ase"
    code, _, after, err = _run("convert", str(src), "-o", str(tmp_path / "out.ma"))
    assert code == 0, err
    assert "sceneconv.plugins.normals" in after
    assert "numpy.ma" not in after


def test_distinct_is_np_unique_without_nan():
    import numpy as np

    from sceneconv.plugin import distinct

    rng = np.random.default_rng(7)
    for values in (rng.integers(-5, 5, 40), rng.integers(0, 3, (6, 7)),
                   np.round(rng.normal(size=50), 1), np.array([], dtype=np.int64),
                   np.array([4.0]), np.array([-0.0, 0.0, 2.0])):
        got = distinct(values)
        assert got.dtype == values.dtype
        assert np.array_equal(got, np.unique(values))
