"""Curves as Maya's ``nurbsCurve`` data wants them: degree-1 polylines and degree-3
B-splines through given points (the shape plugin's ``--curves cubic``).

Maya's knot list leaves out the first and last knot of the textbook vector, so it has
``spans + 2*degree - 1`` entries and the curve ``spans + degree`` CVs; a periodic curve
(form 2) repeats its first ``degree`` CVs at the end (docs/format-notes.md, MA
"nurbsCurve"). Parameters are uniform: point ``i`` sits at ``u = i``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

OPEN, PERIODIC = 0, 2  # Maya's form numbers (1, "closed", is not used)


@dataclass(frozen=True)
class Curve:
    degree: int
    form: int
    knots: np.ndarray  # Maya's list: spans + 2*degree - 1 values
    cvs: np.ndarray  # (spans + degree, 3)

    @property
    def spans(self) -> int:
        return len(self.cvs) - self.degree


def polyline(points: np.ndarray, closed: bool) -> Curve:
    """Degree 1 through ``points`` (at least two) in order; closed: back to the first."""
    n = len(points)
    if closed:
        return Curve(1, PERIODIC, np.arange(n + 1, dtype=np.float64),
                     np.concatenate([points, points[:1]]))
    return Curve(1, OPEN, np.arange(n, dtype=np.float64), points)


def cubic_through(points: np.ndarray, closed: bool) -> Curve | None:
    """Degree 3 through every point at ``u = 0, 1, 2...``; None when there are too few
    (an open cubic needs two points, a periodic one three).

    Open: clamped ends (the curve starts and ends at the first and last point) with zero
    curvature there (a natural spline). Closed: periodic, C2 everywhere. Both systems are
    banded, so they are solved in linear time (a text outline has thousands of knots).
    """
    m = len(points)
    if closed:
        if m < 3:
            return None
        # C(i) = (P_i + 4 P_(i+1) + P_(i+2)) / 6 on Maya's knots -2 .. m+2: a circulant
        # system, solved by FFT; its eigenvalues w^-1 (4 + 2 cos t) never vanish.
        column = np.zeros(m)
        column[0], column[-1], column[-2] = 1.0, 4.0, 1.0  # row i: P_i, P_i+1, P_i+2
        cvs = np.real(np.fft.ifft(np.fft.fft(6.0 * points, axis=0)
                                  / np.fft.fft(column)[:, None], axis=0))
        return Curve(3, PERIODIC, np.arange(-2, m + 3, dtype=np.float64),
                     np.concatenate([cvs, cvs[:3]]))
    if m < 2:
        return None
    spans = m - 1
    knots = np.concatenate([[0.0] * 3, np.arange(1, spans, dtype=np.float64), [float(spans)] * 3])
    full = np.concatenate([[0.0], knots, [float(spans)]])  # the textbook vector
    # Unknowns P_0 .. P_(m+1). Row 0: C(0) = Q_0; row 1: C''(0) = 0; row i + 1: C(i) = Q_i;
    # row m: C''(end) = 0; row m + 1: C(end) = Q_(m-1). Row r uses P_(r-1) .. P_(r+1) only:
    # a tridiagonal system (sub, diagonal, super).
    n = m + 2
    u = np.concatenate([[0.0, 0.0], np.arange(1, m - 1, dtype=np.float64),
                        [float(spans), float(spans)]])
    curvature = np.zeros(n, dtype=bool)
    curvature[[1, m]] = True
    # Span k holds u (the last span for u = spans); its four functions N_(k-3) .. N_k use
    # the knots full[k-3 : k+5], a window in which the span is always the fourth.
    k = np.minimum(np.floor(u).astype(int), spans - 1) + 3
    windows = full[k[:, None] + np.arange(-3, 5)]
    values = np.where(curvature[:, None], _basis(windows, 3, u, 2), _basis(windows, 3, u, 0))
    band = np.zeros((n, 3))
    rows = np.arange(n)
    for j in range(4):  # function k-3+j of row r sits in band column (k-3+j) - r + 1
        col = k - 3 + j - rows + 1
        ok = (col >= 0) & (col <= 2)
        band[rows[ok], col[ok]] += values[ok, j]
    rhs = np.zeros((n, 3))
    rhs[0], rhs[n - 1] = points[0], points[-1]
    rhs[2:m] = points[1:m - 1]
    return Curve(3, OPEN, knots, _tridiagonal(band, rhs))


def _basis(t: np.ndarray, p: int, u: np.ndarray, d: int) -> np.ndarray:
    """Row by row, the ``d``-th derivatives at ``u[r]`` of the B-splines of degree ``p`` on
    the knot window ``t[r]`` (8 knots whose fourth span holds ``u[r]``): Cox-de Boor,
    shape (rows, 7 - p)."""
    count = t.shape[1] - p - 1
    if d > p:
        return np.zeros((len(u), count))
    if p == 0:
        out = np.zeros((len(u), count))
        out[:, 3] = 1.0
        return out
    lower = _basis(t, p - 1, u, d - 1 if d else 0)  # count + 1 functions of degree p - 1
    left = t[:, p:p + count] - t[:, :count]
    right = t[:, p + 1:p + 1 + count] - t[:, 1:1 + count]
    safe_left, safe_right = np.where(left > 0, left, 1.0), np.where(right > 0, right, 1.0)
    if d:  # N' = p (N_i,p-1 / left - N_i+1,p-1 / right)
        a = np.where(left > 0, p / safe_left, 0.0)
        b = -np.where(right > 0, p / safe_right, 0.0)
    else:
        a = np.where(left > 0, (u[:, None] - t[:, :count]) / safe_left, 0.0)
        b = np.where(right > 0, (t[:, p + 1:p + 1 + count] - u[:, None]) / safe_right, 0.0)
    return a * lower[:, :count] + b * lower[:, 1:count + 1]


def _tridiagonal(band: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve a tridiagonal system (band[:, 0] sub-, 1 main, 2 super-diagonal); Thomas's
    algorithm without pivoting, stable here: every row is dominated by its diagonal or
    (the curvature rows) by a diagonal of the opposite sign."""
    n = len(band)
    c = np.zeros(n)
    x = rhs.astype(np.float64).copy()
    diag = band[0, 1]
    c[0] = band[0, 2] / diag
    x[0] /= diag
    for r in range(1, n):
        diag = band[r, 1] - band[r, 0] * c[r - 1]
        c[r] = band[r, 2] / diag if r + 1 < n else 0.0
        x[r] = (x[r] - band[r, 0] * x[r - 1]) / diag
    for r in range(n - 2, -1, -1):
        x[r] -= c[r] * x[r + 1]
    return x
