"""Format facts straight from an .ase file: world-space triangles, NODE_TMs, smoothing groups.

Test support only: numpy + stdlib, never imports ``sceneconv`` (an independent, deliberately
simple reading of the grammar in ``docs/format-notes.md``).

Facts relied on (docs/format-notes.md ASE §6-7):

* ``*MESH_VERTEX i x y z`` are **world-space** points; the leading index is authoritative.
* ``*MESH_FACE i: A: a B: b C: c ...`` lists corners in an order that is outward in world space
  for every node (the exporter already swapped corners of mirrored nodes); the colon after the
  index and the ``AB/BC/CA`` fields are optional.
* ``*MESH_SMOOTHING`` holds 1-based group numbers, comma separated; empty or ``0`` means none.
* Only the ``*MESH`` directly inside ``*GEOMOBJECT`` is the static mesh; ``*MESH_ANIMATION`` frames
  are skipped.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["AseMesh", "read_text", "ase_meshes", "ase_world_triangles"]

_FACE = re.compile(
    r"\*MESH_FACE\s+(\d+)\s*:?\s+A:\s*(-?\d+)\s+B:\s*(-?\d+)\s+C:\s*(-?\d+)(.*)$")
_SMOOTH = re.compile(r"\*MESH_SMOOTHING\s*([0-9,\s]*?)\s*(?:\*|$)")
_QUOTED = re.compile(r'"([^"]*)"')


@dataclass
class AseMesh:
    name: str
    node_tm: np.ndarray | None  # 4x4 row-vector world matrix, or None without *NODE_TM
    vertices: np.ndarray  # (V, 3) world space
    faces: np.ndarray  # (F, 3) file-order corners
    smoothing: list[frozenset[int]] = field(default_factory=list)  # per face, 1-based groups

    @property
    def triangles(self) -> np.ndarray:
        return self.vertices[self.faces] if len(self.faces) else np.zeros((0, 3, 3))


def read_text(path: str | Path) -> str:
    data = Path(path).read_bytes()
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return data.decode("utf-16")
    if data[:3] == b"\xef\xbb\xbf":
        data = data[3:]
    return data.decode("latin-1")


def ase_meshes(path: str | Path) -> list[AseMesh]:
    """Every ``*GEOMOBJECT``'s static mesh, in file order."""
    out: list[AseMesh] = []
    stack: list[str] = []
    cur: dict | None = None
    for raw in read_text(path).splitlines():
        line = raw.strip()
        if not line:
            continue
        if line.startswith("}"):
            closed = stack.pop() if stack else ""
            if closed == "GEOMOBJECT" and cur is not None:
                out.append(_finish(cur))
                cur = None
            continue
        if not line.startswith("*"):
            continue
        keyword = line[1:].split(None, 1)[0]
        opens = line.endswith("{")
        where = "/".join(stack)
        if keyword == "GEOMOBJECT" and opens:
            cur = {"name": "", "tm": None, "tm_inner": None, "v": {}, "f": {}, "sg": {},
                   "rows": {}}
        elif cur is not None:
            tail = where.split("GEOMOBJECT", 1)[-1]
            if keyword == "NODE_NAME" and tail == "":
                m = _QUOTED.search(line)
                cur["name"] = m.group(1) if m else ""
            elif keyword.startswith("TM_ROW") and tail == "/NODE_TM" and cur["tm"] is None:
                cur["rows"][int(keyword[6])] = [float(x) for x in line.split()[1:4]]
                if len(cur["rows"]) == 4:
                    m4 = np.eye(4)
                    m4[:, :3] = [cur["rows"][i] for i in range(4)]
                    cur["tm"] = m4
            elif keyword == "MESH_VERTEX" and tail == "/MESH/MESH_VERTEX_LIST":
                parts = line.split()
                cur["v"][int(parts[1])] = [float(x) for x in parts[2:5]]
            elif keyword == "MESH_FACE" and tail == "/MESH/MESH_FACE_LIST":
                m = _FACE.match(line)
                if m is None:
                    raise ValueError(f"{path}: unreadable face line {line!r}")
                i = int(m.group(1))
                cur["f"][i] = [int(m.group(k)) for k in (2, 3, 4)]
                sm = _SMOOTH.search(m.group(5))
                groups = set()
                if sm:
                    groups = {int(g) for g in re.split(r"[,\s]+", sm.group(1)) if g}
                cur["sg"][i] = frozenset(groups - {0})
        if opens:
            stack.append(keyword)
    return out


def _finish(cur: dict) -> AseMesh:
    nv = max(cur["v"], default=-1) + 1
    verts = np.full((nv, 3), np.nan)
    for i, p in cur["v"].items():
        verts[i] = p
    order = sorted(cur["f"])
    faces = np.array([cur["f"][i] for i in order], dtype=np.int64).reshape(-1, 3)
    return AseMesh(cur["name"], cur["tm"], verts, faces, [cur["sg"][i] for i in order])


def ase_world_triangles(path: str | Path, *, drop_invalid: bool = True) -> np.ndarray:
    """All world-space triangles of the file's static meshes, ``(T, 3, 3)``, file winding.

    ``drop_invalid`` leaves out faces a converter must drop: a corner index out of range or
    naming a missing vertex, or a repeated corner (zero-area by construction).
    """
    tris = []
    for mesh in ase_meshes(path):
        f = mesh.faces
        if drop_invalid and len(f):
            ok = ((f >= 0) & (f < len(mesh.vertices))).all(axis=1)
            f = f[ok]
            ok = ~np.isnan(mesh.vertices[f]).any(axis=(1, 2))
            ok &= (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
            f = f[ok]
        if len(f):
            tris.append(mesh.vertices[f])
    return np.concatenate(tris) if tris else np.zeros((0, 3, 3))
