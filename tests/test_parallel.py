"""A second core changes nothing but the time: same bytes, same report, same errors.

The read-ahead child (reader + declared bulk-list parses) and the writer's shared work
are forced on for small files here (their size thresholds set to 0), and every result
is compared with the one-process conversion of the same file.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from support.corpus import CORPUS
from support.readahead_crash import child_dies_after

from sceneconv.core import forking, tuning
from sceneconv.core.convert import convert_file
from sceneconv.core.errors import InputError

DATA = Path(__file__).parent / "data"

pytestmark = pytest.mark.skipif(not forking.available(),
                                reason="no fork on this platform, or a single core")


#: How the read-ahead child shares the parses: all before sending each block; each block
#: sent at once, its parses shared out from both ends; or none (the parent parses). The
#: first two send every list text through the shared file (core/sharedtext.py), in a
#: file so small that the child keeps waiting for the parent to read it and emptying it.
MODES = {"ahead": (0, 0, 0), "shared": (10**9, 0, 0), "parent": (10**9, 10**12, 10**12)}


@pytest.fixture(params=sorted(MODES))
def eager(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    """Use the helper processes for any input and output, however small."""
    min_lead, split_chars, shared_text = MODES[request.param]
    monkeypatch.setattr(tuning, "READ_AHEAD_MIN_LEAD", min_lead)
    monkeypatch.setattr(tuning, "READ_AHEAD_SPLIT_CHARS", split_chars)
    monkeypatch.setattr(tuning, "SHARED_TEXT_MIN_CHARS", shared_text)
    monkeypatch.setattr(tuning, "SHARED_TEXT_MAX_BYTES", 2048)
    monkeypatch.setattr(tuning, "SHARED_FORMAT_MIN_VALUES", 0)
    monkeypatch.setattr(tuning, "SHARED_FORMAT_PIECE_VALUES", 50)
    monkeypatch.setattr(tuning, "SHARED_FILL_MIN_WORK", 0)


def _run(src: Path, dst: Path, **options: object) -> tuple[bytes | None, dict | str]:
    try:
        report = convert_file(src, dst, options=dict(options))
    except InputError as exc:
        return None, str(exc)
    d = report.to_dict()
    d.pop("seconds")
    d.pop("output")
    return dst.read_bytes(), d


def _inputs() -> list:
    files = sorted((DATA / "golden").glob("*.ase")) + sorted((DATA / "invalid").glob("*.ase"))
    files += sorted((DATA / "mesh_animation").glob("*.ase"))  # (parses scoped by path)
    if CORPUS.is_dir():
        files += sorted(p for p in CORPUS.rglob("*") if p.is_file()
                        and (p.suffix.lower() == ".ase" or p.name == "TestFormatDetection"))
    return [pytest.param(p, id=p.name) for p in files]


@pytest.mark.parametrize("src", _inputs())
def test_parallel_output_and_report_equal_one_process(src: Path, tmp_path: Path,
                                                      eager: None) -> None:
    alone = _run(src, tmp_path / "a" / "out.ma", parallel=False)
    shared = _run(src, tmp_path / "b" / "out.ma", parallel=True)
    assert shared == alone


@pytest.mark.parametrize("name", ["unreadable_number.ase", "stray_text.ase",
                                  "count_larger.ase", "nan_inf_coordinates.ase"])
def test_strict_mode_fails_at_the_same_place_with_read_ahead(name: str, tmp_path: Path,
                                                             eager: None) -> None:
    src = DATA / "invalid" / name
    alone = _run(src, tmp_path / "a" / "out.ma", parallel=False, strict=True)
    shared = _run(src, tmp_path / "b" / "out.ma", parallel=True, strict=True)
    assert alone[0] is None and shared == alone
    assert f"{name}:" in str(alone[1])


def test_a_child_that_dies_midway_is_replaced_by_the_parent(tmp_path: Path, eager: None,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    src = _big_enough()
    alone = _run(src, tmp_path / "a" / "out.ma", parallel=False)
    child_dies_after(3, monkeypatch)
    assert _run(src, tmp_path / "b" / "out.ma", parallel=True) == alone


def test_no_helper_process_outlives_a_conversion(tmp_path: Path, eager: None) -> None:
    src = _big_enough()
    _run(src, tmp_path / "ok.ma", parallel=True)
    bad = tmp_path / "bad.ase"
    text = src.read_text(encoding="utf-8", errors="replace")
    bad.write_text(text[: len(text) * 2 // 3] + "\n*MESH_VERTEX_LIST {\n*MESH_VERTEX 0 x 1 2\n}",
                   encoding="utf-8")
    _run(bad, tmp_path / "bad.ma", parallel=True, strict=True)
    with pytest.raises(ChildProcessError):
        os.waitpid(-1, os.WNOHANG)  # no child left, running or unreaped


def _big_enough() -> Path:
    """A file with several top-level objects (the sample shipped with the package)."""
    return Path(__file__).resolve().parents[1] / "src" / "sceneconv" / "samples" / "sample_scene.ase"


def test_no_helper_is_forked_beside_other_threads() -> None:
    import threading

    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        assert not forking.available()  # a lock held by that thread would stay held in a child
    finally:
        stop.set()
        other.join()
    assert forking.available()


# -- map_shared: the emit's and the writer's shared loops --------------------------------
def _where(x: int) -> tuple[int, int]:
    time.sleep(0.001)  # long enough that the child, forked meanwhile, gets a share
    return x * x, os.getpid()


def test_map_shared_splits_the_work_and_keeps_the_order() -> None:
    items = list(range(300))
    out = forking.map_shared(_where, items)
    assert [v for v, _ in out] == [x * x for x in items]
    pids = [p for _, p in out]
    me = os.getpid()
    assert me in pids and len(set(pids)) == 2  # both processes took a share...
    cut = pids.index(next(p for p in pids if p != me))
    assert set(pids[:cut]) == {me} and me not in pids[cut:]  # ...the parent's from the front


def test_map_shared_computes_what_a_dead_child_claimed() -> None:
    me = os.getpid()

    def dies_on_its_tenth(x: int) -> int:
        if os.getpid() != me and x < 290:
            os._exit(3)  # the child dies after claiming items it never delivers
        return -x

    assert forking.map_shared(dies_on_its_tenth, list(range(300))) == [-x for x in range(300)]


def _child_dies_holding_the_lock(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make a helper die at its first claim, with the shared lock held."""
    monkeypatch.setattr(tuning, "LOCK_PATIENCE_SECONDS", 0.05)
    me = os.getpid()
    real = forking.Claim.__enter__

    def child_dies_inside(self):  # type: ignore[no-untyped-def]
        entered = real(self)
        if os.getpid() != me:
            os._exit(3)  # with the lock held: the parent must not wait forever
        return entered

    monkeypatch.setattr(forking.Claim, "__enter__", child_dies_inside)


def test_map_shared_goes_on_alone_when_the_child_dies_holding_the_lock(
        monkeypatch: pytest.MonkeyPatch) -> None:
    _child_dies_holding_the_lock(monkeypatch)
    assert forking.map_shared(lambda x: x + 1, list(range(50))) == list(range(1, 51))


def test_read_ahead_goes_on_alone_when_the_child_dies_holding_the_lock(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    src = _big_enough()
    alone = _run(src, tmp_path / "a" / "out.ma", parallel=False)
    monkeypatch.setattr(tuning, "READ_AHEAD_MIN_LEAD", 10**9)  # every block's parses shared out
    monkeypatch.setattr(tuning, "READ_AHEAD_SPLIT_CHARS", 0)
    _child_dies_holding_the_lock(monkeypatch)
    assert _run(src, tmp_path / "b" / "out.ma", parallel=True) == alone


def test_a_mesh_animation_frames_lists_no_plugin_reads_are_not_parsed_ahead() -> None:
    """The read-ahead child runs the parses plugins declared, for the lists at the paths
    they declared them (``bulk_list(..., within=...)``): every list of the base mesh, and
    of each ``*MESH_ANIMATION`` frame only the vertices, the one list of a frame that
    the mesh-animation plugin parses (its faces only when they differ from the base's;
    its UVs and normals never). Parsing the rest would be work and pipe traffic for
    nothing, most of a frame's text."""
    from sceneconv.core.manager import make_plugin_manager
    from sceneconv.core.readahead import _scan
    from sceneconv.core.reader import read_blocks

    registry = make_plugin_manager().handler_registry()
    paths: dict[int, str] = {}

    def walk(block, parent: str) -> None:
        path = f"{parent}/{block.keyword}" if parent else block.keyword
        paths[id(block)] = path
        for child in block.children or ():
            walk(child, path)

    found: list[str] = []
    for block in read_blocks(DATA / "mesh_animation" / "morph.ase", grammar=registry.grammar):
        walk(block, "")
        calls, _ = _scan(block, registry.parses, registry.grammar.containers)
        found += [paths[id(b)] for b, _, _ in calls]
    frames = list(paths.values()).count("GEOMOBJECT/MESH_ANIMATION/MESH")
    assert frames >= 3
    assert found.count("GEOMOBJECT/MESH_ANIMATION/MESH/MESH_VERTEX_LIST") == frames
    assert {p for p in found if "MESH_ANIMATION" in p} == {
        "GEOMOBJECT/MESH_ANIMATION/MESH/MESH_VERTEX_LIST"}
    assert sorted(p for p in found if "MESH_ANIMATION" not in p) == sorted(
        f"GEOMOBJECT/MESH/{kw}" for kw in ("MESH_VERTEX_LIST", "MESH_FACE_LIST", "MESH_TVERTLIST",
                                           "MESH_TFACELIST", "MESH_NORMALS"))


def test_a_parse_declared_within_a_path_runs_for_lists_inside_groups_too() -> None:
    """``within`` names the path a list is dispatched under: a mesh inside ``*GROUP``
    is still ``GEOMOBJECT/MESH`` (a container's children have top-level paths), and a
    parse declared without ``within``, or under two scopes that both hold a list, runs
    once for it."""
    from sceneconv.core.blocks import Block
    from sceneconv.core.dispatch import HandlerRegistry
    from sceneconv.core.readahead import _scan

    def parse(block, problem):  # pragma: no cover - only declared, never run here
        return None

    registry = HandlerRegistry()
    registry.object("GROUP", container=True)
    registry.object("GEOMOBJECT")
    registry.bulk_list("MESH_VERTEX_LIST", parse, within="GEOMOBJECT/MESH")
    registry.bulk_list("MESH_VERTEX_LIST", parse)  # everywhere: the same call, made once
    registry.bulk_list("MESH_TVERTLIST", parse, within="GEOMOBJECT/MESH")

    def mesh(*lists: str) -> Block:
        return Block("MESH", "", 1, 1, "x", children=[
            Block(kw, "", 1, 1, "x", children=[], raw="") for kw in lists])

    group = Block("GROUP", '"g"', 1, 1, "x", children=[
        Block("GEOMOBJECT", "", 1, 1, "x", children=[mesh("MESH_VERTEX_LIST", "MESH_TVERTLIST")])])
    calls, _ = _scan(group, registry.parses, registry.containers)
    assert [b.keyword for b, _, _ in calls] == ["MESH_VERTEX_LIST", "MESH_TVERTLIST"]
    shape = Block("SHAPEOBJECT", "", 1, 1, "x", children=[mesh("MESH_VERTEX_LIST",
                                                              "MESH_TVERTLIST")])
    calls, _ = _scan(shape, registry.parses, registry.containers)
    assert [b.keyword for b, _, _ in calls] == [
        "MESH_VERTEX_LIST"]  # (declared everywhere too); the UVs only within GEOMOBJECT/MESH


def test_the_mesh_animated_benchmark_shape_converts_the_same_with_read_ahead(
        tmp_path: Path, eager: None) -> None:
    """``benchmarks/generate.py``'s mesh_animated shape (one top-level block holding the
    base mesh and complete frames with UVs and normals; the parses scoped by path):
    the same file and report with the helpers as alone, one blendShape target a frame."""
    import importlib.util

    from sceneconv.maya import parse_file

    spec = importlib.util.spec_from_file_location(
        "bench_generate", Path(__file__).parents[1] / "benchmarks" / "generate.py")
    assert spec and spec.loader
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    src = tmp_path / "mesh_animated.ase"
    frames = gen.gen_mesh_animated(src, 0.06, gen.DEFAULT_SEED)["frames"]
    alone = _run(src, tmp_path / "a" / "out.ma", parallel=False)
    shared = _run(src, tmp_path / "b" / "out.ma", parallel=True)
    assert shared == alone
    ma = parse_file(tmp_path / "b" / "out.ma")
    (blend,) = [n for n in ma.nodes.values() if n.type == "blendShape"]
    targets = {k for k in blend.attrs if k.startswith("it[0].itg[")}
    assert frames >= 2
    assert len({k.split(".itg[")[1].split("]")[0] for k in targets}) == frames


def test_big_strings_come_back_through_shared_memory_exactly_and_bounded(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """``send(obj, shared=True)``: the message's strings of ``SHARED_TEXT_MIN_CHARS`` or
    more travel through the shared file (ASCII, Latin-1 fallback characters, a lone
    surrogate: each the same string on arrival), and the file never holds much more than
    ``SHARED_TEXT_MAX_BYTES`` of texts the parent has not read: the child waits, then
    empties it (the parent here reads one message after the child sent several)."""
    from sceneconv.core.sharedtext import TextRing

    import multiprocessing

    monkeypatch.setattr(tuning, "SHARED_TEXT_MIN_CHARS", 100)
    monkeypatch.setattr(tuning, "SHARED_TEXT_MAX_BYTES", 10_000)
    texts = ["row 1.0000 2.0000\n" * 300, "Caf\xe9 \xc5ngstr\xf6m " * 40, "x\ud800y" * 60,
             "short"]
    messages = [[k, texts[k % 4], {"raw": texts[(k + 1) % 4]}] for k in range(40)]
    ring = TextRing.create(multiprocessing.get_context("fork").Lock())
    if ring is None:
        pytest.skip("no anonymous shared file (memfd_create) on this system")
    sizes: list[int] = []

    def work(send) -> None:
        for m in messages:
            send(m, shared=True)
        send(("end",))  # (an ordinary message after the shared ones)

    try:
        with forking.Child(work, ring=ring) as child:
            got = []
            for msg in child.messages():
                got.append(msg)
                sizes.append(os.fstat(ring.fd).st_size)
                time.sleep(0.002)  # a slow parent: the child must wait for room
        assert got == [*messages, ("end",)]
        largest = max(len(t.encode("utf-8", "surrogatepass")) for t in texts)
        assert max(sizes) <= tuning.SHARED_TEXT_MAX_BYTES + 2 * largest
    finally:
        ring.close()
