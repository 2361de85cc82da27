"""Head and tail: link the two ends from frame to frame and decide each segment's nose end."""

from __future__ import annotations

import math

import numpy as np

from thunnus.video.tracking.segmentation import Measurement

__all__ = ["resolve_orientation"]


def _link(prev: np.ndarray, cur: np.ndarray, length: float) -> tuple[int, float]:
    """Relative orientation of two frames from their end points, and how clear it is (0..1).

    Returns (+1 if end A of ``cur`` continues end A of ``prev``, else -1; strength).
    """
    a0, b0 = prev[0], prev[-1]
    a1, b1 = cur[0], cur[-1]
    same = float(np.hypot(*(a1 - a0)) + np.hypot(*(b1 - b0)))
    swap = float(np.hypot(*(a1 - b0)) + np.hypot(*(b1 - a0)))
    strength = min(1.0, abs(swap - same) / max(0.5 * length, 1e-9))
    return (1 if same <= swap else -1), strength


def resolve_orientation(
    measurements: list[Measurement | None], fps: float, length: float
) -> tuple[np.ndarray, np.ndarray]:
    """Choose per frame whether end A is the nose (+1) or end B (-1), and a confidence in [0, 1]."""
    n = len(measurements)
    orient = np.zeros(n, dtype=int)
    conf = np.zeros(n)
    idx = [i for i, m in enumerate(measurements) if m is not None]
    if not idx:
        return orient, conf
    max_gap = max(2, int(round(0.5 * fps)))
    segments: list[list[tuple[int, int, float]]] = []  # (frame, relative sign, link strength)
    current: list[tuple[int, int, float]] = [(idx[0], 1, 1.0)]
    for prev_i, i in zip(idx[:-1], idx[1:]):
        prev_m, m = measurements[prev_i], measurements[i]
        sign, strength = _link(prev_m.polyline, m.polyline, length)  # type: ignore[union-attr]
        if i - prev_i > max_gap or strength < 0.25:
            segments.append(current)
            current = [(i, 1, 1.0)]
        else:
            current.append((i, current[-1][1] * sign, strength))
    segments.append(current)
    for seg in segments:
        frames = np.array([f for f, _, _ in seg])
        rel = np.array([r for _, r, _ in seg], dtype=float)
        strength = np.array([s for _, _, s in seg])
        ev = np.array([measurements[f].width_evidence for f in frames]) * rel  # type: ignore[union-attr]
        total = float(ev.sum())
        # direction of travel: the head end leads (a weak cue; fish can drift or back up)
        centres = np.array([measurements[f].centre for f in frames])  # type: ignore[union-attr]
        heads = np.array(
            [
                measurements[f].polyline[0] if r > 0 else measurements[f].polyline[-1]  # type: ignore[union-attr]
                for f, r in zip(frames, rel)
            ]
        )
        motion = 0.0
        if len(frames) > 2:
            vel = np.gradient(centres, frames, axis=0)
            direc = heads - centres
            direc /= np.maximum(np.hypot(direc[:, 0], direc[:, 1]), 1e-9)[:, None]
            motion = float(np.sum(vel * direc)) / max(length, 1e-9)
        score = total + 0.05 * motion
        choice = 1 if score >= 0 else -1
        seg_conf = 1.0 - math.exp(-abs(score) / 0.1)
        agree = np.sign(ev) * choice >= 0
        frame_conf = seg_conf * np.where(agree, 1.0, 0.6) * np.clip(0.5 + strength, 0.0, 1.0)
        orient[frames] = (rel * choice).astype(int)
        conf[frames] = frame_conf
    return orient, conf


