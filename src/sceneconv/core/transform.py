"""Matrix <-> Maya transform attributes (translate, rotate XYZ in degrees, scale, shear).

Maya composes a transform (pivots at 0, row vectors) as ``S @ SH @ R @ T`` with
``R = Rx @ Ry @ Rz`` for rotate order xyz, and the shear matrix
``[[1,0,0],[xy,1,0],[xz,yz,1]]``. :func:`decompose` inverts that exactly, including
mirrors (a negative scale on X) and shear (nested non-uniform scales), so no input
matrix is approximated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sceneconv.core import smallmat, trig


@dataclass(frozen=True, slots=True)
class TRS:
    """A decomposed transform: translate, rotate (degrees, xyz), scale, shear."""

    translate: tuple[float, float, float]
    rotate: tuple[float, float, float]  # degrees, rotate order xyz
    scale: tuple[float, float, float]
    shear: tuple[float, float, float]  # xy, xz, yz


def rotation_xyz(rx: float, ry: float, rz: float) -> np.ndarray:
    """3x3 row-vector rotation for Maya's xyz order, angles in degrees."""
    x, y, z = np.radians([rx, ry, rz])
    cx, sx, cy, sy = trig.cos(x), trig.sin(x), trig.cos(y), trig.sin(y)
    cz, sz = trig.cos(z), trig.sin(z)
    mx = np.array([[1, 0, 0], [0, cx, sx], [0, -sx, cx]])
    my = np.array([[cy, 0, -sy], [0, 1, 0], [sy, 0, cy]])
    mz = np.array([[cz, sz, 0], [-sz, cz, 0], [0, 0, 1]])
    return smallmat.mul(mx, my, mz)


def euler_xyz(rot: np.ndarray) -> np.ndarray:
    """Row-vector rotation matrices (..., 3, 3) -> xyz Euler angles in degrees (..., 3).

    Inverse of :func:`rotation_xyz`; ``ry`` in [-90, 90].
    """
    r = np.asarray(rot, dtype=np.float64)
    # For R = Rx Ry Rz (row vectors): R[0,2] = -sin(y), R[0,0] = cy cz, R[0,1] = cy sz,
    # R[1,2] = sx cy, R[2,2] = cx cy.
    sy = np.clip(-r[..., 0, 2], -1.0, 1.0)
    ry = trig.arcsin(sy)
    cy = np.sqrt(r[..., 0, 0] ** 2 + r[..., 0, 1] ** 2)
    regular = cy > 1e-9
    # Gimbal lock (cy ~ 0) is rare: the other branch is computed only where it is needed.
    rx = trig.arctan2(np.where(regular, r[..., 1, 2], -r[..., 2, 1]),
                      np.where(regular, r[..., 2, 2], r[..., 1, 1]))
    rz = np.where(regular, trig.arctan2(r[..., 0, 1], r[..., 0, 0]), 0.0)
    return np.degrees(np.stack([rx, ry, rz], axis=-1))


def compose(trs: TRS) -> np.ndarray:
    s = np.diag(trs.scale)
    xy, xz, yz = trs.shear
    sh = np.array([[1.0, 0, 0], [xy, 1, 0], [xz, yz, 1]])
    m = np.eye(4)
    m[:3, :3] = smallmat.mul(s, sh, rotation_xyz(*trs.rotate))
    m[3, :3] = trs.translate
    return m


def decompose_stack(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(K, 4, 4) row-vector affine matrices -> translate, rotation (K, 3, 3), scale, shear
    (each (K, 3)), exact for any invertible matrix, vectorised over K.

    ``lin = L @ R`` with ``L`` lower triangular (``S @ SH``) is an LQ decomposition
    (:func:`sceneconv.core.smallmat.lq3`); a mirror (negative determinant) goes into scale X.
    """
    lower, rot, det = smallmat.lq3(m[:, :3, :3])  # (diagonal of lower >= 0)
    neg = det < 0
    rot[neg, 0, :] *= -1
    lower[neg, :, 0] *= -1
    sx, sy, sz = lower[:, 0, 0], lower[:, 1, 1], lower[:, 2, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        shear = np.stack([np.where(sy != 0, lower[:, 1, 0] / sy, 0.0),
                          np.where(sz != 0, lower[:, 2, 0] / sz, 0.0),
                          np.where(sz != 0, lower[:, 2, 1] / sz, 0.0)], axis=1)
    return m[:, 3, :3].copy(), rot, np.stack([sx, sy, sz], axis=1), shear


def decompose_arrays(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Maya translate, rotate (degrees, XYZ), scale, shear, each (K, 3), of a stack (K, 4, 4)."""
    t, rot, s, sh = decompose_stack(np.asarray(m, dtype=np.float64))
    return t, euler_xyz(rot), s, sh


def decompose_many(m: np.ndarray) -> list[TRS]:
    """:func:`decompose` for a stack (K, 4, 4), in one vectorised pass."""
    t, r, s, sh = decompose_arrays(m)
    return [TRS(tuple(a), tuple(b), tuple(c), tuple(d))  # type: ignore[arg-type]
            for a, b, c, d in zip(t.tolist(), r.tolist(), s.tolist(), sh.tolist())]


def decompose(matrix: np.ndarray) -> TRS:
    """4x4 row-vector affine matrix -> Maya t, r, s, sh (exact for any invertible matrix)."""
    return decompose_many(np.asarray(matrix, dtype=np.float64)[None])[0]
