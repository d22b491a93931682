"""``*TM_ANIMATION`` and ``*NODE_VISIBILITY_TRACK`` -> Maya animCurveTL/TA/TU.

Facts relied on (docs/format-notes.md ASE §10, MA §3.5):

- Key times are absolute ticks; frame = tick / SCENE_TICKSPERFRAME (``ctx.frame``), and
  the scene plugin picks the Maya time unit from SCENE_FRAMESPEED, so frames are Maya times.
- Values are parent-relative. Positions and scales are absolute; rotations are increments
  accumulated as ``A_k = A_{k-1} @ M(axis_k, angle_k)`` (row vectors, see
  :mod:`.controllers`). The exporter writes a sample only if it differs from the
  previous *sample* (``prevQ = ap.q`` / ``prevFac = ap.k`` are updated before the skip), so
  across a gap the value held: a hold key goes one sample step (the file's smallest sample
  spacing) before the next key. Likewise before a late first key (BoxAnim50: tick 1600)
  the node keeps its NODE_TM pose, with a key at the scene start.
- A ``TM_ANIMATION`` whose NODE_NAME is ``<name>.Target`` moves the target node (kind
  "TARGET", made by the hierarchy plugin, a scene root).

How: for each animated node the full Max local matrix (``S @ R`` plus translation, with
non-animated parts taken from the NODE_TM pose) is evaluated at the key times, converted
by ``ctx.axes.local`` exactly like the static transform, decomposed, Euler-filtered (no
360/180 flips; full turns kept) and written per Maya channel (tx..sz) that changes.
Sampled and linear position/scale keys become linear keys at the same times (exact: the
axis and parent conversion is linear in translation). Controllers whose curve is not
linear in Maya (Bezier, TCB, and slerped Linear rotation) are resampled on every frame
between their first and last key (plus the key times), with linear tangents: exact at
every frame, rather than guessing Maya tangents whose units for angle curves are
unverified. ``--bake-animation`` resamples every animated node on every frame of the
scene range. Visibility keys become a stepped animCurveTU on ``.v`` (visible when > 0).

Joints (a node whose ``dag_type`` the skeleton plugin set): ``rotate`` is relative to the
jointOrient, and ``translate`` is solved in the parent's world frame as written, with the
joints of a keyed tree keyed at the tree's key times (:mod:`.joints`).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field

import numpy as np

from sceneconv.plugin import (AseSyntaxError, Block, ConvertContext, HandlerRegistry, MaWriter,
                              Node, NodeBlock, Scene, decompose_arrays, decompose_stack, euler_xyz,
                              distinct, hookimpl, parse_rows, smallmat)

from . import controllers as am
from . import evaluate as ae
from . import joints as aj

# controller block -> (channel, interpolation, row keyword, numbers per row, bulk?)
CONTROLLERS: dict[str, tuple[str, str, str, int, bool]] = {
    "CONTROL_POS_TRACK": ("pos", "sample", "CONTROL_POS_SAMPLE", 4, True),
    "CONTROL_ROT_TRACK": ("rot", "sample", "CONTROL_ROT_SAMPLE", 5, True),
    "CONTROL_SCALE_TRACK": ("scale", "sample", "CONTROL_SCALE_SAMPLE", 8, True),
    "CONTROL_POS_LINEAR": ("pos", "linear", "CONTROL_POS_KEY", 4, False),
    "CONTROL_POS_BEZIER": ("pos", "bezier", "CONTROL_BEZIER_POS_KEY", 11, False),
    "CONTROL_POS_TCB": ("pos", "tcb", "CONTROL_TCB_POS_KEY", 9, False),
    "CONTROL_ROT_LINEAR": ("rot", "linear", "CONTROL_ROT_KEY", 5, False),
    "CONTROL_ROT_BEZIER": ("rot", "bezier", "CONTROL_ROT_KEY", 5, False),
    "CONTROL_ROT_TCB": ("rot", "tcb", "CONTROL_TCB_ROT_KEY", 10, False),
    "CONTROL_SCALE_LINEAR": ("scale", "linear", "CONTROL_SCALE_KEY", 8, False),
    "CONTROL_SCALE_BEZIER": ("scale", "bezier", "CONTROL_BEZIER_SCALE_KEY", 15, False),
    "CONTROL_SCALE_TCB": ("scale", "tcb", "CONTROL_TCB_SCALE_KEY", 13, False),
}
FLOAT_ROWS = ("CONTROL_FLOAT_KEY", "CONTROL_TCB_FLOAT_KEY", "CONTROL_BEZIER_FLOAT_KEY",
              "CONTROL_FLOAT_SAMPLE")
FLOAT_BLOCKS = ("CONTROL_FLOAT_TCB", "CONTROL_FLOAT_BEZIER", "CONTROL_FLOAT_LINEAR",
                "CONTROL_FLOAT_SAMPLE")
# Maya channel: (long name for the curve, short attribute, curve type)
CHANNELS = [(f"{kind}{axis}", f"{short}{axis.lower()}", ctype)
            for kind, short, ctype in (("translate", "t", "animCurveTL"),
                                       ("rotate", "r", "animCurveTA"),
                                       ("scale", "s", "animCurveTU"))
            for axis in "XYZ"]
# Shear (Maya's .sh children, in .sh order xy xz yz): written, like tx..sz, for the
# components that change.
SHEAR_CHANNELS = [("shearXY", "shxy"), ("shearXZ", "shxz"), ("shearYZ", "shyz")]
_TOL = {"t": 1e-6, "r": 1e-5, "s": 1e-7}
# NODE_TM rows have 4 decimals: the static pose's shear is rounding noise up to a few 1e-4
# (anim2.ASE's Box02: 4e-5) that an exact scale track does not repeat. A constant shear
# within this of the static pose's keeps the pose's value; one that moves by more than
# _SHEAR_MOVE over the keys gets curves.
_SHEAR_TOL = 1e-3
_SHEAR_MOVE = 1e-6


@dataclass(slots=True)
class Curve:
    """One animCurve to write: its node type, keys and the plug it drives."""

    name: str
    node_type: str
    keys: np.ndarray  # (K, 2): frame, value
    plug: str
    stepped: bool = False


@dataclass
class _Curves:
    """This plugin's state of a file (``scene.state(_Curves)``): the curves made in
    ``sceneconv_scene_built``, written in ``sceneconv_emit``."""

    curves: list[Curve] = field(default_factory=list)


@hookimpl
def sceneconv_add_options(group: argparse._ArgumentGroup) -> None:
    group.add_argument("--bake-animation", dest="bake_animation", action="store_true",
                       default=False,
                       help="resample every animated channel on every frame of the scene")


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    for keyword, (_, _, row_kw, width, bulk) in CONTROLLERS.items():
        if bulk:  # (rows of numbers: kept as one text for one parse)
            register.bulk_list(keyword)
    register("*/TM_ANIMATION", _tm_animation, consumes=("NODE_NAME", *CONTROLLERS))
    register("*/NODE_VISIBILITY_TRACK", _visibility, consumes=FLOAT_BLOCKS + FLOAT_ROWS)


# -- reading ------------------------------------------------------------------------------
def _rows(block: Block, row_kw: str, width: int, bulk: bool, ctx: ConvertContext) -> np.ndarray:
    if bulk and block.raw is not None:
        return ctx.parse(block, parse_rows, row_kw, width)
    out = []
    for row in block.iter(row_kw):
        try:
            out.append(row.numbers(width))
        except AseSyntaxError as exc:
            ctx.problem(f"{exc.message}; key skipped", row, code="animation.bad-key")
    return np.array(out, dtype=np.float64).reshape(-1, width)


def _track(block: Block, ctx: ConvertContext) -> am.Track | None:
    channel, interp, row_kw, width, bulk = CONTROLLERS[block.keyword]
    rows = _rows(block, row_kw, width, bulk, ctx)
    # (two reductions for the usual case; NaN fails the comparisons)
    big = float(np.abs(rows[:, 1:]).max(initial=0.0))
    last = float(np.abs(rows[:, 0]).max(initial=0.0))
    if not (big <= _MAX_VALUE
            and last <= _MAX_FRAMES * float(ctx.scene.info.ticks_per_frame or 160)):
        rows = _usable_keys(rows, block, ctx)
    if not len(rows):
        return None
    times = rows[:, 0]
    if len(rows) > 1 and not np.greater(times[1:], times[:-1]).all():  # the exporter's order needs no sort
        order = np.argsort(rows[:, 0], kind="stable")
        if (np.diff(order) < 0).any():
            ctx.problem(f"*{block.keyword} keys are not in time order; sorted", block,
                        code="animation.keys-unsorted")
        rows = rows[order]
        # A repeated tick: the later row wins (times must increase strictly).
        keep = np.append(rows[1:, 0] != rows[:-1, 0], True)
        rows = rows[keep]
        times = rows[:, 0]
    track = am.Track(channel, interp, times, rows[:, 1:4], line=block.line)
    if channel == "rot":  # values: finish_tracks, for all tracks at once
        track.pending = rows[:, 1:5]
        if interp == "tcb":
            track.tcb = rows[:, 5:10]
    elif channel == "pos":
        if interp == "bezier":
            track.tangents = rows[:, 4:10].reshape(-1, 2, 3)
            track.flags = rows[:, 10].astype(np.int64)
        elif interp == "tcb":
            track.tcb = rows[:, 4:9]
    else:
        track.pending = rows[:, 4:8]  # the scale axes: finish_tracks
        if interp == "bezier":
            track.tangents = rows[:, 8:14].reshape(-1, 2, 3)
            track.flags = rows[:, 14].astype(np.int64)
        elif interp == "tcb":
            track.tcb = rows[:, 8:13]
    return track


#: Key values beyond this (a position, a scale factor, an angle) are no transform Maya can
#: hold or a matrix product can keep finite (1e308 overflows, then inverts as singular).
_MAX_VALUE = 1e30
#: Key times beyond this many frames from 0: a dense track is sampled on every frame of
#: its range (1e11 ticks would be 6e8 frames), and no export runs for hours.
_MAX_FRAMES = 100_000


def _usable_keys(rows: np.ndarray, block: Block, ctx: ConvertContext) -> np.ndarray:
    """The key rows whose numbers are finite, within :data:`_MAX_VALUE`, and whose time
    is within :data:`_MAX_FRAMES` frames; the others dropped and reported."""
    finite = np.isfinite(rows).all(axis=1)
    if not finite.all():
        ctx.problem(f"{int((~finite).sum())} key(s) of *{block.keyword} have NaN or infinite"
                    " values; dropped", block, code="animation.non-finite-key")
    tpf = float(ctx.scene.info.ticks_per_frame or 160)
    with np.errstate(invalid="ignore"):
        bounded = (np.abs(rows[:, 1:]) <= _MAX_VALUE).all(axis=1) & (
            np.abs(rows[:, 0]) <= _MAX_FRAMES * tpf)
    far = finite & ~bounded
    if far.any():
        ctx.problem(f"{int(far.sum())} key(s) of *{block.keyword} have a time beyond"
                    f" {_MAX_FRAMES} frames or a value beyond {_MAX_VALUE:g}; dropped", block,
                    code="animation.key-out-of-range")
    return rows[finite & bounded]


def _tm_animation(block: Block, ctx: ConvertContext) -> None:
    node = ctx.optional_node
    if node is None:
        ctx.problem("*TM_ANIMATION outside an object; ignored", block,
                    code="animation.outside-object")
        return
    inner = block.get_text("NODE_NAME", node.name) or node.name
    if inner.endswith(".Target") and inner != node.name:
        if node.target is None:
            ctx.problem(f"*TM_ANIMATION for {inner!r} but the object has no target"
                           " NODE_TM; ignored", block, code="animation.no-target")
            return
        node = node.target
    tracks: dict[str, am.Track] = node.extras.setdefault("animation.tracks", {})
    for child in block.children or ():
        if child.keyword not in CONTROLLERS:
            continue
        track = _track(child, ctx)
        if track is None:
            continue
        if track.channel in tracks:
            ctx.problem(f"second {track.channel} controller for {node.name!r};"
                           " the later one is used", child, code="animation.duplicate-controller")
        tracks[track.channel] = track


def _visibility(block: Block, ctx: ConvertContext) -> None:
    node = ctx.optional_node
    if node is None:
        return
    keys: list[tuple[float, float]] = []
    stack = list(block.children or ())
    while stack:
        child = stack.pop(0)
        if child.children:
            stack[:0] = child.children
        elif child.keyword in FLOAT_ROWS:
            try:
                t, v = child.numbers(2)
            except AseSyntaxError as exc:
                ctx.problem(f"{exc.message}; key skipped", child, code="animation.bad-key")
                continue
            keys.append((t, v))
    if keys:
        node.extras["animation.visibility"] = np.array(sorted(keys))


# -- evaluation ---------------------------------------------------------------------------
def _eval_times(nodes: list[Node], start: float, end: float, tpf: float,
                bake: bool) -> list[np.ndarray]:
    """Each animated node's evaluation ticks: its tracks' keys, every frame of a dense
    track's range, a stepped Bezier segment's last tick, and the scene start and blend
    start before a late first key (``--bake-animation``: every frame of the scene range
    and the keys' range). All nodes' ticks are sorted and deduplicated together."""
    pieces: list[np.ndarray] = []
    owners: list[int] = []
    for k, node in enumerate(nodes):
        tracks = node.extras["animation.tracks"].values()
        if bake:
            first = min(float(t.times[0]) for t in tracks)
            last = max(float(t.times[-1]) for t in tracks)
            lo, hi = np.floor(min(start, first) / tpf), np.ceil(max(end, last) / tpf)
            pieces.append(np.arange(lo, hi + 1) * tpf)
            owners.append(k)
            continue
        for t in tracks:
            pieces.append(t.times)
            owners.append(k)
            if t.dense:
                lo, hi = np.ceil(t.times[0] / tpf), np.floor(t.times[-1] / tpf)
                pieces.append(np.arange(lo, hi + 1) * tpf)
                owners.append(k)
            if t.flags is not None:  # a stepped Bezier segment holds until one tick before
                held = [t.times[i + 1] - 1 for i in range(len(t.times) - 1)
                        if am.is_step(t.flags, i)]
                if held:
                    pieces.append(np.array(held))
                    owners.append(k)
            if t.times[0] > start:  # (so the scene start is there when every track is late)
                pieces.append(np.array([start, t.extra.get("lead_from", start)]))
                owners.append(k)
    ticks = np.concatenate(pieces)
    owner = np.repeat(np.array(owners, dtype=np.int64), [len(p) for p in pieces])
    order = np.lexsort((ticks, owner))
    ticks, owner = ticks[order], owner[order]
    keep = np.ones(len(ticks), dtype=bool)
    keep[1:] = (ticks[1:] != ticks[:-1]) | (owner[1:] != owner[:-1])
    counts = np.bincount(owner[keep], minlength=len(nodes))
    return np.split(ticks[keep], np.cumsum(counts)[:-1])


def _sampled(scene: Scene) -> list[am.Track]:
    return [t for node in scene.nodes for t in node.extras.get("animation.tracks", {}).values()
            if t.interp == "sample"]


def sample_step(tracks: list[am.Track]) -> float | None:
    """The exporter's sample spacing: the smallest key spacing of any sampled track."""
    if not tracks:
        return None
    times = np.concatenate([t.times for t in tracks])
    inner = np.ones(len(times) - 1, dtype=bool)  # spacings within a track
    inner[np.cumsum([len(t.times) for t in tracks])[:-1] - 1] = False
    spacing = np.diff(times)[inner]
    return float(spacing.min()) if len(spacing) else None


def hold_gaps(tracks: list[am.Track], step: float, start: float) -> None:
    """Sampled tracks skip a sample that equals the previous one (EXP updates ``prevQ`` /
    ``prevFac`` before the skip), so across a gap the value *held* until one step before
    the next key: add that hold key, and start a late first key's blend one step early.
    (The gaps of all tracks are found in one pass; only tracks with one are changed.)"""
    if not tracks:
        return
    times = np.concatenate([t.times for t in tracks])
    ends = np.cumsum([len(t.times) for t in tracks])
    gap = np.diff(times) > step * (1 + 1e-9)
    gap[ends[:-1] - 1] = False  # between two tracks
    first = times[ends - np.array([len(t.times) for t in tracks])]
    changed = distinct(np.searchsorted(ends, np.flatnonzero(gap), side="right")).tolist()
    for channel in ("pos", "rot", "scale"):  # (values of one shape together)
        group = [tracks[k] for k in changed if tracks[k].channel == channel]
        if group:
            _insert_holds(group, step)
    for k in np.flatnonzero(first - step > start).tolist():
        tracks[k].extra["lead_from"] = float(first[k] - step)


def _insert_holds(tracks: list[am.Track], step: float) -> None:
    """:func:`hold_gaps`' hold keys for tracks of one channel, inserted in one pass over
    their keys put end to end."""
    lens = np.array([len(t.times) for t in tracks])
    ends = np.cumsum(lens)
    times = np.concatenate([t.times for t in tracks])
    gap = np.diff(times) > step * (1 + 1e-9)
    gap[ends[:-1] - 1] = False
    gaps = np.flatnonzero(gap)
    at = gaps + 1
    cut = np.cumsum(lens + np.bincount(np.searchsorted(ends, gaps, side="right"),
                                       minlength=len(tracks)))[:-1]
    new_times = np.split(np.insert(times, at, times[at] - step), cut)
    values = np.concatenate([t.values for t in tracks])
    new_values = np.split(np.insert(values, at, values[gaps], axis=0), cut)
    new_axes: list[np.ndarray | None] = [None] * len(tracks)
    if tracks[0].axes is not None:
        axes = np.concatenate([t.axes for t in tracks])  # type: ignore[misc]
        new_axes = np.split(np.insert(axes, at, axes[gaps], axis=0), cut)
    for track, t, v, a in zip(tracks, new_times, new_values, new_axes):
        track.times, track.values, track.axes = t, v, a


@dataclass(slots=True)
class Channels:
    """Maya tx..sz of every animated node at its evaluation times, in one stack: node k owns
    rows ``offsets[k]:offsets[k+1]``."""

    times: list[np.ndarray]  # per node, ticks
    offsets: np.ndarray  # (N + 1,)
    values: np.ndarray  # (rows, 9) in CHANNELS order, rotations Euler-filtered
    shear: np.ndarray  # (rows, 3)
    static_shear: np.ndarray  # (N, 3), of each NODE_TM pose
    changing: np.ndarray  # (N, 9) bool: the channel's curve must be written
    tpf: float
    shearing: np.ndarray  # (N, 3) bool: the shear component's curve must be written


def _channels(nodes: list[Node], times: list[np.ndarray], ctx: ConvertContext,
              exact_joints: bool = True) -> Channels:
    """The channels of every animated node at its ``times``, computed for all nodes at
    once: each node's keys are a slice of one stack, so the axis change, the
    decomposition and the Euler filter are a few whole-array steps instead of a few dozen
    tiny ones per node."""
    info = ctx.scene.info
    tpf = float(info.ticks_per_frame or 160)
    start = info.first_frame * tpf
    counts = np.array([len(t) for t in times])
    offsets = np.concatenate([[0], np.cumsum(counts)])
    native = np.array([n.native_axes for n in nodes])
    parent_native = np.array([-1 if n.parent is None else int(n.parent.native_axes)
                              for n in nodes])
    evaluated = ae.Evaluated(nodes, times)  # the tracks at every row, for both poses below
    local = ctx.axes.local_many(ae.local_matrices(nodes, times, start, evaluated=evaluated),
                                np.repeat(native, counts), np.repeat(parent_native, counts))
    static = ctx.axes.local_many(Node.local_max_many(nodes), native, parent_native)
    st_t, st_r, st_s, st_sh = decompose_arrays(static)
    t, rot, scale, shear = decompose_stack(local)
    joint = np.array([n.dag_type == "joint" for n in nodes])
    shearing = _shearing(shear, st_sh, offsets)
    if joint.any():
        # as written: a joint has no shear; a node's shear without curves is its pose's
        rows = np.repeat(joint, counts)
        written = np.where(np.repeat(shearing, counts, axis=0), shear,
                           np.repeat(st_sh, counts, axis=0))
        written[rows] = 0.0
        if exact_joints:
            source = ae.local_matrices(nodes, times, start,
                                       np.stack([aj.source_local(n) for n in nodes]), evaluated)
            aj.exact_translates(nodes, offsets, times, source, t, rot, scale, written, ctx)
        st_r = _relative_to_orient(joint, counts, static, rot, st_r)
    euler = euler_xyz(rot)
    # The Euler filter runs key by key: pad every node's keys to the longest (with its
    # last key), filter all nodes together, take each node's own keys back.
    width = int(counts.max())
    pad = np.minimum(offsets[:-1, None] + np.arange(width), offsets[1:, None] - 1)
    filtered = am.unwrap_euler(euler[pad], st_r)
    r = filtered[np.arange(width) < counts[:, None]]
    values = np.concatenate([t, r, scale], axis=1)
    rest = np.concatenate([st_t, st_r, st_s], axis=1)
    return Channels(times, offsets, values, shear, st_sh, _changing(values, rest, offsets), tpf,
                    shearing)


def _shearing(shear: np.ndarray, rest: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """(N, 3) bool: which shear components need curves so that every key's matrix is the
    source's: the component moves over the keys, or stands away from the NODE_TM pose's
    (more than that pose's rounding)."""
    starts = offsets[:-1]
    hi = np.maximum.reduceat(shear, starts, axis=0)
    lo = np.minimum.reduceat(shear, starts, axis=0)
    away = np.maximum(np.abs(hi - rest), np.abs(lo - rest))
    return ~((hi - lo <= _SHEAR_MOVE) & (away <= _SHEAR_TOL))


def _relative_to_orient(joint: np.ndarray, counts: np.ndarray, static: np.ndarray,
                        rot: np.ndarray, st_r: np.ndarray) -> np.ndarray:
    """A joint's rotate is relative to its jointOrient, its static rotation (the
    hierarchy plugin writes it; docs/plugins/skeleton.md): ``R = R_local @ JO^-1`` in place
    for the joints' rows of ``rot``; returns the static rotations with the joints' at 0."""
    orient = decompose_stack(static[joint])[1]
    rows = np.repeat(joint, counts)
    rot[rows] = smallmat.mul(rot[rows], np.swapaxes(np.repeat(orient, counts[joint], axis=0), 1, 2))
    return np.where(joint[:, None], 0.0, st_r)


def _changing(values: np.ndarray, rest: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """(N, 9) bool: which of tx..sz each node's curve must be written for: the channel
    moves, or its first key differs from the static pose ``rest`` (per-node min/max in one
    step)."""
    starts = offsets[:-1]
    hi = np.maximum.reduceat(values, starts, axis=0)
    lo = np.minimum.reduceat(values, starts, axis=0)
    tol = np.repeat([_TOL["t"], _TOL["r"], _TOL["s"]], 3)[None, :] * np.ones_like(hi)
    # translation tolerance grows with the magnitude
    tol[:, :3] *= np.maximum(1.0, np.maximum(np.abs(hi[:, :3]), np.abs(lo[:, :3])))
    still = (hi - lo <= tol) & (np.abs(values[starts] - rest) <= tol)
    return ~still


def _key_tables(ch: Channels) -> tuple[np.ndarray, np.ndarray | None]:
    """Every row's (frame, value) pair of every channel, (rows, 9, 2), and of the shear
    components when one is written (rows, 3, 2): each curve's keys are a slice."""
    frames = np.concatenate(ch.times) / ch.tpf
    keys = np.empty((len(frames), len(CHANNELS), 2))
    keys[:, :, 0] = frames[:, None]
    keys[:, :, 1] = ch.values
    shear = None
    if ch.shearing.any():
        shear = np.empty((len(frames), 3, 2))
        shear[:, :, 0] = frames[:, None]
        shear[:, :, 1] = ch.shear
    return keys, shear


def _node_curves(k: int, node: Node, ch: Channels, keys: np.ndarray, shear: np.ndarray | None,
                 ctx: ConvertContext) -> list[Curve]:
    a, b = int(ch.offsets[k]), int(ch.offsets[k + 1])
    curves = []
    for j in np.flatnonzero(ch.changing[k]).tolist():
        long, short, ctype = CHANNELS[j]
        name = ctx.names.claim(f"{node.maya_name}_{long}")
        curves.append(Curve(name, ctype, keys[a:b, j], f"{node.maya_name}.{short}"))
        node.driven.add(short)
    # A stretch along a rotated scale axis: Maya's shear reproduces it exactly.
    if shear is not None:
        for j in np.flatnonzero(ch.shearing[k]).tolist():
            long, short = SHEAR_CHANNELS[j]
            name = ctx.names.claim(f"{node.maya_name}_{long}")
            curves.append(Curve(name, "animCurveTU", shear[a:b, j], f"{node.maya_name}.{short}"))
            node.driven.add(short)
    return curves


def _visibility_curve(node: Node, ctx: ConvertContext) -> Curve | None:
    keys = node.extras.get("animation.visibility")
    if keys is None:
        return None
    values = (keys[:, 1] > 0).astype(np.float64)
    name = ctx.names.claim(f"{node.maya_name}_visibility")
    table = np.stack([keys[:, 0] / float(ctx.scene.info.ticks_per_frame or 160), values], 1)
    return Curve(name, "animCurveTU", table, f"{node.maya_name}.v", stepped=True)


@hookimpl
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    bake = bool(ctx.options.get("bake_animation", False))
    tracks = [t for node in scene.nodes for t in node.extras.get("animation.tracks", {}).values()]
    if tracks:
        ae.finish_tracks(tracks)
    sampled = _sampled(scene)
    step = sample_step(sampled)
    if step is not None:
        hold_gaps(sampled, step, scene.info.first_frame * float(scene.info.ticks_per_frame or 160))
    animated = [node for node in scene.nodes if node.extras.get("animation.tracks")]
    channels = None
    if animated:
        tpf = float(scene.info.ticks_per_frame or 160)
        start, end = scene.info.first_frame * tpf, scene.info.last_frame * tpf
        times = _eval_times(animated, start, end, tpf, bake)
        # the skeleton plugin's --joint-translate: exact joint positions need every joint of
        # a keyed tree keyed at the tree's key times
        exact = ctx.options.get("joint_translate", "exact") == "exact"
        if exact and any(n.dag_type == "joint" for n in scene.nodes):
            animated, times = aj.joint_times(animated, times, scene.nodes)
        channels = _channels(animated, times, ctx, exact)
    index = {id(node): k for k, node in enumerate(animated)}
    if channels is not None:
        keys, shear = _key_tables(channels)
    curves: list[Curve] = []
    for node in scene.nodes:  # names claimed in node order, as before
        k = index.get(id(node))
        if k is not None:
            curves.extend(_node_curves(k, node, channels, keys, shear, ctx))  # type: ignore[arg-type]
            if node.extras.get("animation.tracks"):
                ctx.report.count("animated_nodes")
        vis = _visibility_curve(node, ctx)
        if vis is not None:
            curves.append(vis)
    scene.state(_Curves).curves = curves


@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    curves = scene.state(_Curves).curves
    # In bulk (a scene of thousands of animated objects has tens of thousands of curves);
    # the lines and their order are those of one create_node/set/set_array/connect each.
    blocks = writer.create_each([c.node_type for c in curves], [c.name for c in curves])
    for block, curve in zip(blocks, curves):
        block.set(".tan", 5 if curve.stepped else 2)
        block.set(".wgt", False)
    NodeBlock.set_array_each(blocks, ".ktv", [c.keys for c in curves])
    for block, curve in zip(blocks, curves):
        if curve.stepped:
            codes = np.full(len(curve.keys), 5)
            block.set_array(".kit", codes, integer=True)
            block.set_array(".kot", codes, integer=True)
    writer.connect_each([f"{c.name}.o" for c in curves], [c.plug for c in curves])
    if curves:
        ctx.report.count("animation_curves", len(curves))
