"""The same input gives the same bytes, run after run in one process, and on every numpy and
Python the project allows (the second half of this file).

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


# -- no BLAS, no LAPACK, no SIMD transcendentals in the conversion ---------------------------
# The same .ma bytes under numpy 1.24 and 2.x (and Python 3.10 to 3.13) need every number
# of a conversion computed by correctly rounded elementwise arithmetic in a fixed order:
# numpy's linalg (LAPACK) and its matrix products (BLAS: `@`, dot, matmul, einsum) come from
# the OpenBLAS of each wheel, whose kernels differ between releases in the last bit, and its
# own loops for sin, exp, cbrt... are not the C library's. sceneconv.core.smallmat and
# sceneconv.core.trig do that work instead (docs/hooks.md, smallmat).

import ast  # noqa: E402
import os  # noqa: E402

import sceneconv  # noqa: E402

SRC = Path(sceneconv.__file__).resolve().parent
#: What writes .ma bytes: the core and the plugins (and the plugin API). The preview, the
#: checker and the report draw or check, and may use numpy's linear algebra.
CONVERSION = sorted([*(SRC / "core").rglob("*.py"), *(SRC / "plugins").rglob("*.py"),
                     SRC / "plugin.py"])
#: Calls that go to BLAS (on float matrices) whatever they are called on.
BLAS_CALLS = {"dot", "vdot", "inner", "matmul", "einsum", "tensordot", "multi_dot"}
#: numpy ufuncs whose loops are numpy's own (SIMD, SVML on AVX-512), not correctly rounded.
NUMPY_OWN = {"sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh",
             "tanh", "arcsinh", "arccosh", "arctanh", "exp", "exp2", "expm1", "log", "log2",
             "log10", "log1p", "cbrt", "power", "float_power", "hypot"}


def blas_lapack_uses(paths: list[Path]) -> list[str]:
    """Every `@`, ``np.linalg``, BLAS-backed call and numpy-own transcendental in ``paths``
    (``smallmat.dot`` is smallmat's own), as ``file:line: what``."""
    found: list[tuple[str, int, str]] = []
    for path in paths:
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        shown = path.relative_to(SRC.parent) if SRC.parent in path.parents else path
        for node in ast.walk(tree):
            what = None
            if isinstance(node, (ast.BinOp, ast.AugAssign)) and isinstance(node.op, ast.MatMult):
                what = "@ (BLAS)"
            elif isinstance(node, ast.Attribute):
                base = node.value.id if isinstance(node.value, ast.Name) else None
                if node.attr == "linalg":
                    what = "numpy.linalg (LAPACK)"
                elif node.attr in BLAS_CALLS and base != "smallmat":
                    what = f".{node.attr} (BLAS)"
                elif node.attr in NUMPY_OWN and base in ("np", "numpy"):
                    what = f"np.{node.attr} (numpy's own loop: use sceneconv.core.trig)"
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("numpy"):
                if node.module == "numpy.linalg" or any(a.name == "linalg" for a in node.names):
                    what = "numpy.linalg (LAPACK)"
            elif isinstance(node, ast.Import) and any(a.name == "numpy.linalg" for a in node.names):
                what = "numpy.linalg (LAPACK)"
            if what:
                found.append((str(shown), node.lineno, what))
    return [f"{file}:{line}: {what}" for file, line, what in sorted(found)]


def test_conversion_code_uses_no_blas_lapack_or_numpy_transcendentals() -> None:
    assert CONVERSION and blas_lapack_uses(CONVERSION) == []


def test_the_scan_finds_what_it_forbids(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("import numpy as np\nfrom numpy import linalg\n"
                   "a = m @ n\nm @= n\nb = np.linalg.inv(m)\nc = m.dot(n)\n"
                   "d = np.einsum('ij,jk', m, n)\ne = np.sin(x)\nf = smallmat.dot(a, b)\n")
    found = [line.split(": ", 1)[1] for line in blas_lapack_uses([bad])]
    assert found == ["numpy.linalg (LAPACK)", "@ (BLAS)", "@ (BLAS)", "numpy.linalg (LAPACK)",
                     ".dot (BLAS)", ".einsum (BLAS)",
                     "np.sin (numpy's own loop: use sceneconv.core.trig)"]


DATA = Path(__file__).parent / "data"
SAMPLE = SRC / "samples" / "sample_scene.ase"


def test_converting_every_test_input_calls_no_numpy_linear_algebra(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The scan reads the source; this runs it: np.linalg's functions and the BLAS calls
    that can be replaced raise while every input of tests/data converts (`@` itself cannot
    be patched: the scan covers it)."""
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the conversion called numpy's BLAS/LAPACK")

    for name in dir(np.linalg):
        if not name.startswith("_") and callable(getattr(np.linalg, name)) \
                and not isinstance(getattr(np.linalg, name), type):
            monkeypatch.setattr(np.linalg, name, refuse)
    for name in ("dot", "vdot", "inner", "matmul", "einsum", "tensordot"):
        monkeypatch.setattr(np, name, refuse)
    pm = make_plugin_manager()
    converted = 0
    for src in [SAMPLE, *sorted(DATA.rglob("*.ase"))]:
        try:
            convert_file(src, tmp_path / "out.ma", pm)
        except AssertionError:
            raise
        except Exception:  # noqa: BLE001 - the invalid inputs fail as they should
            continue
        converted += 1
    assert converted > 20


# -- golden hashes ---------------------------------------------------------------------------
#: Inputs whose output numpy's BLAS/LAPACK once changed between numpy releases, and those
#: whose digits moved when smallmat replaced it: their sha256 with all plugins, in
#: tests/data/same_bytes.sha256. CI runs this on the newest and on the oldest dependencies
#: (Python 3.10, numpy 1.24): one list for both is the cross-version proof. After an
#: intended change of these outputs, regenerate (and look at the change with
#: benchmarks/numdiff.py)::
#:
#:     SCENECONV_UPDATE_GOLDENS=1 python -m pytest tests/test_same_bytes.py
HASHES = DATA / "same_bytes.sha256"
HASHED = ["samples/sample_scene.ase", "tests/data/lights_cameras/lights.ase",
          "tests/data/normals/object_offset.ase", "tests/data/normals/biped_offset.ase",
          "tests/data/animation/stretch.ase", "tests/data/materials/face_materials.ase",
          "corpus/assimp/models/ASE/MotionCaptureROM.ase", "corpus/kgca/fbx/newMan.ASE",
          "corpus/gfootball/stadiums/goals.ase", "corpus/assimp/models/ASE/TargetCameraAnim.ase",
          "corpus/kgca/object/Turret.ASE"]
UPDATE = os.environ.get("SCENECONV_UPDATE_GOLDENS") == "1"


def _input(label: str) -> Path:
    top, _, rest = label.partition("/")
    if top == "corpus":
        return corpus(rest)
    return SAMPLE if top == "samples" else Path(__file__).parents[1] / label


def _hashes() -> dict[str, str]:
    if not HASHES.exists():
        return {}
    rows = [line.split("  ", 1) for line in HASHES.read_text(encoding="utf-8").splitlines()
            if line and not line.startswith("#")]
    return {label: digest for digest, label in rows}


@pytest.mark.parametrize("label", HASHED)
def test_output_bytes_match_their_golden_hash(label: str, tmp_path: Path) -> None:
    src = _input(label)
    out = tmp_path / (Path(label).stem + ".ma")  # the header's //Name line: the same name
    convert_file(src, out, make_plugin_manager())
    digest = hashlib.sha256(out.read_bytes()).hexdigest()
    if UPDATE:
        known = _hashes()
        known[label] = digest
        HASHES.write_text("# sha256 of the .ma of each input, all plugins"
                          " (tests/test_same_bytes.py)\n"
                          + "".join(f"{known[k]}  {k}\n" for k in sorted(known)),
                          encoding="utf-8")
        pytest.skip(f"hash of {label} regenerated")
    assert _hashes().get(label) == digest, (
        f"{label} converts to other bytes than its golden hash. Same code, other numpy or"
        " Python: some number went through BLAS, LAPACK or a numpy transcendental. Intended:"
        " SCENECONV_UPDATE_GOLDENS=1 and review the change (benchmarks/numdiff.py).")
