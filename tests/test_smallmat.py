"""``sceneconv.core.smallmat`` against numpy's own linear algebra: the same results to
rounding on random, mirrored, near-gimbal, near-singular and singular input, and its sums
taken in the order it documents (which is what makes its bits the same everywhere)."""

from __future__ import annotations

import numpy as np
import pytest

from sceneconv.core import smallmat
from sceneconv.core.transform import decompose_arrays, rotation_xyz

RNG = np.random.default_rng(24)


def _rotations(k: int) -> np.ndarray:
    q, r = np.linalg.qr(RNG.normal(size=(k, 3, 3)))
    q = q * np.sign(np.diagonal(r, axis1=1, axis2=2))[:, None, :]
    q[np.linalg.det(q) < 0, :, 0] *= -1
    return q


def _affine(k: int, scale: float = 10.0) -> np.ndarray:
    m = np.zeros((k, 4, 4))
    m[:, :3, :3] = RNG.normal(size=(k, 3, 3)) * scale
    m[:, 3, :3] = RNG.normal(size=(k, 3)) * 100
    m[:, 3, 3] = 1.0
    return m


@pytest.mark.parametrize("a_shape, b_shape", [
    ((50, 4, 4), (50, 4, 4)), ((4, 4), (50, 4, 4)), ((50, 3, 3), (3, 3)),
    ((200, 3), (3, 3)), ((7, 3, 3), (7, 3, 9)), ((3,), (3, 3)), ((4, 4), (4, 4))])
def test_mul_is_matmul_to_rounding(a_shape: tuple[int, ...], b_shape: tuple[int, ...]) -> None:
    a, b = RNG.normal(size=a_shape), RNG.normal(size=b_shape)
    np.testing.assert_allclose(smallmat.mul(a, b), a @ b, rtol=1e-13, atol=1e-14)


def test_mul_sums_in_order_left_to_right() -> None:
    a, b = RNG.normal(size=(20, 4, 4)), RNG.normal(size=(20, 4, 4))
    got = smallmat.mul(a, b)
    for k in range(len(a)):
        x, y = a[k].tolist(), b[k].tolist()
        want = [[((x[i][0] * y[0][j] + x[i][1] * y[1][j]) + x[i][2] * y[2][j])
                 + x[i][3] * y[3][j] for j in range(4)] for i in range(4)]
        assert got[k].tolist() == want  # bit for bit: Python floats are IEEE doubles too


def test_mul_chains_left_to_right() -> None:
    a, b, c = (RNG.normal(size=(4, 4)) for _ in range(3))
    assert smallmat.mul(a, b, c).tolist() == smallmat.mul(smallmat.mul(a, b), c).tolist()


def test_mul_refuses_shapes_that_do_not_chain() -> None:
    with pytest.raises(ValueError):
        smallmat.mul(np.eye(3), np.eye(4))


def test_vecmat_is_einsum_over_stacks() -> None:
    v, m = RNG.normal(size=(30, 3)), RNG.normal(size=(30, 3, 3))
    np.testing.assert_allclose(smallmat.vecmat(v, m), np.einsum("ki,kij->kj", v, m),
                               rtol=1e-13, atol=1e-14)


def test_points_applies_an_affine_matrix() -> None:
    p, m = RNG.normal(size=(100, 3)), _affine(1)[0]
    np.testing.assert_allclose(smallmat.points(p, m), (np.c_[p, np.ones(100)] @ m)[:, :3],
                               rtol=1e-13, atol=1e-12)


def test_norm_and_dot_over_the_last_axis() -> None:
    a, b = RNG.normal(size=(10, 3)), RNG.normal(size=(10, 3))
    np.testing.assert_allclose(smallmat.norm(a), np.linalg.norm(a, axis=1), rtol=1e-15)
    assert smallmat.norm(a, keepdims=True).shape == (10, 1)
    np.testing.assert_allclose(smallmat.dot(a, b), (a * b).sum(axis=1), rtol=1e-14)
    assert float(smallmat.norm(np.array([3.0, 4.0]))) == 5.0


def test_det3_and_inv3_match_lapack() -> None:
    m = RNG.normal(size=(100, 3, 3))
    np.testing.assert_allclose(smallmat.det3(m), np.linalg.det(m), rtol=1e-12)
    np.testing.assert_allclose(smallmat.inv3(m), np.linalg.inv(m), rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(smallmat.mul(m, smallmat.inv3(m)),
                               np.broadcast_to(np.eye(3), m.shape), atol=1e-10)


def test_inv3_of_a_singular_matrix_is_not_finite_and_raises_nothing() -> None:
    singular = np.array([[1.0, 2, 3], [2, 4, 6], [0, 1, 1]])
    assert smallmat.det3(singular) == 0.0
    assert not np.isfinite(smallmat.inv3(singular)).all()


def test_inv_affine_matches_lapack_and_keeps_the_last_column_exact() -> None:
    m = _affine(100)
    got = smallmat.inv_affine(m)
    np.testing.assert_allclose(got, np.linalg.inv(m), rtol=1e-9, atol=1e-9)
    assert (got[:, :3, 3] == 0).all() and (got[:, 3, 3] == 1).all()
    np.testing.assert_allclose(smallmat.mul(m, got), np.broadcast_to(np.eye(4), m.shape),
                               atol=1e-9)


def _polar_lapack(m: np.ndarray) -> np.ndarray:
    u, _, vt = np.linalg.svd(m)
    return u @ vt


@pytest.mark.parametrize("case", ["random", "mirror", "rounded", "stretched", "orthogonal"])
def test_nearest_orthogonal_is_the_svd_polar_factor(case: str) -> None:
    rot = _rotations(50)
    m = {
        "random": RNG.normal(size=(50, 3, 3)),
        "mirror": rot * np.array([-1.0, 1, 1])[:, None],  # det < 0 stays det < 0
        "rounded": np.round(rot, 4),  # NODE_TM rows have 4 decimals
        "stretched": rot * RNG.uniform(1e-4, 1e4, size=(50, 3, 1)),  # condition up to 1e8
        "orthogonal": rot,
    }[case]
    got = smallmat.nearest_orthogonal(m)
    np.testing.assert_allclose(got, _polar_lapack(m),
                               atol=1e-9 if case == "stretched" else 1e-12)
    np.testing.assert_allclose(smallmat.mul(got, smallmat.transpose(got)),
                               np.broadcast_to(np.eye(3), m.shape), atol=1e-14)
    assert (np.sign(smallmat.det3(got)) == np.sign(np.linalg.det(m))).all()


def test_nearest_orthogonal_leaves_an_exact_rotation_as_it_is() -> None:
    for m in (np.eye(3), np.diag([1.0, -1, -1]), np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]])):
        assert smallmat.nearest_orthogonal(m).tolist() == m.tolist()


def _check_lq(lin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lower, q, det = smallmat.lq3(lin)
    assert (np.triu(lower, 1) == 0).all()  # exactly lower triangular
    assert (det == np.sign(np.linalg.det(q))).all() and (np.abs(det) == 1).all()
    assert (np.diagonal(lower, axis1=-2, axis2=-1) >= 0).all()
    np.testing.assert_allclose(smallmat.mul(lower, q), lin,
                               atol=1e-12 * max(1, np.abs(lin).max()))
    np.testing.assert_allclose(smallmat.mul(q, smallmat.transpose(q)),
                               np.broadcast_to(np.eye(3), q.shape), atol=1e-14)
    return lower, q


def test_lq3_matches_lapack_qr_of_the_transpose() -> None:
    lin = RNG.normal(size=(100, 3, 3))
    lower, q = _check_lq(lin)
    qq, r = np.linalg.qr(np.swapaxes(lin, 1, 2))
    sign = np.sign(np.diagonal(r, axis1=1, axis2=2))
    np.testing.assert_allclose(lower, np.swapaxes(r * sign[:, :, None], 1, 2), atol=1e-12)
    np.testing.assert_allclose(q, np.swapaxes(qq * sign[:, None, :], 1, 2), atol=1e-12)


def test_lq3_of_mirrored_sheared_and_singular_matrices() -> None:
    rot = _rotations(20)
    shear = np.broadcast_to(np.eye(3), rot.shape).copy()
    shear[:, 1, 0], shear[:, 2, 0], shear[:, 2, 1] = RNG.normal(size=(3, 20))
    mirrored = np.diag([-2.0, 1, 3]) @ shear @ rot
    _check_lq(mirrored)
    singular = np.array([[[1.0, 2, 3], [2, 4, 6], [0, 1, 1]],
                         [[0.0, 0, 0], [0, 1, 0], [0, 0, 1]], np.zeros((3, 3))])
    lower, q = _check_lq(singular)
    assert np.isfinite(lower).all() and np.isfinite(q).all()
    assert smallmat.lq3(np.eye(3))[0].tolist() == np.eye(3).tolist()
    assert smallmat.lq3(np.eye(3))[2] == 1.0


@pytest.mark.parametrize("angles", [(10, 90, 30), (10, -90, 30), (0, 90, 0), (180, 0, 180),
                                    (45, 89.9999999, -20), (0, 0, 180), (90, 0, -180)])
def test_decompose_near_gimbal_lock_gives_back_the_same_matrix(angles: tuple[float, ...]
                                                               ) -> None:
    m = np.eye(4)
    m[:3, :3] = np.diag([2.0, -3.0, 0.5]) @ rotation_xyz(*angles)
    t, r, s, sh = decompose_arrays(m[None])
    back = np.diag(s[0]) @ rotation_xyz(*r[0])
    # (1e-8: arcsin next to +-1 keeps only half the digits of ry, as it always did)
    np.testing.assert_allclose(back, m[:3, :3], atol=1e-8)
    np.testing.assert_allclose(sh, 0, atol=1e-12)


def test_gram_is_the_normal_matrix() -> None:
    rows = RNG.normal(size=(3000, 9))
    got = smallmat.gram(rows)
    np.testing.assert_allclose(got, rows.T @ rows, rtol=1e-12)
    assert (got == got.T).all()


@pytest.mark.parametrize("case", ["random", "nearly singular", "repeated", "diagonal"])
def test_smallest_eigenvector_matches_eigh(case: str) -> None:
    q = np.linalg.qr(RNG.normal(size=(9, 9)))[0]
    values = {"random": RNG.uniform(0.1, 10, 9),
              "nearly singular": np.r_[1e-12, RNG.uniform(1, 10, 8)],  # a fitted offset map
              "repeated": np.r_[0.5, 2, 2, 2, 3, 3, 4, 5, 6],
              "diagonal": np.r_[3.0, 1, 2, 4, 5, 6, 7, 8, 0.5]}[case]
    sym = np.diag(values) if case == "diagonal" else (q * values) @ q.T
    sym = (sym + sym.T) / 2
    got = smallmat.smallest_eigenvector(sym)
    want = np.linalg.eigh(sym)[1][:, 0]
    assert abs(float(np.linalg.norm(got)) - 1) < 1e-14
    np.testing.assert_allclose(got * np.sign(got @ want), want, atol=1e-9)


def _stretched_along_turned_axes(k: int, condition: float) -> np.ndarray:
    s = np.exp(RNG.uniform(0, np.log(condition), size=(k, 3)))
    return (_rotations(k) * s[:, None, :]) @ _rotations(k)


def test_det3_inv3_and_polar_keep_their_digits_on_ill_conditioned_matrices() -> None:
    """A needle-like stretch along turned axes (condition 1e10): the cofactor formula
    would get the determinant's sign wrong here; pivoting keeps LAPACK's accuracy."""
    m = _stretched_along_turned_axes(200, 1e10)
    np.testing.assert_allclose(smallmat.det3(m), np.linalg.det(m), rtol=1e-5)
    np.testing.assert_allclose(smallmat.mul(smallmat.inv3(m), m),
                               np.broadcast_to(np.eye(3), m.shape), atol=1e-4)
    np.testing.assert_allclose(smallmat.nearest_orthogonal(m), _polar_lapack(m), atol=1e-5)


def test_a_matrix_has_the_same_bits_alone_and_in_a_stack() -> None:
    """inv3 and det3 take single matrices through Python floats and stacks through arrays:
    the same operations in the same order, so the same bits (zero pivots included)."""
    m = np.concatenate([RNG.normal(size=(100, 3, 3)), _stretched_along_turned_axes(50, 1e8),
                        np.round(RNG.normal(size=(20, 3, 3))), np.zeros((1, 3, 3)),
                        [[[1.0, 2, 3], [2, 4, 6], [0, 1, 1]], [[0.0, 1, 0], [1, 0, 0], [0, 0, 1]]]])
    alone_inv = np.array([smallmat.inv3(x) for x in m])
    alone_det = np.array([smallmat.det3(x) for x in m])
    assert np.array_equal(smallmat.inv3(m), alone_inv, equal_nan=True)
    assert np.array_equal(smallmat.det3(m), alone_det, equal_nan=True)
    one = smallmat.nearest_orthogonal(m[0])
    assert smallmat.nearest_orthogonal(m[:5])[0].tolist() == one.tolist()


def test_inv_affine_has_the_same_bits_alone_and_in_a_stack() -> None:
    m = np.concatenate([_affine(50), _affine(3, scale=0.0)])  # (the last three singular)
    alone = np.array([smallmat.inv_affine(x) for x in m])
    assert np.array_equal(smallmat.inv_affine(m), alone, equal_nan=True)


@pytest.mark.parametrize("a_shape, b_shape", [
    ((3000, 3, 3), (3000, 3, 3)), ((2000, 4, 4), (2000, 4, 4)), ((40, 50, 4, 4), (1, 50, 4, 4)),
    ((1500, 3, 4), (1500, 4, 2)), ((smallmat._STACK_BY_ENTRY, 3, 3), (1, 3, 3))])
def test_big_stacks_multiplied_entry_by_entry_give_the_broadcast_s_bits(
        a_shape: tuple[int, ...], b_shape: tuple[int, ...]) -> None:
    """Stacks of ``_STACK_BY_ENTRY`` products or more take the entry-by-entry path: the same
    sums in the same order as the broadcast, so the same bits, broadcasting included."""
    rng = np.random.default_rng(12)
    a, b = rng.normal(size=a_shape) * 1e3, rng.normal(size=b_shape) * 1e-3
    broadcast = a[..., :, 0, None] * b[..., None, 0, :]
    for i in range(1, a.shape[-1]):
        broadcast = broadcast + a[..., :, i, None] * b[..., None, i, :]
    got = smallmat.mul(a, b)
    assert got.shape == broadcast.shape and got.tobytes() == broadcast.tobytes()
    small = smallmat.mul(a[:7], b[:7] if b.shape[0] > 1 else b)  # (the broadcast path)
    assert small.tobytes() == got[:7].tobytes()


def test_big_stacks_split_entry_by_entry_give_the_broadcast_s_bits(monkeypatch) -> None:
    """``lq3`` of ``_STACK_BY_ENTRY`` matrices or more works on each entry's contiguous
    array: the same operations in the same order as the broadcast path, so the same bits,
    mirrored, singular, zero, signed-zero, NaN and infinite entries included."""
    rng = np.random.default_rng(21)
    n = smallmat._STACK_BY_ENTRY
    lin = rng.normal(size=(2 * n, 3, 3)) * 1e2
    lin[::7] *= -1.0
    lin[::5, 0] = 0.0
    lin[::11] = np.eye(3)
    lin[::13, :, 1] = -0.0
    lin[::17, 2] = np.nan
    lin[::19, 1, 1] = np.inf
    lin[::23, 2] = lin[::23, 0] * 2.0  # singular
    lin[::29] = 0.0
    with np.errstate(invalid="ignore"):
        got = smallmat.lq3(lin.reshape(2, -1, 3, 3))  # (leading axes kept)
        monkeypatch.setattr(smallmat, "_STACK_BY_ENTRY", 10**12)  # the broadcast path
        want = smallmat.lq3(lin)
    for g, w in zip(got, want):
        assert g.reshape(w.shape).tobytes() == w.tobytes()
    assert got[0].shape == got[1].shape == (2, n, 3, 3) and got[2].shape == (2, n)
