"""Tests of the Assimp reference (tests/support/assimp_ref.py) against the ASE text itself."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from support.assimp_ref import (
    Z_UP_TO_Y_UP,
    assimp_all_triangles,
    assimp_meshes,
    assimp_world_triangles,
    require_assimp,
)

PROJECT_ROOT = Path(__file__).resolve().parents[1]
ASE_DIR = PROJECT_ROOT.parent / "shared" / "corpus" / "ase"
THREE_CUBES = ASE_DIR / "assimp" / "models" / "ASE" / "ThreeCubesGreen.ASE"
TURRET = ASE_DIR / "kgca" / "object" / "Turret.ASE"


@pytest.fixture(autouse=True)
def _assimp():
    require_assimp()


def _need(path: Path) -> Path:
    if not path.is_file():
        pytest.skip(f"ASE corpus file not found: {path} (../shared/corpus from the project root)")
    return path


def _ase_geom(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """node name -> (MESH_VERTEX world positions (V,3), MESH_FACE A B C (F,3)), by regex."""
    text = path.read_text(encoding="latin-1")
    out = {}
    for blk in re.split(r"\n\*GEOMOBJECT\s*\{", text)[1:]:
        name = re.search(r'\*NODE_NAME\s+"([^"]*)"', blk).group(1)
        verts = re.findall(r"\*MESH_VERTEX\s+(\d+)\s+(\S+)\s+(\S+)\s+(\S+)", blk)
        v = np.array([[float(x), float(y), float(z)] for _, x, y, z in sorted(verts, key=lambda r: int(r[0]))])
        f = np.array(
            [[int(a), int(b), int(c)] for a, b, c in re.findall(r"\*MESH_FACE\s+\d+:\s+A:\s+(\d+)\s+B:\s+(\d+)\s+C:\s+(\d+)", blk)]
        )
        out[name] = (v, f)
    return out


def test_three_cubes_triangles_are_ase_world_vertices():
    path = _need(THREE_CUBES)
    tris = assimp_all_triangles(path)
    assert tris.shape == (3 * 12, 3, 3)
    ase = _ase_geom(path)
    assert len(ase) == 3
    all_verts = np.concatenate([v for v, _ in ase.values()])
    # every Assimp corner is one of the ASE MESH_VERTEX world positions (assjson keeps ~6 digits)
    for corner in tris.reshape(-1, 3):
        assert np.abs(all_verts - corner).max(axis=1).min() < 1e-3

    per_node = assimp_world_triangles(path)
    assert sorted(per_node) == ["Quader01", "Quader02", "Quader03"]
    for name, (v, f) in ase.items():
        got = per_node[name]
        assert got.shape == (12, 3, 3)
        # same faces, same order, same corner order (winding) as the ASE MESH_FACE list
        np.testing.assert_allclose(got, v[f], atol=1e-3)


def test_three_cubes_yup_space_is_the_root_conversion():
    path = _need(THREE_CUBES)
    zup = assimp_all_triangles(path, space="max").reshape(-1, 3)
    yup = assimp_all_triangles(path, space="yup").reshape(-1, 3)
    np.testing.assert_allclose(yup, zup @ Z_UP_TO_Y_UP[:3, :3].T, atol=1e-9)
    np.testing.assert_allclose(yup[:, 1], zup[:, 2], atol=1e-9)  # (x, y, z) -> (x, z, -y)


def test_turret_hierarchy_and_material_split():
    path = _need(TURRET)
    ase = _ase_geom(path)
    per_node = assimp_world_triangles(path)
    assert set(per_node) == set(ase)
    recs = [r for r in assimp_meshes(path) if r.node_name == "Pivot01"]
    assert len(recs) > 1  # split by sub-material
    assert recs[0].node_path[-2:] == ("Dummy02", "Pivot01")
    for name, (v, f) in ase.items():
        got = per_node[name]
        assert got.shape == (len(f), 3, 3)
        # material split reorders faces: compare as sets of corner-ordered triangles
        ref = v[f]
        for tri in got:
            d = np.abs(ref - tri).reshape(len(ref), -1).max(axis=1)
            assert d.min() < 1e-3, name
