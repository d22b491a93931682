"""The example plugins of docs/writing-plugins.md, run as a user would run them: loaded
from their files, on real scenes, and their results read back from the .ma.

* ``sceneconv-shadows`` sets shape attributes from a handler (``node.set_shape_attr``,
  declaring them), Biped parts (whose meshes the skeleton plugin moves to ``<name>_geo``
  children) included.
* ``sceneconv-arealights`` is a third-party light plugin: Max lights as Maya area lights,
  a target light aimed with the public ``emit_aim``, as the built-in light plugin aims.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from support import maya_attrs
from support.corpus import corpus

from sceneconv.core.convert import convert_file
from sceneconv.core.manager import make_plugin_manager
from sceneconv.maya import parse_file, world_matrix

EXAMPLES = Path(__file__).resolve().parents[1] / "docs" / "examples"
SAMPLE = Path(__file__).resolve().parents[1] / "src" / "sceneconv" / "samples" / "sample_scene.ase"


def _example(name: str) -> ModuleType:
    path = next((EXAMPLES / name).glob("sceneconv_*.py"))
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_shadows_example_sets_every_mesh_shape_biped_parts_included(tmp_path: Path) -> None:
    src = corpus("assimp/models/ASE/MotionCaptureROM.ase")
    pm = make_plugin_manager(plugins=[("shadows", _example("sceneconv-shadows"))])
    report = convert_file(src, tmp_path / "out.ma", pm)
    ma = parse_file(tmp_path / "out.ma")
    text = src.read_text()
    wanted = [int(v) for v in re.findall(r"\*PROP_MOTIONBLUR\s+(\d+)", text)]
    shapes = [n for n in ma.nodes_of_type("mesh") if not n.get("io", False)]
    assert len(shapes) == len(wanted) and [n.get("mmb") for n in shapes] == wanted
    assert all("maxMotionBlur" in str(n.added_attrs) for n in shapes)
    assert any(n.parent.endswith("_geo") for n in shapes)  # the Biped parts' moved meshes
    assert "GEOMOBJECT/PROP_MOTIONBLUR" not in report.unhandled
    assert maya_attrs.unknown_attributes(ma) == []


def test_the_area_light_example_converts_and_aims_the_sample_s_lights(tmp_path: Path) -> None:
    pm = make_plugin_manager(plugins=[("arealights", _example("sceneconv-arealights"))],
                             disable=["light"])
    report = convert_file(SAMPLE, tmp_path / "out.ma", pm)
    ma = parse_file(tmp_path / "out.ma")
    lights = ma.nodes_of_type("areaLight")
    assert sorted(ma.node(n.parent).name for n in lights) == ["Omni01", "Spot01"]
    assert not ma.nodes_of_type("pointLight") and not ma.nodes_of_type("spotLight")
    # The target spot is aimed by an aimConstraint under it, fed by its target's transform.
    (constraint,) = [c for c in ma.nodes_of_type("aimConstraint")
                     if ma.node(c.parent).name == "Spot01"]
    sources = {src.split(".")[0] for src, dst, _ in ma.connections
               if dst.startswith(constraint.name + ".tg[0]")}
    assert sources == {constraint.name, "Spot01_Target"}, sources  # the target, its weight
    # The same constraint the built-in light plugin writes: the same lines.
    builtin = tmp_path / "builtin.ma"
    convert_file(SAMPLE, builtin)
    def spot_constraint(path: Path) -> list[str]:
        return [c for c in path.read_text().split("createNode ")
                if c.startswith("aimConstraint") and '-p "Spot01"' in c]

    assert spot_constraint(tmp_path / "out.ma") == spot_constraint(builtin) != []
    # Lit as Maya lights are: in the light list and the default light set.
    listed = {src.split(".")[0] for src, dst, _ in ma.connections if dst == ":lightList1.l"}
    assert {n.name for n in lights} <= listed
    spot = next(n for n in lights if ma.node(n.parent).name == "Spot01")
    omni = next(n for n in lights if ma.node(n.parent).name == "Omni01")
    assert omni.get("in") == pytest.approx(_number_after(SAMPLE, "Omni01", "LIGHT_INTENS"))
    # Max's target light looks at its target: the light's local -Z points at it in Maya too.
    light_m, target_m = world_matrix(ma, spot.parent), world_matrix(ma, "Spot01_Target")
    to_target = target_m[3, :3] - light_m[3, :3]
    down_z = -light_m[2, :3] / np.linalg.norm(light_m[2, :3])
    assert np.dot(down_z, to_target / np.linalg.norm(to_target)) > np.cos(np.radians(1.0))
    assert maya_attrs.unknown_attributes(ma) == []
    assert "LIGHTOBJECT/LIGHT_SETTINGS/LIGHT_COLOR" not in report.unhandled


def _number_after(path: Path, node: str, keyword: str) -> float:
    text = path.read_text()
    block = text[text.index(f'*NODE_NAME "{node}"'):]
    return float(re.search(rf"\*{keyword}\s+(\S+)", block).group(1))
