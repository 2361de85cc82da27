"""Overlays of a track on its frames, to check the tracking by eye (like the paper's Fig. 4).

Two forms:

- :func:`write_overlay_video`: every frame with the trail of mid-body positions so far (white diamonds,
  as the paper's Fig. 4 marks the mid-body), the nose (red), mid-body (green) and tail tip (blue) of
  the frame, the body line nose - mid - tail, and a label with the frame number, time and, for problem
  frames, what is wrong (gap, low orientation confidence);
- :func:`write_overlay_strips`: PNG images: ``overlay.png``, one full frame with the whole trail, and
  ``overlay_strip.png``, a grid of crops around the fish at frames spread over the video, including
  problem frames.

Colours are BGR (OpenCV). Points are drawn with sub-pixel precision (``shift`` bits).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from thunnus.errors import InputFileError
from thunnus.video.source import FrameSource
from thunnus.video.tracking import ProblemKind, Track

__all__ = ["draw_frame", "write_overlay_strips", "write_overlay_video"]

_SHIFT = 4
_NOSE = (40, 40, 230)
_MID = (60, 200, 60)
_TAIL = (230, 120, 30)
_WHITE = (255, 255, 255)
_BLACK = (0, 0, 0)
_WARN = (0, 200, 255)


def _pt(p: np.ndarray) -> tuple[int, int]:
    return int(round(float(p[0]) * (1 << _SHIFT))), int(round(float(p[1]) * (1 << _SHIFT)))


def _diamond(image: np.ndarray, p: np.ndarray, r: float) -> None:
    c = np.asarray(p, dtype=float)
    poly = np.array([c + [0, -r], c + [r, 0], c + [0, r], c + [-r, 0]])
    pts = np.round(poly * (1 << _SHIFT)).astype(np.int32)
    cv2.fillPoly(image, [pts], _WHITE, lineType=cv2.LINE_AA, shift=_SHIFT)
    cv2.polylines(image, [pts], True, _BLACK, 1, lineType=cv2.LINE_AA, shift=_SHIFT)


def _trail_indices(track: Track, every_s: float) -> np.ndarray:
    """Found frames spaced about ``every_s`` seconds apart (the trail's diamonds)."""
    found = np.flatnonzero(track.found)
    if found.size == 0:
        return found
    fps = float(track.info.get("source", {}).get("fps", 30.0))
    step = max(1, int(round(every_s * fps)))
    return found[(found - found[0]) % step == 0]


def draw_frame(
    image: np.ndarray, track: Track, index: int, trail: np.ndarray, scale: float = 1.0
) -> np.ndarray:
    """Draw the trail (up to ``index``) and frame ``index``'s landmarks on a BGR image (in place).

    Parameters
    ----------
    image : ndarray, (H, W, 3) uint8
        The frame (or a crop already scaled by ``scale``; then pass points in the same system).
    track : Track
        The track (pixel landmarks).
    index : int
        Frame index.
    trail : ndarray of int
        Frame indices of the trail's diamonds.
    scale : float
        Drawing scale of marks (1 at the video's size).

    Returns
    -------
    ndarray
        ``image``.
    """
    r = max(2.0, 3.0 * scale)
    for j in trail[trail <= index]:
        _diamond(image, track.mid[j] * 1.0, r)
    if track.found[index]:
        nose, mid, tail = track.nose[index], track.mid[index], track.tail[index]
        pts = np.array([_pt(nose), _pt(mid), _pt(tail)], dtype=np.int32)
        cv2.polylines(image, [pts], False, _WHITE, 1, lineType=cv2.LINE_AA, shift=_SHIFT)
        for p, colour in ((tail, _TAIL), (mid, _MID), (nose, _NOSE)):
            cv2.circle(
                image, _pt(p), int(round(r * (1 << _SHIFT))), colour, -1, lineType=cv2.LINE_AA, shift=_SHIFT
            )
    return image


def _label(image: np.ndarray, track: Track, index: int, size: float = 0.5) -> None:
    t = float(track.t[index])
    text = f"frame {index}  t {t:.2f} s"
    colour = _WHITE
    if not track.found[index]:
        text += "  GAP (not found)"
        colour = _WARN
    elif track.orientation_confidence[index] < 0.5:
        text += f"  orientation? {track.orientation_confidence[index]:.2f}"
        colour = _WARN
    (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, size, 1)
    cv2.rectangle(image, (0, 0), (tw + 10, th + base + 8), _BLACK, -1)
    cv2.putText(image, text, (5, th + 4), cv2.FONT_HERSHEY_SIMPLEX, size, colour, 1, cv2.LINE_AA)


def write_overlay_video(
    source: FrameSource,
    track: Track,
    path: str | Path,
    *,
    trail_every_s: float = 0.5,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write ``path`` (MP4, FourCC ``mp4v``): every frame with the trail and its landmarks.

    Raises
    ------
    InputFileError
        When the video writer cannot be opened.
    """
    path = Path(path)
    info = source.info
    writer = cv2.VideoWriter(
        str(path), cv2.VideoWriter_fourcc(*"mp4v"), float(info.fps), (info.width_px, info.height_px)
    )
    if not writer.isOpened():
        raise InputFileError(f"{path}: cannot open an mp4v video writer")
    trail = _trail_indices(track, trail_every_s)
    total = len(track.frame)
    try:
        with source.stream(colour=True) as frames:
            for index, frame in frames:
                if index >= total:
                    break
                image = np.ascontiguousarray(
                    frame if frame.dtype == np.uint8 else (frame >> 8).astype(np.uint8)
                )
                draw_frame(image, track, index, trail)
                _label(image, track, index)
                writer.write(image)
                if progress is not None and (index + 1) % 25 == 0:
                    progress(index + 1, total)
    finally:
        writer.release()
    return path


def write_overlay_strips(
    source: FrameSource, track: Track, directory: str | Path, *, tiles: int = 12, trail_every_s: float = 0.5
) -> list[Path]:
    """Write ``overlay.png`` (the last found frame with the whole trail) and ``overlay_strip.png``.

    The strip is a grid of ``tiles`` crops around the fish (twice its length square, scaled to 160 px)
    at found frames spread evenly over the video, with problem frames (gaps and low orientation
    confidence) taking up to a third of the tiles.
    """
    directory = Path(directory)
    trail = _trail_indices(track, trail_every_s)
    found = np.flatnonzero(track.found)
    out: list[Path] = []
    if found.size == 0:
        return out
    last = int(found[-1])
    image = np.ascontiguousarray(source.read(last, colour=True))
    draw_frame(image, track, last, trail)
    _label(image, track, last)
    full = directory / "overlay.png"
    if not cv2.imwrite(str(full), image):
        raise InputFileError(f"{full}: cannot write the overlay image")
    out.append(full)
    problems = sorted({p.frame for p in track.problems if p.kind is not ProblemKind.TRUNCATED})
    n_problem = min(len(problems), tiles // 3)
    pick_problem = (
        [problems[int(i)] for i in np.linspace(0, len(problems) - 1, n_problem).round()] if n_problem else []
    )
    n_good = tiles - len(pick_problem)
    pick_good = [int(found[int(i)]) for i in np.linspace(0, found.size - 1, min(n_good, found.size)).round()]
    picks = sorted(set(pick_good) | set(pick_problem))
    length = track.body_length_px if math.isfinite(track.body_length_px) else 60.0
    half = int(math.ceil(length))
    tile_px = 160
    crops = []
    for index in picks:
        frame = np.ascontiguousarray(source.read(index, colour=True))
        draw_frame(frame, track, index, trail)
        ref = track.mid[index] if track.found[index] else _nearest_found(track, index)
        cx, cy = int(round(ref[0])), int(round(ref[1]))
        h, w = frame.shape[:2]
        padded = cv2.copyMakeBorder(frame, half, half, half, half, cv2.BORDER_CONSTANT, value=_BLACK)
        crop = padded[cy : cy + 2 * half, cx : cx + 2 * half]
        crop = cv2.resize(
            crop, (tile_px, tile_px), interpolation=cv2.INTER_AREA if 2 * half > tile_px else cv2.INTER_LINEAR
        )
        _label(crop, track, index, size=0.35)
        crops.append(crop)
    cols = 4
    rows = int(math.ceil(len(crops) / cols))
    grid = np.zeros((rows * tile_px, cols * tile_px, 3), np.uint8)
    for k, crop in enumerate(crops):
        r, c = divmod(k, cols)
        grid[r * tile_px : (r + 1) * tile_px, c * tile_px : (c + 1) * tile_px] = crop
    strip = directory / "overlay_strip.png"
    if not cv2.imwrite(str(strip), grid):
        raise InputFileError(f"{strip}: cannot write the overlay strip")
    out.append(strip)
    return out


def _nearest_found(track: Track, index: int) -> np.ndarray:
    found = np.flatnonzero(track.found)
    j = int(found[np.argmin(np.abs(found - index))])
    return track.mid[j]
