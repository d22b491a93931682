"""File normals: ``MESH_NORMALS`` -> ``node.mesh.normals`` (per face corner, object space).

Facts this relies on (docs/format-notes.md ASE §7):
* Each ``*MESH_FACENORMAL f nx ny nz`` is followed by exactly three ``*MESH_VERTEXNORMAL
  v nx ny nz``, the normals of face ``f``'s corners; ``v`` is the *vertex* index, so one
  vertex has several normals where smoothing groups split it. EXP writes the corners in
  file order (A, B, C); the corner is found by matching ``v`` against the face's vertices,
  so an exporter writing another order still lands each normal on its corner.
* The normals are in the node's **object** space (not world space: EXP writes
  ``getFaceNormal`` without the node TM), i.e. the space of ``vertex @ NODE_TM^-1``. The
  geometry plugin converts the axes and applies the mirrored-node corner swap.
* q3map2 writes ``*MESH_NORMALS`` before ``*MESH_FACE_LIST``: this handler reads the block
  after the geometry plugin has built the whole mesh, so the order does not matter. q3map2
  also writes all ``FACENORMAL`` rows first, then one ``VERTEXNORMAL`` per vertex index
  (``wedge_45.ase``): then each corner takes its vertex's normal.

* Strictly the normals are in the *object's* space (object offset × NODE_TM). Most nodes
  have no offset; Biped parts do (MotionCaptureROM: 6-12° off their faces under
  NODE_TM⁻ᵀ). The offset is not exported, but the file fixes it: the linear map that
  takes each ``MESH_FACENORMAL`` to the direction of its face's world-space normal
  (from the world-space vertices) is fitted, and used when NODE_TM⁻ᵀ does not fit the
  faces (:func:`offset_map`).
* The normals are written in the space of the matrix the mesh's transform ends up with,
  which for a sheared Biped joint is not NODE_TM: a Maya joint holds no shear, so the
  skeleton plugin replaces its world matrix (and its mesh's) by one without (a scale axis,
  or a non-uniformly scaled parent). The normals are made for NODE_TM as the block is read,
  then taken to the final matrix once the object is complete (:func:`_follow_world`).

Faces without file normals get NaN, which the geometry plugin writes as Maya's "no user
normal" (1e20), so Maya computes them from the edge hardness (smoothing groups).
``--no-file-normals`` drops all file normals that way.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from sceneconv.plugin import (hookimpl, HandlerRegistry, Block, ConvertContext, parse_tagged_rows,
                             by_index, counting, distinct, median, smallmat, trig, Mesh, Scene)

KINDS = ("MESH_FACENORMAL", "MESH_VERTEXNORMAL")
_LAYOUT = np.array([0, 1, 1, 1], dtype=np.int8)


@hookimpl
def sceneconv_add_options(group: argparse._ArgumentGroup) -> None:
    group.add_argument("--no-file-normals", dest="no_file_normals", action="store_true",
                       default=False,
                       help="ignore *MESH_NORMALS; Maya computes normals from the edge "
                            "hardness given by the smoothing groups")


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    # After the geometry plugin's handler (order 0): the face list is needed to find corners.
    register.bulk_list("MESH_NORMALS")
    register("GEOMOBJECT/MESH", _mesh_normals, consumes=("MESH_NORMALS",),
             after=("geometry", "uv", "color"))
    # Once the skeleton plugin has given a joint its final matrix, before the geometry
    # plugin may write the mesh.
    register("GEOMOBJECT", _object_done, done=True, after="skeleton", before="geometry")


class _Frames:
    """The matrix (3x3, Max world) each mesh's normals are local to, by ``id(mesh)``:
    this plugin's state of a file (``scene.state(_Frames)``)."""

    def __init__(self) -> None:
        self.by_mesh: dict[int, tuple[Mesh, np.ndarray]] = {}
        self.fresh: list[Mesh] = []  # normals read in the object being read


#: The normals follow a changed matrix when it differs from the one they were made for
#: by more than this (relative, entrywise): the skeleton plugin's threshold for reporting
#: a joint's shear. Below it is the 4-digit rounding of Biped rows (MotionCaptureROM: at
#: most 1.4e-4, under 0.01° on a normal), and those files keep their output.
_FOLLOW = 1e-3


def _follow_world(mesh: Mesh, world: np.ndarray, frames: _Frames) -> None:
    """Take ``mesh.normals`` from the matrix they were made for to ``world`` (the matrix
    the mesh is written under): the same world directions, ``n @ TM⁻ᵀ = n' @ world⁻ᵀ``,
    i.e. ``n' = n @ (world @ TM⁻¹)ᵀ``."""
    entry = frames.by_mesh.get(id(mesh))
    if entry is None or entry[0] is not mesh or mesh.normals is None:
        return
    tm = entry[1]
    lin = np.asarray(world, dtype=np.float64)[:3, :3]
    if np.array_equal(lin, tm):
        # The matrix they were made for (nearly every mesh): ``change`` would be the
        # identity to rounding, kept as it is below; skipping it saves two eliminations
        # and a product per mesh (8 % of a scene of 2 000 small objects).
        return
    change = smallmat.mul(lin, smallmat.inv3(tm))  # (a singular tm: inf, NaN)
    det = float(smallmat.det3(change))
    if not np.isfinite(change).all() or not abs(det) >= 1e-12:
        return
    if np.abs(change / abs(det) ** (1 / 3) - np.eye(3)).max() <= _FOLLOW:
        return
    normals = smallmat.mul(mesh.normals, change.T)
    with np.errstate(invalid="ignore", divide="ignore"):
        normals /= smallmat.norm(normals, keepdims=True)
    mesh.normals = normals
    frames.by_mesh[id(mesh)] = (mesh, lin.copy())


def _object_done(block: Block, ctx: ConvertContext) -> None:
    node = ctx.optional_node
    if node is None:
        return
    frames = ctx.scene.state(_Frames)
    # (The mesh may have moved to a child, a bone's "<name>.Mesh": it has this world.)
    for mesh in frames.fresh:
        _follow_world(mesh, node.world, frames)
    frames.fresh.clear()


@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    """A joint made after its object was read (a skin bone named later) gets its matrix
    then: its mesh's normals follow here, before the meshes are written."""
    frames = scene.state(_Frames)
    if not frames.by_mesh:
        return
    for node in scene.nodes:
        if node.mesh is not None:
            _follow_world(node.mesh, node.world, frames)


def _mesh_normals(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    mesh = node.mesh
    nb = block.child("MESH_NORMALS")
    if nb is None or mesh is None or not mesh.num_faces:
        return
    if ctx.options.get("no_file_normals", False):
        ctx.report.count("file_normals_dropped")
        return
    kind, values = ctx.parse(nb, parse_tagged_rows, KINDS, 4)
    normals = _exporter_layout(kind, values, mesh.faces)
    if normals is not None:
        face_rows = values[0::4]  # (the layout puts every FACENORMAL there)
    else:
        normals = corner_normals(kind, values, mesh.faces, mesh.face_valid, node.name, nb, ctx)
        face_rows = values[kind == 0]
    if normals is not None:
        fix = offset_map(face_rows, mesh.points, mesh.faces, mesh.face_valid,
                         node.world[:3, :3])
        if fix is not None:
            normals = smallmat.mul(normals, fix)
            with np.errstate(invalid="ignore", divide="ignore"):
                normals /= smallmat.norm(normals, keepdims=True)
            ctx.report.count("meshes_with_object_offset_normals")
        mesh.normals = normals
        frames = ctx.scene.state(_Frames)
        frames.by_mesh[id(mesh)] = (mesh, node.world[:3, :3].copy())
        frames.fresh.append(mesh)
        ctx.report.count("meshes_with_file_normals")


# NODE_TM⁻ᵀ fits when the file's face normals are within this of their faces (median:
# the file's 4 decimals put small faces of fullbody.ase 0.2-0.8° off); a fitted map is
# taken only with enough faces to fix its 8 degrees of freedom well, and when it fits
# clearly better.
_FITS_DEG = 1.0
_MIN_FACES = 12
_SAMPLE = 4096


def offset_map(face_rows: np.ndarray, points: np.ndarray, faces: np.ndarray,
               face_valid: np.ndarray, node_tm: np.ndarray) -> np.ndarray | None:
    """The 3x3 map (row vectors) from the file's normals to the node's NODE_TM-local
    space when the mesh has an object offset; None when NODE_TM⁻ᵀ already takes the file's
    face normals to their faces (the file's normals are used as they are).

    ``face_rows``: the ``MESH_FACENORMAL`` rows (face index, nx, ny, nz); ``points``:
    world-space vertices. The world map ``A`` is fitted so that ``n @ A`` is *parallel* to
    each face's world normal ``g``: ``(I - g g^T) (n @ A) = 0`` is linear in ``A``'s nine
    entries, solved (up to scale) by the smallest singular vector (the eigenvector of the
    smallest eigenvalue of the 9x9 normal matrix); the sign makes the
    normals point out of their faces. Local normals are then ``n @ A @ NODE_TM^T``."""
    if len(face_rows) < _MIN_FACES or len(points) == 0:
        return None
    if _fits_at_a_glance(face_rows, points, faces, face_valid, node_tm):
        return None
    inv_t = smallmat.transpose(smallmat.inv3(node_tm))
    if not np.isfinite(inv_t).all():  # (singular)
        return None
    idx = face_rows[:, 0]
    ok = np.isfinite(face_rows).all(axis=1) & (idx >= 0) & (idx < len(faces)) & (
        idx == np.floor(idx))
    if ok.sum() > _SAMPLE:  # a spread of faces decides as well as all of a big mesh
        ok &= np.arange(len(ok)) % -(-int(ok.sum()) // _SAMPLE) == 0
    fidx = idx[ok].astype(np.int64)
    n = face_rows[ok, 1:]
    keep = face_valid[fidx]
    fidx, n = fidx[keep], n[keep]
    if len(fidx) < _MIN_FACES or len(points) == 0:
        return None
    tri = points[faces[fidx]]
    g = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = smallmat.norm(g)
    length = smallmat.norm(n)
    keep = (area > 1e-12 * area.max()) & (length > 1e-6)
    if keep.sum() < _MIN_FACES:
        return None
    g = g[keep] / area[keep, None]
    n = n[keep] / length[keep, None]
    default = _median_angle(smallmat.mul(n, inv_t), g)
    if default <= _FITS_DEG:
        return None
    # y = n @ A as K @ vec(A) with vec(A)[3i + j] = A[i, j]: K[:, j, 3i + j] = n[:, i].
    k = np.zeros((len(n), 3, 9))
    for i in range(3):
        for j in range(3):
            k[:, j, 3 * i + j] = n[:, i]
    project = np.eye(3)[None] - g[:, :, None] * g[:, None, :]
    rows = smallmat.mul(project, k).reshape(-1, 9)
    a = smallmat.smallest_eigenvector(smallmat.gram(rows)).reshape(3, 3)
    if (smallmat.mul(n, a) * g).sum() < 0:
        a = -a
    if abs(smallmat.det3(a)) < 1e-9 or _median_angle(smallmat.mul(n, a), g) > default / 4:
        return None
    return smallmat.mul(a, smallmat.transpose(node_tm))


_COS2_FITS = math.cos(math.radians(_FITS_DEG)) ** 2
_GLANCE = 5


def _fits_at_a_glance(face_rows: np.ndarray, points: np.ndarray, faces: np.ndarray,
                      face_valid: np.ndarray, node_tm: np.ndarray) -> bool:
    """True when NODE_TM⁻ᵀ visibly fits: of 5 faces spread over the list, at least 3 are
    within ``_FITS_DEG`` of their face normal (an offset is one linear map, so it shows on
    any spread of faces). Plain float arithmetic: files have many small meshes, nearly all
    fit, and a dozen numpy calls per mesh cost more than the rest of this plugin. False
    only sends the mesh to the full check."""
    step = max(len(face_rows) // _GLANCE, 1)
    rows = face_rows[::step][:_GLANCE].tolist()
    # NODE_TM^-T up to a positive factor: the cofactor matrix, times the sign of det.
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = node_tm.tolist()
    a, b, c = m11 * m22 - m12 * m21, m12 * m20 - m10 * m22, m10 * m21 - m11 * m20
    d, e, f = m02 * m21 - m01 * m22, m00 * m22 - m02 * m20, m01 * m20 - m00 * m21
    g, h, k = m01 * m12 - m02 * m11, m02 * m10 - m00 * m12, m00 * m11 - m01 * m10
    if m00 * a + m01 * b + m02 * c < 0:
        a, b, c, d, e, f, g, h, k = -a, -b, -c, -d, -e, -f, -g, -h, -k
    nf = len(faces)
    picked = []
    for row in rows:
        i = row[0]
        if not 0 <= i < nf or i != int(i):
            return False
        picked.append(int(i))
    # One gather for the five faces (a numpy call per face costs more than its arithmetic).
    if not face_valid[picked].all():
        return False
    close = 0
    for (_, nx, ny, nz), (p, q, r) in zip(rows, points[faces[picked]].tolist()):
        ux, uy, uz = q[0] - p[0], q[1] - p[1], q[2] - p[2]
        vx, vy, vz = r[0] - p[0], r[1] - p[1], r[2] - p[2]
        gx, gy, gz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        mx, my, mz = nx * a + ny * d + nz * g, nx * b + ny * e + nz * h, nx * c + ny * f + nz * k
        dot = mx * gx + my * gy + mz * gz
        size = (mx * mx + my * my + mz * mz) * (gx * gx + gy * gy + gz * gz)
        if dot > 0 and dot * dot >= _COS2_FITS * size:  # (NaN compares false)
            close += 1
    return 2 * close > len(rows)


def _median_angle(a: np.ndarray, unit_b: np.ndarray) -> float:
    """Median angle (degrees) between the rows of ``a`` and the unit rows of ``unit_b``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = smallmat.dot(a, unit_b) / smallmat.norm(a)
    return float(np.degrees(median(trig.arccos(np.clip(np.nan_to_num(cos, nan=-1.0), -1, 1)))))


def _exporter_layout(kind: np.ndarray, values: np.ndarray,
                     faces: np.ndarray) -> np.ndarray | None:
    """The (F, 3, 3) corner normals when the rows are in the exporter's layout, checked in
    a few whole-array operations: face f's FACENORMAL, then its corners A, B, C in order,
    every value finite (every general step of :func:`corner_normals` would find nothing
    to report and keep the rows as they are); else None."""
    nf = len(faces)
    if not nf or len(kind) != 4 * nf:
        return None
    table = values.reshape(nf, 4, 4)
    if ((kind.reshape(nf, 4) == _LAYOUT).all()
            and (table[:, 0, 0] == counting(nf, np.float64)).all()
            and (table[:, 1:, 0] == faces).all() and np.isfinite(table[:, 1:, 1:]).all()):
        return table[:, 1:, 1:].copy()
    return None


def corner_normals(kind: np.ndarray, values: np.ndarray, faces: np.ndarray,
                   face_valid: np.ndarray, name: str, where: Block,
                   ctx: ConvertContext) -> np.ndarray | None:
    """Tagged MESH_NORMALS rows -> (F, 3, 3) per-corner normals, NaN where the file has none."""
    n = len(kind)
    if n == 0:
        return None
    nf = len(faces)
    fast = _exporter_layout(kind, values, faces)
    if fast is not None:
        return fast
    nfn = int((kind == 0).sum())
    if 0 < nfn < n and (kind[:nfn] == 0).all() and n - nfn != 3 * nfn:
        return _per_vertex(values[nfn:], faces, name, where, ctx)
    starts = np.flatnonzero(kind == 0)
    if len(starts) and starts[0] > 0 or not len(starts):
        ctx.problem(f"{int(starts[0]) if len(starts) else n} *MESH_VERTEXNORMAL row(s)"
                       f" of {name!r} before any *MESH_FACENORMAL ignored", where,
                       code="normals.rows-before-face")
        if not len(starts):
            return None
    counts = np.diff(np.r_[starts, n]) - 1
    regular = counts == 3
    if not regular.all():
        ctx.problem(f"{int((~regular).sum())} *MESH_FACENORMAL of {name!r} not "
                       "followed by exactly three *MESH_VERTEXNORMAL; their faces keep "
                       "computed normals", where, code="normals.irregular")
    starts = starts[regular]
    fidx_f = values[starts, 0]
    ok = np.isfinite(fidx_f) & (fidx_f == np.floor(fidx_f)) & (fidx_f >= 0) & (fidx_f < nf)
    if not ok.all():
        ctx.problem(f"{int((~ok).sum())} *MESH_FACENORMAL of {name!r} name no face;"
                       " ignored", where, code="normals.face-missing")
    starts, fidx = starts[ok], fidx_f[ok].astype(np.int64)
    if len(distinct(fidx)) != len(fidx):
        ctx.problem(f"duplicate *MESH_FACENORMAL indices in {name!r}; the last wins", where,
                    code="normals.duplicate-index")
    rows = starts[:, None] + np.arange(1, 4)  # (G, 3) rows of the vertex normals
    vidx = values[rows, 0]  # (G, 3) vertex index of each vertex normal
    vec = values[rows, 1:]  # (G, 3, 3)
    # Corner k of face f takes the vertex normal whose vertex is faces[f, k].
    fv = faces[fidx]  # (G, 3)
    match = fv[:, :, None] == vidx[:, None, :]  # (G, corner, row)
    found = match.any(axis=2).all(axis=1)
    pick = np.where(found[:, None], match.argmax(axis=2), np.arange(3)[None, :])
    mismatch = ~found & face_valid[fidx]
    if mismatch.any():
        ctx.problem(f"{int(mismatch.sum())} face(s) of {name!r}: the"
                       " *MESH_VERTEXNORMAL vertex indices do not match the face's vertices;"
                       " normals taken in file order", where, code="normals.vertex-mismatch")
    out = np.full((nf, 3, 3), np.nan)
    out[fidx] = np.take_along_axis(vec, pick[:, :, None], axis=1)
    bad = ~np.isfinite(out[fidx]).all(axis=(1, 2))
    out[fidx[bad]] = np.nan
    if bad.any():
        ctx.problem(f"{int(bad.sum())} face(s) of {name!r} have NaN or infinite "
                       "normals; Maya computes those", where, code="normals.non-finite")
    missing = face_valid & np.isnan(out).any(axis=(1, 2))
    if missing.any() and not bad.any():
        ctx.problem(f"{int(missing.sum())} face(s) of {name!r} have no file normals;"
                       " Maya computes those", where, code="normals.missing")
    return out


def _per_vertex(rows: np.ndarray, faces: np.ndarray, name: str, where: Block,
                ctx: ConvertContext) -> np.ndarray:
    """q3map2's layout: every FACENORMAL first, then one VERTEXNORMAL per vertex index."""
    vn, present = by_index(rows, None, "vertex normal", where, ctx.problem)
    out = np.full((len(faces), 3, 3), np.nan)
    ok = (faces < len(vn)).all(axis=1)
    ok[ok] &= present[faces[ok]].all(axis=1)
    out[ok] = vn[faces[ok]]
    if not ok.all():
        ctx.problem(f"{int((~ok).sum())} face(s) of {name!r} use a vertex without a"
                       " *MESH_VERTEXNORMAL; Maya computes those", where,
                       code="normals.vertex-missing")
    return out
