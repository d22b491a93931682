"""Materials: shading-group membership, per-face materials, colours and texture paths read
back from the .ma equal the source's (tests/support/ase_mini.py reads the ASE side)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from sceneconv.core.convert import convert_file
from sceneconv.core.errors import StrictModeError
from support import ase_mini
from support.assimp_ref import assimp_json, assimp_meshes, require_assimp
from support.corpus import CORPUS, convert, corpus, corpus_files
from sceneconv.maya import parse_file, poly_faces
from support.ma_shading import face_shading, input_node, shape_of, surface_shader

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "materials"


def forward(path: str) -> str:
    return path.replace("\\", "/")


def leaf_for_face(mats: dict, am: ase_mini.AseMesh, face: int, ac3d: bool) -> ase_mini.Blk:
    """The ASE material of a face by the format's rule (docs/format-notes.md ASE §4)."""
    mat = mats[am.material_ref]
    subs = {int(s.nums()[0]): s for s in mat.all("SUBMATERIAL")}
    if subs:
        n = int(mat.one("NUMSUBMTLS").nums()[0])
        return subs[int(am.mtlid[face]) % n]
    if ac3d:
        return mats[int(am.mtlid[face])]
    return mat


def check_materials(ma, src: Path) -> int:
    mats = ase_mini.materials(src)
    ac3d = "AC3D" in src.read_text(encoding="latin-1")[:300]
    checked = 0
    for am in ase_mini.meshes(src):
        _, shape = shape_of(ma, am.name)
        sgs = face_shading(ma, shape, len(am.faces))
        for i, sg in enumerate(sgs):
            shader = ma.node(surface_shader(ma, sg))
            if am.material_ref is None:
                assert shader.get("c") == pytest.approx(am.wire, abs=1e-6)
                checked += 1
                continue
            leaf = leaf_for_face(mats, am, i, ac3d)
            assert shader.get("c") == pytest.approx(leaf.one("MATERIAL_DIFFUSE").nums(), abs=1e-6)
            amb = leaf.one("MATERIAL_AMBIENT").nums()
            if any(amb):
                assert shader.get("ambc") == pytest.approx(amb, abs=1e-6)
            dmap = leaf.one("MAP_DIFFUSE")
            tint = None
            if dmap is None and ac3d:
                # AC3D: the object's texture is only in its MATERIAL_REF material; the
                # face keeps its colour as the texture's tint (docs/format-notes.md ASE §4)
                dmap = mats[am.material_ref].one("MAP_DIFFUSE")
                tint = leaf.one("MATERIAL_DIFFUSE").nums()
            fnode = input_node(ma, f"{shader.name}.c")
            if dmap is not None and dmap.one("BITMAP") is not None:
                assert ma.node(fnode).type == "file"
                assert ma.node(fnode).get("ftn") == forward(dmap.one("BITMAP").text())
                if tint is not None:
                    assert ma.node(fnode).get("cg") == pytest.approx(tint, abs=1e-6)
            else:
                assert fnode is None
            checked += 1
    return checked


@pytest.mark.parametrize("rel", [
    "kgca/object/Turret.ASE",  # Multi/Sub-Object, 30 sub-materials, per-face MTLIDs
    "kgca/object/tree.ASE",  # Multi/Sub-Object with two bitmaps
    "assimp/models-nonbsd/ASE/Rifle.ase",  # AC3D: MTLID is the global material index
    "assimp/models-nonbsd/ASE/Rifle2.ase",
    "gfootball/players/models/fullbody.ase",  # bump maps, 8 materials
    "kgca/fbx/newMan.ASE",  # bump maps
    "assimp/models/ASE/ThreeCubesGreen.ASE",
    "assimp/models/ASE/MotionCaptureROM.ase",  # WIREFRAME_COLOR only
])
def test_corpus_materials_per_face(rel, tmp_path):
    src = corpus(rel)
    ma, _ = convert(src, tmp_path)
    assert check_materials(ma, src) > 0


def test_turret_uses_several_sub_materials_per_mesh(tmp_path):
    src = corpus("kgca/object/Turret.ASE")
    ma, _ = convert(src, tmp_path)
    _, shape = shape_of(ma, "Pivot01")
    am = next(m for m in ase_mini.meshes(src) if m.name == "Pivot01")
    assert len(set(face_shading(ma, shape, len(am.faces)))) == 5  # as Assimp splits it


@pytest.mark.parametrize("path", corpus_files(), ids=lambda p: str(p.relative_to(CORPUS)))
def test_every_mesh_in_exactly_one_shading_group(path, tmp_path):
    ma, _ = convert(path, tmp_path)
    meshes = ma.nodes_of_type("mesh")
    for m in meshes:
        face_shading(ma, m.name, len(poly_faces(m)))
    # every shading group used is complete: material, partition, light links
    names = {m.name for m in meshes}
    sgs = {dst.rsplit(".", 1)[0].lstrip(":") for src, dst, _ in ma.connections
           if dst.endswith(".dsm") and src.split(".", 1)[0] in names}
    for sg in sgs - {"initialShadingGroup"}:
        assert ma.node(sg).type == "shadingEngine"
        surface_shader(ma, sg)
        assert (f"{sg}.pa", ":renderPartition.st") in [(s, d) for s, d, _ in ma.connections]
        links = {(r[0], r[2]) for r in ma.relationships if r[1] == ":lightLinker1"}
        assert ("link", f"{sg}.message") in links and ("shadowLink", f"{sg}.message") in links


def test_materials_and_textures_agree_with_assimp(tmp_path):
    """Assimp reads Standard materials' colours and bitmap paths right (fullbody.ase)."""
    require_assimp()
    src = corpus("gfootball/players/models/fullbody.ase")
    ma, _ = convert(src, tmp_path)
    doc = assimp_json(src)
    for rec in assimp_meshes(src):
        props = doc["materials"][rec.material_index]["properties"]
        diffuse = next(p["value"] for p in props if p["key"] == "$clr.diffuse")
        files = [p["value"] for p in props if p["key"] == "$tex.file"]
        _, shape = shape_of(ma, rec.node_name)
        (sg,) = set(face_shading(ma, shape, 1))
        shader = surface_shader(ma, sg)
        assert ma.node(shader).get("c") == pytest.approx(diffuse, abs=1e-3)
        ours = [ma.node(input_node(ma, f"{shader}.c")).get("ftn")]
        bump = input_node(ma, f"{shader}.n")
        if bump is not None:
            ours.append(ma.node(input_node(ma, f"{bump}.bv")).get("ftn"))
        assert sorted(ours) == sorted(files)


def test_fixture_face_materials(tmp_path):
    src = DATA / "face_materials.ase"
    ma, report = convert(src, tmp_path)
    # MTLIDs 0 3 2 1 wrap modulo NUMSUBMTLS 2
    _, wall = shape_of(ma, "Wall")
    sgs = face_shading(ma, wall, 4)
    assert [surface_shader(ma, s) for s in sgs] == ["Bricks", "Glass", "Bricks", "Glass"]
    bricks, glass = ma.node("Bricks"), ma.node("Glass")
    assert bricks.type == "phong" and glass.type == "blinn"
    assert bricks.get("sc") == pytest.approx((0.45, 0.4, 0.35))  # specular x SHINESTRENGTH
    assert bricks.get("cp") == pytest.approx(2 ** 4)  # 2^(10 x SHINE 0.4)
    assert glass.get("ec") == pytest.approx(math.sqrt(2 / 18))
    # diffuse bitmap with UVW tiling, offset and angle
    f = input_node(ma, "Bricks.c")
    assert ma.node(f).get("ftn") == "C:/Textures/Walls/bricks.tga"
    p2d = ma.node(input_node(ma, f"{f}.uv"))
    assert p2d.type == "place2dTexture"
    assert p2d.get("re") == pytest.approx((2, 3)) and p2d.get("of") == pytest.approx((0.25, -0.5))
    assert p2d.get("rf") == pytest.approx(math.degrees(0.5))
    links = {(s, d) for s, d, _ in ma.connections}
    for src_attr, dst_attr in (("c", "c"), ("o", "uv"), ("ofs", "fs"), ("r", "ro"), ("re", "re")):
        assert (f"{p2d.name}.{src_attr}", f"{f}.{dst_attr}") in links
    assert (f"{f}.msg", ":defaultTextureList1.tx") in links
    assert (f"{p2d.name}.msg", ":defaultRenderUtilityList1.u") in links
    # bump through bump2d, MAP_AMOUNT as depth
    bump = ma.node(input_node(ma, "Bricks.n"))
    assert bump.type == "bump2d" and bump.get("bd") == pytest.approx(0.3)
    assert ma.node(input_node(ma, f"{bump.name}.bv")).get("ftn") == "C:/Textures/Walls/bricks_bump.tga"
    # opacity (UNC path keeps its leading //), specular, self-illumination maps
    assert ma.node(input_node(ma, "Glass.it")).get("ftn") == "//server/share/glass_mask.png"
    assert ma.node(input_node(ma, "Glass.sc")).get("ftn") == "spec.png"
    assert ma.node(input_node(ma, "Glass.ic")).get("ftn") == "glow.png"
    # the reflection bitmap (explicit UVs) feeds reflectedColor, its amount is reflectivity
    assert ma.node(input_node(ma, "Glass.rc")).get("ftn") == "env.png"
    # two-sided transparent material: transparency as Maya's colour, mesh stays double-sided
    veil = ma.node(surface_shader(ma, face_shading(ma, shape_of(ma, "Curtain")[1], 2)[0]))
    assert veil.get("it") == pytest.approx((0.6, 0.6, 0.6))
    assert veil.get("ic") == pytest.approx((0.5, 0.5, 0.5))
    assert ma.node(shape_of(ma, "Curtain")[1]).get("ds") is None
    assert ma.node(wall).get("ds") is False  # single-sided materials only
    # Constant shading -> lambert; MTLIDs of a plain material are ignored, as Max does
    floor_sg = face_shading(ma, shape_of(ma, "Floor")[1], 2)
    assert len(set(floor_sg)) == 1 and ma.node(surface_shader(ma, floor_sg[0])).type == "lambert"
    # no material: the wireframe colour; neither: Maya's initial shading group
    wired = ma.node(surface_shader(ma, face_shading(ma, shape_of(ma, "Wired")[1], 2)[0]))
    assert wired.type == "lambert" and wired.get("c") == pytest.approx((0.2, 0.4, 0.6))
    assert face_shading(ma, shape_of(ma, "Bare")[1], 2) == ["initialShadingGroup"] * 2
    # every material listed, every SG in the render partition (Maya's default lists)
    for shader in ("Bricks", "Glass", "Veil", "Matte", wired.name):
        assert (f"{shader}.msg", ":defaultShaderList1.s") in links
        info = [d for s, d in links if s == f"{shader}.msg" and d.endswith(".m")]
        assert len(info) == 1 and ma.node(info[0].rsplit(".", 1)[0]).type == "materialInfo"


def test_missing_textures_reported_not_fatal_and_texture_root(tmp_path):
    src = DATA / "face_materials.ase"
    ma, report = convert(src, tmp_path, strict=True)  # missing files never fail, even strict
    missing = [p.message for p in report.problems if "texture file not found" in p.message]
    assert len(missing) == 6  # (the reflection map's env.png included)
    root = tmp_path / "tex"
    root.mkdir()
    (root / "bricks.tga").write_bytes(b"")
    ma, report = convert(src, tmp_path, texture_root=str(root))
    f = ma.node(input_node(ma, "Bricks.c"))
    assert f.get("ftn") == f"{root.as_posix()}/bricks.tga"
    assert not any("bricks.tga" in p.message for p in report.problems)
    assert sum("texture file not found" in p.message for p in report.problems) == 5


def test_material_plugin_disabled_meshes_stay_shaded(tmp_path):
    from sceneconv.core.manager import make_plugin_manager
    src = DATA / "face_materials.ase"
    out = tmp_path / "off.ma"
    convert_file(src, out, pm=make_plugin_manager(disable=["material"]))
    ma = parse_file(out)
    for m in ma.nodes_of_type("mesh"):
        assert face_shading(ma, m.name, len(poly_faces(m))) == ["initialShadingGroup"] * len(poly_faces(m))
    assert not ma.nodes_of_type("shadingEngine")


def test_unknown_material_ref_falls_back_to_wire_colour(tmp_path):
    text = (DATA / "face_materials.ase").read_text().replace("*MATERIAL_REF 2", "*MATERIAL_REF 9")
    src = tmp_path / "badref.ase"
    src.write_text(text)
    ma, report = convert(src, tmp_path)
    assert any("MATERIAL_REF 9" in p.message for p in report.problems)
    assert face_shading(ma, shape_of(ma, "Floor")[1], 2) == ["initialShadingGroup"] * 2
    with pytest.raises(StrictModeError):
        convert(src, tmp_path, strict=True)


@pytest.mark.parametrize("rel", ["assimp/models-nonbsd/ASE/Rifle.ase",
                                 "assimp/models-nonbsd/ASE/Rifle2.ase"])
def test_ac3d_rifles_are_textured(rel, tmp_path):
    """AC3D: faces' MTLIDs pick the colour material, the object's texture sits only in the
    MATERIAL_REF material: every face shows the texture (it has UVs), tinted by its own
    material's diffuse colour, and the repair is reported at the object's line."""
    src = corpus(rel)
    ma, report = convert(src, tmp_path)
    mats = ase_mini.materials(src)
    for am in ase_mini.meshes(src):
        ref_bitmap = mats[am.material_ref].one("MAP_DIFFUSE").one("BITMAP").text()
        _, shape = shape_of(ma, am.name)
        assert len(ma.node(shape).array("uvst[0].uvsp", width=2)) > 0
        for i, sg in enumerate(face_shading(ma, shape, len(am.faces))):
            f = ma.node(input_node(ma, f"{surface_shader(ma, sg)}.c"))
            assert f.get("ftn") == forward(ref_bitmap), i
            colour = mats[int(am.mtlid[i])].one("MATERIAL_DIFFUSE").nums()
            assert f.get("cg") == pytest.approx(colour, abs=1e-6)
    assert any("AC3D" in p.message and p.line > 0 for p in report.problems)


def test_a_missing_texture_is_located_at_its_bitmap_row_alike_in_log_and_json(tmp_path, capsys):
    import json

    from sceneconv.cli import main

    src = DATA / "face_materials.ase"
    main(["convert", str(src), "-o", str(tmp_path / "a.ma"), "--json"])
    captured = capsys.readouterr()
    problems = [p for p in json.loads(captured.out)["files"][0]["problems"]
                if p["code"] == "material.texture-not-found"]
    lines = src.read_text().splitlines()
    assert problems
    for p in problems:
        row = lines[p["line"] - 1]
        assert row[p["col"] - 1:].startswith("*BITMAP "), (p, row)  # its column, 1-based
        assert f"{src}:{p['line']}:{p['col']}: {p['message']}" in captured.err
