"""Axis change (Max Z-up -> Maya Y-up) and matrix <-> t/r/s/sh decomposition."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sceneconv.core.axes import Axes
from sceneconv.core.transform import compose, decompose, euler_xyz, rotation_xyz


def test_default_maps_x_y_z_to_x_z_minus_y():
    pts = Axes("y").points(np.array([[1.0, 2.0, 3.0]]))
    np.testing.assert_allclose(pts, [[1.0, 3.0, -2.0]])


def test_axis_change_is_a_rotation_not_a_mirror():
    c = Axes("y").change
    np.testing.assert_allclose(c @ c.T, np.eye(4), atol=1e-15)
    assert np.isclose(np.linalg.det(c), 1.0)


def test_up_axis_z_keeps_max_axes():
    np.testing.assert_allclose(Axes("z").points(np.array([[1.0, 2.0, 3.0]])), [[1, 2, 3]])


def test_local_composes_back_to_world():
    ax = Axes("y")
    rng = np.random.default_rng(1)
    parent, child = np.eye(4), np.eye(4)
    parent[:3, :3], child[:3, :3] = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
    parent[3, :3], child[3, :3] = rng.normal(size=3), rng.normal(size=3)
    for native, pnative in ((False, False), (True, False), (False, True)):
        local = ax.local(child @ np.linalg.inv(parent), native, pnative)
        np.testing.assert_allclose(local @ ax.world(parent, pnative), ax.world(child, native),
                                   atol=1e-9)


angles = st.floats(-179, 179)
scales = st.floats(0.1, 10) | st.floats(-10, -0.1)


@settings(max_examples=200, deadline=None)
@given(angles, st.floats(-89, 89), angles, scales, st.floats(0.1, 10), st.floats(0.1, 10),
       st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2))
def test_decompose_is_exact(rx, ry, rz, sx, sy, sz, a, b, c):
    m = np.eye(4)
    m[:3, :3] = np.diag([sx, sy, sz]) @ np.array([[1, 0, 0], [a, 1, 0], [b, c, 1]]) \
        @ rotation_xyz(rx, ry, rz)
    m[3, :3] = (a, b, c)
    np.testing.assert_allclose(compose(decompose(m)), m, atol=1e-9 * max(1, abs(m).max()))


def test_mirror_goes_into_scale():
    m = np.diag([-1.0, 1, 1, 1])
    trs = decompose(m)
    assert np.prod(trs.scale) < 0
    np.testing.assert_allclose(compose(trs), m, atol=1e-12)


def test_euler_inverts_rotation_xyz():
    for r in ((10, 20, 30), (-170, 80, 5), (0, -45, 120)):
        np.testing.assert_allclose(euler_xyz(rotation_xyz(*r)), r, atol=1e-9)


def test_batched_local_matches_the_single_node_formula() -> None:
    from sceneconv.core.axes import Axes

    rng = np.random.default_rng(7)
    for up in ("y", "z"):
        axes = Axes(up)
        mats = np.tile(np.eye(4), (6, 1, 1))
        mats[:, :3, :3] = rng.normal(size=(6, 3, 3))
        mats[:, 3, :3] = rng.normal(size=(6, 3))
        native = np.array([False, True, False, True, False, True])
        parent = np.array([-1, -1, 0, 0, 1, 1])
        batched = axes.local_many(mats, native, parent)
        for k in range(6):
            single = axes.local(mats[k], bool(native[k]),
                                None if parent[k] < 0 else bool(parent[k]))
            np.testing.assert_allclose(batched[k], single, atol=1e-12)


def test_big_stacks_change_axes_line_by_line_with_the_fancy_index_s_bits() -> None:
    """From ``_BY_LINE`` values on, an axis change moves a stack's rows (columns) one at a
    time, each multiplied by its sign: the same bits as the fancy index and its product,
    signed zeros, NaN and infinities included, for points, 3x3 and 4x4 stacks."""
    from sceneconv.core import axes as ax

    rng = np.random.default_rng(4)
    for m in (ax._Z_TO_Y, ax._Z_TO_Y.T, ax._Z_TO_Y[:3, :3], np.diag([1.0, -1.0, 1.0, 1.0])):
        perm = ax._SignedPermutation(m)
        n = len(m)
        for shape in ((ax._BY_LINE, n, n), (2, ax._BY_LINE // 4, n, n), (ax._BY_LINE, n)):
            x = rng.normal(size=shape)
            x[::7] = -0.0
            x[::11] = np.nan
            x[::13] = -np.inf
            right = x[..., :, perm.cols] * perm.col_signs
            assert perm.right(x).tobytes() == right.tobytes()
            if x.ndim > 2:
                left = x[..., perm.rows, :] * perm.row_signs[:, None]
                assert perm.left(x).tobytes() == left.tobytes()
            assert perm.right(x[:3]).tobytes() == right[:3].tobytes()  # (the fancy path)
