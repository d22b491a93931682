"""The same input gives the same bytes, run after run in one process.

numpy's own SIMD loops for ``sin``, ``arctan2``... give, in some releases (numpy 1.24 on a
machine with AVX-512), results whose last bit depends on where a value sits in memory; a
rotation built and taken apart again then wrote other digits from one conversion to the next
(a Biped take's curves, seen once in CI under numpy 1.24 and not on demand since: this test
catches it when it shows). Rotations go through :mod:`sceneconv.core.trig` (the C library)
instead. CI runs this under the oldest numpy the project allows as well.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest
from support.corpus import corpus

from sceneconv.core import trig
from sceneconv.core.convert import convert_file
from sceneconv.core.manager import make_plugin_manager


@pytest.mark.parametrize("rel", ["kgca/fbx/newMan.ASE", "assimp/models/ASE/MotionCaptureROM.ase"])
def test_a_biped_take_converts_to_the_same_bytes_every_time(rel: str, tmp_path: Path) -> None:
    src = corpus(rel)
    pm = make_plugin_manager()
    seen = set()
    keep = []  # arrays of growing sizes between the runs: numpy's arrays land elsewhere
    for i in range(8):
        keep.append(np.empty(7 * i + 1))
        convert_file(src, tmp_path / "out.ma", pm)
        seen.add(hashlib.sha256((tmp_path / "out.ma").read_bytes()).hexdigest())
    assert len(seen) == 1


def test_trig_is_the_c_library_s_value_for_value() -> None:
    import math

    rng = np.random.default_rng(7)
    x = rng.uniform(-4, 4, size=(3, 1000))
    unit = np.clip(x / 4, -1, 1)
    assert trig.sin(x).tolist() == [[math.sin(v) for v in row] for row in x.tolist()]
    assert trig.cos(x).tolist() == [[math.cos(v) for v in row] for row in x.tolist()]
    assert trig.arcsin(unit).tolist() == [[math.asin(v) for v in row] for row in unit.tolist()]
    assert trig.arccos(unit).tolist() == [[math.acos(v) for v in row] for row in unit.tolist()]
    assert trig.arctan2(x, x[::-1]).tolist() == [
        [math.atan2(a, b) for a, b in zip(ra, rb)] for ra, rb in zip(x.tolist(), x[::-1].tolist())]
    assert trig.sin(0.5).shape == () and float(trig.sin(0.5)) == math.sin(0.5)
    assert trig.arctan2(-0.0, -1.0) == -math.pi  # signed zeros as the C library keeps them
