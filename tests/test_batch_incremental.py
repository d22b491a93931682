"""Incremental batches: the --out-dir manifest converts only what changed, survives
SIGKILL at any moment, stops cleanly on SIGINT/SIGTERM, and bears several processes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sceneconv.cli import main
from support import posix
from support.batch import SLOW, SOURCES, make_library, outputs



@pytest.fixture
def library(tmp_path: Path) -> Path:
    """lib/ with 8 files in two folders (each source twice)."""
    return make_library(tmp_path / "lib", SOURCES[:4])


def _batch(capsys, *argv) -> dict:
    main(["convert", *argv, "--json", "-q"])
    return json.loads(capsys.readouterr().out)


def _statuses(doc: dict) -> dict[str, str]:
    return {Path(f["input"]).name: f["status"] for f in doc["files"]}


def test_a_second_run_converts_nothing(library, tmp_path, capsys):
    out = tmp_path / "out"
    first = _batch(capsys, str(library), "--out-dir", str(out))
    assert first["summary"]["converted"] == 8 and {f["reason"] for f in first["files"]} == {"new"}
    before = outputs(out)
    second = _batch(capsys, str(library), "--out-dir", str(out))
    assert second["summary"] == {**second["summary"], "converted": 0, "unchanged": 8}
    assert outputs(out) == before
    # the hashes the manifest gives are those of the files
    import hashlib
    for f in second["files"]:
        assert f["output_hash"] == "sha256:" + hashlib.sha256(Path(f["output"]).read_bytes()).hexdigest()


def test_one_changed_input_converts_that_one(library, tmp_path, capsys):
    out = tmp_path / "out"
    _batch(capsys, str(library), "--out-dir", str(out))
    touched = library / "d1" / "f3.ase"
    os.utime(library / "d0" / "f0.ase")  # a new time, the same bytes: still unchanged
    with open(touched, "a") as f:
        f.write("\n")
    doc = _batch(capsys, str(library), "--out-dir", str(out))
    converted = {n: f for n, f in _statuses(doc).items() if f == "converted"}
    assert list(converted) == ["f3.ase"]
    assert next(f["reason"] for f in doc["files"] if f["status"] == "converted") == "input changed"


def test_disabling_a_plugin_converts_everything_and_dry_run_says_why(library, tmp_path, capsys):
    out = tmp_path / "out"
    _batch(capsys, str(library), "--out-dir", str(out))
    before = outputs(out)
    plan = _batch(capsys, str(library), "--out-dir", str(out), "--disable", "light", "--dry-run")
    assert set(_statuses(plan).values()) == {"planned"}
    assert {f["reason"] for f in plan["files"]} == {"settings changed (plugins)"}
    assert outputs(out) == before  # a dry run writes nothing
    doc = _batch(capsys, str(library), "--out-dir", str(out), "--disable", "light")
    assert doc["summary"]["converted"] == 8
    assert _batch(capsys, str(library), "--out-dir", str(out), "--disable", "light")[
        "summary"]["unchanged"] == 8
    doc = _batch(capsys, str(library), "--out-dir", str(out), "--disable", "light",
                 "--up-axis", "z")
    assert {f["reason"] for f in doc["files"]} == {"settings changed (up_axis)"}


def test_an_edited_or_missing_output_is_converted_again(library, tmp_path, capsys):
    out = tmp_path / "out"
    _batch(capsys, str(library), "--out-dir", str(out))
    clean = outputs(out)
    edited = out / "d0" / "f2.ma"
    edited.write_text(edited.read_text() + "// an artist's edit\n")
    (out / "d1" / "f5.ma").unlink()
    doc = _batch(capsys, str(library), "--out-dir", str(out))
    reasons = {Path(f["input"]).name: f["reason"] for f in doc["files"] if f["status"] == "converted"}
    assert reasons == {"f2.ase": "output edited", "f5.ase": "output missing"}
    assert outputs(out) == clean
    forced = _batch(capsys, str(library), "--out-dir", str(out), "--force")
    assert forced["summary"]["converted"] == 8


def _start(library: Path, out: Path, *extra: str, slow: str = "0.3") -> subprocess.Popen:
    env = {**os.environ, "SCENECONV_TEST_SLOW": slow}
    return subprocess.Popen([sys.executable, "-m", "sceneconv", "convert", str(library),
                             "--out-dir", str(out), "--plugins-dir", str(SLOW), "--json", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _journal_lines(out: Path) -> int:
    try:
        return (out / ".sceneconv" / "manifest.jsonl").read_text().count("\n")
    except FileNotFoundError:
        return 0


def _wait_for(predicate, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def _clean_run(library: Path, tmp_path: Path) -> dict[str, bytes]:
    clean = tmp_path / "clean"
    proc = _start(library, clean, slow="0")
    proc.communicate(timeout=120)
    assert proc.returncode == 0
    return outputs(clean)


def test_sigkill_mid_batch_then_a_rerun_finishes_with_cleanoutputs(library, tmp_path):
    out = tmp_path / "out"
    proc = _start(library, out)
    _wait_for(lambda: _journal_lines(out) >= 3)
    proc.kill()  # SIGKILL: no handler runs
    proc.communicate(timeout=60)
    done = _journal_lines(out)
    assert 3 <= done < 8
    # a torn last line, as a power loss could leave, is ignored
    with open(out / ".sceneconv" / "manifest.jsonl", "a") as f:
        f.write('{"manifest": 1, "output": "d0/f')
    rerun = _start(library, out, slow="0")
    stdout, _ = rerun.communicate(timeout=120)
    assert rerun.returncode == 0
    doc = json.loads(stdout)
    # what was recorded is not converted again (at most the file whose rename came just
    # before the kill, unrecorded, is redone)
    assert doc["summary"]["unchanged"] >= done and doc["summary"]["converted"] <= 8 - done + 1
    assert outputs(out) == _clean_run(library, tmp_path)
    assert not [p for p in out.rglob("*.tmp")]  # no temporary file is left
    lines = (out / ".sceneconv" / "manifest.jsonl").read_text().splitlines()
    assert all(json.loads(line) for line in lines)  # compacted: the torn line is gone


def test_a_record_write_killed_midway_leaves_nothing_after_the_next_batch(
        library, tmp_path, capsys):
    """A writer killed while writing a report record leaves its temporary file in the
    records' folder; the next batch removes it, even when it writes no record there (every
    file unchanged). The record is written before the manifest line, so a file whose line
    is there has its record."""
    out = tmp_path / "out"
    first = _batch(capsys, str(library), "--out-dir", str(out))
    assert first["summary"]["converted"] == 8
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    records = out / ".sceneconv" / "reports"
    folders = sorted({p.parent for p in records.rglob("*.json")})
    stale = [f / f".sceneconv-{dead}-abc123xy.tmp" for f in folders]
    for p in stale:
        p.write_text('{"torn')
    again = _batch(capsys, str(library), "--out-dir", str(out))
    assert again["summary"]["unchanged"] == 8
    assert not [p for p in stale if p.exists()]
    keys = {json.loads(line)["output"] for line in
            (out / ".sceneconv" / "manifest.jsonl").read_text().splitlines()}
    assert {p.relative_to(records).with_suffix(".ma").as_posix()
            for p in records.rglob("*.json")} == keys


@posix.signals
@pytest.mark.parametrize("sig, code, jobs", [(signal.SIGTERM, 143, "1"), (signal.SIGINT, 130, "2")])
def test_a_signal_stops_cleanly_with_a_summary(sig, code, jobs, library, tmp_path):
    out = tmp_path / "out"
    proc = _start(library, out, "-j", jobs, slow="0.5")
    _wait_for(lambda: _journal_lines(out) >= 1)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code, stderr
    doc = json.loads(stdout)
    assert doc["stopped"] == sig.name and doc["exit_code"] == code
    assert doc["summary"]["cancelled"] > 0
    assert doc["summary"]["converted"] == _journal_lines(out)  # each finished file recorded
    assert f"stopped by {sig.name}" in stderr and "Traceback" not in stderr
    assert not [p for p in out.rglob("*.tmp")]
    rerun = _start(library, out, slow="0")
    again = json.loads(rerun.communicate(timeout=120)[0])
    assert again["summary"]["converted"] == doc["summary"]["cancelled"] + doc["summary"]["failed"]


def test_two_processes_on_one_output_folder(library, tmp_path):
    out = tmp_path / "out"
    procs = [_start(library, out, slow="0.1"), _start(library, out, "-j", "2", slow="0.1")]
    results = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [r[1] for r in results]
    for stdout, _ in results:
        assert json.loads(stdout)["summary"]["failed"] == 0
    assert outputs(out) == _clean_run(library, tmp_path)
    lines = (out / ".sceneconv" / "manifest.jsonl").read_text().splitlines()
    assert all(json.loads(line)["manifest"] == 1 for line in lines)
    third = _start(library, out, slow="0")
    assert json.loads(third.communicate(timeout=120)[0])["summary"]["converted"] == 0
