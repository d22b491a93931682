"""Nodes and their hierarchy: NODE_NAME, NODE_PARENT, NODE_TM, *GROUP, *HELPEROBJECT.

Every object block becomes a :class:`~sceneconv.core.model.Node` here (first, order
-100), named at once (its unique Maya name, in file order), so the plugins of each object
kind only add their shape to ``ctx.node``. This plugin also declares the object keywords
and ``*GROUP`` (a container) to the reader. After the file is read, parents are linked by
name (a parent may come after its child; a cycle is an error), and each node becomes a
Maya transform built from TM_ROW0..3 (never from the decomposed TM_* values, which lose
mirroring).
"""

from __future__ import annotations

import numpy as np

from sceneconv.plugin import (hookimpl, HandlerRegistry, Block, ConvertContext, Scene, Node,
                             decompose_arrays, MaWriter, NodeBlock, InputError, smallmat)

OBJECTS = ("GEOMOBJECT", "HELPEROBJECT", "CAMERAOBJECT", "LIGHTOBJECT", "SHAPEOBJECT")
NODE_KEYWORDS = ("NODE_NAME", "NODE_PARENT", "NODE_TM")
_TOL = 1e-9


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    for kw in OBJECTS:
        register.object(kw)
        register(kw, _object, consumes=NODE_KEYWORDS)
    register.object("GROUP", container=True)
    register("GROUP", _group)
    register("HELPEROBJECT", _helper, consumes=("HELPER_CLASS", "BOUNDINGBOX_MIN",
                                                "BOUNDINGBOX_MAX"))


_TM_ROWS = ("TM_ROW0", "TM_ROW1", "TM_ROW2", "TM_ROW3")


def _matrix(tm: Block, ctx: ConvertContext) -> np.ndarray | None:
    found = {c.keyword: c for c in reversed(tm.children or ()) if c.keyword in _TM_ROWS}
    rows = [found[k].numbers(3) if k in found else None for k in _TM_ROWS]  # first of each
    if any(r is None for r in rows):
        ctx.problem("NODE_TM without all of TM_ROW0..3; the node keeps an identity transform", tm,
                    code="node.incomplete-tm")
        return None
    (a, b, c), (d, e, f), (g, h, i), _ = rows  # type: ignore[misc]
    # Plain float arithmetic: a numpy call per check costs more than the check, per node.
    if not all(abs(v) <= 1e30 for r in rows for v in r):  # type: ignore[union-attr]
        ctx.problem("NODE_TM has NaN, infinite or absurdly large values; the node keeps"
                       " an identity transform", tm, code="node.non-finite-tm")
        return None
    if abs(a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)) < 1e-12:
        ctx.problem("NODE_TM is singular (zero scale); the node keeps an identity transform", tm,
                    code="node.singular-tm")
        return None
    return np.array([[*rows[0], 0.0], [*rows[1], 0.0], [*rows[2], 0.0], [*rows[3], 1.0]])  # type: ignore[misc]


def _object(block: Block, ctx: ConvertContext) -> None:
    name = block.get_text("NODE_NAME")
    if name is None:
        ctx.problem(f"*{block.keyword} without *NODE_NAME; named after its line", block,
                    code="node.no-name")
        name = f"{block.keyword.lower()}_line{block.line}"
    node = Node(name=name, kind=block.keyword, line=block.line, path=ctx.path)
    parent = block.get_text("NODE_PARENT")
    node.parent_name = parent if parent else None
    group = ctx.group
    if node.parent_name is None and group is not None:
        node.parent_name = group.name
        node.extras["hierarchy.group"] = group
    tms = block.all("NODE_TM")
    main = None
    for tm in tms:
        inner = tm.get_text("NODE_NAME", "") or ""
        if inner.endswith(".Target") and inner != name:
            target = _matrix(tm, ctx)
            if target is not None:
                node.target_world = target
        elif main is None or inner == name:
            main = tm
    if main is not None:
        m = _matrix(main, ctx)
        if m is not None:
            node.world = m
            node.has_tm = True
    ctx.scene.add_node(node)
    # Named now, in file order (a plugin may write the object out before the file ends).
    node.maya_name = ctx.names.claim(node.name)
    ctx.node = node
    if node.target_world is not None:
        # A target camera's or light's aim point: a node of its own (at the scene root,
        # since Max keeps targets unparented) that light/camera plugins aim at and the
        # animation plugin moves with the "<name>.Target" TM_ANIMATION.
        node.target = ctx.scene.add_node(Node(
            name=f"{name}.Target", kind="TARGET", line=block.line, path=ctx.path,
            world=node.target_world, has_tm=True))
        node.target.maya_name = ctx.names.claim(node.target.name)


def _group(block: Block, ctx: ConvertContext) -> None:
    name = block.text() or f"group_line{block.line}"
    node = Node(name=name, kind="GROUP", line=block.line, path=ctx.path)
    outer = ctx.group
    if outer is not None:
        node.parent_name = outer.name
        node.extras["hierarchy.group"] = outer
    ctx.scene.add_node(node)
    node.maya_name = ctx.names.claim(node.name)
    ctx.group = node
    ctx.report.count("groups")


def _helper(block: Block, ctx: ConvertContext) -> None:
    node = ctx.node
    node.shape_type = "locator"
    lo = block.get_numbers("BOUNDINGBOX_MIN", 3)
    hi = block.get_numbers("BOUNDINGBOX_MAX", 3)
    if lo is not None and hi is not None and (np.abs(np.r_[lo, hi]) <= 1e30).all():
        node.extras["hierarchy.bbox"] = (np.array(lo), np.array(hi))
    ctx.report.count("helpers")


# -- resolving the hierarchy -------------------------------------------------------------
def _link_parents(scene: Scene, ctx: ConvertContext) -> None:
    by_name: dict[str, list[Node]] = {}
    for node in scene.nodes:
        by_name.setdefault(node.name, []).append(node)
    for node in scene.nodes:
        group = node.extras.get("hierarchy.group")
        if group is not None and node.parent_name == group.name:
            node.parent = group
        elif node.parent_name is not None:
            candidates = [n for n in by_name.get(node.parent_name, ()) if n is not node]
            if not candidates:
                if node.parent_name == node.name:
                    raise InputError(f"node {node.name!r} is its own NODE_PARENT", ctx.path,
                                     node.line, 1)
                ctx.problem(f"NODE_PARENT {node.parent_name!r} of {node.name!r} names no node;"
                            " attached to the scene root", node, code="node.parent-missing")
                continue
            if len(candidates) > 1:
                ctx.problem(f"NODE_PARENT {node.parent_name!r} of {node.name!r} is ambiguous "
                            f"({len(candidates)} nodes have that name); using the first", node,
                            code="node.parent-ambiguous")
            node.parent = candidates[0]
    for node in scene.nodes:  # cycles: an error, found in linear time overall
        seen = {id(node)}
        chain = [node.name]
        p = node.parent
        while p is not None:
            chain.append(p.name)
            if id(p) in seen:
                raise InputError("NODE_PARENT cycle: " + " -> ".join(chain), ctx.path,
                                 node.line, 1)
            seen.add(id(p))
            p = p.parent
    for node in scene.nodes:
        if node.parent is not None:
            node.parent.children.append(node)


@hookimpl(tryfirst=True)
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    _link_parents(scene, ctx)


def _depth_first(scene: Scene) -> list[Node]:
    out: list[Node] = []
    stack = [n for n in reversed(scene.nodes) if n.parent is None]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(reversed(node.children))
    return out


@hookimpl(tryfirst=True)
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    nodes = _depth_first(scene)
    if not nodes:
        return
    # All nodes at once: one batched inverse, axis change and decomposition instead of a
    # few dozen small numpy calls per node (2 000-object files spent most time there).
    index = {id(n): i for i, n in enumerate(nodes)}
    worlds = np.stack([n.world for n in nodes])
    parent_of = np.array([index[id(n.parent)] if n.parent is not None else -1 for n in nodes])
    parent_worlds = np.where((parent_of >= 0)[:, None, None], worlds[parent_of], np.eye(4))
    max_local = smallmat.mul(worlds, smallmat.inv_affine(parent_worlds))
    native = np.array([n.native_axes for n in nodes])
    parent_native = np.where(parent_of >= 0, native[parent_of].astype(int), -1)
    t, r, s, sh = decompose_arrays(ctx.axes.local_many(max_local, native, parent_native))
    # A joint (a plugin set node.dag_type) keeps its static rotation in jointOrient and
    # rotate 0 at the static frame: Maya's bind-pose convention; its matrix has no shear
    # (docs/plugins/skeleton.md).
    joint = np.array([n.dag_type == "joint" for n in nodes])[:, None]
    jo, r, sh = np.where(joint, r, 0.0), np.where(joint, 0.0, r), np.where(joint, 0.0, sh)
    blocks = []
    for node in nodes:
        parent = node.parent
        block = writer.create_node(node.dag_type, node.maya_name,
                                   parent.maya_name if parent else None, dag=True)
        block.add_string_attr("aseName", "aseName")
        block.set_string(".aseName", node.name)
        blocks.append(block)
        if node.shape_type == "locator":
            _emit_locator(node, writer, ctx)
    # Default values are left out, as Maya does; each channel formatted for all nodes at
    # once (each block keeps its own line order: .t, .r, .s, .sh).
    for attr, values, default in ((".t", t, 0.0), (".r", r, 0.0), (".s", s, 1.0),
                                  (".sh", sh, 0.0), (".jo", jo, 0.0)):
        # NaN compares false, so "not <=": a NaN channel is written (and reported).
        used = np.flatnonzero(~(np.abs(values - default) <= _TOL).all(axis=1))
        NodeBlock.set_each([blocks[i] for i in used.tolist()], attr, values[used],
                           type="double3")


def _emit_locator(node: Node, writer: MaWriter, ctx: ConvertContext) -> None:
    node.shape_name = node.shape_name or ctx.names.claim(node.maya_name + "Shape")
    shape = writer.create_node("locator", node.shape_name, node.maya_name)
    shape.set(".v", keyable=False)
    bbox = node.extras.get("hierarchy.bbox")
    if bbox is not None:
        # The box is in world space; the locator draws in the node's local space.
        inv = smallmat.inv_affine(ctx.axes.world(node.world, node.native_axes))
        corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)])
        lo, hi = bbox
        pts = ctx.axes.points(lo + corners * (hi - lo))
        local = smallmat.points(pts, inv)
        lmin, lmax = local.min(axis=0), local.max(axis=0)
        half = np.maximum((lmax - lmin) / 2, 1e-3)
        shape.set(".lp", *((lmax + lmin) / 2), type="double3")
        shape.set(".los", *half, type="double3")
