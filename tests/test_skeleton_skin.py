"""Skin weights -> skinCluster, checked by evaluating linear-blend skinning; IK limits.

Fixture ``tests/data/skeleton/skinned_chain.ase`` (written from the grammar in
docs/plugins/skeleton.md): four Bone helpers along X, each rotating 0.2-0.5 rad about Y
then Z over 20 frames; a cylinder skinned through ``*MESH_WEIGHTS`` (1 to 4 influences per
vertex, one-influence rows padded with an unused ``-1`` slot) and a strip with the same
weights through ``*MESH_SOFTSKINVERTS``; Bone02 carries IK flags and an ``*IK_JOINT``.

The expectation is computed from the source alone: every vertex's world position is
``Σ w_i · v · inverse(bone_i world at frame 0) · bone_i world(t)`` with the bones' world
matrices from ``support.ase_anim_ref`` and the weights read from the ASE text here. The
output is evaluated as Maya does: ``Σ w_i · v_orig · gm · pm_i · joint_i.wm(t)``, with the
joints' world matrices from ``support.anim_eval``.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from sceneconv.core.convert import convert_file
from support.anim_eval import curves_by_node, world_matrices
from support.ase_anim_ref import AseAnimation
from sceneconv.maya import parse_file
from support.maya_attrs import unknown_attributes

DATA = Path(__file__).parent / "data" / "skeleton"
FIXTURE = DATA / "skinned_chain.ase"
Z_TO_Y = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
BONES = ["Bone01", "Bone02", "Bone03", "Bone04"]


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    out = tmp_path_factory.mktemp("skin") / "chain.ma"
    report = convert_file(FIXTURE, out)
    return parse_file(out), report


def _source_weights(text: str, mesh: str) -> tuple[np.ndarray, np.ndarray]:
    """(points (N, 3), weights (N, 4)) of ``mesh`` read straight from the ASE text."""
    start = text.index(f'*NODE_NAME "{mesh}"')
    body = text[start:text.index("*MESH_FACE_LIST", start)]
    pts = np.array([ln.split()[2:5] for ln in body.splitlines() if "*MESH_VERTEX " in ln],
                   dtype=float)
    w = np.zeros((len(pts), 4))
    if mesh == "Cylinder":
        for ln in text.splitlines():
            if "*MESH_BONE_VERTEX " in ln:
                words = ln.split()
                v = int(words[1])
                for b, x in zip(words[5::2], words[6::2]):
                    if int(b) >= 0:
                        w[v, int(b)] += float(x)
    else:
        block = text[text.index("*MESH_SOFTSKINVERTS"):]
        rows = block.splitlines()[3:3 + len(pts)]
        for v, row in enumerate(rows):
            for name, x in re.findall(r'"([^"]+)"\s+(\S+)', row):
                w[v, BONES.index(name)] += float(x)
    return pts, w / w.sum(axis=1, keepdims=True)


def _skin_of(ma, shape: str):
    for src, dst, _ in ma.connections:
        if dst == f"{shape}.i" and src.endswith(".og[0]"):
            return ma.node(src.split(".")[0])
    raise KeyError(shape)


def _maya_weights(sc, nverts: int, ninf: int) -> np.ndarray:
    key = next(k for k in sc.attrs if k.startswith("wl[") and k.endswith(".w"))
    vals = [float(t.value) for t in sc.attrs[key][-1].values]
    out = np.zeros((nverts, ninf))
    i = 0
    for v in range(nverts):
        n = int(vals[i])
        for j in range(n):
            out[v, int(vals[i + 1 + 2 * j])] = vals[i + 2 + 2 * j]
        i += 1 + 2 * n
    assert i == len(vals)
    return out


@pytest.mark.parametrize("mesh", ["Cylinder", "Strip"])
def test_linear_blend_skinning_follows_the_bones(mesh: str, chain) -> None:
    ma, _ = chain
    ref = AseAnimation(FIXTURE)
    src_pts, src_w = _source_weights(FIXTURE.read_text(), mesh)
    shape = f"{mesh}Shape"
    orig = ma.node(f"{mesh}ShapeOrig")
    assert orig.get("io") is True and not ma.node(shape).has("vt")  # the rest shape holds the data
    sc = _skin_of(ma, shape)
    joints = {}
    for src, dst, _ in ma.connections:
        if dst.startswith(f"{sc.name}.ma["):
            joints[int(dst.split("[")[1].rstrip("]"))] = src.split(".")[0]
    # influences in bone-list order (MESH_SOFTSKINVERTS: the order bones first appear)
    order = BONES if mesh == "Cylinder" else list(dict.fromkeys(re.findall(
        r'"(Bone0\d)"', FIXTURE.read_text().split("*MESH_SOFTSKINVERTS")[1])))
    assert [ma.node(joints[j]).get("aseName") for j in sorted(joints)] == order
    w = _maya_weights(sc, len(src_pts), len(joints))
    assert np.allclose(w.sum(axis=1), 1.0)
    src_w = src_w[:, [BONES.index(b) for b in order]]
    assert np.allclose(w, src_w, atol=1e-9)
    assert int(sc.get("mi")) == int((src_w > 0).sum(axis=1).max()) == 4
    v = np.c_[orig.array("vt", width=3), np.ones(len(src_pts))]
    gm = np.array(sc.get("gm"), dtype=float).reshape(4, 4)
    pm = [np.array(sc.get(f"pm[{j}]"), dtype=float).reshape(4, 4) for j in sorted(joints)]
    index = curves_by_node(ma)
    ticks = np.array([0.0, 1600.0, 3200.0])  # the source keys (between them Max slerps)
    worlds = [world_matrices(ma, joints[j], ticks / ref.tpf, index) for j in sorted(joints)]
    src_h = np.c_[src_pts, np.ones(len(src_pts))]
    for k, t in enumerate(ticks):
        got = sum(w[:, [j]] * (v @ gm @ pm[j] @ worlds[j][k]) for j in range(len(pm)))
        want = sum(src_w[:, [j]] * (src_h @ np.linalg.inv(ref.nodes[b].world0)
                                    @ ref.world(ref.nodes[b], float(t)))
                   for j, b in enumerate(order))
        want = want @ Z_TO_Y
        assert np.abs(got[:, :3] - want[:, :3]).max() <= 1e-6 * 40, f"tick {t}"
    # and the skin really moves: the tip is far from its rest place at the last frame
    assert np.abs(got[:, :3] - (src_h @ Z_TO_Y)[:, :3]).max() > 5


def test_skin_plumbing_is_maya_s(chain) -> None:
    """The node set and wiring of MA §3.7 (tweak, group ids/parts, sets, bind pose)."""
    ma, _ = chain
    sc = _skin_of(ma, "CylinderShape")
    conns = {(s, d) for s, d, _ in ma.connections}
    pose = next(s.split(".")[0] for s, d in conns if d == f"{sc.name}.bp")
    assert ma.node(pose).type == "dagPose"
    tweak = next(s.split(".")[0] for s, d in conns if d == "CylinderShape.twl")
    assert ma.node(tweak).type == "tweak"
    assert ("CylinderShapeOrig.w",) and any(s == "CylinderShapeOrig.w" for s, _ in conns)
    for j in BONES:
        assert any(s == f"{j}.wm" and d.startswith(f"{sc.name}.ma[") for s, d in conns)
        assert any(s == f"{j}.liw" for s, _ in conns)
    assert unknown_attributes(ma) == []


def test_ik_limits_and_flags(chain) -> None:
    """Bone02: X inactive -> jointTypeX off; Y limits -30..60 deg and Z -45..45 deg in Max
    become Maya Z (Max Y = Maya -Z: negated and swapped) and Maya Y; damping and the flags
    are custom attributes."""
    ma, report = chain
    j = ma.node("Bone02")
    assert j.get("jtx") is False
    assert np.isclose(j.get("mrzl"), -60.0, atol=1e-3) and np.isclose(j.get("xrzl"), 30.0,
                                                                        atol=1e-3)
    assert np.isclose(j.get("mryl"), -45.0, atol=1e-3) and np.isclose(j.get("xryl"), 45.0,
                                                                       atol=1e-3)
    assert all(j.get(a) is True for a in ("mrze", "xrze", "mrye", "xrye"))
    assert j.get("mikt") is True and j.get("mikr") is True and j.get("mikp") is None
    assert np.isclose(j.get("mikdy"), 0.25)
    assert report.stats.get("joints_with_ik_data") == 1


INVALID = Path(__file__).parent / "data" / "invalid"


def _weights_of(name: str, tmp_path: Path) -> np.ndarray:
    out = tmp_path / "x.ma"
    convert_file(INVALID / name, out)
    ma = parse_file(out)
    return _maya_weights(_skin_of(ma, "Box01Shape"), 4, 2)


@pytest.mark.parametrize("name,want", [
    # the weight on the unknown bone goes; vertex 1 (only that bone) binds to the nearest
    ("skin_unknown_bone.ase", [[1, 0], [1, 0], [1, 0], [1, 0]]),
    ("skin_negative_nan_weight.ase", [[1, 0], [1, 0], [0.5, 0.5], [1, 0]]),
    ("skin_weights_sum_to_zero.ase", [[1, 0], [0, 1], [0.5, 0.5], [1, 0]]),
    ("skin_bone_index_out_of_range.ase", [[1, 0], [0, 1], [0.5, 0.5], [1, 0]]),
    ("skin_soft_counts_lie.ase", [[1, 0], [0, 1], [0.5, 0.5], [1, 0]]),
])
def test_bad_weights_are_repaired_keeping_the_good_ones(name, want, tmp_path) -> None:
    assert np.allclose(_weights_of(name, tmp_path), want)
