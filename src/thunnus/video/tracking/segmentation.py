"""One frame: the fish signal against the background, thresholding, grouping, the chosen silhouette.

:func:`measure` finds the largest plausible silhouette in a crop of the signal and measures its
centreline (:mod:`.centreline`) into a :class:`Measurement`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from thunnus.video.tracking.centreline import POLYLINE_POINTS, centreline

__all__ = ["Measurement", "measure", "open_isolated", "signal"]

MIN_AREA_PX = 40.0  # smallest grouped blob (after the 5 x 5 grouping dilation) taken for a fish [px]
_GROUP_KERNEL = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))


def open_isolated(binary: np.ndarray) -> np.ndarray:
    """Remove isolated foreground pixels (0/255 ``uint8`` in, same out).

    The union of the openings by the four two-pixel segments (horizontal, vertical, both diagonals):
    a pixel survives if any of its 8 neighbours is foreground too. Unlike a 2 x 2 or 3 x 3 opening it
    keeps one-pixel-wide structures such as a thin caudal fin seen edge-on.
    """
    count = cv2.boxFilter(binary, cv2.CV_16U, (3, 3), normalize=False, borderType=cv2.BORDER_CONSTANT)
    return cv2.bitwise_and(binary, cv2.compare(count, 255, cv2.CMP_GT))  # itself (255) + a neighbour





@dataclass
class Measurement:
    """What one frame shows, before head and tail are told apart (pixels)."""

    polyline: np.ndarray  # (5, 2) centreline points at arc fractions 0, 1/4, 1/2, 3/4, 1 from end A
    arc_length: float  # [px]
    width_evidence: float  # centroid of the width profile towards A, in body lengths (> 0: head at A)
    area: float  # weighted area [px^2]
    contrast: float  # fish contrast C [grey levels]
    bbox: tuple[int, int, int, int]  # silhouette bounds in the frame, x0, y0, x1, y1 (exclusive) [px]
    touches_border: bool

    @property
    def centre(self) -> np.ndarray:
        return self.polyline[POLYLINE_POINTS // 2]


def _select_component(
    binary: np.ndarray, area_range: tuple[float, float]
) -> tuple[np.ndarray, tuple[int, int, int, int], float] | None:
    """Largest plausible group of foreground pieces: (0/1 support of its bbox, bbox, grouped area).

    Pieces closer than about 2 px are grouped (a dilation before labelling), so a larva's eyes or a
    faint tail stay with the body.
    """
    group = cv2.dilate(binary, _GROUP_KERNEL)
    contours, _ = cv2.findContours(group, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    lo, hi = area_range
    best = None
    best_area = -1.0
    for contour in contours:
        if contour.shape[0] < 3:
            continue
        area = cv2.contourArea(contour)
        if lo <= area <= hi and area > best_area:
            best, best_area = contour, area
    if best is None:
        return None
    x, y, w, h = cv2.boundingRect(best)
    support = np.zeros((h, w), np.uint8)
    cv2.drawContours(support, [best], -1, 1, thickness=cv2.FILLED, offset=(-x, -y))
    return support, (x, y, w, h), float(best_area)


def signal(
    frame: np.ndarray,
    background: np.ndarray,
    sign: float,
    mask: np.ndarray | None,
    x0: int,
    y0: int,
    x1: int,
    y1: int,
) -> np.ndarray:
    """The fish signal D (grey levels, positive on the fish) on the crop [y0:y1, x0:x1].

    ``uint8`` (saturating at 0: only positive values matter) when frame and background are ``uint8``,
    ``float32`` otherwise.
    """
    crop = frame[y0:y1, x0:x1]
    bg = background[y0:y1, x0:x1]
    if crop.dtype == np.uint8 and bg.dtype == np.uint8:
        out = cv2.subtract(bg, crop) if sign > 0 else cv2.subtract(crop, bg)
    else:
        if crop.dtype != np.uint8:
            crop = crop.astype(np.float32)
        out = (
            cv2.subtract(bg, crop, dtype=cv2.CV_32F) if sign > 0 else cv2.subtract(crop, bg, dtype=cv2.CV_32F)
        )
    if mask is not None:
        out[mask[y0:y1, x0:x1]] = 0
    return out


def measure(
    signal: np.ndarray,
    offset: tuple[int, int],
    threshold: float,
    area_range: tuple[float, float],
    contrast_hint: float | None,
    frame_shape: tuple[int, int],
    rectifier: Callable[[float, float], np.ndarray] | None = None,
) -> Measurement | None:
    """Measure the fish in ``signal`` (a crop of the frame at ``offset`` = (x0, y0)); None if not found."""
    level = float(math.floor(threshold)) if signal.dtype == np.uint8 else threshold
    binary = open_isolated(cv2.compare(signal, level, cv2.CMP_GT))
    picked = _select_component(binary, area_range)
    if picked is None:
        return None
    support, (bx, by, bw, bh), _area = picked
    crop = signal[by : by + bh, bx : bx + bw]
    core = crop[binary[by : by + bh, bx : bx + bw] > 0]  # foreground in the group's box
    if core.size < 3:
        return None
    contrast = float(np.partition(core, (3 * core.size) // 4)[(3 * core.size) // 4])
    if contrast_hint is not None:
        contrast = max(contrast, 0.5 * contrast_hint)
    low = max(0.25 * contrast, 0.5 * threshold)
    high = max(0.75 * contrast, low + 1.0)
    weights = crop.astype(np.float32)
    weights -= low
    weights *= 1.0 / (high - low)
    np.clip(weights, 0.0, 1.0, out=weights)
    weights *= support
    rectify = None
    if rectifier is not None:
        rectify = rectifier(offset[0] + bx + 0.5 * bw, offset[1] + by + 0.5 * bh)
    line = centreline(weights, rectify)
    if line is None:
        return None
    poly, arc, evidence = line
    gx, gy = offset[0] + bx, offset[1] + by
    poly += np.array([gx, gy], dtype=float)[None, :]
    fh, fw = frame_shape
    bbox = (gx, gy, gx + bw, gy + bh)
    touches = bool(bbox[0] <= 0 or bbox[1] <= 0 or bbox[2] >= fw or bbox[3] >= fh)
    return Measurement(
        polyline=poly,
        arc_length=arc,
        width_evidence=evidence,
        area=float(weights.sum()),
        contrast=contrast,
        bbox=bbox,
        touches_border=touches,
    )


