"""Writes biped_offset.ase: Biped spine-like meshes whose file normals are in the object's
space (object offset x NODE_TM), every number with 4 decimals as Biped files have them
(docs/format-notes.md / ase-format.md §6, §7). Run from this folder:
``python make_biped_offset.py``; tests/test_normals_object_offset.py repeats the matrices.

Cases (all joints: Biped parts under the root ``Bip01``):
* ``Bip01 Spine``: a rotated NODE_TM whose 4-digit rows are slightly non-orthonormal;
* ``Bip01 Spine1``: a NODE_TM with a non-uniform scale along a rotated axis (TM_SCALEAXIS):
  its matrix has a shear, which a Maya joint cannot hold;
* ``Bip01 Spine2``: under a mirrored parent (``Bip01 Mirror``), itself mirrored in world;
* ``Bip01 Spine3``: under a non-uniformly scaled parent (``Bip01 Scaled``; Biped parts do
  not inherit scale, so the child's parent-relative matrix is sheared).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation


def rot(v) -> np.ndarray:  # row-vector rotation matrix
    return Rotation.from_rotvec(v).as_matrix().T


def tm(lin: np.ndarray, pos) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = lin
    m[3, :3] = pos
    return m


# Exact world matrices (Max holds these; the file prints them with 4 decimals).
ROOT = tm(rot([0, 0, 0.3]), [0, 0, 40])
U = rot([0.3, 0.5, 0.2])
NODES = {
    # name: (parent, exact world TM, object offset 3x3 or None for a helper)
    "Bip01": (None, ROOT, None),
    "Bip01 Spine": ("Bip01", tm(rot([0.4, -0.2, 1.1]), [1, 2, 44]),
                    rot([0.12, 0.2, -0.15])),
    "Bip01 Spine1": ("Bip01", tm(U.T @ np.diag([1.06, 0.95, 1.0]) @ U @ rot([-0.3, 0.6, 0.2]),
                                 [-6, 2, 44]), rot([0.12, 0.2, -0.15])),
    "Bip01 Mirror": ("Bip01", tm(np.diag([-1.0, 1, 1]) @ rot([0.2, 0.1, -0.4]), [6, -3, 42]), None),
    "Bip01 Spine2": ("Bip01 Mirror", None, rot([0.12, 0.2, -0.15])),
    "Bip01 Scaled": ("Bip01", tm(np.diag([1.4, 0.7, 1.0]) @ rot([0.1, -0.2, 0.3]), [0, 8, 42]), None),
    "Bip01 Spine3": ("Bip01 Scaled", tm(rot([0.5, 0.3, -0.6]), [0, 12, 46]),
                     rot([0.12, 0.2, -0.15])),
}
# Spine2: a proper rotation relative to its mirrored parent.
NODES["Bip01 Spine2"] = ("Bip01 Mirror", tm(rot([0.3, -0.5, 0.4]), [1, 1, 3]) @ NODES["Bip01 Mirror"][1],
                         NODES["Bip01 Spine2"][2])


def spine(segments: int = 9, rings: int = 7) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """An elongated box-ish tube along X with caps, outward counter-clockwise faces
    (126 faces), in object space."""
    pts = []
    for r in range(rings):
        x = 6.0 * r / (rings - 1)
        w = 1.0 + 0.25 * np.sin(np.pi * r / (rings - 1))
        for s in range(segments):
            a = 2 * np.pi * s / segments
            pts.append([x, 2.2 * w * np.cos(a), 1.4 * w * np.sin(a)])
    faces = []
    for r in range(rings - 1):
        for s in range(segments):
            a, b = r * segments + s, r * segments + (s + 1) % segments
            c, d = a + segments, b + segments
            faces += [(a, b, d), (a, d, c)]
    c0, c1 = len(pts), len(pts) + 1
    pts += [[-0.3, 0, 0], [6.3, 0, 0]]
    top = (rings - 1) * segments
    for s in range(segments):
        faces.append((c0, (s + 1) % segments, s))
        faces.append((c1, top + s, top + (s + 1) % segments))
    p = np.array(pts)
    centre = p.mean(0)
    for i, (a, b, c) in enumerate(faces):  # outward
        n = np.cross(p[b] - p[a], p[c] - p[a])
        if np.dot(n, p[a] - centre) < 0:
            faces[i] = (a, c, b)
    return p, faces


def f4(v) -> str:
    return "\t".join(f"{x:.4f}" for x in v).replace("-0.0000", "0.0000")


def tm_block(name: str, m: np.ndarray) -> list[str]:
    out = ["\t*NODE_TM {", f'\t\t*NODE_NAME "{name}"', "\t\t*INHERIT_POS 0 0 0",
           "\t\t*INHERIT_ROT 0 0 0", "\t\t*INHERIT_SCL 1 1 1"]
    out += [f"\t\t*TM_ROW{i} {f4(m[i, :3])}" for i in range(4)]
    out += [f"\t\t*TM_POS {f4(m[3, :3])}", "\t}"]
    return out


def mesh_block(world: np.ndarray, offset: np.ndarray) -> list[str]:
    p, faces = spine()
    obj = np.eye(4)
    obj[:3, :3] = offset
    obj[3, :3] = [0.2, -0.1, 0.05]
    full = obj @ world  # GetObjTMAfterWSM: object offset x NODE_TM
    wv = p @ full[:3, :3] + full[3, :3]
    mirrored = np.linalg.det(full[:3, :3]) < 0
    fn = np.array([np.cross(p[b] - p[a], p[c] - p[a]) for a, b, c in faces])
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    nf = len(faces)
    smooth = [i < nf - 18 for i in range(nf)]  # the tube smooth, the caps flat
    vsum = np.zeros_like(p)
    for i, f in enumerate(faces):
        if smooth[i]:
            for v in f:
                vsum[v] += fn[i]
    vn = vsum / np.maximum(np.linalg.norm(vsum, axis=1, keepdims=True), 1e-12)
    out = ["\t*MESH {", "\t\t*TIMEVALUE 0", f"\t\t*MESH_NUMVERTEX {len(p)}",
           f"\t\t*MESH_NUMFACES {nf}", "\t\t*MESH_VERTEX_LIST {"]
    out += [f"\t\t\t*MESH_VERTEX {i}\t{f4(v)}" for i, v in enumerate(wv)]
    out += ["\t\t}", "\t\t*MESH_FACE_LIST {"]
    written = []
    for i, (a, b, c) in enumerate(faces):
        if mirrored:  # EXP: A and C swapped under a mirroring TM
            a, c = c, a
        written.append((a, b, c))
        out.append(f"\t\t\t*MESH_FACE {i}:\tA: {a}\tB: {b}\tC: {c}\tAB: 1\tBC: 1\tCA: 1"
                   f"\t*MESH_SMOOTHING {'1' if smooth[i] else ''}\t*MESH_MTLID 0")
    out += ["\t\t}", "\t\t*MESH_NUMTVERTEX 0", "\t\t*MESH_NUMCVERTEX 0", "\t\t*MESH_NORMALS {"]
    for i, f in enumerate(written):
        out.append(f"\t\t\t*MESH_FACENORMAL {i}\t{f4(fn[i])}")
        for v in f:
            out.append(f"\t\t\t\t*MESH_VERTEXNORMAL {v}\t{f4(vn[v] if smooth[i] else fn[i])}")
    out += ["\t\t}", "\t}"]
    return out


def main() -> None:
    lines = ["*3DSMAX_ASCIIEXPORT\t200",
             '*COMMENT "sceneconv test fixture: Biped spine meshes with an object offset'
             ' (4-digit rows, a scale axis, mirrored and scaled parents); written by'
             ' make_biped_offset.py from ase-format.md sections 6 and 7"',
             "*SCENE {", "\t*SCENE_FIRSTFRAME 0", "\t*SCENE_LASTFRAME 0",
             "\t*SCENE_FRAMESPEED 30", "\t*SCENE_TICKSPERFRAME 160", "}"]
    for name, (parent, world, offset) in NODES.items():
        kind = "HELPEROBJECT" if offset is None else "GEOMOBJECT"
        lines += [f"*{kind} {{", f'\t*NODE_NAME "{name}"']
        if parent:
            lines.append(f'\t*NODE_PARENT "{parent}"')
        if offset is None:
            lines.append('\t*HELPER_CLASS "Dummy"')
        lines += tm_block(name, world)
        if offset is None:
            lines += ["\t*BOUNDINGBOX_MIN -1.0000\t-1.0000\t-1.0000",
                      "\t*BOUNDINGBOX_MAX 1.0000\t1.0000\t1.0000"]
        else:
            lines += mesh_block(world, offset)
            lines += ["\t*PROP_MOTIONBLUR 0", "\t*PROP_CASTSHADOW 1", "\t*PROP_RECVSHADOW 1",
                      "\t*WIREFRAME_COLOR 0.5000\t0.5000\t0.5000"]
        lines.append("}")
    Path(__file__).with_name("biped_offset.ase").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
