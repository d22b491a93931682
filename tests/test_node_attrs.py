"""Attributes a plugin sets from a handler onto a node's transform or shape
(``node.set_attr`` / ``node.set_shape_attr``), written by the core onto whichever node the
conversion wrote: tried as a third-party plugin author would, on real files.

The probe carries ``*PROP_CASTSHADOW`` / ``*PROP_RECVSHADOW`` / ``*PROP_MOTIONBLUR`` to the
mesh shape (Maya's ``castsShadows``, ``receiveShadows``, ``motionBlur``) and the scene's
``*SCENE_BACKGROUND_STATIC`` to every camera shape (``backgroundColor``): one handler each,
no hook ordering, Biped parts (whose mesh the skeleton plugin moves to a child) included.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from support import maya_attrs
from support.corpus import corpus

from sceneconv.core.convert import convert_file
from sceneconv.core.manager import make_plugin_manager
from sceneconv.maya import parse_file
from sceneconv.plugin import hookimpl

PROPS = {"PROP_CASTSHADOW": ".csh", "PROP_RECVSHADOW": ".rcsh", "PROP_MOTIONBLUR": ".mb"}


class ShadowsPlugin:
    """The whole of a third-party feature: handlers and nothing else."""

    def __init__(self) -> None:
        self.background: list[float] | None = None

    @hookimpl
    def sceneconv_register_handlers(self, register):  # type: ignore[no-untyped-def]
        for keyword in PROPS:
            register(f"GEOMOBJECT/{keyword}", self.prop)
        register("SCENE/SCENE_BACKGROUND_STATIC", self.scene_background)
        register("CAMERAOBJECT", self.camera, after="hierarchy")

    def prop(self, block, ctx):  # type: ignore[no-untyped-def]
        ctx.node.set_shape_attr(PROPS[block.keyword], bool(block.integer()))

    def scene_background(self, block, ctx):  # type: ignore[no-untyped-def]
        self.background = block.numbers(3)

    def camera(self, block, ctx):  # type: ignore[no-untyped-def]
        if self.background is not None:  # (*SCENE comes before the objects)
            ctx.node.set_shape_attr(".col", *self.background, type="float3")


def _convert(src: Path, tmp_path: Path, *disabled: str):  # type: ignore[no-untyped-def]
    # The built-in objectprops and environment plugins write the same attributes: off, so
    # that what is checked is the probe's own writes through the API.
    pm = make_plugin_manager(plugins=[("shadows", ShadowsPlugin())],
                             disable=["objectprops", "environment", *disabled])
    out = tmp_path / "out.ma"
    report = convert_file(src, out, pm)
    return report, parse_file(out)


def _props_in(src: Path) -> dict[str, list[int]]:
    text = src.read_text(errors="replace")
    return {kw: [int(v) for v in re.findall(rf"\*{kw}\s+(-?\d+)", text)] for kw in PROPS}


@pytest.mark.parametrize("rel", ["assimp/models/ASE/anim2.ASE",
                                 "assimp/models/ASE/MotionCaptureROM.ase"])
def test_shape_attributes_from_a_handler_reach_every_mesh_shape(rel: str, tmp_path: Path) -> None:
    src = corpus(rel)
    report, ma = _convert(src, tmp_path)
    shapes = [n for n in ma.nodes_of_type("mesh") if not n.get("io", False)]
    props = _props_in(src)
    assert len(shapes) == len(props["PROP_MOTIONBLUR"]) > 0
    for kw, attr in PROPS.items():
        # each shape set once, to its object's value (file order = the shapes' order)
        assert [n.get(attr[1:]) for n in shapes] == [bool(v) for v in props[kw]], kw
        assert all(len(n.set_lines(attr[1:])) == 1 for n in shapes)
    assert maya_attrs.unknown_attributes(ma) == []
    assert not [p for p in report.problems if p.code == "output.no-such-node"]
    for kw in PROPS:
        assert f"GEOMOBJECT/{kw}" not in report.unhandled


def test_a_biped_part_s_shape_attributes_follow_its_mesh_to_the_child(tmp_path: Path) -> None:
    """MotionCaptureROM's Biped parts are joints: their meshes live on ``<name>_geo``
    children, and so do the values set on the part's node."""
    _, ma = _convert(corpus("assimp/models/ASE/MotionCaptureROM.ase"), tmp_path)
    moved = [n for n in ma.nodes_of_type("mesh")
             if n.parent and ma.node(n.parent).type == "transform"
             and n.parent.endswith("_geo") and n.get("mb") is not None]
    assert moved, "no Biped part's mesh shape carries the attributes"


def test_the_scene_background_reaches_every_camera_shape(tmp_path: Path) -> None:
    src = corpus("assimp/models/ASE/TargetCameraAnim.ase")
    wanted = [float(v) for v in re.search(r"\*SCENE_BACKGROUND_STATIC\s+(\S+)\s+(\S+)\s+(\S+)",
                                          src.read_text()).groups()]
    _, ma = _convert(src, tmp_path)
    cameras = ma.nodes_of_type("camera")
    assert cameras and all(list(c.get("col")) == pytest.approx(wanted) for c in cameras)
    assert maya_attrs.unknown_attributes(ma) == []


def test_an_attribute_for_a_shape_no_plugin_wrote_is_reported_not_dropped(tmp_path: Path) -> None:
    report, ma = _convert(corpus("assimp/models/ASE/anim2.ASE"), tmp_path, "geometry")
    assert not ma.nodes_of_type("mesh")
    missing = [p for p in report.problems if p.code == "output.no-such-node"]
    assert missing and all("not written" in p.message for p in missing)
    assert {p.message.split(":")[0] for p in missing} == {"Box01", "Box02"}


def test_a_transform_attribute_set_in_a_handler_lands_on_the_transform(tmp_path: Path) -> None:
    @hookimpl
    def sceneconv_register_handlers(register):  # type: ignore[no-untyped-def]
        register("GEOMOBJECT/PROP_MOTIONBLUR",
                 lambda block, ctx: ctx.node.set_attr(".v", block.line != 143))

    from types import SimpleNamespace

    pm = make_plugin_manager(plugins=[("notes", SimpleNamespace(
        sceneconv_register_handlers=sceneconv_register_handlers))])
    convert_file(corpus("assimp/models/ASE/anim2.ASE"), tmp_path / "out.ma", pm)
    ma = parse_file(tmp_path / "out.ma")
    assert ma.node("Box01").get("v") is False  # its PROP_MOTIONBLUR is on line 143
    assert ma.node("Box02").get("v", True) is True
    assert maya_attrs.unknown_attributes(ma) == []


def test_the_scene_info_holds_the_file_s_background_and_ambient_colours() -> None:
    """docs/hooks.md promises them; the environment plugin claims and writes them (the
    scene plugin only reads them)."""
    from sceneconv.core.convert import read_scene

    src = corpus("assimp/models/ASE/anim2.ASE")
    text = src.read_text()

    def rgb(keyword: str) -> tuple[float, ...]:
        found = re.search(rf"\*{keyword}\s+(\S+)\s+(\S+)\s+(\S+)", text)
        assert found, keyword
        return tuple(float(v) for v in found.groups())

    ctx = read_scene(src)
    assert ctx.scene.info.background == rgb("SCENE_BACKGROUND_STATIC")
    assert ctx.scene.info.ambient == rgb("SCENE_AMBIENT_STATIC")
    assert "SCENE/SCENE_BACKGROUND_STATIC" not in ctx.report.unhandled
