"""``sceneconv preview``: known scenes give exact pictures, --compare shows a misplaced or
mirrored conversion, a golden picture holds within a pixel tolerance."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from sceneconv.cli import main
from sceneconv.core.convert import convert_file
from sceneconv.maya import parse_file, world_matrix
from support.corpus import CORPUS
from sceneconv.preview import Look, PreviewError, compare, load, picture, read_ma
from sceneconv.preview.animation import pose_at
from sceneconv.preview.raster import AMBIENT
from sceneconv.preview.view import make_projector

Image = pytest.importorskip("PIL.Image")

DATA = Path(__file__).parent / "data" / "preview"
SAMPLE = Path(__file__).parents[1] / "src" / "sceneconv" / "samples" / "sample_scene.ase"
UPDATE = os.environ.get("SCENECONV_UPDATE_GOLDENS") == "1"
BLACK = (0.0, 0.0, 0.0)

# Two boxes, given in Maya's Y-up world: A = [0,1]^3, B = [3,4] x [1,2] x [1,2].
BOXES = {"A": ((0, 0, 0), (1, 1, 1)), "B": ((3, 1, 1), (4, 2, 2))}


def _box_ase(name: str, lo: tuple[float, ...], hi: tuple[float, ...]) -> str:
    # Maya (x, y, z) is Max (x, -z, y): the file is written in Max's Z-up world
    corners = [(x, -z, y) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    rows = [f"\t\t\t*MESH_VERTEX {i} {x} {y} {z}" for i, (x, y, z) in enumerate(corners)]
    rows += ["\t\t}", "\t\t*MESH_FACE_LIST {"]
    rows += [f"\t\t\t*MESH_FACE {i}: A: {a} B: {b} C: {c} AB: 1 BC: 1 CA: 1 *MESH_SMOOTHING 1 "
             "*MESH_MTLID 0" for i, (a, b, c) in enumerate(faces)]
    return "\n".join([
        "*GEOMOBJECT {", f'\t*NODE_NAME "{name}"', "\t*NODE_TM {", f'\t\t*NODE_NAME "{name}"',
        "\t\t*TM_ROW0 1 0 0", "\t\t*TM_ROW1 0 1 0", "\t\t*TM_ROW2 0 0 1", "\t\t*TM_ROW3 0 0 0", "\t}",
        "\t*MESH {", "\t\t*TIMEVALUE 0", "\t\t*MESH_NUMVERTEX 8", f"\t\t*MESH_NUMFACES {len(faces)}",
        "\t\t*MESH_VERTEX_LIST {", *rows, "\t\t}", "\t}", "\t*WIREFRAME_COLOR 0.9 0.6 0.2", "}"])


@pytest.fixture
def boxes(tmp_path: Path) -> Path:
    path = tmp_path / "boxes.ase"
    path.write_text("*3DSMAX_ASCIIEXPORT\t200\n"
                    + "\n".join(_box_ase(n, lo, hi) for n, (lo, hi) in BOXES.items()) + "\n")
    return path


def _mask(image: np.ndarray) -> np.ndarray:
    return (image != 0).any(axis=2)


def _rect(size: int, rows: range, cols: range) -> np.ndarray:
    out = np.zeros((size, size), dtype=bool)
    out[rows.start:rows.stop, cols.start:cols.stop] = True
    return out


@pytest.mark.parametrize("view, expected", [
    # front: X right, Y up; box extents 4 x 2, 45 px per unit, centred in 200 px
    ("front", [((100, 145), (10, 55)), ((55, 100), (145, 190))]),
    # side: -Z right, Y up; extents 2 x 2, 90 px per unit: A on the right, B on the left
    ("side", [((100, 190), (100, 190)), ((10, 100), (10, 100))]),
    # top: X right, -Z up; extents 4 x 2: A (z 0..1) above B (z 1..2)
    ("top", [((55, 100), (10, 55)), ((100, 145), (145, 190))]),
])
def test_known_boxes_give_the_exact_silhouette(boxes: Path, view: str, expected) -> None:
    look = Look(view=view, size=200, background=BLACK, gizmo=False)
    (image,) = picture([load(boxes)], look)
    want = np.zeros((200, 200), dtype=bool)
    for (r0, r1), (c0, c1) in expected:
        want |= _rect(200, range(r0, r1), range(c0, c1))
    assert np.array_equal(_mask(image), want)


def test_a_ma_and_its_ase_draw_the_same(boxes: Path, tmp_path: Path) -> None:
    out = tmp_path / "boxes.ma"
    convert_file(boxes, out)
    look = Look(view="persp", size=160, gizmo=False)
    (a,), (b,) = picture([load(boxes)], look), picture([read_ma(out)], look)
    assert np.array_equal(a, b)
    # faces take the object's wireframe colour (no material), lit by the head light: from
    # (1, 1, 1) a box shows three faces, normals +X, +Y, +Z, each in its one shade
    lit = a[_mask(a - np.array(look.background))]
    light = make_projector("persp", 160, None).light
    shades = {tuple(np.round(np.array([0.9, 0.6, 0.2]) * (AMBIENT + (1 - AMBIENT) * abs(light[k])), 6))
              for k in range(3)}
    assert len(lit) > 1000 and set(map(tuple, np.round(lit, 6))) == shades


def test_compare_of_a_right_conversion_shows_no_difference(boxes: Path) -> None:
    _, count = compare(boxes, Look(view="front", size=120))
    assert count == 0


def test_compare_shows_a_mirrored_node(boxes: Path, tmp_path: Path) -> None:
    out = tmp_path / "boxes.ma"
    convert_file(boxes, out)
    mirrored = tmp_path / "mirrored.ma"
    mirrored.write_text(out.read_text() + 'select -ne "B";\nsetAttr ".s" -type "double3" -1 1 1;\n')
    image, count = compare(boxes, Look(view="front", size=120), mirrored)
    # B moved from x 3..4 to -4..-3: framed on both, each box is 14 px square at 120 px;
    # B's old and new places differ (a right conversion gives 0)
    assert count == 2 * 14 * 14
    assert image.size == (360, 120 + 18)  # three panels with their captions


def test_compare_shows_a_wrong_up_axis(boxes: Path, tmp_path: Path) -> None:
    out = tmp_path / "z.ma"
    convert_file(boxes, out, options={"up_axis": "z"})
    _, count = compare(boxes, Look(view="front", size=120), out)
    assert count > 1000  # Max's Z up kept: seen from the front, both boxes lie flat


def test_the_sample_scene_matches_its_golden_picture() -> None:
    look = Look(view="persp", size=200)
    (image,) = picture([load(SAMPLE)], look)
    golden = DATA / "sample_scene_persp.png"
    got = np.clip(np.rint(image * 255), 0, 255).astype(np.uint8)
    if UPDATE:
        Image.fromarray(got).save(golden)
    want = np.asarray(Image.open(golden).convert("RGB"))
    assert want.shape == got.shape
    off = (np.abs(want.astype(int) - got.astype(int)) > 8).any(axis=2)
    assert off.mean() < 0.005, f"{off.sum()} pixels differ from {golden.name}"


def test_camera_view_and_frame(tmp_path: Path) -> None:
    ma = tmp_path / "s.ma"
    convert_file(SAMPLE, ma)
    look = Look(view="camera:Camera01", size=96, background=BLACK, gizmo=False)
    drawing = read_ma(ma)
    (image,) = picture([drawing], look)
    assert _mask(image).mean() > 0.02  # the camera sees the robot
    # it looks through the camera: the target it aims at (Maya (0, 50, 0)) is at the centre
    proj = make_projector("camera:Camera01", 96, None, drawing.cameras)
    (centre,), _ = proj.project(np.array([[0.0, 50.0, 0.0]]))
    assert centre[:2] == pytest.approx((48, 48), abs=0.05)
    # at a key, the pose is the key's value: Robot_translateX is 60 at frame 30
    doc = parse_file(ma)
    pose_at(doc, 30)
    assert world_matrix(doc, "Robot")[3, 0] == pytest.approx(60)
    (f0,), (f30,) = (picture([read_ma(ma, frame=f)], Look(view="front", size=96)) for f in (0, 30))
    assert not np.array_equal(f0, f30)


def test_cli_preview_sheet_and_convert_preview(tmp_path: Path, capsys) -> None:
    ma = tmp_path / "lib" / "s.ma"
    assert main(["convert", str(SAMPLE), "-o", str(ma), "--preview"]) == 0
    assert Image.open(ma.with_suffix(".png")).size == (512, 512)
    (tmp_path / "lib" / "broken.ma").write_text("//Maya ASCII\ncreateNode transform -n \"a\";\npython(\"x\");\n")
    sheet = tmp_path / "sheet.png"
    assert main(["preview", str(tmp_path / "lib"), "--sheet", str(sheet), "--size", "64"]) == 1
    assert "broken.ma:3" in capsys.readouterr().err
    pic = np.asarray(Image.open(sheet).convert("RGB"))
    assert pic.shape == (64 + 16, 2 * 64, 3)  # two files: one row of two cells
    cell = pic[:64, :64]  # broken.ma sorts first: its cell has the red cross
    assert ((cell[..., 0] > 200) & (cell[..., 1] < 60)).sum() > 64
    out = tmp_path / "front.png"
    assert main(["preview", str(SAMPLE), "-o", str(out), "--view", "front", "--size", "100",
                 "--background", "#102030", "--no-gizmo", "--wireframe"]) == 0
    assert tuple(np.asarray(Image.open(out))[0, 0]) == (16, 32, 48)
    assert main(["preview", str(SAMPLE), "-o", str(out), "--view", "camera:nope"]) == 1
    assert "no camera 'nope'" in capsys.readouterr().err
    assert main(["preview", str(SAMPLE), "--view", "sideways"]) == 2
    assert main(["preview", str(tmp_path / "missing.ma")]) == 2
    assert main(["preview", str(SAMPLE), "--compare", "-o", str(tmp_path / "c.png")]) == 0
    assert Image.open(tmp_path / "c.png").size == (3 * 512, 512 + 18)


def test_bulk_arrays_keep_line_numbers_and_are_checked(tmp_path: Path) -> None:
    head = '//Maya ASCII 2018 scene\ncreateNode transform -n "t";\ncreateNode mesh -n "m" -p "t";\n'
    bulk = '\tsetAttr -s 3 ".vt[0:2]"\n\t\t0 0 0\n\t\t1 0 0\n\t\t0 1 0;\n'  # lines 4-7
    bad = tmp_path / "bad.ma"
    bad.write_text(head + bulk + 'python("import os");\n')  # line 8
    with pytest.raises(PreviewError) as exc:
        read_ma(bad)
    assert (exc.value.line, exc.value.path) == (8, str(bad))
    bad.write_text(head + bulk.replace("1 0 0", "1 zero 0"))
    with pytest.raises(PreviewError) as exc:
        read_ma(bad)
    assert exc.value.line == 4
    bad.write_text(head + bulk.replace("\t\t0 1 0", "\t\t0 1"))
    with pytest.raises(PreviewError, match="8 values, expected 9"):
        read_ma(bad)


def test_nurbs_curves_are_drawn_as_the_curve() -> None:
    from sceneconv.preview.curves import evaluate

    p = np.array([[0.0, 0, 0], [1, 2, 0], [3, 2, 0], [4, 0, 0]])
    # one cubic span with clamped knots is a Bezier curve: (P0 + 3 P1 + 3 P2 + P3) / 8 halfway
    pts = evaluate(p, 3, np.array([0.0, 0, 0, 1, 1, 1]), 1)
    assert np.allclose(pts[0], p[0]) and np.allclose(pts[-1], p[-1])
    assert np.allclose(pts[len(pts) // 2], (p[0] + 3 * p[1] + 3 * p[2] + p[3]) / 8)
    assert np.array_equal(evaluate(p, 1, np.arange(4.0), 3), p)  # degree 1: the CVs
    ma = CORPUS.parent / "ma" / "maya-usd" / "UsdExportNurbsCurveTest.ma"
    if not ma.is_file():
        pytest.skip(f"Maya corpus not found: {ma}")
    drawing = read_ma(ma)
    doc = parse_file(ma)
    (curve,) = doc.nodes_of_type("nurbsCurve")
    cc = curve.get("cc")  # 3 5 0 no 3 / 10 knots 0 0 0 1 2 3 4 5 5 5 / 8 CVs: clamped
    cvs = np.array(cc[17:17 + 24], dtype=float).reshape(8, 3)
    world = world_matrix(doc, doc.nodes[curve.parent])
    ends = (np.c_[cvs[[0, -1]], np.ones(2)] @ world)[:, :3]
    assert len(drawing.lines) == 5 * 16
    assert np.allclose(drawing.lines[0, 0], ends[0]) and np.allclose(drawing.lines[-1, 1], ends[1])


def test_a_preview_png_gets_the_mode_a_plain_open_gives_as_the_ma_does(tmp_path, capsys):
    """mkstemp's 0600 made previews unreadable to colleagues while the .ma next to them
    was 0644: both get 0666 minus the umask (an existing file keeps its mode)."""
    umask = os.umask(0o022)
    try:
        out = tmp_path / "s.ma"
        assert main(["convert", str(SAMPLE), "-o", str(out), "--preview", "-q"]) == 0
        png = out.with_suffix(".png")
        assert png.stat().st_mode & 0o777 == out.stat().st_mode & 0o777 == 0o644
        png.chmod(0o640)
        assert main(["convert", str(SAMPLE), "-o", str(out), "--preview", "-q"]) == 0
        assert png.stat().st_mode & 0o777 == 0o640
    finally:
        os.umask(umask)
