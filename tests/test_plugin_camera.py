"""The camera plugin: position, view/up direction, horizontal FOV, clip planes, aim, FOV keys.

Everything is read back from the written .ma with the strict test reader and compared with the
source NODE_TM / CAMERA_SETTINGS (Max axes (x, y, z) -> Maya (x, z, -y)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from support.lightcam import (CORPUS, DATA, angle_deg, assert_pose_like_max, convert, hfov_deg, max_view, name_of, node_tms, object_blocks, value)
from sceneconv.maya import world_matrix

CORPUS_CAMERAS = ["TargetCameraAnim.ase", "CameraRollAnim.ase", "CameraRollAnimWithChildObject.ase",
                  "anim2.ASE"]
ASE_DIR = CORPUS / "assimp" / "models" / "ASE"


def _check_camera(ma, body: str) -> None:
    name = assert_pose_like_max(ma, body)
    shape = ma.node(name + "Shape")
    assert shape.type == "camera"
    hfa, _ = shape.get("cap")
    fov = value(body, "CAMERA_FOV")[0]
    assert abs(hfov_deg(shape.get("fl"), hfa) - math.degrees(fov)) < 0.01
    assert shape.get("ff") == 1  # horizontal film fit: the horizontal FOV holds for any aspect
    assert shape.get("coi") == pytest.approx(value(body, "CAMERA_TDIST")[0])


@pytest.mark.parametrize("file", CORPUS_CAMERAS)
def test_corpus_cameras(file, tmp_path):
    src = ASE_DIR / file
    if not src.exists():
        pytest.skip(f"corpus file {src} not found (../shared/corpus from the project root)")
    report, ma = convert(src, tmp_path / "out.ma")
    cams = [b for k, b in object_blocks(src.read_text(errors="replace")) if k == "CAMERAOBJECT"]
    assert cams
    for body in cams:
        _check_camera(ma, body)
        name = name_of(body)
        # NEAR/FAR are environment ranges, not clip planes: reported unconvertible.
        assert ma.node(name + "Shape").get("ncp") is None
        assert (report.unconvertible["CAMERAOBJECT/CAMERA_SETTINGS/CAMERA_NEAR"].code
                == "environment.camera-range")
        target = ma.node(name + "_Target")
        assert np.allclose(world_matrix(ma, target)[3, :3],
                           max_view(node_tms(body)[name + ".Target"])[0], atol=1e-3)


@pytest.fixture(scope="module")
def fixture_cameras(tmp_path_factory):
    src = DATA / "cameras.ase"
    report, ma = convert(src, tmp_path_factory.mktemp("cam") / "cameras.ma")
    bodies = {name_of(b): b for k, b in object_blocks(src.read_text()) if k == "CAMERAOBJECT"}
    return report, ma, bodies


def test_free_camera(fixture_cameras):
    report, ma, bodies = fixture_cameras
    _check_camera(ma, bodies["FreeCam"])  # includes the 15 degree roll (up vector)
    shape = ma.node("FreeCamShape")
    assert abs(hfov_deg(shape.get("fl"), shape.get("cap")[0]) - math.degrees(1.0472)) < 0.01
    assert shape.get("ncp") == pytest.approx(2.5)  # CAMERA_HITHER / YON: manual clipping
    assert shape.get("fcp") == pytest.approx(5000)
    assert not ma.nodes_of_type("aimConstraint") or all(
        c.parent != "FreeCam" for c in ma.nodes_of_type("aimConstraint"))


def _aim_rotation(ma, name: str, constraint: str) -> np.ndarray:
    """What the aimConstraint evaluates to at the static frame (aim -Z, up +Y, world up, offset)."""
    from sceneconv.maya import euler_matrix

    c = ma.node(constraint)
    assert c.get("a") == (0, 0, -1) and c.get("u") == (0, 1, 0) and c.get("wut") == 3
    src = [s for s, d, _ in ma.connections if d == f"{constraint}.tg[0].tt"]
    assert len(src) == 1
    target = src[0].split(".")[0]
    p = world_matrix(ma, name)[3, :3]
    q = world_matrix(ma, target)[3, :3]
    z = -(q - p) / np.linalg.norm(q - p)
    x = np.cross(np.array(c.get("wu"), float), z)
    x /= np.linalg.norm(x)
    a = np.array([x, np.cross(z, x), z])
    off = euler_matrix(c.get("o", (0, 0, 0)), "xyz")[:3, :3]
    return off @ a


def test_target_camera_aims_and_animates_fov(fixture_cameras):
    report, ma, bodies = fixture_cameras
    body = bodies["TargetCam"]
    _check_camera(ma, body)
    # The aim setup: the target is a locator; the constraint drives the camera's rotation.
    assert ma.node("TargetCam_Target").type == "transform"
    assert ma.node("TargetCam_TargetShape").type == "locator"
    cons = ma.node("TargetCam_aimConstraint1")
    assert cons.type == "aimConstraint" and cons.parent == "TargetCam"
    conns = {(s, d) for s, d, _ in ma.connections}
    assert ("TargetCam_Target.t", "TargetCam_aimConstraint1.tg[0].tt") in conns
    assert ("TargetCam.pim", "TargetCam_aimConstraint1.cpim") in conns
    for axis in "xyz":
        assert (f"TargetCam_aimConstraint1.cr{axis}", f"TargetCam.r{axis}") in conns
    # The target moves (animation plugin) and the constraint keeps the camera on it;
    # evaluated at the static frame, the constraint equals the baked rotation.
    w = world_matrix(ma, "TargetCam")[:3, :3]
    w = w / np.linalg.norm(w, axis=1, keepdims=True)
    r = _aim_rotation(ma, "TargetCam", "TargetCam_aimConstraint1")
    assert angle_deg(-r[2], -w[2]) < 0.1 and angle_deg(r[1], w[1]) < 0.1
    # FOV keys -> focal length keys, each converted (not copied), at frame = tick / 160.
    curve = ma.node("TargetCamShape_focalLength")
    assert curve.type == "animCurveTU" and curve.get("tan") == 2
    assert ("TargetCamShape_focalLength.o", "TargetCamShape.fl") in conns
    ktv = curve.array("ktv", 2)
    assert ktv[:, 0].tolist() == list(range(0, 21, 2))
    hfa = ma.node("TargetCamShape").get("cap")[0]
    for frame, fl in ktv:
        fov = round(0.7854 - 0.02 * frame, 4)
        assert abs(hfov_deg(fl, hfa) - math.degrees(fov)) < 0.01


def test_disable_camera_keeps_the_rest(tmp_path):
    report, ma = convert(DATA / "cameras.ase", tmp_path / "x.ma", disable=("camera",))
    assert not ma.nodes_of_type("camera")
    assert not ma.nodes_of_type("aimConstraint")
    assert ma.node("GroundShape").type == "mesh"
    assert ma.node("FreeCam").type == "transform"  # hierarchy still places the node
    for path in ("CAMERAOBJECT/CAMERA_TYPE", "CAMERAOBJECT/CAMERA_SETTINGS",
                 "CAMERAOBJECT/CAMERA_ANIMATION"):
        assert path in report.unhandled
