"""The plugin API a third-party plugin gets (``sceneconv.plugin``), tried as its author would.

Each probe plugin here is registered in-process next to the built-ins, through the same
manager the CLI builds; what it proves is what a plugin author relies on: a typed
``ctx.node`` whose absence names the plugin and the block, crashes reported with the
plugin's name and the input's ``path:line:col``, new bulk-list keywords declared through
the registry (computed ahead by the read-ahead process), and ``ctx.unhandled``.
"""

from __future__ import annotations

import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from sceneconv.core.convert import convert_file
from sceneconv.core.manager import make_plugin_manager
from sceneconv.plugin import HandlerError, PluginError, hookimpl, parse_rows

DATA = Path(__file__).parent / "data" / "api"
CUSTOM = DATA / "custom_list.ase"


def _line_of(path: Path, text: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


def _convert(plugin: object, tmp_path: Path, **options: object):
    pm = make_plugin_manager(plugins=[("probe", plugin)])
    return convert_file(CUSTOM, tmp_path / "out.ma", pm, options=dict(options))


def test_ctx_node_outside_an_object_names_the_plugin_the_keyword_path_and_the_line(
        tmp_path: Path) -> None:
    @hookimpl
    def sceneconv_register_handlers(register):  # type: ignore[no-untyped-def]
        register("SCENE", lambda block, ctx: ctx.node)  # *SCENE is no object

    with pytest.raises(HandlerError) as err:
        _convert(SimpleNamespace(sceneconv_register_handlers=sceneconv_register_handlers),
                 tmp_path)
    line = _line_of(CUSTOM, "*SCENE {")
    message = str(err.value)
    assert message.startswith(f"{CUSTOM}:{line}:1: plugin 'probe', handling *SCENE:")
    assert "ctx.node" in message
    assert not (tmp_path / "out.ma").exists()


def test_a_crashing_handler_is_reported_with_its_plugin_and_the_block_it_was_reading(
        tmp_path: Path) -> None:
    @hookimpl
    def sceneconv_register_handlers(register):  # type: ignore[no-untyped-def]
        # The documented mistake: get_numbers without its arguments.
        register("GEOMOBJECT/MESH/MESH_TAGS", lambda block, ctx: block.get_numbers())

    with pytest.raises(HandlerError) as err:
        _convert(SimpleNamespace(sceneconv_register_handlers=sceneconv_register_handlers),
                 tmp_path)
    line = _line_of(CUSTOM, "*MESH_TAGS {")
    assert str(err.value).startswith(
        f"{CUSTOM}:{line}:3: plugin 'probe', handling *GEOMOBJECT/MESH/MESH_TAGS: TypeError:")
    assert (err.value.plugin, err.value.keyword_path, err.value.line) == (
        "probe", "GEOMOBJECT/MESH/MESH_TAGS", line)


def test_a_crashing_hook_names_its_plugin(tmp_path: Path) -> None:
    @hookimpl
    def sceneconv_emit(scene, writer, ctx):  # type: ignore[no-untyped-def]
        return {}["missing"]

    with pytest.raises(PluginError) as err:
        _convert(SimpleNamespace(sceneconv_emit=sceneconv_emit), tmp_path)
    assert "plugin 'probe' failed in sceneconv_emit: KeyError" in str(err.value)
    assert err.value.plugin == "probe"
    assert not (tmp_path / "out.ma").exists()


class WeightsPlugin:
    """Declares a list keyword the core has never heard of and reads it with ctx.parse."""

    def __init__(self) -> None:
        self.seen: list[tuple[np.ndarray, int, bool]] = []

    @staticmethod
    def weights(block, keyword, width, problem):  # type: ignore[no-untyped-def]
        """A parse of its own: the rows, and the process that parsed them."""
        return parse_rows(block, keyword, width, problem), os.getpid()

    @hookimpl
    def sceneconv_register_handlers(self, register):  # type: ignore[no-untyped-def]
        register.bulk_list("MESH_WEIGHTLIST")
        register("GEOMOBJECT/MESH/MESH_WEIGHTLIST", self.read)
        register("GEOMOBJECT/MESH/MESH_TAGS", self.tags, consumes=("MESH_TAG", "MESH_TAG_NOTE"))

    def read(self, block, ctx):  # type: ignore[no-untyped-def]
        table, pid = ctx.parse(block, self.weights, "MESH_WEIGHT", 4)
        self.seen.append((table, pid, block.raw is not None and not block.children))
        ctx.node.extras["weights.table"] = table

    def tags(self, block, ctx):  # type: ignore[no-untyped-def]
        for child in block.iter("MESH_TAG_NOTE"):
            ctx.unhandled(child)


WEIGHTS = [[0, 0.25, 0.5, 0.25], [1, 1.0, 0.0, 0.0], [2, 0.0, 0.0, 1.0]]


def test_a_plugin_declares_a_new_bulk_list_and_reads_it_with_ctx_parse(tmp_path: Path) -> None:
    plugin = WeightsPlugin()
    report = _convert(plugin, tmp_path)
    (table, pid, kept_raw), = plugin.seen
    assert kept_raw  # the reader kept the body as one string, no child blocks
    assert table.tolist() == WEIGHTS and pid == os.getpid()
    unhandled = {u.path: u.count for u in report.unhandled.values()}
    assert "GEOMOBJECT/MESH/MESH_WEIGHTLIST" not in unhandled
    assert not any(p.startswith("GEOMOBJECT/MESH/MESH_WEIGHTLIST/") for p in unhandled)
    # ctx.unhandled: the consumed note is reported under its full path, the tag is not
    assert unhandled.get("GEOMOBJECT/MESH/MESH_TAGS/MESH_TAG_NOTE") == 1
    assert "GEOMOBJECT/MESH/MESH_TAGS/MESH_TAG" not in unhandled


def test_a_disabled_plugins_list_is_read_as_blocks_and_reported_unhandled(tmp_path: Path) -> None:
    """Without the plugin that declared it, a list is ordinary blocks: nothing is hidden."""
    report = convert_file(CUSTOM, tmp_path / "out.ma", make_plugin_manager())
    unhandled = {u.path: u.count for u in report.unhandled_roots()}
    assert unhandled["GEOMOBJECT/MESH/MESH_WEIGHTLIST"] == 1
    assert report.unhandled["GEOMOBJECT/MESH/MESH_WEIGHTLIST/MESH_WEIGHT"].count == 3


def test_the_cli_names_the_crashing_p_plugin_and_the_input_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture) -> None:
    from sceneconv.cli import main

    monkeypatch.syspath_prepend(str(Path(__file__).parent / "data" / "plugins"))
    sample = Path(__file__).resolve().parents[1] / "src" / "sceneconv" / "samples" / "sample_scene.ase"
    out = tmp_path / "out.ma"
    code = main(["convert", str(sample), "-o", str(out), "-p", "sceneconv_test_get_numbers"])
    err = capsys.readouterr().err
    line = _line_of(sample, "*PROP_MOTIONBLUR")
    assert code == 3 and not out.exists()
    assert (f"{sample}:{line}:2: plugin 'sceneconv_test_get_numbers', handling"
            " *GEOMOBJECT/PROP_MOTIONBLUR: TypeError: Block.get_numbers() missing 2 required"
            " positional arguments") in " ".join(err.split())


def test_a_done_handler_runs_once_its_object_is_complete(tmp_path: Path) -> None:
    seen: list[str] = []

    @hookimpl
    def sceneconv_register_handlers(register):  # type: ignore[no-untyped-def]
        register("GEOMOBJECT", lambda block, ctx: seen.append(f"done {ctx.node.name}"),
                 done=True)
        register("GEOMOBJECT/MESH/MESH_TAGS", lambda block, ctx: seen.append("tags"),
                 consumes=("MESH_TAG", "MESH_TAG_NOTE"))

    report = _convert(SimpleNamespace(sceneconv_register_handlers=sceneconv_register_handlers),
                      tmp_path)
    assert seen == ["tags", "done Tri"]  # after every block inside the object
    assert "GEOMOBJECT" not in report.unhandled  # the hierarchy plugin still handles it


def _registry_of(*claims: tuple[str, dict]):  # type: ignore[no-untyped-def]
    from sceneconv.core.dispatch import HandlerRegistry

    registry = HandlerRegistry()
    for plugin, kwargs in claims:
        registry.current_plugin = plugin
        registry("GEOMOBJECT/MESH", lambda block, ctx: None, **kwargs)
    return registry


def test_handlers_of_one_path_run_after_and_before_the_plugins_they_name() -> None:
    registry = _registry_of(("uv", {"after": "geometry"}), ("normals", {"after": ("geometry", "uv")}),
                            ("early", {"before": "uv"}), ("geometry", {}),
                            ("late", {"after": "not-loaded"}))
    assert [h.plugin for h in registry.lookup("GEOMOBJECT/MESH")] == [
        "early", "geometry", "uv", "normals", "late"]
    # without names: registration order
    plain = _registry_of(("b", {}), ("a", {}))
    assert [h.plugin for h in plain.lookup("GEOMOBJECT/MESH")] == ["b", "a"]


def test_two_plugins_waiting_for_each_other_is_an_error_naming_both() -> None:
    registry = _registry_of(("a", {"after": "b"}), ("b", {"after": "a"}))
    with pytest.raises(ValueError, match=r"\['a', 'b'\]"):
        registry.lookup("GEOMOBJECT/MESH")


def test_the_built_in_handlers_of_a_mesh_run_in_their_declared_order() -> None:
    """The hierarchy plugin makes the node, geometry the mesh; UVs, colours and normals
    read it: by name, not by numbers."""
    from sceneconv.core.manager import make_plugin_manager

    registry = make_plugin_manager().handler_registry()
    order = [h.plugin for h in registry.lookup("GEOMOBJECT/MESH")]
    assert order.index("geometry") < order.index("uv") < order.index("color") < order.index(
        "normals")
    registry.lookup("GEOMOBJECT")
    done = [h.plugin for h in registry._done_of("GEOMOBJECT")]
    assert done.index("skeleton") < done.index("geometry") < done.index("mesh_animation")
    assert [h.plugin for h in registry.lookup("LIGHTOBJECT")][0] == "hierarchy"


def test_node_state_is_one_typed_object_per_plugin_class_and_node():
    from dataclasses import dataclass, field

    from sceneconv.plugin import Node, Snapshots

    @dataclass
    class Mine:
        count: int = 0
        snapshots: Snapshots[float] = field(default_factory=Snapshots)

    @dataclass
    class Theirs:
        count: int = 0

    a, b = Node("a", "LIGHTOBJECT", 1), Node("b", "LIGHTOBJECT", 2)
    a.state(Mine).count += 2
    assert a.state(Mine).count == 2 and a.state(Mine) is a.state(Mine)
    assert a.state(Theirs).count == 0 and b.state(Mine).count == 0
    assert a.state(Mine).snapshots.static is None and a.extras == {}


def test_scene_state_is_one_typed_object_per_plugin_class_and_scene():
    from dataclasses import dataclass, field

    from sceneconv.plugin import Scene

    @dataclass
    class Mine:
        seen: list[str] = field(default_factory=list)

    one, two = Scene(), Scene()
    one.state(Mine).seen.append("x")
    assert one.state(Mine) is one.state(Mine) and one.state(Mine).seen == ["x"]
    assert two.state(Mine).seen == [] and one.extras == {}


def test_move_mesh_states_moves_only_the_kinds_that_follow_the_mesh():
    from dataclasses import dataclass
    from typing import ClassVar

    from sceneconv.plugin import Node

    @dataclass
    class OfTheMesh:
        follows_mesh: ClassVar[bool] = True
        faces: int = 0

    @dataclass
    class OfTheNode:
        label: str = ""

    joint, child = Node("j", "GEOMOBJECT", 1), Node("j.Mesh", "GEOMOBJECT", 1)
    joint.state(OfTheMesh).faces = 12
    joint.state(OfTheNode).label = "bone"
    assert joint.move_mesh_states(child) == [OfTheMesh]
    assert child.state(OfTheMesh).faces == 12 and joint.state(OfTheMesh).faces == 0
    assert joint.state(OfTheNode).label == "bone" and child.state(OfTheNode).label == ""
