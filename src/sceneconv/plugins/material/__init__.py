"""Materials and textures: ``*MATERIAL_LIST``, ``MATERIAL_REF``, ``WIREFRAME_COLOR``.

Facts this relies on (docs/format-notes.md ASE §4, MA §3.6):
* ``*MATERIAL_REF i`` selects top-level material i. For a Multi/Sub-Object material each
  face's ``*MESH_MTLID m`` selects ``SUBMATERIAL m mod NUMSUBMTLS`` (Max wraps ids).
* AC3D writes one flat list of plain materials and uses MTLID as the *global* material
  index (``Rifle.ase``: ``MATERIAL_REF 0``, MTLIDs up to 20, 21 materials). Rule applied:
  when the file's ``*COMMENT`` names AC3D, the referenced material is not
  Multi/Sub-Object and every MTLID of the mesh indexes a top-level material, the MTLID is
  that index; otherwise MTLIDs of a plain material are ignored, as Max ignores them.
  AC3D keeps one texture per *object* and writes it only into the MATERIAL_REF material
  (the rifles' faces use material 19 or 21, their texture is in material 0): each face's
  material gets the object's maps it lacks, the texture tinted by the face's colour
  (``file.cg``, as AC3D modulates the texture by the surface colour).
* An object without ``MATERIAL_REF`` has ``WIREFRAME_COLOR r g b`` (Max's display colour):
  it gets a lambert of that colour, never no shading group (an unassigned mesh is green).
* Per used material Maya writes material, shadingEngine (``.ihi 0``, ``.ro yes``),
  materialInfo, ``SG.pa -> :renderPartition.st``, ``mat.msg -> :defaultShaderList1.s``
  and light-linking relationships; per file texture the 18 place2dTexture connections,
  ``file.msg -> :defaultTextureList1.tx`` and ``place2d.msg ->
  :defaultRenderUtilityList1.u`` (UsdExportUVSetMappingsTest.ma, TextureTest.ma).

Conversion choices (docs/plugins/materials-uv.md):
* MATERIAL_SHADING Blinn (and unknown/missing: Max's default) -> blinn, Phong and Metal ->
  phong, Constant -> lambert. ``c`` = diffuse with ``dc`` 1 (Max's colour is the final
  one), ``ambc`` = ambient, ``sc`` = specular x SHINESTRENGTH (Metal: diffuse x
  SHINESTRENGTH), ``it`` = TRANSPARENCY grey, ``ic`` = SELFILLUM x diffuse (or the
  self-illumination colour), ``rfl`` 0 (a Standard material reflects only through a map).
* Glossiness -> specular exponent ``2^(10 x SHINE)`` (SHINE > 1 is taken as a raw
  exponent, as AC3D writes it); phong ``cp`` = exponent (2..100), blinn ``ec`` =
  sqrt(2 / (exponent + 2)). SHINE 0.43 gives Maya's own defaults (cp 20, ec 0.3).
* Maps: DIFFUSE -> ``c``, SPECULAR -> ``sc``, SELFILLUM -> ``ic``, OPACITY -> ``it`` through
  ``file.ot`` (luminance, Max's "RGB intensity"; the diffuse file's alpha when it is the
  same bitmap), BUMP -> bump2d (``bd`` = MAP_AMOUNT; "Normal Bump" -> tangent-space
  normals). UVW tiling -> ``re``, offset -> ``of``, angle (radians) -> ``rf`` in degrees.
* MATERIAL_TWOSIDED: a mesh whose materials are all single-sided gets ``.ds no``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import re
from dataclasses import dataclass, field

import numpy as np

from sceneconv.plugin import (hookimpl, HandlerRegistry, Block, ConvertContext, Position, Scene,
                             Node, FaceGroup, MaWriter, NodeBlock, AseSyntaxError, distinct,
                             TextureRecord)

from . import extras, search
from .model import Material, TexMap
from .parse import block_index, parse_material

PLACE2D_TO_FILE = (("c", "c"), ("tf", "tf"), ("rf", "rf"), ("mu", "mu"), ("mv", "mv"),
                   ("s", "s"), ("wu", "wu"), ("wv", "wv"), ("re", "re"), ("of", "of"),
                   ("r", "ro"), ("n", "n"), ("vt1", "vt1"), ("vt2", "vt2"), ("vt3", "vt3"),
                   ("vc1", "vc1"), ("o", "uv"), ("ofs", "fs"))


@dataclass(slots=True, eq=False)
class Shader:
    """One used Maya material + shading group: a leaf ASE material or a wire colour."""

    key: str
    material: Material | None
    wire: tuple[float, float, float] | None = None
    name: str = ""
    sg: str = ""
    info: str = ""
    two_sided: bool = False
    nodes: dict[str, str] = field(default_factory=dict)


@dataclass(slots=True)
class MaterialScene:
    """What this plugin keeps about a file: ``scene.state(MaterialScene)``."""

    shaders: dict[str, Shader] = field(default_factory=dict)  # by Maya shader name
    missing: set[str] = field(default_factory=set)  # texture paths reported missing
    #: BITMAP path as written -> the path the .ma names (each resolved, reported, recorded
    #: and copied once per file)
    resolved: dict[str, str] = field(default_factory=dict)



# -- options and handlers ------------------------------------------------------------------
@hookimpl
def sceneconv_add_options(group: argparse._ArgumentGroup) -> None:
    group.add_argument("--texture-root", dest="texture_root", default=None, metavar="DIR",
                       help="look for every texture in DIR (by file name) instead of the path "
                            "written in the .ase (the older single-folder form of "
                            "--texture-path; a relative DIR is taken from the .ase's folder)")
    group.add_argument("--texture-path", dest="texture_paths", action="append", default=None,
                       type=search.absolute, metavar="DIR",
                       help="search DIR and its subfolders for each texture by file name "
                            "(any case; failing that the same name with another image "
                            "extension); repeatable, searched in the order given; a relative "
                            "DIR is taken from the current folder")


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    register("MATERIAL_LIST", _material_list, consumes=("MATERIAL_COUNT", "MATERIAL"))
    register("GEOMOBJECT/MATERIAL_REF", _material_ref)
    register("GEOMOBJECT/WIREFRAME_COLOR", _wireframe_color)


def _material_list(block: Block, ctx: ConvertContext) -> None:
    count = None
    c = block.child("MATERIAL_COUNT")
    if c is not None:
        try:
            count = c.integer()
        except AseSyntaxError as exc:
            ctx.problem(f"{exc.message}; the MATERIAL blocks are counted instead", c,
                        code="material.bad-count")
    mats = block.all("MATERIAL")
    last = -1
    for mb in mats:
        i = block_index(mb, last, ctx.scene.materials, "MATERIAL", ctx)
        if i is None:
            continue
        last = i
        if i in ctx.scene.materials:
            ctx.problem(f"MATERIAL {i} appears twice; the first is kept", mb,
                        code="material.duplicate")
            continue
        ctx.scene.materials[i] = parse_material(mb, str(i), "MATERIAL", ctx)
    if count is not None and count != len(mats):
        ctx.problem(f"*MATERIAL_COUNT {count} but {len(mats)} *MATERIAL block(s); all "
                    "blocks are read", c, code="material.count-mismatch")
    ctx.report.count("materials_read", len(ctx.scene.materials))


def _material_ref(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    try:
        node.extras["material.ref"] = block.integer()
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; the object keeps its wireframe colour", block,
                    code="material.bad-ref")


def _wireframe_color(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    try:
        r, g, b = block.numbers(3)
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; ignored", block, code="material.bad-wireframe-colour")
        return
    node.extras["material.wire"] = tuple(min(max(v, 0.0), 1.0) for v in (r, g, b))


# -- assignment ----------------------------------------------------------------------------
@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    shaders = scene.state(MaterialScene).shaders
    ac3d = "ac3d" in (scene.info.comment or "").lower()
    for node in scene.nodes:
        if node.mesh is None:
            continue
        groups = _assign(node, scene, ac3d, ctx)  # [(shader key, material|None, faces|None)]
        mesh_groups = []
        for key, mat, wire, faces in groups:
            sh = shaders.get(key)
            if sh is None:
                sh = shaders[key] = _new_shader(key, mat, wire, ctx)
            mesh_groups.append(FaceGroup(sh.sg, faces))
        mesh_groups = [g for g in mesh_groups if g.faces is None or len(g.faces)]
        if mesh_groups:
            node.mesh.face_groups = mesh_groups
            used = [shaders[k] for k, *_ in groups]
            node.extras["material.shaders"] = used
            # Max renders a face single-sided unless its material is two-sided; Maya's
            # default is double-sided (the geometry plugin writes the flag).
            if all(s.material is not None and not s.two_sided for s in used):
                node.mesh.double_sided = False


def _new_shader(key: str, mat: Material | None, wire: tuple[float, float, float] | None,
                ctx: ConvertContext) -> Shader:
    sh = Shader(key, mat, wire)
    if mat is not None:
        base = mat.name.strip() or f"material{mat.path.replace('/', '_')}"
        sh.two_sided = mat.two_sided
    else:
        assert wire is not None
        base = "wire_" + "".join(f"{round(v * 255):02X}" for v in wire)
    sh.name = ctx.names.claim(base)
    sh.sg = ctx.names.claim(sh.name + "SG")
    sh.info = ctx.names.claim(sh.name + "_materialInfo")
    return sh


Group = tuple[str, "Material | None", "tuple[float, float, float] | None", "np.ndarray | None"]


def _wire_group(node: Node) -> list[Group]:
    wire = node.extras.get("material.wire")
    if wire is None:
        return []  # no colour either: the geometry plugin uses :initialShadingGroup
    return [("wire:%.6g,%.6g,%.6g" % wire, None, wire, None)]


def _assign(node: Node, scene: Scene, ac3d: bool, ctx: ConvertContext) -> list[Group]:
    mesh = node.mesh
    assert mesh is not None
    ref = node.extras.get("material.ref")
    if ref is None:
        return _wire_group(node)
    mat = scene.materials.get(ref)
    if mat is None:
        ctx.problem(f"MATERIAL_REF {ref} of {node.name!r} names no material; its wireframe "
                    "colour is used", node, code="material.ref-missing")
        return _wire_group(node)
    valid = mesh.face_valid
    ids = mesh.material_ids
    if mat.is_multi:
        k = mat.num_subs if mat.num_subs else max(mat.subs) + 1
        sub = np.mod(ids, k)  # Max wraps MTLIDs: "the standard approach is a modulus"
        out: list[Group] = []
        used = distinct(sub[valid])
        for s in used.tolist():
            leaf = mat.subs.get(s)
            if leaf is None:
                ctx.problem(f"faces of {node.name!r} use sub-material {s} of {mat.name!r}, "
                            "which the file does not define; they get the multi material's "
                            "own colours", node, code="material.submaterial-missing")
                leaf = mat
            faces = None if len(used) == 1 else np.flatnonzero(valid & (sub == s))
            out.append((leaf.path, leaf, None, faces))
        return out or [(mat.path, mat, None, None)]
    if ac3d:
        vids = ids[valid]
        if len(vids) and all(int(i) in scene.materials for i in distinct(vids).tolist()):
            used = distinct(vids).tolist()
            out = []
            for i in used:
                leaf = _ac3d_textured(scene.materials[i], mat, scene)
                if leaf is not scene.materials[i]:
                    ctx.problem(f"AC3D: faces of {node.name!r} use material {i}; the "
                                f"object's texture is in its MATERIAL_REF {ref}: both kept",
                                node, code="material.ac3d-texture")
                out.append((leaf.path, leaf, None,
                            None if len(used) == 1 else np.flatnonzero(valid & (ids == i))))
            return out
    return [(mat.path, mat, None, None)]


def _ac3d_textured(face: Material, ref: Material, scene: Scene) -> Material:
    """An AC3D face material with the maps of the object's MATERIAL_REF material that it
    lacks (one merged material per pair, shared by every object that uses the pair)."""
    missing = {slot: tm for slot, tm in ref.maps.items() if slot not in face.maps}
    if face is ref or not missing:
        return face
    merged: dict[str, Material] = scene.extras.setdefault("material.ac3d", {})
    key = f"{face.path}+{ref.path}"
    if key not in merged:
        merged[key] = dataclasses.replace(face, path=key, maps={**face.maps, **missing},
                                          maya={}, texture_tint=face.diffuse)
    return merged[key]


# -- emitting ------------------------------------------------------------------------------
@hookimpl(trylast=True)
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    shaders = scene.state(MaterialScene).shaders
    for sh in shaders.values():
        _emit_shader(sh, writer, ctx)
    ctx.report.count("materials", len(shaders))


def _emit_shader(sh: Shader, writer: MaWriter, ctx: ConvertContext) -> None:
    mat = sh.material
    kind = _node_type(mat)
    m = writer.create_node(kind, sh.name)
    if mat is None:
        assert sh.wire is not None
        m.set(".c", *sh.wire, type="float3")
        m.set(".dc", 1)
    else:
        _material_attrs(m, kind, mat)
    sg = writer.create_node("shadingEngine", sh.sg)
    sg.set(".ihi", 0)
    sg.set(".ro", True)
    writer.create_node("materialInfo", sh.info)
    writer.connect(f"{sh.name}.oc", f"{sh.sg}.ss")
    writer.connect(f"{sh.sg}.msg", f"{sh.info}.sg")
    writer.connect(f"{sh.name}.msg", f"{sh.info}.m")
    writer.connect(f"{sh.sg}.pa", ":renderPartition.st", next_available=True)
    writer.connect(f"{sh.name}.msg", ":defaultShaderList1.s", next_available=True)
    writer.relationship("link", ":lightLinker1", f"{sh.sg}.message", ":defaultLightSet.message")
    writer.relationship("shadowLink", ":lightLinker1", f"{sh.sg}.message",
                        ":defaultLightSet.message")
    if mat is not None:
        _emit_maps(sh, mat, kind, writer, ctx)


def _node_type(mat: Material | None) -> str:
    if mat is None:
        return "lambert"
    shading = mat.shading.strip().lower()
    if shading in ("phong", "metal"):
        return "phong"
    if shading == "constant":
        return "lambert"
    return "blinn"


def exponent(shine: float) -> float:
    """Max glossiness (0..1) -> specular exponent; SHINE > 1 is already an exponent (AC3D)."""
    return shine if shine > 1 else 2.0 ** (10.0 * max(shine, 0.0))


def _material_attrs(m: NodeBlock, kind: str, mat: Material) -> None:
    m.set(".c", *mat.diffuse, type="float3")
    m.set(".dc", 1)
    if any(mat.ambient):
        m.set(".ambc", *mat.ambient, type="float3")
    if mat.transparency > 0:
        t = min(mat.transparency, 1.0)
        m.set(".it", t, t, t, type="float3")
    si = mat.selfillum
    glow = tuple(si) if isinstance(si, tuple) else tuple(si * c for c in mat.diffuse)
    if any(glow):
        m.set(".ic", *glow, type="float3")
    if kind == "lambert":
        return
    base = mat.diffuse if mat.shading.strip().lower() == "metal" else mat.specular
    m.set(".sc", *(c * mat.shine_strength for c in base), type="float3")
    reflect = mat.maps.get("MAP_REFLECT")
    # A Standard material reflects only through a map: its amount is Maya's reflectivity.
    m.set(".rfl", reflect.amount if reflect is not None and reflect.find_bitmap() else 0)
    e = exponent(mat.shine)
    if kind == "phong":
        m.set(".cp", min(max(e, 2.0), 100.0))
    else:
        m.set(".ec", min(max(math.sqrt(2.0 / (e + 2.0)), 0.0), 1.0))


_TARGET = {"MAP_DIFFUSE": "c", "MAP_SPECULAR": "sc", "MAP_SELFILLUM": "ic",
           "MAP_REFLECT": "rc"}
_SHORT = {"MAP_DIFFUSE": "diffuse", "MAP_SPECULAR": "specular", "MAP_SELFILLUM": "selfIllum",
          "MAP_OPACITY": "opacity", "MAP_BUMP": "bump", "MAP_SHINE": "gloss",
          "MAP_REFLECT": "reflect"}
#: Blinn eccentricity at glossiness 0 and 1 (exponent 2^(10 g), ec = sqrt(2 / (e + 2))).
_EC = (math.sqrt(2.0 / 3.0), math.sqrt(2.0 / 1026.0))
#: Phong cosine power range (the plugin clamps to it).
_CP = (2.0, 100.0)


def _emit_maps(sh: Shader, mat: Material, kind: str, writer: MaWriter,
               ctx: ConvertContext) -> None:
    diffuse_file: tuple[str, str] | None = None  # (bitmap path, file node)
    for slot in ("MAP_DIFFUSE", "MAP_SPECULAR", "MAP_SELFILLUM", "MAP_OPACITY", "MAP_BUMP",
                 "MAP_SHINE", "MAP_REFLECT"):
        tm = mat.maps.get(slot)
        if tm is None:
            continue
        bm = tm.find_bitmap()
        if bm is None or not bm.bitmap:
            ctx.problem(f"{slot} of material {mat.name!r} is a {tm.cls or 'map'!r} without a "
                        "bitmap; not converted", Position(tm.line, 1),
                        code="material.map-without-bitmap")
            continue
        if slot == "MAP_SPECULAR" and kind == "lambert":
            ctx.problem(f"MAP_SPECULAR of the Constant material {mat.name!r} has no Maya "
                        "target (lambert has no specular); not converted", Position(tm.line, 1),
                        code="material.specular-map-dropped")
            continue
        if bm.invert:
            ctx.problem(f"BITMAP_INVERT of {slot} in {mat.name!r} is not converted", Position(tm.line, 1),
                        code="material.invert-not-converted")
        if slot in _TARGET and slot != "MAP_REFLECT" and tm.amount < 0.999:
            ctx.problem(f"{slot} of {mat.name!r} has MAP_AMOUNT {tm.amount:g}; Maya uses the map"
                        " at full strength", Position(tm.line, 1), code="material.map-amount")
        if slot == "MAP_OPACITY" and diffuse_file is not None and diffuse_file[0] == bm.bitmap:
            # The same image as the diffuse map: its alpha is the opacity.
            writer.connect(f"{diffuse_file[1]}.ot", f"{sh.name}.it")
            continue
        colour = slot in _TARGET
        f = _emit_file(sh, bm, _SHORT[slot], colour, writer, ctx)
        if slot in _TARGET:
            writer.connect(f"{f}.oc", f"{sh.name}.{_TARGET[slot]}")
            if slot == "MAP_DIFFUSE":
                diffuse_file = (bm.bitmap, f)
                if mat.texture_tint is not None and mat.texture_tint != (1.0, 1.0, 1.0):
                    writer.node(f).set(".cg", *mat.texture_tint, type="float3")
        elif slot == "MAP_SHINE":
            _glossiness(f, sh.name, kind, mat, tm.amount, writer)
        elif slot == "MAP_OPACITY":
            writer.node(f).set(".ail", True)  # Max's default mono output: RGB intensity
            writer.connect(f"{f}.ot", f"{sh.name}.it")
        else:  # MAP_BUMP
            normal_map = "normal" in tm.cls.lower()
            bump = writer.create_node("bump2d", ctx.names.claim(f"{sh.name}_bump2d"))
            bump.set(".bd", tm.amount)
            if normal_map:
                bump.set(".bi", 1)
            else:
                writer.node(f).set(".ail", True)  # a grey bump image has no alpha
            writer.connect(f"{f}.oa", f"{bump.name}.bv")
            writer.connect(f"{bump.name}.o", f"{sh.name}.n")
            writer.connect(f"{bump.name}.msg", ":defaultRenderUtilityList1.u",
                           next_available=True)


def _glossiness(f: str, material: str, kind: str, mat: Material, amount: float,
                writer: MaWriter) -> None:
    """A glossiness map (its luminance g in 0..1) drives blinn ``ec`` / phong ``cp``
    through the file's alpha gain and offset: the line through the plugin's glossiness
    curve at g = 0 and g = 1, blended with the material's own value by MAP_AMOUNT (Max
    mixes map and spinner so)."""
    a = min(max(amount, 0.0), 1.0)
    e = exponent(mat.shine)
    if kind == "phong":
        low, high, base, target = _CP[0], _CP[1], min(max(e, 2.0), 100.0), "cp"
    else:
        low, high, base, target = _EC[0], _EC[1], math.sqrt(2.0 / (e + 2.0)), "ec"
    block = writer.node(f)
    block.set(".ail", True)  # outAlpha = luminance (Max's mono output)
    block.set(".ag", a * (high - low))
    block.set(".ao", a * low + (1.0 - a) * base)
    writer.connect(f"{f}.oa", f"{material}.{target}")


def _emit_file(sh: Shader, tm: TexMap, what: str, colour: bool, writer: MaWriter,
               ctx: ConvertContext) -> str:
    path = texture_path(tm.bitmap or "", ctx, tm.bitmap_at or Position(tm.line, 1))
    f = writer.create_node("file", ctx.names.claim(f"{sh.name}_{what}File"))
    f.set_string(".ftn", path)
    f.set_string(".cs", "sRGB" if colour else "Raw")
    if not colour:
        f.set(".ifr", True)  # keep "Raw" whatever the colour-management file rules say
    if tm.filter_type is not None and tm.filter_type != extras.MAYA_FILTER_TYPE:
        f.set(".ft", tm.filter_type)  # BITMAP_FILTER (Pyramidal -> 1 Mipmap...)
    if tm.blur != 1.0:
        f.set(".f", tm.blur)  # UVW_BLUR, 1:1
    if tm.blur_offset != 0.0:
        f.set(".fo", tm.blur_offset)  # UVW_BLUR_OFFSET, 1:1
    p = writer.create_node("place2dTexture", ctx.names.claim(f"{sh.name}_{what}Place2d"))
    if (tm.u_tiling, tm.v_tiling) != (1.0, 1.0):
        p.set(".re", tm.u_tiling, tm.v_tiling, type="float2")
    if (tm.u_offset, tm.v_offset) != (0.0, 0.0):
        p.set(".of", tm.u_offset, tm.v_offset, type="float2")
    if tm.angle:
        p.set(".rf", math.degrees(tm.angle))
    for src, dst in PLACE2D_TO_FILE:
        writer.connect(f"{p.name}.{src}", f"{f.name}.{dst}")
    writer.connect(f"{f.name}.msg", f"{sh.info}.t", next_available=True)
    writer.connect(f"{f.name}.msg", ":defaultTextureList1.tx", next_available=True)
    writer.connect(f"{p.name}.msg", ":defaultRenderUtilityList1.u", next_available=True)
    return f.name


_DRIVE = re.compile(r"^[A-Za-z]:/")
#: The statistic of each --texture-path rule (counted per distinct BITMAP path of a file).
_FOUND_STAT = {search.EXACT: "textures_found_exact_name", search.CASE: "textures_found_case",
               search.OTHER_EXTENSION: "textures_found_other_extension"}
#: The rules of a texture found without the search folders, and of one found nowhere
#: (those of the search: search.EXACT, CASE, OTHER_EXTENSION).
TEXTURE_ROOT, AS_WRITTEN, NOT_FOUND = "texture_root", "as_written", "not_found"


def texture_path(raw: str, ctx: ConvertContext, at: Position | None = None) -> str:
    """The Maya path of a BITMAP: ``--texture-path`` searched (the found file's absolute
    path), else ``--texture-root`` applied, else the path as written, with forward
    slashes; in a Maya project (``--maya-project``) the found file's copy there
    (``sourceimages/NAME``).

    Each distinct ``raw`` of a file is resolved once: recorded in the report (where it was
    found, by which rule), copied into the project, and a missing file reported (once
    per path, at ``at``: the ``*BITMAP`` row), never fatal; so is a file found only under
    another extension or in another case.
    """
    known = ctx.scene.state(MaterialScene).resolved
    if raw in known:
        return known[raw]
    at = at or Position(0, 0)
    found, rule, path = _find(raw, ctx, at)
    record = TextureRecord(raw, at.line, at.col, found, rule)
    if found is not None:
        placed = _place(found, raw, ctx, at)
        if placed is not None:
            record.project_path = path = placed
    ctx.report.note_texture(record)
    known[raw] = path
    return path


def _search_folders(ctx: ConvertContext) -> list[str]:
    """The ``--texture-path`` folders, absolute (the library API may pass relative ones)."""
    return [search.absolute(str(f)) for f in ctx.options.get("texture_paths") or ()]


def _find(raw: str, ctx: ConvertContext, at: Position) -> tuple[str | None, str, str]:
    """(the file found, absolute with ``/``, or None; the rule; the path the .ma names
    outside a project), each problem reported and counted."""
    folders = _search_folders(ctx)
    if folders:
        found = search.find(raw, folders)
        if found is not None:  # counted, and listed unless the name matched exactly
            ctx.report.count(_FOUND_STAT[found.rule])
            if found.rule == search.CASE:
                ctx.problem(f"texture {raw} found as {found.path} (the name in another "
                            "case)", at, notice=True, code="material.texture-case")
            elif found.rule == search.OTHER_EXTENSION:
                ctx.problem(f"texture {raw} found as {found.path} (the same name with "
                            "another extension)", at, notice=True,
                            code="material.texture-other-extension")
            return found.path, found.rule, found.path
    path = raw.replace("\\", "/")
    lead = "//" if path.startswith("//") else ""  # keep a UNC share's leading pair
    path = lead + re.sub(r"/{2,}", "/", path[len(lead):])
    root = ctx.options.get("texture_root")
    name = path.rsplit("/", 1)[-1]
    if root:
        path = str(root).replace("\\", "/").rstrip("/") + "/" + name
    here = os.path.dirname(os.path.abspath(ctx.path))
    absolute = path.startswith("/") or bool(_DRIVE.match(path))
    check = path if absolute else os.path.join(here, path)
    if os.path.isfile(check):
        return (os.path.abspath(check).replace("\\", "/"), TEXTURE_ROOT if root else AS_WRITTEN,
                path)
    seen = ctx.scene.state(MaterialScene).missing
    if path not in seen:
        seen.add(path)
        hint = ""
        if folders:
            ctx.report.count("textures_not_found")
            hint = f" (nor {search.file_name(raw)} in the {len(folders)} --texture-path folder(s))"
        elif os.path.exists(os.path.join(here, name)):
            hint = f" ({name} is next to the .ase file: try --texture-path)"
        # A notice: a texture that is not on this machine is normal for a converted
        # scene and must not fail --strict.
        # (at the *BITMAP row itself, column included: a column of 0 printed as 1 in
        # the log and stayed 0 in --json)
        ctx.problem(f"texture file not found: {path}{hint}", at,
                    notice=True, code="material.texture-not-found")
    return None, NOT_FOUND, path


def _place(found: str, raw: str, ctx: ConvertContext, at: Position) -> str | None:
    """The path of ``found``'s copy in the Maya project, relative to it; None without a
    project, or when it cannot be copied (reported: the .ma names the file found)."""
    folders = _search_folders(ctx)
    owner = search.owner(search.file_name(found), folders) if folders else None
    try:
        placed = ctx.project_file(found, owner)
    except OSError as exc:
        # A notice, as a texture not found: a fact of this machine (a file it may not
        # read, a project folder it may not write), not of the scene.
        ctx.problem(f"texture {raw} found as {found} but not copied into the project: "
                    f"{exc.strerror or exc}; the .ma names the file found", at, notice=True,
                    code="material.texture-not-copied")
        return None
    if placed is None:
        return None
    if placed.differs:
        ctx.problem(f"texture {raw}: the project's {placed.path} is not {found} (edited in "
                    "the project?); kept as it is: delete it to copy the texture again", at,
                    notice=True, code="material.texture-copy-differs")
    return placed.path
