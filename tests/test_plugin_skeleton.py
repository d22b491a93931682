"""The skeleton plugin on the real corpus: what becomes a joint, the hierarchy, the bind
pose, and every joint's world position and orientation at every source key.

The expected transforms come from ``support.ase_anim_ref`` (its own ASE parser and scipy
rotations, not the plugins' math); the written joints and curves are evaluated by
``support.anim_eval`` over ``sceneconv.maya`` (joint matrix ``S·RA·R·JO·T``, checked on
Maya's own files in ``test_joint_matrix_order_on_maya_files``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from support.anim_eval import curves_by_node, world_matrices
from support.ase_anim_ref import AseAnimation
from support.world_error import angle_deg
from support.corpus import CORPUS, convert, corpus
from sceneconv.maya import local_matrix, parse_file, world_matrix
from support.maya_attrs import unknown_attributes

Z_TO_Y = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
MAYA_CORPUS = CORPUS.parent / "ma" / "maya-usd"

# corpus file -> (joints expected, names that must be joints, names that must not be)
FILES = {
    "kgca/fbx/newMan.ASE": (67, ["Bip001", "Bip001 Pelvis", "Bip001 L Finger0Nub"],
                            ["Bip001 Footsteps", "FULL_MAX005"]),
    "assimp/models/ASE/MotionCaptureROM.ase": (30, ["Bip01", "Bip01 Kopf", "Bip01 KopfNub"],
                                               ["Bip01 Schritte"]),
    "kgca/object/Turret.ASE": (4, ["Bone18", "Bone19", "Bone05", "Bone13"],
                               ["Dummy01", "Barrels01"]),
}


@pytest.fixture(scope="module")
def converted(tmp_path_factory):
    cache: dict[str, tuple] = {}

    def get(rel: str):
        if rel not in cache:
            src = corpus(rel)
            ma, report = convert(src, tmp_path_factory.mktemp("skel"))
            cache[rel] = (ma, AseAnimation(src), curves_by_node(ma), report)
        return cache[rel]
    return get


def _by_ase_name(ma) -> dict[str, object]:
    out = {}
    for nd in ma.nodes.values():
        if nd.type in ("transform", "joint") and nd.get("aseName") is not None:
            out.setdefault(nd.get("aseName"), nd)
    return out


@pytest.mark.parametrize("rel", list(FILES))
def test_corpus_joints_and_hierarchy(rel: str, converted) -> None:
    ma, ref, _, _ = converted(rel)
    count, must, must_not = FILES[rel]
    names = _by_ase_name(ma)
    joints = [nd for nd in ma.nodes.values() if nd.type == "joint"]
    assert len(joints) == count
    for name in must:
        assert names[name].type == "joint", name
    for name in must_not:
        assert names[name].type != "joint", name
    for nd in joints:  # the source's parent, as the Maya parent
        want = ref.nodes[nd.get("aseName")].parent_name
        got = ma.nodes[nd.parent].get("aseName") if nd.parent is not None else None
        assert got == want, nd.name
        assert "r" not in nd.attrs and "sh" not in nd.attrs, nd.name  # rotate 0, no shear
        assert float(nd.get("radi")) > 0


def test_footsteps_stay_what_they_were(converted) -> None:
    ma, _, _, _ = converted("kgca/fbx/newMan.ASE")
    names = _by_ase_name(ma)
    foot = names["Bip001 Footsteps"]
    assert any(c.type == "locator" for c in ma.nodes.values() if c.parent == foot.key)


def test_bone_meshes_keep_their_world_place(converted) -> None:
    """MotionCaptureROM's Biped parts are meshes: each joint has a ``_geo`` child whose
    mesh lands where the source's vertices are."""
    ma, ref, _, _ = converted("assimp/models/ASE/MotionCaptureROM.ase")
    names = _by_ase_name(ma)
    geo = names["Bip01 Kopf.Mesh"]
    assert ma.nodes[geo.parent].get("aseName") == "Bip01 Kopf"
    assert np.allclose(local_matrix(geo), np.eye(4))
    shape = next(c for c in ma.nodes.values() if c.parent == geo.key and c.type == "mesh")
    pts = shape.array("vt", width=3)
    world = np.c_[pts, np.ones(len(pts))] @ world_matrix(ma, geo)
    src = _ase_vertices(corpus("assimp/models/ASE/MotionCaptureROM.ase"), "Bip01 Kopf")
    want = src @ Z_TO_Y[:3, :3]
    extent = float(np.abs(want).max())
    assert np.abs(world[:, :3] - want).max() <= 1e-4 * extent


def _ase_vertices(path: Path, name: str) -> np.ndarray:
    text = path.read_text(errors="replace")
    start = text.index(f'*NODE_NAME "{name}"')
    body = text[start:text.index("*MESH_FACE_LIST", start)]
    rows = [line.split()[2:5] for line in body.splitlines() if "*MESH_VERTEX " in line]
    return np.array(rows, dtype=float)


def test_bone_meshes_drop(tmp_path) -> None:
    ma, _ = convert(corpus("assimp/models/ASE/MotionCaptureROM.ase"), tmp_path,
                    bone_meshes="drop")
    joints = {nd.key for nd in ma.nodes.values() if nd.type == "joint"}
    assert joints
    assert not any(nd.type == "mesh" and nd.parent in joints for nd in ma.nodes.values())
    assert not any(nd.name.endswith("_geo") for nd in ma.nodes.values())


@pytest.mark.parametrize("rel", list(FILES))
def test_joint_world_transform_at_every_key(rel: str, converted) -> None:
    """Every joint, at the static frame and at every key time of the file, is where the
    source puts it.

    Turret's bones are exact (1e-10). The Biped files' NODE_TM rows have 4 decimals, so
    their parent-relative matrices carry a shear of ~1e-5 that a Maya joint cannot hold
    (Autodesk's joint node: "shear = 0"). The plugin drops it joint by joint against the
    parent as written, so orientations stay within the issue's 0.01 degrees (measured:
    newMan 0.0000, MotionCaptureROM 0.0017); every translate key is solved in the
    parent's world frame as written at that key, and a joint is keyed wherever its keyed
    ancestors are, so positions are the source's to rounding (measured: newMan 1.2e-9,
    MotionCaptureROM 1.1e-9 of the extent; 3.9e-5 and 2.7e-5 when keys were computed in
    the source parent's frame)."""
    ma, ref, index, _ = converted(rel)
    joints, worst_pos, worst_rot = _worst_joint_errors(ma, ref, index)
    print(f"{rel}: {joints} joints, worst position {worst_pos:.2e}"
          f" of the extent, {worst_rot:.5f} deg")
    assert worst_pos <= 1e-5
    assert worst_rot <= 0.01


def _worst_joint_errors(ma, ref, index) -> tuple[int, float, float]:
    """(joints, worst position relative to the extent, worst angle in degrees) over every
    joint at the static frame and at every key time of the file."""
    extent = max(float(np.abs(n.world0[3, :3]).max()) for n in ref.nodes.values())
    times = sorted({0.0, ref.start, *[float(t) for n in ref.animated() for t in n.key_times]})
    ticks = np.array(times)
    cache: dict = {}
    worst_pos = worst_rot = 0.0
    joints = [nd for nd in ma.nodes.values() if nd.type == "joint"]
    for nd in joints:
        node = ref.nodes[nd.get("aseName")]
        got = world_matrices(ma, nd.key, ticks / ref.tpf, index, cache)
        for k, t in enumerate(ticks):
            want = Z_TO_Y.T @ ref.world(node, float(t)) @ Z_TO_Y
            worst_pos = max(worst_pos, float(np.abs(got[k][3, :3] - want[3, :3]).max()) / extent)
            worst_rot = max(worst_rot, angle_deg(got[k], want))
    return len(joints), worst_pos, worst_rot


def test_joint_translate_keys_keeps_only_the_source_keys(tmp_path) -> None:
    """``--joint-translate keys``: a lighter rig (translate curves only where the source
    has position keys), its joints off by the NODE_TMs' rounding only (< 1e-4 of the
    extent; exact: ~1e-9)."""
    src = corpus("kgca/fbx/newMan.ASE")
    exact, _ = convert(src, tmp_path / "exact")
    keys, _ = convert(src, tmp_path / "keys", joint_translate="keys")

    def translate_curves(ma) -> int:
        return sum(1 for nd in ma.nodes.values() if nd.type == "animCurveTL")

    assert translate_curves(keys) < translate_curves(exact) / 2
    _, worst_pos, worst_rot = _worst_joint_errors(keys, AseAnimation(src), curves_by_node(keys))
    assert 1e-7 < worst_pos <= 1e-4 and worst_rot <= 0.01


@pytest.mark.parametrize("rel", list(FILES))
def test_bind_pose_is_the_static_frame(rel: str, converted) -> None:
    """``.bps`` and the dagPose's world matrices are the joints' world matrices as
    written (rotate 0); the dagPose lists every joint and parent links are consistent."""
    ma, _, _, _ = converted(rel)
    poses = [nd for nd in ma.nodes.values() if nd.type == "dagPose"]
    assert len(poses) == 1
    pose = poses[0]
    members = {}
    for src, dst, _ in ma.connections:
        if dst.startswith(f"{pose.name}.m["):
            members[int(dst.split("[")[1].rstrip("]"))] = ma.node(src.split(".")[0])
    joints = [nd for nd in ma.nodes.values() if nd.type == "joint"]
    assert {j.key for j in joints} <= {m.key for m in members.values()}
    for j in joints:
        bps = np.array(j.get("bps"), dtype=float).reshape(4, 4)
        assert np.allclose(bps, world_matrix(ma, j), atol=2e-4 * max(1.0, np.abs(bps).max()))
    assert any(k.startswith("g[") for k in pose.attrs) and pose.get("bp") is True


def test_no_unknown_attributes(converted) -> None:
    for rel in FILES:
        ma = converted(rel)[0]
        assert unknown_attributes(ma) == [], rel


def test_disable_skeleton_restores_the_old_output(tmp_path) -> None:
    """With the plugin disabled, the output is what the converter wrote without it: no
    joint, and every node a transform (the hierarchy and animation plugins' joint rules
    only act on joints)."""
    from sceneconv.core.convert import convert_file
    from sceneconv.core.manager import make_plugin_manager
    src = corpus("kgca/fbx/newMan.ASE")
    out = tmp_path / "off.ma"
    convert_file(src, out, pm=make_plugin_manager(disable=("skeleton",)))
    text = out.read_text()
    assert "createNode joint" not in text and ".jo" not in text and "dagPose" not in text


@pytest.mark.skipif(not MAYA_CORPUS.is_dir(), reason=f"Maya corpus not found at {MAYA_CORPUS}")
def test_joint_matrix_order_on_maya_files() -> None:
    """MA §3.1's joint matrix ``S·RA·R·JO·(IS)·T`` reproduces the ``.bps`` world matrices
    Maya itself saved (bindTransformsExport.ma: joints c, d, e under transforms a, b;
    blendShapesExport.ma: joint2 with a jointOrient); jointOrient before rotate does not."""
    ma = parse_file(MAYA_CORPUS / "bindTransformsExport.ma")
    for name in ("c", "d", "e"):
        nd = ma.node(name)
        bps = np.array(nd.get("bps"), dtype=float).reshape(4, 4)
        assert np.allclose(world_matrix(ma, nd), bps, atol=1e-6), name
    c = ma.node("c")
    r = np.radians(np.array(c.get("r"), dtype=float))
    jo = np.radians(np.array(c.get("jo"), dtype=float))
    from scipy.spatial.transform import Rotation
    # row-vector matrices: R_row = R_col.T; xyz order applies X first
    rot = Rotation.from_euler("xyz", r).as_matrix().T
    ori = Rotation.from_euler("xyz", jo).as_matrix().T
    swapped = np.eye(4)
    swapped[:3, :3] = np.diag(np.array(c.get("s"), dtype=float)) @ ori @ rot
    swapped[3, :3] = np.array(c.get("t"), dtype=float)
    parent = world_matrix(ma, ma.nodes[c.parent])
    bps = np.array(c.get("bps"), dtype=float).reshape(4, 4)
    assert not np.allclose(swapped @ parent, bps, atol=1e-3)


def test_skeleton_match_adds_nodes_by_name(tmp_path) -> None:
    ma, report = convert(corpus("kgca/object/Turret.ASE"), tmp_path,
                         skeleton_match=r"^Dummy0[35]$")
    names = _by_ase_name(ma)
    assert names["Dummy03"].type == "joint" and names["Dummy05"].type == "joint"
    assert names["Dummy01"].type == "transform"
    assert report.stats["joints"] == 6  # the 4 bones and the 2 matched
    # Dummy05 is Dummy03's ancestor: a joint chain with a non-joint in between stays as is
    assert not any(c.type == "locator" for c in ma.nodes.values()
                   if c.parent in (names["Dummy03"].key, names["Dummy05"].key))


def test_bad_skeleton_match_is_a_clear_error(tmp_path) -> None:
    import sceneconv
    with pytest.raises(sceneconv.InputError, match="--skeleton-match"):
        convert(corpus("kgca/object/Turret.ASE"), tmp_path, skeleton_match="([")


def test_a_bone_mesh_takes_the_states_that_follow_the_mesh_and_leaves_the_others() -> None:
    """A Biped part's mesh moves to ``<joint>_geo`` (while the file is read): a third-party
    plugin's typed state about the mesh (``follows_mesh``) goes with it; one about the
    node stays on the joint, as do the shared extras that are not the mesh's."""
    from dataclasses import dataclass
    from types import SimpleNamespace
    from typing import ClassVar

    from sceneconv.core.convert import read_scene
    from sceneconv.core.manager import make_plugin_manager
    from sceneconv.plugin import hookimpl

    @dataclass
    class MeshNote:
        follows_mesh: ClassVar[bool] = True
        faces: int = -1

    @dataclass
    class NodeNote:
        name: str = ""

    def note(block, ctx) -> None:  # type: ignore[no-untyped-def]
        ctx.node.state(MeshNote).faces = ctx.node.mesh.num_faces
        ctx.node.state(NodeNote).name = ctx.node.name

    @hookimpl
    def sceneconv_register_handlers(register):  # type: ignore[no-untyped-def]
        register("GEOMOBJECT/MESH", note, after="geometry")

    pm = make_plugin_manager(plugins=[("probe", SimpleNamespace(
        sceneconv_register_handlers=sceneconv_register_handlers))])
    ctx = read_scene(corpus("assimp/models/ASE/MotionCaptureROM.ase"), pm)
    by_name = {n.name: n for n in ctx.scene.nodes}
    joint, geo = by_name["Bip01 Kopf"], by_name["Bip01 Kopf.Mesh"]
    assert joint.dag_type == "joint" and geo.parent is joint and geo.mesh is not None
    assert geo.state(MeshNote).faces == geo.mesh.num_faces > 0
    assert joint.state(MeshNote).faces == -1
    assert joint.state(NodeNote).name == "Bip01 Kopf" and geo.state(NodeNote).name == ""
    assert "material.wire" in geo.extras and "material.wire" not in joint.extras
