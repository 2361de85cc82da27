"""Angles and the body landmarks: one definition for the renderer's truth, the tracker and the metrics.

The landmarks (``docs/architecture.md``), for a midline given from the nose (first point) to the tail
tip (last point), in any Cartesian frame whose ``y`` lies to the right of ``x`` as the tank's does:

- **nose**: the first point; **tail tip**: the last point;
- **mid-body**: the point at half the arc length from the nose (:data:`MID_BODY_FRACTION`);
- **P75**: the point at 0.75 of the arc length (:data:`TAIL_SEGMENT_FRACTION`), the start of the tail
  segment;
- **heading**: the angle of the vector mid-body -> nose against ``+x``, towards ``+y`` [rad] (the paper,
  section IV.B: "a line between the nose and mid body");
- **tail angle**: ``wrap(heading - angle(P75 - tail))``: from the tail segment's line (reversed) to the
  body line, positive when the tail tip lies to starboard (``+y`` side) [rad].

Angles are wrapped to ``[-pi, pi)`` by :func:`wrap_angle`; a heading series is made continuous by
:func:`unwrap_angle`, which skips NaN gaps.

The mid-body of a swimming body sways sideways at the tail-beat frequency (the head recoil yaws the
body about its centre of mass, and the point at half the length lies behind it: about 1 % of the body
length for the paper's robot at a strong beat), in the truth as in a track. :func:`beat_average` gives
the sway-free **beat-averaged mid-body**: the same landmark averaged over one tail-beat period, centred
on each sample, applied the same way to the renderer's truth and to tracks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "MID_BODY_FRACTION",
    "TAIL_SEGMENT_FRACTION",
    "Landmarks",
    "beat_average",
    "body_axis_point",
    "heading_angle",
    "landmark_arrays",
    "landmarks",
    "point_at_arc_fraction",
    "points_at_arc_fraction",
    "tail_angle",
    "unwrap_angle",
    "wrap_angle",
]

#: The mid-body lies at this fraction of the arc length from the nose.
MID_BODY_FRACTION = 0.5
#: The tail segment runs from this fraction of the arc length to the tail tip.
TAIL_SEGMENT_FRACTION = 0.75


def wrap_angle(angle: ArrayLike) -> np.ndarray | float:
    """Wrap angles [rad] into ``[-pi, pi)`` (a float for a scalar, an array otherwise; NaN stays NaN)."""
    out = (np.asarray(angle, dtype=float) + math.pi) % (2 * math.pi) - math.pi
    return float(out) if out.ndim == 0 else out


def unwrap_angle(angle: ArrayLike) -> np.ndarray:
    """Make an angle series continuous across NaN gaps [rad].

    The finite samples are unwrapped in order as one sequence (:func:`numpy.unwrap`): a jump of more
    than pi between two consecutive finite samples, across a gap or not, is taken as a wrap. Non-finite
    samples stay NaN; the first finite sample keeps its value.
    """
    a = np.asarray(angle, dtype=float)
    out = np.full(a.shape, np.nan)
    finite = np.isfinite(a)
    if finite.any():
        out[finite] = np.unwrap(a[finite])
    return out


def heading_angle(nose: ArrayLike, mid: ArrayLike) -> np.ndarray | float:
    """Heading: the angle of mid -> nose against ``+x`` towards ``+y`` [rad], in ``(-pi, pi]``.

    ``nose`` and ``mid`` are points ``(..., 2)``; NaN where either is NaN.
    """
    n, m = np.asarray(nose, dtype=float), np.asarray(mid, dtype=float)
    out = np.arctan2(n[..., 1] - m[..., 1], n[..., 0] - m[..., 0])
    return float(out) if np.ndim(out) == 0 else out


def tail_angle(heading: ArrayLike, p75: ArrayLike, tail: ArrayLike) -> np.ndarray | float:
    """Tail angle ``wrap(heading - angle(P75 - tail))`` [rad], positive with the tail tip to starboard."""
    p, t = np.asarray(p75, dtype=float), np.asarray(tail, dtype=float)
    back = np.arctan2(p[..., 1] - t[..., 1], p[..., 0] - t[..., 0])
    return wrap_angle(np.asarray(heading, dtype=float) - back)


def points_at_arc_fraction(lines: ArrayLike, fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """The points at ``fraction`` of each polyline's arc length from its first point, and the lengths.

    Parameters
    ----------
    lines : array_like, shape (N, K, 2) or (K, 2)
        Polylines (K >= 2 points each); a polyline with any NaN gives NaN.
    fraction : float
        Fraction of the arc length, in [0, 1].

    Returns
    -------
    points : ndarray, shape (N, 2) or (2,)
    lengths : ndarray, shape (N,) or ()
        Arc length of each polyline (NaN for a polyline with NaN points).
    """
    pts = np.asarray(lines, dtype=float)
    single = pts.ndim == 2
    if single:
        pts = pts[None]
    step = np.diff(pts, axis=1)
    seg = np.hypot(step[..., 0], step[..., 1])
    cum = np.zeros(pts.shape[:2])
    cum[:, 1:] = np.cumsum(seg, axis=1)
    total = cum[:, -1]
    ok = np.isfinite(total)
    target = fraction * np.where(ok, total, 0.0)
    n_seg = pts.shape[1] - 1
    k = np.clip((np.where(ok[:, None], cum, np.inf) <= target[:, None]).sum(axis=1) - 1, 0, n_seg - 1)
    rows = np.arange(pts.shape[0])
    c0, c1 = cum[rows, k], cum[rows, k + 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(c1 > c0, (target - c0) / np.where(c1 > c0, c1 - c0, 1.0), 0.0)
    point = pts[rows, k] + w[:, None] * (pts[rows, k + 1] - pts[rows, k])
    point[~ok] = np.nan
    if single:
        return point[0], total[0]
    return point, total


def point_at_arc_fraction(midline: ArrayLike, fraction: float) -> np.ndarray:
    """The point at ``fraction`` of one polyline's arc length from its first point, shape (2,)."""
    return points_at_arc_fraction(midline, fraction)[0]


@dataclass(frozen=True)
class Landmarks:
    """Body landmarks of one frame (metres or pixels, as the midline given).

    Attributes
    ----------
    nose, mid, tail : ndarray, shape (2,)
        Front tip of the midline, the point at half the arc length, the tail tip.
    heading : float
        Angle of mid -> nose against ``+x`` towards ``+y`` [rad], in ``[-pi, pi)``.
    tail_angle : float
        ``wrap(heading - angle(P75 - tail))`` [rad], positive with the tail tip to starboard.
    """

    nose: np.ndarray
    mid: np.ndarray
    tail: np.ndarray
    heading: float
    tail_angle: float


def landmark_arrays(lines: ArrayLike) -> dict[str, np.ndarray]:
    """The landmarks of many midlines (nose first): the one definition, vectorised.

    Parameters
    ----------
    lines : array_like, shape (N, K, 2)
        Midlines from the nose to the tail tip; rows with NaN give NaN landmarks.

    Returns
    -------
    dict
        ``nose``, ``mid``, ``p75``, ``tail`` (N, 2); ``length`` (N,) the arc length; ``heading`` (N,)
        in ``(-pi, pi]`` (not unwrapped) and ``tail_angle`` (N,) in ``[-pi, pi)`` [rad].
    """
    pts = np.asarray(lines, dtype=float)
    mid, length = points_at_arc_fraction(pts, MID_BODY_FRACTION)
    p75, _ = points_at_arc_fraction(pts, TAIL_SEGMENT_FRACTION)
    nose, tail = pts[:, 0].copy(), pts[:, -1].copy()
    bad = ~np.isfinite(length)
    nose[bad] = np.nan
    tail[bad] = np.nan
    heading = np.asarray(heading_angle(nose, mid), dtype=float)
    return {
        "nose": nose,
        "mid": mid,
        "p75": p75,
        "tail": tail,
        "length": length,
        "heading": heading,
        "tail_angle": np.asarray(tail_angle(heading, p75, tail), dtype=float),
    }


def landmarks(midline: ArrayLike) -> Landmarks:
    """Landmarks of one midline (nose first, tail tip last); see the module docstring.

    Parameters
    ----------
    midline : array_like, shape (n, 2)
        Midline points in any Cartesian frame with ``y`` to the right of ``x``.
    """
    marks = landmark_arrays(np.asarray(midline, dtype=float)[None])
    return Landmarks(
        nose=marks["nose"][0],
        mid=marks["mid"][0],
        tail=marks["tail"][0],
        heading=float(wrap_angle(marks["heading"][0])),
        tail_angle=float(marks["tail_angle"][0]),
    )


def body_axis_point(
    x: ArrayLike, y: ArrayLike, psi: ArrayLike, behind_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """A point on the body axis ``behind_m`` behind ``(x, y)`` for heading ``psi`` (rigid body) [m].

    Used to compare a model's centre of mass with a tracked mid-body: the mid-body of a straight body
    lies ``0.5 L - cg_from_nose`` behind the centre of mass.
    """
    psi_a = np.asarray(psi, dtype=float)
    return (
        np.asarray(x, dtype=float) - behind_m * np.cos(psi_a),
        np.asarray(y, dtype=float) - behind_m * np.sin(psi_a),
    )


def beat_average(t: ArrayLike, values: ArrayLike, period_s: float | None) -> np.ndarray:
    """Average of a sampled series over one period centred on each sample (the beat-averaged landmark).

    The series is treated as piecewise linear between samples and averaged exactly over
    ``[t - period / 2, t + period / 2]``, so a sinusoid of that period (and its harmonics) averages out
    whatever the frame rate. Samples closer than half a period to an end or to a NaN gap are NaN.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, increasing [s].
    values : array_like, shape (N,) or (N, 2)
        The series (a coordinate, or points).
    period_s : float or None
        The tail-beat period [s]; None or not positive: the series is returned unchanged.
    """
    tt = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    if period_s is None or not (math.isfinite(period_s) and period_s > 0):
        return v.copy()
    flat = v.reshape(v.shape[0], -1)
    out = np.full(flat.shape, np.nan)
    half = 0.5 * float(period_s)
    ok = np.all(np.isfinite(flat), axis=1) & np.isfinite(tt)
    for col in range(flat.shape[1]):
        y = flat[:, col]
        # runs of finite samples, each averaged on its own
        idx = np.flatnonzero(ok)
        if idx.size < 2:
            continue
        breaks = np.flatnonzero(np.diff(idx) > 1)
        for run in np.split(idx, breaks + 1):
            if run.size < 2:
                continue
            tr, yr = tt[run], y[run]
            cum = np.concatenate([[0.0], np.cumsum(0.5 * (yr[1:] + yr[:-1]) * np.diff(tr))])

            def integral(x: np.ndarray, tr: np.ndarray = tr, yr: np.ndarray = yr, cum: np.ndarray = cum) -> np.ndarray:
                k = np.clip(np.searchsorted(tr, x, side="right") - 1, 0, tr.size - 2)
                dt = x - tr[k]
                slope = (yr[k + 1] - yr[k]) / (tr[k + 1] - tr[k])
                return cum[k] + yr[k] * dt + 0.5 * slope * dt * dt

            inside = (tr - half >= tr[0] - 1e-12) & (tr + half <= tr[-1] + 1e-12)
            a, b = tr[inside] - half, tr[inside] + half
            out[run[inside], col] = (integral(b) - integral(a)) / (2 * half)
    return out.reshape(v.shape)
