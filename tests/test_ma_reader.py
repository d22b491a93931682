"""Tests of the strict .ma reader (sceneconv.maya) on real Maya files and on snippets."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from sceneconv.maya import (
    MaError,
    MaSyntaxError,
    euler_matrix,
    face_vertex_loops,
    iter_strings,
    local_matrix,
    mesh_world_triangles,
    nurbs_curve,
    parse,
    parse_file,
    poly_faces,
    world_matrix,
)

PROJECT_ROOT = Path(__file__).resolve().parents[1]
CORPUS = PROJECT_ROOT.parent / "shared" / "corpus"
MA_DIR = CORPUS / "ma"
MA_FILES = sorted(MA_DIR.glob("**/*.ma")) if MA_DIR.is_dir() else []
needs_corpus = pytest.mark.skipif(not MA_FILES, reason=f"Maya corpus not found at {MA_DIR} (../shared/corpus from the project root)")

HDR = "//Maya ASCII 2018 scene\n"


def _ma(body: str):
    return parse(HDR + body)


# --------------------------------------------------------------------------------------------
# corpus
# --------------------------------------------------------------------------------------------


@needs_corpus
@pytest.mark.parametrize("path", MA_FILES or [None], ids=lambda p: p.name if p else "no-corpus")
def test_every_corpus_file_parses(path):
    text = path.read_text(encoding="latin-1")
    ma = parse(text)
    # the regex fast path and the character-level tokenizer agree
    from sceneconv.maya.tokens import _tokenize_slow, tokenize

    assert list(tokenize(text)) == list(_tokenize_slow(text))
    assert ma.units.get("linear") == "centimeter"
    assert ma.requires and ma.requires[0][0] == "maya"
    assert len(ma.nodes) == text.count("\ncreateNode ")
    # every mesh that carries cached geometry rebuilds into closed, chained face loops
    for nd in ma.nodes_of_type("mesh"):
        if any(k == "vt" or k.startswith("vt[") for k in nd.attrs):
            tris = mesh_world_triangles(ma, nd.key)
            assert tris.shape[1:] == (3, 3) and len(tris) > 0
            assert np.isfinite(tris).all()


@needs_corpus
def test_corpus_cube_is_a_closed_box_at_its_translation():
    ma = parse_file(MA_DIR / "maya-usd" / "UsdExportCameraTest.ma")
    assert ma.node("CubeOrthoTopRight").get("t") == (22.5, 0, 22.5)
    shape = ma.node("CubeOrthoTopRightShape")
    assert shape.parent == "CubeOrthoTopRight"
    assert shape.array("vt", width=3).shape == (8, 3)
    assert shape.array("uvst[0].uvsp", width=2).shape == (14, 2)
    faces = poly_faces(shape)
    assert len(faces) == 6 and all(len(f.f) == 4 and len(f.mu[0]) == 4 for f in faces)
    assert face_vertex_loops(shape)[0] == [0, 1, 3, 2]  # f 4 0 5 -2 -5

    tris = mesh_world_triangles(ma, "CubeOrthoTopRightShape")
    assert tris.shape == (12, 3, 3)
    pts = tris.reshape(-1, 3)
    np.testing.assert_allclose(pts.min(0), [20, -2.5, 20])
    np.testing.assert_allclose(pts.max(0), [25, 2.5, 25])
    # closed and consistently oriented: every directed edge once, its reverse once
    key = lambda p: tuple(np.round(p, 6))
    directed = Counter()
    for t in tris:
        for a, b in ((0, 1), (1, 2), (2, 0)):
            directed[(key(t[a]), key(t[b]))] += 1
    assert all(n == 1 for n in directed.values())
    assert all((b, a) in directed for (a, b) in directed)
    # outward normals: signed volume = +5^3
    vol = sum(np.dot(t[0], np.cross(t[1], t[2])) for t in tris) / 6.0
    assert vol == pytest.approx(125.0)


@needs_corpus
def test_joint_world_matrices_match_maya_bind_pose():
    """Joints c, d, e of bindTransformsExport.ma are at their bind pose: the composed
    S·RA·R·JO·T chain must reproduce the world matrix Maya stored in .bps."""
    ma = parse_file(MA_DIR / "maya-usd" / "bindTransformsExport.ma")
    for name in ("c", "d", "e", "lf_joint"):
        nd = ma.node(name)
        np.testing.assert_allclose(world_matrix(ma, name), nd.get("bps"), atol=1e-5)


@needs_corpus
def test_duplicate_names_get_dag_path_keys():
    ma = parse_file(MA_DIR / "maya-usd" / "UsdExportUVSetMappingsTest.ma")
    # transform "pPlane3" with a mesh also called "pPlane3" under it
    assert ma.node("|pPlane3").type == "transform"
    shape = ma.node("|pPlane3|pPlane3")
    assert shape.type == "mesh" and shape.parent == "|pPlane3"
    with pytest.raises(MaError):
        ma.node("pPlane3")  # ambiguous short name
    assert ("|pPlane3|pPlane3.iog", "blinn1SG.dsm", {"na": True}) in ma.connections


@needs_corpus
def test_pnts_tweaks_and_pivots_are_applied():
    ma = parse_file(MA_DIR / "maya-usd" / "UsdExportMeshTest.ma")
    shape = ma.node("TestNormalsMeshShape")
    shape.array("vt", width=3)  # the points parse (pt offsets are checked below)
    pt = shape.array("pt", width=3, fill=0.0)
    assert np.abs(pt).max() > 1000  # large tweaks
    tris = mesh_world_triangles(ma, "TestNormalsMeshShape")
    assert tris.shape == (8, 3, 3)
    # rp == sp and r ~ 0: world ≈ (vt + pt) + rpt + parent transform
    M = world_matrix(ma, "TestNormalsMesh")
    np.testing.assert_allclose(M[3, :3] - world_matrix(ma, "UsdExportMeshTest")[3, :3],
                               ma.node("TestNormalsMesh").get("rpt"), atol=1e-6)


# --------------------------------------------------------------------------------------------
# rejections
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "stmt",
    [
        'python("import os");',
        'system("rm -rf /");',
        'eval "x";',
        'print "hello";',
        'source "evil.mel";',
        '`ls`;',
        '$x = 1;',
        'createNode transform -n "a";\n\tsetAttr ".t" -type "double3" 0 0 `system "x"`;',
        'createNode transform -n "a";\n\tsetAttr ".t" -type "double3" 0 0 $v;',
        'createNode transform -n "a";\n\tsetAttr ".tx" nan;',
        'createNode transform -n "a";\n\tsetAttr ".tx" inf;',
        'createNode transform -n "a";\n\tsetAttr -bogus 1 ".tx" 1;',
        'createNode transform -n "a" -zz;',
        'createNode transform -n "a";\n\tsetAttr ".tx" 1',  # missing ;
        'fileInfo "a" "b" ; python "x";',
        'createNode script -n "s";\n\tsetAttr ".b" -type "string" ( "a" + python("x") );',
    ],
)
def test_rejects_non_ma_statements(stmt):
    with pytest.raises(MaSyntaxError):
        _ma(stmt)


def test_rejects_unterminated_string_with_line_number():
    with pytest.raises(MaSyntaxError) as ei:
        _ma('requires maya "2018";\nfileInfo "a" "b;\n')
    assert ei.value.line == 3


def test_rejects_raw_newline_in_string():
    with pytest.raises(MaSyntaxError) as ei:
        _ma('createNode transform -n "a";\nsetAttr ".x" -type "string" "one\ntwo";\n')
    assert "newline" in str(ei.value) and ei.value.line == 3


def test_rejects_unknown_escape_and_missing_header():
    with pytest.raises(MaSyntaxError):
        _ma('fileInfo "a" "C:\\dir";')
    with pytest.raises(MaSyntaxError):
        parse('requires maya "2018";')


def test_rejects_inconsistent_counts():
    with pytest.raises(MaSyntaxError):  # 7 values for 3 elements
        _ma('createNode mesh -n "m";\n\tsetAttr -s 3 ".vt[0:2]" 0 0 0 1 1 1 2;')
    with pytest.raises(MaSyntaxError):  # -ch does not match the edge count
        _ma('createNode mesh -n "m";\n\tsetAttr -s 1 -ch 4 ".fc[0]" -type "polyFaces" f 3 0 1 2;')
    with pytest.raises(MaSyntaxError):  # 2 faces for a range of 1
        _ma('createNode mesh -n "m";\n\tsetAttr ".fc[0]" -type "polyFaces" f 3 0 1 2 f 3 0 1 2;')


@pytest.mark.parametrize("data", [
    "1 2 0 no 3 2 0 1 3 0 0 0 1 0 0 2 0 0",  # 2 knots for 2 spans of degree 1 (needs 3)
    "1 2 0 no 3 3 0 1 2 2 0 0 0 1 0 0",  # 2 CVs for 2 spans of degree 1 (needs 3)
    "1 2 2 no 3 3 0 1 2 3 0 0 0 1 0 0 2 0 0",  # periodic, but the last CV is not the first
    "1 2 0 no 3 3 0 2 1 3 0 0 0 1 0 0 2 0 0",  # decreasing knots
    "1 2 0 maybe 3 3 0 1 2 3 0 0 0 1 0 0 2 0 0",  # rational flag not yes/no
])
def test_rejects_malformed_nurbs_curve_data(data):
    with pytest.raises(MaSyntaxError):
        _ma(f'createNode nurbsCurve -n "c";\n\tsetAttr ".cc" -type "nurbsCurve" {data};')


def test_reads_and_evaluates_nurbs_curves():
    ma = _ma('createNode nurbsCurve -n "c";\n\tsetAttr ".cc" -type "nurbsCurve" '
             "1 3 2 no 3 4 0 1 2 3 4 0 0 0 1 0 0 1 1 0 0 0 0;")
    curve = nurbs_curve(ma.node("c"))
    assert (curve.degree, curve.spans, curve.form) == (1, 3, 2)
    assert np.allclose(curve.evaluate([0.5, 2.5]), [[0.5, 0, 0], [0.5, 0.5, 0]])


@pytest.mark.parametrize("stmt", [
    'setAttr ".it[0].itg[0].iti[6000].ipt" -type "pointArray" 2 0 0 0 1;',
    'setAttr ".it[0].itg[0].iti[6000].ict" -type "componentList" 2 "vtx[0]";',
    'setAttr ".it[0].itg[0].iti[6000].ict" -type "componentList" 1 "vtx[0";',
])
def test_rejects_inconsistent_point_and_component_lists(stmt):
    with pytest.raises(MaSyntaxError):
        _ma(f'createNode blendShape -n "b";\n\t{stmt}')


# --------------------------------------------------------------------------------------------
# tokenizer and model
# --------------------------------------------------------------------------------------------


def test_comments_strings_concatenation_and_multiline_statements():
    ma = _ma(
        "/* block\n comment */ requires maya \"2018\" ;\n"
        "currentUnit -l centimeter -a degree -t film;\n"
        'fileInfo "osv" "Win (Build 9200)\\n";  // trailing comment\n'
        'createNode script -n "s";\n'
        '\tsetAttr ".b" -type "string" (\n\t\t"a \\"q\\" \\\\ \\t" \n\t\t+ "b");\n'
        'connectAttr "a.o"\n\t\t "b.i"\n\t\t;\n'
    )
    assert ma.requires == [("maya", "2018")]
    assert ma.units == {"linear": "centimeter", "angle": "degree", "time": "film"}
    assert ma.file_info["osv"] == "Win (Build 9200)\n"
    assert ma.node("s").get("b") == 'a "q" \\ \tb'
    assert ma.connections == [("a.o", "b.i", {})]


def test_createnode_without_name_gets_maya_style_name():
    ma = _ma('createNode transform;\n\tsetAttr ".tx" 1;\ncreateNode transform;\n')
    assert list(ma.nodes) == ["transform1", "transform2"]
    assert ma.node("transform1").get("tx") == 1


def test_iter_strings_sees_every_literal():
    text = HDR + 'fileInfo "k" "v";\ncreateNode script -n "s";\nsetAttr ".b" -type "string" ("x" + "y");\n'
    assert [s for _, s in iter_strings(text)] == ["k", "v", "s", ".b", "string", "x", "y"]
    assert [ln for ln, _ in iter_strings(text)] == [2, 2, 3, 4, 4, 4, 4]


def test_createnode_flags_parent_select_and_chunked_arrays():
    ma = _ma(
        'createNode transform -name "grp";\n'
        'createNode transform -n "box" -parent "grp";\n'
        '\tsetAttr ".t" -type "double3" 1 2 3;\n'
        '\tsetAttr ".rx" 90;\n'
        'createNode mesh -n "boxShape" -p "|grp|box";\n'
        '\tsetAttr -k off ".v";\n'
        '\tsetAttr -s 4 ".vt";\n'
        '\tsetAttr ".vt[0:1]" 0 0 0 1 0 0;\n'
        '\tsetAttr ".vt[2:3]" 1 1 0 0 1 0;\n'
        '\tsetAttr -s 4 ".ed[0:3]" 0 1 0 1 2 0 2 3 0 3 0 0;\n'
        '\tsetAttr -s 4 ".uvst[0].uvsp[0:3]" -type "float2" 0 0 1 0 1 1 0 1;\n'
        '\tsetAttr -s 1 -ch 4 ".fc[0]" -type "polyFaces" f 4 0 1 2 3 mu 0 4 0 1 2 3 mc 0 4 0 -1 1 -1;\n'
        'createNode lambert -n "mat" -s -ss;\n'
        'createNode transform -n "other";\n'
        'parent -s -nc -r -add "boxShape" "other";\n'
        'select -ne :time1;\n\tsetAttr ".o" 1;\n'
        'relationship "link" ":lightLinker1" "SG.message" ":defaultLightSet.message";\n'
    )
    assert list(ma.nodes) == ["grp", "box", "boxShape", "mat", "other"]
    shape = ma.node("boxShape")
    assert shape.parent == "box" and shape.extra_parents == ["other"]
    assert ma.path(shape) == "|grp|box|boxShape"
    assert ma.node("|grp|box") is ma.node("box")
    assert ma.node("box").get("t") == (1, 2, 3)
    np.testing.assert_array_equal(shape.array("vt", 3), [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    assert shape.array("ed", 3, dtype=int)[:, :2].tolist() == [[0, 1], [1, 2], [2, 3], [3, 0]]
    (face,) = poly_faces(shape)
    assert face.f == [0, 1, 2, 3] and face.mu == {0: [0, 1, 2, 3]} and face.mc == {0: [0, -1, 1, -1]}
    assert ma.default_nodes["time1"].get("o") == 1
    assert ma.relationships == [("link", ":lightLinker1", "SG.message", ":defaultLightSet.message")]
    # world: rotate x 90 then translate (1,2,3): local (0,1,0) -> (0,0,1) + t
    tris = mesh_world_triangles(ma, "boxShape")
    assert tris.shape == (2, 3, 3)
    np.testing.assert_allclose(tris[0], [[1, 2, 3], [2, 2, 3], [2, 2, 4]], atol=1e-12)


def test_open_edge_loop_raises():
    ma = _ma(
        'createNode mesh -n "m";\n'
        '\tsetAttr ".vt[0:3]" 0 0 0 1 0 0 1 1 0 0 1 0;\n'
        '\tsetAttr ".ed[0:3]" 0 1 0 1 2 0 2 3 0 3 0 0;\n'
        '\tsetAttr ".fc[0]" -type "polyFaces" f 3 0 1 3;\n'  # 0->1, 1->2, 3->0: 2 != 3
    )
    with pytest.raises(MaError, match="chain"):
        face_vertex_loops(ma.node("m"))
    ma2 = _ma(
        'createNode mesh -n "m";\n'
        '\tsetAttr ".vt[0:2]" 0 0 0 1 0 0 1 1 0;\n'
        '\tsetAttr ".ed[0:2]" 0 1 0 1 2 0 0 2 0;\n'
        '\tsetAttr ".fc[0]" -type "polyFaces" f 3 0 1 -3;\n'  # -3 = edge 2 reversed: 2->0
    )
    assert face_vertex_loops(ma2.node("m")) == [[0, 1, 2]]


# --------------------------------------------------------------------------------------------
# transforms
# --------------------------------------------------------------------------------------------


def _xform(body: str, name: str = "x"):
    ma = _ma(f'createNode transform -n "{name}";\n' + body)
    return ma, ma.node(name)


@pytest.mark.parametrize("ro", range(6))
def test_trs_matches_scipy(ro):
    Rot = pytest.importorskip("scipy.spatial.transform").Rotation
    t, r, s = (1.5, -2.0, 3.25), (30.0, -50.0, 70.0), (2.0, 0.5, 1.5)
    _, nd = _xform(
        f'\tsetAttr ".t" -type "double3" {t[0]} {t[1]} {t[2]};\n'
        f'\tsetAttr ".r" -type "double3" {r[0]} {r[1]} {r[2]};\n'
        f'\tsetAttr ".s" -type "double3" {s[0]} {s[1]} {s[2]};\n'
        f'\tsetAttr ".ro" {ro};\n'
    )
    order = ["xyz", "yzx", "zxy", "xzy", "yxz", "zyx"][ro]
    # scipy lowercase = extrinsic: first letter applied first; column-vector matrix
    rot = Rot.from_euler(order, [r["xyz".index(c)] for c in order], degrees=True).as_matrix()
    expected = np.eye(4)
    expected[:3, :3] = np.diag(s) @ rot.T  # row vectors: S then R
    expected[3, :3] = t
    np.testing.assert_allclose(local_matrix(nd), expected, atol=1e-12)
    # and on a point, column-vector style: p' = R (s*p) + t
    p = np.array([0.3, -0.7, 1.1])
    np.testing.assert_allclose((np.r_[p, 1] @ local_matrix(nd))[:3], rot @ (np.array(s) * p) + t, atol=1e-12)


def test_xyz_applies_x_first():
    # (0,1,0) rotated 90° about X -> (0,0,1), then 90° about Z -> (0,0,1) stays; Z-first would give (-1,0,0) → X → ...
    v = np.array([0, 1, 0, 1]) @ euler_matrix((90, 0, 90), "xyz")
    np.testing.assert_allclose(v[:3], [0, 0, 1], atol=1e-12)
    v = np.array([0, 1, 0, 1]) @ euler_matrix((90, 0, 90), "zyx")
    np.testing.assert_allclose(v[:3], [-1, 0, 0], atol=1e-12)


def test_pivots_stay_fixed_and_shear():
    _, nd = _xform(
        '\tsetAttr ".r" -type "double3" 10 20 30;\n'
        '\tsetAttr ".s" -type "double3" 2 3 4;\n'
        '\tsetAttr ".rp" -type "double3" 1 2 3;\n'
        '\tsetAttr ".sp" -type "double3" 1 2 3;\n'
    )
    M = local_matrix(nd)
    np.testing.assert_allclose(np.array([1, 2, 3, 1]) @ M, [1, 2, 3, 1], atol=1e-12)
    _, nd2 = _xform('\tsetAttr ".sh" -type "double3" 0.5 0 0;\n')
    np.testing.assert_allclose(np.array([0, 1, 0, 1]) @ local_matrix(nd2), [0.5, 1, 0, 1])  # y gains xy*y in x
    _, nd3 = _xform('\tsetAttr ".t" -type "double3" 1 0 0;\n\tsetAttr ".rpt" -type "double3" 0 5 0;\n'
                    '\tsetAttr ".spt" -type "double3" 0 0 7;\n')
    np.testing.assert_allclose(local_matrix(nd3)[3, :3], [1, 5, 7])


def test_world_matrix_composes_parents_and_joint_orient():
    ma = _ma(
        'createNode transform -n "p";\n\tsetAttr ".t" -type "double3" 10 0 0;\n\tsetAttr ".r" -type "double3" 0 0 90;\n'
        'createNode transform -n "c" -p "p";\n\tsetAttr ".t" -type "double3" 1 0 0;\n'
        'createNode joint -n "j";\n\tsetAttr ".t" -type "double3" 0 1 0;\n'
        '\tsetAttr ".jo" -type "double3" 0 0 90;\n\tsetAttr ".r" -type "double3" 90 0 0;\n'
    )
    np.testing.assert_allclose(world_matrix(ma, "c")[3, :3], [10, 1, 0], atol=1e-12)
    J = world_matrix(ma, "j")
    np.testing.assert_allclose(J, euler_matrix((90, 0, 0)) @ euler_matrix((0, 0, 90)) @ np.array(
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 1, 0, 1]]), atol=1e-12)


@pytest.mark.parametrize("text, kinds", [
    # a rate is one word, not a number followed by stray text
    ("currentUnit -t 23.976fps;", ["word", "flag", "word", "punct"]),
    ("currentUnit -t 29.97df;", ["word", "flag", "word", "punct"]),
    ("currentUnit -t 6000fps;", ["word", "flag", "word", "punct"]),
    # only digits then fps/df make a rate: a number stays a number, the rest stays refused
    ("setAttr \".t\" 20 5;", ["word", "str", "num", "num", "punct"]),
])
def test_time_rates_are_words_in_both_tokenizers(text: str, kinds: list[str]) -> None:
    from sceneconv.maya.tokens import _tokenize_slow, tokenize

    fast = list(tokenize(text))
    assert fast == list(_tokenize_slow(text))
    assert [t.kind for t in fast] == kinds


@pytest.mark.parametrize("text", ["currentUnit -t 20fpsx;", "currentUnit -t 20fp;",
                                  "currentUnit -t 1.fps;"])
def test_what_only_looks_like_a_rate_is_stray_text(text: str) -> None:
    from sceneconv.maya.tokens import tokenize

    with pytest.raises(MaSyntaxError, match="unexpected text"):
        list(tokenize(text))
