"""The keywords of real files that Maya can hold are converted (docs/plugins/objectprops.md,
environment.md, light-camera.md, materials-uv.md); those it cannot are reported
unconvertible with a documented code, and nothing is left unhandled on the corpus."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from support.corpus import CORPUS, convert, corpus, corpus_files
from support.maya_attrs import unknown_attributes

FIXTURE = Path(__file__).parent / "data" / "keywords" / "material_keywords.ase"
DOC = Path(__file__).resolve().parents[1] / "docs" / "problems.md"


def _lines(tmp_path: Path, src: Path) -> tuple[str, object]:
    ma, report = convert(src, tmp_path)
    assert unknown_attributes(ma) == []
    return (tmp_path / (src.stem + ".ma")).read_text(), report


def _block(text: str, name: str) -> str:
    """The createNode block of node ``name`` (up to the next createNode)."""
    m = re.search(rf'createNode \S+ -n "{name}"[^\n]*\n((?:\t[^\n]*\n)*)', text)
    assert m, name
    return m.group(1)


def test_fixture_non_default_values_follow_the_documented_conversions(tmp_path):
    text, report = _lines(tmp_path, FIXTURE)
    assert report.unhandled == {}
    mesh = _block(text, "Box01Shape")
    assert 'setAttr ".csh" no;' in mesh and 'setAttr ".rcsh" no;' in mesh
    assert '".mb"' not in mesh  # PROP_MOTIONBLUR 1 is Maya's default
    assert '-sn "nts" -ln "notes" -dt "string"' in mesh
    assert 'setAttr ".nts" -type "string" "first note\\nsecond note";' in mesh
    assert 'setAttr ".col" -type "float3" 0.2 0.3 0.4;' in _block(text, "Camera01Shape")
    amb = _block(text, "sceneAmbientLightShape")
    assert 'setAttr ".cl" -type "float3" 0.1 0.2 0.3;' in amb and 'setAttr ".as" 0;' in amb
    spot = _block(text, "Spot01Shape")
    assert 'setAttr ".dr" 1024;' in spot and 'setAttr ".db" 0.5;' in spot  # absolute bias
    assert 'setAttr ".col" 20;' in spot  # LIGHT_TDIST -> centerOfIllumination
    diffuse = _block(text, "Keys_diffuseFile")
    assert 'setAttr ".ft" 2;' in diffuse  # SAT -> Box
    assert 'setAttr ".f" 2.5;' in diffuse and 'setAttr ".fo" 0.25;' in diffuse
    assert 'setAttr ".ft" 0;' in _block(text, "Keys_glossFile")  # None -> Off
    assert 'setAttr ".ft" 1;' in _block(text, "Keys_reflectFile")  # Pyramidal -> Mipmap
    assert 'connectAttr "Keys_glossFile.oa" "Keys.ec";' in text
    assert 'connectAttr "Keys_reflectFile.oc" "Keys.rc";' in text
    assert 'setAttr ".rfl" 0.3;' in _block(text, "Keys")
    # the glossiness line at half amount: ec = 0.5 * (ec(g) line) + 0.5 * ec(SHINE 0.25)
    gloss = _block(text, "Keys_glossFile")
    gain = float(re.search(r'"\.ag" (\S+);', gloss).group(1))
    offset = float(re.search(r'"\.ao" (\S+);', gloss).group(1))
    ec0, ec1, base = (2 / 3) ** 0.5, (2 / 1026) ** 0.5, (2 / (2 ** 2.5 + 2)) ** 0.5
    assert gain == pytest.approx(0.5 * (ec1 - ec0), abs=1e-9)
    assert offset == pytest.approx(0.5 * ec0 + 0.5 * base, abs=1e-9)
    assert {u.code for u in report.unconvertible.values()} == {
        "material.uv-noise", "material.transparency-falloff", "material.transparency-type",
        "material.soften", "environment.camera-range", "light.map-range",
        "light.global-shadow-settings", "light.overshoot"}


def _documented_unconvertible() -> set[str]:
    text = DOC.read_text().split("## Unconvertible", 1)[1]
    return set(re.findall(r"^\| `([a-z]+\.[a-z0-9-]+)` \|", text, re.M))


@pytest.mark.skipif(not CORPUS.is_dir(), reason=f"ASE corpus not found at {CORPUS}"
                    " (expected ../shared/corpus next to the project)")
def test_corpus_leaves_nothing_unhandled_and_every_loss_is_explained(tmp_path):
    documented = _documented_unconvertible()
    for src in corpus_files():
        if src.suffix.lower() != ".ase":
            continue
        ma, report = convert(src, tmp_path)
        assert report.unhandled == {}, (src, sorted(report.unhandled))
        for u in report.unconvertible.values():
            assert u.code in documented and u.reason, (src, u)
        assert unknown_attributes(ma) == [], src


@pytest.mark.parametrize("rel, node, line", [
    ("assimp/models/ASE/anim2.ASE", "FDirect01Shape", 'setAttr ".col" 240;'),
    ("gtkradiant/wedge_45.ase", None, 'setAttr ".nts" -type "string" "SURFACETYPE\\tMST_PLANAR'),
    ("assimp/models/ASE/RotatingCube.ASE", None, 'setAttr ".mb" no;'),
    ("kgca/object/tree.ASE", None, 'setAttr ".ft" 1;'),
    ("gfootball/stadiums/goals.ase", "sceneAmbientLightShape", 'setAttr ".as" 0;'),
    ("gfootball/stadiums/test/pitch.ase", None, '_glossFile.oa'),
])
def test_corpus_files_carry_their_keywords(tmp_path, rel, node, line):
    text, report = _lines(tmp_path, corpus(rel))
    assert line in (_block(text, node) if node else text)


def test_corpus_ambient_colour_is_the_files(tmp_path):
    src = corpus("kgca/object/Turret.ASE")
    rgb = next(l.split()[1:4] for l in src.read_text(errors="replace").splitlines()
               if "*SCENE_AMBIENT_STATIC" in l)
    text, _ = _lines(tmp_path, src)
    got = re.search(r'setAttr "\.cl" -type "float3" (\S+) (\S+) (\S+);',
                    _block(text, "sceneAmbientLightShape")).groups()
    assert [float(v) for v in got] == pytest.approx([float(v) for v in rgb])
