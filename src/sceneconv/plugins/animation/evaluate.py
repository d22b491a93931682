"""Max parent-relative matrices of many animated nodes at their evaluation times, at once.

The animation plugin's cost used to be per node: a few dozen numpy calls on arrays of a
few keys each, times thousands of nodes (2 000 small animated objects, or a Biped's
hundreds of bones). Here every step runs once over all nodes' keys: the key rows of all
tracks are converted in one call (:func:`finish_tracks`), and all sampled and linear
tracks of a channel are interpolated together (:func:`local_matrices`); only Bezier and
TCB tracks, whose curves have per-key parameters, are evaluated track by track. The
arithmetic per value is the same as one track at a time (:mod:`.controllers`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sceneconv.plugin import Node, smallmat, trig
from . import controllers as am


def finish_tracks(tracks: Sequence[am.Track]) -> None:
    """Turn the key rows of parsed tracks into values: rotation increments into
    accumulated orientations, scale-axis rows into rotations (``track.pending``)."""
    rot = [t for t in tracks if t.pending is not None and t.channel == "rot"]
    scl = [t for t in tracks if t.pending is not None and t.channel == "scale"]
    if rot:
        rows = np.concatenate([t.pending for t in rot])
        starts = _starts([len(t.pending) for t in rot])
        mats = am.accumulate(am.axis_angle_matrix(rows[:, :3], rows[:, 3]), starts)
        for t, part in zip(rot, np.split(mats, starts[1:])):
            t.values, t.pending = part, None
    if scl:
        rows = np.concatenate([t.pending for t in scl])
        mats = am.axis_angle_matrix(rows[:, :3], rows[:, 3])
        # Unequal factors along a turned axis stretch with shear (``track.dense``).
        stretch = (np.ptp(np.concatenate([t.values for t in scl]), axis=1) > 1e-12) & (
            np.abs(trig.sin(rows[:, 3])) * smallmat.norm(rows[:, :3]) > 1e-12)
        starts = _starts([len(t.pending) for t in scl])
        sheared = np.logical_or.reduceat(stretch, starts).tolist()
        for t, part, shears in zip(scl, np.split(mats, starts[1:]), sheared):
            t.axes, t.pending = part, None
            if shears:
                t.extra["stretch"] = True


def _starts(counts: Sequence[int]) -> np.ndarray:
    return np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)


def _static_parts(local: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """NODE_TM poses (N, 4, 4) split as Max keeps them: stretch P (mirror included),
    rotation Q, position, and the mirror sign (Max's decomp_affine keeps it out of the
    scale factors)."""
    lin = local[:, :3, :3]
    q = smallmat.nearest_orthogonal(lin)
    sign = np.where(smallmat.det3(q) < 0, -1.0, 1.0)
    q = q * sign[:, None, None]
    return smallmat.mul(lin, np.swapaxes(q, 1, 2)), q, local[:, 3, :3].copy(), sign


def _lead(track: am.Track, t: np.ndarray, start: float) -> np.ndarray | None:
    """Before a late first key: blend weights (T,) from the NODE_TM pose (0) to the first
    key (1), NaN at ticks from the first key on; None when the track has no late start.

    The pose holds from the scene start until ``lead_from`` (one sample step before the
    first sample of a sampled track, the scene start otherwise)."""
    t0 = float(track.times[0])
    if t0 <= start:
        return None
    t_from = max(float(track.extra.get("lead_from", start)), start)
    with np.errstate(divide="ignore", invalid="ignore"):
        ramp = np.where(t <= t_from, 0.0, (t - t_from) / (t0 - t_from))
    return np.where(t < t0, ramp, np.nan)


class _Rows:
    """The evaluation rows of all nodes: node k owns rows ``offsets[k]:offsets[k+1]``."""

    def __init__(self, times: Sequence[np.ndarray]) -> None:
        self.times = times
        counts = [len(t) for t in times]
        self.offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.n = int(self.offsets[-1])
        self.all = np.concatenate(times) if len(times) else np.zeros(0)

    def of(self, k: int) -> slice:
        return slice(int(self.offsets[k]), int(self.offsets[k + 1]))

    def of_nodes(self, ks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The rows of nodes ``ks`` (in that order) and, for each row, its place in ``ks``."""
        lo, hi = self.offsets[ks], self.offsets[ks + 1]
        count = hi - lo
        which = np.repeat(np.arange(len(ks)), count)
        return np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count) + \
            lo[which], which


def _interpolate(tracks: list[tuple[int, am.Track]], rows: _Rows,
                 values: list[np.ndarray] | np.ndarray,
                 quaternions: bool) -> tuple[np.ndarray, np.ndarray]:
    """Linear interpolation (slerp for ``quaternions``) of many tracks, each at its node's
    rows: returns the row indices and the values there. Before the first key a track holds
    its first value, after the last its last.

    The key segment of every row is found by one search over all tracks' keys, ordered by
    (track, time): times are replaced by their exact ranks among all times, so the
    combined integer keys are exact."""
    lens = np.array([len(t.times) for _, t in tracks], dtype=np.int64)
    base = np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64)
    keys = np.concatenate([t.times for _, t in tracks] + [np.zeros(1)])
    # one spare row: i + 1 stays in range (``values``: per track, or already end to end)
    vals = np.concatenate([*values, values[-1][-1:]] if isinstance(values, list) else
                          [values, values[-1:]])
    at, which = rows.of_nodes(np.array([k for k, _ in tracks], dtype=np.int64))
    t = rows.all[at]
    distinct, rank = np.unique(np.concatenate([keys[:-1], t]), return_inverse=True)
    span = len(distinct)
    owner = np.repeat(np.arange(len(tracks), dtype=np.int64), lens)
    combined = owner * span + rank[:len(owner)]
    n = lens[which]
    first = base[which]
    i = np.searchsorted(combined, which * span + rank[len(owner):], side="right") - 1
    i = np.clip(i - first, 0, np.maximum(n - 2, 0)) + first
    dt = keys[i + 1] - keys[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(dt > 0, (t - keys[i]) / dt, 0.0)
    if quaternions:
        out = am.slerp(vals[i], vals[i + 1], u)
    else:
        out = vals[i] + u[:, None] * (vals[i + 1] - vals[i])
    b = (t <= keys[first]) | (n <= 1)
    a = ~b & (t >= keys[first + n - 1])
    out[b] = vals[first[b]]
    out[a] = vals[(first + n - 1)[a]]
    return at, out


def _linear(track: am.Track) -> bool:
    return track.interp in ("sample", "linear")


class Evaluated:
    """The tracks of many nodes evaluated at their nodes' rows, once: what a local matrix
    takes from the tracks, whatever NODE_TM pose fills the untracked parts
    (:func:`local_matrices` composes them; the animation plugin composes joints twice, on
    the written and on the source pose)."""

    def __init__(self, nodes: Sequence[Node], times: Sequence[np.ndarray]) -> None:
        rows = self.rows = _Rows(times)
        self.owner = np.repeat(np.arange(len(nodes)), np.diff(rows.offsets))
        tracks = [n.extras.get("animation.tracks", {}) for n in nodes]
        self.pos_tracks = [(k, t["pos"]) for k, t in enumerate(tracks) if "pos" in t]
        self.rot_tracks = [(k, t["rot"]) for k, t in enumerate(tracks) if "rot" in t]
        self.scl_tracks = [(k, t["scale"]) for k, t in enumerate(tracks) if "scale" in t]

        # Positions: values are absolute; sampled/linear tracks together, others one by one.
        self.pos_at, self.pos = _vectors(self.pos_tracks, rows)

        # Rotations: orientations as quaternions, continuous per track.
        self.rot_q: dict[int, np.ndarray] = {}
        self.rot_at = np.zeros(0, dtype=np.int64)
        self.quats = np.zeros((0, 4))
        if self.rot_tracks:
            counts = [len(t.values) for _, t in self.rot_tracks]
            allq = am.quat_from_matrix(np.concatenate([t.values for _, t in self.rot_tracks]),
                                       _starts(counts))
            self.rot_q = dict(zip([k for k, _ in self.rot_tracks],
                                  np.split(allq, np.cumsum(counts)[:-1])))
            quats = np.empty((rows.n, 4))
            fast = [(k, t) for k, t in self.rot_tracks if _linear(t) or len(t.times) < 3]
            if fast:
                at, v = _interpolate(fast, rows, allq if len(fast) == len(self.rot_tracks)
                                     else [self.rot_q[k] for k, _ in fast], quaternions=True)
                quats[at] = v
            for k, t in self.rot_tracks:
                if not (_linear(t) or len(t.times) < 3):
                    quats[rows.of(k)] = am.eval_rotation(t, self.rot_q[k], rows.times[k])
            self.rot_at = rows.of_nodes(np.array([k for k, _ in self.rot_tracks]))[0]
            self.quats = quats[self.rot_at]
        self.rot_mats = am.matrix_from_quat(self.quats)  # the rows' rotations (no blend)

        # Scales: factors by the track's interpolation, axes always linearly; the stretch
        # matrices without the pose's mirror sign.
        self.scl_at = np.zeros(0, dtype=np.int64)
        self.stretch = np.zeros((0, 3, 3))
        if self.scl_tracks:
            at_f, factors = _vectors(self.scl_tracks, rows)
            counts = [len(t.axes) for _, t in self.scl_tracks]
            axq = am.quat_from_matrix(np.concatenate([t.axes for _, t in self.scl_tracks]),
                                      _starts(counts))
            at, v = _interpolate(self.scl_tracks, rows, axq, quaternions=True)
            axes = np.empty((rows.n, 4))
            axes[at] = v
            full = np.empty((rows.n, 3))
            full[at_f] = factors
            self.scl_at = at
            self.stretch = am.scale_matrix(full[at], am.matrix_from_quat(axes[at]))


def local_matrices(nodes: Sequence[Node], times: Sequence[np.ndarray], start: float,
                   static: np.ndarray | None = None,
                   evaluated: Evaluated | None = None) -> np.ndarray:
    """Max parent-relative matrices of every node at its ``times`` (ticks), stacked in
    node order: (sum of len(times), 4, 4). ``static``: the NODE_TM poses (N, 4, 4) that
    untracked parts keep (default: each node's ``local_max()``); ``evaluated``: the
    tracks already evaluated at these rows (:class:`Evaluated`)."""
    ev = evaluated if evaluated is not None else Evaluated(nodes, times)
    rows, owner = ev.rows, ev.owner
    if static is None:
        static = Node.local_max_many(nodes)
    p_static, q_static, pos_static, sign = _static_parts(static)
    pos = pos_static[owner]
    pos[ev.pos_at] = ev.pos
    stretch = p_static[owner]
    stretch[ev.scl_at] = sign[owner[ev.scl_at], None, None] * ev.stretch
    rot = q_static[owner]
    rot[ev.rot_at] = ev.rot_mats

    # Before a late first key, each channel blends from the NODE_TM pose to that key.
    late = _late(ev, start)
    for k, t, a in late["pos"]:
        _blend(rows, k, a, pos, lambda a, k=k, t=t: pos_static[k] + a[:, None] * (
            t.values[0] - pos_static[k]))
    if late["rot"]:
        q_pose = am.quat_from_matrix(q_static, np.arange(len(nodes)))
        for k, t, a in late["rot"]:
            _blend(rows, k, a, rot, lambda a, k=k: am.matrix_from_quat(am.slerp(
                np.broadcast_to(q_pose[k], (len(a), 4)),
                np.broadcast_to(ev.rot_q[k][0], (len(a), 4)), a)))
    for k, t, a in late["scale"]:
        first = sign[k] * am.scale_matrix(t.values[0], t.axes[0])
        _blend(rows, k, a, stretch, lambda a, k=k, first=first: p_static[k] + a[
            :, None, None] * (first - p_static[k]))

    out = np.zeros((rows.n, 4, 4))
    out[:, :3, :3] = smallmat.mul(stretch, rot)
    out[:, 3, :3] = pos
    out[:, 3, 3] = 1.0
    return out


def _late(ev: Evaluated, start: float) -> dict[str, list[tuple[int, am.Track, np.ndarray]]]:
    """The blend weights of the tracks whose first key comes after ``start``."""
    return {name: [(k, t, a) for k, t in tracks
                   if t.times[0] > start and (a := _lead(t, ev.rows.times[k], start)) is not None]
            for name, tracks in (("pos", ev.pos_tracks), ("rot", ev.rot_tracks),
                                 ("scale", ev.scl_tracks))}


def _vectors(tracks: list[tuple[int, am.Track]], rows: _Rows) -> tuple[np.ndarray, np.ndarray]:
    """Positions or scale factors of ``tracks`` at their nodes' rows: the row indices and
    the values there; sampled and linear tracks together, the others one by one."""
    fast = [(k, t) for k, t in tracks if _linear(t)]
    slow = [(k, t) for k, t in tracks if not _linear(t)]
    at, values = [], []
    if fast:
        a, v = _interpolate(fast, rows, [t.values for _, t in fast], quaternions=False)
        at.append(a)
        values.append(v)
    for k, t in slow:
        at.append(np.arange(rows.offsets[k], rows.offsets[k + 1]))
        values.append(am.eval_vector(t, t.values, rows.times[k]))
    if not at:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    return np.concatenate(at), np.concatenate(values)


def _blend(rows: _Rows, k: int, a: np.ndarray, target: np.ndarray, value) -> None:  # type: ignore[no-untyped-def]
    """Overwrite node ``k``'s rows before the track's late first key with ``value(a)``
    (``a``: :func:`_lead`'s weights)."""
    early = ~np.isnan(a)
    if early.any():
        idx = np.arange(rows.offsets[k], rows.offsets[k + 1])[early]
        target[idx] = value(a[early])
