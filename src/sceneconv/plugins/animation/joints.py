"""Joint translate keys in the parent's frame as Maya evaluates it (docs/plugins/skeleton.md).

A Maya joint holds no shear, so the skeleton plugin replaces each joint's static world
matrix by the nearest one a joint can hold (``skeleton.source_world`` keeps the source's).
Translate keys computed from the source's parent-relative matrices would then place a
child in its parent's *source* frame, which differs from the frame Maya evaluates by that
dropped shear (Biped NODE_TMs have 4 decimals: ~1e-5). Here every joint's translate key is
instead solved in its parent's *written* world frame at that key time, so that its world
position is the source's exactly.

To look the parent up at each of its children's key times without interpolating, every
animated ancestor of a joint gets the key times of its joint descendants
(:func:`joint_times`), and a joint without keys of its own under an animated ancestor
(a Biped nub) is keyed at its parent's times. Worlds are composed level by level
(one vectorised step per hierarchy depth, over all nodes of that depth at once).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sceneconv.plugin import ConvertContext, Node, distinct, smallmat


def source_world(node: Node) -> np.ndarray:
    """The source's Max world matrix at the static frame (before the skeleton plugin made
    a joint's representable)."""
    return node.extras.get("skeleton.source_world", node.world)


def source_local(node: Node) -> np.ndarray:
    if node.parent is None:
        return source_world(node)
    return smallmat.mul(source_world(node), smallmat.inv_affine(source_world(node.parent)))


def joint_times(animated: list[Node], times: list[np.ndarray], scene_nodes: Sequence[Node]
                ) -> tuple[list[Node], list[np.ndarray]]:
    """Add the keyless joints under a keyed parent, and key every node of a keyed joint
    tree (keyed joints, their keyed parents, the keyless joints added) at the union of the
    tree's key times: each joint is then keyed wherever a keyed ancestor is, and each
    parent at each of its joint children's keys. Returns the extended node list and times
    (same order, additions last)."""
    index = {id(n): k for k, n in enumerate(animated)}
    nodes, times = list(animated), list(times)
    order = _top_down(scene_nodes)
    for node in order:  # parents first: a nub under a nub gets its keyed parent's times
        if node.dag_type != "joint" or id(node) in index or node.parent is None:
            continue
        up = index.get(id(node.parent))
        if up is not None:
            index[id(node)] = len(nodes)
            nodes.append(node)
            times.append(times[up])
    # Keyed nodes linked to a keyed parent by a joint (or by a node with such a link
    # below) form one group: children first, a link joins the child's group to the parent's.
    group = list(range(len(nodes)))

    def find(k: int) -> int:
        while group[k] != k:
            group[k] = group[group[k]]
            k = group[k]
        return k

    carries: set[int] = set()
    for node in reversed(order):
        k = index.get(id(node))
        if k is None or (node.dag_type != "joint" and id(node) not in carries):
            continue
        up = index.get(id(node.parent)) if node.parent is not None else None
        if up is not None:
            carries.add(id(node.parent))
            group[find(k)] = find(up)
    members: dict[int, list[int]] = {}
    for k in range(len(nodes)):
        members.setdefault(find(k), []).append(k)
    for ks in members.values():  # every member of a group is keyed at the group's times
        if len(ks) > 1:
            union = distinct(np.concatenate([times[k] for k in ks]))
            for k in ks:
                times[k] = union
    return nodes, times


def _top_down(scene_nodes: Sequence[Node]) -> list[Node]:
    out: list[Node] = []
    stack = [n for n in reversed(scene_nodes) if n.parent is None]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(reversed(node.children))
    return out


def exact_translates(nodes: Sequence[Node], offsets: np.ndarray, times: Sequence[np.ndarray],
                     source: np.ndarray, t: np.ndarray, rot: np.ndarray, scale: np.ndarray,
                     shear: np.ndarray, ctx: ConvertContext) -> None:
    """Overwrite ``t`` (rows, 3) of the joints' rows with the translate that puts each joint
    at its source world position in its parent's written world frame.

    ``source``: Max parent-relative matrices of the source at every row; ``t``, ``rot``
    (full local rotation, jointOrient included), ``scale``, ``shear`` (as written: 0 for
    joints): the Maya channels at every row."""
    counts = np.diff(offsets)
    owner = np.repeat(np.arange(len(nodes)), counts)
    index = {id(n): k for k, n in enumerate(nodes)}
    parent = np.array([index.get(id(n.parent), -1) if n.parent is not None else -1
                       for n in nodes])
    depth = np.zeros(len(nodes), dtype=np.int64)
    # A node whose parent is not keyed but moves (a keyed node higher up): its parent's
    # world is not static, so neither it nor anything keyed below it is corrected.
    moved = np.zeros(len(nodes), dtype=bool)
    for k in _order(parent):
        if parent[k] >= 0:
            depth[k] = depth[parent[k]] + 1
            moved[k] = moved[parent[k]]
        else:
            moved[k] = _keyed_above(nodes[k], index)
    # The parent's row at each row's time. A joint's times are its keyed parent's
    # (joint_times), but a keyed node that is no joint (a Biped footsteps-like node) keeps
    # its own: where its parent has no row at its time, its world in the written frame is
    # unknown, so it and everything keyed below it count as moved (not corrected).
    all_t = np.concatenate(times)
    lo = float(all_t.min()) if len(all_t) else 0.0
    span = float(all_t.max() - lo + 1.0) if len(all_t) else 1.0
    key = owner * span + (all_t - lo)
    wanted = np.maximum(parent[owner], 0) * span + (all_t - lo)
    prow = np.searchsorted(key, wanted)
    found = (parent[owner] >= 0) & (prow < len(key))
    found[found] = key[prow[found]] == wanted[found]
    lost = np.zeros(len(nodes), dtype=bool)
    lost[owner[(parent[owner] >= 0) & ~found]] = True
    if lost.any():
        for k in _order(parent):
            if parent[k] >= 0 and lost[parent[k]]:
                lost[k] = True
        moved |= lost
    prow = np.where(found, prow, -1)
    # Above the keyed nodes: the static worlds (source in Max axes, written in Maya axes).
    static_src = np.stack([source_world(n.parent) if n.parent is not None else np.eye(4)
                           for n in nodes])
    static_out = np.stack([ctx.axes.world(n.parent.world, n.parent.native_axes)
                           if n.parent is not None else np.eye(4) for n in nodes])
    joint = np.array([n.dag_type == "joint" for n in nodes])[owner] & ~moved[owner]
    w_src = np.empty_like(source)
    w_out = np.empty_like(source)
    lin = smallmat.mul(scale[:, :, None] * _shear_matrix(shear), rot)
    by_depth = np.argsort(depth[owner], kind="stable")  # each level's rows, in row order
    levels = np.searchsorted(depth[owner][by_depth], np.arange(int(depth.max()) + 2)) \
        if len(nodes) else np.zeros(1, dtype=np.int64)
    for d in range(len(levels) - 1):
        rows = by_depth[levels[d]:levels[d + 1]]
        up = prow[rows]
        keyed = np.flatnonzero(up >= 0)
        p_src = static_src[owner[rows]]
        p_src[keyed] = w_src[up[keyed]]
        p_out = static_out[owner[rows]]
        p_out[keyed] = w_out[up[keyed]]
        w_src[rows] = smallmat.mul(source[rows], p_src)
        j = joint[rows]
        if j.any():
            want = ctx.axes.points(w_src[rows[j], 3, :3])
            # each parent frame inverted once, however many joint children it has
            frame = np.where(up[j] >= 0, up[j], len(source) + owner[rows[j]])
            _, first, back = np.unique(frame, return_index=True, return_inverse=True)
            frames = p_out[j][first, :3, :3]
            # A parent frame with a zero (or overflowing) scale at some key has no inverse:
            # the joint keeps its own translate there (reported, the rest converts).
            size = np.abs(frames).max(axis=(1, 2))
            inverse, det = smallmat.inv3_det(frames)
            usable = np.isfinite(det) & np.isfinite(size) & (
                np.abs(det) > 1e-12 * (size * size * size))  # (numpy's ** 3 is pow: SIMD)
            inverse[~usable] = 0.0
            ok = usable[back.ravel()]
            solve = rows[j][ok]
            t[solve] = smallmat.vecmat((want - p_out[j, 3, :3])[ok], inverse[back.ravel()][ok])
            for k in distinct(owner[rows[j][~ok]]).tolist():
                ctx.problem(f"the parent of joint {nodes[k].name!r} has a singular or"
                            " non-finite matrix (a zero or huge scale) at some key; the"
                            " joint's own translate is kept there", nodes[k],
                            code="animation.singular-parent")
        local = np.zeros((len(rows), 4, 4))
        local[:, :3, :3] = lin[rows]
        local[:, 3, :3] = t[rows]
        local[:, 3, 3] = 1.0
        w_out[rows] = smallmat.mul(local, p_out)


def _keyed_above(node: Node, index: dict[int, int]) -> bool:
    n = node.parent
    while n is not None:
        if id(n) in index:
            return True
        n = n.parent
    return False


def _order(parent: np.ndarray) -> list[int]:
    """Node indices, every parent before its children."""
    done = np.zeros(len(parent), dtype=bool)
    out: list[int] = []
    for k in range(len(parent)):
        chain = []
        n = k
        while n >= 0 and not done[n]:
            chain.append(n)
            n = int(parent[n])
        for n in reversed(chain):
            done[n] = True
            out.append(n)
    return out


def _shear_matrix(shear: np.ndarray) -> np.ndarray:
    """Maya's shear matrices ``[[1,0,0],[xy,1,0],[xz,yz,1]]`` of rows (K, 3) (MA §3.1)."""
    out = np.broadcast_to(np.eye(3), (len(shear), 3, 3)).copy()
    out[:, 1, 0], out[:, 2, 0], out[:, 2, 1] = shear[:, 0], shear[:, 1], shear[:, 2]
    return out
