"""The mesh_animation plugin: *MESH_ANIMATION -> blendShape or switched frame meshes
(docs/plugins/mesh-animation.md).

What a user checks: played back in Maya, the mesh at each frame time of the file is that
frame's mesh, in world space. For constant topology the test evaluates the deformer the way
Maya does, base + sum_i w_i(t) * delta_i (the base from the intermediate ``Orig`` shape, the
deltas from ``ipt``/``ict``, the weights from the animation curves), and moves it by the
transform's world matrix; between two frames the mesh must move linearly. For changing
topology exactly one frame mesh is visible at any time, and it is the file's frame. The
expected vertices come from the test's own ASE reader (``support.ase_mini``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from sceneconv.core.convert import convert_file, read_scene
from sceneconv.core.manager import make_plugin_manager
from support import maya_attrs
from support.anim_eval import curves_by_node, evaluate
from support.ase_mini import read
from sceneconv.maya import MaFile, mesh_points, mesh_world_triangles, parse_file, world_matrix

DATA = Path(__file__).parent / "data" / "mesh_animation"
Z_TO_Y = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
TPF = 160.0


def _convert(src: Path, tmp_path: Path, **options):
    out = tmp_path / (src.stem + ".ma")
    report = convert_file(src, out, pm=make_plugin_manager(), options=options)
    return parse_file(out), report


def _source_frames(src: Path) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(frame, world vertices in Maya axes (V, 3), faces) of every frame, in time order."""
    obj = read(src).one("GEOMOBJECT")
    out = []
    for mesh in obj.one("MESH_ANIMATION").all("MESH"):
        verts = sorted((v.nums()[0], v.nums()[1:4]) for v in mesh.one("MESH_VERTEX_LIST").kids)
        faces = [[int(x) for x in re.findall(r"\b[ABC]:\s*(-?\d+)", f.args)]
                 for f in mesh.one("MESH_FACE_LIST").kids]
        out.append((mesh.one("TIMEVALUE").nums()[0] / TPF,
                    np.array([v for _, v in verts]) @ Z_TO_Y, np.array(faces)))
    return sorted(out, key=lambda f: f[0])


def _components(text: list[str]) -> np.ndarray:
    out = []
    for c in text:
        a, _, b = re.fullmatch(r"vtx\[(\d+(?::\d+)?)\]", c).group(1).partition(":")
        out.extend(range(int(a), int(b or a) + 1))
    return np.array(out)


def _deformed(ma: MaFile, shape: str, frames: np.ndarray) -> np.ndarray:
    """(K, V, 3) world points of ``shape``'s deformer output at ``frames``."""
    inputs = {dst: src for src, dst, _ in ma.connections}
    blend = inputs[f"{shape}.i"].split(".")[0]
    parts = inputs[f"{blend}.ip[0].ig"].split(".")[0]
    orig = inputs[f"{parts}.ig"].split(".")[0]
    assert ma.node(blend).type == "blendShape" and ma.node(parts).type == "groupParts"
    assert ma.node(orig).get("io") is True and ma.node(shape).get("io", False) is False
    base = mesh_points(ma.node(orig))
    curves = curves_by_node(ma).get(ma.node(blend).key, {})
    points = np.repeat(base[None], len(frames), axis=0)
    node = ma.node(blend)
    for key in node.attrs:
        m = re.fullmatch(r"it\[0\]\.itg\[(\d+)\]\.iti\[6000\]\.ipt", key)
        if not m:
            continue
        i = int(m.group(1))
        vals = node.get(key)
        rows = np.array(vals[1:], dtype=float).reshape(int(vals[0]), 4)
        assert (rows[:, 3] == 1).all()
        index = _components(node.get(f"it[0].itg[{i}].iti[6000].ict")[1:])
        weight = evaluate(curves[f"w[{i}]"], frames)
        points[:, index] += weight[:, None, None] * rows[None, :, :3]
    world = world_matrix(ma, ma.node(shape).parent)
    return np.einsum("kvi,ij->kvj", np.concatenate([points, np.ones(points.shape[:2] + (1,))],
                                                   axis=2), world)[:, :, :3]


@pytest.fixture(scope="module")
def morph(tmp_path_factory):
    return _convert(DATA / "morph.ase", tmp_path_factory.mktemp("morph"))


def test_blendshape_reproduces_every_frame_in_world_space(morph) -> None:
    ma, _ = morph
    frames = _source_frames(DATA / "morph.ase")
    times = np.array([f[0] for f in frames])
    got = _deformed(ma, "ClothShape", times)
    for (t, want, _), points in zip(frames, got):
        assert np.allclose(points, want, atol=1e-6), t


def test_blendshape_moves_linearly_between_frames_and_holds_beyond(morph) -> None:
    ma, _ = morph
    frames = _source_frames(DATA / "morph.ase")
    for (t0, a, _), (t1, b, _) in zip(frames, frames[1:]):
        for s in (0.25, 0.5, 0.8):
            got = _deformed(ma, "ClothShape", np.array([t0 + s * (t1 - t0)]))[0]
            assert np.allclose(got, (1 - s) * a + s * b, atol=1e-6), (t0, t1, s)
    assert np.allclose(_deformed(ma, "ClothShape", np.array([30.0]))[0], frames[-1][1], atol=1e-6)
    assert np.allclose(_deformed(ma, "ClothShape", np.array([-3.0]))[0], frames[0][1], atol=1e-6)


def test_base_keeps_uvs_normals_and_shading_on_the_visible_shape(morph) -> None:
    ma, _ = morph
    orig = ma.node("ClothShapeOrig")
    assert orig.get("uvst[0].uvsn") == "map1" and orig.has("n[0:23]")
    assert ("ClothShape.iog", "SkinSG.dsm") in [(s, d) for s, d, _ in ma.connections]
    assert not [d for s, d, _ in ma.connections if s.startswith("ClothShapeOrig.iog")]
    # Frame 0 equals the base: three targets for four frames.
    assert len(ma.nodes_of_type("animCurveTU")) == 3


def test_frame_lists_not_converted_are_reported(morph) -> None:
    _, report = morph
    assert "GEOMOBJECT/MESH_ANIMATION/MESH/MESH_NORMALS" in report.unhandled
    assert not [p for p in report.problems]


def test_changing_topology_switches_one_frame_mesh_on_at_a_time(tmp_path: Path) -> None:
    ma, report = _convert(DATA / "topology.ase", tmp_path)
    frames = _source_frames(DATA / "topology.ase")
    group = ma.node("Blob_frames")
    assert ma.nodes[group.parent].name == "Blob"
    meshes = [n for n in ma.children(group.key) if n.type == "transform"]
    assert len(meshes) == len(frames)
    assert ma.node("BlobShape").get("v") is False
    curves = curves_by_node(ma)
    probe = np.array([t for t, _, _ in frames] + [(a[0] + b[0]) / 2 for a, b in
                                                   zip(frames, frames[1:])] + [-1.0, 99.0])
    visible = np.array([evaluate(curves[m.key]["v"], probe) for m in meshes])  # (meshes, K)
    assert ((visible > 0.5).sum(axis=0) == 1).all()
    for k, (t, want, faces) in enumerate(frames):
        on = meshes[int(np.argmax(visible[:, k]))]
        shape = next(n for n in ma.children(on.key) if n.type == "mesh")
        tris = mesh_world_triangles(ma, shape.name)
        assert np.allclose(tris, want[faces], atol=1e-6), t
    assert not report.problems


def test_every_attribute_written_exists_on_its_node_type(morph, tmp_path: Path) -> None:
    assert maya_attrs.unknown_attributes(morph[0]) == []
    assert maya_attrs.unknown_attributes(_convert(DATA / "topology.ase", tmp_path)[0]) == []


def test_reading_without_writing_counts_the_frames_and_writes_nothing() -> None:
    ctx = read_scene(DATA / "morph.ase", pm=make_plugin_manager())  # sceneconv info
    assert ctx.report.stats["mesh_animation_frames"] == 4
    node = next(n for n in ctx.scene.nodes if n.name == "Cloth")
    assert "geometry.orig_shape" not in node.extras and not ctx.report.problems


def test_meshes_written_out_during_the_read_give_the_same_file(tmp_path: Path,
                                                               monkeypatch) -> None:
    from sceneconv.plugins import geometry

    topology = (DATA / "topology.ase").read_text()
    text = (DATA / "morph.ase").read_text() + topology[topology.index("*GEOMOBJECT"):]
    src = tmp_path / "both.ase"
    src.write_text(text)
    (tmp_path / "whole").mkdir()
    whole, _ = _convert(src, tmp_path / "whole")
    monkeypatch.setattr(geometry, "SPILL_BATCH_FACES", 1)  # every mesh written out at once
    (tmp_path / "spilled").mkdir()
    spilled, report = _convert(src, tmp_path / "spilled")
    assert report.ok and not report.problems
    assert sorted(whole.nodes) == sorted(spilled.nodes)
    assert sorted(whole.connections) == sorted(spilled.connections)
    frames = _source_frames(DATA / "morph.ase")
    got = _deformed(spilled, "ClothShape", np.array([f[0] for f in frames]))
    for (t, want, _), points in zip(frames, got):
        assert np.allclose(points, want, atol=1e-6), t


def test_unreadable_frame_count_is_repaired_not_fatal(tmp_path: Path) -> None:
    src = Path(__file__).parent / "data" / "invalid" / "mesh_animation_count_lies.ase"
    (tmp_path / "bad.ase").write_text(src.read_text().replace("*MESH_NUMVERTEX 7",
                                                              "*MESH_NUMVERTEX 1e999"))
    ma, report = _convert(tmp_path / "bad.ase", tmp_path)
    assert any("MESH_NUMVERTEX: expected an integer, found '1e999'" in p.message
               for p in report.problems)
    assert ma.node("Box01_blendShape").type == "blendShape"


def test_a_frame_with_other_faces_is_reported_and_its_vertices_kept(tmp_path: Path) -> None:
    text = (DATA / "morph.ase").read_text()
    last = text.rindex("*MESH_FACE 7:")  # the last frame's last face, corners turned round
    line_end = text.index("\n", last)
    text = text[:last] + text[last:line_end].replace("A: 4 B: 8 C: 7", "A: 8 B: 7 C: 4") + \
        text[line_end:]
    (tmp_path / "faces.ase").write_text(text)
    ma, report = _convert(tmp_path / "faces.ase", tmp_path)
    assert [p.message for p in report.problems] == [
        "frame 1600 of 'Cloth' connects its vertices differently from the base; its vertex"
        " positions are used"]
    frames = _source_frames(DATA / "morph.ase")
    got = _deformed(ma, "ClothShape", np.array([f[0] for f in frames]))
    for (t, want, _), points in zip(frames, got):
        assert np.allclose(points, want, atol=1e-6), t


def test_a_node_that_also_moves_is_reported_at_its_mesh_animation(tmp_path: Path) -> None:
    text = (DATA / "morph.ase").read_text()
    track = ('\t*TM_ANIMATION {\n\t\t*NODE_NAME "Cloth"\n\t\t*CONTROL_POS_TRACK {\n'
             "\t\t\t*CONTROL_POS_SAMPLE 0\t5.0\t-2.0\t1.0\n\t\t\t*CONTROL_POS_SAMPLE 1600\t5.0"
             "\t-2.0\t4.0\n\t\t}\n\t}\n")
    text = text.replace("\t*MATERIAL_REF 0\n", track + "\t*MATERIAL_REF 0\n", 1)
    (tmp_path / "moving.ase").write_text(text)
    _, report = _convert(tmp_path / "moving.ase", tmp_path)
    line = text.splitlines().index("\t*MESH_ANIMATION {") + 1
    assert [(p.line, p.col) for p in report.problems
            if "has a *TM_ANIMATION and a *MESH_ANIMATION" in p.message] == [(line, 2)]
