"""UV sets: every face corner's UV in every map channel read back from the .ma equals the ASE's.

The ASE side is read by tests/support/ase_mini.py (by row index), the .ma side by the strict
reader; corners are matched through their vertex index, so the mirrored-node B/C swap is
checked too, not assumed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from support import ase_mini
from support.assimp_ref import assimp_json, assimp_meshes, require_assimp
from support.corpus import convert, corpus
from support.ma_shading import corner_order, mesh_corners, shape_of

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "materials"

UV_FILES = [
    "kgca/object/tree.ASE",  # channels 1 and 2, vertex colours, sub-materials
    "kgca/fbx/newMan.ASE",  # channels 1, 2 and 3, mirrored nodes
    "gfootball/players/models/fullbody.ase",  # mirrored nodes (5 of 12)
    "kgca/object/Turret.ASE",
    "assimp/models-nonbsd/ASE/Rifle.ase",
    "darkradiant/test/resources/tdm/models/ase/tiles_with_shared_vertex_and_colour.ase",
]


def check_uvs(ma, am: ase_mini.AseMesh) -> int:
    """Assert every channel's UV at every corner; returns the number of corners checked."""
    shape_name = shape_of(ma, am.name)[1]
    shape = ma.node(shape_name)
    loops, faces = mesh_corners(ma, shape_name)
    assert len(loops) == len(am.faces), "the corpus meshes keep every face"
    order = corner_order(loops, am.faces)
    names = {}
    s = 0
    while shape.has(f"uvst[{s}].uvsn"):
        names[shape.get(f"uvst[{s}].uvsn")] = s
        s += 1
    assert names.get("map1") == 0, names
    checked = 0
    for ch, (uvw, tfaces) in am.channels.items():
        s = names[f"map{ch}"]
        uvs = shape.array(f"uvst[{s}].uvsp", width=2)
        for i, face in enumerate(faces):
            got = uvs[face.mu[s]]  # (3, 2) in Maya's corner order
            want = uvw[tfaces[i][order[i]], :2]
            np.testing.assert_allclose(got, want, atol=1e-6, err_msg=f"{am.name} face {i} map{ch}")
            checked += 3
    return checked


@pytest.mark.parametrize("rel", UV_FILES)
def test_corpus_uvs_per_corner(rel, tmp_path):
    src = corpus(rel)
    ma, _ = convert(src, tmp_path)
    total = 0
    for am in ase_mini.meshes(src):
        if am.channels:
            total += check_uvs(ma, am)
    assert total > 0


def test_extra_channels_are_separate_sets(tmp_path):
    """newMan has channels 2 and 3: three sets, none overwriting channel 1 (Assimp and the id
    readers let the last channel overwrite the first, docs/format-notes.md ASE §7)."""
    src = corpus("kgca/fbx/newMan.ASE")
    ma, _ = convert(src, tmp_path)
    for am in ase_mini.meshes(src):
        if len(am.channels) < 2:
            continue
        shape = ma.node(shape_of(ma, am.name)[1])
        names = [shape.get(f"uvst[{s}].uvsn") for s in range(len(am.channels))]
        assert names == [f"map{c}" for c in sorted(am.channels)]
        a = shape.array("uvst[0].uvsp", width=2)
        assert len(a) == len(am.channels[1][0])


def test_mirrored_nodes_uvs_agree_with_assimp(tmp_path):
    """Assimp's channel 1 is right (it keeps the TFACE corner order with the face): compare the
    UV at every world-space corner position, mirrored nodes of fullbody.ase included."""
    require_assimp()
    src = corpus("gfootball/players/models/fullbody.ase")
    ma, _ = convert(src, tmp_path)
    doc = assimp_json(src)
    by_key: dict[tuple, set] = {}
    for rec in assimp_meshes(src):  # world-space (Max) triangles, mirrored parts kept apart
        m = doc["meshes"][rec.mesh_index]
        uv = np.asarray(m["texturecoords"][0]).reshape(-1, 3)[:, :2]
        for tri, corners in zip(rec.faces, rec.triangles):
            key = tuple(sorted(tuple(np.round(p, 2)) for p in corners))
            by_key.setdefault(key, set()).add(tuple(sorted(tuple(np.round(uv[k], 3)) for k in tri)))
    ours = 0
    for am in ase_mini.meshes(src):
        uvw, tf = am.channels[1]
        for i, f in enumerate(am.faces):
            key = tuple(sorted(tuple(np.round(am.verts[k], 2)) for k in f))
            uv_set = tuple(sorted(tuple(np.round(uvw[t, :2], 3)) for t in tf[i]))
            if key in by_key:
                assert uv_set in by_key[key], (am.name, i)
                ours += 1
    assert ours > 500
    check = sum(check_uvs(ma, am) for am in ase_mini.meshes(src))
    assert check == 3 * 747


def test_channel_gap_and_duplicate(tmp_path):
    ma, report = convert(DATA / "channel_gap.ase", tmp_path)
    gap = ma.node("GapShape")
    assert [gap.get("uvst[0].uvsn"), gap.get("uvst[1].uvsn")] == ["map1", "map3"]
    assert not gap.has("uvst[2].uvsn")
    # TFACE rows out of order: placed by their index
    faces = mesh_corners(ma, "GapShape")[1]
    uv3 = gap.array("uvst[1].uvsp", width=2)
    np.testing.assert_allclose(uv3[faces[1].mu[1]], [[0.5, 0.75], [0.75, 0.25], [0.25, 0.25]])
    only = ma.node("OnlyThreeShape")
    names = [only.get(f"uvst[{s}].uvsn") for s in range(3)]
    assert names == ["map1", "map3", "map3_2"]  # empty map1 first; the repeat is not lost
    assert only.array("uvst[0].uvsp", width=2).shape[0] == 0
    f = mesh_corners(ma, "OnlyThreeShape")[1][0]
    assert 0 not in f.mu and set(f.mu) == {1, 2}
    np.testing.assert_allclose(only.array("uvst[2].uvsp", width=2)[f.mu[2]],
                               [[0.5, 0.5], [0.6, 0.5], [0.5, 0.6]])
    assert any("appears twice" in p.message for p in report.problems)
    assert not any("MAPPINGCHANNEL" in k for k in report.unhandled)


def test_face_mapped_material_on_mirrored_node(tmp_path):
    ma, report = convert(DATA / "facemap.ase", tmp_path)
    shape = ma.node("TilesShape")
    assert shape.get("uvst[0].uvsn") == "map1"
    uvs = shape.array("uvst[0].uvsp", width=2)
    loops, faces = mesh_corners(ma, "TilesShape")
    ase = ase_mini.meshes(DATA / "facemap.ase")[0]
    # the mirrored node swaps B and C; each UV stays with its vertex
    want = {0: {0: (0, 0), 1: (1, 0), 3: (1, 1)}, 1: {0: (0, 0), 3: (1, 1), 2: (0, 1)}}
    for i, (loop, face) in enumerate(zip(loops, faces)):
        assert loop != list(ase.faces[i])  # swapped
        for k, v in enumerate(loop):
            np.testing.assert_allclose(uvs[face.mu[0][k]], want[i][v])
    assert "GEOMOBJECT/MESH/MESH_FACEMAPLIST" not in report.unhandled


def test_dropped_w_coordinates_and_unconverted_projections_are_reported(tmp_path):
    # Nothing is dropped silently: Maya UVs are 2-D and file textures have no spherical
    # projection, so both losses must show up in the report.
    src = (DATA / "face_materials.ase").read_text()
    src = src.replace("*MESH_TVERT 0\t0.0000\t0.0000\t0.0000", "*MESH_TVERT 0\t0.0000\t0.0000\t0.5000", 1)
    src = src.replace("*MAP_TYPE Screen", "*MAP_TYPE Spherical", 1)
    path = tmp_path / "w.ase"
    path.write_text(src)
    _, report = convert(path, tmp_path)
    messages = [p.message for p in report.problems]
    assert any("W coordinate of 1 texture vertices dropped" in m for m in messages), messages
    assert any("Spherical projection not converted" in m for m in messages), messages
