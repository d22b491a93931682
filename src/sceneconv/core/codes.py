"""The problem codes of the built-in conversion (docs/problems.md, "Problems: repaired or
skipped"): what ``--ignore`` accepts.

A table in the code rather than docs/problems.md read at run time: the docs are not part
of the installed package, and a table needs no file, no parse and no start-up time.
tests/test_problem_codes.py keeps the three in step: this table, the documented list and
the codes the source reports are the same set.
"""

from __future__ import annotations

from collections.abc import Iterable

from sceneconv.core.errors import UsageError

#: Every code a built-in problem (``ctx.problem``, a core parse's ``coded``) carries.
PROBLEM_CODES: frozenset[str] = frozenset({
    "animation.bad-key",
    "animation.duplicate-controller",
    "animation.key-out-of-range",
    "animation.keys-unsorted",
    "animation.no-target",
    "animation.non-finite-key",
    "animation.outside-object",
    "animation.singular-parent",
    "camera.bad-clip-planes",
    "camera.bad-distance",
    "camera.bad-fov",
    "camera.no-fov",
    "camera.no-settings",
    "camera.no-target",
    "camera.unknown-type",
    "color.bad-index",
    "color.clamped",
    "color.extra-faces",
    "color.incomplete",
    "count.negative",
    "count.unreadable",
    "input.not-utf8",
    "input.undecodable",
    "light.bad-value",
    "light.far-attenuation",
    "light.hotspot-wider",
    "light.no-cone",
    "light.no-settings",
    "light.non-finite-color",
    "light.rectangular-spot",
    "light.unknown-shadows",
    "light.unknown-type",
    "light.zero-cone",
    "lightcam.duplicate-settings",
    "list.count-mismatch",
    "list.duplicate-index",
    "list.index-missing",
    "list.index-out-of-range",
    "list.non-finite",
    "list.row-unexpected",
    "list.row-unreadable",
    "material.ac3d-texture",
    "material.bad-colour",
    "material.bad-count",
    "material.bad-index",
    "material.bad-ref",
    "material.bad-value",
    "material.bad-wireframe-colour",
    "material.bitmap-escapes",
    "material.bitmap-no-name",
    "material.bitmap-unnamed",
    "material.count-mismatch",
    "material.duplicate",
    "material.duplicate-submaterial",
    "material.invert-not-converted",
    "material.map-amount",
    "material.map-without-bitmap",
    "material.missing-index",
    "material.projection-not-converted",
    "material.ref-missing",
    "material.specular-map-dropped",
    "material.submaterial-count",
    "material.submaterial-missing",
    "material.texture-case",
    "material.texture-copy-differs",
    "material.texture-not-copied",
    "material.texture-not-found",
    "material.texture-other-extension",
    "material.unknown-filter",
    "mesh.bad-vertex-index",
    "mesh.degenerate-face",
    "mesh.duplicate",
    "mesh.empty",
    "mesh.face-extra-fields",
    "mesh.face-no-mtlid",
    "mesh.face-no-smoothing",
    "mesh.face-unreadable",
    "meshanim.bad-faces",
    "meshanim.bad-time",
    "meshanim.duplicate",
    "meshanim.empty-frame",
    "meshanim.no-base",
    "meshanim.topology",
    "meshanim.vertex-count",
    "meshanim.with-tm-animation",
    "node.incomplete-tm",
    "node.no-name",
    "node.non-finite-tm",
    "node.parent-ambiguous",
    "node.parent-missing",
    "node.singular-tm",
    "normals.duplicate-index",
    "normals.face-missing",
    "normals.irregular",
    "normals.missing",
    "normals.non-finite",
    "normals.rows-before-face",
    "normals.vertex-mismatch",
    "normals.vertex-missing",
    "objectprops.bad-flag",
    "output.no-such-node",
    "output.non-finite",
    "scene.bad-frame-speed",
    "scene.bad-ticks",
    "scene.bad-version",
    "scene.frame-rate",
    "scene.newer-version",
    "scene.range-swapped",
    "shape.bad-point",
    "shape.line-count",
    "shape.one-point",
    "skeleton.ik-bad-flag",
    "skeleton.ik-bad-jointinfo",
    "skeleton.ik-bad-type",
    "skeleton.ik-dof-count",
    "skeleton.ik-flag-value",
    "skeleton.ik-limits-swapped",
    "skeleton.mesh-written",
    "skeleton.shear-dropped",
    "skin.bad-bone-name",
    "skin.bad-row",
    "skin.bad-weights",
    "skin.bone-count",
    "skin.bone-index",
    "skin.bone-named-twice",
    "skin.duplicate",
    "skin.mesh-written",
    "skin.no-bone",
    "skin.no-mesh",
    "skin.no-weight",
    "skin.soft-count",
    "skin.soft-header",
    "skin.soft-truncated",
    "skin.unknown-bone",
    "skin.vertex-count",
    "syntax.brace-without-keyword",
    "syntax.unclosed-block",
    "syntax.unexpected-text",
    "syntax.unmatched-brace",
    "uv.bad-channel",
    "uv.bad-facemap",
    "uv.bad-index",
    "uv.duplicate-channel",
    "uv.extra-faces",
    "uv.facemap-and-tverts",
    "uv.faces-missing",
    "uv.incomplete",
    "uv.unused-set",
    "uv.w-dropped",
})


def check_ignored(codes: Iterable[str], plugin_names: Iterable[str] = ()) -> None:
    """Raise :class:`UsageError` for a code ``--ignore`` cannot mean: one not in
    :data:`PROBLEM_CODES` whose area is not one of ``plugin_names``. Those are the
    plugins not built in: their codes are ``NAME.WHAT`` (docs/hooks.md) and cannot be
    listed before they report them, so any code of theirs is taken."""
    areas = set(plugin_names)
    unknown = sorted({c for c in codes
                      if c not in PROBLEM_CODES and c.partition(".")[0] not in areas})
    if not unknown:
        return
    import difflib  # (only for a misspelt code)

    hints = []
    for code in unknown:
        near = difflib.get_close_matches(code, PROBLEM_CODES, n=1)
        hints.append(f"{code!r}" + (f" (did you mean {near[0]!r}?)" if near else ""))
    # The whole list: a misspelt code is fixed by reading it, without leaving the terminal.
    raise UsageError(
        f"--ignore: unknown problem code(s) {', '.join(hints)}; the problem codes are"
        f" (docs/problems.md): {', '.join(sorted(PROBLEM_CODES))}")
