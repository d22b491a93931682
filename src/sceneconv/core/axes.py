"""The one place that knows how 3ds Max axes become Maya axes.

Max is Z-up, Maya Y-up. By default a Max point (x, y, z) becomes the Maya point
(x, z, -y): a rotation of -90 degrees about X, never a mirror. ``--up-axis z`` keeps
Max's axes (and the scene asks Maya to be Z-up).

All matrices are 4x4, row-vector convention (``p' = p @ M``), which both programs share.

Every node has a *frame*: the axes its local space uses in Maya.
- ``converted`` (meshes, helpers): local axes are converted too, so a Max box with an
  identity transform stays an identity transform in Maya and its points are rotated.
- ``native`` (cameras, lights): local axes stay Max's, so "looks down local -Z, +Y up"
  holds in both programs; the node's Maya transform absorbs the rotation.

With ``F`` the node's frame matrix, its Maya world matrix is ``F @ W @ C`` (``W`` = Max
world matrix, ``C`` = axis change), and its Maya local matrix follows from that for any
parent; :meth:`Axes.local` is that formula, used for static and animated transforms alike.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

UpAxis = Literal["y", "z"]

_Z_TO_Y = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


class _SignedPermutation:
    """A matrix with one entry +-1 in each row and column (an axis change or the identity),
    applied by moving and negating entries: exact, as its product written out
    (``x * 1 + y * 0 + ...``) is but for the sign of a zero, and a fraction of its work on
    a stack of animation samples."""

    def __init__(self, m: np.ndarray) -> None:
        self.identity = bool((m == np.eye(len(m))).all())
        every = np.arange(len(m))
        self.rows = np.argmax(np.abs(m), axis=1)  # (P @ x)[i] = sign * x[rows[i]]
        self.row_signs = m[every, self.rows]
        self.cols = np.argmax(np.abs(m), axis=0)  # (x @ P)[:, j] = sign * x[:, cols[j]]
        self.col_signs = m[self.cols, every]

    def left(self, x: np.ndarray) -> np.ndarray:
        """``self @ x`` for x (..., n, m)."""
        if self.identity:
            return np.array(x, dtype=np.float64)
        x = np.asarray(x, dtype=np.float64)
        if x.size < _BY_LINE:
            return x[..., self.rows, :] * self.row_signs[:, None]
        out = np.empty(x.shape)
        for i, (r, sign) in enumerate(zip(self.rows.tolist(), self.row_signs.tolist())):
            np.multiply(x[..., r, :], sign, out=out[..., i, :])
        return out

    def right(self, x: np.ndarray) -> np.ndarray:
        """``x @ self`` for x (..., m, n)."""
        if self.identity:
            return np.array(x, dtype=np.float64)
        x = np.asarray(x, dtype=np.float64)
        if x.size < _BY_LINE:
            return x[..., :, self.cols] * self.col_signs
        out = np.empty(x.shape)
        for j, (c, sign) in enumerate(zip(self.cols.tolist(), self.col_signs.tolist())):
            np.multiply(x[..., :, c], sign, out=out[..., :, j])
        return out


#: From this many values on, ``_SignedPermutation`` moves a stack's rows (columns) one at a
#: time, each multiplied by its sign into its place: the same products as the fancy index's
#: (the same bits), without its gathered copy: 5x faster on a stack of animation samples.
_BY_LINE = 4096


_EYE = _SignedPermutation(np.eye(4))
_EYE3 = _SignedPermutation(np.eye(3))


class Axes:
    def __init__(self, up: UpAxis = "y") -> None:
        if up not in ("y", "z"):
            raise ValueError(f"up axis must be 'y' or 'z', not {up!r}")
        self.up: UpAxis = up
        self.change = _Z_TO_Y.copy() if up == "y" else np.eye(4)  # C
        self.change_inv = self.change.T.copy()  # C is a rotation: C^-1 = C^T
        self._c = _SignedPermutation(self.change)
        self._c_inv = _SignedPermutation(self.change_inv)
        self._c3 = _SignedPermutation(self.change[:3, :3])

    def frame(self, native: bool) -> np.ndarray:
        """F: the matrix taking a node's Maya-local axes to its Max-local axes."""
        return np.eye(4) if native else self.change_inv

    def frame_inv(self, native: bool) -> np.ndarray:
        """F^-1, exactly (F is the identity or a signed permutation)."""
        return np.eye(4) if native else self.change

    def _frame(self, native: bool) -> _SignedPermutation:
        return _EYE if native else self._c_inv

    def _frame_inv(self, native: bool) -> _SignedPermutation:
        return _EYE if native else self._c

    def world(self, max_world: np.ndarray, native: bool = False) -> np.ndarray:
        """Maya world matrix of a node whose Max world matrix is ``max_world``."""
        return self._c.right(self._frame(native).left(np.asarray(max_world, np.float64)))

    def local(
        self, max_local: np.ndarray, native: bool = False, parent_native: bool | None = None
    ) -> np.ndarray:
        """Maya local matrix from a Max parent-relative matrix.

        ``parent_native`` is ``None`` when the parent is the scene root. Works on one
        (4, 4) matrix or a stack (K, 4, 4) of animation samples.
        """
        right = self._c if parent_native is None else self._frame_inv(parent_native)
        return right.right(self._frame(native).left(np.asarray(max_local, np.float64)))

    def local_many(self, max_local: np.ndarray, native: np.ndarray,
                   parent_native: np.ndarray) -> np.ndarray:
        """:meth:`local` for K nodes at once: ``native`` (K,) bool; ``parent_native`` (K,)
        int, -1 for a scene root, else 0/1 (the parent's ``native_axes``).

        The rows are taken a kind at a time (own frame, parent's frame: at most six
        kinds, mostly one), each kind's two factors applied to all its rows at once."""
        max_local = np.asarray(max_local, np.float64)
        native = np.asarray(native, bool)
        pn = np.asarray(parent_native)
        # inverse(frame(parent)): identity for native parents, C for converted ones.
        right_of = {-1: self._c, 0: self._c, 1: _EYE}
        out = np.empty(np.shape(max_local))
        for own in (False, True):
            for parent in (-1, 0, 1):
                rows = (native == own) & (pn == parent)
                if rows.all():
                    return right_of[parent].right(self._frame(own).left(max_local))
                if rows.any():
                    out[rows] = right_of[parent].right(self._frame(own).left(max_local[rows]))
        return out

    def points(self, max_points: np.ndarray) -> np.ndarray:
        """Max world points (N, 3) -> Maya world points."""
        return self._c3.right(np.asarray(max_points, np.float64))

    def vectors_to_local(self, max_local_vectors: np.ndarray, native: bool = False) -> np.ndarray:
        """Directions in a node's Max-local space (normals) -> its Maya-local space."""
        return (_EYE3 if native else self._c3).right(np.asarray(max_local_vectors, np.float64))
