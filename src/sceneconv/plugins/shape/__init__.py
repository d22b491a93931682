"""``*SHAPEOBJECT`` (splines) -> one Maya ``nurbsCurve`` shape per ``*SHAPE_LINE``.

Facts this relies on (docs/format-notes.md ASE §5, MA "nurbsCurve"):
* A line's points (``*SHAPE_VERTEX_KNOT k x y z`` real knots, ``*SHAPE_VERTEX_INTERP k x y z``
  points Max interpolated between them) are in **world** space, already interpolated: a
  degree-1 curve through all of them, in order, is what Max's viewport draws. Maya wants
  the node's local space: ``p @ NODE_TM^-1``, then the node's axis frame, as for meshes.
* ``*SHAPE_CLOSED`` closes the line. Maya's ``nurbsCurve`` data for a periodic curve
  (form 2) repeats the first ``degree`` CVs at the end.
* Maya's knot list has ``spans + 2*degree - 1`` entries (the first and last knot of the
  textbook vector are left out).

The object itself (its transform, hierarchy, ``*TM_ANIMATION``) is the hierarchy and
animation plugins' work, as for any object: this plugin only adds the curve shapes.
``--curves cubic`` writes a degree-3 curve through the knots instead (:mod:`.nurbs`).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field

import numpy as np

from sceneconv.plugin import (AseSyntaxError, Block, ConvertContext, HandlerRegistry, MaWriter,
                              Position, Scene, by_index, declared_count, finite_or_zero,
                              hookimpl, mel, smallmat)

from . import nurbs as fit
from .nurbs import Curve

_ROWS = ("SHAPE_VERTEX_KNOT", "SHAPE_VERTEX_INTERP")


@hookimpl
def sceneconv_add_options(group: argparse._ArgumentGroup) -> None:
    group.add_argument("--curves", choices=("linear", "cubic"), default="linear",
                       help="splines (*SHAPEOBJECT) as degree-1 curves through every point"
                            " Max exported (linear, the default: what Max draws) or degree-3"
                            " curves through the knots (cubic)")


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    register("SHAPEOBJECT", _shape_object, consumes=("SHAPE_LINECOUNT",), after="hierarchy")
    register("SHAPEOBJECT/SHAPE_LINE", _line, consumes=("SHAPE_CLOSED", "SHAPE_VERTEXCOUNT",
                                                        *_ROWS))
    register("SHAPEOBJECT", _shape_done, done=True)


class _Line:
    """One ``*SHAPE_LINE`` as read: world points in order, which are knots, closed or not."""

    def __init__(self, index: int, points: np.ndarray, knots: np.ndarray, closed: bool) -> None:
        self.index = index
        self.points = points
        self.knots = knots
        self.closed = closed


@dataclass
class ShapeState:
    """What this plugin keeps on a shape object's node (``node.state(ShapeState)``)."""

    lines: list[_Line] = field(default_factory=list)  # the lines read, in file order
    #: ``*SHAPE_LINECOUNT`` and where it is, checked once every line is read.
    declared: tuple[int, Position] | None = None
    names: list[str] = field(default_factory=list)  # one claimed shape name per line


def _shape_object(block: Block, ctx: ConvertContext) -> None:
    state = ctx.node.state(ShapeState)
    count = declared_count(block, "SHAPE_LINECOUNT", ctx)
    if count is not None:
        child = block.child("SHAPE_LINECOUNT")
        assert child is not None  # (declared_count found it)
        state.declared = (count, Position(child.line, child.col))  # not the block: its text


def _line(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    lines = node.state(ShapeState).lines
    try:
        index = int(block.integer()) if block.args.strip() else len(lines)
    except AseSyntaxError:
        index = len(lines)
    rows = []
    for child in block.children or ():
        if child.keyword in _ROWS:
            try:
                k, x, y, z = child.numbers(4)
            except AseSyntaxError as exc:
                ctx.problem(f"{exc.message}; point skipped", child, code="shape.bad-point")
                continue
            rows.append((k, x, y, z, 1.0 if child.keyword == _ROWS[0] else 0.0))
    declared = declared_count(block, "SHAPE_VERTEXCOUNT", ctx)
    table = np.array(rows, dtype=np.float64).reshape(-1, 5)
    values, present = by_index(table, declared, "point", block, ctx.problem)
    values = values[present]
    points = finite_or_zero(values[:, :3], "points", block, ctx.problem)
    closed = block.child("SHAPE_CLOSED") is not None
    if closed and len(points) > 2 and np.array_equal(points[0], points[-1]):
        points, values = points[:-1], values[:-1]  # the closing point is implied
    if len(points) < 2:
        if len(points) == 1:
            ctx.problem(f"*SHAPE_LINE {index} of {node.name!r} has one point; a curve needs"
                        " two, so it is not written", block, code="shape.one-point")
        return
    lines.append(_Line(index, points, values[:, 3] > 0, closed))
    ctx.report.count("curves")


def _shape_done(block: Block, ctx: ConvertContext) -> None:
    """The object is complete: check the line count, name the shapes in file order."""
    node = ctx.optional_node
    if node is None:
        return
    state = node.state(ShapeState)
    lines, declared = state.lines, state.declared
    state.declared = None
    found = len(block.all("SHAPE_LINE"))
    if declared is not None and declared[0] != found:
        ctx.problem(f"*SHAPE_LINECOUNT says {declared[0]} line(s) of {node.name!r} but there"
                    f" are {found}; the lines present are used", declared[1],
                        code="shape.line-count")
    if lines:
        node.shape_type = "nurbsCurve"
        names = [ctx.names.claim(node.maya_name + "Shape") for _ in lines]
        state.names = names
        node.shape_name = names[0]
    ctx.report.count("shapes")


@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    cubic = ctx.options.get("curves", "linear") == "cubic"
    for node in scene.nodes:
        if node.kind != "SHAPEOBJECT":
            continue  # (no state made on the other nodes)
        state = node.state(ShapeState)
        if not state.names:
            continue
        to_local = smallmat.mul(smallmat.inv_affine(node.world),
                                ctx.axes.frame_inv(node.native_axes))
        for name, line in zip(state.names, state.lines):
            points = smallmat.points(line.points, to_local)
            curve = None
            if cubic:
                curve = fit.cubic_through(points[line.knots], line.closed)
            if curve is None:  # linear, or too few knots for a cubic: every point
                curve = fit.polyline(points, line.closed)
            shape = writer.create_node("nurbsCurve", name, node.maya_name)
            shape.set(".v", keyable=False)
            shape.set_data(".cc", "nurbsCurve", _curve_data(curve))


def _curve_data(curve: Curve) -> str:
    """Maya's nurbsCurve value: degree spans form rational dimension, knots, CVs."""
    head = f"{curve.degree} {curve.spans} {curve.form} no 3"
    knots = f"{len(curve.knots)} {mel.numbers(curve.knots)}"
    return "\n\t\t" + "\n\t\t".join([head, knots, str(len(curve.cvs)), mel.table(curve.cvs)]) + \
        "\n\t\t"
