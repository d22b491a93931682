"""A z-buffered rasteriser in numpy: flat-shaded triangles, lines, an axis gizmo.

Triangles are grouped by the size of their pixel bounding box (powers of two); each group
tests the pixel centres of its boxes all at once against the three edge functions, and every
covered pixel becomes a fragment (pixel, depth, colour). The nearest fragment of each pixel
wins (one sort). Lines are sampled at one point per pixel step and depth-tested against the
triangles. No OpenGL: it runs anywhere numpy does.
"""

from __future__ import annotations

import numpy as np

from sceneconv.preview.drawing import Drawing
from sceneconv.preview.view import Projector

#: Fragments handled at once (memory: ~40 bytes each).
CHUNK = 1 << 21
AMBIENT = 0.3
#: The least difference, in one channel at least, between anything drawn and the background:
#: 32 of 255 levels. A face shaded into the background's own grey would vanish and break up the
#: outline (a grey figure on the default dark grey, seen from above, has whole grazing faces
#: there), so every colour is kept at least this far from the background.
CONTRAST = 32 / 255


def shade(tris: np.ndarray, colors: np.ndarray, light: np.ndarray,
          background: np.ndarray | tuple[float, float, float] | None = None) -> np.ndarray:
    """Flat shading with a head light: colour x (ambient + (1 - ambient) |n . l|), both
    sides lit (Maya draws meshes double-sided by default); with ``background``, that factor
    remapped per face so that the face stays clear of the background (:func:`clear_of`)."""
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    length = np.linalg.norm(n, axis=1)
    cos = np.abs(n @ light) / np.where(length > 0, length, 1.0)
    k = AMBIENT + (1 - AMBIENT) * cos
    if background is None:
        return colors * k[:, None]
    bg = np.asarray(background, dtype=float)
    return distinct(colors * clear_of(colors, bg, k)[:, None], bg)


def clear_of(colors: np.ndarray, background: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The shading factors ``k`` (each in [AMBIENT, 1]) of faces of ``colors``, remapped so
    that ``colors * k`` differs from ``background`` by at least :data:`CONTRAST` in a channel.

    ``colour * k`` is within CONTRAST of the background, channel by channel, for ``k`` in an
    open interval ``(lo, hi)`` (each channel's interval is ``(b - C, b + C) / c``; all of them
    at once is their intersection). A face whose shading range [AMBIENT, 1] misses it keeps
    its shade. Otherwise the whole range is moved, linearly and keeping the order of shades,
    to one side of the interval: above it, ``[hi, 1]`` (an ambient floor raised just enough),
    or below it, ``[AMBIENT lo, lo]``, whichever is wider; failing both (a colour as dark as a
    dark background) above it past the colour itself, ``[hi, hi / AMBIENT]``. What still
    lands too close (a clipped top, a black face on black) is left to :func:`distinct`.
    """
    c = colors
    b = background[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        # a channel the face does not have (c = 0) is the face's 0 whatever k: it constrains
        # nothing when 0 is close to the background there, and rules every k clear when not
        close = np.abs(b) < CONTRAST
        lo = np.where(c > 0, (b - CONTRAST) / c, np.where(close, -np.inf, np.inf)).max(axis=1)
        hi = np.where(c > 0, (b + CONTRAST) / c, np.where(close, np.inf, -np.inf)).min(axis=1)
    hit = (lo < hi) & (lo < 1) & (hi > AMBIENT)
    up_room, down_room = 1 - hi, lo * (1 - AMBIENT)
    up = hit & (hi < 1) & (up_room >= down_room)
    down = hit & ~up & (lo > 0)
    past = hit & ~up & ~down & np.isfinite(hi)
    t = (k - AMBIENT) / (1 - AMBIENT)  # 0 at the darkest shade, 1 facing the light
    # each branch is computed for every face; infinite bounds (faces a branch does not take)
    # are replaced by 0 so that they give no NaNs
    lo_f, hi_f = np.where(np.isfinite(lo), lo, 0.0), np.where(np.isfinite(hi), hi, 0.0)
    out = np.where(up, hi_f + t * (1 - hi_f), k)
    out = np.where(down, lo_f * k, out)
    top = 1 / np.maximum(c.max(axis=1), 1e-12)  # white in the brightest channel
    return np.where(past, np.minimum(hi_f * k / AMBIENT, top), out)


def distinct(colors: np.ndarray, background: np.ndarray) -> np.ndarray:
    """``colors`` (N, 3), those closer than :data:`CONTRAST` to ``background`` in every
    channel replaced by the background moved by CONTRAST in each channel (lighter where there
    is room, else darker): the last resort for faces, and the rule for lines, which have no
    shade to move."""
    b = np.asarray(background, dtype=float)
    near = (np.abs(colors - b) < CONTRAST - 1e-9).all(axis=1)
    if not near.any():
        return colors
    out = colors.copy()
    out[near] = np.where(b + CONTRAST <= 1, b + CONTRAST, b - CONTRAST)
    return out


def triangle_fragments(px: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixels covered by projected triangles ``px`` (T, 3, 3: column, row, depth): (pixel
    index row * size + column, depth, triangle index) of every fragment.

    A pixel is covered when its centre is inside or on the triangle: the three edge
    functions ``E_i = A_i x + B_i y + C_i`` (signed so that the inside is positive) are all
    >= 0 there. Depth is the triangle's plane ``z = a x + b y + c`` at the centre.
    """
    x, y, z = px[..., 0], px[..., 1], px[..., 2]
    ix0 = np.clip(np.ceil(x.min(axis=1) - 0.5), 0, size).astype(np.int64)
    ix1 = np.clip(np.floor(x.max(axis=1) - 0.5), -1, size - 1).astype(np.int64)
    iy0 = np.clip(np.ceil(y.min(axis=1) - 0.5), 0, size).astype(np.int64)
    iy1 = np.clip(np.floor(y.max(axis=1) - 0.5), -1, size - 1).astype(np.int64)
    w, h = ix1 - ix0 + 1, iy1 - iy0 + 1
    # edge i is the one opposite vertex i: from vertex i+1 to vertex i+2
    j, k = [1, 2, 0], [2, 0, 1]
    A = y[:, j] - y[:, k]
    B = x[:, k] - x[:, j]
    C = x[:, j] * y[:, k] - x[:, k] * y[:, j]
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    live = (w > 0) & (h > 0) & (area != 0)
    sign = np.where(area < 0, -1.0, 1.0)[:, None]
    A, B, C = A * sign, B * sign, C * sign
    safe = np.where(area != 0, area, 1.0)
    za = (A * z).sum(axis=1) / np.abs(safe)
    zb = (B * z).sum(axis=1) / np.abs(safe)
    zc = (C * z).sum(axis=1) / np.abs(safe)
    bw = np.ceil(np.log2(np.maximum(w, 1))).astype(np.int64)
    bh = np.ceil(np.log2(np.maximum(h, 1))).astype(np.int64)
    bucket = np.where(live, bw * 64 + bh, -1)
    pix: list[np.ndarray] = []
    dep: list[np.ndarray] = []
    tri: list[np.ndarray] = []
    for b in np.unique(bucket[bucket >= 0]):
        kw, kh = 1 << int(b // 64), 1 << int(b % 64)
        ids = np.flatnonzero(bucket == b)
        step = max(1, CHUNK // (kw * kh))
        offs = np.arange(kw * kh)
        ox, oy = (offs % kw).astype(float), (offs // kw).astype(float)
        for s in range(0, len(ids), step):
            t = ids[s:s + step]
            sx = (ix0[t] + 0.5)[:, None] + ox
            sy = (iy0[t] + 0.5)[:, None] + oy
            At, Bt, Ct = A[t], B[t], C[t]
            inside = At[:, 0, None] * sx + Bt[:, 0, None] * sy + Ct[:, 0, None] >= 0
            inside &= At[:, 1, None] * sx + Bt[:, 1, None] * sy + Ct[:, 1, None] >= 0
            inside &= At[:, 2, None] * sx + Bt[:, 2, None] * sy + Ct[:, 2, None] >= 0
            rows, cols = np.nonzero(inside)
            fx, fy = sx[rows, cols], sy[rows, cols]
            ok = (fx < size) & (fy < size)  # (boxes clipped at the image's far edges)
            rows, fx, fy = rows[ok], fx[ok], fy[ok]
            tt = t[rows]
            pix.append((fy - 0.5).astype(np.int64) * size + (fx - 0.5).astype(np.int64))
            dep.append(za[tt] * fx + zb[tt] * fy + zc[tt])
            tri.append(tt)
    if not pix:
        return np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64)
    return np.concatenate(pix), np.concatenate(dep), np.concatenate(tri)


def nearest(pix: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Indices of the nearest fragment (largest depth) of each pixel."""
    if not len(pix):
        return np.zeros(0, np.int64)
    order = np.lexsort((-depth, pix))
    first = np.ones(len(order), dtype=bool)
    first[1:] = pix[order][1:] != pix[order][:-1]
    return order[first]


def line_fragments(px: np.ndarray, width: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sample points of projected segments ``px`` (L, 2, 3): columns, rows, depths, segment."""
    d = px[:, 1] - px[:, 0]
    steps = np.ceil(np.maximum(np.abs(d[:, 0]), np.abs(d[:, 1]))).astype(np.int64) + 1
    steps = np.minimum(steps, 1 << 16)
    seg = np.repeat(np.arange(len(px)), steps)
    start = np.repeat(np.cumsum(steps) - steps, steps)
    t = (np.arange(int(steps.sum())) - start) / np.maximum(np.repeat(steps, steps) - 1, 1)
    p = px[seg, 0] + d[seg] * t[:, None]
    cols, rows = np.floor(p[:, 0]).astype(np.int64), np.floor(p[:, 1]).astype(np.int64)
    if width > 1:
        off = np.arange(width) - width // 2
        dx, dy = np.repeat(off, width), np.tile(off, width)
        cols = (cols[:, None] + dx).ravel()
        rows = (rows[:, None] + dy).ravel()
        seg = np.repeat(seg, width * width)
        p = np.repeat(p, width * width, axis=0)
    return cols, rows, p[:, 2], seg


def render(drawing: Drawing, proj: Projector, background: tuple[float, float, float],
           wireframe: bool = False, gizmo: bool = True) -> np.ndarray:
    """The image (size, size, 3) of ``drawing`` through ``proj``, floats 0..1."""
    size = proj.size
    image = np.empty((size * size, 3))
    image[:] = background
    zbuf = np.full(size * size, -np.inf)
    if len(drawing.tris) and not wireframe:
        px, ok = proj.project(drawing.tris)
        keep = ok.all(axis=1)
        colors = shade(drawing.tris[keep], drawing.colors[keep], proj.light, background)
        pix, depth, tri = triangle_fragments(px[keep], size)
        win = nearest(pix, depth)
        image[pix[win]] = colors[tri[win]]
        zbuf[pix[win]] = depth[win]
    span = zbuf[np.isfinite(zbuf)]
    bias = 1e-4 * (float(np.ptp(span)) if len(span) else 1.0) + 1e-9
    layers = [(drawing.lines, drawing.line_colors), (drawing.markers, None)]
    if wireframe:
        layers.insert(0, (drawing.edges, drawing.edge_colors))
    for segments, colors in layers:
        if not len(segments):
            continue
        px, ok = proj.project(segments)
        keep = ok.all(axis=1)
        cols, rows, depth, seg = line_fragments(px[keep])
        inside = (cols >= 0) & (cols < size) & (rows >= 0) & (rows < size)
        cols, rows, depth, seg = cols[inside], rows[inside], depth[inside], seg[inside]
        p = rows * size + cols
        visible = depth >= zbuf[p] - bias
        p, depth, seg = p[visible], depth[visible], seg[visible]
        win = nearest(p, depth)
        drawn = colors[keep] if colors is not None else np.array([[0.9, 0.9, 0.3]])
        drawn = distinct(drawn, np.asarray(background, dtype=float))
        image[p[win]] = drawn[seg[win]] if colors is not None else drawn[0]
        zbuf[p[win]] = np.maximum(zbuf[p[win]], depth[win])
    out = image.reshape(size, size, 3)
    if gizmo:
        draw_gizmo(out, proj)
    return out


GIZMO_COLORS = ((0.9, 0.2, 0.2), (0.3, 0.85, 0.3), (0.3, 0.45, 1.0))  # X, Y, Z


def draw_gizmo(image: np.ndarray, proj: Projector) -> None:
    """The world axes as seen by the view, in the lower left corner (X red, Y green, Z blue)."""
    size = image.shape[0]
    length = max(6.0, size * 0.06)
    origin = np.array([size * 0.03 + length, size * (1 - 0.03) - length])
    width = 2 if size >= 200 else 1
    order = np.argsort([proj.axes[2][k] for k in range(3)])  # farthest first
    for k in order:
        direction = np.array([proj.axes[0][k], -proj.axes[1][k]]) * length
        seg = np.array([[[*origin, 0.0], [*(origin + direction), 0.0]]])
        cols, rows, _, _ = line_fragments(seg, width)
        inside = (cols >= 0) & (cols < size) & (rows >= 0) & (rows < size)
        image[rows[inside], cols[inside]] = GIZMO_COLORS[k]
