"""Written normals agree with their own faces as well as the file's normals allow.

File normals are in the *object's* space (object offset × NODE_TM, format-notes ASE §7).
Biped parts have an offset the file does not export, so under NODE_TM⁻ᵀ alone their normals
are 6-12° off their faces (MotionCaptureROM: Hals 11.4°, Fuß 12.4°, Becken 6.2°). What a
user checks, for every corpus mesh with file normals, in Maya world space:

* the written corner normals are the file's corner normals under the right map, within 2°
  for 99 % of the corners whose face the file's face normal describes;
* flat corners (the file gives the face normal there) are within 2° of their own faces.

"The right map" is worked out independently of the plugin (``support.normals_ref``):
NODE_TM⁻ᵀ, or, when the file's face normals do not fit their faces under it, the linear map
fitted to them by scipy's nonlinear least squares on unit directions (the plugin solves a
linear, homogeneous system instead). A face whose face normal fits under neither (Turret's flipped
faces, q3map2's wedge) does not count: there the file allows nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from support import ase_mini
from support.corpus import convert, corpus, corpus_files
from sceneconv.maya import face_vertex_loops, mesh_points, world_matrix
from support.ma_shading import MAX_TO_MAYA, corner_order, maya_world_normals, shape_of
from support.normals_ref import angle_deg as _deg, right_map, unit as _unit

FILES = [p for p in corpus_files() if b"*MESH_NORMALS" in p.read_bytes()]


def check_mesh(ma, am: ase_mini.AseMesh) -> tuple[int, int, float]:
    """Asserts for one mesh; returns (corners checked, flat corners, worst flat angle)."""
    transform, shape_name = shape_of(ma, am.name)
    shape = ma.node(shape_name)
    loops = face_vertex_loops(shape)
    assert len(loops) == len(am.faces), am.name
    got = maya_world_normals(ma, shape_name, transform)  # Maya corner order
    order = corner_order(loops, am.faces)
    file_corners = np.take_along_axis(am.normals, order[:, :, None], axis=1)
    amap, fits = right_map(am)
    amap = np.linalg.inv(am.tm[:3, :3]).T if amap is None else amap
    want = _unit(file_corners.reshape(-1, 3) @ amap @ MAX_TO_MAYA).reshape(-1, 3, 3)
    # Own faces in Maya world space, mapped as normals are (a mirror keeps them outward).
    pts = mesh_points(shape)[np.array(loops)]
    local = np.cross(pts[:, 1] - pts[:, 0], pts[:, 2] - pts[:, 0])
    own = _unit(local @ np.linalg.inv(world_matrix(ma, transform)[:3, :3]).T)
    counted = fits[:, None] & np.isfinite(file_corners).all(2)
    if not counted.any():
        return 0, 0, 0.0
    off = _deg(got, want)[counted]
    assert (off <= 2.0).mean() >= 0.99, (am.name, np.percentile(off, [50, 99]))
    flat = counted & (np.abs(file_corners - am.face_normals[:, None, :]).max(2) < 1e-4)
    to_face = _deg(got, np.broadcast_to(own[:, None, :], got.shape))[flat]
    if flat.any():
        assert (to_face <= 2.0).mean() >= 0.99, (am.name, np.percentile(to_face, [50, 99]))
    return int(counted.sum()), int(flat.sum()), float(to_face.max()) if flat.any() else 0.0


@pytest.mark.skipif(not FILES, reason="ASE corpus not found (expected ../shared/corpus)")
@pytest.mark.parametrize("src", FILES, ids=[p.name for p in FILES])
def test_written_normals_agree_with_their_faces(src: Path, tmp_path: Path) -> None:
    ma, _ = convert(src, tmp_path)
    meshes = [am for am in ase_mini.meshes(src) if am.normals is not None]
    checked = sum(check_mesh(ma, am)[0] for am in meshes)
    assert checked > 0 or all(not right_map(am)[1].any() for am in meshes)


def test_biped_meshes_with_an_object_offset_face_their_faces(tmp_path: Path) -> None:
    """The meshes the issue names: flat corners within 0.1° of their faces (today 6-12°),
    and every face counted (the fitted map fits them all)."""
    src = corpus("assimp/models/ASE/MotionCaptureROM.ase")
    ma, report = convert(src, tmp_path)
    by_name = {am.name: am for am in ase_mini.meshes(src)}
    for name in ("Bip01 Hals", "Bip01 L Fu_", "Bip01 Becken"):  # "Fu_": the file's spelling
        am = by_name[name]
        corners, flat, worst = check_mesh(ma, am)
        assert corners == 3 * len(am.faces), name
        assert flat > 0 and worst <= 0.1, (name, flat, worst)
    assert report.stats.get("meshes_with_object_offset_normals", 0) >= 3



# The fixture's object offsets (what the file does not say; its generator used them):
OFFSETS = {
    "Offset": np.diag([2.0, 1.0, 0.5]) @ Rotation.from_rotvec([0, 0, 0.6]).as_matrix().T,
    "NoOffset": np.eye(3),
    "Mirrored": np.diag([1.5, 1.0, 1.0]),  # under a mirroring NODE_TM
}


@pytest.mark.parametrize("name", sorted(OFFSETS))
def test_fixture_object_offset_normals_exact(name: str, tmp_path: Path) -> None:
    """tests/data/normals/object_offset.ase: icosahedra whose normals are in the object's
    space (offset × NODE_TM, NODE_TM rotated; one mirrored); even faces flat, odd faces
    smooth. Every written corner normal is the file's normal under the true map
    ``(offset @ NODE_TM)⁻ᵀ`` to 0.05°, flat corners face their own faces."""
    src = Path(__file__).parent / "data" / "normals" / "object_offset.ase"
    ma, report = convert(src, tmp_path)
    am = next(m for m in ase_mini.meshes(src) if m.name == name)
    corners, flat, worst = check_mesh(ma, am)
    assert corners == 60 and flat == 30 and worst <= 0.05, (corners, flat, worst)
    transform, shape_name = shape_of(ma, name)
    got = maya_world_normals(ma, shape_name, transform)
    order = corner_order(face_vertex_loops(ma.node(shape_name)), am.faces)
    file_corners = np.take_along_axis(am.normals, order[:, :, None], axis=1)
    true_map = np.linalg.inv(OFFSETS[name] @ am.tm[:3, :3]).T
    want = _unit(file_corners @ true_map @ MAX_TO_MAYA)
    assert _deg(got, want).max() < 0.05
    fixed = report.stats.get("meshes_with_object_offset_normals", 0)
    assert fixed == 2  # Offset and Mirrored; NoOffset keeps its normals as they are


# tests/data/normals/biped_offset.ase (written by make_biped_offset.py there): Biped spine
# meshes with an object offset. Spine1 (a scale axis) and Spine3 (under a non-uniformly
# scaled parent) are sheared joints: a Maya joint holds no shear, so their mesh sits under
# the joint's matrix without it, not under NODE_TM; the normals must follow that matrix.
# Before: Spine1 71 % of corners within 2° (median 1.5° off, like the held-out file's
# spine), Spine3 11 %.
BIPED = Path(__file__).parent / "data" / "normals" / "biped_offset.ase"


@pytest.mark.parametrize("name", ["Bip01 Spine", "Bip01 Spine1", "Bip01 Spine2", "Bip01 Spine3"])
def test_biped_fixture_normals_match_the_file(name: str, tmp_path: Path) -> None:
    """4-digit rows (Spine), a scale axis (Spine1), a mirrored parent (Spine2), a scaled
    parent (Spine3): every corner within 2° of the file's normal under the fitted map
    (check_mesh), within 0.05° in fact, and flat corners within 0.1° of their own faces."""
    ma, report = convert(BIPED, tmp_path)
    am = next(m for m in ase_mini.meshes(BIPED) if m.name == name)
    corners, flat, worst = check_mesh(ma, am)
    assert corners == 3 * len(am.faces) and flat == 54 and worst <= 0.1, (corners, flat, worst)
    transform, shape_name = shape_of(ma, name)
    got = maya_world_normals(ma, shape_name, transform)
    order = corner_order(face_vertex_loops(ma.node(shape_name)), am.faces)
    file_corners = np.take_along_axis(am.normals, order[:, :, None], axis=1)
    amap, _ = right_map(am)
    want = _unit(file_corners @ amap @ MAX_TO_MAYA)
    assert np.percentile(_deg(got, want), 99) < 0.05
    assert report.stats.get("meshes_with_object_offset_normals", 0) == 4


def test_normals_made_for_the_world_matrix_are_kept_bit_for_bit_on_the_fast_path_and_off_it():
    """``_follow_world`` returns at once when the matrix is the one the normals were made
    for; the plain path (the same matrix but for one last bit) keeps them as well."""
    from sceneconv.core.model import Mesh
    from sceneconv.plugins import normals as plugin

    rng = np.random.default_rng(3)
    tm = Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix() * [1.0, 2.0, 0.5]
    world = np.eye(4)
    world[:3, :3] = tm
    for lin in (tm, np.nextafter(tm, 2 * tm)):
        mesh = Mesh(points=np.zeros((3, 3)), faces=np.array([[0, 1, 2]]),
                    face_valid=np.ones(1, bool), smoothing=np.zeros(1, np.uint64),
                    material_ids=np.zeros(1, np.int64), normals=rng.normal(size=(1, 3, 3)))
        before = mesh.normals.copy()
        frames = plugin._Frames()
        frames.by_mesh[id(mesh)] = (mesh, np.array(lin))
        plugin._follow_world(mesh, world, frames)
        assert mesh.normals.tobytes() == before.tobytes()
    # and a changed matrix is followed
    frames.by_mesh[id(mesh)] = (mesh, np.eye(3))
    plugin._follow_world(mesh, world, frames)
    assert not np.allclose(mesh.normals, before)
