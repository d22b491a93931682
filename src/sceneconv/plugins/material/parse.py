"""``*MATERIAL_LIST`` -> :class:`Material` trees (helper of the ``material`` plugin).

Grammar (docs/format-notes.md ASE §4): ``*MATERIAL i { *MATERIAL_NAME ... *MAP_xxx {...}*
[*NUMSUBMTLS k *SUBMATERIAL j {...}*] }``, colours 0..1, ``SHINE``/``SHINESTRENGTH``/
``TRANSPARENCY``/``SELFILLUM`` 0..1 in EXP files. A map block holds ``*MAP_CLASS``,
``*MAP_AMOUNT``, for bitmaps ``*BITMAP "path"`` (a Windows path, never escaped) and the
``*UVW_*`` placement (``UVW_ANGLE`` in radians); non-Standard texmaps nest their
sub-texmaps as ``*MAP_GENERIC`` (a "Normal Bump" holds its bitmap that way).

Keywords read here are listed in :data:`MATERIAL_KEYS` / :data:`MAP_KEYS`; every other
child is reported as unhandled under its full path, as the dispatcher would.
"""

from __future__ import annotations

from collections.abc import Container

from sceneconv.plugin import AseSyntaxError, Block, ConvertContext, Position

from . import extras
from .model import Material, TexMap

MAP_SLOTS = ("MAP_AMBIENT", "MAP_DIFFUSE", "MAP_SPECULAR", "MAP_SHINE", "MAP_SHINESTRENGTH",
             "MAP_SELFILLUM", "MAP_OPACITY", "MAP_FILTERCOLOR", "MAP_BUMP", "MAP_REFLECT",
             "MAP_REFRACT")
#: The slots the plugin converts; the others are reported as unhandled.
CONVERTED_SLOTS = ("MAP_DIFFUSE", "MAP_SPECULAR", "MAP_SELFILLUM", "MAP_OPACITY", "MAP_BUMP",
                   "MAP_SHINE", "MAP_REFLECT")
MATERIAL_KEYS = frozenset({
    "MATERIAL_NAME", "MATERIAL_CLASS", "MATERIAL_AMBIENT", "MATERIAL_DIFFUSE",
    "MATERIAL_SPECULAR", "MATERIAL_SHINE", "MATERIAL_SHINESTRENGTH", "MATERIAL_TRANSPARENCY",
    "MATERIAL_SHADING", "MATERIAL_SELFILLUM", "MATERIAL_TWOSIDED", "MATERIAL_FACEMAP",
    "NUMSUBMTLS", "SUBMATERIAL", *extras.MATERIAL_EXTRAS})
MAP_KEYS = frozenset({
    "MAP_NAME", "MAP_CLASS", "MAP_SUBNO", "MAP_AMOUNT", "BITMAP", "MAP_TYPE", "UVW_U_OFFSET",
    "UVW_V_OFFSET", "UVW_U_TILING", "UVW_V_TILING", "UVW_ANGLE", "BITMAP_INVERT",
    "MAP_GENERIC", *extras.MAP_EXTRAS})


def _color(block: Block, ctx: ConvertContext) -> tuple[float, float, float] | None:
    try:
        r, g, b = block.numbers(3)
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; colour ignored", block, code="material.bad-colour")
        return None
    return (r, g, b)


def parse_material(block: Block, path: str, within: str, ctx: ConvertContext) -> Material:
    """``*MATERIAL i {...}`` or ``*SUBMATERIAL j {...}`` -> :class:`Material`.

    ``within``: the keywords from the handler's block to ``block`` (``"MATERIAL"``), so
    that children nobody converts are reported under their full keyword path."""
    mat = Material(path=path, line=block.line)
    for child in block.children or ():
        kw = child.keyword
        if kw in MAP_SLOTS and child.children is not None:
            if kw in CONVERTED_SLOTS:
                mat.maps[kw] = parse_map(child, kw, f"{within}/{kw}", ctx)
            else:
                ctx.unhandled(child, within)
            continue
        if kw not in MATERIAL_KEYS:
            ctx.unhandled(child, within)
            continue
        if kw in extras.MATERIAL_EXTRAS:
            mat.extra_blocks[kw] = child
        elif kw == "MATERIAL_NAME":
            mat.name = child.text()
        elif kw == "MATERIAL_CLASS":
            mat.cls = child.text()
        elif kw == "MATERIAL_SHADING":
            mat.shading = child.text()
        elif kw in ("MATERIAL_AMBIENT", "MATERIAL_DIFFUSE", "MATERIAL_SPECULAR"):
            c = _color(child, ctx)
            if c is not None:
                setattr(mat, kw[9:].lower(), c)
        elif kw in ("MATERIAL_SHINE", "MATERIAL_SHINESTRENGTH", "MATERIAL_TRANSPARENCY"):
            v = extras.number(child, ctx)
            if v is not None:
                setattr(mat, {"MATERIAL_SHINE": "shine", "MATERIAL_SHINESTRENGTH":
                              "shine_strength", "MATERIAL_TRANSPARENCY": "transparency"}[kw], v)
        elif kw == "MATERIAL_SELFILLUM":
            # EXP writes an amount; some exporters write a colour.
            if len(child.words()) >= 3:
                c = _color(child, ctx)
                if c is not None:
                    mat.selfillum = c
            else:
                v = extras.number(child, ctx)
                if v is not None:
                    mat.selfillum = v
        elif kw == "MATERIAL_TWOSIDED":
            mat.two_sided = True
        elif kw == "MATERIAL_FACEMAP":
            mat.facemap = True
        elif kw == "NUMSUBMTLS":
            try:
                mat.num_subs = child.integer()
            except AseSyntaxError as exc:
                ctx.problem(f"{exc.message}; the SUBMATERIAL count is used", child,
                            code="material.submaterial-count")
        elif kw == "SUBMATERIAL":
            j = block_index(child, max(mat.subs, default=-1), mat.subs, "SUBMATERIAL", ctx)
            if j is None:
                continue
            if j in mat.subs:
                ctx.problem(f"SUBMATERIAL {j} of {mat.name!r} appears twice; the "
                               "first is kept", child, code="material.duplicate-submaterial")
                continue
            mat.subs[j] = parse_material(child, f"{path}/{j}", f"{within}/SUBMATERIAL", ctx)
    extras.report_material(mat, within, ctx)
    _name_bare_extensions(mat, ctx)
    if mat.num_subs is not None and mat.subs and max(mat.subs) >= mat.num_subs:
        ctx.problem(f"material {mat.name!r} declares NUMSUBMTLS {mat.num_subs} but "
                       f"has SUBMATERIAL {max(mat.subs)}; the count is raised", block,
                       code="material.submaterial-count")
        mat.num_subs = max(mat.subs) + 1
    return mat


def parse_map(block: Block, slot: str, within: str, ctx: ConvertContext) -> TexMap:
    tm = TexMap(slot=slot, line=block.line, block=block)
    for child in block.children or ():
        kw = child.keyword
        if kw not in MAP_KEYS:
            ctx.unhandled(child, within)
            continue
        if kw in extras.MAP_EXTRAS:
            extras.read_map_keyword(tm, child, within, ctx)
        elif kw == "MAP_NAME":
            tm.name = child.text()
        elif kw == "MAP_CLASS":
            tm.cls = child.text()
        elif kw == "BITMAP":
            tm.bitmap = bitmap_path(child, ctx)
            tm.bitmap_at = Position(child.line, child.col)
        elif kw == "BITMAP_INVERT":
            tm.invert = True
        elif kw == "MAP_GENERIC":
            if child.children is not None:
                tm.generic.append(parse_map(child, slot, f"{within}/MAP_GENERIC", ctx))
        elif kw == "MAP_SUBNO":
            pass  # the slot number is implied by the keyword
        elif kw == "MAP_TYPE":
            tm.projection = child.text().strip()
            # "Explicit" and (in exporter files) "Screen" mean the mesh's own UVs; the
            # procedural projections have no file-texture equivalent: say so, don't drop it.
            # (a reflection map's projection is judged with its material: extras.py)
            if slot != "MAP_REFLECT" and child.text().strip().lower() not in ("explicit", "screen"):
                ctx.problem(f"map {tm.name or slot!r}: {child.text().strip()} "
                               "projection not converted; the texture uses the mesh's UVs", child,
                               code="material.projection-not-converted")
        else:
            v = extras.number(child, ctx)
            if v is not None:
                attr = {"MAP_AMOUNT": "amount", "UVW_U_OFFSET": "u_offset",
                        "UVW_V_OFFSET": "v_offset", "UVW_U_TILING": "u_tiling",
                        "UVW_V_TILING": "v_tiling", "UVW_ANGLE": "angle"}[kw]
                setattr(tm, attr, v)
    return tm


def block_index(block: Block, last: int, taken: Container[int], what: str,
                ctx: ConvertContext) -> int | None:
    """The index of a ``*MATERIAL i {`` / ``*SUBMATERIAL j {`` block. Without one (some
    level editors' and converters' writers), the next index after the previous block's,
    as the order of the blocks says, reported; an unreadable one skips the block."""
    if not block.args.strip():
        i = last + 1
        while i in taken:
            i += 1
        ctx.problem(f"*{what} without its index; read as {what} {i} (the next one)", block,
                    code="material.missing-index")
        return i
    try:
        return block.integer()
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; {what.lower()} skipped", block, code="material.bad-index")
        return None


def bitmap_path(block: Block, ctx: ConvertContext) -> str:
    """``*BITMAP "path"`` as written, repaired where a writer escaped it C-style: doubled
    backslashes (``C:\\\\maps\\\\a.tga``; a UNC share's leading pair is kept), or a tab where
    ``\\t`` was meant (no Windows file name holds a tab). EXP writes the raw Windows path,
    never escaped (docs/format-notes.md ASE §4)."""
    raw = block.text()
    path = raw.strip()
    slashes = len(path) - len(path.lstrip("\\"))
    lead = "\\\\" if slashes >= 2 else ""  # a UNC share (escaped or not)
    body = path[slashes if lead else 0:]
    fixed = body.replace("\t", "\\t")
    while "\\\\" in fixed:
        fixed = fixed.replace("\\\\", "\\")
    if lead + fixed != path:
        ctx.problem(f"*BITMAP {raw!r} has stray escapes; read as {lead + fixed!r}", block,
                    code="material.bitmap-escapes")
    return lead + fixed


def _name_bare_extensions(mat: Material, ctx: ConvertContext) -> None:
    """A bitmap path that is only an extension (``".tga"``: a writer that lost the file
    name) takes the material's name, the texture name that level editors use."""
    for tm in mat.maps.values():
        bm = tm.find_bitmap()
        if bm is None or not bm.bitmap:
            continue
        name = bm.bitmap.strip()
        if not (name.startswith(".") and name.count(".") == 1 and len(name) > 1
                and not any(c in name for c in "\\/:")):
            continue
        base = mat.name.strip()
        if not base:
            ctx.problem(f"*BITMAP {bm.bitmap!r} has no file name and its material no name;"
                        " the map is not converted", bm.bitmap_at, code="material.bitmap-unnamed")
            bm.bitmap = None
            continue
        fixed = base + name
        ctx.problem(f"*BITMAP {bm.bitmap!r} has no file name; read as {fixed!r} (the "
                    "material's name)", bm.bitmap_at, code="material.bitmap-no-name")
        bm.bitmap = fixed
