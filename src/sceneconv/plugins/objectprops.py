"""A geometry object's render flags and a mesh's comment -> the Maya mesh shape.

Facts this relies on (docs/plugins/objectprops.md; docs/format-notes.md, ASE):
* EXP writes ``*PROP_MOTIONBLUR n`` (``INode::MotBlur()``: 0 none, 1 object, 2 image),
  ``*PROP_CASTSHADOW 0|1`` and ``*PROP_RECVSHADOW 0|1`` in every ``*GEOMOBJECT``.
* Maya's mesh (geometryShape) has ``castsShadows`` (``.csh``), ``receiveShadows``
  (``.rcsh``) and ``motionBlur`` (``.mb``), all booleans defaulting to on. Only what differs
  from Maya's default is written: Max's default motion blur is none, so ``.mb no`` is the
  line most meshes get; Max's object/image kinds both mean "blurred" (Maya chooses the
  kind in its render settings, for the whole scene).
* q3map2 writes a ``*COMMENT "..."`` inside ``*MESH`` (surface flags). Maya keeps free text
  on a node in ``notes``, a dynamic string attribute the Attribute Editor shows (short name
  ``nts``, as Maya's Attribute Editor adds it); several comments are joined by new lines.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sceneconv.plugin import AseSyntaxError, Block, ConvertContext, HandlerRegistry, Scene, hookimpl

#: ASE flag -> the Maya mesh attribute (short name); Maya's default for all three is on.
FLAGS = {"PROP_CASTSHADOW": ".csh", "PROP_RECVSHADOW": ".rcsh", "PROP_MOTIONBLUR": ".mb"}


@dataclass(slots=True)
class PropsState:
    """What this plugin keeps on a geometry node (``node.state(PropsState)``)."""

    comments: list[str] = field(default_factory=list)


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    for keyword in FLAGS:
        register(f"GEOMOBJECT/{keyword}", _flag, after="hierarchy")
    register("GEOMOBJECT/MESH/COMMENT", _comment, after="hierarchy")


def _flag(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    try:
        value = block.integer()
    except AseSyntaxError as exc:
        ctx.problem(f"{exc.message}; Maya's default (on) is kept", block,
                    code="objectprops.bad-flag")
        return
    if value < 0:
        ctx.problem(f"*{block.keyword} {value} of {node.name!r} is not a flag; Maya's default"
                    " (on) is kept", block, code="objectprops.bad-flag")
        return
    if value == 0:  # any other value (motion blur 1 object, 2 image) is Maya's default: on
        node.set_shape_attr(FLAGS[block.keyword], False)


def _comment(block: Block, ctx: ConvertContext) -> None:
    text = block.text()
    if text.strip():
        ctx.node.state(PropsState).comments.append(text)


@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    # One notes attribute per shape, whatever the number of comments (a second addAttr of
    # the same name would not load).
    for node in scene.nodes:
        comments = node.state(PropsState).comments if node.kind == "GEOMOBJECT" else []
        if comments:
            node.set_shape_attr(".nts", "\n".join(comments), declare="notes")
