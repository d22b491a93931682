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

from sceneconv.plugin import smallmat, trig

# -- rotations ---------------------------------------------------------------------------


def axis_angle_matrix(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(K, 3) axes, (K,) angles -> (K, 3, 3) row-vector matrices = standard R(axis, angle)."""
    axis = np.asarray(axis, dtype=np.float64).reshape(-1, 3)
    angle = np.asarray(angle, dtype=np.float64).reshape(-1)
    norm = smallmat.norm(axis)
    unit = np.where(norm[:, None] > 1e-12, axis / np.maximum(norm, 1e-12)[:, None], [0, 0, 1.0])
    angle = np.where(norm > 1e-12, angle, 0.0)
    x, y, z = unit.T
    c, s = trig.cos(angle), trig.sin(angle)
    t = 1.0 - c
    return np.stack([
        np.stack([c + x * x * t, x * y * t - z * s, x * z * t + y * s], axis=-1),
        np.stack([x * y * t + z * s, c + y * y * t, y * z * t - x * s], axis=-1),
        np.stack([x * z * t - y * s, y * z * t + x * s, c + z * z * t], axis=-1),
    ], axis=1)


def accumulate(increments: np.ndarray, starts: np.ndarray | None = None) -> np.ndarray:
    """(K, 3, 3) increments -> (K, 3, 3) orientations ``A_k = A_{k-1} @ M_k``, restarting
    at each index of ``starts`` (several tracks' keys, concatenated; default: one track).

    A parallel prefix product (log2 K batched matmuls instead of K small ones): after the
    pass with ``step``, ``out[k]`` is the product of ``M_{k-2*step+1} .. M_k`` (never
    reaching back past its track's first key)."""
    out = np.array(increments, dtype=np.float64)
    n = len(out)
    first = np.zeros(n, dtype=np.int64)
    if starts is not None and len(starts):
        first[np.asarray(starts)] = np.asarray(starts)
        first = np.maximum.accumulate(first)
    k = np.arange(n)
    step = 1
    while step < n:
        reach = k[step:] - step >= first[step:]
        if not reach.any():
            break
        # one product over the whole stack (cheaper than gathering the rows that reach)
        product = smallmat.mul(out[:-step], out[step:])
        out[step:][reach] = product[reach]
        step *= 2
    return out


def quat_from_matrix(m: np.ndarray, starts: np.ndarray | None = None) -> np.ndarray:
    """(K, 3, 3) row-vector rotations -> (K, 4) unit quaternions (w, x, y, z), sign-continuous
    within each track (``starts``: where the concatenated tracks begin; default one track).

    Shepperd's method: of the four formulas, the one whose divisor is largest (the trace,
    or the largest diagonal element) is used for each matrix."""
    a = np.swapaxes(np.asarray(m, dtype=np.float64), -1, -2)  # column-vector form
    d0, d1, d2 = a[:, 0, 0], a[:, 1, 1], a[:, 2, 2]
    tr = d0 + d1 + d2
    which = np.where(tr > 0, 0, np.where((d0 > d1) & (d0 > d2), 1, np.where(d1 > d2, 2, 3)))
    root = np.stack([tr + 1.0, 1.0 + d0 - d1 - d2, 1.0 + d1 - d0 - d2, 1.0 + d2 - d0 - d1], 1)
    s = np.sqrt(np.take_along_axis(root, which[:, None], 1)[:, 0]) * 2
    xy, yx = a[:, 0, 1], a[:, 1, 0]
    xz, zx = a[:, 0, 2], a[:, 2, 0]
    yz, zy = a[:, 1, 2], a[:, 2, 1]
    q = np.stack([
        np.stack([0.25 * s, (zy - yz) / s, (xz - zx) / s, (yx - xy) / s], 1),
        np.stack([(zy - yz) / s, 0.25 * s, (xy + yx) / s, (xz + zx) / s], 1),
        np.stack([(xz - zx) / s, (xy + yx) / s, 0.25 * s, (yz + zy) / s], 1),
        np.stack([(yx - xy) / s, (xz + zx) / s, (yz + zy) / s, 0.25 * s], 1),
    ], 1)
    out = q[np.arange(len(q)), which]
    out /= smallmat.norm(out, keepdims=True)
    # Shortest path between neighbours: flip where the running sign says so.
    if len(out) > 1:
        turn = np.ones(len(out))
        turn[1:] = np.where((out[1:] * out[:-1]).sum(axis=1) < 0, -1.0, 1.0)
        sign = np.cumprod(turn)
        if starts is not None and len(starts):
            # restart at each track: divide by the sign reached at its first key (+-1)
            owner = np.zeros(len(out), dtype=np.int64)
            owner[np.asarray(starts)] = np.asarray(starts)
            sign = sign / sign[np.maximum.accumulate(owner)]
        out *= sign[:, None]
    return out


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """(K, 4) quaternions -> (K, 3, 3) row-vector rotations (inverse of quat_from_matrix)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / smallmat.norm(q, keepdims=True)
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
    n = float(smallmat.norm(v))
    if n < 1e-12:
        return np.zeros(3)
    return v / n * trig.arctan2(n, a[0])


def _qexp(v: np.ndarray) -> np.ndarray:
    n = float(smallmat.norm(v))
    if n < 1e-12:
        return np.array([1.0, 0, 0, 0])
    return np.concatenate([[trig.cos(n)], trig.sin(n) * v / n])


def slerp(a: np.ndarray, b: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Spherical interpolation of quaternion rows ``a``, ``b`` (M, 4) by ``u`` (M,), along
    the shorter arc (nearly equal rows: normalised linear interpolation)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)[:, None]
    d = (a * b).sum(axis=1)
    b = np.where((d < 0)[:, None], -b, b)
    d = np.abs(d)
    near = (d > 1 - 1e-12)[:, None]
    lerp = a + u * (b - a)
    lerp = lerp / smallmat.norm(lerp, keepdims=True)
    th = trig.arccos(np.minimum(d, 1.0))[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        arc = (trig.sin((1 - u) * th) * a + trig.sin(u * th) * b) / trig.sin(th)
    return np.where(near, lerp, arc)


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
    #: Key rows still to convert (rotation increments, or scale axes), as axis x, y, z,
    #: angle: :func:`~.evaluate.finish_tracks` turns them into values/axes.
    pending: np.ndarray | None = None

    @property
    def dense(self) -> bool:
        """True if Maya's linear interpolation between keys is not Max's curve (keyed
        scales along a turned axis included: Maya interpolates their shear linearly)."""
        return self.interp in ("bezier", "tcb") or (self.interp == "linear" and (
            self.channel == "rot" or "stretch" in self.extra))


def _segment(times: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For ticks ``t`` inside the key range: the segment index and the fraction within it."""
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    dt = times[i + 1] - times[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(dt > 0, (t - times[i]) / dt, 0.0)
    return i, u


def _ease(u: np.ndarray, ease_out: np.ndarray, ease_in: np.ndarray) -> np.ndarray:
    """3DS time warp of TCB segments: ``ease_out`` of the first key, ``ease_in`` of the next."""
    a, b = _ease_value(ease_out), _ease_value(ease_in)
    total = a + b
    over = total > 1
    a = np.where(over, a / np.where(over, total, 1), a)
    b = np.where(over, b / np.where(over, total, 1), b)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = 1.0 / (2.0 - a - b)
        rise = k / a * u * u
        flat = k * (2 * u - a)
        v = 1.0 - u
        fall = 1.0 - k / b * v * v
    warped = np.where(u < a, rise, np.where(u < 1.0 - b, flat, fall))
    return np.where(total <= 0, u, warped)


def _ease_value(e: np.ndarray) -> np.ndarray:
    e = np.maximum(np.asarray(e, dtype=np.float64), 0.0)
    return np.where(e > 1.0, e / 50.0, e)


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


def _split(times: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ticks at or before the first key, at or after the last, and in between."""
    before = t <= times[0]
    after = ~before & (t >= times[-1])
    return before, after, ~(before | after)


def _held(times: np.ndarray, values: np.ndarray, t: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray]:
    """The result array with the held values filled in (the first key's before it, the last
    key's after it), and for the ticks in between: their mask (None: there are none to
    interpolate, one key only), segment indices and fractions."""
    out = np.empty((len(t), *values.shape[1:]))
    if len(times) == 1:
        out[:] = values[0]
        return out, None, np.zeros(0, dtype=np.int64), np.zeros(0)
    before, after, mid = _split(times, t)
    out[before] = values[0]
    out[after] = values[-1]
    i, u = _segment(times, t[mid])
    return out, mid, i, u


def eval_vector(track: Track, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Position or scale factors (or any (K, n) values of ``track``) at ticks ``t`` (T,)."""
    times = track.times
    out, mid, i, u = _held(times, values, np.asarray(t, dtype=np.float64))
    if mid is None:
        return out
    v0, v1 = values[i], values[i + 1]
    uu = u[:, None]
    if track.interp == "bezier" and track.tangents is not None and values.shape[1] == 3:
        dt = (times[i + 1] - times[i])[:, None]
        curve = _hermite(v0, v1, track.tangents[i, 1] * dt, track.tangents[i + 1, 0] * dt, uu)
        out[mid] = np.where(_steps(track.flags, i)[:, None], v0, curve)
    elif track.interp == "tcb" and track.tcb is not None:
        key = "kb" if values is track.values else "kb-other"
        if key not in track.extra:
            track.extra[key] = _kb_tangents(times, values, track.tcb)
        tin, tout = track.extra[key]
        w = _ease(u, track.tcb[i, 4], track.tcb[i + 1, 3])[:, None]
        out[mid] = _hermite(v0, v1, tout[i], tin[i + 1], w)
    else:  # sample, linear
        out[mid] = v0 + uu * (v1 - v0)
    return out


def _steps(flags: np.ndarray | None, i: np.ndarray) -> np.ndarray:
    """:func:`is_step` for segments ``i``."""
    if flags is None:
        return np.zeros(len(i), dtype=bool)
    f = flags.astype(np.int64)
    return (((f[i] >> 10) & 7) == 2) | (((f[i + 1] >> 7) & 7) == 2)


def eval_rotation(track: Track, quats: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Orientation quaternions of a rotation track (or scale axes) at ticks ``t`` (T,)."""
    times = track.times
    out, mid, i, u = _held(times, quats, np.asarray(t, dtype=np.float64))
    if mid is None:
        return out
    if track.interp in ("sample", "linear") or len(times) < 3:
        out[mid] = slerp(quats[i], quats[i + 1], u)
        return out
    # TCB (and Bezier rotation, which the exporter writes without tangents: treated as
    # TCB 0/0/0, i.e. Catmull-Rom) via squad with Kochanek-Bartels inner quaternions.
    tcb = track.tcb if track.tcb is not None else np.zeros((len(times), 5))
    inner = track.extra.get("squad")
    if inner is None:
        inner = _squad_inner(times, quats, tcb)
        track.extra["squad"] = inner
    if track.interp == "tcb":
        u = _ease(u, tcb[i, 4], tcb[i + 1, 3])
    a, b = inner[i, 1], inner[i + 1, 0]
    q = slerp(slerp(quats[i], quats[i + 1], u), slerp(a, b, u), 2 * u * (1 - u))
    out[mid] = q / smallmat.norm(q, keepdims=True)
    return out


def _squad_inner(times: np.ndarray, q: np.ndarray, tcb: np.ndarray) -> np.ndarray:
    """(K, 2, 4): incoming and outgoing squad control quaternions of every key (KB
    tangents in log space)."""
    k = len(q)
    out = np.empty((k, 2, 4))
    for i in range(k):
        if i == 0 or i == k - 1:
            out[i] = q[i]
            continue
        t, c, b = tcb[i, 0], tcb[i, 1], tcb[i, 2]
        g0 = _qlog(_qmul(_qconj(q[i - 1]), q[i]))
        g1 = _qlog(_qmul(_qconj(q[i]), q[i + 1]))
        dp, dn = times[i] - times[i - 1], times[i + 1] - times[i]
        ts = ((1 - t) * (1 + c) * (1 + b) / 2 * g0 + (1 - t) * (1 - c) * (1 - b) / 2 * g1) \
            * 2 * dn / (dp + dn)
        td = ((1 - t) * (1 - c) * (1 + b) / 2 * g0 + (1 - t) * (1 + c) * (1 - b) / 2 * g1) \
            * 2 * dp / (dp + dn)
        out[i, 0] = _qmul(q[i], _qexp((g0 - td) * 0.5))
        out[i, 1] = _qmul(q[i], _qexp((ts - g1) * 0.5))
    return out


def scale_matrix(factors: np.ndarray, axis_rot: np.ndarray) -> np.ndarray:
    """Scale ``factors`` (..., 3) along the axes of row-vector rotations ``axis_rot``
    (..., 3, 3): ``U^T diag(s) U``."""
    return smallmat.mul(np.swapaxes(axis_rot, -1, -2) * factors[..., None, :], axis_rot)


# -- matrices -> Maya channels -------------------------------------------------------------


def unwrap_euler(angles: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    """Euler filter for N curves of xyz angles in degrees, (N, K, 3), each starting from
    its ``seeds`` row (N, 3): pick, per key, the equivalent triple (``(x, y, z)`` or
    ``(x+180, 180-y, z+180)``, each shifted by whole turns) nearest the previous key, so
    curves never jump by 360 or flip at +-180 and full turns accumulate. The curves are
    filtered together, key by key (a curve shorter than K may be padded with anything)."""
    out = np.array(angles, dtype=np.float64)
    prev = np.array(seeds, dtype=np.float64)
    flip = np.array([180.0, 180.0, 180.0])
    sign = np.array([1.0, -1.0, 1.0])
    for k in range(out.shape[1]):
        a = out[:, k]
        best = None
        best_d = None
        for c in (a, a * sign + flip):
            shifted = c + 360.0 * np.round((prev - c) / 360.0)
            d = np.abs(shifted - prev).sum(axis=1)
            if best is None:
                best, best_d = shifted, d
            else:  # the first candidate wins a tie
                best = np.where((d < best_d)[:, None], shifted, best)
        out[:, k] = best
        prev = best
    return out
