#!/usr/bin/env python3
"""Generate large, deterministic 3ds Max ASCII Scene Export (.ASE) files for benchmarking.

Files (sizes at ``--scale 1``):

* ``big_mesh.ase``     (~70 MB) one GEOMOBJECT: a 300 x 300 torus (90 000 vertices,
  180 000 triangles) under a rotated + translated NODE_TM, vertices written in world
  space, 4 smoothing-group bands, MESH_MTLID, UVs (TVERTLIST/TFACELIST with seams) and
  MESH_NORMALS (object space, split per smoothing group).
* ``many_objects.ase`` (~70 MB) ~2 000 small GEOMOBJECTs (tori of varying resolution,
  with UVs and normals), ~30 % of them parented (NODE_PARENT) to earlier geometry or to
  one of a few HELPEROBJECTs ("Dummy"); some leaf objects carry a non-uniform scale.

Formatting follows real 3ds Max exporter output (tabs, ``%.4f`` floats, the
``*MESH_FACE    0:    A:    0 B: ...\t *MESH_SMOOTHING 2 \t*MESH_MTLID 1`` layout);
see docs/format-notes.md, ASE §1, §2, §5, §6, §7.

``--scale`` multiplies vertex/face counts (big_mesh) and object counts (many_objects),
so file sizes scale roughly linearly with it.  Output is byte-for-byte deterministic for
a given (scale, seed).

Text is built with numpy-prepared columns fed to one C-level ``%`` formatting call per
chunk of rows (``(row_template * n) % values``), which is several times faster than
``np.char.mod`` and avoids a Python loop per vertex/face.

Only stdlib + numpy.  Usage::

    python benchmarks/generate.py --out-dir benchmarks/_work [--scale 0.1] [--seed 1234]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

GENERATOR_VERSION = 1
DEFAULT_SEED = 20240521
FILES = ("big_mesh", "many_objects")

# Rows formatted per `%` call; bounds the size of temporary strings (~ a few MB).
_CHUNK = 16384

# ---------------------------------------------------------------------------------------
# Row templates (exact 3ds Max exporter layout)
# ---------------------------------------------------------------------------------------
T_VERTEX = "\t\t\t*MESH_VERTEX %4d\t%.4f\t%.4f\t%.4f\n"
T_FACE = (
    "\t\t\t*MESH_FACE %4d:    A: %4d B: %4d C: %4d AB: %4d BC: %4d CA: %4d"
    "\t *MESH_SMOOTHING %d \t*MESH_MTLID %d\n"
)
T_TVERT = "\t\t\t*MESH_TVERT %d\t%.4f\t%.4f\t%.4f\n"
T_TFACE = "\t\t\t*MESH_TFACE %d\t%d\t%d\t%d\n"
T_NORMALS = (
    "\t\t\t*MESH_FACENORMAL %d\t%.4f\t%.4f\t%.4f\n"
    "\t\t\t\t*MESH_VERTEXNORMAL %d\t%.4f\t%.4f\t%.4f\n"
    "\t\t\t\t*MESH_VERTEXNORMAL %d\t%.4f\t%.4f\t%.4f\n"
    "\t\t\t\t*MESH_VERTEXNORMAL %d\t%.4f\t%.4f\t%.4f\n"
)


def _rows(out, template: str, cols) -> None:
    """Write len(cols[0]) rows of `template`, filling its fields column by column.

    `cols` is a sequence of 1-D numpy arrays (ints or floats), one per `%` field, in
    template order.  Values go through .tolist() so ints stay ints and floats floats.
    """
    k = len(cols)
    n = len(cols[0])
    for start in range(0, n, _CHUNK):
        stop = min(n, start + _CHUNK)
        m = stop - start
        flat = [None] * (m * k)
        for c, col in enumerate(cols):
            flat[c::k] = col[start:stop].tolist()
        out.write((template * m) % tuple(flat))


# ---------------------------------------------------------------------------------------
# Math helpers (Max convention: row vectors, p_world = p_local . M)
# ---------------------------------------------------------------------------------------
def rot_matrix(axis, angle: float) -> np.ndarray:
    """Standard right-handed R(axis, angle); its rows are TM_ROW0..2
    (docs/format-notes.md ASE §6)."""
    x, y, z = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    c, s, C = math.cos(angle), math.sin(angle), 1.0 - math.cos(angle)
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def axis_angle(R: np.ndarray):
    """Inverse of rot_matrix for a proper rotation: (unit axis, angle in [0, pi])."""
    cos_a = max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))
    angle = math.acos(cos_a)
    if angle < 1e-9:
        return np.array([0.0, 0.0, 0.0]), 0.0
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if math.sin(angle) > 1e-6:
        return v / np.linalg.norm(v), angle
    # angle ~ pi: axis from the symmetric part
    B = (R + np.eye(3)) / 2.0
    i = int(np.argmax(np.diag(B)))
    axis = B[:, i] / math.sqrt(B[i, i])
    return axis / np.linalg.norm(axis), angle


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    axis = rng.normal(size=3)
    angle = float(rng.uniform(0.2, 3.0))
    return rot_matrix(axis, angle)


class Node:
    """A node's world transform: p_world = (p_local * scale) . rot + pos."""

    def __init__(self, name: str, rot: np.ndarray, pos, scale=(1.0, 1.0, 1.0), parent=None):
        self.name = name
        self.rot = np.asarray(rot, dtype=float)
        self.pos = np.asarray(pos, dtype=float)
        self.scale = np.asarray(scale, dtype=float)
        self.parent = parent

    @property
    def rows(self) -> np.ndarray:  # 3x3, TM_ROW0..2
        return self.scale[:, None] * self.rot

    def to_world(self, p: np.ndarray) -> np.ndarray:
        return p @ self.rows + self.pos

    def child(self, name, local_rot, local_pos, scale=(1.0, 1.0, 1.0)) -> "Node":
        """Child whose local (parent-relative) transform is (local_rot, local_pos).

        Parents are never scaled, so world rot = local_rot . parent.rot stays a rotation.
        """
        assert np.allclose(self.scale, 1.0)
        rot = local_rot @ self.rot
        pos = np.asarray(local_pos, dtype=float) @ self.rot + self.pos
        return Node(name, rot, pos, scale, parent=self)


def _f3(v) -> str:
    return "%.4f\t%.4f\t%.4f" % tuple(float(x) for x in v)


def write_node_tm(out, node: Node) -> None:
    axis, angle = axis_angle(node.rot)
    r = node.rows
    out.write(
        "\t*NODE_TM {\n"
        f'\t\t*NODE_NAME "{node.name}"\n'
        "\t\t*INHERIT_POS 0 0 0\n"
        "\t\t*INHERIT_ROT 0 0 0\n"
        "\t\t*INHERIT_SCL 0 0 0\n"
        f"\t\t*TM_ROW0 {_f3(r[0])}\n"
        f"\t\t*TM_ROW1 {_f3(r[1])}\n"
        f"\t\t*TM_ROW2 {_f3(r[2])}\n"
        f"\t\t*TM_ROW3 {_f3(node.pos)}\n"
        f"\t\t*TM_POS {_f3(node.pos)}\n"
        f"\t\t*TM_ROTAXIS {_f3(axis)}\n"
        f"\t\t*TM_ROTANGLE {angle:.4f}\n"
        f"\t\t*TM_SCALE {_f3(node.scale)}\n"
        "\t\t*TM_SCALEAXIS 0.0000\t0.0000\t0.0000\n"
        "\t\t*TM_SCALEAXISANG 0.0000\n"
        "\t}\n"
    )


# ---------------------------------------------------------------------------------------
# Geometry: a torus (a grid wrapped in both directions) with UV seams
# ---------------------------------------------------------------------------------------
class Mesh:
    __slots__ = ("verts", "faces", "edges", "tverts", "tfaces", "smooth", "mtlid",
                 "face_n", "corner_n")


def torus(nu: int, nv: int, R: float, r: float, n_smooth: int, n_mtl: int) -> Mesh:
    """Torus around local Z.  nu*nv vertices, 2*nu*nv CCW/outward triangles.

    Smoothing groups: n_smooth bands along u (values 1..n_smooth); material ids: n_mtl
    bands along v (0..n_mtl-1).  UVs: (nu+1)*(nv+1) tverts (seams duplicated).
    Normals: face normal + per-corner normal averaged over the faces sharing both the
    vertex and the smoothing group (what Max writes), in object space.
    """
    m = Mesh()
    th = 2.0 * np.pi * np.arange(nu) / nu
    ph = 2.0 * np.pi * np.arange(nv) / nv
    TH, PH = np.meshgrid(th, ph, indexing="ij")
    ring = R + r * np.cos(PH)
    m.verts = np.stack([ring * np.cos(TH), ring * np.sin(TH), r * np.sin(PH)], -1).reshape(-1, 3)

    i = np.arange(nu)[:, None]
    j = np.arange(nv)[None, :]
    i1 = (i + 1) % nu
    j1 = (j + 1) % nv
    a = (i * nv + j).ravel()
    b = np.broadcast_to(i1 * nv + j, (nu, nv)).ravel()
    c = (i1 * nv + j1).ravel()
    d = np.broadcast_to(i * nv + j1, (nu, nv)).ravel()
    # quad (a b c d) -> triangles (a b c), (c d a); interleaved so faces of a quad are adjacent
    m.faces = np.stack([np.stack([a, b, c], -1), np.stack([c, d, a], -1)], 1).reshape(-1, 3)
    nf = len(m.faces)
    m.edges = np.tile(np.array([1, 1, 0]), (nf, 1))

    W = nv + 1
    ti, tj = np.meshgrid(np.arange(nu + 1), np.arange(nv + 1), indexing="ij")
    m.tverts = np.stack([ti / nu, tj / nv, np.zeros(ti.shape)], -1).reshape(-1, 3)
    ta = (i * W + j).ravel()
    tb = np.broadcast_to((i + 1) * W + j, (nu, nv)).ravel()
    tc = ((i + 1) * W + j + 1).ravel()
    td = np.broadcast_to(i * W + j + 1, (nu, nv)).ravel()
    m.tfaces = np.stack([np.stack([ta, tb, tc], -1), np.stack([tc, td, ta], -1)], 1).reshape(-1, 3)

    qi = np.broadcast_to(i, (nu, nv)).ravel()
    qj = np.broadcast_to(j, (nu, nv)).ravel()
    m.smooth = np.repeat(1 + qi * n_smooth // nu, 2)
    m.mtlid = np.repeat(qj * n_mtl // nv, 2)

    # normals (object space)
    p = m.verts[m.faces]  # (nf, 3, 3)
    cr = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    m.face_n = cr / np.linalg.norm(cr, axis=1, keepdims=True)
    key = (m.faces * (n_smooth + 1) + m.smooth[:, None]).ravel()  # (vertex, group) key
    acc = np.zeros(((nu * nv) * (n_smooth + 1), 3))
    np.add.at(acc, key, np.repeat(cr, 3, axis=0))  # area-weighted
    cn = acc[key]
    m.corner_n = (cn / np.linalg.norm(cn, axis=1, keepdims=True)).reshape(nf, 3, 3)
    return m


def write_mesh(out, mesh: Mesh, node: Node) -> None:
    nv, nf, nt = len(mesh.verts), len(mesh.faces), len(mesh.tverts)
    wv = node.to_world(mesh.verts)  # vertices are written in WORLD space
    out.write(
        "\t*MESH {\n"
        "\t\t*TIMEVALUE 0\n"
        f"\t\t*MESH_NUMVERTEX {nv}\n"
        f"\t\t*MESH_NUMFACES {nf}\n"
        "\t\t*MESH_VERTEX_LIST {\n"
    )
    _rows(out, T_VERTEX, [np.arange(nv), wv[:, 0], wv[:, 1], wv[:, 2]])
    out.write("\t\t}\n\t\t*MESH_FACE_LIST {\n")
    f, e = mesh.faces, mesh.edges
    _rows(out, T_FACE, [np.arange(nf), f[:, 0], f[:, 1], f[:, 2], e[:, 0], e[:, 1], e[:, 2],
                        mesh.smooth, mesh.mtlid])
    out.write(f"\t\t}}\n\t\t*MESH_NUMTVERTEX {nt}\n\t\t*MESH_TVERTLIST {{\n")
    t = mesh.tverts
    _rows(out, T_TVERT, [np.arange(nt), t[:, 0], t[:, 1], t[:, 2]])
    out.write(f"\t\t}}\n\t\t*MESH_NUMTVFACES {nf}\n\t\t*MESH_TFACELIST {{\n")
    tf = mesh.tfaces
    _rows(out, T_TFACE, [np.arange(nf), tf[:, 0], tf[:, 1], tf[:, 2]])
    out.write("\t\t}\n\t\t*MESH_NUMCVERTEX 0\n\t\t*MESH_NORMALS {\n")
    fn, cn = mesh.face_n, mesh.corner_n
    cols = [np.arange(nf), fn[:, 0], fn[:, 1], fn[:, 2]]
    for k in range(3):
        cols += [f[:, k], cn[:, k, 0], cn[:, k, 1], cn[:, k, 2]]
    _rows(out, T_NORMALS, cols)
    out.write("\t\t}\n\t}\n")


# ---------------------------------------------------------------------------------------
# File-level blocks
# ---------------------------------------------------------------------------------------
def write_header(out, scene_filename: str) -> None:
    out.write(
        "*3DSMAX_ASCIIEXPORT\t200\n"
        '*COMMENT "AsciiExport Version  2.00 - Mon Jan 01 00:00:00 2024"\n'
        "*SCENE {\n"
        f'\t*SCENE_FILENAME "{scene_filename}"\n'
        "\t*SCENE_FIRSTFRAME 0\n"
        "\t*SCENE_LASTFRAME 100\n"
        "\t*SCENE_FRAMESPEED 30\n"
        "\t*SCENE_TICKSPERFRAME 160\n"
        "\t*SCENE_BACKGROUND_STATIC 0.0000\t0.0000\t0.0000\n"
        "\t*SCENE_AMBIENT_STATIC 0.0000\t0.0000\t0.0000\n"
        "}\n"
    )


def _material(index: int, name: str, diffuse, bitmap: str | None) -> str:
    amb = tuple(0.5 * x for x in diffuse)
    s = (
        f"\t*MATERIAL {index} {{\n"
        f'\t\t*MATERIAL_NAME "{name}"\n'
        '\t\t*MATERIAL_CLASS "Standard"\n'
        f"\t\t*MATERIAL_AMBIENT {_f3(amb)}\n"
        f"\t\t*MATERIAL_DIFFUSE {_f3(diffuse)}\n"
        "\t\t*MATERIAL_SPECULAR 0.9000\t0.9000\t0.9000\n"
        "\t\t*MATERIAL_SHINE 0.1000\n"
        "\t\t*MATERIAL_SHINESTRENGTH 0.0000\n"
        "\t\t*MATERIAL_TRANSPARENCY 0.0000\n"
        "\t\t*MATERIAL_WIRESIZE 1.0000\n"
        "\t\t*MATERIAL_SHADING Blinn\n"
        "\t\t*MATERIAL_XP_FALLOFF 0.0000\n"
        "\t\t*MATERIAL_SELFILLUM 0.0000\n"
        "\t\t*MATERIAL_FALLOFF In\n"
        "\t\t*MATERIAL_XP_TYPE Filter\n"
    )
    if bitmap:
        s += (
            "\t\t*MAP_DIFFUSE {\n"
            f'\t\t\t*MAP_NAME "Map #{index + 1}"\n'
            '\t\t\t*MAP_CLASS "Bitmap"\n'
            "\t\t\t*MAP_SUBNO 1\n"
            "\t\t\t*MAP_AMOUNT 1.0000\n"
            f'\t\t\t*BITMAP "{bitmap}"\n'
            "\t\t\t*MAP_TYPE Screen\n"
            "\t\t\t*UVW_U_OFFSET 0.0000\n"
            "\t\t\t*UVW_V_OFFSET 0.0000\n"
            "\t\t\t*UVW_U_TILING 1.0000\n"
            "\t\t\t*UVW_V_TILING 1.0000\n"
            "\t\t\t*UVW_ANGLE 0.0000\n"
            "\t\t\t*UVW_BLUR 1.0000\n"
            "\t\t\t*UVW_BLUR_OFFSET 0.0000\n"
            "\t\t\t*UVW_NOUSE_AMT 1.0000\n"
            "\t\t\t*UVW_NOISE_SIZE 1.0000\n"
            "\t\t\t*UVW_NOISE_LEVEL 1\n"
            "\t\t\t*UVW_NOISE_PHASE 0.0000\n"
            "\t\t\t*BITMAP_FILTER Pyramidal\n"
            "\t\t}\n"
        )
    return s + "\t}\n"


def write_materials(out, mats) -> None:
    out.write(f"*MATERIAL_LIST {{\n\t*MATERIAL_COUNT {len(mats)}\n")
    for idx, (name, diffuse, bitmap) in enumerate(mats):
        out.write(_material(idx, name, diffuse, bitmap))
    out.write("}\n")


def write_geomobject(out, node: Node, mesh: Mesh, material_ref: int) -> None:
    out.write(f'*GEOMOBJECT {{\n\t*NODE_NAME "{node.name}"\n')
    if node.parent is not None:
        out.write(f'\t*NODE_PARENT "{node.parent.name}"\n')
    write_node_tm(out, node)
    write_mesh(out, mesh, node)
    out.write(
        "\t*PROP_MOTIONBLUR 0\n"
        "\t*PROP_CASTSHADOW 1\n"
        "\t*PROP_RECVSHADOW 1\n"
        f"\t*MATERIAL_REF {material_ref}\n"
        "}\n"
    )


def write_helper(out, node: Node, size: float) -> None:
    out.write(f'*HELPEROBJECT {{\n\t*NODE_NAME "{node.name}"\n')
    if node.parent is not None:
        out.write(f'\t*NODE_PARENT "{node.parent.name}"\n')
    out.write('\t*HELPER_CLASS "Dummy"\n')
    write_node_tm(out, node)
    h = size / 2.0
    corners = np.array([[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)])
    w = node.to_world(corners)  # bounding box is world space
    out.write(f"\t*BOUNDINGBOX_MIN {_f3(w.min(0))}\n\t*BOUNDINGBOX_MAX {_f3(w.max(0))}\n}}\n")


def _open(path: Path):
    return open(path, "w", encoding="ascii", newline="\n", buffering=1 << 22)


# ---------------------------------------------------------------------------------------
# The two files
# ---------------------------------------------------------------------------------------
def gen_big_mesh(path: Path, scale: float, seed: int) -> dict:
    n = max(8, int(round(300 * math.sqrt(scale))))  # n x n torus grid
    mesh = torus(n, n, R=60.0, r=20.0, n_smooth=4, n_mtl=3)
    node = Node("BigTorus01", rot_matrix([0.3, -0.5, 0.8], 0.9), [120.5, -42.25, 33.0])
    with _open(path) as out:
        write_header(out, "big_mesh.max")
        write_materials(out, [("01 - Default", (0.5882, 0.5882, 0.5882), "C:\\maps\\checker.bmp")])
        write_geomobject(out, node, mesh, material_ref=0)
    return {"objects": 1, "geomobjects": 1, "helpers": 0,
            "vertices": len(mesh.verts), "faces": len(mesh.faces), "tverts": len(mesh.tverts)}


def gen_many_objects(path: Path, scale: float, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    n_geom = max(4, int(round(2000 * scale)))
    n_help = max(1, int(round(20 * scale)))
    n_mats = 8
    mats = [(f"Mat{k:02d}", tuple(rng.uniform(0.2, 0.9, 3)),
             f"C:\\maps\\tex{k:02d}.bmp" if k % 2 == 0 else None) for k in range(n_mats)]
    counts = {"objects": n_geom + n_help, "geomobjects": n_geom, "helpers": n_help,
              "vertices": 0, "faces": 0, "tverts": 0, "parented": 0}
    with _open(path) as out:
        write_header(out, "many_objects.max")
        write_materials(out, mats)
        parents: list[Node] = []  # unscaled nodes usable as parents
        # helpers are spread evenly through the object list (always n_help of them)
        helper_at = (np.arange(n_help) * n_geom) // n_help
        h = 0
        for g in range(n_geom):
            while h < n_help and helper_at[h] == g:
                h += 1
                hn = Node(f"Dummy{h:03d}", random_rotation(rng), rng.uniform(-500, 500, 3))
                write_helper(out, hn, size=float(rng.uniform(5, 20)))
                parents.append(hn)
            nu = int(rng.integers(5, 12))
            nv = int(rng.integers(4, 8))
            mesh = torus(nu, nv, R=float(rng.uniform(3, 10)), r=float(rng.uniform(0.5, 2.5)),
                         n_smooth=int(rng.integers(1, 3)), n_mtl=1)
            scaled = rng.random() < 0.1
            scale3 = tuple(rng.uniform(0.5, 2.0, 3)) if scaled else (1.0, 1.0, 1.0)
            name = f"Torus{g:05d}"
            if parents and rng.random() < 0.3:
                parent = parents[int(rng.integers(max(0, len(parents) - 50), len(parents)))]
                node = parent.child(name, random_rotation(rng), rng.uniform(-30, 30, 3), scale3)
                counts["parented"] += 1
            else:
                node = Node(name, random_rotation(rng), rng.uniform(-500, 500, 3), scale3)
            if not scaled:
                parents.append(node)
            write_geomobject(out, node, mesh, material_ref=int(rng.integers(0, n_mats)))
            counts["vertices"] += len(mesh.verts)
            counts["faces"] += len(mesh.faces)
            counts["tverts"] += len(mesh.tverts)
    return counts


GENERATORS = {"big_mesh": gen_big_mesh, "many_objects": gen_many_objects}


def generator_hash() -> str:
    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:16]


def generate(out_dir, scale: float = 1.0, seed: int = DEFAULT_SEED, only=None,
             verbose: bool = True) -> dict:
    """Write the benchmark files into out_dir; returns {name: info} and writes
    out_dir/manifest.json (run.py compares its scale/seed/generator/bytes entries with
    the files on disk to decide whether they are up to date)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    manifest_path = out_dir / "manifest.json"
    try:
        manifest = json.loads(manifest_path.read_text())
    except (OSError, ValueError):
        manifest = {}
    result = {}
    for name in only or FILES:
        path = out_dir / f"{name}.ase"
        t0 = time.perf_counter()
        info = GENERATORS[name](path, scale, seed)
        info.update(
            file=path.name, bytes=path.stat().st_size, seconds=round(time.perf_counter() - t0, 3),
            scale=scale, seed=seed, generator=generator_hash(), version=GENERATOR_VERSION,
        )
        result[name] = info
        manifest[name] = info
        if verbose:
            print(f"{path}: {info['bytes'] / 1e6:.1f} MB, {info['objects']} objects, "
                  f"{info['vertices']} vertices, {info['faces']} faces "
                  f"({info['seconds']:.1f} s)", flush=True)
    tmp = manifest_path.with_suffix(".tmp")
    tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, manifest_path)
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out-dir", default=str(Path(__file__).resolve().parent / "_work"),
                    help="output directory (default: benchmarks/_work)")
    ap.add_argument("--scale", type=float, default=1.0,
                    help="size multiplier (1.0 = ~70 MB per file; 0.05 for a quick check)")
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED, help="RNG seed (many_objects)")
    ap.add_argument("--only", choices=FILES, action="append",
                    help="generate only this file (repeatable)")
    args = ap.parse_args(argv)
    if args.scale <= 0:
        ap.error("--scale must be > 0")
    generate(args.out_dir, args.scale, args.seed, args.only)
    return 0


if __name__ == "__main__":
    sys.exit(main())
