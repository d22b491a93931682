"""Small-matrix algebra that gives the same bits on every numpy: products, inverses,
determinants, the LQ split and the nearest rotation of 3x3 and 4x4 matrices (and stacks
of them), written out as elementwise ``+ - * / sqrt`` in a fixed order.

Why: numpy hands ``@`` (``np.matmul``, ``np.dot``, ``np.einsum``) on float64 matrices to
BLAS and ``np.linalg`` to LAPACK, both from the OpenBLAS that each numpy wheel bundles.
OpenBLAS releases differ in their kernels (FMA or not, the order of a sum, blocking), so
the same conversion wrote other last digits under numpy 1.24 and 2.x (an aim offset, a
Biped joint's curves, a mesh's normals), or ``180`` for ``-180`` where an angle sits on
the branch cut. Each numpy ufunc, on the other hand, rounds every element correctly
(IEEE 754 ``+ - * / sqrt``), and a sum written as ``a + b + c`` is evaluated in that order:
the same inputs give the same bits whatever numpy, BLAS or CPU runs them. The conversion
code (``sceneconv.core``, ``sceneconv.plugins``) does its matrix work here, never through
BLAS or LAPACK (tests/test_same_bytes.py scans for it); trigonometry goes through
:mod:`sceneconv.core.trig` for the same reason. Reductions (``np.sum``) are fine: numpy's
pairwise summation has one order on every release.

Matrices are row-vector (``p' = p @ M``), as everywhere in sceneconv; the matrix functions
take a single matrix or a stack (``(..., n, n)``), vectorised over the leading axes, and
return float64 (:func:`gram` and :func:`smallest_eigenvector` serve the normals plugin's
fit of one 9x9 system). Only what the conversion needs is here; ``sceneconv.preview`` and
``sceneconv.maya`` (pictures and checks, no ``.ma`` bytes) use numpy's own linear algebra.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

_F = np.float64


def _floats(a: object) -> np.ndarray:
    return np.asarray(a, dtype=_F)


def mul(a: object, b: object, *more: object) -> np.ndarray:
    """``a @ b @ ...`` (left to right) for matrices whose inner size is small (3 or 4):
    ``(..., n, k) @ (..., k, m)`` with the leading axes broadcast, and ``(N, k) @ (k, m)``
    for N row vectors (points) alike; each entry is ``a_0 b_0 + a_1 b_1 + ...`` summed in
    that order. For a stack of row vectors times a stack of matrices use :func:`vecmat`."""
    out = _mul2(_floats(a), _floats(b))
    for m in more:
        out = _mul2(out, _floats(m))
    return out


def _mul2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    k = a.shape[-1]
    if b.ndim < 2 or b.shape[-2] != k:
        raise ValueError(f"mul: shapes {a.shape} and {b.shape} do not chain")
    if a.ndim == 1:
        out = a[0] * b[..., 0, :]
        for i in range(1, k):
            out = out + a[i] * b[..., i, :]
        return out
    if a.ndim == 2 and b.ndim > 2:
        # One matrix times a stack (an axis frame times animation samples): row by row,
        # number times rows, about three times faster than the broadcast below; the same
        # sums in the same order.
        out = np.empty(b.shape[:-2] + (a.shape[0], b.shape[-1]))
        for r in range(a.shape[0]):
            row = a[r, 0] * b[..., 0, :]
            for i in range(1, k):
                row = row + a[r, i] * b[..., i, :]
            out[..., r, :] = row
        return out
    lead = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    if math.prod(lead) >= _STACK_BY_ENTRY and a.ndim > 2 and b.ndim > 2:
        return _mul_by_entry(a, b, lead)
    out = a[..., :, 0, None] * b[..., None, 0, :]
    for i in range(1, k):
        out = out + a[..., :, i, None] * b[..., None, i, :]
    return out


#: Stacks of at least this many products are multiplied entry by entry on contiguous
#: copies (:func:`_mul_by_entry`), 1.5-2.4x faster from here on (below it, the copies and
#: the n*m*k operations cost more than the broadcast's few strided ones).
_STACK_BY_ENTRY = 1024


def _mul_by_entry(a: np.ndarray, b: np.ndarray, lead: tuple[int, ...]) -> np.ndarray:
    """:func:`_mul2` of two big stacks, each entry of the product from contiguous arrays of
    the factors' entries: the same products summed in the same order, so the same bits
    (the broadcast's views stride over whole matrices, which costs more than copying)."""
    n, k, m = a.shape[-2], a.shape[-1], b.shape[-1]
    a_entries = [[np.ascontiguousarray(a[..., r, i]) for i in range(k)] for r in range(n)]
    b_entries = [[np.ascontiguousarray(b[..., i, c]) for c in range(m)] for i in range(k)]
    out = np.empty(lead + (n, m))
    for r in range(n):
        row = a_entries[r]
        for c in range(m):
            acc = row[0] * b_entries[0][c]
            for i in range(1, k):
                acc = acc + row[i] * b_entries[i][c]
            out[..., r, c] = acc
    return out


def vecmat(v: object, m: object) -> np.ndarray:
    """Row vectors ``v`` (..., k) times matrices ``m`` (..., k, n), pairwise over the
    broadcast leading axes -> (..., n): ``einsum("...i,...ij->...j")``, summed in order."""
    v, m = _floats(v), _floats(m)
    out = v[..., 0, None] * m[..., 0, :]
    for i in range(1, v.shape[-1]):
        out = out + v[..., i, None] * m[..., i, :]
    return out


def points(p: object, m: object) -> np.ndarray:
    """Points (N, 3) through a 4x4 affine row-vector matrix: ``p @ M[:3, :3] + M[3, :3]``."""
    m = _floats(m)
    return mul(p, m[:3, :3]) + m[3, :3]


def dot(a: object, b: object) -> np.ndarray:
    """``sum(a * b)`` over the last axis, in order (shape: the broadcast leading axes)."""
    a, b = _floats(a), _floats(b)
    out = a[..., 0] * b[..., 0]
    for i in range(1, a.shape[-1]):
        out = out + a[..., i] * b[..., i]
    return out


def norm(a: object, keepdims: bool = False) -> np.ndarray:
    """Euclidean length over the last axis (``np.linalg.norm(a, axis=-1)``, whose 1-D case
    goes through BLAS ``ddot``)."""
    a = _floats(a)
    out = np.sqrt(dot(a, a))
    return out[..., None] if keepdims else out


def transpose(m: object) -> np.ndarray:
    """The transpose of each matrix of a stack (a view)."""
    return np.swapaxes(_floats(m), -1, -2)


def det3(m: object) -> np.ndarray:
    """Determinants of (..., 3, 3): the product of the pivots of :func:`inv3`'s elimination
    (the cofactor formula loses all digits on a matrix stretched along turned axes)."""
    return _eliminate(_floats(m), inverse=False)[1]


def inv3(m: object) -> np.ndarray:
    """Inverses of (..., 3, 3) by Gauss-Jordan elimination with partial pivoting (as
    LAPACK's ``getrf``, the pivot is the largest magnitude left in its column, the first of
    equals). A singular matrix gives inf or NaN entries (no exception): callers test
    ``np.isfinite`` or the determinant."""
    return inv3_det(m)[0]


def inv3_det(m: object) -> tuple[np.ndarray, np.ndarray]:
    """:func:`inv3` and :func:`det3` of (..., 3, 3) from one elimination."""
    inv, det = _eliminate(_floats(m), inverse=True)
    assert inv is not None
    return inv, det


#: Stacks up to this many matrices go one matrix at a time on Python floats: below it, a
#: stack's few dozen array operations cost more than the arithmetic.
_FEW = 8


def _eliminate(m: np.ndarray, inverse: bool) -> tuple[np.ndarray | None, np.ndarray]:
    """Gauss-Jordan on ``[m | I]`` (on ``m`` alone without ``inverse``: the same pivots):
    (inverse or None, determinant).

    Written twice, for speed, with the same IEEE operations in the same order, so that a
    matrix has the same bits alone or in a stack (tests/test_smallmat.py holds them to
    it): a few finite matrices on Python floats, one by one (a few microseconds each); a
    larger stack, or a matrix with a zero pivot (where Python raises and numpy gives inf
    or NaN) or a non-finite entry, on arrays."""
    if m.shape[-2:] != (3, 3):
        raise ValueError(f"a 3x3 matrix or a stack of them, not {m.shape}")
    flat = m.reshape(-1, 3, 3)
    if len(flat) <= _FEW:
        invs, dets = [], []
        for rows in flat.tolist():
            if not all(map(math.isfinite, rows[0] + rows[1] + rows[2])):
                break
            try:
                inv_rows, det = _gauss_jordan_floats(rows, inverse)
            except ZeroDivisionError:
                break
            invs.append(inv_rows)
            dets.append(det)
        else:
            shape = m.shape[:-2]
            return ((np.array(invs, dtype=_F).reshape(shape + (3, 3)) if inverse else None),
                    np.array(dets, dtype=_F).reshape(shape))
    inv, det = _gauss_jordan_arrays(flat, inverse)
    return (None if inv is None else inv.reshape(m.shape)), det.reshape(m.shape[:-2])


_UNIT_ROWS = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def _gauss_jordan_floats(rows: list[list[float]], inverse: bool
                         ) -> tuple[list[list[float]] | None, float]:
    if inverse:
        for row, unit in zip(rows, _UNIT_ROWS):
            row.extend(unit)
    width = len(rows[0])
    det = 1.0
    for j in range(3):
        p = j  # the largest |pivot| left in column j, the first of equals (as argmax)
        for k in range(j + 1, 3):
            if abs(rows[k][j]) > abs(rows[p][j]):
                p = k
        if p != j:
            rows[j], rows[p] = rows[p], rows[j]
            det = -det
        here = rows[j]
        pivot = here[j]
        det = det * pivot
        for c in range(j + 1, width):
            here[c] = here[c] / pivot
        for k in range(3):
            if k != j:
                row = rows[k]
                f = row[j]
                for c in range(j + 1, width):
                    row[c] = row[c] - f * here[c]
    return ([row[3:] for row in rows] if inverse else None), det


def _gauss_jordan_arrays(a: np.ndarray, inverse: bool) -> tuple[np.ndarray | None, np.ndarray]:
    """(K, 3, 3) -> inverses (K, 3, 3) or None, determinants (K,)."""
    if inverse:
        a = np.concatenate([a, np.broadcast_to(np.eye(3), a.shape)], axis=-1)
    else:
        a = a.copy()
    width = a.shape[-1]
    det = np.ones(len(a))
    every = np.arange(len(a))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for j in range(3):
            p = j + np.argmax(np.abs(a[:, j:, j]), axis=1)
            moved = np.flatnonzero(p != j)
            if len(moved):
                take = every[moved], p[moved]
                row = a[take].copy()
                a[take] = a[moved, j]
                a[moved, j] = row
                det[moved] = -det[moved]
            pivot = a[:, j, j].copy()
            det = det * pivot
            a[:, j, j + 1:] = a[:, j, j + 1:] / pivot[:, None]
            for k in range(3):
                if k != j:
                    a[:, k, j + 1:] = a[:, k, j + 1:] - a[:, k, j, None] * a[:, j, j + 1:]
    return (a[:, :, 3:] if inverse else None), det


def inv_affine(m: object) -> np.ndarray:
    """Inverses of (..., 4, 4) affine row-vector matrices (last column 0, 0, 0, 1, which
    every node matrix has: the column is not read): ``[L^-1, 0; -t L^-1, 1]``. The inverse
    is affine exactly (its last column is 0, 0, 0, 1, not LU's rounding of it)."""
    m = _floats(m)
    if m.shape == (4, 4):  # one matrix: on Python floats, as inv3 takes it
        rows = m.tolist()
        if all(map(math.isfinite, rows[0][:3] + rows[1][:3] + rows[2][:3])):
            try:
                lin, _ = _gauss_jordan_floats([row[:3] for row in rows[:3]], True)
            except ZeroDivisionError:
                lin = None
            if lin is not None:
                li, (x, y, z) = lin, rows[3][:3]
                t = [-(x * li[0][j] + y * li[1][j] + z * li[2][j]) for j in range(3)]
                return np.array([[*li[0], 0.0], [*li[1], 0.0], [*li[2], 0.0], [*t, 1.0]])
    lin_inv = inv3(m[..., :3, :3])
    out = np.zeros(m.shape)
    out[..., :3, :3] = lin_inv
    out[..., 3, :3] = -vecmat(m[..., 3, :3], lin_inv)
    out[..., 3, 3] = 1.0
    return out


#: :func:`nearest_orthogonal` stops once no entry moves by more than this, after at most
#: :data:`_POLAR_STEPS` steps; scaling stops once a step moves less than
#: :data:`_POLAR_PLAIN`. Scaled Newton converges quadratically and reaches rounding in
#: about 9 steps even from a condition number of 1e16 (Higham, "Computing the polar
#: decomposition", 1986); a NODE_TM (4 decimals) takes 3 or 4. Each matrix stops on its
#: own (the rest of its stack does not keep it going): the same bits alone or in a stack.
_POLAR_DONE = 8 * 2.0**-52
_POLAR_PLAIN = 1e-3
_POLAR_STEPS = 30


def nearest_orthogonal(m: object) -> np.ndarray:
    """The orthogonal polar factor of each nonsingular (..., 3, 3): the orthogonal matrix
    nearest it (Frobenius norm), ``U @ Vt`` of its SVD (a rotation, or a rotation times a
    mirror when the determinant is negative). Newton's iteration
    ``X <- (g X + X^-T / g) / 2`` from ``X = m``, with ``g = sqrt(|X^-1| / |X|)``
    (Frobenius) until the steps are small, then ``g = 1``."""
    x = _floats(m)
    if x.ndim == 2:
        scaled = True
        for _ in range(_POLAR_STEPS):
            new = _newton_step(x, scaled)
            moved = float(np.abs(new - x).max())
            x = new
            scaled = scaled and moved >= _POLAR_PLAIN
            if not moved > _POLAR_DONE:  # (NaN stops too)
                break
        return x
    lead = x.shape[:-2]
    x = x.reshape(-1, 3, 3).copy()
    going = np.arange(len(x))
    scaled = np.ones(len(x), dtype=bool)
    for _ in range(_POLAR_STEPS):
        if not len(going):
            break
        here = x[going]
        new = np.empty_like(here)
        for kind in (True, False):
            rows = scaled[going] == kind
            if rows.any():
                new[rows] = _newton_step(here[rows], kind)
        moved = np.abs(new - here).max(axis=(1, 2))
        x[going] = new
        scaled[going] &= moved >= _POLAR_PLAIN
        going = going[moved > _POLAR_DONE]
    return x.reshape(lead + (3, 3))


def _newton_step(x: np.ndarray, scaled: bool) -> np.ndarray:
    inv_t = transpose(inv3(x))
    if not scaled:
        return (x + inv_t) * 0.5
    g = np.sqrt(np.sqrt(_frobenius2(inv_t) / _frobenius2(x)))[..., None, None]
    return (g * x + inv_t / g) * 0.5


def _frobenius2(m: np.ndarray) -> np.ndarray:
    rows = [dot(m[..., i, :], m[..., i, :]) for i in range(m.shape[-1])]
    out = rows[0]
    for r in rows[1:]:
        out = out + r
    return out


def lq3(lin: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``lin = L @ Q`` for each (..., 3, 3): ``L`` lower triangular with a diagonal >= 0,
    ``Q`` orthogonal, and ``det(Q)`` (+1 or -1, exactly: from how ``Q`` was made), i.e.
    the QR decomposition of ``lin^T`` by two Householder reflections (what LAPACK's
    ``geqrf`` does, written out). Singular input is fine."""
    lin = _floats(lin)
    lead = lin.shape[:-2]
    if math.prod(lead) >= _STACK_BY_ENTRY:
        lower, q, det = _lq3_by_entry(lin.reshape(-1, 3, 3))
        return lower.reshape(lin.shape), q.reshape(lin.shape), det.reshape(lead)
    a = transpose(lin).copy()  # columns of a: the rows of lin
    q = np.broadcast_to(np.eye(3), a.shape).copy()
    det = np.ones(a.shape[:-2])
    for j in (0, 1):
        x = a[..., j:, j]
        size = norm(x)
        alpha = np.where(x[..., 0] >= 0, -size, size)  # away from x: no cancellation
        v = np.zeros(a.shape[:-1])
        v[..., j:] = x
        v[..., j] = v[..., j] - alpha
        vv = dot(v, v)
        with np.errstate(divide="ignore", invalid="ignore"):
            beta = np.where(vv > 0, 2.0 / vv, 0.0)[..., None, None]  # 0: nothing to zero
        det = np.where(vv > 0, -det, det)  # a reflection's determinant is -1
        # H = I - beta v v^T, applied as a rank-one update: a <- H a, q <- q H
        a = a - beta * v[..., :, None] * vecmat(v, a)[..., None, :]
        q = q - beta * mul(q, v[..., :, None]) * v[..., None, :]
    u = np.triu(a)  # (below the diagonal: zero up to rounding, made exact)
    sign = np.where(np.diagonal(u, axis1=-2, axis2=-1) < 0, -1.0, 1.0)
    u = u * sign[..., :, None]
    q = q * sign[..., None, :]
    det = det * sign[..., 0] * sign[..., 1] * sign[..., 2]
    return np.ascontiguousarray(transpose(u)), np.ascontiguousarray(transpose(q)), det


def _lq3_by_entry(lin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`lq3` of a big stack (K, 3, 3), each matrix entry a contiguous (K,) array: the
    same operations on the same numbers in the same order, so the same bits (the
    broadcast's strided views and (K, 3, 3) temporaries cost ~3x more)."""
    k = len(lin)
    a = [[np.ascontiguousarray(lin[:, c, r]) for c in range(3)] for r in range(3)]  # lin^T
    zero, one = np.zeros(k), np.ones(k)
    q = [[one if r == c else zero for c in range(3)] for r in range(3)]
    det = one
    for j in (0, 1):
        x = [a[r][j] for r in range(j, 3)]
        size = x[0] * x[0]
        for t in x[1:]:
            size = size + t * t
        size = np.sqrt(size)
        alpha = np.where(x[0] >= 0, -size, size)
        v = [zero] * j + [x[0] - alpha] + x[1:]
        vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            beta = np.where(vv > 0, 2.0 / vv, 0.0)
        det = np.where(vv > 0, -det, det)
        w = [v[0] * a[0][c] + v[1] * a[1][c] + v[2] * a[2][c] for c in range(3)]
        bv = [beta * v[r] for r in range(3)]
        a = [[a[r][c] - bv[r] * w[c] for c in range(3)] for r in range(3)]
        u = [q[r][0] * v[0] + q[r][1] * v[1] + q[r][2] * v[2] for r in range(3)]
        bu = [beta * u[r] for r in range(3)]
        q = [[q[r][c] - bu[r] * v[c] for c in range(3)] for r in range(3)]
    sign = [np.where(a[r][r] < 0, -1.0, 1.0) for r in range(3)]
    lower = np.empty((k, 3, 3))
    rot = np.empty((k, 3, 3))
    for r in range(3):
        for c in range(3):
            # (below the diagonal: zero up to rounding, made exact, then signed like its row)
            lower[:, c, r] = (a[r][c] if c >= r else zero) * sign[r]
            rot[:, c, r] = q[r][c] * sign[c]
    return lower, rot, det * sign[0] * sign[1] * sign[2]


def gram(rows: object) -> np.ndarray:
    """``rows^T @ rows`` for a tall (N, k) ``rows``: each entry an ``np.sum`` (pairwise
    summation) of the products of two columns."""
    cols = np.ascontiguousarray(transpose(_floats(rows)))
    return (cols[:, None, :] * cols[None, :, :]).sum(axis=-1)


#: Steps of :func:`smallest_eigenvector` at most. Each step shrinks the error by the ratio
#: of the two smallest eigenvalues: about 1e-8 for the normals' fits (MotionCaptureROM,
#: tests/data/normals), where two steps reach rounding.
_INVERSE_STEPS = 500


def smallest_eigenvector(sym: object) -> np.ndarray:
    """The unit eigenvector of the smallest eigenvalue of a small symmetric positive
    semi-definite matrix (n, n), by inverse iteration on plain Python floats: one LU
    factorisation with partial pivoting, then solves until the vector stops changing (a
    stop that depends on the data but on nothing else, so deterministic). A zero pivot
    (an exactly singular matrix) is replaced by the rounding of the largest entry, which
    sends the first solve straight along the null space. Its sign is arbitrary, as
    LAPACK's is."""
    a = _floats(sym).tolist()
    n = len(a)
    tiny = max(max(abs(v) for v in row) for row in a) * 2.0**-52 or 2.0**-1074
    perm = list(range(n))
    for j in range(n):  # LU in place: L below the diagonal (unit), U on and above it
        p = max(range(j, n), key=lambda r: abs(a[r][j]))  # (max: the first of equals)
        if p != j:
            a[j], a[p] = a[p], a[j]
            perm[j], perm[p] = perm[p], perm[j]
        if abs(a[j][j]) < tiny:
            a[j][j] = tiny if a[j][j] >= 0 else -tiny
        pivot, row = a[j][j], a[j]
        for r in range(j + 1, n):
            f = a[r][j] / pivot
            a[r][j] = f
            low = a[r]
            for c in range(j + 1, n):
                low[c] -= f * row[c]
    # A start no eigenvector is orthogonal to by accident: 1, 1/2, 1/3, ... (not a pattern
    # a mesh's symmetry produces).
    x = [1.0 / (i + 1) for i in range(n)]
    x = _unit(x)
    for _ in range(_INVERSE_STEPS):
        y = [x[perm[i]] for i in range(n)]
        for i in range(n):  # L y' = P x
            row = a[i]
            acc = y[i]
            for c in range(i):
                acc -= row[c] * y[c]
            y[i] = acc
        for i in range(n - 1, -1, -1):  # U z = y'
            row = a[i]
            acc = y[i]
            for c in range(i + 1, n):
                acc -= row[c] * y[c]
            y[i] = acc / row[i]
        y = _unit(y)
        if y[max(range(n), key=lambda i: abs(y[i]))] < 0:  # one sign, so that steps compare
            y = [-v for v in y]
        done = max(abs(u - v) for u, v in zip(x, y)) <= 4 * 2.0**-52
        x = y
        if done:
            break
    return np.array(x)


def _unit(v: list[float]) -> list[float]:
    # (a loop, not sum(): Python 3.12's sum of floats is compensated, 3.10's is not)
    squares = 0.0
    for c in v:
        squares += c * c
    length = math.sqrt(squares)
    return [c / length for c in v]
