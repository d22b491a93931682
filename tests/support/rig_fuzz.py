"""Generated rigs for the robustness tests and the fuzzer: what the skeleton, skin, shape,
animation and mesh-animation plugins read, well-formed, so that damage can be placed on
one number at a time (:func:`perturb_number`).

A rig (:func:`gen_rig`) is a chain of Max bones (``*HELPER_CLASS "Bone"``) or a Biped
tree (``Bip01``, ``Bip01 Pelvis``, ...) with ``*TM_ANIMATION`` in any of the controller
forms (sampled, linear, Bezier, TCB), a mesh skinned to it with ``*MESH_WEIGHTS`` or the
top-level ``*MESH_SOFTSKINVERTS``, a Biped part with its own mesh (which the skeleton
plugin moves to a child), a ``*SHAPEOBJECT``, and a ``*MESH_ANIMATION`` morph; each part
present or not. The grammar is docs/format-notes.md (ASE) and
/work/shared/reference/ase-format.md; the skin forms are those of
tests/data/skeleton/make_skinned_chain.py.
"""

from __future__ import annotations

import math
import random
import re

#: Single-number damage: too large for a matrix (1e11 makes a NODE_TM ill-conditioned,
#: 1e308 overflows a product), Visual C++'s NaN and infinity spellings, zero scales that
#: make a matrix singular, and values just past the usual ranges.
PERTURBATIONS = ["1e11", "-1e11", "1e308", "-1e308", "1e-300", "-1.#IND", "1.#QNAN", "1.#INF",
                 "-1.#INF", "nan", "inf", "0", "-0", "0.0000", "1e30", "1e31", "-1", "2",
                 "4294967296", "9e18", "1e15", "1e16"]

_NUMBER = re.compile(r"(?<![\w.#\"])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.#\"])")


def _f(v: float) -> str:
    return f"{v:.4f}"


def _tm(name: str, rows: list[list[float]], flags: str = "0 0 0") -> list[str]:
    out = ["\t*NODE_TM {", f'\t\t*NODE_NAME "{name}"', f"\t\t*INHERIT_POS {flags}",
           f"\t\t*INHERIT_ROT {flags}", f"\t\t*INHERIT_SCL {flags}"]
    out += [f"\t\t*TM_ROW{r} " + "\t".join(_f(v) for v in row) for r, row in enumerate(rows)]
    return out + ["\t}"]


def _rotz(angle: float, at: tuple[float, float, float], scale: float = 1.0) -> list[list[float]]:
    c, s = math.cos(angle) * scale, math.sin(angle) * scale
    return [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, scale], list(at)]


def _animation(rnd: random.Random, name: str, keys: int) -> list[str]:
    """A ``*TM_ANIMATION`` with position, rotation and scale tracks in random forms."""
    out = ["\t*TM_ANIMATION {", f'\t\t*NODE_NAME "{name}"']
    form = rnd.choice(["SAMPLE", "LINEAR", "BEZIER", "TCB"])
    ticks = [160 * k + 160 * (k > 0) * rnd.randint(0, 1) for k in range(keys)]  # rising
    if rnd.random() < 0.7:
        block, row = {"SAMPLE": ("CONTROL_POS_TRACK", "CONTROL_POS_SAMPLE"),
                      "LINEAR": ("CONTROL_POS_LINEAR", "CONTROL_POS_KEY"),
                      "BEZIER": ("CONTROL_POS_BEZIER", "CONTROL_BEZIER_POS_KEY"),
                      "TCB": ("CONTROL_POS_TCB", "CONTROL_TCB_POS_KEY")}[form]
        out.append(f"\t\t*{block} {{")
        for t in ticks:
            p = [_f(rnd.uniform(-5, 5)) for _ in range(3)]
            extra = {"SAMPLE": [], "LINEAR": [],
                     "BEZIER": ["0.0000"] * 6 + ["0"],
                     "TCB": [_f(rnd.uniform(0, 1)) for _ in range(5)]}[form]
            out.append(f"\t\t\t*{row} {t}\t" + "\t".join(p + extra))
        out.append("\t\t}")
    if rnd.random() < 0.8:
        block, row = {"SAMPLE": ("CONTROL_ROT_TRACK", "CONTROL_ROT_SAMPLE"),
                      "LINEAR": ("CONTROL_ROT_LINEAR", "CONTROL_ROT_KEY"),
                      "BEZIER": ("CONTROL_ROT_BEZIER", "CONTROL_ROT_KEY"),
                      "TCB": ("CONTROL_ROT_TCB", "CONTROL_TCB_ROT_KEY")}[form]
        out.append(f"\t\t*{block} {{")
        for k, t in enumerate(ticks):
            axis = rnd.choice([(0, 0, 1), (0, 1, 0), (1, 0, 0), (0.5774, 0.5774, 0.5774)])
            angle = 0.0 if k == 0 and form == "SAMPLE" else rnd.uniform(-1.5, 1.5)
            extra = [_f(rnd.uniform(0, 1)) for _ in range(5)] if form == "TCB" else []
            out.append(f"\t\t\t*{row} {t}\t" + "\t".join(
                [_f(a) for a in axis] + [_f(angle)] + extra))
        out.append("\t\t}")
    if rnd.random() < 0.4:
        block, row = {"SAMPLE": ("CONTROL_SCALE_TRACK", "CONTROL_SCALE_SAMPLE"),
                      "LINEAR": ("CONTROL_SCALE_LINEAR", "CONTROL_SCALE_KEY"),
                      "BEZIER": ("CONTROL_SCALE_BEZIER", "CONTROL_BEZIER_SCALE_KEY"),
                      "TCB": ("CONTROL_SCALE_TCB", "CONTROL_TCB_SCALE_KEY")}[form]
        out.append(f"\t\t*{block} {{")
        for t in ticks:
            s = [_f(rnd.uniform(0.5, 2)) for _ in range(3)]
            axis = ["0.0000", "0.0000", "1.0000", _f(rnd.uniform(0, 1))]
            extra = {"SAMPLE": [], "LINEAR": [],
                     "BEZIER": ["0.0000"] * 6 + ["0"],
                     "TCB": [_f(rnd.uniform(0, 1)) for _ in range(5)]}[form]
            out.append(f"\t\t\t*{row} {t}\t" + "\t".join(s + axis + extra))
        out.append("\t\t}")
    return out + ["\t}"]


def _mesh(rnd: random.Random, name: str, parent: str | None, pts: list[tuple[float, ...]],
          faces: list[tuple[int, int, int]], weights: list[str] | None,
          morph: bool) -> list[str]:
    out = ["*GEOMOBJECT {", f'\t*NODE_NAME "{name}"']
    if parent is not None:
        out.append(f'\t*NODE_PARENT "{parent}"')
    out += _tm(name, _rotz(0.0, (0.0, 0.0, 0.0)))
    out += ["\t*MESH {", "\t\t*TIMEVALUE 0", f"\t\t*MESH_NUMVERTEX {len(pts)}",
            f"\t\t*MESH_NUMFACES {len(faces)}", "\t\t*MESH_VERTEX_LIST {"]
    out += [f"\t\t\t*MESH_VERTEX {i}\t" + "\t".join(_f(v) for v in p) for i, p in enumerate(pts)]
    out += ["\t\t}", "\t\t*MESH_FACE_LIST {"]
    out += [f"\t\t\t*MESH_FACE {i}: A: {a} B: {b} C: {c} AB: 1 BC: 1 CA: 0"
            "\t *MESH_SMOOTHING 1 \t*MESH_MTLID 0" for i, (a, b, c) in enumerate(faces)]
    out.append("\t\t}")
    if weights is not None:
        out += weights
    out.append("\t}")
    if morph:
        out.append("\t*MESH_ANIMATION {")
        changing = rnd.random() < 0.3
        for k in range(rnd.randint(1, 4)):
            fpts = pts if not (changing and k % 2) else pts[:-1]
            ffaces = [f for f in faces if max(f) < len(fpts)]
            out += ["\t\t*MESH {", f"\t\t\t*TIMEVALUE {160 * k}",
                    f"\t\t\t*MESH_NUMVERTEX {len(fpts)}", f"\t\t\t*MESH_NUMFACES {len(ffaces)}",
                    "\t\t\t*MESH_VERTEX_LIST {"]
            out += [f"\t\t\t\t*MESH_VERTEX {i}\t" + "\t".join(
                _f(v + 0.1 * k * rnd.random()) for v in p) for i, p in enumerate(fpts)]
            out += ["\t\t\t}", "\t\t\t*MESH_FACE_LIST {"]
            out += [f"\t\t\t\t*MESH_FACE {i}: A: {a} B: {b} C: {c} AB: 1 BC: 1 CA: 0"
                    "\t *MESH_SMOOTHING 1 \t*MESH_MTLID 0" for i, (a, b, c) in enumerate(ffaces)]
            out += ["\t\t\t}", "\t\t}"]
        out.append("\t}")
    return out + ["}"]


def _tube(length: float, rings: int) -> tuple[list[tuple[float, ...]], list[tuple[int, int, int]]]:
    """A square tube along X: 4 vertices a ring."""
    pts = [(length * r / (rings - 1), math.cos(s * math.pi / 2), math.sin(s * math.pi / 2))
           for r in range(rings) for s in range(4)]
    faces = []
    for r in range(rings - 1):
        for s in range(4):
            a, b = r * 4 + s, r * 4 + (s + 1) % 4
            faces += [(a, b, b + 4), (a, b + 4, a + 4)]
    return pts, faces


def _mesh_weights(rnd: random.Random, pts: list[tuple[float, ...]], bones: list[str],
                  length: float) -> list[str]:
    out = ["\t\t*MESH_WEIGHTS {", f"\t\t\t*MESH_NUMVERTEX {len(pts)}",
           f"\t\t\t*MESH_NUMBONE {len(bones)}", "\t\t\t*MESH_BONE_LIST {"]
    out += [f'\t\t\t\t*MESH_BONE_NAME {i} "{b}"' for i, b in enumerate(bones)]
    out += ["\t\t\t}", "\t\t\t*MESH_BONE_VERTEX_LIST {"]
    width = 2 if rnd.random() < 0.5 else 1  # the same pair count on every row, or not
    for v, p in enumerate(pts):
        at = min(int(p[0] / length * len(bones)), len(bones) - 1)
        pairs = [(at, 0.7), (max(at - 1, 0), 0.3)][:width if width == 2 else rnd.randint(1, 2)]
        out.append(f"\t\t\t\t*MESH_BONE_VERTEX {v}\t" + "\t".join(_f(c) for c in p) + "\t"
                   + "\t".join(f"{b} {_f(w)}" for b, w in pairs))
    return out + ["\t\t\t}", "\t\t}"]


def _soft_skin(mesh: str, pts: list[tuple[float, ...]], bones: list[str],
               length: float) -> list[str]:
    out = ["*MESH_SOFTSKINVERTS {", mesh, str(len(pts))]
    for p in pts:
        at = min(int(p[0] / length * len(bones)), len(bones) - 1)
        out.append(f'2\t"{bones[at]}"\t0.6000\t"{bones[max(at - 1, 0)]}"\t0.4000')
    return out + ["}"]


def _shape(rnd: random.Random, name: str) -> list[str]:
    out = ["*SHAPEOBJECT {", f'\t*NODE_NAME "{name}"']
    out += _tm(name, _rotz(rnd.uniform(-1, 1), (1.0, 2.0, 3.0)))
    lines = rnd.randint(1, 2)
    out.append(f"\t*SHAPE_LINECOUNT {lines}")
    for i in range(lines):
        n = rnd.randint(2, 6)
        out.append(f"\t*SHAPE_LINE {i} {{")
        if rnd.random() < 0.5:
            out.append("\t\t*SHAPE_CLOSED")
        out.append(f"\t\t*SHAPE_VERTEXCOUNT {n}")
        for k in range(n):
            kw = "SHAPE_VERTEX_KNOT" if k % 2 == 0 else "SHAPE_VERTEX_INTERP"
            out.append(f"\t\t*{kw}\t{k}\t" + "\t".join(_f(rnd.uniform(-5, 5)) for _ in range(3)))
        out.append("\t}")
    if rnd.random() < 0.5:
        out += _animation(rnd, name, rnd.randint(2, 4))
    return out + ["}"]


def gen_rig(rnd: random.Random) -> str:
    """A well-formed rig (ASE text); its parts chosen by ``rnd``."""
    out = ["*3DSMAX_ASCIIEXPORT\t200", "*SCENE {", '\t*SCENE_FILENAME "rig.max"',
           "\t*SCENE_FIRSTFRAME 0", "\t*SCENE_LASTFRAME 6", "\t*SCENE_FRAMESPEED 30",
           "\t*SCENE_TICKSPERFRAME 160", "}"]
    biped = rnd.random() < 0.4
    n = rnd.randint(2, 5)
    step = 10.0
    if biped:
        bones = ["Bip01"] + [f"Bip01 {part}" for part in
                             ["Pelvis", "Spine", "Spine1", "Neck", "Head"][:n - 1]]
    else:
        bones = [f"Bone{i + 1:02d}" for i in range(n)]
    meshy = rnd.randrange(n) if biped and rnd.random() < 0.7 else -1  # a part with a mesh
    for i, bone in enumerate(bones):
        kind = "GEOMOBJECT" if i == meshy else "HELPEROBJECT"
        out += [f"*{kind} {{", f'\t*NODE_NAME "{bone}"']
        if i:
            out.append(f'\t*NODE_PARENT "{bones[i - 1]}"')
        if kind == "HELPEROBJECT":
            out.append('\t*HELPER_CLASS "Bone"' if not biped else '\t*HELPER_CLASS "Dummy"')
        scale = rnd.choice([1.0, 1.0, 1.0, 0.5, 2.0])
        out += _tm(bone, _rotz(rnd.uniform(-0.5, 0.5) * (i > 0), (step * i, 0.0, 0.0), scale),
                   "1 1 1" if rnd.random() < 0.2 else "0 0 0")
        if kind == "GEOMOBJECT":
            pts, faces = _tube(step, 2)
            pts = [(x + step * i, y, z) for x, y, z in pts]
            out += ["\t*MESH {", "\t\t*TIMEVALUE 0", f"\t\t*MESH_NUMVERTEX {len(pts)}",
                    f"\t\t*MESH_NUMFACES {len(faces)}", "\t\t*MESH_VERTEX_LIST {"]
            out += [f"\t\t\t*MESH_VERTEX {k}\t" + "\t".join(_f(v) for v in p)
                    for k, p in enumerate(pts)]
            out += ["\t\t}", "\t\t*MESH_FACE_LIST {"]
            out += [f"\t\t\t*MESH_FACE {k}: A: {a} B: {b} C: {c} AB: 1 BC: 1 CA: 0"
                    "\t *MESH_SMOOTHING 1 \t*MESH_MTLID 0" for k, (a, b, c) in enumerate(faces)]
            out += ["\t\t}", "\t}"]
        else:
            out.append(f"\t*BOUNDINGBOX_MIN {_f(step * i)}\t-1.0000\t-1.0000")
            out.append(f"\t*BOUNDINGBOX_MAX {_f(step * i + step)}\t1.0000\t1.0000")
        if rnd.random() < 0.2:
            out += ["\t*IK_TERMINATOR", "\t*IK_JOINT {", "\t\t*IK_TYPE Rotation", "\t\t*IK_DOF 1",
                    "\t\t*IK_XACTIVE 1", "\t\t*IK_YACTIVE 1", "\t\t*IK_ZACTIVE 0",
                    "\t\t*IK_XLIMITED 1", "\t\t*IK_YLIMITED 0", "\t\t*IK_ZLIMITED 0",
                    "\t\t*IK_JOINTINFO 0 -0.5000 0.5000 0.1000", "\t}"]
        if rnd.random() < 0.6:
            out += _animation(rnd, bone, rnd.randint(2, 4))
        out.append("}")
    length = step * n
    skin = rnd.choice(["weights", "weights", "soft", None])
    pts, faces = _tube(length, rnd.randint(2, 5))
    weights = _mesh_weights(rnd, pts, bones, length) if skin == "weights" else None
    out += _mesh(rnd, "Body", None, pts, faces, weights, morph=False)
    if skin == "soft":
        out += _soft_skin("Body", pts, bones, length)
    if rnd.random() < 0.4:
        mpts, mfaces = _tube(5.0, 2)
        out += _mesh(rnd, "Morph", None, mpts, mfaces, None, morph=True)
    if rnd.random() < 0.4:
        out += _shape(rnd, "Curve01")
    return "\n".join(out) + "\n"


def number_spans(text: str) -> list[tuple[int, int]]:
    """Where the numbers of ``text`` are (start, end), in order."""
    return [m.span() for m in _NUMBER.finditer(text)]


def perturb_number(rnd: random.Random, text: str, value: str | None = None) -> str:
    """``text`` with one of its numbers (chosen by ``rnd``) replaced by ``value`` or by
    one of :data:`PERTURBATIONS`."""
    spans = number_spans(text)
    if not spans:
        return text
    start, end = spans[rnd.randrange(len(spans))]
    return text[:start] + (value or rnd.choice(PERTURBATIONS)) + text[end:]
