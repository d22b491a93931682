"""Meshes written in batches (spilled out of memory) give the same scene, in a valid order.

A scene bigger than one batch (the geometry plugin's ``SPILL_BATCH_FACES``) has its mesh shapes written to
an anonymous temporary file batch by batch and their arrays released; the .ma then holds the
shapes after every other DAG node. Here the batch is made tiny, so every multi-mesh file of
the corpus and the sample are converted both ways and compared: the same statements, each
parent before its children, nothing left in the output folder but the output.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from sceneconv.core import atomic
from sceneconv.core.convert import convert_file
from support.corpus import CORPUS
from sceneconv.maya import parse_file, world_matrix
from sceneconv.plugins import geometry

SAMPLE = Path(__file__).resolve().parents[1] / "src" / "sceneconv" / "samples" / "sample_scene.ase"
FILES = [SAMPLE] + [CORPUS / rel for rel in ("assimp/models/ASE/anim2.ASE",
                                             "kgca/fbx/newMan.ASE",
                                             "gfootball/stadiums/goals.ase",
                                             "kgca/object/Turret.ASE")]


def _statements(path: Path) -> list[str]:
    """Each top-level statement with its attribute lines (the header comments left out);
    the lines of a later ``select -ne "node";`` block joined to that node's own block."""
    out: list[str] = []
    index: dict[str, int] = {}
    target: int | None = None
    for line in path.read_text().splitlines():
        if line.startswith("//"):
            continue
        if line.startswith("\t") and out:
            out[target if target is not None else -1] += "\n" + line
            continue
        target = None
        m = re.match(r'select -ne "([^"]+)";$', line)
        if m and m.group(1) in index:
            target = index[m.group(1)]
            continue
        m = re.match(r'createNode \w+(?: -s)? -n "([^"]+)"', line)
        if m:
            index[m.group(1)] = len(out)
        out.append(line)
    return out


@pytest.mark.parametrize("src", FILES, ids=lambda p: p.name)
def test_spilled_meshes_give_the_same_statements_parents_first(
        src: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if not src.exists():
        pytest.skip(f"corpus file {src} not found (the corpus lives in ../shared/corpus)")
    whole = tmp_path / "whole" / "out.ma"
    convert_file(src, whole)
    monkeypatch.setattr(geometry, "SPILL_BATCH_FACES", 1)  # a batch per mesh: all spilled
    spilled = tmp_path / "spilled" / "out.ma"
    report = convert_file(src, spilled)
    a, b = _statements(whole), _statements(spilled)
    assert sorted(a) == sorted(b)
    meshes = [s for s in b if s.startswith("createNode mesh ")]
    if len(meshes) > 1:
        # every shape after every transform: they were written out first and copied last
        last_transform = max(i for i, s in enumerate(b) if s.startswith("createNode transform "))
        assert min(b.index(m) for m in meshes) > last_transform
    created: set[str] = set()
    for s in b:  # a parent is created before any node that names it
        m = re.match(r'createNode \w+(?: -s)? -n "([^"]+)"(?: -p "([^"]+)")?', s)
        if m:
            assert m.group(2) is None or m.group(2) in created, s.splitlines()[0]
            created.add(m.group(1))
    assert sorted(p.name for p in spilled.parent.iterdir()) == ["out.ma"]  # no temp left
    assert report.ok


def test_spilled_meshes_stay_where_they_were(tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """Read back by the independent .ma reader: every mesh node has the same points and
    the same world matrix either way."""
    whole = tmp_path / "a.ma"
    convert_file(SAMPLE, whole)
    monkeypatch.setattr(geometry, "SPILL_BATCH_FACES", 1)
    spilled = tmp_path / "b.ma"
    convert_file(SAMPLE, spilled)
    ma_a, ma_b = parse_file(whole), parse_file(spilled)
    shapes = [n for n in ma_a.nodes.values() if n.type == "mesh"]
    assert len(shapes) == 3
    for shape in shapes:
        other = ma_b.node(shape.name)
        assert other.get("vt") == shape.get("vt")
        assert (world_matrix(ma_b, other.parent) == world_matrix(ma_a, shape.parent)).all()


def test_a_killed_runs_temporary_file_is_removed_by_the_next_run(tmp_path: Path) -> None:
    """SIGKILL during the final write leaves ``.sceneconv-<pid>-<random>.tmp`` (or, from
    earlier versions, ``.<name>.<pid>.<random>.tmp``); the next conversion into that
    folder removes it, and leaves a live process's file alone."""
    import subprocess
    import sys

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    stale = tmp_path / f".scene.ma.{dead}.abc123xy.tmp"
    stale.write_text("//Maya ASCII 2018 scene\n// cut short")
    stale_now = tmp_path / f".sceneconv-{dead}-abc123xy.tmp"
    stale_now.write_text("//Maya ASCII 2018 scene\n// cut short")
    live = tmp_path / f".other.ma.{os.getpid()}.zzz999aa.tmp"
    live.write_text("being written")
    unrelated = tmp_path / ".notes.tmp"
    unrelated.write_text("not ours")
    convert_file(SAMPLE, tmp_path / "scene.ma")
    assert not stale.exists() and not stale_now.exists()
    assert live.exists() and unrelated.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".notes.tmp", live.name, "scene.ma"]


def test_a_batch_into_one_folder_reads_the_folder_once_not_once_per_file(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Looking for killed runs' files reads the whole folder: done at every write, a batch
    of N files into one folder would read N² entries. A process looks at its first write
    into a folder, and again only once ``atomic.STALE_SCAN_SECONDS`` have passed."""
    scans: list[str] = []
    real = atomic.remove_stale_temporaries

    def counted(folder: Path) -> list[Path]:
        scans.append(str(folder))
        return real(folder)

    monkeypatch.setattr(atomic, "remove_stale_temporaries", counted)
    for k in range(5):
        atomic.write_atomic(tmp_path / f"out{k}.ma", "//Maya ASCII 2018 scene\n")
    assert scans == [str(tmp_path)]
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"out{k}.ma" for k in range(5)]
    # a long-running process (a pipeline service) looks again once the interval is over,
    # and then removes what a run killed meanwhile left behind
    import subprocess
    import sys

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    stale = tmp_path / f".out9.ma.{dead}.abc123xy.tmp"
    stale.write_text("cut short")
    monkeypatch.setattr(atomic, "STALE_SCAN_SECONDS", 0.0)
    atomic.write_atomic(tmp_path / "out5.ma", "//Maya ASCII 2018 scene\n")
    assert scans == [str(tmp_path)] * 2
    assert not stale.exists()


def test_the_reader_holds_one_copy_of_a_huge_block_while_it_is_handled(monkeypatch) -> None:
    """Once a top-level block is parsed, its segment's text is let go: while the block is
    handled only its lists' own text is alive (a 72 MB GEOMOBJECT held twice was most of
    a huge mesh's peak memory)."""
    import io
    import tracemalloc

    from sceneconv.core import reader

    monkeypatch.setattr(reader, "READ_CHUNK_CHARS", 1 << 16)
    rows = "".join(f"\t\t\t*MESH_VERTEX {i}\t{i % 97}.2500\t-{i % 89}.5000\t{i % 83}.0625\n"
                   for i in range(160_000))
    text = ("*3DSMAX_ASCIIEXPORT\t200\n*GEOMOBJECT {\n\t*NODE_NAME \"Big\"\n\t*MESH {\n"
            f"\t\t*MESH_VERTEX_LIST {{\n{rows}\t\t}}\n\t}}\n}}\n")
    grammar = reader.Grammar(bulk=frozenset({"MESH_VERTEX_LIST"}),
                             objects=frozenset({"GEOMOBJECT"}), containers=frozenset())
    stream = io.StringIO(text)
    tracemalloc.start()
    try:
        for block in reader.read_stream(stream, "big.ase", grammar=grammar):
            if block.keyword == "GEOMOBJECT":
                held = tracemalloc.get_traced_memory()[0]
                raw = block.children[1].children[0].raw
                assert raw is not None and len(raw) > 5_000_000
                assert held < 1.3 * len(raw), (held, len(raw))
    finally:
        tracemalloc.stop()


def test_a_huge_block_written_a_line_at_a_time_gives_the_same_bytes(
        tmp_path: Path, monkeypatch) -> None:
    """Blocks of ``STREAM_BLOCK_VALUES`` numbers or more are written a line at a time,
    their tables formatted as written (never their whole text at once, nor twice): the
    file is the one the joined text gives, spilled or not."""
    from sceneconv.core import nodeblock, writer

    for src in (SAMPLE, CORPUS / "kgca/object/Turret.ASE"):
        if not src.is_file():
            continue
        outs = []
        for values in (10**12, 0):  # every block joined; every block streamed
            monkeypatch.setattr(writer, "STREAM_BLOCK_VALUES", values)
            for spill in (None, 1):
                if spill:
                    monkeypatch.setattr(geometry, "SPILL_BATCH_FACES", spill)
                out = tmp_path / f"{values}-{spill}.ma"
                convert_file(src, out, None)
                outs.append(_statements(out))
            monkeypatch.undo()
        assert outs[0] == outs[2] and outs[1] == outs[3], src.name
        # Streamed tables formatted a few rows at a time (write_to's pieces): the same text.
        monkeypatch.setattr(writer, "STREAM_BLOCK_VALUES", 0)
        monkeypatch.setattr(nodeblock, "WRITE_PIECE_ROWS", 3)
        out = tmp_path / "pieces.ma"
        convert_file(src, out, None)
        monkeypatch.undo()
        assert _statements(out) == outs[0], src.name
