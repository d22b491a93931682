"""Every face the preview draws stays clearly distinct from the background: the pixels that
differ from the background by at least :data:`CLEAR` levels are exactly the geometry's
silhouette, computed here by a separate, deliberately plain rasteriser.

Before the faces were kept clear of the background, a grey figure on the default dark grey
lost whole grazing faces into it (``fullbody.ase`` from above: ~4900 of its ~22300 pixels
within 24 levels of the background, some within 4).
"""

from __future__ import annotations

import numpy as np
import pytest

from sceneconv.preview import DEFAULT_BACKGROUND, Look, load, parse_color, picture
from sceneconv.preview.image import to_uint8
from sceneconv.preview.raster import AMBIENT, CONTRAST, clear_of, distinct
from sceneconv.preview.view import make_projector
from support.corpus import corpus

#: A pixel "differs clearly" from the background when one channel is this many levels (of
#: 255) away. The renderer keeps CONTRAST (32 levels): 24 leaves room for rounding.
CLEAR = 24
#: Pixels the two rasterisers may decide differently: only those whose centre lies on an
#: edge, where the two compute the edge function in different floating-point ways. They lie
#: on the silhouette's border, and there are few: at most this fraction of the border.
EDGE_SHARE = 0.005
SIZE = 256
FILES = ["gfootball/players/models/fullbody.ase", "kgca/fbx/newMan.ASE"]
#: The default, and a light grey equal to the figures' fully lit grey (0.588): then it is the
#: faces facing the light that would vanish.
BACKGROUNDS = {"default": DEFAULT_BACKGROUND, "light": parse_color("#969696")}


def coverage(px: np.ndarray, size: int) -> np.ndarray:
    """Pixels whose centre is inside or on one of the projected triangles ``px`` (T, 3, 3:
    column, row, depth), one triangle at a time through barycentric coordinates: a method
    of its own, sharing nothing with the renderer's bucketed edge functions."""
    out = np.zeros((size, size), dtype=bool)
    eps = 1e-9
    for (x0, y0, _), (x1, y1, _), (x2, y2, _) in px:
        det = (y1 - y2) * (x0 - x2) + (x2 - x1) * (y0 - y2)
        if det == 0:
            continue  # a triangle seen edge-on covers no pixel centre's area
        c0, c1 = max(int(np.floor(min(x0, x1, x2))), 0), min(int(np.ceil(max(x0, x1, x2))), size)
        r0, r1 = max(int(np.floor(min(y0, y1, y2))), 0), min(int(np.ceil(max(y0, y1, y2))), size)
        if c0 >= c1 or r0 >= r1:
            continue
        x, y = np.meshgrid(np.arange(c0, c1) + 0.5, np.arange(r0, r1) + 0.5)
        a = ((y1 - y2) * (x - x2) + (x2 - x1) * (y - y2)) / det
        b = ((y2 - y0) * (x - x2) + (x0 - x2) * (y - y2)) / det
        out[r0:r1, c0:c1] |= (a >= -eps) & (b >= -eps) & (1 - a - b >= -eps)
    return out


def border(mask: np.ndarray) -> np.ndarray:
    """Pixels of ``mask`` with a 4-neighbour outside it (or on the image's edge)."""
    padded = np.pad(mask, 1)
    inner = (padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:])
    return mask & ~inner


def test_the_test_s_rasteriser_counts_known_shapes() -> None:
    # a 40 x 20 rectangle of two triangles, corners on pixel corners: 800 pixels
    rect = np.array([[[10, 10, 0], [50, 10, 0], [50, 30, 0]], [[10, 10, 0], [50, 30, 0], [10, 30, 0]]],
                    dtype=float)
    assert coverage(rect, 64).sum() == 800
    # the right triangle x + y <= 20: centres (i + .5, j + .5) with i + j <= 19, 20 * 21 / 2
    tri = np.array([[[0, 0, 0], [20, 0, 0], [0, 20, 0]]], dtype=float)
    got = coverage(tri, 64)
    assert got.sum() == 210 and got[0, 19] and not got[0, 20] and got[19, 0]
    assert border(np.ones((4, 4), dtype=bool)).sum() == 12


@pytest.mark.parametrize("background", list(BACKGROUNDS))
@pytest.mark.parametrize("view", ["front", "side", "top"])
@pytest.mark.parametrize("rel", FILES)
def test_the_drawn_silhouette_is_the_geometry_s(rel: str, view: str, background: str) -> None:
    drawing = load(corpus(rel))
    # the mesh alone: markers (a locator's cross) are drawn off the faces on purpose
    drawing.markers = drawing.markers[:0]
    assert len(drawing.tris) > 500 and not len(drawing.lines)
    bg = BACKGROUNDS[background]
    (image,) = picture([drawing], Look(view=view, size=SIZE, background=bg, gizmo=False))
    levels = np.abs(to_uint8(image).astype(int) - to_uint8(np.array(bg)).astype(int)).max(axis=2)
    drawn = levels >= CLEAR

    px, ok = make_projector(view, SIZE, drawing.bounds()).project(drawing.tris)
    assert ok.all()  # orthographic: every corner projects
    silhouette = coverage(px, SIZE)
    edge = border(silhouette)
    assert silhouette.sum() > 5000  # the figure fills a good part of the picture
    faint = silhouette & ~drawn
    extra = drawn & ~silhouette
    off = faint | extra
    assert not (off & ~(edge | border(drawn))).any(), (
        f"{faint.sum()} pixels of the figure within {CLEAR} levels of the background "
        f"(closest {levels[silhouette].min()}), {extra.sum()} drawn outside it")
    assert off.sum() <= EDGE_SHARE * edge.sum(), f"{off.sum()} pixels differ along the edge"


def _gap(colors: np.ndarray, bg: np.ndarray) -> np.ndarray:
    return np.abs(colors - bg).max(axis=1)


@pytest.mark.parametrize("bg", [(0, 0, 0), (1, 1, 1), DEFAULT_BACKGROUND, (0.5, 0.5, 0.5),
                                (0.9, 0.1, 0.1)])
def test_every_shade_of_every_colour_clears_the_background(bg: tuple[float, ...]) -> None:
    b = np.array(bg, dtype=float)
    rng = np.random.default_rng(7)
    # random colours, greys, the background itself and black
    colors = np.concatenate([rng.random((300, 3)), np.repeat(rng.random((40, 1)), 3, axis=1),
                             [b, np.zeros(3), b * 0.5]])
    k = np.linspace(AMBIENT, 1, 15)
    cc = np.repeat(colors, len(k), axis=0)
    kk = np.tile(k, len(colors))
    shaded = distinct(cc * clear_of(cc, b, kk)[:, None], b)
    assert (_gap(shaded, b) >= CONTRAST - 1e-9).all()
    assert (shaded >= 0).all() and (shaded <= 1 + 1e-9).all()
    # colours clear of the background at every shade keep their shading exactly. "Every":
    # sampled every 0.001 with a margin of 0.002, more than a shade can move between samples
    # (colour <= 1), so that no sliver of the shading range in between comes close
    dense = np.linspace(AMBIENT, 1, 701)
    near = np.abs(colors[:, None, :] * dense[None, :, None] - b).max(axis=2)
    plain = np.repeat((near >= CONTRAST + 0.002).all(axis=1), len(k))
    assert plain.sum() > 100 and np.allclose(shaded[plain], (cc * kk[:, None])[plain])
    # a remapped colour keeps the order of its shades (brighter facing the light), unless the
    # last resort made it one flat colour
    f = clear_of(cc, b, kk).reshape(len(colors), len(k))
    assert (np.diff(f, axis=1) >= -1e-12).all()


def test_lines_the_colour_of_the_background_are_moved_off_it() -> None:
    b = np.array(DEFAULT_BACKGROUND)
    out = distinct(np.array([b, [0.9, 0.9, 0.3]]), b)
    assert _gap(out[:1], b)[0] == pytest.approx(CONTRAST)
    assert np.array_equal(out[1], [0.9, 0.9, 0.3])  # clear already: untouched
