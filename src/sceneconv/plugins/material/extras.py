"""Material and map keywords beyond colours and bitmaps: what Maya holds, what it cannot
(helper of the ``material`` plugin; docs/plugins/materials-uv.md, "Filtering, noise,
transparency details").

* ``BITMAP_FILTER`` (``BitmapTex::SetFilterType``: FILTER_PYR 0, FILTER_SAT 1, FILTER_NADA 2,
  written Pyramidal / SAT / None) -> ``file.filterType``: Pyramidal is a mip-map pyramid
  (Maya 1 Mipmap), SAT a summed-area table, a box average over the pixel's footprint
  (Maya 2 Box), None no filtering (Maya 0 Off). Maya's default is 3 (Quadratic), so every
  converted bitmap gets the line.
* ``UVW_BLUR`` / ``UVW_BLUR_OFFSET`` (UVGen blur, default 1, and blur offset, default 0) ->
  ``file.filter`` / ``file.filterOffset`` 1:1 (the same scale and defaults: 1 / 0).
* ``UVW_NOISE_AMT`` (``UVW_NOUSE_AMT`` in EXP files), ``_SIZE``, ``_LEVEL``, ``_PHASE``: EXP
  writes the UVGen's noise parameters but not its "Noise" switch (off by default in Max,
  and in every file we have), so the file does not say whether noise applies; and Maya's
  ``place2dTexture.noiseUV`` is a plain jitter amount with no size, levels or phase.
  Writing the amount would scramble every texture of a file whose noise is off: reported
  unconvertible instead.
* ``MATERIAL_XP_FALLOFF`` (transparency falloff amount) with ``MATERIAL_FALLOFF In|Out``:
  0 has no effect (Maya's transparency has no falloff either); another amount needs a
  view-angle network Maya's lambert lacks: unconvertible. ``MATERIAL_XP_TYPE Filter`` is
  Maya's (filter) transparency; Subtractive / Additive are unconvertible when the
  material is transparent at all. ``MATERIAL_WIRE`` (+ ``WIRESIZE``, ``WIREUNITS``): Maya
  shaders do not render as wireframe; without ``MATERIAL_WIRE`` the size has no effect.
  ``MATERIAL_SOFTEN`` (Max's highlight softening of Blinn/Phong/Metal): Maya has none.
* ``MAP_SHINE`` / ``MAP_REFLECT`` on a Constant (lambert) material: lambert has no
  highlight and no reflection; a reflection map with a Spherical, Cylindrical or
  Shrinkwrap environment projection needs an environment texture the converter does not
  write: unconvertible.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sceneconv.plugin import AseSyntaxError, Block, ConvertContext

if TYPE_CHECKING:
    from .model import Material, TexMap

#: BITMAP_FILTER (lower case) -> Maya file.filterType (0 Off, 1 Mipmap, 2 Box, 3 Quadratic...).
FILTER_TYPES = {"pyramidal": 1, "sat": 2, "none": 0}
#: Maya's file.filterType default (Quadratic).
MAYA_FILTER_TYPE = 3
NOISE = ("UVW_NOISE_AMT", "UVW_NOUSE_AMT", "UVW_NOISE_SIZE", "UVW_NOISE_LEVEL",
         "UVW_NOISE_PHASE")
MAP_EXTRAS = ("BITMAP_FILTER", "UVW_BLUR", "UVW_BLUR_OFFSET", *NOISE)
MATERIAL_EXTRAS = ("MATERIAL_FALLOFF", "MATERIAL_XP_FALLOFF", "MATERIAL_XP_TYPE",
                   "MATERIAL_WIRE", "MATERIAL_WIRESIZE", "MATERIAL_WIREUNITS",
                   "MATERIAL_SOFTEN")
#: MAP_TYPE values that mean the mesh's own UVs (EXP writes Screen for those too).
UV_PROJECTIONS = ("explicit", "screen", "")
NOISE_REASON = ("the exporter writes Max's UV noise parameters but not its Noise switch (off"
                " by default), and Maya's noiseUV has no size, levels or phase: the texture"
                " is placed without noise")


def number(block: Block, ctx: ConvertContext) -> float | None:
    """The block's number, or None (reported: ``material.bad-value``)."""
    try:
        return block.number()
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; value ignored", block, code="material.bad-value")
        return None


def read_map_keyword(tm: TexMap, child: Block, within: str, ctx: ConvertContext) -> None:
    """One of :data:`MAP_EXTRAS` of a map block (``within``: its path below the handler)."""
    kw = child.keyword
    if kw in NOISE:
        ctx.unconvertible(child, NOISE_REASON, code="material.uv-noise", within=within)
    elif kw == "BITMAP_FILTER":
        kind = FILTER_TYPES.get(child.text().strip().lower())
        if kind is None:
            ctx.problem(f"unknown BITMAP_FILTER {child.text().strip()!r}; Maya's default"
                        " filter is kept", child, code="material.unknown-filter")
        tm.filter_type = kind
    else:
        v = number(child, ctx)
        if v is not None:
            if kw == "UVW_BLUR":
                tm.blur = v
            else:
                tm.blur_offset = v


def report_material(mat: Material, within: str, ctx: ConvertContext) -> None:
    """Once a material is read: report its keywords that matter in Max and that Maya cannot
    hold; drop the maps it has no input for (reported)."""
    b = mat.extra_blocks

    def lost(kw: str, reason: str, code: str) -> None:
        if kw in b:
            ctx.unconvertible(b[kw], reason, code=code, within=within)

    falloff = number(b["MATERIAL_XP_FALLOFF"], ctx) if "MATERIAL_XP_FALLOFF" in b else None
    if falloff:
        for kw in ("MATERIAL_XP_FALLOFF", "MATERIAL_FALLOFF"):
            lost(kw, "Max's transparency falloff (by view angle) has no Maya material"
                 " attribute; the material's transparency is uniform", "material.transparency-falloff")
    xp = b["MATERIAL_XP_TYPE"].text().strip().lower() if "MATERIAL_XP_TYPE" in b else "filter"
    if xp != "filter" and (mat.transparency > 0 or falloff):
        lost("MATERIAL_XP_TYPE", "Max's Subtractive / Additive transparency: Maya's is a"
             " filter transparency", "material.transparency-type")
    if "MATERIAL_WIRE" in b:
        for kw in ("MATERIAL_WIRE", "MATERIAL_WIRESIZE", "MATERIAL_WIREUNITS"):
            lost(kw, "a wire material: Maya's shaders do not render as wireframe",
                 "material.wire")
    constant = mat.shading.strip().lower() == "constant"
    if not constant:
        lost("MATERIAL_SOFTEN", "Max's highlight softening has no Maya attribute",
             "material.soften")
    for slot in ("MAP_SHINE", "MAP_REFLECT"):
        tm = mat.maps.get(slot)
        if tm is None or tm.block is None:
            continue
        if constant:
            ctx.unconvertible(tm.block, "a Constant material becomes a lambert, which has no"
                              " highlight and no reflection", code="material.lambert-map",
                              within=within)
            del mat.maps[slot]
        elif slot == "MAP_REFLECT" and tm.projection.lower() not in UV_PROJECTIONS:
            ctx.unconvertible(tm.block, f"a reflection map with the {tm.projection} environment"
                              " projection: the converter writes file textures on the mesh's"
                              " UVs, not environment textures", code="material.environment-reflection",
                              within=within)
            del mat.maps[slot]
