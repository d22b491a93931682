"""The geometry plugin's edge tables, one mesh at a time and a whole batch at once.

``edge_tables`` computes the edges of many meshes in one sort (a scene of thousands of small
meshes would otherwise pay numpy's per-call cost thousands of times); these tests prove that
each mesh gets exactly what it would get alone, and that what it gets means what polyFaces
and ``.ed`` need: every face edge runs between the face's own corners in winding order, every
undirected edge appears once, and an edge is soft exactly where all its faces share a
smoothing group and there are at least two of them.
"""

from __future__ import annotations

import numpy as np

from sceneconv.plugins.geometry import edge_table, edge_tables


def _meshes(seed: int, count: int) -> list[tuple[np.ndarray, int, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        nverts = int(rng.integers(3, 40))
        nfaces = int(rng.integers(0, 60))
        tris = np.array([rng.choice(nverts, 3, replace=False) for _ in range(nfaces)],
                        dtype=np.int32 if i % 5 == 0 else np.int64).reshape(nfaces, 3)
        smoothing = rng.integers(0, 4, size=nfaces).astype(np.uint64)
        out.append((tris, nverts, smoothing))
    return out


def test_a_batch_gives_each_mesh_exactly_its_own_edge_table() -> None:
    meshes = _meshes(1, 300)
    meshes.insert(7, (np.zeros((0, 3), dtype=np.int64), 0, np.zeros(0, dtype=np.uint64)))
    together = edge_tables(meshes)
    assert len(together) == len(meshes)
    for mesh, got in zip(meshes, together):
        alone = edge_table(*mesh)
        for a, b in zip(alone, got):
            assert a.dtype == b.dtype and a.shape == b.shape
            assert np.array_equal(a, b)


def test_face_edges_run_between_the_faces_corners_in_winding_order() -> None:
    for (tris, nverts, _), (edges, signed, _) in zip(_meshes(2, 50), edge_tables(_meshes(2, 50))):
        assert len(np.unique(edges, axis=0)) == len(edges)  # each undirected edge once
        assert (edges[:, 0] < edges[:, 1]).all() and (edges < nverts).all()
        for face, face_edges in zip(tris.tolist(), signed.tolist()):
            for corner, e in enumerate(face_edges):
                start, end = face[corner], face[(corner + 1) % 3]
                run = tuple(edges[e]) if e >= 0 else tuple(edges[-e - 1])[::-1]
                assert run == (start, end)


def test_an_edge_is_soft_where_its_faces_share_a_smoothing_group() -> None:
    meshes = _meshes(3, 40)
    for (tris, _, smoothing), (edges, _, soft) in zip(meshes, edge_tables(meshes)):
        users: dict[tuple[int, int], list[int]] = {}
        for f, face in enumerate(tris.tolist()):
            for corner in range(3):
                a, b = face[corner], face[(corner + 1) % 3]
                users.setdefault((min(a, b), max(a, b)), []).append(f)
        for e, (a, b) in enumerate(edges.tolist()):
            faces = users[(a, b)]
            common = int(np.bitwise_and.reduce(smoothing[faces]))
            assert soft[e] == (1 if len(faces) >= 2 and common != 0 else 0)
