"""The --out-dir manifest's lock: portable (filelock, no fcntl of its own), exclusive
between processes, and what the journal holds after concurrent appends."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from sceneconv.batch.manifest import MANIFEST_VERSION, Manifest

_HOLD = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from sceneconv.batch.manifest import Manifest
    with Manifest(Path(sys.argv[1])).locked():
        print("held", flush=True)
        time.sleep(float(sys.argv[2]))
""")

_APPEND = textwrap.dedent("""
    import sys
    from pathlib import Path
    from sceneconv.batch.manifest import Manifest
    root = Path(sys.argv[1])
    m = Manifest(root)
    for i in range(int(sys.argv[3])):
        src = root / "in.ase"
        dst = root / f"{sys.argv[2]}-{i}.ma"
        dst.write_text("x")
        m.record(src, dst, "sha256:0", "sha256:1", {})
""")


def test_the_manifest_module_does_not_import_fcntl():
    source = Path(sys.modules[Manifest.__module__].__file__).read_text(encoding="utf-8")
    imported = {alias.name for node in ast.walk(ast.parse(source))
                if isinstance(node, (ast.Import, ast.ImportFrom))
                for alias in getattr(node, "names", [])} | {
        node.module for node in ast.walk(ast.parse(source)) if isinstance(node, ast.ImportFrom)}
    assert "fcntl" not in imported and "filelock" in imported  # (it picks flock or msvcrt)


def test_a_second_process_waits_for_the_lock(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", _HOLD, str(tmp_path), "1.0"],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        started = time.monotonic()
        with Manifest(tmp_path).locked():
            waited = time.monotonic() - started
    finally:
        holder.communicate(timeout=60)
    assert holder.returncode == 0
    assert waited >= 0.5, f"the lock was taken after {waited:.2f}s: not exclusive"


def test_concurrent_appends_are_all_kept_and_whole(tmp_path):
    (tmp_path / "in.ase").write_text("*3DSMAX_ASCIIEXPORT 200\n")
    n = 40
    procs = [subprocess.Popen([sys.executable, "-c", _APPEND, str(tmp_path), name, str(n)])
             for name in ("a", "b", "c")]
    for p in procs:
        assert p.wait(timeout=120) == 0
    lines = (tmp_path / ".sceneconv" / "manifest.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 3 * n
    recs = [json.loads(line) for line in lines]  # (no torn or interleaved line)
    assert {r["output"] for r in recs} == {f"{k}-{i}.ma" for k in "abc" for i in range(n)}
    m = Manifest(tmp_path)
    m.load()
    assert len(m.records) == 3 * n and all(
        r["manifest"] == MANIFEST_VERSION for r in m.records.values())
