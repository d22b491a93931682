"""Max controller math for the animation plugin: key rows -> values at any tick.

Facts relied on (docs/format-notes.md ASE §6, §10):

- Matrices are row vectors (``p' = p @ M``). An ASE axis-angle ``(axis, angle)`` is the
  row-vector matrix equal to the standard right-handed ``R(axis, angle)`` (Max's
  left-handed sense), so :func:`axis_angle_matrix` is the textbook formula, unchanged.
- Rotation keys of every controller kind are increments: ``A_0 = I``,
  ``A_k = A_{k-1} @ M(axis_k, angle_k)`` (verified on 4 target cameras).
- Position and scale keys are absolute, in parent space. A scale value ``(s, axis, angle)``
  stretches by ``s`` along the axes of the scale-axis rotation ``U``: ``U^T diag(s) U`` with
  ``U`` the row-vector matrix of the scale axis.
- Bezier tangents (``IBezPoint3Key.intan/outtan``, Max SDK) are slopes in value per tick,
  handles one third of the way to the neighbouring key; so a segment is a cubic Hermite
  with slopes ``outtan_i`` and ``intan_{i+1}`` (per tick). Out type "step" (flags bits
  10-12 == 2) or in type step (bits 7-9) holds the value until the next key.
- TCB keys are Kochanek-Bartels splines (tension, continuity, bias) with the classic
  3DS ease-in/ease-out time warp; ease values above 1 are read as Max's 0..50 UI range.

Quaternions here are (w, x, y, z) of the *column-vector* form of a row-vector matrix
(i.e. of its transpose); interpolation only needs a consistent mapping.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# -- rotations ---------------------------------------------------------------------------


def axis_angle_matrix(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(K, 3) axes, (K,) angles -> (K, 3, 3) row-vector matrices = standard R(axis, angle)."""
    axis = np.asarray(axis, dtype=np.float64).reshape(-1, 3)
    angle = np.asarray(angle, dtype=np.float64).reshape(-1)
    norm = np.linalg.norm(axis, axis=1)
    unit = np.where(norm[:, None] > 1e-12, axis / np.maximum(norm, 1e-12)[:, None], [0, 0, 1.0])
    angle = np.where(norm > 1e-12, angle, 0.0)
    x, y, z = unit.T
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    return np.stack([
        np.stack([c + x * x * t, x * y * t - z * s, x * z * t + y * s], axis=-1),
        np.stack([x * y * t + z * s, c + y * y * t, y * z * t - x * s], axis=-1),
        np.stack([x * z * t - y * s, y * z * t + x * s, c + z * z * t], axis=-1),
    ], axis=1)


def accumulate(increments: np.ndarray) -> np.ndarray:
    """(K, 3, 3) increments -> (K, 3, 3) orientations ``A_k = A_{k-1} @ M_k``."""
    out = np.empty_like(increments)
    acc = np.eye(3)
    for k, m in enumerate(increments):
        acc = acc @ m
        out[k] = acc
    return out


def quat_from_matrix(m: np.ndarray) -> np.ndarray:
    """(K, 3, 3) row-vector rotations -> (K, 4) unit quaternions (w, x, y, z), sign-continuous."""
    r = np.swapaxes(np.asarray(m, dtype=np.float64), -1, -2)  # column-vector form
    out = np.empty((r.shape[0], 4))
    for k, a in enumerate(r):
        tr = a[0, 0] + a[1, 1] + a[2, 2]
        if tr > 0:
            s = np.sqrt(tr + 1.0) * 2
            q = [0.25 * s, (a[2, 1] - a[1, 2]) / s, (a[0, 2] - a[2, 0]) / s, (a[1, 0] - a[0, 1]) / s]
        elif a[0, 0] > a[1, 1] and a[0, 0] > a[2, 2]:
            s = np.sqrt(1.0 + a[0, 0] - a[1, 1] - a[2, 2]) * 2
            q = [(a[2, 1] - a[1, 2]) / s, 0.25 * s, (a[0, 1] + a[1, 0]) / s, (a[0, 2] + a[2, 0]) / s]
        elif a[1, 1] > a[2, 2]:
            s = np.sqrt(1.0 + a[1, 1] - a[0, 0] - a[2, 2]) * 2
            q = [(a[0, 2] - a[2, 0]) / s, (a[0, 1] + a[1, 0]) / s, 0.25 * s, (a[1, 2] + a[2, 1]) / s]
        else:
            s = np.sqrt(1.0 + a[2, 2] - a[0, 0] - a[1, 1]) * 2
            q = [(a[1, 0] - a[0, 1]) / s, (a[0, 2] + a[2, 0]) / s, (a[1, 2] + a[2, 1]) / s, 0.25 * s]
        out[k] = q
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    for k in range(1, len(out)):  # shortest path between neighbours
        if np.dot(out[k], out[k - 1]) < 0:
            out[k] = -out[k]
    return out


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """(K, 4) quaternions -> (K, 3, 3) row-vector rotations (inverse of quat_from_matrix)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    col = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)
    return np.swapaxes(col, -1, -2)


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


def _qconj(a: np.ndarray) -> np.ndarray:
    return np.array([a[0], -a[1], -a[2], -a[3]])


def _qlog(a: np.ndarray) -> np.ndarray:
    v = a[1:]
    n = np.linalg.norm(v)
    if n < 1e-12:
        return np.zeros(3)
    return v / n * np.arctan2(n, a[0])


def _qexp(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    if n < 1e-12:
        return np.array([1.0, 0, 0, 0])
    return np.concatenate([[np.cos(n)], np.sin(n) * v / n])


def slerp(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    d = float(np.dot(a, b))
    if d < 0:
        b, d = -b, -d
    if d > 1 - 1e-12:
        q = a + u * (b - a)
        return q / np.linalg.norm(q)
    th = np.arccos(min(d, 1.0))
    return (np.sin((1 - u) * th) * a + np.sin(u * th) * b) / np.sin(th)


# -- tracks ------------------------------------------------------------------------------


@dataclass(slots=True)
class Track:
    """One PRS sub-controller: key times (ticks) and absolute values.

    ``values``: (K, 3) positions; (K, 3, 3) accumulated orientations; (K, 3) scale factors
    with ``axes`` (K, 3, 3) scale-axis rotations. ``interp``: "sample", "linear",
    "bezier", "tcb". ``tangents``: (K, 2, 3) Bezier in/out slopes per tick, ``flags`` (K,)
    ints; ``tcb``: (K, 5) tension, continuity, bias, ease in, ease out.
    """

    channel: str  # "pos" | "rot" | "scale"
    interp: str
    times: np.ndarray
    values: np.ndarray
    axes: np.ndarray | None = None
    tangents: np.ndarray | None = None
    flags: np.ndarray | None = None
    tcb: np.ndarray | None = None
    line: int = 0
    extra: dict = field(default_factory=dict)

    @property
    def dense(self) -> bool:
        """True if Maya's linear interpolation between keys is not Max's curve."""
        return self.interp in ("bezier", "tcb") or (self.interp == "linear" and self.channel == "rot")


def _segment(times: np.ndarray, t: float) -> tuple[int, float]:
    i = int(np.searchsorted(times, t, side="right")) - 1
    i = min(max(i, 0), len(times) - 2)
    dt = times[i + 1] - times[i]
    return i, (t - times[i]) / dt if dt > 0 else 0.0


def _ease(u: float, ease_out: float, ease_in: float) -> float:
    """3DS time warp of a TCB segment: ``ease_out`` of the first key, ``ease_in`` of the next."""
    a, b = _ease_value(ease_out), _ease_value(ease_in)
    s = a + b
    if s <= 0:
        return u
    if s > 1:
        a, b = a / s, b / s
    k = 1.0 / (2.0 - a - b)
    if u < a:
        return k / a * u * u
    if u < 1.0 - b:
        return k * (2 * u - a)
    u = 1.0 - u
    return 1.0 - k / b * u * u


def _ease_value(e: float) -> float:
    e = max(float(e), 0.0)
    return e / 50.0 if e > 1.0 else e


def _kb_tangents(times: np.ndarray, vals: np.ndarray, tcb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kochanek-Bartels incoming/outgoing tangents per key, in value per segment, scaled
    for unequal key spacing (the usual 2*dt/(dt_prev+dt_next) adjustment)."""
    k = len(times)
    tin = np.zeros_like(vals)
    tout = np.zeros_like(vals)
    for i in range(k):
        t, c, b = tcb[i, 0], tcb[i, 1], tcb[i, 2]
        if i == 0 or i == k - 1:
            if k > 1:
                j = 1 if i == 0 else k - 1
                d = (vals[j] - vals[j - 1]) * (1 - t)
                tin[i] = tout[i] = d
            continue
        d0 = vals[i] - vals[i - 1]
        d1 = vals[i + 1] - vals[i]
        out_t = (1 - t) * (1 + c) * (1 + b) / 2 * d0 + (1 - t) * (1 - c) * (1 - b) / 2 * d1
        in_t = (1 - t) * (1 - c) * (1 + b) / 2 * d0 + (1 - t) * (1 + c) * (1 - b) / 2 * d1
        dp, dn = times[i] - times[i - 1], times[i + 1] - times[i]
        tin[i] = in_t * 2 * dp / (dp + dn)
        tout[i] = out_t * 2 * dn / (dp + dn)
    return tin, tout


def _hermite(p0, p1, m0, m1, u):
    u2, u3 = u * u, u * u * u
    return ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1
            + (u3 - u2) * m1)


def is_step(flags: np.ndarray | None, i: int) -> bool:
    if flags is None:
        return False
    out_type = (int(flags[i]) >> 10) & 7
    in_type = (int(flags[i + 1]) >> 7) & 7
    return out_type == 2 or in_type == 2


def eval_vector(track: Track, values: np.ndarray, t: float) -> np.ndarray:
    """Position or scale factors (or any (K, n) values of ``track``) at tick ``t``."""
    times = track.times
    if len(times) == 1 or t <= times[0]:
        return values[0].copy()
    if t >= times[-1]:
        return values[-1].copy()
    i, u = _segment(times, t)
    if track.interp in ("sample", "linear"):
        return values[i] + u * (values[i + 1] - values[i])
    dt = times[i + 1] - times[i]
    if track.interp == "bezier" and track.tangents is not None and values.shape[1] == 3:
        if is_step(track.flags, i):
            return values[i].copy()
        return _hermite(values[i], values[i + 1], track.tangents[i, 1] * dt,
                        track.tangents[i + 1, 0] * dt, u)
    if track.interp == "tcb" and track.tcb is not None:
        key = "kb" if values is track.values else "kb-other"
        if key not in track.extra:
            track.extra[key] = _kb_tangents(times, values, track.tcb)
        tin, tout = track.extra[key]
        u = _ease(u, track.tcb[i, 4], track.tcb[i + 1, 3])
        return _hermite(values[i], values[i + 1], tout[i], tin[i + 1], u)
    return values[i] + u * (values[i + 1] - values[i])


def eval_rotation(track: Track, quats: np.ndarray, t: float) -> np.ndarray:
    """Orientation quaternion of a rotation track (or scale axes) at tick ``t``."""
    times = track.times
    if len(times) == 1 or t <= times[0]:
        return quats[0].copy()
    if t >= times[-1]:
        return quats[-1].copy()
    i, u = _segment(times, t)
    if track.interp in ("sample", "linear") or len(times) < 3:
        return slerp(quats[i], quats[i + 1], u)
    # TCB (and Bezier rotation, which the exporter writes without tangents: treated as
    # TCB 0/0/0, i.e. Catmull-Rom) via squad with Kochanek-Bartels inner quaternions.
    tcb = track.tcb if track.tcb is not None else np.zeros((len(times), 5))
    inner = track.extra.get("squad")
    if inner is None:
        inner = _squad_inner(times, quats, tcb)
        track.extra["squad"] = inner
    if track.interp == "tcb":
        u = _ease(u, tcb[i, 4], tcb[i + 1, 3])
    a, b = inner[i][1], inner[i + 1][0]
    q = slerp(slerp(quats[i], quats[i + 1], u), slerp(a, b, u), 2 * u * (1 - u))
    return q / np.linalg.norm(q)


def _squad_inner(times: np.ndarray, q: np.ndarray, tcb: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """(incoming, outgoing) squad control quaternions of every key (KB tangents in log space)."""
    k = len(q)
    out = []
    for i in range(k):
        if i == 0 or i == k - 1:
            out.append((q[i], q[i]))
            continue
        t, c, b = tcb[i, 0], tcb[i, 1], tcb[i, 2]
        g0 = _qlog(_qmul(_qconj(q[i - 1]), q[i]))
        g1 = _qlog(_qmul(_qconj(q[i]), q[i + 1]))
        dp, dn = times[i] - times[i - 1], times[i + 1] - times[i]
        ts = ((1 - t) * (1 + c) * (1 + b) / 2 * g0 + (1 - t) * (1 - c) * (1 - b) / 2 * g1) \
            * 2 * dn / (dp + dn)
        td = ((1 - t) * (1 - c) * (1 + b) / 2 * g0 + (1 - t) * (1 + c) * (1 - b) / 2 * g1) \
            * 2 * dp / (dp + dn)
        a_in = _qmul(q[i], _qexp((g0 - td) * 0.5))
        a_out = _qmul(q[i], _qexp((ts - g1) * 0.5))
        out.append((a_in, a_out))
    return out


def scale_matrix(factors: np.ndarray, axis_rot: np.ndarray) -> np.ndarray:
    """Scale ``factors`` (3,) along the axes of row-vector rotation ``axis_rot`` (3, 3)."""
    return axis_rot.T @ np.diag(factors) @ axis_rot


# -- matrices -> Maya channels -------------------------------------------------------------


def unwrap_euler(angles: np.ndarray, seed: np.ndarray | None = None) -> np.ndarray:
    """Euler filter for xyz angles in degrees (K, 3): pick, per key, the equivalent triple
    (``(x, y, z)`` or ``(x+180, 180-y, z+180)``, each shifted by whole turns) nearest the
    previous key, so curves never jump by 360 or flip at +-180 and full turns accumulate."""
    out = np.array(angles, dtype=np.float64)
    prev = seed if seed is not None else None
    for k in range(len(out)):
        a = out[k]
        cands = (a, np.array([a[0] + 180.0, 180.0 - a[1], a[2] + 180.0]))
        if prev is None:
            best = min(cands, key=lambda c: float(np.abs(_wrap(c)).sum()))
            best = _wrap(best)
        else:
            shifted = [c + 360.0 * np.round((prev - c) / 360.0) for c in cands]
            best = min(shifted, key=lambda c: float(np.abs(c - prev).sum()))
        out[k] = best
        prev = best
    return out


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + 180.0) % 360.0 - 180.0
